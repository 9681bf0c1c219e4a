"""Tangential sub-models: the history (Mindlin-type) spring and dashpot with the Coulomb cap, Eqs 18–23.

* ``history`` (the default, :data:`TANGENTIAL_MIDPOINT`): the history advanced by the midpoint rule from the
  half-step velocities that move the positions (:func:`tangential_increment`), with k_t and gamma_t averaged
  over the damping window (:func:`tangential_window_means`) and the history reset where an attractive
  normal force crosses zero in the step (:func:`normal_force_zero_since`): second order in dt where the
  contact sticks;
* ``history_endpoint`` (:data:`TANGENTIAL_ENDPOINT`): as LAMMPS and LIGGGHTS advance it
  (:func:`tangential_history`).

Both rotate the history into the current tangent plane keeping its length (LAMMPS GRANULAR) and cap
|F_t| <= mu |F_n| with the history rescaled so that -k_t xi - gamma_t v_t equals the capped force (as
LAMMPS's ``gran/hertz/history``; LIGGGHTS caps the spring alone). At first touch that rescale divides by
k_t ~ delta^(1/2) a force ~ delta^(1/4), so a capped first step stores xi ~ delta^(-1/4): between stick
and slip the rebound then converges only as about dt^(1/4).

* ``history_force`` (:data:`TANGENTIAL_FORCE`): the incremental spring, whose history is the elastic force
  (:func:`tangential_force_history`); nothing is divided by k_t, and it converges well above first order
  through stick, slip and the transition (``verification.dem.check_force_history``).

The history is columns 0–2 of a contact's history row (a displacement [m], or a force [N] for
``history_force``).
"""

from __future__ import annotations

import math

from numba import njit

from .normal import NORMAL_HERTZ, hertz_damping_integral, hertz_stiffness_integral
from .damping import _HERTZ_MEAN_C2, _HERTZ_MEAN_C4
from .registry import TANGENTIAL_HISTORY_WIDTH, SubModel, register

TANGENTIAL_ENDPOINT = 0
"""History advanced by v_t dt with the velocity of the force, dashpot sampled at t (LAMMPS/LIGGGHTS)."""
TANGENTIAL_MIDPOINT = 1
"""History advanced by the midpoint rule from the half-step velocities, dashpot averaged (default)."""

HISTORY = register(SubModel("tangential", "history", TANGENTIAL_MIDPOINT, ("friction",), TANGENTIAL_HISTORY_WIDTH,
                             "history spring + dashpot + Coulomb cap, midpoint update (second order)"))
TANGENTIAL_FORCE = 2
"""The history holds the elastic tangential force, advanced by -k_t du (:func:`tangential_force_history`)."""

HISTORY_FORCE = register(SubModel(
    "tangential", "history_force", TANGENTIAL_FORCE, ("friction",), TANGENTIAL_HISTORY_WIDTH,
    "incremental (Mindlin) spring: the history is the elastic force [N], advanced by -k_t du with k_t "
    "averaged over the step (LAMMPS GRANULAR mindlin_force), dashpot, Coulomb cap; midpoint update"))
HISTORY_ENDPOINT = register(SubModel("tangential", "history_endpoint", TANGENTIAL_ENDPOINT, ("friction",),
                                      TANGENTIAL_HISTORY_WIDTH,
                                      "history spring + dashpot + Coulomb cap, advanced as LAMMPS/LIGGGHTS do"))


@njit(cache=True, inline="always")
def cap_vector(x, y, z, cap):
    """The vector (x, y, z) scaled down to length ``cap`` if it is longer (a Coulomb-type cap);
    returns (x, y, z, capped)."""
    sq = x * x + y * y + z * z
    if sq > cap * cap:
        s = cap / math.sqrt(sq)
        return x * s, y * s, z * s, True
    return x, y, z, False


