"""Random packings of spheres in a periodic cube, or between two plates (the shear cell's start).

Bidisperse by default, radii a and 1.4 a in equal volumes (as Mari, Seto, Morris & Denn 2014), which
keeps a sheared dense packing from crystallising. Grown from random centres: the radii rise from a
fraction to their final size in steps, each followed by Jacobi overlap removal until the largest
overlap is below ``tol`` of the smaller radius (reaches φ = 0.60 for the bidisperse mixture here).
Between plates (:func:`pack_between_plates`) the same, with the gap direction walled.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validate import in_range, positive
from ..dem.neighbours import build_verlet_list, cell_grid
from ..dem.packing import _relax

__all__ = ["PeriodicPacking", "pack_periodic", "PlatePacking", "pack_between_plates"]


@dataclass(frozen=True)
class PeriodicPacking:
    """Centres [m] in [0, L)³, radii [m], the cube's side L [m] and the volume fraction reached."""

    pos: np.ndarray
    radius: np.ndarray
    length: float
    phi: float
    max_overlap_ratio: float


def _spheres(phi, phi_max, n, radius, size_ratio):
    """(φ, the radii [m]) validated: φ in (0, phi_max], n >= 2, radius > 0, size_ratio in [1, 3]."""
    phi = in_range("phi", phi, 0.0, phi_max, lo_open=True)
    if int(n) != n or n < 2:
        raise ValueError(f"n = {n!r} is not allowed: it must be an integer >= 2")
    return phi, _radii(int(n), positive("radius", radius, "m"), in_range("size_ratio", size_ratio, 1.0, 3.0))


def _radii(n, radius, size_ratio):
    n_large = 0 if size_ratio == 1.0 else int(round(n / (1.0 + size_ratio**3)))
    radii = np.full(n, radius)
    radii[n - n_large:] = size_ratio * radius
    return radii


def _grow(pos, radii, lengths, per, z_lo, z_hi, phi, tol):
    """Grow the radii from a fraction to their size, removing overlaps after each step (in place);
    returns the largest overlap over the smaller radius."""
    lo = np.zeros(3)
    s0 = min(1.0, (0.15 / phi) ** (1.0 / 3.0))
    growth = 40
    worst = math.inf
    for k in range(1, growth + 400):
        r = radii * (s0 + (1.0 - s0) * min(1.0, k / growth))
        skin = 0.4 * float(r.min())
        ncell, cell = cell_grid(lo, lengths, 2.0 * float(r.max()) + skin, per)
        for _ in range(50):
            nb_start, nb_j = build_verlet_list(pos, r, skin, lo, cell, ncell, per, lengths)
            # largest overlap over the smaller radius (the DEM's Jacobi pass)
            worst = _relax(pos, r, nb_start, nb_j, z_lo, z_hi, 0.0, lengths, per, 10) / float(r.min())
            if worst < tol:
                break
        if k >= growth and worst < tol:
            return worst
    raise RuntimeError(f"the packing did not converge: largest overlap {worst:.3g} r_min at phi = {phi}")


@dataclass(frozen=True)
class PlatePacking:
    """Centres [m] in [0, L) × [0, H] × [0, L) (the gap along y), radii [m], the lateral side L and the gap
    H [m], the volume fraction reached (particle volume over L² H)."""

    pos: np.ndarray
    radius: np.ndarray
    length: float
    gap: float
    phi: float
    max_overlap_ratio: float


def pack_between_plates(phi: float, n: int, radius: float, gap: float, size_ratio: float = 1.0, seed: int = 0,
                        tol: float = 1e-3) -> PlatePacking:
    """``n`` spheres at volume fraction ``phi`` (of the gap's volume L² H) between plates at y = 0 and
    y = ``gap`` [m], periodic in x and z over a side L chosen from n, φ and H; radii as
    :func:`pack_periodic` (monodisperse by default, as the paper's particles). Every centre starts at
    least the largest radius from each plate. Raises ValueError for φ outside (0, 0.55], a gap below
    two largest diameters, or a side L below 6 largest diameters (use more particles)."""
    phi, radii = _spheres(phi, 0.55, n, radius, size_ratio)
    n = radii.size
    rmax = float(radii.max())
    gap = positive("gap", gap, "m")
    if gap < 4.0 * rmax:
        raise ValueError(f"gap = {gap!r} m is not allowed: it must be >= two largest diameters ({4.0 * rmax:.4g} m)")
    length = math.sqrt(float((4.0 / 3.0 * np.pi * radii**3).sum()) / phi / gap)
    if length < 12.0 * rmax:
        raise ValueError(f"n = {n} gives a side L = {length:.4g} m at phi = {phi} and gap = {gap:.4g} m: it must "
                         f"be >= 6 largest diameters ({12.0 * rmax:.4g} m); use more particles")
    rng = np.random.default_rng(seed)
    # the gap along z while packing (the DEM's walled direction), then swapped into y
    pos = rng.random((n, 3)) * np.array([length, length, gap - 2.0 * rmax]) + np.array([0.0, 0.0, rmax])
    rng.shuffle(radii)
    worst = _grow(pos, radii, np.array([length, length, gap]), np.array([1, 1, 0], np.int64), rmax, gap - rmax,
                  phi, tol)
    return PlatePacking(pos=np.ascontiguousarray(pos[:, [0, 2, 1]]), radius=radii, length=float(length),
                        gap=float(gap), phi=phi, max_overlap_ratio=float(worst))


def pack_periodic(phi: float, n: int, radius: float, size_ratio: float = 1.4, seed: int = 0,
                  tol: float = 1e-3) -> PeriodicPacking:
    """``n`` spheres at volume fraction ``phi`` in a periodic cube: radii ``radius`` [m] and
    ``size_ratio`` × ``radius`` in equal volumes (``size_ratio = 1``: monodisperse), overlaps below
    ``tol`` × the smaller radius. Raises ValueError for φ outside (0, 0.60] or n < 2."""
    phi, radii = _spheres(phi, 0.60, n, radius, size_ratio)
    n = radii.size
    volume = float((4.0 / 3.0 * np.pi * radii**3).sum())
    length = (volume / phi) ** (1.0 / 3.0)
    rng = np.random.default_rng(seed)
    pos = rng.random((n, 3)) * length
    rng.shuffle(radii)
    worst = _grow(pos, radii, np.full(3, length), np.ones(3, np.int64), 0.0, length, phi, tol)
    return PeriodicPacking(pos=np.ascontiguousarray(pos), radius=radii, length=float(length), phi=phi,
                           max_overlap_ratio=float(worst))
