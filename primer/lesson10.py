"""Lesson 10 — Beyond unresolved CFD-DEM: a lubrication-resolved suspension in a Lees–Edwards cell and between plates.

Run: ``python -m primer.lesson10 [--out DIR] [--quick]``. Every case is sheared until its η_r is steady
(:meth:`primer.shearcell.ShearCell.run_to_steady_state`: the window's mean without drift and within
``rtol``, then the verdict tested by shearing on to twice the strain); a case that is not steady, or not
verified, is reported as such and never as a result. The second part puts the same model between two
plates (the rheometer's gap, locally) at the paper's H/d = 2.5 and wider, beside the unbounded cell.
"""
from __future__ import annotations

import math
import sys
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context

import numpy as np

from . import analytic
from ._lesson import figure, lesson_main, print_table, save
from .shearcell.study import CellCase, run_case      # imported here too, so the lesson's stamp holds the cell's code

TITLE = "A lubrication-resolved suspension"
PARAMETERS = {
    # quick: the full run's cells at twice its strain step (the check below tests that step against the
    # default one), sheared for half as long; minutes on two cores, verdicts by the same rules
    "quick": dict(phis=[0.3, 0.4, 0.5], frictions=[0.0, 1.0], n=400, min_strain=10.0, max_strain=40.0, rtol=0.02,
                  strain_step=4e-3, workers=2, checks=[dict(phi=0.4, friction=0.0, strain_step=2e-3)],
                  confinement=dict(phis=[0.3], gaps=[2.5, 5.0], sides=[20.0, 20.0], bulk_n=400,
                                   min_strain=40.0, max_strain=120.0, checks=[])),
    "full": dict(phis=[0.1, 0.2, 0.3, 0.4, 0.45, 0.5, 0.55], frictions=[0.0, 0.3, 1.0], n=500, min_strain=10.0,
                 max_strain=80.0, rtol=0.02, workers=2,
                 checks=[dict(phi=0.45, friction=0.0, strain_step=1e-3), dict(phi=0.45, friction=0.0, strain_step=4e-3),
                         dict(phi=0.45, friction=0.0, n=2000), dict(phi=0.5, friction=1.0, stiffness=1e5),
                         dict(phi=0.45, friction=0.0, h_max=0.25), dict(phi=0.45, friction=0.0, h_max=1.0)],
                 confinement=dict(phis=[0.3, 0.4], gaps=[2.5, 5.0, 10.0], sides=[28.0, 24.0, 20.0], bulk_n=500,
                                  min_strain=100.0, max_strain=400.0,
                                  checks=[dict(phi=0.3, plate_gap=2.5, side=36.0), dict(phi=0.3, plate_gap=2.5, seed=1),
                                          dict(phi=0.3, plate_gap=2.5, h_min=1e-2)])),
    # the notebook's run (notebooks/lesson10.py): one φ for one strain unit — far from steady, never a result
    "notebook": dict(phis=[0.3], frictions=[0.0], n=300, min_strain=0.5, max_strain=1.0, rtol=0.02, workers=1,
                     checks=[], confinement=None),
}
SUMMARY = "summary"
NUMERICAL = ("strain_step", "n", "stiffness")
"""Checks whose change must not move η_r (numerics); others (the lubrication cut-off) are model choices."""


def _case_fields(params: dict, phi: float, friction: float, seed: int, **over) -> dict:
    fields = dict(phi=phi, friction=friction, n=params["n"], seed=seed, min_strain=params["min_strain"],
                  max_strain=params["max_strain"], rtol=params["rtol"])
    if "strain_step" in params:                      # else CellCase's default
        fields["strain_step"] = params["strain_step"]
    fields.update(over)
    return fields


def _run(fields: dict) -> dict:
    return run_case(CellCase(**fields))


def _label(phi: float, friction: float) -> str:
    return f"{phi:.2f}_mu{friction:g}"


