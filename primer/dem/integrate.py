"""Velocity Verlet (translation + rotation) fused with force gathering and wall contacts.

One DEM step, in the LAMMPS order (``fix nve/sphere``):

1. initial integrate: ``v += dt/2 F/m``, ``omega += dt/2 T/I``, ``x += dt v`` (periodic wrap);
2. rebuild the Verlet list if a particle moved more than skin/2 since the last build;
3. pair forces (:func:`primer.dem.forces.pair_forces`), velocities at the half step (as LIGGGHTS);
4. gather pair forces per particle, add wall contacts, external force/torque and gravity, then the
   final integrate ``v += dt/2 F/m``, ``omega += dt/2 T/I``.

Steps 4 and the next step's 1 run in the same particle loop (:func:`gather_and_integrate`), with the
two half kicks applied one after the other so that the arithmetic is identical whether steps are run
in one call or many (restarts and chunked runs are bit-identical).

Velocity used by the velocity-dependent laws (damping, tangential history, rolling). LAMMPS and
LIGGGHTS evaluate them with the half-step velocity ``v(t - dt/2)``, a first-order error in dt: for
strong damping (e = 0.1) the restitution is 1.7 % low at dt = T_c/100. The default here
(``velocity_estimate="predicted"``) uses ``v(t - dt/2) + dt/2 F(t - dt)/m``, which is v(t) to O(dt^2)
and brings the error below 0.1 %; ``"half_step"`` reproduces the LAMMPS/LIGGGHTS behaviour.

Moments of inertia are those of solid spheres, I = 2/5 m r^2 [kg m^2].
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .contact import contact_force, rolling_cdt
from .forces import MAT_BETA, MAT_E, MAT_GSTAR, MAT_MU, MAT_MUR, MAT_VCHAR, MAT_YSTAR, pair_forces
from .neighbours import _min_image, build_verlet_list, reverse_index, transfer_history
from .walls import N_WALLS, wall_geometry

STATUS_OK = 0
STATUS_NONFINITE = 1
STATUS_OVERLAP = 2
STATUS_ESCAPED = 3
STATUS_NAMES = {STATUS_NONFINITE: "non-finite position or velocity (NaN/inf)",
                STATUS_OVERLAP: "runaway overlap (overlap above the limit)",
                STATUS_ESCAPED: "particle left the domain"}


@njit(cache=True, inline="always")
def _wrap(x, lo, length, periodic):
    if periodic:
        if x < lo:
            x += length
        elif x >= lo + length:
            x -= length
    return x


@njit(cache=True, parallel=True)
def initial_integrate(pos, vel, omg, force, torque, inv_mass, inv_inertia, dt, x_build, half_skin2,
                      lo, length, periodic, vel_pred, omg_pred, predict):
    """First half kick + drift. Returns the number of particles that moved more than skin/2 (or
    became non-finite) since the last list build.

    If ``predict``, also writes the full-step velocity estimates ``v + dt/2 F_old/m`` and
    ``omega + dt/2 T_old/I`` used by the damping and tangential laws (see :mod:`.integrate`)."""
    n = pos.shape[0]
    nexceed = 0
    for i in prange(n):
        hm = 0.5 * dt * inv_mass[i]
        hi = 0.5 * dt * inv_inertia[i]
        vx = vel[i, 0] + force[i, 0] * hm
        vy = vel[i, 1] + force[i, 1] * hm
        vz = vel[i, 2] + force[i, 2] * hm
        vel[i, 0] = vx
        vel[i, 1] = vy
        vel[i, 2] = vz
        wx = omg[i, 0] + torque[i, 0] * hi
        wy = omg[i, 1] + torque[i, 1] * hi
        wz = omg[i, 2] + torque[i, 2] * hi
        omg[i, 0] = wx
        omg[i, 1] = wy
        omg[i, 2] = wz
        if predict:
            vel_pred[i, 0] = vx + force[i, 0] * hm
            vel_pred[i, 1] = vy + force[i, 1] * hm
            vel_pred[i, 2] = vz + force[i, 2] * hm
            omg_pred[i, 0] = wx + torque[i, 0] * hi
            omg_pred[i, 1] = wy + torque[i, 1] * hi
            omg_pred[i, 2] = wz + torque[i, 2] * hi
        x = _wrap(pos[i, 0] + dt * vx, lo[0], length[0], periodic[0])
        y = _wrap(pos[i, 1] + dt * vy, lo[1], length[1], periodic[1])
        z = pos[i, 2] + dt * vz
        pos[i, 0] = x
        pos[i, 1] = y
        pos[i, 2] = z
        ddx = _min_image(x - x_build[i, 0], length[0], periodic[0])
        ddy = _min_image(y - x_build[i, 1], length[1], periodic[1])
        ddz = z - x_build[i, 2]
        if not (ddx * ddx + ddy * ddy + ddz * ddz <= half_skin2):
            nexceed += 1
    return nexceed


@njit(cache=True, parallel=True)
def gather_and_integrate(pos, vel, omg, force, torque, radius, mass, inv_mass, inv_inertia,
                         ext_force, ext_torque, gravity, nb_start, rev_start, rev_pair, pair_flag,
                         pair_force, pair_tq, pair_roll, rolling, wall_flag, wall_hist, wall_force, wp,
                         wflags, mat, normal_model, dt, do_next, x_build, half_skin2, lo, length,
                         periodic, overlap_limit, vel_pred, omg_pred, predict):
    """Gather pair forces, add walls/external/gravity, final half kick and (if ``do_next``) the next
    step's half kick and drift. Returns (particles past skin/2, wall contacts, bad wall overlaps)."""
    n = pos.shape[0]
    ystar = mat[MAT_YSTAR]
    gstar = mat[MAT_GSTAR]
    beta = mat[MAT_BETA]
    rest = mat[MAT_E]
    vchar = mat[MAT_VCHAR]
    mu = mat[MAT_MU]
    mu_r = mat[MAT_MUR]
    nexceed = 0
    nwall = 0
    nbad = 0
    for i in prange(n):
        ri = radius[i]
        fx = 0.0
        fy = 0.0
        fz = 0.0
        tx = 0.0
        ty = 0.0
        tz = 0.0
        for p in range(nb_start[i], nb_start[i + 1]):
            if pair_flag[p]:
                fx += pair_force[p, 0]
                fy += pair_force[p, 1]
                fz += pair_force[p, 2]
                tx += ri * pair_tq[p, 0]
                ty += ri * pair_tq[p, 1]
                tz += ri * pair_tq[p, 2]
                if rolling:
                    tx += pair_roll[p, 0]
                    ty += pair_roll[p, 1]
                    tz += pair_roll[p, 2]
        for q in range(rev_start[i], rev_start[i + 1]):
            p = rev_pair[q]
            if pair_flag[p]:
                fx -= pair_force[p, 0]
                fy -= pair_force[p, 1]
                fz -= pair_force[p, 2]
                tx += ri * pair_tq[p, 0]
                ty += ri * pair_tq[p, 1]
                tz += ri * pair_tq[p, 2]
                if rolling:
                    tx -= pair_roll[p, 0]
                    ty -= pair_roll[p, 1]
                    tz -= pair_roll[p, 2]
        # walls
        xi = pos[i, 0]
        yi = pos[i, 1]
        zi = pos[i, 2]
        for w in range(N_WALLS):
            if not wflags[w]:
                continue
            ov, nx, ny, nz, cx, cy, cz, wvx, wvy, wvz = wall_geometry(w, xi, yi, zi, ri, wp)
            if ov > 0.0:
                mi = mass[i]
                wfx, wfy, wfz, tqx, tqy, tqz, hx, hy, hz, fn = contact_force(
                    normal_model, nx, ny, nz, ov,
                    vel_pred[i, 0] - wvx, vel_pred[i, 1] - wvy, vel_pred[i, 2] - wvz,
                    ri * omg_pred[i, 0], ri * omg_pred[i, 1], ri * omg_pred[i, 2],
                    ystar, gstar, ri, mi, beta, rest, vchar, mu,
                    wall_hist[i, w, 0], wall_hist[i, w, 1], wall_hist[i, w, 2], dt)
                wall_hist[i, w, 0] = hx
                wall_hist[i, w, 1] = hy
                wall_hist[i, w, 2] = hz
                wall_force[i, w, 0] = wfx
                wall_force[i, w, 1] = wfy
                wall_force[i, w, 2] = wfz
                wall_flag[i, w] = 1
                fx += wfx
                fy += wfy
                fz += wfz
                tx += ri * tqx
                ty += ri * tqy
                tz += ri * tqz
                if rolling:
                    mx, my, mz = rolling_cdt(omg_pred[i, 0], omg_pred[i, 1], omg_pred[i, 2], mu_r, ri,
                                             fn)
                    tx += mx
                    ty += my
                    tz += mz
                nwall += 1
                if ov > overlap_limit * 2.0 * ri:
                    nbad += 1
            elif wall_flag[i, w]:
                wall_flag[i, w] = 0
                wall_hist[i, w, 0] = 0.0
                wall_hist[i, w, 1] = 0.0
                wall_hist[i, w, 2] = 0.0
                wall_force[i, w, 0] = 0.0
                wall_force[i, w, 1] = 0.0
                wall_force[i, w, 2] = 0.0
        m = mass[i]
        fx += ext_force[i, 0] + m * gravity[0]
        fy += ext_force[i, 1] + m * gravity[1]
        fz += ext_force[i, 2] + m * gravity[2]
        tx += ext_torque[i, 0]
        ty += ext_torque[i, 1]
        tz += ext_torque[i, 2]
        force[i, 0] = fx
        force[i, 1] = fy
        force[i, 2] = fz
        torque[i, 0] = tx
        torque[i, 1] = ty
        torque[i, 2] = tz
        hm = 0.5 * dt * inv_mass[i]
        hi = 0.5 * dt * inv_inertia[i]
        vx = vel[i, 0] + fx * hm
        vy = vel[i, 1] + fy * hm
        vz = vel[i, 2] + fz * hm
        wx = omg[i, 0] + tx * hi
        wy = omg[i, 1] + ty * hi
        wz = omg[i, 2] + tz * hi
        if do_next:
            vx = vx + fx * hm
            vy = vy + fy * hm
            vz = vz + fz * hm
            wx = wx + tx * hi
            wy = wy + ty * hi
            wz = wz + tz * hi
            if predict:
                vel_pred[i, 0] = vx + fx * hm
                vel_pred[i, 1] = vy + fy * hm
                vel_pred[i, 2] = vz + fz * hm
                omg_pred[i, 0] = wx + tx * hi
                omg_pred[i, 1] = wy + ty * hi
                omg_pred[i, 2] = wz + tz * hi
            x = _wrap(xi + dt * vx, lo[0], length[0], periodic[0])
            y = _wrap(yi + dt * vy, lo[1], length[1], periodic[1])
            z = zi + dt * vz
            pos[i, 0] = x
            pos[i, 1] = y
            pos[i, 2] = z
            ddx = _min_image(x - x_build[i, 0], length[0], periodic[0])
            ddy = _min_image(y - x_build[i, 1], length[1], periodic[1])
            ddz = z - x_build[i, 2]
            if not (ddx * ddx + ddy * ddy + ddz * ddz <= half_skin2):
                nexceed += 1
        vel[i, 0] = vx
        vel[i, 1] = vy
        vel[i, 2] = vz
        omg[i, 0] = wx
        omg[i, 1] = wy
        omg[i, 2] = wz
    return nexceed, nwall, nbad


