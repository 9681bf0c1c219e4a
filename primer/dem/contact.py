"""Contact laws: small pure ``@njit`` sub-models, composed into one pair/wall contact.

Conventions (used by every kernel in :mod:`primer.dem`):

* ``n`` is the unit normal pointing from body j (or the wall) **to** particle i;
* ``overlap`` delta = r_i + r_j - |x_i - x_j| > 0 [m] (Eq 14; Eq 15 against a wall);
* ``dv`` = v_i - v_j [m/s] (Eq 16/17, v_j is the wall velocity at the contact point for walls);
* ``wsum`` = r_i omega_i + r_j omega_j [m/s] (r_j omega_j = 0 for a wall), so the relative velocity of the
  contact points is ``v_rel = dv - wsum x n`` and its tangential part is Eq 20/21;
* forces are the force **on i**; j receives the opposite force.

Sub-models (LIGGGHTS-PUBLIC 3.8 ``pair gran model hertz tangential history rolling_friction cdt`` and
LAMMPS ``pair_style granular`` (``hertz/material``, ``linear_history``/``mindlin``, ``rolling sds``):

* :func:`hertz_coefficients` — normal stiffness/damping and tangential stiffness/damping of
  ``model hertz`` (Eq 24 with the coefficients of [43]):
  ``k_n = 4/3 Y* sqrt(R* delta)``, ``S_n = 2 Y* sqrt(R* delta)``,
  ``gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*)``, ``k_t = S_t = 8 G* sqrt(R* delta)``,
  ``gamma_t = -2 sqrt(5/6) beta sqrt(S_t m*)`` [N/m, kg/s];
* :func:`hooke_coefficients` — the linear spring–dashpot of Eq 12 (LIGGGHTS ``model hooke``):
  ``k_n = 16/15 sqrt(R*) Y* (15 m* V^2 / (16 sqrt(R*) Y*))^(1/5)`` for a characteristic impact speed V,
  ``gamma_n = sqrt(4 m* k_n / (1 + (pi/ln e)^2))``, ``k_t = k_n``, ``gamma_t = gamma_n``;
* the normal force F_n = (k_n delta - gamma_n v_n) n (Eq 12/24; v_n = dv.n < 0 approaching), with
  its damping term through :func:`normal_damping_mean`: -gamma_n v_n averaged over a time window
  t +- hw (numerics of the same law: a difference of :func:`hertz_damping_integral`; hw = 0 is the
  point law; see :mod:`primer.dem.integrate` for why the DEM step uses it);
* :func:`tangential_history` — Eqs 18–23: history spring + dashpot, history rotated into the current
  tangent plane with its magnitude kept (LAMMPS GRANULAR ``tangential_history``), Coulomb cap
  |F_t| <= mu |F_n| with the history rescaled so that -k_t xi - gamma_t v_t equals the capped force;
* how the history advances over a step (``tangential`` of :func:`contact_force`): by default the
  midpoint rule from the half-step velocities that move the positions (:func:`tangential_increment`),
  with k_t and gamma_t averaged over the damping window (:func:`tangential_window_means`) and the
  history reset where an attractive normal force crosses zero in the step
  (:func:`normal_force_zero_since`): second order in dt where the contact sticks; or as LAMMPS and
  LIGGGHTS do (:func:`tangential_history`, ``TANGENTIAL_ENDPOINT``);
* :func:`rolling_cdt` — constant directional torque ``M_r = -mu_r R* |F_n| w/|w|``, ``w = omega_i -
  omega_j`` (LIGGGHTS ``rolling_friction cdt``).
"""

from __future__ import annotations

import math

from numba import njit

NORMAL_HERTZ = 0
NORMAL_HOOKE = 1

TANGENTIAL_ENDPOINT = 0
"""History advanced by v_t dt with the velocity of the force, dashpot sampled at t (LAMMPS/LIGGGHTS)."""
TANGENTIAL_MIDPOINT = 1
"""History advanced by the midpoint rule from the half-step velocities, dashpot averaged (default)."""

SQRT_5_6 = math.sqrt(5.0 / 6.0)


@njit(cache=True, inline="always")
def _hertz_gamma_n(ystar, mstar, beta, sqrt_rd):
    """gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*), S_n = 2 Y* sqrt(R* delta) [kg/s], from sqrt(R* delta)."""
    sn = 2.0 * ystar * sqrt_rd
    return -2.0 * SQRT_5_6 * beta * math.sqrt(sn * mstar)


@njit(cache=True, inline="always")
def hertz_coefficients(ystar, gstar, rstar, mstar, beta, overlap):
    """Hertz–Mindlin coefficients (LIGGGHTS ``model hertz``) at overlap ``overlap`` [m].

    Inputs in Pa, Pa, m, kg, -, m. Returns (k_n [N/m], gamma_n [kg/s], k_t [N/m], gamma_t [kg/s])."""
    sqrt_rd = math.sqrt(rstar * overlap)
    kn = 4.0 / 3.0 * ystar * sqrt_rd
    st = 8.0 * gstar * sqrt_rd
    gn = _hertz_gamma_n(ystar, mstar, beta, sqrt_rd)
    # sqrt(S_t m*) = sqrt(S_n m*) sqrt(4 G*/Y*): one square root fewer per contact
    gt = gn * math.sqrt(4.0 * gstar / ystar)
    return kn, gn, st, gt


