"""The coupled rheometer's long-time state at φ = 0.30: lesson 8's steady verdicts tested by far longer runs.

``python -m verification.coupled_long_run [--out DIR] [--workers 2] [--site] [--cached-only | --only NAME ...]``

Lesson 8 declares a case steady once its torque passes the rule (least run length, then a plateau test on
the second half) and the verdict survives a run to twice its time. That test can only see relaxations
shorter than the run. This study runs lesson 8's default case at φ = 0.30 (the scaled stiffness, frictional
plates, held drag) far longer, on a rotationally periodic sector of 2π/:data:`SECTOR` (checked against lesson
8's own 2π/8 over the first :data:`CHECK_STRAIN` strain units), and measures three things:

* **the torque's history** in blocks of :data:`BLOCK_STRAIN` rim strain units, split into the fluid's part
  (Eq 7) and the particle–plate contacts', against the pure fluid's torque at the same rate;
* **the rule on the long run**: lesson 8's plateau test on its second half (a verdict made once, the drift
  allowed as a verdict's test allows it), and how far lesson 8's committed full-run value of the same case
  lies from it, in combined standard errors;
* **the particles' structure**: the counts within 1.5 radii of a plate (the layering) and ⟨r²⟩/R² (1/2 for
  particles spread evenly over the disk; it falls when they migrate toward the axis), with its trend per
  strain unit after the first :data:`TREND_FROM_STRAIN`. Two more runs say what drives each: the same case at
  half the rate (a migration driven by inertia, forces ∝ Ω², is half as fast per strain unit; a viscous
  shear-induced one the same) and with frictionless plates (``wall_friction = 0``: no contact torque from
  plate friction).

Results go to ``DIR/long_run.json`` (one ``runs/NAME.npz`` per run: an interrupted study continues where it
stopped; ``runs/NAME-final.npz`` is the run's last state, for :meth:`CoupledRheometer.restart`) and the figure
``long_run.png``; ``--site`` also writes the site's page
``lessons/verification-long-run.md`` and its figure from them.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

import numpy as np

from primer.coupling.rheometer import VERDICT_STANDARD_ERRORS

from .coupled_common import block_means, publish

ROOT = Path(__file__).resolve().parents[1]
SITE_PAGE = ROOT / "lessons" / "verification-long-run.md"
SITE_IMAGE = ROOT / "lessons" / "img" / "verification" / "long_run.png"
SITE_RESULTS = ROOT / "lessons" / "full-runs" / "long-run" / "results.json"
"""The page's numbers (``long_run.json``), committed with it by ``--site``: the runs stay in ``--out``, on one
machine."""
LESSON8_FULL = ROOT / "lessons" / "full-runs" / "lesson8" / "results.json"
SECTOR = 16
"""The study's wedge 2π/k (lesson 8 runs 2π/8): half the particles, the same torque per unit angle."""
CHECK_STRAIN = 250.0
"""Rim strain units over which lesson 8's own sector is run beside the study's, as the check of :data:`SECTOR`."""
BLOCK_STRAIN = 25.0
"""Rim strain units per block of the torque history."""
TREND_FROM_STRAIN = 50.0
"""⟨r²⟩/R²'s trend is fitted from this strain on (the layers form in the first few tens)."""
SNAPSHOT_INTERVAL = 0.05
"""Simulated seconds between structure snapshots (layer counts)."""
PHI = 0.30
RUNS = {
    # name: (case fields beyond phi and the sector, rim strain units to run)
    "default": (dict(shear_rate=100.0), 1000.0),
    "half_rate": (dict(shear_rate=50.0), 300.0),
    "smooth_plates": (dict(shear_rate=100.0, wall_friction=0.0), 400.0),
    "lesson_sector": (dict(shear_rate=100.0, sector=8), CHECK_STRAIN),
    "fluid": (dict(shear_rate=100.0, phi=0.0), 50.0),
    "fluid_half_rate": (dict(shear_rate=50.0, phi=0.0), 50.0),
}
"""The runs of the study: the default, at half the rate, with frictionless plates, on lesson 8's own sector,
and the pure fluid at both rates (the reference torques)."""
RESTARTS = {
    # name: (the run whose last state it starts from, case fields changed (None: that run continued),
    #        rim strain units: the continued run's total, a restart's own)
    "half_rate_long": ("half_rate", None, 800.0),
    "half_rate_longer": ("half_rate_long", None, 1600.0),
    "default_long": ("default", None, 2000.0),
    "default_longer": ("default_long", None, 4000.0),
    "relaxed": ("default", {}, 125.0),
    "relaxed_half_rate": ("default", dict(shear_rate=50.0), 125.0),
    "relaxed_stiff10": ("default", dict(youngs_modulus=1e6), 125.0),
    "relaxed_stiff100": ("default", dict(youngs_modulus=1e7), 125.0),
    "relaxed_stiff1000": ("default", dict(youngs_modulus=1e8), 125.0),
    "relaxed_dt2": ("default", dict(steps_per_contact=25.0), 125.0),
}
"""Runs from the last state of a run of :data:`RUNS`: ``half_rate`` continued (bit-identical restarts) to 800
and then 1600 strain units and ``default`` to 2000 and 4000 (does the torque settle at all, and does a verdict
on the continued run hold when it runs to twice its time?), and restarts from the default's packing after 1000 strain units (its particles and contact
histories; the fluid starts anew, and the first half of each restart is left out of its summary) at the same
rate, at half the rate, with E × 10, × 100 and × 1000, and with twice the DEM step (25 steps per contact time
instead of 50) — is a relaxed packing a start that skips the transient, at two rates, and do the stiffness
and the DEM step move the torque of the long-time state?"""


