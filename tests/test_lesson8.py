"""Lesson 8's bookkeeping on runs far too short to be steady: nothing unsteady is reported as a result."""
import json

import pytest

from primer import lesson8


@pytest.fixture(scope="module")
def short():
    params = dict(phis=[0.0, 0.10], rates=[50.0, 100.0], sector=8, t_end=0.002, workers=2,
                  fig8=dict(phi=0.10, rate=100.0, times=[0.001, 0.002], seeds=[0, 1]), checks=[],
                  sector_study=dict(case=lesson8.SECTOR_STUDY["case"] | dict(t_end=0.001), sectors=[1, 4]))
    return lesson8.compute(params)


def test_unsteady_cases_are_not_results(short, tmp_path):
    assert all(not r["steady"] for r in short["cases"])          # 2 ms: far below the physics minimum time
    assert all(not x["steady"] for x in short["increase"])
    assert all(f is None for f in short["fits"].values())
    assert [row["primer"] for row in short["summary"]] == ["not steady"]
    assert short["summary"][0]["status"] == "NOT STEADY"
    assert short["page"]["increase"]["0.10"] == "not steady"
    lesson8.plot(short, tmp_path)
    for name in ("fig7_torque.png", "fig8_particles.png", "fig8_profiles.png", "lesson8_sector.png"):
        assert (tmp_path / name).stat().st_size > 10_000
    json.dumps(short["page"])                                    # the page's values are plain JSON


def test_fig8_profiles_count_the_whole_disk(short):
    """Profiles are normalised (mean 1 over the bins) and the plate layers count k copies per particle."""
    import numpy as np
    case = lesson8.SuspensionCase(**short["fig8_case"])
    pos = short["figure_data"]["positions_0.002"]
    p = lesson8.profiles(pos, case)
    assert np.mean(p["n_z"]) == pytest.approx(1.0, abs=0.02)     # a few centres sit just outside [a, H - a]
    below = int((pos[:, 2] < lesson8.LAYER * case.particle_radius).sum())
    assert p["below"] == below * case.sector


def test_a_verdict_made_within_the_contact_torque_relaxation_is_refused():
    """A steady case whose plate contacts carry more than CONTACT_SHARE of the torque is steady only after
    CONTACT_RELAXATION_STRAIN strain units (the long-run study refutes an earlier verdict); a case whose
    contacts carry less, or that ran long enough, keeps its verdict; an unsteady case stays unsteady."""
    from primer.coupling.rheometer import CONTACT_RELAXATION_STRAIN, CONTACT_SHARE, refuse_within_relaxation
    dense = dict(steady=True, total_torque=1.0, contact_torque=5 * CONTACT_SHARE, strain_units=40.0)
    assert not refuse_within_relaxation(dict(dense))["steady"]
    assert "strain units" in refuse_within_relaxation(dict(dense))["within_relaxation"]
    assert refuse_within_relaxation(dict(dense, strain_units=CONTACT_RELAXATION_STRAIN))["steady"]
    assert refuse_within_relaxation(dict(dense, contact_torque=0.5 * CONTACT_SHARE))["steady"]
    kept = refuse_within_relaxation(dict(dense, steady=False))
    assert not kept["steady"] and "within_relaxation" not in kept


def test_a_finished_run_reanalysed_refuses_its_verdicts_within_the_relaxation(short):
    """reanalyse() applies the refusal to a run's stored case rows and makes Fig 7, the summary and the
    page's case values anew: a refused case gives no increase, a case whose contacts carry little keeps its."""
    import copy
    res = copy.deepcopy(short)
    for r in res["cases"]:
        share = {0.0: 0.0, 50.0: 0.001, 100.0: 0.05}[0.0 if r["phi"] == 0.0 else r["shear_rate"]]
        r.update(steady=True, declared_steady=True, strain_units=40.0, contact_torque=share * r["total_torque"])
    lesson8.reanalyse(res)
    by = {(r["phi"], r["shear_rate"]): r for r in res["cases"]}
    assert not by[0.10, 100.0]["steady"] and "within_relaxation" in by[0.10, 100.0]
    assert by[0.10, 50.0]["steady"] and by[0.0, 100.0]["steady"]
    inc = {x["shear_rate"]: x for x in res["increase"]}
    assert not inc[100.0]["steady"] and inc[50.0]["steady"]
    assert inc[50.0]["increase"] == pytest.approx(by[0.10, 50.0]["total_torque"] / by[0.0, 50.0]["total_torque"] - 1)
    assert res["page"]["increase"]["0.10"] == "not steady"
    assert res["page"]["within_relaxation"] == 1 and res["page"]["steady_cases"] == 3
    assert res["fits"]["0.00"]["n"] == 2 and res["fits"]["0.10"] is None     # one steady point is no fit
    assert [row["primer"] for row in res["summary"]] == ["not steady"]
    assert res["page"]["intercept_words"]["0.10"] == "not steady (no fit)"
    assert res["page"]["intercept_words"]["0.00"].startswith(f"{res['fits']['0.00']['intercept'] * 1e9:.2f}")
