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
