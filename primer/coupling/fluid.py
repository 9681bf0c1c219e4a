r"""The volume-averaged fluid: Navier–Stokes set II / CFDEM "model A" (paper Eqs 26–28), axisymmetric.

Unknowns (u_r, u_θ, u_z, p) on the Taylor–Hood mesh of :mod:`primer.fem.navier_stokes`, fields
azimuthally averaged (the particles are 3-D; the fluid sees their ring average). With the void
fraction ε(r, z) (P1, from :mod:`.kernel`) the momentum and continuity equations read

    ρ ε (∂u/∂t + u·∇u) = -ε ∇p + ε ∇·τ - F_pf,        ∂ε/∂t + ∇·(ε u) = 0,

and their weak forms (weight r, 2π dropped as everywhere in primer.fem) are

    ∫ ρ ε (δ_t u + u·∇u)·v + ∫ 2η ε D(u):D(v) + ∫ 2η (D(u)·∇ε)·v
      - ∫ p (ε div v + v·∇ε) + (drag) = 0,      - ∫ q (ε div u + u·∇ε + ∂ε/∂t) = 0,

from ε∇·τ = ∇·(ετ) - τ·∇ε and ε∇p = ∇(εp) - p∇ε integrated by parts (the natural conditions are
then ε τ·n = 0 and ε p n = 0 where nothing is prescribed). ``VolumeAveragedFluid.viscous_stress =
"div_eps_tau"`` drops the τ·∇ε term: the viscous term is then ∇·(ε τ), as CFDEM assembles it
(:data:`VISCOUS_STRESS_FORMS`). ``momentum_set = "I"`` takes ε off the stress terms (-∇p + ∇·τ; :data:`MOMENTUM_SETS`)
and returns the particles' pressure-gradient and viscous forces to the fluid as ``exchange_load``. The drag is
implicit in u: the fluid
loses Σᵢ βᵢ (ũᵢ - vᵢ) sᵢ with ũᵢ = Σⱼ sᵢⱼ uⱼ (see :mod:`.kernel`), i.e. the symmetric operator
C = Σᵢ βᵢ sᵢ sᵢᵀ on the velocity vertex DOFs minus the load Σᵢ βᵢ vᵢ sᵢ. With ε ≡ 1 and no
particles the forms reduce to :func:`primer.fem.forms.ns_residual` (tested).

Two assemblies of the same forms: ``assembly = "forms"``, the decorated skfem forms below (the
readable reference), and the default ``"fast"``, three numba kernels (:func:`_vans_points`,
:func:`_vans_residual`, :func:`_vans_jacobian`) that loop over elements and quadrature points with
the per-element basis tables of :class:`_Tables`. A vector test function v = φ e_c (one cylindrical
component c) enters every velocity term of the residual as a φ + b ∂φ/∂r + d ∂φ/∂z, so the kernels
form the three coefficients (a_c, b_c, d_c) per point once and test all local functions with them;
the Jacobian does the same for the linearised integrand of each trial function.
``tests/test_coupling_laws.py`` checks that both assemblies agree to round-off.
"""
from __future__ import annotations

from functools import cached_property

import numpy as np
from numba import njit
from skfem import Basis, BilinearForm, ElementTriP1, LinearForm
from skfem.element import DiscreteField
from skfem.helpers import ddot

from ..fem.forms import TINY_RATE, convection, divergence, strain_rate
from .forces import DragOperator


VISCOUS_STRESS_FORMS = {"eps_div_tau": 1.0, "div_eps_tau": 0.0}
"""The viscous term of the momentum equation and the weight of its τ·∇ε part in the weak form:
``"eps_div_tau"`` ε ∇·τ, set II as the paper prints Eq 27 (= ∇·(ετ) - τ·∇ε); ``"div_eps_tau"`` ∇·(ε τ), what
CFDEM's solvers assemble (``cfdemCloud::divVoidfractionTau``, the Laplacian of ε ν u), without the τ·∇ε body
force. They differ only where ε varies."""

