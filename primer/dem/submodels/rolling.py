"""Rolling sub-models: a torque that resists the relative rolling of two bodies in contact.

* ``none``: no rolling resistance;
* ``cdt`` (:func:`rolling_cdt`, LIGGGHTS ``rolling_friction cdt``): the constant directional torque
  ``M_r = -mu_r R* |F_n| w/|w|``, ``w = omega_i - omega_j``; no history;
* ``epsd2`` (:func:`rolling_epsd2`, LIGGGHTS ``rolling_friction epsd2``, after Iwashita & Oda 1998 and
  Ai et al. 2011, Powder Technol. 206:269): an elastic–plastic spring. The spring torque M (the
  history, 3 floats) grows by ``k_r w_t dt`` with ``w_t`` the part of the relative spin in the tangent
  plane and ``k_r = k_t R*^2`` (``k_t`` the tangential stiffness of the normal model at the current
  overlap), and is capped at ``mu_r R* |F_n|``; the torque on i is ``-M``, on j ``+M``. As in LIGGGHTS
  the stored torque is not turned with the contact normal, and epsd2 has no dashpot. Here the
  increment is the midpoint rule, the relative spin of the half step that turns the bodies, times
  the part of the step in contact — the quadrature of the default tangential history.

A rolling model with a history keeps it in the history columns after the tangential ones
(:attr:`~primer.dem.submodels.registry.ContactModel.rolling_column`).
"""
from __future__ import annotations

import math

from numba import njit

from .registry import SubModel, register
from .tangential import cap_vector

ROLLING_NONE = 0
ROLLING_CDT = 1
ROLLING_EPSD2 = 2

NONE = register(SubModel("rolling", "none", ROLLING_NONE, (), 0, "no rolling resistance"))
CDT = register(SubModel("rolling", "cdt", ROLLING_CDT, ("rolling_friction",), 0,
                        "constant directional torque mu_r R* |F_n| (LIGGGHTS rolling_friction cdt)"))
EPSD2 = register(SubModel("rolling", "epsd2", ROLLING_EPSD2, ("rolling_friction",), 3,
                          "elastic-plastic spring k_r = k_t R*^2, capped at mu_r R* |F_n| (LIGGGHTS epsd2)"))


@njit(cache=True, inline="always")
def rolling_cdt(wx, wy, wz, mu_r, rstar, fn_abs):
    """Constant directional rolling torque on i [N m] (LIGGGHTS ``rolling_friction cdt``).

    ``w = omega_i - omega_j`` [rad/s]. j receives the opposite torque. Stepped explicitly, the sign
    function has a dead zone: where the relative spin is below about M dt / (2 I) (a sphere on a plate:
    v below about (5/7) mu_r g dt), one step's torque reverses the spin, the torque then alternates, its
    mean is zero, and the sphere rolls on at constant speed instead of stopping (with the spin over the
    step instead of the predicted one as well). ``epsd2``, a spring with the same cap, stops it."""
    wmag = math.sqrt(wx * wx + wy * wy + wz * wz)
    if wmag == 0.0 or mu_r == 0.0:
        return 0.0, 0.0, 0.0
    s = -mu_r * rstar * fn_abs / wmag
    return s * wx, s * wy, s * wz


@njit(cache=True, inline="always")
def rolling_epsd2(mx, my, mz, wx, wy, wz, nx, ny, nz, kt, rstar, mu_r, fn_abs, dtc):
    """One step of the epsd2 rolling spring (LIGGGHTS ``rolling_friction epsd2``).

    ``M`` [N m] the stored spring torque, ``w`` [rad/s] the relative spin omega_i - omega_j over the
    step, ``n`` the contact normal, ``kt`` [N/m] the tangential stiffness of the normal model, ``rstar``
    [m] R*, ``fn_abs`` [N] |F_n|, ``dtc`` [s] the time of the step in contact. Returns (torque on i
    [N m] x3, new M [N m] x3); j receives the opposite torque."""
    wn = wx * nx + wy * ny + wz * nz
    kr = kt * rstar * rstar
    mx += kr * (wx - wn * nx) * dtc
    my += kr * (wy - wn * ny) * dtc
    mz += kr * (wz - wn * nz) * dtc
    mx, my, mz = cap_vector(mx, my, mz, mu_r * rstar * fn_abs)[:3]
    return -mx, -my, -mz, mx, my, mz
