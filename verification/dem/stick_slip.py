"""Oblique sphere–plate impacts across the stick–slip transition: time-step convergence (issue 13).

A sphere (r = 100 µm, E = 3 GPa, nu = 0.33, rho = 1000 kg/m^3, mu = 0.3) hits the plate at 0.1 m/s
at angle theta from the normal; measured are the rebound spin as r omega / v_t,in and the tangential
rebound velocity v_t,out / v_t,in (:func:`primer.dem.impact`), at dt = T_c/k (T_c the Hertz contact
time of the normal speed). The reference ("dt -> 0") is dt = T_c/3200.

What is checked, and why these tolerances:

* the issue's case (10 deg, e = 0.9): the spin at T_c/50 within 1 % of the reference (it was 22 %
  above it with the previous update, first order);
* the stick regime (theta where the contact sticks from its start, 3 tan(theta) < 1 here: gamma_t v_t
  < mu gamma_n v_n at first touch; 5, 10, 15 deg) for e = 0.9 and 0.5: spin and v_t within 1 % of the
  reference at T_c/50, and the observed order (least-squares slope of |error| vs dt over T_c/25 …
  T_c/400) at least 1.6 (second order: 2; the errors are not monotone at every angle, the fit is over
  5 levels);
* gross slip at e = 0.9 (60 … 85 deg): within 1 % at T_c/50.

Not asserted, reported by :func:`stick_slip_table`: between those regimes, and in slip at e = 0.5,
the history model itself (LAMMPS/LIGGGHTS: a capped step stores -k_t h = F_t + gamma_t v_t, with
k_t ~ delta^(1/2) and gamma_t ~ delta^(1/4)) has a start-up transient whenever the dashpot exceeds the
cap at first touch: the stored spring then outgrows the dashpot as the overlap grows and the force
reverses (the contact briefly pushes the sphere forward). Its duration is a physical time of the
model, T_c/100 … T_c/1000 and longer for stronger damping, so the time step converges to it only
once dt resolves it: at T_c/50 up to 1.1 % (e = 0.9, 35 deg) and 14 % (e = 0.5, 60 deg), order < 1.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from primer.convergence import observed_order
from primer.dem import Material, TimeStepWarning, impact

from .contact_laws import CheckRecord

R = 100e-6
SPEED = 0.1
PERS = (25, 50, 100, 200, 400, 800)
REFERENCE_PER = 3200


def _mat(e, mu=0.3):
    return Material(youngs_modulus=3e9, poisson_ratio=0.33, restitution=e, friction=mu, density=1000.0)


def rebound(e: float, angle: float, per: float, mu: float = 0.3,
            tangential_quadrature: str = "midpoint", tangential: str | None = None) -> tuple[float, float]:
    """(r omega_out / v_t,in, v_t,out / v_t,in) [-] of one sphere–plate impact at dt = T_c/``per``
    (``tangential``: a tangential sub-model by name, instead of ``tangential_quadrature``)."""
    m = _mat(e, mu)
    tc = m.hertz_contact_time(R, SPEED * math.cos(math.radians(angle)), "wall")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TimeStepWarning)     # T_c/25 is above 0.2 T_R on purpose
        r = impact(m, R, SPEED, angle_deg=angle, target="wall", dt=tc / per,
                   tangential_quadrature=tangential_quadrature, tangential=tangential)
    return r.spin * R / r.tangential_velocity_in, r.tangential_velocity / r.tangential_velocity_in


def convergence(e: float, angles, pers=PERS, reference_per=REFERENCE_PER, mu: float = 0.3,
                tangential_quadrature: str = "midpoint", tangential: str | None = None) -> dict:
    """Rebound ratios at every angle [deg] and dt = T_c/k, k in ``pers``, and at the reference.

    Returns dict(angles, pers, spin (A, K), vt (A, K), spin_ref (A,), vt_ref (A,), spin_err, vt_err
    (relative to the reference))."""
    angles = np.asarray(angles, float)
    out = np.array([[rebound(e, a, k, mu, tangential_quadrature, tangential) for k in (*pers, reference_per)]
                    for a in angles])
    spin, vt = out[:, :-1, 0], out[:, :-1, 1]
    sref, vref = out[:, -1, 0], out[:, -1, 1]
    return dict(angles=angles, pers=np.asarray(pers, float), spin=spin, vt=vt, spin_ref=sref, vt_ref=vref,
                spin_err=spin / sref[:, None] - 1, vt_err=vt / vref[:, None] - 1)


def fitted_order(pers, errors, upto=400) -> float:
    """Least-squares order of |error| vs dt ~ 1/k over the levels k <= ``upto``."""
    pers = np.asarray(pers, float)
    sel = pers <= upto
    return observed_order(1.0 / pers[sel], np.abs(np.asarray(errors)[sel]) + 1e-300)


def check_issue_case() -> list[CheckRecord]:
    """Issue 13's near-normal impact (10 deg, e = 0.9, sticks): spin at T_c/50 within 1 %."""
    s50 = rebound(0.9, 10.0, 50)[0]
    sref = rebound(0.9, 10.0, REFERENCE_PER)[0]
    old = rebound(0.9, 10.0, 50, tangential_quadrature="endpoint")[0]
    err = abs(s50 / sref - 1)
    return [CheckRecord("stick_spin_tc50[10 deg, e=0.9]", err <= 1e-2, err, 1e-2,
                        f"spin {s50 * SPEED * math.sin(math.radians(10)) / R:.2f} rad/s vs "
                        f"{sref * SPEED * math.sin(math.radians(10)) / R:.2f} at T_c/{REFERENCE_PER}; "
                        f"previous update (endpoint): {old / sref - 1:+.1%}")]


