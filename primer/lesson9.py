"""Lesson 9 — beyond the paper: relative viscosity against theory, and what lubrication changes.

Run: ``python -m primer.lesson9 [--out DIR] [--quick]``.
"""
from __future__ import annotations

import numpy as np

from . import analytic
from ._lesson import figure, parse_args, print_table, save, write_results
from .coupling.rheometer import SuspensionCase, run_to_steady_state
from .lesson8 import PAPER_INCREASE_AT_100


def run(argv=None) -> dict:
    args = parse_args(9, __doc__.splitlines()[0], argv)
    rate = 100.0
    t_end = 0.02 if args.quick else 0.1
    phis = (0.10, 0.30) if args.quick else (0.05, 0.10, 0.20, 0.30)
    base, _, _ = run_to_steady_state(SuspensionCase(phi=0.0, shear_rate=rate, t_end=t_end, seed=args.seed))
    T0 = base["total_torque"]
    rows = []
    for phi in phis:
        for lub in (False, True):
            res, _, _ = run_to_steady_state(SuspensionCase(phi=phi, shear_rate=rate, t_end=t_end, lubrication=lub, seed=args.seed))
            rows.append({"phi": phi, "lubrication": lub, "relative_viscosity": res["total_torque"] / T0,
                         "fluid_part": res["fluid_torque"] / T0, "contact_part": res["contact_torque"] / T0,
                         "error": res["total_torque_error"] / T0, "max_overlap": res["max_overlap"],
                         "wall_seconds": res["wall_seconds"]})

    phi_line = np.linspace(0, 0.4, 81)
    fig, ax = figure(figsize=(6, 4.5))
    ax.plot(phi_line, analytic.relative_viscosity_einstein(phi_line), "k-", label="Einstein 1 + 2.5φ")
    ax.plot(phi_line, analytic.relative_viscosity_batchelor(phi_line), "k--", label="Batchelor 1 + 2.5φ + 6.2φ²")
    ax.plot(phi_line, analytic.relative_viscosity_krieger_dougherty(phi_line), "k:", label="Krieger–Dougherty, φ_m = 0.64")
    for lub, mark, c in ((False, "o", "C0"), (True, "s", "C1")):
        sel = [r for r in rows if r["lubrication"] == lub]
        ax.errorbar([r["phi"] + (0.006 if lub else -0.006) for r in sel], [r["relative_viscosity"] for r in sel], yerr=[2 * r["error"] for r in sel],
                    fmt=mark, color=c, mfc="none", label=f"primer CFD-DEM{' + lubrication' if lub else ''}")
    ax.plot(list(PAPER_INCREASE_AT_100), [1 + v for v in PAPER_INCREASE_AT_100.values()], "r*", ms=11,
            label="paper (CFDEM), γ̇ = 100 1/s")
    ax.set(xlabel="particle volume fraction φ", ylabel="relative viscosity T/T(φ = 0)",
           title=f"Relative viscosity at γ̇_R = {rate:g} 1/s", ylim=(0.9, 3.2))
    ax.legend(fontsize=8)
    save(fig, args.out, "lesson9_relative_viscosity.png")

    theory = {f"{phi:.2f}": {"einstein": float(analytic.relative_viscosity_einstein(phi)),
                             "batchelor": float(analytic.relative_viscosity_batchelor(phi)),
                             "krieger_dougherty": float(analytic.relative_viscosity_krieger_dougherty(phi))}
              for phi in phis}
    summary = []
    for r in rows:
        key = f"{r['phi']:.2f}"
        lub = " + lub." if r["lubrication"] else ""
        summary.append(["beyond", f"η_r at φ = {key}{lub}", f"K–D {theory[key]['krieger_dougherty']:.2f}",
                        f"{r['relative_viscosity']:.3f}", "note"])
    results = {"rate": rate, "t_end": t_end, "reference_torque": T0, "runs": rows, "theory": theory, "summary": summary}
    write_results(args.out, results)
    print_table("Lesson 9: relative viscosity T/T0 at 100 1/s", ["φ", "lubrication", "η_r", "fluid", "contact", "±",
                                                                "Einstein", "Batchelor", "K–D"],
                [[r["phi"], str(r["lubrication"]), r["relative_viscosity"], r["fluid_part"], r["contact_part"], r["error"],
                  theory[f"{r['phi']:.2f}"]["einstein"], theory[f"{r['phi']:.2f}"]["batchelor"],
                  theory[f"{r['phi']:.2f}"]["krieger_dougherty"]] for r in rows])
    return results


if __name__ == "__main__":
    run()