def compute(params: dict, seed: int = 0) -> dict:
    """Shear every (φ, μ) case and the checks to a steady η_r; compare with Boyer et al. (2011)."""
    main = [_case_fields(params, phi, mu, seed) for mu in params["frictions"] for phi in params["phis"]]
    checks = [_case_fields(params, c["phi"], c["friction"], seed, **{k: v for k, v in c.items()
                                                                     if k not in ("phi", "friction")})
              for c in params["checks"]]
    conf = params.get("confinement")
    conf_jobs = _confinement_jobs(conf, seed, params.get("strain_step")) if conf else []
    jobs = main + checks + conf_jobs
    if params["workers"] > 1:
        with ProcessPoolExecutor(max_workers=params["workers"], mp_context=get_context("spawn")) as pool:
            done = list(pool.map(_run, jobs[::-1]))[::-1]   # the longest (between plates) handed out first
    else:
        done = [_run(f) for f in jobs]
    fd = {}
    rows = []
    for k, res in enumerate(done[:len(main)]):
        c = res["case"]
        ok = bool(res["steady"] and res["verified"])
        state = "steady" if ok else ("not verified" if res["steady"] else "not steady")
        boyer = float(analytic.relative_viscosity_boyer(c["phi"]))
        parts = {p: res["parts"][p]["mean"] for p in ("fluid", "one_body", "lubrication", "contact")}
        rows.append(dict(phi=c["phi"], friction=c["friction"], label=_label(c["phi"], c["friction"]), steady=ok, state=state,
                         eta_r=res["eta_r"], error=res["standard_error"], strain=res["strain"],
                         steady_at=res["steady_at"], boyer=boyer, to_boyer=res["eta_r"] / boyer - 1.0, **parts,
                         normal=res["parts"]["pressure"]["mean"],
                         normal_boyer=float(analytic.normal_viscosity_boyer(c["phi"])),
                         contacts_per_particle=res["contacts_per_particle"], max_overlap=res["max_overlap"],
                         wall_seconds=res["wall_seconds"], ns_per_particle_step=res["ns_per_particle_step"],
                         cg_iterations=res["cg_iterations_per_step"]))
        fd[f"strain_{k}"] = np.asarray(res["series_strain"])
        fd[f"eta_{k}"] = np.asarray(res["series_eta_r"])
    by_label = {r["label"]: r for r in rows}
    ns = "not steady"
    check_rows = []
    for res in done[len(main):len(main) + len(checks)]:
        c = res["case"]
        base = by_label[_label(c["phi"], c["friction"])]
        changed = {k: c[k] for k in c if k not in ("phi", "friction", "seed", "min_strain", "max_strain", "rtol")
                   and c[k] != _default(k, params)}
        ok = bool(res["steady"] and res["verified"] and base["steady"])
        diff = res["eta_r"] - base["eta_r"]
        se = math.hypot(res["standard_error"], base["error"])
        numerical = any(k in NUMERICAL for k in changed)
        check_rows.append(dict(phi=c["phi"], friction=c["friction"], change=", ".join(f"{k} = {v:g}" for k, v in changed.items()),
                               kind="numerics" if numerical else "model", steady=ok, eta_r=res["eta_r"],
                               error=res["standard_error"], base=base["eta_r"], base_error=base["error"],
                               difference=diff, in_errors=diff / se if se > 0 else math.inf,
                               agrees=bool(ok and abs(diff) <= 2.0 * se), wall_seconds=res["wall_seconds"]))
    verdict = {}
    for r in rows:
        if r["phi"] < 0.4:
            continue
        if not r["steady"]:
            verdict[r["label"]] = f"{r['state']} (no comparison)"
        else:
            verdict[r["label"]] = ("within" if abs(r["to_boyer"]) <= 0.15 else "outside") + \
                f" 15 % of Boyer's fit ({100 * r['to_boyer']:+.0f} %)"
    friction_factor = {}
    for phi in params["phis"]:
        a, b = by_label.get(_label(phi, 0.0)), by_label.get(_label(phi, 1.0))
        if a and b:
            friction_factor[f"{phi:.2f}"] = (b["eta_r"] / a["eta_r"] if a["steady"] and b["steady"] else
                                             "(no factor: a case is not steady or not verified)")
    boyer_place = {}
    for phi in params["phis"]:
        a, b = by_label.get(_label(phi, 0.0)), by_label.get(_label(phi, 1.0))
        if not (a and b):
            continue
        if not (a["steady"] and b["steady"]):
            boyer_place[f"{phi:.2f}"] = "cannot be placed (a case is not steady or not verified)"
            continue
        lo, hi = sorted((a["eta_r"], b["eta_r"]))
        ref = float(analytic.relative_viscosity_boyer(phi))
        boyer_place[f"{phi:.2f}"] = ("lies between the frictionless and the frictional cell" if lo <= ref <= hi else
                                     "lies above both cells" if ref > hi else "lies below both cells")
    page = {"verdict": verdict, "friction_factor": friction_factor, "boyer_place": boyer_place,
            "eta": {r["label"]: (r["eta_r"] if r["steady"] else r["state"]) for r in rows},
            "eta_2se": {r["label"]: (2 * r["error"] if r["steady"] else "—") for r in rows},
            "to_boyer": {r["label"]: (r["to_boyer"] if r["steady"] else "—") for r in rows},
            "contact_share": {r["label"]: (r["contact"] / r["eta_r"] if r["steady"] else "—") for r in rows},
            "lubrication_share": {r["label"]: (r["lubrication"] / r["eta_r"] if r["steady"] else "—") for r in rows},
            "strain": {r["label"]: r["strain"] for r in rows},
            "boyer": {f"{p:.2f}": float(analytic.relative_viscosity_boyer(p)) for p in params["phis"]},
            "strain_step": _default("strain_step", params),
            "checks": [{"change": c["change"], "phi": c["phi"], "friction": c["friction"],
                        "eta": c["eta_r"] if c["steady"] else ns, "base": c["base"] if c["steady"] else ns,
                        "in_errors": c["in_errors"] if c["steady"] else ns} for c in check_rows]}
    summary = [dict(figure="beyond", quantity=f"η_r at φ = {r['phi']:.2f}, μ = {r['friction']:g} (Lees–Edwards cell)",
                    paper=f"Boyer 2011: {r['boyer']:.3g}",
                    primer=f"{r['eta_r']:.3g} ± {2 * r['error']:.2g}" if r["steady"] else r["state"],
                    mesh=f"{params['n']} spheres", time=f"{r['strain']:.0f} strain units",
                    status="note" if r["steady"] else r["state"].upper()) for r in rows]
    summary += [dict(figure="beyond", quantity=f"check at φ = {c['phi']:.2f}: {c['change']}", paper="η_r unchanged",
                     primer=(f"{c['difference']:+.3g} ({c['in_errors']:+.1f} SE)" if c["steady"] else ns),
                     mesh="—", time="—",
                     status=_check_status(c))
                for c in check_rows]
    out = {"parameters": params, "runs": rows, "checks": check_rows, "page": page, "summary": summary,
           "figure_data": fd}
    if conf:
        _confinement(out, conf, done[len(main) + len(checks):])
    return out


