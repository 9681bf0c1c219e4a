r"""Particles ↔ axisymmetric fluid mesh: void fraction, interpolation and force spreading.

A particle i at (x, y, z) sits at (r_i, z_i) in the meridian plane; the fluid mesh's vertices j carry
volumes V_j = 2π ∫ φ_j r dr dz (lumped P1, all positive). Every particle has a weight vector s_i
over the vertices with Σ_j s_ij = 1:

* ``method="centre"`` — the particle-centre method: s_ij = φ_j(r_i, z_i), the P1 hat functions of
  the triangle holding the centre (the particle's volume goes to that cell's corners);
* ``method="kernel"`` — the θ-averaged 3-D Gaussian of width b (default b = the particle diameter),
  evaluated at the vertices, times V_j, normalised. Its value is set by b, not by the mesh, once the
  cells are smaller than b — the paper's M1 cells are 125 µm high for 200 µm particles.

The *same* s_i serves three purposes, which is what makes the exchange exact:

* solid fraction α_j = Σ_i V_p,i s_ij / V_j and ε = max(1 - α, ε_min): Σ_j α_j V_j = Σ_i V_p,i to
  round-off (before the bound ε_min, whose use is reported);
* fluid velocity at a particle ũ_i = Σ_j s_ij u_j (the adjoint of spreading);
* spreading a particle force F_i onto the fluid as vertex loads s_ij F_i, so the total force the
  fluid receives is Σ_i F_i to round-off.

The θ-average of exp(-|x - x_i|²/2b²) over the ring through (r, z) is
exp(-((r - r_i)² + (z - z_i)²)/2b²) · I₀e(r r_i / b²), with I₀e the scaled Bessel function (a
numba kernel builds the weights, polynomial I₀e of Abramowitz & Stegun); walls
are handled by normalisation (the weights of a particle always sum to one inside the domain).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix
from numba import njit
from skfem import Basis, ElementTriP1, BilinearForm

METHODS = ("centre", "kernel")


@BilinearForm
def _ring_mass(u, v, w):
    return 2.0 * np.pi * u * v * w.x[0]


def cylindrical(positions):
    """(r, θ, z) of Cartesian positions (N, 3) [m], the rheometer axis along z."""
    x, y, z = np.asarray(positions, float).T
    return np.hypot(x, y), np.arctan2(y, x), z


def to_local(vectors, theta):
    """Cartesian vectors (N, 3) -> their (e_r, e_θ, e_z) components at the angles θ (N,) [rad]."""
    cs, sn = np.cos(theta), np.sin(theta)
    v = np.asarray(vectors, float)
    return np.column_stack([cs * v[:, 0] + sn * v[:, 1], -sn * v[:, 0] + cs * v[:, 1], v[:, 2]])


def to_cartesian(local, theta):
    """(e_r, e_θ, e_z) components (N, 3) at the angles θ (N,) [rad] -> Cartesian vectors (N, 3)."""
    cs, sn = np.cos(theta), np.sin(theta)
    v = np.asarray(local, float)
    return np.column_stack([cs * v[:, 0] - sn * v[:, 1], sn * v[:, 0] + cs * v[:, 1], v[:, 2]])


@dataclass
class CouplingKernel:
    """Weights s_ij of every particle over the vertices of a (r, z) mesh; see the module docstring."""

    weights: csr_matrix        # (n_particles, n_vertices), rows sum to one
    vertex_volume: np.ndarray  # V_j [m³]
    method: str
    width: float
    triangles: np.ndarray | None = None   # (n_particles,) the mesh triangle holding each (r, z)

    def solid_fraction(self, particle_volume):
        """α_j = Σ_i V_p,i s_ij / V_j [-] at the vertices."""
        return (self.weights.T @ np.asarray(particle_volume, float)) / self.vertex_volume

    def void_fraction(self, particle_volume, minimum=0.3):
        """(ε_j, number of vertices clipped at ``minimum``): ε = max(1 - α, ε_min)."""
        eps = 1.0 - self.solid_fraction(particle_volume)
        clipped = int(np.count_nonzero(eps < minimum))
        return np.maximum(eps, minimum), clipped

    def interpolate(self, vertex_values):
        """ũ_i = Σ_j s_ij u_j for vertex values (n_vertices,) or (n_vertices, k)."""
        return self.weights @ vertex_values

    def spread(self, particle_values):
        """Vertex loads Σ_i s_ij F_i (the adjoint of :meth:`interpolate`): totals are preserved."""
        return self.weights.T @ particle_values

    def gradient_at_particles(self, mesh, vertex_values):
        """(∂f/∂r, ∂f/∂z) (n_particles, 2) of the P1 field with ``vertex_values`` on ``mesh``, in the
        triangle holding each particle (the P1 gradient is constant per triangle)."""
        return p1_gradient(mesh, vertex_values)[self.triangles]


_MESH_DATA: dict = {}


def _mesh_data(mesh):
    """Per-mesh data reused every coupling step: (triangle finder, vertex volumes, inverse transposed
    triangle Jacobians (n_tri, 2, 2)). Keyed by the mesh object, which the entry keeps alive (so its id
    cannot be reused)."""
    entry = _MESH_DATA.get(id(mesh))
    if entry is None or entry[0] is not mesh:
        from matplotlib.tri import Triangulation
        finder = Triangulation(mesh.p[0], mesh.p[1], mesh.t.T).get_trifinder()   # C++; ~30× skfem's finder
        volumes = np.asarray(_ring_mass.assemble(Basis(mesh, ElementTriP1())).sum(axis=1)).ravel()
        P = mesh.p[:, mesh.t]                                              # (2, 3, n_tri)
        J = np.stack([P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]], axis=-1)      # (2, n_tri, 2): columns = edges
        inv_jt = np.linalg.inv(np.transpose(J, (1, 2, 0)))                 # (n_tri, 2, 2) = J^-T
        if len(_MESH_DATA) > 16:
            _MESH_DATA.clear()
        entry = _MESH_DATA[id(mesh)] = (mesh, finder, volumes, inv_jt)
    return entry[1], entry[2], entry[3]


def p1_gradient(mesh, vertex_values):
    """The gradient (∂f/∂r, ∂f/∂z) (n_tri, 2) of the P1 field with ``vertex_values`` in each triangle:
    ∇f = J⁻ᵀ (f₁ - f₀, f₂ - f₀) with J the triangle's edge matrix."""
    f = np.asarray(vertex_values, float)[mesh.t]                           # (3, n_tri)
    df = np.stack([f[1] - f[0], f[2] - f[0]], axis=-1)                     # (n_tri, 2)
    return np.einsum("tij,tj->ti", _mesh_data(mesh)[2], df)


