"""Meshes of the rheometer's meridian half-plane (r, z) ∈ [0, R] × [0, H].

The paper's O-grid meshes M1–M3 are R × θ × H = 15×30×4, 30×60×8, 60×120×16 cells. In axisymmetry
the azimuthal count does not exist (nothing depends on θ), so M1–M3 here are 15×4, 30×8 and 60×16
quadrilaterals, each split into two triangles. Boundaries are tagged ``axis`` (r = 0), ``rim``
(r = R), ``bottom`` (z = 0) and ``top`` (z = H).
"""
from __future__ import annotations

import numpy as np
from skfem import MeshTri

from .._validate import positive

PAPER_MESHES = {"M1": (15, 4), "M2": (30, 8), "M3": (60, 16)}


def graded_nodes(length: float, cells: int, ratio: float = 1.0) -> np.ndarray:
    """Node coordinates on [0, length] whose last cell is ``ratio`` times the first (geometric)."""
    if cells < 1:
        raise ValueError(f"cells = {cells!r} is not allowed: it must be an integer ≥ 1")
    positive("ratio", ratio)
    if cells == 1 or abs(ratio - 1.0) < 1e-14:
        return np.linspace(0.0, length, cells + 1)
    q = ratio ** (1.0 / (cells - 1))
    widths = q ** np.arange(cells)
    x = np.concatenate([[0.0], np.cumsum(widths)])
    return length * x / x[-1]


def rheometer_mesh(plate, mesh="M1", *, refine: int = 0, radial_grading: float = 1.0,
                   vertical_grading: float = 1.0) -> MeshTri:
    """Triangular mesh of the gap with tagged boundaries.

    mesh: "M1" | "M2" | "M3" | (n_radial, n_vertical) | an existing ``skfem.MeshTri`` (checked to
    fill [0, R] × [0, H]); refine: uniform refinements (each halves h); radial_grading,
    vertical_grading: last/first cell-size ratio (> 1 refines towards the axis / bottom, < 1 towards
    the rim / top; symmetric grading is not offered).
    """
    R, H = plate.radius, plate.gap
    if isinstance(mesh, MeshTri):
        lo, hi = mesh.p.min(axis=1), mesh.p.max(axis=1)
        tol = 1e-9 * max(R, H)
        if np.any(np.abs(lo) > tol) or abs(hi[0] - R) > tol or abs(hi[1] - H) > tol:
            raise ValueError(
                f"mesh spans r ∈ [{lo[0]:.6g}, {hi[0]:.6g}] m, z ∈ [{lo[1]:.6g}, {hi[1]:.6g}] m: it must fill "
                f"the gap r ∈ [0, radius = {R:g}] m, z ∈ [0, gap = {H:g}] m")
        m = mesh
    else:
        if isinstance(mesh, str):
            if mesh not in PAPER_MESHES:
                raise ValueError(f"mesh = {mesh!r} is not allowed: use one of {sorted(PAPER_MESHES)}, "
                                 "a pair (n_radial, n_vertical) or a skfem.MeshTri")
            nr, nz = PAPER_MESHES[mesh]
        else:
            try:
                nr, nz = (int(c) for c in mesh)
            except (TypeError, ValueError):
                raise ValueError(f"mesh = {mesh!r} is not allowed: use 'M1'–'M3' or (n_radial, n_vertical)") from None
            if nr < 1 or nz < 1:
                raise ValueError(f"mesh = {mesh!r} is not allowed: cell counts must be ≥ 1")
        m = MeshTri.init_tensor(graded_nodes(R, nr, radial_grading), graded_nodes(H, nz, vertical_grading))
    if refine < 0:
        raise ValueError(f"refine = {refine!r} is not allowed: it must be ≥ 0")
    if refine:
        m = m.refined(refine)
    tol_r, tol_z = 1e-9 * R, 1e-9 * H
    return m.with_boundaries({
        "axis": lambda x: np.abs(x[0]) < tol_r,
        "rim": lambda x: np.abs(x[0] - R) < tol_r,
        "bottom": lambda x: np.abs(x[1]) < tol_z,
        "top": lambda x: np.abs(x[1] - H) < tol_z,
    })


def cell_size(mesh: MeshTri) -> float:
    """Representative cell size h = sqrt(area / n_cells) [m] (Celik et al. 2008, Eq 1 in 2-D)."""
    p = mesh.p[:, mesh.t]
    area = 0.5 * np.abs((p[0, 1] - p[0, 0]) * (p[1, 2] - p[1, 0]) - (p[0, 2] - p[0, 0]) * (p[1, 1] - p[1, 0]))
    return float(np.sqrt(area.sum() / mesh.t.shape[1]))
