"""Lesson 9 exercises — the lubrication resistances between two spheres and between a sphere and a plate.

Fill in each function, then: ``primer check lesson9`` (or ``pytest lessons/exercises -k lesson9``).
Use numpy, scipy and math only (the grader refuses files that import primer).
"""
import numpy as np


def pair_squeeze_resistance(viscosity, radius_i, radius_j, gap):
    """Squeeze resistance A_sq [N s/m] of two spheres approaching along their line of centres.

    viscosity η [Pa s]; radii a_i, a_j [m]; gap: surface gaps h > 0 [m] (array). Jeffrey & Onishi (1984):
    A_sq = 6πη [a*²/h + a_i a_j (a_i² + 7 a_i a_j + a_j²) / (5 (a_i + a_j)³) · ln(1/ξ)], a* = a_i a_j/(a_i + a_j),
    ξ = 2h/(a_i + a_j), with ln(1/ξ) clipped at zero. Return an array like ``gap``.
    """
    raise NotImplementedError("your code here")


def wall_squeeze_resistance(viscosity, radius, gap):
    """Squeeze resistance A_sq [N s/m] of a sphere of radius a [m] approaching a plane at gaps h [m] (array).

    Cox & Brenner (1967): A_sq = 6πη (a²/h + (a/5) ln(a/h)), the logarithm clipped at zero.
    """
    raise NotImplementedError("your code here")


def wall_shear_resistance(viscosity, radius, gap):
    """Shear resistance A_sh [N s/m] of a sphere translating parallel to a plane at gaps h [m] (array).

    Goldman, Cox & Brenner (1967): A_sh = (16/5) πη a ln(a/h), the logarithm clipped at zero.
    """
    raise NotImplementedError("your code here")
