"""Model solutions, lesson 1 (independent of primer)."""
import numpy as np


def torque_newtonian(omega, viscosity, radius, gap):
    return np.pi * np.asarray(omega, float) * viscosity * radius**4 / (2.0 * gap)


def torque_power_law(omega, k, n, radius, gap):
    om = np.asarray(omega, float)
    return 2.0 * np.pi * k * np.sign(om) * (np.abs(om) / gap) ** n * radius ** (n + 3.0) / (n + 3.0)


def rim_shear_stress(shear_rate, torque, radius):
    lg, lt = np.log(np.asarray(shear_rate, float)), np.log(np.asarray(torque, float))
    # one-sided differences at the ends, central ones inside (exact for a straight line in log-log)
    slope = np.empty_like(lg)
    slope[0] = (lt[1] - lt[0]) / (lg[1] - lg[0])
    slope[-1] = (lt[-1] - lt[-2]) / (lg[-1] - lg[-2])
    slope[1:-1] = (lt[2:] - lt[:-2]) / (lg[2:] - lg[:-2])
    return np.exp(lt) / (2.0 * np.pi * radius**3) * (3.0 + slope)
