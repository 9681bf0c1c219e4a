"""The rotationally periodic sector against the full disk, in the coupled rheometer.

``python -m verification.coupled_sector [--out DIR] [--seeds 0 1 2] [--sectors 1 4 8 16] [--workers 2] [--site]``

Two claims, two measurements:

* **The same equations.** A sector of 2π/k and the full disk made of its k rotated copies are one
  problem (the fluid is axisymmetric; the DEM's images across the cut are the copies). That is exact
  and fast: ``tests/test_coupling_rheometer.py::test_sector_equals_its_k_fold_symmetric_full_disk``.
* **The same physics** (this study). A sector confines the microstructure to a wedge, periodic in θ: near
  the axis the wedge is narrower than a particle, and correlations longer than 2πr/k are cut. So the
  steady torque of independent packings, sector against full disk, is compared: lesson 8's small-plate
  case (``primer.lesson8.SECTOR_STUDY``: R = 3 mm, φ = 0.30, 400 1/s, η = 5 mPa s, about 1,000
  particles on the disk), every run to a steady torque by lesson 8's rule after at least
  :data:`STUDY_STRAIN_UNITS`, several seeds per k.

**The error of a sector's torque is the seeds' spread, not the run's.** A run's batch-means standard
error measures the time noise of *one* packing; two packings differ also in what does not average out
over a run (how many particles sit in the plate layers, the radial distribution), so a k = 8 run against
a k = 1 run can differ by many of their time standard errors while both are right. The comparison
therefore uses, per k, the mean over seeds with its standard error from the seeds' scatter (n - 1
degrees of freedom), and passes when every sector is within two combined standard errors of the full
disk. Each run's own time error is reported beside it, to show how much larger the packing scatter is.

Results go to ``DIR/sector_study.json`` (one ``runs/k{k}_seed{s}.json`` per run: an interrupted study
continues where it stopped) and the figure ``sector_study.png``; ``--site`` also writes the site's page
``lessons/verification-sector.md`` and its figure from them.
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

from .coupled_common import publish

ROOT = Path(__file__).resolve().parents[1]
SITE_PAGE = ROOT / "lessons" / "verification-sector.md"
SITE_IMAGE = ROOT / "lessons" / "img" / "verification" / "sector_study.png"
PASS_STANDARD_ERRORS = 2.0
STUDY_STRAIN_UNITS = 200.0
"""The study's least run length in rim strain units, instead of lesson 8's
:data:`~primer.coupling.rheometer.STEADY_STRAIN_UNITS`: a comparison of k needs every run past the slow
relaxation of the particles' contact torque. The study also runs the full disk to lesson 8's length and
reports how far those verdicts lie from the long runs (:func:`lesson_rule_rows`, the page's last table)."""


def _cache_path(folder, k, seed, phi, strain_units=STUDY_STRAIN_UNITS) -> Path:
    tag = "" if strain_units == STUDY_STRAIN_UNITS else f"_min{strain_units:g}"
    return Path(folder) / "runs" / f"k{k}_seed{seed}_phi{phi:g}{tag}.json"


def run_one(job) -> dict:
    """One case of the study to a steady torque; ``job`` = (folder, k, seed, phi[, strain_units]). Cached
    in the folder. ``strain_units`` (default :data:`STUDY_STRAIN_UNITS`) is the least run length."""
    folder, k, seed, phi, *rest = job
    strain_units = rest[0] if rest else STUDY_STRAIN_UNITS
    path = _cache_path(folder, k, seed, phi, strain_units)
    if path.exists():
        return json.loads(path.read_text())
    path.parent.mkdir(parents=True, exist_ok=True)       # also where a DEM run that stops leaves its checkpoint
    from primer.coupling.case import SuspensionCase
    from primer.coupling.rheometer import run_to_steady_state
    from primer.dem.simulation import SimulationError
    from primer.lesson8 import SECTOR_STUDY

    try:
        res, _, _ = run_to_steady_state(SuspensionCase(**(SECTOR_STUDY["case"] | dict(sector=k, seed=seed, phi=phi))),
                                        strain_units=strain_units, failure_dir=path.parent.resolve(),
                                        failure_name=path.stem + "-dem-failure")
    except SimulationError as err:      # a run that fails is a result of the study: kept, reported, never used
        res = {"failed": str(err), "steady": False, "n_particles": 0, "total_torque": float("nan"),
               "total_torque_error": float("nan"), "strain_units": float("nan"), "wall_seconds": float("nan")}
    res = {key: (float(v) if isinstance(v, (np.floating, np.integer)) else v) for key, v in res.items()}
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(res, indent=1))
    tmp.replace(path)
    return res