def case_fields(name: str) -> dict:
    if name in RESTARTS:
        base, changes, strain = RESTARTS[name]
        fields = case_fields(base) | (changes or {})
        return fields | dict(t_end=strain / fields["shear_rate"])
    extra, strain = RUNS[name]
    fields = dict(phi=PHI, sector=SECTOR) | extra
    return fields | dict(t_end=strain / fields["shear_rate"])


def _start(folder, name, case):
    """The rheometer a run of the study starts from: a new one, or for :data:`RESTARTS` the last state of
    its base run (``runs/BASE-final.npz``) continued or its particles restarted in ``case``."""
    from primer import dem
    from primer.coupling.rheometer import CoupledRheometer
    if name not in RESTARTS:
        return CoupledRheometer(case)
    base, changes, _ = RESTARTS[name]
    final = _cache_path(folder, base).with_name(f"{base}-final.npz")
    if not final.exists():
        raise FileNotFoundError(f"{name} starts from the last state of {base!r}, {final}: run {base!r} first")
    if changes is None:
        sim = CoupledRheometer.restart(final)
        sim.case = case                       # the same case, a later t_end
        return sim
    return CoupledRheometer(case, state=dem.State.load(final.with_suffix(".dem.npz")))


def _cache_path(folder, name) -> Path:
    return Path(folder) / "runs" / f"{name}.npz"


