"""Velocity Verlet (translation + rotation) fused with force gathering and wall contacts.

One DEM step, in the LAMMPS order (``fix nve/sphere``):

1. initial integrate: ``v += dt/2 F/m``, ``omega += dt/2 T/I``, ``x += dt v`` (periodic wrap);
2. rebuild the Verlet list if a particle may have moved more than skin/2 since the last build: the
   bound is the sum over steps of dt max|v| (one max-reduction per drift, no per-particle
   displacement check against stored positions; measured -2.5 ns per particle-step at φ = 0.10);
3. pair forces (:func:`primer.dem.forces.pair_forces`) with the velocity estimate described below;
4. gather pair forces per particle, add wall contacts, external force/torque and gravity, then the
   final integrate ``v += dt/2 F/m``, ``omega += dt/2 T/I``.

Steps 4 and the next step's 1 run in the same particle loop (:func:`gather_and_integrate`), with the
two half kicks applied one after the other so that the arithmetic is identical whether steps are run
in one call or many (restarts and chunked runs are bit-identical).

Velocity used by the velocity-dependent laws (damping, tangential history, rolling). LAMMPS and
LIGGGHTS evaluate them with the half-step velocity ``v(t - dt/2)``, a first-order error in dt. The
default here (``velocity_estimate="predicted"``) uses ``v(t - dt/2) + dt/2 F(t - dt)/m``, which is v(t)
to O(dt^2); ``"half_step"`` reproduces the LAMMPS/LIGGGHTS behaviour.

Normal damping over the step. The Hertz damping gamma_n ~ delta^(1/4) switches on and off with an
infinite slope, so a damping force sampled at t misrepresents the impulse of the steps in which a
contact starts or ends: the restitution error is then first order and depends on where the start and
end fall within a step (e = 0.1 at T_c/50 ... T_c/51.5: -1.3 ... +1.7 %). By default
(``average``) the damping of a step is its mean over t +- dt/2,
:func:`~primer.dem.contact.normal_damping_mean` (a difference of G = integral of gamma_n, exact for an
overlap moving linearly): second order, phase independent, -0.30 % at T_c/50 for e = 0.1. Its window
reaches pairs and walls that are up to |v_n| dt/2 apart: they carry those forces only (flag 2;
``margin`` below bounds the distance at which they are looked for).

Moments of inertia are those of solid spheres, I = 2/5 m r^2 [kg m^2].
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .contact import contact_force, contact_force_call, contact_point_velocity, no_window_force
from .forces import pair_forces, predicted_velocity
from .records import PairList
from .neighbours import (build_sector_list, build_verlet_list, chunk_windows, pair_first_index, rotate_rows,
                         sector_fold, transfer_history, transfer_history_sector)
from .step_forces import apply_step_forces
from .walls import N_WALLS, WALL_BOTTOM, WALL_RIM, WALL_TOP, wall_geometry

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


@njit(cache=True, inline="always")
def _drift(pos, i, z_start, vx, vy, vz, dt, lo, length, periodic):
    """Move particle i by dt·v (periodic wrap in x, y); returns |v|^2 [m^2/s^2] (inf if not finite),
    from which the caller bounds how far any particle has moved since the list was built."""
    pos[i, 0] = _wrap(pos[i, 0] + dt * vx, lo[0], length[0], periodic[0])
    pos[i, 1] = _wrap(pos[i, 1] + dt * vy, lo[1], length[1], periodic[1])
    pos[i, 2] = z_start + dt * vz
    v2 = vx * vx + vy * vy + vz * vz
    return v2 if v2 == v2 else math.inf


@njit(cache=True, inline="always")
def _store(vel, omg, i, vx, vy, vz, wx, wy, wz):
    """Row i of two (N, 3) arrays (velocity and spin, or force and torque)."""
    vel[i, 0] = vx
    vel[i, 1] = vy
    vel[i, 2] = vz
    omg[i, 0] = wx
    omg[i, 1] = wy
    omg[i, 2] = wz


@njit(cache=True, inline="always")
def _kick(vx, vy, vz, wx, wy, wz, fx, fy, fz, tx, ty, tz, hm, hi):
    """Half kick: (v + hm F, omega + hi T) with hm = dt/(2m), hi = dt/(2I)."""
    return vx + fx * hm, vy + fy * hm, vz + fz * hm, wx + tx * hi, wy + ty * hi, wz + tz * hi


@njit(cache=True, parallel=True)
def initial_integrate(particles, dt, box):
    """First half kick + drift of ``particles`` (:class:`~primer.dem.records.Particles`) in ``box``.
    Returns the largest |v|^2 of the drift [m^2/s^2] (inf if any velocity is not finite)."""
    pos, vel, omg, force, torque, radius, mass, inv_mass, inv_inertia = particles
    lo = box.lo
    length = box.length
    periodic = box.periodic
    n = pos.shape[0]
    vmax2 = 0.0
    for i in prange(n):
        vx, vy, vz, wx, wy, wz = _kick(vel[i, 0], vel[i, 1], vel[i, 2], omg[i, 0], omg[i, 1], omg[i, 2],
                                       force[i, 0], force[i, 1], force[i, 2], torque[i, 0], torque[i, 1],
                                       torque[i, 2], 0.5 * dt * inv_mass[i], 0.5 * dt * inv_inertia[i])
        _store(vel, omg, i, vx, vy, vz, wx, wy, wz)
        vmax2 = max(vmax2, _drift(pos, i, pos[i, 2], vx, vy, vz, dt, lo, length, periodic))
    return vmax2


@njit(cache=True, inline="always")
def _clear_wall(i, w, wall_flag, wall_hist, wall_force):
    wall_flag[i, w] = 0
    for k in range(wall_hist.shape[2]):
        wall_hist[i, w, k] = 0.0
    for k in range(3):
        wall_force[i, w, k] = 0.0


@njit(cache=True, inline="always")
def _wall_contact(w, i, pos, vel, omg, force, torque, radius, mass, inv_mass, inv_inertia, wall_flag,
                  wall_hist, wall_force, wp, model, dt, hdt, hw, margin, overlap_limit):
    """Contact of particle i with wall w by the composed ``model``: updates its history/force/flag and
    returns (force [N] x3, torque [N m] x3, code) with code 0 = no contact (there may still be the
    normal force of the damping window, flag 2), 1 = contact, 2 = overlap above the limit. Inlined into
    the ``prange`` body of :func:`gather_and_integrate`, whose arrays numba then compiles as not
    aliased (a called function loses that, and is measurably slower); the law itself is the called :func:`~primer.dem.contact.contact_force_call`,
    which numba 0.68's parfor array analysis accepts there (inlined, its tuples fail it)."""
    ri = radius[i]
    ov, nx, ny, nz, cx, cy, cz, wvx, wvy, wvz = wall_geometry(w, pos[i, 0], pos[i, 1], pos[i, 2], ri, wp)
    if ov + margin <= 0.0:
        _clear_wall(i, w, wall_flag, wall_hist, wall_force)
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0
    vxi, vyi, vzi, wxi, wyi, wzi = predicted_velocity(i, vel, omg, force, torque, inv_mass, inv_inertia,
                                                      hdt)
    if ov <= 0.0 and no_window_force(ov, (vxi - wvx) * nx + (vyi - wvy) * ny + (vzi - wvz) * nz, hw):
        # not touching, outside the damping window's reach: no force (contact_force's own test, early)
        _clear_wall(i, w, wall_flag, wall_hist, wall_force)
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0
    urx, ury, urz = contact_point_velocity(vel[i, 0] - wvx, vel[i, 1] - wvy, vel[i, 2] - wvz, ri * omg[i, 0],
                                           ri * omg[i, 1], ri * omg[i, 2], nx, ny, nz)   # at t - dt/2
    rc = model.rolling_column
    roll_hist = rc < model.history
    rhist = (0.0, 0.0, 0.0)
    if roll_hist:
        rhist = (wall_hist[i, w, rc], wall_hist[i, w, rc + 1], wall_hist[i, w, rc + 2])
    res = contact_force_call(
        model, (nx, ny, nz), ov, (vxi - wvx, vyi - wvy, vzi - wvz), (ri * wxi, ri * wyi, ri * wzi), (wxi, wyi, wzi),
        (omg[i, 0], omg[i, 1], omg[i, 2]), ri, mass[i], (wall_hist[i, w, 0], wall_hist[i, w, 1], wall_hist[i, w, 2]),
        rhist, dt, hw, (urx, ury, urz))
    f = res[0]
    tq = res[1]
    h = res[2]
    fn = res[3]
    mr = res[4]
    rh = res[5]
    fx, fy, fz = f
    if ov <= 0.0 and fn == 0.0:
        _clear_wall(i, w, wall_flag, wall_hist, wall_force)
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0
    wall_hist[i, w, 0] = h[0]
    wall_hist[i, w, 1] = h[1]
    wall_hist[i, w, 2] = h[2]
    if roll_hist:
        wall_hist[i, w, rc] = rh[0]
        wall_hist[i, w, rc + 1] = rh[1]
        wall_hist[i, w, rc + 2] = rh[2]
    wall_force[i, w, 0] = fx
    wall_force[i, w, 1] = fy
    wall_force[i, w, 2] = fz
    tx = ri * tq[0]
    ty = ri * tq[1]
    tz = ri * tq[2]
    if ov <= 0.0:
        wall_flag[i, w] = 2
        return fx, fy, fz, tx, ty, tz, 0
    wall_flag[i, w] = 1
    if model.rolling:
        tx += mr[0]
        ty += mr[1]
        tz += mr[2]
    code = 2 if ov > overlap_limit * 2.0 * ri else 1
    return fx, fy, fz, tx, ty, tz, code


