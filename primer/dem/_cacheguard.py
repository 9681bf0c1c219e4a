"""Guard against stale numba caches.

numba's ``cache=True`` invalidates a cached function only when *its own* source file changes. The DEM
kernels inline or call functions from other modules (``integrate`` calls ``contact``, ``forces``,
``neighbours``, ``walls``; ``contact`` inlines the sub-model laws of ``submodels/``; the shear cell's
kernels in :mod:`primer.shearcell` inline the lubrication laws of ``dem/lubrication.py``), so editing
e.g. ``submodels/tangential.py`` could leave a stale — and possibly crashing — compiled ``run_steps``
behind. On import of :mod:`primer.dem` (which :mod:`primer.shearcell` imports) we hash the sources of
those packages (:data:`PACKAGES`, every ``.py`` file under them) and drop their cache files when the
hash differs from the one stored next to them.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

_PRIMER = Path(__file__).resolve().parent.parent
PACKAGES = ("dem", "shearcell")
"""The sub-packages of ``primer`` whose compiled kernels depend on the DEM's sources (``shearcell``
inlines ``dem.lubrication``'s laws); a change in any of their files drops all of their caches."""
_STAMP = "primer_dem_sources.sha1"


def _sources(root: Path = _PRIMER) -> list[Path]:
    """Every source file of the guarded packages under ``root`` (the ``primer`` folder), sorted."""
    return sorted(p for pkg in PACKAGES for p in (root / pkg).rglob("*.py") if "__pycache__" not in p.parts)


def _numba_subpath(py_file: Path) -> str:
    """The folder under ``NUMBA_CACHE_DIR`` that numba uses for the functions of ``py_file``."""
    try:
        from numba.core.caching import _CacheLocator
        return _CacheLocator.get_suitable_cache_subpath(str(py_file))
    except (ImportError, AttributeError):      # numba's rule (0.49-0.68): folder name _ sha1 of its path
        folder = os.path.dirname(os.path.abspath(py_file))
        return f"{os.path.basename(folder)}_{hashlib.sha1(folder.encode()).hexdigest()}"


def _cache_dirs(sources: list[Path]):
    """The cache directories of every folder that holds one of ``sources``: its ``__pycache__``, and with
    ``NUMBA_CACHE_DIR`` set the one numba derives from the folder's path (created here, so that the stamp
    is in place before numba writes the first cache there), plus any other folder there of the same name
    (the caches of another copy of the sources)."""
    folders = sorted({p.parent for p in sources})
    cache_root = os.environ.get("NUMBA_CACHE_DIR")
    for folder in folders:
        yield folder / "__pycache__"
        if cache_root:
            # numba names the folder after the path the module was imported from (not symlink-resolved)
            mine = Path(cache_root) / _numba_subpath(Path(os.path.abspath(folder / "__init__.py")))
            yield mine
            if Path(cache_root).is_dir():
                yield from (p for p in Path(cache_root).glob(f"{folder.name}_*") if p.is_dir() and p != mine)


def sources_digest(root: Path = _PRIMER, sources: list[Path] | None = None) -> str:
    """SHA-1 of the guarded sources under ``root`` (``sources``: their list, if already made), their paths
    relative to it included (a file that moves is a change)."""
    h = hashlib.sha1()
    for p in _sources(root) if sources is None else sources:
        h.update(p.relative_to(root).as_posix().encode() + b"\0" + p.read_bytes())
    return h.hexdigest()


def invalidate_stale_caches(root: Path = _PRIMER) -> None:
    """Drop the numba cache files (``.nbi``, ``.nbc``) of the guarded packages under ``root`` whose stamp
    is not the current :func:`sources_digest`, and stamp them."""
    sources = _sources(root)
    digest = sources_digest(root, sources)
    for d in _cache_dirs(sources):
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
