"""Lesson 9 — beyond the paper: relative viscosity against theory, and what lubrication changes.

Run: ``python -m primer.lesson9 [--out DIR] [--quick]``. Every case runs to a steady torque by the rule of
:func:`~primer.coupling.rheometer.run_to_steady_state` on the sector of lesson 8, and its verdict is tested
as lesson 8's are (continued to twice its time); η_r = T / T(φ = 0) at
100 1/s, without and with the squeeze lubrication of :mod:`primer.coupling.lubrication` (at each cut-off
h_max/a of ``cutoffs``), and with the full lubrication of :mod:`primer.dem.lubrication` — squeeze, shear and
rotation between pairs and between the particles and the plates and rim (at each cut-off of
``full_cutoffs``). Each steady squeeze-only case is then continued for ``budget_strain`` rim strain units
with the power budget of :class:`~primer.coupling.budgets.PowerBudget`: where the motor's power goes, and
who pays for the films' dissipation (the budgets carry the squeeze term only).
"""
from __future__ import annotations

import math
import sys
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

import numpy as np

from . import analytic
from .coupling.budgets import PowerBudget
from .coupling.rheometer import CONTACT_RELAXATION_STRAIN, CONTACT_SHARE, refuse_within_relaxation
from .coupling.case import SuspensionCase
from .geometry import ParallelPlate
from ._lesson import figure, lesson_main, print_table, save
from .reference import PAPER_INCREASE_AT_100

TITLE = "Beyond the paper: relative viscosity"
PARAMETERS = {"quick": dict(rate=100.0, phis=[0.10, 0.30], sector=8, t_end=0.8, workers=2, cutoffs=[0.05, 0.5],
                            full_cutoffs=[0.05], full_t_end=0.3, budget_strain=5.0),
              # (full_t_end: the full films' t_end [s]; None: t_end)
              "full": dict(rate=100.0, phis=[0.05, 0.10, 0.20, 0.30], sector=8, t_end=4.0, workers=2,
                           cutoffs=[0.05, 0.5], full_cutoffs=[0.05, 0.5], full_t_end=None, budget_strain=40.0),
              # the notebook's run (notebooks/lesson9.py): one φ with and without lubrication against the pure
              # fluid, 0.05 s on a wedge of 2π/32 — about a minute, far from steady; never the lesson's result
              "notebook": dict(rate=100.0, phis=[0.10], sector=32, t_end=0.05, workers=2, cutoffs=[0.05],
                               full_cutoffs=[], full_t_end=None, budget_strain=0.0)}
DEFAULT_CUTOFF = 0.05
"""The squeeze force's default cut-off h_max/a (:class:`~primer.coupling.case.SuspensionCase`); the page's
"lubrication" column. A larger cut-off makes the films act over a wider gap: the strong case."""
BUDGET_TERMS = ("motor_fluid", "motor_contact", "motor_total", "viscous_dissipation", "drag_dissipation",
                "contact_dissipation_residual", "lubrication_dissipation", "eps_gradient_work", "pressure_work",
                "pressure_viscous_work", "buoyancy_work", "gravity_work", "fluid_ke_rate", "particle_ke_rate",
                "elastic_energy_rate", "backward_euler_dissipation", "fluid_closure")
"""The power-budget terms the lesson keeps [W] (:class:`~primer.coupling.budgets.PowerBudget`)."""
SUMMARY = "summary"


