"""The coupled-layer verification (verification.coupled_mms, verification.coupled_forces) as tests.

The quick studies themselves run in tests/test_verification.py (collect_studies lists them). Here:
the manufactured data are what the solver's forms say (the exact fields solve the discrete problem
in the time study's spaces), and every term of set II can fail its study. The mutation tests edit
one expression of the solver's *source text* (the exact substring is asserted to exist, so a test
cannot pass silently after a refactor moves the code), recompile that function in its own module's
namespace (the fluid's terms: its numba kernels, recompiled uncached), and show the study built for
the term then fails — while a study without the term passes.
"""
from __future__ import annotations

import inspect
import textwrap

import numpy as np
import pytest

from primer.coupling import fluid as fluid_module
from primer.coupling.fluid import VolumeAveragedFluid
from primer.coupling.rheometer import CoupledRheometer
from verification import coupled_forces, coupled_mms
from verification.orders import navier_stokes_errors


def mutate(monkeypatch, owner, name, old, new, *more):
    """Replace ``old`` by ``new`` (and each further (old, new) pair in ``more``; every ``old`` must occur
    exactly once) in the source of ``owner.name`` and install the result. A numba kernel is recompiled
    from its Python source, without writing the mutant to numba's cache."""
    func = getattr(owner, name)
    func = getattr(func, "__func__", func)
    func = getattr(func, "py_func", func)              # a numba dispatcher: its Python function
    src = textwrap.dedent(inspect.getsource(func))
    for a, b in ((old, new), *more):
        assert src.count(a) == 1, f"{a!r} occurs {src.count(a)} times in {owner.__name__}.{name}"
        src = src.replace(a, b)
    src = src.replace("@njit(cache=True)", "@njit")
    namespace = dict(func.__globals__)
    exec(compile(src, inspect.getsourcefile(func), "exec"), namespace)
    replacement = namespace[name]
    if isinstance(inspect.getattr_static(owner, name), staticmethod):
        replacement = staticmethod(replacement)
    monkeypatch.setattr(owner, name, replacement)


def _fails(study, norm="L2(u)"):
    row = next(r for r in study.rows if r.norm.startswith(norm))
    return not study.passed and not row.passed


# --- the data are right ----------------------------------------------------------------------------

def test_time_fields_solve_the_space_discrete_problem():
    """u ∈ P2, p ∈ P1, ε ∈ P1: the nodal interpolant makes the steady-in-time residual (with the exact
    ∂ε/∂t and the exact ρε∂u/∂t moved into the load) vanish to round-off — the time study's error is the
    time error alone. Tolerance 1e-11 of the load: round-off of assembling O(10²) terms per DOF."""
    case = coupled_mms.vans_time_case()
    d = coupled_mms.ns_discretisation(case.plate, (4, 4), "free", 10)
    for t in (0.0, 0.37):
        fluid = coupled_mms.make_fluid(d, case, "exact", t)      # dt = ∞: ∂u/∂t is in the source only
        x = coupled_mms._exact_dofs(d, case, t)
        load = coupled_mms._loads(d, case, t)
        # the source carries ρε∂u/∂t, which the steady residual does not: add its weak form
        from verification.mms import _lambdify
        dudt = [_lambdify(case.density * case.eps * c.diff(coupled_mms.t), (coupled_mms.r, coupled_mms.z, coupled_mms.t))
                for c in case.u]
        extra = d.load(lambda rr, zz: tuple(f(rr, zz, t) for f in dudt))
        res = fluid.residual(x) + extra - load
        assert np.abs(res[d.free]).max() <= 1e-11 * np.abs(load).max()


def test_void_fraction_field_is_in_range_and_smooth_on_the_axis():
    e = coupled_mms.vans_cases()["all"].void_fraction
    rr, zz = np.meshgrid(np.linspace(0, 1, 41), np.linspace(0, 1, 41))
    for t in (0.0, 0.5, 1.0):
        assert 0.4 <= e[0](rr, zz, t).min() and e[0](rr, zz, t).max() <= 1.0
        assert np.abs(e[1](np.zeros(5), np.linspace(0, 1, 5), t)).max() == 0.0     # ∂ε/∂r = 0 on the axis


def test_vertex_drag_is_the_lumped_drag_with_2pi_removed():
    """One virtual particle per vertex: C is diagonal on the vertex DOFs with β(xⱼ) Vⱼ / 2π."""
    case = coupled_mms.vans_cases()["drag"]
    d = coupled_mms.ns_discretisation(case.plate, (3, 3), "free", None)
    fluid = VolumeAveragedFluid(d, case.law, 0.0)
    C, load = coupled_mms.vertex_drag(fluid, case)
    V = coupled_mms.vertex_volumes(d.mesh)
    beta = case._drag_fields[0](*d.mesh.p)
    for comp in fluid.vertex_dofs:
        np.testing.assert_allclose(C.diagonal()[comp], beta * V / (2 * np.pi), rtol=1e-12)
    assert abs(C).sum() == pytest.approx(3 * np.sum(beta * V) / (2 * np.pi), rel=1e-12)


# --- mutations of the fluid's forms -----------------------------------------------------------------

def test_dropping_eps_in_the_stress_fails_the_viscous_study(monkeypatch):
    mutate(monkeypatch, fluid_module, "_vans_residual", "ets = 2.0 * eta_q * es", "ets = 2.0 * eta_q")
    assert _fails(coupled_mms.vans_study("viscous"))