@njit(cache=True, parallel=True)
def gather_and_integrate(particles, external, pairs, walls, wall_model, dt, hdt, hw, margin, do_next, box,
                         overlap_limit, axis_torque):
    """Gather pair forces (the chunk sums of :func:`~primer.dem.forces.pair_forces` in ``pairs.acc``,
    :class:`~primer.dem.records.PairList`, read in chunk order and cleared), add walls
    (:class:`~primer.dem.records.Walls`, by the composed particle–wall law ``wall_model``, their
    ``walls.model``: passed apart, as numba's parfors cannot lower a record's record inside the loop), the ``external`` force (:class:`~primer.dem.records.External`) and gravity, final half
    kick and (if ``do_next``) the next step's half kick and drift. Wall contacts see
    ``v + hdt F_old/m`` (``hdt``, ``hw`` and ``margin`` as in :func:`~primer.dem.forces.pair_forces`;
    walls closer than the radius + ``margin`` are tested). Returns (largest |v|^2 of the drift
    [m^2/s^2], 0 if ``do_next`` is false; wall contacts; bad wall overlaps).

    ``axis_torque`` (N, 4) [N m], if it has rows: each particle's torque about the z axis, (x × F)_z + T_z,
    from its pair contacts (column 0) and the bottom, top and rim walls (1-3) is added to it (the
    budgets' time averages over the steps of a call, :mod:`primer.coupling.budgets`); read by nothing
    here, so the motion does not depend on it."""
    # the arrays out of the records before the prange loop (see primer.dem.records)
    n = particles.pos.shape[0]
    pos, vel, omg, force, torque, radius, mass, inv_mass, inv_inertia = particles
    wall_flag, wall_hist, wall_force, wp, wflags, _ = walls
    ext_force, ext_torque, has_ext, gravity, has_gravity = external
    acc = pairs.acc
    chunk_lo = pairs.chunk_lo
    chunk_offset = pairs.chunk_offset
    chunk_mask = pairs.chunk_mask
    one = np.uint64(1)
    lo = box.lo
    length = box.length
    periodic = box.periodic
    wf_bottom = wflags[WALL_BOTTOM] != 0
    wf_top = wflags[WALL_TOP] != 0
    wf_rim = wflags[WALL_RIM] != 0
    vmax2 = 0.0
    nwall = 0
    nbad = 0
    track = axis_torque.shape[0] > 0
    for i in prange(n):
        ri = radius[i]
        fx = 0.0
        fy = 0.0
        fz = 0.0
        tx = 0.0
        ty = 0.0
        tz = 0.0
        # the pair forces of i, accumulated per chunk of the pair loop: the rows of the chunks that
        # add to i (the bits of its mask), read in chunk order (the same sum for any thread count) and
        # cleared for the next step
        mask = chunk_mask[i]
        c = 0
        while mask != 0:
            if mask & one:
                k = chunk_offset[c] + i - chunk_lo[c]
                fx += acc[k, 0]
                fy += acc[k, 1]
                fz += acc[k, 2]
                tx += acc[k, 3]
                ty += acc[k, 4]
                tz += acc[k, 5]
                for col in range(6):
                    acc[k, col] = 0.0
            mask >>= one
            c += 1
        if track:
            axis_torque[i, 0] += pos[i, 0] * fy - pos[i, 1] * fx + tz
        # walls: cheap distance tests first, collected in a bit mask; most particles touch no wall,
        # so the common case is one well-predicted branch
        zi = pos[i, 2]
        near = 0
        rm = ri + margin
        if wf_bottom and (rm - zi > 0.0 or wall_flag[i, WALL_BOTTOM]):
            near |= 1
        if wf_top and (rm - (wp[0] - zi) > 0.0 or wall_flag[i, WALL_TOP]):
            near |= 2
        if wf_rim:
            rr = wp[4] - rm
            if rr <= 0.0 or pos[i, 0] ** 2 + pos[i, 1] ** 2 > rr * rr or wall_flag[i, WALL_RIM]:
                near |= 4
        # this particle's wall contacts and bad overlaps, counted here and added to the loop's sums once
        # below: numba's parfor loses a reduction updated inside the inner loop (it returned 0 for both)
        touching = 0
        bad = 0
        if near:
            for w in range(N_WALLS):
                if not (near >> w) & 1:
                    continue
                wfx, wfy, wfz, wtx, wty, wtz, code = _wall_contact(
                    w, i, pos, vel, omg, force, torque, radius, mass, inv_mass, inv_inertia, wall_flag,
                    wall_hist, wall_force, wp, wall_model, dt, hdt, hw, margin, overlap_limit)
                fx += wfx
                fy += wfy
                fz += wfz
                tx += wtx
                ty += wty
                tz += wtz
                if track:
                    axis_torque[i, 1 + w] += pos[i, 0] * wfy - pos[i, 1] * wfx + wtz
                if code > 0:
                    touching += 1
                if code > 1:
                    bad += 1
        nwall += touching
        nbad += bad
        if has_ext:
            fx += ext_force[i, 0]
            fy += ext_force[i, 1]
            fz += ext_force[i, 2]
            tx += ext_torque[i, 0]
            ty += ext_torque[i, 1]
            tz += ext_torque[i, 2]
        if has_gravity:
            m = mass[i]
            fx += m * gravity[0]
            fy += m * gravity[1]
            fz += m * gravity[2]
        _store(force, torque, i, fx, fy, fz, tx, ty, tz)
        hm = 0.5 * dt * inv_mass[i]
        hi = 0.5 * dt * inv_inertia[i]
        vx, vy, vz, wx, wy, wz = _kick(vel[i, 0], vel[i, 1], vel[i, 2], omg[i, 0], omg[i, 1], omg[i, 2],
                                       fx, fy, fz, tx, ty, tz, hm, hi)
        if do_next:
            vx, vy, vz, wx, wy, wz = _kick(vx, vy, vz, wx, wy, wz, fx, fy, fz, tx, ty, tz, hm, hi)
            vmax2 = max(vmax2, _drift(pos, i, zi, vx, vy, vz, dt, lo, length, periodic))
        _store(vel, omg, i, vx, vy, vz, wx, wy, wz)
    return vmax2, nwall, nbad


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
def rebuild(pos, vel, radius, skin, lo, hi, cell, ncell, periodic, length, nb_start, nb_j, pair_flag,
            pair_hist):
    """Rebuild the Verlet list keeping contact history. Returns (status, particle, new lists...)."""
    status, bad = check_positions(pos, vel, lo, hi, periodic, radius)
    new_start, new_j = build_verlet_list(pos, radius, skin, lo, cell, ncell, periodic, length)
    npairs = new_j.shape[0]
    new_flag = np.zeros(npairs, np.uint8)
    new_hist = np.zeros((npairs, pair_hist.shape[1]))
    transfer_history(nb_start, nb_j, pair_flag, pair_hist, new_start, new_j, new_flag, new_hist)
    return status, bad, new_start, new_j, pair_first_index(new_start), new_flag, new_hist


