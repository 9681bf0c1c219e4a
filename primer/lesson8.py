"""Lesson 8 — the suspension rheometer: coupled CFD-DEM torque curves (paper Figs 7 and 8).

Run: ``python -m primer.lesson8 [--out DIR] [--quick]``. Every case (φ, γ̇_R) runs the coupled driver of
:mod:`primer.coupling.rheometer` until its total torque is steady by the physics rule of
:func:`~primer.coupling.rheometer.run_to_steady_state` (at least one diffusion time H²ρ/η and 20 rim strain
units, then no drift against the run so far and a standard error ≤ 0.5 %), on the rotationally periodic
sector of :data:`DEFAULT_SECTOR` (compared with the full disk in the full run's sector study). Every
verdict is tested: a case declared steady runs on to twice its time and counts as steady only if its
torque moved by at most two standard errors; a verdict that did not hold is refused and the case searches
on to ``t_end``; a case without a verdict that held is reported as *not steady*, never as a result. Fig 8 follows φ = 10 % to the
paper's 4 s (quick: 0.5 s) with independent seeds.
"""
from __future__ import annotations

import math
import sys
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

import numpy as np

from . import analytic
from ._lesson import figure, lesson_main, print_table, save
from .coupling.case import SuspensionCase
from .coupling.rheometer import CONTACT_RELAXATION_STRAIN, CONTACT_SHARE, refuse_within_relaxation
from .reference import PAPER_FIG8_TIMES, PAPER_INCREASE_AT_100

TITLE = "The suspension rheometer"
DEFAULT_SECTOR = 8
"""k of the rotationally periodic sector (a wedge of 2π/k) the lesson runs by default."""
SECTOR_STUDY = dict(case=dict(phi=0.30, shear_rate=400.0, plate_radius=3e-3, viscosity=5e-3, cfd_dt=1e-4, t_end=1.0),
                    sectors=[1, 4, 8, 16])
"""The sector against the full disk: a small plate (R = 3 mm, ~1,000 particles on the disk) and a
viscous fluid (diffusion time 50 ms; CFD step within the slip relaxation time) make the full disk
affordable; the rule and code are the lesson's."""
CHECKS = {"E x 10": lambda ref: dict(youngs_modulus=10 * ref.youngs_modulus),
          "E x 100": lambda ref: dict(youngs_modulus=100 * ref.youngs_modulus),
          "DEM step / 2": lambda ref: dict(steps_per_contact=2 * ref.steps_per_contact)}
"""The numerical checks on the densest, fastest case (the parameters' ``checks`` name which to run): the
stiffness and the DEM step, each changed alone."""
PARAMETERS = {
    "quick": dict(phis=[0.0, 0.10, 0.30], rates=[50.0, 100.0], sector=DEFAULT_SECTOR, t_end=1.0, workers=2,
                  fig8=dict(phi=0.10, rate=100.0, times=[0.25, 0.5], seeds=[0]), checks=[],
                  sector_study=None),
    "full": dict(phis=[0.0, 0.10, 0.30], rates=[10.0, 30.0, 50.0, 70.0, 100.0], sector=DEFAULT_SECTOR, t_end=4.0,
                 workers=2, fig8=dict(phi=0.10, rate=100.0, times=list(PAPER_FIG8_TIMES), seeds=[0, 1, 2]),
                 checks=list(CHECKS), sector_study=SECTOR_STUDY),
    # the notebook's run (notebooks/lesson8.py): one φ against the pure fluid at one rate, 0.05 s on a wedge
    # of 2π/32 — about a minute, and far from steady (the lesson reports it so); never the lesson's result
    "notebook": dict(phis=[0.0, 0.10], rates=[100.0], sector=32, t_end=0.05, workers=2,
                     fig8=dict(phi=0.10, rate=100.0, times=[0.025, 0.05], seeds=[0]), checks=[],
                     sector_study=None),
}
SUMMARY = "summary"
LAYER = 1.5   # a particle is "seen" from a plate when its centre is within LAYER radii of it (half a radius of touching)


