"""Per-pair contact forces over the half Verlet list, summed per particle without write races: the rows
of the list (first members) are split into a fixed number of chunks of particles
(:func:`~primer.dem.neighbours.pair_chunks`, set by the number of particles, not of threads), each
adding its forces into its own window of an accumulator (:func:`~primer.dem.neighbours.chunk_windows`;
see :func:`pair_forces`). The law is the composed contact
of :func:`~primer.dem.contact.contact_force` for the model record it is given
(:class:`~primer.dem.submodels.ContactModel`).
"""

from __future__ import annotations

import math

from numba import njit, prange

from .contact import contact_force, contact_point_velocity, no_window_force
from .neighbours import _min_image

@njit(cache=True, inline="always")
def predicted_velocity(k, vel, omg, force, torque, inv_mass, inv_inertia, hdt):
    """Velocity estimate of particle k used by the velocity-dependent laws: ``v + hdt F/m`` [m/s] and
    ``omega + hdt T/I`` [rad/s] from the half-step values and the previous step's F, T."""
    hm = hdt * inv_mass[k]
    hi = hdt * inv_inertia[k]
    return (vel[k, 0] + hm * force[k, 0], vel[k, 1] + hm * force[k, 1], vel[k, 2] + hm * force[k, 2],
            omg[k, 0] + hi * torque[k, 0], omg[k, 1] + hi * torque[k, 1], omg[k, 2] + hi * torque[k, 2])


