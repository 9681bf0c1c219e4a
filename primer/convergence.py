r"""Solution verification: Richardson extrapolation, the GCI of Celik et al. (2008), observed orders.

Celik, Ghia, Roache, Freitas, Coleman, Raad, *J. Fluids Eng.* 130 (2008) 078001 (paper ref. 38).
Mesh 1 is the finest: h₁ < h₂ < h₃, with φ₁, φ₂, φ₃ the solution (e.g. torque) on each.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np


@dataclass(frozen=True)
class GCIResult:
    """The quantities of Celik et al. 2008, Table 1 (their names in brackets)."""

    h: tuple                    # representative cell sizes (h1, h2, h3), fine to coarse
    phi: tuple                  # solutions (φ1, φ2, φ3)
    refinement_ratios: tuple    # (r21, r32)
    observed_order: float       # apparent order p
    extrapolated: float         # φ_ext^21
    approx_relative_error: float   # e_a^21 = |(φ1 - φ2)/φ1|
    extrapolated_relative_error: float  # e_ext^21 = |(φ_ext - φ1)/φ_ext|
    gci_fine: float             # GCI_fine^21 = 1.25 e_a^21 / (r21^p - 1)
    gci_coarse: float           # GCI^32 = 1.25 e_a^32 / (r32^p - 1)
    asymptotic_ratio: float     # GCI^32 / (r21^p GCI^21), ≈ 1 in the asymptotic range
    oscillatory: bool           # sign of (φ3-φ2)/(φ2-φ1) < 0
    note: str = ""

    def as_dict(self) -> dict:
        return asdict(self)


def gci(h, phi, safety_factor=1.25, max_iterations=200, tol=1e-12) -> GCIResult:
    """Grid convergence index from three meshes (Celik et al. 2008, steps 1–5).

    h: three representative cell sizes, any order; phi: the solution on each. The observed order is
    found by fixed-point iteration of p = |ln|ε32/ε21| + q(p)| / ln r21, q = ln((r21ᵖ - s)/(r32ᵖ - s)).
    When the differences are at round-off (the exact solution lies in the discrete space) the order
    is undefined: NaN is returned with a note instead of a meaningless number.
    """
    h = np.asarray(h, float)
    phi = np.asarray(phi, float)
    if h.shape != (3,) or phi.shape != (3,):
        raise ValueError("gci needs exactly three meshes: h and phi of length 3")
    order = np.argsort(h)
    h, phi = h[order], phi[order]
    if not (h[0] < h[1] < h[2]):
        raise ValueError(f"h = {h.tolist()} must be three distinct cell sizes")
    r21, r32 = h[1] / h[0], h[2] / h[1]
    e21, e32 = phi[1] - phi[0], phi[2] - phi[1]
    roundoff = 64 * np.finfo(float).eps * max(abs(phi).max(), 1e-300)
    if abs(e21) <= roundoff or abs(e32) <= roundoff:
        return GCIResult(tuple(h), tuple(phi), (r21, r32), np.nan, phi[0], abs(e21 / phi[0]), 0.0,
                         0.0, 0.0, np.nan, False, "differences at round-off: solution exact on these meshes")
    s = np.sign(e32 / e21)
    p = _apparent_order(abs(e32 / e21), r21, r32, s, max_iterations, tol)
    ext = (r21**p * phi[0] - phi[1]) / (r21**p - 1.0)
    ea21 = abs(e21 / phi[0])
    ea32 = abs(e32 / phi[1])
    gci21 = safety_factor * ea21 / (r21**p - 1.0)
    gci32 = safety_factor * ea32 / (r32**p - 1.0)
    return GCIResult(
        h=tuple(h), phi=tuple(phi), refinement_ratios=(r21, r32), observed_order=float(p),
        extrapolated=float(ext), approx_relative_error=float(ea21),
        extrapolated_relative_error=float(abs((ext - phi[0]) / ext)), gci_fine=float(gci21),
        gci_coarse=float(gci32), asymptotic_ratio=float(gci32 / (r21**p * gci21)), oscillatory=bool(s < 0),
    )


def _apparent_order(ratio, r21, r32, s, max_iterations=200, tol=1e-12):
    """The p of Celik's Eq (4): p ln r21 = |ln|ε32/ε21| + q(p)|, q = ln((r21ᵖ - s)/(r32ᵖ - s)).

    For an exact power series |ε32/ε21| = r21ᵖ (r32ᵖ - s)/(r21ᵖ - s), which grows monotonically with p:
    the root is bracketed and found by Brent's method (unique, whatever r21 and r32 are). Celik's
    fixed-point iteration can settle on a spurious root when r21 and r32 differ much (e.g.
    r21 = 1.36, r32 = 2.31), so it is used only when no bracket exists.
    """
    from scipy.optimize import brentq

    def f(p):
        return p * np.log(r21) + np.log((r32**p - s) / (r21**p - s)) - np.log(ratio)

    lo, hi = 1e-6, 30.0
    try:
        if np.isfinite(f(lo)) and np.isfinite(f(hi)) and f(lo) * f(hi) < 0:
            return float(brentq(f, lo, hi, xtol=1e-14, rtol=1e-14, maxiter=500))
    except (ValueError, FloatingPointError):
        pass
    p = abs(np.log(ratio)) / np.log(r21)
    for _ in range(max_iterations):
        q = np.log((r21**p - s) / (r32**p - s))
        p_new = abs(np.log(ratio) + q) / np.log(r21)
        if abs(p_new - p) < tol:
            return float(p_new)
        p = p_new
    return float(p)


def richardson_extrapolate(h, phi, order):
    """Richardson extrapolation of the two finest of ``phi`` with a known ``order`` p."""
    h = np.asarray(h, float)
    phi = np.asarray(phi, float)
    i = np.argsort(h)[:2]
    r = h[i[1]] / h[i[0]]
    return (r**order * phi[i[0]] - phi[i[1]]) / (r**order - 1.0)


def observed_order(h, error):
    """Least-squares slope of log(error) vs log(h) over all given meshes: error ≈ C hᵖ → p."""
    h = np.asarray(h, float)
    e = np.abs(np.asarray(error, float))
    if h.size < 2 or np.any(e <= 0):
        raise ValueError("observed_order needs ≥ 2 meshes with non-zero errors")
    p, _ = np.polyfit(np.log(h), np.log(e), 1)
    return float(p)


def pairwise_orders(h, error):
    """Observed order between successive meshes, log(e_i/e_{i+1}) / log(h_i/h_{i+1})."""
    h = np.asarray(h, float)
    e = np.abs(np.asarray(error, float))
    return np.log(e[:-1] / e[1:]) / np.log(h[:-1] / h[1:])


# --- time-series statistics (steady states of noisy runs) -----------------------------------------

@dataclass(frozen=True)
class SeriesMean:
    """Mean of a correlated series and its standard error by batch means (Flyvbjerg & Petersen 1989)."""

    mean: float
    standard_error: float
    n_samples: int
    n_batches: int
    statistical_inefficiency: float   # s = n SE² / var: the number of samples per independent one

    def as_dict(self) -> dict:
        return asdict(self)


def batch_means(series, n_batches: int = 10) -> SeriesMean:
    """Mean of ``series`` and its standard error from ``n_batches`` contiguous batch means:
    SE = std(batch means, ddof=1) / √n_b, valid when a batch is much longer than the correlation time
    (unlike std/√n, which treats correlated samples as independent and understates the error). The
    samples that do not fill a whole batch are dropped from the front (the oldest)."""
    x = np.asarray(series, float)
    n_batches = int(n_batches)
    if n_batches < 2:
        raise ValueError(f"n_batches = {n_batches} is not allowed: it must be ≥ 2")
    m = x.size // n_batches
    if m < 1:
        raise ValueError(f"a series of {x.size} samples cannot fill n_batches = {n_batches} batches")
    b = x[x.size - m * n_batches:].reshape(n_batches, m).mean(axis=1)
    se = float(b.std(ddof=1) / np.sqrt(n_batches))
    var = float(x.var())
    s = x.size * se**2 / var if var > 0 else 1.0
    return SeriesMean(float(b.mean()), se, int(x.size), n_batches, float(s))