# --- the runs (top-level functions: they run in worker processes) ----------------------------------

def _run_case(fields: dict, verify: bool = False, failures=None) -> dict:
    """One case to a steady torque; a DEM run that stops leaves its checkpoint in ``failures`` (a folder;
    None: the working folder)."""
    from .coupling.rheometer import run_to_steady_state
    res, _, _ = run_to_steady_state(SuspensionCase(**fields), verify=verify, failure_dir=failures)
    return res


def _run_window(fields: dict, failures=None) -> dict:
    """One case run to its ``t_end`` whatever the verdict, the rule tested once on the second half: the
    sector study compares every k over the same window."""
    from .coupling.rheometer import run_to_steady_state
    res, _, _ = run_to_steady_state(SuspensionCase(**fields), stop_when_steady=False, failure_dir=failures,
                                    failure_name=f"dem-failure_sector{fields['sector']}")
    return res


def _run_views(fields: dict, times: list, failures=None) -> dict:
    """One Fig 8 run to the last of ``times``: positions at each time, the torque history."""
    from .coupling.rheometer import CoupledRheometer, Snapshots
    case = SuspensionCase(**fields)
    sim = CoupledRheometer(case, failure_dir=failures or ".", failure_name=f"dem-failure_views_seed{case.seed}")
    snaps = Snapshots(times)
    sim.run(t_end=max(times), trackers=(snaps,))
    h = sim.torque_history()
    return {"positions": {f"{t:g}": p for t, p in snaps.taken.items()}, "time": h["time"],
            "total_torque": h["total_torque"], "contact_torque": h["contact_torque"]}


def _pool(workers: int):
    return ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn"))


def profiles(positions, case: SuspensionCase, nz: int = 10, nr: int = 15) -> dict:
    """Number density across the gap n(z) and along the radius n(r), each over its mean (1 = uniform),
    and the counts seen from below / above (centres within LAYER radii of a plate), per full disk."""
    p = np.asarray(positions)
    r, z = np.hypot(p[:, 0], p[:, 1]), p[:, 2]
    a, H, R = case.particle_radius, case.gap, case.plate_radius
    zb = np.linspace(a, H - a, nz + 1)            # centres live in [a, H - a]
    nzh = np.histogram(z, zb)[0] / max(len(z), 1) * nz
    rb = np.linspace(0.0, R, nr + 1)
    area = np.diff(rb**2) / R**2
    nrh = np.histogram(r, rb)[0] / max(len(r), 1) / area
    k = case.sector
    return {"z": 0.5 * (zb[1:] + zb[:-1]), "n_z": nzh, "r": 0.5 * (rb[1:] + rb[:-1]), "n_r": nrh,
            "below": int((z < LAYER * a).sum()) * k, "above": int((z > H - LAYER * a).sum()) * k}


# --- the lesson ------------------------------------------------------------------------------------

FIT_ERROR_FLOOR = 1e-4
"""The smallest relative standard error a fitted torque is given: the drift the steady rule counts as none
(:attr:`~primer.trackers.SteadyState.DRIFT_FLOOR` × its 0.5 %), below which it resolves nothing."""


def _fit(rows):
    """Weighted first-order fit T = s γ̇ + c of steady rows: (slope, intercept, their standard errors).
    A standard error below :data:`FIT_ERROR_FLOOR` × |T| counts as that floor: a noiseless torque (the
    particle-free fluid) has errors of 0 … 1e-15 N m, and weights spanning 15 decades make the fit's
    normal matrix singular (the full run stopped on it)."""
    g = np.array([r["shear_rate"] for r in rows])
    T = np.array([r["total_torque"] for r in rows])
    e = np.array([max(r["total_torque_error"], FIT_ERROR_FLOOR * abs(r["total_torque"]), 1e-300) for r in rows])
    if len(rows) < 2:
        return None
    if len(rows) == 2:
        s, c = np.polyfit(g, T, 1)
        return {"slope": float(s), "intercept": float(c), "slope_error": float("nan"), "intercept_error": float("nan"),
                "n": 2}
    coef, cov = np.polyfit(g, T, 1, w=1 / e, cov="unscaled")
    return {"slope": float(coef[0]), "intercept": float(coef[1]), "slope_error": float(math.sqrt(cov[0, 0])),
            "intercept_error": float(math.sqrt(cov[1, 1])), "n": len(rows)}


