"""Lesson 11 — Why the paper gets +5 % and +35 %: a sensitivity atlas of the choices a CFDEM user makes.

Run: ``python -m primer.lesson11 [--out DIR] [--quick]``. The atlas is the grid ``primer/atlas.toml``: one
row per model choice that the paper does not report (void fraction and mesh, the Di Felice exponent,
buoyancy, gravity, friction, the force update, the coupling interval, the stiffness), each crossed with
φ × γ̇_R and compared with its own pure fluid, every case run by ``primer sweep``'s machinery (resumable:
one result file per case; ``PRIMER_ATLAS_SCHEDULER`` runs it on a Dask cluster) to a steady torque by
lesson 8's rule, the verdict tested. One run gives four torques, the ways a user can measure it
(:data:`MEASURES`), so the table also says how much the *measurement* moves the answer. A case that is
not steady is reported as such and never as a result.
"""
from __future__ import annotations

import itertools
import math
import os
import sys
from pathlib import Path

import numpy as np

from ._lesson import figure, lesson_main, print_table, save
from ._toml import tomllib
from .reference import PAPER_INCREASE_AT_100

TITLE = "A sensitivity atlas"
GRID = Path(__file__).with_name("atlas.toml")
MEASURES = {"total_torque": "Eq 7 (τ) + contacts",
            "fluid_torque": "fluid τ only",
            "motor_fluid_torque": "fluid ε τ only",
            "motor_torque": "motor (ε τ) + contacts"}
"""The torques one run gives [N m]: Eq 7's stress integral of τ at the top plate plus the particles' contacts
(the suite's torque); the fluid's stress alone, as OpenFOAM's ``forces`` function object reads it from τ;
the fluid alone with ε, the reaction of the discrete set II equations at the plate (their flux is ε τ); and
the motor's torque, that reaction plus the contacts. Each is compared with the same measure of the pure fluid."""
CASES = "atlas-cases"
"""The folder of the case files, inside the lesson's output folder (``./primer-output`` when ``compute`` is
called without one; the environment variable ``PRIMER_ATLAS_CASES`` overrides both), with a folder per
version of the code that runs them: a result is never reused by other code."""
PARAMETERS = {
    # quick t_end: at 20 1/s the steady rule waits 20 strain units (1 s) and a verdict is tested to twice its
    # time, so less than 2 s could never give a steady case there
    "quick": dict(rows=["default", "no_buoyancy", "di_felice_paper", "set_I", "viscous_force_physical", "centre"],
                  phis=[0.0, 0.1], rates=[100.0, 20.0], t_end=2.0, workers=2, cases=None),
    "full": dict(rows=None, phis=None, rates=None, t_end=None, workers=2, cases=None),
    # (``read_only=True`` with ``cases``: read a sweep's folder as it stands, running nothing)
    # the notebook's run (notebooks/lesson11.py): two rows at one φ and rate for 0.05 s, far from steady
    "notebook": dict(rows=["default", "no_buoyancy"], phis=[0.0, 0.1], rates=[100.0], t_end=0.05, workers=2,
                     cases=None),
}
"""None: the grid file's value (the full atlas is the whole grid)."""
SUMMARY = "summary"
CLOSURE_STANDARD_ERRORS = 3.0
"""A carrier split's budget closes when its worst layer's |transmitted - plate| is within this many standard
errors (a lubricated run's term is sampled at the step's end, so its closure is statistical): the worst of
several layers (M1 has four), so 3 (for four, a false alarm at ~1 %), not 2 (~17 %) — or within
:data:`~primer.coupling.budgets.PER_STEP_CLOSURE` of the plate torque, the deterministic remainder of a budget
that closes per step, which its own tiny standard error would call open."""


def grid_data(params: dict) -> dict:
    """The atlas grid (``primer/atlas.toml``) with the parameters' rows, φ, rates and t_end."""
    data = tomllib.loads(GRID.read_text(encoding="utf-8"))
    if params.get("rows") is not None:
        unknown = sorted(set(params["rows"]) - set(data["rows"]))
        if unknown:
            raise ValueError(f"rows = {unknown} is not allowed: use rows of {GRID.name} ({sorted(data['rows'])})")
        data["rows"] = {name: data["rows"][name] for name in params["rows"]}
    for key, axis in (("phis", "phi"), ("rates", "shear_rate"), ("t_end", "t_end")):
        if params.get(key) is not None:
            data[axis] = params[key]
    if params.get("workers") is not None:
        data["run"] = dict(data.get("run", {}), workers=params["workers"])
    return data


