"""Which numba threading layer primer's parallel kernels use.

numba picks the first available layer of ``numba.config.THREADING_LAYER_PRIORITY`` when the first
parallel region runs (default ``tbb, omp, workqueue``). For the DEM, whose step is two short parallel
regions, the launch cost decides: measured on the 2-core machine (a trivial ``prange`` over 8,440
elements, per call, 1 / 2 threads) OpenMP 6.5 / 5.7 µs, TBB 18 / 160 µs, workqueue 170 / 150 µs; in
``benchmarks/dem.py`` at φ = 0.10 two threads were 2.15x faster than one with OpenMP and 0.76x (slower)
with TBB. So primer asks for OpenMP first, unless the user chose a layer (``NUMBA_THREADING_LAYER`` or
``NUMBA_THREADING_LAYER_PRIORITY``), and falls back to TBB, then workqueue, where OpenMP (libgomp) is
missing.

GNU OpenMP is not fork-safe: a process that has run OpenMP threads must not ``fork()`` children that
use them. primer's own process pools (``primer sweep``) therefore start workers with ``spawn``.
"""

from __future__ import annotations

import contextlib
import os

PRIORITY = ["omp", "tbb", "workqueue"]


def prefer_openmp() -> None:
    """Put OpenMP first in numba's threading-layer priority (no-op if the user chose a layer or the
    layer is already running)."""
    if "NUMBA_THREADING_LAYER" in os.environ or "NUMBA_THREADING_LAYER_PRIORITY" in os.environ:
        return
    import numba
    if numba.config.THREADING_LAYER != "default":
        return
    numba.config.THREADING_LAYER_PRIORITY = list(PRIORITY)


@contextlib.contextmanager
def numba_threads(n: int | None):
    """Run the block with ``n`` numba threads (``None``: unchanged), restoring the count after it.

    Changing the count costs a new thread team at the next parallel region; a loop of many short
    DEM calls (one step each) should hold the count around the loop rather than per call."""
    import numba
    before = numba.get_num_threads()
    change = n is not None and n != before
    if change:
        numba.set_num_threads(n)
    try:
        yield
    finally:
        if change:
            numba.set_num_threads(before)
