"""The paper's stiffness at the long-time state: φ = 0.30, 100 1/s with E = 3 GPa over a short window.

The suite's coupled cases use a scaled stiffness, E = 0.1 MPa, so that the DEM step (T_c/50) is 3.4 µs; the
paper's E = 3 GPa (E × 30,000) shortens the Hertz contact time as E^(-2/5), 62 × more DEM steps. The long-run
study (:mod:`verification.coupled_long_run`) restarted the relaxed packing with E × 10, × 100 and × 1000 (the
particles only, the fluid started anew, 125 strain units each). Here the *whole* coupled state of its default
run after 1000 rim strain units (fluid, particles and their contact histories: ``runs/default-final.npz`` of
that study) is continued over a short window at each stiffness — the default continued as it was,
E × 1000 and the paper's 3 GPa — so that the fluid needs no start-up and the window can be short.

The stiffer runs are raised to their modulus by decades (:func:`ramp`). What is measured per stiffness, over
the same window for every run, from :func:`measured_from` on (the ramp, then :data:`SETTLE_STRAIN`: the
overlaps of the softer packing relax to the stiffer law in a few contact times, and the velocities this gives
the particles are damped by the fluid within its particle relaxation time τ_p = 2.2 ms; 2 strain units are
20 ms ≈ 9 τ_p):
the torque increase over the pure fluid (the long-run study's ``fluid`` run) and its contacts' part, ± 2
standard errors by batch means; the largest overlap; and the difference from the default, both as the
distance of the two means in combined standard errors and as the mean of the paired difference series (the
runs share their start, so their difference is less noisy for as long as they stay correlated).

Run (needs the long-run study's ``default`` and ``fluid`` runs in its folder)::

    python -m verification.coupled_long_run --out LONG --only default fluid --workers 1 --dem-threads 2
    python -m verification.coupled_stiffness --long-run LONG --out OUT --dem-threads 2 --site

(about 50 minutes on two cores, half of it the 3 GPa window; runs are cached in ``OUT/runs``,
each checkpointed as it goes, and an interrupted run continues from its checkpoint).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from primer.convergence import batch_means

from .coupled_common import block_means, publish

ROOT = Path(__file__).resolve().parents[1]
SITE_PAGE = ROOT / "lessons" / "verification-stiffness.md"
SITE_IMAGE = ROOT / "lessons" / "img" / "verification" / "stiffness.png"
SITE_RESULTS = ROOT / "lessons" / "full-runs" / "stiffness" / "results.json"
"""The page's numbers, committed with it (the runs themselves stay in ``--out``); pages read them as
``{{ stiffness_full/runs/NAME/... }}``."""
STIFFNESSES = {"default": 1e5, "stiff1000": 1e8, "paper": 3e9}
"""Young's modulus [Pa] of each continuation: the scaled default, E × 1000 and the paper's 3 GPa."""
LABELS = {"default": "default, E = 0.1 MPa", "stiff1000": "E × 1000 (0.1 GPa)", "paper": "paper, E = 3 GPa"}
COLOURS = {"default": "C1", "stiff1000": "C6", "paper": "C3"}
WINDOW_STRAIN = 96.0
"""Rim strain units each continuation runs from the start (0.96 s at 100 1/s: about four fluid diffusion
times). A longer window continues the cached runs where they ended."""
SETTLE_STRAIN = 2.0
"""Rim strain units after the last switch of the stiffest run left out (see the module's docstring)."""
N_BATCHES = 10
RAMP_DECADES = (1e6, 1e7, 1e8, 1e9)
"""The moduli [Pa] a stiffer continuation passes through (:func:`ramp`)."""
RAMP_STRAIN = 0.5
"""Rim strain units each modulus of the ramp is held (5 ms at 100 1/s: thousands of contact times, two
particle relaxation times τ_p)."""
CHECKPOINT_EVERY = 25
"""Coupling steps between checkpoints of a running continuation (10 ms of flow)."""


def _start_file(long_run: Path) -> Path:
    path = Path(long_run) / "runs" / "default-final.npz"
    if not path.exists():
        raise FileNotFoundError(f"the continuations start from {path}, the last state of the long-run study's "
                                "'default' run: run `python -m verification.coupled_long_run --out "
                                f"{long_run} --only default fluid` first")
    return path


def reference_torque(long_run: Path) -> float:
    """The pure fluid's torque [N m] on the study's sector at 100 1/s (the long-run study's ``fluid`` run)."""
    from .coupled_long_run import _cache_path, load
    path = _cache_path(long_run, "fluid")
    if not path.exists():
        raise FileNotFoundError(f"the pure fluid's torque comes from {path}: run the long-run study's 'fluid' run")
    return float(load(path)["summary"]["total_torque"])


def ramp(youngs_modulus: float, start_modulus: float) -> list:
    """The moduli [Pa] a continuation passes through on its way from ``start_modulus`` to ``youngs_modulus``:
    each decade of :data:`RAMP_DECADES` above the start and below the target, each held
    :data:`RAMP_STRAIN`. A packing relaxed at modulus E holds the elastic energy U ∝ E δ^(5/2) with δ ∝
    E^(-2/3); made stiffer by a factor f at the same overlaps it holds f times that and releases it into the
    particles' motion. A direct switch by 30,000 would give the most compressed pair a speed of metres per
    second (against the 0.04 m/s the DEM step is chosen for); by decades each switch releases at most ten
    times the energy held, a sum of about 13 times the default's."""
    return [e for e in RAMP_DECADES if start_modulus < e < youngs_modulus]


def run_one(folder: Path, start: Path, name: str, dem_threads: int = 1) -> dict:
    """Continue ``start`` with E = STIFFNESSES[name] (through :func:`ramp`) and then over
    :data:`WINDOW_STRAIN`; cached in ``folder/runs/NAME.npz`` (the records after the start, the time of the
    last switch), each stage checkpointed while it runs, an interrupted stage continued from its checkpoint."""
    from primer.coupling.rheometer import CoupledRheometer
    from primer.trackers import ProgressBar
    path = Path(folder) / "runs" / f"{name}.npz"
    cached = load(path) if path.exists() else None
    if cached is not None and float(cached.get("window_strain", 0.0)) == WINDOW_STRAIN:
        return cached
    earlier = float(cached["wall_seconds"]) if cached is not None else 0.0    # a shorter window, continued
    path.parent.mkdir(parents=True, exist_ok=True)
    with np.load(start, allow_pickle=False) as z:
        t0, start_case = float(z["time"]), json.loads(str(z["case"]))
    rate, e0 = start_case["shear_rate"], start_case["youngs_modulus"]
    target = STIFFNESSES[name]
    stages = [(e, RAMP_STRAIN) for e in ramp(target, e0)]
    stages.append((target, WINDOW_STRAIN - RAMP_STRAIN * len(stages)))
    wall = time.perf_counter()
    here, t_stage = start, t0
    for k, (modulus, strain) in enumerate(stages):
        t_stage += strain / rate
        stage = path.with_name(f"{name}-stage{k}.npz")
        checkpoint = path.with_name(f"{name}-stage{k}-checkpoint.npz")
        if stage.exists():
            last = k == len(stages) - 1
            with np.load(stage) as z:
                done = float(z["time"]) >= t_stage - 1e-9
            if done or not last:
                here = stage
                continue
        if checkpoint.exists():
            sim = CoupledRheometer.restart(checkpoint, dem_threads=dem_threads)
        elif stage.exists():
            # a longer window: the last stage continued (bit-identically) from where it ended
            sim = CoupledRheometer.restart(stage, t_end=t_stage, dem_threads=dem_threads)
        else:
            sim = CoupledRheometer.restart(here, youngs_modulus=modulus, t_end=t_stage, dem_threads=dem_threads)
        sim.run(trackers=(ProgressBar(t_stage, f"{name}, E = {modulus:.0e} Pa"),), checkpoint=checkpoint,
                checkpoint_every=CHECKPOINT_EVERY)
        sim.save(stage)
        for f in (checkpoint, checkpoint.with_suffix(".dem.npz")):
            f.unlink(missing_ok=True)
        here = stage
    sim = CoupledRheometer.restart(here)
    recs = [r for r in sim.records if r.time > t0 + 0.5 * sim.case.cfd_dt]
    h = {k: np.array([getattr(r, k) for r in recs]) for k in ("time", "total_torque", "contact_torque", "max_overlap")}
    tmp = path.with_name(path.stem + ".tmp.npz")
    np.savez(tmp, **h, start_time=t0, window_strain=WINDOW_STRAIN, dem_dt=sim.sim.dt,
             wall_seconds=earlier + time.perf_counter() - wall, case=json.dumps(sim.case.as_dict()))
    tmp.replace(path)
    return load(path)


def load(path) -> dict:
    with np.load(path, allow_pickle=False) as z:
        run = {k: z[k].copy() for k in z.files if k != "case"}
        run["case"] = json.loads(str(z["case"]))
    return run


def _strain(run: dict) -> np.ndarray:
    """Rim strain units since the start at the end of each coupling step."""
    return (run["time"] - float(run["start_time"])) * run["case"]["shear_rate"]


def measured_from() -> float:
    """Rim strain units since the start from which every run is measured, the same window for all: the
    longest ramp (:data:`RAMP_DECADES`) and then :data:`SETTLE_STRAIN`."""
    return RAMP_STRAIN * len(RAMP_DECADES) + SETTLE_STRAIN


def _measured(run: dict) -> np.ndarray:
    """The samples of the measured window (after :func:`measured_from`)."""
    return _strain(run) > measured_from() + 1e-9


def _steps(run: dict) -> np.ndarray:
    """Coupling-step number since the start of each record (to pair the runs' samples)."""
    return np.rint((run["time"] - float(run["start_time"])) / run["case"]["cfd_dt"]).astype(int)


def analyse(runs: dict, T0: float) -> dict:
    """Per stiffness: the window's increase and contacts' part over the pure fluid ± SE, the largest overlap
    (/ d), the DEM step, wall time; against the default: the means' distance in combined SE and the paired
    difference's mean ± SE."""
    out = {}
    for name, run in runs.items():
        sel = _measured(run)
        tot, con = batch_means(run["total_torque"][sel], N_BATCHES), batch_means(run["contact_torque"][sel], N_BATCHES)
        out[name] = {"youngs_modulus": run["case"]["youngs_modulus"], "dem_dt": float(run["dem_dt"]),
                     "increase": tot.mean / T0 - 1, "increase_error": tot.standard_error / T0,
                     "contact": con.mean / T0, "contact_error": con.standard_error / T0,
                     "max_overlap": float(run["max_overlap"][sel].max()),
                     "strain_units": float(_strain(run)[-1]), "wall_seconds": float(run["wall_seconds"]),
                     "samples": int(sel.sum()), "halves_apart_standard_errors": _halves_apart(run["total_torque"][sel]),
                     "largest_step_contact": float(run["contact_torque"][sel].max() / T0),
                     "block_scatter": _block_scatter(run, T0)}
    base = runs.get("default")
    for name, r in out.items():
        if name == "default" or base is None:
            continue
        b = out["default"]
        r["apart_standard_errors"] = (r["increase"] - b["increase"]) / math.hypot(r["increase_error"],
                                                                                 b["increase_error"])
        common, ia, ib = np.intersect1d(_steps(runs[name]), _steps(base), return_indices=True)
        keep = _measured(runs[name])[ia]
        d = batch_means((runs[name]["total_torque"][ia] - base["total_torque"][ib])[keep] / T0, N_BATCHES)
        r["paired_difference"], r["paired_difference_error"] = d.mean, d.standard_error
    from primer.coupling.case import SuspensionCase
    case = SuspensionCase(**next(iter(runs.values()))["case"])
    return {"reference_torque": T0, "start_strain_units": _start_strain(runs), "window_strain": WINDOW_STRAIN,
            "measured_from": measured_from(), "settle_strain": SETTLE_STRAIN,
            "particle_relaxation_time": case.particle_relaxation_time, "ramp": list(RAMP_DECADES), "ramp_strain": RAMP_STRAIN, "runs": out}


BLOCK_STRAIN = 2.0
"""Rim strain units per block of the figure and of the blocks' scatter."""


def _blocks(run: dict, T0: float) -> tuple:
    """Block centres [strain units since the start] and the increase of each block of :data:`BLOCK_STRAIN`."""
    centres, total = block_means(_strain(run), BLOCK_STRAIN, run["total_torque"])
    return np.array(centres), np.array(total) / T0 - 1


def _block_scatter(run: dict, T0: float) -> float:
    """Standard deviation of the measured window's block increases [-]."""
    centres, inc = _blocks(run, T0)
    return float(np.std(inc[centres > measured_from()], ddof=1))


def _halves_apart(series) -> float:
    """The window's second half minus its first, in combined standard errors (batch means of each half): a
    transient left in the window, or a drift, shows here."""
    x = np.asarray(series, float)
    h = x.size // 2
    first, second = batch_means(x[:h], N_BATCHES // 2), batch_means(x[h:], N_BATCHES // 2)
    return (second.mean - first.mean) / math.hypot(first.standard_error, second.standard_error)


def _start_strain(runs: dict) -> float:
    run = next(iter(runs.values()))
    return float(run["start_time"]) * run["case"]["shear_rate"]


def plot(result: dict, runs: dict, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    T0 = result["reference_torque"]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12.5, 4.6), gridspec_kw={"width_ratios": [1.7, 1]})
    for name, run in runs.items():
        s, r = _strain(run), result["runs"][name]
        centres, inc = _blocks(run, T0)
        ax.plot(centres, 100 * inc, "o-", ms=3,
                color=COLOURS[name], label=f"{LABELS[name]}: {100 * r['increase']:+.2f} ± "
                                           f"{200 * r['increase_error']:.2f} %")
        lo, hi = 100 * (r["increase"] - 2 * r["increase_error"]), 100 * (r["increase"] + 2 * r["increase_error"])
        ax.fill_between([result["measured_from"], s[-1]], lo, hi, color=COLOURS[name], alpha=0.15, lw=0)
    ax.axvspan(0, result["measured_from"], color="0.88", lw=0)
    ax.text(0.5 * result["measured_from"], 0.97, "ramp, settling:\nleft out", rotation=90,
            transform=ax.get_xaxis_transform(), ha="center", va="top", fontsize=8, color="0.35")
    ax.set(xlabel=f"rim strain units since the start (the long run's state at {result['start_strain_units']:.0f})",
           ylabel="torque increase over the pure fluid [%]",
           title=f"φ = 0.30, 100 s⁻¹, the relaxed state continued: {BLOCK_STRAIN:g}-strain blocks, mean ± 2 SE")
    ax.legend(fontsize=8, loc="upper right")
    ax.grid(alpha=0.3)
    E = np.array([r["youngs_modulus"] for r in result["runs"].values()])
    ov = np.array([100 * r["max_overlap"] for r in result["runs"].values()])
    bx.loglog(E, ov, "o", color="k")
    for name, e, o in zip(result["runs"], E, ov):
        bx.annotate(LABELS[name].split(":")[0], (e, o), textcoords="offset points", xytext=(6, 4), fontsize=8)
    if "default" in result["runs"]:
        e0, o0 = result["runs"]["default"]["youngs_modulus"], 100 * result["runs"]["default"]["max_overlap"]
        line = np.geomspace(E.min(), E.max(), 20)
        bx.loglog(line, o0 * (line / e0) ** (-2 / 3), "--", color="0.5", label="∝ E^(-2/3) (Hertz, same force)")
        bx.loglog(line, o0 * (line / e0) ** (-2 / 5), ":", color="0.3", label="∝ E^(-2/5) (Hertz, same impact speed)")
        bx.legend(fontsize=8)
    bx.set(xlabel="Young's modulus E [Pa]", ylabel="largest overlap in the window [% of d]",
           title="how far the particles overlap")
    bx.grid(alpha=0.3, which="both")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def write_page(result: dict, image: str) -> str:
    rs = result["runs"]
    pc = lambda v, e: f"{100 * v:+.2f} ± {200 * e:.2f} %"
    lines = ["# Verification: the paper's stiffness at the long-time state", "",
             "Generated by `python -m verification.coupled_stiffness --site` from its runs; do not edit by hand.", "",
             "The coupled cases use a scaled stiffness, E = 0.1 MPa; the paper's spheres have E = 3 GPa, whose DEM "
             f"step is {rs['default']['dem_dt'] / rs['paper']['dem_dt']:.0f} times shorter. The [long-run study](verification-long-run.md) restarted the relaxed packing "
             "with E × 10, × 100 and × 1000 (the particles only, the fluid started anew). Here the whole coupled "
             "state of its default run (φ = 0.30, 100 s⁻¹, sector 2π/16) after "
             f"{result['start_strain_units']:.0f} rim strain units — fluid, particles and contact histories — is "
             f"continued for {result['window_strain']:.0f} strain units at each stiffness, the stiffer ones raised "
             f"to it by decades ({', '.join(f'{e:.0e}' for e in result['ramp'])} Pa, each held "
             f"{result['ramp_strain']:g} strain units): a packing relaxed at one modulus and made f times stiffer "
             "at the same overlaps releases f times the elastic energy it holds, and a direct switch by "
             f"{rs['paper']['youngs_modulus'] / rs['default']['youngs_modulus']:,.0f} would throw its most compressed "
             "pairs apart at metres per second (against the few centimetres per second the DEM step is chosen for). Every run is measured over the "
             f"same window, from {result['measured_from']:g} strain units on (after the ramp, the contacts' "
             "relaxation to the stiffer law and the fluid's damping of what that gives the particles, "
             f"τ_p = {1e3 * result['particle_relaxation_time']:.1f} ms, have had {result['settle_strain']:g} strain "
             "units). Values are ± 2 standard errors (batch means over the window).", "",
             f"![stiffness](img/verification/{image})", "",
             "| stiffness | E [Pa] | DEM step [s] | increase over the pure fluid | contacts' part | largest overlap "
             "[% of d] | second half − first [combined SE] | from the default [combined SE] | paired difference | "
             "wall time [s] |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for name, r in rs.items():
        apart = f"{r['apart_standard_errors']:+.1f}" if "apart_standard_errors" in r else "—"
        paired = (f"{100 * r['paired_difference']:+.2f} ± {200 * r['paired_difference_error']:.2f} points"
                  if "paired_difference" in r else "—")
        lines.append(f"| {LABELS[name]} | {r['youngs_modulus']:.0e} | {r['dem_dt']:.2e} | "
                     f"{pc(r['increase'], r['increase_error'])} | {pc(r['contact'], r['contact_error'])} | "
                     f"{100 * r['max_overlap']:.4f} | {r['halves_apart_standard_errors']:+.1f} | {apart} | {paired} | "
                     f"{r['wall_seconds']:.0f} |")
    lines += ["", _verdict(rs), ""]
    return "\n".join(lines)


def _verdict(rs: dict) -> str:
    """What the window says, in words, from the numbers (two combined SE)."""
    if "paper" not in rs or "default" not in rs:
        return "The paper's stiffness has not run yet."
    p, d = rs["paper"], rs["default"]
    within = abs(p["apart_standard_errors"]) <= 2.0
    paired_within = abs(p["paired_difference"]) <= 2 * p["paired_difference_error"]
    ratio = d["max_overlap"] / p["max_overlap"]
    words = (f"**The paper's 3 GPa {'leaves' if within else 'moves'} the long-time torque "
             f"{'within' if within else 'beyond'} two combined standard errors**: "
             f"{100 * p['increase']:+.2f} % against the default's {100 * d['increase']:+.2f} % over the same window "
             f"({p['apart_standard_errors']:+.1f} SE); the paired difference, "
             f"{100 * p['paired_difference']:+.2f} ± {200 * p['paired_difference_error']:.2f} points, "
             f"{'is within' if paired_within else 'lies beyond'} its two standard errors. The overlaps shrink "
             f"{ratio:.0f}-fold (the largest {100 * p['max_overlap']:.4f} % of d against {100 * d['max_overlap']:.3f} %). ")
    see = 2 * math.hypot(p["increase_error"], d["increase_error"])
    words += (f"What the window can see: two combined standard errors are {100 * see:.2f} percentage points, "
              f"{see / d['contact']:.0%} of the contacts' part of the torque ({100 * d['contact']:+.2f} %); a smaller "
              "change is not excluded.")
    words += (f" The stiff spheres' torque is burstier: blocks of {BLOCK_STRAIN:g} strain units scatter by "
              f"{100 * p['block_scatter']:.2f} points at 3 GPa against {100 * d['block_scatter']:.2f} in the default, and in "
              f"single coupling steps the contacts' torque reaches {p['largest_step_contact']:.0%} of the pure fluid's "
              f"({d['largest_step_contact']:.0%} in the default) — as a stiff sphere pressed between the plate and its "
              "neighbours would, taking a large force with a small overlap (not traced particle by particle here).")
    if "stiff1000" in rs:
        m = rs["stiff1000"]
        words += (f" E × 1000, between the two, reads {100 * m['increase']:+.2f} % ({m['apart_standard_errors']:+.1f} SE "
                  f"from the default; paired {100 * m['paired_difference']:+.2f} ± {200 * m['paired_difference_error']:.2f} "
                  "points).")
        if m["paired_difference"] * p["paired_difference"] > 0:
            words += (" Both stiffer runs lie on the same side of the default, each within its error: a change of this "
                      "size would need a longer window to be resolved.")
    uneven = [n for n, r in rs.items() if abs(r["halves_apart_standard_errors"]) > 2.0]
    if uneven:
        whose = {"default": "the default's", "stiff1000": "E × 1000's", "paper": "the 3 GPa run's"}
        words += (" Not every window is flat: "
                  + ", ".join(f"{whose[n]} second half lies {rs[n]['halves_apart_standard_errors']:+.1f} SE from its first"
                              for n in uneven)
                  + " — the torque wanders on times longer than a batch, so the errors here understate the "
                  "uncertainty of a window this long.")
    return words


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m verification.coupled_stiffness", description=__doc__.split("\n\n")[0])
    ap.add_argument("--long-run", default="primer-output/verification-long-run",
                    help="the long-run study's folder (its default run's last state and its pure fluid run)")
    ap.add_argument("--out", default="primer-output/verification-stiffness", help="folder for runs, JSON and figure")
    ap.add_argument("--dem-threads", type=int, default=1, help="DEM threads (results do not depend on it)")
    ap.add_argument("--only", nargs="+", choices=sorted(STIFFNESSES), help="run only these (the others if cached)")
    ap.add_argument("--site", action="store_true", help="also write lessons/verification-stiffness.md and its figure")
    args = ap.parse_args(argv)
    if args.dem_threads < 1:
        ap.error(f"--dem-threads {args.dem_threads} must be >= 1")
    out = Path(args.out)
    start = _start_file(Path(args.long_run))
    T0 = reference_torque(Path(args.long_run))
    runs = {}
    for name in STIFFNESSES:
        if args.only and name not in args.only and not (out / "runs" / f"{name}.npz").exists():
            continue
        runs[name] = run_one(out, start, name, args.dem_threads)
        print(f"{name}: {float(runs[name]['wall_seconds']):.0f} s", flush=True)
    result = analyse(runs, T0)
    out.mkdir(parents=True, exist_ok=True)
    (out / "stiffness.json").write_text(json.dumps(result, indent=1))
    plot(result, runs, out / "stiffness.png")
    for name, r in result["runs"].items():
        print(f"{name}: increase {100 * r['increase']:+.3f} ± {200 * r['increase_error']:.3f} %, contacts "
              f"{100 * r['contact']:+.3f} %, max overlap {100 * r['max_overlap']:.4f} % d"
              + (f", {r['apart_standard_errors']:+.2f} SE from the default, paired "
                 f"{100 * r['paired_difference']:+.3f} ± {200 * r['paired_difference_error']:.3f}"
                 if "apart_standard_errors" in r else ""))
    if args.site:
        if set(runs) != set(STIFFNESSES):
            print(f"not all runs present ({sorted(runs)}): the page is not written")
            return 1
        publish(SITE_PAGE, write_page(result, SITE_IMAGE.name),
                [(out / "stiffness.png", SITE_IMAGE), (out / "stiffness.json", SITE_RESULTS)])
    return 0


if __name__ == "__main__":
    sys.exit(main())