MOMENTUM_SETS = {"II": 1.0, "I": 0.0}
"""The momentum equation's set (the names of Zhou et al. 2010, the paper's ref. 47; set II is its "form A") and
whether ε multiplies its
stress terms: set II (the paper's Eq 27) ρ ε (∂u/∂t + u·∇u) = -ε ∇p + ε ∇·τ - F_II with F_II the drag only; set I
ρ ε (∂u/∂t + u·∇u) = -∇p + ∇·τ - F_I, where F_I also carries the particles' -V∇p and -V∇·τ (Eqs 34-35) back
to the fluid. With Σ V_i spread as the solid fraction 1 - ε their pressure terms are the same in the continuum
(-∇p + (1 - ε) ∇p = -ε ∇p); their viscous terms only with the physical sign of the particles' force, +V∇·τ: with
Eq 35's printed -V∇·τ (what :mod:`.forces` applies) set I's fluid has (2 - ε) ∇·τ. Discretely they also differ
where ε and the fields vary over a kernel width."""


def _eps_terms(w):
    eps = w.eps
    return np.asarray(eps), eps.grad[0], eps.grad[1]


def _stress_eps_terms(w):
    """The void fraction that multiplies the stress terms (pressure and viscous) and its gradient: ε in set II,
    1 in set I (``w.stress_weight`` 1 or 0, :data:`MOMENTUM_SETS`)."""
    eps, er, ez = _eps_terms(w)
    k = w.stress_weight
    return k * eps + (1.0 - k), k * er, k * ez


@LinearForm
def vans_residual(v, q, w):
    r = w.x[0]
    eps, eps_r, eps_z = _eps_terms(w)
    es, er, ez = _stress_eps_terms(w)
    u, p = w.u_h, w.p_h
    D = strain_rate(u, r)
    tau_grad_eps = w.grad_eps_weight * 2.0 * w.eta * np.array([D[0, 0] * er + D[0, 2] * ez, D[1, 0] * er + D[1, 2] * ez,
                                                               D[2, 0] * er + D[2, 2] * ez])
    inertia = w.density * eps * (convection(u, u, r) + (np.asarray(u) - np.asarray(w.u_old)) * w.inv_dt)
    return (np.sum((inertia + tau_grad_eps) * v, axis=0)
            + 2.0 * w.eta * es * ddot(D, strain_rate(v, r))
            - p * (es * divergence(v, r) + v[0] * er + v[2] * ez)
            - q * (eps * divergence(u, r) + u[0] * eps_r + u[2] * eps_z + w.deps_dt)) * r


@BilinearForm
def vans_jacobian(du, dp, v, q, w):
    r = w.x[0]
    eps, eps_r, eps_z = _eps_terms(w)
    es, er, ez = _stress_eps_terms(w)
    u = w.u_h
    D, Ddu, Dv = strain_rate(u, r), strain_rate(du, r), strain_rate(v, r)
    tau_grad_eps = 2.0 * w.eta * np.array([Ddu[0, 0] * er + Ddu[0, 2] * ez, Ddu[1, 0] * er + Ddu[1, 2] * ez,
                                           Ddu[2, 0] * er + Ddu[2, 2] * ez])
    # the η'(γ̇) part of the viscous derivative (zero for a Newtonian fluid)
    dtau = 4.0 * w.deta * ddot(D, Ddu)
    tau_grad_eps += dtau * np.array([D[0, 0] * er + D[0, 2] * ez, D[1, 0] * er + D[1, 2] * ez,
                                     D[2, 0] * er + D[2, 2] * ez])
    tau_grad_eps *= w.grad_eps_weight
    inertia = w.density * eps * (convection(du, u, r) + convection(u, du, r) + np.asarray(du) * w.inv_dt)
    return (np.sum((inertia + tau_grad_eps) * v, axis=0)
            + es * (2.0 * w.eta * ddot(Ddu, Dv) + dtau * ddot(D, Dv))
            - dp * (es * divergence(v, r) + v[0] * er + v[2] * ez)
            - q * (eps * divergence(du, r) + du[0] * eps_r + du[2] * eps_z)) * r


# --- the fast assembly: numba kernels over elements ------------------------------------------------
#
# Tables (see _Tables): comp[n] ∈ {0, 1, 2} the cylindrical component (r, θ, z) of local velocity
# function n, 3 for a pressure function; val, dr, dz (E, N, Q) its value, ∂/∂r and ∂/∂z at the
# quadrature points; r, w (E, Q) the radius and the weight dx·r; dofs (N, E) the global DOFs.
# The loops are serial (no prange): the sums, hence the results, do not depend on the thread count.

