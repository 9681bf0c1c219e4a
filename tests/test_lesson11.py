"""Lesson 11, the sensitivity atlas: a tiny real run through the sweep's machinery, its numbers recomputed from
the case files, every placeholder of the page found in the results, and the fits checked by hand."""
from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from primer import lesson11
from primer.reference import PAPER_INCREASE_AT_100

PAGE = Path(__file__).resolve().parents[1] / "lessons" / "lesson11.md"
# three coupling steps: far from steady (the lesson must say so), enough to exercise every path
TINY = dict(lesson11.PARAMETERS["quick"], rows=["default", "no_buoyancy", "set_I", "viscous_force_physical"], t_end=0.0012,
            workers=0)


def assert_page_reads(res, name):
    """Every ``{{ name/... }}`` placeholder of the page is a value that ``res`` holds."""
    paths = re.findall(r"\{\{\s*" + name + r"/([^\s}]+)", PAGE.read_text())
    assert paths
    for path in paths:
        node = res
        for part in path.split("/"):
            node = node[part]
        assert node is not None, path


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    cases = tmp_path_factory.mktemp("atlas-cases")
    return lesson11.compute(dict(TINY, cases=str(cases))), cases


def test_every_number_is_the_case_files_and_nothing_short_is_called_steady(tiny):
    res, cases = tiny
    files = {}
    for p in cases.glob("case-*.json"):
        d = json.loads(p.read_text())
        files[(d["case"]["phi"], d["case"]["shear_rate"], d["case"]["buoyancy"], d["case"]["momentum_set"],
               d["case"]["viscous_force"])] = d["result"]
    assert len(files) == 2 + 8          # one pure fluid per rate (shared), four rows × two rates at φ = 0.1
    assert len(res["increase"]) == 8 and not any(e["steady"] for e in res["increase"])
    for e in res["increase"]:
        r = files[(0.1, e["shear_rate"], e["row"] != "no_buoyancy", "I" if e["row"] == "set_I" else "II",
                   "physical" if e["row"] == "viscous_force_physical" else "printed")]
        b = files[(0.0, e["shear_rate"], True, "II", "printed")]
        for key in lesson11.MEASURES:
            assert e[key] == pytest.approx(r[key] / b[key] - 1.0, rel=1e-12)
    assert all(s["status"] == "NOT STEADY" and "not steady" in s["primer"] for s in res["summary"])
    assert all("not steady" in cell for table in res["page"]["tables"].values()
               for cell in table.split("|") if "%" in cell)


def test_the_page_reads_only_what_the_results_hold(tiny):
    res, _ = tiny
    full = lesson11.compute(dict(TINY, cases=res["cases_dir"]))
    assert full["increase"] == res["increase"]          # resumed: the files are read, nothing is rerun
    assert_page_reads(res, "lesson11")


def test_the_line_fit_is_the_line_through_two_points_with_its_error_propagated():
    g, T, e = np.array([20.0, 100.0]), np.array([1.0, 4.0]), np.array([0.1, 0.2])
    c, ec, s = lesson11._line_fit(g, T, e)
    assert s == pytest.approx(3.0 / 80.0) and c == pytest.approx(1.0 - 20.0 * 3.0 / 80.0)
    # c = (γ2 T1 - γ1 T2)/(γ2 - γ1): its error is √(γ2² e1² + γ1² e2²)/(γ2 - γ1)
    assert ec == pytest.approx(math.hypot(100.0 * 0.1, 20.0 * 0.2) / 80.0, rel=1e-12)


def test_the_plot_is_drawn(tiny, tmp_path):
    res, _ = tiny
    lesson11.plot(res, tmp_path)
    assert (tmp_path / "lesson11_atlas.png").stat().st_size > 10_000


def test_unknown_rows_are_refused_by_name():
    with pytest.raises(ValueError, match=r"rows = \['nope'\] is not allowed"):
        lesson11.grid_data(dict(TINY, rows=["default", "nope"]))