# ---------------------------------------------------------------------------------------------- the gap
def _plate_n(phi: float, gap: float, side: float) -> int:
    """Spheres of radius a in a gap of ``gap`` diameters with a lateral side of ``side`` radii, at φ."""
    return int(round(phi * side * side * 2.0 * gap / (4.0 / 3.0 * math.pi)))


def _confinement_jobs(conf: dict, seed: int, strain_step: float | None = None) -> list[dict]:
    """The plate cases (monodisperse, frictionless; the box's side in radii per gap), one unbounded cell per
    φ of the same spheres, then the checks; every case run to a verified steady state, tested from
    ``min_strain`` on (the layers between plates order over tens of strain units; the measurements behind
    that choice are in the project's notes, panel (b) of the figure shows each run's approach)."""
    base = dict(friction=0.0, size_ratio=1.0, seed=seed, min_strain=conf["min_strain"], max_strain=conf["max_strain"])
    if strain_step is not None:
        base["strain_step"] = strain_step
    side = dict(zip(conf["gaps"], conf["sides"]))
    jobs = [dict(base, phi=phi, n=_plate_n(phi, gap, side[gap]), plate_gap=gap)
            for phi in conf["phis"] for gap in conf["gaps"]]
    jobs += [dict(base, phi=phi, n=conf["bulk_n"]) for phi in conf["phis"]]
    for c in conf["checks"]:
        c = dict(c)
        width = c.pop("side", side[c["plate_gap"]])
        jobs.append(dict(base, n=_plate_n(c["phi"], c["plate_gap"], width), **c))
    return jobs


