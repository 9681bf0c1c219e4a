r"""Fluid → particle forces of the coupled model (paper Eqs 25, 29–35), in one place for every driver.

All vectors are in the local cylindrical basis (e_r, e_θ, e_z) at each particle [N] unless named
Cartesian; the fluid fields are axisymmetric, so ∂/∂θ = 0.

* drag ``β (ũ - v)`` with β from a drag law of :mod:`.drag` (implicit in the fluid, see :func:`drag_operator`);
* pressure gradient ``-V ∇p`` (Eq 34) from the P1 pressure's gradient in the particle's triangle;
* viscous force ``-V ∇·τ`` (Eq 35, the sign as the paper prints it; ``"physical"``: +V ∇·τ, see
  :data:`VISCOUS_FORCE_SIGNS`) with ∇·τ at the mesh vertices from the lumped weak divergence of the viscous
  stress, interpolated with the coupling weights;
* buoyancy ``ρ_f V g`` (the fluid pressure carries no hydrostatic part, so it is added here).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numba import njit
from scipy.sparse import csr_matrix

from ..rheology import Newtonian


def drag_coefficients(law, fluid_velocity, particle_velocity, void_fraction, diameter, viscosity, density):
    """β_i [kg/s] of every particle from the drag ``law`` at the slip |ũ - v| [m/s]."""
    slip = np.linalg.norm(fluid_velocity - particle_velocity, axis=1)
    return law(slip, diameter, void_fraction, viscosity, density)


HELD_DRAG_LIMIT = 2.0
"""The largest β Δt / m a drag held over Δt can have: the slip s = u - v it relaxes then changes over the step as
s ← (1 - β Δt / m) s, which grows in size above 2 (and changes sign above 1)."""
SLIP_GROWTH_LIMIT = 10.0
"""How far the held drag may amplify a particle's slip (the product of |1 - β Δt/m| over the coupling steps,
never below 1) before a run is stopped: a particle that crosses the limit of stability for a moment
(β Δt/m = 2.02 for one step is a growth of 2 %) is not an instability; β Δt/m = 3 reaches it in 4 steps."""


def held_drag_ratio(beta, mass, interval):
    """β_i Δt / m_i [-] of each particle for a drag held over ``interval`` Δt [s] (``force_update="held"``):
    the step over the particle's drag relaxation time m/β [s], to be below :data:`HELD_DRAG_LIMIT`."""
    return np.asarray(beta) * interval / np.asarray(mass)


def held_drag_growth(growth, ratio):
    """Each particle's slip amplification after one more coupling step [-]: ``growth`` × |1 - β Δt/m|, held at
    1 or more (a damped step cancels earlier growth, never more)."""
    return np.maximum(np.asarray(growth) * np.abs(1.0 - np.asarray(ratio)), 1.0)


def drag_force(beta, fluid_velocity, particle_velocity):
    """β (ũ - v) [N] on each particle."""
    return beta[:, None] * (fluid_velocity - particle_velocity)