def fig7(params: dict, rows: list) -> tuple:
    """Fig 7 from the case rows: the increase over the pure fluid at each rate (by Eq 7 + contacts and by
    the motor's torque, standard errors combined; a case that is not steady, or whose pure fluid is not,
    has ``steady`` False) and the first-order fit T = s γ̇ + c through each φ's steady cases."""
    steady = {(r["phi"], r["shear_rate"]): r for r in rows if r["steady"]}
    increase = []
    for r in rows:
        b = steady.get((0.0, r["shear_rate"]))
        if r["phi"] == 0.0:
            continue
        ok = r["steady"] and b is not None
        value = r["total_torque"] / b["total_torque"] - 1 if b else float("nan")
        err = (math.hypot(r["total_torque_error"] / r["total_torque"], b["total_torque_error"] / b["total_torque"])
               * (1 + value)) if b else float("nan")
        motor = r["motor_torque"] / b["motor_torque"] - 1 if b else float("nan")
        motor_err = (math.hypot(r["motor_torque_error"] / r["motor_torque"], b["motor_torque_error"] / b["motor_torque"])
                     * (1 + motor)) if b else float("nan")
        increase.append({"phi": r["phi"], "shear_rate": r["shear_rate"], "increase": value, "error": err,
                         "motor_increase": motor, "motor_error": motor_err, "steady": ok})
    fits = {f"{phi:.2f}": _fit([r for r in rows if r["phi"] == phi and r["steady"]]) for phi in params["phis"]}
    return increase, fits


def _summary(params: dict, rows: list, increase: list) -> list:
    """The summary table's rows: the increase at the top rate per φ (or "not steady")."""
    k = params["sector"]
    g_top = max(params["rates"])
    summary = []
    for inc in increase:
        if inc["shear_rate"] != g_top:
            continue
        paper = PAPER_INCREASE_AT_100.get(round(inc["phi"], 2))
        row = next(r for r in rows if r["phi"] == inc["phi"] and r["shear_rate"] == g_top)
        summary.append(dict(figure="Fig 7", quantity=f"torque increase at {g_top:g}/s, φ = {inc['phi']:.2f}",
                            paper=f"+{100 * paper:.0f} %" if paper is not None else "—",
                            primer=(f"{100 * inc['increase']:+.2f} ± {200 * inc['error']:.2f} %" if inc["steady"]
                                    else "not steady"),
                            mesh=f"{row['mesh']}, sector 2π/{k}",
                            time=f"{row['t_end']:.2f} s = {row['strain_units']:.0f} strain units",
                            status="note" if inc["steady"] else "NOT STEADY"))
    return summary


def _intercept_words(fit) -> str:
    """A fit's intercept in nN m with two standard errors, as the page says it ("not steady": no fit)."""
    if not fit:
        return "not steady (no fit)"
    if not math.isfinite(fit["intercept_error"]):
        return f"{fit['intercept'] * 1e9:.2f} (through {fit['n']} points: no error)"
    return f"{fit['intercept'] * 1e9:.2f} ± {2 * fit['intercept_error'] * 1e9:.2f}"