def _layer(profile: dict) -> dict:
    """What a rheologist reads off the profiles: the particles' own shear rate over the nominal one (slope of
    u_x against y, weighted by the counts; 1 for the affine profile, below 1 when the plates slip past the
    first layers, above 1 when the films drag the layers along), and the peak density of centres within
    2 a of a plate over their mean density in the reachable band [a, H − a] (1: no layering)."""
    y = np.asarray(profile["y"])
    dens = np.asarray(profile["number_density"])
    vel = np.asarray(profile["velocity"])
    gap = y[-1] + y[0]                                    # bin centres are symmetric about H/2
    ok = np.isfinite(vel) & (dens > 0)
    slope = np.polyfit(y[ok] / gap, vel[ok], 1, w=np.sqrt(dens[ok]))[0]
    near = (y < 2.0) | (y > gap - 2.0)
    reach = (y > 1.0) & (y < gap - 1.0)
    return {"particle_shear_rate": float(slope), "first_layer_density": float(dens[near].max() / dens[reach].mean())}


def _confinement(out: dict, conf: dict, done: list) -> None:
    """Rows, page keys and summary lines of the plate study (in place)."""
    ns = "not steady"
    n_main = len(conf["phis"]) * len(conf["gaps"])
    plates, bulk, checks = done[:n_main], done[n_main:n_main + len(conf["phis"])], done[n_main + len(conf["phis"]):]

    def row(res):
        c = res["case"]
        ok = bool(res["steady"] and res["verified"])
        r = dict(phi=c["phi"], gap=c["plate_gap"], n=c["n"], seed=c["seed"], h_min=c["h_min"], steady=ok,
                 state="steady" if ok else ("not verified" if res["steady"] else "not steady"), eta_r=res["eta_r"],
                 error=res["standard_error"], strain=res["strain"], wall_seconds=res["wall_seconds"],
                 wall=res["parts"]["wall"]["mean"] if res["parts"]["wall"] else math.nan,
                 contact=res["parts"]["contact"]["mean"], lubrication=res["parts"]["lubrication"]["mean"])
        if "profile" in res:
            r.update(profile=res["profile"], **_layer(res["profile"]))
        r.update(series_strain=res["series_strain"], series_eta_r=res["series_eta_r"])
        return r

    bulk_rows = {f"{r['phi']:.2f}": r for r in map(row, bulk)}
    rows = []
    for r in map(row, plates):
        b = bulk_rows[f"{r['phi']:.2f}"]
        both = r["steady"] and b["steady"]
        r.update(bulk=b["eta_r"], bulk_steady=b["steady"], ratio=r["eta_r"] / b["eta_r"] if both else math.nan,
                 ratio_error=(r["eta_r"] / b["eta_r"] * math.hypot(r["error"] / r["eta_r"], b["error"] / b["eta_r"])
                              if both else math.nan))
        rows.append(r)
    by_key = {(r["phi"], r["gap"]): r for r in rows}
    check_rows = []
    for res in checks:
        r = row(res)
        ref = by_key[(r["phi"], r["gap"])]
        changed = ", ".join(f"{k} = {res['case'][k]:g}" for k in ("n", "seed", "h_min")
                            if res["case"][k] != {"n": ref["n"], "seed": ref["seed"], "h_min": ref["h_min"]}[k])
        ok = r["steady"] and ref["steady"]
        se = math.hypot(r["error"], ref["error"])
        diff = r["eta_r"] - ref["eta_r"]
        r.update(change=changed, base=ref["eta_r"], difference=diff, in_errors=diff / se if ok and se > 0 else math.nan,
                 kind="model" if "h_min" in changed else "numerics", agrees=bool(ok and abs(diff) <= 2.0 * se))
        check_rows.append(r)
    key = lambda r: f"{r['phi']:.2f}_{r['gap']:g}"      # noqa: E731
    out["confinement"] = {"runs": rows, "bulk": list(bulk_rows.values()), "checks": check_rows}
    out["page"]["confinement"] = {
        "eta": {key(r): (r["eta_r"] if r["steady"] else r["state"]) for r in rows},
        "last": {key(r): r["eta_r"] for r in rows},
        "state": {key(r): r["state"] for r in rows},
        "eta_2se": {key(r): (2 * r["error"] if r["steady"] else "—") for r in rows},
        "ratio": {key(r): (r["ratio"] if np.isfinite(r["ratio"]) else ns) for r in rows},
        "ratio_2se": {key(r): (2 * r["ratio_error"] if np.isfinite(r["ratio"]) else "—") for r in rows},
        "effect": {key(r): ("cannot be compared (a case is not steady or not verified)" if not np.isfinite(r["ratio"])
                            else "the same as the unbounded cell's within two standard errors"
                            if abs(r["ratio"] - 1.0) <= 2 * r["ratio_error"] else
                            "above the unbounded cell's" if r["ratio"] > 1 else "below the unbounded cell's")
                   for r in rows},
        "wall_share": {key(r): (r["wall"] / r["eta_r"] if r["steady"] else "—") for r in rows},
        "shear_rate": {key(r): r["particle_shear_rate"] for r in rows},
        "particle_motion": {key(r): ("shear faster than the imposed rate (the films drag the layers along)"
                                     if r["particle_shear_rate"] > 1.0 else
                                     "shear slower than the imposed rate (the plates slip past the layers)")
                            for r in rows},
        "excess_times_gap": {key(r): ((r["eta_r"] - r["bulk"]) * r["gap"] if np.isfinite(r["ratio"]) else ns)
                             for r in rows},
        "first_layer": {key(r): r["first_layer_density"] for r in rows},
        "n": {key(r): r["n"] for r in rows},
        "strain": {key(r): r["strain"] for r in rows},
        "bulk": {k: (b["eta_r"] if b["steady"] else b["state"]) for k, b in bulk_rows.items()},
        "bulk_2se": {k: (2 * b["error"] if b["steady"] else "—") for k, b in bulk_rows.items()},
        "bulk_n": conf["bulk_n"],
        "min_strain": conf["min_strain"],
        "checks": [{"change": c["change"], "phi": c["phi"], "gap": c["gap"], "kind": c["kind"],
                    "eta": c["eta_r"] if c["steady"] else ns, "base": c["base"],
                    "in_errors": c["in_errors"] if np.isfinite(c["in_errors"]) else ns} for c in check_rows],
    }
    out["summary"] += [dict(figure="beyond", quantity=f"apparent η_r between plates, φ = {r['phi']:.2f}, H/d = {r['gap']:g}",
                            paper="—", primer=f"{r['eta_r']:.3g} ± {2 * r['error']:.2g} ({r['ratio']:.2f} × unbounded)"
                            if np.isfinite(r["ratio"]) else r["state"], mesh=f"{r['n']} spheres",
                            time=f"{r['strain']:.0f} strain units",
                            status="note" if np.isfinite(r["ratio"]) else r["state"].upper()) for r in rows]
    out["summary"] += [dict(figure="beyond", quantity=f"check between plates, φ = {c['phi']:.2f}, H/d = {c['gap']:g}: {c['change']}",
                            paper="η_r unchanged" if c["kind"] == "numerics" else "a model choice",
                            primer=f"{c['difference']:+.3g} ({c['in_errors']:+.1f} SE)" if np.isfinite(c["in_errors"]) else ns,
                            mesh="—", time="—", status=_check_status(dict(c, steady=np.isfinite(c["in_errors"]))))
                       for c in check_rows]