def _run_case(fields: dict, budget_strain: float = 0.0, failures=None) -> dict:
    """One case to a steady torque; a steady case with particles is then continued for ``budget_strain``
    rim strain units with the power budget, whose batch-mean terms [W] go to ``res["power"]``. A DEM run
    that stops leaves its checkpoint in ``failures`` (a folder; None: the working folder)."""
    from .coupling.rheometer import run_to_steady_state
    case = SuspensionCase(**fields)
    name = (f"dem-failure_phi{case.phi:.2f}_" + (f"{case.lubrication_model}{case.lubrication_cutoff:g}"
                                                 if case.lubrication else "dry"))
    # a verdict that moves at twice its time searches on
    res, _, sim = run_to_steady_state(case, verify=True, failure_dir=failures, failure_name=name)
    # a verdict made while the plate contacts' torque still relaxes does not hold (lesson 8, the long run)
    refuse_within_relaxation(res)
    if res["steady"] and sim.n and budget_strain > 0 and case.lubrication_model == "squeeze":
        power = PowerBudget(t_start=sim.time)
        t0 = sim.time
        sim.run(t_end=t0 + budget_strain / case.shear_rate, trackers=(power,))
        got = power.result()
        res["power"] = {k: got[k] for k in BUDGET_TERMS} | {"from": t0, "to": sim.time, "n_samples": got["n_samples"]}
    return res


def _label(phi: float, cutoff, model: str = "squeeze") -> str:
    """The page key of a case: "0.30", "0.30_lub" (squeeze, the default cut-off), "0.30_lub0.5", "0.30_full"
    (the full lubrication at the default cut-off), "0.30_full0.5"."""
    if cutoff is None:
        return f"{phi:.2f}"
    return f"{phi:.2f}_" + ("lub" if model == "squeeze" else model) + ("" if cutoff == DEFAULT_CUTOFF else f"{cutoff:g}")


def _variants(params) -> list:
    """(model, cutoff) of each variant: (None, None) without lubrication, then the squeeze and full cut-offs."""
    return ([(None, None)] + [("squeeze", c) for c in params["cutoffs"]]
            + [("full", c) for c in params.get("full_cutoffs", [])])


def _full_time_words(cases: list, full_t_end: float) -> str:
    """Whether the full films' time can hold a tested verdict: the steady rule's minimum time, doubled."""
    from .coupling.rheometer import steady_min_time
    need = max((2 * steady_min_time(SuspensionCase(**c)) for c in cases if c.get("lubrication_model") == "full"),
               default=0.0)
    if full_t_end >= need:
        return "long enough for a tested verdict"
    return f"shorter than the {need:.2g} s a tested verdict needs: they cannot be steady in this run"


