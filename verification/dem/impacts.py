"""Physical impact checks run through :func:`primer.dem.impact` and the DEM driver.

Each check returns :class:`~verification.dem.contact_laws.CheckRecord` records. Tolerances and why:

* elastic (e = 1) head-on: contact time and maximum overlap vs Hertz theory within 0.5 % (the issue's
  target; the Hertz prefactor 2.868 vs the quoted 2.87 differs by 0.06 %, the interpolated end of
  contact is O(dt^2) at dt = T_c/100); energy conserved to 1e-6 (velocity Verlet is symplectic: the
  energy error after the contact is O(dt^2) and measured ~1e-7 at T_c/100).
* restitution within 0.5 % at dt = T_c/50 for every e in [0.1, 0.99]. The damped Hertz law
  reproduces e exactly in continuous time (checked to 1e-7 by a stiff ODE solve); the DEM error comes
  from the time step. Sampled at the step points (``damping_quadrature="point"``, LAMMPS/LIGGGHTS) the
  damping gamma_n(delta) v_n ~ delta^(1/4) switches on and off with an infinite slope and the error is
  first order and set by where the start and end of contact fall within a step (the "phase"): at
  T_c/50 ... T_c/51.5 from -1.3 % to +1.7 % for e = 0.1, +-0.76 % for e = 0.5. Averaged over the step
  (the default, :func:`primer.dem.contact.normal_damping_mean`) it is second order and the phase no
  longer matters: -0.27 ... -0.30 % for e = 0.1, -0.12 ... -0.14 % for e = 0.5, below 0.03 % for e >= 0.9
  (and a quarter of that at T_c/100). The speed scales out (dt is a fixed fraction of T_c(v)), so the
  phase is swept at one speed: dt = T_c/k for k = 50 ... 51.5 (the end of contact moves through a
  whole step) and the onset at 0 and 1/2 of a step, against a sphere (a wall gives the same errors to
  three digits); each record is the worst case of its sweep.
* oblique wall impacts in gross sliding vs rigid-body Coulomb (Delta v_t = mu (1+e) v_n, Delta omega =
  5 Delta v_t/(2r)) at dt = T_c/400: within 0.1 % for e = 0.99 (measured below 0.002 % at every angle
  from 65 to 88 deg) and 0.3 % for e = 0.9. The e = 0.9 tolerance is the model's own departure, not a
  time-step error (converged at T_c/1600: -0.21 % at 65 deg, -0.11 % at 70, -0.01 % at 80, +0.04 % at
  85, +0.08 % at 88; T_c/400 gives the same to 0.01 %): rigid-body theory has friction mu F_n with
  F_n >= 0, while the damped contact ends with an attractive normal force on which the cap mu|F_n|
  (as in LIGGGHTS) still acts, and the tangential spring and dashpot need part of the contact to reach
  the cap. The departure grows with damping: for e = 0.5 it is several % (-1.7 % at 85 deg, -7.6 % at
  70); not asserted, reported by :func:`oblique_deviation`.
* sphere sliding on a plate under gravity reaches rolling at v = 5/7 v_0 within 0.5 % (the
  tangential spring makes the transition elastic: residual stick-slip oscillation of ~0.1 %).
"""

from __future__ import annotations

import math

import numpy as np

from primer.convergence import pairwise_orders
from primer.dem import Material, impact
from primer.dem import restitution_error as dem_restitution_error

from .contact_laws import CheckRecord

R = 100e-6


def _mat(e, mu=0.3, youngs=3e9):
    return Material(youngs_modulus=youngs, poisson_ratio=0.33, restitution=e, friction=mu, density=1000.0)


def continuous_restitution(e: float) -> float:
    """Restitution of the damped Hertz law itself (no DEM time step): the ODE
    m* x'' = -k_n(x) x - gamma_n(x) x' with the LIGGGHTS coefficients, solved by a stiff-accurate
    integrator until the overlap returns to zero. Scale-free, so unit m*, R*, Y* are used."""
    from scipy.integrate import solve_ivp
    beta = math.log(e) / math.sqrt(math.log(e) ** 2 + math.pi**2) if e < 1 else 0.0

    def rhs(t, y):
        d = max(y[0], 0.0)
        sq = math.sqrt(d)
        gn = -2.0 * math.sqrt(5.0 / 6.0) * beta * math.sqrt(2.0 * sq)
        return [y[1], -(4.0 / 3.0) * sq * d - gn * y[1]]

    end = lambda t, y: y[0]
    end.terminal, end.direction = True, -1
    sol = solve_ivp(rhs, [0.0, 100.0], [0.0, 1.0], events=end, rtol=1e-11, atol=1e-13, max_step=0.01)
    return float(-sol.y_events[0][-1][1])