@njit(cache=True)
def check_positions(pos, vel, lo, hi, periodic, radius):
    """First particle with a non-finite position/velocity (status 1) or outside the box by more than
    a diameter (status 3); (0, -1) if none."""
    n = pos.shape[0]
    for i in range(n):
        for d in range(3):
            if not (math.isfinite(pos[i, d]) and math.isfinite(vel[i, d])):
                return STATUS_NONFINITE, i
    for i in range(n):
        for d in range(3):
            if not periodic[d]:
                tol = 2.0 * radius[i]
                if pos[i, d] < lo[d] - tol or pos[i, d] > hi[d] + tol:
                    return STATUS_ESCAPED, i
    return STATUS_OK, -1


@njit(cache=True)
def rebuild(pos, vel, radius, skin, lo, hi, cell, ncell, periodic, length, x_build,
            nb_start, nb_j, pair_flag, pair_hist):
    """Rebuild the Verlet list keeping contact history. Returns (status, particle, new lists...)."""
    status, bad = check_positions(pos, vel, lo, hi, periodic, radius)
    new_start, new_j = build_verlet_list(pos, radius, skin, lo, cell, ncell, periodic, length)
    npairs = new_j.shape[0]
    new_flag = np.zeros(npairs, np.uint8)
    new_hist = np.zeros((npairs, 3))
    transfer_history(nb_start, nb_j, pair_flag, pair_hist, new_start, new_j, new_flag, new_hist)
    rev_start, rev_pair = reverse_index(new_start, new_j)
    x_build[:, :] = pos
    return status, bad, new_start, new_j, rev_start, rev_pair, new_flag, new_hist