def analyse(runs: dict, reference: dict, sectors, seeds) -> dict:
    """``runs[(k, seed)]``: run summaries; ``reference``: the φ = 0 run. Per k the seeds' mean increase
    T/T0 - 1 with its standard error from their scatter, and each sector against the full disk."""
    T0 = reference["total_torque"]
    rows = []
    for k in sectors:
        failed = [f"seed {s}: {runs[(k, s)]['failed']}" for s in seeds if (k, s) in runs and "failed" in runs[(k, s)]]
        got = [runs[(k, s)] for s in seeds if (k, s) in runs and "failed" not in runs[(k, s)]]
        inc = np.array([r["total_torque"] / T0 - 1 for r in got])
        time_se = np.array([r["total_torque_error"] / T0 for r in got])
        n = len(inc)
        rows.append({"sector": k, "n_seeds": n, "failed": failed, "n_particles": [int(r["n_particles"]) for r in got],
                     "increase": [float(v) for v in inc], "time_standard_error": [float(v) for v in time_se],
                     "steady": [bool(r["steady"]) for r in got], "strain_units": [float(r["strain_units"]) for r in got],
                     "wall_seconds": [float(r["wall_seconds"]) for r in got],
                     "mean": float(inc.mean()) if n else float("nan"),
                     # the seeds' scatter, and never less than the mean's own time error
                     "standard_error": (float(max(inc.std(ddof=1) / math.sqrt(n), math.sqrt((time_se**2).sum()) / n))
                                        if n > 1 else float("nan")),
                     "seed_spread_over_time_error": (float(inc.std(ddof=1) / time_se.mean()) if n > 1 else float("nan"))})
    full = next(r for r in rows if r["sector"] == 1)
    for r in rows:
        err = math.hypot(r["standard_error"], full["standard_error"])
        r["differs_by_standard_errors"] = 0.0 if r is full else abs(r["mean"] - full["mean"]) / err
        r["complete"] = all(r["steady"]) and r["n_seeds"] > 1 and not r["failed"]
        r["passed"] = r["complete"] and full["complete"] and r["differs_by_standard_errors"] <= PASS_STANDARD_ERRORS
    return {"reference_torque": T0, "reference_steady": bool(reference["steady"]), "rows": rows,
            "passed": all(r["passed"] for r in rows) and bool(reference["steady"])}


def lesson_rule_rows(runs, reference, full_row, strain_units) -> dict:
    """The full disk run to lesson 8's least run length instead: where each run stopped, its increase, and
    how far that is from the study's full-disk mean in the combined standard error — the verdict's test."""
    T0 = reference["total_torque"]
    out = []
    for r in runs:
        inc, se = r["total_torque"] / T0 - 1, r["total_torque_error"] / T0
        out.append({"increase": inc, "time_standard_error": se, "strain_units": r["strain_units"], "steady": r["steady"],
                    "from_study_standard_errors": abs(inc - full_row["mean"]) / math.hypot(se, full_row["standard_error"])})
    return {"strain_units": strain_units, "runs": out}


