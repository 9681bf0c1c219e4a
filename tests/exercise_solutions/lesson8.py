"""Model solutions, lesson 8 (independent of primer)."""
import numpy as np


def solid_fraction(weights, particle_volume, vertex_volume):
    return np.asarray(particle_volume) @ np.asarray(weights) / np.asarray(vertex_volume)


def void_fraction(weights, particle_volume, vertex_volume, minimum):
    eps = 1.0 - solid_fraction(weights, particle_volume, vertex_volume)
    return np.maximum(eps, minimum), int((eps < minimum).sum())


def first_order_fit(shear_rate, torque):
    x, y = np.asarray(shear_rate, float), np.asarray(torque, float)
    A = np.column_stack([x, np.ones_like(x)])
    (a, b), *_ = np.linalg.lstsq(A, y, rcond=None)
    return a, b