def test_the_case_files_go_into_the_lessons_output_folder(tmp_path, monkeypatch):
    from primer import _lesson
    monkeypatch.delenv("PRIMER_ATLAS_CASES", raising=False)
    key = lesson11.cases_folder({}).name
    assert lesson11.cases_folder({}, out=tmp_path) == tmp_path / lesson11.CASES / key
    assert lesson11.cases_folder({}) == Path("primer-output") / lesson11.CASES / key
    assert lesson11.cases_folder({"cases": str(tmp_path / "mine")}, out=tmp_path) == tmp_path / "mine"
    monkeypatch.setenv("PRIMER_ATLAS_CASES", str(tmp_path / "env"))
    assert lesson11.cases_folder({}, out=tmp_path) == tmp_path / "env" / key
    # and the lesson runner hands its output folder to a compute that takes one
    seen = {}

    class Module:
        PARAMETERS = {"quick": {}, "full": {}}

        @staticmethod
        def compute(params, seed=0, out=None):
            seen["out"] = out
            return {}

        plot = staticmethod(lambda results, out: None)

    _lesson.run_shaped(Module, tmp_path / "lesson11")
    assert seen["out"] == tmp_path / "lesson11"


def test_notebook_run_is_declared_short():
    from primer.coupling.rheometer import steady_min_time
    from primer.sweep import parse_grid
    nbp, quick = lesson11.PARAMETERS["notebook"], lesson11.PARAMETERS["quick"]
    assert set(nbp) == set(quick) and nbp["t_end"] < quick["t_end"]
    sweep = parse_grid(lesson11.grid_data(nbp))
    assert all(nbp["t_end"] < steady_min_time(c) for c in sweep.cases)


def test_read_only_counts_the_missing_cases_and_runs_nothing(tiny, tmp_path):
    res, cases = tiny
    # a folder holding only some of the files: the page says how many, nothing is run
    partial = tmp_path / "partial"
    partial.mkdir()
    files = sorted(cases.glob("case-*.json"))
    for p in files[:3]:
        (partial / p.name).write_text(p.read_text())
    read = lesson11.compute(dict(TINY, cases=str(partial), read_only=True))
    assert sorted(p.name for p in partial.glob("case-*.json")) == [p.name for p in files[:3]]
    assert read["total_cases"] == res["total_cases"] == len(files)
    assert read["missing"] == len(files) - 3 and res["missing"] == 0
    assert read["page"]["cases_run"] == f"3 of its {len(files)} cases, the others not run yet"
    assert read["failed"] == [] and read["page"]["failed"] == "none"
    # a case the sweep could not run is named with its row and error, and is not counted as still to run
    from primer.sweep import failure_path, parse_grid, result_path
    sweep = parse_grid(lesson11.grid_data(TINY), lesson11.GRID.parent)
    fixed = {k: v[0] for k, v in sweep.axes.items() if k not in ("phi", "shear_rate")}
    row, rate = next((r, g) for r in ("no_buoyancy", "default") for g in (100.0, 20.0)
                     if not result_path(partial, sweep.row_case(r, phi=0.1, shear_rate=g, **fixed)).exists())
    case = sweep.row_case(row, phi=0.1, shear_rate=rate, **fixed)
    (partial / failure_path(partial, case).name).write_text(json.dumps({"case": {}, "error": "SimulationError: runaway"}))
    read = lesson11.compute(dict(TINY, cases=str(partial), read_only=True))
    assert read["failed"] == [{"row": row, "phi": 0.1, "shear_rate": rate,
                               "file": failure_path(partial, case).name, "error": "SimulationError: runaway"}]
    assert read["missing"] == len(files) - 4
    assert read["page"]["cases_run"] == f"3 of its {len(files)} cases, 1 failed, the others not run yet"
    assert read["page"]["failed"].startswith(f"`{row}` at φ = 0.10, {rate:g} s⁻¹ (SimulationError")
    # the cases not run are named, per φ and rate, and the failed one is not among them
    assert res["not_run"] == [] and res["page"]["left_out"] == "nothing"
    for c in read["not_run"]:
        case = sweep.row_case(c["row"], phi=c["phi"], shear_rate=c["shear_rate"], **fixed)
        assert not result_path(partial, case).exists() and not failure_path(partial, case).exists()
        assert f"at φ = {c['phi']:.2f}, {c['shear_rate']:g} s⁻¹" in read["page"]["left_out"]
    assert {"row": row, "phi": 0.1, "shear_rate": rate} not in read["not_run"]
    assert len(read["not_run"]) + 3 + 1 >= len(files)     # (rows share their pure fluid: counted per row)


