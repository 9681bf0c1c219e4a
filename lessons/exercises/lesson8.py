"""Lesson 8 exercises — void fraction from kernel weights, and the first-order fit of a torque curve.

Fill in each function, then: ``primer check lesson8`` (or ``pytest lessons/exercises -k lesson8``).
Use numpy, scipy and math only (the grader refuses files that import primer).
"""
import numpy as np


def solid_fraction(weights, particle_volume, vertex_volume):
    """Solid fraction α_j = Σ_i V_p,i s_ij / V_j [-] at the mesh vertices.

    weights: array (n_particles, n_vertices), s_ij, each row sums to one; particle_volume: V_p,i [m³]
    (n_particles,); vertex_volume: V_j [m³] (n_vertices,). Return an array (n_vertices,).
    By construction Σ_j α_j V_j = Σ_i V_p,i: the kernel conserves the particle volume.
    """
    raise NotImplementedError("your code here")


def void_fraction(weights, particle_volume, vertex_volume, minimum):
    """Void fraction ε_j = max(1 − α_j, ε_min) and the number of vertices where the bound acted.

    Arguments as in :func:`solid_fraction`, minimum = ε_min [-]. Return (eps array, count).
    """
    raise NotImplementedError("your code here")


def first_order_fit(shear_rate, torque):
    """Least-squares straight line T = a γ̇_R + b through a torque curve: return (a [N m s], b [N m]).

    shear_rate: rim shear rates [1/s] (array, ≥ 2 distinct values); torque: torques [N m]. Lesson 8 fits
    the coupled torque curves this way (paper Fig 7); b is the torque extrapolated to γ̇_R = 0.
    """
    raise NotImplementedError("your code here")
