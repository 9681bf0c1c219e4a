r"""Fluid → particle drag laws, as the drag coefficient β [kg/s] of F_d = β (u - v_p) [N].

Every law takes the relative speed |u - v_p| [m/s], the particle diameter d [m], the local void
fraction ε [-], the fluid viscosity η [Pa s] and density ρ [kg/m³], vectorised over particles.

* :func:`di_felice` — Di Felice (1994) as the paper's Eqs 30–33 and CFDEMcoupling's
  ``DiFeliceDrag`` (the code the paper ran) define it:

      Re_p = ε ρ d |u - v| / η                                   (Eq 32)
      C_d  = (0.63 + 4.8/√Re_p)²                                 (Eq 31)
      χ    = 3.7 - 0.65 exp(-(1.5 - log₁₀ Re_p)²/2)               (Eq 33, log base 10 as in Di Felice)
      F    = ⅛ C_d ρ π d² ε^(2-χ) |u - v| (u - v)                (Eq 30 with CFDEM's ε^(2-χ))

  The paper prints ε^(-χ) in Eq 30; CFDEMcoupling multiplies by ε² as Di Felice's derivation does
  (the ε² turns the superficial into the interstitial dynamic pressure). ``voidage_form="paper"``
  gives the printed ε^(-χ) (the law ``"di_felice_paper"``). At Re_p → 0, C_d → 23.04/Re_p and the drag tends to 23.04/24 = 0.96 of
  Stokes' law (both at ε = 1).
* :func:`stokes` — F = 3π η d (u - v) (creeping flow, no voidage correction).
* :func:`schiller_naumann` — C_d = 24/Re (1 + 0.15 Re^0.687) for Re < 1000, 0.44 above.
"""
from __future__ import annotations

import numpy as np

LAWS = ("di_felice", "di_felice_paper", "stokes", "schiller_naumann")
"""The names :func:`drag_law` accepts."""
TINY = 1e-300


def particle_reynolds(relative_speed, diameter, void_fraction, viscosity, density):
    """Re_p = ε ρ d |u - v| / η (paper Eq 32) [-]."""
    return void_fraction * density * diameter * np.abs(relative_speed) / viscosity


def di_felice_exponent(reynolds):
    """χ = 3.7 - 0.65 exp(-(1.5 - log₁₀ Re_p)²/2) (paper Eq 33) [-]."""
    re = np.maximum(np.asarray(reynolds, float), TINY)
    return 3.7 - 0.65 * np.exp(-((1.5 - np.log10(re)) ** 2) / 2.0)


def di_felice_drag_coefficient(reynolds):
    """C_d = (0.63 + 4.8/√Re_p)² (paper Eq 31) [-]."""
    return (0.63 + 4.8 / np.sqrt(np.maximum(np.asarray(reynolds, float), TINY))) ** 2


def di_felice(relative_speed, diameter, void_fraction, viscosity, density, voidage_form="cfdem"):
    """β [kg/s] of the Di Felice drag, F = β (u - v_p). See the module docstring."""
    w = np.abs(np.asarray(relative_speed, float))
    eps = np.asarray(void_fraction, float)
    re = particle_reynolds(w, diameter, eps, viscosity, density)
    chi = di_felice_exponent(re)
    power = (2.0 - chi) if voidage_form == "cfdem" else -chi
    if voidage_form not in ("cfdem", "paper"):
        raise ValueError(f"voidage_form = {voidage_form!r} is not allowed: use 'cfdem' or 'paper'")
    # ⅛ C_d ρ π d² |w| with C_d |w| = (0.63 √|w| + 4.8 √(η/(ερd)))²: finite as |w| → 0
    cd_w = (0.63 * np.sqrt(w) + 4.8 * np.sqrt(viscosity / (np.maximum(eps, TINY) * density * diameter))) ** 2
    return 0.125 * cd_w * density * np.pi * diameter**2 * eps**power


def di_felice_paper(relative_speed, diameter, void_fraction, viscosity, density):
    """β [kg/s] of the Di Felice drag with the voidage factor ε^(-χ) as the paper prints Eq 30 (CFDEM,
    and :func:`di_felice`: ε^(2-χ)): a drag 1/ε² times stronger where ε < 1."""
    return di_felice(relative_speed, diameter, void_fraction, viscosity, density, voidage_form="paper")


def stokes(relative_speed, diameter, void_fraction, viscosity, density):
    """β = 3π η d [kg/s]."""
    return np.broadcast_to(3.0 * np.pi * viscosity * np.asarray(diameter, float),
                           np.shape(relative_speed)).astype(float)


def schiller_naumann(relative_speed, diameter, void_fraction, viscosity, density):
    """β [kg/s] with C_d = 24/Re (1 + 0.15 Re^0.687) (Re < 1000), 0.44 above; Re = ρ d |w| / η."""
    w = np.abs(np.asarray(relative_speed, float))
    re = density * diameter * w / viscosity
    factor = np.where(re < 1000.0, 1.0 + 0.15 * re**0.687, 0.44 * re / 24.0)
    return 3.0 * np.pi * viscosity * diameter * factor


def drag_law(name: str):
    """The drag function called ``name`` (one of :data:`LAWS`)."""
    table = {"di_felice": di_felice, "di_felice_paper": di_felice_paper, "stokes": stokes, "schiller_naumann": schiller_naumann}
    if name not in table:
        raise ValueError(f"drag = {name!r} is not allowed: use one of {LAWS}")
    return table[name]


def terminal_velocity(law, diameter, particle_density, viscosity, density, gravity=9.81, void_fraction=1.0,
                      tol=1e-14):
    """Settling speed [m/s] where drag balances weight minus buoyancy, (ρ_p - ρ) V g = β(w) w.

    Solved independently of any simulation by bracketing and Brent's method.
    """
    from scipy.optimize import brentq

    volume = np.pi * diameter**3 / 6.0
    weight = (particle_density - density) * volume * gravity
    if weight == 0:
        return 0.0
    f = lambda w: law(np.array(w), diameter, void_fraction, viscosity, density) * w - abs(weight)
    hi = abs(weight) / (3.0 * np.pi * viscosity * diameter) * 2.0 + 1e-12
    while f(hi) < 0:
        hi *= 2.0
    return float(np.sign(weight) * brentq(f, 0.0, hi, xtol=tol * hi, rtol=1e-15))
