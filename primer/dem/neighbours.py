"""O(N) neighbour search: cell list + half Verlet list with a skin, periodic in x and y.

The Verlet list is a compressed-sparse-row (CSR) *half* list: the neighbours ``j > i`` of particle i are
``nb_j[nb_start[i]:nb_start[i+1]]`` (sorted ascending), every pair with
``|x_i - x_j| < r_i + r_j + skin`` (minimum image in periodic directions). Each pair slot p is one
pair (``pair_first_index(nb_start)[p]``, ``nb_j[p]``); the force kernels loop over the slots and add
each force to both particles, so no reverse (second-member) list is needed: the rows are split into
:func:`pair_chunks` chunks, each adding into its own window of an accumulator (:func:`chunk_windows`).

The list is rebuilt when any particle has moved more than skin/2 since the last build (checked by the
integrator). Contact history lives in per-pair arrays and is carried from the old list to the new one
by :func:`transfer_history` (pairs are matched by particle indices, so history survives rebuilds).

Rotationally periodic sector (0 <= theta < alpha = 2 pi / k, :func:`primer.dem.walls.rheometer_sector`):
a pair slot is a triple (i, j, m): particle i and the image of j rotated by m alpha about z, ``nb_m[p] =
m`` in [0, k). The list holds every triple with ``|x_i - R(m alpha) x_j| < r_i + r_j + skin`` and either
j > i, or j = i and 0 < 2 m <= k (a particle and its own image: the triples (i, i, m) and (i, i, k - m)
are one contact seen from its two ends). Near the axis the wedge is narrower than the cutoff, so a
particle may meet several images of one partner, and its own: all are in the list
(:func:`build_sector_list`). The centres are folded into the wedge at every build
(:func:`sector_fold`); :func:`transfer_history_sector` renames the image codes and rotates the history
of the folded particles.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

__all__ = ["cell_grid", "build_verlet_list", "list_build_seconds", "transfer_history", "pair_first_index", "pair_chunks", "chunk_windows",
           "spatial_order", "build_sector_list", "transfer_history_sector", "sector_fold", "rotate_rows"]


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


def list_build_seconds(pos, radius, skin: float, lo, hi, periodic, repeats: int = 7, threads: int | None = 1) -> float:
    """Wall-clock time [s] of one :func:`cell_grid` + :func:`build_verlet_list` build of ``pos`` [m] with
    radii ``radius`` [m] and ``skin`` [m] in the box ``lo``-``hi`` [m]: the best of ``repeats`` builds
    after one untimed build (compilation), on ``threads`` numba threads (``None``: as set). The best of
    several is the cost of the code; the others include what else the machine was doing."""
    import time

    from .._threads import numba_threads
    if int(repeats) < 1:
        raise ValueError(f"repeats = {repeats!r} is not allowed: it must be an integer >= 1")
    pos = np.ascontiguousarray(pos, float)
    radius = np.broadcast_to(np.asarray(radius, float), (pos.shape[0],)).copy()
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    per = np.asarray(periodic, np.int64)
    ncell, cell = cell_grid(lo, hi, 2 * float(radius.max()) + skin, per)
    best = math.inf
    with numba_threads(threads):
        build_verlet_list(pos, radius, skin, lo, cell, ncell, per, hi - lo)
        for _ in range(int(repeats)):
            t0 = time.perf_counter()
            build_verlet_list(pos, radius, skin, lo, cell, ncell, per, hi - lo)
            best = min(best, time.perf_counter() - t0)
    return best


@njit(cache=True, parallel=True)
def transfer_history(old_start, old_j, old_flag, old_hist, new_start, new_j, new_flag, new_hist):
    """Copy contact flags and histories (every column of ``old_hist``, (P, H)) of pairs present in both
    lists."""
    n = new_start.shape[0] - 1
    width = new_hist.shape[1]
    for i in prange(n):
        a0 = old_start[i]
        a1 = old_start[i + 1]
        for p in range(new_start[i], new_start[i + 1]):
            j = new_j[p]
            new_flag[p] = 0
            for col in range(width):
                new_hist[p, col] = 0.0
            for q in range(a0, a1):      # both rows sorted: could merge, rows are short
                if old_j[q] == j:
                    if old_flag[q]:
                        new_flag[p] = 1
                        for col in range(width):
                            new_hist[p, col] = old_hist[q, col]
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


ROWS_PER_CHUNK = 4096
"""Rows of the list per chunk of the pair pass (:func:`pair_chunks`)."""

MAX_CHUNKS = 64


@njit(cache=True)
def pair_chunks(n):
    """The default number C of chunks of rows the pair pass is split into for ``n`` particles: 2 up to
    3 :data:`ROWS_PER_CHUNK` rows, then one per :data:`ROWS_PER_CHUNK`, at most :data:`MAX_CHUNKS`
    (64, the bits of a chunk mask). A function of n only, never of the thread count, so the sums and
    the results are the same on any number of threads; at most C threads share the pass."""
    return min(MAX_CHUNKS, max(2, n // ROWS_PER_CHUNK))


@njit(cache=True)
def chunk_windows(nb_start, nb_j, nchunk):
    """Where each chunk of the pair pass adds its forces. Chunk c holds the rows c N/C <= i < (c+1) N/C
    of the half list; its forces go to the particles of its slots, all in [lo_c, hi_c) with lo_c its
    first row (j > i in a half list) and hi_c past its largest partner. Each chunk gets that window of
    a flat accumulator: particle k of chunk c is row ``offset[c] + k - lo[c]``. ``mask[k]`` has bit c
    set if chunk c adds to particle k (the gather reads only those rows, in chunk order). Returns (lo
    int64[C], offset int64[C+1], mask uint64[N])."""
    n = nb_start.shape[0] - 1
    lo = np.empty(nchunk, np.int64)
    offset = np.zeros(nchunk + 1, np.int64)
    mask = np.zeros(n, np.uint64)
    for c in range(nchunk):
        r0 = c * n // nchunk
        r1 = (c + 1) * n // nchunk
        bit = np.uint64(1) << np.uint64(c)
        hi = r1
        for i in range(r0, r1):
            if nb_start[i + 1] > nb_start[i]:
                mask[i] |= bit
            for p in range(nb_start[i], nb_start[i + 1]):
                j = nb_j[p]
                mask[j] |= bit
                hi = max(hi, j + 1)
        lo[c] = r0
        offset[c + 1] = offset[c] + (hi - r0)
    return lo, offset, mask


# ---------------------------------------------------------------------------- rotationally periodic sector
@njit(cache=True, inline="always")
def _wedge_distance(px, py, ca, sa):
    """Distance [m] of the point (px, py) from the wedge 0 <= theta <= alpha (0 inside), with (ca, sa)
    = (cos alpha, sin alpha), alpha < pi: the wedge is convex, so from outside the nearest point is on
    one of its two rays."""
    if py >= 0.0 and ca * py - sa * px <= 0.0:
        return 0.0
    rho = math.sqrt(px * px + py * py)
    d0 = abs(py) if px >= 0.0 else rho
    da = abs(ca * py - sa * px) if ca * px + sa * py >= 0.0 else rho
    return min(d0, da)


@njit(cache=True, inline="always")
def _clamped_cell(x, lo, cell, ncell):
    kd = int(math.floor((x - lo) / cell))
    if kd < 0:
        return 0
    if kd >= ncell:
        return ncell - 1
    return kd


@njit(cache=True, parallel=True)
def _scan_sector(pos, radius, skin, reach, cstart, order, lo, cell, ncell, rot, nb_start, nb_j, nb_m, fill):
    n = pos.shape[0]
    k = rot.shape[0]
    ca = rot[1, 0]
    sa = rot[1, 1]
    # pruning of images: a point farther than the cutoff from the wedge has no partner; the 1e-9 slack
    # covers centres folded onto a cut with round-off
    prune = reach * (1.0 + 1e-9)
    for i in prange(n):
        xi = pos[i, 0]
        yi = pos[i, 1]
        zi = pos[i, 2]
        ri = radius[i]
        cnt = 0
        base = nb_start[i] if fill else 0
        cz = _clamped_cell(zi, lo[2], cell[2], ncell[2])
        for m in range(k):
            # |x_i - R(m a) x_j| = |R(-m a) x_i - x_j|: the partners of image m are the particles near
            # x_i rotated by -m alpha
            c = rot[m, 0]
            s = rot[m, 1]
            px = c * xi + s * yi
            py = -s * xi + c * yi
            if m > 0 and _wedge_distance(px, py, ca, sa) >= prune:
                continue
            cx = _clamped_cell(px, lo[0], cell[0], ncell[0])
            cy = _clamped_cell(py, lo[1], cell[1], ncell[1])
            for kx in range(max(cx - 1, 0), min(cx + 2, ncell[0])):
                for ky in range(max(cy - 1, 0), min(cy + 2, ncell[1])):
                    for kz in range(max(cz - 1, 0), min(cz + 2, ncell[2])):
                        cc = (kx * ncell[1] + ky) * ncell[2] + kz
                        for q in range(cstart[cc], cstart[cc + 1]):
                            j = order[q]
                            if j < i or (j == i and (m == 0 or 2 * m > k)):
                                continue
                            dx = px - pos[j, 0]
                            dy = py - pos[j, 1]
                            dz = zi - pos[j, 2]
                            cut = ri + radius[j] + skin
                            if dx * dx + dy * dy + dz * dz < cut * cut:
                                if fill:
                                    nb_j[base + cnt] = j
                                    nb_m[base + cnt] = m
                                cnt += 1
        if fill:
            # insertion sort of the row by (j, m): canonical order independent of the traversal
            for a in range(base + 1, base + cnt):
                vj = nb_j[a]
                vm = nb_m[a]
                key = vj * k + vm
                b = a - 1
                while b >= base and nb_j[b] * k + nb_m[b] > key:
                    nb_j[b + 1] = nb_j[b]
                    nb_m[b + 1] = nb_m[b]
                    b -= 1
                nb_j[b + 1] = vj
                nb_m[b + 1] = vm
        else:
            nb_start[i + 1] = cnt


@njit(cache=True)
def build_sector_list(pos, radius, skin, lo, cell, ncell, rot, reach):
    """Half list (CSR) of the sector's triples (i, j, m) closer than r_i + r_j + skin [m] (module
    docstring). ``rot`` is the (k, 2) table of (cos m alpha, sin m alpha)
    (:func:`~primer.dem.walls.sector_rotations`), ``reach`` [m] the largest cutoff 2 r_max + skin; the
    cells (``lo``, ``cell``, ``ncell``) cover the wedge's bounding box (not periodic) and the centres are
    in the wedge (:func:`sector_fold`). Returns (nb_start int64[N+1], nb_j int64[P], nb_m int8[P])."""
    n = pos.shape[0]
    periodic = np.zeros(3, np.int64)
    cid, cstart, order = _bin_particles(pos, lo, cell, ncell, periodic)
    nb_start = np.zeros(n + 1, np.int64)
    dj = np.empty(0, np.int64)
    dm = np.empty(0, np.int8)
    _scan_sector(pos, radius, skin, reach, cstart, order, lo, cell, ncell, rot, nb_start, dj, dm, False)
    for i in range(n):
        nb_start[i + 1] += nb_start[i]
    nb_j = np.empty(nb_start[n], np.int64)
    nb_m = np.empty(nb_start[n], np.int8)
    _scan_sector(pos, radius, skin, reach, cstart, order, lo, cell, ncell, rot, nb_start, nb_j, nb_m, True)
    return nb_start, nb_j, nb_m


@njit(cache=True)
def sector_fold(pos, rot):
    """Rotate every centre outside the wedge 0 <= theta < alpha into it, by R(q_i alpha) about z.
    Returns q (int64[N], in [0, k); 0 for centres already inside)."""
    n = pos.shape[0]
    k = rot.shape[0]
    alpha = 2.0 * math.pi / k
    ca = rot[1, 0]
    sa = rot[1, 1]
    q = np.zeros(n, np.int64)
    for i in range(n):
        x = pos[i, 0]
        y = pos[i, 1]
        if y >= 0.0 and ca * y - sa * x < 0.0:
            continue
        w = int(math.floor(math.atan2(y, x) / alpha))   # the wedge the centre is in, -k/2 <= w <= k/2
        qi = (-w) % k
        if qi == 0:
            continue
        c = rot[qi, 0]
        s = rot[qi, 1]
        pos[i, 0] = c * x - s * y
        pos[i, 1] = s * x + c * y
        q[i] = qi
    return q


@njit(cache=True)
def rotate_rows(a, q, rot):
    """Rotate the x, y components of every 3-vector of row i of ``a`` ((N, 3) or (N, W, 3)) by
    R(q_i alpha) about z, as :func:`sector_fold` did to the centres."""
    n = q.shape[0]
    b = a.reshape(n, -1, 3)
    for i in range(n):
        if q[i] == 0:
            continue
        c = rot[q[i], 0]
        s = rot[q[i], 1]
        for w in range(b.shape[1]):
            x = b[i, w, 0]
            y = b[i, w, 1]
            b[i, w, 0] = c * x - s * y
            b[i, w, 1] = s * x + c * y


@njit(cache=True, parallel=True)
def transfer_history_sector(old_start, old_j, old_m, old_flag, old_hist, new_start, new_j, new_m, new_flag,
                            new_hist, q, rot):
    """:func:`transfer_history` for the sector after a fold by R(q alpha): the triple (i, j, m) of the
    old list is (i, j, m + q_i - q_j mod k) of the new one, and its history [m], a vector of the frame
    of i, is rotated by R(q_i alpha) (each 3-vector of its H columns)."""
    n = new_start.shape[0] - 1
    width = new_hist.shape[1]
    k = rot.shape[0]
    for i in prange(n):
        a0 = old_start[i]
        a1 = old_start[i + 1]
        c = rot[q[i], 0]
        s = rot[q[i], 1]
        for p in range(new_start[i], new_start[i + 1]):
            j = new_j[p]
            m_old = (np.int64(new_m[p]) - q[i] + q[j]) % k
            new_flag[p] = 0
            for col in range(width):
                new_hist[p, col] = 0.0
            for b in range(a0, a1):      # the renaming does not keep the row order: a full row search
                if old_j[b] == j and old_m[b] == m_old:
                    if old_flag[b]:
                        new_flag[p] = 1
                        for col in range(0, width, 3):     # every history is a 3-vector of the frame of i
                            hx = old_hist[b, col]
                            hy = old_hist[b, col + 1]
                            new_hist[p, col] = c * hx - s * hy
                            new_hist[p, col + 1] = s * hx + c * hy
                            new_hist[p, col + 2] = old_hist[b, col + 2]
                    break
