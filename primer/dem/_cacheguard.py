"""Guard against stale numba caches.

numba's ``cache=True`` invalidates a cached function only when *its own* source file changes. The DEM
kernels inline or call functions from sibling modules (``integrate`` calls ``contact``, ``forces``,
``neighbours``, ``walls``), so editing e.g. ``contact.py`` could leave a stale — and possibly crashing —
compiled ``run_steps`` behind. On import we hash all sources of :mod:`primer.dem` and drop the package's
cache files when the hash differs from the one stored next to them.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

_HERE = Path(__file__).resolve().parent
_STAMP = "primer_dem_sources.sha1"


def _cache_dirs():
    yield _HERE / "__pycache__"
    root = os.environ.get("NUMBA_CACHE_DIR")
    if root and Path(root).is_dir():
        yield from (p for p in Path(root).glob("dem_*") if p.is_dir())


def invalidate_stale_caches() -> None:
    digest = hashlib.sha1(b"".join(p.read_bytes() for p in sorted(_HERE.glob("*.py")))).hexdigest()
    for d in _cache_dirs():
        try:
            stamp = d / _STAMP
            if stamp.exists() and stamp.read_text() == digest:
                continue
            if d.exists():
                for f in list(d.glob("*.nbi")) + list(d.glob("*.nbc")):
                    f.unlink(missing_ok=True)
            d.mkdir(parents=True, exist_ok=True)
            stamp.write_text(digest)
        except OSError:
            pass