@njit(cache=True, inline="always")
def hooke_coefficients(ystar, rstar, mstar, restitution, char_speed):
    """Linear spring–dashpot coefficients (LIGGGHTS ``model hooke``), independent of overlap.

    ``char_speed`` is the characteristic impact speed V [m/s] that fixes k_n. Returns (k_n [N/m],
    gamma_n [kg/s], k_t [N/m], gamma_t [kg/s])."""
    kn = 16.0 / 15.0 * math.sqrt(rstar) * ystar * (
        15.0 * mstar * char_speed * char_speed / (16.0 * math.sqrt(rstar) * ystar)) ** 0.2
    if restitution >= 1.0:
        gn = 0.0
    else:
        le = math.log(restitution)
        gn = math.sqrt(4.0 * mstar * kn / (1.0 + (math.pi / le) ** 2))
    return kn, gn, kn, gn


@njit(cache=True, inline="always")
def hertz_damping_integral(ystar, rstar, mstar, beta, overlap):
    """G(delta) = integral of gamma_n from 0 to delta [kg m/s] for the Hertz damping of
    :func:`hertz_coefficients` (gamma_n grows as delta^(1/4), so G = 4/5 delta gamma_n(delta)); 0 for
    delta <= 0. The damping force is dG/dt, so its impulse over an interval is a difference of G."""
    if overlap <= 0.0:
        return 0.0
    return 0.8 * overlap * _hertz_gamma_n(ystar, mstar, beta, math.sqrt(rstar * overlap))


# series of the window mean of the Hertz damping in u = |v_n| h / delta (see normal_damping_mean):
# (G(delta + u delta) - G(delta - u delta)) / (2 u delta) = gamma_n(delta) (1 - u^2/32 - 0.00752 u^4 - ...)
_HERTZ_MEAN_C2 = 1.0 / 32.0
_HERTZ_MEAN_C4 = 231.0 / 30720.0


@njit(cache=True, inline="always")
def normal_damping_mean(normal_model, gn, overlap, vn, hw, ystar, rstar, mstar, beta):
    """Damping part of the normal force [N] (positive = repulsive), averaged over the window t +- hw.

    The damping force is gamma_n(delta) d(delta)/dt = dG/dt (:func:`hertz_damping_integral`), so its
    mean over the window is (G(delta(t + hw)) - G(delta(t - hw))) / (2 hw), taken with the overlap
    moving linearly at its current rate -v_n [m/s]. This is the same law as ``-gamma_n v_n`` (the two
    agree to O(hw^2) inside a contact) but it integrates the switch-on and switch-off of the damping
    (gamma_n ~ delta^(1/4) has an infinite slope at delta = 0) instead of sampling it: the restitution
    error of velocity Verlet falls from first to second order in dt (lesson 5). ``hw = 0`` gives the
    point value ``-gamma_n v_n``. ``gn`` is gamma_n(overlap) [kg/s] (used only if overlap > 0 for Hertz);
    a window that reaches delta <= 0 needs no gamma_n there (G = 0), so this also gives the force of a
    pair that touches during the second half of the window or left contact in the first half.
    """
    dd = abs(vn) * hw
    if 2.0 * dd < overlap:
        # window well inside the contact: the series of the exact mean (no square roots)
        if normal_model == NORMAL_HERTZ:
            u = dd / overlap
            u2 = u * u
            return -gn * vn * (1.0 - u2 * (_HERTZ_MEAN_C2 + _HERTZ_MEAN_C4 * u2))
        return -gn * vn
    if hw == 0.0:
        return -gn * vn if overlap > 0.0 else 0.0
    later = overlap - vn * hw       # overlap at t + hw
    earlier = overlap + vn * hw     # overlap at t - hw
    if normal_model == NORMAL_HERTZ:
        g1 = hertz_damping_integral(ystar, rstar, mstar, beta, later)
        g0 = hertz_damping_integral(ystar, rstar, mstar, beta, earlier)
    else:
        g1 = gn * max(later, 0.0)
        g0 = gn * max(earlier, 0.0)
    return (g1 - g0) / (2.0 * hw)


