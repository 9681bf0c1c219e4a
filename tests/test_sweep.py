"""primer sweep: the grid, stable case names, resumable results, local processes and a Dask cluster."""
from __future__ import annotations

import json
import os

import pytest

from primer import sweep as sw
from primer.__main__ import main as primer_main
from primer.coupling.rheometer import SuspensionCase

# three coupling steps of 0.4 ms on M1: about 0.1 s (φ = 0) and 1 s (φ = 0.1) per case
GRID = """
phi = [0.0, 0.1]
shear_rate = [50, 100.0]
seed = [0]
t_end = 0.0012
mesh = "M1"
[run]
out = "results"
workers = 1
diffusion_times = 0.0
strain_units = 0.0
"""


def _grid(tmp_path, text=GRID):
    p = tmp_path / "grid.toml"
    p.write_text(text)
    return p


def _results(out):
    return {p.name: json.loads(p.read_text()) for p in out.glob("case-*.json")}


def test_grid_is_the_cartesian_product_with_typed_fields(tmp_path):
    s = sw.load_grid(_grid(tmp_path))
    assert s.out == tmp_path / "results"
    assert [(c.phi, c.shear_rate) for c in s.cases] == [(0.0, 50.0), (0.0, 100.0), (0.1, 50.0), (0.1, 100.0)]
    assert all(isinstance(c.shear_rate, float) and c.t_end == 0.0012 and c.mesh == "M1" for c in s.cases)
    s2 = sw.load_grid(_grid(tmp_path, GRID + "\n"), quick=True, seed=3)
    assert {c.seed for c in s2.cases} == {3}


def test_case_hash_is_stable_and_distinguishes_cases():
    a = SuspensionCase(phi=0.1, shear_rate=100.0)
    assert sw.case_hash(a) == sw.case_hash(SuspensionCase(shear_rate=100, phi=0.1))
    assert len(sw.case_hash(a)) == 16
    assert sw.case_hash(a) != sw.case_hash(SuspensionCase(phi=0.1, shear_rate=100.0, seed=1))
    assert sw.case_hash(a) != sw.case_hash(SuspensionCase(phi=0.1, shear_rate=100.0, drag="stokes"))
    # TOML 100 (an integer) and 100.0 name the same case
    s = sw.parse_grid({"phi": [0.1], "shear_rate": [100], "seed": 0})
    assert sw.case_hash(s.cases[0]) == sw.case_hash(a)


def test_case_names_are_those_of_the_committed_atlas_and_follow_a_changed_default(monkeypatch):
    """Names of three cases of lesson 11's full atlas run (its result files are named so): a field added
    later at its default, or any refactoring of the hash, must leave them. Every SuspensionCase field has a
    frozen baseline value, and a default that moves away from it gives the case a new name (simulated by
    moving the baseline): a cached result run at the old default is not read as the new one's."""
    import dataclasses
    assert sw.case_hash(SuspensionCase(phi=0.0, shear_rate=20.0, t_end=4.0)) == "05fd153f0bb3ae77"
    assert sw.case_hash(SuspensionCase(phi=0.1, shear_rate=20.0, t_end=4.0, drag="di_felice_paper",
                                       force_update="every_step", sector=8)) == "0cf5c5fa25fd871a"
    assert sw.case_hash(SuspensionCase(phi=0.1, shear_rate=100.0, t_end=4.0, buoyancy=False,
                                       sector=8)) == "117480cad0460eff"
    assert {f.name for f in dataclasses.fields(SuspensionCase)} == set(sw.HASH_BASELINE)
    case = SuspensionCase(phi=0.1, shear_rate=100.0)
    before = sw.case_hash(case)
    monkeypatch.setitem(sw.HASH_BASELINE, "steps_per_contact", 25.0)
    assert sw.case_hash(case) != before
    monkeypatch.delitem(sw.HASH_BASELINE, "tangential")
    with pytest.raises(RuntimeError, match=r"fields \['tangential'\] have no entry in primer.sweep.HASH_BASELINE"):
        sw.case_hash(case)


