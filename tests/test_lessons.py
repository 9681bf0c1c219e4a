"""Smoke-run the lessons as a user would (subprocess, --quick) and check what they report."""
import json
import subprocess
import sys

import pytest


def run_lesson(n, tmp_path):
    out = tmp_path / f"lesson{n}"
    proc = subprocess.run([sys.executable, "-m", f"primer.lesson{n}", "--quick", "--out", str(out)],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "FAIL" not in proc.stdout
    pngs = sorted(p.name for p in out.glob("*.png"))
    assert pngs, "a lesson must write its figures"
    return json.loads((out / "results.json").read_text()), proc.stdout


def test_lesson1(tmp_path):
    res, out = run_lesson(1, tmp_path)
    assert res["torque_at_100_per_s"]["newtonian"] == pytest.approx(5.3014e-7, rel=1e-4)
    assert max(res["weissenberg_rabinowitsch_max_rel_error"].values()) < 1e-10


def test_lesson2(tmp_path):
    res, _ = run_lesson(2, tmp_path)
    assert res["p2_m1_max_rel_error"] < 1e-10
    assert res["gci_p1_at_100"]["reaction"]["observed_order"] == pytest.approx(2.0, abs=0.1)


def test_lesson3(tmp_path):
    res, _ = run_lesson(3, tmp_path)
    assert max(res["max_rel_error_vs_eq9"].values()) <= 1e-6
    assert res["iterations"]["newton"] <= 20


def test_lesson4(tmp_path):
    res, _ = run_lesson(4, tmp_path)
    assert res["spin_up_max_error_over_R_Omega_at_0.1_tvisc"] <= 1e-4
    assert res["power_law_inertia"]["n0.3"]["reynolds_rim"][-1] == pytest.approx(20.9, rel=0.01)


def test_cli_help_lists_subcommands():
    proc = subprocess.run([sys.executable, "-m", "primer", "--help"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0
    assert "reproduce" in proc.stdout and "lesson" in proc.stdout