@njit(cache=True, inline="always")
def no_window_force(overlap, vn, hw):
    """True if a pair (or wall) that does not touch (``overlap`` <= 0 [m]) certainly gets no force from
    :func:`contact_force`: the point law (``hw`` = 0), or a damping window t +- hw [s] that stays outside
    the contact at the normal rate ``vn`` = dv.n [m/s] (the overlap at both ends, computed as
    :func:`normal_damping_mean` does, is <= 0, so its mean damping is exactly 0 and so is the
    tangential force). Lets the force kernels skip the rest of a contact for the many pairs that sit
    within the window's reach but do not touch (measured in the coupled rheometer: 18 % of the pair
    slots). A non-finite ``vn`` gives False (the full contact, as before)."""
    if hw == 0.0:
        return True
    return overlap - vn * hw <= 0.0 and overlap + vn * hw <= 0.0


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
    -k_t h - gamma_t v_t equals the capped force (LAMMPS/LIGGGHTS); ``kt`` > 0 [N/m] then.
    ``gt`` [kg/s]. Returns (F_t on i [N] x3, new h [m] x3)."""
    hx, hy, hz = _rotate_history(hx, hy, hz, nx, ny, nz)
    hx += dux
    hy += duy
    hz += duz
    fx = -kt * hx - gt * vtx
    fy = -kt * hy - gt * vty
    fz = -kt * hz - gt * vtz
    fsq = fx * fx + fy * fy + fz * fz
    if fsq > fscrit * fscrit:
        s = fscrit / math.sqrt(fsq)
        fx *= s
        fy *= s
        fz *= s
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
def hertz_stiffness_integral(gstar, rstar, overlap):
    """K(delta) = integral of k_t = 8 G* sqrt(R* s) from 0 to delta [N] (= 2/3 delta k_t(delta)); 0 for
    delta <= 0."""
    if overlap <= 0.0:
        return 0.0
    return 16.0 / 3.0 * gstar * math.sqrt(rstar * overlap) * overlap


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
def rolling_cdt(wx, wy, wz, mu_r, rstar, fn_abs):
    """Constant directional rolling torque on i [N m] (LIGGGHTS ``rolling_friction cdt``).

    ``w = omega_i - omega_j`` [rad/s]. j receives the opposite torque."""
    wmag = math.sqrt(wx * wx + wy * wy + wz * wz)
    if wmag == 0.0 or mu_r == 0.0:
        return 0.0, 0.0, 0.0
    s = -mu_r * rstar * fn_abs / wmag
    return s * wx, s * wy, s * wz


@njit(cache=True, inline="always")
def contact_force(normal_model, nx, ny, nz, overlap, dvx, dvy, dvz, wsx, wsy, wsz,
                  ystar, gstar, rstar, mstar, beta, restitution, char_speed, mu, hx, hy, hz, dt, hw,
                  tangential, urx, ury, urz):
    """Full contact: normal (Hertz or Hooke) + tangential history with Coulomb cap.

    ``dv``, ``wsum`` [m/s] are the relative velocity and r_i omega_i + r_j omega_j at the time t of the
    force (the velocity estimate of the run); ``ur`` [m/s] is the relative velocity of the contact
    points at t - dt/2 (:func:`contact_point_velocity` of the half-step velocities, those that moved
    the positions over the step [t - dt, t]). ``tangential`` selects how
    the history advances over the step (used only in contact):

    * :data:`TANGENTIAL_MIDPOINT`: by the tangential displacement of the contact points, the midpoint
      rule ``v_t(t - dt/2) dt_c`` with dt_c the part of the step in contact
      (:func:`contact_time_in_step`) — the same quadrature that advances the positions, so the history
      is that of time t to O(dt^2); the tangential dashpot is averaged over the damping window like
      the normal one (:func:`tangential_damping_mean`), also where the window only reaches into
      the contact (``overlap <= 0``: a capped dashpot force, no history);
    * :data:`TANGENTIAL_ENDPOINT`: by ``v_t dt`` with the velocity of the force (LAMMPS/LIGGGHTS with
      their half-step velocity; with the predicted v(t) the history is then half a step ahead of the
      positions: first order in dt), the dashpot sampled at t (:func:`tangential_history`).

    ``hw`` [s] is the half-width of the window over which the damping is averaged
    (:func:`normal_damping_mean`; dt/2 in a run, 0 for the point law). With ``overlap <= 0`` the only
    force is that averaged damping (nonzero when the window reaches into the contact) and the
    history is cleared.

    Returns (F on i [N] x3, tq [N] x3, new history [m] x3, |F_n| [N]). The contact torque on i is
    ``r_i * tq`` and on j ``r_j * tq`` (tq = -n x F_t)."""
    vn = dvx * nx + dvy * ny + dvz * nz
    if overlap <= 0.0:
        if normal_model == NORMAL_HERTZ:
            kt = 0.0
            gn = 0.0
        else:
            kt, gn = hooke_coefficients(ystar, rstar, mstar, restitution, char_speed)[:2]
        fn = normal_damping_mean(normal_model, gn, overlap, vn, hw, ystar, rstar, mstar, beta)
        if tangential != TANGENTIAL_MIDPOINT or fn == 0.0:
            return fn * nx, fn * ny, fn * nz, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, abs(fn)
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
                -(nx * fty - ny * ftx), hx, hy, hz, abs(fn))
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
    if tangential == TANGENTIAL_MIDPOINT:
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
    return fx, fy, fz, tqx, tqy, tqz, hx, hy, hz, abs(fn)