@njit(cache=True, inline="always")
def _rotate_history(hx, hy, hz, nx, ny, nz):
    """The history h [m] rotated into the tangent plane of n, its length kept (LAMMPS GRANULAR)."""
    rsht = hx * nx + hy * ny + hz * nz
    if rsht != 0.0:
        mag0sq = hx * hx + hy * hy + hz * hz
        hx -= rsht * nx
        hy -= rsht * ny
        hz -= rsht * nz
        if rsht * rsht < 1e-8 * mag0sq:
            # small tilt, x = (h.n)^2/|h|^2 < 1e-8: |h - (h.n) n|^2 = |h|^2 (1 - x), so the length-keeping
            # factor is (1 - x)^(-1/2) = 1 + x/2 + 3x^2/8 + ...: 1 + x/2 is within 4e-17 (half an ulp),
            # without the square root (-5 ns per particle-step in the dense benchmark)
            s = 1.0 + 0.5 * (rsht * rsht / mag0sq)
            hx *= s
            hy *= s
            hz *= s
        else:
            mag1sq = hx * hx + hy * hy + hz * hz
            if mag1sq > 0.0:
                s = math.sqrt(mag0sq / mag1sq)
                hx *= s
                hy *= s
                hz *= s
    return hx, hy, hz


@njit(cache=True, inline="always")
def tangential_history(hx, hy, hz, nx, ny, nz, vtx, vty, vtz, kt, gt, fscrit, dt):
    """One step of the history (Mindlin-type) tangential model, as LAMMPS/LIGGGHTS advance it
    (``tangential_quadrature="endpoint"``): the history advanced by ``v_t dt`` with the velocity
    of the dashpot.

    ``h`` [m] is the stored tangential displacement of the contact, ``v_t`` [m/s] the tangential
    relative velocity, ``fscrit = mu |F_n|`` [N]. Returns (F_t on i [N] x3, new h [m] x3)."""
    hx, hy, hz = _rotate_history(hx, hy, hz, nx, ny, nz)
    # accumulate the tangential displacement
    hx += vtx * dt
    hy += vty * dt
    hz += vtz * dt
    fx = -kt * hx - gt * vtx
    fy = -kt * hy - gt * vty
    fz = -kt * hz - gt * vtz
    fsq = fx * fx + fy * fy + fz * fz
    if fsq > fscrit * fscrit:
        if hx != 0.0 or hy != 0.0 or hz != 0.0:
            s = fscrit / math.sqrt(fsq)
            fx *= s
            fy *= s
            fz *= s
            # history consistent with the capped force: -kt h - gt vt = F_t
            ikt = 1.0 / kt
            hx = -(fx + gt * vtx) * ikt
            hy = -(fy + gt * vty) * ikt
            hz = -(fz + gt * vtz) * ikt
        else:
            fx = 0.0
            fy = 0.0
            fz = 0.0
    return fx, fy, fz, hx, hy, hz


@njit(cache=True, inline="always")
def tangential_spring_dashpot(hx, hy, hz, nx, ny, nz, dux, duy, duz, vtx, vty, vtz, kt, gt, fscrit, rescale):
    """One step of the history tangential model with the displacement increment given apart from the
    dashpot velocity (``tangential_quadrature="midpoint"``).

    The history h [m] (the tangential displacement of the contact points since the contact began) is
    rotated into the current tangent plane, its length kept, and advanced by ``du`` [m], the
    tangential displacement of the step; the force on i is F_t = -k_t h - gamma_t v_t with v_t [m/s]
    the tangential relative velocity at the time of the force, capped at ``fscrit = mu |F_n|`` [N]
    (Eqs 18–23). If ``rescale`` (in contact), a capped step stores the history for which
    -k_t h - gamma_t v_t equals the capped force (LAMMPS ``gran/hertz/history``; LIGGGHTS's ``tangential
    history`` tests and rescales the spring alone); ``kt`` > 0 [N/m] then.
    ``gt`` [kg/s]. Returns (F_t on i [N] x3, new h [m] x3)."""
    hx, hy, hz = _rotate_history(hx, hy, hz, nx, ny, nz)
    hx += dux
    hy += duy
    hz += duz
    fx = -kt * hx - gt * vtx
    fy = -kt * hy - gt * vty
    fz = -kt * hz - gt * vtz
    fx, fy, fz, capped = cap_vector(fx, fy, fz, fscrit)
    if capped:
        if rescale:
            ikt = 1.0 / kt
            hx = -(fx + gt * vtx) * ikt
            hy = -(fy + gt * vty) * ikt
            hz = -(fz + gt * vtz) * ikt
    return fx, fy, fz, hx, hy, hz


