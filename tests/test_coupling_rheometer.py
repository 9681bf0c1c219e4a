"""The coupled rheometer on short runs: exchange balance, held vs re-evaluated forces, outputs."""
import os

import numpy as np
import pytest

from primer.coupling.rheometer import CoupledRheometer, SuspensionCase

SHORT = dict(phi=0.10, shear_rate=100.0, t_end=0.004, mesh="M1")


@pytest.fixture(scope="module")
def held():
    run = CoupledRheometer(SuspensionCase(**SHORT))
    run.run()
    return run


def test_action_equals_reaction_every_coupling_step(held):
    """The drag the fluid loses (its implicit term at the new field) equals the sum of the particle
    drag forces, component by component, to round-off."""
    assert max(r.momentum_imbalance for r in held.records) < 1e-12


def test_outputs_are_physical(held):
    rec = held.records[-1]
    assert rec.fluid_torque > 0 and rec.total_torque == pytest.approx(rec.fluid_torque + rec.contact_torque)
    assert 0.3 <= rec.min_void_fraction < 1.0
    assert rec.max_overlap < 0.01           # scaled stiffness: overlaps stay below 1 % of the diameter
    assert held.n == pytest.approx(0.10 * np.pi * 15e-3**2 * 0.5e-3 / (4 / 3 * np.pi * 100e-6**3), rel=1e-3)


def test_held_and_reevaluated_forces_agree(held):
    """Default: forces computed at the coupling step and held (CFDEM). Re-evaluating the drag every
    DEM step against the held fluid changes the fluid torque by 2e-3 in the first 2 ms and by less
    than 1e-3 from 10 ms on (measured: 6.5e-4 at 10 ms, 2.7e-4 at 20 ms); τ_p = 2.2 ms is much
    longer than the coupling interval of 0.4 ms."""
    torques = []
    for mode in ("held", "every_step"):
        run = CoupledRheometer(SuspensionCase(**(SHORT | dict(t_end=0.01, force_update=mode))))
        run.run()
        torques.append(run.records[-1].fluid_torque)
    assert torques[1] == pytest.approx(torques[0], rel=1e-3)
    assert torques[1] != torques[0]


def test_centre_method_also_balances():
    run = CoupledRheometer(SuspensionCase(**(SHORT | dict(t_end=0.0012, void_fraction="centre"))))
    run.run()
    assert max(r.momentum_imbalance for r in run.records) < 1e-12


def test_the_slip_a_held_drag_amplifies_is_the_product_of_its_factors():
    """|1 - β Δt/m| per step, never below 1: β Δt/m = 3 reaches the limit in 4 steps (2⁴ = 16 > 10, 2³ = 8 not);
    2.02 for a hundred steps stays below it (1.02¹⁰⁰ = 7.2); a damped step cancels growth down to 1."""
    from primer.coupling import forces as fp
    g = np.ones(3)
    for step in range(100):
        g = fp.held_drag_growth(g, np.array([3.0, 2.02, 0.5]))
        if step == 2:
            assert g[0] == pytest.approx(8.0) and g[0] < fp.SLIP_GROWTH_LIMIT
        if step == 3:
            assert g[0] == pytest.approx(16.0) and g[0] > fp.SLIP_GROWTH_LIMIT
    assert g[1] == pytest.approx(1.02**100) and g[1] < fp.SLIP_GROWTH_LIMIT and g[2] == 1.0
    assert fp.held_drag_growth(np.array([5.0]), np.array([1.5]))[0] == pytest.approx(2.5)
    assert fp.held_drag_growth(np.array([1.2]), np.array([1.9]))[0] == pytest.approx(1.08)


def test_a_held_drag_that_amplifies_the_slip_stops_the_run_within_steps_and_says_why():
    """The centre void fraction on M3 (cells smaller than a particle) crowds cells to the clip ε = 0.3, where
    the drag relaxation time m/β is below half the coupling interval (the atlas's M3_centre case): the run
    stops within a few coupling steps and names the cause; with the drag re-evaluated every DEM step it runs;
    and the kernel void fraction on M1 (β Δt/m < 0.5) never amplifies a slip."""
    from primer.coupling import forces as fp
    from primer.coupling.rheometer import HeldDragError
    case = SuspensionCase(**(SHORT | dict(phi=0.1, sector=8, mesh="M3", void_fraction="centre", t_end=0.004)))
    run = CoupledRheometer(case)
    with pytest.raises(HeldDragError, match=r"held drag is unstable at t = .* s: it has amplified the slip of "
                                            r"particle \d+ \d+(\.\d+)?-fold \(β Δt/m = \d+\.\d+ > 2 now, void fraction "
                                            r"0\.[0-9]+.*force_update = 'every_step', or cfd_dt <"):
        run.run()
    assert 1 <= len(run.records) <= 5
    every = CoupledRheometer(case.replace(force_update="every_step", t_end=0.0008))
    every.run()
    assert len(every.records) == 2
    default = CoupledRheometer(SuspensionCase(**(SHORT | dict(sector=8, t_end=0.0008))))
    default.run()
    ex = default.exchange
    assert fp.held_drag_ratio(ex["beta"], default.state.mass, default.case.cfd_dt).max() < 0.5
    assert np.all(default.slip_growth == 1.0)


