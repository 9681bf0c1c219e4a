"""Lesson 5 exercises — contact mechanics: Hertz coefficients and the tangential history model.

Fill in each function, then: ``primer check lesson5`` (or ``pytest lessons/exercises -k lesson5``).
Use numpy, scipy and math only (the grader refuses files that import primer).
"""
import math

import numpy as np


def damping_ratio(restitution):
    """LIGGGHTS damping ratio β = ln e / sqrt(ln² e + π²) [-] of a restitution coefficient e ∈ (0, 1]."""
    raise NotImplementedError("your code here")


def hertz_normal_coefficients(ystar, rstar, mstar, beta, overlap):
    """Normal stiffness and damping of LIGGGHTS ``model hertz``: return (k_n [N/m], γ_n [kg/s]).

    ystar: effective Young's modulus Y* [Pa]; rstar: effective radius R* [m]; mstar: effective mass m* [kg];
    beta: damping ratio β [-] (≤ 0, see :func:`damping_ratio`); overlap δ [m] (> 0).
    k_n = 4/3 Y* sqrt(R* δ), S_n = 2 Y* sqrt(R* δ), γ_n = −2 sqrt(5/6) β sqrt(S_n m*).
    """
    raise NotImplementedError("your code here")


def tangential_history(h, n, v_t, k_t, gamma_t, fscrit, dt):
    """One time step of the history (Mindlin-type) tangential force with the Coulomb cap.

    h: stored tangential displacement of the contact [m] (3-vector, from the previous step); n: unit normal
    of the contact now (3-vector); v_t: tangential relative velocity [m/s]; k_t [N/m], gamma_t [kg/s]:
    tangential stiffness and damping; fscrit = μ|F_n| [N]; dt [s].

    1. Rotate h into the current tangent plane keeping its length: remove its normal part (h·n) n, then
       rescale to the old |h| (skip the rescaling if the result is zero).
    2. Accumulate: h ← h + v_t dt.
    3. Trial force F = −k_t h − γ_t v_t.
    4. Coulomb: if |F| > fscrit, scale F to length fscrit and make the history consistent with it,
       h = −(F + γ_t v_t)/k_t (if h is exactly zero, F = 0 instead).

    Return (F, h), two numpy 3-vectors [N], [m].
    """
    raise NotImplementedError("your code here")
