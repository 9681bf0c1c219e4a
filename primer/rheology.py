r"""Generalised-Newtonian viscosity laws η(γ̇) [Pa s] and their derivatives dη/dγ̇ [Pa s²].

Convention: the shear rate is the magnitude γ̇ = sqrt(2 D:D) [1/s] of the rate-of-deformation
tensor D = (∇v + ∇vᵀ)/2. In the torsional flow of Eq 6 this gives γ̇ = rΩ/H, so η = k γ̇^(n-1)
with this γ̇ is exactly the law behind the paper's Eq 9 (tested in ``tests/test_rheology.py``).

Each law is a small immutable dataclass with ``viscosity(rate)`` and ``viscosity_derivative(rate)``
(vectorised over numpy arrays); the derivative is what Newton's method needs. Laws that are singular
at γ̇ → 0 are regularised, and the regularisation is a stated parameter:

* ``PowerLaw``: η = k (γ̇² + γ̇_ε²)^((n-1)/2). For the rheometer torque the relative change against
  Eq 9 is bounded by ``PowerLaw.torque_bias_bound`` = (1-n)(n+3)/(2(n+1)) (γ̇_ε/γ̇_R)² (derived in
  lesson 3), about 1e-10 at γ̇_R = 1/s with the default γ̇_ε = 1e-5 /s.
* ``HerschelBulkley``: Papanastasiou, η = k γ̇^(n-1) + τ_y (1 - exp(-m γ̇))/γ̇.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._validate import in_range, positive


def _rate(rate):
    return np.abs(np.asarray(rate, dtype=float))


@dataclass(frozen=True)
class Newtonian:
    """Constant viscosity η [Pa s] (paper Eq 3)."""

    viscosity_value: float = 1e-3

    def __post_init__(self):
        positive("viscosity", self.viscosity_value, "Pa s")

    def viscosity(self, rate):
        return np.full_like(_rate(rate), self.viscosity_value)

    def viscosity_derivative(self, rate):
        return np.zeros_like(_rate(rate))

    @property
    def name(self) -> str:
        return f"Newtonian (η = {self.viscosity_value:g} Pa s)"


@dataclass(frozen=True)
class PowerLaw:
    """Power law η = k γ̇^(n-1) (paper Eq 5), regularised as η = k (γ̇² + γ̇_ε²)^((n-1)/2).

    k: consistency [Pa sⁿ]; n: flow index [-], 0 < n ≤ 2; rate_floor: γ̇_ε [1/s] (0 disables the
    regularisation; then η is singular at γ̇ = 0 for n < 1).
    """

    k: float = 1e-3
    n: float = 0.5
    rate_floor: float = 1e-5

    def __post_init__(self):
        positive("k", self.k, "Pa s^n")
        in_range("n", self.n, 0.0, 2.0, lo_open=True)
        in_range("rate_floor", self.rate_floor, 0.0, np.inf, hi_open=True)

    def viscosity(self, rate):
        g2 = _rate(rate) ** 2 + self.rate_floor**2
        with np.errstate(divide="ignore"):
            return self.k * g2 ** ((self.n - 1.0) / 2.0)

    def viscosity_derivative(self, rate):
        g = _rate(rate)
        g2 = g**2 + self.rate_floor**2
        with np.errstate(divide="ignore", invalid="ignore"):
            return self.k * (self.n - 1.0) * g * g2 ** ((self.n - 3.0) / 2.0)

    def torque_bias_bound(self, rim_shear_rate: float) -> float:
        """Upper bound of |T_reg - T_Eq9| / T_Eq9 caused by the regularisation at rim rate γ̇_R [1/s]."""
        return abs(1.0 - self.n) * (self.n + 3.0) / (2.0 * (self.n + 1.0)) * (self.rate_floor / rim_shear_rate) ** 2

    @property
    def name(self) -> str:
        return f"power law (k = {self.k:g} Pa s^n, n = {self.n:g})"


@dataclass(frozen=True)
class Carreau:
    """Carreau: η = η_∞ + (η₀ - η_∞) (1 + (λγ̇)²)^((n-1)/2).

    eta0, eta_inf [Pa s]; time_constant λ [s]; n [-].
    """

    eta0: float = 1e-2
    eta_inf: float = 1e-3
    time_constant: float = 0.1
    n: float = 0.5

    def __post_init__(self):
        positive("eta0", self.eta0, "Pa s")
        in_range("eta_inf", self.eta_inf, 0.0, self.eta0)
        positive("time_constant", self.time_constant, "s")
        in_range("n", self.n, 0.0, 2.0, lo_open=True)

    def viscosity(self, rate):
        x = 1.0 + (self.time_constant * _rate(rate)) ** 2
        return self.eta_inf + (self.eta0 - self.eta_inf) * x ** ((self.n - 1.0) / 2.0)

    def viscosity_derivative(self, rate):
        g = _rate(rate)
        lam = self.time_constant
        x = 1.0 + (lam * g) ** 2
        return (self.eta0 - self.eta_inf) * (self.n - 1.0) * lam**2 * g * x ** ((self.n - 3.0) / 2.0)

    @property
    def name(self) -> str:
        return f"Carreau (η₀ = {self.eta0:g}, η∞ = {self.eta_inf:g} Pa s, λ = {self.time_constant:g} s, n = {self.n:g})"


@dataclass(frozen=True)
class Cross:
    """Cross: η = η_∞ + (η₀ - η_∞) / (1 + (λγ̇)^m).  eta0, eta_inf [Pa s]; λ [s]; m [-] (m ≥ 1 keeps dη/dγ̇ finite at 0)."""

    eta0: float = 1e-2
    eta_inf: float = 1e-3
    time_constant: float = 0.1
    m: float = 1.0

    def __post_init__(self):
        positive("eta0", self.eta0, "Pa s")
        in_range("eta_inf", self.eta_inf, 0.0, self.eta0)
        positive("time_constant", self.time_constant, "s")
        in_range("m", self.m, 1.0, 4.0)

    def viscosity(self, rate):
        x = (self.time_constant * _rate(rate)) ** self.m
        return self.eta_inf + (self.eta0 - self.eta_inf) / (1.0 + x)

    def viscosity_derivative(self, rate):
        g = _rate(rate)
        lam, m = self.time_constant, self.m
        x = (lam * g) ** m
        with np.errstate(divide="ignore", invalid="ignore"):
            dx = np.where(g > 0, m * x / np.where(g > 0, g, 1.0), 0.0 if m > 1 else lam)
        return -(self.eta0 - self.eta_inf) * dx / (1.0 + x) ** 2

    @property
    def name(self) -> str:
        return f"Cross (η₀ = {self.eta0:g}, η∞ = {self.eta_inf:g} Pa s, λ = {self.time_constant:g} s, m = {self.m:g})"


@dataclass(frozen=True)
class HerschelBulkley:
    """Herschel–Bulkley, Papanastasiou-regularised: η = k γ̇^(n-1) + τ_y (1 - exp(-m γ̇)) / γ̇.

    yield_stress τ_y [Pa]; k [Pa sⁿ]; n [-] (n ≥ 1 keeps η finite at γ̇ = 0; use ``rate_floor``
    below 1); regularisation m [s] (η(0) = τ_y m for n = 1, the Bingham case).
    """

    yield_stress: float = 1e-2
    k: float = 1e-3
    n: float = 1.0
    regularisation: float = 1e3
    rate_floor: float = 1e-5

    def __post_init__(self):
        in_range("yield_stress", self.yield_stress, 0.0, np.inf, hi_open=True)
        positive("k", self.k, "Pa s^n")
        in_range("n", self.n, 0.0, 2.0, lo_open=True)
        positive("regularisation", self.regularisation, "s")

    def _plastic(self, g):
        m = self.regularisation
        mg = m * g
        small = mg < 1e-8
        safe = np.where(small, 1.0, g)
        return np.where(small, m * (1.0 - 0.5 * mg), -np.expm1(-mg) / safe)

    def viscosity(self, rate):
        g = _rate(rate)
        power = PowerLaw(self.k, self.n, self.rate_floor).viscosity(g) if self.n != 1.0 else self.k
        return power + self.yield_stress * self._plastic(g)

    def viscosity_derivative(self, rate):
        g = _rate(rate)
        m = self.regularisation
        power = PowerLaw(self.k, self.n, self.rate_floor).viscosity_derivative(g) if self.n != 1.0 else 0.0 * g
        mg = m * g
        small = mg < 1e-6
        safe = np.where(small, 1.0, g)
        # d/dγ̇ [(1 - e^{-mγ̇})/γ̇] = (mγ̇ e^{-mγ̇} - (1 - e^{-mγ̇})) / γ̇², → -m²/2 as γ̇ → 0
        d = np.where(small, -0.5 * m**2 + m**3 * g / 3.0, (mg * np.exp(-mg) + np.expm1(-mg)) / safe**2)
        return power + self.yield_stress * d

    @property
    def name(self) -> str:
        return f"Herschel–Bulkley (τ_y = {self.yield_stress:g} Pa, k = {self.k:g}, n = {self.n:g})"


def Bingham(yield_stress: float, plastic_viscosity: float, regularisation: float = 1e3) -> HerschelBulkley:
    """Bingham plastic: Herschel–Bulkley with n = 1 (plastic viscosity [Pa s])."""
    return HerschelBulkley(yield_stress=yield_stress, k=plastic_viscosity, n=1.0, regularisation=regularisation)


def shear_rate_magnitude(D) -> np.ndarray:
    """γ̇ = sqrt(2 D:D) [1/s] of a rate-of-deformation tensor D with shape (3, 3, ...)."""
    D = np.asarray(D, dtype=float)
    return np.sqrt(2.0 * np.einsum("ij...,ij...->...", D, D))
