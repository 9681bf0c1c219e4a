"""The long-run study's analysis (verification.coupled_long_run) on made-up runs whose answers are known: the
torque blocks, the radial trend, lesson 8's verdict against the long run, and the page written from them.
The runs themselves take half an hour (the study's page)."""
import json

import numpy as np
import pytest

import verification.coupled_long_run as lr


def _run(rate, increase, contact, trend, T0=1.0, strain=400.0, sector=16, wall_friction=None, steady=True):
    """A run at ``rate`` whose torque is T0 (1 + increase(strain)) with contact part T0 contact(strain),
    ⟨r²⟩/R² = 0.5 + trend × strain, and layer counts rising to 100."""
    t = np.arange(1, int(strain) * 10 + 1) * (0.1 / rate)
    g = t * rate
    total = T0 * (1 + increase(g))
    case = dict(phi=0.3, shear_rate=rate, sector=sector, t_end=float(t[-1])) | (
        {} if wall_friction is None else dict(wall_friction=wall_friction))
    w = t > 0.5 * t[-1]
    summary = dict(n_particles=100, strain_units=float(g[-1]), t_end=float(t[-1]), steady=steady, drift_standard_errors=0.3,
                   total_torque=float(total[w].mean()), total_torque_error=1e-3 * T0,
                   contact_torque=float(T0 * contact(g)[w].mean()), contact_torque_error=1e-3 * T0, wall_seconds=1.0,
                   max_overlap=5e-3)
    lt = t[::50]
    return dict(time=t, total=total, contact=T0 * contact(g), fluid=total - T0 * contact(g), radial=0.5 + trend * g,
                layer_time=lt, below=np.minimum(100, lt * rate), above=np.minimum(100, lt * rate),
                summary=summary, case=case)


def _study(lesson_increase=0.08):
    relax = lambda g: 0.03 + 0.05 * np.exp(-g / 30)             # noqa: E731 - a contact torque relaxing over 30 strain
    runs = {"default": _run(100.0, relax, lambda g: relax(g) - 0.005, -2e-5, strain=1000),
            "half_rate": _run(50.0, relax, lambda g: relax(g) - 0.005, -1e-5, T0=0.5, strain=300),
            "smooth_plates": _run(100.0, lambda g: 0.006 + 0 * g, lambda g: 0 * g, -2e-5),
            "lesson_sector": _run(100.0, relax, lambda g: relax(g) - 0.005, -2e-5, sector=8, strain=250),
            "fluid": _run(100.0, lambda g: 0 * g, lambda g: 0 * g, 0.0, strain=50),
            "fluid_half_rate": _run(50.0, lambda g: 0 * g, lambda g: 0 * g, 0.0, T0=0.5, strain=50)}
    return runs


def test_blocks_and_trend_read_the_series():
    run = _run(100.0, lambda g: 0.01 * (g > 200), lambda g: 0.002 + 0 * g, -3e-5, strain=400)
    b = lr.blocks(run, 1.0)
    assert b["strain"][0] == pytest.approx(0.5 * lr.BLOCK_STRAIN) and len(b["strain"]) == 400 / lr.BLOCK_STRAIN
    assert b["increase"][0] == pytest.approx(0.0, abs=1e-12) and b["increase"][-1] == pytest.approx(0.01)
    assert np.allclose(b["contact"], 0.002)
    assert lr.radial_trend(run) == pytest.approx(-3e-5, rel=1e-6)