@pytest.mark.parametrize("data, words", [
    ({"shear_rate": [1.0]}, "needs phi"),
    ({"phi": [0.1], "shear_rate": [1.0], "visc": 1e-3}, "grid key 'visc' is not allowed"),
    ({"phi": [0.7], "shear_rate": [1.0]}, "phi = 0.7 is not allowed"),
    ({"phi": [0.1], "shear_rate": []}, "shear_rate = [] is not allowed"),
    ({"phi": [0.1], "shear_rate": ["fast"]}, "shear_rate = 'fast' is not allowed"),
    ({"phi": [0.1], "shear_rate": [1.0], "run": {"threads": 2}}, "[run] key 'threads' is not allowed"),
])
def test_bad_grids_name_the_key_and_value(data, words):
    with pytest.raises(sw.GridError, match=None) as e:
        sw.parse_grid(data)
    assert words in str(e.value)


def test_local_processes_then_resume(tmp_path):
    grid = _grid(tmp_path)
    out = tmp_path / "results"
    assert primer_main(["sweep", str(grid)]) == 0
    first = _results(out)
    assert len(first) == 4
    for name, r in first.items():
        assert name == f"case-{r['hash']}.json"
        assert r["case"]["mesh"] == "M1" and r["result"]["t_end"] == pytest.approx(0.0012)
        T = r["result"]["total_torque"]
        assert T > 0
        if r["case"]["phi"] == 0.0:       # no particles: the fluid torque is Eq 8 (π Ω η R⁴ / 2H) to the FEM error
            import math
            omega = r["case"]["shear_rate"] * 0.5e-3 / 15e-3
            assert T == pytest.approx(math.pi * omega * 1e-3 * 15e-3**4 / (2 * 0.5e-3), rel=1e-3)
        else:
            assert r["result"]["n_particles"] > 1000
    assert not list(out.glob(".*tmp"))                       # no temporary files left
    mtimes = {p.name: p.stat().st_mtime_ns for p in out.glob("case-*.json")}
    rows = sw.run_sweep(sw.load_grid(grid), log=lambda *a: None)
    assert [r["status"] for r in rows] == ["skipped"] * 4
    assert {p.name: p.stat().st_mtime_ns for p in out.glob("case-*.json")} == mtimes
    summary = json.loads((out / "summary.json").read_text())
    assert all(r["total_torque"] > 0 for r in summary["cases"])


def test_failed_case_loses_only_itself(tmp_path, monkeypatch):
    """A case that raises is reported and leaves no file; the others are written; a rerun retries it."""
    import primer.coupling.rheometer as rheometer

    real = rheometer.run_to_steady_state
    def flaky(case, *a, **k):
        if case.shear_rate == 100.0:
            raise RuntimeError("node lost")
        return real(case, *a, **k)

    grid = _grid(tmp_path, GRID.replace("phi = [0.0, 0.1]", "phi = [0.0]").replace("workers = 1", "workers = 0"))
    monkeypatch.setattr(rheometer, "run_to_steady_state", flaky)
    rows = sw.run_sweep(sw.load_grid(grid), log=lambda *a: None)
    assert [r["status"] for r in rows] == ["done", "failed"]
    assert "node lost" in rows[1]["error"]
    assert len(_results(tmp_path / "results")) == 1
    # its failure is kept beside the results, with the case and the error, for whoever reads the folder
    (record,) = (tmp_path / "results").glob("failed-*.json")
    failed = json.loads(record.read_text())
    assert failed["case"]["shear_rate"] == 100.0 and "node lost" in failed["error"]
    assert primer_main(["sweep", str(grid)]) == 1            # the CLI reports the failure
    monkeypatch.setattr(rheometer, "run_to_steady_state", real)
    rows = sw.run_sweep(sw.load_grid(grid), log=lambda *a: None)
    assert [r["status"] for r in rows] == ["skipped", "done"]
    assert not list((tmp_path / "results").glob("failed-*.json"))     # run again and done: the record goes


def test_atomic_write_leaves_nothing_on_error(tmp_path):
    target = tmp_path / "case-x.json"
    with pytest.raises(ValueError):
        sw.write_atomic(target, {"bad": float("nan")})
    assert list(tmp_path.iterdir()) == []


