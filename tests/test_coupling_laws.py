"""Coupling physics without the DEM: drag laws, void-fraction kernels, the volume-averaged fluid."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from primer import ParallelPlate, fem
from primer.coupling import (build_kernel, di_felice, di_felice_exponent, drag_law, schiller_naumann, stokes,
                             terminal_velocity)
from primer.coupling.fluid import VolumeAveragedFluid
from primer.fem.navier_stokes import ns_discretisation
from primer.rheology import Newtonian

D, ETA, RHO = 200e-6, 1e-3, 1000.0
PLATE = ParallelPlate()


def test_di_felice_low_re_limit_is_0_96_of_stokes():
    beta = di_felice(np.array([1e-12]), D, 1.0, ETA, RHO)
    assert beta[0] / stokes(np.array([1e-12]), D, 1.0, ETA, RHO)[0] == pytest.approx(23.04 / 24, rel=1e-5)


def test_di_felice_exponent_shape():
    # χ = 3.7 - 0.65 exp(-(1.5 - log10 Re)²/2): minimum 3.05 at Re = 10^1.5, 3.7 far from it
    assert di_felice_exponent(10**1.5) == pytest.approx(3.05, abs=1e-12)
    assert di_felice_exponent(1e-6) == pytest.approx(3.7, abs=1e-6)


@settings(max_examples=50)
@given(st.floats(1e-6, 1.0), st.floats(0.35, 1.0))
def test_di_felice_voidage_forms(w, eps):
    re = eps * RHO * D * w / ETA
    chi = di_felice_exponent(re)
    ratio = di_felice(np.array([w]), D, eps, ETA, RHO) / di_felice(np.array([w]), D, eps, ETA, RHO, voidage_form="paper")
    assert ratio[0] == pytest.approx(eps**2, rel=1e-12)
    assert chi >= 3.05 - 1e-12


def test_schiller_naumann_limits():
    assert schiller_naumann(np.array([1e-12]), D, 1.0, ETA, RHO)[0] == pytest.approx(3 * np.pi * ETA * D, rel=1e-6)


def test_terminal_velocity_balances_forces():
    w = terminal_velocity(di_felice, D, 2500.0, ETA, RHO)
    weight = 1500.0 * np.pi * D**3 / 6 * 9.81
    assert di_felice(np.array([w]), D, 1.0, ETA, RHO)[0] * w == pytest.approx(weight, rel=1e-12)
    assert terminal_velocity(stokes, D, 2500.0, ETA, RHO) == pytest.approx(weight / (3 * np.pi * ETA * D), rel=1e-10)


def test_unknown_drag_law():
    with pytest.raises(ValueError, match="drag"):
        drag_law("ergun")


@pytest.mark.parametrize("method", ["centre", "kernel"])
@pytest.mark.parametrize("mesh", ["M1", "M3"])
def test_void_fraction_integrates_to_particle_volume(method, mesh):
    rng = np.random.default_rng(3)
    n = 2000
    r = PLATE.radius * np.sqrt(rng.random(n)) * 0.995
    z = 1e-4 + rng.random(n) * (PLATE.gap - 2e-4)
    vp = np.full(n, np.pi * D**3 / 6)
    k = build_kernel(fem.rheometer_mesh(PLATE, mesh), r, z, method=method, diameter=D)
    alpha = k.solid_fraction(vp)
    assert (alpha * k.vertex_volume).sum() == pytest.approx(vp.sum(), rel=1e-13)
    # exchange: spreading preserves totals, interpolation is its adjoint
    F = rng.standard_normal((n, 3))
    np.testing.assert_allclose(k.spread(F).sum(axis=0), F.sum(axis=0), rtol=1e-12)
    u = rng.standard_normal(k.vertex_volume.size)
    assert F[:, 0] @ k.interpolate(u) == pytest.approx(k.spread(F[:, 0]) @ u, rel=1e-12)


def test_kernel_is_mesh_independent_where_the_centre_method_is_not():
    rng = np.random.default_rng(4)
    n = 8440   # the paper's φ = 0.10
    r = PLATE.radius * np.sqrt(rng.random(n)) * 0.99
    z = 1e-4 + rng.random(n) * (PLATE.gap - 2e-4)
    vp = np.full(n, np.pi * D**3 / 6)
    peaks = {}
    for method in ("centre", "kernel"):
        peaks[method] = [build_kernel(fem.rheometer_mesh(PLATE, m), r, z, method=method, diameter=D).solid_fraction(vp).max()
                         for m in ("M1", "M2", "M3")]
    # centre method: cells smaller than a particle concentrate its volume (0.19 → 0.78 on M1 → M3)
    assert peaks["centre"][2] > 3 * peaks["centre"][0]
    # kernel of width d: the peak solid fraction changes by < 30 % from M1 to M3
    assert peaks["kernel"][2] < 1.3 * peaks["kernel"][0]


def test_vans_with_unit_void_fraction_is_navier_stokes():
    d = ns_discretisation(PLATE, (5, 3))
    f = VolumeAveragedFluid(d, Newtonian(), 1000.0)
    rng = np.random.default_rng(5)
    x = d.torsional_guess(1.0) + 1e-3 * rng.standard_normal(d.basis.N)
    R_ns = d.residual(Newtonian(), 1000.0, x)
    assert np.abs(f.residual(x) - R_ns).max() <= 1e-13 * np.abs(R_ns).max()


def test_vans_jacobian_is_the_derivative():
    d = ns_discretisation(PLATE, (4, 3))
    f = VolumeAveragedFluid(d, Newtonian(), 1000.0)
    rng = np.random.default_rng(6)
    f.eps = 0.6 + 0.4 * rng.random(d.mesh.p.shape[1])
    f.dt, f.u_old = 1e-3, d.torsional_guess(0.9)
    x = d.torsional_guess(1.0) + 1e-3 * rng.standard_normal(d.basis.N)
    dx = 1e-3 * rng.standard_normal(d.basis.N)
    h = 1e-4
    fd = (f.residual(x + h * dx) - f.residual(x - h * dx)) / (2 * h)
    # residual is quadratic in x (convection): central differences are exact up to round-off
    assert np.linalg.norm(fd - f.jacobian(x) @ dx) <= 1e-7 * np.linalg.norm(fd)


def test_phi_zero_coupled_run_reproduces_single_phase_torque():
    """φ = 0: the coupled driver is the VANS fluid with ε ≡ 1 and no drag, stepped in time; its
    steady state is the single-phase Navier–Stokes solution (ρ = 1000, Re = 0.83) to solver tolerance."""
    from primer.coupling.rheometer import CoupledRheometer, SuspensionCase
    case = SuspensionCase(phi=0.0, cfd_dt=0.05, dem_dt=0.05, t_end=2.0, mesh="M1")
    run = CoupledRheometer(case)
    run.run()
    ns = fem.solve_navier_stokes(PLATE, Newtonian(1e-3), 100.0, density=1000.0, mesh="M1")
    assert run.records[-1].fluid_torque == pytest.approx(ns.torque, rel=1e-9)
    assert run.records[-1].contact_torque == 0.0


@pytest.mark.parametrize("kwargs, name", [
    (dict(phi=0.6), "phi"), (dict(particle_radius=0.3e-3), "particle_radius"),
    (dict(cfd_dt=1e-7, dem_dt=1e-6), "coupling interval"), (dict(cfd_dt=1.5e-5, dem_dt=1e-5), "multiple"),
    (dict(drag="ergun"), "drag"), (dict(restitution=2.0), "restitution"), (dict(friction=-1.0), "friction"),
    (dict(youngs_modulus=0.0), "youngs_modulus"), (dict(mesh="M7"), "mesh"), (dict(seed="x"), "seed"),
    (dict(sector=2), "sector"), (dict(phi="a"), "phi"), (dict(dem_threads=0), "dem_threads"),
    (dict(phi=0.3, viscosity=1e-2, cfd_dt=1e-4), "slip"),
])
def test_bad_case(kwargs, name):
    from primer.coupling.rheometer import SuspensionCase
    with pytest.raises(ValueError, match=name):
        SuspensionCase(**kwargs)


@pytest.mark.parametrize("density, dt", [(1000.0, 1e-3), (1000.0, np.inf), (0.0, np.inf)],
                         ids=["inertia", "steady-inertia", "no-inertia"])
@pytest.mark.parametrize("law", [Newtonian(1e-3), __import__("primer.rheology", fromlist=["PowerLaw"]).PowerLaw(1e-3, 0.5)],
                         ids=["newtonian", "power"])
@pytest.mark.parametrize("viscous_stress, momentum_set", [("eps_div_tau", "II"), ("div_eps_tau", "II"),
                                                           ("eps_div_tau", "I")])
def test_vans_fast_assembly_equals_forms(law, density, dt, viscous_stress, momentum_set):
    """The numba kernels against the decorated forms on a random state with a non-uniform ε, ∂ε/∂t
    and uⁿ: the same residual and Jacobian to round-off (relative to the largest entry), for both
    viscous terms and both momentum sets."""
    d = ns_discretisation(PLATE, (5, 3))
    f = VolumeAveragedFluid(d, law, density)
    f.viscous_stress, f.momentum_set = viscous_stress, momentum_set
    rng = np.random.default_rng(7)
    nv = d.mesh.p.shape[1]
    f.eps, f.deps_dt, f.dt = 0.6 + 0.4 * rng.random(nv), rng.standard_normal(nv), dt
    f.u_old = d.torsional_guess(0.9) + 1e-3 * rng.standard_normal(d.basis.N)
    x = d.torsional_guess(1.0) + 1e-3 * rng.standard_normal(d.basis.N)
    R, J = f.residual(x), f.jacobian(x)
    f.assembly = "forms"
    R_ref, J_ref = f.residual(x), f.jacobian(x)
    assert np.abs(R - R_ref).max() <= 1e-12 * np.abs(R_ref).max()
    assert abs(J - J_ref).max() <= 1e-12 * abs(J_ref).max()


def test_cfdem_viscous_term_drops_exactly_the_tau_grad_eps_body_force():
    """ε ∇·τ = ∇·(ετ) - τ·∇ε: the two forms' residuals differ by ∫ (τ·∇ε)·v r, assembled here by an
    independent form from the strain rate of skfem's own interpolation, and agree where ε is uniform."""
    from skfem import LinearForm
    from skfem.helpers import dot
    from primer.fem.forms import strain_rate
    d = ns_discretisation(PLATE, (5, 3))
    rng = np.random.default_rng(3)
    nv = d.mesh.p.shape[1]
    x = d.torsional_guess(1.0) + 1e-3 * rng.standard_normal(d.basis.N)
    residuals = {}
    for form in ("eps_div_tau", "div_eps_tau"):
        f = VolumeAveragedFluid(d, Newtonian(1e-3), 1000.0)
        f.viscous_stress, f.dt = form, 1e-3
        f.eps = 0.6 + 0.4 * d.mesh.p[0] / d.mesh.p[0].max() * d.mesh.p[1] / d.mesh.p[1].max()
        residuals[form] = f.residual(x)
    eps = f.p1.interpolate(f.eps)

    @LinearForm
    def tau_grad_eps(v, q, w):
        D = strain_rate(w.u, w.x[0])
        t = 2e-3 * np.array([D[k, 0] * w.e.grad[0] + D[k, 2] * w.e.grad[1] for k in range(3)])
        return dot(t, v) * w.x[0]

    u = d.basis.interpolate(x)[0]
    expected = tau_grad_eps.assemble(d.basis, u=u, e=eps)
    diff = residuals["eps_div_tau"] - residuals["div_eps_tau"]
    assert np.abs(expected).max() > 1e-9 * np.abs(residuals["eps_div_tau"]).max()
    np.testing.assert_allclose(diff, expected, rtol=0, atol=1e-12 * np.abs(residuals["eps_div_tau"]).max())
    uniform = []
    for form in ("eps_div_tau", "div_eps_tau"):
        f = VolumeAveragedFluid(d, Newtonian(1e-3), 1000.0)
        f.viscous_stress, f.dt, f.eps = form, 1e-3, np.full(nv, 0.7)
        uniform.append(f.residual(x))
    np.testing.assert_array_equal(uniform[0], uniform[1])