@njit(cache=True)
def _pair_chunk(base, p0, p1, particles, pairs, model, hdt, dt, hw, margin, box, overlap_limit):
    """Pair slots p0 <= p < p1 of :func:`pair_forces`, summed into ``pairs.acc`` at rows ``base + k``
    for particle k (the chunk's window); returns (contacts, bad)."""
    pos, vel, omg, force, torque, radius, mass, inv_mass, inv_inertia = particles
    pair_i = pairs.first
    nb_j = pairs.second
    nb_m = pairs.image
    pair_flag = pairs.flag
    pair_hist = pairs.hist
    pair_ft = pairs.ft
    acc = pairs.acc
    length = box.length
    periodic = box.periodic
    nsec = box.sectors
    rot = box.rot
    rc = model.rolling_column
    roll_hist = rc < model.history
    # a flat loop over the chunk's pair slots (not rows of particles): no inner loop of varying
    # length, so no mispredicted loop exits
    nc = 0
    nb = 0
    for p in range(p0, p1):
        i = pair_i[p]
        j = nb_j[p]
        ri = radius[i]
        xj = pos[j, 0]
        yj = pos[j, 1]
        # sector: the partner is the image of j rotated by m alpha (c, s) = (cos, sin) m alpha; nsec is
        # 0 outside a sector, so this branch is never taken there (and nb_m never read)
        image = False
        m = 0
        c = 1.0
        s = 0.0
        if nsec:
            m = nb_m[p]
            if m != 0:
                image = True
                c = rot[m, 0]
                s = rot[m, 1]
                xj, yj = c * xj - s * yj, s * xj + c * yj
        dx = _min_image(pos[i, 0] - xj, length[0], periodic[0])
        dy = _min_image(pos[i, 1] - yj, length[1], periodic[1])
        dz = pos[i, 2] - pos[j, 2]
        rj = radius[j]
        rsum = ri + rj
        d2 = dx * dx + dy * dy + dz * dz
        reach = rsum + margin
        if not d2 < reach * reach:
            if pair_flag[p]:
                _clear_slot(p, pair_flag, pair_hist, pair_ft)
            continue
        if d2 == 0.0:
            nb += 1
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
        if image:
            vxj, vyj = c * vxj - s * vyj, s * vxj + c * vyj
            wxj, wyj = c * wxj - s * wyj, s * wxj + c * wyj
        if overlap <= 0.0 and no_window_force(overlap, (vxi - vxj) * nx + (vyi - vyj) * ny + (vzi - vzj) * nz,
                                              hw):
            # not touching and the damping window does not reach the contact: no force (the test of
            # contact_force, made before the rest of its inputs are gathered)
            if pair_flag[p]:
                _clear_slot(p, pair_flag, pair_hist, pair_ft)
            continue
        rstar = ri * rj / rsum
        mstar = mi * mj / (mi + mj)
        # relative velocity of the contact points at t - dt/2 (for the history's increment); the
        # partner's half-step velocity and spin rotated like its image
        hvx, hvy, hwx, hwy = vel[j, 0], vel[j, 1], omg[j, 0], omg[j, 1]
        if image:
            hvx, hvy = c * hvx - s * hvy, s * hvx + c * hvy
            hwx, hwy = c * hwx - s * hwy, s * hwx + c * hwy
        urx, ury, urz = contact_point_velocity(
            vel[i, 0] - hvx, vel[i, 1] - hvy, vel[i, 2] - vel[j, 2], ri * omg[i, 0] + rj * hwx,
            ri * omg[i, 1] + rj * hwy, ri * omg[i, 2] + rj * omg[j, 2], nx, ny, nz)
        rhist = (0.0, 0.0, 0.0)
        if roll_hist:
            rhist = (pair_hist[p, rc], pair_hist[p, rc + 1], pair_hist[p, rc + 2])
        f, tq, h, fn, mr, rh = contact_force(
            model, (nx, ny, nz), overlap, (vxi - vxj, vyi - vyj, vzi - vzj),
            (ri * wxi + rj * wxj, ri * wyi + rj * wyj, ri * wzi + rj * wzj), (wxi - wxj, wyi - wyj, wzi - wzj),
            (omg[i, 0] - hwx, omg[i, 1] - hwy, omg[i, 2] - omg[j, 2]), rstar, mstar,
            (pair_hist[p, 0], pair_hist[p, 1], pair_hist[p, 2]), rhist, dt, hw, (urx, ury, urz))
        fx, fy, fz = f
        tqx, tqy, tqz = tq
        if overlap <= 0.0 and fn == 0.0:
            if pair_flag[p]:
                _clear_slot(p, pair_flag, pair_hist, pair_ft)
            continue
        pair_hist[p, 0] = h[0]
        pair_hist[p, 1] = h[1]
        pair_hist[p, 2] = h[2]
        if roll_hist:
            pair_hist[p, rc] = rh[0]
            pair_hist[p, rc + 1] = rh[1]
            pair_hist[p, rc + 2] = rh[2]
        pair_ft[p, 0] = fx
        pair_ft[p, 1] = fy
        pair_ft[p, 2] = fz
        pair_ft[p, 3] = tqx
        pair_ft[p, 4] = tqy
        pair_ft[p, 5] = tqz
        # contact torques r_i tq on i, r_j tq on j (tq = -n x F_t); rolling: +M on i, -M on j
        txi = ri * tqx
        tyi = ri * tqy
        tzi = ri * tqz
        txj = rj * tqx
        tyj = rj * tqy
        tzj = rj * tqz
        if overlap > 0.0:
            if model.rolling:
                mx, my, mz = mr
                txi += mx
                tyi += my
                tzi += mz
                txj -= mx
                tyj -= my
                tzj -= mz
            pair_flag[p] = 1
            nc += 1
            if overlap > overlap_limit * rsum:
                nb += 1
        else:
            # inside the damping window only: a normal force, no history, no rolling torque
            pair_flag[p] = 2
        _add6(acc, base + i, fx, fy, fz, txi, tyi, tzi)
        if image:
            # the image's force and torque rotated back by -m alpha onto j; a particle and its own image
            # half-way round (2 m = k) are one contact, whose other end is i itself: already added
            if not (j == i and 2 * m == nsec):
                _add6(acc, base + j, -(c * fx + s * fy), -(c * fy - s * fx), -fz, c * txj + s * tyj,
                      c * tyj - s * txj, tzj)
        else:
            _add6(acc, base + j, -fx, -fy, -fz, txj, tyj, tzj)
    return nc, nb