@njit(cache=True)
def _p1_points(values, dofs, val, dr, dz):
    """A P1 field (vertex ``values``) at the quadrature points: value, ∂/∂r, ∂/∂z, each (E, Q)."""
    N, E = dofs.shape
    Q = val.shape[2]
    f, fr, fz = np.zeros((E, Q)), np.zeros((E, Q)), np.zeros((E, Q))
    for e in range(E):
        for n in range(N):
            xn = values[dofs[n, e]]
            for q in range(Q):
                f[e, q] += xn * val[e, n, q]
                fr[e, q] += xn * dr[e, n, q]
                fz[e, q] += xn * dz[e, n, q]
    return f, fr, fz


@njit(cache=True)
def _vans_points(x, dofs, comp, val, dr, dz, r):
    """u (3, E, Q), ∇u (3, 2, E, Q) (∂/∂r, ∂/∂z of u_r, u_θ, u_z), p (E, Q) of the DOF vector x at
    the quadrature points, and the shear rate γ̇ = sqrt(2 D:D) (E, Q)."""
    N, E = dofs.shape
    Q = val.shape[2]
    u, g, p = np.zeros((3, E, Q)), np.zeros((3, 2, E, Q)), np.zeros((E, Q))
    rate = np.empty((E, Q))
    for e in range(E):
        for n in range(N):
            xn = x[dofs[n, e]]
            c = comp[n]
            if c == 3:
                for q in range(Q):
                    p[e, q] += xn * val[e, n, q]
            else:
                for q in range(Q):
                    u[c, e, q] += xn * val[e, n, q]
                    g[c, 0, e, q] += xn * dr[e, n, q]
                    g[c, 1, e, q] += xn * dz[e, n, q]
        for q in range(Q):
            d_rr, d_tt, d_zz = g[0, 0, e, q], u[0, e, q] / r[e, q], g[2, 1, e, q]
            d_rt = 0.5 * (g[1, 0, e, q] - u[1, e, q] / r[e, q])
            d_rz = 0.5 * (g[0, 1, e, q] + g[2, 0, e, q])
            d_tz = 0.5 * g[1, 1, e, q]
            rate[e, q] = np.sqrt(2.0 * (d_rr * d_rr + d_tt * d_tt + d_zz * d_zz
                                        + 2.0 * (d_rt * d_rt + d_rz * d_rz + d_tz * d_tz)))
    return u, g, p, rate


