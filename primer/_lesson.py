"""Plumbing shared by the runnable lessons: command line, output folder, results.json, tables, plots."""
from __future__ import annotations

import argparse
import inspect
import json
import math
import time
from pathlib import Path

import numpy as np


def parse_args(lesson: int, description: str, argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog=f"python -m primer.lesson{lesson}", description=description)
    p.add_argument("--out", type=Path, default=Path("primer-output") / f"lesson{lesson}",
                   help="output folder for figures and results.json (default: %(default)s)")
    p.add_argument("--quick", action="store_true", help="fewer meshes / shear rates, for a fast check")
    p.add_argument("--seed", type=int, default=0, help="random seed (lessons with random input)")
    args = p.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    return args


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, (np.floating, float)):
        return None if not math.isfinite(float(x)) else float(x)
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (np.bool_,)):
        return bool(x)
    return x


def write_results(out: Path, results: dict) -> Path:
    """Write ``results.json`` (NaN/inf become null) and return its path; ``results["figure_data"]`` (a
    flat dict of arrays that only the figures need) goes to ``figure_data.npz`` beside it."""
    out = Path(out)
    path = out / "results.json"
    figure_data = results.get("figure_data")
    numbers = {k: v for k, v in results.items() if k != "figure_data"}
    path.write_text(json.dumps(_jsonable(numbers), indent=2, ensure_ascii=False) + "\n")
    if figure_data is not None:
        np.savez_compressed(out / "figure_data.npz", **{k: np.asarray(v) for k, v in figure_data.items()})
    return path


def run_shaped(module, out: Path, quick: bool = True, seed: int = 0) -> dict:
    """Run a lesson in the lesson shape (see :mod:`primer.registry`): compute with its quick or full
    parameters, write ``results.json``, draw the figures from the results, print its tables."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    params = module.PARAMETERS["quick" if quick else "full"]
    # a lesson that keeps files beside its results (lesson 11's sweep cases; 8 and 9's checkpoints of a DEM run
    # that stops) takes the output folder as ``out``
    takes_out = "out" in inspect.signature(module.compute).parameters
    results = module.compute(params, seed=seed, **({"out": out} if takes_out else {}))
    write_results(out, results)
    module.plot(results, out)
    if hasattr(module, "report"):
        module.report(results)
    return results


def lesson_main(module, argv=None) -> dict:
    """``python -m primer.lessonN [--out DIR] [--quick] [--seed S]`` for a lesson in the lesson shape."""
    name = module.__spec__.name if module.__name__ == "__main__" else module.__name__
    number = int(name.rsplit("lesson", 1)[-1])
    args = parse_args(number, (module.__doc__ or "").splitlines()[0], argv)
    return run_shaped(module, args.out, quick=args.quick, seed=args.seed)


def print_table(title: str, header: list, rows: list) -> None:
    """A plain aligned text table."""
    cells = [[str(h) for h in header]] + [[_fmt(c) for c in row] for row in rows]
    numeric = [all(isinstance(row[i], (int, float, np.number)) for row in rows) for i in range(len(header))]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    print(f"\n{title}")
    for k, r in enumerate(cells):
        print("  " + "  ".join(c.rjust(w) if num else c.ljust(w) for c, w, num in zip(r, widths, numeric)))
        if k == 0:
            print("  " + "  ".join("-" * w for w in widths))


def _fmt(c):
    if isinstance(c, (float, np.floating)):
        return f"{c:.4g}" if abs(c) >= 1e-3 or c == 0 else f"{c:.3e}"
    return str(c)


class Timer:
    def __enter__(self):
        self.t0 = time.perf_counter()
        return self

    def __exit__(self, *exc):
        self.seconds = time.perf_counter() - self.t0


def figure(nrows=1, ncols=1, **kw):
    """A matplotlib figure in the suite's style (Agg backend: works without a screen)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plt.rcParams.update({"font.size": 10, "axes.grid": True, "grid.alpha": 0.3, "legend.frameon": False,
                         "savefig.dpi": 130, "figure.dpi": 100})
    fig, axes = plt.subplots(nrows, ncols, **kw)
    return fig, axes


def save(fig, out: Path, name: str) -> Path:
    path = Path(out) / name
    fig.savefig(path, bbox_inches="tight")
    import matplotlib.pyplot as plt
    plt.close(fig)
    return path


def status(ok: bool) -> str:
    return "ok" if ok else "FAIL"