def test_a_failure_is_named_by_its_cause_without_the_remedies_or_the_checkpoint():
    held = ("HeldDragError: held drag is unstable at t = 0.0012 s: it has amplified the slip of particle 1 18.3-fold "
            "(β Δt/m = 3.07 > 2 now, void fraction 0.345, drag = 'di_felice'): its drag relaxation time m/β = ...")
    assert lesson11._short_error(held).endswith("18.3-fold (β Δt/m = 3.07 > 2 now, void fraction 0.345, drag = "
                                                "'di_felice')")
    dem = ("SimulationError: DEM run stopped at step 242603: runaway overlap (overlap above the limit) (particle id "
           "1104); checkpoint written to dem-failure-step242603.npz")
    assert lesson11._short_error(dem) == dem.split("; checkpoint")[0]
    assert lesson11._short_error("ValueError: bad") == "ValueError: bad"


def test_a_row_reaches_the_papers_increase_only_when_steady_and_within_two_errors():
    def entry(row, value, error, steady):
        return ({"row": row, "phi": 0.1, "shear_rate": 100.0, "steady": steady, "t_end": 4.0, "strain_units": 400.0}
                | {k: value for k in lesson11.MEASURES} | {k + "_error": error for k in lesson11.MEASURES})
    res = {"rows": ["a", "b", "c"], "changes": {"a": {}, "b": {}, "c": {}}, "notes": {}, "total_cases": 4, "failed": [],
           "missing": 0, "rates": [100.0], "phis": [0.0, 0.1], "cases": [], "fits": [],
           "paper_increase_at_100": {"0.10": 0.05},
           # a: 4 % ± 0.4 % misses 5 % by more than two errors; b: 4.5 ± 0.3 % reaches it; c: 20 %, not steady
           "increase": [entry("a", 0.04, 0.002, True), entry("b", 0.045, 0.003, True), entry("c", 0.2, 0.001, False)]}
    page = lesson11._page(res)
    assert page["reaching"]["0.10"].startswith("`b` (") and "`a`" not in page["reaching"]["0.10"]
    assert "`c`" not in page["reaching"]["0.10"] and page["largest"]["0.10"].startswith("`b` by")
    # the largest of all, steady or not, is c's, and says that it is not steady
    assert page["largest_any"]["0.10"].startswith("`c` by") and "not steady" in page["largest_any"]["0.10"]
    res["increase"] = [entry("a", 0.04, 0.002, True), entry("c", 0.2, 0.001, False)]
    assert lesson11._page(res)["reaching"]["0.10"] == "none of the 1 steady rows (of 2 run)"


FULL_RUN = PAGE.parent / "full-runs" / "lesson11" / "results.json"


def _committed_full_run() -> dict:
    """The committed full run's results (``lessons/full-runs/lesson11/results.json``)."""
    return json.loads(FULL_RUN.read_text())


def test_the_committed_full_run_holds_every_word_the_page_reads_and_its_words_follow_from_its_numbers():
    res = _committed_full_run()
    assert_page_reads(res, "lesson11_full")
    assert lesson11._page(res) == res["page"]
    assert res["run"]["cases_done"] == res["total_cases"] - res["missing"]


def test_the_committed_full_run_lacks_only_the_rows_the_page_says_came_later():
    """The page says the committed full run has every row of the grid but ``set_I`` and ``viscous_force_physical``
    (added after it ran)."""
    from primer._toml import tomllib
    grid = tomllib.loads(lesson11.GRID.read_text(encoding="utf-8"))["rows"]
    committed = _committed_full_run()["rows"]
    assert set(grid) - set(committed) == {"set_I", "viscous_force_physical"} and set(committed) <= set(grid)


def test_the_pages_words_on_friction_at_the_plates_hold_for_the_committed_numbers():
    """The page's section "Friction at the plates": at 30 % the default is not steady, both frictionless rows
    are steady, smooth plates lie more than two errors below the default and within two combined errors of
    no friction at all; at 10 % the steady default lies more than two errors above smooth plates; the
    fluid-τ part moves less than the total."""
    res = _committed_full_run()
    inc = {(r["row"], r["phi"]): r for r in res["increase"] if r["shear_rate"] == 100.0}
    d3, w3, f3 = inc[("default", 0.3)], inc[("wall_frictionless", 0.3)], inc[("frictionless", 0.3)]
    assert not d3["steady"] and w3["steady"] and f3["steady"]
    two = lambda a, b, key: 2 * math.hypot(a[key + "_error"], b[key + "_error"])   # noqa: E731
    assert d3["total_torque"] - w3["total_torque"] > two(d3, w3, "total_torque")
    assert abs(w3["total_torque"] - f3["total_torque"]) <= two(w3, f3, "total_torque")
    d1, w1 = inc[("default", 0.1)], inc[("wall_frictionless", 0.1)]
    assert d1["steady"] and w1["steady"] and d1["total_torque"] - w1["total_torque"] > two(d1, w1, "total_torque")
    for d, w in ((d3, w3), (d1, w1)):
        assert abs(d["fluid_torque"] - w["fluid_torque"]) < abs(d["total_torque"] - w["total_torque"])


