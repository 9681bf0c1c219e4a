r"""The Lees–Edwards box: periodic images that slide with the shear (Lees & Edwards 1972).

Simple shear u∞ = γ̇ y e_x [m/s] in the box [0, L_x) × [0, L_y) × [0, L_z) [m]. The images of a
particle at x are at

    x + n_x L_x e_x + n_y (L_y e_y + δ e_x) + n_z L_z e_z,     δ = (γ L_y) mod L_x,

with γ = γ̇ t the strain: the image layer above the box moves at +γ̇ L_y. The particles' velocities are
kept as *fluctuations* u' = U − u∞(x) (and spins as ω − Ω∞, Ω∞ = −γ̇/2 e_z): a particle leaving through
y = L_y re-enters at y − L_y with x − δ, and its fluctuation velocity is unchanged (its lab velocity drops
by γ̇ L_y — the velocity remap — which the fluctuation frame makes implicit). Every pair sees the affine
relative velocity γ̇ d_y e_x of its own separation d, so nothing is discontinuous at the sliding faces.

**Pair search.** In the sheared coordinates s = x − τ y (τ = δ'/L_y, δ' = δ wrapped into
[−L_x/2, L_x/2)) the image lattice is the orthorhombic one of periods (L_x, L_y, L_z), so the DEM's own
cell list (:func:`primer.dem.neighbours.build_verlet_list`, periodic in all three directions) finds the
pairs there. A separation d has the sheared image d − τ d_y e_x, at most |d| (1 + |τ|) long, so the list
is built with the cut-off widened by |τ| (2 r_max + g) and then filtered by the true gap.

**Keeping a list.** Between two builds the centres are not wrapped and the slide δ = γ L_y grows without
the modulo, so each listed pair keeps the image it was found with, (n_x, n_y, n_z)
(:func:`image_shifts`), and its separation d = x_i − x_j − (n_x L_x + n_y δ) e_x − n_y L_y e_y − n_z L_z e_z
(:func:`separations`) changes continuously. A list built for gaps below g + skin holds every pair with a
gap below g until the pairs' relative displacement reaches the skin (the driver's test).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from .._validate import finite, positive
from ..dem.neighbours import build_verlet_list, cell_grid

__all__ = ["ShearBox", "LeesEdwardsBox", "wrap", "pairs_within", "image_shifts", "separations"]


@dataclass(frozen=True)
class ShearBox:
    """What every box of the cell has: ``lengths`` (L_x, L_y, L_z) [m] and ``shear_rate`` γ̇ [1/s]
    (u∞ = γ̇ y e_x), validated when built; subclasses say which directions are ``periodic`` and how far
    the images have slid (:meth:`offset`)."""

    lengths: tuple
    shear_rate: float

    def __post_init__(self):
        lengths = tuple(positive(f"lengths[{k}]", v, "m") for k, v in enumerate(np.asarray(self.lengths, float)))
        if len(lengths) != 3:
            raise ValueError(f"lengths = {self.lengths!r} is not allowed: it must hold three lengths (m)")
        object.__setattr__(self, "lengths", lengths)
        object.__setattr__(self, "shear_rate", float(finite("shear_rate", self.shear_rate, "1/s")))

    @property
    def volume(self) -> float:
        """L_x L_y L_z [m^3]."""
        return float(np.prod(self.lengths))


@dataclass(frozen=True)
class LeesEdwardsBox(ShearBox):
    """A periodic box sheared at ``shear_rate`` γ̇ [1/s] in x with gradient along y.

    Parameters
    ----------
    lengths : (L_x, L_y, L_z) [m]
    shear_rate : γ̇ [1/s] (u∞ = γ̇ y e_x)
    """

    periodic = (True, True, True)

    def offset(self, strain: float) -> float:
        """δ = (γ L_y) mod L_x [m]: how far the image layer above the box has slid at strain γ [-]."""
        lx, ly, _ = self.lengths
        return float((strain * ly) % lx)


@njit(cache=True)
def wrap(pos, lengths, offset, periodic_y=True):
    """Bring every centre [m] into the box, in place: through y (sliding by ``offset`` δ [m] in x per
    period; not between plates, ``periodic_y`` False), then x and z. Fluctuation velocities need no
    remap (module docstring)."""
    for i in range(pos.shape[0]):
        ny = math.floor(pos[i, 1] / lengths[1]) if periodic_y else 0.0
        if ny != 0.0:
            pos[i, 1] -= ny * lengths[1]
            pos[i, 0] -= ny * offset
        pos[i, 0] -= lengths[0] * math.floor(pos[i, 0] / lengths[0])
        pos[i, 2] -= lengths[2] * math.floor(pos[i, 2] / lengths[2])
        for d in range(3):          # round-off can leave a coordinate equal to the length
            if (d != 1 or periodic_y) and pos[i, d] >= lengths[d]:
                pos[i, d] = 0.0


@njit(cache=True)
def _filter(spos, radius, tilt, lengths, periodic_y, nb_start, nb_j, gap_cut):
    """The list's pairs whose true gap |d| − r_i − r_j is below ``gap_cut``, with d = x_i − x_j of the
    nearest image (from the sheared coordinates: d = Δs + τ Δy e_x)."""
    n = spos.shape[0]
    m = nb_j.shape[0]
    first = np.empty(m, np.int64)
    second = np.empty(m, np.int64)
    sep = np.empty((m, 3))
    k = 0
    for i in range(n):
        for p in range(nb_start[i], nb_start[i + 1]):
            j = nb_j[p]
            ds = spos[i, 0] - spos[j, 0]
            dy = spos[i, 1] - spos[j, 1]
            dz = spos[i, 2] - spos[j, 2]
            ds -= lengths[0] * round(ds / lengths[0])
            if periodic_y:
                dy -= lengths[1] * round(dy / lengths[1])
            dz -= lengths[2] * round(dz / lengths[2])
            dx = ds + tilt * dy
            r = math.sqrt(dx * dx + dy * dy + dz * dz)
            if r - radius[i] - radius[j] < gap_cut:
                first[k] = i
                second[k] = j
                sep[k, 0] = dx
                sep[k, 1] = dy
                sep[k, 2] = dz
                k += 1
    return first[:k].copy(), second[:k].copy(), sep[:k].copy()


def pairs_within(pos, radius, box, offset: float, gap_cut: float):
    """Every pair (i < j) whose nearest Lees–Edwards image is closer than a surface gap ``gap_cut`` [m]
    (``box`` a :class:`LeesEdwardsBox`, or a :class:`~primer.shearcell.walls.PlaneCouetteBox`: images in x
    and z only, no slide).

    Returns (first int64[P], second int64[P], d float[P, 3]) with d = x_i − x_j [m] of that image. Raises
    ValueError if the box is too small for the widened cut-off (three cells per periodic direction)."""
    lengths = np.asarray(box.lengths, float)
    periodic_y = bool(box.periodic[1])
    delta = offset - lengths[0] * round(offset / lengths[0])       # the same lattice, |δ'| <= L_x / 2
    tilt = delta / lengths[1]
    spos = np.array(pos, float)
    spos[:, 0] -= tilt * spos[:, 1]
    spos[:, 0] -= lengths[0] * np.floor(spos[:, 0] / lengths[0])
    spos[spos[:, 0] >= lengths[0], 0] = 0.0
    rmax = float(np.max(radius))
    skin = gap_cut + abs(tilt) * (2.0 * rmax + gap_cut)
    per = np.array(box.periodic, np.int64)
    lo = np.zeros(3)
    ncell, cell = cell_grid(lo, lengths, 2.0 * rmax + skin, per)
    nb_start, nb_j = build_verlet_list(spos, radius, skin, lo, cell, ncell, per, lengths)
    return _filter(spos, radius, tilt, lengths, periodic_y, nb_start, nb_j, gap_cut)


@njit(cache=True)
def image_shifts(pos, first, second, d, lengths, slide):
    """The image (n_x, n_y, n_z) (int64[P, 3]) of every pair's partner that the separations d [m] refer
    to, at slide δ [m]: x_i − x_j − d = (n_x L_x + n_y δ, n_y L_y, n_z L_z)."""
    m = first.shape[0]
    out = np.empty((m, 3), np.int64)
    for p in range(m):
        i = first[p]
        j = second[p]
        ny = round((pos[i, 1] - pos[j, 1] - d[p, 1]) / lengths[1])
        nz = round((pos[i, 2] - pos[j, 2] - d[p, 2]) / lengths[2])
        nx = round((pos[i, 0] - pos[j, 0] - d[p, 0] - ny * slide) / lengths[0])
        out[p, 0] = nx
        out[p, 1] = ny
        out[p, 2] = nz
    return out


@njit(cache=True)
def separations(pos, first, second, shifts, lengths, slide):
    """d = x_i − x_j − (n_x L_x + n_y δ) e_x − n_y L_y e_y − n_z L_z e_z [m] of every listed pair at slide
    δ [m] (unwrapped centres, :func:`image_shifts`)."""
    m = first.shape[0]
    d = np.empty((m, 3))
    for p in range(m):
        i = first[p]
        j = second[p]
        d[p, 0] = pos[i, 0] - pos[j, 0] - shifts[p, 0] * lengths[0] - shifts[p, 1] * slide
        d[p, 1] = pos[i, 1] - pos[j, 1] - shifts[p, 1] * lengths[1]
        d[p, 2] = pos[i, 2] - pos[j, 2] - shifts[p, 2] * lengths[2]
    return d