def check_continuous_restitution(restitutions=(0.1, 0.3, 0.5, 0.7, 0.9, 0.99)) -> list[CheckRecord]:
    """The LIGGGHTS beta(e) mapping is exact for the damped Hertz law in continuous time (1e-7)."""
    out = []
    for e in restitutions:
        err = abs(continuous_restitution(e) / e - 1)
        out.append(CheckRecord(f"continuous_restitution[e={e}]", err <= 1e-7, err, 1e-7))
    return out


def check_elastic_hertz(speeds=(1e-3, 1e-1, 1.0), targets=("sphere", "wall")) -> list[CheckRecord]:
    """e = 1 impacts: contact time, maximum overlap (0.5 %) and energy (1e-6) vs Hertz theory."""
    out = []
    for target in targets:
        for v in speeds:
            res = impact(_mat(1.0), radius=R, speed=v, target=target)
            tc_err = abs(res.contact_time / res.hertz_contact_time - 1)
            dm_err = abs(res.max_overlap / res.hertz_max_overlap - 1)
            en_err = abs(res.energy_ratio - 1)
            tag = f"{target}, v={v:g} m/s"
            out += [CheckRecord(f"hertz_contact_time[{tag}]", tc_err <= 5e-3, tc_err, 5e-3),
                    CheckRecord(f"hertz_max_overlap[{tag}]", dm_err <= 5e-3, dm_err, 5e-3),
                    CheckRecord(f"energy_e1[{tag}]", en_err <= 1e-6, en_err, 1e-6)]
    return out


def check_restitution(restitutions=(0.1, 0.3, 0.5, 0.7, 0.9, 0.99), speeds=(1e-3, 1.0),
                      targets=("sphere", "wall"), per=50, end_phases=(0.0, 0.5, 1.0, 1.5),
                      onset_phases=(0.0, 0.5)) -> list[CheckRecord]:
    """Head-on impacts recover e within 0.5 % at dt = T_c/``per``, at every speed; at the first speed
    against the first target, the worst case over the phase of the end of contact (dt = T_c/(per + f),
    f in ``end_phases``) and of its start (``onset_phases`` of a step)."""
    out = []
    for e in restitutions:
        for target in targets:
            for v in speeds:
                sweep = target == targets[0] and v == speeds[0]
                grid = [(per + f, o) for f in end_phases for o in onset_phases] if sweep else [(per, 0.5)]
                err = max(abs(restitution_error(e, k, onset_phase=onset, target=target, speed=v))
                          for k, onset in grid)
                where = f"worst of {len(grid)} phases" if sweep else "onset 1/2 step"
                out.append(CheckRecord(f"restitution[e={e}, {target}, v={v:g}, dt=Tc/{per}, {where}]",
                                       err <= 5e-3, err, 5e-3))
    return out


def restitution_error(e: float, per: float, damping_quadrature: str = "window", onset_phase: float = 0.5,
                      target: str = "sphere", speed: float = 0.1) -> float:
    """Relative restitution error of one head-on impact of the checks' beads (restitution ``e``) at
    dt = T_c/``per``: :func:`primer.dem.restitution_error`."""
    return dem_restitution_error(_mat(e), R, speed, per, target=target, damping_quadrature=damping_quadrature,
                                 onset_phase=onset_phase)


def check_restitution_order(restitutions=(0.1, 0.5), pers=(50, 100, 200)) -> list[CheckRecord]:
    """Observed order of the restitution error in dt with the step-averaged damping: p =
    log2(err(T_c/k) / err(T_c/2k)) within 2 +- 0.3 (second order; the point-sampled damping gives
    about 1 to 1.25 with a phase-dependent scatter, so this fails if the average is switched off)."""
    out = []
    for e in restitutions:
        errs = [restitution_error(e, k) for k in pers]
        orders = pairwise_orders(1.0 / np.asarray(pers, float), errs)     # h = dt ~ 1/k
        for k1, k2, p in zip(pers, pers[1:], orders):
            out.append(CheckRecord(f"restitution_order[e={e}, Tc/{k1} -> Tc/{k2}]", abs(p - 2) <= 0.3,
                                   abs(p - 2), 0.3, detail=f"observed order p = {p:.2f}"))
    return out


