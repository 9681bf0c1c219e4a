"""Lesson 10 (the Lees–Edwards cell): the lesson's bookkeeping, and every number its page asks for."""
import re
from pathlib import Path

import numpy as np

from primer import lesson10

PAGE = Path(__file__).resolve().parents[1] / "lessons" / "lesson10.md"


def _fake_run(fields):
    """A run_case result without the run: steady and verified, η_r from Boyer's fit times a factor."""
    from primer import analytic
    from primer.shearcell.study import CellCase
    from dataclasses import asdict
    case = CellCase(**fields)
    eta = float(analytic.relative_viscosity_boyer(case.phi)) * (0.9 if case.friction else 0.7)
    part = lambda v: {"mean": v, "standard_error": 0.01, "n_samples": 100, "n_batches": 10,   # noqa: E731
                      "statistical_inefficiency": 1.0}
    parts = {"fluid": part(1.0), "one_body": part(2.5 * case.phi), "lubrication": part(0.5 * (eta - 1 - 2.5 * case.phi)),
             "contact": part(0.5 * (eta - 1 - 2.5 * case.phi)), "pressure": part(eta), "n1": part(0.0), "n2": part(0.0),
             "contacts": part(100.0), "max_overlap": part(0.01), "cg_iterations": part(50.0)}
    parts["wall"] = part(0.2 * eta) if case.plate_gap else None
    extra = {}
    if case.plate_gap:
        h = 2.0 * case.plate_gap
        y = (np.arange(10) + 0.5) * h / 10
        extra["profile"] = {"y": y.tolist(), "number_density": (0.1 + 0.05 * (np.abs(y - h / 2) > h / 2 - 1.5)).tolist(),
                            "velocity": (0.1 + 0.8 * y / h).tolist(), "area": 400.0, "strain_units": 10}
    return dict(case=asdict(case), steady=True, verified=True, steady_at=10.0, steady_value=eta, steady_error=0.01,
                strain=20.0, eta_r=eta * (1.001 if case.strain_step != 2e-3 else 1.0), standard_error=0.01 * eta,
                drift=0.1, parts=parts, contacts_per_particle=0.4, max_overlap=0.01, steps=10000, wall_seconds=1.0,
                setup_seconds=0.1, ns_per_particle_step=1e4, cg_iterations_per_step=50.0, rebuilds=10,
                series_strain=list(np.linspace(0, 20, 5)), series_eta_r=[eta] * 5, **extra)


def test_every_number_of_the_page_comes_from_the_quick_results(monkeypatch, tmp_path):
    monkeypatch.setattr(lesson10, "_run", _fake_run)
    params = dict(lesson10.PARAMETERS["quick"], workers=1)
    res = lesson10.compute(params)
    for path in re.findall(r"\{\{\s*lesson10/([^\s}]+)", PAGE.read_text()):
        data = res
        for part in path.split("/"):
            data = data[int(part)] if isinstance(data, list) else data[part]
        assert data is not None, path
    assert res["page"]["verdict"]["0.40_mu1"].startswith("within 15 %")     # 0.9 of Boyer
    assert res["page"]["verdict"]["0.40_mu0"].startswith("outside 15 %")    # 0.7 of Boyer
    check_row = [r for r in res["summary"] if r["quantity"].startswith("check at")][-1]
    assert res["checks"][0]["agrees"] and check_row["status"] == "ok"
    # between plates: the particles' shear rate is the profile's slope (0.8 here), the first layer's density
    # over the mean from the profile (0.15 / mean)
    conf = res["page"]["confinement"]
    assert abs(conf["shear_rate"]["0.30_2.5"] - 0.8) < 1e-12
    # the fake profile: 10 bins of 0.5 a in a gap of 5 a, 0.15 within 1.5 a of a plate, 0.1 elsewhere; the
    # reachable band (a, 4a) holds bins 2..7: two of 0.15 and four of 0.1
    assert abs(conf["first_layer"]["0.30_2.5"] - 0.15 / np.mean([0.15, 0.1, 0.1, 0.1, 0.1, 0.15])) < 1e-12
    assert conf["ratio"]["0.30_2.5"] > 0
    lesson10.plot(res, tmp_path)
    assert (tmp_path / "lesson10_relative_viscosity.png").stat().st_size > 10_000
    assert (tmp_path / "lesson10_confinement.png").stat().st_size > 10_000


def test_a_short_run_is_reported_as_not_steady(tmp_path):
    params = dict(lesson10.PARAMETERS["notebook"], max_strain=0.3, min_strain=0.3,
                  checks=[dict(phi=0.3, friction=0.0, strain_step=4e-3)])
    res = lesson10.compute(params)
    assert [r["steady"] for r in res["runs"]] == [False]
    assert res["page"]["eta"]["0.30_mu0"] in ("not steady", "not verified")
    assert {s["status"] for s in res["summary"]} <= {"NOT STEADY", "NOT VERIFIED"}
    assert res["checks"][0]["agrees"] is False
    lesson10.plot(res, tmp_path)
    assert (tmp_path / "lesson10_relative_viscosity.png").exists()