@njit(cache=True)
def _vans_residual(dofs, comp, val, dr, dz, r, w, u, g, p, eta, eps, eps_r, eps_z, deps_dt, u_old,
                   rho, inv_dt, n_dofs, kg, ks):
    """The residual vector of :func:`vans_residual` (without the drag) at the fields u, g = ∇u, p
    of :func:`_vans_points`, viscosity eta and the void fraction ε, ∇ε, ∂ε/∂t at the points; ``kg`` the
    weight of the τ·∇ε term (1: ε ∇·τ, 0: ∇·(ε τ)); ``ks`` whether ε multiplies the stress terms, pressure and
    viscous (1: set II; 0: set I, where they are -∇p + ∇·τ): their void fraction is ks ε + 1 - ks."""
    N, E = dofs.shape
    Q = val.shape[2]
    out = np.zeros(n_dofs)
    # per component (r, θ, z, pressure) and point: the weighted coefficients of φ, ∂φ/∂r, ∂φ/∂z
    a, b, d = np.zeros((4, Q)), np.zeros((4, Q)), np.zeros((4, Q))
    for e in range(E):
        for q in range(Q):
            rq = r[e, q]
            ur, ut, uz = u[0, e, q], u[1, e, q], u[2, e, q]
            urr, urz, utr, utz, uzr, uzz = g[0, 0, e, q], g[0, 1, e, q], g[1, 0, e, q], g[1, 1, e, q], g[2, 0, e, q], g[2, 1, e, q]
            eps_q, p_q, eta_q = eps[e, q], p[e, q], eta[e, q]
            # the void fraction of the stress terms and its gradient (set I: 1 and 0)
            es, er, ez = ks * eps_q + (1.0 - ks), ks * eps_r[e, q], ks * eps_z[e, q]
            # D(u) and div u
            d_rr, d_tt, d_zz = urr, ur / rq, uzz
            d_rt, d_rz, d_tz = 0.5 * (utr - ut / rq), 0.5 * (urz + uzr), 0.5 * utz
            div_u = urr + ur / rq + uzz
            # inertia ρ ε (u·∇u + (u - uⁿ)/Δt), with the curvature terms of (u·∇)u
            m = rho * eps_q
            mt = m * inv_dt
            i0 = m * (ur * urr + uz * urz - ut * ut / rq) + mt * (ur - u_old[0, e, q])
            i1 = m * (ur * utr + uz * utz + ut * ur / rq) + mt * (ut - u_old[1, e, q])
            i2 = m * (ur * uzr + uz * uzz) + mt * (uz - u_old[2, e, q])
            # τ·∇ε with τ = 2η D(u)
            ke = kg * 2.0 * eta_q
            g0, g1, g2 = ke * (d_rr * er + d_rz * ez), ke * (d_rt * er + d_tz * ez), ke * (d_rz * er + d_zz * ez)
            f0, f1, f2 = i0 + g0, i1 + g1, i2 + g2         # what multiplies v
            ets = 2.0 * eta_q * es                         # ε τ = ets D(u), tested with D(v)
            pe = p_q * es                                  # p ε, tested with div v
            pe_r, pe_z = p_q * er, p_q * ez                # p ∇ε, tested with v
            cont = eps_q * div_u + ur * eps_r[e, q] + uz * eps_z[e, q] + deps_dt[e, q]
            wq = w[e, q]
            # v = φ e_r: D_rr = ∂φ/∂r, D_θθ = φ/r, D_rz = ∂φ/∂z / 2, div v = ∂φ/∂r + φ/r
            a[0, q], b[0, q], d[0, q] = (f0 + (ets * d_tt - pe) / rq - pe_r) * wq, (ets * d_rr - pe) * wq, ets * d_rz * wq
            # v = φ e_θ: D_rθ = (∂φ/∂r - φ/r)/2, D_θz = ∂φ/∂z / 2, div v = 0
            a[1, q], b[1, q], d[1, q] = (f1 - ets * d_rt / rq) * wq, ets * d_rt * wq, ets * d_tz * wq
            # v = φ e_z: D_zz = ∂φ/∂z, D_rz = ∂φ/∂r / 2, div v = ∂φ/∂z
            a[2, q], b[2, q], d[2, q] = (f2 - pe_z) * wq, ets * d_rz * wq, (ets * d_zz - pe) * wq
            # pressure test function ψ: -ψ (ε div u + u·∇ε + ∂ε/∂t)
            a[3, q] = -cont * wq
        for n in range(N):
            c = comp[n]
            s = 0.0
            for q in range(Q):
                s += a[c, q] * val[e, n, q] + b[c, q] * dr[e, n, q] + d[c, q] * dz[e, n, q]
            out[dofs[n, e]] += s
    return out