def _check_status(c: dict) -> str:
    """ok within two standard errors; a numerical check 2–3 SE off is a note (a 2-SE test of a correct code
    fails one time in twenty, and batch means over a few tens of strain units understate the error), more
    than 3 SE a failure; a model choice (the cut-off) is always a note."""
    if not c["steady"]:
        return "NOT STEADY"
    if c["agrees"]:
        return "ok"
    return "FAIL" if c["kind"] == "numerics" and abs(c["in_errors"]) > 3.0 else "note"


def _default(key: str, params: dict):
    """The main cases' value of a case field: the lesson's parameter where it sets one, else CellCase's."""
    if key in ("n", "strain_step") and key in params:
        return params[key]
    return getattr(CellCase(phi=0.3), key)


def plot(results: dict, out) -> None:
    rows, fd = results["runs"], results["figure_data"]
    fig, (a, b, c) = figure(1, 3, figsize=(15, 4.4))
    phi = np.linspace(0.0, 0.56, 200)
    a.semilogy(phi, analytic.relative_viscosity_boyer(phi), "k-", label="Boyer et al. 2011 (experiments' fit)")
    a.semilogy(phi, analytic.relative_viscosity_krieger_dougherty(phi, 0.64), "k--", lw=0.9, label="Krieger–Dougherty, φ_m = 0.64")
    a.semilogy(phi, analytic.relative_viscosity_krieger_dougherty(phi, 0.585), "k:", lw=0.9,
               label="Krieger–Dougherty, φ_m = 0.585")
    a.semilogy(phi, analytic.relative_viscosity_batchelor(phi), color="0.6", lw=0.9, label="Batchelor & Green 1972")
    for k, mu in enumerate(sorted({r["friction"] for r in rows})):
        sel = [r for r in rows if r["friction"] == mu]
        good = [r for r in sel if r["steady"]]
        bad = [r for r in sel if not r["steady"]]
        a.errorbar([r["phi"] for r in good], [r["eta_r"] for r in good], yerr=[2 * r["error"] for r in good],
                   fmt="o", color=f"C{k}", capsize=3, label=f"cell, μ = {mu:g} (± 2 SE)")
        if bad:
            a.plot([r["phi"] for r in bad], [r["eta_r"] for r in bad], "o", mfc="none", color="0.6",
                   label="not steady or not verified (no result)" if k == 0 else None)
    a.set(xlabel="φ", ylabel="η_r", title="(a) relative viscosity", ylim=(0.9, 300))
    a.axvspan(0.4, 0.56, color="0.93", zorder=0)
    a.text(0.48, 1.05, "target: ±15 %\nof Boyer", ha="center", fontsize=7, color="0.4")
    a.legend(fontsize=7, loc="upper left")
    # (b) the parts of the steady cases, as shares of η_r, grouped by friction
    good = [r for r in rows if r["steady"]]
    if not good:
        b.text(0.5, 0.5, "no steady case", ha="center", va="center", transform=b.transAxes)
    frictions = sorted({r["friction"] for r in good})
    x, ticks, labels = [], [], []
    pos = 0.0
    for mu in frictions:
        sel = [r for r in good if r["friction"] == mu]
        xs = pos + np.arange(len(sel))
        x += list(xs)
        ticks += list(xs)
        labels += [f"{r['phi']:.2f}" for r in sel]
        if sel:
            b.text(xs.mean(), 1.03, f"μ = {mu:g}", ha="center", fontsize=9)
        pos = (xs[-1] if sel else pos) + 1.8
    order = [r for mu in frictions for r in good if r["friction"] == mu]
    bottom = np.zeros(len(order))
    for key, colour, name in (("fluid", "0.8", "fluid ηγ̇"), ("one_body", "0.55", "one-body (5φ/2)"),
                              ("lubrication", "C0", "pair lubrication"), ("contact", "C3", "contacts")):
        v = np.array([r[key] / r["eta_r"] for r in order])
        b.bar(x, v, bottom=bottom, color=colour, label=name, width=0.8)
        bottom += v
    b.set_xticks(ticks, labels, fontsize=8)
    b.set(xlabel="φ", ylabel="share of σ_xy", title="(b) who carries the stress (steady cases)", ylim=(0, 1.1))
    b.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=4)
    # (c) the approach to steady state: μ = 0 in blues, μ = 1 in reds, darker for denser
    import matplotlib
    phis = sorted({r["phi"] for r in rows})
    for k, r in enumerate(rows):
        shade = 0.35 + 0.65 * (phis.index(r["phi"]) + 1) / len(phis)
        colour = matplotlib.colormaps["Blues" if r["friction"] == 0 else "Reds" if r["friction"] >= 1 else "Greens"](shade)
        c.plot(fd[f"strain_{k}"], fd[f"eta_{k}"], lw=0.9, color=colour, ls="-" if r["steady"] else ":",
               label=f"φ = {r['phi']:.2f}, μ = {r['friction']:g}" + ("" if r["steady"] else f" ({r['state']})"))
    c.set_yscale("log")
    c.set(xlabel="strain γ̇t", ylabel="η_r", title="(c) η_r against strain")
    c.legend(fontsize=6, ncol=2, loc="upper center", bbox_to_anchor=(0.5, -0.12))
    save(fig, out, "lesson10_relative_viscosity.png")
    if results.get("confinement"):
        plot_confinement(results["confinement"], out)


