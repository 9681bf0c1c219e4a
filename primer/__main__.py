"""``python -m primer`` / ``primer``: reproduce the paper's figures, or run one lesson.

    primer                      # = primer reproduce: every lesson at the quick default
    primer reproduce --full     # the paper's full parameters
    primer lesson 3 --out DIR   # one lesson
    primer check lesson3        # grade your exercise file lessons/exercises/lesson3.py
    primer sweep grid.toml      # a grid of coupled cases, resumable; --scheduler ADDRESS for Dask
    primer export --out DIR     # the rheometer case for OpenFOAM and LIGGGHTS
"""
from __future__ import annotations

import argparse
import importlib
import json
import sys
import time
from pathlib import Path

from ._lesson import print_table

LESSONS = {1: "analytic torque and profiles", 2: "Newtonian FEM, Figs 3–5, GCI",
           3: "power law and GNF fluids, Fig 6", 4: "spin-up and inertia"}


def _optional_lessons():
    """Lessons whose modules exist in this checkout (the DEM and coupled lessons land separately)."""
    found = dict(LESSONS)
    for n in range(5, 10):
        try:
            mod = importlib.import_module(f"primer.lesson{n}")
        except ImportError:
            continue
        found[n] = (mod.__doc__ or f"lesson {n}").splitlines()[0].split("—")[-1].strip()
    return found


def _summary(out: Path) -> list:
    """Figure, quantity, paper value, primer value, status — from the lessons' results.json."""
    rows = []

    def load(n):
        p = out / f"lesson{n}" / "results.json"
        return json.loads(p.read_text()) if p.exists() else None

    r1, r2, r3, r4 = (load(n) for n in (1, 2, 3, 4))
    if r1:
        T = r1["torque_at_100_per_s"]["newtonian"]
        rows.append(["Eq 8", "T at γ̇_R = 100 1/s [N m]", "(closed form)", f"{T:.4e}",
                     "ok" if abs(T / r1["checks"]["newtonian_closed_form"] - 1) < 1e-12 else "FAIL"])
    if r2:
        err = abs(r2["torque_reaction"]["P1_M3"][-1] / r2["exact"][-1] - 1)
        rows.append(["Fig 5", "Newtonian torque error, M3", "< 0.15 %", f"{100 * err:.4f} % (P1)",
                     "ok" if err < 1.5e-3 else "FAIL"])
        rows.append(["Fig 5", "Newtonian torque error, P2 M1", "—", f"{r2['p2_m1_max_rel_error']:.1e}",
                     "ok" if r2["p2_m1_max_rel_error"] < 1e-10 else "FAIL"])
        g = r2["gci_p1_at_100"]["reaction"]
        rows.append(["GCI", "P1 observed order (reaction torque)", "2 (theory)", f"{g['observed_order']:.3f}",
                     "ok" if abs(g["observed_order"] - 2) < 0.1 else "FAIL"])
    if r3:
        worst = max(r3["max_rel_error_vs_eq9"].values())
        rows.append(["Fig 6", "power-law torque error n = 0.3–0.9", "'remarkable agreement'", f"{worst:.1e}",
                     "ok" if worst < 1e-6 else "FAIL"])
    if r4:
        e = r4["spin_up_max_error_over_R_Omega_at_0.1_tvisc"]
        rows.append(["§2.3", "spin-up error at t = 0.1 H²ρ/η", "(series)", f"{e:.1e}", "ok" if e <= 1e-4 else "FAIL"])
        d = r4["power_law_inertia"]["n0.3"]
        rows.append(["Fig 6", "n = 0.3 at ρ = 1000, γ̇_R = 100: inertia", "not discussed",
                     f"+{100 * d['deviation_from_eq9'][-1]:.1f} % (Re_R = {d['reynolds_rim'][-1]:.0f})", "note"])
    for n in range(5, 10):
        r = load(n)
        if r and isinstance(r.get("summary"), list):
            rows.extend(r["summary"])
    return rows


def reproduce(out: Path, full: bool, lessons=None, seed: int = 0) -> int:
    chosen = lessons or sorted(_optional_lessons())
    t0 = time.perf_counter()
    for n in chosen:
        print(f"\n=== lesson {n}: {_optional_lessons().get(n, '')}")
        argv = ["--out", str(out / f"lesson{n}"), "--seed", str(seed)] + ([] if full else ["--quick"])
        importlib.import_module(f"primer.lesson{n}").run(argv)
    rows = _summary(out)
    print_table(f"primer reproduce ({'full' if full else 'quick'}) — {time.perf_counter() - t0:.0f} s, output in {out}",
                ["figure", "quantity", "paper", "primer", "status"], rows)
    (out / "summary.json").write_text(json.dumps(
        [dict(zip(["figure", "quantity", "paper", "primer", "status"], r)) for r in rows], indent=2, ensure_ascii=False))
    from .report import write_html_report
    page = write_html_report(out, rows, {n: _optional_lessons().get(n, "") for n in chosen},
                             time.perf_counter() - t0, "full" if full else "quick")
    print(f"  report: {page}")
    return 1 if any(r[-1] == "FAIL" for r in rows) else 0


#: subcommands whose arguments are parsed by their own module's ``main(argv)``
TOOLS = {"check": ("primer.exercises.grader", "grade your solutions of a lesson's exercises"),
         "sweep": ("primer.sweep", "run a grid of coupled cases from a TOML file (local processes or Dask)"),
         "export": ("primer.export", "write the rheometer case as an OpenFOAM case and a LIGGGHTS input")}


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv and argv[0] in TOOLS:
        return importlib.import_module(TOOLS[argv[0]][0]).main(argv[1:])
    p = argparse.ArgumentParser(prog="primer", description="CFD-DEM primer: reproduce the paper, run lessons. "
                                "Without a subcommand: `primer reproduce` at the quick default.")
    p.add_argument("--out", type=Path, default=Path("primer-output"), help="output folder (default: %(default)s)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default: %(default)s)")
    p.add_argument("--full", action="store_true", help="the paper's full parameters (slower)")
    p.add_argument("--quick", action="store_true", help="the quick default")
    sub = p.add_subparsers(dest="command")
    rp = sub.add_parser("reproduce", help="run every lesson and print the paper-vs-primer table (default)")
    rp.add_argument("--full", action="store_true", help="the paper's full parameters (slower)")
    rp.add_argument("--quick", action="store_true", help="the quick default (the opposite of --full)")
    lp = sub.add_parser("lesson", help="run one lesson")
    lp.add_argument("number", type=int, choices=sorted(_optional_lessons()))
    lp.add_argument("--quick", action="store_true")
    for name, (_, text) in TOOLS.items():   # listed in --help; dispatched above
        sub.add_parser(name, help=f"{text} (see `primer {name} --help`)", add_help=False)
    for q in (rp, lp):
        q.add_argument("--out", type=Path, default=Path("primer-output"), help="output folder (default: %(default)s)")
        q.add_argument("--seed", type=int, default=0, help="random seed (default: %(default)s)")
    args = p.parse_args(argv)
    if args.command in (None, "reproduce"):
        out = getattr(args, "out", Path("primer-output"))
        full = getattr(args, "full", False)
        return reproduce(out, full, seed=getattr(args, "seed", 0))
    if args.command == "lesson":
        importlib.import_module(f"primer.lesson{args.number}").run(
            ["--out", str(args.out / f"lesson{args.number}"), "--seed", str(args.seed)] + (["--quick"] if args.quick else []))
        return 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