def _cases_page(params: dict, rows: list, increase: list, fits: dict) -> dict:
    """The page's named values of the cases and of Fig 7 (a value that is not steady is the text "not steady")."""
    k = params["sector"]
    g_top = max(params["rates"])
    ns = "not steady"
    at_top = {f"{x['phi']:.2f}": x for x in increase if x["shear_rate"] == g_top}
    return {"sector": k, "top_rate": g_top, "paper_increase": {f"{p:.2f}": v for p, v in PAPER_INCREASE_AT_100.items()},
            "increase": {p: (x["increase"] if x["steady"] else ns) for p, x in at_top.items()},
            "increase_2se": {p: (2 * x["error"] if x["steady"] else ns) for p, x in at_top.items()},
            "motor_increase": {p: (x["motor_increase"] if x["steady"] else ns) for p, x in at_top.items()},
            "motor_increase_2se": {p: (2 * x["motor_error"] if x["steady"] else ns) for p, x in at_top.items()},
            "intercept_nNm": {p: (f["intercept"] * 1e9 if f else ns) for p, f in fits.items()},
            "intercept_2se_nNm": {p: (2 * f["intercept_error"] * 1e9 if f else ns) for p, f in fits.items()},
            "intercept_words": {p: _intercept_words(f) for p, f in fits.items()},
            "n_disk": {f"{r['phi']:.2f}": r["n_particles"] * k for r in rows},
            "steady_cases": sum(r["steady"] for r in rows), "cases": len(rows),
            "within_relaxation": sum("within_relaxation" in r for r in rows),
            "contact_share": CONTACT_SHARE, "contact_relaxation_strain": CONTACT_RELAXATION_STRAIN,
            "declared_cases": sum(r["declared_steady"] for r in rows),
            "moved_cases": sum(r["declared_steady"] and not r["steady"] and "within_relaxation" not in r for r in rows),
            "refused_verdicts": sum(len(r.get("refused_verdicts", ())) for r in rows),
            "verdict_worst_se": max((r["verdict"]["moved_by_standard_errors"] for r in rows if "verdict" in r),
                                    default="no case declared steady"),
            "shortest_s": min(r["t_end"] for r in rows), "longest_s": max(r["t_end"] for r in rows),
            "least_strain": min(r["strain_units"] for r in rows), "max_overlap": max(r["max_overlap"] for r in rows)}