def test_the_study_refutes_a_verdict_made_before_the_relaxation(tmp_path, monkeypatch):
    """Lesson 8's full run declared the 50/s case steady at +8 % after 40 strain units; the long run (a
    torque relaxing over 30 strain units to +3 %) puts it many standard errors away, and the page says so."""
    full = {"cases": [dict(phi=0.3, shear_rate=50.0, steady=True, strain_units=40.0, total_torque=0.5 * 1.08,
                           total_torque_error=0.5 * 2e-3),
                      dict(phi=0.3, shear_rate=100.0, steady=False, strain_units=400.0, total_torque=1.046,
                           total_torque_error=1e-3)]}
    path = tmp_path / "results.json"
    path.write_text(json.dumps(full))
    monkeypatch.setattr(lr, "LESSON8_FULL", path)
    result = lr.analyse(_study())
    half = result["rows"]["half_rate"]
    assert half["increase"] == pytest.approx(0.03, abs=2e-3) and half["lesson8"]["from_long_run_standard_errors"] > 10
    assert result["rows"]["default"]["peak_strain"] == pytest.approx(0.5 * lr.BLOCK_STRAIN)
    assert result["trend_ratio_half_rate"] == pytest.approx(0.5, rel=1e-6)
    assert result["trend_ratio_smooth"] == pytest.approx(1.0, rel=1e-6)
    assert result["sector_check"]["rms_difference"] == pytest.approx(0.0, abs=1e-12)
    page = lr.write_page(result, "long_run.png")
    assert "**A steady verdict of lesson 8 does not hold**: at 50 s⁻¹" in page
    assert "falls to +3.0" in page and "toward the axis" in page


def test_a_verdict_the_long_run_confirms_is_not_refuted(tmp_path, monkeypatch):
    full = {"cases": [dict(phi=0.3, shear_rate=50.0, steady=True, strain_units=280.0, total_torque=0.5 * 1.0300,
                           total_torque_error=0.5 * 2e-3)]}
    path = tmp_path / "results.json"
    path.write_text(json.dumps(full))
    monkeypatch.setattr(lr, "LESSON8_FULL", path)
    result = lr.analyse(_study())
    assert result["rows"]["half_rate"]["lesson8"]["from_long_run_standard_errors"] < 2
    assert "does not hold" not in lr.write_page(result, "long_run.png")


def test_restarts_are_compared_with_the_long_runs_and_with_the_default_stiffness(tmp_path, monkeypatch):
    """A continued half-rate run replaces the 300-strain one; a restart that reads what the long run's
    second half reads is within two standard errors of it (at both rates: the page says a relaxed start
    skips the transient), one stiffness that moves the torque by 20 SE is reported so, and the figure has
    its fourth panel."""
    monkeypatch.setattr(lr, "LESSON8_FULL", tmp_path / "none.json")
    relax = lambda g: 0.03 + 0.05 * np.exp(-g / 30)             # noqa: E731
    flat = lambda v: (lambda g: v + 0 * g)                     # noqa: E731
    runs = _study()
    runs["half_rate_long"] = _run(50.0, relax, lambda g: relax(g) - 0.005, -1e-5, T0=0.5, strain=800)
    runs["relaxed"] = _run(100.0, flat(0.03), flat(0.025), -2e-5, strain=125)
    runs["relaxed_half_rate"] = _run(50.0, flat(0.03), flat(0.025), -1e-5, T0=0.5, strain=125)
    runs["relaxed_stiff10"] = _run(100.0, flat(0.031), flat(0.026), -2e-5, strain=125)
    runs["relaxed_stiff100"] = _run(100.0, flat(0.06), flat(0.055), -2e-5, strain=125)
    runs["relaxed_stiff10"]["case"]["youngs_modulus"] = 1e6
    runs["relaxed_stiff100"]["case"]["youngs_modulus"] = 1e7
    runs["relaxed_dt2"] = _run(100.0, flat(0.0305), flat(0.0255), -2e-5, strain=125)
    runs["relaxed_dt2"]["case"]["steps_per_contact"] = 25.0
    result = lr.analyse(runs)
    assert result["rows"]["half_rate"]["strain_units"] == pytest.approx(800.0)
    rs = result["restarts"]
    assert rs["relaxed"]["against"] == "default" and rs["relaxed"]["apart_standard_errors"] < 0.1
    assert rs["relaxed_half_rate"]["apart_standard_errors"] < 0.1
    assert rs["relaxed_stiff10"]["apart_standard_errors"] == pytest.approx(0.001 / np.hypot(1e-3, 1e-3), rel=1e-6)
    assert rs["relaxed_stiff100"]["apart_standard_errors"] == pytest.approx(0.03 / np.hypot(1e-3, 1e-3), rel=1e-6)
    page = lr.write_page(result, "long_run.png")
    assert "At both rates, then, a packing relaxed at 100 s⁻¹" in page
    assert "E × 10 leaves the increase within two combined standard errors" in page
    assert "E × 100 leaves the increase 21.21 combined standard errors apart" in page
    assert "25 steps per contact time instead of 50 leaves the increase within two combined standard errors" in page
    assert "| restart, 100/s, DEM step × 2 | 1e+05 | 25 | 125 |" in page
    lr.plot(result, runs, tmp_path / "long_run.png")
    assert (tmp_path / "long_run.png").stat().st_size > 20_000
    # a restart the long run does not confirm is said so
    runs["relaxed_half_rate"] = _run(50.0, flat(0.01), flat(0.005), -1e-5, T0=0.5, strain=125)
    assert "is not, by this measure" in lr.write_page(lr.analyse(runs), "long_run.png")


