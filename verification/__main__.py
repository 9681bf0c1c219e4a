"""``python -m verification [--quick] [--out DIR] [--site]``: run every study, print, plot, report.

Exit status 1 if any study fails (the report and the printed tables say which and by how much).
"""
from __future__ import annotations

import argparse
import shutil
import sys
import time
from pathlib import Path

import numpy as np

from . import collect_studies

ROOT = Path(__file__).resolve().parents[1]
SITE_PAGE = ROOT / "lessons" / "verification.md"          # the mkdocs site's "Verification" page
SITE_IMAGES = ROOT / "lessons" / "img" / "verification"


UNITS = {"L2(v)": "m^2.5/s", "H1(v)": "m^1.5/s", "L2(u)": "m^2.5/s", "H1(u)": "m^1.5/s",
         "L2(p − mean)": "Pa m^1.5", "L2(v) at t_end": "m^2.5/s", "L2(u) at t_end": "m^2.5/s",
         "L2(p − mean) at t_end": "Pa m^1.5", "RMS |Δũ|": "-"}


def _unit(norm: str) -> str:
    if norm.startswith("torque"):
        return "relative, -"
    if norm.startswith("max|e|") or norm.startswith("RMS rel") or norm.startswith("|Δ"):
        return "-"
    return UNITS.get(norm, "")


def _fmt_pairwise(row) -> str:
    return ", ".join(f"{p:.2f}" for p in row.pairwise)


def print_study(study) -> None:
    status = "PASS" if study.passed else "FAIL"
    print(f"\n== {study.title} [{status}, {study.seconds:.1f} s]")
    if study.rows:
        print(f"  {'solver':36s} {'norm':26s} {'observed':>9s} {'expected':>9s} {'dev':>7s}  result  pairwise")
        for row in study.rows:
            print(f"  {row.solver:36s} {row.norm:26s} {row.observed:9.3f} {row.expected:9.1f} {row.deviation:+7.3f}  "
                  f"{'pass' if row.passed else 'FAIL':6s}  {_fmt_pairwise(row)}")
    for check in study.checks:
        print(f"  {check.name:62s} {check.difference:10.3e} ≤ {check.bound:10.3e}  {'pass' if check.passed else 'FAIL'}")
    for note in study.notes:
        print(f"  note: {note}")


