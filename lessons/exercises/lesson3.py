"""Lesson 3 exercises — the regularised power-law viscosity and its derivative (for Newton's method).

Fill in each function, then: ``primer check lesson3`` (or ``pytest lessons/exercises -k lesson3``).
Use numpy, scipy and math only (the grader refuses files that import primer).
"""
import numpy as np


def power_law_viscosity(rate, k, n, rate_floor):
    """η = k (γ̇² + γ̇_ε²)^((n−1)/2) [Pa s] at γ̇ = |rate|.

    rate: shear rate(s) [1/s] (array, may contain 0 or negative values); k: consistency [Pa sⁿ];
    n: flow index [-]; rate_floor: the regularisation γ̇_ε [1/s] (≥ 0). Return an array like ``rate``.
    """
    raise NotImplementedError("your code here")


def power_law_viscosity_derivative(rate, k, n, rate_floor):
    """dη/dγ̇ [Pa s²] of :func:`power_law_viscosity`, at γ̇ = |rate|."""
    raise NotImplementedError("your code here")
