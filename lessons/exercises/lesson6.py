"""Lesson 6 exercises — the time scales that fix the DEM time step.

Fill in each function, then: ``primer check lesson6`` (or ``pytest lessons/exercises -k lesson6``).
Use numpy, scipy and math only (the grader refuses files that import primer).
"""
import math


def rayleigh_time(radius, density, shear_modulus, poisson_ratio):
    """Rayleigh time T_R = π r sqrt(ρ/G)/(0.1631 ν + 0.8766) [s].

    radius r [m]; density ρ [kg/m³]; shear_modulus G [Pa]; poisson_ratio ν [-].
    """
    raise NotImplementedError("your code here")


def hertz_contact_time(mstar, rstar, ystar, speed):
    """Duration t_c [s] of an elastic Hertz head-on impact: t_c = 2.868 (m*²/(R* Y*² v))^(1/5).

    mstar m* [kg]; rstar R* [m]; ystar Y* [Pa]; speed v [m/s] (the relative impact speed).
    """
    raise NotImplementedError("your code here")


def effective_moduli(youngs_modulus, poisson_ratio):
    """(Y*, G*) [Pa] of a contact between two bodies of the same material (LIGGGHTS definitions).

    1/Y* = (1−ν²)/Y + (1−ν²)/Y and 1/G* = 2(2−ν)(1+ν)/Y + 2(2−ν)(1+ν)/Y.
    """
    raise NotImplementedError("your code here")
