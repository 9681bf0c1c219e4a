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

from . import registry
from ._lesson import print_table

COLUMNS = ["figure", "quantity", "paper", "primer", "mesh", "simulated", "status"]


def _summary(out: Path, chosen=None) -> list:
    """The paper-vs-primer rows of every lesson, from the declared field of its results.json."""
    rows = []
    for lesson in registry.lessons():
        if chosen is None or lesson.number in chosen:
            rows += [list(r.values()) for r in lesson.summary(registry.load_results(out / lesson.name))]
    return rows


def reproduce(out: Path, full: bool, lessons=None, seed: int = 0) -> int:
    chosen = [registry.get(n) for n in lessons] if lessons else registry.lessons()
    t0 = time.perf_counter()
    for lesson in chosen:
        print(f"\n=== lesson {lesson.number}: {lesson.title}")
        t_lesson = time.perf_counter()
        lesson.run(out / lesson.name, quick=not full, seed=seed)
        registry.write_stamp(lesson.number, out / lesson.name, quick=not full, seed=seed)
        print(f"--- lesson {lesson.number}: {time.perf_counter() - t_lesson:.0f} s "
              f"({time.perf_counter() - t0:.0f} s since the start)", flush=True)
    rows = _summary(out, [l.number for l in chosen])
    print_table(f"primer reproduce ({'full' if full else 'quick'}) — {time.perf_counter() - t0:.0f} s, output in {out}",
                COLUMNS, rows)
    (out / "summary.json").write_text(json.dumps([dict(zip(COLUMNS, r)) for r in rows], indent=2, ensure_ascii=False))
    from .report import write_html_report
    page = write_html_report(out, rows, {l.number: l.title for l in chosen}, time.perf_counter() - t0,
                             "full" if full else "quick", COLUMNS)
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
    lp.add_argument("number", type=int, choices=[l.number for l in registry.lessons()])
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
        lesson = registry.get(args.number)
        lesson.run(args.out / lesson.name, quick=args.quick, seed=args.seed)
        return 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