def check_stick_regime(restitutions=(0.9, 0.5), angles=(5.0, 10.0, 15.0), pers=(25, 50, 100, 200, 400),
                       min_order=1.6) -> list[CheckRecord]:
    """Stick regime: spin and v_t within 1 % at T_c/50 and observed order >= ``min_order``."""
    out = []
    for e in restitutions:
        c = convergence(e, angles, pers)
        i50 = list(pers).index(50)
        for k, a in enumerate(angles):
            for key in ("spin", "vt"):
                err = abs(c[f"{key}_err"][k, i50])
                out.append(CheckRecord(f"stick_{key}_tc50[{a:g} deg, e={e}]", err <= 1e-2, err, 1e-2))
            # one tangential impulse sets both (v_t,out = v_t,in - J/m, omega = 5 J/(2 m r)): one order
            p = fitted_order(pers, c["spin_err"][k])
            out.append(CheckRecord(f"stick_order[{a:g} deg, e={e}]", p >= min_order, p, min_order,
                                   f"least-squares order over T_c/{pers[0]} … T_c/{pers[-1]}"))
    return out


def check_slip_regime(angles=(60.0, 70.0, 80.0, 85.0), e=0.9) -> list[CheckRecord]:
    """Gross slip at e = 0.9: spin and v_t within 1 % at T_c/50."""
    c = convergence(e, angles, (50,))
    out = []
    for k, a in enumerate(angles):
        for key in ("spin", "vt"):
            err = abs(c[f"{key}_err"][k, 0])
            out.append(CheckRecord(f"slip_{key}_tc50[{a:g} deg, e={e}]", err <= 1e-2, err, 1e-2))
    return out


def check_force_history(restitutions=(0.9, 0.5), angles=tuple(range(5, 90, 10)), pers=(25, 50, 100, 200, 400),
                        min_order=1.25) -> list[CheckRecord]:
    """The incremental spring (``tangential="history_force"``) at every angle, stick, transition and
    slip: spin and v_t within 1 % at T_c/50, and the observed order of the worst angle's |spin error|
    (least squares over T_c/25 … T_c/400) at least ``min_order``. Why it can hold where the displacement
    history cannot: a capped step there stores xi = -(F_t + gamma_t v_t)/k_t, and with k_t ~ delta^(1/2)
    against a cap and a dashpot ~ delta^(1/4) at first touch xi ~ delta^(-1/4) depends on the overlap
    of the first step (errors ~ dt^(1/4)); the force history is never divided by k_t.

    The order is not a clean 2: the errors are 1e-4 … 1e-5 at the finer steps and change sign between
    levels at several angles (a stick–slip switch inside a step leaves a kink in the force), so
    ``min_order`` = 1.25 asks for clearly better than first order, which is what this check can claim
    (the measured orders are in the check's record)."""
    out = []
    for e in restitutions:
        c = convergence(e, angles, pers, tangential="history_force")
        i50 = list(pers).index(50)
        for key in ("spin", "vt"):
            err = np.abs(c[f"{key}_err"][:, i50])
            k = int(err.argmax())
            out.append(CheckRecord(f"force_history_{key}_tc50[e={e}, worst of {len(angles)} angles]", err[k] <= 1e-2,
                                   float(err[k]), 1e-2, f"at {c['angles'][k]:g} deg"))
        worst = np.abs(c["spin_err"]).max(axis=0)
        p = fitted_order(pers, worst)
        out.append(CheckRecord(f"force_history_order[e={e}]", p >= min_order, p, min_order,
                               "least-squares order of the worst angle's |spin error| over "
                               f"T_c/{pers[0]} … T_c/{pers[-1]}: " + ", ".join(f"{x:.1e}" for x in worst)))
    return out


def stick_slip_checks() -> list[CheckRecord]:
    return check_issue_case() + check_stick_regime() + check_slip_regime() + check_force_history()


def stick_slip_table(restitutions=(0.9, 0.5), angles=tuple(range(5, 90, 5)), pers=PERS) -> dict:
    """The whole study for the three tangential sub-models: {(name, e): :func:`convergence`}."""
    return {(t, e): convergence(e, angles, pers, tangential=t)
            for t in ("history", "history_endpoint", "history_force") for e in restitutions}