def notes() -> dict:
    """Each row's note (what it changes, in words) from the grid file."""
    rows = tomllib.loads(GRID.read_text(encoding="utf-8"))["rows"]
    return {name: table.get("note", "") for name, table in rows.items()}


def _code_key() -> str:
    """A key of the primer code a case runs (the modules the coupled driver and the sweep import)."""
    from . import registry, sweep  # noqa: F401
    from .coupling import rheometer  # noqa: F401
    files = {Path(m.__file__).resolve().relative_to(registry.ROOT).as_posix() for m in list(sys.modules.values())
             if getattr(m, "__file__", None) and Path(m.__file__).resolve().is_relative_to(registry.PACKAGE)
             and Path(m.__file__).suffix == ".py" and not Path(m.__file__).stem.startswith("lesson")}
    return registry.code_key(files, True, 0)[:16]


def _increase(r, b, key):
    """T/T0 - 1 of measure ``key`` and its standard error (the two runs' batch-means errors combined)."""
    value = r[key] / b[key] - 1.0
    error = math.hypot(r[key + "_error"] / r[key], b[key + "_error"] / b[key]) * (1.0 + value)
    return value, error


def _line_fit(rates, values, errors):
    """Intercept c and slope s of T = s γ̇ + c by weighted least squares, with the intercept's standard
    error from the points' errors (two rates: the line through them, its error propagated)."""
    A = np.column_stack([rates, np.ones(len(rates))])
    w = 1.0 / np.maximum(np.asarray(errors, float), 1e-4 * np.abs(values).max()) ** 2
    cov = np.linalg.inv(A.T @ (w[:, None] * A))
    slope, intercept = cov @ (A.T @ (w * np.asarray(values)))
    return float(intercept), float(math.sqrt(cov[1, 1])), float(slope)


def cases_folder(params: dict, out=None) -> Path:
    """Where the sweep's case files are: ``params["cases"]`` as given, else ``PRIMER_ATLAS_CASES``, else
    :data:`CASES` in ``out`` (``./primer-output`` without one), each with a folder for this code's key."""
    if params.get("cases"):
        return Path(params["cases"])
    root = os.environ.get("PRIMER_ATLAS_CASES") or Path(out if out is not None else "primer-output") / CASES
    return Path(root) / _code_key()