def compute(params: dict, seed: int = 0, out=None) -> dict:
    """η_r(φ) with and without lubrication against Einstein, Batchelor and Krieger–Dougherty. A DEM run
    that stops leaves its checkpoint in ``out`` (the lesson's folder; None: the working folder)."""
    failures = None if out is None else str(Path(out).resolve())
    base = dict(shear_rate=params["rate"], sector=params["sector"], t_end=params["t_end"], seed=seed)
    # the full films are the dearest cases by far: the quick run gives them a shorter time (``full_t_end``)
    full_t_end = params.get("full_t_end") or params["t_end"]
    cases = [base | dict(phi=0.0)] + [base | dict(phi=phi) | ({} if c is None else dict(
        lubrication=True, lubrication_cutoff=c, lubrication_model=model)) | (
        dict(t_end=full_t_end) if model == "full" else {})
        for phi in params["phis"] for model, c in _variants(params)]
    with ProcessPoolExecutor(max_workers=params["workers"], mp_context=get_context("spawn")) as pool:
        # the longest cases (dense, full lubrication) are listed last: handed out first, they end no later
        results = list(pool.map(_run_case, cases[::-1], [params["budget_strain"]] * len(cases),
                                [failures] * len(cases)))[::-1]
    ref, rows = results[0], []
    T0, e0 = ref["total_torque"], ref["total_torque_error"]
    c0 = SuspensionCase(**cases[0])
    P0 = T0 * ParallelPlate(c0.plate_radius, c0.gap).angular_velocity(c0.shear_rate)   # the pure fluid's motor power [W]
    for case, res in zip(cases[1:], results[1:]):
        cutoff = case.get("lubrication_cutoff")              # None: no lubrication
        model = case.get("lubrication_model")
        steady = res["steady"] and ref["steady"]
        eta = res["total_torque"] / T0
        err = eta * math.hypot(res["total_torque_error"] / res["total_torque"], e0 / T0)
        eta_m = res["motor_torque"] / ref["motor_torque"]
        err_m = eta_m * math.hypot(res["motor_torque_error"] / res["motor_torque"],
                                   ref["motor_torque_error"] / ref["motor_torque"])
        rows.append({"phi": case["phi"], "lubrication": cutoff is not None, "cutoff": cutoff, "model": model,
                     "label": _label(case["phi"], cutoff, model), "steady": steady,
                     "relative_viscosity": eta, "error": err,
                     "motor_relative_viscosity": eta_m, "motor_error": err_m, "fluid_part": res["fluid_torque"] / T0,
                     "contact_part": res["contact_torque"] / T0, "max_overlap": res["max_overlap"],
                     "wall_lubrication_part": res.get("lubrication_torque", 0.0) / T0,
                     "t_end": res["t_end"], "strain_units": res["strain_units"], "wall_seconds": res["wall_seconds"],
                     "power": res.get("power"), "within_relaxation": res.get("within_relaxation")})
    theory = {f"{phi:.2f}": {"einstein": float(analytic.relative_viscosity_einstein(phi)),
                             "batchelor": float(analytic.relative_viscosity_batchelor(phi)),
                             "krieger_dougherty": float(analytic.relative_viscosity_krieger_dougherty(phi))}
              for phi in params["phis"]}
    power = _power_shares(rows, P0)
    verdicts = _verdicts(rows, power)
    ns = "not steady"
    page = {"eta": {r["label"]: (r["relative_viscosity"] if r["steady"] else ns) for r in rows},
            "eta_2se": {r["label"]: (2 * r["error"] if r["steady"] else ns) for r in rows},
            "eta_motor": {r["label"]: (r["motor_relative_viscosity"] if r["steady"] else ns) for r in rows},
            "eta_motor_2se": {r["label"]: (2 * r["motor_error"] if r["steady"] else ns) for r in rows},
            "motor_over_plate_stress_phi0": ref["motor_torque"] / ref["total_torque"],
            "contact": {r["label"]: (r["contact_part"] if r["steady"] else ns) for r in rows},
            "plate_lubrication": {r["label"]: (r["wall_lubrication_part"] if r["steady"] else ns) for r in rows},
            "power": _power_page(rows, power), "motor_power_phi0": P0, "verdict": verdicts,
            "theory": theory, "paper": {f"{p:.2f}": 1 + v for p, v in PAPER_INCREASE_AT_100.items()},
            "full_t_end": full_t_end, "full_t_end_words": _full_time_words(cases, full_t_end),
            "within_relaxation_words": _relaxation_words(rows), "contact_share": CONTACT_SHARE,
            "contact_relaxation_strain": CONTACT_RELAXATION_STRAIN}
    summary = [dict(figure="beyond", quantity=f"η_r at φ = {r['phi']:.2f}" + ("" if r["cutoff"] is None else
                                                                               f" + {_short(r)} (h_max = {r['cutoff']:g}a)"),
                    paper=f"K–D {theory[format(r['phi'], '.2f')]['krieger_dougherty']:.2f}",
                    primer=f"{r['relative_viscosity']:.4f} ± {2 * r['error']:.4f}" if r["steady"] else ns,
                    mesh=f"M1, sector 2π/{params['sector']}",
                    time=f"{r['t_end']:.2f} s = {r['strain_units']:.0f} strain units",
                    status="note" if r["steady"] else "NOT STEADY") for r in rows]
    return {"parameters": params, "reference": ref, "runs": rows, "theory": theory, "power": power, "page": page,
            "summary": summary}


def _change_word(change: float, error: float, up: str, down: str) -> str:
    if not (math.isfinite(change) and math.isfinite(error)):
        return "cannot be compared (a case is not steady)"
    if abs(change) <= 2 * error:
        return "is unchanged within two standard errors"
    return up if change > 0 else down