def test_dask_local_cluster_and_resume(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    grid = _grid(tmp_path, GRID.replace("phi = [0.0, 0.1]", "phi = [0.0]").replace("seed = [0]", "seed = [0, 1]"))
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cluster:
        assert primer_main(["sweep", str(grid), "--scheduler", cluster.scheduler_address]) == 0
        out = tmp_path / "results"
        res = _results(out)
        assert len(res) == 4 and {r["case"]["seed"] for r in res.values()} == {0, 1}
        with distributed.Client(cluster.scheduler_address) as client:
            rows = sw.run_sweep(sw.load_grid(grid), client=client, log=lambda *a: None)
            assert [r["status"] for r in rows] == ["skipped"] * 4
            # a missing result is recomputed on the cluster, the rest skipped
            victim = next(iter(out.glob("case-*.json")))
            victim.unlink()
            rows = sw.run_sweep(sw.load_grid(grid), client=client, log=lambda *a: None)
            assert sorted(r["status"] for r in rows) == ["done", "skipped", "skipped", "skipped"]
            assert victim.exists()


def test_dry_run_lists_cases(tmp_path, capsys):
    assert primer_main(["sweep", str(_grid(tmp_path)), "--dry-run", "--quick"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 4 and all("todo" in line and "case-" in line for line in lines)


def test_killed_sweep_keeps_finished_cases(tmp_path):
    """Kill the sweep process mid-run: finished cases stay, nothing half-written, a rerun does the rest."""
    import signal
    import subprocess
    import sys
    import time

    grid = _grid(tmp_path, GRID.replace("phi = [0.0, 0.1]", "phi = [0.0]").replace("shear_rate = [50, 100.0]",
                 "shear_rate = [20, 40, 60, 80]").replace("t_end = 0.0012", "t_end = 0.03").replace("workers = 1", "workers = 0"))
    out = tmp_path / "results"
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    proc = subprocess.Popen([sys.executable, "-m", "primer", "sweep", str(grid)], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60
        while not list(out.glob("case-*.json")) and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.05)
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.wait(timeout=30)
    done = sorted(p.name for p in out.glob("case-*.json"))
    assert 1 <= len(done) < 4, done                     # killed after the first case, before the last
    for p in out.glob("case-*.json"):
        json.loads(p.read_text())                         # every file that exists is complete
    rows = sw.run_sweep(sw.load_grid(grid), log=lambda *a: None)
    assert sum(r["status"] == "skipped" for r in rows) == len(done)
    assert sum(r["status"] == "done" for r in rows) == 4 - len(done)
    assert len(list(out.glob("case-*.json"))) == 4


def test_verify_is_a_run_key_and_on_by_default(tmp_path):
    """[run] verify (default true) tests every steady verdict as the lessons do: the pure fluid, declared
    steady, is continued to twice its time and its result carries the verdict; verify = false does not."""
    assert sw.load_grid(_grid(tmp_path)).verify is True
    assert sw.load_grid(_grid(tmp_path, GRID + "verify = false\n")).verify is False
    with pytest.raises(sw.GridError, match="verify = 'yes' is not allowed: use true or false"):
        sw.load_grid(_grid(tmp_path, GRID + 'verify = "yes"\n'))
    fields = SuspensionCase(phi=0.0, shear_rate=100.0, t_end=0.1).as_dict()
    checked = sw.run_one(fields, diffusion_times=0.0, strain_units=0.0)["result"]
    plain = sw.run_one(fields, diffusion_times=0.0, strain_units=0.0, verify=False)["result"]
    assert checked["declared_steady"] and checked["verdict"]["held"] and checked["steady"]
    assert checked["verdict"]["continued_to"] == pytest.approx(2 * checked["verdict"]["declared_at"])
    assert "verdict" not in plain and plain["steady"]


def test_carriers_is_a_run_key_off_by_default_and_on_in_the_atlas(tmp_path):
    """[run] carriers (default false) asks every case for its carrier split (run_one's ``carriers``); the atlas
    grid turns it on."""
    from primer import lesson11
    assert sw.load_grid(_grid(tmp_path)).carriers is False
    assert sw.load_grid(_grid(tmp_path, GRID + "carriers = true\n")).carriers is True
    with pytest.raises(sw.GridError, match="carriers = 1 is not allowed: use true or false"):
        sw.load_grid(_grid(tmp_path, GRID + "carriers = 1\n"))
    assert sw.parse_grid(lesson11.grid_data({}), lesson11.GRID.parent).carriers is True