def compute(params: dict, seed: int = 0, out=None) -> dict:
    """Every row × φ × rate to a steady torque (the sweep's result files), then the increase over the row's
    pure fluid by each measure, the intercepts of T(γ̇) and of the particles' part T - T0, and the page's words."""
    from .coupling.rheometer import refuse_within_relaxation
    from .sweep import failure_path, parse_grid, result_path, run_sweep
    import json

    data = grid_data(params)
    data.setdefault("seed", [seed])
    sweep = parse_grid(data, GRID.parent)
    sweep.out = cases_folder(params, out)
    sweep.scheduler = os.environ.get("PRIMER_ATLAS_SCHEDULER") or None
    if not params.get("read_only"):
        # (read_only: a run in progress, read as it stands; the cases without a file are counted, not run)
        run_sweep(sweep)
    axes = sweep.axes
    phis, rates = axes["phi"], axes["shear_rate"]
    fixed = {k: v[0] for k, v in axes.items() if k not in ("phi", "shear_rate")}
    # each row's results, and the cases that failed (the sweep keeps their error): a row that cannot be run
    # is a finding
    found, failed = {}, []
    for row, phi, rate in itertools.product(sweep.rows, phis, rates):
        case = sweep.row_case(row, phi=phi, shear_rate=rate, **fixed)
        path, failure = result_path(sweep.out, case), failure_path(sweep.out, case)
        # a verdict made while the plate contacts' torque still relaxes does not hold (lesson 8, the long run)
        found[row, phi, rate] = refuse_within_relaxation(json.loads(path.read_text())["result"]) if path.exists() else None
        if found[row, phi, rate] is None and failure.exists():
            failed.append({"row": row, "phi": phi, "shear_rate": rate, "file": failure.name,
                           "error": json.loads(failure.read_text())["error"]})
    # not run yet: no result and no failure (a pure fluid shared by rows is one case)
    missing = sum(not result_path(sweep.out, c).exists() for c in sweep.cases) - len({f["file"] for f in failed})
    failed_at = {(f["row"], f["phi"], f["shear_rate"]) for f in failed}
    not_run = [{"row": row, "phi": phi, "shear_rate": rate} for (row, phi, rate), r in found.items()
               if r is None and (row, phi, rate) not in failed_at]
    cases, table, fits = [], [], []
    for (row, phi, rate), r in found.items():
        if r is None:
            continue
        cases.append({"row": row, "phi": phi, "shear_rate": rate} | {k: r.get(k) for k in (
            "steady", "within_relaxation", "t_end", "strain_units", "total_torque", "total_torque_error", "fluid_torque",
            "motor_torque",
            "motor_fluid_torque", "contact_torque", "min_void_fraction", "max_clipped_vertices", "max_overlap",
            "wall_seconds", "n_particles", "carriers")})
        b = found.get((row, 0.0, rate))
        if phi == 0.0 or b is None:
            continue
        entry = {"row": row, "phi": phi, "shear_rate": rate, "steady": bool(r["steady"] and b["steady"]),
                 "t_end": r["t_end"], "strain_units": r["strain_units"]}
        for key in MEASURES:
            entry[key], entry[key + "_error"] = _increase(r, b, key)
        table.append(entry)
    for row, phi in itertools.product(sweep.rows, phis):
        pts = [(g, found.get((row, phi, g)), found.get((row, 0.0, g))) for g in rates]
        if phi == 0.0 or len(rates) < 2 or any(r is None or b is None for _, r, b in pts):
            continue
        steady = all(r["steady"] and b["steady"] for _, r, b in pts)
        g = np.array([p[0] for p in pts])
        T = np.array([r["total_torque"] for _, r, _ in pts])
        eT = np.array([r["total_torque_error"] for _, r, _ in pts])
        dT = T - np.array([b["total_torque"] for _, _, b in pts])
        edT = np.hypot(eT, [b["total_torque_error"] for _, _, b in pts])
        c, ec, _ = _line_fit(g, T, eT)
        cd, ecd, sd = _line_fit(g, dT, edT)
        fits.append({"row": row, "phi": phi, "steady": steady, "intercept": c, "intercept_error": ec,
                     "particle_intercept": cd, "particle_intercept_error": ecd, "particle_slope": sd})
    results = {"parameters": params, "grid": str(GRID.name), "rows": list(sweep.rows), "notes": notes(),
               "changes": sweep.rows, "axes": {k: v for k, v in axes.items()},
               "phis": phis, "rates": rates, "cases_dir": str(sweep.out), "cases": cases, "increase": table,
               "fits": fits, "failed": failed, "missing": missing, "not_run": not_run, "total_cases": len(sweep.cases),
               "paper_increase_at_100": {f"{k:.2f}": v for k, v in PAPER_INCREASE_AT_100.items()}}
    results["plate_solid_fraction"] = _plate_solid_fractions(sweep, phis, max(rates), fixed)
    ref = sweep.row_case(next(iter(sweep.rows)), phi=max(phis), shear_rate=max(rates), **fixed)
    settling = ref.replace(buoyancy=False).settling_speed      # its whole weight: heavy particles
    results["settling"] = {"speed": settling, "gap_time": ref.gap / settling, "diffusion_time": ref.diffusion_time,
                           "particle_density": ref.particle_density, "fluid_density": ref.fluid_density}
    results["page"] = _page(results)
    results["summary"] = _summary(results)
    return results


def reading_ratio(entry) -> float:
    """How much the fluid's own reaction (ε τ) reads above (+) or below (-) Eq 7's τ in a row, both against
    their pure fluid: (1 + increase by ε τ) / (1 + increase by τ) - 1."""
    return (1.0 + entry["motor_fluid_torque"]) / (1.0 + entry["fluid_torque"]) - 1.0