def compute(params: dict, seed: int = 0, out=None) -> dict:
    """Fig 7 (every φ × rate to a steady torque), Fig 8 (views and profiles to the last time, per seed)
    and, with ``checks``, the stiffness, DEM-step and verdict checks on the densest, fastest case. A DEM
    run that stops leaves its checkpoint in ``out`` (the lesson's folder; None: the working folder)."""
    failures = None if out is None else str(Path(out).resolve())
    k, t_end = params["sector"], params["t_end"]
    base = dict(sector=k, t_end=t_end, seed=seed)
    cases = [base | dict(phi=phi, shear_rate=g) for phi in params["phis"] for g in params["rates"]]
    f8 = params["fig8"]
    views = [base | dict(phi=f8["phi"], shear_rate=f8["rate"], seed=s, t_end=max(f8["times"])) for s in f8["seeds"]]
    top = dict(phi=max(params["phis"]), shear_rate=max(params["rates"]))
    ref = SuspensionCase(**(base | top))
    checks = {}
    study = params.get("sector_study")
    with _pool(params["workers"]) as pool:
        # every k over the same window, the second half of t_end (each stopping at its own first verdict
        # compared a full disk at 0.07 s with sectors at 0.7 s, and the torque still relaxes then)
        sector_jobs = ({kk: pool.submit(_run_window, study["case"] | dict(sector=kk, seed=seed), failures)
                        for kk in study["sectors"]}
                       if study else {})
        # every verdict tested: a case declared steady runs on to twice its time (refused: it searches on)
        jobs = [pool.submit(_run_case, c, True, failures) for c in cases]
        view_jobs = [pool.submit(_run_views, v, f8["times"], failures) for v in views]
        for name in params["checks"]:
            # verified as the cases are
            checks[name] = pool.submit(_run_case, base | top | CHECKS[name](ref), True, failures)
        rows = [j.result() for j in jobs]
        view_runs = [j.result() for j in view_jobs]
        checks = {name: j.result() for name, j in checks.items()}
        sector_rows = {kk: j.result() for kk, j in sector_jobs.items()}

    for r in rows + list(checks.values()):
        refuse_within_relaxation(r)
    increase, fits = fig7(params, rows)
    check_rows = []
    ref_row = next((r for r in rows if r["phi"] == top["phi"] and r["shear_rate"] == top["shear_rate"]), None)
    for name, r in checks.items():
        err = math.hypot(r["total_torque_error"], ref_row["total_torque_error"])
        check_rows.append({"check": name, "total_torque": r["total_torque"], "reference": ref_row["total_torque"],
                           "moved_by_standard_errors": abs(r["total_torque"] - ref_row["total_torque"]) / err,
                           "steady": r["steady"] and ref_row["steady"], "max_overlap": r["max_overlap"],
                           "reference_max_overlap": ref_row["max_overlap"]})
    if params["checks"] and ref_row is not None and "verdict" in ref_row:
        v = ref_row["verdict"]
        check_rows.append({"check": VERDICT_CHECK, "total_torque": v["mean_continued"],
                           "reference": v["mean_then"], "moved_by_standard_errors": v["moved_by_standard_errors"],
                           "steady": True, "max_overlap": ref_row["max_overlap"],
                           "reference_max_overlap": ref_row["max_overlap"]})

    sectors = []
    full = sector_rows.get(1)
    for kk, r in sector_rows.items():
        err = math.hypot(r["total_torque_error"], full["total_torque_error"]) if full else float("nan")
        sectors.append({"sector": kk, "n_particles": r["n_particles"], "total_torque": r["total_torque"],
                        "total_torque_error": r["total_torque_error"], "contact_torque": r["contact_torque"],
                        "contact_torque_error": r["contact_torque_error"], "steady": r["steady"], "t_end": r["t_end"],
                        "wall_seconds": r["wall_seconds"],
                        "moved_by_standard_errors": (abs(r["total_torque"] - full["total_torque"]) / err
                                                     if full and kk != 1 else 0.0)})

    case8 = SuspensionCase(**views[0])
    times = sorted(f8["times"])
    fd = {}
    prof = {f"{t:g}": [profiles(v["positions"][f"{t:g}"], case8) for v in view_runs] for t in times}
    layers = {}
    for t in times:
        ps = prof[f"{t:g}"]
        for key in ("below", "above"):
            vals = np.array([p[key] for p in ps], float)
            layers.setdefault(key, []).append({"time": t, "mean": float(vals.mean()),
                                               "error": float(vals.std(ddof=1) / math.sqrt(len(vals))) if len(vals) > 1 else float("nan")})
        fd[f"n_z_{t:g}"] = np.array([p["n_z"] for p in ps])
        fd[f"n_r_{t:g}"] = np.array([p["n_r"] for p in ps])
        fd[f"positions_{t:g}"] = view_runs[0]["positions"][f"{t:g}"]
    fd["z"], fd["r"] = prof[f"{times[0]:g}"][0]["z"], prof[f"{times[0]:g}"][0]["r"]
    for i, v in enumerate(view_runs):
        fd[f"views_time_{i}"], fd[f"views_torque_{i}"] = v["time"], v["total_torque"]

    summary = _summary(params, rows, increase)
    # named values for the page (a value that is not steady is the text "not steady")
    page = _cases_page(params, rows, increase, fits) | {
            "fig8_first": times[0], "fig8_last": times[-1],
            "above_first": layers["above"][0]["mean"], "above_last": layers["above"][-1]["mean"],
            "below_first": layers["below"][0]["mean"], "below_last": layers["below"][-1]["mean"]}
    if sectors:
        page["sector_worst_se"] = max(x["moved_by_standard_errors"] for x in sectors)
        page["sector_all_steady"] = "all steady" if all(x["steady"] for x in sectors) else "NOT all steady"
    return {"parameters": params, "cases": rows, "increase": increase, "fits": fits, "checks": check_rows, "page": page,
            "sectors": sectors,
            "layers": layers, "fig8_case": views[0], "single_phase_eq8": {
                f"{g:g}": float(analytic.torque_newtonian(g * ref.gap / ref.plate_radius, ref.viscosity,
                                                         ref.plate_radius, ref.gap)) for g in params["rates"]},
            "paper_increase_at_100": PAPER_INCREASE_AT_100, "summary": summary, "figure_data": fd}


