r"""Fluid → particle forces of the coupled model (paper Eqs 25, 29–35), in one place for every driver.

All vectors are in the local cylindrical basis (e_r, e_θ, e_z) at each particle [N] unless named
Cartesian; the fluid fields are axisymmetric, so ∂/∂θ = 0.

* drag ``β (ũ - v)`` with β from a drag law of :mod:`.drag` (implicit in the fluid, see :func:`drag_operator`);
* pressure gradient ``-V ∇p`` (Eq 34) from the P1 pressure's gradient in the particle's triangle;
* viscous force ``-V ∇·τ`` (Eq 35, the sign as the paper prints it) with ∇·τ at the mesh vertices from
  the lumped weak divergence of the viscous stress, interpolated with the coupling weights;
* buoyancy ``ρ_f V g`` (the fluid pressure carries no hydrostatic part, so it is added here).
"""
from __future__ import annotations

import math

import numpy as np
from scipy.sparse import csr_matrix


def drag_coefficients(law, fluid_velocity, particle_velocity, void_fraction, diameter, viscosity, density):
    """β_i [kg/s] of every particle from the drag ``law`` at the slip |ũ - v| [m/s]."""
    slip = np.linalg.norm(fluid_velocity - particle_velocity, axis=1)
    return law(slip, diameter, void_fraction, viscosity, density)


def drag_force(beta, fluid_velocity, particle_velocity):
    """β (ũ - v) [N] on each particle."""
    return beta[:, None] * (fluid_velocity - particle_velocity)


def drag_operator(weights, beta, particle_velocity, vertex_dofs, n_dofs, multiplicity=1):
    """The implicit drag of the fluid: C = m Σ_i β_i s_i s_iᵀ on every velocity component's vertex DOFs
    and the load m Σ_i β_i v_i s_i, both divided by 2π (the weak forms drop 2π). ``weights`` (n, n_v)
    are the coupling weights s_i, ``vertex_dofs`` the three components' DOF numbers per vertex, ``m``
    (``multiplicity``) the number of copies each particle stands for (k in a sector of 2π/k).
    Returns (C (n_dofs, n_dofs) csr, load (n_dofs,))."""
    n = beta.size
    SB = weights.T @ csr_matrix((beta, (np.arange(n), np.arange(n))), shape=(n, n))
    block = (SB @ weights).tocoo()
    scale = multiplicity / (2 * math.pi)
    load = np.zeros(n_dofs)
    rows = np.concatenate([dofs[block.row] for dofs in vertex_dofs])
    cols = np.concatenate([dofs[block.col] for dofs in vertex_dofs])
    vals = np.tile(block.data * scale, len(vertex_dofs))
    for comp, dofs in enumerate(vertex_dofs):
        load[dofs] += (SB @ particle_velocity[:, comp]) * scale
    return csr_matrix((vals, (rows, cols)), shape=(n_dofs, n_dofs)), load


def pressure_gradient_force(volume, pressure_gradient_rz):
    """-V ∇p [N] (local components) from (∂p/∂r, ∂p/∂z) (n, 2) [Pa/m]; ∂p/∂θ = 0 by symmetry."""
    return -volume[:, None] * np.column_stack([pressure_gradient_rz[:, 0], np.zeros(len(volume)),
                                               pressure_gradient_rz[:, 1]])


def vertex_stress_divergence(discretisation, law, x, vertex_volume, vertex_dofs, edge_dofs):
    """∇·τ (n_v, 3) [Pa/m] at the mesh vertices, local components, from the lumped weak divergence:
    the viscous residual (ρ = 0, p = 0), R(w) = ∫ τ:∇w r = -∫ (∇·τ)·w r + boundary terms, tested with
    the P1 hat of each vertex — in the P2 basis, φⱼ^P1 = φⱼ^P2 + ½ Σ (the P2 functions of the midpoints
    of its edges) — and divided by its lumped volume ∫ φⱼ^P1 r = Vⱼ/2π: second order in the interior
    (verification: coupled-force-stress). The P2 vertex function alone integrates to zero over every
    triangle and gives ≈ 0. Where a component is held by a Dirichlet condition (plates, axis) the
    residual is the wall's reaction, not ∇·τ: there the value is the mean of the vertex's neighbours
    along mesh edges where that component is free."""
    mesh = discretisation.mesh
    iu, ip = discretisation.basis.split_indices()
    xv = x.copy()
    xv[ip] = 0.0
    residual = discretisation.features.residual(law, 0.0, xv)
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


def viscous_force(volume, stress_divergence_at_particles):
    """-V ∇·τ [N] (Eq 35 as printed), local components."""
    return -volume[:, None] * stress_divergence_at_particles


def buoyancy(volume, fluid_density, gravity):
    """ρ_f V g [N] along +z for gravity ``g`` [m/s²] along -z (Cartesian = local z)."""
    out = np.zeros((len(volume), 3))
    out[:, 2] = fluid_density * volume * gravity
    return out
