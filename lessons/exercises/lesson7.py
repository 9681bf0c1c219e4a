"""Lesson 7 exercises — the Di Felice drag law (paper Eqs 30–33).

Fill in each function, then: ``primer check lesson7`` (or ``pytest lessons/exercises -k lesson7``).
Use numpy, scipy and math only (the grader refuses files that import primer).
"""
import numpy as np


def di_felice_exponent(reynolds):
    """Voidage exponent χ = 3.7 − 0.65 exp(−(1.5 − log₁₀ Re_p)²/2) [-] (Eq 33); reynolds: array of Re_p > 0."""
    raise NotImplementedError("your code here")


def di_felice_drag_coefficient(reynolds):
    """Drag coefficient C_d = (0.63 + 4.8/√Re_p)² [-] (Eq 31); reynolds: array of Re_p > 0."""
    raise NotImplementedError("your code here")


def particle_reynolds(relative_speed, diameter, void_fraction, viscosity, density):
    """Particle Reynolds number Re_p = ε ρ d |u − v| / η [-] (Eq 32).

    relative_speed u − v [m/s] (array, either sign); diameter d [m]; void_fraction ε [-] (array or number);
    viscosity η [Pa s]; density ρ [kg/m³] of the fluid.
    """
    raise NotImplementedError("your code here")