def _verdicts(rows, power) -> dict:
    """For each lubricated steady case, in words the page can quote (no numbers): does the plate-stress
    torque rise against the same φ without lubrication, and does the motor's power (two standard errors)."""
    plain = {r["phi"]: r for r in rows if r["cutoff"] is None}
    out = {}
    for r in rows:
        b = plain.get(r["phi"])
        if r["cutoff"] is None or b is None:
            continue
        ok = r["steady"] and b["steady"]
        d = r["relative_viscosity"] - b["relative_viscosity"] if ok else float("nan")
        e = math.hypot(r["error"], b["error"]) if ok else float("nan")
        p = power.get(r["label"], {})
        out[r["label"]] = {
            "plate_torque": _change_word(d, e, "rises", "falls"),
            "motor_power": (_change_word(p.get("change_motor_total", float("nan")),
                                         p.get("change_motor_total_error", float("nan")), "rises", "falls")
                            if r.get("model", "squeeze") == "squeeze" else
                            "is not in the budgets (they carry the squeeze term only)")}
    return out


def _power_shares(rows, P0) -> dict:
    """Each steady case's power terms over the pure fluid's motor power P0 = T0 Ω, with standard errors,
    and for a lubricated case the changes against the same φ without lubrication ("change_*"): the
    motor's extra power set beside the films' dissipation and the other terms' changes."""
    out = {}
    plain = {r["phi"]: r for r in rows if r["cutoff"] is None and r["steady"] and r["power"]}
    for r in rows:
        if not (r["steady"] and r["power"]):
            continue
        p = r["power"]
        d = {k: p[k]["mean"] / P0 for k in BUDGET_TERMS} | {k + "_error": p[k]["error"] / P0 for k in BUDGET_TERMS}
        base = plain.get(r["phi"])
        if r["cutoff"] is not None and base is not None:
            for k in BUDGET_TERMS:
                d["change_" + k] = (p[k]["mean"] - base["power"][k]["mean"]) / P0
                d["change_" + k + "_error"] = math.hypot(p[k]["error"], base["power"][k]["error"]) / P0
        out[r["label"]] = d
    return out


def _power_page(rows, power) -> dict:
    """The page's power terms: every case's, with a word where a number cannot be (a case that is not
    steady, the full lubrication that the budgets do not carry, a change whose reference is not steady)."""
    keys = [k + e for k in BUDGET_TERMS for e in ("", "_error")]
    out = {}
    for r in rows:
        if r["label"] in power:
            got = dict(power[r["label"]])
            if r["cutoff"] is not None:
                for k in keys:
                    got.setdefault("change_" + k, "cannot be compared (the case without lubrication is not steady)")
            out[r["label"]] = got
            continue
        why = ("not in the budgets (the full lubrication)" if r["steady"] and r.get("model") == "full" else "not steady")
        out[r["label"]] = {k: why for k in keys} | {"change_" + k: why for k in keys}
    return out


VARIANT_STYLE = {(None, None): ("o", "C0"), ("squeeze", DEFAULT_CUTOFF): ("s", "C1"), ("squeeze", 0.5): ("D", "C2"),
                 ("full", DEFAULT_CUTOFF): ("v", "C3"), ("full", 0.5): ("^", "C4")}


def _relaxation_words(rows) -> str:
    """Which cases' verdicts were refused within the contacts' relaxation, in words (no numbers)."""
    refused = [f"φ = {r['phi']:.2f} with {_variant(r['cutoff'], r['model'])}" for r in rows if r["within_relaxation"]]
    if not refused:
        return "no verdict of this run is refused so"
    return "this run's verdicts refused so are those of " + "; ".join(refused)


def _short(r) -> str:
    return "lub." if r.get("model", "squeeze") == "squeeze" else "full lub."


def _variant(cutoff, model="squeeze") -> str:
    if cutoff is None:
        return "no lubrication"
    what = "lubrication" if model in (None, "squeeze") else "full lubrication (pairs + walls)"
    return f"{what}, h_max = {cutoff:g}a"


