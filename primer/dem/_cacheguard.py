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
    """The package's cache directories: next to the sources, and with ``NUMBA_CACHE_DIR`` set the one
    numba derives from this folder's path (created here, so that the stamp is in place before numba
    writes the first cache there), plus any other ``dem_*`` folder there."""
    yield _HERE / "__pycache__"
    root = os.environ.get("NUMBA_CACHE_DIR")
    if root:
        # numba names the folder after the path the module was imported from (not symlink-resolved)
        mine = Path(root) / _numba_subpath(Path(os.path.abspath(__file__)).with_name("integrate.py"))
        yield mine
        if Path(root).is_dir():
            yield from (p for p in Path(root).glob("dem_*") if p.is_dir() and p != mine)


def _numba_subpath(py_file: Path) -> str:
    """The folder under ``NUMBA_CACHE_DIR`` that numba uses for the functions of ``py_file``."""
    try:
        from numba.core.caching import _CacheLocator
        return _CacheLocator.get_suitable_cache_subpath(str(py_file))
    except (ImportError, AttributeError):      # numba's rule (0.49-0.68): folder name _ sha1 of its path
        folder = os.path.dirname(os.path.abspath(py_file))
        return f"{os.path.basename(folder)}_{hashlib.sha1(folder.encode()).hexdigest()}"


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
