"""The benchmarks page: measurement files in, tables and figures out; the scripts write what the page reads.
Nothing here runs a benchmark."""
import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
sys.path.insert(0, str(ROOT / ".ci"))

import cfd_dem  # noqa: E402
import check_site  # noqa: E402
import dem  # noqa: E402
import page  # noqa: E402

MACHINE = {"name": "test box", "cpus": 2}


def _dem_file(**kw):
    data = {"benchmark": "dem", "date": "2031-02-03", "machine": MACHINE, "host": "idle",
            "entries": [{"label": "v99", "note": "flat loop over slots: pair kernel 4.0 -> 1.4",
                         "records": [{"case": "slab_phi010", "threads": 1, "ns_per_particle_step": 12.34},
                                     {"case": "slab_phi010", "threads": 2, "ns_per_particle_step": 6.71},
                                     {"case": "dense_phi058", "threads": 1,
                                      "ns_per_particle_step_range": [181.04, 186.12], "runs": 3}]}]}
    data.update(kw)
    return data


def _cfd_row(**kw):
    row = {"phi": 0.1, "sector": 8, "threads": 1, "n_particles": 1055, "cfd_dt": 1e-4, "per_step_s": 0.0123,
           "dem_seconds": 0.008, "fluid_seconds": 0.003, "coupling_seconds": 0.001, "rest_seconds": 0.0003,
           "per_simulated_second_s": 123.0, "ns_per_particle_step_dem": 45.67, "host_speedup": 1.0}
    row.update(kw)
    return row


def _folder(tmp_path, **files):
    tmp_path.mkdir(parents=True, exist_ok=True)
    for name, data in files.items():
        (tmp_path / f"{name}.json").write_text(json.dumps(data))
    return tmp_path


def test_load_rejects_a_bad_benchmark_field_and_names_it(tmp_path):
    folder = _folder(tmp_path, good=_dem_file(), bad=_dem_file(benchmark="dme"))
    with pytest.raises(ValueError, match=r"bad\.json: benchmark = 'dme' is not allowed: use one of"):
        page.load(folder)
    with pytest.raises(ValueError, match=r"date = '3 Feb' is not allowed"):
        page.validate(_dem_file(date="3 Feb"), "x.json")
    with pytest.raises(ValueError, match=r"entries\[0\]\.records\[0\]\.case = 'slab' is not allowed"):
        page.validate(_dem_file(entries=[{"label": "a", "records": [{"case": "slab", "threads": 1}]}]))
    with pytest.raises(ValueError, match="a measurement file is one JSON object"):
        page.validate([{"case": "slab_phi010", "threads": 1, "ns_per_particle_step": 1.0}])    # old --json output


def test_markdown_holds_the_numbers_of_a_small_file(tmp_path):
    folder = _folder(tmp_path, **{"dem-a": _dem_file(),
                                  "cfd": {"benchmark": "cfd_dem", "date": "2031-02-04", "machine": MACHINE,
                                          "label": "c1", "note": "drag operator cached", "rows": [_cfd_row()]}})
    table = page.markdown("dem_table", folder)
    row = next(line for line in table.splitlines() if "v99" in line)
    assert "2031-02-03" in row and "test box" in row
    assert "| 12.3 | 6.7 |" in row and "181.0–186.1" in row and "(3 runs)" in row
    assert "pair kernel 4.0 -> 1.4" in page.markdown("dem_notes", folder)
    coupled = page.markdown("cfd_dem", folder)
    assert "| 123 |" in coupled and "45.7" in coupled and "drag operator cached" in coupled
    assert "cfd_dem.png" in coupled
    assert "No coupled measurement" in page.markdown("cfd_dem", _folder(tmp_path / "dem_only", a=_dem_file()))
    assert "test box" in page.markdown("files", folder)
    with pytest.raises(ValueError, match="name = 'nope' is not allowed"):
        page.markdown("nope", folder)


def test_plot_writes_pngs(tmp_path):
    folder = _folder(tmp_path / "r", a=_dem_file(), b=_dem_file(date="2031-02-05"),
                     ref=_dem_file(reference=True, date=None),
                     c={"benchmark": "cfd_dem", "date": "2031-02-04", "machine": MACHINE, "rows": [_cfd_row()]})
    written = page.plot(tmp_path / "fig", folder)
    assert [p.name for p in written] == ["dem.png", "cfd_dem.png"]
    for p in written:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 10_000


def test_the_scripts_write_what_the_page_reads(tmp_path):
    rec = dict(case="slab_phi030", phi=0.3, n_particles=25300, threads=2, steps=10, warmup=0,
               contacts_per_particle=1.2, ns_per_particle_step=11.11, seconds=2.8,
               ns_per_particle_step_chunks=[10.9, 11.1, 11.6], rebuilds=0, host_speedup=1.97, speedup=1.9)
    settings = dict(steps=10, warmup=0, threads=[2], cases=["slab_phi030"])
    page.write(tmp_path / "dem-x.json", dem.document([rec], settings, label="v13", note="n", host="idle"))
    page.write(tmp_path / "dem_startup-x.json", dem.startup_document(
        [dict(run=1, cache="cold", seconds_to_first_step=31.0, import_seconds=0.3, setup_seconds=0.3,
              first_step_seconds=30.0),
         dict(run=2, cache="warm", seconds_to_first_step=0.75, import_seconds=0.25, setup_seconds=0.3,
              first_step_seconds=0.02)]))
    row = _cfd_row()
    page.write(tmp_path / "cfd_dem-x.json", cfd_dem.document([row], [], dict(steps=20), note="n"))
    files = page.load(tmp_path)
    assert {f["benchmark"] for f in files} == {"dem", "dem_startup", "cfd_dem"}
    assert all(f["machine"]["name"] and f["date"] for f in files)
    assert "11.1" in page.markdown("dem_table", tmp_path)
    assert "| 31 | 0.75 | 0.25 | 0.30 | 0.02 |" in page.markdown("startup", tmp_path)
    with pytest.raises(ValueError, match="rows"):
        page.write(tmp_path / "bad.json", cfd_dem.document([], [], dict(steps=20)))
    assert not (tmp_path / "bad.json").exists()


def test_committed_results_make_the_page():
    files = page.load()
    assert {f["benchmark"] for f in files} >= {"dem", "dem_startup"}
    for name in page.MAKERS:
        assert page.markdown(name).strip()
    table = page.markdown("dem_table")
    assert "181.0–186.1" in table and "92.9–101.5" in table      # session 4, dense, one / two threads


def test_check_numbers_remakes_the_benchmark_tables(tmp_path):
    folder = _folder(tmp_path / "r", a=_dem_file())
    table = page.markdown("dem_table", folder)

    def site(name, tables):
        d = tmp_path / name
        (d / "benchmarks").mkdir(parents=True)
        (d / "benchmarks" / "index.html").write_text(f"<html><article><p>{table}</p></article></html>")
        (d / "primer-numbers.json").write_text(json.dumps({"benchmarks/": {
            "source": "benchmarks.md", "check": True, "values": [table], "constants": [], "benchmarks": tables}}))
        return d

    assert check_site.check_numbers(site("ok", {"dem_table": table}), folder) == []
    stale = table.replace("12.3", "12.4")         # a table the files do not make (an older build, say)
    assert check_site.check_numbers(site("stale", {"dem_table": stale}), folder) == ["benchmarks.md"]
