"""Golden-force regression (the LAMMPS unittest-YAML idea): one JSON file per contact sub-model in
``verification/dem/golden/`` holding inputs and the outputs the kernels gave when the file was made.

Regenerate (only after a deliberate change of a law, and say why in the commit) with::

    python verification/dem/golden/generate.py

The comparison tolerance is 1e-12 relative to the largest output of each case: the kernels are pure
IEEE double arithmetic without fastmath, so anything above a few ulps is a change of the law.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from primer.dem.contact import (NORMAL_HERTZ, NORMAL_HOOKE, TANGENTIAL_ENDPOINT, TANGENTIAL_MIDPOINT,
                                contact_force, hertz_coefficients, hooke_coefficients, normal_damping_mean,
                                rolling_cdt, rolling_epsd2, tangential_history)
from primer.dem.submodels import contact_model
from primer.dem.walls import wall_geometry

from .contact_laws import CheckRecord

GOLDEN_DIR = Path(__file__).resolve().parent / "golden"
RTOL = 1e-12

Y, G = 3e9 / (2 * (1 - 0.33**2)), 3e9 / (4 * (2 - 0.33) * 1.33)
M = 4 / 3 * np.pi * (100e-6) ** 3 * 1000.0


def _unit(v):
    v = np.asarray(v, float)
    return list(v / np.linalg.norm(v))


def golden_cases() -> dict[str, list[dict]]:
    """Inputs of each sub-model's golden cases (fixed + seeded random)."""
    rng = np.random.default_rng(2026)
    beta = np.log(0.9) / np.sqrt(np.log(0.9) ** 2 + np.pi**2)
    cases = {"hertz_coefficients": [], "hooke_coefficients": [], "tangential_history": [],
             "rolling_cdt": [], "contact_force_hertz": [], "contact_force_hooke": [], "wall_geometry": [],
             "normal_damping_mean": [], "contact_force_window": [], "contact_force_midpoint": [],
             "rolling_epsd2": [], "contact_force_epsd2": []}
    for d in [1e-9, 1e-7, 3e-6]:
        cases["hertz_coefficients"].append(dict(ystar=Y, gstar=G, rstar=50e-6, mstar=M / 2, beta=beta, overlap=d))
    for e, v in [(0.9, 0.1), (0.1, 1.0), (1.0, 0.01)]:
        cases["hooke_coefficients"].append(dict(ystar=Y, rstar=50e-6, mstar=M / 2, restitution=e, char_speed=v))
    for _ in range(4):
        n = _unit(rng.normal(size=3))
        cases["tangential_history"].append(dict(
            h=list(rng.normal(0, 1e-8, 3)), n=n, vt=list(rng.normal(0, 0.05, 3)), kt=float(rng.uniform(1e3, 1e5)),
            gt=float(rng.uniform(0, 1e-3)), fscrit=float(rng.uniform(1e-6, 1e-3)), dt=1e-8))
    for fn in [0.0, 1e-4]:
        cases["rolling_cdt"].append(dict(w=list(rng.normal(0, 100, 3)), mu_r=0.1, rstar=50e-6, fn_abs=fn))
    for model, key in [(NORMAL_HERTZ, "contact_force_hertz"), (NORMAL_HOOKE, "contact_force_hooke")]:
        for k in range(4):
            cases[key].append(dict(model=model, n=_unit(rng.normal(size=3)), overlap=float(rng.uniform(1e-9, 2e-6)),
                                   dv=list(rng.normal(0, 0.1, 3)), wsum=list(rng.normal(0, 0.01, 3)),
                                   ystar=Y, gstar=G, rstar=50e-6, mstar=M / 2, beta=beta, restitution=0.9,
                                   char_speed=0.1, mu=0.3, h=list(rng.normal(0, 1e-8 * k, 3)), dt=1e-8))
    # step-averaged damping: window inside the contact (series), reaching its start/end, outside it
    for model in (NORMAL_HERTZ, NORMAL_HOOKE):
        for overlap, vn in [(2e-6, -0.05), (2e-9, -0.3), (1e-9, 0.3), (-1e-9, -0.4), (-1e-9, 0.4)]:
            cases["normal_damping_mean"].append(dict(model=model, overlap=overlap, vn=vn, hw=5e-9, ystar=Y,
                                                     rstar=50e-6, mstar=M / 2, beta=beta, restitution=0.9,
                                                     char_speed=0.1))
    for model in (NORMAL_HERTZ, NORMAL_HOOKE):
        for overlap in (1e-6, 1e-9, -1e-9):
            n = _unit(rng.normal(size=3))
            cases["contact_force_window"].append(dict(
                model=model, n=n, overlap=overlap, dv=list(-0.4 * np.asarray(n) + rng.normal(0, 0.05, 3)),
                wsum=list(rng.normal(0, 0.01, 3)), ystar=Y, gstar=G, rstar=50e-6, mstar=M / 2, beta=beta,
                restitution=0.9, char_speed=0.1, mu=0.3, h=list(rng.normal(0, 1e-9, 3)), dt=1e-8, hw=5e-9))
    # the midpoint history update (default): inside the contact, its first step (the overlap crossed zero
    # during the step), the window before it touches and after it ended (history kept), and the step in
    # which the attractive normal force of a separating contact crossed zero (history reset)
    for model in (NORMAL_HERTZ, NORMAL_HOOKE):
        for overlap, vn, hk in [(1e-6, -0.05, 1.0), (1e-9, -0.4, 0.0), (-1e-9, -0.4, 0.0), (-1e-9, 0.4, 1.0),
                                (3e-9, 0.3, 1.0), (2e-6, 0.05, 1.0)]:
            n = np.asarray(_unit(rng.normal(size=3)))
            dv = vn * n + rng.normal(0, 0.05, 3)
            dv -= (np.dot(dv, n) - vn) * n
            cases["contact_force_midpoint"].append(dict(
                model=model, n=list(n), overlap=overlap, dv=list(dv), wsum=list(rng.normal(0, 0.01, 3)),
                ystar=Y, gstar=G, rstar=50e-6, mstar=M / 2, beta=beta, restitution=0.9, char_speed=0.1,
                mu=0.3, h=list(hk * rng.normal(0, 1e-9, 3)), dt=1e-8, hw=5e-9, tangential=TANGENTIAL_MIDPOINT,
                ur=list(dv + rng.normal(0, 1e-3, 3))))
    # the epsd2 rolling spring: below its cap (elastic), at it (plastic), no load (cap 0); and composed with
    # the Hertz contact and the midpoint history (its stiffness k_t R*^2 read from the normal model)
    rng2 = np.random.default_rng(2027)
    for fn, scale in [(1e-3, 1e-12), (1e-5, 1e-8), (0.0, 1e-10)]:
        cases["rolling_epsd2"].append(dict(m=list(rng2.normal(0, scale, 3)), w=list(rng2.normal(0, 50, 3)),
                                           n=_unit(rng2.normal(size=3)), kt=float(rng2.uniform(1e3, 1e5)),
                                           rstar=50e-6, mu_r=0.1, fn_abs=fn, dtc=1e-8))
    for overlap, mscale in [(1e-6, 1e-13), (3e-7, 1e-9), (-1e-9, 1e-10)]:
        n = np.asarray(_unit(rng2.normal(size=3)))
        dv = -0.05 * n + rng2.normal(0, 0.05, 3)
        w = rng2.normal(0, 100, 3)
        cases["contact_force_epsd2"].append(dict(
            model=NORMAL_HERTZ, n=list(n), overlap=overlap, dv=list(dv), wsum=list(rng2.normal(0, 0.01, 3)),
            ystar=Y, gstar=G, rstar=50e-6, mstar=M / 2, beta=beta, restitution=0.9, char_speed=0.1, mu=0.3,
            h=list(rng2.normal(0, 1e-9, 3)), dt=1e-8, hw=5e-9, tangential=TANGENTIAL_MIDPOINT,
            ur=list(dv + rng2.normal(0, 1e-3, 3)), rolling=2, mu_r=0.05, w=list(w),
            w_half=list(w + rng2.normal(0, 1.0, 3)), rh=list(rng2.normal(0, mscale, 3))))
    wp = [0.5e-3, 0.05, 0.0, 2.0, 15e-3, 0.0, 0.0]
    for w, x in [(0, [1e-3, 2e-3, 0.9e-4]), (1, [1e-3, -2e-3, 0.41e-3]), (2, [14.95e-3, 0.1e-3, 0.2e-3])]:
        cases["wall_geometry"].append(dict(wall=w, x=x, r=100e-6, wp=wp))
    return cases


