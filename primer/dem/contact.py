"""The composed contact law: one function that chains the chosen sub-models (:mod:`primer.dem.submodels`).

Conventions (used by every kernel in :mod:`primer.dem`):

* ``n`` is the unit normal pointing from body j (or the wall) **to** particle i;
* ``overlap`` delta = r_i + r_j - |x_i - x_j| > 0 [m] (Eq 14; Eq 15 against a wall);
* ``dv`` = v_i - v_j [m/s] (Eq 16/17, v_j is the wall velocity at the contact point for walls);
* ``wsum`` = r_i omega_i + r_j omega_j [m/s] (r_j omega_j = 0 for a wall), so the relative velocity of the
  contact points is ``v_rel = dv - wsum x n`` and its tangential part is Eq 20/21;
* forces are the force **on i**; j receives the opposite force.

:func:`contact_force` takes the :class:`~primer.dem.submodels.ContactModel` record and runs, in order,
the normal law (:mod:`~primer.dem.submodels.normal`: Hertz or Hooke), the damping
(:mod:`~primer.dem.submodels.damping`: the step-window mean of the viscoelastic damping), the
tangential law (:mod:`~primer.dem.submodels.tangential`: history spring and dashpot with its Coulomb
cap, advanced by the midpoint rule or as LAMMPS/LIGGGHTS do) and the rolling law
(:mod:`~primer.dem.submodels.rolling`: none, ``cdt`` or ``epsd2``). The sub-models' laws are
re-exported here under their old names. The sub-models are those of LIGGGHTS-PUBLIC 3.8
(``pair gran model hertz tangential history rolling_friction cdt|epsd2``) and LAMMPS ``pair_style
granular`` (``hertz/material``, ``linear_history``/``mindlin``).
"""

from __future__ import annotations

import math

from numba import njit

from .submodels.damping import no_window_force, normal_damping_mean
from .submodels.normal import (NORMAL_HERTZ, NORMAL_HOOKE, SQRT_5_6, hertz_coefficients, hertz_damping_integral,
                               hertz_stiffness_integral, hooke_coefficients)
from .submodels.rolling import ROLLING_CDT, ROLLING_EPSD2, ROLLING_NONE, rolling_cdt, rolling_epsd2
from .submodels.tangential import (TANGENTIAL_ENDPOINT, TANGENTIAL_FORCE, TANGENTIAL_MIDPOINT, step_mean_stiffness,
                                   tangential_force_history, _rotate_history,
                                   contact_point_velocity, contact_time_in_step, normal_force_zero_since,
                                   tangential_history, tangential_increment, tangential_spring_dashpot,
                                   tangential_window_means)

__all__ = ["contact_force", "contact_force_call", "NORMAL_HERTZ", "NORMAL_HOOKE", "TANGENTIAL_ENDPOINT", "TANGENTIAL_MIDPOINT",
           "ROLLING_NONE", "ROLLING_CDT", "ROLLING_EPSD2", "SQRT_5_6", "hertz_coefficients", "hooke_coefficients",
           "hertz_damping_integral", "hertz_stiffness_integral", "normal_damping_mean", "no_window_force",
           "_rotate_history", "tangential_history", "tangential_spring_dashpot", "contact_point_velocity",
           "contact_time_in_step", "tangential_increment", "normal_force_zero_since", "tangential_window_means",
           "rolling_cdt", "rolling_epsd2"]