def test_continued_runs_replace_their_base_runs_and_restarts_name_the_packings_strain(tmp_path, monkeypatch):
    """A run continued twice is read through its whole chain (the longest that has run); the restarts from
    the default's 1000-strain packing say so even when the default's row is its 2000-strain continuation."""
    monkeypatch.setattr(lr, "LESSON8_FULL", tmp_path / "none.json")
    assert lr.continuations("half_rate") == ["half_rate_long", "half_rate_longer"]
    assert lr.continuations("default") == ["default_long", "default_longer"] and lr.continuations("fluid") == []
    relax = lambda g: 0.03 + 0.05 * np.exp(-g / 30)             # noqa: E731
    flat = lambda v: (lambda g: v + 0 * g)                     # noqa: E731
    runs = _study()
    runs["half_rate_long"] = _run(50.0, relax, lambda g: relax(g) - 0.005, -1e-5, T0=0.5, strain=800)
    assert lr.analyse(runs)["rows"]["half_rate"]["strain_units"] == pytest.approx(800.0)
    runs["half_rate_longer"] = _run(50.0, relax, lambda g: relax(g) - 0.005, -1e-5, T0=0.5, strain=1600)
    runs["default_long"] = _run(100.0, relax, lambda g: relax(g) - 0.005, -2e-5, strain=2000)
    runs["relaxed"] = _run(100.0, flat(0.03), flat(0.025), -2e-5, strain=125)
    result = lr.analyse(runs)
    assert result["rows"]["half_rate"]["strain_units"] == pytest.approx(1600.0)
    assert result["rows"]["default"]["strain_units"] == pytest.approx(2000.0)
    assert result["restarts"]["relaxed"]["start_strain_units"] == pytest.approx(1000.0)
    page = lr.write_page(result, "long_run.png")
    assert "contact histories after 1000 strain units" in page and "up to 2000 rim strain units" in page
    # the rule on the chain: the default (relaxed long before 1000 strain units) is steady at 1000 and at
    # 2000; the first verdict is tested by the 2000-strain run and holds, the second is not yet tested
    v = result["verdicts"]["default"]
    assert [t["strain_units"] for t in v] == pytest.approx([1000.0, 2000.0])
    assert v[0]["held"] and v[0]["moved_by_standard_errors"] < 0.1 and "held" not in v[1]
    assert "steady by the rule after 1000 strain units" in page and "the verdict **holds**" in page
    assert "not yet continued to twice that" in page
    # a continuation that moved by 7 SE refutes the verdict
    runs["default_long"] = _run(100.0, lambda g: relax(g) + 0.01, lambda g: relax(g) - 0.005, -2e-5, strain=2000)
    v = lr.analyse(runs)["verdicts"]["default"][0]
    assert not v["held"] and v["moved_by_standard_errors"] == pytest.approx(0.01 / np.hypot(1e-3, 1e-3), rel=1e-3)
    assert "the verdict **does not hold**" in lr.write_page(lr.analyse(runs), "long_run.png")
