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
* :func:`normal_force` — F_n = (k_n delta - gamma_n v_n) n (Eq 12/24; v_n = dv.n < 0 approaching);
* :func:`tangential_history` — Eqs 18–23: history spring + dashpot, history rotated into the current
  tangent plane with its magnitude kept (LAMMPS GRANULAR ``tangential_history``), Coulomb cap
  |F_t| <= mu |F_n| with the history rescaled so that -k_t xi - gamma_t v_t equals the capped force;
* :func:`rolling_cdt` — constant directional torque ``M_r = -mu_r R* |F_n| w/|w|``, ``w = omega_i -
  omega_j`` (LIGGGHTS ``rolling_friction cdt``).
"""

from __future__ import annotations

import math

from numba import njit

NORMAL_HERTZ = 0
NORMAL_HOOKE = 1

SQRT_5_6 = math.sqrt(5.0 / 6.0)


@njit(cache=True, inline="always")
def hertz_coefficients(ystar, gstar, rstar, mstar, beta, overlap):
    """Hertz–Mindlin coefficients (LIGGGHTS ``model hertz``) at overlap ``overlap`` [m].

    Inputs in Pa, Pa, m, kg, -, m. Returns (k_n [N/m], gamma_n [kg/s], k_t [N/m], gamma_t [kg/s])."""
    sqrt_rd = math.sqrt(rstar * overlap)
    kn = 4.0 / 3.0 * ystar * sqrt_rd
    sn = 2.0 * ystar * sqrt_rd
    st = 8.0 * gstar * sqrt_rd
    gn = -2.0 * SQRT_5_6 * beta * math.sqrt(sn * mstar)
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
def normal_force(kn, gn, overlap, vn):
    """Scalar normal force along n [N]: k_n delta - gamma_n v_n (positive = repulsive)."""
    return kn * overlap - gn * vn


@njit(cache=True, inline="always")
def tangential_history(hx, hy, hz, nx, ny, nz, vtx, vty, vtz, kt, gt, fscrit, dt):
    """One step of the history (Mindlin-type) tangential model.

    ``h`` [m] is the stored tangential displacement of the contact, ``v_t`` [m/s] the tangential
    relative velocity, ``fscrit = mu |F_n|`` [N]. Returns (F_t on i [N] x3, new h [m] x3)."""
    # rotate the history into the current tangent plane, keeping its length (LAMMPS GRANULAR)
    rsht = hx * nx + hy * ny + hz * nz
    if rsht != 0.0:
        mag0sq = hx * hx + hy * hy + hz * hz
        hx -= rsht * nx
        hy -= rsht * ny
        hz -= rsht * nz
        mag1sq = hx * hx + hy * hy + hz * hz
        if mag1sq > 0.0:
            s = math.sqrt(mag0sq / mag1sq)
            hx *= s
            hy *= s
            hz *= s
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
                  ystar, gstar, rstar, mstar, beta, restitution, char_speed, mu, hx, hy, hz, dt):
    """Full contact: normal (Hertz or Hooke) + tangential history with Coulomb cap.

    Returns (F on i [N] x3, tq [N] x3, new history [m] x3, |F_n| [N]). The contact torque on i is
    ``r_i * tq`` and on j ``r_j * tq`` (tq = -n x F_t)."""
    if normal_model == NORMAL_HERTZ:
        kn, gn, kt, gt = hertz_coefficients(ystar, gstar, rstar, mstar, beta, overlap)
    else:
        kn, gn, kt, gt = hooke_coefficients(ystar, rstar, mstar, restitution, char_speed)
    # relative velocity of the contact points: dv - wsum x n
    vrx = dvx - (wsy * nz - wsz * ny)
    vry = dvy - (wsz * nx - wsx * nz)
    vrz = dvz - (wsx * ny - wsy * nx)
    vn = dvx * nx + dvy * ny + dvz * nz
    vtx = vrx - vn * nx
    vty = vry - vn * ny
    vtz = vrz - vn * nz
    fn = normal_force(kn, gn, overlap, vn)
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
