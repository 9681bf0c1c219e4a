"""Lessons 5 and 6 run and report the numbers their pages quote (quick mode)."""
import json
import os

import pytest

slow = pytest.mark.skipif(os.environ.get("PRIMER_SLOW") != "1", reason="slow: set PRIMER_SLOW=1")


def test_lesson5_quick(tmp_path):
    from primer import lesson5
    lesson5.run(["--out", str(tmp_path), "--quick"])
    res = json.loads((tmp_path / "results.json").read_text())
    assert {p.name for p in tmp_path.glob("*.png")} == {"overlap_history.png", "hertz_scaling.png", "restitution.png",
                                                        "oblique.png", "stick_slip.png"}
    for name in ("overlap_history", "hertz_scaling", "restitution", "oblique", "stick_slip"):
        assert (tmp_path / f"{name}.png").stat().st_size > 10_000
    assert res["hertz"]["max_rel_error_contact_time"] < 5e-3
    assert res["hertz"]["max_rel_error_max_overlap"] < 5e-3
    assert res["hertz"]["max_energy_error"] < 1e-6
    assert res["restitution"]["max_error_tc50"] < lesson5.RESTITUTION_TARGET      # every e and phase at t_c/50
    assert res["restitution"]["max_error_tc50_point"] > 1e-2      # what the averaging removes
    assert abs(res["restitution"]["observed_order"] - 2) < 0.3
    assert res["restitution"]["continuous_max_error"] < 1e-7       # the damped Hertz law itself returns e
    assert res["oblique"]["mu=0.3"]["max_dev_sliding"] < 2e-3
    assert res["oblique"]["max_dev_sliding_e=0.99"] < res["oblique"]["max_dev_sliding"]
    assert res["oblique"]["max_dev_sliding_e=0.5"] > 1e-2          # the documented limit of strong damping
    st = res["stick_slip"]["e=0.9"]
    assert st["max_err_midpoint"] < 1e-2 < st["max_err_endpoint"]
    assert res["rolling"]["rel_error"] < 5e-3
    assert all(row["status"] == "ok" for row in res["summary"])


@slow
def test_lesson6_quick(tmp_path):
    from primer import lesson6
    lesson6.run(["--out", str(tmp_path), "--quick"])
    res = json.loads((tmp_path / "results.json").read_text())
    for p in res["packing"]:
        assert abs(p["phi"] - p["target"]) < 2e-3 and abs(p["n"] - p["n_target"]) <= 1   # within one sphere
    assert res["views"]["difference_in_sd"] < 3          # one packing's two counts: Poisson noise
    nb = res["neighbours"]
    assert abs(nb["pairs_per_particle"][0] / nb["shell_estimate"][0] - 1) < 0.05          # φ = 0.05: dilute shell
    assert nb["pairs_per_particle"][-1] > nb["uniform_estimate"][-1]                       # φ = 0.55: pairs pile up
    ym = res["youngs_modulus"]
    assert ym["stress_max_deviation_in_se"] < 3          # no dependence on E beyond the statistical error
    assert -0.55 < ym["overlap_exponent"] < -0.3         # Hertz: -2/5 at one impact speed; the largest of many
    assert res["slab_stress"]["rel_diff_balance"] < lesson6.BALANCE_TOLERANCE
    assert all(row["status"] == "ok" for row in res["summary"])
    assert (tmp_path / "packing_phi010.vtk").exists()
    assert {p.name for p in tmp_path.glob("*.png")} == {"gap_views.png", "neighbour_search.png",
                                                        "youngs_modulus.png", "slab_stress.png"}