@njit(cache=True, inline="always")
def contact_point_velocity(dvx, dvy, dvz, wsx, wsy, wsz, nx, ny, nz):
    """Relative velocity of the contact points [m/s], ``dv - wsum x n`` (conventions above)."""
    return dvx - (wsy * nz - wsz * ny), dvy - (wsz * nx - wsx * nz), dvz - (wsx * ny - wsy * nx)


@njit(cache=True, inline="always")
def contact_time_in_step(overlap, vn_half, dt):
    """Time [s] of the step [t - dt, t] during which the surfaces touched, the overlap moving at the
    step's rate -vn_half [m/s] (``vn_half`` the normal relative velocity at t - dt/2, the velocity that
    moved the positions): overlap at t - dt = overlap + vn_half dt. dt if they touched at both ends, the
    time since the overlap crossed zero if it did during the step (overlap / |vn_half|), the time until
    it did if the contact ended during the step, 0 if they did not touch."""
    before = overlap + vn_half * dt
    if overlap > 0.0:
        if before >= 0.0:
            return dt
        return overlap / (-vn_half)
    if before > 0.0:
        return before / vn_half
    return 0.0


@njit(cache=True, inline="always")
def tangential_increment(urx, ury, urz, nx, ny, nz, overlap, dt):
    """Tangential displacement [m] of the contact points over the part of the step [t - dt, t] in
    contact: the midpoint rule, their relative velocity ``ur`` [m/s] at t - dt/2
    (:func:`contact_point_velocity` of the half-step velocities) projected on the tangent plane of n,
    times :func:`contact_time_in_step`."""
    vnh = urx * nx + ury * ny + urz * nz
    tc = contact_time_in_step(overlap, vnh, dt)
    return (urx - vnh * nx) * tc, (ury - vnh * ny) * tc, (urz - vnh * nz) * tc


@njit(cache=True, inline="always")
def normal_force_zero_since(fn, fel, overlap, vn, dt):
    """Time [s] since the normal force ``fn`` [N] (< 0: attractive, the damping outweighing the elastic
    part ``fel`` = k_n delta [N] in a separating contact, v_n > 0 [m/s]) crossed zero, if it did within
    the step [t - dt, t], else 0. The rate of F_n is that of k_n delta ~ delta^(3/2) and of the
    damping ~ delta^(1/4) v_n with d delta/dt = -v_n (the change of v_n is F_n/m*, ~0 near the zero)."""
    rate = -vn * (1.5 * fel + 0.25 * (fn - fel)) / overlap
    if rate < 0.0 and fn > rate * dt:
        return fn / rate
    return 0.0


# series of the window mean of sqrt(delta) in u = |v_n| h / delta: 1 - u^2/24 - u^4/128 - ...
_SQRT_MEAN_C2 = 1.0 / 24.0
_SQRT_MEAN_C4 = 1.0 / 128.0


