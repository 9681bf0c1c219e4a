"""Lesson 9 — beyond the paper: relative viscosity against theory, and what lubrication changes.

Run: ``python -m primer.lesson9 [--out DIR] [--quick]``. Every case runs to a steady torque by the rule of
:func:`~primer.coupling.rheometer.run_to_steady_state` on the sector of lesson 8; η_r = T / T(φ = 0) at
100 1/s, with and without the squeeze lubrication of :mod:`primer.coupling.lubrication`.
"""
from __future__ import annotations

import math
import sys
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context

import numpy as np

from . import analytic
from ._lesson import figure, lesson_main, print_table, save
from .reference import PAPER_INCREASE_AT_100

TITLE = "Beyond the paper: relative viscosity"
PARAMETERS = {"quick": dict(rate=100.0, phis=[0.10, 0.30], sector=8, t_end=1.5, workers=2),
              "full": dict(rate=100.0, phis=[0.05, 0.10, 0.20, 0.30], sector=8, t_end=4.0, workers=2),
              # the notebook's run (notebooks/lesson9.py): one φ with and without lubrication against the pure
              # fluid, 0.05 s on a wedge of 2π/32 — about a minute, far from steady; never the lesson's result
              "notebook": dict(rate=100.0, phis=[0.10], sector=32, t_end=0.05, workers=2)}
SUMMARY = "summary"


def _run_case(fields: dict) -> dict:
    from .coupling.case import SuspensionCase
    from .coupling.rheometer import run_to_steady_state
    res, _, _ = run_to_steady_state(SuspensionCase(**fields))
    return res


def compute(params: dict, seed: int = 0) -> dict:
    """η_r(φ) with and without lubrication against Einstein, Batchelor and Krieger–Dougherty."""
    base = dict(shear_rate=params["rate"], sector=params["sector"], t_end=params["t_end"], seed=seed)
    cases = [base | dict(phi=0.0)] + [base | dict(phi=phi, lubrication=lub) for phi in params["phis"]
                                      for lub in (False, True)]
    with ProcessPoolExecutor(max_workers=params["workers"], mp_context=get_context("spawn")) as pool:
        results = list(pool.map(_run_case, cases))
    ref, rows = results[0], []
    T0, e0 = ref["total_torque"], ref["total_torque_error"]
    for case, res in zip(cases[1:], results[1:]):
        steady = res["steady"] and ref["steady"]
        eta = res["total_torque"] / T0
        err = eta * math.hypot(res["total_torque_error"] / res["total_torque"], e0 / T0)
        rows.append({"phi": case["phi"], "lubrication": case["lubrication"], "steady": steady,
                     "relative_viscosity": eta, "error": err, "fluid_part": res["fluid_torque"] / T0,
                     "contact_part": res["contact_torque"] / T0, "max_overlap": res["max_overlap"],
                     "t_end": res["t_end"], "strain_units": res["strain_units"], "wall_seconds": res["wall_seconds"]})
    theory = {f"{phi:.2f}": {"einstein": float(analytic.relative_viscosity_einstein(phi)),
                             "batchelor": float(analytic.relative_viscosity_batchelor(phi)),
                             "krieger_dougherty": float(analytic.relative_viscosity_krieger_dougherty(phi))}
              for phi in params["phis"]}
    ns = "not steady"
    page = {"eta": {f"{r['phi']:.2f}" + ("_lub" if r["lubrication"] else ""): (r["relative_viscosity"] if r["steady"] else ns)
                    for r in rows},
            "eta_2se": {f"{r['phi']:.2f}" + ("_lub" if r["lubrication"] else ""): (2 * r["error"] if r["steady"] else ns)
                        for r in rows},
            "contact": {f"{r['phi']:.2f}" + ("_lub" if r["lubrication"] else ""): r["contact_part"] for r in rows},
            "theory": theory, "paper": {f"{p:.2f}": 1 + v for p, v in PAPER_INCREASE_AT_100.items()}}
    summary = [dict(figure="beyond", quantity=f"η_r at φ = {r['phi']:.2f}{' + lub.' if r['lubrication'] else ''}",
                    paper=f"K–D {theory[format(r['phi'], '.2f')]['krieger_dougherty']:.2f}",
                    primer=f"{r['relative_viscosity']:.4f} ± {2 * r['error']:.4f}" if r["steady"] else ns,
                    mesh=f"M1, sector 2π/{params['sector']}",
                    time=f"{r['t_end']:.2f} s = {r['strain_units']:.0f} strain units",
                    status="note" if r["steady"] else "NOT STEADY") for r in rows]
    return {"parameters": params, "reference": ref, "runs": rows, "theory": theory, "page": page, "summary": summary}


def plot(results: dict, out) -> None:
    rows = results["runs"]
    phi_line = np.linspace(0, 0.4, 81)
    fig, ax = figure(figsize=(6, 4.5))
    ax.plot(phi_line, analytic.relative_viscosity_einstein(phi_line), "k-", label="Einstein 1 + 2.5φ")
    ax.plot(phi_line, analytic.relative_viscosity_batchelor(phi_line), "k--", label="Batchelor 1 + 2.5φ + 6.2φ²")
    ax.plot(phi_line, analytic.relative_viscosity_krieger_dougherty(phi_line), "k:", label="Krieger–Dougherty, φ_m = 0.64")
    for lub, mark, c in ((False, "o", "C0"), (True, "s", "C1")):
        sel = [r for r in rows if r["lubrication"] == lub and r["steady"]]
        ax.errorbar([r["phi"] + (0.006 if lub else -0.006) for r in sel], [r["relative_viscosity"] for r in sel],
                    yerr=[2 * r["error"] for r in sel], fmt=mark, color=c, mfc="none",
                    label=f"primer CFD-DEM{' + lubrication' if lub else ''} (steady, ± 2 SE)")
    ax.plot(list(PAPER_INCREASE_AT_100), [1 + v for v in PAPER_INCREASE_AT_100.values()], "r*", ms=11,
            label="paper (CFDEM), γ̇ = 100 1/s")
    ax.set(xlabel="particle volume fraction φ", ylabel="relative viscosity T/T(φ = 0)",
           title=f"Relative viscosity at γ̇_R = {results['parameters']['rate']:g} 1/s", ylim=(0.9, 3.2))
    ax.legend(fontsize=8)
    save(fig, out, "lesson9_relative_viscosity.png")


def report(results: dict) -> None:
    th = results["theory"]
    print_table("Lesson 9: relative viscosity T/T0", ["φ", "lubrication", "η_r", "± (SE)", "steady", "fluid", "contact",
                                                     "Einstein", "Batchelor", "K–D"],
                [[r["phi"], str(r["lubrication"]), r["relative_viscosity"], r["error"], "yes" if r["steady"] else "NOT STEADY",
                  r["fluid_part"], r["contact_part"], th[f"{r['phi']:.2f}"]["einstein"],
                  th[f"{r['phi']:.2f}"]["batchelor"], th[f"{r['phi']:.2f}"]["krieger_dougherty"]] for r in results["runs"]])


def run(argv=None) -> dict:
    return lesson_main(sys.modules[__name__], argv)


if __name__ == "__main__":
    run()