def _plate_solid_fractions(sweep, phis, rate, fixed) -> dict:
    """Each row's solid fraction on the top plate at its initial packing, weighted as the torque weighs it
    (:func:`~primer.coupling.budgets.plate_solid_fraction`), by ``"row_φ"``: what the void-fraction method
    puts on the plate before the flow has moved a particle (a few seconds per coupling method, nothing run)."""
    from .coupling.budgets import plate_solid_fraction
    from .coupling.rheometer import CoupledRheometer
    known, out = {}, {}
    for row, phi in itertools.product(sweep.rows, (p for p in phis if p > 0)):
        case = sweep.row_case(row, phi=phi, shear_rate=rate, **fixed)
        # the packing and ε depend on these only: rows that change the forces share a value
        key = (case.mesh, case.void_fraction, case.kernel_width, case.void_fraction_min, case.phi, case.seed,
               case.sector, case.plate_radius, case.gap, case.particle_radius)
        if key not in known:
            known[key] = plate_solid_fraction(CoupledRheometer(case))
        out[f"{row}_{phi:.2f}"] = known[key]
    return out


def _status(entry) -> str:
    return "steady" if entry["steady"] else "NOT STEADY"


def _cell(value, error, steady, spec=".2f") -> str:
    text = f"{100 * value:+{spec}} ± {200 * error:{spec}} %"
    return text if steady else f"({text}, not steady)"


def _word(value, error, steady) -> str:
    """A change in words the page can quote: rises / falls beyond two standard errors, or neither."""
    if not steady:
        return "is not steady (no verdict held)"
    if abs(value) <= 2 * error:
        return "is unchanged within two standard errors"
    return "rises" if value > 0 else "falls"


def _reaching(entry, target) -> list:
    """The measures by which an increase reaches ``target`` within two standard errors."""
    return [MEASURES[k] for k in MEASURES if entry[k] + 2 * entry[k + "_error"] >= target]


