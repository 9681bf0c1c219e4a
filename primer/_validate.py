"""Input validation helpers: every error names the parameter, the value and the allowed range."""
from __future__ import annotations

import math

import numpy as np


def positive(name: str, value, unit: str = "") -> float:
    """Return ``value`` as float if it is finite and > 0, else raise ``ValueError``."""
    v = float(value)
    if not math.isfinite(v) or v <= 0.0:
        raise ValueError(f"{name} = {value!r}{unit and ' ' + unit} is not allowed: it must be a finite number > 0")
    return v


def finite(name: str, value, unit: str = ""):
    """Return ``value`` (scalar or array) if every entry is finite, else raise ``ValueError``."""
    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} = {value!r}{unit and ' ' + unit} is not allowed: it must be finite (no NaN or inf)")
    return value if np.ndim(value) else float(arr)


def in_range(name: str, value, lo: float, hi: float, *, lo_open=False, hi_open=False) -> float:
    """Return ``value`` if it lies in the interval lo..hi (open or closed ends), else raise."""
    v = float(value)
    ok = math.isfinite(v)
    ok = ok and (v > lo if lo_open else v >= lo) and (v < hi if hi_open else v <= hi)
    if not ok:
        interval = f"{'(' if lo_open else '['}{lo}, {hi}{')' if hi_open else ']'}"
        raise ValueError(f"{name} = {value!r} is not allowed: it must lie in {interval}")
    return v