VERDICT_CHECK = "continued to twice its time"
"""The check row of the reference case's own verdict test."""


def reanalyse(results: dict) -> dict:
    """A finished run's ``results`` (its results.json) analysed again by this code's rules, no case run:
    the refusal within the contacts' relaxation applied to its case rows, then Fig 7, the summary and the
    page's case values made anew, and a check against a reference case that is no longer steady made not
    steady. The Fig 8 values and the sector study are kept as they were. Returns ``results``, changed."""
    params, rows = results["parameters"], results["cases"]
    for r in rows:
        refuse_within_relaxation(r)
    increase, fits = fig7(params, rows)
    top = (max(params["phis"]), max(params["rates"]))
    ref_row = next((r for r in rows if (r["phi"], r["shear_rate"]) == top), None)
    for c in results["checks"]:
        if c["check"] != VERDICT_CHECK:
            c["steady"] = bool(c["steady"] and ref_row is not None and ref_row["steady"])
    results.update(increase=increase, fits=fits, summary=_summary(params, rows, increase))
    results["page"].update(_cases_page(params, rows, increase, fits))
    return results


def plot_fig7(results: dict, out) -> None:
    """Fig 7: the torque against the rate per φ with the fits (grey: not steady), and the increase."""
    rows, params = results["cases"], results["parameters"]
    fig, (ax, rel) = figure(2, 1, figsize=(6.4, 7.4), sharex=True, gridspec_kw={"height_ratios": [2, 1.2]})
    for i, phi in enumerate(params["phis"]):
        sel = [r for r in rows if r["phi"] == phi]
        for r in sel:
            ok = r["steady"]
            ax.errorbar(r["shear_rate"], r["total_torque"] * 1e6, yerr=2 * r["total_torque_error"] * 1e6,
                        fmt="os^"[i], color=f"C{i}" if ok else "0.6", mfc="none")
        ax.plot([], [], "os^"[i], color=f"C{i}", mfc="none", label=f"φ = {phi:.0%}")
        fit = results["fits"][f"{phi:.2f}"]
        if fit:
            gl = np.linspace(0, max(params["rates"]), 50)
            ax.plot(gl, (fit["slope"] * gl + fit["intercept"]) * 1e6, "-", color=f"C{i}", lw=0.8)
    if any(not r["steady"] for r in rows):
        ax.plot([], [], "o", color="0.6", mfc="none", label="not steady (no result)")
    ax.set(ylabel="torque on the top plate [µN m]",
           title="Coupled CFD-DEM torque (Fig 7): Eq 7 + contacts, ±2 SE")
    ax.legend(fontsize=8)
    for i, phi in enumerate(params["phis"]):
        inc = [x for x in results["increase"] if x["phi"] == phi and x["steady"]]
        if inc:
            rel.errorbar([x["shear_rate"] for x in inc], [100 * x["increase"] for x in inc],
                         yerr=[200 * x["error"] for x in inc], fmt="os^"[i] + "-", color=f"C{i}", mfc="none",
                         label=f"φ = {phi:.0%}: primer")
        paper = PAPER_INCREASE_AT_100.get(round(phi, 2))
        if paper is not None:
            rel.plot([100.0], [paper * 100], "*", ms=12, color=f"C{i}", label=f"φ = {phi:.0%}: paper at 100/s")
    rel.axhline(0, color="0.5", lw=0.6)
    rel.set(xlabel="$\\dot\\gamma_R$ [1/s]", ylabel="increase over φ = 0 [%]")
    rel.legend(fontsize=8)
    save(fig, out, "fig7_torque.png")


