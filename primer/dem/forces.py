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


@njit(cache=True, inline="always")
def material_constants(mat):
    """(Y*, G*, β, e, v_char, μ, μ_r) from the vector of :func:`material_vector`."""
    return (mat[MAT_YSTAR], mat[MAT_GSTAR], mat[MAT_BETA], mat[MAT_E], mat[MAT_VCHAR], mat[MAT_MU],
            mat[MAT_MUR])


@njit(cache=True, inline="always")
def predicted_velocity(k, vel, omg, force, torque, inv_mass, inv_inertia, hdt):
    """Velocity estimate of particle k used by the velocity-dependent laws: ``v + hdt F/m`` [m/s] and
    ``omega + hdt T/I`` [rad/s] from the half-step values and the previous step's F, T."""
    hm = hdt * inv_mass[k]
    hi = hdt * inv_inertia[k]
    return (vel[k, 0] + hm * force[k, 0], vel[k, 1] + hm * force[k, 1], vel[k, 2] + hm * force[k, 2],
            omg[k, 0] + hi * torque[k, 0], omg[k, 1] + hi * torque[k, 1], omg[k, 2] + hi * torque[k, 2])


def material_vector(material: Material, char_speed: float = 1.0) -> np.ndarray:
    """Pack a :class:`Material` for the kernels (``char_speed`` [m/s] is used by the Hooke model only)."""
    return np.array([material.effective_youngs_modulus, material.effective_shear_modulus, material.beta,
                     material.restitution, char_speed, material.friction, material.rolling_friction])


@njit(cache=True, parallel=True)
def pair_forces(pos, vel, omg, force, torque, radius, mass, inv_mass, inv_inertia, hdt, pair_i, nb_j,
                pair_flag, pair_hist, pair_ft, pair_roll, mat, normal_model, rolling, dt, hw, margin, length,
                periodic, overlap_limit):
    """Contact forces of every pair slot p of the Verlet list (pair ``pair_i[p]``, ``nb_j[p]``).

    Velocities used by the laws are ``v + hdt F/m`` and ``omega + hdt T/I`` (``hdt`` = dt/2 gives the
    full-step prediction, 0 the half-step velocity; ``force``/``torque`` hold the previous step's).
    ``dt`` [s] advances the tangential history; ``hw`` [s] is the half-width of the window of the
    normal-damping mean (:func:`~primer.dem.contact.normal_damping_mean`, 0 = point law), and
    ``margin`` [m] bounds |v_n| hw over all pairs: pairs closer than r_i + r_j + margin are tested.
    Writes, for slots with a force, ``pair_ft[p] = (F on i [N], tq [N])`` with tq = -n x F_t (torques
    r_i tq on i and r_j tq on j) and the rolling torque on i [N m]; updates the history [m]. Flags:
    1 = in contact (overlap > 0), 2 = not touching but inside the damping window (a normal force
    only), 0 = no force; slots without a force always hold zeros (the gather may sum them without
    testing the flag). Returns (number of contacts, number of contacts with overlap > overlap_limit
    (r_i + r_j) or coincident centres)."""
    ystar, gstar, beta, rest, vchar, mu, mu_r = material_constants(mat)
    ncontact = 0
    nbad = 0
    # a flat loop over pair slots (not rows of particles): no inner loop of varying length, so no
    # mispredicted loop exits; the data of i is reread per slot but stays in cache (rows are sorted)
    for p in prange(nb_j.shape[0]):
        i = pair_i[p]
        j = nb_j[p]
        ri = radius[i]
        dx = _min_image(pos[i, 0] - pos[j, 0], length[0], periodic[0])
        dy = _min_image(pos[i, 1] - pos[j, 1], length[1], periodic[1])
        dz = pos[i, 2] - pos[j, 2]
        rj = radius[j]
        rsum = ri + rj
        d2 = dx * dx + dy * dy + dz * dz
        reach = rsum + margin
        if d2 < reach * reach:
            if d2 == 0.0:
                nbad += 1
                continue
            mi = mass[i]
            vxi, vyi, vzi, wxi, wyi, wzi = predicted_velocity(i, vel, omg, force, torque, inv_mass,
                                                              inv_inertia, hdt)
            d = math.sqrt(d2)
            inv = 1.0 / d
            nx = dx * inv
            ny = dy * inv
            nz = dz * inv
            overlap = rsum - d
            mj = mass[j]
            vxj, vyj, vzj, wxj, wyj, wzj = predicted_velocity(j, vel, omg, force, torque, inv_mass,
                                                              inv_inertia, hdt)
            rstar = ri * rj / rsum
            mstar = mi * mj / (mi + mj)
            fx, fy, fz, tqx, tqy, tqz, hx, hy, hz, fn = contact_force(
                normal_model, nx, ny, nz, overlap,
                vxi - vxj, vyi - vyj, vzi - vzj,
                ri * wxi + rj * wxj, ri * wyi + rj * wyj, ri * wzi + rj * wzj,
                ystar, gstar, rstar, mstar, beta, rest, vchar, mu,
                pair_hist[p, 0], pair_hist[p, 1], pair_hist[p, 2], dt, hw)
            if overlap <= 0.0 and fn == 0.0:
                if pair_flag[p]:
                    _clear_slot(p, pair_flag, pair_hist, pair_ft, pair_roll)
                continue
            pair_hist[p, 0] = hx
            pair_hist[p, 1] = hy
            pair_hist[p, 2] = hz
            pair_ft[p, 0] = fx
            pair_ft[p, 1] = fy
            pair_ft[p, 2] = fz
            pair_ft[p, 3] = tqx
            pair_ft[p, 4] = tqy
            pair_ft[p, 5] = tqz
            if overlap > 0.0:
                if rolling:
                    mx, my, mz = rolling_cdt(wxi - wxj, wyi - wyj, wzi - wzj, mu_r, rstar, fn)
                    pair_roll[p, 0] = mx
                    pair_roll[p, 1] = my
                    pair_roll[p, 2] = mz
                pair_flag[p] = 1
                ncontact += 1
                if overlap > overlap_limit * rsum:
                    nbad += 1
            else:
                # inside the damping window only: a normal force, no history, no rolling torque
                pair_flag[p] = 2
                for k in range(3):
                    pair_roll[p, k] = 0.0
        elif pair_flag[p]:
            _clear_slot(p, pair_flag, pair_hist, pair_ft, pair_roll)
    return ncontact, nbad


@njit(cache=True, inline="always")
def _clear_slot(p, pair_flag, pair_hist, pair_ft, pair_roll):
    """Slot p holds no force: flag, history and forces set to zero."""
    pair_flag[p] = 0
    for k in range(3):
        pair_hist[p, k] = 0.0
        pair_roll[p, k] = 0.0
    for k in range(6):
        pair_ft[p, k] = 0.0
