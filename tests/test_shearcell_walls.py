"""The shear cell between plates (primer.shearcell.walls): the plate's traction, its power, the films and
the springs against the laws they come from."""
import math

import numpy as np
import pytest

from primer.dem.lubrication import pair_lubrication, wall_lubrication
from primer.shearcell import ShearCell, ShearCellParameters
from primer.shearcell.packing import pack_between_plates
from primer.shearcell.study import CellCase, run_case
from primer.shearcell.walls import PlaneCouetteBox, plate_traction

A = 1e-4


def _loose_gap(seed=0):
    """24 spheres in a gap of 6a, none touching, several pairs and plate gaps inside the films' cut-off."""
    rng = np.random.default_rng(seed)
    lx = lz = 14 * A
    gap = 6 * A
    pos = []
    while len(pos) < 24:
        x = rng.random(3) * np.array([lx, gap - 2.2 * A, lz]) + np.array([0, 1.1 * A, 0])
        if rng.random() < 0.3:
            x[1] = A * (1.0 + rng.uniform(0.01, 0.4)) if rng.random() < 0.5 else gap - A * (1.0 + rng.uniform(0.01, 0.4))
        ok = True
        for y in pos:
            dd = x - y
            dd[0] -= lx * round(dd[0] / lx)
            dd[2] -= lz * round(dd[2] / lz)
            ok &= np.linalg.norm(dd) > 2.02 * A
        if ok:
            pos.append(x)
    return np.array(pos), PlaneCouetteBox((lx, gap, lz), 1.0)


@pytest.fixture(scope="module")
def stepped_gap():
    pos, box = _loose_gap()
    p = ShearCellParameters.scaled(A, cg_rtol=1e-12)
    cell = ShearCell(pos, A, box, p)
    cell._build()
    before = cell.pos.copy()
    record = cell.step()
    assert record.contacts == 0
    return cell, before, record


def test_the_gap_has_pairs_and_films(stepped_gap):
    cell, before, record = stepped_gap
    first, second, d = cell.last_pairs
    assert first.size >= 3
    h = np.minimum(before[:, 1], cell.lengths[1] - before[:, 1]) - A
    assert np.sum(h < cell.params.h_max) >= 4
    assert record.wall != 0.0


def test_the_recorded_stress_is_the_top_plates_traction(stepped_gap):
    """The virial form the cell records (pairs symmetrised + the plates' rows) equals the top plate's
    traction from the one-body drag (walls module, first form): two forms linked only by the force and
    torque balance, so they agree to the solve's tolerance (1e-12 relative; 1e-9 asserted)."""
    cell, before, record = stepped_gap
    want = plate_traction(before, cell.radius, cell.vel, cell.omg, cell.last_plate_force, cell.box,
                          cell.params.viscosity, cell.phi)
    assert record.total == pytest.approx(want, rel=1e-9)
    assert record.total > record.fluid + record.one_body      # the films and pairs add to it


def test_the_plates_power_is_the_dissipation(stepped_gap):
    """σ_top γ̇ V = η γ̇² V (1 + 5φ/2) + the one-body drag's dissipation + every pair film's and every plate
    film's, each from the public laws (pair_lubrication, wall_lubrication) at the solved motion — the
    check of the y/H share and the torque's 1/2 in the traction (a wrong share breaks it by O(1))."""
    cell, before, record = stepped_gap
    p = cell.params
    g = p.shear_rate
    eta = p.viscosity
    vel = cell.vel + np.outer(g * before[:, 1], [1, 0, 0])                  # full velocities
    omg = cell.omg + np.array([0, 0, -0.5 * g])
    diss = eta * g * g * cell.box.volume * (1 + 2.5 * cell.phi)
    diss += (6 * math.pi * eta * cell.radius[:, None] * cell.vel**2).sum()
    diss += (8 * math.pi * eta * cell.radius[:, None] ** 3 * cell.omg**2).sum()
    first, second, d = cell.last_pairs
    for i, j, dd in zip(first, second, d):
        f, ti, tj = pair_lubrication(tuple(dd), tuple(vel[i] - vel[j]), tuple(omg[i]), tuple(omg[j]), A, A, eta,
                                     p.h_min, p.h_max)
        diss -= np.dot(f, vel[i] - vel[j]) + np.dot(ti, omg[i]) + np.dot(tj, omg[j])
    gap = cell.lengths[1]
    for i in range(cell.n):
        for n, h, u_wall in (((0, 1, 0), before[i, 1] - A, 0.0), ((0, -1, 0), gap - before[i, 1] - A, g * gap)):
            dv = vel[i] - np.array([u_wall, 0, 0])
            f, t = wall_lubrication(n, h, tuple(dv), tuple(omg[i]), (0.0, 0.0, 0.0), A, eta, p.h_min, p.h_max)
            diss -= np.dot(f, dv) + np.dot(t, omg[i])
    power = record.total * g * cell.box.volume
    assert power == pytest.approx(diss, rel=1e-9)