def _oblique(e, angle, mu=0.3, per=400):
    mat = _mat(e, mu)
    v = 0.1
    dt = mat.hertz_contact_time(R, v * math.cos(math.radians(angle)), "wall") / per
    res = impact(mat, radius=R, speed=v, angle_deg=angle, target="wall", dt=dt)
    dvt = res.tangential_velocity_in - res.tangential_velocity
    pred_dvt = mu * (1 + e) * res.normal_velocity_in
    return res, dvt, pred_dvt


OBLIQUE_TOLERANCE = {0.9: 3e-3, 0.99: 1e-3}   # relative; see the module docstring


def check_oblique_coulomb(restitutions=(0.9, 0.99), angles=(70.0, 80.0, 85.0), mu=0.3) -> list[CheckRecord]:
    """Gross sliding (tan(angle) > 7/2 mu (1 + e)): Delta v_t and Delta omega vs rigid-body Coulomb,
    within :data:`OBLIQUE_TOLERANCE` of each e."""
    out = []
    for e in restitutions:
        tol = OBLIQUE_TOLERANCE[e]
        for ang in angles:
            assert math.tan(math.radians(ang)) > 3.5 * mu * (1 + e), "not in gross sliding"
            res, dvt, pred = _oblique(e, ang, mu)
            err_v = abs(dvt / pred - 1)
            err_w = abs(res.spin / (5 * pred / (2 * R)) - 1)
            out += [CheckRecord(f"oblique_dvt[e={e}, {ang} deg]", err_v <= tol, err_v, tol),
                    CheckRecord(f"oblique_spin[e={e}, {ang} deg]", err_w <= tol, err_w, tol)]
    return out


def oblique_deviation(e=0.5, angle=80.0, mu=0.3) -> float:
    """Relative deviation of Delta v_t from rigid-body Coulomb for a strongly damped contact."""
    res, dvt, pred = _oblique(e, angle, mu)
    return dvt / pred - 1


def sliding_to_rolling(v0=0.01, mu=0.3, youngs=5e6, e=0.5, g=9.81):
    """A sphere resting on the plate z = 0 under gravity, launched sliding at v0 [m/s] without spin.

    Returns (times [s], v_x [m/s], r omega_y [m/s], t_roll theory [s])."""
    from primer.dem import Simulation, State, free_space
    mat = _mat(e, mu, youngs)
    m = mat.mass(R)
    ystar = mat.effective_youngs_modulus
    delta_eq = (m * g / (4.0 / 3.0 * ystar * math.sqrt(R))) ** (2.0 / 3.0)
    st = State.from_positions([[0.0, 0.0, R - delta_eq]], R, mat.density, vel=[[v0, 0.0, 0.0]])
    dom = free_space((-0.05, -0.01, 0.0), (0.05, 0.01, 0.01), bottom_wall=True)
    dt = 0.05 * mat.rayleigh_time(R)
    sim = Simulation(mat, st, dom, dt=dt, gravity=(0, 0, -g))
    t_roll = 2 * v0 / (7 * mu * g)
    nsteps = int(2.0 * t_roll / dt)
    every = max(1, nsteps // 400)
    ts, vs, ws = [], [], []
    for _ in range(nsteps // every):
        sim.step(every)
        ts.append(sim.state.time)
        vs.append(sim.state.vel[0, 0])
        ws.append(R * sim.state.omg[0, 1])
    return np.array(ts), np.array(vs), np.array(ws), t_roll


def check_sliding_to_rolling(v0=0.01) -> list[CheckRecord]:
    ts, vs, ws, t_roll = sliding_to_rolling(v0)
    late = ts > 1.3 * t_roll
    v_end = float(vs[late].mean())
    err = abs(v_end / (5 / 7 * v0) - 1)
    slip = float(np.abs(vs[late] - ws[late]).max() / v0)
    return [CheckRecord("rolling_5_7_v0", err <= 5e-3, err, 5e-3),
            CheckRecord("rolling_no_slip", slip <= 5e-3, slip, 5e-3,
                        "max |v - r omega| / v0 after 1.3 t_roll")]


def all_impact_checks() -> list[CheckRecord]:
    return (check_continuous_restitution() + check_elastic_hertz() + check_restitution()
            + check_restitution_order() + check_oblique_coulomb() + check_sliding_to_rolling())