def evaluate(model: str, c: dict) -> list[float]:
    """Run one golden case through its kernel."""
    if model == "hertz_coefficients":
        out = hertz_coefficients(c["ystar"], c["gstar"], c["rstar"], c["mstar"], c["beta"], c["overlap"])
    elif model == "hooke_coefficients":
        out = hooke_coefficients(c["ystar"], c["rstar"], c["mstar"], c["restitution"], c["char_speed"])
    elif model == "tangential_history":
        out = tangential_history(*c["h"], *c["n"], *c["vt"], c["kt"], c["gt"], c["fscrit"], c["dt"])
    elif model == "rolling_cdt":
        out = rolling_cdt(*c["w"], c["mu_r"], c["rstar"], c["fn_abs"])
    elif model.startswith("contact_force"):
        record = contact_model(c["model"], c.get("tangential", TANGENTIAL_ENDPOINT), c["ystar"], c["gstar"], c["beta"],
                               c["restitution"], c["char_speed"], c["mu"], c.get("rolling", 0), c.get("mu_r", 0.0))
        f, tq, h, fn, m, rh = contact_force(
            record, tuple(c["n"]), c["overlap"], tuple(c["dv"]), tuple(c["wsum"]), tuple(c.get("w", (0.0,) * 3)),
            tuple(c.get("w_half", (0.0,) * 3)), c["rstar"], c["mstar"], tuple(c["h"]), tuple(c.get("rh", (0.0,) * 3)),
            c["dt"], c.get("hw", 0.0), tuple(c.get("ur", (0.0, 0.0, 0.0))))
        # the cases written before the rolling sub-models: force, tq, history, |F_n| (rolling off)
        out = [*f, *tq, *h, fn] + ([*m, *rh] if "rolling" in c else [])
    elif model == "rolling_epsd2":
        out = rolling_epsd2(*c["m"], *c["w"], *c["n"], c["kt"], c["rstar"], c["mu_r"], c["fn_abs"], c["dtc"])
    elif model == "normal_damping_mean":
        if c["model"] == NORMAL_HERTZ:
            gn = hertz_coefficients(c["ystar"], 0.0, c["rstar"], c["mstar"], c["beta"], max(c["overlap"], 0.0))[1]
        else:
            gn = hooke_coefficients(c["ystar"], c["rstar"], c["mstar"], c["restitution"], c["char_speed"])[1]
        out = [normal_damping_mean(c["model"], gn, c["overlap"], c["vn"], c["hw"], c["ystar"], c["rstar"],
                                   c["mstar"], c["beta"])]
    elif model == "wall_geometry":
        out = wall_geometry(c["wall"], *c["x"], c["r"], np.asarray(c["wp"], float))
    else:
        raise ValueError(f"model={model!r} is outside the allowed range {set(golden_cases())}")
    return [float(v) for v in out]