def plot(results: dict, out) -> None:
    rows = results["runs"]
    variants = _variants(results["parameters"])
    phi_line = np.linspace(0, 0.4, 81)
    fig, ax = figure(figsize=(6, 4.5))
    ax.plot(phi_line, analytic.relative_viscosity_einstein(phi_line), "k-", label="Einstein 1 + 2.5φ")
    ax.plot(phi_line, analytic.relative_viscosity_batchelor(phi_line), "k--", label="Batchelor 1 + 2.5φ + 6.2φ²")
    ax.plot(phi_line, analytic.relative_viscosity_krieger_dougherty(phi_line), "k:", label="Krieger–Dougherty, φ_m = 0.64")
    top = 3.2
    for n, (model, cut) in enumerate(variants):
        mark, c = VARIANT_STYLE.get((model, cut), ("P", f"C{n + 5}"))
        for r in rows:
            if r["cutoff"] != cut or r.get("model") != model:
                continue
            x, eta = r["phi"] + 0.006 * (n - 1), r["relative_viscosity"]
            colour = c if r["steady"] else "0.6"
            if eta > top:
                # off the scale: an arrow at the top edge, with its value
                ax.plot(x, top - 0.08, "^", color=colour, ms=8)
                ax.annotate(f"{eta:.1f}", (x, top - 0.08), xytext=(7, -4), textcoords="offset points",
                            fontsize=8, color=colour, zorder=5,
                            bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.9))
            else:
                ax.errorbar(x, eta, yerr=2 * r["error"], fmt=mark, color=colour, mfc="none")
        ax.plot([], [], mark, color=c, mfc="none", label=f"primer, {_variant(cut, model)} (steady, ± 2 SE)")
    if any(not r["steady"] for r in rows):
        ax.plot([], [], "o", color="0.6", mfc="none", label="grey: not steady (no result)")
    if any(r["relative_viscosity"] > top for r in rows):
        ax.plot([], [], "^", color="0.3", label="off the scale (value beside it)")
    ax.plot(list(PAPER_INCREASE_AT_100), [1 + v for v in PAPER_INCREASE_AT_100.values()], "r*", ms=11,
            label="paper (CFDEM), γ̇ = 100 1/s")
    ax.set(xlabel="particle volume fraction φ", ylabel="relative viscosity T/T(φ = 0)",
           title=f"Relative viscosity at γ̇_R = {results['parameters']['rate']:g} 1/s", ylim=(0.9, top))
    ax.legend(fontsize=7, loc="upper left")
    save(fig, out, "lesson9_relative_viscosity.png")
    power = results["power"]
    if power:
        _plot_power(rows, power, out)


POWER_SINKS = ((1, "viscous_dissipation", "fluid viscous Φ = ∫ετ:∇u", "C0"),
               (1, "eps_gradient_work", "ε-gradient work ∫(τ·∇ε)·u", "C9"),
               (1, "drag_dissipation", "drag Σβ|ũ − v|²", "C1"),
               (-1, "pressure_viscous_work", "−(work of −V∇p − V∇·τ on the particles)", "C4"),
               (1, "contact_dissipation_residual", "contact damping + friction", "C3"),
               (1, "lubrication_dissipation", "lubrication films", "C2"))
"""Where the motor's power goes at a steady state (sign, term, label, colour): with the storage terms
(zero on average) and the fluid side's closure these add up to the motor's T Ω (primer.coupling.budgets)."""


