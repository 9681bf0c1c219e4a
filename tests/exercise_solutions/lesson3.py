"""Model solutions, lesson 3 (independent of primer)."""
import numpy as np


def power_law_viscosity(rate, k, n, rate_floor):
    g = np.abs(np.asarray(rate, float))
    return k * (g * g + rate_floor**2) ** ((n - 1.0) / 2.0)


def power_law_viscosity_derivative(rate, k, n, rate_floor):
    g = np.abs(np.asarray(rate, float))
    return k * (n - 1.0) * g * (g * g + rate_floor**2) ** ((n - 3.0) / 2.0)
