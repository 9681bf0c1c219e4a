"""The model options lesson 11's atlas varies: buoyancy left out, the paper's printed Di Felice voidage,
a row's pure fluid, and sweep grids with rows."""
from __future__ import annotations

import math

import numpy as np
import pytest

from primer import sweep as sw
from primer.coupling import drag as drag_laws
from primer.coupling.case import FLUID_FIELDS, SuspensionCase

D, ETA, RHO = 200e-6, 1e-3, 1000.0


@pytest.mark.parametrize("eps", [0.35, 0.6, 0.9, 1.0])
def test_paper_voidage_law_is_the_registered_name_and_one_over_eps_squared_stronger(eps):
    w = np.array([1e-5, 1e-3, 0.1])
    paper = drag_laws.drag_law("di_felice_paper")(w, D, eps, ETA, RHO)
    cfdem = drag_laws.drag_law("di_felice")(w, D, eps, ETA, RHO)
    np.testing.assert_allclose(paper * eps**2, cfdem, rtol=1e-12)


def test_slip_relaxation_time_follows_the_drag_law():
    """The paper's voidage makes the drag (1 - φ)^-2 stronger, so the slip relaxes that much faster (Stokes:
    no voidage factor, slower than Di Felice's crowding)."""
    a, b = SuspensionCase(phi=0.3), SuspensionCase(phi=0.3, drag="di_felice_paper")
    assert b.slip_relaxation_time == pytest.approx(a.slip_relaxation_time * 0.7**2, rel=1e-12)
    assert SuspensionCase(phi=0.3, drag="stokes").slip_relaxation_time > a.slip_relaxation_time


def test_buoyancy_is_a_checked_switch_and_sets_the_settling_speed():
    with pytest.raises(ValueError, match="buoyancy = 1 is not allowed"):
        SuspensionCase(buoyancy=1)
    neutral, heavy = SuspensionCase(shear_rate=1.0), SuspensionCase(shear_rate=1.0, buoyancy=False)
    # neutrally buoyant: the shear speed sets v_ref; without buoyancy the whole weight settles the particle
    assert neutral.contact_speed == pytest.approx(2 * 1.0 * D)
    settling = 2 / 9 * 1000.0 * 9.81 * (D / 2) ** 2 / ETA
    assert heavy.contact_speed == pytest.approx(2 * settling, rel=1e-12)


def test_without_buoyancy_the_held_force_lacks_exactly_the_hydrostatic_lift():
    """The first coupling step starts from the same particles and fluid: the held forces differ by ρ_f V g
    along z and by nothing else."""
    from primer.coupling.rheometer import CoupledRheometer
    kw = dict(phi=0.1, shear_rate=100.0, sector=32, t_end=4e-4)
    runs = [CoupledRheometer(SuspensionCase(**kw, buoyancy=b)) for b in (True, False)]
    forces = []
    for sim in runs:
        sim.step()
        forces.append(sim.exchange["held_force"])
    lift = RHO * 4 / 3 * math.pi * (D / 2) ** 3 * 9.81
    diff = forces[0] - forces[1]
    np.testing.assert_allclose(diff[:, 2], lift, rtol=1e-12)
    np.testing.assert_allclose(diff[:, :2], 0.0, atol=1e-12 * lift)


def test_cfdem_viscous_term_is_a_checked_choice_the_budgets_refuse():
    from primer.coupling import budgets
    from primer.coupling.rheometer import CoupledRheometer
    with pytest.raises(ValueError, match="viscous_stress = 'tau' is not allowed"):
        SuspensionCase(viscous_stress="tau")
    sim = CoupledRheometer(SuspensionCase(phi=0.1, sector=32, t_end=4e-4, viscous_stress="div_eps_tau"))
    sim.step()
    with pytest.raises(NotImplementedError, match="viscous_stress = 'div_eps_tau' is not in the budgets"):
        budgets.fluid_power_terms(sim)


def test_exchange_load_returns_every_force_it_spreads():
    """Spread with weights that sum to one per particle, the load's total over each component's vertex DOFs,
    times 2π, is m Σ_i F_i to round-off (what set I's fluid takes back from the particles)."""
    from scipy import sparse
    from primer.coupling.forces import exchange_load
    rng = np.random.default_rng(5)
    W = sparse.random(40, 25, density=0.2, random_state=6, format="csr") + sparse.eye(40, 25)
    W = sparse.diags(1.0 / np.asarray(W.sum(axis=1)).ravel()) @ W
    F = rng.standard_normal((40, 3))
    dofs = [np.arange(25) * 3 + c for c in range(3)]
    load = exchange_load(W.tocsr(), F, dofs, 80, multiplicity=8)
    totals = np.array([load[d].sum() for d in dofs]) * 2 * math.pi
    np.testing.assert_allclose(totals, 8 * F.sum(axis=0), rtol=0, atol=1e-12 * np.abs(F).sum())
    assert np.all(load[75:] == 0.0)


