"""Lesson 4 exercises — Newtonian spin-up from rest: the series solution.

Fill in each function, then: ``primer check lesson4`` (or ``pytest lessons/exercises -k lesson4``).
Use numpy, scipy and math only (the grader refuses files that import primer).
"""
import numpy as np


def spin_up_profile(z, t, gap, kinematic_viscosity):
    """f(z, t) = v_θ/(rΩ) [-] for a fluid at rest set in motion by the top plate at t = 0.

    f = z/H + Σₙ 2(−1)ⁿ/(nπ) sin(nπz/H) exp(−n²π²νt/H²), n = 1, 2, …
    z: heights [m] (array, 0 ≤ z ≤ H); t: time [s] (> 0; the tests use νt/H² ≥ 1e-3);
    gap H [m]; kinematic_viscosity ν [m²/s]. Return an array like ``z``, accurate to 1e-9.
    """
    raise NotImplementedError("your code here")


def spin_up_torque_top(t, omega, viscosity, density, radius, gap):
    """Torque T(t) [N m] on the top plate during spin-up: T∞ (1 + 2 Σₙ exp(−n²π²νt/H²)).

    t: times [s] (array, > 0); omega Ω [rad/s]; viscosity η [Pa s]; density ρ [kg/m³]; radius R [m];
    gap H [m]. T∞ is Eq 8 and ν = η/ρ. Return an array like ``t`` (relative accuracy 1e-9).
    """
    raise NotImplementedError("your code here")
