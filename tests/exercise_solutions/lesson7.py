"""Model solutions, lesson 7 (independent of primer)."""
import numpy as np


def di_felice_exponent(reynolds):
    return 3.7 - 0.65 * np.exp(-0.5 * (1.5 - np.log10(np.asarray(reynolds, float))) ** 2)


def di_felice_drag_coefficient(reynolds):
    return (0.63 + 4.8 / np.sqrt(np.asarray(reynolds, float))) ** 2


def particle_reynolds(relative_speed, diameter, void_fraction, viscosity, density):
    return np.asarray(void_fraction) * density * diameter * np.abs(relative_speed) / viscosity
