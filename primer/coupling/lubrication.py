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
Separations are plain differences x_i - x_j (the rheometer has no periodic box); in a rotationally
periodic sector a slot's partner is the image of j rotated by its slot's m α, as in the DEM's own pair
kernel (:func:`primer.dem.forces.pair_forces`).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def lubrication_forces(pos, vel, radius, nb_start, nb_j, viscosity, h_min, h_max, out, nsec, rot, nb_m):
    """Add the squeeze lubrication force of every listed pair to ``out`` (N, 3) [N]; returns the pair count.
    In a sector (``nsec`` = k > 0) slot s's partner is nb_j[s] rotated by (cos, sin) = ``rot[nb_m[s]]``."""
    n = pos.shape[0]
    count = 0
    for i in range(n):
        for s in range(nb_start[i], nb_start[i + 1]):
            j = nb_j[s]
            xj, yj = pos[j, 0], pos[j, 1]
            vxj, vyj = vel[j, 0], vel[j, 1]
            c, sn, m = 1.0, 0.0, 0
            if nsec:
                m = nb_m[s]
                if m != 0:
                    c, sn = rot[m, 0], rot[m, 1]
                    xj, yj = c * xj - sn * yj, sn * xj + c * yj
                    vxj, vyj = c * vxj - sn * vyj, sn * vxj + c * vyj
            dx = pos[i, 0] - xj
            dy = pos[i, 1] - yj
            dz = pos[i, 2] - pos[j, 2]
            dist = math.sqrt(dx * dx + dy * dy + dz * dz)
            h = dist - radius[i] - radius[j]
            if h >= h_max or dist == 0.0:
                continue
            h = max(h, h_min)
            nx, ny, nz = dx / dist, dy / dist, dz / dist
            vn = (vel[i, 0] - vxj) * nx + (vel[i, 1] - vyj) * ny + (vel[i, 2] - vel[j, 2]) * nz
            a = radius[i] * radius[j] / (radius[i] + radius[j])
            f = -6.0 * math.pi * viscosity * a * a / h * vn
            fx, fy, fz = f * nx, f * ny, f * nz
            out[i, 0] += fx
            out[i, 1] += fy
            out[i, 2] += fz
            if not (j == i and 2 * m == nsec):
                # the image's force rotated back by -m α onto j
                out[j, 0] -= c * fx + sn * fy
                out[j, 1] -= c * fy - sn * fx
                out[j, 2] -= fz
            count += 1
    return count