def plot(result: dict, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = result["rows"]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(9, 3.8), gridspec_kw=dict(width_ratios=[3, 2]))
    x = np.arange(len(rows))
    for i, r in enumerate(rows):
        jitter = np.linspace(-0.12, 0.12, max(r["n_seeds"], 1))
        ax.errorbar(i + jitter, 100 * np.array(r["increase"]), yerr=200 * np.array(r["time_standard_error"]),
                    fmt=".", color="0.55", ms=5, capsize=2, label="one seed (± 2 SE of its time series)" if i == 0 else None)
        ax.errorbar(i + 0.3, 100 * r["mean"], yerr=200 * r["standard_error"], fmt="D", color="C0" if r["passed"] else "C3",
                    ms=6, capsize=3, label="mean over seeds (± 2 SE of the seeds' scatter)" if i == 0 else None)
    full = rows[0]
    ax.axhspan(100 * (full["mean"] - 2 * full["standard_error"]), 100 * (full["mean"] + 2 * full["standard_error"]),
               color="C0", alpha=0.12, label="full disk ± 2 SE")
    ax.set_xticks(x, [("full disk" if r["sector"] == 1 else f"2π/{r['sector']}") + f"\n{r['n_particles'][0]} particles"
                      if r["n_particles"] else "" for r in rows], fontsize=8)
    ax.set(ylabel="torque increase over φ = 0 [%]", title="Steady torque: sector vs full disk (φ = 0.30)")
    ax.legend(fontsize=7)
    bx.bar(x, [np.mean(r["wall_seconds"]) for r in rows], color="C2")
    bx.set_xticks(x, ["1" if r["sector"] == 1 else str(r["sector"]) for r in rows])
    bx.set(xlabel="k (wedge 2π/k)", ylabel="wall seconds per run", title="Cost per run as measured (shared, loaded machine)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _result(row, full) -> str:
    if row["passed"]:
        return "pass"
    if not (row["complete"] and full["complete"]):
        return "incomplete" + ("" if not math.isfinite(row["differs_by_standard_errors"]) or row is full
                               else " (within 2 SE)" if row["differs_by_standard_errors"] <= PASS_STANDARD_ERRORS
                               else " (**beyond 2 SE**)")
    return "**FAIL**"


def write_page(result: dict, case: dict, seeds, image: str) -> str:
    rows = result["rows"]
    lines = ["# Verification: the rotationally periodic sector", "",
             "Generated by `python -m verification.coupled_sector --site` from its runs; do not edit by hand.", "",
             "A sector of $2\\pi/k$ with the particles periodic in $\\theta$ carries $k\\times$ fewer particles. "
             "That it solves *the same equations* as the full disk made of its $k$ rotated copies is tested "
             "to round-off (`tests/test_coupling_rheometer.py`, `tests/test_dem_sector.py`). Whether it carries "
             "*the same physics* — a wedge cuts correlations longer than $2\\pi r/k$ and is narrower than a "
             "particle near the axis — is measured here: independent packings, each run to a steady torque by "
             "lesson 8's rule, sector against full disk.", "",
             "Case: " + ", ".join(f"`{k} = {v:g}`" for k, v in case.items()) + f"; seeds {', '.join(map(str, seeds))}; "
             f"every run at least {result['study_strain_units']:g} rim strain units, then to a steady torque; "
             f"the pure fluid's torque $T_0$ = {result['reference_torque']:.4e} N m.", "",
             f"![sector study](img/verification/{image})", "",
             "| wedge | particles | increase $T/T_0 - 1$ (Eq 7 + contacts), per seed [%] | their time SE [%] | mean ± SE (seeds) [%] | "
             "seed scatter / time SE | from the full disk [SE] | steady | result |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        steady = ", ".join("yes" if x else "**no**" for x in r["steady"])
        lines.append(f"| {'full disk' if r['sector'] == 1 else '2π/' + str(r['sector'])} | "
                     f"{', '.join(map(str, r['n_particles']))} | {', '.join(f'{100 * v:.3f}' for v in r['increase'])} | "
                     f"{', '.join(f'{100 * v:.3f}' for v in r['time_standard_error'])} | "
                     f"{100 * r['mean']:.3f} ± {100 * r['standard_error']:.3f} | {r['seed_spread_over_time_error']:.1f} | "
                     f"{r['differs_by_standard_errors']:.2f} | {steady} | {_result(r, rows[0])} |")
    incomplete = [r for r in rows if not r["complete"]]
    if result["passed"]:
        verdict = "Every sector's mean is within two combined standard errors of the full disk's."
    elif incomplete:
        verdict = ("**Not verified: the study is incomplete.** " + "; ".join(
            f"{'full disk' if r['sector'] == 1 else '2π/' + str(r['sector'])}: "
            + ", ".join(([f"{r['n_seeds']} usable seed(s)"] if r["n_seeds"] < 2 else [])
                        + ([f"{sum(not x for x in r['steady'])} run(s) not steady by their end time"]
                           if not all(r["steady"]) else [])
                        + [f"failed ({f})" for f in r["failed"]]) for r in incomplete) + ".")
    else:
        verdict = "**Not every sector agrees with the full disk within two combined standard errors.**"
    lines += ["", verdict + " A run's time standard error understates the difference between two packings: the "
              "seeds of one $k$ scatter by the factor in the 'seed scatter / time SE' column, which is why the "
              "comparison is made between seed means.", ""]
    rule = result.get("lesson_rule")
    if rule and rule["runs"]:
        lines += ["", f"**Lesson 8's least run length tested.** The same full disk, run only to lesson 8's least "
                  f"length of {rule['strain_units']:g} strain units (the study uses {result['study_strain_units']:g}):", "",
                  "| seed | stopped at [strain units] | declared steady | increase [%] | its time SE [%] | "
                  "from the study's full-disk mean [combined SE] |", "|---|---|---|---|---|---|"]
        lines += [f"| {s} | {x['strain_units']:.0f} | {'yes' if x['steady'] else 'no'} | {100 * x['increase']:.3f} | "
                  f"{100 * x['time_standard_error']:.3f} | {x['from_study_standard_errors']:.1f} |"
                  for s, x in zip(seeds, rule["runs"])]
        lines += ["", "A verdict that moves by more than two standard errors when the run goes on was premature: "
                  "the rule's least run length is then too short for this case."]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m verification.coupled_sector", description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="primer-output/verification-sector", help="folder for runs, JSON and figure")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--sectors", type=int, nargs="+", default=[1, 4, 8, 16])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--site", action="store_true", help="also write lessons/verification-sector.md and its figure")
    ap.add_argument("--cached-only", action="store_true",
                    help="run nothing: report the runs already in the folder (a study in progress; missing runs are "
                         "reported as missing)")
    args = ap.parse_args(argv)
    if 1 not in args.sectors:
        ap.error(f"--sectors {args.sectors} must include 1 (the full disk, the reference)")
    if len(args.seeds) < 2:
        ap.error(f"--seeds {args.seeds}: at least two seeds are needed (the error is their scatter)")
    if args.workers < 1:
        ap.error(f"--workers {args.workers} must be >= 1")
    from primer.lesson8 import SECTOR_STUDY

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    from primer.coupling.rheometer import STEADY_STRAIN_UNITS

    phi = SECTOR_STUDY["case"]["phi"]
    jobs = ([(str(out), 1, args.seeds[0], 0.0)] + [(str(out), k, s, phi) for s in args.seeds for k in args.sectors]
            + [(str(out), 1, s, phi, STEADY_STRAIN_UNITS) for s in args.seeds])
    results = {}
    if args.cached_only:
        jobs = [j for j in jobs if _cache_path(*j).exists()]
    with ProcessPoolExecutor(args.workers, mp_context=get_context("spawn")) as pool:
        for job, res in zip(jobs, pool.map(run_one, jobs)):
            results[job[1:]] = res
            print(f"k = {job[1]:2d}, seed {job[2]}, φ = {job[3]:.2f}: steady {res['steady']}, "
                  f"T = {res['total_torque']:.5e} ± {res['total_torque_error']:.1e} N m, "
                  f"{res['strain_units']:.0f} strain units, {res['wall_seconds']:.0f} s", flush=True)
    reference = results[(1, args.seeds[0], 0.0)]
    runs = {(job[0], job[1]): r for job, r in results.items() if job[2] > 0 and len(job) == 3}
    result = analyse(runs, reference, args.sectors, args.seeds) | {"case": SECTOR_STUDY["case"], "seeds": args.seeds,
                                                                  "study_strain_units": STUDY_STRAIN_UNITS}
    result["lesson_rule"] = lesson_rule_rows([results[job] for job in results if len(job) == 4], reference,
                                             result["rows"][0], STEADY_STRAIN_UNITS)
    (out / "sector_study.json").write_text(json.dumps(result, indent=1))
    plot(result, out / "sector_study.png")
    for r in result["rows"]:
        print(f"k = {r['sector']:2d}: increase {100 * r['mean']:.3f} ± {100 * r['standard_error']:.3f} % "
              f"(seeds {', '.join(f'{100 * v:.3f}' for v in r['increase'])}), "
              f"{r['differs_by_standard_errors']:.2f} SE from the full disk: {'pass' if r['passed'] else 'FAIL'}")
    if args.site:
        publish(SITE_PAGE, write_page(result, SECTOR_STUDY["case"], args.seeds, SITE_IMAGE.name),
                [(out / "sector_study.png", SITE_IMAGE)])
    return 0 if result["passed"] else 1


if __name__ == "__main__":
    sys.exit(main())
