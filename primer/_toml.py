"""TOML reading on every supported Python: the standard library's ``tomllib`` from 3.11, the ``tomli``
package (the same parser, a dependency below 3.11) on 3.10."""
from __future__ import annotations

import sys

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python 3.10 only
    import tomli as tomllib

__all__ = ["load_toml", "tomllib"]


def load_toml(path) -> dict:
    """The TOML file at ``path`` as a dict."""
    with open(path, "rb") as f:
        return tomllib.load(f)