def test_set_one_is_a_checked_choice_that_returns_the_pressure_and_viscous_forces():
    """momentum_set = 'I': refused by name when wrong; the fluid's exchange load is the spread of the particles'
    -V∇p - V∇·τ at the step's start (the fluid and particles the drag coefficients see), none in set II; the
    budgets refuse it; a checkpoint continues it bit for bit (the load is made from the stored state)."""
    import tempfile
    from pathlib import Path
    from primer.coupling import budgets
    from primer.coupling import forces as fp
    from primer.coupling.rheometer import CoupledRheometer
    with pytest.raises(ValueError, match="momentum_set = 'III' is not allowed"):
        SuspensionCase(momentum_set="III")
    kw = dict(phi=0.1, shear_rate=100.0, sector=32, t_end=2.4e-3)
    two = CoupledRheometer(SuspensionCase(**kw))
    two.step()
    assert two.fluid.exchange_load is None
    one = CoupledRheometer(SuspensionCase(**kw, momentum_set="I"))
    one.step()
    k, th, _, _ = one._void_fraction()
    start = one._pressure_and_stress_forces(k, one.x)
    one.step()
    expected = fp.exchange_load(k.weights, start, one.fluid.vertex_dofs, one.d.basis.N, one.multiplicity)
    assert np.abs(expected).max() > 0.0
    np.testing.assert_array_equal(one.fluid.exchange_load, expected)
    with pytest.raises(NotImplementedError, match="momentum_set = 'I' is not in the budgets"):
        budgets.fluid_power_terms(one)
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "cp.npz"
        one.save(path)
        one.run()
        again = CoupledRheometer.restart(path)
        again.run()
    np.testing.assert_array_equal(again.x, one.x)
    assert [r.total_torque for r in again.records] == [r.total_torque for r in one.records]


def test_the_physical_viscous_force_is_the_printed_one_reversed():
    """viscous_force = 'physical': the first coupling step from the same particles and fluid gives held forces
    that differ by 2 V ∇·τ (the viscous part reversed) and by nothing else; refused by name when wrong."""
    from primer.coupling import forces as fp
    from primer.coupling.rheometer import CoupledRheometer
    with pytest.raises(ValueError, match="viscous_force = 'minus' is not allowed"):
        SuspensionCase(viscous_force="minus")
    kw = dict(phi=0.1, shear_rate=100.0, sector=32, t_end=4e-4)
    runs = [CoupledRheometer(SuspensionCase(**kw, viscous_force=v)) for v in ("printed", "physical")]
    for sim in runs:
        sim.step()
    printed, physical = runs
    k = printed.exchange["kernel"]
    divtau = fp.vertex_stress_divergence(printed.d, printed.law, printed.x, k.vertex_volume, printed.fluid.vertex_dofs,
                                         printed.fluid.edge_dofs)
    viscous = printed.volume[:, None] * k.interpolate(divtau)            # V ∇·τ, local components
    diff = physical.exchange["pressure_viscous"] - printed.exchange["pressure_viscous"]
    assert np.abs(viscous).max() > 0
    np.testing.assert_allclose(diff, 2 * viscous, rtol=0, atol=1e-12 * np.abs(printed.exchange["pressure_viscous"]).max())


def test_pure_fluid_keeps_the_fluid_and_forgets_the_particles():
    c = SuspensionCase(phi=0.3, friction=0.0, drag="stokes", mesh="M2", cfd_dt=2e-4, shear_rate=20.0, seed=3,
                       buoyancy=False, sector=8)
    p = c.pure_fluid()
    assert p.phi == 0.0 and p == SuspensionCase(phi=0.3, mesh="M2", cfd_dt=2e-4, shear_rate=20.0).pure_fluid()
    assert all(getattr(p, f) == getattr(c, f) for f in FLUID_FIELDS)
    assert p.friction == SuspensionCase.friction and p.drag == SuspensionCase.drag and p.sector == 1


ROWS = """
phi = [0.0, 0.1]
shear_rate = [100.0, 20.0]
t_end = 0.01
[rows.default]
[rows.stokes]
drag = "stokes"
note = "Stokes drag"
[rows.fine]
mesh = "M2"
"""


def _grid(tmp_path, text):
    p = tmp_path / "atlas.toml"
    p.write_text(text)
    return sw.load_grid(p)


def test_rows_cross_the_grid_and_share_the_pure_fluid_where_they_change_only_particles(tmp_path):
    s = _grid(tmp_path, ROWS)
    # φ = 0.1: 3 rows × 2 rates; φ = 0: default and stokes share one pure fluid per rate, fine has its own
    assert len(s.cases) == 6 + 4
    assert s.row_case("stokes", phi=0.0, shear_rate=20.0, t_end=0.01, seed=0) == \
        s.row_case("default", phi=0.0, shear_rate=20.0, t_end=0.01, seed=0)
    fine = s.row_case("fine", phi=0.1, shear_rate=100.0, t_end=0.01, seed=0)
    assert fine.mesh == "M2" and fine in s.cases and fine.drag == "di_felice"
    assert s.row_case("stokes", phi=0.1, shear_rate=100.0, t_end=0.01, seed=0).drag == "stokes"
    # quick: mesh rows fall back to M1 (and so coincide with the default)
    q = sw.parse_grid(__import__("tomllib").loads(ROWS), tmp_path, quick=True)
    assert q.row_case("fine", phi=0.1, shear_rate=100.0, t_end=0.01, seed=0).mesh == "M1"


@pytest.mark.parametrize("extra, message", [
    ("[rows.x]\nvisc = 1.0\n", "[rows.x] key 'visc' is not allowed"),
    ("[rows.x]\nphi = 0.2\n", "[rows.x] key 'phi' is not allowed: it is an axis"),
    ("[rows.x]\ndrag = 3\n", "drag = 3 is not allowed"),
    ("[rows.x]\nbuoyancy = 'no'\n", "buoyancy = 'no' is not allowed"),
])
def test_bad_rows_are_refused_by_name(tmp_path, extra, message):
    with pytest.raises(sw.GridError, match=__import__("re").escape(message)):
        _grid(tmp_path, ROWS + extra)


def test_the_atlas_grid_parses_and_names_what_each_row_changes():
    from primer import lesson11
    s = sw.load_grid(lesson11.GRID)
    notes = lesson11.notes()
    assert set(notes) == set(s.rows) and all(notes.values())
    assert s.rows["default"] == {} and all(s.rows[r] for r in s.rows if r != "default")
