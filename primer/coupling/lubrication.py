r"""A short-range lubrication force between near-contacting particles (Ness & Sun 2015 style).

Unresolved CFD-DEM sees the fluid only on the scale of the mesh; the thin films between nearly
touching spheres, where a suspension's extra dissipation lives, are below it. The leading (squeeze)
term of the lubrication force between spheres i, j with surface gap h is

    F_i = -(6π η a*² / h) ((v_i - v_j)·n) n,     a* = a_i a_j / (a_i + a_j),   n = (x_i - x_j)/|x_i - x_j|,

regularised below h_min (also used while the spheres overlap, as Ness & Sun do) and switched off above
h_max. The force acts between particles only (equal and opposite: the particles' total momentum is
unchanged). It is stiff — its relaxation time m/β can be shorter than a coupling interval — so the
driver re-evaluates it every DEM step. Pairs are taken from the DEM's Verlet list, which holds every
pair within r_i + r_j + skin at its last build; a pair closing from farther than the skin since the
build would be missed, which needs h_max ≪ skin (defaults: h_max = 0.05 a, skin = 0.3 a).
Separations are plain differences x_i - x_j: right for the rheometer gap, which has no periodic
boundary; a periodic domain would need the minimum image (as the DEM's own pair kernel takes).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def lubrication_forces(pos, vel, radius, nb_start, nb_j, viscosity, h_min, h_max, out):
    """Add the squeeze lubrication force of every listed pair to ``out`` (N, 3) [N]; returns the pair count."""
    n = pos.shape[0]
    count = 0
    for i in range(n):
        for s in range(nb_start[i], nb_start[i + 1]):
            j = nb_j[s]
            dx = pos[i, 0] - pos[j, 0]
            dy = pos[i, 1] - pos[j, 1]
            dz = pos[i, 2] - pos[j, 2]
            dist = math.sqrt(dx * dx + dy * dy + dz * dz)
            h = dist - radius[i] - radius[j]
            if h >= h_max or dist == 0.0:
                continue
            h = max(h, h_min)
            nx, ny, nz = dx / dist, dy / dist, dz / dist
            vn = (vel[i, 0] - vel[j, 0]) * nx + (vel[i, 1] - vel[j, 1]) * ny + (vel[i, 2] - vel[j, 2]) * nz
            a = radius[i] * radius[j] / (radius[i] + radius[j])
            f = -6.0 * math.pi * viscosity * a * a / h * vn
            out[i, 0] += f * nx
            out[i, 1] += f * ny
            out[i, 2] += f * nz
            out[j, 0] -= f * nx
            out[j, 1] -= f * ny
            out[j, 2] -= f * nz
            count += 1
    return count