def plot_confinement(conf: dict, out) -> None:
    """(a) apparent η_r against d/H, the unbounded cell at d/H = 0; (b) the centres' density across the gap;
    (c) the particles' velocity across the gap against the imposed linear profile."""
    rows, bulk = conf["runs"], {f"{b['phi']:.2f}": b for b in conf["bulk"]}
    fig, ((a, s), (b, c)) = figure(2, 2, figsize=(12, 9))
    fig.subplots_adjust(hspace=0.32, wspace=0.25)
    phis = sorted({r["phi"] for r in rows})
    for k, phi in enumerate(phis):
        sel = sorted((r for r in rows if r["phi"] == phi), key=lambda r: -r["gap"])
        good = [r for r in sel if r["steady"]]
        bad = [r for r in sel if not r["steady"]]
        ref = bulk[f"{phi:.2f}"]
        line = ([(0.0, ref["eta_r"], 2 * ref["error"])] if ref["steady"] else []) + \
            [(1.0 / r["gap"], r["eta_r"], 2 * r["error"]) for r in good]
        if line:
            x, y, e = zip(*line)
            a.errorbar(x, y, yerr=e, fmt="o-", color=f"C{k}", capsize=3, label=f"φ = {phi:.2f} (± 2 SE)")
        a.plot([1.0 / r["gap"] for r in good], [r["eta_r"] - r["wall"] for r in good], "s--", mfc="none",
               color=f"C{k}", lw=0.8, label="  … less the plates' rows" if k == 0 else None)
        if ref["steady"]:
            a.plot([0.0], [ref["eta_r"]], "*", ms=12, color=f"C{k}", label="unbounded cell (d/H = 0)" if k == 0 else None)
        if bad:
            a.plot([1.0 / r["gap"] for r in bad], [r["eta_r"] for r in bad], "o", mfc="none", color="0.6",
                   label="not steady (no result)")
    a.axvline(1.0 / 2.5, color="0.5", lw=0.8)
    a.text(1.0 / 2.5 - 0.005, a.get_ylim()[0], "the paper's gap\n(H = 2.5 d) ", fontsize=7, color="0.4", ha="right",
           va="bottom")
    a.set(xlabel="d / H (0: no plates)", ylabel="apparent η_r = σ_top / η γ̇", title="(a) apparent viscosity of the gap",
          xlim=(-0.02, 0.45))
    a.legend(fontsize=7, loc="upper left")
    # (b) the approach: η_r against strain; colour by gap (as (c), (d)), line style by φ
    gaps = sorted({r["gap"] for r in rows})
    styles = dict(zip(phis, ["-", "--", "-.", ":"]))
    for r in sorted(rows, key=lambda r: (r["phi"], r["gap"])):
        s.plot(r["series_strain"], r["series_eta_r"], lw=0.9 if r["steady"] else 0.6, alpha=1.0 if r["steady"] else 0.6,
               ls=styles[r["phi"]], color=f"C{2 + gaps.index(r['gap'])}",
               label=f"φ = {r['phi']:.2f}, H/d = {r['gap']:g}" + ("" if r["steady"] else f" ({r['state']})"))
    for ref in conf["bulk"]:
        s.plot(ref["series_strain"], ref["series_eta_r"], lw=0.9, color="0.3", ls=styles[ref["phi"]],
               label=f"φ = {ref['phi']:.2f}, unbounded" + ("" if ref["steady"] else f" ({ref['state']})"))
    s.set(xlabel="strain γ̇t", ylabel="apparent η_r", title="(b) the approach to steady state")
    s.legend(fontsize=7, ncol=2)
    show = [r for r in rows if r["phi"] == phis[0] and "profile" in r]
    for k, r in enumerate(sorted(show, key=lambda r: r["gap"])):
        prof = r["profile"]
        y = np.asarray(prof["y"])
        h = 2.0 * r["gap"]
        dens = np.asarray(prof["number_density"]) * 4.0 / 3.0 * math.pi
        label = f"H/d = {r['gap']:g}" + ("" if r["steady"] else f" ({r['state']})")
        ls = "-" if r["steady"] else ":"
        b.plot(y, dens, color=f"C{k + 2}", lw=1.0, ls=ls, label=label)
        vel = np.where(dens > 0.1 * dens.mean(), np.asarray(prof["velocity"], float), np.nan)   # bins with few centres
        c.plot(vel, y / h, ".", ls=ls, ms=3, color=f"C{k + 2}", lw=1.0, label=label)
    b.set(xlabel="distance from the bottom plate y/a", ylabel="centres per volume × 4πa³/3",
          title=f"(c) layers at the plates, φ = {phis[0]:.2f}")
    b.legend(fontsize=7)
    c.plot([0, 1], [0, 1], "k--", lw=0.8, label="imposed u = γ̇ y")
    c.set(xlabel="particle velocity u_x / (γ̇ H)", ylabel="y / H", title=f"(d) the particles' velocity, φ = {phis[0]:.2f}",
          xlim=(0, 1), ylim=(0, 1))
    c.legend(fontsize=7, loc="upper left")
    save(fig, out, "lesson10_confinement.png")


