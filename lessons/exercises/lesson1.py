"""Lesson 1 exercises — the exact torque of the parallel-plate rheometer.

Fill in each function (replace ``raise NotImplementedError``), then check your work:

    primer check lesson1            # or: pytest lessons/exercises -k lesson1

Use numpy, scipy and math only: the grader refuses files that import primer. SI units throughout.
"""
import numpy as np


def torque_newtonian(omega, viscosity, radius, gap):
    """Torque T [N m] on the top plate for a Newtonian fluid (paper Eq 8).

    omega: angular velocity Ω [rad/s] (a number or a numpy array, either sign); viscosity η [Pa s];
    radius R [m]; gap H [m]. Return T with the shape of ``omega``.
    """
    raise NotImplementedError("your code here")


def torque_power_law(omega, k, n, radius, gap):
    """Torque T [N m] for a power-law fluid η = k γ̇^(n-1) (paper Eq 9).

    omega: Ω [rad/s] (number or array, either sign: T has the sign of Ω); k: consistency [Pa sⁿ];
    n: flow index [-]; radius R [m]; gap H [m].
    """
    raise NotImplementedError("your code here")


def rim_shear_stress(shear_rate, torque, radius):
    """True rim shear stress τ_R [Pa] from a measured torque curve (Weissenberg–Rabinowitsch).

    shear_rate: 1-D array of rim shear rates γ̇_R [1/s], increasing; torque: the torque T [N m] measured at
    each; radius R [m]. Return an array like ``shear_rate``: τ_R = T/(2πR³) (3 + d ln T/d ln γ̇_R).
    The test curves are exact power laws T ∝ γ̇_R^m, so any consistent finite difference of ln T against
    ln γ̇_R gives the exact slope.
    """
    raise NotImplementedError("your code here")