def test_checkpoint_restart_is_bit_identical(tmp_path):
    case = SuspensionCase(**(SHORT | dict(t_end=0.0024)))
    ref = CoupledRheometer(case)
    ref.run(t_end=0.0012)
    ref.save(tmp_path / "cp.npz")
    ref.run()
    again = CoupledRheometer.restart(tmp_path / "cp.npz")
    again.run()
    assert again.time == pytest.approx(ref.time)
    np.testing.assert_array_equal(again.x, ref.x)
    np.testing.assert_array_equal(again.state.pos, ref.state.pos)
    assert [r.total_torque for r in again.records] == [r.total_torque for r in ref.records]


def test_a_restart_with_changed_fields_keeps_the_state_and_takes_the_new_case(tmp_path):
    """restart(path, youngs_modulus=...) continues the stored fluid, particles, time and records with the new
    stiffness (its own DEM step); the same change made from the start of a run is the same case. Fields that
    set the mesh or the particles are refused by name."""
    case = SuspensionCase(**(SHORT | dict(t_end=0.0024)))
    ref = CoupledRheometer(case)
    ref.run(t_end=0.0012)
    ref.save(tmp_path / "cp.npz")
    stiff = CoupledRheometer.restart(tmp_path / "cp.npz", youngs_modulus=1e7, t_end=0.002)
    assert stiff.case == case.replace(youngs_modulus=1e7, t_end=0.002)
    assert stiff.sim.dt == case.replace(youngs_modulus=1e7).dem_time_step < case.dem_time_step
    assert stiff.material.youngs_modulus == 1e7
    np.testing.assert_array_equal(stiff.x, ref.x)
    np.testing.assert_array_equal(stiff.state.pos, ref.state.pos)
    assert stiff.time == ref.time and len(stiff.records) == len(ref.records)
    stiff.run()
    assert stiff.time == pytest.approx(0.002) and np.isfinite(stiff.records[-1].total_torque)
    with pytest.raises(ValueError, match="phi cannot change"):
        CoupledRheometer.restart(tmp_path / "cp.npz", phi=0.2)
    with pytest.raises(ValueError, match="youngs_modulus"):
        CoupledRheometer.restart(tmp_path / "cp.npz", youngs_modulus=-1.0)


def test_interrupted_run_to_steady_state_leaves_a_checkpoint_that_continues(tmp_path, monkeypatch):
    """Ctrl-C during run_to_steady_state: the KeyboardInterrupt reaches the caller after the checkpoint
    named by case_file is written; restarting from it ends where the uninterrupted run ends."""
    from primer.coupling import rheometer
    case = SuspensionCase(**(SHORT | dict(t_end=0.0024)))
    ref = CoupledRheometer(case)
    ref.run(until=lambda s: len(s.records) == 3)
    ref.save(tmp_path / "ref.npz")         # a save drops the fluid's LU factors: both runs do it once
    ref.run()
    real_step, calls = CoupledRheometer.step, []

    def step(self):
        calls.append(1)
        if len(calls) == 4:
            raise KeyboardInterrupt
        return real_step(self)
    monkeypatch.setattr(CoupledRheometer, "step", step)
    with pytest.raises(KeyboardInterrupt):
        rheometer.run_to_steady_state(case, tmp_path)
    monkeypatch.setattr(CoupledRheometer, "step", real_step)
    again = CoupledRheometer.restart(rheometer.case_file(case, tmp_path, "checkpoint", ".npz"))
    assert len(again.records) == 3
    again.run()
    np.testing.assert_array_equal(again.state.pos, ref.state.pos)
    assert [r.total_torque for r in again.records] == [r.total_torque for r in ref.records]


def test_run_until_stops_after_the_step_that_satisfies_it():
    run = CoupledRheometer(SuspensionCase(**(SHORT | dict(t_end=0.0024))))
    run.run(until=lambda s: len(s.records) == 2)
    assert len(run.records) == 2


def test_dem_thread_count_does_not_change_the_run():
    """dem_threads = 2 steps the same DEM as 1 (fixed-block force sums): the same records to the bit."""
    import numba
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("numba has one thread here")
    runs = []
    for threads in (1, 2):
        run = CoupledRheometer(SuspensionCase(**(SHORT | dict(t_end=0.0012, dem_threads=threads))))
        run.run()
        runs.append(run)
    np.testing.assert_array_equal(runs[0].state.pos, runs[1].state.pos)
    assert [r.total_torque for r in runs[0].records] == [r.total_torque for r in runs[1].records]