def test_an_overlap_with_a_plate_relaxes_as_the_implicit_spring_says():
    """A sphere pressed into the bottom plate by δ0: one step leaves δ0 / (1 + Δt k_n / (6πηa + A_sq(h_min)))
    (the film clipped at h_min), for a step where explicit Euler would overshoot."""
    p = ShearCellParameters.scaled(A, stiffness=1e5, cg_rtol=1e-12, strain_step=0.1)
    box = PlaneCouetteBox((12 * A, 6 * A, 12 * A), p.shear_rate)
    delta0 = 0.01 * A
    pos = np.array([[3 * A, A - delta0, 3 * A], [9 * A, 3 * A, 9 * A]])
    cell = ShearCell(pos, A, box, p)
    cell.step()
    from primer.dem.lubrication import wall_squeeze_resistance
    zeta = 6 * math.pi * p.viscosity * A + wall_squeeze_resistance(p.viscosity, A, p.h_min)
    kdt = p.normal_stiffness * cell.dt
    assert kdt / zeta > 2                                     # explicit Euler would overshoot past the plate
    row = int(np.flatnonzero(cell.ids == 0)[0])
    assert A - cell.pos[row, 1] == pytest.approx(delta0 / (1 + kdt / zeta), rel=1e-9)


def test_a_sheared_gap_keeps_its_particles_between_the_plates_and_conserves_them():
    pk = pack_between_plates(0.35, 150, A, 5 * A, seed=2)
    assert pk.phi == pytest.approx(150 * 4 / 3 * math.pi * A**3 / (pk.length**2 * pk.gap))
    p = ShearCellParameters.scaled(A, friction=0.5)
    cell = ShearCell(pk.pos, pk.radius, PlaneCouetteBox((pk.length, pk.gap, pk.length), p.shear_rate), p)
    cell.run(1.0)
    y = cell.pos[:, 1]
    assert y.min() > 0.85 * A and y.max() < pk.gap - 0.85 * A
    assert np.array_equal(np.sort(cell.ids), np.arange(150))
    assert max(r.max_overlap for r in cell.records) < 0.05
    assert all(r.wall != 0.0 for r in cell.records[-10:])


def test_between_plates_refuses_what_it_cannot_hold():
    p = ShearCellParameters.scaled(A)
    box = PlaneCouetteBox((12 * A, 6 * A, 12 * A), p.shear_rate)
    with pytest.raises(ValueError, match=r"pos\[:, 1\]"):
        ShearCell(np.array([[1, 1, 1], [5, 7, 5]]) * A, A, box, p)
    with pytest.raises(ValueError, match="gap must be"):
        ShearCell(np.array([[3, 0.8, 3], [8, 1.0, 8]]) * A, A, PlaneCouetteBox((12 * A, 1.5 * A, 12 * A), 1.0), p)
    with pytest.raises(ValueError, match="gap"):
        pack_between_plates(0.3, 100, A, 3 * A)
    with pytest.raises(ValueError, match="use more particles"):
        pack_between_plates(0.3, 10, A, 10 * A)
    with pytest.raises(ValueError, match="plate_gap"):
        CellCase(phi=0.3, plate_gap=1.0)


def test_a_plate_case_runs_and_reports_its_profiles():
    res = run_case(CellCase(phi=0.3, n=120, size_ratio=1.0, plate_gap=2.5, min_strain=1.0, max_strain=1.0),
                   verify=False)
    prof = res["profile"]
    y = np.array(prof["y"])
    assert y.min() > 0 and y.max() < 5.0                    # in units of a, inside the gap of 5 a
    # the centres' density integrates to the particle count per unit area (sum of the bin densities × width)
    dens = np.array(prof["number_density"])
    width = y[1] - y[0]
    assert dens.sum() * width == pytest.approx(120 / prof["area"], rel=1e-9)
    assert np.all(np.isfinite(res["eta_r"]))
