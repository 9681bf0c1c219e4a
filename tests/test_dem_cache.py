"""numba's cache of the DEM kernels survives from one process to the next under NUMBA_CACHE_DIR.

primer.dem drops its cache files when any of its sources changed (_cacheguard: numba itself only
watches a function's own file). The stamp must sit in the directory numba really uses; with
NUMBA_CACHE_DIR set, a stamp missing from the first run made the second run delete the fresh cache and
compile everything again (35 s instead of 0.8 s to the first step).
"""
import os
import subprocess
import sys

CHILD = """
from primer.dem.contact import hertz_coefficients
hertz_coefficients(1e9, 4e8, 5e-5, 1e-9, -0.1, 1e-8)
print(sum(hertz_coefficients.stats.cache_hits.values()))
"""


def _run(env):
    out = subprocess.run([sys.executable, "-c", CHILD], env=env, capture_output=True, text=True, check=True)
    return int(out.stdout.split()[-1])


def test_second_process_loads_the_cache_of_the_first(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    assert _run(env) == 0          # an empty cache: compiled and written
    assert _run(env) == 1          # loaded, not thrown away by the stale-cache guard
    assert _run(env) == 1


def test_a_change_in_a_sub_model_drops_the_caches_of_the_kernels_that_inline_it(tmp_path, monkeypatch):
    """numba watches only a function's own file: ``run_steps`` (dem/integrate.py) inlines the sub-model laws
    of dem/submodels/, and the shear cell's kernels inline dem/lubrication.py's. Editing a sub-model must
    drop those caches too (it did not when the guard hashed dem/*.py alone)."""
    import shutil
    from pathlib import Path

    import primer
    from primer.dem import _cacheguard

    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    src = Path(primer.__file__).parent
    root = tmp_path / "primer"
    for pkg in _cacheguard.PACKAGES:
        shutil.copytree(src / pkg, root / pkg, ignore=shutil.ignore_patterns("__pycache__"))
    caches = [root / "dem" / "__pycache__" / "integrate.run_steps-1.py311.nbi",
              root / "dem" / "submodels" / "__pycache__" / "tangential.cap_vector-1.py311.nbi",
              root / "shearcell" / "__pycache__" / "hydro.pair_table-1.py311.1.nbc"]

    def fake_caches():
        for c in caches:
            c.parent.mkdir(parents=True, exist_ok=True)
            c.write_bytes(b"compiled")

    fake_caches()
    _cacheguard.invalidate_stale_caches(root)
    assert not any(c.exists() for c in caches)          # no stamp yet: whatever is there is dropped
    fake_caches()
    _cacheguard.invalidate_stale_caches(root)
    assert all(c.exists() for c in caches)              # stamped, sources unchanged: kept
    law = root / "dem" / "submodels" / "tangential.py"
    law.write_text(law.read_text() + "\n# a change\n")
    _cacheguard.invalidate_stale_caches(root)
    assert not any(c.exists() for c in caches)          # a sub-model changed: every guarded cache dropped
