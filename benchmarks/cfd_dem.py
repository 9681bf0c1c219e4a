"""Cost of the coupled CFD-DEM rheometer (prints figures; nothing is asserted by the tests).

For φ = 0.10 and 0.30 at γ̇_R = 100 1/s: wall seconds per simulated second, split into DEM / fluid /
coupling (kernel, drag operator, forces) / the rest (Python between the pieces, records), for the
configuration lesson 8 runs by default and for the full disk beside it, on 1 and 2 DEM threads, with
the machine's own two-thread speed-up of a compute-only loop (``host``) measured at the same time.

    python benchmarks/cfd_dem.py [--steps N] [--phi 0.1 0.3] [--sector 1 8] [--threads 1 2]
                                 [--baseline REV] [--repeats R] [--json FILE]

``--baseline REV`` times the same cases (full disk, one thread, the case's defaults) with the code of
git revision REV too, in fresh processes interleaved with the working tree's (A B A B ...), and prints
the ratio per case: on a noisy machine only ratios measured in one run mean much.

``--json FILE`` writes the rows and ratios as a measurement file (format: ``benchmarks/page.py``) with the
date, the machine, the commit and the settings, named ``--label`` (default: the commit), with ``--note``
(what changed, what it bought) and ``--host`` (how busy the machine was). Committed as
``benchmarks/results/cfd_dem-DATE.json``, it becomes a table and a figure of the site's benchmarks page
(``lessons/benchmarks.md``).
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))
import page  # noqa: E402  (benchmarks/page.py: the measurement file format)

# one coupled measurement; runs against whichever primer is first on sys.path (also an old revision's)
WORKER = r"""
import json, sys, time
from primer.coupling.rheometer import CoupledRheometer, SuspensionCase
kw, steps, threads = json.loads(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
case = SuspensionCase(**kw)
t0 = time.perf_counter()
sim = CoupledRheometer(case)
setup = time.perf_counter() - t0
import numba
numba.set_num_threads(threads)
sim.step(); sim.step()                       # warm-up: compilation, first factorisation
t0 = time.perf_counter()
recs = [sim.step() for _ in range(steps)]
wall = (time.perf_counter() - t0) / steps
out = {k: sum(getattr(r, k) for r in recs) / steps for k in ("dem_seconds", "fluid_seconds", "coupling_seconds")}
print(json.dumps({"n_particles": int(sim.n), "setup_s": setup, "per_step_s": wall, "cfd_dt": case.cfd_dt,
                  "dem_dt": getattr(case, "dem_time_step", case.dem_dt), **out}))
"""


def measure(case_kw: dict, steps: int, threads: int, src: Path = ROOT) -> dict:
    """One case in a fresh process importing primer from ``src``; per coupling step [s] and per simulated
    second [s], split."""
    env = dict(os.environ, PYTHONPATH=str(src))
    if threads > 1:
        case_kw = case_kw | {"dem_threads": threads}
    out = subprocess.run([sys.executable, "-c", WORKER, json.dumps(case_kw), str(steps), str(threads)],
                         cwd=src, env=env, capture_output=True, text=True)
    if out.returncode:
        raise RuntimeError(f"benchmark worker failed for {case_kw}:\n{out.stderr[-2000:]}")
    r = json.loads(out.stdout.strip().splitlines()[-1])
    r["rest_seconds"] = r["per_step_s"] - r["dem_seconds"] - r["fluid_seconds"] - r["coupling_seconds"]
    r["per_simulated_second_s"] = r["per_step_s"] / r["cfd_dt"]
    steps_per_second = 1.0 / r["dem_dt"]
    r["ns_per_particle_step_dem"] = (r["dem_seconds"] / r["cfd_dt"]) / max(r["n_particles"] * steps_per_second, 1) * 1e9
    return r


def host(threads: int) -> float:
    if threads < 2:
        return 1.0
    from dem import host_speedup
    return host_speedup(threads)


def baseline_tree(rev: str) -> Path:
    """A detached worktree of ``rev`` in a temporary folder (removed at exit)."""
    import atexit
    import shutil
    path = Path(tempfile.mkdtemp(prefix="primer-baseline-"))
    subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "-f", str(path), rev], check=True,
                   capture_output=True)

    def remove():
        subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(path)], capture_output=True)
        shutil.rmtree(path, ignore_errors=True)
    atexit.register(remove)
    return path


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=20, help="coupling steps timed per case (default 20)")
    p.add_argument("--phi", type=float, nargs="+", default=[0.10, 0.30])
    p.add_argument("--sector", type=int, nargs="+", default=None,
                   help="sector counts k (default: lesson 8's default and the full disk)")
    p.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    p.add_argument("--baseline", help="git revision to compare against (full disk, one thread)")
    p.add_argument("--repeats", type=int, default=3, help="interleaved repeats for --baseline (default 3)")
    p.add_argument("--json", help="write a measurement file for the benchmarks page "
                                  "(benchmarks/results/cfd_dem-DATE.json)")
    p.add_argument("--label", default=None, help="the set's name on the page (default: the git commit)")
    p.add_argument("--note", default="", help="what changed since the last measurement, what it bought")
    p.add_argument("--host", default=None, help="how busy the machine was (default: its load average at start)")
    args = p.parse_args(argv)
    from dem import load_average
    host_at_start = args.host or load_average()
    from primer.lesson8 import DEFAULT_SECTOR
    sectors = args.sector or sorted({DEFAULT_SECTOR, 1}, reverse=True)
    rows = []
    print(f"{'φ':>5s} {'k':>3s} {'N':>6s} {'thr':>3s} {'host':>5s} {'s/coupling step':>15s} {'DEM':>7s} "
          f"{'fluid':>7s} {'coupl.':>7s} {'rest':>7s} {'s per simulated s':>17s} {'DEM ns/p-step':>13s}")
    for phi in args.phi:
        for k in sectors:
            for th in args.threads:
                h = host(th)
                r = measure({"phi": phi, "shear_rate": 100.0, "sector": k}, args.steps, th)
                r |= {"phi": phi, "sector": k, "threads": th, "host_speedup": h}
                rows.append(r)
                print(f"{phi:5.2f} {k:3d} {r['n_particles']:6d} {th:3d} {h:5.2f} {r['per_step_s']:15.4f} "
                      f"{r['dem_seconds']:7.4f} {r['fluid_seconds']:7.4f} {r['coupling_seconds']:7.4f} "
                      f"{r['rest_seconds']:7.4f} {r['per_simulated_second_s']:17.1f} {r['ns_per_particle_step_dem']:13.1f}",
                      flush=True)
    ab = []
    if args.baseline:
        base = baseline_tree(args.baseline)
        print(f"\nA/B against {args.baseline} (full disk, 1 thread, s per simulated second; interleaved, "
              f"{args.repeats} repeats)")
        for phi in args.phi:
            old, new = [], []
            for _ in range(args.repeats):
                old.append(measure({"phi": phi, "shear_rate": 100.0}, args.steps, 1, base)["per_simulated_second_s"])
                new.append(measure({"phi": phi, "shear_rate": 100.0}, args.steps, 1)["per_simulated_second_s"])
            ratios = [n / o for n, o in zip(new, old)]
            ab.append({"phi": phi, "baseline": args.baseline, "baseline_s": old, "current_s": new, "ratios": ratios})
            print(f"φ = {phi:.2f}: {args.baseline} {statistics.median(old):8.1f} s, now {statistics.median(new):8.1f} s, "
                  f"ratio now/then median {statistics.median(ratios):.3f} (range {min(ratios):.3f}-{max(ratios):.3f})")
    if args.json:
        settings = dict(steps=args.steps, phi=args.phi, sector=sectors, threads=args.threads,
                        baseline=args.baseline, repeats=args.repeats)
        page.write(args.json, document(rows, ab, settings, label=args.label, note=args.note, host=host_at_start))
    return rows, ab


def document(rows: list[dict], ab: list[dict], settings: dict, label: str | None = None, note: str = "",
             host: str | None = None) -> dict:
    """The measurement file of a run (``rows`` and ``ab`` as :func:`main` collects them)."""
    doc = page.new_file("cfd_dem", settings=settings, host=host or "not recorded",
                        method=f"{settings['steps']} coupling steps per case after two warm-up steps, "
                               f"each case in a fresh process")
    doc.update(label=label or doc["commit"] or "unlabelled", note=note, rows=rows, ab=ab)
    return doc


if __name__ == "__main__":
    main()