@dataclass
class DragOperator:
    """The implicit drag of the fluid, ``C u - load`` with C = m Σ_i β_i s_i s_iᵀ on every velocity
    component's vertex DOFs and load = m Σ_i β_i v_i s_i, both times ``scale`` = m/2π (the weak forms drop
    2π); see :func:`drag_operator`. :meth:`apply` gives C x from the weights without forming C (a numba
    pass over the weights, what a residual needs); :attr:`matrix` assembles C (what a Jacobian needs) on
    first use.
    Unpacks as ``C, load = operator``."""

    weights: csr_matrix          # (n_particles, n_vertices) coupling weights s_i
    beta: np.ndarray             # (n_particles,) drag coefficients [kg/s]
    scale: float                 # m / 2π
    vertex_dofs: tuple           # the three components' DOF numbers per vertex
    n_dofs: int
    load: np.ndarray             # (n_dofs,)

    def apply(self, x):
        """C x (n_dofs,) without forming C: m/2π Σ_i β_i s_i (s_i · x) per velocity component."""
        out = np.zeros(self.n_dofs)
        if not self.beta.size:
            return out
        W, dofs = self.weights, self._dofs_by_vertex
        out[dofs] = _weighted_projection(W.indptr, W.indices, W.data, self.beta * self.scale, x[dofs])
        return out

    @cached_property
    def _dofs_by_vertex(self):
        return np.column_stack(self.vertex_dofs)          # (n_v, 3): each vertex's DOFs, once each

    @cached_property
    def matrix(self):
        """C (n_dofs, n_dofs) csr."""
        n, W = self.beta.size, self.weights
        block = ((W.T @ csr_matrix((self.beta, (np.arange(n), np.arange(n))), shape=(n, n))) @ W).tocoo()
        rows = np.concatenate([dofs[block.row] for dofs in self.vertex_dofs])
        cols = np.concatenate([dofs[block.col] for dofs in self.vertex_dofs])
        vals = np.tile(block.data * self.scale, len(self.vertex_dofs))
        return csr_matrix((vals, (rows, cols)), shape=(self.n_dofs, self.n_dofs))

    def __iter__(self):
        return iter((self.matrix, self.load))

    @classmethod
    def none(cls, n_vertices, vertex_dofs, n_dofs):
        """No particles: C = 0, load = 0."""
        return cls(csr_matrix((0, n_vertices)), np.zeros(0), 0.0, tuple(vertex_dofs), n_dofs, np.zeros(n_dofs))


@njit(cache=True)
def _weighted_projection(indptr, indices, data, coefficient, vertex_values):
    """Σ_i c_i s_i (s_i · f) (n_v, k) for CSR weights s_i (rows), c_i and vertex values f (n_v, k)."""
    out = np.zeros_like(vertex_values)
    k = vertex_values.shape[1]
    dot = np.empty(k)
    for i in range(indptr.size - 1):
        dot[:] = 0.0
        for m in range(indptr[i], indptr[i + 1]):
            for c in range(k):
                dot[c] += data[m] * vertex_values[indices[m], c]
        for m in range(indptr[i], indptr[i + 1]):
            w = data[m] * coefficient[i]
            for c in range(k):
                out[indices[m], c] += w * dot[c]
    return out


def drag_operator(weights, beta, particle_velocity, vertex_dofs, n_dofs, multiplicity=1) -> DragOperator:
    """The implicit drag of the fluid (a :class:`DragOperator`): C = m Σ_i β_i s_i s_iᵀ on every velocity
    component's vertex DOFs and the load m Σ_i β_i v_i s_i, both divided by 2π (the weak forms drop 2π).
    ``weights`` (n, n_v) are the coupling weights s_i, ``vertex_dofs`` the three components' DOF numbers
    per vertex, ``m`` (``multiplicity``) the number of copies each particle stands for (k in a sector of
    2π/k)."""
    scale = multiplicity / (2 * math.pi)
    load = np.zeros(n_dofs)
    for comp, dofs in enumerate(vertex_dofs):
        load[dofs] += (weights.T @ (beta * particle_velocity[:, comp])) * scale
    return DragOperator(weights, np.asarray(beta, float), scale, tuple(vertex_dofs), n_dofs, load)


def exchange_load(weights, particle_forces, vertex_dofs, n_dofs, multiplicity=1) -> np.ndarray:
    """The residual term (n_dofs,) of forces ``particle_forces`` (n, 3) [N] (local components) that the fluid
    returns to the particles, spread with the coupling ``weights`` s_i onto each component's vertex DOFs:
    m/2π Σ_i s_i F_i (the fluid receives -F_i; a residual holds what it loses, as the drag's C u - load).
    Set I's -V∇p - V∇·τ (:data:`~.fluid.MOMENTUM_SETS`); its sum over the vertices, times 2π, is m Σ_i F_i."""
    out = np.zeros(n_dofs)
    scale = multiplicity / (2 * math.pi)
    for comp, dofs in enumerate(vertex_dofs):
        out[dofs] += (weights.T @ particle_forces[:, comp]) * scale
    return out


def pressure_gradient_force(volume, pressure_gradient_rz):
    """-V ∇p [N] (local components) from (∂p/∂r, ∂p/∂z) (n, 2) [Pa/m]; ∂p/∂θ = 0 by symmetry."""
    return -volume[:, None] * np.column_stack([pressure_gradient_rz[:, 0], np.zeros(len(volume)),
                                               pressure_gradient_rz[:, 1]])