def _page(res) -> dict:
    """The page's tables (markdown, made from the results) and its verdicts in words."""
    page = {"tables": {}, "verdicts": {}, "intercepts": ""}
    lines = ["| row | changes | what it is |", "|---|---|---|"]
    for row in res["rows"]:
        change = ", ".join(f"`{k} = {v!r}`" for k, v in res["changes"][row].items()) or "nothing (the reference)"
        lines.append(f"| `{row}` | {change} | {res['notes'].get(row, '')} |")
    page["rows"] = "\n".join(lines)
    n_failed = len({f["file"] for f in res["failed"]})
    done = res["total_cases"] - res["missing"] - n_failed
    page["cases_run"] = (f"{done} cases" if done == res["total_cases"] else f"{done} of its {res['total_cases']} cases"
                         + (f", {n_failed} failed" if n_failed else "")
                         + (", the others not run yet" if res["missing"] else ""))
    page["failed"] = ("; ".join(f"`{f['row']}` at φ = {f['phi']:.2f}, {f['shear_rate']:g} s⁻¹ ({_short_error(f['error'])})"
                                for f in res["failed"]) or "none")
    for rate in res["rates"]:
        for phi in (p for p in res["phis"] if p > 0):
            rows = [e for e in res["increase"] if e["phi"] == phi and e["shear_rate"] == rate]
            lines = ["| row | " + " | ".join(MEASURES.values()) + " | run |", "|---" * (len(MEASURES) + 2) + "|"]
            for e in rows:
                cells = [_cell(e[k], e[k + "_error"], e["steady"]) for k in MEASURES]
                lines.append(f"| `{e['row']}` | " + " | ".join(cells) +
                             f" | {e['t_end']:.2f} s, {e['strain_units']:.0f} strain units |")
            page["tables"][f"{phi:.2f}_{rate:g}"] = "\n".join(lines)
    page["words"], page["cells"], page["contact_share"] = {}, {}, {}
    for e in res["increase"]:
        key = f"{e['row']}_{e['phi']:.2f}_{e['shear_rate']:g}"
        page["words"][key] = {k: _word(e[k], e[k + "_error"], e["steady"]) for k in MEASURES}
        page["cells"][key] = {k: _cell(e[k], e[k + "_error"], e["steady"]) for k in MEASURES}
        ratio = f"{100 * reading_ratio(e):+.2f} %"
        page.setdefault("reading_ratio", {})[key] = ratio if e["steady"] else f"({ratio}, not steady)"
    for c in res["cases"]:
        if c["phi"] > 0 and c["total_torque"]:
            page["contact_share"][f"{c['row']}_{c['phi']:.2f}_{c['shear_rate']:g}"] = c["contact_torque"] / c["total_torque"]
    paper = res["paper_increase_at_100"]
    for e in res["increase"]:
        if e["shear_rate"] != 100.0 or f"{e['phi']:.2f}" not in paper:
            continue
        target = paper[f"{e['phi']:.2f}"]
        reached = _reaching(e, target)
        word = ("is not steady" if not e["steady"] else
                ("reaches the paper's increase by " + ", ".join(reached)) if reached else
                "stays below the paper's increase by every measure")
        page["verdicts"][f"{e['row']}_{e['phi']:.2f}"] = word
    page["reaching"], page["largest"], page["largest_any"] = {}, {}, {}
    for key, target in paper.items():
        at = [e for e in res["increase"] if e["shear_rate"] == 100.0 and f"{e['phi']:.2f}" == key]
        steady_at = [e for e in at if e["steady"]]
        reach = [f"`{e['row']}` ({', '.join(_reaching(e, target))})" for e in steady_at if _reaching(e, target)]
        page["reaching"][key] = (", ".join(reach) if reach else
                                 f"none of the {len(steady_at)} steady rows (of {len(at)} run)")
        if steady_at:
            e, k = max(((e, k) for e in steady_at for k in MEASURES), key=lambda ek: ek[0][ek[1]])
            page["largest"][key] = f"`{e['row']}` by {MEASURES[k]}, {_cell(e[k], e[k + '_error'], True)}"
        else:
            page["largest"][key] = "none (no steady row)"
        if at:
            # the largest of every row, steady or not: how far from the paper even the values still moving are
            e, k = max(((e, k) for e in at for k in MEASURES), key=lambda ek: ek[0][ek[1]])
            page["largest_any"][key] = (f"`{e['row']}` by {MEASURES[k]}, {_cell(e[k], e[k + '_error'], e['steady'])}"
                                        f" at {e['t_end']:.2f} s")
        else:
            page["largest_any"][key] = "none (no row run)"
    lines = ["| row | φ | intercept of T [nN m] | intercept of T - T0 [nN m] | steady |", "|---|---|---|---|---|"]
    for f in res["fits"]:
        lines.append(f"| `{f['row']}` | {f['phi']:.2f} | {1e9 * f['intercept']:+.3f} ± {2e9 * f['intercept_error']:.3f} | "
                     f"{1e9 * f['particle_intercept']:+.3f} ± {2e9 * f['particle_intercept_error']:.3f} | "
                     f"{'yes' if f['steady'] else 'NO'} |")
    page["intercepts"] = "\n".join(lines)
    positive = [f"`{f['row']}` (φ = {f['phi']:.2f})" for f in res["fits"]
                if f["steady"] and f["particle_intercept"] - 2 * f["particle_intercept_error"] > 0]
    page["positive_intercepts"] = (", ".join(positive) if positive else
                                   "none of the steady rows")
    negative = [f"`{f['row']}` (φ = {f['phi']:.2f})" for f in res["fits"]
                if f["steady"] and f["particle_intercept"] + 2 * f["particle_intercept_error"] < 0]
    n_steady = sum(f["steady"] for f in res["fits"])
    page["negative_intercepts"] = (f"{len(negative)} of the {n_steady} steady rows" if negative else
                                   "none of the steady rows")
    zero = [f"`{f['row']}` (φ = {f['phi']:.2f})" for f in res["fits"]
            if f["steady"] and abs(f["particle_intercept"]) <= 2 * f["particle_intercept_error"]]
    page["zero_intercepts"] = _names(zero, "none of the steady rows")
    fit_phis = sorted({f["phi"] for f in res["fits"]})
    page["fit_rows"] = (f"{len(res['fits'])} rows, at φ = " + ", ".join(f"{100 * p:g} %" for p in fit_phis)
                        if res["fits"] else "no row")
    page["left_out"] = _left_out(res)
    # the solid each row's void fraction puts on the top plate at the start, beside its ε τ reading at the end
    solid_of = res.get("plate_solid_fraction", {})
    page["plate_solid_value"] = {k: f"{100 * v:.2f} %" for k, v in solid_of.items()}
    top_rate = max(res["rates"])
    at_top = [e for e in res["increase"] if e["shear_rate"] == top_rate and f"{e['row']}_{e['phi']:.2f}" in solid_of]
    page["plate_solid"] = {}
    for phi in sorted({e["phi"] for e in at_top}):
        lines = ["| row | solid on the top plate at the start (r³-weighted) | ε τ reading against τ reading, at the end |",
                 "|---|---|---|"]
        for e in (e for e in at_top if e["phi"] == phi):
            row_phi = f"{e['row']}_{phi:.2f}"
            lines.append(f"| `{e['row']}` | {page['plate_solid_value'][row_phi]} | "
                         f"{page['reading_ratio'][f'{row_phi}_{top_rate:g}']} |")
        page["plate_solid"][f"{phi:.2f}"] = "\n".join(lines)
    # the kernel rows whose particles stay spread (buoyant): how well the start's solid predicts the end's shortfall
    spread = [e for e in at_top if e["steady"] and res["changes"][e["row"]].get("void_fraction", "kernel") == "kernel"
              and res["changes"][e["row"]].get("buoyancy", True)]
    page["plate_solid_agreement"] = {}
    for phi in sorted({e["phi"] for e in spread}):
        dev = max(abs(reading_ratio(e) + solid_of[f"{e['row']}_{phi:.2f}"]) for e in spread if e["phi"] == phi)
        page["plate_solid_agreement"][f"{phi:.2f}"] = f"{100 * dev:.2f}"
    steady = [e for e in res["increase"] if e["steady"]]
    page["steady_count"] = f"{len(steady)} of {len(res['increase'])}"
    page["row_count"] = str(len(res["rows"]))
    page["carriers"], page["carrier_cells"], page["carrier_unclosed"] = _carrier_tables(res)
    page["against_default"] = _against_default(res)
    return page


