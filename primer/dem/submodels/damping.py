"""Damping sub-model: the viscoelastic normal damping of LIGGGHTS, averaged over the step.

``viscoelastic``: the damping force -gamma_n v_n with gamma_n of the normal model (:mod:`.normal`, from the
damping ratio beta(e) for Hertz, from e for Hooke), taken as its mean over the window t +- hw
(:func:`normal_damping_mean`; hw = 0 is the point law). :func:`no_window_force` tells the kernels which
non-touching pairs certainly get no force.
"""

from __future__ import annotations

import math

from numba import njit

from .normal import NORMAL_HERTZ, hertz_damping_integral
from .registry import SubModel, register

VISCOELASTIC = register(SubModel("damping", "viscoelastic", 0, ("beta", "restitution"), 0,
                                 "gamma_n of the normal model, step-window mean (LIGGGHTS)"))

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