def run_one(job) -> dict:
    """One run of the study, ``job`` = (folder, name) or (folder, name, DEM threads): the torque and ⟨r²⟩ of
    every coupling step, the layer counts every :data:`SNAPSHOT_INTERVAL`, and the run's summary by lesson 8's
    rule applied once to its second half. Cached in the folder (``runs/NAME.npz``, summary inside)."""
    folder, name, *threads = job
    path = _cache_path(folder, name)
    if path.exists():
        return load(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    from primer.coupling.case import SuspensionCase
    from primer.coupling.rheometer import run_to_steady_state
    from primer.lesson8 import profiles
    from primer.trackers import Tracker

    # the DEM's thread count changes no result (tests/test_dem_threads.py), only the wall time
    case = SuspensionCase(**case_fields(name), dem_threads=threads[0] if threads else 1)

    class Layers(Tracker):
        """The counts seen from below / above (lesson 8's :func:`~primer.lesson8.profiles`) every
        :data:`SNAPSHOT_INTERVAL`."""

        def __init__(self, t0=0.0):
            self.t, self.below, self.above, self.next = [], [], [], t0 + SNAPSHOT_INTERVAL

        def handle(self, t, s):
            if t >= self.next - 1e-12 and s.n:
                seen = profiles(s.state.pos, case)
                self.t.append(t), self.below.append(seen["below"]), self.above.append(seen["above"])
                self.next += SNAPSHOT_INTERVAL

    sim = _start(folder, name, case)
    layers = Layers(sim.time)
    # the whole run, the rule tested once on its second half
    summary, _, sim = run_to_steady_state(case, stop_when_steady=False, trackers=(layers,), sim=sim,
                                          failure_dir=path.parent.resolve(), failure_name=f"{name}-dem-failure")
    h = sim.torque_history()
    radial = np.array([r.radial_moment for r in sim.records])
    layer_t, below, above = np.array(layers.t), np.array(layers.below), np.array(layers.above)
    if name in RESTARTS and RESTARTS[name][1] is None:
        # a continued run: its history holds the base run's records; the layer counts of the base run first
        b = load(_cache_path(folder, RESTARTS[name][0]))
        layer_t, below, above = (np.r_[b["layer_time"], layer_t], np.r_[b["below"], below],
                                 np.r_[b["above"], above])
    if sim.n:
        # the state at the end: a relaxed packing to start other runs from (CoupledRheometer.restart)
        sim.save(path.with_name(f"{name}-final.npz"))
    tmp = path.with_name(path.stem + ".tmp.npz")
    np.savez(tmp, time=h["time"], total=h["total_torque"], contact=h["contact_torque"], fluid=h["fluid_torque"],
             radial=radial, layer_time=layer_t, below=below, above=above,
             summary=json.dumps(_plain(summary)), case=json.dumps(case_fields(name)))
    tmp.replace(path)
    return load(path)


def _plain(d: dict) -> dict:
    out = {}
    for k, v in d.items():
        if isinstance(v, (np.floating, np.integer, np.bool_)):
            v = v.item()
        if isinstance(v, float) and not math.isfinite(v):
            v = None
        if isinstance(v, (dict, list)):
            v = json.loads(json.dumps(v, default=float))
        out[k] = v
    return out


def load(path) -> dict:
    with np.load(path, allow_pickle=False) as z:
        run = {k: z[k].copy() for k in z.files if k not in ("summary", "case")}
        run["summary"], run["case"] = json.loads(str(z["summary"])), json.loads(str(z["case"]))
    return run


def blocks(run: dict, reference_torque: float) -> dict:
    """The torque history in blocks of :data:`BLOCK_STRAIN` rim strain units: block centre [strain units],
    the increase T/T0 - 1 of the total and the contacts' part C/T0 [-]."""
    centres, total, contact = block_means(run["time"] * run["case"]["shear_rate"], BLOCK_STRAIN, run["total"],
                                          run["contact"])
    return {"strain": centres, "increase": [t / reference_torque - 1 for t in total],
            "contact": [c / reference_torque for c in contact]}


def rule(run: dict) -> tuple:
    """Lesson 8's rule applied once to the run's whole stored history (``SteadyState.judge_once``, as
    ``run_to_steady_state`` with ``stop_when_steady=False`` applies it): (steady, drift in combined standard
    errors). Read from the series, not the stored summary: continued runs cached before the rule read their
    whole history carry a summary judged on the continuation alone."""
    from primer.coupling.case import SuspensionCase
    from primer.coupling.rheometer import steady_min_time
    from primer.trackers import SteadyState
    st = SteadyState(lambda t, s: 0.0, min_time=steady_min_time(SuspensionCase(**run["case"])))
    st.extend(run["time"], run["total"])
    return st.judge_once(VERDICT_STANDARD_ERRORS), st.drift


def radial_trend(run: dict, upto: float = math.inf) -> float:
    """⟨r²⟩/R²'s least-squares slope per rim strain unit from :data:`TREND_FROM_STRAIN` on (to ``upto``)."""
    strain = run["time"] * run["case"]["shear_rate"]
    sel = (strain >= TREND_FROM_STRAIN) & (strain <= upto)
    return float(np.polyfit(strain[sel], run["radial"][sel], 1)[0]) if sel.sum() > 2 else float("nan")


def _lesson8_case(phi: float, rate: float):
    if not LESSON8_FULL.exists():
        return None
    full = json.loads(LESSON8_FULL.read_text())
    return next((c for c in full["cases"] if c["phi"] == phi and c["shear_rate"] == rate), None)


def _apart(a: dict, b: dict, key: str = "increase") -> float:
    """|a - b| of ``key`` in combined standard errors."""
    return abs(a[key] - b[key]) / math.hypot(a[key + "_error"], b[key + "_error"])


def continuations(name: str) -> list:
    """The runs of :data:`RESTARTS` that continue ``name`` (bit-identical restarts of its last state), each
    continuing the one before: ``half_rate`` → ``half_rate_long`` → ``half_rate_longer``."""
    chain = []
    while True:
        nxt = next((n for n, (base, changes, _) in RESTARTS.items() if base == name and changes is None), None)
        if nxt is None:
            return chain
        chain.append(nxt)
        name = nxt


def _run_of(runs: dict, name: str) -> dict:
    """The run of ``name``: its longest continuation that has run (whose history holds the whole run)."""
    return next((runs[n] for n in reversed(continuations(name)) if n in runs), runs[name])


def analyse(runs: dict) -> dict:
    refs = {runs[n]["case"]["shear_rate"]: runs[n]["summary"]["total_torque"] for n in ("fluid", "fluid_half_rate")}
    rows = {}
    for name in ("default", "half_rate", "smooth_plates", "lesson_sector"):
        run = _run_of(runs, name)
        s, rate = run["summary"], run["case"]["shear_rate"]
        T0 = refs[rate]
        steady, drift = rule(run)
        row = {"shear_rate": rate, "sector": run["case"]["sector"], "wall_friction": run["case"].get("wall_friction"),
               "n_particles": s["n_particles"], "strain_units": s["strain_units"], "t_end": s["t_end"],
               "steady": steady, "drift_standard_errors": drift,
               "increase": s["total_torque"] / T0 - 1, "increase_error": s["total_torque_error"] / T0,
               "contact": s["contact_torque"] / T0, "contact_error": s["contact_torque_error"] / T0,
               "blocks": blocks(run, T0), "radial_start": float(run["radial"][0]), "radial_end": float(run["radial"][-1]),
               "radial_trend_per_strain": radial_trend(run),
               "layers_end": float(0.5 * (run["below"][-1] + run["above"][-1])) if run["below"].size else None,
               "wall_seconds": s["wall_seconds"]}
        peak = int(np.argmax(row["blocks"]["increase"]))
        row["peak_increase"], row["peak_strain"] = row["blocks"]["increase"][peak], row["blocks"]["strain"][peak]
        lesson = _lesson8_case(PHI, rate) if name == "default" or name == "half_rate" else None
        if lesson is not None:
            inc = lesson["total_torque"] / T0 - 1
            err = lesson["total_torque_error"] / T0
            # what the full run's verdict test said: a verdict that held and was refused afterwards within the
            # contacts' relaxation (lesson8.reanalyse, because of this study) was declared steady
            row["lesson8"] = {"steady": bool(lesson["steady"] or lesson.get("within_relaxation")), "strain_units": lesson["strain_units"], "increase": inc,
                              "increase_error": err,
                              "from_long_run_standard_errors": _apart({"increase": inc, "increase_error": err}, row)}
        rows[name] = row
    d, k = rows["default"], rows["lesson_sector"]
    # one block's scatter about the slow trend: successive blocks of the default differ by √2 of it
    step = np.diff(d["blocks"]["increase"])
    # the sector check: the two wedges over the same strain, block by block
    n = min(len(k["blocks"]["increase"]), len(d["blocks"]["increase"]))
    diff = np.array(k["blocks"]["increase"][:n]) - np.array(d["blocks"]["increase"][:n])
    upto = {name: min(rows[name]["strain_units"], d["strain_units"]) for name in ("half_rate", "smooth_plates")}
    return {"rows": rows, "restarts": _restarts(runs, rows, refs), "reference_torque": refs, "sector": SECTOR,
            "verdicts": {name: verdict_tests(runs, name, refs) for name in ("default", "half_rate")},
            "block_strain": BLOCK_STRAIN,
            "trend_from_strain": TREND_FROM_STRAIN,
            "sector_check": {"blocks": n, "mean_difference": float(diff.mean()) if n else None,
                             "rms_difference": float(np.sqrt((diff**2).mean())) if n else None,
                             "block_scatter": float(step.std(ddof=1) / math.sqrt(2)) if step.size > 1 else None},
            "trend_ratio_half_rate": _trend_ratio(runs, "half_rate", upto["half_rate"]),
            "trend_ratio_smooth": _trend_ratio(runs, "smooth_plates", upto["smooth_plates"]), "trend_upto": upto}


def _trend_ratio(runs: dict, name: str, upto: float) -> float:
    """⟨r²⟩/R²'s trend in run ``name`` over the default's, both fitted over the same strain range (from
    :data:`TREND_FROM_STRAIN` to ``upto``, the shorter run's end: the migration slows as it goes)."""
    return radial_trend(_run_of(runs, name), upto) / radial_trend(_run_of(runs, "default"), upto)


def verdict_tests(runs: dict, name: str, refs: dict) -> list:
    """Each run of ``name``'s chain (the run and its :func:`continuations` that have run) that is steady by
    :func:`rule`, tested as lesson 8 tests a verdict: the next run of the chain, if it ran to at least twice
    the strain, must not have moved the second half's mean by more than :data:`VERDICT_STANDARD_ERRORS`
    combined standard errors. One dict per steady run: its strain, increase and error [-] over the pure
    fluid, and (if continued far enough) the continuation's strain, increase, the distance in combined
    standard errors and ``held``."""
    chain = [runs[n] for n in [name] + continuations(name) if n in runs]
    out = []
    for k, run in enumerate(chain):
        if not rule(run)[0]:
            continue
        T0 = refs[run["case"]["shear_rate"]]
        s = run["summary"]
        v = {"strain_units": s["strain_units"], "increase": s["total_torque"] / T0 - 1,
             "increase_error": s["total_torque_error"] / T0,
             "radial_trend_second_half": s.get("radial_moment_trend_per_strain")}
        later = next((c for c in chain[k + 1:] if c["summary"]["strain_units"] >= 2 * s["strain_units"] - 1e-6), None)
        if later is not None:
            c = later["summary"]
            w = {"increase": c["total_torque"] / T0 - 1, "increase_error": c["total_torque_error"] / T0}
            v |= {"continued_to": c["strain_units"], "increase_continued": w["increase"],
                  "increase_error_continued": w["increase_error"], "moved_by_standard_errors": _apart(v, w)}
            v["held"] = bool(v["moved_by_standard_errors"] <= VERDICT_STANDARD_ERRORS)
        out.append(v)
    return out


RESTART_AGAINST = {"relaxed": "default", "relaxed_half_rate": "half_rate", "relaxed_stiff10": "relaxed",
                   "relaxed_stiff100": "relaxed", "relaxed_stiff1000": "relaxed", "relaxed_dt2": "relaxed"}
"""What each restart is compared with: the long run from scratch at its rate (second half against second
half), or the restart at the default stiffness (the same start, the same window)."""


def _restarts(runs: dict, rows: dict, refs: dict) -> dict:
    """Each restart of :data:`RESTART_AGAINST` that has run: its second half's increase and contacts' part
    over the pure fluid at its rate, its blocks (strain counted from the restart), the largest overlap, and
    how far it lies from what it is compared with, in combined standard errors."""
    from primer.coupling.case import SuspensionCase
    default = SuspensionCase()
    out = {}
    for name, against in RESTART_AGAINST.items():
        if name not in runs:
            continue
        run = runs[name]
        s, rate = run["summary"], run["case"]["shear_rate"]
        T0 = refs[rate]
        steady, drift = rule(run)
        r = {"shear_rate": rate, "youngs_modulus": run["case"].get("youngs_modulus", default.youngs_modulus),
             "steps_per_contact": run["case"].get("steps_per_contact", default.steps_per_contact),
             "strain_units": s["strain_units"], "steady": steady, "drift_standard_errors": drift,
             "increase": s["total_torque"] / T0 - 1, "increase_error": s["total_torque_error"] / T0,
             "contact": s["contact_torque"] / T0, "contact_error": s["contact_torque_error"] / T0,
             "max_overlap": s["max_overlap"], "blocks": blocks(run, T0), "wall_seconds": s["wall_seconds"],
             "against": against}
        r["start_strain_units"] = runs[RESTARTS[name][0]]["summary"]["strain_units"]
        ref = out.get(against) or rows.get(against)
        if ref is not None:
            r["apart_standard_errors"] = _apart(r, ref)
            r["contact_apart_standard_errors"] = _apart(r, ref, "contact")
        out[name] = r
    return out


LABELS = {"default": "default, 100/s", "half_rate": "default, 50/s", "smooth_plates": "frictionless plates, 100/s",
          "lesson_sector": "lesson 8's 2π/8, 100/s"}
COLOURS = {"default": "C1", "half_rate": "C2", "smooth_plates": "C3", "lesson_sector": "C0"}
RESTART_LABELS = {"relaxed": "restart, 100/s", "relaxed_half_rate": "restart, 50/s",
                  "relaxed_stiff10": "restart, 100/s, E × 10", "relaxed_stiff100": "restart, 100/s, E × 100",
                  "relaxed_stiff1000": "restart, 100/s, E × 1000", "relaxed_dt2": "restart, 100/s, DEM step × 2"}
RESTART_COLOURS = {"relaxed": "C1", "relaxed_half_rate": "C2", "relaxed_stiff10": "C4", "relaxed_stiff100": "C5",
                   "relaxed_stiff1000": "C6", "relaxed_dt2": "C7"}
RESTART_MARKS = {"relaxed": "o-", "relaxed_half_rate": "o-", "relaxed_stiff10": "s--", "relaxed_stiff100": "^--",
                 "relaxed_stiff1000": "v--", "relaxed_dt2": "x:"}


def plot(result: dict, runs: dict, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    restarts = result.get("restarts") or {}
    fig, axes = plt.subplots(2, 2, figsize=(12.5, 8.6)) if restarts else plt.subplots(1, 3, figsize=(15, 4.3))
    ax, bx, cx, dx = (*axes.flat,) if restarts else (*axes, None)
    for name, row in result["rows"].items():
        b, col = row["blocks"], COLOURS[name]
        ax.plot(b["strain"], 100 * np.array(b["increase"]), "o-", ms=4, color=col, label=LABELS[name])
        ax.plot(b["strain"], 100 * np.array(b["contact"]), "--", color=col, lw=1)
        run, rate = _run_of(runs, name), row["shear_rate"]
        if run["layer_time"].size:
            bx.plot(run["layer_time"] * rate, 0.5 * (run["below"] + run["above"]), color=col, label=LABELS[name])
        cx.plot(run["time"] * rate, run["radial"], color=col, label=LABELS[name])
        lesson = row.get("lesson8")
        if lesson:
            ax.errorbar(lesson["strain_units"], 100 * lesson["increase"], yerr=200 * lesson["increase_error"], fmt="s",
                        mfc="white", color=col, ms=8, capsize=3,
                        label=f"lesson 8's full run ({'declared steady' if lesson['steady'] else 'not steady'})")
    ax.axhline(0, color="0.5", lw=0.8)
    ax.set(xlabel=r"rim strain $\dot\gamma_R t$", ylabel="torque increase over the pure fluid [%]",
           title=f"φ = {PHI:.2f}, blocks of {BLOCK_STRAIN:g} strain (dashed: contacts)")
    bx.set(xlabel=r"rim strain $\dot\gamma_R t$", ylabel="centres within 1.5 a of a plate, per disk",
           title="layering at the plates (mean of the two)")
    cx.axhline(0.5, color="0.5", lw=0.8)
    cx.set(xlabel=r"rim strain $\dot\gamma_R t$", ylabel=r"$\langle r^2\rangle / R^2$  (1/2: spread evenly)",
           title="migration toward the axis")
    if dx is not None:
        for name, r in restarts.items():
            b = r["blocks"]
            dx.plot(b["strain"], 100 * np.array(b["increase"]), RESTART_MARKS[name], ms=5, color=RESTART_COLOURS[name],
                    label=RESTART_LABELS[name])
        for name in ("default", "half_rate"):
            row = result["rows"][name]
            lo, hi = (100 * (row["increase"] + k * 2 * row["increase_error"]) for k in (-1, 1))
            dx.axhspan(lo, hi, color=COLOURS[name], alpha=0.2,
                       label=f"{LABELS[name]} from scratch: second half ± 2 SE")
        half = 0.5 * max(r["strain_units"] for r in restarts.values())
        dx.axvspan(0.0, half, color="0.92", zorder=0, label="first half: left out of the summaries")
        dx.set(xlabel="rim strain since the restart", ylabel="torque increase over the pure fluid [%]",
               title=f"restarts from the default's packing at "
                     f"{next(iter(restarts.values()))['start_strain_units']:.0f} strain")
    for a in (ax, bx, cx) + ((dx,) if dx is not None else ()):
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _drift(row) -> str:
    d = row["drift_standard_errors"]
    return "" if d is None else f" (drift {d:+.1f} SE)"


def write_page(result: dict, image: str) -> str:
    rows = result["rows"]
    d, h, s = rows["default"], rows["half_rate"], rows["smooth_plates"]

    def pc(x, e=None):
        return f"{100 * x:+.2f} %" if e is None else f"{100 * x:+.2f} ± {200 * e:.2f} %"

    lines = ["# Verification: the long-time state at φ = 0.30", "",
             "Generated by `python -m verification.coupled_long_run --site` from its runs; do not edit by hand.", "",
             "Lesson 8 declares a case steady when its torque passes the rule and the verdict survives a run to twice "
             "its time. That test sees only relaxations shorter than the run. Here lesson 8's default case at "
             f"φ = {PHI:.2f} runs for up to {d['strain_units']:.0f} rim strain units ({d['t_end']:.1f} s at "
             f"{d['shear_rate']:g} s⁻¹) on a sector of 2π/{result['sector']}; values are ± 2 standard errors "
             "(batch means) of the run's second half.", "",
             f"![long run](img/verification/{image})", "",
             "| run | particles (wedge) | strain units | increase, second half | contacts' part | steady by the rule | "
             f"peak block (strain) | ⟨r²⟩/R² start → end | its trend per strain unit (from {result['trend_from_strain']:g}) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for name, r in rows.items():
        lines.append(f"| {LABELS[name]} | {r['n_particles']} | {r['strain_units']:.0f} | "
                     f"{pc(r['increase'], r['increase_error'])} | {pc(r['contact'], r['contact_error'])} | "
                     f"{'yes' if r['steady'] else '**no**'}{_drift(r)} | "
                     f"{pc(r['peak_increase'])} ({r['peak_strain']:.0f}) | {r['radial_start']:.4f} → {r['radial_end']:.4f} | "
                     f"{r['radial_trend_per_strain']:.2e} |")
    lines += ["", "**Lesson 8's verdicts against the long runs.**", "",
              "| case | lesson 8's full run: strain units | its verdict | its increase | long run's increase | apart [combined SE] |",
              "|---|---|---|---|---|---|"]
    for name in ("default", "half_rate"):
        r, l8 = rows[name], rows[name].get("lesson8")
        if l8:
            lines.append(f"| φ = {PHI:.2f}, {r['shear_rate']:g} s⁻¹ | {l8['strain_units']:.0f} | "
                         f"{'declared steady' if l8['steady'] else 'not steady'} | {pc(l8['increase'], l8['increase_error'])} | "
                         f"{pc(r['increase'], r['increase_error'])} | {l8['from_long_run_standard_errors']:.1f} |")
    held = [n for n in ("default", "half_rate") if rows[n].get("lesson8") and rows[n]["lesson8"]["steady"]
            and rows[n]["lesson8"]["from_long_run_standard_errors"] > VERDICT_STANDARD_ERRORS]
    lines += [""]
    if held:
        lines += ["**A steady verdict of lesson 8 does not hold**: " + ", ".join(
            f"at {rows[n]['shear_rate']:g} s⁻¹ the full run's value, declared steady after "
            f"{rows[n]['lesson8']['strain_units']:.0f} strain units, lies {rows[n]['lesson8']['from_long_run_standard_errors']:.0f} "
            "combined standard errors from the long run's" for n in held)
            + ". Its test (a run to twice the time) could not see a relaxation that takes hundreds of strain units.", ""]
    sc = result["sector_check"]
    fell = d["increase"] + 2 * d["increase_error"] < d["peak_increase"]
    low = int(np.argmin(d["blocks"]["increase"]))
    lines += [f"**What relaxes.** The increase peaks at {pc(d['peak_increase'])} after {d['peak_strain']:.0f} strain "
              f"units and {'falls to' if fell else 'stays at'} {pc(d['increase'], d['increase_error'])} over the second "
              "half of the run; the "
              f"contacts' part (friction of the particles on the top plate) is {pc(d['contact'], d['contact_error'])} of "
              f"it. The lowest block is {pc(d['blocks']['increase'][low])} at {d['blocks']['strain'][low]:.0f} strain units, "
              f"the last {pc(d['blocks']['increase'][-1])} at {d['blocks']['strain'][-1]:.0f}. "
              "With frictionless plates there is no contact torque and the increase is "
              f"{pc(s['increase'], s['increase_error'])}. At half the rate the same fall has brought the increase to "
              f"{pc(h['increase'], h['increase_error'])} by {h['strain_units']:.0f} strain units.", "",
              f"**What migrates.** ⟨r²⟩/R² changes by {d['radial_trend_per_strain']:+.1e} per strain unit in the default "
              f"({'toward' if d['radial_trend_per_strain'] < 0 else 'away from'} the axis). With frictionless plates it "
              "changes at "
              f"{result['trend_ratio_smooth']:.2f} × the default's rate, at half the shear rate at "
              f"{result['trend_ratio_half_rate']:.2f} × (per strain unit, each fitted beside the default over the same "
              f"strain, to {result['trend_upto']['smooth_plates']:.0f} and {result['trend_upto']['half_rate']:.0f} "
              "strain units). A migration driven by inertia — of the fluid's swirl (the radial pressure gradient "
              "ρ u_θ²/r holds a particle that moves with the fluid on its circle and pushes one that lags it inward) or "
              "of the particles' own collisions — is driven by forces ∝ Ω², so it drifts ∝ Ω per strain unit: 0.5 × at "
              "half the rate. A viscous shear-induced migration (no inertia) is the same per strain unit at both rates.",
              "",
              f"**The sector.** Over the first {sc['blocks']} blocks lesson 8's 2π/8 and the study's 2π/{result['sector']} "
              f"differ by {100 * sc['mean_difference']:+.2f} percentage points on average ({100 * sc['rms_difference']:.2f} "
              f"rms, block by block); one block of the default scatters by {100 * sc['block_scatter']:.2f} points about its "
              "trend (from the differences of successive blocks). Two wedges are two packings: the "
              "[sector verification](verification-sector.md) compares them over seeds."]
    lines += _verdict_lines(result, pc)
    lines += _restart_lines(result, pc)
    return "\n".join(lines) + "\n"


def _verdict_lines(result: dict, pc) -> list:
    """The page's words on the rule applied to the continued runs and on each such verdict's test."""
    said = []
    for name, tests in (result.get("verdicts") or {}).items():
        rate = result["rows"][name]["shear_rate"]
        for v in tests:
            words = (f"at {rate:g} s⁻¹ the run is steady by the rule after {v['strain_units']:.0f} strain units "
                     f"({pc(v['increase'], v['increase_error'])} over its second half")
            trend = v.get("radial_trend_second_half")
            words += (f", while ⟨r²⟩/R² still changes by {trend:+.1e} per strain unit there)" if trend else ")")
            if "held" in v:
                words += (f"; continued to {v['continued_to']:.0f} it reads {pc(v['increase_continued'], v['increase_error_continued'])}, "
                          f"{v['moved_by_standard_errors']:.1f} combined standard errors away: the verdict "
                          + ("**holds**" if v["held"] else "**does not hold**"))
            else:
                words += "; not yet continued to twice that: a verdict not yet tested"
            said.append(words)
    if not said:
        return ["", "**The rule on the continued runs:** no run of the study is steady by the rule (lesson 8's, "
                "applied once to the second half of the whole run)."]
    return ["", "**The rule on the continued runs** (lesson 8's, applied once to the second half of the whole run, "
            "each verdict tested by the run continued to twice its strain): " + "; ".join(said) + "."]


def _steadiness(rows: dict, rs: dict) -> str:
    """Whether each long run a restart is compared with is steady by the rule, in words."""
    against = [a for a in dict.fromkeys(r["against"] for r in rs.values()) if a in rows]
    return "; ".join(f"{LABELS[a]} over {rows[a]['strain_units']:.0f} strain units: "
                     + ("steady by the rule" if rows[a]["steady"] else "not steady by the rule") for a in against)


def _within(apart: float) -> str:
    return ("within two combined standard errors" if apart <= VERDICT_STANDARD_ERRORS else
            f"{apart:.2f} combined standard errors apart")


def _restart_lines(result: dict, pc) -> list:
    """The page's section on the restarts (none if none has run)."""
    rows, rs = result["rows"], result.get("restarts") or {}
    if not rs:
        return []
    start_strain = next(iter(rs.values()))["start_strain_units"]
    lines = ["", f"**From a relaxed packing.** Each restart starts from the default's particles and contact histories "
             f"after {start_strain:.0f} strain units (the fluid starts anew) and is summarised over "
             "the second half of its own run, the restart's transient left out. It is compared with the second half "
             "of the long run from scratch at its rate (" + _steadiness(rows, rs) + ") or with the restart at the "
             "default stiffness and step.", "",
             "| restart | E [Pa] | DEM steps per contact time | strain units | increase, second half | contacts' part | "
             "largest overlap / d | compared with | apart [combined SE]: total, contacts |",
             "|---|---|---|---|---|---|---|---|---|"]
    for name, r in rs.items():
        what = (f"{LABELS[r['against']]} from scratch" if r["against"] in LABELS else RESTART_LABELS[r["against"]])
        apart = (f"{r['apart_standard_errors']:.1f}, {r['contact_apart_standard_errors']:.1f}"
                 if "apart_standard_errors" in r else "—")
        lines.append(f"| {RESTART_LABELS[name]} | {r['youngs_modulus']:.0e} | {r['steps_per_contact']:g} | "
                     f"{r['strain_units']:.0f} | "
                     f"{pc(r['increase'], r['increase_error'])} | {pc(r['contact'], r['contact_error'])} | "
                     f"{100 * r['max_overlap']:.2f} % | {what} | {apart} |")
    lines.append("")
    start = [n for n in ("relaxed", "relaxed_half_rate") if "apart_standard_errors" in rs.get(n, {})]
    if start:
        said = []
        for n in start:
            scratch = rows[rs[n]["against"]]
            drift = scratch["drift_standard_errors"]
            moving = "still drifts" if drift is not None and abs(drift) > VERDICT_STANDARD_ERRORS else "drifts within two standard errors"
            said.append(f"at {rs[n]['shear_rate']:g} s⁻¹ the restart and the run from scratch are "
                        f"{_within(rs[n]['apart_standard_errors'])} (the run from scratch {moving}; its last block "
                        f"reads {pc(scratch['blocks']['increase'][-1])}, the restart's {pc(rs[n]['blocks']['increase'][-1])})")
        both = len(start) == 2 and all(rs[n]["apart_standard_errors"] <= VERDICT_STANDARD_ERRORS for n in start)
        lines.append("**A relaxed start:** " + "; ".join(said) + (
            ". At both rates, then, a packing relaxed at 100 s⁻¹ gives what the long run reaches after hundreds of "
            "strain units, in a restart's tens." if both else
            ". A packing relaxed at 100 s⁻¹ is not, by this measure, a start that skips the transient at every rate."))
        lines.append("")
    stiff = [n for n in ("relaxed_stiff10", "relaxed_stiff100", "relaxed_stiff1000") if "apart_standard_errors" in rs.get(n, {})]
    if stiff:
        said = [f"E × {rs[n]['youngs_modulus'] / rs['relaxed']['youngs_modulus']:.0f} leaves the increase "
                f"{_within(rs[n]['apart_standard_errors'])} of the default stiffness's (contacts' part: "
                f"{_within(rs[n]['contact_apart_standard_errors'])}), its largest overlap "
                f"{100 * rs[n]['max_overlap']:.2f} % of the diameter" for n in stiff]
        lines.append("**The stiffness at the long-time state** (the same start, the same window; the default's largest "
                     f"overlap {100 * rs['relaxed']['max_overlap']:.2f} % of the diameter): " + "; ".join(said) + ".")
        lines.append("")
    if "apart_standard_errors" in rs.get("relaxed_dt2", {}):
        r = rs["relaxed_dt2"]
        lines.append(f"**The DEM step at the long-time state** (the same start, the same window): "
                     f"{r['steps_per_contact']:g} steps per contact time instead of "
                     f"{rs['relaxed']['steps_per_contact']:g} leaves the increase {_within(r['apart_standard_errors'])} "
                     f"of the default step's (contacts' part: {_within(r['contact_apart_standard_errors'])}).")
    return lines


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m verification.coupled_long_run", description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="primer-output/verification-long-run", help="folder for runs, JSON and figure")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--site", action="store_true", help="also write lessons/verification-long-run.md and its figure")
    ap.add_argument("--cached-only", action="store_true", help="run nothing: report the runs already in the folder")
    ap.add_argument("--only", nargs="+", metavar="NAME", help="run only these runs (the others as --cached-only)")
    ap.add_argument("--dem-threads", type=int, default=1,
                    help="DEM threads per run (results do not depend on it; e.g. 2 with --workers 1)")
    args = ap.parse_args(argv)
    unknown = sorted(set(args.only or ()) - set(RUNS) - set(RESTARTS))
    if unknown:
        ap.error(f"--only {' '.join(unknown)}: not a run of the study; use names of {sorted(set(RUNS) | set(RESTARTS))}")
    if args.workers < 1:
        ap.error(f"--workers {args.workers} must be >= 1")
    if args.dem_threads < 1:
        ap.error(f"--dem-threads {args.dem_threads} must be >= 1")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    def cost(name):      # simulated time to run × particles in the wedge (∝ φ / k) × DEM steps per coupling step
        from primer.coupling.case import SuspensionCase
        f = case_fields(name)
        start = case_fields(RESTARTS[name][0])["t_end"] if name in RESTARTS and RESTARTS[name][1] is None else 0.0
        return (f["t_end"] - start) * f["phi"] / f["sector"] * SuspensionCase(**f).coupling_interval

    runs = {}
    # the runs from scratch first, then the restarts from their last states; the longest first in each, so
    # that the workers end together
    with ProcessPoolExecutor(args.workers, mp_context=get_context("spawn")) as pool:
        for group in (RUNS, RESTARTS):
            names = sorted(group, key=cost, reverse=True)
            jobs = [(str(out), n, args.dem_threads) for n in names
                    if _cache_path(out, n).exists() or not (args.cached_only or (args.only and n not in args.only))]
            for (_, name, _), run in zip(jobs, pool.map(run_one, jobs)):
                runs[name] = run
                s = run["summary"]
                print(f"{name}: {s['strain_units']:.0f} strain units, T = {s['total_torque']:.5e} ± "
                      f"{s['total_torque_error']:.1e} N m, steady {s['steady']}, {s['wall_seconds']:.0f} s", flush=True)
    missing = sorted((set(RUNS) | set(RESTARTS)) - set(runs))
    if missing:
        print(f"not run yet: {', '.join(missing)}")
        return 1
    result = analyse(runs)
    (out / "long_run.json").write_text(json.dumps(result, indent=1))
    plot(result, runs, out / "long_run.png")
    if args.site:
        publish(SITE_PAGE, write_page(result, SITE_IMAGE.name),
                [(out / "long_run.png", SITE_IMAGE), (out / "long_run.json", SITE_RESULTS)])
    return 0


if __name__ == "__main__":
    sys.exit(main())
