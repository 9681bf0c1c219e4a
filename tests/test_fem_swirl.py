"""Swirl (torsional) solver: exactness, convergence, torque balance, Newton, transient, bad input."""
import numpy as np
import pytest

from primer import ParallelPlate, analytic, fem
from primer.convergence import observed_order
from primer.rheology import Carreau, Newtonian, PowerLaw

PLATE = ParallelPlate(radius=15e-3, gap=0.5e-3)


def test_newtonian_p2_exact_on_m1():
    """Eq 6 lies in P2 (r·z is quadratic), so only round-off separates the torque from Eq 8."""
    r = fem.solve_swirl(PLATE, Newtonian(1e-3), shear_rate=100.0, mesh="M1", order=2)
    exact = analytic.torque_newtonian(r.omega, 1e-3, PLATE.radius, PLATE.gap)
    for T in (r.torque, r.torque_reaction, r.torque_bottom, r.torque_bottom_reaction):
        assert abs(T / exact - 1) <= 1e-10
    rr, zz = np.meshgrid(np.linspace(0, PLATE.radius, 7), np.linspace(0, PLATE.gap, 5))
    np.testing.assert_allclose(r.velocity(rr, zz), analytic.velocity_torsional(rr, zz, r.omega, PLATE.gap),
                               atol=1e-13 * PLATE.radius * r.omega)


def test_p1_converges_at_order_two_by_reaction_and_one_by_surface_integral():
    """P1: the consistent (residual) torque converges at order 2; the surface integral of the
    piecewise-constant gradient only at order 1 (the lesson explains why). ±0.1 around theory."""
    hs, e_reaction, e_surface = [], [], []
    for k in range(4):
        r = fem.solve_swirl(PLATE, Newtonian(1e-3), 100.0, mesh=(15 * 2**k, 4 * 2**k), order=1)
        exact = analytic.torque_newtonian(r.omega, 1e-3, PLATE.radius, PLATE.gap)
        hs.append(fem.cell_size(r.discretisation.mesh))
        e_reaction.append(r.torque_reaction / exact - 1)
        e_surface.append(r.torque / exact - 1)
    assert observed_order(hs, e_reaction) == pytest.approx(2.0, abs=0.1)
    assert observed_order(hs, e_surface) == pytest.approx(1.0, abs=0.1)


@pytest.mark.parametrize("n", [0.3, 0.6, 0.9])
@pytest.mark.parametrize("rate", [1.0, 10.0, 100.0])
def test_power_law_p2_m1_within_1e6_of_eq9(n, rate):
    law = PowerLaw(1e-3, n)
    r = fem.solve_swirl(PLATE, law, rate, mesh="M1", order=2)
    exact = analytic.torque_power_law(r.omega, 1e-3, n, PLATE.radius, PLATE.gap)
    # the regularisation moves the exact torque by at most this (≈1e-10 at γ̇_R = 1); the rest is quadrature
    assert law.torque_bias_bound(rate) < 1e-9
    assert abs(r.torque / exact - 1) <= 1e-6
    assert abs(r.torque_reaction / exact - 1) <= 1e-6
    assert abs(r.torque_bottom / r.torque - 1) <= 1e-6       # torque balance with a traction-free rim


@pytest.mark.parametrize("n", [0.2, 0.3, 0.5, 0.8, 1.0])
def test_newton_converges_fast_from_the_boundary_lifting(n):
    r = fem.solve_swirl(PLATE, PowerLaw(1e-3, n), 100.0, mesh="M2", order=2, rim="wall", tol=1e-10,
                        initial="lifting")
    assert r.iterations <= 20
    assert r.history[-1][0] <= 1e-10
    # wall rim: the top torque is shared by the bottom plate and the rim cylinder; a rigid rotation
    # has no strain, so the discrete reaction torques balance to round-off
    assert r.torque_reaction == pytest.approx(r.torque_bottom_reaction + r.torque_rim, rel=1e-10)


def test_rim_conditions_differ_as_the_lesson_says():
    exact = analytic.torque_newtonian(PLATE.angular_velocity(100.0), 1e-3, PLATE.radius, PLATE.gap)
    free = fem.solve_swirl(PLATE, Newtonian(), 100.0, mesh="M2", rim="free")
    slip = fem.solve_swirl(PLATE, Newtonian(), 100.0, mesh="M2", rim="slip")
    assert free.torque_reaction == pytest.approx(exact, rel=1e-10)
    assert free.torque_rim == 0.0
    # ∂v/∂r = 0 means τ_rθ = -ηv/R ≠ 0: the rim brakes the fluid, the top needs more torque than Eq 8
    assert slip.torque_reaction > exact * (1 + 1e-3)
    assert slip.torque_bottom_reaction < exact
    assert slip.torque_reaction == pytest.approx(slip.torque_bottom_reaction + slip.torque_rim, rel=1e-10)
    # the stationary wall: v jumps from RΩ to 0 at the top corner, the stress there is ~1/distance and
    # the top torque grows without bound (logarithmically) under refinement: no mesh-converged value
    walls = [fem.solve_swirl(PLATE, Newtonian(), 100.0, mesh=m, rim="wall").torque_reaction for m in ("M1", "M2", "M3")]
    assert walls[0] > exact * 1.3 and walls[2] > walls[1] > walls[0]
    assert (walls[2] - walls[1]) == pytest.approx(walls[1] - walls[0], rel=0.3)   # equal steps per halving: log growth