def plot(results: dict, out) -> None:
    plot_fig7(results, out)
    params, fd = results["parameters"], results["figure_data"]

    # Fig 8: the wedge seen from below and above at each time (seed 0), and what pictures cannot show
    case = SuspensionCase(**results["fig8_case"])
    times = sorted(float(t) for t in params["fig8"]["times"])
    a, H = case.particle_radius, case.gap
    fig, axes = figure(2, len(times), figsize=(2.8 * len(times), 5.6), squeeze=False)
    for j, t in enumerate(times):
        p = fd[f"positions_{t:g}"]
        for i, (name, sel) in enumerate((("from below", p[:, 2] < LAYER * a), ("from above", p[:, 2] > H - LAYER * a))):
            ax = axes[i, j]
            ax.scatter(p[sel, 0] * 1e3, p[sel, 1] * 1e3, s=1.0, c="k")
            th = np.linspace(0, 2 * np.pi / case.sector, 50)
            R = case.plate_radius * 1e3
            ax.plot(np.r_[0, R * np.cos(th), 0], np.r_[0, R * np.sin(th), 0], color="0.5", lw=0.8)
            ax.set_aspect("equal")
            ax.grid(False)
            ax.set_title(f"{name}, t = {t:g} s: {sel.sum() * case.sector} per disk", fontsize=8)
            ax.set_xticks([]), ax.set_yticks([])
    fig.suptitle(f"φ = {case.phi:.0%}, {case.shear_rate:g}/s: the wedge 2π/{case.sector} of the run (seed {case.seed})",
                 fontsize=9)
    save(fig, out, "fig8_particles.png")

    fig, (az, ar, al) = figure(1, 3, figsize=(14, 3.8), gridspec_kw={"wspace": 0.3})
    cmap = __import__("matplotlib").colormaps["viridis"]
    for j, t in enumerate(times):
        c = cmap(j / max(len(times) - 1, 1))
        for ax, key, x, scale in ((az, "n_z", fd["z"], 1e3 / 1.0), (ar, "n_r", fd["r"], 1e3)):
            v = fd[f"{key}_{t:g}"]
            err = v.std(axis=0, ddof=1) / math.sqrt(len(v)) if len(v) > 1 else None
            ax.errorbar(x * scale, v.mean(axis=0), yerr=err, color=c, marker=".", label=f"t = {t:g} s")
    az.set(xlabel="z [mm]", ylabel="n(z) / mean", title="(a) across the gap (layering at the plates)")
    ar.set(xlabel="r [mm]", ylabel="n(r) / mean", title="(b) along the radius")
    az.legend(fontsize=8)
    for key, m in (("below", "o"), ("above", "s")):
        L = results["layers"][key]
        al.errorbar([x["time"] for x in L], [x["mean"] for x in L], yerr=[x["error"] for x in L], fmt=m + "-",
                    mfc="none", label=f"seen from {key}")
    al.set(xlabel="t [s]", ylabel="particles per disk", title=f"(c) within {LAYER:g} a of a plate, "
                                                              f"{len(params['fig8']['seeds'])} seed(s)")
    al.legend(fontsize=8)
    save(fig, out, "fig8_profiles.png")


    if results.get("sectors"):
        fig, (ax, bx) = figure(1, 2, figsize=(10, 3.8), gridspec_kw={"wspace": 0.3})
        xs = results["sectors"]
        full = next(x for x in xs if x["sector"] == 1)
        for a_, key, scale in ((ax, "total_torque", 1e9), (bx, "contact_torque", 1e9)):
            a_.axhspan((full[key] - 2 * full[key + "_error"]) * scale, (full[key] + 2 * full[key + "_error"]) * scale,
                       color="C0", alpha=0.15, label="full disk ± 2 SE")
            a_.errorbar([x["sector"] for x in xs], [x[key] * scale for x in xs],
                        yerr=[2 * x[key + "_error"] * scale for x in xs], fmt="o", color="C0", mfc="none",
                        label="wedge 2π/k, × k")
            a_.set_xscale("log", base=2)
            a_.set_xticks([x["sector"] for x in xs], [str(x["sector"]) for x in xs])
            a_.set(xlabel="k")
        verdict = "steady" if all(x["steady"] for x in xs) else "not all steady"
        ax.set(ylabel="total torque [nN m]", title=f"(a) plate torque over one window, ± 2 SE\n({verdict})")
        bx.set(ylabel="contact torque [nN m]", title="(b) its particle–plate contact part")
        ax.legend(fontsize=8)
        c = results["parameters"]["sector_study"]["case"]
        fig.suptitle(f"sector vs full disk: φ = {c['phi']:.0%}, R = {c['plate_radius'] * 1e3:g} mm, "
                     f"{c['shear_rate']:g}/s, η = {c['viscosity'] * 1e3:g} mPa s", fontsize=9)
        save(fig, out, "lesson8_sector.png")


