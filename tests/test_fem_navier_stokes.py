"""Axisymmetric Navier–Stokes with swirl: Stokes limit, symmetry in Ω, scaling with Re, assembly."""
import numpy as np
import pytest

from primer import ParallelPlate, fem
from primer.fem.navier_stokes import ns_discretisation
from primer.rheology import Newtonian, PowerLaw

PLATE = ParallelPlate()


@pytest.mark.parametrize("law", [Newtonian(1e-3), PowerLaw(1e-3, 0.5)], ids=["newtonian", "power"])
def test_stokes_limit_equals_swirl_solver(law):
    """ρ = 0: the torsional field solves the full equations; with the same P2 space and quadrature
    the two solvers solve the same discrete problem, so torques agree to 1e-8 (here ~1e-14)."""
    ns = fem.solve_navier_stokes(PLATE, law, 100.0, density=0.0, mesh="M2")
    sw = fem.solve_swirl(PLATE, law, 100.0, mesh="M2")
    assert ns.torque == pytest.approx(sw.torque, rel=1e-8)
    assert ns.torque_reaction == pytest.approx(sw.torque_reaction, rel=1e-8)
    assert ns.secondary_flow < 1e-12


def test_secondary_flow_even_in_omega_and_linear_in_re():
    res = {om: fem.solve_navier_stokes(PLATE, Newtonian(), omega=om, density=1000.0, mesh="M1")
           for om in (0.05, -0.05, 0.1)}
    # u_r and u_z are driven by u_θ² (centrifugal): unchanged when Ω changes sign
    d = res[0.05].discretisation
    for dofs in (d.radial_dofs, d.axial_dofs):
        np.testing.assert_allclose(res[0.05].x[dofs], res[-0.05].x[dofs], atol=1e-14 * 0.05 * PLATE.radius)
    # max|u_r|/(RΩ) ∝ Re at small Re (Re = 0.0125 and 0.025 here): ratio 2 within the O(Re²) remainder
    assert res[0.1].secondary_flow / res[0.05].secondary_flow == pytest.approx(2.0, rel=1e-3)


def test_torque_change_even_in_omega_and_quadratic_in_re():
    def rel_change(om):
        ns = fem.solve_navier_stokes(PLATE, Newtonian(), omega=om, density=1000.0, mesh="M1")
        sw = fem.solve_swirl(PLATE, Newtonian(), omega=om, mesh="M1")
        return ns.torque_reaction / sw.torque_reaction - 1
    a, b, c = rel_change(0.2), rel_change(-0.2), rel_change(0.4)
    assert a > 0
    assert b == pytest.approx(a, rel=1e-9)
    assert c / a == pytest.approx(4.0, rel=1e-2)       # ∝ Re² (next term O(Re⁴): 1 % at Re = 0.1)


def test_torque_balance_with_inertia_converges():
    """Free rim: no other surface takes torque and u·n = 0 everywhere, so top and bottom torques
    balance in the continuum. Discretely div u = 0 only against P1, and the advective form of
    (u·∇)u does not conserve angular momentum exactly: the imbalance is a discretisation error.
    Measured at Re = 5: 6e-4 (M1), 1.5e-3 (M2, pre-asymptotic), 3.2e-5 (M3), 1.2e-5 (120×32)."""
    gaps = []
    for mesh in ("M1", "M3"):
        ns = fem.solve_navier_stokes(PLATE, Newtonian(), omega=20.0, density=1000.0, mesh=mesh)
        assert ns.reynolds == pytest.approx(5.0)
        gaps.append(abs(ns.torque_bottom_reaction / ns.torque_reaction - 1))
    assert gaps[0] < 2e-3 and gaps[1] < 1e-4


def test_reaches_re_30_with_continuation():
    ns = fem.solve_navier_stokes(PLATE, Newtonian(), omega=120.0, density=1000.0, mesh="M1")
    assert ns.reynolds == pytest.approx(30.0)
    assert ns.history[-1][0] <= 1e-10
    assert ns.torque_reaction > fem.solve_swirl(PLATE, Newtonian(), omega=120.0, mesh="M1").torque_reaction


def test_tolerance_below_round_off_fails_fast_without_continuation(monkeypatch):
    """A tolerance no iterate can meet is not a divergence: Newton gets within round-off, stalls, and
    the error says so at once — one Newton solve, no continuation in ρ (which used to run for minutes
    to no avail)."""
    from primer.fem import navier_stokes
    from primer.fem.newton import NewtonError
    calls = []
    real = navier_stokes.newton
    monkeypatch.setattr(navier_stokes, "newton", lambda *a, **k: calls.append(1) or real(*a, **k))
    with pytest.raises(NewtonError, match="round-off") as info:
        fem.solve_navier_stokes(PLATE, Newtonian(), omega=20.0, density=1000.0, mesh="M1", tol=1e-19,
                                max_iterations=8)
    assert info.value.stagnated and info.value.best_update < 1e-8
    assert len(calls) == 1


def test_divergence_is_not_taken_for_stagnation():
    from primer.fem.newton import NewtonError
    err = NewtonError("x", [(1.0, 2.0), (3.0, 5.0), (0.5, 1.0)])
    assert not err.stagnated


def test_fast_assembly_equals_decorated_forms():
    d = ns_discretisation(PLATE, (5, 3))
    law = PowerLaw(1e-3, 0.4)
    rng = np.random.default_rng(1)
    x = d.torsional_guess(PLATE.angular_velocity(50.0)) + 1e-3 * rng.standard_normal(d.basis.N)
    J_fast, R_fast = d.jacobian(law, 1000.0, x), d.residual(law, 1000.0, x)
    try:
        d.assembly = "forms"
        J_ref, R_ref = d.jacobian(law, 1000.0, x), d.residual(law, 1000.0, x)
    finally:
        del d.assembly
    assert abs(J_fast - J_ref).max() <= 1e-13 * abs(J_ref).max()
    assert np.abs(R_fast - R_ref).max() <= 1e-13 * np.abs(R_ref).max()


def test_jacobian_is_the_derivative_of_the_residual():
    d = ns_discretisation(PLATE, (4, 2))
    law = PowerLaw(1e-3, 0.6)
    rng = np.random.default_rng(2)
    x = d.torsional_guess(PLATE.angular_velocity(50.0)) + 1e-3 * rng.standard_normal(d.basis.N)
    dx = rng.standard_normal(d.basis.N) * 1e-3
    h = 1e-4
    fd = (d.residual(law, 1000.0, x + h * dx) - d.residual(law, 1000.0, x - h * dx)) / (2 * h)
    Jdx = d.jacobian(law, 1000.0, x) @ dx
    assert np.linalg.norm(fd - Jdx) <= 1e-6 * np.linalg.norm(Jdx)


@pytest.mark.parametrize("kwargs, name", [(dict(density=-1.0), "density"), (dict(rim="slip"), "rim")])
def test_bad_input(kwargs, name):
    with pytest.raises(ValueError, match=name):
        fem.solve_navier_stokes(PLATE, Newtonian(), 10.0, **kwargs)
