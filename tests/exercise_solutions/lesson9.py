"""Model solutions, lesson 9 (independent of primer)."""
import math

import numpy as np


def _log_clipped(x):
    return np.maximum(np.log(x), 0.0)


def pair_squeeze_resistance(viscosity, radius_i, radius_j, gap):
    h = np.asarray(gap, float)
    ai, aj = radius_i, radius_j
    astar = ai * aj / (ai + aj)
    g2 = ai * aj * (ai**2 + 7 * ai * aj + aj**2) / (5 * (ai + aj) ** 3)
    return 6 * math.pi * viscosity * (astar**2 / h + g2 * _log_clipped((ai + aj) / (2 * h)))


def wall_squeeze_resistance(viscosity, radius, gap):
    h = np.asarray(gap, float)
    return 6 * math.pi * viscosity * (radius**2 / h + radius / 5 * _log_clipped(radius / h))


def wall_shear_resistance(viscosity, radius, gap):
    h = np.asarray(gap, float)
    return 16 / 5 * math.pi * viscosity * radius * _log_clipped(radius / h)