@njit(cache=True)
def _vans_jacobian(dofs, comp, val, dr, dz, r, w, u, g, eta, deta, eps, eps_r, eps_z, rho, inv_dt, kg, ks):
    """The element matrices (E, N, N) of :func:`vans_jacobian` (rows test, columns trial functions),
    deta = (dη/dγ̇)/γ̇; the other arguments as :func:`_vans_residual`."""
    N, E = dofs.shape
    Q = val.shape[2]
    K = np.zeros((E, N, N))
    # per trial function, test component and point: the weighted coefficients of φ, ∂φ/∂r, ∂φ/∂z
    a, b, d = np.zeros((N, 4, Q)), np.zeros((N, 4, Q)), np.zeros((N, 4, Q))
    du, dgr, dgz = np.zeros(3), np.zeros(3), np.zeros(3)     # the trial function's δu, ∂δu/∂r, ∂δu/∂z
    for e in range(E):
        for q in range(Q):
            rq, wq = r[e, q], w[e, q]
            ur, ut, uz = u[0, e, q], u[1, e, q], u[2, e, q]
            urr, urz, utr, utz, uzr, uzz = g[0, 0, e, q], g[0, 1, e, q], g[1, 0, e, q], g[1, 1, e, q], g[2, 0, e, q], g[2, 1, e, q]
            eps_q, eta_q = eps[e, q], eta[e, q]
            es, er, ez = ks * eps_q + (1.0 - ks), ks * eps_r[e, q], ks * eps_z[e, q]   # the stress terms' ε
            d_rr, d_tt, d_zz = urr, ur / rq, uzz
            d_rt, d_rz, d_tz = 0.5 * (utr - ut / rq), 0.5 * (urz + uzr), 0.5 * utz
            m = rho * eps_q
            mt = m * inv_dt
            for j in range(N):
                cj = comp[j]
                du[:] = 0.0
                dgr[:] = 0.0
                dgz[:] = 0.0
                dp = 0.0
                if cj == 3:
                    dp = val[e, j, q]
                else:
                    du[cj], dgr[cj], dgz[cj] = val[e, j, q], dr[e, j, q], dz[e, j, q]
                # D(δu), div δu
                s_rr, s_tt, s_zz = dgr[0], du[0] / rq, dgz[2]
                s_rt, s_rz, s_tz = 0.5 * (dgr[1] - du[1] / rq), 0.5 * (dgz[0] + dgr[2]), 0.5 * dgz[1]
                div_du = dgr[0] + du[0] / rq + dgz[2]
                # δτ = 2η D(δu) + 4 (η'/γ̇) (D:D(δu)) D
                dtau = 4.0 * deta[e, q] * (d_rr * s_rr + d_tt * s_tt + d_zz * s_zz
                                           + 2.0 * (d_rt * s_rt + d_rz * s_rz + d_tz * s_tz))
                t_rr, t_tt, t_zz = 2.0 * eta_q * s_rr + dtau * d_rr, 2.0 * eta_q * s_tt + dtau * d_tt, 2.0 * eta_q * s_zz + dtau * d_zz
                t_rt, t_rz, t_tz = 2.0 * eta_q * s_rt + dtau * d_rt, 2.0 * eta_q * s_rz + dtau * d_rz, 2.0 * eta_q * s_tz + dtau * d_tz
                # δ[ρ ε (u·∇u + u/Δt)] = ρ ε ((δu·∇)u + (u·∇)δu + δu/Δt)
                i0 = m * (du[0] * urr + du[2] * urz - du[1] * ut / rq + ur * dgr[0] + uz * dgz[0] - ut * du[1] / rq) + mt * du[0]
                i1 = m * (du[0] * utr + du[2] * utz + du[1] * ur / rq + ur * dgr[1] + uz * dgz[1] + ut * du[0] / rq) + mt * du[1]
                i2 = m * (du[0] * uzr + du[2] * uzz + ur * dgr[2] + uz * dgz[2]) + mt * du[2]
                gr, gz = kg * er, kg * ez
                f0, f1, f2 = i0 + t_rr * gr + t_rz * gz, i1 + t_rt * gr + t_tz * gz, i2 + t_rz * gr + t_zz * gz
                pe, pe_r, pe_z = dp * es, dp * er, dp * ez
                a[j, 0, q], b[j, 0, q], d[j, 0, q] = ((f0 + (es * t_tt - pe) / rq - pe_r) * wq,
                                                      (es * t_rr - pe) * wq, es * t_rz * wq)
                a[j, 1, q], b[j, 1, q], d[j, 1, q] = (f1 - es * t_rt / rq) * wq, es * t_rt * wq, es * t_tz * wq
                a[j, 2, q], b[j, 2, q], d[j, 2, q] = (f2 - pe_z) * wq, es * t_rz * wq, (es * t_zz - pe) * wq
                a[j, 3, q] = -(eps_q * div_du + du[0] * eps_r[e, q] + du[2] * eps_z[e, q]) * wq
        for i in range(N):
            c = comp[i]
            for j in range(N):
                s = 0.0
                for q in range(Q):
                    s += a[j, c, q] * val[e, i, q] + b[j, c, q] * dr[e, i, q] + d[j, c, q] * dz[e, i, q]
                K[e, i, j] = s
    return K


class _Tables:
    """Per-element basis tables of a Taylor–Hood basis for the kernels (structure of arrays): see the
    comment above :func:`_p1_points`. ``p1_*``: the same for the P1 void-fraction basis."""

    def __init__(self, features, p1):
        value, grad = features._phi_value, features._phi_grad        # (3, N, e, q), (3, 2, N, e, q)
        psi = features._psi_cneq[0]                                   # (N, e, q)
        n_local = value.shape[1]
        comp = np.full(n_local, 3, dtype=np.int64)
        for n in range(n_local):
            nonzero = [c for c in range(3) if np.any(value[c, n]) or np.any(grad[c, :, n])]
            if nonzero:
                assert len(nonzero) == 1 and not np.any(psi[n])
                comp[n] = nonzero[0]
        major = lambda a: np.ascontiguousarray(np.transpose(a, (1, 0, 2)))   # (N, e, q) -> (e, N, q)
        pick = lambda a: np.array([a[comp[n], n] if comp[n] < 3 else 0.0 * psi[n] for n in range(n_local)])
        self.comp = comp
        self.val = major(np.array([value[comp[n], n] if comp[n] < 3 else psi[n] for n in range(n_local)]))
        self.dr, self.dz = major(pick(grad[:, 0])), major(pick(grad[:, 1]))
        self.dofs = np.ascontiguousarray(features.dofs)
        self.r, self.w = np.ascontiguousarray(features.r), np.ascontiguousarray(features.weight)
        self.n_dofs = features.basis.N
        fields = p1.basis
        self.p1_dofs = np.ascontiguousarray(p1.element_dofs)
        self.p1_val = major(np.array([np.asarray(f[0]) for f in fields]))
        self.p1_dr = major(np.array([f[0].grad[0] for f in fields]))
        self.p1_dz = major(np.array([f[0].grad[1] for f in fields]))


