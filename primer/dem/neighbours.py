"""O(N) neighbour search: cell list + half Verlet list with a skin, periodic in x and y.

The Verlet list is a compressed-sparse-row (CSR) *half* list: the neighbours ``j > i`` of particle i are
``nb_j[nb_start[i]:nb_start[i+1]]`` (sorted ascending), every pair with
``|x_i - x_j| < r_i + r_j + skin`` (minimum image in periodic directions). Each pair slot p is one
pair (``pair_first_index(nb_start)[p]``, ``nb_j[p]``); the force kernels loop over the slots and add
each force to both particles, so no reverse (second-member) list is needed.

The list is rebuilt when any particle has moved more than skin/2 since the last build (checked by the
integrator). Contact history lives in per-pair arrays and is carried from the old list to the new one
by :func:`transfer_history` (pairs are matched by particle indices, so history survives rebuilds).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

__all__ = ["cell_grid", "build_verlet_list", "transfer_history", "pair_first_index", "spatial_order"]


def cell_grid(lo, hi, cutoff: float, periodic) -> tuple[np.ndarray, np.ndarray]:
    """Number of cells per dimension and their size [m] for a cutoff [m] (cells >= cutoff).

    Periodic dimensions need at least 3 cells (so that each image is visited once)."""
    lo = np.asarray(lo, float)
    hi = np.asarray(hi, float)
    length = hi - lo
    ncell = np.maximum(1, np.floor(length / cutoff)).astype(np.int64)
    for d in range(3):
        if periodic[d] and ncell[d] < 3:
            raise ValueError(f"periodic length L[{d}]={length[d]!r} m is outside the allowed range "
                             f"[{3 * cutoff:.4g}, inf) m (3 x neighbour cutoff 2 r_max + skin)")
    # keep the cell count bounded for huge open domains
    while np.prod(ncell) > 4_000_000:
        ncell = np.maximum(1, ncell // 2)
    return ncell, length / ncell


@njit(cache=True)
def _bin_particles(pos, lo, cell, ncell, periodic):
    n = pos.shape[0]
    ncells = ncell[0] * ncell[1] * ncell[2]
    cid = np.empty(n, np.int64)
    for i in range(n):
        c = 0
        for d in range(3):
            kd = int(math.floor((pos[i, d] - lo[d]) / cell[d]))
            if periodic[d]:
                kd = kd % ncell[d]
            elif kd < 0:
                kd = 0
            elif kd >= ncell[d]:
                kd = ncell[d] - 1
            c = c * ncell[d] + kd
        cid[i] = c
    count = np.zeros(ncells + 1, np.int64)
    for i in range(n):
        count[cid[i] + 1] += 1
    for c in range(ncells):
        count[c + 1] += count[c]
    fill = count[:-1].copy()
    order = np.empty(n, np.int64)
    for i in range(n):
        c = cid[i]
        order[fill[c]] = i
        fill[c] += 1
    return cid, count, order


@njit(cache=True)
def spatial_order(pos, lo, cell, ncell, periodic):
    """Permutation that sorts particles by cell index (improves memory locality)."""
    cid, start, order = _bin_particles(pos, lo, cell, ncell, periodic)
    return order


@njit(cache=True, inline="always")
def _min_image(d, length, periodic):
    if periodic:
        if d > 0.5 * length:
            d -= length
        elif d < -0.5 * length:
            d += length
    return d


@njit(cache=True, parallel=True)
def _scan_cells(pos, radius, skin, cid, cstart, order, ncell, periodic, length, nb_start, nb_j, fill):
    n = pos.shape[0]
    ny = ncell[1]
    nz = ncell[2]
    for i in prange(n):
        c = cid[i]
        cx = c // (ny * nz)
        cy = (c // nz) % ny
        cz = c % nz
        xi = pos[i, 0]
        yi = pos[i, 1]
        zi = pos[i, 2]
        ri = radius[i]
        cnt = 0
        base = nb_start[i] if fill else 0
        for ox in range(-1, 2):
            kx = cx + ox
            if periodic[0]:
                kx = kx % ncell[0]
            elif kx < 0 or kx >= ncell[0]:
                continue
            for oy in range(-1, 2):
                ky = cy + oy
                if periodic[1]:
                    ky = ky % ny
                elif ky < 0 or ky >= ny:
                    continue
                for oz in range(-1, 2):
                    kz = cz + oz
                    if periodic[2]:
                        kz = kz % nz
                    elif kz < 0 or kz >= nz:
                        continue
                    cc = (kx * ny + ky) * nz + kz
                    for s in range(cstart[cc], cstart[cc + 1]):
                        j = order[s]
                        if j <= i:
                            continue
                        dx = _min_image(xi - pos[j, 0], length[0], periodic[0])
                        dy = _min_image(yi - pos[j, 1], length[1], periodic[1])
                        dz = _min_image(zi - pos[j, 2], length[2], periodic[2])
                        cut = ri + radius[j] + skin
                        if dx * dx + dy * dy + dz * dz < cut * cut:
                            if fill:
                                nb_j[base + cnt] = j
                            cnt += 1
        if fill:
            # insertion sort of the row: canonical order independent of the cell traversal
            for a in range(base + 1, base + cnt):
                v = nb_j[a]
                b = a - 1
                while b >= base and nb_j[b] > v:
                    nb_j[b + 1] = nb_j[b]
                    b -= 1
                nb_j[b + 1] = v
        else:
            nb_start[i + 1] = cnt


@njit(cache=True)
def build_verlet_list(pos, radius, skin, lo, cell, ncell, periodic, length):
    """Half Verlet list (CSR) of all pairs closer than r_i + r_j + skin [m].

    Returns (nb_start int64[N+1], nb_j int64[P])."""
    n = pos.shape[0]
    cid, cstart, order = _bin_particles(pos, lo, cell, ncell, periodic)
    nb_start = np.zeros(n + 1, np.int64)
    dummy = np.empty(0, np.int64)
    _scan_cells(pos, radius, skin, cid, cstart, order, ncell, periodic, length, nb_start, dummy, False)
    for i in range(n):
        nb_start[i + 1] += nb_start[i]
    nb_j = np.empty(nb_start[n], np.int64)
    _scan_cells(pos, radius, skin, cid, cstart, order, ncell, periodic, length, nb_start, nb_j, True)
    return nb_start, nb_j


@njit(cache=True, parallel=True)
def transfer_history(old_start, old_j, old_flag, old_hist, new_start, new_j, new_flag, new_hist):
    """Copy contact flags and tangential history [m] of pairs present in both lists."""
    n = new_start.shape[0] - 1
    for i in prange(n):
        a0 = old_start[i]
        a1 = old_start[i + 1]
        for p in range(new_start[i], new_start[i + 1]):
            j = new_j[p]
            new_flag[p] = 0
            new_hist[p, 0] = 0.0
            new_hist[p, 1] = 0.0
            new_hist[p, 2] = 0.0
            for q in range(a0, a1):      # both rows sorted: could merge, rows are short
                if old_j[q] == j:
                    if old_flag[q]:
                        new_flag[p] = 1
                        new_hist[p, 0] = old_hist[q, 0]
                        new_hist[p, 1] = old_hist[q, 1]
                        new_hist[p, 2] = old_hist[q, 2]
                    a0 = q + 1
                    break


@njit(cache=True)
def pair_first_index(nb_start):
    """The first member i of every pair slot (inverse of the CSR row pointer)."""
    n = nb_start.shape[0] - 1
    out = np.empty(nb_start[n], np.int32)
    for i in range(n):
        for p in range(nb_start[i], nb_start[i + 1]):
            out[p] = i
    return out
