"""Lesson 10 exercises — the viscosity of a suspension against φ, and what the top plate of a gap measures.

Fill in each function, then: ``primer check lesson10`` (or ``pytest lessons/exercises -k lesson10``).
Use numpy, scipy and math only (the grader refuses files that import primer).
"""
import numpy as np


def relative_viscosity_krieger_dougherty(phi, max_packing, intrinsic_viscosity):
    """Krieger–Dougherty (1959) relative viscosity η_r(φ) [-] for volume fractions ``phi`` (array) below
    the maximum packing φ_m, with the intrinsic viscosity [η] (2.5 for spheres): η_r = (1 − φ/φ_m)^(−[η] φ_m).
    """
    raise NotImplementedError("your code here")


def relative_viscosity_boyer(phi):
    """Boyer, Guazzelli & Pouliquen (2011): their fit to experiments on non-Brownian spheres, η_s(φ) [-]
    for ``phi`` (array, 0 ≤ φ < φ_c):

    η_s = 1 + (5/2) φ/(1 − φ/φ_c) + μ_c(φ) (φ/(φ_c − φ))²,  μ_c = μ_1 + (μ_2 − μ_1)/(1 + I_0 φ²/(φ_c − φ)²),
    with φ_c = 0.585, μ_1 = 0.32, μ_2 = 0.7, I_0 = 0.005.
    """
    raise NotImplementedError("your code here")


def plate_traction(y, radius, velocity_x, spin_z, top_force_x, lengths, viscosity, shear_rate, phi):
    """The shear stress σ_top [Pa] the top plate of a gap measures (lesson 10, "The rheometer's gap").

    Plates at y = 0 (at rest) and y = H (moving at γ̇ H), periodic in x and z over L_x, L_z:
    ``lengths`` = (L_x, H, L_z) [m]. Spheres at heights ``y`` [m] (array) of radius a [m] move with
    fluctuation velocities ``velocity_x`` [m/s] and spins ``spin_z`` [rad/s] (both relative to the imposed
    shear, arrays); the top plate pushes them along x with the total force ``top_force_x`` [N]. The
    fluid's one-body drag on each is F_x = −6πηa u_x, T_z = −8πηa³ ω_z. Return

        σ_top = η γ̇ (1 + 5φ/2) + (1/V) Σ_i [F_x,i y_i − T_z,i/2] + F_top / A,

    V = L_x H L_z, A = L_x L_z (a force at height y on the fluid reaches the top plate in the share y/H).
    """
    raise NotImplementedError("your code here")