def _carrier_tables(res) -> dict:
    """Per φ > 0 and rate, the table of each row's carrier split (:func:`~primer.coupling.budgets.carrier_split`):
    the shares of the plate torque the fluid and the particles carry across the gap and what the sources take
    within it, with two standard errors, and the budget's closure; a row the budgets do not book says so. Also
    the cells by case (``row_φ_rate``) for the page's words, and per φ and rate the rows whose budget does not
    close within :data:`CLOSURE_STANDARD_ERRORS` or :data:`~primer.coupling.budgets.PER_STEP_CLOSURE`, in
    words."""
    from .coupling import budgets
    tables, cells_of, unclosed = {}, {}, {}
    for rate in res["rates"]:
        for phi in (p for p in res["phis"] if p > 0):
            lines = ["| row | fluid | particles | sources | closure | steady |", "|---|---|---|---|---|---|"]
            open_rows = []
            for c in (c for c in res["cases"] if c["phi"] == phi and c["shear_rate"] == rate):
                split = c.get("carriers")
                keys = ("fluid", "particles", "sources", "closure")
                if not split or "not_booked" in split:
                    why = "not measured" if not split else "not booked: " + split["not_booked"].split(":")[0]
                    cells_of[f"{c['row']}_{phi:.2f}_{rate:g}"] = dict.fromkeys(keys, f"({why})")
                    lines.append(f"| `{c['row']}` | {why} | | | | |")
                    continue
                cells = [f"{100 * split[k]['mean']:.2f} ± {200 * split[k]['error']:.2f} %" for k in keys]
                cells_of[f"{c['row']}_{phi:.2f}_{rate:g}"] = dict(zip(keys, cells))
                if abs(split["closure"]["mean"]) > max(CLOSURE_STANDARD_ERRORS * split["closure"]["error"],
                                                       budgets.PER_STEP_CLOSURE):
                    open_rows.append(f"`{c['row']}` ({cells[-1]})")
                lines.append(f"| `{c['row']}` | " + " | ".join(cells) + f" | {'yes' if c['steady'] else 'NO'} |")
            tables[f"{phi:.2f}_{rate:g}"] = "\n".join(lines)
            unclosed[f"{phi:.2f}_{rate:g}"] = _names(open_rows, "none")
    return tables, cells_of, unclosed