def report(results: dict) -> None:
    print_table("Lesson 10: η_r in the Lees–Edwards cell (Stokes limit, pair lubrication + contacts)",
                ["φ", "μ", "η_r", "± 2 SE", "Boyer 2011", "vs Boyer", "lubrication", "contact", "strain", "status"],
                [[r["phi"], r["friction"], r["eta_r"], 2 * r["error"], r["boyer"], f"{100 * r['to_boyer']:+.1f} %",
                  r["lubrication"], r["contact"], r["strain"], r["state"] if r["steady"] else r["state"].upper()]
                 for r in results["runs"]])
    if results["checks"]:
        print_table("Checks (numerics must not move η_r; the cut-off is a model choice)",
                    ["φ", "μ", "change", "η_r", "reference", "difference / SE", "kind", "status"],
                    [[c["phi"], c["friction"], c["change"], c["eta_r"], c["base"], c["in_errors"], c["kind"],
                      ("agrees" if c["agrees"] else "differs") if c["steady"] else "NOT STEADY"] for c in results["checks"]])
    if results.get("confinement"):
        _report_confinement(results["confinement"])


def _report_confinement(conf: dict) -> None:
    print_table("Lesson 10: between plates (monodisperse, μ = 0): apparent η_r = top plate's traction / η γ̇",
                ["φ", "H/d", "N", "η_r", "± 2 SE", "unbounded", "ratio", "plates' rows", "particle γ̇/γ̇", "first layer",
                 "strain", "status"],
                [[r["phi"], r["gap"], r["n"], r["eta_r"], 2 * r["error"], r["bulk"], r["ratio"], r["wall"],
                  r["particle_shear_rate"], r["first_layer_density"], r["strain"],
                  r["state"] if r["steady"] else r["state"].upper()] for r in conf["runs"]])
    if conf["checks"]:
        print_table("Checks between plates", ["φ", "H/d", "change", "η_r", "reference", "difference / SE", "kind"],
                    [[c["phi"], c["gap"], c["change"], c["eta_r"], c["base"], c["in_errors"], c["kind"]]
                     for c in conf["checks"]])


def run(argv=None) -> dict:
    return lesson_main(sys.modules[__name__], argv)


if __name__ == "__main__":
    run()
