"""Normal sub-models: the elastic normal force and the stiffness laws the other sub-models read.

* ``hertz`` (:func:`hertz_coefficients`, LIGGGHTS ``model hertz``, Eq 24 with the coefficients of [43]):
  ``k_n = 4/3 Y* sqrt(R* delta)``, ``S_n = 2 Y* sqrt(R* delta)``, ``k_t = S_t = 8 G* sqrt(R* delta)``, and the
  viscoelastic damping coefficients ``gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*)``,
  ``gamma_t = -2 sqrt(5/6) beta sqrt(S_t m*)`` [N/m, kg/s]; their integrals over the overlap
  (:func:`hertz_damping_integral`, :func:`hertz_stiffness_integral`) for the step-window means;
* ``hooke`` (:func:`hooke_coefficients`, LIGGGHTS ``model hooke``, Eq 12):
  ``k_n = 16/15 sqrt(R*) Y* (15 m* V^2 / (16 sqrt(R*) Y*))^(1/5)`` for a characteristic impact speed V,
  ``gamma_n = sqrt(4 m* k_n / (1 + (pi/ln e)^2))``, ``k_t = k_n``, ``gamma_t = gamma_n``.

The normal force on i is F_n = (k_n delta + damping) n (:mod:`.damping` gives the damping part).
"""

from __future__ import annotations

import math

from numba import njit

from .registry import SubModel, register

NORMAL_HERTZ = 0
NORMAL_HOOKE = 1

HERTZ = register(SubModel("normal", "hertz", NORMAL_HERTZ, ("ystar", "gstar", "beta"), 0,
                           "Hertz–Mindlin stiffness (LIGGGHTS model hertz, Eq 24)"))
HOOKE = register(SubModel("normal", "hooke", NORMAL_HOOKE, ("ystar", "restitution", "char_speed"), 0,
                           "linear spring, k_n from a characteristic impact speed (LIGGGHTS model hooke, Eq 12)"))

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

@njit(cache=True, inline="always")
def hertz_stiffness_integral(gstar, rstar, overlap):
    """K(delta) = integral of k_t = 8 G* sqrt(R* s) from 0 to delta [N] (= 2/3 delta k_t(delta)); 0 for
    delta <= 0."""
    if overlap <= 0.0:
        return 0.0
    return 16.0 / 3.0 * gstar * math.sqrt(rstar * overlap) * overlap