def _against_default(res) -> dict:
    """Each row's increase minus the default's at the same φ and rate, per measure, in words: the difference in
    points of T_0 with two standard errors (the two increases' errors combined; they share the pure fluid, whose
    error is far smaller) and whether it is within them; "not steady" where either case is not."""
    at = {(e["row"], e["phi"], e["shear_rate"]): e for e in res["increase"]}
    out = {}
    for (row, phi, rate), e in at.items():
        ref = at.get(("default", phi, rate))
        if row == "default" or ref is None:
            continue
        words = {}
        for k in MEASURES:
            diff, error = 100 * (e[k] - ref[k]), 100 * math.hypot(e[k + "_error"], ref[k + "_error"])
            text = f"{diff:+.2f} ± {2 * error:.2f} points"
            if not (e["steady"] and ref["steady"]):
                words[k] = f"({text}, not steady)"
            else:
                words[k] = text + (", within two standard errors" if abs(diff) <= 2 * error else
                                   ", beyond two standard errors")
        out[f"{row}_{phi:.2f}_{rate:g}"] = words
    return out


def _short_error(error: str) -> str:
    """A failure's error up to its cause: without the checkpoint's file name or the remedies that follow the
    first closing bracket (the sweep's failure file keeps the whole message)."""
    text = error.split("; checkpoint")[0]
    end = text.find("): ")
    return text[:end + 1] if end > 0 else text


def _names(items: list, none: str) -> str:
    """``a``, ``a and b``, ``a, b and c`` (``none`` for an empty list)."""
    if not items:
        return none
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def _left_out(res) -> str:
    """The cases not run yet, in words: per φ and rate, the rows (all of them, or which; at φ = 0 a row's
    pure fluid, which rows that change only the particles share)."""
    parts = []
    for phi, rate in itertools.product(res["phis"], res["rates"]):
        rows = [c["row"] for c in res.get("not_run", []) if c["phi"] == phi and c["shear_rate"] == rate]
        if not rows:
            continue
        which = (f"all {len(rows)} rows" if len(rows) == len(res["rows"]) else
                 f"{len(rows)} of {len(res['rows'])} rows ({', '.join(f'`{r}`' for r in rows)})")
        parts.append(f"at φ = {phi:.2f}, {rate:g} s⁻¹, {which}")
    return "; ".join(parts) or "nothing"


def _summary(res) -> list:
    rows = []
    for e in res["increase"]:
        if e["row"] != "default" and e["row"] != "no_buoyancy":
            continue
        if e["shear_rate"] != 100.0:
            continue
        paper = res["paper_increase_at_100"].get(f"{e['phi']:.2f}")
        rows.append({"figure": "Fig 7 (atlas)", "quantity": f"increase at φ = {e['phi']:.2f}, 100/s, `{e['row']}`",
                     "paper": f"{100 * paper:+.0f} %" if paper is not None else "—",
                     "primer": _cell(e["total_torque"], e["total_torque_error"], e["steady"]), "mesh": "M1",
                     "time": f"{e['t_end']:.2f} s", "status": _status(e)})
    return rows


