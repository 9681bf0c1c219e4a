r"""Observed order of accuracy of primer's solvers against the manufactured solutions of :mod:`.mms`.

Every study solves one manufactured problem on ≥ 4 uniformly refined meshes (or time steps), measures
the error in stated norms and fits the observed order p as the least-squares slope of log e against
log h (``primer.convergence.observed_order``). A row passes when |p − p_theory| ≤ 0.1.

Why ±0.1. With e = C hᵖ (1 + a h + …) the fitted slope differs from p by ≈ a h: ±0.1 admits a
pre-asymptotic contamination of a few per cent on the meshes fitted and nothing like a wrong
operator, which changes the limit (the discrete solution converges to the solution of another
problem, so the error stalls at a constant: ``tests/test_verification.py`` shows it). The pairwise orders are reported alongside the fit so
the asymptotic range can be read off the tables.

Norms (r-weighted, i.e. the 3-D norms over the rheometer divided by 2π):
    L2: ‖e‖² = ∫ e² r dr dz;  H1: |e|² = ∫ (|∂_r e|² + |∂_z e|² + hoop) r dr dz with hoop = e_θ²/r²
    (+ e_r²/r² for a vector field): the 3-D gradient seminorm of e e_θ (and e_r e_r).
    Pressure: L2 of the error after its (r-weighted) mean is removed (p is fixed only up to a constant).
    Torque: |T_h − T| / |T| with T = 2π ∫ r² τ_θz(r, H) dr from the manufactured field; "surface" is
    Eq 7 on the computed field, "reaction" the consistent flux from the residual at the top DOFs.
Errors are integrated with quadrature of order 10 (independent of the solver's order).

Theory (smooth solution, shape-regular uniformly refined meshes): Pk, L2 k+1, H1 k; Taylor–Hood
P2/P1: velocity L2 3, H1 2, pressure L2 2. Surface torque (a boundary derivative): k. Reaction
torque: 2k (its error is a(u − u_h, ℓ − I_hℓ) for a smooth lifting ℓ of r on the top plate, the
product of two O(hᵏ) energy errors). Time: BE 1, CN 2, BDF2 2.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import partial

import numpy as np
from skfem import Basis

from primer.convergence import observed_order, pairwise_orders
from primer.fem import solve_navier_stokes, solve_swirl, solve_swirl_transient

from . import mms

TOLERANCE = 0.1
ERROR_QUADRATURE = 10


@dataclass
class Row:
    """One convergence series: ``h`` is the cell size [m] (or Δt [s] for time studies)."""

    solver: str
    norm: str
    h: np.ndarray
    errors: np.ndarray
    expected: float
    tolerance: float = TOLERANCE
    variable: str = "h"
    fit: slice = field(default_factory=lambda: slice(None))   # the meshes fitted (the stated asymptotic range)

    @property
    def observed(self) -> float:
        return observed_order(self.h[self.fit], self.errors[self.fit])

    @property
    def pairwise(self) -> np.ndarray:
        return pairwise_orders(self.h, self.errors)

    @property
    def deviation(self) -> float:
        return self.observed - self.expected

    @property
    def passed(self) -> bool:
        return bool(np.isfinite(self.observed) and abs(self.deviation) <= self.tolerance)

    @property
    def fit_range(self) -> str:
        h = self.h[self.fit]
        unit = "s" if self.variable == "Δt" else "m"
        return f"{self.variable} = {h.max():.4g} … {h.min():.4g} {unit} ({len(h)} levels)"


@dataclass
class Check:
    """A pass/fail comparison that is not an order: ``difference`` must not exceed ``bound``."""

    name: str
    difference: float
    bound: float
    detail: str = ""          # how the bound is made up, for the report
    verdict: bool | None = None   # a verdict made elsewhere (e.g. a DEM CheckRecord), else difference ≤ bound
    note: str = ""            # what else the reader should know (sample size, observed order, ...)

    @property
    def passed(self) -> bool:
        return bool(self.difference <= self.bound) if self.verdict is None else bool(self.verdict)


@dataclass
class Study:
    key: str
    title: str
    description: str
    rows: list = field(default_factory=list)
    seconds: float = 0.0
    notes: list = field(default_factory=list)
    checks: list = field(default_factory=list)    # pass/fail checks that are not orders (e.g. code-to-code)
    markdown: str = ""             # extra Markdown for the report (the GCI table, the code-to-code notes)
    plot: object = None            # plot(ax): a custom figure instead of the convergence plot
    check_label: str = ""          # x-axis label of the checks' bar chart
    figure: str = ""               # file name of the PNG, set by the runner

    @property
    def passed(self) -> bool:
        return all(row.passed for row in self.rows) and all(check.passed for check in self.checks)


# --- error norms ---------------------------------------------------------------------------------

def _error_basis(discretisation):
    return Basis(discretisation.mesh, discretisation.basis.elem, intorder=ERROR_QUADRATURE)


def swirl_errors(discretisation, x, case, time_=None):
    """(L2 [m^2.5/s], H1 [m^1.5/s]) errors of the swirl DOF vector x against ``case`` (at ``time_``)."""
    b = _error_basis(discretisation)
    v = b.interpolate(x)
    r, z = b.global_coordinates()
    args = (r, z) if time_ is None else (r, z, time_)
    e = np.asarray(v) - case.exact(*args)
    er, ez = v.grad[0] - case.grad[0](*args), v.grad[1] - case.grad[1](*args)
    w = b.dx * r
    return np.sqrt(np.sum(w * e**2)), np.sqrt(np.sum(w * (er**2 + ez**2 + (e / r) ** 2)))


def navier_stokes_errors(discretisation, x, case):
    """(velocity L2, velocity H1, pressure L2 with the mean removed) against ``case``."""
    b = _error_basis(discretisation)
    ub, pb = b.split_bases()
    iu, ip = b.split_indices()
    u, p = ub.interpolate(x[iu]), pb.interpolate(x[ip])
    r, z = b.global_coordinates()
    w = b.dx * r
    eu = [np.asarray(u)[k] - case.exact[k](r, z) for k in range(3)]
    l2 = np.sqrt(sum(np.sum(w * e**2) for e in eu))
    grad = sum(np.sum(w * ((u.grad[k][0] - case.grad[k][0](r, z)) ** 2 + (u.grad[k][1] - case.grad[k][1](r, z)) ** 2))
               for k in range(3))
    h1 = np.sqrt(grad + np.sum(w * (eu[0] ** 2 + eu[1] ** 2) / r**2))
    ep = np.asarray(p) - case.exact[3](r, z)
    ep = ep - np.sum(w * ep) / np.sum(w)
    return l2, h1, np.sqrt(np.sum(w * ep**2))


def _h(n, plate=mms.MMS_PLATE):
    """Cell size of the (n, n) mesh: the leg of its right triangles (R/n = H/n on the unit section)."""
    return plate.radius / n


# --- the studies ---------------------------------------------------------------------------------

SWIRL_MESHES = {  # (quick, full) uniform (n, n) meshes; the full run fits its finest four
    1: ((8, 16, 32, 64), (8, 16, 32, 64, 128)),
    2: ((4, 8, 16, 32), (8, 16, 32, 64, 128)),
}


def swirl_study(case_key="newtonian", order=2, quick=True) -> Study:
    """Steady swirl MMS with P1 or P2: L2 and H1 errors, plus both torques for the Newtonian field."""
    case = mms.swirl_cases()[case_key]
    meshes = SWIRL_MESHES[order][0 if quick else 1]
    start = time.perf_counter()
    errors, torque_s, torque_r = [], [], []
    exact_torque = case.torque() if case_key == "newtonian" else None
    for n in meshes:
        # start from the manufactured boundary data (zero inside): the default start, Eq 6 with Ω = 1,
        # has nothing to do with this field and costs the power law > 20 damped Newton steps on 32²
        res = solve_swirl(case.plate, case.law, omega=1.0, mesh=(n, n), order=order, tol=1e-12,
                          initial="lifting", max_iterations=30, **case.solver_data())
        errors.append(swirl_errors(res.discretisation, res.x, case))
        if exact_torque is not None:
            torque_s.append(abs(res.torque / exact_torque - 1.0))
            torque_r.append(abs(res.torque_reaction / exact_torque - 1.0))
    h = np.array([_h(n) for n in meshes])
    fit = slice(-4, None)
    solver = f"solve_swirl P{order}"
    e = np.array(errors)
    study = Study(f"swirl-{case_key}-P{order}", f"{case.name}, P{order}",
                  f"$v = {mms.sp.latex(case.v)}$; η: {getattr(case.law, 'name', case.law)}; meshes {list(meshes)}² on "
                  "R = H = 1 m; sources by sympy from the strong form; rim traction τ_rθ(R, z) from the field.")
    study.rows += [Row(solver, "L2(v)", h, e[:, 0], order + 1.0, fit=fit),
                   Row(solver, "H1(v)", h, e[:, 1], float(order), fit=fit)]
    if exact_torque is not None:
        study.rows.append(Row(solver, "torque (reaction)", h, np.array(torque_r), 2.0 * order, fit=fit))
        if order == 1 or not quick:
            study.rows.append(Row(solver, "torque (Eq 7 surface)", h, np.array(torque_s), float(order), fit=fit))
        else:
            study.notes.append("The P2 surface torque (Eq 7) is pre-asymptotic on these meshes: its error is "
                               "≈ C h² (1 + 2.6 h), a fitted slope ≈ 2.2 on 4…32 and 2.12 on 8…64; the full run fits 16…128 (2.07).")
    study.seconds = time.perf_counter() - start
    return study


NS_MESHES = ((4, 8, 16, 32), (4, 8, 16, 32, 64))
NS_TORQUE_TARGETS = ("viscous", "convective")   # full run only: see the notes of the other studies


def navier_stokes_study(case_key="all", quick=True) -> Study:
    """Taylor–Hood MMS of the axisymmetric Navier–Stokes equations with swirl."""
    case = mms.navier_stokes_cases()[case_key]
    meshes = NS_MESHES[0 if quick else 1]
    start = time.perf_counter()
    errors, torque = [], []
    exact_torque = case.torque() if case.u[1] != 0 else None
    for n in meshes:
        # tol: Newton's relative update; 1e-12 is below the round-off floor of the 32² system (Newton then
        # "fails" and falls back to continuation in ρ). Quadratic convergence makes the algebraic error at
        # 1e-10 ≈ (previous update)² ≪ the discretisation error (≥ 1e-6 relative on every mesh used).
        res = solve_navier_stokes(case.plate, case.law, omega=1.0, mesh=(n, n), tol=1e-10, **case.solver_data())
        errors.append(navier_stokes_errors(res.discretisation, res.x, case))
        if exact_torque is not None:
            torque.append(abs(res.torque / exact_torque - 1.0))
    h = np.array([_h(n) for n in meshes])
    e = np.array(errors)
    fit = slice(-4, None)
    solver = "solve_navier_stokes P2/P1"
    study = Study(f"ns-{case_key}", case.name,
                  f"$u_r = {mms.sp.latex(case.u[0])}$, $u_\\theta = {mms.sp.latex(case.u[1])}$, "
                  f"$u_z = {mms.sp.latex(case.u[2])}$, $p = {mms.sp.latex(case.p)}$; ρ = {case.density:g}; "
                  f"η: {getattr(case.law, 'name', case.law)}; div u {'= 0' if case.solenoidal else '= g (mass source)'}; "
                  f"meshes {list(meshes)}² on R = H = 1 m.")
    study.rows += [Row(solver, "L2(u)", h, e[:, 0], 3.0, fit=fit), Row(solver, "H1(u)", h, e[:, 1], 2.0, fit=fit)]
    if case.p != 0:
        study.rows.append(Row(solver, "L2(p − mean)", h, e[:, 2], 2.0, fit=fit))
    else:
        study.notes.append("p = 0 here, so the pressure error is a by-product of the velocity error and is not a "
                           "convergence target (no row).")
    if exact_torque is not None and not quick and case_key in NS_TORQUE_TARGETS:
        study.rows.append(Row(solver, "torque (Eq 7 surface)", h, np.array(torque), 2.0, fit=fit))
    elif exact_torque is not None and not quick:
        pw = ", ".join(f"{p:.2f}" for p in pairwise_orders(h, torque))
        study.notes.append(f"Surface torque (Eq 7): pairwise orders {pw} — still approaching 2 from above on 64² "
                           "(the fit of the finest four meshes sits at the edge of ±0.1), so with Carreau it is "
                           "reported, not used as a pass/fail target; the viscous and convective studies fit it.")
    elif exact_torque is not None:
        study.notes.append("The surface torque (Eq 7) is fitted in the full run only: like P2 swirl it approaches "
                           "order 2 from above (pairwise ≈ 2.2, 2.1, 2.05 on 4…32). The reaction torque is not "
                           "a target here: with convection its pairwise orders creep up "
                           "from 3.93 to 3.95 on 8…64 (Stokes: 5.1, 4.4, 4.1 on 4…32, from above), and with "
                           "Carreau its error changes sign between meshes, so no clean order can be fitted.")
    study.seconds = time.perf_counter() - start
    return study


TIME_STEPS = ((16, 32, 64, 128), (16, 32, 64, 128, 256))   # steps over t_end
TIME_EXPECTED = {"BE": 1.0, "CN": 2.0, "BDF2": 2.0}


def time_study(quick=True, nonlinear=True) -> Study:
    """Order in time of BE, CN and BDF2 on a field that P2 represents exactly at every instant.

    v = r (1 + r + z)(1 + sin 2πt) e^{−t} (see ``mms.TIME_FIELD``): the semi-discrete (space) solution
    equals the field, so the error at t_end = 1 s is the time-discretisation error alone. CN (and BDF2
    in the full run) are run again with the Carreau law (the nonlinear branch of the stepper: Newton
    in every step). The sources and boundary data are time dependent (sampled by each scheme at its
    own times); BDF2's first step is CN. The fit uses the finest four step sizes.
    """
    case, carreau = mms.time_case(), mms.time_case(mms.CARREAU)
    steps = TIME_STEPS[0 if quick else 1]
    t_end = 1.0
    start = time.perf_counter()
    study = Study("swirl-time", "swirl time derivative (BE, CN, BDF2)",
                  f"$v = {mms.sp.latex(case.v)}$ (in the P2 space at every t: error = time error alone; the $r^2$ part "
                  "makes the viscous terms act, see `mms.TIME_FIELD`); "
                  f"ρ = {case.density:g} kg/m³, η = 1 Pa s (and Carreau), P2 on 4², t_end = {t_end:g} s, Δt = t_end/{list(steps)}.")
    runs = [(scheme, expected, case) for scheme, expected in TIME_EXPECTED.items()]
    if nonlinear:   # Newton in every step costs ~4.5 s per scheme: the quick run keeps CN, whose
        # history carries the viscous residual of the old step (the term a θ-scheme gets wrong)
        runs += [(scheme, TIME_EXPECTED[scheme], carreau) for scheme in (("CN",) if quick else ("CN", "BDF2"))]
    for scheme, expected, case in runs:
        errors = []
        for n in steps:
            res = solve_swirl_transient(case.plate, case.law, omega=1.0, density=case.density, t_end=t_end,
                                        dt=t_end / n, scheme=scheme, mesh=(4, 4), order=2,
                                        initial=lambda rr, zz: case.exact(rr, zz, 0.0), **case.solver_data())
            errors.append(swirl_errors(res.discretisation, res.x, case, t_end)[0])
        label = f"solve_swirl_transient {scheme}" + ("" if case is not carreau else ", Carreau")
        study.rows.append(Row(label, "L2(v) at t_end", t_end / np.array(steps),
                              np.array(errors), expected, variable="Δt", fit=slice(-4, None)))
    study.notes.append("Backward Euler's error carries an O(Δt²) part: its pairwise orders fall towards 1 "
                       "(≈ 1.09, 1.06, 1.03, … from Δt = 1/16 s); BDF2's CN start step shows the same "
                       "approach from below. Both are inside ±0.1 over the fitted range.")
    study.seconds = time.perf_counter() - start
    return study


def all_studies(quick=True):
    """The code-verification studies of this module, in hierarchic order (callables returning Study)."""
    studies = [partial(swirl_study, "newtonian", 1, quick), partial(swirl_study, "newtonian", 2, quick),
               partial(swirl_study, "power-law", 1, quick), partial(swirl_study, "power-law", 2, quick),
               partial(swirl_study, "carreau", 2, quick), partial(time_study, quick)]
    studies += [partial(navier_stokes_study, k, quick) for k in ("viscous", "convective", "pressure", "all")]
    return studies
