"""The parallel-plate rheometer and its kinematics.

A disc of radius ``R`` rotates at angular velocity ``Ω`` [rad/s] a gap ``H`` above a fixed one
(paper Fig 1). The nominal (rim) shear rate is γ̇_R = R Ω / H [1/s] (paper §1).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._validate import finite, positive


@dataclass(frozen=True)
class ParallelPlate:
    """Parallel-plate rheometer geometry.

    Parameters
    ----------
    radius : plate radius R [m] (paper: 15e-3)
    gap : plate separation H [m] (paper: 0.5e-3)
    """

    radius: float = 15e-3
    gap: float = 0.5e-3

    def __post_init__(self):
        object.__setattr__(self, "radius", positive("radius", self.radius, "m"))
        object.__setattr__(self, "gap", positive("gap", self.gap, "m"))

    def angular_velocity(self, shear_rate):
        """Ω [rad/s] that gives the rim shear rate ``shear_rate`` γ̇_R [1/s]: Ω = γ̇_R H / R."""
        finite("shear_rate", shear_rate, "1/s")
        return np.asarray(shear_rate, dtype=float) * self.gap / self.radius if np.ndim(shear_rate) \
            else float(shear_rate) * self.gap / self.radius

    def shear_rate(self, angular_velocity):
        """Rim shear rate γ̇_R = R Ω / H [1/s] for angular velocity Ω [rad/s]."""
        finite("angular_velocity", angular_velocity, "rad/s")
        return np.asarray(angular_velocity, dtype=float) * self.radius / self.gap if np.ndim(angular_velocity) \
            else float(angular_velocity) * self.radius / self.gap

    def reynolds(self, angular_velocity, density, viscosity):
        """Gap Reynolds number Re = ρ Ω H² / η (η: the viscosity that matters, e.g. at the rim)."""
        return density * abs(angular_velocity) * self.gap**2 / viscosity

    @property
    def aspect_ratio(self) -> float:
        """R / H [-]."""
        return self.radius / self.gap