def test_the_quick_run_is_long_enough_for_a_tested_verdict_at_every_rate():
    """The steady rule waits its minimum time and a verdict is tested to twice it: a quick t_end below that at
    any rate could only ever print 'not steady' there."""
    from primer.coupling.case import SuspensionCase
    from primer.coupling.rheometer import steady_min_time
    quick = lesson11.PARAMETERS["quick"]
    for rate in quick["rates"]:
        case = SuspensionCase(phi=max(quick["phis"]), shear_rate=rate, sector=8, t_end=quick["t_end"])
        assert quick["t_end"] >= 2 * steady_min_time(case), rate


def test_the_pages_words_on_the_mesh_and_the_void_fraction_hold_for_the_committed_numbers():
    """The page's section "The mesh and the void fraction" (φ = 10 %, 100 1/s): with the kernel the three meshes
    lie within a fifth of their distance to the paper's +5 % of one another ("hardly moves"); the centre void
    fraction on M2 lies more than two combined errors above it on M1; on M3 it failed; M2_centre's motor
    reading is the largest increase of any steady row and measure, and more than two errors short of +5 %."""
    res = _committed_full_run()
    inc = {r["row"]: r for r in res["increase"] if r["shear_rate"] == 100.0 and r["phi"] == 0.1}
    kernel = [inc[row]["total_torque"] for row in ("default", "M2", "M3")]
    assert all(inc[row]["steady"] for row in ("default", "M2", "M3", "centre", "M2_centre"))
    paper = PAPER_INCREASE_AT_100[0.1]
    assert max(kernel) - min(kernel) < 0.2 * (paper - max(kernel))
    c1, c2 = inc["centre"], inc["M2_centre"]
    assert c2["total_torque"] - c1["total_torque"] > 2 * math.hypot(c1["total_torque_error"], c2["total_torque_error"])
    failed = {(f["row"], f["phi"]): f["error"] for f in res["failed"] if f["shear_rate"] == 100.0}
    for key in (("M3_centre", 0.1), ("M2_centre", 0.3)):     # "within a few coupling steps" (0.4 ms each)
        t = float(re.match(r"HeldDragError: held drag is unstable at t = ([0-9.e-]+) s", failed[key]).group(1))
        assert t <= 5 * 4e-4, key
    best = max((r[m], r["row"], m) for r in inc.values() for m in lesson11.MEASURES if r["steady"] and r[m] is not None)
    assert best[1:] == ("M2_centre", "motor_torque")
    assert paper - c2["motor_torque"] > 2 * c2["motor_torque_error"]


def test_the_full_runs_intercepts_are_every_row_run_at_both_rates_and_none_is_a_yield_stress():
    """The page's intercept table holds a fit for every row whose cases ran at both rates (φ = 10 %), and the
    default's particle intercept is negative beyond two standard errors: no "yield stress" in the default
    model, and none in any steady row."""
    res = _committed_full_run()
    ran = {(c["row"], c["phi"], c["shear_rate"]) for c in res["cases"]}
    both = {(row, 0.1) for row in res["rows"]
            if all((row, phi, g) in ran for phi in (0.0, 0.1) for g in res["rates"])}
    fits = {(f["row"], f["phi"]): f for f in res["fits"]}
    assert set(fits) == both and ("default", 0.1) in both
    f = fits["default", 0.1]
    assert f["steady"] and f["particle_intercept"] + 2 * f["particle_intercept_error"] < 0
    assert not any(f["steady"] and f["particle_intercept"] - 2 * f["particle_intercept_error"] > 0
                   for f in fits.values())
    assert res["page"]["positive_intercepts"] == "none of the steady rows"
    assert res["page"]["negative_intercepts"].endswith(f"of the {sum(f['steady'] for f in fits.values())} steady rows")
    # the page: without plate friction no intercept; with it, an added torque that grows faster than the rate
    for row in ("frictionless", "wall_frictionless"):
        f = fits[row, 0.1]
        assert f["steady"] and abs(f["particle_intercept"]) <= 2 * f["particle_intercept_error"], row
    inc = {(e["row"], e["shear_rate"]): e for e in res["increase"] if e["phi"] == 0.1}
    lo, hi = inc["default", 20.0], inc["default", 100.0]
    assert hi["total_torque"] - lo["total_torque"] > 2 * math.hypot(hi["total_torque_error"], lo["total_torque_error"])
    for rate in (20.0, 100.0):      # "almost nothing": under a tenth of the default's at the same rate
        assert abs(inc["wall_frictionless", rate]["total_torque"]) < 0.1 * inc["default", rate]["total_torque"]