def test_case_from_toml(tmp_path):
    p = tmp_path / "case.toml"
    p.write_text('phi = 0.3\nshear_rate = 50.0\ndrag = "stokes"\n')
    case = SuspensionCase.from_toml(p)
    assert (case.phi, case.shear_rate, case.drag) == (0.3, 50.0, "stokes")
    p.write_text("phi = 0.3\nviscosty = 1.0\n")
    with pytest.raises(ValueError, match="viscosty"):
        SuspensionCase.from_toml(p)
    p.write_text('phi = "a"\n')
    with pytest.raises(ValueError, match="phi = 'a' is not allowed"):
        SuspensionCase.from_toml(p)
    p.write_text("phi = 0\nshear_rate = 50\n")             # TOML integers where floats are expected
    assert SuspensionCase.from_toml(p).shear_rate == 50.0


def test_fluid_vtk(held, tmp_path):
    path = held.write_fluid_vtk(tmp_path / "fluid.vtk")
    text = path.read_text().splitlines()
    nv = held.d.mesh.p.shape[1]
    assert text[0].startswith("# vtk DataFile") and f"POINTS {nv} double" in text
    assert f"POINT_DATA {nv}" in text and "VECTORS velocity_r_theta_z double" in text


def test_power_law_fluid_at_phi_zero_matches_single_phase():
    """A generalised-Newtonian suspending fluid (the paper's future work): at φ = 0 the coupled
    steady state is the single-phase Navier–Stokes solution of the same power law."""
    from primer import ParallelPlate, fem
    from primer.rheology import PowerLaw
    # the rim viscosity k γ̇^(n-1) = 0.16 mPa s makes the viscous time H²ρ/η ≈ 1.6 s: take 20 backward-Euler
    # steps of 1 s (each damps the start-up transient by ≈ 7×)
    case = SuspensionCase(phi=0.0, viscosity=1e-3, flow_index=0.6, cfd_dt=1.0, dem_dt=1.0, t_end=20.0)
    run = CoupledRheometer(case)
    run.run()
    ns = fem.solve_navier_stokes(ParallelPlate(), PowerLaw(1e-3, 0.6), 100.0, density=1000.0, mesh="M1")
    assert run.records[-1].fluid_torque == pytest.approx(ns.torque, rel=1e-8)
    with pytest.raises(ValueError, match="flow_index"):
        SuspensionCase(flow_index=0.0)


@pytest.mark.parametrize("force_update", [
    "held", pytest.param("every_step", marks=pytest.mark.skipif(os.environ.get("PRIMER_SLOW") != "1",
                                                                 reason="slow: set PRIMER_SLOW=1"))])
def test_sector_equals_its_k_fold_symmetric_full_disk(force_update):
    """A sector of 2π/4 and the full disk made of its four rotated copies are the same coupled problem:
    the fluid is axisymmetric, so the ring averages of the four copies are four times one copy's
    (void fraction, drag operator, reactions), and the DEM images across the cut are the copies
    (tests/test_dem_sector.py). Torques and void fractions agree to round-off over 40 coupling steps.

    Tolerance 1e-7 relative: the two runs sum in different orders, and the packing leaves pairs
    touching at zero overlap, whose tangential force switches on with the sign of an ulp; that grows
    to at most 4e-9 here (measured over 60 steps). A missing multiplicity anywhere (ε, the drag
    operator, the contact torque) or a wrong image across the cut changes the torque at 1e-3 or more."""
    import dataclasses

    from primer import dem
    from primer.dem.walls import sector_rotations

    k = 4
    fields = dict(phi=0.30, shear_rate=400.0, plate_radius=1.5e-3, viscosity=5e-3, cfd_dt=1e-4,
                  force_update=force_update)
    sector = SuspensionCase(**fields, sector=k)
    pk = dem.pack_gap(sector.phi, sector.plate_radius, sector.gap, sector.particle_radius, seed=0, sector=k)
    copies = []
    for c, s in sector_rotations(k):
        p = pk.pos.copy()
        p[:, 0], p[:, 1] = c * pk.pos[:, 0] - s * pk.pos[:, 1], s * pk.pos[:, 0] + c * pk.pos[:, 1]
        copies.append(p)
    a = CoupledRheometer(sector, packing=pk)
    b = CoupledRheometer(SuspensionCase(**fields), packing=dataclasses.replace(pk, pos=np.concatenate(copies)))
    assert b.n == k * a.n
    worst = 0.0
    for _ in range(40):
        ra, rb = a.step(), b.step()
        for name in ("fluid_torque", "contact_torque", "total_torque"):
            worst = max(worst, abs(getattr(ra, name) - getattr(rb, name)) / abs(rb.total_torque))
    assert abs(a.records[-1].contact_torque) > 1e-3 * a.records[-1].total_torque     # contacts carry torque
    assert worst < 1e-7
    assert np.abs(a.fluid.eps - b.fluid.eps).max() < 1e-9