@njit(cache=True, parallel=True)
def pair_forces(particles, pairs, model, hdt, dt, hw, margin, box, overlap_limit):
    """Contact forces of every pair slot p of the Verlet list ``pairs`` (:class:`~primer.dem.records.PairList`:
    pair ``first[p]``, ``second[p]``, rows ``start``) of ``particles``
    (:class:`~primer.dem.records.Particles`) in ``box`` (:class:`~primer.dem.records.Box`), by the
    composed contact ``model`` (:class:`~primer.dem.submodels.ContactModel`), summed per particle into
    the chunks' accumulator ``pairs.acc``.

    Velocities used by the laws are ``v + hdt F/m`` and ``omega + hdt T/I`` (``hdt`` = dt/2 gives the
    full-step prediction, 0 the half-step velocity; ``force``/``torque`` hold the previous step's).
    ``dt`` [s] advances the histories; ``hw`` [s] is the half-width of the window of the
    normal-damping mean (:func:`~primer.dem.contact.normal_damping_mean`, 0 = point law), and
    ``margin`` [m] bounds |v_n| hw over all pairs: pairs closer than r_i + r_j + margin are tested.

    The rows of the list are split into C chunks of particles (``pairs.chunk_lo``: C =
    :func:`~primer.dem.neighbours.pair_chunks` of N, whatever the thread count) run in parallel; chunk
    c adds the force and torque on particle k [N, N m] to row ``chunk_offset[c] + k - chunk_lo[c]`` of
    ``acc``, its own window, so no two threads write the same memory, and
    :func:`~primer.dem.integrate.gather_and_integrate` sums each particle's rows in chunk order (the
    same sums for any thread count) and clears them. Also writes, for slots with a force,
    ``ft[p] = (F on i [N], tq [N])`` with tq = -n x F_t (outputs: stress, pair forces); updates the
    histories. Flags: 1 = in contact (overlap > 0), 2 = not touching but inside the damping window
    (the damping forces of the window; with the midpoint history update also the tangential force of
    a contact that starts or ended within the window, whose history it keeps), 0 = no force (the
    slot's history and forces are zero). Returns (number of contacts, number of contacts with overlap
    > overlap_limit (r_i + r_j) or coincident centres).

    Sector (``box.sectors`` = k > 0): slot p's partner is the image of ``second[p]`` rotated by
    ``image[p]`` alpha about z (``box.rot`` the table of :func:`~primer.dem.walls.sector_rotations`):
    its position, velocity and spin are rotated into the frame of i, the force and torque on it rotated
    back; ``ft`` and the histories are in the frame of i. Outside a sector ``image`` is not read."""
    ncontact = 0
    nbad = 0
    nb_start = pairs.start
    lo = pairs.chunk_lo
    offset = pairs.chunk_offset
    nchunk = lo.shape[0]
    n = particles.pos.shape[0]
    for c in prange(nchunk):
        # chunk c: the rows (first members) c N/C <= i < (c+1) N/C, a split that depends on the particles
        # only, not on the list, so each particle's sums are the same for any skin or rebuild history
        nc, nb = _pair_chunk(offset[c] - lo[c], nb_start[c * n // nchunk], nb_start[(c + 1) * n // nchunk],
                             particles, pairs, model, hdt, dt, hw, margin, box, overlap_limit)
        ncontact += nc
        nbad += nb
    return ncontact, nbad


@njit(cache=True, inline="always")
def _add6(acc, k, fx, fy, fz, tx, ty, tz):
    acc[k, 0] += fx
    acc[k, 1] += fy
    acc[k, 2] += fz
    acc[k, 3] += tx
    acc[k, 4] += ty
    acc[k, 5] += tz


@njit(cache=True, inline="always")
def _clear_slot(p, pair_flag, pair_hist, pair_ft):
    """Slot p holds no force: flag, history and forces set to zero."""
    pair_flag[p] = 0
    for k in range(pair_hist.shape[1]):
        pair_hist[p, k] = 0.0
    for k in range(6):
        pair_ft[p, k] = 0.0
