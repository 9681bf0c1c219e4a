"""Vectorised assembly of the Navier–Stokes residual and Jacobian (the same maths as ``forms``).

skfem's ``BilinearForm`` calls the form once per pair of local basis functions: 21 × 21 = 441 calls
for Taylor–Hood with three velocity components, each rebuilding the strain tensors. Here the
basis-function features (D(φᵢ), φᵢ, div φᵢ, ψᵢ) are computed once per mesh and every term becomes a
batched matrix product over elements. ``tests/test_fem_navier_stokes.py`` checks that both give the
same matrix and vector to round-off; ``benchmarks/single_phase.py`` reports the speed-up.
"""
from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from skfem.element import DiscreteField
from skfem.helpers import ddot

from .forms import TINY_RATE, convection, divergence, strain_rate


class TaylorHoodFeatures:
    """Per-element, per-quadrature-point features of every local basis function of a Taylor–Hood basis."""

    def __init__(self, basis):
        self.basis = basis
        u_fields = [f[0] for f in basis.basis]
        p_fields = [f[1] for f in basis.basis]
        self.r = basis.global_coordinates()[0]          # (e, q)
        self.weight = basis.dx * self.r                        # dV / 2π
        phi = DiscreteField(value=np.stack([np.asarray(f) for f in u_fields], axis=1),   # (3, N, e, q)
                            grad=np.stack([f.grad for f in u_fields], axis=2))          # (3, 2, N, e, q)
        self.phi = phi
        self.D = strain_rate(phi, self.r)                      # (3, 3, N, e, q)
        self.div = divergence(phi, self.r)                     # (N, e, q)
        self.psi = np.stack([np.asarray(f) for f in p_fields])       # (N, e, q)
        self.dofs = basis.element_dofs                         # (N, e)

    # -- helpers -------------------------------------------------------------------------------
    @staticmethod
    def _by_element(a, ncomp_axes):
        """(comp..., N, e, q) -> (e, N, comp·q)."""
        n = a.shape[ncomp_axes]
        a = np.moveaxis(a.reshape((-1,) + a.shape[ncomp_axes:]), 0, 2)   # (N, e, C, q)
        return np.transpose(a, (1, 0, 2, 3)).reshape(a.shape[1], n, -1)

    def _matrix(self, local):
        rows = np.broadcast_to(self.dofs.T[:, :, None], local.shape)
        cols = np.broadcast_to(self.dofs.T[:, None, :], local.shape)
        N = self.basis.N
        return coo_matrix((local.ravel(), (rows.ravel(), cols.ravel())), shape=(N, N)).tocsr()

    def _vector(self, local):
        return np.bincount(self.dofs.T.ravel(), local.ravel(), minlength=self.basis.N)

    # -- the operators -------------------------------------------------------------------------
    def state(self, law, x):
        iu, ip = self.basis.split_indices()
        ub, pb = self.basis.split_bases()
        u = ub.interpolate(x[iu])
        p = pb.interpolate(x[ip])
        D = strain_rate(u, self.r)
        rate = np.sqrt(2.0 * ddot(D, D))
        eta = law.viscosity(rate)
        deta = law.viscosity_derivative(rate) / np.maximum(rate, TINY_RATE)
        return u, p, D, eta, deta

    def residual(self, law, density, x):
        """Same vector as ``forms.ns_residual``."""
        u, p, D, eta, deta = self.state(law, x)
        w = self.weight
        conv = convection(u, u, self.r)                                    # (3, e, q)
        local = (density * np.einsum("ceq,cneq->neq", conv, np.asarray(self.phi))
                 + 2.0 * eta * np.einsum("abeq,abneq->neq", D, self.D)
                 - np.asarray(p) * self.div - self.psi * divergence(u, self.r)) * w
        return self._vector(local.sum(axis=2).T)

    def jacobian(self, law, density, x):
        """Same matrix as ``forms.ns_jacobian``: rows test functions, columns trial functions."""
        u, p, D, eta, deta = self.state(law, x)
        w = self.weight
        E = lambda a, k: self._by_element(a, k)
        Dphi = E(self.D, 2)                                               # (e, N, 9q)
        local = (Dphi * np.tile(2.0 * eta * w, 9)[:, None, :]) @ np.transpose(Dphi, (0, 2, 1))
        if np.any(deta != 0.0):
            DD = E(np.einsum("abeq,abneq->neq", D, self.D)[None], 1)       # (e, N, q)
            local += (DD * (4.0 * deta * w)[:, None, :]) @ np.transpose(DD, (0, 2, 1))
        if density != 0.0:
            phi = self.phi
            C = convection(phi, u, self.r) + convection(u, phi, self.r)   # (3, N, e, q) trial
            V = E(np.asarray(phi), 1)
            local += (V * np.tile(density * w, 3)[:, None, :]) @ np.transpose(E(C, 1), (0, 2, 1))
        div, psi = E(self.div[None], 1), E(self.psi[None], 1)
        local -= (div * w[:, None, :]) @ np.transpose(psi, (0, 2, 1))
        local -= (psi * w[:, None, :]) @ np.transpose(div, (0, 2, 1))
        return self._matrix(local)