@njit(cache=True)
def rebuild_sector(pos, vel, omg, force, torque, ext_force, ext_torque, wall_hist, wall_force, radius, skin,
                   lo, hi, cell, ncell, periodic, nb_start, nb_j, nb_m, pair_flag, pair_hist, rot, reach):
    """:func:`rebuild` of a rotationally periodic sector: every centre outside the wedge is first
    folded into it by a rotation about z (:func:`~primer.dem.neighbours.sector_fold`), and with it
    everything the particle carries — velocity, spin, the last step's force and torque, the external
    force and torque, the wall-contact histories and forces (``rotate_rows``); the pair histories and
    image codes follow in :func:`~primer.dem.neighbours.transfer_history_sector`. ``rot`` (k, 2), and
    ``reach`` [m] the largest cutoff. Returns (status, particle, nb_start, nb_j, nb_m, pair_i, flags,
    history, q) with q the fold of each particle (multiples of 2π/k)."""
    q = sector_fold(pos, rot)
    rotate_rows(vel, q, rot)
    rotate_rows(omg, q, rot)
    rotate_rows(force, q, rot)
    rotate_rows(torque, q, rot)
    rotate_rows(ext_force, q, rot)
    rotate_rows(ext_torque, q, rot)
    rotate_rows(wall_hist, q, rot)
    rotate_rows(wall_force, q, rot)
    status, bad = check_positions(pos, vel, lo, hi, periodic, radius)
    new_start, new_j, new_m = build_sector_list(pos, radius, skin, lo, cell, ncell, rot, reach)
    npairs = new_j.shape[0]
    new_flag = np.zeros(npairs, np.uint8)
    new_hist = np.zeros((npairs, pair_hist.shape[1]))
    transfer_history_sector(nb_start, nb_j, nb_m, pair_flag, pair_hist, new_start, new_j, new_m, new_flag,
                            new_hist, q, rot)
    return status, bad, new_start, new_j, new_m, pair_first_index(new_start), new_flag, new_hist, q