@njit(cache=True, inline="always")
def contact_force(model, n, overlap, dv, wsum, wrel, wrel_half, rstar, mstar, hist, rhist, dt, hw, ur):
    """Full contact of the composed ``model`` (:class:`~primer.dem.submodels.ContactModel`): normal
    force (Hertz or Hooke) with its damping, tangential history with Coulomb cap, rolling torque.

    3-vectors are tuples. ``n`` the unit normal, ``overlap`` [m]; ``dv``, ``wsum`` [m/s] the relative
    velocity and r_i omega_i + r_j omega_j at the time t of the force (the velocity estimate of the
    run), ``wrel`` [rad/s] omega_i - omega_j at t (rolling ``cdt``), ``wrel_half`` [rad/s] the same over
    the step, at t - dt/2 (rolling ``epsd2``); ``ur`` [m/s] the relative velocity of the contact points
    at t - dt/2 (:func:`contact_point_velocity` of the half-step velocities, those that moved the
    positions over the step [t - dt, t]); ``rstar``, ``mstar`` [m, kg] R*, m*; ``hist`` [m] the
    tangential history, ``rhist`` [N m] the rolling model's (zeros if it keeps none).
    ``model.tangential`` selects how the history advances over the step (used only in contact):

    * :data:`TANGENTIAL_MIDPOINT`: by the tangential displacement of the contact points, the midpoint
      rule ``v_t(t - dt/2) dt_c`` with dt_c the part of the step in contact
      (:func:`contact_time_in_step`) — the same quadrature that advances the positions, so the history
      is that of time t to O(dt^2); the tangential spring and dashpot are averaged over the damping
      window like the normal damping (:func:`tangential_window_means`), also where the window only
      reaches into the contact (``overlap <= 0``: a capped dashpot force, no history);
    * :data:`TANGENTIAL_ENDPOINT`: by ``v_t dt`` with the velocity of the force (LAMMPS/LIGGGHTS with
      their half-step velocity; with the predicted v(t) the history is then half a step ahead of the
      positions: first order in dt), the dashpot sampled at t (:func:`tangential_history`);
    * :data:`TANGENTIAL_FORCE`: the history is the elastic force, advanced by -k_t du with the midpoint
      du over the whole step and k_t averaged over it (:func:`step_mean_stiffness`,
      :func:`tangential_force_history`); the dashpot as for the midpoint history.

    ``hw`` [s] is the half-width of the window over which the damping is averaged
    (:func:`normal_damping_mean`; dt/2 in a run, 0 for the point law). With ``overlap <= 0`` the only
    force is that averaged damping (nonzero when the window reaches into the contact), the history is
    cleared and there is no rolling torque.

    Returns (F on i [N], tq [N], new history [m], |F_n| [N], rolling torque on i [N m], new rolling
    history [N m]). The contact torque on i is ``r_i * tq + M`` and on j ``r_j * tq - M`` (tq = -n x F_t,
    M the rolling torque)."""
    fx, fy, fz, tqx, tqy, tqz, hx, hy, hz, fn, kt = _normal_and_tangential(model, n, overlap, dv, wsum, rstar, mstar,
                                                                           hist, dt, hw, ur)
    nx, ny, nz = n
    mx = 0.0
    my = 0.0
    mz = 0.0
    rx = 0.0
    ry = 0.0
    rz = 0.0
    if overlap > 0.0:
        if model.rolling == ROLLING_CDT:
            mx, my, mz = rolling_cdt(wrel[0], wrel[1], wrel[2], model.rolling_friction, rstar, fn)
        elif model.rolling == ROLLING_EPSD2:
            mx, my, mz, rx, ry, rz = rolling_epsd2(
                rhist[0], rhist[1], rhist[2], wrel_half[0], wrel_half[1], wrel_half[2], nx, ny, nz, kt, rstar,
                model.rolling_friction, fn, contact_time_in_step(overlap, ur[0] * nx + ur[1] * ny + ur[2] * nz, dt))
    return (fx, fy, fz), (tqx, tqy, tqz), (hx, hy, hz), fn, (mx, my, mz), (rx, ry, rz)


@njit(cache=True, inline="always")
def _force_history_step(model, kt, gamma, overlap, vn, ur, n, rstar, mstar, dt, hw):
    """The force history's inputs for one step (:data:`TANGENTIAL_FORCE`): the stiffness averaged over
    the step, the dashpot averaged over the damping window (``gamma`` its value at the overlap) and
    the tangential displacement of the contact points over the whole step (midpoint rule, from ``ur``
    at t - dt/2). Returns (k_t [N/m], gamma_t [kg/s], du [m] x3)."""
    urx, ury, urz = ur
    nx, ny, nz = n
    vnh = urx * nx + ury * ny + urz * nz
    kst = step_mean_stiffness(model.normal, kt, overlap, vnh, dt, model.gstar, rstar)
    gtm = tangential_window_means(model.normal, kt, gamma, overlap, vn, hw, model.ystar, model.gstar, rstar, mstar,
                                  model.beta)[1]
    return kst, gtm, (urx - vnh * nx) * dt, (ury - vnh * ny) * dt, (urz - vnh * nz) * dt