def test_dropping_grad_eps_dot_tau_fails_the_viscous_study(monkeypatch):
    mutate(monkeypatch, fluid_module, "_vans_residual", "f0, f1, f2 = i0 + g0, i1 + g1, i2 + g2", "f0, f1, f2 = i0, i1, i2")
    assert _fails(coupled_mms.vans_study("viscous"))


def test_missigning_grad_eps_dot_tau_fails_the_viscous_study(monkeypatch):
    mutate(monkeypatch, fluid_module, "_vans_residual", "f0, f1, f2 = i0 + g0, i1 + g1, i2 + g2",
           "f0, f1, f2 = i0 - g0, i1 - g1, i2 - g2")
    assert _fails(coupled_mms.vans_study("viscous"))


def test_dropping_p_grad_eps_fails_the_pressure_study_only(monkeypatch):
    """−∫ p (ε div v + v·∇ε) → −∫ p ε div v in the momentum residual; ρ = 0, p = 0 studies never see it."""
    mutate(monkeypatch, fluid_module, "_vans_residual", "pe_r, pe_z = p_q * er, p_q * ez", "pe_r, pe_z = 0.0, 0.0")
    # the operator becomes ∇(εp): the pressure absorbs the gradient part, and its error stalls at ≈ 0.017
    assert _fails(coupled_mms.vans_study("pressure"), "L2(p")
    assert coupled_mms.vans_study("viscous").passed


def test_dropping_deps_dt_fails_the_pressure_study_only(monkeypatch):
    mutate(monkeypatch, fluid_module, "_vans_residual", " + deps_dt[e, q]", "")
    assert _fails(coupled_mms.vans_study("pressure"))
    assert coupled_mms.vans_study("viscous").passed          # ∂ε/∂t = 0 there


def test_missigning_deps_dt_fails_the_pressure_study(monkeypatch):
    mutate(monkeypatch, fluid_module, "_vans_residual", " + deps_dt[e, q]", " - deps_dt[e, q]")
    assert _fails(coupled_mms.vans_study("pressure"))


def test_dropping_u_grad_eps_in_continuity_fails_the_viscous_study(monkeypatch):
    mutate(monkeypatch, fluid_module, "_vans_residual", "cont = eps_q * div_u + ur * eps_r[e, q] + uz * eps_z[e, q]",
           "cont = eps_q * div_u")
    assert _fails(coupled_mms.vans_study("viscous"))


def test_dropping_eps_in_the_inertia_fails_the_convective_study_only(monkeypatch):
    mutate(monkeypatch, fluid_module, "_vans_residual", "m = rho * eps_q", "m = rho")
    assert _fails(coupled_mms.vans_study("convective"))
    assert coupled_mms.vans_study("viscous").passed


def test_dropping_eps_in_the_time_derivative_fails_the_time_study(monkeypatch):
    """ρ ε (u − uⁿ)/Δt → ρ (u − uⁿ)/Δt (convection keeps its ε): backward Euler no longer converges."""
    mutate(monkeypatch, fluid_module, "_vans_residual", "mt = m * inv_dt", "mt = rho * inv_dt")
    mutate(monkeypatch, fluid_module, "_vans_jacobian", "mt = m * inv_dt", "mt = rho * inv_dt")   # for Newton's sake
    monkeypatch.setattr(coupled_mms, "TIME_STEPS", ((4, 8, 16, 32),) * 2)
    assert _fails(coupled_mms.vans_time_study(), "L2(u)")


# --- mutations of the driver ------------------------------------------------------------------------

def test_drag_operator_without_its_2pi_fails_the_drag_study(monkeypatch):
    from primer.coupling import forces
    mutate(monkeypatch, forces, "drag_operator", "scale = multiplicity / (2 * math.pi)", "scale = multiplicity")
    assert _fails(coupled_mms.vans_study("drag"))


def test_missigned_buoyancy_fails_the_coupled_step_study(monkeypatch):
    from primer.coupling import forces
    mutate(monkeypatch, forces, "buoyancy", "out[:, 2] = fluid_density", "out[:, 2] = -fluid_density")
    vz, g_tau = coupled_forces.driver_buoyancy_run()
    assert vz / g_tau > 0.1


def test_dropped_buoyancy_fails_the_coupled_step_check(monkeypatch):
    from primer.coupling import forces
    mutate(monkeypatch, forces, "buoyancy", "out[:, 2] = fluid_density * volume * gravity", "out[:, 2] = 0.0")
    vz, g_tau = coupled_forces.driver_buoyancy_run()
    assert vz / g_tau > 0.1


def test_coupled_step_relaxation_is_first_order_and_conserves_momentum():
    """The held-force splitting error halves with the coupling interval (order 1 ± 0.1 over 10…80 steps
    per τ_p), and the fluid loses exactly what the particle gains."""
    study = coupled_forces.coupled_step_study(quick=True)
    assert study.passed, [(r.norm, r.observed) for r in study.rows] + [(c.name, c.difference) for c in study.checks]


def test_driver_stress_force_converges_at_second_order():
    """The driver's −V∇·τ (tested with the P1 hats) converges at order 2 ± 0.1 like the independent
    P1-tested divergence of the study; the P2-vertex-tested version it replaced tended to zero."""
    study = coupled_forces.stress_force_study(quick=True)
    driver, independent = study.rows
    assert driver.passed and independent.passed
    np.testing.assert_allclose(driver.errors, independent.errors, rtol=1e-8)