def plot_study(study, out: Path):
    """Log–log convergence plot with reference slopes (orders), or difference vs bound (checks)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if not study.rows and not study.checks and study.plot is None:
        return ""
    n_checks = len(study.checks) if (study.plot is None and not study.rows) else 0
    fig, ax = plt.subplots(figsize=(7.5 if n_checks > 12 else 6.4, max(4.6, 0.17 * n_checks + 1.2)), dpi=110)
    if study.plot is not None:
        study.plot(ax)
    elif study.rows:
        for k, row in enumerate(study.rows):
            color = f"C{k % 10}"
            ax.loglog(row.h, row.errors, "-", marker="osD^vx"[k % 6], mfc="none" if k % 2 else color, color=color,
                      label=f"{row.solver.replace('solve_swirl_transient ', '')}: {row.norm} [{_unit(row.norm)}], "
                            f"p = {row.observed:.2f}")
            # reference slope through the finest point, over the fitted range
            h = row.h[row.fit]
            ref = 0.5 * row.errors[row.fit][np.argmin(h)] * (h / h.min()) ** row.expected
            ax.loglog(h, ref, "--", color=color, lw=1.2, alpha=0.8)
            ax.annotate(f"{row.expected:g}", (h.max(), ref.max()), textcoords="offset points", xytext=(4, -4),
                        color=color, fontsize=8)
        var = study.rows[0].variable
        ax.set_xlabel("time step Δt [s]" if var == "Δt" else "cell size h [m]")
        ax.set_ylabel("error (norm and unit in legend)")
        ax.plot([], [], "k--", lw=1, label="reference slope = expected order (offset ×½)")
    else:
        names = [c.name.split(":")[0] for c in study.checks]      # the quantity is in the x label
        y = np.arange(len(names))
        values = np.array([[c.difference, c.bound] for c in study.checks], float)
        ax.barh(y - 0.2, values[:, 0], 0.4, label="measured")
        ax.barh(y + 0.2, values[:, 1], 0.4, label="bound")
        ax.set_yticks(y, names, fontsize=8 if len(names) <= 12 else 6.5)
        ax.set_ylim(len(names) - 0.5, -0.5)
        positive = values[values > 0]
        left = 0.0
        if positive.size and positive.max() / positive.min() > 30:
            ax.set_xscale("log")
            left = positive.min() / 10
            ax.set_xlim(left=left)
        for k in np.flatnonzero(values[:, 0] == 0):          # a zero-length bar is invisible: say it
            ax.annotate("0 (exact)", (left, y[k] - 0.2), xytext=(3, 0), textcoords="offset points",
                        va="center", fontsize=7, color="C0")
        ax.set_xlabel(study.check_label or "measured and bound [-]")
    ax.set_title(study.title, fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="lower right" if study.plot is None and not study.rows else "best")
    fig.tight_layout()
    name = f"{study.key}.png"
    fig.savefig(out / name)
    plt.close(fig)
    return name


def _md(text: str) -> str:
    return text.replace("|", "\\|")


def write_report(studies, path: Path, mode: str, elapsed: float, image_prefix: str = "") -> Path:
    failed = [s for s in studies if not s.passed]
    lines = ["# Verification", "",
             "Code verification of primer's solvers against exact answers (manufactured solutions, the spin-up "
             "series, Eqs 8–9), an independent finite-difference solver, and solution verification (GCI) on the "
             "paper's meshes; the coupled layer (the volume-averaged equations of set II, the fluid–particle "
             "forces, the kernel, the coupled step) against manufactured and closed-form answers. Generated by `python -m verification" + (" --quick" if mode == "quick" else "")
             + f"` ({mode} run, {elapsed:.0f} s); do not edit by hand.", "",
             "An order row passes when the observed order $p$ (least-squares slope of $\\log e$ against "
             "$\\log h$ over the fitted range) is within $\\pm 0.1$ of theory. Norms are $r$-weighted "
             "(the 3-D norms over the rheometer divided by $2\\pi$); the $H^1$ seminorm includes the hoop "
             "terms $e_\\theta^2/r^2$ (and $e_r^2/r^2$).", "",
             f"**{len(studies) - len(failed)} of {len(studies)} studies pass.**"
             + ("" if not failed else " Failing: " + ", ".join(f"`{s.key}`" for s in failed) + "."), "",
             "| study | result | time [s] |", "|---|---|---|"]
    lines += [f"| {_md(s.title)} | {'pass' if s.passed else '**FAIL**'} | {s.seconds:.1f} |" for s in studies]
    for s in studies:
        lines += ["", f"## {_md(s.title)}", "", s.description, ""]
        if s.rows:
            lines += ["| solver | norm | fitted range | observed $p$ | expected | deviation | pairwise orders | result |",
                      "|---|---|---|---|---|---|---|---|"]
            lines += [f"| {_md(r.solver)} | {_md(r.norm)} | {r.fit_range} | {r.observed:.3f} | {r.expected:.0f} | "
                      f"{r.deviation:+.3f} | {_fmt_pairwise(r)} | {'pass' if r.passed else '**FAIL**'} |" for r in s.rows]
            lines.append("")
        if s.checks:
            lines += ["| check | measured | bound | result |", "|---|---|---|---|"]
            lines += [f"| {_md(c.name)} | {c.difference:.3e} | {c.bound:.3e}{' = ' + _md(c.detail) if c.detail else ''} | "
                      f"{'pass' if c.passed else '**FAIL** (by a factor ' + format(c.difference / c.bound, '.2f') + ')'}"
                      f"{' — ' + _md(c.note) if c.note else ''} |"
                      for c in s.checks]
            lines.append("")
        for r in s.rows:
            if not r.passed:
                lines.append(f"**{r.solver}, {r.norm}: observed {r.observed:.3f}, expected {r.expected:.0f} "
                             f"(off by {r.deviation:+.3f}, tolerance ±{r.tolerance}).**")
        for note in s.notes:
            lines += [f"*Note.* {note}", ""]
        if s.figure:
            lines += [f"![{_md(s.title)}]({image_prefix}{s.figure})", ""]
        if s.markdown:
            lines += [s.markdown.strip(), ""]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines).rstrip() + "\n", encoding="utf-8")
    return path


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m verification", description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer meshes (≤ 60 s); the tests run this size")
    parser.add_argument("--out", default="verification-output", help="directory for report.md and the PNGs")
    parser.add_argument("--site", action="store_true",
                        help=f"also write the report to {SITE_PAGE} (images under {SITE_IMAGES})")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    results = []
    for run in collect_studies(args.quick):
        study = run()
        print_study(study)
        study.figure = plot_study(study, out)
        results.append(study)
    elapsed = time.perf_counter() - start
    mode = "quick" if args.quick else "full"
    report = write_report(results, out / "report.md", mode, elapsed, image_prefix="")
    if args.site:
        SITE_IMAGES.mkdir(parents=True, exist_ok=True)
        for study in results:
            if study.figure:
                shutil.copy(out / study.figure, SITE_IMAGES / study.figure)
        write_report(results, SITE_PAGE, mode, elapsed, image_prefix="img/verification/")
    failed = [s for s in results if not s.passed]
    print(f"\n{len(results) - len(failed)}/{len(results)} studies passed in {elapsed:.1f} s ({mode}); report: {report}")
    for s in failed:
        print(f"FAILED: {s.key} — {s.title}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
