"""The coupled model's budgets (primer.coupling.budgets): the discrete identities they rest on, the
angular-momentum flux across the gap on a steady case, and the power budget (fluid side against the
time-step error, the exchange terms, the particles' contact dissipation as a residual)."""
import math
import os

import numpy as np
import pytest

from primer.coupling import budgets as B
from primer.coupling.rheometer import CoupledRheometer, SuspensionCase

slow = pytest.mark.skipif(os.environ.get("PRIMER_SLOW") != "1", reason="slow: set PRIMER_SLOW=1")

SMALL = dict(phi=0.10, shear_rate=400.0, plate_radius=3e-3, viscosity=1e-2, cfd_dt=1e-4, t_end=1.0)
T_SETTLE, T_END = 0.03, 0.07   # [s]: 12 strain units and 1.2 diffusion times of settling, then 400 steps


def _steady(**kw):
    """The small case of tests/test_steady_state.py (R = 3 mm, ~340 particles, γ̇_R = 400/s), run past
    its start (particles and fluid start on Eq 6, so the transient is short), then both budgets
    tracked over 16 strain units."""
    sim = CoupledRheometer(SuspensionCase(**(SMALL | kw)))
    sim.run(t_end=T_SETTLE)
    flux, power = B.AngularMomentumFlux(), B.PowerBudget()
    sim.run(t_end=T_END, trackers=(flux, power))
    return sim, flux, power


@pytest.fixture(scope="module")
def steady():
    return _steady()


def test_ramps_and_layers():
    from primer.fem.mesh import rheometer_mesh
    from primer.geometry import ParallelPlate
    edges = B.layer_edges(rheometer_mesh(ParallelPlate(3e-3, 5e-4), "M1"))
    assert np.allclose(edges, np.linspace(0, 5e-4, 5))
    chi, dchi = B.ramps(np.array([0.0, 1.875e-4, 5e-4]), edges)
    assert np.allclose(chi[:, 1], [1.0, 0.5, 0.0, 0.0])        # z = 1.5 layers: above bin 0, half through bin 1
    assert np.allclose(dchi[:, 1], [0.0, 1 / 1.25e-4, 0.0, 0.0])
    assert np.allclose(chi[:, 2], 1.0) and np.allclose(chi[:, 0], 0.0)


def test_the_plate_weighting_is_the_torques_and_exact_for_p1():
    """∫ r³ f dr / ∫ r³ dr on the plate: 1 for f = 1, 4/5 for f = r/R (both exact for P1 fields, to round-off),
    and the two plates apart; the kernel's solid on the plates of a real packing lies between 0 and φ."""
    from primer.fem.mesh import rheometer_mesh
    from primer.geometry import ParallelPlate
    mesh = rheometer_mesh(ParallelPlate(3e-3, 5e-4), "M1")
    r, z = mesh.p
    assert B.plate_weighted_mean(mesh, np.ones_like(r)) == pytest.approx(1.0, rel=1e-13)
    assert B.plate_weighted_mean(mesh, r / r.max()) == pytest.approx(0.8, rel=1e-13)
    assert B.plate_weighted_mean(mesh, z / z.max(), "top") == pytest.approx(1.0, rel=1e-13)
    assert B.plate_weighted_mean(mesh, z / z.max(), "bottom") == pytest.approx(0.0, abs=1e-15)
    with pytest.raises(ValueError, match="plate = 'side' is not allowed"):
        B.plate_weighted_mean(mesh, r, "side")
    sim = CoupledRheometer(SuspensionCase(**SMALL))
    kernel, centre = B.plate_solid_fraction(sim), B.plate_solid_fraction(
        CoupledRheometer(SuspensionCase(**(SMALL | dict(void_fraction="centre")))))
    assert 0 < centre < kernel < SMALL["phi"]
    assert B.plate_solid_fraction(CoupledRheometer(SuspensionCase(**(SMALL | dict(phi=0.0))))) == 0.0


def test_torque_identity_of_the_fluid_is_exact(steady):
    """Testing the discrete equations with r χ_b e_θ (in the P2 space) must give, per step and bin,
    fluid carriers - fluid sources = the plate's reaction torque to the Newton tolerance (1e-10 of a
    residual): it would fail with a wrong ramp, sign, ε weighting or drag spreading."""
    sim, flux, _ = steady
    ident = flux.series("identity")
    plate = flux.series("plate_fluid")
    assert np.abs(ident).max() <= 1e-9 * np.abs(plate).max()


