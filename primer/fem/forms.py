r"""Weak forms of axisymmetric flow in the meridian plane (r, z), written like the maths.

Every volume integral carries the weight r (dV = 2π r dr dz; the common 2π is dropped here and put
back in the torque). ``w.x[0]`` is r, ``w.x[1]`` is z.

Swirl (torsional) flow, v = v_θ(r, z) e_θ. The two non-zero rate-of-strain components are
    s_r = r ∂(v/r)/∂r = ∂v/∂r - v/r,    s_z = ∂v/∂z,    γ̇ = sqrt(2 D:D) = sqrt(s_r² + s_z²),
so that τ_rθ = η s_r, τ_θz = η s_z and the weak form of ρ ∂v/∂t = r⁻² ∂(r² τ_rθ)/∂r + ∂τ_θz/∂z is
    ∫ ρ ∂v/∂t w r + ∫ η(γ̇) (s_r(v) s_r(w) + s_z(v) s_z(w)) r = 0.
Its natural boundary condition on the rim is τ_rθ = 0 (traction free), *not* ∂v/∂r = 0.

Full flow with swirl, u = (u_r, u_θ, u_z): the rate of deformation in the cylindrical basis is
    D_rr = ∂u_r/∂r, D_θθ = u_r/r, D_zz = ∂u_z/∂z, D_rz = (∂u_r/∂z + ∂u_z/∂r)/2,
    D_rθ = (∂u_θ/∂r - u_θ/r)/2, D_θz = (∂u_θ/∂z)/2,
div u = ∂u_r/∂r + u_r/r + ∂u_z/∂z, and (a·∇)b carries the curvature terms -a_θ b_θ/r and +a_θ b_r/r.
"""
from __future__ import annotations

import numpy as np
from skfem import BilinearForm, Functional, LinearForm
from skfem.helpers import ddot

TINY_RATE = 1e-300   # γ̇ is clamped here before dividing: dη/dγ̇ / γ̇ stays finite for every law


# --- swirl helpers --------------------------------------------------------------------------------

def swirl_strain(v, r):
    """(s_r, s_z) = (∂v/∂r - v/r, ∂v/∂z) of a scalar field v(r, z)."""
    return np.array([v.grad[0] - v / r, v.grad[1]])


def swirl_fields(basis, law, x) -> dict:
    """Iterate and viscosity at the quadrature points of ``basis``: the extra parameters of the forms.

    Returns v_h (the field x), eta = η(γ̇) [Pa s] and deta = (dη/dγ̇)/γ̇ [Pa s³] so that the forms below
    stay plain algebra (skfem passes arrays, not Python objects, into forms).
    """
    v_h = basis.interpolate(x)
    r = basis.global_coordinates()[0]
    s = swirl_strain(v_h, r)
    rate = np.sqrt(np.sum(s * s, axis=0))
    return {"v_h": v_h, "eta": law.viscosity(rate),
            "deta": law.viscosity_derivative(rate) / np.maximum(rate, TINY_RATE)}


def _s(w):
    return swirl_strain(w.v_h, w.x[0])


@LinearForm
def swirl_viscous_residual(w_, w):
    """∫ η(γ̇(v_h)) s(v_h)·s(w) r."""
    r = w.x[0]
    return w.eta * np.sum(_s(w) * swirl_strain(w_, r), axis=0) * r


@BilinearForm
def swirl_viscous_jacobian(dv, w_, w):
    """Derivative of the viscous residual: ∫ [η s(δv)·s(w) + (η'/γ̇) (s·s(δv)) (s·s(w))] r."""
    r = w.x[0]
    s, s_dv, s_w = _s(w), swirl_strain(dv, r), swirl_strain(w_, r)
    return (w.eta * np.sum(s_dv * s_w, axis=0)
            + w.deta * np.sum(s * s_dv, axis=0) * np.sum(s * s_w, axis=0)) * r


@BilinearForm
def swirl_mass(v, w_, w):
    """∫ ρ v w r (ρ passed as ``density``)."""
    return w.density * v * w_ * w.x[0]


@LinearForm
def swirl_slip_residual(w_, w):
    """Rim term of the 'slip' condition ∂v/∂r = 0, i.e. τ_rθ = -η v/R: ∫_rim η v w dz."""
    return w.eta * w.v_h * w_


@BilinearForm
def swirl_slip_jacobian(dv, w_, w):
    return (w.eta * dv + w.deta * np.sum(_s(w) * swirl_strain(dv, w.x[0]), axis=0) * w.v_h) * w_


@Functional
def swirl_torque(w):
    """∫ r · τ_θz · r dr on a facet set (Eq 7 with R = r e_r, n = e_z, without 2π); τ_θz = η ∂v/∂z."""
    return w.x[0] ** 2 * w.eta * w.v_h.grad[1]


