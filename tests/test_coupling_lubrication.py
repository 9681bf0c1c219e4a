"""The squeeze lubrication force: equal and opposite, against its formula, and across a sector's cut
the same as away from it."""
import math

import numpy as np
import pytest

from primer import dem
from primer.coupling.lubrication import lubrication_forces

A, ETA = 100e-6, 1e-3
MAT = dem.Material(youngs_modulus=1e5, poisson_ratio=0.33, restitution=0.9, friction=0.3, density=1000.0)


def _forces(domain, pos, vel, h_min=0.01 * A, h_max=0.05 * A):
    state = dem.State.from_positions(pos, A, 1000.0, vel=vel)
    sim = dem.Simulation(MAT, state, domain, 2e-6)
    s = sim.state
    out = np.zeros((s.n, 3))
    count = lubrication_forces(s.pos, s.vel, s.radius, s.nb_start, s.nb_j, ETA, h_min, h_max, out,
                               sim.nsec, sim.rot, s.nb_m)
    return out, count, s


def _pair(theta_a, theta_b, r=5e-3, gap_h=0.02 * A):
    """Two spheres on the circle of radius r at angles θ_a, θ_b (their surfaces h apart along the chord),
    approaching each other along the chord at 1 mm/s each."""
    chord = 2 * A + gap_h
    dth = 2 * math.asin(chord / (2 * r))
    pos = np.array([[r * math.cos(theta_a), r * math.sin(theta_a), 2.5e-4],
                    [r * math.cos(theta_a + dth), r * math.sin(theta_a + dth), 2.5e-4]])
    n = (pos[1] - pos[0]) / np.linalg.norm(pos[1] - pos[0])
    vel = np.array([1e-3 * n, -1e-3 * n])
    return pos, vel, dth


def test_squeeze_force_is_the_formula_and_equal_and_opposite():
    pos, vel, _ = _pair(0.3, None)
    out, count, s = _forces(dem.rheometer_gap(15e-3, 0.5e-3), pos, vel)
    assert count == 1
    astar = A / 2
    expected = 6 * math.pi * ETA * astar**2 / (0.02 * A) * 2e-3          # |F| for closing at 2 mm/s
    assert np.linalg.norm(out[0]) == pytest.approx(expected, rel=1e-12)
    np.testing.assert_allclose(out[0], -out[1], rtol=0, atol=1e-15 * expected)


def test_squeeze_force_across_a_sector_cut_equals_the_full_disk():
    """k = 4: the pair straddling the cut θ = 0 (one sphere wrapped to θ ≈ 90°) feels, in its own frame,
    the force of the same pair in the full disk (rounding only)."""
    k = 4
    pos, vel, dth = _pair(-0.5 * 0.02, None)       # straddles θ = 0
    full, count_full, _ = _forces(dem.rheometer_gap(15e-3, 0.5e-3), pos, vel)
    assert count_full == 1
    # in the sector the sphere at θ < 0 lives at θ + 2π/k, its position and velocity rotated
    c, s = math.cos(2 * math.pi / k), math.sin(2 * math.pi / k)
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    pos_s, vel_s = pos.copy(), vel.copy()
    pos_s[0], vel_s[0] = R @ pos[0], R @ vel[0]
    out, count, st = _forces(dem.rheometer_sector(15e-3, 0.5e-3, 0.0, k), pos_s, vel_s)
    assert count == 1
    out = out[np.argsort(st.ids)]                   # by particle id (a Simulation may reorder them)
    np.testing.assert_allclose(R.T @ out[0], full[0], rtol=1e-9, atol=1e-12 * np.abs(full).max())
    np.testing.assert_allclose(out[1], full[1], rtol=1e-9, atol=1e-12 * np.abs(full).max())
