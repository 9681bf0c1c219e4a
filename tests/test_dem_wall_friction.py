"""Particle–wall friction apart from particle–particle friction (``Simulation(wall_friction=)``,
``SuspensionCase.wall_friction``): a sphere sliding on the bottom plate decelerates at μ_w g, the law
LIGGGHTS's per-type-pair friction coefficient gives; without it nothing changes, to the bit."""
import math

import numpy as np
import pytest

from primer.coupling.case import SuspensionCase
from primer.dem import Material, Simulation, State, rheometer_gap
from primer.sweep import case_hash, parse_grid

R = 100e-6
G = 9.81
SOFT = Material(youngs_modulus=5e6, poisson_ratio=0.33, restitution=0.7, friction=0.5, density=1000.0)


def resting_sphere(**kw):
    """One sphere settled on the bottom plate of a wide, tall rheometer gap (its top plate out of reach)."""
    st = State.from_positions(np.array([[0.0, 0.0, R]]), R, SOFT.density)
    sim = Simulation(SOFT, st, rheometer_gap(20 * R, 10 * R), dt=0.1 * SOFT.rayleigh_time(R),
                     gravity=(0.0, 0.0, -G), **kw)
    sim.step(4000)                     # the bounce of the first touch damps out (e = 0.7)
    sim.state.vel[:] = 0.0
    sim.state.omg[:] = 0.0
    return sim


@pytest.mark.parametrize("mu_wall", [0.0, 0.2])
def test_a_sphere_slides_on_the_plate_at_the_walls_own_friction(mu_wall):
    sim = resting_sphere(wall_friction=mu_wall)
    assert sim.model.friction == SOFT.friction and sim.wall_model.friction == mu_wall
    v0 = 0.01
    sim.state.vel[0, 0] = v0
    # sliding lasts (2/7) v0 / (μ g) = 1.5 ms at μ = 0.2; read the speed well inside it
    t = 0.5e-3
    n = int(round(t / sim.dt))
    sim.step(n)
    t = n * sim.dt
    v = sim.state.vel[0, 0]
    if mu_wall == 0.0:
        # no tangential force at all: the speed and the spin stay as they were (to round-off)
        assert v == pytest.approx(v0, rel=1e-9) and np.abs(sim.state.omg).max() < 1e-9
    else:
        # Coulomb sliding: dv/dt = -μ_w g (the normal force is the weight, the contact settled); the
        # particles' own μ = 0.5 would give 2.5× the loss. 1 %: the normal force's residual bounce.
        assert v0 - v == pytest.approx(mu_wall * G * t, rel=1e-2)
        # and the spin that friction gives: dω/dt = μ_w m g R / I = (5/2) μ_w g / R
        assert abs(sim.state.omg[0, 1]) == pytest.approx(2.5 * mu_wall * G * t / R, rel=1e-2)


def test_the_walls_friction_at_the_particles_value_changes_nothing_to_the_bit():
    runs = []
    for kw in ({}, {"wall_friction": SOFT.friction}):
        sim = resting_sphere(**kw)
        sim.state.vel[0, 0] = 0.01
        sim.step(500)
        runs.append((sim.state.pos.copy(), sim.state.vel.copy(), sim.state.omg.copy(), sim.state.wall_hist.copy()))
    assert all(np.array_equal(a, b) for a, b in zip(*runs))


@pytest.mark.parametrize("bad", [-0.1, math.nan, math.inf, "0.3", True])
def test_a_bad_wall_friction_is_refused_by_name(bad):
    with pytest.raises(ValueError, match="wall_friction"):
        Simulation(SOFT, State.from_positions(np.array([[0.0, 0.0, R]]), R, SOFT.density),
                   rheometer_gap(20 * R, 10 * R), dt=0.1 * SOFT.rayleigh_time(R), wall_friction=bad)
    with pytest.raises(ValueError, match="wall_friction"):
        SuspensionCase(wall_friction=bad)


def test_a_grids_wall_friction_is_a_number_and_the_default_case_keeps_its_name(tmp_path):
    grid = {"phi": [0.1], "shear_rate": [100.0], "rows": {"a": {"wall_friction": 0}, "b": {"wall_friction": 0.0}}}
    sweep = parse_grid(grid, tmp_path)
    a, b = (sweep.row_case(r, phi=0.1, shear_rate=100.0) for r in ("a", "b"))
    assert a.wall_friction == 0.0 and isinstance(a.wall_friction, float) and case_hash(a) == case_hash(b)
    # a field at its default does not enter the name: the cases run before this field existed keep theirs
    assert case_hash(SuspensionCase(wall_friction=None)) == case_hash(SuspensionCase())