def write_golden(directory: Path = GOLDEN_DIR) -> list[Path]:
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    for model, cases in golden_cases().items():
        data = dict(model=model, rtol=RTOL, units="SI (N, m, kg, s)",
                    cases=[dict(inputs=c, outputs=evaluate(model, c)) for c in cases])
        p = directory / f"{model}.json"
        p.write_text(json.dumps(data, indent=1) + "\n")
        paths.append(p)
    return paths


def check_golden(directory: Path = GOLDEN_DIR) -> list[CheckRecord]:
    """Compare every kernel with its golden file (relative 1e-12 of the case's largest output)."""
    out = []
    for model in golden_cases():
        p = directory / f"{model}.json"
        if not p.exists():
            out.append(CheckRecord(f"golden[{model}]", False, float("inf"), RTOL, f"{p} missing"))
            continue
        data = json.loads(p.read_text())
        worst = 0.0
        for case in data["cases"]:
            got = np.array(evaluate(model, case["inputs"]))
            ref = np.array(case["outputs"])
            scale = max(np.abs(ref).max(), 1e-300)
            worst = max(worst, float(np.abs(got - ref).max() / scale))
        out.append(CheckRecord(f"golden[{model}]", worst <= RTOL, worst, RTOL, f"{len(data['cases'])} cases"))
    return out
