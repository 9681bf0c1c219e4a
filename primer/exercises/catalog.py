"""The classroom exercises: for each lesson, the functions a student writes, how they are tested.

Every :class:`Exercise` names the function the student implements in ``lessons/exercises/lessonN.py``,
its reference (in :mod:`primer.exercises.reference`, which calls the library), a generator of test
inputs (fixed edge cases first, then random ones drawn from a seeded ``numpy.random.Generator``), the
tolerance and a hint that is printed when the answer is wrong.

Tolerances are *normwise relative*: for every output array, max|got - expected| ≤ rtol · max|expected|
(or ≤ atol when the expected output is zero). ``scales`` can give each output a magnitude floor (the
intercept of a fit through the origin is compared against the size of the torques, not against 0).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Iterator

import numpy as np

from . import reference as ref


@dataclass(frozen=True)
class Exercise:
    """One exercise: the function ``name`` a student writes for lesson ``lesson``, its ``reference``,
    the generator of test ``cases``, the tolerances ``rtol``/``atol`` and the ``hint`` shown on a miss."""

    lesson: int
    name: str                                  # the function the student writes
    title: str                                 # one line for the page and the report
    reference: Callable
    cases: Callable[[np.random.Generator], Iterator[dict]]
    rtol: float = 1e-10
    atol: float = 0.0
    hint: str = ""
    extra_checks: tuple = field(default_factory=tuple)   # callables f(student_fn) -> None | failure text
    scales: Callable[[dict], tuple] | None = None       # per-output magnitude floors of the relative error


# --- input generators ----------------------------------------------------------------------------

def _n_random(rng, n=40):
    return range(n)


def _lesson1_newtonian(rng):
    yield dict(omega=1.0 / 3.0, viscosity=1e-3, radius=15e-3, gap=0.5e-3)
    yield dict(omega=np.array([-2.0, 0.0, 0.5, 10.0]), viscosity=1e-3, radius=15e-3, gap=0.5e-3)
    for _ in _n_random(rng):
        yield dict(omega=rng.uniform(-50, 50, size=5), viscosity=10 ** rng.uniform(-4, 1),
                   radius=rng.uniform(5e-3, 50e-3), gap=rng.uniform(0.1e-3, 2e-3))


def _lesson1_power(rng):
    yield dict(omega=1.0 / 3.0, k=1e-3, n=0.5, radius=15e-3, gap=0.5e-3)
    yield dict(omega=np.array([-2.0, 0.5, 10.0]), k=0.2, n=0.3, radius=15e-3, gap=0.5e-3)
    yield dict(omega=np.array([1.0, 4.0]), k=1e-3, n=1.0, radius=15e-3, gap=0.5e-3)
    for _ in _n_random(rng):
        yield dict(omega=rng.uniform(-50, 50, size=5), k=10 ** rng.uniform(-4, 1), n=rng.uniform(0.2, 1.8),
                   radius=rng.uniform(5e-3, 50e-3), gap=rng.uniform(0.1e-3, 2e-3))


def _lesson1_wr(rng):
    g = np.geomspace(1.0, 100.0, 7)
    yield dict(shear_rate=g, torque=1e-6 * g, radius=15e-3)                  # Newtonian: τ_R = 4T/(2πR³)
    yield dict(shear_rate=g, torque=3e-6 * g**0.4, radius=15e-3)
    for _ in _n_random(rng, 25):
        g = np.sort(10 ** rng.uniform(-1, 3, size=rng.integers(3, 12)))
        if np.min(np.diff(np.log(g))) < 1e-3:
            continue
        yield dict(shear_rate=g, torque=10 ** rng.uniform(-8, -3) * g ** rng.uniform(0.2, 1.5),
                   radius=rng.uniform(5e-3, 50e-3))


def _three_meshes(rng):
    h1 = 10 ** rng.uniform(-4, -2)
    h2 = h1 * rng.uniform(1.3, 2.5)
    h3 = h2 * (h2 / h1) * rng.uniform(0.85, 1.15)      # r32 within 15 % of r21
    p = rng.uniform(0.8, 3.0)
    exact = rng.choice([-1, 1]) * rng.uniform(0.5, 2.0)
    c = rng.choice([-1, 1]) * abs(exact) * rng.uniform(0.01, 0.5) / h3**p
    h = np.array([h1, h2, h3])
    phi = exact + c * h**p * (1.0 + 0.05 * rng.uniform(-1, 1) * h / h3)
    return h, phi, p


def _lesson2_gci(rng):
    yield dict(h=np.array([1.0, 2.0, 4.0]), phi=np.array([1.01, 1.04, 1.16]))       # p = 2, r = 2
    yield dict(h=np.array([0.01, 0.015, 0.03]), phi=np.array([0.9703, 0.9331, 0.7324]))
    n = 0
    while n < 40:
        h, phi, p = _three_meshes(rng)
        # Celik's fixed-point iteration can wander off to a spurious root when r21 and r32 differ a lot;
        # keep the cases where it finds the order the data were made with
        with np.errstate(all="ignore"):
            if abs(ref.observed_order(h, phi) - p) < 0.1 * p:
                n += 1
                yield dict(h=h, phi=phi)


def _lesson2_strain(rng):
    r = np.array([1e-3, 5e-3, 15e-3])
    yield dict(v=2.0 * r, dv_dr=np.full(3, 2.0), dv_dz=np.zeros(3), r=r)          # rigid rotation: s_r = 0
    for _ in _n_random(rng, 20):
        shape = (rng.integers(1, 5), rng.integers(1, 7))
        yield dict(v=rng.normal(size=shape), dv_dr=rng.normal(size=shape), dv_dz=rng.normal(size=shape),
                   r=rng.uniform(1e-4, 15e-3, size=shape))


def _lesson2_integrand(rng):
    for _ in _n_random(rng, 20):
        shape = (rng.integers(1, 5), rng.integers(1, 7))
        yield dict(eta=10 ** rng.uniform(-4, 0, size=shape), v=rng.normal(size=shape),
                   v_grad=rng.normal(size=(2,) + shape), w=rng.normal(size=shape),
                   w_grad=rng.normal(size=(2,) + shape), r=rng.uniform(1e-4, 15e-3, size=shape))


def _check_assembled_matrix(student):
    """Assemble the Newtonian swirl stiffness on M1 (P2) with the student's integrand; compare with primer's."""
    from skfem import Basis, BilinearForm, ElementTriP2

    from ..fem import forms, rheometer_mesh
    from ..geometry import ParallelPlate
    from ..rheology import Newtonian

    basis = Basis(rheometer_mesh(ParallelPlate(), "M1"), ElementTriP2())
    eta = 1e-3

    @BilinearForm
    def a(u, w_, w):
        return student(eta=np.full(u.shape, eta), v=np.asarray(u), v_grad=np.asarray(u.grad), w=np.asarray(w_),
                       w_grad=np.asarray(w_.grad), r=w.x[0])

    fields = forms.swirl_fields(basis, Newtonian(eta), np.zeros(basis.N))
    A_ref = forms.swirl_viscous_jacobian.assemble(basis, **fields)
    A = a.assemble(basis)
    err = abs(A - A_ref).max() / abs(A_ref).max()
    if not err < 1e-10:
        return (f"assembled into the stiffness matrix on mesh M1 (P2), your integrand differs from primer's "
                f"swirl_viscous_jacobian by {err:.3e} (relative, max entry); it must agree to 1e-10")
    return None


def _lesson3(rng):
    yield dict(rate=np.array([0.0, 1e-6, 1.0, 100.0]), k=1e-3, n=0.5, rate_floor=1e-5)
    yield dict(rate=np.array([-3.0, 3.0]), k=0.1, n=0.3, rate_floor=1e-5)
    yield dict(rate=np.array([0.5, 2.0, 7.0]), k=0.1, n=0.7, rate_floor=0.0)
    yield dict(rate=np.array([0.0, 2.0]), k=2e-3, n=1.0, rate_floor=1e-5)
    for _ in _n_random(rng):
        yield dict(rate=10 ** rng.uniform(-6, 4, size=6), k=10 ** rng.uniform(-4, 1), n=rng.uniform(0.1, 1.9),
                   rate_floor=10 ** rng.uniform(-6, -1))


def _lesson4_profile(rng):
    z = np.linspace(0, 0.5e-3, 11)
    yield dict(z=z, t=0.025, gap=0.5e-3, kinematic_viscosity=1e-6)                # t = 0.1 H²/ν
    yield dict(z=z, t=10.0, gap=0.5e-3, kinematic_viscosity=1e-6)                 # steady: f = z/H
    for _ in _n_random(rng, 25):
        H = rng.uniform(0.1e-3, 2e-3)
        nu = 10 ** rng.uniform(-7, -4)
        tau = 10 ** rng.uniform(-3, 0.5)
        yield dict(z=np.sort(rng.uniform(0, H, size=8)), t=tau * H**2 / nu, gap=H, kinematic_viscosity=nu)


def _lesson4_torque(rng):
    t = np.array([1e-3, 1e-2, 0.1, 1.0]) * 0.25        # H²ρ/η = 0.25 s for the paper's gap and water
    yield dict(t=t, omega=1.0 / 3.0, viscosity=1e-3, density=1000.0, radius=15e-3, gap=0.5e-3)
    for _ in _n_random(rng, 25):
        H, eta, rho = rng.uniform(0.1e-3, 2e-3), 10 ** rng.uniform(-3, 0), rng.uniform(800, 1500)
        tv = H**2 * rho / eta
        yield dict(t=10 ** rng.uniform(-3, 0.5, size=4) * tv, omega=rng.uniform(0.1, 20), viscosity=eta,
                   density=rho, radius=rng.uniform(5e-3, 50e-3), gap=H)


def _lesson5_damping(rng):
    for e in (1.0, 0.9, 0.5, 0.1):
        yield dict(restitution=e)
    for _ in _n_random(rng, 20):
        yield dict(restitution=rng.uniform(0.01, 1.0))


def _lesson5_hertz(rng):
    yield dict(ystar=3e9 / (2 * (1 - 0.33**2)), rstar=50e-6, mstar=2.09e-9, beta=ref.damping_ratio(0.9), overlap=1e-7)
    yield dict(ystar=1e5, rstar=100e-6, mstar=4.19e-9, beta=0.0, overlap=1e-6)
    for _ in _n_random(rng):
        yield dict(ystar=10 ** rng.uniform(4, 11), rstar=10 ** rng.uniform(-6, -2), mstar=10 ** rng.uniform(-12, -3),
                   beta=ref.damping_ratio(rng.uniform(0.05, 1.0)), overlap=10 ** rng.uniform(-10, -5))


def _unit(rng):
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def _lesson5_history(rng):
    n = np.array([0.0, 0.0, 1.0])
    # sticking: small history in the plane, no cap
    yield dict(h=np.array([1e-8, 0.0, 0.0]), n=n, v_t=np.array([1e-3, 0.0, 0.0]), k_t=1e3, gamma_t=1e-3,
               fscrit=1.0, dt=1e-6)
    # the contact plane has turned: history has a normal part that must be rotated out
    yield dict(h=np.array([3e-8, 0.0, 4e-8]), n=n, v_t=np.zeros(3), k_t=1e3, gamma_t=0.0, fscrit=1.0, dt=1e-6)
    # sliding: the Coulomb cap acts
    yield dict(h=np.array([1e-6, 0.0, 0.0]), n=n, v_t=np.array([1e-2, 0.0, 0.0]), k_t=1e4, gamma_t=1e-3,
               fscrit=1e-4, dt=1e-6)
    for i in _n_random(rng, 60):
        n = _unit(rng)
        h = rng.normal(size=3) * 10 ** rng.uniform(-9, -6)
        vt = rng.normal(size=3)
        vt -= vt.dot(n) * n
        vt *= 10 ** rng.uniform(-4, -1)
        kt, gt = 10 ** rng.uniform(1, 5), 10 ** rng.uniform(-6, -2)
        typical = kt * np.linalg.norm(h)
        fscrit = typical * 10 ** rng.uniform(-1.5, 1.0)      # about half the cases slide
        yield dict(h=h, n=n, v_t=vt, k_t=kt, gamma_t=gt, fscrit=fscrit, dt=10 ** rng.uniform(-8, -5))


def _lesson6_rayleigh(rng):
    yield dict(radius=100e-6, density=1000.0, shear_modulus=3e9 / (2 * 1.33), poisson_ratio=0.33)
    for _ in _n_random(rng, 25):
        yield dict(radius=10 ** rng.uniform(-6, -2), density=rng.uniform(500, 8000), shear_modulus=10 ** rng.uniform(4, 11),
                   poisson_ratio=rng.uniform(0.0, 0.49))


def _lesson6_contact_time(rng):
    yield dict(mstar=2.09e-9, rstar=50e-6, ystar=1.68e9, speed=0.1)
    for _ in _n_random(rng, 25):
        yield dict(mstar=10 ** rng.uniform(-12, -3), rstar=10 ** rng.uniform(-6, -2), ystar=10 ** rng.uniform(4, 11),
                   speed=10 ** rng.uniform(-3, 1))


def _lesson6_moduli(rng):
    yield dict(youngs_modulus=3e9, poisson_ratio=0.33)
    yield dict(youngs_modulus=1e5, poisson_ratio=0.0)
    for _ in _n_random(rng, 25):
        yield dict(youngs_modulus=10 ** rng.uniform(4, 11), poisson_ratio=rng.uniform(-0.5, 0.49))


def _lesson7_re(rng):
    yield dict(reynolds=np.array([1e-3, 1.0, 10 ** 1.5, 100.0, 1e4]))
    for _ in _n_random(rng, 20):
        yield dict(reynolds=10 ** rng.uniform(-4, 4, size=7))


def _lesson7_rep(rng):
    yield dict(relative_speed=np.array([1e-3, -1e-3]), diameter=200e-6, void_fraction=0.9, viscosity=1e-3, density=1000.0)
    for _ in _n_random(rng, 20):
        yield dict(relative_speed=rng.normal(size=5) * 10 ** rng.uniform(-4, 0), diameter=10 ** rng.uniform(-5, -2),
                   void_fraction=rng.uniform(0.3, 1.0, size=5), viscosity=10 ** rng.uniform(-4, 0),
                   density=rng.uniform(700, 1500))


def _weights(rng, n_particles, n_vertices):
    W = rng.random((n_particles, n_vertices)) * (rng.random((n_particles, n_vertices)) < 0.3)
    W[np.arange(n_particles), rng.integers(0, n_vertices, n_particles)] += 0.1   # no empty row
    return W / W.sum(axis=1, keepdims=True)


def _lesson8_alpha(rng):
    W = np.array([[1.0, 0.0, 0.0], [0.5, 0.5, 0.0], [0.0, 0.25, 0.75]])
    yield dict(weights=W, particle_volume=np.full(3, 4.19e-12), vertex_volume=np.array([1e-11, 2e-11, 4e-11]))
    for _ in _n_random(rng, 20):
        n, m = rng.integers(1, 30), rng.integers(2, 40)
        yield dict(weights=_weights(rng, n, m), particle_volume=10 ** rng.uniform(-13, -11, size=n),
                   vertex_volume=10 ** rng.uniform(-11, -9, size=m))


def _lesson8_eps(rng):
    for kw in _lesson8_alpha(rng):
        yield dict(kw, minimum=float(rng.choice([0.0, 0.3, 0.5, 0.9])))


def _lesson8_fit(rng):
    g = np.array([20.0, 60.0, 100.0])
    yield dict(shear_rate=g, torque=5.3e-9 * g)                                   # through the origin
    yield dict(shear_rate=g, torque=5.6e-9 * g + 2e-8)
    for _ in _n_random(rng, 20):
        g = np.sort(rng.uniform(1, 200, size=rng.integers(2, 9)))
        if np.min(np.diff(g)) < 0.5:
            continue
        yield dict(shear_rate=g, torque=rng.uniform(1e-9, 1e-8) * g + rng.normal(scale=1e-8, size=g.size))


def _lesson9_pair(rng):
    yield dict(viscosity=1e-3, radius_i=1e-4, radius_j=1e-4, gap=np.array([1e-7, 1e-6, 1e-5, 5e-5]))
    yield dict(viscosity=0.5, radius_i=1e-4, radius_j=3e-4, gap=np.array([1e-7, 2e-5, 1e-4]))
    for _ in _n_random(rng):
        ai = 10 ** rng.uniform(-5, -3)
        yield dict(viscosity=10 ** rng.uniform(-3, 1), radius_i=ai, radius_j=ai * rng.uniform(0.3, 3.0),
                   gap=ai * 10 ** rng.uniform(-3, -0.3, size=4))


def _lesson9_wall(rng):
    yield dict(viscosity=1e-3, radius=1e-4, gap=np.array([1e-7, 1e-6, 1e-5, 5e-5]))
    yield dict(viscosity=1e-3, radius=1e-4, gap=np.array([1e-4, 2e-4]))          # ln(a/h) ≤ 0: clipped
    for _ in _n_random(rng):
        a = 10 ** rng.uniform(-5, -3)
        yield dict(viscosity=10 ** rng.uniform(-3, 1), radius=a, gap=a * 10 ** rng.uniform(-3, -0.1, size=4))


def _lesson10_phi(rng):
    yield dict(phi=np.array([0.0, 0.1, 0.3, 0.45, 0.55]))
    for _ in _n_random(rng):
        yield dict(phi=rng.uniform(0.0, 0.57, size=5))


def _lesson10_kd(rng):
    yield dict(phi=np.array([0.0, 0.1, 0.3, 0.5]), max_packing=0.64, intrinsic_viscosity=2.5)
    for _ in _n_random(rng):
        m = rng.uniform(0.55, 0.7)
        yield dict(phi=rng.uniform(0.0, 0.95 * m, size=5), max_packing=m, intrinsic_viscosity=rng.uniform(2.0, 4.0))


def _lesson10_traction(rng):
    a = 1e-4
    # one sphere moving with the flow, far from both plates: Einstein's 1 + 5φ/2 alone
    yield dict(y=np.array([3e-4]), radius=a, velocity_x=np.array([0.0]), spin_z=np.array([0.0]), top_force_x=0.0,
               lengths=(2e-3, 6e-4, 2e-3), viscosity=1e-3, shear_rate=10.0, phi=0.01)
    for _ in _n_random(rng):
        n = int(rng.integers(2, 12))
        gap = a * rng.uniform(5.0, 20.0)
        yield dict(y=rng.uniform(a, gap - a, size=n), radius=a, velocity_x=rng.normal(0, 1e-4, size=n),
                   spin_z=rng.normal(0, 1.0, size=n), top_force_x=float(rng.normal(0, 1e-9)),
                   lengths=(2e-3, gap, 2e-3), viscosity=10 ** rng.uniform(-3, 0), shear_rate=10 ** rng.uniform(-1, 2),
                   phi=rng.uniform(0.0, 0.5))


def _strain_scales(kw):
    # s_r = ∂v/∂r − v/r cancels (to 0 for a rigid rotation): compare against the size of its two terms
    return (max(np.max(np.abs(kw["dv_dr"])), np.max(np.abs(kw["v"] / kw["r"]))), np.max(np.abs(kw["dv_dz"])))


def _fit_scales(kw):
    t = np.max(np.abs(kw["torque"]))
    return t / np.max(np.abs(kw["shear_rate"])), t        # an intercept of 0 is compared against the torques


# --- the catalogue -------------------------------------------------------------------------------

EXERCISES: dict[int, list[Exercise]] = {
    1: [
        Exercise(1, "torque_newtonian", "torque of a Newtonian fluid, Eq 8", ref.torque_newtonian, _lesson1_newtonian,
                 rtol=1e-12, hint="T = π Ω η R⁴ / (2H): R to the fourth power, H to the first."),
        Exercise(1, "torque_power_law", "torque of a power-law fluid, Eq 9", ref.torque_power_law, _lesson1_power,
                 rtol=1e-10, hint="T = 2π k (|Ω|/H)ⁿ Rⁿ⁺³/(n+3) with the sign of Ω; raise |Ω|, not Ω, to the power n."),
        Exercise(1, "rim_shear_stress", "Weissenberg–Rabinowitsch rim stress from a torque curve",
                 ref.rim_shear_stress, _lesson1_wr, rtol=1e-8,
                 hint="τ_R = T/(2πR³) (3 + d ln T/d ln γ̇_R); take the slope of ln T against ln γ̇_R "
                      "(e.g. numpy.gradient(np.log(T), np.log(rate))), not of T against γ̇_R."),
    ],
    2: [
        Exercise(2, "observed_order", "observed order of convergence p (Celik et al. 2008)", ref.observed_order,
                 _lesson2_gci, rtol=1e-8,
                 hint="ε21 = φ2 − φ1, ε32 = φ3 − φ2, s = sign(ε32/ε21); iterate p = |ln|ε32/ε21| + q(p)|/ln r21 with "
                      "q(p) = ln((r21ᵖ − s)/(r32ᵖ − s)) until p stops changing (q = 0 only when r21 = r32)."),
        Exercise(2, "gci_fine", "grid convergence index of the fine mesh", ref.gci_fine, _lesson2_gci, rtol=1e-8,
                 hint="GCI_fine = 1.25 e_a/(r21ᵖ − 1), e_a = |(φ1 − φ2)/φ1|, with p from observed_order."),
        Exercise(2, "swirl_strain", "swirl strain components s_r = ∂v/∂r − v/r, s_z = ∂v/∂z", ref.swirl_strain,
                 _lesson2_strain, rtol=1e-13, scales=_strain_scales,
                 hint="s_r = r ∂(v/r)/∂r = ∂v/∂r − v/r vanishes for a rigid rotation v = Ωr; s_z = ∂v/∂z."),
        Exercise(2, "swirl_viscous_integrand", "integrand of the swirl weak form η s(v)·s(w) r",
                 ref.swirl_viscous_integrand, _lesson2_integrand, rtol=1e-12,
                 hint="η (s_r(v) s_r(w) + s_z(v) s_z(w)) r: the strains of v and of the test function w, and the "
                      "axisymmetric weight r (dV = 2π r dr dz, 2π dropped).",
                 extra_checks=(_check_assembled_matrix,)),
    ],
    3: [
        Exercise(3, "power_law_viscosity", "regularised power-law viscosity", ref.power_law_viscosity, _lesson3,
                 rtol=1e-12, hint="η = k (γ̇² + γ̇_ε²)^((n−1)/2): finite at γ̇ = 0 when γ̇_ε > 0; use |rate|."),
        Exercise(3, "power_law_viscosity_derivative", "its derivative dη/dγ̇ (for Newton's method)",
                 ref.power_law_viscosity_derivative, _lesson3, rtol=1e-12,
                 hint="dη/dγ̇ = k (n−1) γ̇ (γ̇² + γ̇_ε²)^((n−3)/2) with γ̇ = |rate|: zero at γ̇ = 0 and for n = 1."),
    ],
    4: [
        Exercise(4, "spin_up_profile", "spin-up velocity profile f = v_θ/(rΩ), series solution",
                 ref.spin_up_profile, _lesson4_profile, rtol=1e-9, scales=lambda kw: (1.0,),   # f is O(1)
                 hint="f = z/H + Σₙ 2(−1)ⁿ/(nπ) sin(nπz/H) exp(−n²π²νt/H²); keep terms until exp(−n²π²νt/H²) "
                      "< 1e-14 (about 60 terms at νt/H² = 1e-3)."),
        Exercise(4, "spin_up_torque_top", "torque on the top plate during spin-up", ref.spin_up_torque_top,
                 _lesson4_torque, rtol=1e-9,
                 hint="T(t) = T∞ (1 + 2 Σₙ exp(−n²π²νt/H²)) with T∞ from Eq 8 and ν = η/ρ; no (−1)ⁿ on the top plate."),
    ],
    5: [
        Exercise(5, "damping_ratio", "LIGGGHTS damping ratio β(e)", ref.damping_ratio, _lesson5_damping, rtol=1e-12,
                 hint="β = ln e / sqrt(ln² e + π²): zero for e = 1, negative below."),
        Exercise(5, "hertz_normal_coefficients", "Hertz normal stiffness k_n and damping γ_n",
                 ref.hertz_normal_coefficients, _lesson5_hertz, rtol=1e-12,
                 hint="k_n = 4/3 Y* sqrt(R* δ), S_n = 2 Y* sqrt(R* δ), γ_n = −2 sqrt(5/6) β sqrt(S_n m*) "
                      "(β < 0, so γ_n > 0)."),
        Exercise(5, "tangential_history", "tangential history: rotation into the tangent plane and Coulomb cap",
                 ref.tangential_history, _lesson5_history, rtol=1e-10,
                 hint="(1) remove the normal part of h and rescale it to its old length; (2) h += v_t dt; "
                      "(3) F = −k_t h − γ_t v_t; (4) if |F| > F_crit: F ← F F_crit/|F| and h = −(F + γ_t v_t)/k_t."),
    ],
    6: [
        Exercise(6, "rayleigh_time", "Rayleigh time T_R", ref.rayleigh_time, _lesson6_rayleigh, rtol=1e-12,
                 hint="T_R = π r sqrt(ρ/G)/(0.1631 ν + 0.8766), G the shear modulus."),
        Exercise(6, "hertz_contact_time", "Hertz contact duration of a head-on impact", ref.hertz_contact_time,
                 _lesson6_contact_time, rtol=1e-4,
                 hint="t_c = 2.868 (m*²/(R* Y*² v))^(1/5); the prefactor is 2.9432 (15/16)^(2/5) ≈ 2.8682 "
                      "(tolerance 1e-4, so 2.868 is close enough)."),
        Exercise(6, "effective_moduli", "effective Young's and shear moduli Y*, G* (one material)",
                 ref.effective_moduli, _lesson6_moduli, rtol=1e-12,
                 hint="1/Y* = 2(1−ν²)/Y and 1/G* = 2 · 2(2−ν)(1+ν)/Y for two bodies of the same material."),
    ],
    7: [
        Exercise(7, "di_felice_exponent", "Di Felice voidage exponent χ, Eq 33", ref.di_felice_exponent, _lesson7_re,
                 rtol=1e-12, hint="χ = 3.7 − 0.65 exp(−(1.5 − log₁₀ Re_p)²/2): base-10 logarithm, minimum 3.05 at Re_p = 10^1.5."),
        Exercise(7, "di_felice_drag_coefficient", "drag coefficient C_d, Eq 31", ref.di_felice_drag_coefficient,
                 _lesson7_re, rtol=1e-12, hint="C_d = (0.63 + 4.8/√Re_p)²: square the whole bracket."),
        Exercise(7, "particle_reynolds", "particle Reynolds number Re_p, Eq 32", ref.particle_reynolds, _lesson7_rep,
                 rtol=1e-12, hint="Re_p = ε ρ d |u − v|/η: the void fraction ε multiplies, and use the magnitude of the slip."),
    ],
    8: [
        Exercise(8, "solid_fraction", "solid fraction at the mesh vertices from kernel weights", ref.solid_fraction,
                 _lesson8_alpha, rtol=1e-12,
                 hint="α_j = Σ_i V_p,i s_ij / V_j: weights (n_particles, n_vertices) transposed times particle volumes, "
                      "divided by the vertex volumes; then Σ_j α_j V_j = Σ_i V_p,i."),
        Exercise(8, "void_fraction", "void fraction with the lower bound ε_min and the count of clipped vertices",
                 ref.void_fraction, _lesson8_eps, rtol=1e-12,
                 hint="ε = max(1 − α, ε_min); return (ε, number of vertices where 1 − α < ε_min)."),
        Exercise(8, "first_order_fit", "first-order fit T = a γ̇_R + b of a torque curve (slope, intercept)",
                 ref.first_order_fit, _lesson8_fit, rtol=1e-9, scales=_fit_scales,
                 hint="least squares: numpy.polyfit(rate, torque, 1) returns (slope, intercept); the intercept is "
                      "the torque extrapolated to γ̇_R = 0."),
    ],
    9: [
        Exercise(9, "pair_squeeze_resistance", "squeeze resistance of two spheres, 1/h and ln(1/ξ) terms",
                 ref.pair_squeeze_resistance, _lesson9_pair, rtol=1e-12,
                 hint="A_sq = 6πη [a*²/h + a_i a_j (a_i² + 7 a_i a_j + a_j²)/(5 (a_i+a_j)³) ln(1/ξ)], a* = a_i a_j/(a_i+a_j), "
                      "ξ = 2h/(a_i+a_j); clip ln(1/ξ) at 0 (so the coefficient never turns negative)."),
        Exercise(9, "wall_squeeze_resistance", "sphere–plane squeeze resistance (Cox & Brenner 1967)",
                 ref.wall_squeeze_resistance, _lesson9_wall, rtol=1e-12,
                 hint="A_sq = 6πη (a²/h + (a/5) ln(a/h)), the ln clipped at 0: the a_j → ∞ limit of the pair's."),
        Exercise(9, "wall_shear_resistance", "sphere–plane shear resistance (Goldman, Cox & Brenner 1967)",
                 ref.wall_shear_resistance, _lesson9_wall, rtol=1e-12, atol=1e-30,
                 hint="A_sh = (16/5) πη a ln(a/h) = 6πηa (8/15) ln(a/h), zero once h ≥ a (the ln clipped at 0)."),
    ],
    10: [
        Exercise(10, "relative_viscosity_krieger_dougherty", "Krieger–Dougherty η_r(φ)",
                 ref.relative_viscosity_krieger_dougherty, _lesson10_kd, rtol=1e-12,
                 hint="η_r = (1 − φ/φ_m)^(−[η] φ_m): the exponent is minus the intrinsic viscosity times φ_m."),
        Exercise(10, "relative_viscosity_boyer", "Boyer, Guazzelli & Pouliquen (2011) η_s(φ)",
                 ref.relative_viscosity_boyer, _lesson10_phi, rtol=1e-12,
                 hint="η_s = 1 + (5/2) φ/(1 − φ/φ_c) + μ_c (φ/(φ_c − φ))², μ_c = μ_1 + (μ_2 − μ_1)/(1 + I_0 φ²/(φ_c − φ)²), "
                      "φ_c = 0.585, μ_1 = 0.32, μ_2 = 0.7, I_0 = 0.005."),
        Exercise(10, "plate_traction", "the top plate's traction in a gap between plates (drag form)",
                 ref.plate_traction, _lesson10_traction, rtol=1e-12,
                 hint="σ = ηγ̇(1 + 5φ/2) + (1/V) Σ [F_x y − T_z/2] + F_top/A with the one-body drag F_x = −6πηa u_x, "
                      "T_z = −8πηa³ ω_z (velocities and spins are the fluctuations), V = L_x L_y L_z, A = L_x L_z: "
                      "a force at height y reaches the top plate in the share y/H."),
    ],
}


def lesson_numbers() -> list[int]:
    return sorted(EXERCISES)
