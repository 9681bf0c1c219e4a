"""Walls of the two DEM domains: the parallel-plate rheometer gap and the periodic shear slab.

Geometry (SI units):

* bottom plate ``z = 0`` (fixed), normal +z;
* top plate ``z = H``, normal -z. In the rheometer it rotates about the z axis at Omega [rad/s], so the
  wall velocity at the contact point c is ``Omega e_z x c = Omega (-c_y, c_x, 0)``; in the slab it slides
  at (U_x, U_y, 0) [m/s];
* rim cylinder ``sqrt(x^2 + y^2) = R`` (rheometer only, fixed), normal pointing to the axis.

The rheometer sector (:func:`rheometer_sector`) is the wedge 0 <= theta < alpha = 2 pi / k of the gap with
the particles periodic in theta: the walls are the same (all three are symmetric about the z axis, so a
wall contact does not depend on theta), and a particle's partner across a cut is the image of the partner
rotated by m alpha about z (:func:`sector_rotations`; the neighbour list stores m per pair slot).

Wall contacts use the same contact laws as pairs with ``R* = r``, ``m* = m`` and ``r_j omega_j = 0``
(see :mod:`primer.dem.contact`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

__all__ = ["Domain", "periodic_slab", "rheometer_gap", "rheometer_sector", "free_space",
           "sector_rotations", "SECTOR_MIN", "SECTOR_MAX"]

WALL_BOTTOM = 0
WALL_TOP = 1
WALL_RIM = 2
N_WALLS = 3

SECTOR_MIN = 3
"""Fewest sectors k of :func:`rheometer_sector` (a wedge of 2 pi / 3 at most: the wedge tests assume an
opening below pi)."""
SECTOR_MAX = 127
"""Most sectors k (the image code m < k of a pair slot is stored as int8)."""


@dataclass(frozen=True)
class Domain:
    """A box with optional walls. Lengths in m, velocities in m/s, Omega in rad/s.

    ``lo``/``hi`` bound the particle centres' box used by the cell list; x and y may be periodic
    over ``[lo, hi)``."""

    lo: tuple[float, float, float]
    hi: tuple[float, float, float]
    periodic_x: bool = False
    periodic_y: bool = False
    bottom_wall: bool = False
    top_wall: bool = False
    gap: float = 0.0                     # H [m], position of the top wall
    top_velocity: tuple[float, float] = (0.0, 0.0)   # slab: (U_x, U_y) [m/s]
    top_omega: float = 0.0               # rheometer: Omega [rad/s] about the z axis
    rim_radius: float = 0.0              # R [m]; 0 = no rim
    kind: str = "box"
    sector: int = 0                      # k of a rotationally periodic wedge 2 pi / k; 0 = none

    def __post_init__(self) -> None:
        for k in range(3):
            if not self.hi[k] > self.lo[k]:
                raise ValueError(f"domain hi[{k}]={self.hi[k]!r} must exceed lo[{k}]={self.lo[k]!r}")
        if self.top_wall and not self.gap > 0:
            raise ValueError(f"gap={self.gap!r} is outside the allowed range (0, inf) m")

    @property
    def lengths(self) -> np.ndarray:
        return np.asarray(self.hi, float) - np.asarray(self.lo, float)

    @property
    def volume(self) -> float:
        """Volume available to particles [m^3] (cylinder for the rheometer, box otherwise)."""
        if self.rim_radius > 0:
            return math.pi * self.rim_radius**2 * self.gap / self.replicas
        return float(np.prod(self.lengths))

    @property
    def replicas(self) -> int:
        """How many copies of the domain make the physical system: k for a sector (the full disk is
        the wedge and its k - 1 rotations), 1 otherwise. Extensive outputs of a sector (particle count,
        volume, torque about the axis, axial force) times this are those of the full disk."""
        return self.sector if self.sector else 1

    @property
    def sector_angle(self) -> float:
        """Opening alpha = 2 pi / k of a sector [rad] (2 pi for any other domain)."""
        return 2.0 * math.pi / self.replicas

    def sector_rotations(self) -> np.ndarray:
        """(max(k, 1), 2) table of (cos m alpha, sin m alpha) read by the kernels (:func:`sector_rotations`)."""
        return sector_rotations(self.sector)

    def wall_params(self) -> np.ndarray:
        """Float parameters read by the kernels."""
        return np.array([self.gap, self.top_velocity[0], self.top_velocity[1], self.top_omega,
                         self.rim_radius, self.hi[0] - self.lo[0], self.hi[1] - self.lo[1]])

    def wall_flags(self) -> np.ndarray:
        return np.array([int(self.bottom_wall), int(self.top_wall), int(self.rim_radius > 0),
                         int(self.periodic_x), int(self.periodic_y)], dtype=np.int64)


def periodic_slab(length_x: float, length_y: float, gap: float, wall_speed: float = 0.0) -> Domain:
    """Plane-shear slab: periodic in x, y over [0, L_x) x [0, L_y), walls at z = 0 and z = H,
    top wall sliding in +x at ``wall_speed`` U [m/s]."""
    for name, v in (("length_x", length_x), ("length_y", length_y), ("gap", gap)):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name}={v!r} is outside the allowed range (0, inf) m")
    return Domain(lo=(0.0, 0.0, 0.0), hi=(length_x, length_y, gap), periodic_x=True, periodic_y=True,
                  bottom_wall=True, top_wall=True, gap=gap, top_velocity=(wall_speed, 0.0), kind="slab")


def rheometer_gap(radius: float, gap: float, omega: float = 0.0) -> Domain:
    """Parallel-plate rheometer: plates at z = 0 (fixed) and z = H rotating at ``omega`` [rad/s],
    rim cylinder of radius R [m]."""
    for name, v in (("radius", radius), ("gap", gap)):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name}={v!r} is outside the allowed range (0, inf) m")
    return Domain(lo=(-radius, -radius, 0.0), hi=(radius, radius, gap), bottom_wall=True, top_wall=True,
                  gap=gap, top_omega=omega, rim_radius=radius, kind="rheometer")


def rheometer_sector(radius: float, gap: float, omega: float = 0.0, k: int = 4) -> Domain:
    """One k-th of the rheometer gap: the wedge 0 <= theta < 2 pi / k of :func:`rheometer_gap`, with
    the particles periodic in theta (a particle crossing a cut re-enters through the other one,
    rotated by -+ 2 pi / k; a contact across a cut is with the partner's rotated image).

    R [m], H [m], ``omega`` [rad/s] as in :func:`rheometer_gap`; ``k`` an integer in
    [:data:`SECTOR_MIN`, :data:`SECTOR_MAX`]. The physics is that of the full disk whose particles are
    the k rotated copies of the wedge's: its torque and axial force are k times the wedge's
    (:attr:`Domain.replicas`), and the volume is pi R^2 H / k."""
    for name, v in (("radius", radius), ("gap", gap)):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name}={v!r} is outside the allowed range (0, inf) m")
    if isinstance(k, (bool, np.bool_)) or not isinstance(k, (int, np.integer)) or not (
            SECTOR_MIN <= k <= SECTOR_MAX):
        raise ValueError(f"k={k!r} is outside the allowed range: an integer in [{SECTOR_MIN}, {SECTOR_MAX}]")
    k = int(k)
    alpha = 2.0 * math.pi / k
    # bounding box of the wedge: the axis, the two rim corners and the rim's top point if inside it
    xs = [0.0, radius, radius * math.cos(alpha)]
    ys = [0.0, radius * math.sin(alpha), radius if alpha > 0.5 * math.pi else 0.0]
    lo = (min(xs), min(ys), 0.0)
    hi = (max(xs), max(ys), gap)
    return Domain(lo=lo, hi=hi, bottom_wall=True, top_wall=True, gap=gap, top_omega=omega,
                  rim_radius=radius, kind="rheometer_sector", sector=k)


def sector_rotations(k: int) -> np.ndarray:
    """(cos m alpha, sin m alpha) for m = 0 ... k - 1, alpha = 2 pi / k; the row m = 0 is exactly
    (1, 0). ``k = 0`` (no sector) gives the single row (1, 0)."""
    m = np.arange(max(int(k), 1))
    a = 2.0 * np.pi * m / max(int(k), 1)
    out = np.column_stack([np.cos(a), np.sin(a)])
    out[0] = (1.0, 0.0)
    return np.ascontiguousarray(out)


def free_space(lo, hi, bottom_wall: bool = False) -> Domain:
    """A wall-free box (optionally with the plate z = 0), used by :func:`primer.dem.impact`."""
    return Domain(lo=tuple(map(float, lo)), hi=tuple(map(float, hi)), bottom_wall=bottom_wall, kind="box")


@njit(cache=True, inline="always")
def wall_geometry(wall, x, y, z, r, wp):
    """Overlap and geometry of particle (x, y, z, r) with wall ``wall`` (0 bottom, 1 top, 2 rim).

    Returns (overlap [m], n_x, n_y, n_z, c_x, c_y, c_z (contact point [m]), v_wall x, y, z [m/s])."""
    if wall == WALL_BOTTOM:
        return r - z, 0.0, 0.0, 1.0, x, y, 0.0, 0.0, 0.0, 0.0
    if wall == WALL_TOP:
        h = wp[0]
        om = wp[3]
        return r - (h - z), 0.0, 0.0, -1.0, x, y, h, wp[1] - om * y, wp[2] + om * x, 0.0
    rim = wp[4]
    rho = math.sqrt(x * x + y * y)
    if rho == 0.0:
        return -rim, 1.0, 0.0, 0.0, rim, 0.0, z, 0.0, 0.0, 0.0
    inv = 1.0 / rho
    return r - (rim - rho), -x * inv, -y * inv, 0.0, rim * x * inv, rim * y * inv, z, 0.0, 0.0, 0.0