def locate(mesh, r, z):
    """The triangle of ``mesh`` holding each point (r, z) [m], the points clipped to the mesh's box
    (a particle centre can sit a little outside [0, R] x [0, H] while it overlaps a wall)."""
    pts = np.clip(r, 0, mesh.p[0].max()), np.clip(z, 0, mesh.p[1].max())
    tri = _trifinder(mesh)(*pts)
    if np.any(tri < 0):
        raise ValueError("a particle centre lies outside the fluid mesh (r ∈ [0, R], z ∈ [0, H])")
    return tri


def _trifinder(mesh):
    """The triangle holding each point (r, z): a cached matplotlib TriFinder."""
    return _mesh_data(mesh)[0]


def vertex_volumes(mesh) -> np.ndarray:
    """Lumped ring volumes V_j = 2π ∫ φ_j r dr dz [m³] of the P1 vertices of a (r, z) mesh (cached)."""
    return _mesh_data(mesh)[1].copy()


def build_kernel(mesh, r, z, *, method="kernel", width=None, diameter=None, cutoff=3.0) -> CouplingKernel:
    """Weights of particles at meridian coordinates (r, z) [m] over the vertices of ``mesh``.

    method: "centre" | "kernel"; width b [m] of the Gaussian (default: ``diameter``); cutoff: the
    kernel is truncated at ``cutoff`` widths.
    """
    if method not in METHODS:
        raise ValueError(f"method = {method!r} is not allowed: use one of {METHODS}")
    r = np.asarray(r, float)
    z = np.asarray(z, float)
    n = r.size
    vol = _mesh_data(mesh)[1]
    nv = mesh.p.shape[1]
    if n == 0:
        return CouplingKernel(csr_matrix((0, nv)), vol, method, 0.0)
    tri = locate(mesh, r, z)
    if method == "centre":
        # barycentric coordinates in the triangle holding each centre = P1 hat values, rows sum to 1
        pts = np.vstack([np.clip(r, 0, mesh.p[0].max()), np.clip(z, 0, mesh.p[1].max())])
        corners = mesh.t[:, tri]                                  # (3, n)
        P = mesh.p[:, corners]                                    # (2, 3, n)
        T = np.stack([P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]], axis=-1)   # (2, n, 2)
        lam = np.linalg.solve(np.moveaxis(T, 0, 1), (pts - P[:, 0]).T[..., None])[..., 0]   # (n, 2)
        bary = np.column_stack([1.0 - lam.sum(axis=1), lam])
        W = csr_matrix((bary.ravel(), (np.repeat(np.arange(n), 3), corners.T.ravel())), shape=(n, nv))
        return CouplingKernel(W, vol, method, 0.0, tri)
    b = float(width if width is not None else diameter)
    if not np.isfinite(b) or b <= 0:
        raise ValueError(f"width = {width!r} m is not allowed: give a kernel width > 0 (or a particle diameter)")
    pr, pz = mesh.p
    # vertices sorted by r: the kernel's reach (3 b) spans the whole gap, so only a window in r prunes
    order = np.argsort(pr, kind="stable")
    indptr, cols, vals = _gaussian_weights(r, z, pr[order], pz[order], order.astype(np.int64), vol[order], b,
                                           cutoff * b)
    W = csr_matrix((vals, cols, indptr), shape=(n, nv))
    return CouplingKernel(W, vol, method, b, tri)