@njit(cache=True, inline="always")
def tangential_window_means(normal_model, kt, gt, overlap, vn, hw, ystar, gstar, rstar, mstar, beta):
    """Tangential stiffness k_t [N/m] and dashpot gamma_t [kg/s] averaged over the window t +- hw [s],
    the overlap moving linearly at its current rate -v_n [m/s], as :func:`normal_damping_mean` does for
    the normal damping. Hertz: k_t = 8 G* sqrt(R* delta) and gamma_t = gamma_n sqrt(4 G*/Y*) switch on
    and off with an infinite slope (as delta^(1/2), delta^(1/4)); their means are differences of their
    integrals over the overlap, :func:`hertz_stiffness_integral` and :func:`hertz_damping_integral`,
    divided by the overlap range of the window (series in u = |v_n| hw / delta where the window is
    inside the contact, u < 1/2: truncation below 5e-5). Hooke: the constants times the part of the
    window in contact. ``kt``, ``gt`` are the values at ``overlap`` (Hertz: used only if overlap > 0).
    hw = 0 gives the point values."""
    dd = abs(vn) * hw
    if 2.0 * dd < overlap:
        if normal_model == NORMAL_HERTZ:
            u = dd / overlap
            u2 = u * u
            return (kt * (1.0 - u2 * (_SQRT_MEAN_C2 + _SQRT_MEAN_C4 * u2)),
                    gt * (1.0 - u2 * (_HERTZ_MEAN_C2 + _HERTZ_MEAN_C4 * u2)))
        return kt, gt
    if dd == 0.0:
        if overlap > 0.0:
            return kt, gt
        return 0.0, 0.0
    later = overlap - vn * hw       # overlap at t + hw
    earlier = overlap + vn * hw     # overlap at t - hw
    iw = 1.0 / (later - earlier)
    if normal_model == NORMAL_HERTZ:
        k1 = hertz_stiffness_integral(gstar, rstar, later)
        k0 = hertz_stiffness_integral(gstar, rstar, earlier)
        g1 = hertz_damping_integral(ystar, rstar, mstar, beta, later)
        g0 = hertz_damping_integral(ystar, rstar, mstar, beta, earlier)
        return (k1 - k0) * iw, math.sqrt(4.0 * gstar / ystar) * (g1 - g0) * iw
    frac = (max(later, 0.0) - max(earlier, 0.0)) * iw
    return kt * frac, gt * frac



@njit(cache=True, inline="always")
def step_mean_stiffness(normal_model, kt, overlap, vn_half, dt, gstar, rstar):
    """k_t [N/m] averaged over the step [t - dt, t], the overlap moving linearly from
    ``overlap + vn_half dt`` to ``overlap`` [m] (``vn_half`` [m/s] the normal relative velocity at
    t - dt/2), zero where the surfaces do not touch. Hertz: a difference of
    :func:`hertz_stiffness_integral`; Hooke: ``kt`` times the part of the step in contact."""
    before = overlap + vn_half * dt
    if normal_model == NORMAL_HERTZ:
        change = overlap - before
        if abs(change) > 1e-6 * max(abs(overlap), abs(before)):
            return (hertz_stiffness_integral(gstar, rstar, overlap)
                    - hertz_stiffness_integral(gstar, rstar, before)) / change
        mid = 0.5 * (overlap + before)
        return 8.0 * gstar * math.sqrt(rstar * mid) if mid > 0.0 else 0.0
    return kt * contact_time_in_step(overlap, vn_half, dt) / dt


@njit(cache=True, inline="always")
def tangential_force_history(sx, sy, sz, nx, ny, nz, dux, duy, duz, vtx, vty, vtz, kstep, gt, fscrit):
    """One step of the incremental tangential spring (``tangential="history_force"``).

    The history is the elastic tangential force s [N] (not a displacement): rotated into the tangent
    plane of n, its length kept, then advanced by -``kstep`` du, with du [m] the tangential
    displacement of the contact points over the step and ``kstep`` [N/m] the stiffness averaged over
    it (:func:`step_mean_stiffness`), so that d s = -k_t v_t dt is integrated by the midpoint rule
    as the positions are. The force on i is F_t = s - gamma_t v_t, capped at ``fscrit`` = mu |F_n| [N];
    a capped step stores s = F_t + gamma_t v_t (LAMMPS GRANULAR's rescale, in force). No step divides
    by k_t, which vanishes as delta^(1/2) at first touch. Returns (F_t on i [N] x3, new s [N] x3)."""
    sx, sy, sz = _rotate_history(sx, sy, sz, nx, ny, nz)
    sx -= kstep * dux
    sy -= kstep * duy
    sz -= kstep * duz
    fx, fy, fz, capped = cap_vector(sx - gt * vtx, sy - gt * vty, sz - gt * vtz, fscrit)
    if capped:
        sx = fx + gt * vtx
        sy = fy + gt * vty
        sz = fz + gt * vtz
    return fx, fy, fz, sx, sy, sz