@njit(cache=True, inline="always")
def _normal_and_tangential(model, n, overlap, dv, wsum, rstar, mstar, hist, dt, hw, ur):
    """The normal, damping and tangential sub-models of :func:`contact_force` (same arguments). Returns
    (F on i [N] x3, tq [N] x3, new history [m] x3, |F_n| [N], k_t [N/m]): k_t the tangential stiffness
    at the overlap (0 out of contact), which the rolling spring reads."""
    normal_model = model.normal
    tangential = model.tangential
    ystar = model.ystar
    gstar = model.gstar
    beta = model.beta
    restitution = model.restitution
    char_speed = model.char_speed
    mu = model.friction
    nx, ny, nz = n
    dvx, dvy, dvz = dv
    wsx, wsy, wsz = wsum
    hx, hy, hz = hist
    urx, ury, urz = ur
    vn = dvx * nx + dvy * ny + dvz * nz
    if overlap <= 0.0:
        if normal_model == NORMAL_HERTZ:
            kt = 0.0
            gn = 0.0
        else:
            kt, gn = hooke_coefficients(ystar, rstar, mstar, restitution, char_speed)[:2]
        fn = normal_damping_mean(normal_model, gn, overlap, vn, hw, ystar, rstar, mstar, beta)
        if tangential == TANGENTIAL_ENDPOINT or fn == 0.0:
            return fn * nx, fn * ny, fn * nz, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, abs(fn), 0.0
        if tangential == TANGENTIAL_FORCE:
            kst, gtm, dux, duy, duz = _force_history_step(model, kt, gn, overlap, vn, ur, n, rstar, mstar, dt, hw)
            vrx, vry, vrz = contact_point_velocity(dvx, dvy, dvz, wsx, wsy, wsz, nx, ny, nz)
            ftx, fty, ftz, hx, hy, hz = tangential_force_history(
                hx, hy, hz, nx, ny, nz, dux, duy, duz, vrx - vn * nx, vry - vn * ny, vrz - vn * nz, kst, gtm,
                mu * abs(fn))
            return (fn * nx + ftx, fn * ny + fty, fn * nz + ftz, -(ny * ftz - nz * fty), -(nz * ftx - nx * ftz),
                    -(nx * fty - ny * ftx), hx, hy, hz, abs(fn), 0.0)
        # the window reaches into a contact that starts in the next half step (h = 0) or ended in the
        # last one (h kept): the tangential force of the part of the window in contact
        ktm, gtm = tangential_window_means(normal_model, kt, gn, overlap, vn, hw, ystar, gstar, rstar,
                                           mstar, beta)
        dux, duy, duz = tangential_increment(urx, ury, urz, nx, ny, nz, overlap, dt)
        vrx, vry, vrz = contact_point_velocity(dvx, dvy, dvz, wsx, wsy, wsz, nx, ny, nz)
        ftx, fty, ftz, hx, hy, hz = tangential_spring_dashpot(
            hx, hy, hz, nx, ny, nz, dux, duy, duz, vrx - vn * nx, vry - vn * ny, vrz - vn * nz, ktm, gtm,
            mu * abs(fn), False)
        return (fn * nx + ftx, fn * ny + fty, fn * nz + ftz, -(ny * ftz - nz * fty), -(nz * ftx - nx * ftz),
                -(nx * fty - ny * ftx), hx, hy, hz, abs(fn), 0.0)
    if normal_model == NORMAL_HERTZ:
        kn, gn, kt, gt = hertz_coefficients(ystar, gstar, rstar, mstar, beta, overlap)
    else:
        kn, gn, kt, gt = hooke_coefficients(ystar, rstar, mstar, restitution, char_speed)
    # relative velocity of the contact points: dv - wsum x n
    vrx = dvx - (wsy * nz - wsz * ny)
    vry = dvy - (wsz * nx - wsx * nz)
    vrz = dvz - (wsx * ny - wsy * nx)
    vtx = vrx - vn * nx
    vty = vry - vn * ny
    vtz = vrz - vn * nz
    fn = kn * overlap + normal_damping_mean(normal_model, gn, overlap, vn, hw, ystar, rstar, mstar, beta)
    if tangential == TANGENTIAL_FORCE:
        kst, gtm, dux, duy, duz = _force_history_step(model, kt, gt, overlap, vn, ur, n, rstar, mstar, dt, hw)
        if vn > 0.0 and fn < 0.0:
            since = normal_force_zero_since(fn, kn * overlap, overlap, vn, dt)
            if since > 0.0:
                # the cap was zero `since` ago: the contact slid with zero force, which left
                # s = gamma_t v_t then (gamma_t at that overlap), and it has stuck since
                g0 = gt * math.sqrt(math.sqrt((overlap + vn * since) / overlap)) if normal_model == NORMAL_HERTZ else gt
                hx = g0 * vtx
                hy = g0 * vty
                hz = g0 * vtz
                f = since / dt
                dux *= f
                duy *= f
                duz *= f
                kst = kt
        ftx, fty, ftz, hx, hy, hz = tangential_force_history(hx, hy, hz, nx, ny, nz, dux, duy, duz, vtx, vty, vtz,
                                                             kst, gtm, mu * abs(fn))
    elif tangential == TANGENTIAL_MIDPOINT:
        ktm, gtm = tangential_window_means(normal_model, kt, gt, overlap, vn, hw, ystar, gstar, rstar,
                                           mstar, beta)
        dux, duy, duz = tangential_increment(urx, ury, urz, nx, ny, nz, overlap, dt)
        if vn > 0.0 and fn < 0.0:
            since = normal_force_zero_since(fn, kn * overlap, overlap, vn, dt)
            if since > 0.0:
                # the cap mu |F_n| was zero `since` ago: the contact slid with zero force then, which
                # left -k_t h - gamma_t v_t = 0, and it has stuck since
                if normal_model == NORMAL_HERTZ:
                    ratio = gt / kt * math.sqrt(math.sqrt(overlap / (overlap + vn * since)))
                else:
                    ratio = gt / kt
                hx = -ratio * vtx
                hy = -ratio * vty
                hz = -ratio * vtz
                f = since / dt
                dux *= f
                duy *= f
                duz *= f
        ftx, fty, ftz, hx, hy, hz = tangential_spring_dashpot(hx, hy, hz, nx, ny, nz, dux, duy, duz,
                                                              vtx, vty, vtz, ktm, gtm, mu * abs(fn), True)
    else:
        ftx, fty, ftz, hx, hy, hz = tangential_history(hx, hy, hz, nx, ny, nz, vtx, vty, vtz, kt, gt,
                                                       mu * abs(fn), dt)
    fx = fn * nx + ftx
    fy = fn * ny + fty
    fz = fn * nz + ftz
    # tq = -n x F_t
    tqx = -(ny * ftz - nz * fty)
    tqy = -(nz * ftx - nx * ftz)
    tqz = -(nx * fty - ny * ftx)
    return fx, fy, fz, tqx, tqy, tqz, hx, hy, hz, abs(fn), kt


@njit(cache=True)
def contact_force_call(model, n, overlap, dv, wsum, wrel, wrel_half, rstar, mstar, hist, rhist, dt, hw, ur):
    """:func:`contact_force` as a called (not inlined) function: for a ``prange`` body, where numba 0.68's
    parfor array analysis fails on the inlined law's tuples. Arithmetic on numbers only: the body's
    arrays stay in the caller."""
    return contact_force(model, n, overlap, dv, wsum, wrel, wrel_half, rstar, mstar, hist, rhist, dt, hw, ur)