# --- full axisymmetric flow with swirl -----------------------------------------------------------

def strain_rate(u, r):
    """Rate-of-deformation tensor D (3 × 3, cylindrical r, θ, z) of a vector field u = (u_r, u_θ, u_z)."""
    (ur, ut, uz), g = u, u.grad
    zero = np.zeros_like(ur)
    drt = 0.5 * (g[1][0] - ut / r)
    drz = 0.5 * (g[0][1] + g[2][0])
    dtz = 0.5 * g[1][1]
    return np.array([[g[0][0], drt, drz],
                     [drt, ur / r, dtz],
                     [drz, dtz, g[2][1]]]) + zero


def divergence(u, r):
    """div u = ∂u_r/∂r + u_r/r + ∂u_z/∂z."""
    return u.grad[0][0] + u[0] / r + u.grad[2][1]


def convection(a, b, r):
    """(a·∇)b in cylindrical coordinates, with the curvature terms -a_θ b_θ/r and +a_θ b_r/r."""
    ar, at, az = a
    br, bt, bz = b
    gb = b.grad
    return np.array([ar * gb[0][0] + az * gb[0][1] - at * bt / r,
                     ar * gb[1][0] + az * gb[1][1] + at * br / r,
                     ar * gb[2][0] + az * gb[2][1]])


def ns_fields(basis, law, x, sub_bases=None) -> dict:
    """Iterate (u_h, p_h) and viscosity at the quadrature points of the Taylor–Hood ``basis``.

    sub_bases: the (velocity, pressure) bases on the same points; needed for a FacetBasis, whose
    ``split_bases`` forgets the facet subset.
    """
    ubasis, pbasis = basis.split_bases() if sub_bases is None else sub_bases
    iu, ip = basis.split_indices()
    xu, xp = x[iu], x[ip]
    u_h = ubasis.interpolate(xu)
    D = strain_rate(u_h, basis.global_coordinates()[0])
    rate = np.sqrt(2.0 * ddot(D, D))
    return {"u_h": u_h, "p_h": pbasis.interpolate(xp), "eta": law.viscosity(rate),
            "deta": law.viscosity_derivative(rate) / np.maximum(rate, TINY_RATE)}


@LinearForm
def ns_residual(v, q, w):
    """∫ [ρ (u·∇)u·v + 2η D(u):D(v) - p div v - q div u] r, at the iterate (u_h, p_h)."""
    r = w.x[0]
    u, p = w.u_h, w.p_h
    return (w.density * np.sum(convection(u, u, r) * v, axis=0)
            + 2.0 * w.eta * ddot(strain_rate(u, r), strain_rate(v, r))
            - p * divergence(v, r) - q * divergence(u, r)) * r


@BilinearForm
def ns_jacobian(du, dp, v, q, w):
    """Derivative of :func:`ns_residual` in the direction (δu, δp)."""
    r = w.x[0]
    u = w.u_h
    D, Ddu, Dv = strain_rate(u, r), strain_rate(du, r), strain_rate(v, r)
    return (w.density * np.sum((convection(du, u, r) + convection(u, du, r)) * v, axis=0)
            + 2.0 * w.eta * ddot(Ddu, Dv) + 4.0 * w.deta * ddot(D, Ddu) * ddot(D, Dv)
            - dp * divergence(v, r) - q * divergence(du, r)) * r


@Functional
def ns_torque(w):
    """∫ r · τ_θz · r dr on a facet set (Eq 7 without 2π); τ_θz = η ∂u_θ/∂z."""
    return w.x[0] ** 2 * w.eta * w.u_h.grad[1][1]


@LinearForm
def ns_torque_weights(v, q, w):
    """The vector g with g·x = :func:`ns_torque` at unit viscosity: ∫ r² ∂v_θ/∂z dr on a facet set
    (Eq 7 is linear in u for a Newtonian fluid, T = 2π η g·x)."""
    return w.x[0] ** 2 * v.grad[1][1]


# --- data: body forces and boundary tractions (manufactured solutions, coupling sources) ----------

@LinearForm
def swirl_load(w_, w):
    """∫ f w r: a body force f [N/m³] (θ-component), or on a facet basis a traction [Pa]."""
    return w.f * w_ * w.x[0]


@LinearForm
def ns_load(v, q, w):
    """∫ f·v r for f = (f_r, f_θ, f_z) [N/m³] (or tractions [Pa] on a facet basis), and ∫ g q r for a mass source g [1/s]."""
    return (w.f_r * v[0] + w.f_t * v[1] + w.f_z * v[2] + w.g * q) * w.x[0]