@njit(cache=True, inline="always")
def damping_window(dt, vmax, wall_speed, average):
    """(hw [s], margin [m]) of the step-averaged normal damping: the window's half-width dt/2 and the
    distance up to which it reaches pairs and walls, 2 dt (``vmax`` + ``wall_speed``) — twice the bound
    on |v_n| dt/2 from the largest particle speed [m/s] and wall speed [m/s]. (0, 0) without
    ``average`` (the point law)."""
    if not average:
        return 0.0, 0.0
    return 0.5 * dt, 2.0 * dt * (vmax + wall_speed)


@njit(cache=True)
def run_steps(nsteps, particles, pairs, walls, box, model, external, travel, dt, predict, average,
              wall_speed, overlap_limit, step_forces, axis_torque):
    """Advance ``nsteps`` velocity-Verlet steps of ``particles`` (:class:`~primer.dem.records.Particles`)
    with the neighbour list ``pairs`` (:class:`~primer.dem.records.PairList`), the wall contacts ``walls``
    (:class:`~primer.dem.records.Walls`) in ``box`` (:class:`~primer.dem.records.Box`), by the composed
    contact ``model`` (:class:`~primer.dem.submodels.ContactModel`), with the ``external`` forces
    (:class:`~primer.dem.records.External`). Returns
    (info int64[6], travel, the pair list — a new one after a rebuild).

    ``info = [status, steps done, bad particle, contacts, wall contacts, rebuilds]``. ``travel`` [m]
    bounds the distance any particle has moved since the list was built (the sum over steps of
    max |v| dt); the list is rebuilt when it exceeds (skin - margin)/2 (a non-finite velocity makes
    it inf, and the rebuild's position check reports the particle). ``predict``: the laws see the
    velocity estimate v + dt/2 F/m (else the half-step velocity). With ``average`` the normal
    damping is the mean over t +- dt/2 (:func:`~primer.dem.contact.normal_damping_mean`); its window
    reaches pairs up to ``margin`` [m] apart (:func:`damping_window`, with ``wall_speed`` [m/s] the
    largest wall speed), which the list must hold. A contact overlapping by more than
    ``overlap_limit`` (r_i + r_j) stops the run.

    Sector (``box.sectors`` = k > 0): the rebuilds fold the particles into the wedge
    (:func:`rebuild_sector`); between rebuilds a particle may be outside it by less than skin/2, which
    changes nothing (the walls are symmetric about the axis and each pair slot keeps its image).

    ``step_forces`` (:class:`~primer.dem.step_forces.StepForces`): if active, the external force is
    re-evaluated at the start of every step (:func:`~primer.dem.step_forces.apply_step_forces`), and
    in a sector its base and fluid velocity are turned with the folds. ``axis_torque``: as in
    :func:`gather_and_integrate` (summed over the steps' ends; empty: not kept)."""
    pos, vel, omg, force, torque, radius, mass, inv_mass, inv_inertia = particles
    nb_start, pair_i, nb_j, nb_m, pair_flag, pair_hist, pair_ft, chunk_lo, chunk_offset, chunk_mask, acc = pairs
    wall_flag, wall_hist, wall_force, wp, wflags, wall_model = walls
    lo, hi, length, periodic, cell, ncell, nsec, rot, reach, skin = box
    ext_force, ext_torque = external.force, external.torque
    info = np.zeros(6, np.int64)
    per_step = step_forces.base.shape[0] > 0
    # lubrication reaches pairs up to h_max apart: the list must hold them all, so it is rebuilt before any
    # pair it does not hold can come closer than that (as for the damping window's margin)
    lub_reach = step_forces.lubrication[2] if step_forces.lubrication.shape[0] > 0 else 0.0
    n_scratch = pos.shape[0] if per_step else 0
    scratch = np.empty((n_scratch, 3))
    tscratch = np.empty((n_scratch, 3))
    if per_step:
        apply_step_forces(step_forces, scratch, tscratch, pos, vel, omg, radius, nb_start, nb_j, nb_m, nsec, rot,
                          length, periodic, wp, wflags, force, torque, ext_force, ext_torque)
    vmax = math.sqrt(initial_integrate(particles, dt, box))
    travel += vmax * dt
    hdt = 0.5 * dt if predict else 0.0
    for s in range(nsteps):
        hw, margin = damping_window(dt, vmax, wall_speed, average)
        if not travel <= 0.5 * (skin - max(margin, lub_reach)):
            if nsec:
                status, bad, nb_start, nb_j, nb_m, pair_i, pair_flag, pair_hist, q = rebuild_sector(
                    pos, vel, omg, force, torque, ext_force, ext_torque, wall_hist, wall_force, radius, skin,
                    lo, hi, cell, ncell, periodic, nb_start, nb_j, nb_m, pair_flag, pair_hist, rot, reach)
                if per_step:
                    rotate_rows(step_forces.base, q, rot)
                    if step_forces.fluid_velocity.shape[0] > 0:
                        rotate_rows(step_forces.fluid_velocity, q, rot)
            else:
                status, bad, nb_start, nb_j, pair_i, pair_flag, pair_hist = rebuild(
                    pos, vel, radius, skin, lo, hi, cell, ncell, periodic, length, nb_start, nb_j, pair_flag,
                    pair_hist)
            travel = 0.0
            npairs = nb_j.shape[0]
            pair_ft = np.zeros((npairs, 6))
            chunk_lo, chunk_offset, chunk_mask = chunk_windows(nb_start, nb_j, chunk_lo.shape[0])
            acc = np.zeros((chunk_offset[-1], 6))
            info[5] += 1
            if status != STATUS_OK:
                info[0] = status
                info[1] = s
                info[2] = bad
                break
        pairs = PairList(nb_start, pair_i, nb_j, nb_m, pair_flag, pair_hist, pair_ft, chunk_lo, chunk_offset, chunk_mask,
                         acc)
        ncontact, nbad = pair_forces(particles, pairs, model, hdt, dt, hw, margin, box, overlap_limit)
        fuse_next = s < nsteps - 1 and not per_step     # the next step's kick and drift in the same loop
        vmax2, nwall, nbadw = gather_and_integrate(particles, external, pairs, walls, wall_model, dt, hdt, hw, margin,
                                                   fuse_next, box, overlap_limit, axis_torque)
        vmax = math.sqrt(vmax2)
        travel += vmax * dt
        info[1] = s + 1
        info[3] = ncontact
        info[4] = nwall
        if nbad + nbadw > 0:
            info[0] = STATUS_OVERLAP
            break
        if per_step and s < nsteps - 1:
            # the next step's external force at x(t), v(t), then its first half kick and drift
            apply_step_forces(step_forces, scratch, tscratch, pos, vel, omg, radius, nb_start, nb_j, nb_m, nsec,
                              rot, length, periodic, wp, wflags, force, torque, ext_force, ext_torque)
            vmax = math.sqrt(initial_integrate(particles, dt, box))
            travel += vmax * dt
    return info, travel, PairList(nb_start, pair_i, nb_j, nb_m, pair_flag, pair_hist, pair_ft, chunk_lo, chunk_offset,
                                  chunk_mask, acc)