def test_the_kernels_solid_on_the_plate_accounts_for_the_fluid_readings_shortfall_at_ten_percent():
    """The page's section "The fluid's reading and the solid on the plate" (φ = 10 %, 100 1/s): the kernel puts
    about 6 % solid on the top plate at the start and the centre void fraction under 1 %; every steady, buoyant
    kernel row's ε τ reading falls short of its τ reading by that solid fraction within half a percentage point
    (the start's packing against the steady one; were the shortfall something else, the rows would scatter by
    points, as they do at 30 %); without buoyancy the shortfall is smaller by more than two points; with the
    centre void fraction the reading is not short."""
    res = _committed_full_run()
    solid = res["plate_solid_fraction"]
    inc = {r["row"]: r for r in res["increase"] if r["shear_rate"] == 100.0 and r["phi"] == 0.1}
    assert 0.05 < solid["default_0.10"] < 0.08 and solid["centre_0.10"] < 0.01 and solid["M2_centre_0.10"] < 0.01
    kernel = [row for row, e in inc.items() if e["steady"] and "void_fraction" not in res["changes"][row]
              and res["changes"][row].get("buoyancy", True)]
    assert {"default", "M2", "M3", "frictionless", "stiffer"} <= set(kernel)
    for row in kernel:
        assert abs(lesson11.reading_ratio(inc[row]) + solid[f"{row}_0.10"]) < 0.005, row
    assert lesson11.reading_ratio(inc["no_buoyancy"]) - lesson11.reading_ratio(inc["default"]) > 0.02
    assert lesson11.reading_ratio(inc["centre"]) > -0.01 and lesson11.reading_ratio(inc["M2_centre"]) > 0
    # at 30 % the start does not predict the end (the page says so): the steady rows scatter by points
    at30 = [r for r in res["increase"] if r["shear_rate"] == 100.0 and r["phi"] == 0.3 and r["steady"]]
    assert max(abs(lesson11.reading_ratio(r) + solid[f"{r['row']}_0.30"]) for r in at30) > 0.03


def test_a_carrier_split_whose_budget_does_not_close_is_named():
    """The carrier tables name the rows whose closure lies beyond CLOSURE_STANDARD_ERRORS and PER_STEP_CLOSURE (not
    those within either — a per-step closure's remainder of 2e-8 has a far smaller standard error —, nor rows
    the budgets do not book or did not measure)."""
    def split(closure, error):
        part = {"mean": 0.5, "error": 0.01}
        return {"fluid": part, "particles": part, "sources": part, "closure": {"mean": closure, "error": error}}
    cases = [{"row": "a", "phi": 0.1, "shear_rate": 100.0, "steady": True, "carriers": split(0.0009, 0.0003)},
             {"row": "b", "phi": 0.1, "shear_rate": 100.0, "steady": True, "carriers": split(0.0010, 0.0003)},
             {"row": "c", "phi": 0.1, "shear_rate": 100.0, "steady": True, "carriers": {"not_booked": "x: y"}},
             {"row": "e", "phi": 0.1, "shear_rate": 100.0, "steady": True, "carriers": split(2e-8, 1e-10)},
             {"row": "d", "phi": 0.1, "shear_rate": 100.0, "steady": True}]
    tables, cells, unclosed = lesson11._carrier_tables({"rates": [100.0], "phis": [0.0, 0.1], "cases": cases})
    assert unclosed == {"0.10_100": "`b` (0.10 ± 0.06 %)"}
    assert cells["c_0.10_100"]["fluid"] == "(not booked: x)" and cells["d_0.10_100"]["fluid"] == "(not measured)"
    assert "| `a` | 50.00 ± 2.00 % |" in tables["0.10_100"]
