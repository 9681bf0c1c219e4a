r"""The volume-averaged fluid: Navier–Stokes set II / CFDEM "model A" (paper Eqs 26–28), axisymmetric.

Unknowns (u_r, u_θ, u_z, p) on the Taylor–Hood mesh of :mod:`primer.fem.navier_stokes`, fields
azimuthally averaged (the particles are 3-D; the fluid sees their ring average). With the void
fraction ε(r, z) (P1, from :mod:`.kernel`) the momentum and continuity equations read

    ρ ε (∂u/∂t + u·∇u) = -ε ∇p + ε ∇·τ - F_pf,        ∂ε/∂t + ∇·(ε u) = 0,

and their weak forms (weight r, 2π dropped as everywhere in primer.fem) are

    ∫ ρ ε (δ_t u + u·∇u)·v + ∫ 2η ε D(u):D(v) + ∫ 2η (D(u)·∇ε)·v
      - ∫ p (ε div v + v·∇ε) + (drag) = 0,      - ∫ q (ε div u + u·∇ε + ∂ε/∂t) = 0,

from ε∇·τ = ∇·(ετ) - τ·∇ε and ε∇p = ∇(εp) - p∇ε integrated by parts (the natural conditions are
then ε τ·n = 0 and ε p n = 0 where nothing is prescribed). The drag is implicit in u: the fluid
loses Σᵢ βᵢ (ũᵢ - vᵢ) sᵢ with ũᵢ = Σⱼ sᵢⱼ uⱼ (see :mod:`.kernel`), i.e. the symmetric operator
C = Σᵢ βᵢ sᵢ sᵢᵀ on the velocity vertex DOFs minus the load Σᵢ βᵢ vᵢ sᵢ. With ε ≡ 1 and no
particles the forms reduce to :func:`primer.fem.forms.ns_residual` (tested).
"""
from __future__ import annotations

import numpy as np
from scipy.sparse import csr_matrix
from skfem import Basis, BilinearForm, ElementTriP1, LinearForm
from skfem.helpers import ddot

from ..fem.fast import weak_sum
from ..fem.forms import TINY_RATE, convection, divergence, strain_rate


def _eps_terms(w):
    eps = w.eps
    return np.asarray(eps), eps.grad[0], eps.grad[1]


@LinearForm
def vans_residual(v, q, w):
    r = w.x[0]
    eps, er, ez = _eps_terms(w)
    u, p = w.u_h, w.p_h
    D = strain_rate(u, r)
    tau_grad_eps = 2.0 * w.eta * np.array([D[0, 0] * er + D[0, 2] * ez, D[1, 0] * er + D[1, 2] * ez,
                                           D[2, 0] * er + D[2, 2] * ez])
    inertia = w.density * eps * (convection(u, u, r) + (np.asarray(u) - np.asarray(w.u_old)) * w.inv_dt)
    return (np.sum((inertia + tau_grad_eps) * v, axis=0)
            + 2.0 * w.eta * eps * ddot(D, strain_rate(v, r))
            - p * (eps * divergence(v, r) + v[0] * er + v[2] * ez)
            - q * (eps * divergence(u, r) + u[0] * er + u[2] * ez + w.deps_dt)) * r


@BilinearForm
def vans_jacobian(du, dp, v, q, w):
    r = w.x[0]
    eps, er, ez = _eps_terms(w)
    u = w.u_h
    D, Ddu, Dv = strain_rate(u, r), strain_rate(du, r), strain_rate(v, r)
    tau_grad_eps = 2.0 * w.eta * np.array([Ddu[0, 0] * er + Ddu[0, 2] * ez, Ddu[1, 0] * er + Ddu[1, 2] * ez,
                                           Ddu[2, 0] * er + Ddu[2, 2] * ez])
    # the η'(γ̇) part of the viscous derivative (zero for a Newtonian fluid)
    dtau = 4.0 * w.deta * ddot(D, Ddu)
    tau_grad_eps += dtau * np.array([D[0, 0] * er + D[0, 2] * ez, D[1, 0] * er + D[1, 2] * ez,
                                     D[2, 0] * er + D[2, 2] * ez])
    inertia = w.density * eps * (convection(du, u, r) + convection(u, du, r) + np.asarray(du) * w.inv_dt)
    return (np.sum((inertia + tau_grad_eps) * v, axis=0)
            + eps * (2.0 * w.eta * ddot(Ddu, Dv) + dtau * ddot(D, Dv))
            - dp * (eps * divergence(v, r) + v[0] * er + v[2] * ez)
            - q * (eps * divergence(du, r) + du[0] * er + du[2] * ez)) * r