def viscous_operator(discretisation, law):
    """For a Newtonian ``law``, the matrix A of the viscous residual at ρ = 0, p = 0, R = A x (linear in
    x then: the Jacobian of that residual, assembled once); None for a law whose viscosity depends on
    the rate."""
    if not isinstance(law, Newtonian):
        return None
    return discretisation.features.jacobian(law, 0.0, np.zeros(discretisation.basis.N)).tocsr()


def vertex_stress_divergence(discretisation, law, x, vertex_volume, vertex_dofs, edge_dofs, operator=None):
    """∇·τ (n_v, 3) [Pa/m] at the mesh vertices, local components, from the lumped weak divergence:
    the viscous residual (ρ = 0, p = 0), R(w) = ∫ τ:∇w r = -∫ (∇·τ)·w r + boundary terms, tested with
    the P1 hat of each vertex — in the P2 basis, φⱼ^P1 = φⱼ^P2 + ½ Σ (the P2 functions of the midpoints
    of its edges) — and divided by its lumped volume ∫ φⱼ^P1 r = Vⱼ/2π: second order in the interior
    (verification: coupled-force-stress). The P2 vertex function alone integrates to zero over every
    triangle and gives ≈ 0. Where a component is held by a Dirichlet condition (plates, axis) the
    residual is the wall's reaction, not ∇·τ: there the value is the mean of the vertex's neighbours
    along mesh edges where that component is free. ``operator``: :func:`viscous_operator` of a Newtonian
    law (the residual is then one product)."""
    mesh = discretisation.mesh
    iu, ip = discretisation.basis.split_indices()
    xv = x.copy()
    xv[ip] = 0.0
    residual = discretisation.features.residual(law, 0.0, xv) if operator is None else operator @ xv
    lumped = vertex_volume / (2 * math.pi)
    nv = mesh.p.shape[1]
    a, b = mesh.facets
    fixed = np.zeros(discretisation.basis.N, bool)
    fixed[discretisation.fixed] = True
    out = []
    for vdofs, edofs in zip(vertex_dofs, edge_dofs):
        R = residual[vdofs] + 0.5 * (np.bincount(a, residual[edofs], nv) + np.bincount(b, residual[edofs], nv))
        div = -R / lumped
        held = fixed[vdofs]
        if held.any():
            # the mean over the free neighbours (each edge counted from both ends)
            free_a, free_b = ~held[a], ~held[b]
            total = np.bincount(a, div[b] * free_b, nv) + np.bincount(b, div[a] * free_a, nv)
            count = np.bincount(a, free_b.astype(float), nv) + np.bincount(b, free_a.astype(float), nv)
            div = np.where(held, total / np.maximum(count, 1.0), div)
        out.append(div)
    return np.column_stack(out)


VISCOUS_FORCE_SIGNS = {"printed": -1.0, "physical": 1.0}
"""The sign of the viscous force s V ∇·τ with τ of Eq 28 (the viscous stress, positive with the strain rate):
``"printed"`` -V ∇·τ, Eq 35 as the paper prints it; ``"physical"`` +V ∇·τ, the force of the stress divergence
on the volume a particle displaces (the partner of -V ∇p in V ∇·σ, σ = -p I + τ), which is what CFDEM's
``viscForce`` applies: ``-Vs·divTau`` with ``divTau`` = -∇·τ (``forceSubModel::divTauField``)."""


def viscous_force(volume, stress_divergence_at_particles, sign: float = -1.0):
    """``sign`` V ∇·τ [N], local components: -V ∇·τ by default (Eq 35 as printed; :data:`VISCOUS_FORCE_SIGNS`)."""
    return sign * volume[:, None] * stress_divergence_at_particles


def buoyancy(volume, fluid_density, gravity):
    """ρ_f V g [N] along +z for gravity ``g`` [m/s²] along -z (Cartesian = local z)."""
    out = np.zeros((len(volume), 3))
    out[:, 2] = fluid_density * volume * gravity
    return out
