"""Lesson 9's bookkeeping: the power shares, the verdict words the page quotes, the figures and the
report, on made-up steady runs (the real runs take minutes: the main job makes them)."""
import json
import math

from primer import lesson9


def _power(scale, lub=0.0):
    terms = {k: {"mean": 0.0, "error": 1e-3 * scale} for k in lesson9.BUDGET_TERMS}
    for k, v in (("motor_total", 1.05 + lub * 0.5), ("viscous_dissipation", 0.9), ("drag_dissipation", 0.05),
                 ("contact_dissipation_residual", 0.1 - lub * 0.3), ("lubrication_dissipation", lub),
                 ("motor_fluid", 1.0), ("motor_contact", 0.05 + lub * 0.5)):
        terms[k] = {"mean": v * scale, "error": 1e-3 * scale}
    return terms | {"from": 0.5, "to": 0.6, "n_samples": 250}


def _row(phi, cutoff, eta, power, steady=True):
    return {"phi": phi, "lubrication": cutoff is not None, "cutoff": cutoff, "label": lesson9._label(phi, cutoff),
            "steady": steady, "relative_viscosity": eta, "error": 1e-3, "motor_relative_viscosity": eta,
            "motor_error": 1e-3, "fluid_part": eta - 0.05, "contact_part": 0.05, "max_overlap": 1e-3, "t_end": 0.6,
            "strain_units": 60.0, "wall_seconds": 10.0, "power": power}


def test_shares_verdicts_figures_and_report(tmp_path, capsys):
    P0 = 2.0
    rows = [_row(0.30, None, 1.05, _power(P0)), _row(0.30, 0.05, 1.05 + 1e-4, _power(P0, 0.01)),
            _row(0.30, 0.5, 1.10, _power(P0, 0.1))]
    shares = lesson9._power_shares(rows, P0)
    assert math.isclose(shares["0.30"]["motor_total"], 1.05)
    assert math.isclose(shares["0.30_lub0.5"]["change_motor_total"], 0.05)
    assert math.isclose(shares["0.30_lub0.5"]["change_motor_total_error"], math.hypot(1e-3, 1e-3))
    assert "change_motor_total" not in shares["0.30"]
    words = lesson9._verdicts(rows, shares)
    assert words["0.30_lub0.5"] == {"plate_torque": "rises", "motor_power": "rises"}
    assert words["0.30_lub"]["plate_torque"] == "is unchanged within two standard errors"
    rows.append(_row(0.10, None, 1.0, None, steady=False))
    rows.append(_row(0.10, 0.5, 1.0, None))
    assert lesson9._verdicts(rows, shares)["0.10_lub0.5"]["plate_torque"].startswith("cannot be compared")
    results = {"runs": rows, "parameters": lesson9.PARAMETERS["quick"],
               "theory": {p: {"einstein": 1.0, "batchelor": 1.0, "krieger_dougherty": 1.0} for p in ("0.10", "0.30")},
               "power": shares, "page": {"power": lesson9._power_page(rows, shares)}}
    lesson9.plot(results, tmp_path)
    for name in ("lesson9_relative_viscosity.png", "lesson9_power_budget.png"):
        assert (tmp_path / name).stat().st_size > 10_000
    lesson9.report(results)
    assert "power budget" in capsys.readouterr().out
    json.dumps(shares)
    # the page has every case's terms: a number, or a word where there cannot be one
    page = results["page"]["power"]
    assert page["0.30"]["motor_total"] == shares["0.30"]["motor_total"]
    assert page["0.10"]["motor_total"] == "not steady"
    assert page["0.10_lub0.5"]["change_motor_total"] == "not steady"
    rows.append(_row(0.10, 0.05, 1.0, _power(P0, 0.01)))
    padded = lesson9._power_page(rows, lesson9._power_shares(rows, P0))
    assert padded["0.10_lub"]["change_motor_total"].startswith("cannot be compared")
    assert isinstance(padded["0.10_lub"]["motor_total"], float)


def test_the_page_says_whether_the_full_films_time_can_hold_a_tested_verdict():
    """At 100 1/s the steady rule's minimum is 0.25 s (one diffusion time) and a verdict is tested to twice it."""
    case = dict(shear_rate=100.0, sector=8, phi=0.3, lubrication=True, lubrication_model="full")
    assert "cannot be steady" in lesson9._full_time_words([case | dict(t_end=0.3)], 0.3)
    assert "0.5 s" in lesson9._full_time_words([case | dict(t_end=0.3)], 0.3)
    assert lesson9._full_time_words([case | dict(t_end=4.0)], 4.0) == "long enough for a tested verdict"


def test_a_verdict_within_the_contacts_relaxation_is_refused_and_gets_no_budget(monkeypatch):
    """Lesson 9 applies lesson 8's refusal: a case whose plate contacts carry more than CONTACT_SHARE of its
    torque is not steady before CONTACT_RELAXATION_STRAIN strain units, and is not continued for a budget."""
    from primer.coupling import rheometer

    class _Sim:
        n, time = 10, 0.4

        def run(self, **kw):
            raise AssertionError("a refused case must not be continued for the power budget")

    summary = dict(steady=True, total_torque=1.0, contact_torque=0.04, strain_units=40.0)
    monkeypatch.setattr(rheometer, "run_to_steady_state", lambda case, **kw: (dict(summary), None, _Sim()))
    res = lesson9._run_case(dict(phi=0.3, shear_rate=100.0, sector=8, t_end=0.8, lubrication=True),
                            budget_strain=5.0)
    assert not res["steady"] and "power" not in res
    assert "strain units" in res["within_relaxation"]
    rows = [_row(0.30, 0.05, 1.05, None, steady=False) | {"model": "squeeze", "within_relaxation": "why"},
            _row(0.10, None, 1.0, None) | {"model": None, "within_relaxation": None}]
    words = lesson9._relaxation_words(rows)
    assert "0.30" in words and "0.10" not in words
    assert lesson9._relaxation_words(rows[1:]) == "no verdict of this run is refused so"