def report(results: dict) -> None:
    print_table("Lesson 8: coupled torque (Fig 7 table)",
                ["φ", "γ̇_R", "fluid T [N m]", "contact T [N m]", "total [N m]", "± (SE)", "steady", "t [s]",
                 "γ̇t", "at 2t: moved / SE", "refused", "max overlap/d", "wall s"],
                [[r["phi"], r["shear_rate"], r["fluid_torque"], r["contact_torque"], r["total_torque"],
                  r["total_torque_error"], "yes" if r["steady"] else "NOT STEADY", r["t_end"], r["strain_units"],
                  r["verdict"]["moved_by_standard_errors"] if "verdict" in r else "—",
                  len(r.get("refused_verdicts", ())), r["max_overlap"], r["wall_seconds"]] for r in results["cases"]])
    print_table("Increase over φ = 0 (Eq 7 + contacts; the motor's torque)",
                ["φ", "γ̇_R", "increase", "± (SE)", "motor's", "± (SE)", "steady"],
                [[x["phi"], x["shear_rate"], f"{100 * x['increase']:+.2f} %", f"{100 * x['error']:.2f} %",
                  f"{100 * x['motor_increase']:+.2f} %", f"{100 * x['motor_error']:.2f} %",
                  "yes" if x["steady"] else "NOT STEADY"] for x in results["increase"]])
    print_table("First-order fits of the steady torques", ["φ", "slope [N m s]", "intercept [N m]", "± (SE)", "points"],
                [[k, f["slope"], f["intercept"], f["intercept_error"], f["n"]] for k, f in results["fits"].items() if f])
    if results.get("sectors"):
        print_table("The sector against the full disk (small plate)", ["k", "N", "total T [N m]", "± (SE)", "steady",
                                                                      "moved / SE", "wall s"],
                    [[x["sector"], x["n_particles"], x["total_torque"], x["total_torque_error"],
                      "yes" if x["steady"] else "NOT STEADY", x["moved_by_standard_errors"], x["wall_seconds"]]
                     for x in results["sectors"]])
    if results["checks"]:
        print_table("Checks on the densest, fastest case", ["check", "total T [N m]", "reference", "moved / SE", "max overlap/d"],
                    [[c["check"], c["total_torque"], c["reference"], c["moved_by_standard_errors"], c["max_overlap"]]
                     for c in results["checks"]])


def run(argv=None) -> dict:
    return lesson_main(sys.modules[__name__], argv)


if __name__ == "__main__":
    run()
