"""verification.coupled_stiffness: the analysis of the continuations at three stiffnesses, on synthetic series."""
import json

import numpy as np
import pytest

from verification import coupled_stiffness as cs

T0 = 1e-6


def _run(E, total, contact=None, start_time=10.0, rate=100.0):
    n = total.size
    t = start_time + (np.arange(n) + 1) * cs.WINDOW_STRAIN / rate / n
    return {"time": t, "total_torque": total, "contact_torque": total * 0 + 0.02 * T0 if contact is None else contact,
            "max_overlap": np.full(n, 0.02 * (E / 1e5) ** (-2 / 3)), "start_time": start_time,
            "dem_dt": 3e-6, "wall_seconds": 1.0,
            "case": {"youngs_modulus": E, "shear_rate": rate, "cfd_dt": cs.WINDOW_STRAIN / rate / n}}


def _runs(shift):
    rng = np.random.default_rng(1)
    common = T0 * (1.025 + 0.002 * rng.standard_normal(600))
    return {"default": _run(1e5, common), "stiff1000": _run(1e8, common + 1e-4 * T0 * rng.standard_normal(600)),
            "paper": _run(3e9, common + shift * T0)}


def test_the_window_means_leave_out_the_settling_and_the_pairs_share_their_noise():
    runs = _runs(0.0)
    left_out = round(600 * cs.measured_from() / cs.WINDOW_STRAIN)
    runs["paper"]["total_torque"][:left_out] = 5 * T0    # inside the ramp and the settling: left out
    res = cs.analyse(runs, T0)
    d, p = res["runs"]["default"], res["runs"]["paper"]
    sel = cs._strain(runs["default"]) > cs.measured_from() + 1e-9
    assert sel.sum() == 600 - round(600 * cs.measured_from() / cs.WINDOW_STRAIN)   # the ramp and settling left out
    expected = cs.batch_means(runs["default"]["total_torque"][sel], cs.N_BATCHES).mean
    assert d["increase"] == pytest.approx(expected / T0 - 1, rel=1e-12)
    assert expected == pytest.approx(runs["default"]["total_torque"][sel].mean(), rel=1e-3)
    assert p["increase"] == pytest.approx(d["increase"], abs=1e-14)
    assert p["paired_difference"] == pytest.approx(0.0, abs=1e-14) and p["apart_standard_errors"] == pytest.approx(0.0)
    assert res["start_strain_units"] == pytest.approx(1000.0)
    assert d["max_overlap"] / p["max_overlap"] == pytest.approx(30000 ** (2 / 3))


@pytest.mark.parametrize("shift, word", [(0.0, "leaves"), (0.01, "moves")])
def test_the_verdict_follows_the_numbers(shift, word):
    """A 3 GPa run shifted by one percentage point (many SE here) is reported as moving the torque; one
    equal to the default as leaving it."""
    res = cs.analyse(_runs(shift), T0)
    assert abs(res["runs"]["paper"]["paired_difference"] - shift) < 1e-12
    page = cs.write_page(res, "stiffness.png")
    assert f"**The paper's 3 GPa {word} the long-time torque" in page
    assert page.count("\n| ") == 1 + len(cs.STIFFNESSES)
    json.dumps(res)


def test_the_ramp_goes_by_decades_between_the_moduli():
    assert cs.ramp(3e9, 1e5) == [1e6, 1e7, 1e8, 1e9]
    assert cs.ramp(1e8, 1e5) == [1e6, 1e7]
    assert cs.ramp(1e5, 1e5) == []


def test_a_missing_start_names_the_run_to_make(tmp_path):
    with pytest.raises(FileNotFoundError, match="--only default fluid"):
        cs._start_file(tmp_path)


def test_block_means_average_each_block_that_holds_more_than_one_sample():
    from verification.coupled_common import block_means
    strain = np.array([0.2, 0.6, 1.1, 1.5, 1.9, 2.5])       # the last block [2, 3) holds one sample: dropped
    centres, y = block_means(strain, 1.0, np.array([1.0, 3.0, 2.0, 4.0, 6.0, 99.0]))
    assert centres == [0.5, 1.5] and y == [2.0, 4.0]