CLOSURE = B.PER_STEP_CLOSURE    # per coupling step and bin, as a share of the plate torque (its docstring says why)


def test_angular_momentum_flux_is_flat(steady):
    """At every sampled step the torque transmitted across every bin (carriers - sources) equals the plate
    torque to CLOSURE: the budget closes per step, not only on average. The fluid's viscous flux alone is
    *not* flat: it differs from the plate torque by more than 5 of its standard errors in some bin, because
    the drag hands torque to the particles, whose contacts and kinetic flux carry it."""
    sim, flux, _ = steady
    res = flux.result()
    T = res["plate_total"]["mean"]
    dev = flux.series("transmitted") - flux.series("plate_total")[:, None]
    assert np.abs(dev).max() <= CLOSURE * abs(T)
    # the plate's contact torque is the record's (both the step average over the DEM steps)
    record = {r.time: r.contact_torque for r in sim.records}
    assert np.allclose(flux.series("plate_contact"), [record[t] for t in flux.times], rtol=1e-12, atol=0)
    assert np.count_nonzero(flux.series("plate_contact"))
    fv, fv_err = res["fluid_viscous_deviation"]["mean"], res["fluid_viscous_deviation"]["error"]
    assert np.max(np.abs(fv) / fv_err) > 5
    # the particle carriers do carry load in the interior bins
    assert np.all(res["contact"]["mean"][1:-1] > 3 * res["contact"]["error"][1:-1])
    # without the particle storage (the particles still migrate slowly) the budget would not close
    nostore = B._batch(flux.series("transmitted") + flux.series("particle_storage")
                       - flux.series("plate_total")[:, None], 10)
    assert np.max(np.abs(nostore["mean"]) / nostore["error"]) > 3