def test_gnf_carreau_matches_quadrature_of_exact_profile():
    law = Carreau(eta0=1e-2, eta_inf=1e-3, time_constant=0.05, n=0.4)
    r = fem.solve_swirl(PLATE, law, 80.0, mesh="M1", order=2)
    assert r.torque == pytest.approx(analytic.torque_gnf(r.omega, law, PLATE.radius, PLATE.gap), rel=1e-7)


def test_spin_up_matches_series_on_default_mesh():
    """Impulsive start on the default transient mesh (M3, P2, Rannacher-started CN):
    max |v - v_series| / (RΩ) ≤ 1e-4 at t = 0.1 H²ρ/η."""
    nu = 1e-3 / 1000.0
    t = 0.1 * PLATE.gap**2 / nu
    res = fem.solve_swirl_transient(PLATE, Newtonian(1e-3), 100.0, density=1000.0, t_end=t, dt=t / 100, scheme="CN")
    om = res.discretisation.plate.angular_velocity(100.0)
    rr, zz = np.meshgrid(np.linspace(0, PLATE.radius, 16), np.linspace(0, PLATE.gap, 41))
    err = np.abs(res.velocity(rr, zz) - analytic.spin_up_velocity(rr, zz, t, om, PLATE.gap, nu)).max()
    assert err / (PLATE.radius * om) <= 1e-4


@pytest.mark.parametrize("scheme, order", [("BE", 1.0), ("CN", 2.0), ("BDF2", 2.0)])
def test_time_order_on_ramped_start(scheme, order):
    """Order in time against a fine-step reference on the same mesh (ramp τ = T/4: smooth data)."""
    T = 0.1 * PLATE.gap**2 / 1e-6
    kw = dict(density=1000.0, t_end=T, mesh="M1", ramp_time=T / 4)
    ref = fem.solve_swirl_transient(PLATE, Newtonian(), 100.0, dt=T / 4096, scheme="CN", **kw)
    dts = [T / n for n in (32, 64, 128, 256)]
    errs = [np.abs(fem.solve_swirl_transient(PLATE, Newtonian(), 100.0, dt=dt, scheme=scheme, **kw).x - ref.x).max()
            for dt in dts]
    assert observed_order(dts, errs) == pytest.approx(order, abs=0.1)


def test_impulsive_cn_without_damping_is_worse():
    nu = 1e-6
    t = 0.1 * PLATE.gap**2 / nu
    kw = dict(density=1000.0, t_end=t, dt=t / 50, mesh="M2", scheme="CN")
    om = PLATE.angular_velocity(100.0)
    rr, zz = np.meshgrid(np.linspace(0, PLATE.radius, 5), np.linspace(0, PLATE.gap, 41))
    exact = analytic.spin_up_velocity(rr, zz, t, om, PLATE.gap, nu)
    damped = np.abs(fem.solve_swirl_transient(PLATE, Newtonian(), 100.0, **kw).velocity(rr, zz) - exact).max()
    plain = np.abs(fem.solve_swirl_transient(PLATE, Newtonian(), 100.0, damped_steps=0, **kw).velocity(rr, zz) - exact).max()
    assert plain > 3 * damped


@pytest.mark.parametrize("kwargs, name", [
    (dict(shear_rate=np.inf), "shear_rate"), (dict(omega=np.nan), "omega"), (dict(shear_rate=1.0, order=3), "order"),
    (dict(shear_rate=1.0, rim="open"), "rim"), (dict(shear_rate=1.0, mesh="M4"), "mesh"),
    (dict(shear_rate=1.0, mesh=(0, 4)), "mesh"),
])
def test_bad_input(kwargs, name):
    with pytest.raises(ValueError, match=name):
        fem.solve_swirl(PLATE, Newtonian(), **kwargs)


def test_mesh_that_does_not_fit_the_gap():
    m = fem.rheometer_mesh(ParallelPlate(radius=10e-3, gap=0.5e-3), "M1")
    with pytest.raises(ValueError, match="gap"):
        fem.solve_swirl(PLATE, Newtonian(), 1.0, mesh=m)


def test_failed_newton_reports_history():
    with pytest.raises(fem.NewtonError, match="residual") as info:
        fem.solve_swirl(PLATE, PowerLaw(1e-3, 0.2), 100.0, mesh="M1", rim="wall", max_iterations=2, initial="lifting")
    assert len(info.value.history) == 2