@njit(cache=True)
def _gaussian_weights(r, z, vr, vz, vid, vvol, b, reach):
    """CSR rows of the normalised θ-averaged Gaussian weights; vertices sorted by r (vr, vz, vid, vvol)."""
    n = r.size
    counts = np.zeros(n + 1, np.int64)
    lo_idx = np.searchsorted(vr, r - reach)
    hi_idx = np.searchsorted(vr, r + reach, side="right")
    for i in range(n):
        c = 0
        for k in range(lo_idx[i], hi_idx[i]):
            if abs(vz[k] - z[i]) <= reach:
                c += 1
        counts[i + 1] = max(c, 1)
    indptr = np.cumsum(counts)
    cols = np.empty(indptr[-1], np.int64)
    vals = np.empty(indptr[-1])
    inv2b2 = 1.0 / (2.0 * b * b)
    for i in range(n):
        start = indptr[i]
        m = 0
        total = 0.0
        for k in range(lo_idx[i], hi_idx[i]):
            if abs(vz[k] - z[i]) <= reach:
                d2 = (vr[k] - r[i]) ** 2 + (vz[k] - z[i]) ** 2
                x = vr[k] * r[i] / (b * b)
                g = np.exp(-d2 * inv2b2) * _i0e(x) * vvol[k]
                cols[start + m] = vid[k]
                vals[start + m] = g
                total += g
                m += 1
        if m == 0:   # a mesh far coarser than the kernel: the nearest vertex takes it all
            best, bestd = 0, 1e300
            for k in range(vz.size):
                d2 = (vr[k] - r[i]) ** 2 + (vz[k] - z[i]) ** 2
                if d2 < bestd:
                    best, bestd = k, d2
            cols[start] = vid[best]
            vals[start] = 1.0
        else:
            for k in range(m):
                vals[start + k] /= total
    return indptr, cols, vals


@njit(cache=True)
def _i0e(x):
    """exp(-x) I₀(x) for x ≥ 0 (Abramowitz & Stegun 9.8.1–9.8.2, relative error < 2e-7)."""
    if x < 3.75:
        t = (x / 3.75) ** 2
        return np.exp(-x) * (1.0 + t * (3.5156229 + t * (3.0899424 + t * (1.2067492 + t * (0.2659732
                             + t * (0.0360768 + t * 0.0045813))))))
    t = 3.75 / x
    return (0.39894228 + t * (0.01328592 + t * (0.00225319 + t * (-0.00157565 + t * (0.00916281 + t * (
        -0.02057706 + t * (0.02635537 + t * (-0.01647633 + t * 0.00392377)))))))) / np.sqrt(x)