def plot(results: dict, out) -> None:
    """The atlas: every row's increase over its pure fluid by the four measures (2 SE bars; hollow: not
    steady), one panel per φ and rate, the paper's value at 100/s as a dashed line."""
    phis = [p for p in results["phis"] if p > 0]
    rates = results["rates"]
    rows = results["rows"]
    fig, axes = figure(len(rates), len(phis), figsize=(5.2 * len(phis), (0.45 * len(rows) + 1.2) * len(rates) + 1.0),
                       squeeze=False, sharey=True, layout="constrained")
    styles = dict(zip(MEASURES, [("o", "C0"), ("s", "C1"), ("D", "C2"), ("^", "C3")]))
    y = {row: i for i, row in enumerate(rows)}
    for (i, rate), (j, phi) in itertools.product(enumerate(rates), enumerate(phis)):
        ax = axes[i][j]
        if not any(e["phi"] == phi and e["shear_rate"] == rate for e in results["increase"]):
            # nothing run here yet: one line, not a panel of "not run" labels
            ax.text(0.5, 0.5, f"φ = {phi:.2f}, γ̇_R = {rate:g} 1/s:\nno row run yet", transform=ax.transAxes,
                    ha="center", va="center", fontsize=10, color="0.4", style="italic")
            ax.tick_params(left=False, bottom=False, labelbottom=False)
            ax.grid(False)
            ax.set_xticks([])
            for spine in ax.spines.values():
                spine.set_visible(False)
            continue
        for k, (key, label) in enumerate(MEASURES.items()):
            m, c = styles[key]
            for e in (e for e in results["increase"] if e["phi"] == phi and e["shear_rate"] == rate):
                yy = y[e["row"]] + (k - 1.5) * 0.17
                ax.errorbar(100 * e[key], yy, xerr=200 * e[key + "_error"], fmt=m, color=c, ms=5, capsize=2,
                            mfc=c if e["steady"] else "white", label=label if e["row"] == rows[0] else None)
        shown = {e["row"] for e in results["increase"] if e["phi"] == phi and e["shear_rate"] == rate}
        failed = {f["row"] for f in results.get("failed", []) if f["phi"] in (phi, 0.0) and f["shear_rate"] == rate}
        for row in rows:
            if row not in shown:
                ax.text(0.01, y[row], "failed" if row in failed else "not run", transform=ax.get_yaxis_transform(),
                        va="center", ha="left", fontsize=8, color="C3" if row in failed else "0.5", style="italic")
        paper = results["paper_increase_at_100"].get(f"{phi:.2f}")
        if rate == 100.0 and paper is not None:
            ax.axvline(100 * paper, color="k", ls="--", lw=1, label="paper")
        ax.axvline(0.0, color="0.6", lw=0.8)
        ax.set_title(f"φ = {phi:.2f}, γ̇_R = {rate:g} 1/s")
        ax.set_xlabel("torque increase over the pure fluid [%]")
        ax.grid(axis="x", alpha=0.3)
    axes[0][0].set_yticks(range(len(rows)), rows)
    axes[0][0].set_ylim(len(rows) - 0.5, -0.5)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=len(labels), fontsize=8)
    fig.suptitle("Sensitivity atlas: filled = steady (verdict tested), hollow = not steady; bars: 2 SE")
    save(fig, out, "lesson11_atlas.png")


def report(results: dict) -> None:
    for f in results["failed"]:
        print(f"FAILED: {f['row']}, φ = {f['phi']:g}, γ̇ = {f['shear_rate']:g} ({f['file']}): {f['error']}")
    for rate in results["rates"]:
        for phi in (p for p in results["phis"] if p > 0):
            rows = [[e["row"]] + [f"{100 * e[k]:+.2f} ± {200 * e[k + '_error']:.2f}" for k in MEASURES]
                    + [f"{e['t_end']:.2f}", _status(e)]
                    for e in results["increase"] if e["phi"] == phi and e["shear_rate"] == rate]
            print_table(f"Torque increase over the pure fluid [%] (2 SE), φ = {phi:.2f}, γ̇_R = {rate:g} 1/s",
                        ["row", *MEASURES.values(), "t [s]", "status"], rows)
    print_table("Intercepts of T = s γ̇ + c [nN m] (2 SE)", ["row", "φ", "c of T", "c of T - T0", "status"],
                [[f["row"], f["phi"], f"{1e9 * f['intercept']:+.3f} ± {2e9 * f['intercept_error']:.3f}",
                  f"{1e9 * f['particle_intercept']:+.3f} ± {2e9 * f['particle_intercept_error']:.3f}",
                  "steady" if f["steady"] else "NOT STEADY"] for f in results["fits"]])


def run(argv=None) -> dict:
    return lesson_main(sys.modules[__name__], argv)


if __name__ == "__main__":
    run()
