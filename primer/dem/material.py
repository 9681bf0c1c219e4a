"""Particle material and the effective contact properties derived from it.

Everything here is plain Python/NumPy (called once per run, not per contact). The formulas are the ones
LIGGGHTS uses for ``pair_style gran model hertz tangential history`` (LIGGGHTS-PUBLIC 3.x,
``normal_model_hertz.h``, ``tangential_model_history.h``, ``global_properties.h``) and LAMMPS GRANULAR
(``pair_style granular ... hertz/material``):

* effective Young's modulus  ``Y* = 1 / ((1 - nu_1^2)/Y_1 + (1 - nu_2^2)/Y_2)``                     [Pa]
* effective shear modulus    ``G* = 1 / (2(2 - nu_1)(1 + nu_1)/Y_1 + 2(2 - nu_2)(1 + nu_2)/Y_2)``  [Pa]
* effective radius           ``R* = r_1 r_2 / (r_1 + r_2)``  (``R* = r`` against a wall)                  [m]
* effective mass             ``m* = m_1 m_2 / (m_1 + m_2)``  (``m* = m`` against a wall)                  [kg]
* damping ratio              ``beta = ln(e) / sqrt(ln(e)^2 + pi^2)``                                     [-]

Walls are taken to be made of the same material as the particles (LIGGGHTS would give them their own
atom type; with one type the wall and pair coefficients coincide).

Time scales used to check the time step:

* Rayleigh time ``T_R = pi r sqrt(rho/G) / (0.1631 nu + 0.8766)``, ``G = Y / (2(1 + nu))``
  (Li, Xu & Thornton 2005, Powder Technol. 160:219; the usual DEM rule of thumb is dt <= 0.2 T_R).
* Hertz contact time of an elastic head-on impact at speed ``v``:
  ``t_c = 2.868 (m*^2 / (R* Y*^2 v))^(1/5)`` and the maximum overlap
  ``delta_max = (15 m* v^2 / (16 Y* sqrt(R*)))^(2/5)`` (Johnson 1985, *Contact Mechanics*, §11.4).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

__all__ = [
    "Material",
    "damping_ratio",
    "rayleigh_time",
    "hertz_contact_time",
    "hertz_max_overlap",
    "check_time_step",
    "TimeStepWarning",
]

#: prefactor of the Hertz contact duration, 2.9432 (15/16)^(2/5) (Johnson 1985, Eq. 11.24)
HERTZ_TC_PREFACTOR = 2.943193 * (15.0 / 16.0) ** 0.4


class TimeStepWarning(UserWarning):
    """The DEM time step is above 0.2 Rayleigh times: accurate results are not guaranteed."""


def _require(name: str, value: float, ok: bool, allowed: str) -> None:
    if not ok:
        raise ValueError(f"{name}={value!r} is outside the allowed range {allowed}")


def damping_ratio(restitution: float) -> float:
    """LIGGGHTS damping ratio ``beta = ln e / sqrt(ln^2 e + pi^2)`` (dimensionless, -1 < beta <= 0).

    ``e = 1`` gives ``beta = 0`` (no damping)."""
    _require("restitution", restitution, 0.0 < restitution <= 1.0, "(0, 1]")
    le = math.log(restitution)
    return le / math.sqrt(le * le + math.pi * math.pi)


@dataclass(frozen=True)
class Material:
    """A particle (and wall) material for the Hertz–Mindlin contact model.

    Parameters
    ----------
    youngs_modulus : Young's modulus Y [Pa], > 0.
    poisson_ratio : Poisson ratio nu [-], in (-1, 0.5).
    restitution : coefficient of normal restitution e [-], in (0, 1].
    friction : Coulomb sliding friction coefficient mu [-], >= 0.
    density : particle density rho [kg/m^3], > 0.
    rolling_friction : coefficient mu_r of the constant-directional-torque rolling resistance [-], >= 0
        (0 switches it off).
    """

    youngs_modulus: float
    poisson_ratio: float
    restitution: float
    friction: float
    density: float
    rolling_friction: float = 0.0

    def __post_init__(self) -> None:
        _require("youngs_modulus", self.youngs_modulus,
                 math.isfinite(self.youngs_modulus) and self.youngs_modulus > 0, "(0, inf) Pa")
        _require("poisson_ratio", self.poisson_ratio, -1.0 < self.poisson_ratio < 0.5, "(-1, 0.5)")
        _require("restitution", self.restitution, 0.0 < self.restitution <= 1.0, "(0, 1]")
        _require("friction", self.friction, math.isfinite(self.friction) and self.friction >= 0,
                 "[0, inf)")
        _require("density", self.density, math.isfinite(self.density) and self.density > 0,
                 "(0, inf) kg/m^3")
        _require("rolling_friction", self.rolling_friction,
                 math.isfinite(self.rolling_friction) and self.rolling_friction >= 0, "[0, inf)")

    # --- effective properties (same material on both sides) -------------------------------------
    @property
    def effective_youngs_modulus(self) -> float:
        """Y* [Pa] of a contact between two bodies of this material (or body and wall)."""
        return 1.0 / (2.0 * (1.0 - self.poisson_ratio**2) / self.youngs_modulus)

    @property
    def effective_shear_modulus(self) -> float:
        """G* [Pa] as LIGGGHTS defines it: 1/(2 * 2(2-nu)(1+nu)/Y)."""
        nu = self.poisson_ratio
        return 1.0 / (2.0 * 2.0 * (2.0 - nu) * (1.0 + nu) / self.youngs_modulus)

    @property
    def shear_modulus(self) -> float:
        """G = Y / (2(1 + nu)) [Pa]."""
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))

    @property
    def beta(self) -> float:
        """Damping ratio beta(e) [-] (LIGGGHTS)."""
        return damping_ratio(self.restitution)

    def mass(self, radius: float) -> float:
        """Mass of a sphere of this material, 4/3 pi r^3 rho [kg]."""
        return 4.0 / 3.0 * math.pi * radius**3 * self.density

    def rayleigh_time(self, radius: float) -> float:
        """Rayleigh time T_R [s] for spheres of ``radius`` [m]."""
        return rayleigh_time(radius, self.density, self.shear_modulus, self.poisson_ratio)

    def hertz_contact_time(self, radius: float, speed: float, target: str = "sphere") -> float:
        """Elastic Hertz contact duration [s] for a head-on impact at relative ``speed`` [m/s]."""
        rs, ms = self.reduced(radius, target)
        return hertz_contact_time(ms, rs, self.effective_youngs_modulus, speed)

    def hertz_max_overlap(self, radius: float, speed: float, target: str = "sphere") -> float:
        """Elastic Hertz maximum overlap [m] for a head-on impact at relative ``speed`` [m/s]."""
        rs, ms = self.reduced(radius, target)
        return hertz_max_overlap(ms, rs, self.effective_youngs_modulus, speed)

    def reduced(self, radius: float, target: str = "sphere") -> tuple[float, float]:
        """(R*, m*) [m, kg] of two equal spheres (``target="sphere"``) or a sphere on a wall."""
        _require("radius", radius, math.isfinite(radius) and radius > 0, "(0, inf) m")
        m = self.mass(radius)
        if target == "sphere":
            return 0.5 * radius, 0.5 * m
        if target == "wall":
            return radius, m
        raise ValueError(f"target={target!r} is outside the allowed range {{'sphere', 'wall'}}")


def rayleigh_time(radius: float, density: float, shear_modulus: float, poisson_ratio: float) -> float:
    """Rayleigh wave time T_R = pi r sqrt(rho/G)/(0.1631 nu + 0.8766) [s]."""
    return math.pi * radius * math.sqrt(density / shear_modulus) / (0.1631 * poisson_ratio + 0.8766)


def hertz_contact_time(mstar: float, rstar: float, ystar: float, speed: float) -> float:
    """t_c = 2.868 (m*^2/(R* Y*^2 v))^(1/5) [s] (Johnson 1985), SI inputs."""
    return HERTZ_TC_PREFACTOR * (mstar**2 / (rstar * ystar**2 * speed)) ** 0.2


def hertz_max_overlap(mstar: float, rstar: float, ystar: float, speed: float) -> float:
    """delta_max = (15 m* v^2 / (16 Y* sqrt(R*)))^(2/5) [m] (Johnson 1985), SI inputs."""
    return (15.0 * mstar * speed**2 / (16.0 * ystar * math.sqrt(rstar))) ** 0.4


def check_time_step(dt: float, material: Material, min_radius: float, speed: float = 1.0) -> float:
    """Check ``dt`` [s] against the Rayleigh time of the smallest particle [m].

    Warns (:class:`TimeStepWarning`) above 0.2 T_R and raises ``ValueError`` above T_R; the messages
    name dt, T_R and the elastic Hertz contact time t_c of two such spheres meeting at ``speed`` [m/s]
    (dt/t_c should stay below ~1/50 for accurate restitution, see lesson 5). Returns dt / T_R."""
    _require("dt", dt, math.isfinite(dt) and dt > 0, "(0, inf) s")
    tr = material.rayleigh_time(min_radius)
    tc = material.hertz_contact_time(min_radius, speed) if speed > 0 else float("nan")
    ratio = dt / tr
    hertz = f"Hertz contact time at {speed:g} m/s t_c={tc:.4g} s, dt = t_c/{tc / dt:.3g}"
    if ratio > 1.0:
        raise ValueError(
            f"dt={dt:.4g} s is above the Rayleigh time T_R={tr:.4g} s of r={min_radius:.4g} m "
            f"(allowed range (0, {tr:.4g}] s; recommended <= 0.2 T_R = {0.2 * tr:.4g} s; {hertz})")
    if ratio > 0.2:
        warnings.warn(f"dt={dt:.4g} s is {ratio:.2f} Rayleigh times (T_R={tr:.4g} s); "
                      f"recommended dt <= 0.2 T_R = {0.2 * tr:.4g} s ({hertz})", TimeStepWarning,
                      stacklevel=2)
    return ratio