def test_the_kernels_axis_torques_are_the_states_and_sum_to_the_change_of_angular_momentum():
    """The DEM keeping its axis torques (pairs, bottom, top, rim) against a copy that does not: the motion is
    bit-identical. One step: the kernel's sums equal the state's reading (Simulation.axis_torques) to
    round-off, and with the held force's torque (linear over a step) they are each particle's change of angular
    momentum ℓ = m (x × v)_z + I ω_z to round-off (velocity Verlet's trapezoid). Fifty steps: the same with
    the held force at the path's midpoint, whose error is the chord's, (Ω n Δt)²/8 of that force's torque
    (bound: twice that), in one call or five."""
    import copy
    sim = CoupledRheometer(SuspensionCase(**SMALL))
    sim.run(t_end=0.01)
    dem, other = sim.sim, copy.deepcopy(sim.sim)
    dem.keep_axis_torques(True)
    other.keep_axis_torques(False)
    s = dem.state
    ell = lambda: B.axial_angular_momenta(s)
    for n, calls in ((1, 1), (50, 1), (50, 5)):
        ell0, x0 = ell(), s.pos.copy()
        dem.begin_axis_average()
        for _ in range(calls):                     # an average spans calls (a coupling step stepped one by one)
            dem.step(n // calls, external_force=sim.forces)
            other.step(n // calls, external_force=sim.forces)
        assert np.array_equal(s.pos, other.state.pos) and np.array_equal(s.vel, other.state.vel)
        assert np.array_equal(s.omg, other.state.omg)
        read = dem.axis_torques()
        if n == 1:
            assert np.abs(dem.axis_torque - read).max() <= 1e-13 * np.abs(read).max()
            assert all(np.count_nonzero(read[:, k]) for k in (0, 1, 2))     # pairs, bottom and top in contact
        impulse = n * dem.dt * dem.mean_axis_torques().sum(axis=1)
        held = n * dem.dt * B._cross_z(0.5 * (x0 + s.pos), s.ext_force)
        miss = np.abs(ell() - ell0 - impulse - held).max()
        if n == 1:
            assert miss <= 1e-12 * (np.abs(impulse).max() + np.abs(held).max())
        else:
            assert miss <= 2 * (sim.omega * n * dem.dt) ** 2 / 8 * np.abs(held).max()


def test_carrier_split_is_the_bin_mean_of_each_medium_over_the_plate_torque(steady):
    """carrier_split on the steady case: each medium's share is the gap-averaged sum of its carriers over the
    window's mean plate torque (recomputed here from the raw samples), the shares and the sources add up to one
    up to the closure, the window selects by time, and too short a window is refused."""
    sim, flux, _ = steady
    t = np.array(flux.times)
    t_from = float(np.median(t))
    split = B.carrier_split(flux, t_from)
    keep = t > t_from
    plate = flux.series("plate_total")[keep].mean()
    fluid = (flux.series("fluid_viscous") + flux.series("fluid_advection"))[keep].mean(axis=1).mean() / plate
    particles = sum(flux.series(k) for k in B.CARRIER_GROUPS["particles"])[keep].mean(axis=1).mean() / plate
    sources = flux.series("sources")[keep].mean(axis=1).mean() / plate
    assert split["n_samples"] == keep.sum() and split["t_from"] == t[keep][0]
    assert split["fluid"]["mean"] == pytest.approx(fluid, rel=1e-12)
    assert split["particles"]["mean"] == pytest.approx(particles, rel=1e-12)
    assert split["sources"]["mean"] == pytest.approx(sources, rel=1e-12)
    # carriers - sources = transmitted, per sample and bin; its bin mean is the plate torque up to the closure
    total = split["fluid"]["mean"] + split["particles"]["mean"] - split["sources"]["mean"]
    assert abs(total - 1.0) <= abs(split["closure"]["mean"]) + 1e-12
    assert abs(split["closure"]["mean"]) <= CLOSURE
    assert split["particles"]["mean"] > 3 * split["particles"]["error"] > 0     # the particles carry torque
    with pytest.raises(ValueError, match="cannot make 10 batches"):
        B.carrier_split(flux, t_from, t[keep][5])


def test_a_sweep_case_carries_its_split_or_says_why_not(tmp_path):
    """run_one(carriers=True): a model the budgets do not book says why, by name; a run too short for the
    batches says so; a pure fluid has no split."""
    from primer.sweep import run_one
    short = dict(phi=0.1, sector=32, t_end=1.2e-3)
    one = run_one(SuspensionCase(**short, momentum_set="I").as_dict(), verify=False, carriers=True)
    assert one["result"]["carriers"]["not_booked"].startswith("momentum_set = 'I' is not in the budgets")
    two = run_one(SuspensionCase(**short).as_dict(), verify=False, carriers=True)
    assert "cannot make 10 batches" in two["result"]["carriers"]["not_booked"]
    fluid = run_one(SuspensionCase(**(short | dict(phi=0.0))).as_dict(), verify=False, carriers=True)
    assert "carriers" not in fluid["result"]
    assert "carriers" not in run_one(SuspensionCase(**short).as_dict(), verify=False)["result"]


def test_particle_side_alone_balances(steady):
    """The particle carriers must equal the plate contact torque plus the torque the fluid and the rim
    give the particles above each bin, minus their storage: a test of the DEM-side
    carriers independent of the fluid identity, per step to CLOSURE of the plate torque."""
    sim, flux, _ = steady
    T = abs(flux.series("plate_total").mean())
    p = sum(flux.series(k) for k in ("contact", "wall_contact", "lubrication", "kinetic"))
    src = (flux.series("fluid_on_particles") + flux.series("rim") + flux.series("particle_storage")
           + flux.series("plate_contact")[:, None])
    assert np.abs(p - src).max() <= CLOSURE * T
    # and it would have said otherwise without the kinetic flux or the wall contacts
    for term in ("wall_contact", "kinetic"):
        assert np.abs(p - flux.series(term) - src).max() > 1e3 * CLOSURE * T


def test_end_of_step_samples_miss_where_heavy_particles_rest_on_the_plate():
    """Without the step averages (torque_profile without a step's start: the DEM terms at the coupling step's
    end), heavy particles resting on the bottom plate (no buoyancy) leave the bottom layer's budget open by
    more than 3 standard errors, while the step averages close it to CLOSURE: the particles' response to the
    held force's jumps is locked to the coupling step, so one phase of it is a biased sample."""
    sim = CoupledRheometer(SuspensionCase(**(SMALL | dict(buoyancy=False))))
    sim.run(t_end=T_SETTLE)
    flux = B.AngularMomentumFlux()
    ends = []

    def at_the_end(t, rheo):
        profile = B.torque_profile(rheo)
        ends.append(profile["transmitted"][0] - profile["plate_total"])

    sim.run(t_end=T_END, trackers=(flux, at_the_end))
    T = abs(flux.series("plate_total").mean())
    exact = flux.series("transmitted")[:, 0] - flux.series("plate_total")
    assert np.abs(exact).max() <= CLOSURE * T
    end = B._batch(np.array(ends[-len(exact):]), 10)
    assert abs(end["mean"]) > 3 * end["error"]


def test_torque_profile_plot(steady, tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    ax = B.plot_torque_profile(steady[1].result())
    ax.figure.savefig(tmp_path / "profile.png")
    ax = B.plot_power_budget(steady[2].result())
    ax.figure.savefig(tmp_path / "power.png")
    assert (tmp_path / "profile.png").stat().st_size > 0


def test_power_identities(steady):
    """Per step: the fluid's equations tested with its own velocity close to the Newton tolerance; the
    fluid's drag power from the implicit operator equals Σ β (ũ - v)·ũ from the particle side (the
    kernel's adjoint and the multiplicity right); fluid_closure = N + the kinetic-flux error."""
    _, _, power = steady
    motor = np.abs(power.series("motor_fluid")).max()
    assert np.abs(power.series("identity")).max() <= 1e-9 * motor
    dp, check = power.series("drag_power_fluid"), power.series("drag_power_check")
    assert np.allclose(dp, check, rtol=1e-9, atol=1e-12 * motor)
    assert np.allclose(power.series("fluid_closure"), power.series("backward_euler_dissipation")
                       + power.series("kinetic_flux_error"), rtol=0, atol=1e-9 * motor)


def test_power_budget_on_the_steady_case(steady):
    """Steady window: the fluid side closes in the solver's form (viscous power ∫ τ:∇(εu)) to < 1e-4 of
    the motor power (what is left is backward Euler's N and the discrete continuity error, both
    measured), but not without the ε-gradient work (the budget with ∫ ε τ:∇u alone misses it by more
    than 10× that). The exchange loses energy (drag dissipation > 0), and the contact dissipation, a
    residual, is positive beyond 3 of its standard errors."""
    _, _, power = steady
    r = power.result()
    motor = r["motor_fluid"]["mean"]
    assert abs(r["fluid_closure"]["mean"]) < 1e-4 * motor
    assert abs(r["fluid_closure_eps_tau"]["mean"]) > 10 * 1e-4 * motor
    assert r["drag_dissipation"]["mean"] > 3 * r["drag_dissipation"]["error"] > 0
    assert r["contact_dissipation_residual"]["mean"] > 3 * r["contact_dissipation_residual"]["error"]
    # every watt is somewhere: motor = dissipations + storage + model works, by construction of the residual
    total = (r["viscous_power"]["mean"] + r["pressure_work"]["mean"] + r["drag_dissipation"]["mean"]
             + r["contact_dissipation_residual"]["mean"] + r["fluid_ke_rate"]["mean"] + r["particle_ke_rate"]["mean"]
             + r["elastic_energy_rate"]["mean"] + r["fluid_closure"]["mean"] - r["pressure_viscous_work"]["mean"]
             - r["buoyancy_work"]["mean"] - r["gravity_work"]["mean"] + r["lubrication_dissipation"]["mean"]
             + r["lubrication_power"]["mean"])
    assert total == pytest.approx(r["motor_total"]["mean"], rel=1e-9)


def test_power_budget_with_the_force_history(steady):
    """The steady case with ``tangential = "history_force"`` (the elastic-force history, its spring energy
    |s|²/(2 k_t)): the budgets run, the fluid side closes as with the default (< 1e-4 of the motor power),
    and the contact dissipation, a residual, is positive beyond 3 of its standard errors and within 2
    combined standard errors of the displacement history's: the same spring, the same dissipation (the runs
    start alike, so they are correlated and this is a consistency check, not two samples)."""
    _, _, default = steady
    _, _, power = _steady(tangential="history_force")
    r, d = power.result(), default.result()
    assert abs(r["fluid_closure"]["mean"]) < 1e-4 * r["motor_fluid"]["mean"]
    c, cd = r["contact_dissipation_residual"], d["contact_dissipation_residual"]
    assert c["mean"] > 3 * c["error"]
    assert abs(c["mean"] - cd["mean"]) <= 2 * math.hypot(c["error"], cd["error"])


def _spin_up(dt, t_end=4e-3):
    """Particle-free fluid started from u_θ = rΩ (z/H)² (smooth, matching the plates; it relaxes to
    Eq 6 by diffusion): time integrals [J] of the motor power and of the fluid closure."""
    case = SuspensionCase(**(SMALL | dict(phi=0.0, cfd_dt=dt)))
    sim = CoupledRheometer(case)
    d = sim.d
    x = np.zeros(d.basis.N)
    th = d.theta_dofs
    x[th] = sim.omega * d.r[th] * (d.basis.doflocs[1, th] / case.gap) ** 2
    sim.x = x
    power = B.PowerBudget()
    sim.run(t_end=t_end, trackers=(power,))
    return {k: power.series(k).sum() * dt for k in ("motor_fluid", "fluid_closure", "backward_euler_dissipation",
                                                    "kinetic_flux_error")}


def test_fluid_energy_closure_is_first_order_in_dt():
    """A transient (spin-up from a smooth state, 4 ms = 0.16 diffusion times): the energy the motor put
    in minus what the viscous dissipation and the kinetic energy account for is backward Euler's
    numerical dissipation N Δt = Σ ρ ε |Δu|²/2, first order: it must halve (ratio 2 ± 0.2) when Δt
    halves, and be < 0.3 % of the energy put in at Δt = 0.1 ms (N ≈ Δt/2 ∫∫ ρ|∂u/∂t|²); the spatial
    remainder (C, from the discrete continuity) does not depend on Δt and is < 1e-5 of it."""
    a, b = _spin_up(2e-4), _spin_up(1e-4)
    assert a["fluid_closure"] / b["fluid_closure"] == pytest.approx(2.0, abs=0.2)
    assert 0 < b["fluid_closure"] < 3e-3 * b["motor_fluid"]
    assert abs(b["kinetic_flux_error"]) < 1e-5 * b["motor_fluid"]


def test_budgets_need_held_forces():
    sim = CoupledRheometer(SuspensionCase(**(SMALL | dict(force_update="every_step", cfd_dt=1e-4))))
    with pytest.raises(NotImplementedError, match="held"):
        sim.run(t_end=1e-4, trackers=(B.PowerBudget(),))


@slow
def test_budgets_with_lubrication():
    """With the squeeze lubrication (cut-off raised to 0.5 a to make it act): the flux stays flat with
    the lubrication carrier in it (its term is the step end's, so the closure is statistical: 3 standard
    errors), the lubrication dissipation is positive, and the power budget's fluid side closes as without."""
    sim, flux, power = _steady(lubrication=True, lubrication_cutoff=0.5)
    res = flux.result()
    assert np.all(np.abs(res["deviation"]["mean"]) <= 3 * res["deviation"]["error"] + CLOSURE * abs(res["plate_total"]["mean"]))
    assert np.any(res["lubrication"]["mean"] > 3 * res["lubrication"]["error"])
    r = power.result()
    assert r["lubrication_dissipation"]["mean"] > 3 * r["lubrication_dissipation"]["error"]
    assert np.allclose(power.series("lubrication_dissipation"), -power.series("lubrication_power"), rtol=1e-9)
    assert abs(r["fluid_closure"]["mean"]) < 1e-4 * r["motor_fluid"]["mean"]
    assert r["contact_dissipation_residual"]["mean"] > 0


@slow
def test_budgets_in_a_sector():
    """A sector of 2π/8 (each particle stands for 8, the particle sums carry the multiplicity): the
    profile closes per step to CLOSURE and the fluid side of the power budget closes."""
    sim, flux, power = _steady(sector=8)
    res = flux.result()
    dev = flux.series("transmitted") - flux.series("plate_total")[:, None]
    assert np.abs(dev).max() <= CLOSURE * abs(res["plate_total"]["mean"])
    assert abs(power.result()["fluid_closure"]["mean"]) < 1e-4 * power.result()["motor_fluid"]["mean"]
