"""Per-pair contact forces over the half Verlet list (race-free: each pair slot is written once).

``mat`` (float64 array) carries the material scalars read by the kernels, in this order:
``[Y* (Pa), G* (Pa), beta, e, V_char (m/s), mu, mu_r]`` — see :func:`material_vector`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .contact import contact_force, rolling_cdt
from .material import Material
from .neighbours import _min_image

MAT_YSTAR, MAT_GSTAR, MAT_BETA, MAT_E, MAT_VCHAR, MAT_MU, MAT_MUR = range(7)


def material_vector(material: Material, char_speed: float = 1.0) -> np.ndarray:
    """Pack a :class:`Material` for the kernels (``char_speed`` [m/s] is used by the Hooke model only)."""
    return np.array([material.effective_youngs_modulus, material.effective_shear_modulus, material.beta,
                     material.restitution, char_speed, material.friction, material.rolling_friction])


@njit(cache=True, parallel=True)
def pair_forces(pos, vel, omg, radius, mass, nb_start, nb_j, pair_flag, pair_hist, pair_force,
                pair_tq, pair_roll, mat, normal_model, rolling, dt, length, periodic, overlap_limit):
    """Contact forces of every pair slot of the Verlet list.

    Writes, for slots in contact, the force on i [N] (``pair_force``), ``tq = -n x F_t`` [N]
    (torques r_i tq on i and r_j tq on j) and the rolling torque on i [N m]; updates the history [m];
    clears flag and history of slots that left contact. Returns (number of contacts, number of
    contacts with overlap > overlap_limit (r_i + r_j) or coincident centres)."""
    n = pos.shape[0]
    ystar = mat[MAT_YSTAR]
    gstar = mat[MAT_GSTAR]
    beta = mat[MAT_BETA]
    rest = mat[MAT_E]
    vchar = mat[MAT_VCHAR]
    mu = mat[MAT_MU]
    mu_r = mat[MAT_MUR]
    ncontact = 0
    nbad = 0
    for i in prange(n):
        xi = pos[i, 0]
        yi = pos[i, 1]
        zi = pos[i, 2]
        ri = radius[i]
        mi = mass[i]
        for p in range(nb_start[i], nb_start[i + 1]):
            j = nb_j[p]
            dx = _min_image(xi - pos[j, 0], length[0], periodic[0])
            dy = _min_image(yi - pos[j, 1], length[1], periodic[1])
            dz = zi - pos[j, 2]
            rj = radius[j]
            rsum = ri + rj
            d2 = dx * dx + dy * dy + dz * dz
            if d2 < rsum * rsum:
                if d2 == 0.0:
                    nbad += 1
                    continue
                d = math.sqrt(d2)
                inv = 1.0 / d
                nx = dx * inv
                ny = dy * inv
                nz = dz * inv
                overlap = rsum - d
                mj = mass[j]
                rstar = ri * rj / rsum
                mstar = mi * mj / (mi + mj)
                fx, fy, fz, tqx, tqy, tqz, hx, hy, hz, fn = contact_force(
                    normal_model, nx, ny, nz, overlap,
                    vel[i, 0] - vel[j, 0], vel[i, 1] - vel[j, 1], vel[i, 2] - vel[j, 2],
                    ri * omg[i, 0] + rj * omg[j, 0], ri * omg[i, 1] + rj * omg[j, 1],
                    ri * omg[i, 2] + rj * omg[j, 2],
                    ystar, gstar, rstar, mstar, beta, rest, vchar, mu,
                    pair_hist[p, 0], pair_hist[p, 1], pair_hist[p, 2], dt)
                pair_hist[p, 0] = hx
                pair_hist[p, 1] = hy
                pair_hist[p, 2] = hz
                pair_force[p, 0] = fx
                pair_force[p, 1] = fy
                pair_force[p, 2] = fz
                pair_tq[p, 0] = tqx
                pair_tq[p, 1] = tqy
                pair_tq[p, 2] = tqz
                if rolling:
                    mx, my, mz = rolling_cdt(omg[i, 0] - omg[j, 0], omg[i, 1] - omg[j, 1],
                                             omg[i, 2] - omg[j, 2], mu_r, rstar, fn)
                    pair_roll[p, 0] = mx
                    pair_roll[p, 1] = my
                    pair_roll[p, 2] = mz
                pair_flag[p] = 1
                ncontact += 1
                if overlap > overlap_limit * rsum:
                    nbad += 1
            elif pair_flag[p]:
                pair_flag[p] = 0
                pair_hist[p, 0] = 0.0
                pair_hist[p, 1] = 0.0
                pair_hist[p, 2] = 0.0
                pair_force[p, 0] = 0.0
                pair_force[p, 1] = 0.0
                pair_force[p, 2] = 0.0
    return ncontact, nbad