def _plot_power(rows, power, out) -> None:
    """Left: where the motor's power goes, per steady case, over the pure fluid's motor power (stacked
    sinks; the motor's total as a diamond, ± 2 SE). Right: for each lubricated case, the change of each
    term against the same φ without lubrication (± 2 SE): who pays for the films."""
    sel = [r for r in rows if r["label"] in power]
    changed = [r for r in sel if "change_motor_total" in power[r["label"]]]
    fig, axes = figure(ncols=2 if changed else 1, figsize=(11 if changed else 6.5, 0.5 * len(sel) + 2.6))
    ax = axes[0] if changed else axes
    y = np.arange(len(sel))
    left = np.zeros(len(sel))
    for sign, key, name, c in POWER_SINKS:
        w = sign * np.array([power[r["label"]][key] for r in sel])
        ax.barh(y, w, left=left, color=c, label=name, height=0.6)
        left += w
    ax.errorbar([power[r["label"]]["motor_total"] for r in sel], y,
                xerr=[2 * power[r["label"]]["motor_total_error"] for r in sel], fmt="kD", ms=5, label="motor T Ω")
    ax.set_yticks(y, [f"φ = {r['phi']:.2f}, {_variant(r['cutoff'], r.get('model'))}" for r in sel], fontsize=8)
    ax.set(xlabel="power / P₀ (the pure fluid's motor power T₀Ω)", title="Where the motor's power goes")
    ax.invert_yaxis()
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.18), ncol=2)
    if changed:
        bx = axes[1]
        keys = [("motor_total", "motor T Ω", "k")] + [(k, n, c) for _, k, n, c in POWER_SINKS if k != "eps_gradient_work"]
        h = 0.8 / len(keys)
        yc = np.arange(len(changed))
        for n, (key, name, c) in enumerate(keys):
            sign = -1 if key == "pressure_viscous_work" else 1
            v = [sign * power[r["label"]]["change_" + key] for r in changed]
            e = [2 * power[r["label"]]["change_" + key + "_error"] for r in changed]
            bx.barh(yc + (n - (len(keys) - 1) / 2) * h, v, height=h, xerr=e, color=c, capsize=2,
                    label=name if key == "motor_total" else None)
        bx.axvline(0, color="0.3", lw=0.8)
        bx.set_yticks(yc, [f"φ = {r['phi']:.2f},\n{_variant(r['cutoff'], r.get('model'))}" for r in changed],
                      fontsize=8)
        bx.yaxis.tick_right()
        bx.set(xlabel="change against no lubrication / P₀ (± 2 SE)",
               title="Who pays for the films (bars in the left panel's order)")
        bx.invert_yaxis()
        bx.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.18))
    save(fig, out, "lesson9_power_budget.png")


def report(results: dict) -> None:
    th = results["theory"]
    print_table("Lesson 9: relative viscosity T/T0", ["φ", "lubrication", "η_r", "± (SE)", "η_r (motor)", "± (SE)",
                                                     "steady", "fluid", "contact", "plate lub.", "Einstein",
                                                     "Batchelor", "K–D"],
                [[r["phi"], _variant(r["cutoff"], r.get("model")), r["relative_viscosity"], r["error"],
                  r["motor_relative_viscosity"], r["motor_error"],
                  "yes" if r["steady"] else "NOT STEADY", r["fluid_part"], r["contact_part"],
                  r.get("wall_lubrication_part", 0.0),
                  th[f"{r['phi']:.2f}"]["einstein"], th[f"{r['phi']:.2f}"]["batchelor"],
                  th[f"{r['phi']:.2f}"]["krieger_dougherty"]] for r in results["runs"]])
    power = results["power"]
    keys = ("motor_total", "viscous_dissipation", "drag_dissipation", "contact_dissipation_residual",
            "lubrication_dissipation", "fluid_closure")
    print_table("Lesson 9: power budget over P0 = T0 Ω (steady window)", ["case"] + list(keys),
                [[lab] + [f"{v[k]:.5f} ± {v[k + '_error']:.5f}" for k in keys] for lab, v in power.items()])
    changes = {lab: v for lab, v in power.items() if "change_motor_total" in v}
    if changes:
        print_table("Lesson 9: lubrication against the same φ without it, over P0", ["case"] + list(keys[:5]),
                    [[lab] + [f"{v['change_' + k]:+.5f} ± {v['change_' + k + '_error']:.5f}" for k in keys[:5]]
                     for lab, v in changes.items()])


def run(argv=None) -> dict:
    return lesson_main(sys.modules[__name__], argv)


if __name__ == "__main__":
    run()