class VolumeAveragedFluid:
    """The VANS residual and Jacobian on a :class:`primer.fem.NavierStokesDiscretisation`.

    ``eps`` (vertex values), ``deps_dt`` (vertex values, 1/s), ``u_old`` (DOF vector) and ``dt``
    are set by the coupled driver before each solve; ``drag`` is a :class:`~.forces.DragOperator`
    (C, load) on the full DOF vector.
    """

    def __init__(self, ns_discretisation, law, density):
        self.d = ns_discretisation
        self.law, self.density = law, density
        mesh = ns_discretisation.mesh
        self.p1 = Basis(mesh, ElementTriP1(), intorder=ns_discretisation.intorder)
        nv = mesh.p.shape[1]
        self._at_points = {}      # the inputs' fields at the quadrature points, fixed during a solve
        self.eps = np.ones(nv)
        self.deps_dt = np.zeros(nv)
        self.u_old = np.zeros(ns_discretisation.basis.N)
        self.dt = np.inf
        b = ns_discretisation.basis
        # the DOFs of each velocity component on the mesh vertices (ordered by vertex) and on the
        # midpoints of the mesh edges (ordered by edge, mesh.facets)
        comps = (ns_discretisation.radial_dofs, ns_discretisation.theta_dofs, ns_discretisation.axial_dofs)
        mid = 0.5 * (mesh.p[:, mesh.facets[0]] + mesh.p[:, mesh.facets[1]])
        self.vertex_dofs, self.edge_dofs = [], []
        for dofs in comps:
            key = {tuple(np.round(c, 14)): k for k, c in zip(dofs, b.doflocs[:, dofs].T)}
            self.vertex_dofs.append(np.array([key[tuple(np.round(c, 14))] for c in mesh.p.T]))
            self.edge_dofs.append(np.array([key[tuple(np.round(c, 14))] for c in mid.T]))
        self.drag = DragOperator.none(nv, self.vertex_dofs, b.N)
        # set I: the fluid's share of the particles' pressure-gradient and viscous forces, a residual term
        # (n_dofs,) on the velocity vertex DOFs held over a solve (see :func:`~.forces.exchange_load`)
        self.exchange_load = None

    # the inputs the driver sets before each solve; their fields at the quadrature points are
    # interpolated once per solve, not once per residual
    def _input(name):
        def get(self):
            return self.__dict__["_" + name]

        def set(self, value):
            self.__dict__["_" + name] = value
            self._at_points.pop(name, None)
            self._at_points.pop("kernel_inputs", None)
        return property(get, set)

    eps = _input("eps")            # void fraction at the mesh vertices
    deps_dt = _input("deps_dt")    # its rate [1/s] at the mesh vertices
    u_old = _input("u_old")        # the DOF vector of the previous time level
    del _input

    @cached_property
    def _tables(self):
        return _Tables(self.d.features, self.p1)

    def _interpolated(self, name):
        """An input's field at the quadrature points: ε and ∂ε/∂t (P1) as DiscreteFields with
        value and gradient, u_old as the array (3, e, q)."""
        if name not in self._at_points:
            T, value = self._tables, getattr(self, name)
            if name == "u_old":
                self._at_points[name] = _vans_points(np.asarray(value, dtype=float), T.dofs, T.comp, T.val,
                                                     T.dr, T.dz, T.r)[0]
            else:
                f, fr, fz = _p1_points(np.asarray(value, dtype=float), T.p1_dofs, T.p1_val, T.p1_dr, T.p1_dz)
                self._at_points[name] = DiscreteField(value=f, grad=np.array([fr, fz]))
        return self._at_points[name]

    def _void_fraction_fields(self):
        """(ε, ∂ε/∂t) at the quadrature points as DiscreteFields (value, grad): what both assemblies read."""
        return self._interpolated("eps"), self._interpolated("deps_dt")

    def _fields(self, x):
        F = self.d.features
        u, p = F.interpolate(x)
        D = strain_rate(u, F.r)
        rate = np.sqrt(2.0 * ddot(D, D))
        eps, deps_dt = self._void_fraction_fields()
        return {"u_h": u, "p_h": p, "u_old": DiscreteField(value=self._interpolated("u_old")),
                "eta": self.law.viscosity(rate),
                "deta": self.law.viscosity_derivative(rate) / np.maximum(rate, TINY_RATE),
                "eps": eps, "deps_dt": deps_dt,
                "density": self.density, "inv_dt": self._inv_dt(), "grad_eps_weight": self._grad_eps_weight,
                "stress_weight": self._stress_weight}

    @property
    def _grad_eps_weight(self) -> float:
        return VISCOUS_STRESS_FORMS[self.viscous_stress]

    @property
    def _stress_weight(self) -> float:
        return MOMENTUM_SETS[self.momentum_set]

    def _inv_dt(self):
        return 0.0 if not np.isfinite(self.dt) else 1.0 / self.dt

    assembly = "fast"   # or "forms": the decorated forms above, the readable reference
    viscous_stress = "eps_div_tau"   # or "div_eps_tau" (VISCOUS_STRESS_FORMS)
    momentum_set = "II"              # or "I" (MOMENTUM_SETS): set I also needs ``exchange_load``

    def residual(self, x):
        drag = self.drag
        if self.assembly == "forms":
            R = vans_residual.assemble(self.d.basis, **self._fields(x)) + drag.matrix @ x - drag.load
        else:
            R = self._fast(x, jacobian=False) + drag.apply(x) - drag.load
        return R if self.exchange_load is None else R + self.exchange_load

    def jacobian(self, x):
        if self.assembly == "forms":
            return vans_jacobian.assemble(self.d.basis, **self._fields(x)) + self.drag.matrix
        return self._fast(x, jacobian=True) + self.drag.matrix

    def _fast(self, x, jacobian):
        """The forms by the kernels: fields at the points, the law's η (and η'/γ̇), then the integrals."""
        T = self._tables
        u, g, p, rate = _vans_points(np.asarray(x, dtype=float), T.dofs, T.comp, T.val, T.dr, T.dz, T.r)
        eta = np.ascontiguousarray(self.law.viscosity(rate), dtype=float)
        e, er, ez, de = self._kernel_inputs()
        rho, inv_dt = float(self.density), self._inv_dt()
        if not jacobian:
            return _vans_residual(T.dofs, T.comp, T.val, T.dr, T.dz, T.r, T.w, u, g, p, eta, e, er, ez,
                                  de, self._interpolated("u_old"), rho, inv_dt, T.n_dofs, self._grad_eps_weight,
                                  self._stress_weight)
        deta = np.ascontiguousarray(self.law.viscosity_derivative(rate) / np.maximum(rate, TINY_RATE), dtype=float)
        K = _vans_jacobian(T.dofs, T.comp, T.val, T.dr, T.dz, T.r, T.w, u, g, eta, deta, e, er, ez, rho, inv_dt,
                           self._grad_eps_weight, self._stress_weight)
        return self.d.features._matrix(K)

    def _kernel_inputs(self):
        """ε, ∂ε/∂r, ∂ε/∂z and ∂ε/∂t at the quadrature points as contiguous (e, q) arrays, made once per solve."""
        if "kernel_inputs" not in self._at_points:
            shape = self._tables.r.shape
            at_points = lambda a: np.ascontiguousarray(np.broadcast_to(a, shape), dtype=float)
            eps, deps_dt = self._void_fraction_fields()
            self._at_points["kernel_inputs"] = tuple(at_points(a) for a in (np.asarray(eps), eps.grad[0], eps.grad[1],
                                                                         np.asarray(deps_dt)))
        return self._at_points["kernel_inputs"]

    def vertex_velocity(self, x):
        """(n_vertices, 3) fluid velocity (u_r, u_θ, u_z) at the mesh vertices [m/s]."""
        return np.column_stack([x[d] for d in self.vertex_dofs])