def test_vans_inputs_are_reinterpolated_when_set():
    """ε, ∂ε/∂t and uⁿ are held at the quadrature points during a solve; setting one drops its copy."""
    d = ns_discretisation(PLATE, (5, 3))
    f = VolumeAveragedFluid(d, Newtonian(1e-3), 1000.0)
    f.dt = 1e-3
    x = d.torsional_guess(1.0)
    R1 = f.residual(x)
    nv = d.mesh.p.shape[1]
    for name, value in (("eps", np.linspace(0.6, 1.0, nv)), ("deps_dt", np.linspace(-1.0, 1.0, nv)),
                        ("u_old", d.torsional_guess(0.5))):
        setattr(f, name, value)
        R2 = f.residual(x)
        assert not np.array_equal(R1, R2), name
        f.assembly = "forms"
        np.testing.assert_allclose(R2, f.residual(x), rtol=0, atol=1e-12 * np.abs(R2).max())
        del f.assembly
        R1 = R2


def test_set_one_takes_eps_off_the_stress_terms_only():
    """Set I's residual minus set II's is the stress terms' share of the solid, (1 - ε)(-∇p + ∇·τ) tested:
    assembled independently as set II's stress terms at a void fraction 1 - ε (their form is linear in it)
    minus their value at ε ≡ 0; inertia and continuity, weighted by ε in both, cancel. Where ε ≡ 1 the sets
    are identical."""
    d = ns_discretisation(PLATE, (5, 3))
    rng = np.random.default_rng(11)
    nv = d.mesh.p.shape[1]
    x = d.torsional_guess(1.0) + 1e-3 * rng.standard_normal(d.basis.N)
    eps = 0.6 + 0.4 * rng.random(nv)

    def residual(momentum_set, e, density=1000.0):
        f = VolumeAveragedFluid(d, Newtonian(1e-3), density)
        f.momentum_set, f.dt, f.eps = momentum_set, 1e-3, e
        return f.residual(x)

    iu, ip = d.basis.split_indices()
    diff = residual("I", eps) - residual("II", eps)
    # set II at no inertia is its stress terms (ε-weighted) plus continuity; continuity is the same at the same
    # ε, so (stress at 1 - ε) = R_II(1 - ε) - cont(1 - ε), and cont(1 - ε) + cont(ε) = cont(1) (linear in ε)
    expected = residual("II", 1.0 - eps, 0.0) - residual("II", np.zeros(nv), 0.0)
    scale = np.abs(residual("II", eps)).max()
    assert np.abs(diff[iu]).max() > 1e-6 * scale
    np.testing.assert_allclose(diff[iu], expected[iu], rtol=0, atol=1e-12 * scale)
    np.testing.assert_array_equal(diff[ip], 0.0)
    # (to round-off: the P1 gradient of a uniform ε is ~1e-17, not 0, and set I multiplies it by 0)
    np.testing.assert_allclose(residual("I", np.ones(nv)), residual("II", np.ones(nv)), rtol=0, atol=1e-13 * scale)