@njit(cache=True)
def run_steps(nsteps, pos, vel, omg, force, torque, radius, mass, inv_mass, inv_inertia,
              ext_force, ext_torque, gravity, x_build, nb_start, nb_j, rev_start, rev_pair, pair_flag,
              pair_hist, pair_force, pair_tq, pair_roll, wall_flag, wall_hist, wall_force, wp, wflags,
              mat, normal_model, rolling, dt, skin, lo, hi, cell, ncell, periodic, length,
              overlap_limit, vel_pred, omg_pred, predict):
    """Advance ``nsteps`` velocity-Verlet steps. Returns (info int64[6], lists...).

    ``info = [status, steps done, bad particle, contacts, wall contacts, rebuilds]``."""
    info = np.zeros(6, np.int64)
    half_skin2 = 0.25 * skin * skin
    nexceed = initial_integrate(pos, vel, omg, force, torque, inv_mass, inv_inertia, dt, x_build,
                                half_skin2, lo, length, periodic, vel_pred, omg_pred, predict)
    for s in range(nsteps):
        if nexceed > 0:
            status, bad, nb_start, nb_j, rev_start, rev_pair, pair_flag, pair_hist = rebuild(
                pos, vel, radius, skin, lo, hi, cell, ncell, periodic, length, x_build,
                nb_start, nb_j, pair_flag, pair_hist)
            npairs = nb_j.shape[0]
            pair_force = np.zeros((npairs, 3))
            pair_tq = np.zeros((npairs, 3))
            pair_roll = np.zeros((npairs, 3))
            info[5] += 1
            if status != STATUS_OK:
                info[0] = status
                info[1] = s
                info[2] = bad
                break
        ncontact, nbad = pair_forces(pos, vel_pred, omg_pred, radius, mass, nb_start, nb_j, pair_flag, pair_hist,
                                     pair_force, pair_tq, pair_roll, mat, normal_model, rolling, dt,
                                     length, periodic, overlap_limit)
        nexceed, nwall, nbadw = gather_and_integrate(
            pos, vel, omg, force, torque, radius, mass, inv_mass, inv_inertia, ext_force, ext_torque,
            gravity, nb_start, rev_start, rev_pair, pair_flag, pair_force, pair_tq, pair_roll, rolling,
            wall_flag, wall_hist, wall_force, wp, wflags, mat, normal_model, dt, s < nsteps - 1,
            x_build, half_skin2, lo, length, periodic, overlap_limit, vel_pred, omg_pred, predict)
        info[1] = s + 1
        info[3] = ncontact
        info[4] = nwall
        if nbad + nbadw > 0:
            info[0] = STATUS_OVERLAP
            break
    return (info, nb_start, nb_j, rev_start, rev_pair, pair_flag, pair_hist, pair_force, pair_tq,
            pair_roll)