def test_motor_torque_is_the_plate_reaction_plus_contacts():
    """CouplingRecord.motor_torque is the reaction of the discrete fluid equations at the top plate (what
    the power budget's motor term uses, primer.coupling.budgets.plate_reaction_torque) plus the contact
    torque, to round-off. At φ = 0 it differs from Eq 7's stress integral only by the discretisation
    (two functionals of one M1 solution: 1.1 % measured on this small plate, asserted < 2 %); with
    particles at the plates it is lower, because the fluid carries ε τ there, ε < 1 (measured 14 % at
    φ = 0.30 after 30 ms)."""
    from primer.coupling.budgets import plate_reaction_torque

    fields = dict(shear_rate=400.0, plate_radius=1.5e-3, viscosity=5e-3, cfd_dt=1e-4)
    ratio = {}
    for phi in (0.0, 0.30):
        sim = CoupledRheometer(SuspensionCase(phi=phi, **fields))
        for _ in range(40):
            rec = sim.step()
        assert rec.motor_torque == pytest.approx(plate_reaction_torque(sim) + rec.contact_torque, rel=1e-9, abs=0)
        ratio[phi] = rec.motor_fluid_torque / rec.fluid_torque
    assert abs(ratio[0.0] - 1) < 0.02
    assert ratio[0.30] < ratio[0.0] - 0.05


def test_dem_threads_change_the_speed_not_the_answer():
    """dem_threads = 2 runs the DEM on two threads even for a small system (the DEM's own default keeps
    fewer than 4,096 particles on one), and the trajectory is the same bit for bit (the pair pass sums in
    fixed chunks, whatever the thread count)."""
    import numba
    runs = {}
    for threads in (1, 2):
        run = CoupledRheometer(SuspensionCase(**(SHORT | dict(t_end=0.002, sector=8, dem_threads=threads))))
        run.run()
        runs[threads] = run
    assert runs[2].sim.min_parallel_n == 0 and runs[1].sim.min_parallel_n > runs[1].n
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("numba has one thread here")
    for name in ("pos", "vel", "omg"):
        assert np.array_equal(getattr(runs[1].state, name), getattr(runs[2].state, name)), name
    assert [r.total_torque for r in runs[1].records] == [r.total_torque for r in runs[2].records]


def test_a_dem_run_that_stops_leaves_its_checkpoint_in_the_output_folder(tmp_path, monkeypatch):
    """A DEM failure inside a coupled run writes its checkpoint into the run's ``out`` folder, named by the
    case — not into the working folder (where a diagnostic run once left one inside the repository)."""
    from primer.coupling.rheometer import run_to_steady_state
    from primer.dem import SimulationError
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    monkeypatch.chdir(cwd)
    case = SuspensionCase(**(SHORT | dict(sector=8, t_end=0.0008)))
    sim = CoupledRheometer(case)
    sim.state.pos[0, 2] = case.gap - 0.5 * case.particle_radius     # half a radius into the top plate
    with pytest.raises(SimulationError) as exc:
        run_to_steady_state(case, out=tmp_path, sim=sim)
    assert "overlap" in exc.value.cause
    assert exc.value.checkpoint.parent == tmp_path and exc.value.checkpoint.exists()
    assert exc.value.checkpoint.name.startswith("dem-failure_phi0.10_rate100-step")
    assert not list(cwd.iterdir())


def test_the_radial_moment_is_recorded_and_summarised(held):
    """<r²>/R² of the centres after each step: 1/2 within 2 % for particles spread over the disk (the seeded
    packing, whose centres keep a radius from the rim), and the summary's start, window mean and trend per
    strain unit read those records."""
    from primer.coupling.rheometer import SteadyState, _summary
    radial = np.array([r.radial_moment for r in held.records])
    assert np.all(np.abs(radial - 0.5) < 0.01)
    steady = SteadyState(lambda t, s: s.records[-1].total_torque, min_time=0.0)
    res = _summary(held.case, held, steady, 0.0, 0.0)
    assert res["radial_moment_start"] == radial[0]
    window = np.array([r.time for r in held.records]) > 0.5 * held.time
    assert res["radial_moment"] == pytest.approx(radial[window].mean(), rel=1e-12)
    # the trend is the window's least-squares slope against the rim strain γ̇_R t
    t = np.array([r.time for r in held.records])[window]
    slope = np.polyfit(held.case.shear_rate * t, radial[window], 1)[0]
    assert res["radial_moment_trend_per_strain"] == pytest.approx(slope, rel=1e-9)