class VolumeAveragedFluid:
    """The VANS residual and Jacobian on a :class:`primer.fem.NavierStokesDiscretisation`.

    ``eps`` (vertex values), ``deps_dt`` (vertex values, 1/s), ``u_old`` (DOF vector) and ``dt``
    are set by the coupled driver before each solve; ``drag`` is (C, load) on the full DOF vector.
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
        self.drag = (csr_matrix((ns_discretisation.basis.N, ns_discretisation.basis.N)), np.zeros(ns_discretisation.basis.N))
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

    # the inputs the driver sets before each solve; their fields at the quadrature points are
    # interpolated once per solve, not once per residual
    def _input(name):
        def get(self):
            return self.__dict__["_" + name]

        def set(self, value):
            self.__dict__["_" + name] = value
            self._at_points.pop(name, None)
        return property(get, set)

    eps = _input("eps")            # void fraction at the mesh vertices
    deps_dt = _input("deps_dt")    # its rate [1/s] at the mesh vertices
    u_old = _input("u_old")        # the DOF vector of the previous time level
    del _input

    def _interpolated(self, name):
        if name not in self._at_points:
            value = getattr(self, name)
            self._at_points[name] = (self.d.features.interpolate(value)[0] if name == "u_old"
                                     else self.p1.interpolate(value))
        return self._at_points[name]

    def _fields(self, x):
        F = self.d.features
        u, p = F.interpolate(x)
        D = strain_rate(u, F.r)
        rate = np.sqrt(2.0 * ddot(D, D))
        return {"u_h": u, "p_h": p, "u_old": self._interpolated("u_old"), "D": D,
                "eta": self.law.viscosity(rate),
                "deta": self.law.viscosity_derivative(rate) / np.maximum(rate, TINY_RATE),
                "eps": self._interpolated("eps"), "deps_dt": self._interpolated("deps_dt"),
                "density": self.density, "inv_dt": 0.0 if not np.isfinite(self.dt) else 1.0 / self.dt}

    assembly = "fast"   # or "forms": the decorated forms above, the readable reference

    def residual(self, x):
        C, load = self.drag
        if self.assembly == "forms":
            f = self._fields(x)
            del f["D"]
            return vans_residual.assemble(self.d.basis, **f) + C @ x - load
        return self._fast(x, jacobian=False) + C @ x - load

    def jacobian(self, x):
        if self.assembly == "forms":
            f = self._fields(x)
            del f["D"]
            return vans_jacobian.assemble(self.d.basis, **f) + self.drag[0]
        return self._fast(x, jacobian=True) + self.drag[0]

    def _fast(self, x, jacobian):
        """The same forms as batched matrix products over elements (see primer.fem.fast)."""
        F = self.d.features
        f = self._fields(x)
        w = F.weight
        eps = np.asarray(f["eps"])
        er, ez = f["eps"].grad[0], f["eps"].grad[1]
        eta, deta, rho = f["eta"], f["deta"], self.density
        u = f["u_h"]
        r = F.r
        e, n = F.V.shape[:2]
        D6 = F.D.reshape(e, n, 3, 3, -1)
        V = F.V
        # test features: v·∇ε and ε div v + v·∇ε
        v_grad_eps = V[:, :, 0] * er[:, None] + V[:, :, 2] * ez[:, None]             # (e, N, q)
        div_eps = eps[:, None] * F.div[:, :, 0] + v_grad_eps                           # (e, N, q)
        D0 = f["D"]                                                                   # (3, 3, e, q)
        g0 = np.array([D0[k, 0] * er + D0[k, 2] * ez for k in range(3)])             # D(u)·∇ε, (3, e, q)
        if not jacobian:
            p = np.asarray(f["p_h"])
            div_u_eps = eps * divergence(u, r) + u[0] * er + u[2] * ez + np.asarray(f["deps_dt"])
            inertia = rho * eps * (np.asarray(convection(u, u, r)) + (np.asarray(u) - np.asarray(f["u_old"])) * f["inv_dt"])
            force = inertia + 2.0 * eta * g0                                          # (3, e, q)
            local = (weak_sum(V, force, w) + weak_sum(F.D, (2.0 * D0 * (eta * eps)).reshape(9, e, -1), w)
                     - ((div_eps * p[:, None] + F.psi[:, :, 0] * div_u_eps[:, None]) * w[:, None]).sum(axis=2))
            return F._vector(local)
        pair = F._pair
        K = pair(F.D, F.D, (2.0 * eta * eps * w)[:, None, None, :])
        G = D6[:, :, :, 0] * er[:, None, None] + D6[:, :, :, 2] * ez[:, None, None]   # (e, N, 3, q) trial D(φ)·∇ε
        K += pair(V, G, (2.0 * eta * w)[:, None, None, :])
        if np.any(deta != 0.0):
            DD = np.einsum("enabq,abeq->enq", D6, D0)[:, :, None, :]
            K += pair(DD, DD, (4.0 * deta * eps * w)[:, None, None, :])
            Vg = np.einsum("encq,ceq->enq", V, g0)[:, :, None, :]
            K += pair(Vg, DD, (4.0 * deta * w)[:, None, None, :])
        if rho != 0.0:
            C = convection(F.phi, u, r) + convection(u, F.phi, r)                     # (3, N, e, q)
            C = F._element_major(np.asarray(C)) + V * f["inv_dt"]
            K += pair(V, C, (rho * eps * w)[:, None, None, :])
        K -= pair(div_eps[:, :, None, :], F.psi, w[:, None, None, :])
        K -= pair(F.psi, div_eps[:, :, None, :], w[:, None, None, :])
        return F._matrix(K)

    def vertex_velocity(self, x):
        """(n_vertices, 3) fluid velocity (u_r, u_θ, u_z) at the mesh vertices [m/s]."""
        return np.column_stack([x[d] for d in self.vertex_dofs])
