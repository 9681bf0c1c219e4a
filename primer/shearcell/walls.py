r"""Plates instead of sliding images: the cell as a plane Couette gap (a rheometer's gap, locally).

The box [0, L_x) × [0, H] × [0, L_z) [m] is periodic in x and z and bounded in y by two plates: the
bottom one at rest, the top one moving at γ̇ H e_x, so the imposed flow is the cell's u∞ = γ̇ y e_x
and each plate moves with it at its own height. A parallel-plate rheometer's gap at radius r is such a
gap (γ̇ = Ω r / H); what confinement does to the measured viscosity — layering at the plates, slip —
is what this box shows. Each particle within the lubrication cut-off of a plate gets the sphere–plane
films of :func:`primer.dem.lubrication.wall_coefficients` (Cox & Brenner; Goldman, Cox & Brenner) and,
when it overlaps the plate, the cell's spring contact with the plate as a partner of zero radius at the
foot point (:func:`wall_table`, :func:`wall_contacts`). The one-body drag stays that of an unbounded
fluid (the model's far field is not corrected for the walls: a stated limit).

**What the top plate measures.** In Stokes flow between plates that are infinite in x and z, the
x–z-averaged velocity obeys η ū'' = −f̄_x(y): a force g e_x on the fluid at height y reaches the top plate
in the share y/H (the rest the bottom), a torque L_z e_z on the fluid adds L_z/(2H) (its force-dipole
density is (L_z/2) δ'(y − y_0)). The particles act on the fluid with minus their one-body drag and
torque, F^d_i = −6πη a_i u'_i and T^d_i = −8πη a_i³ ω'_i, so the top plate's traction is

    σ_top = η γ̇ (1 + 5φ/2) + (1/V) Σ_i [F^d_{i,x} y_i − T^d_{i,z}/2] + (1/A) Σ_i F^top_{i,x},

(V = A H, F^top the plate's direct force on particle i: films and contact; 5φ/2 the model's one-body
stresslets). With every particle force- and torque-free this equals the symmetrised pair virial plus,
for each plate row, (1/V)[(y_w − y_i) F_x + T_z/2] (:func:`primer.shearcell.hydro.wall_stress`): the
stress the cell records, split by carrier; the two forms are tested equal, and the plate's power
σ_top γ̇ V against the dissipation of every resistance.

Units: SI throughout.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from .._validate import positive
from ..trackers import Tracker
from ..dem.lubrication import wall_coefficients
from .contact import advance_stretch, spring_contact
from .hydro import wall_motion
from .lees_edwards import ShearBox

__all__ = ["PlaneCouetteBox", "wall_table", "wall_contacts", "advance_wall_stretch", "plate_traction", "GapProfile"]


@dataclass(frozen=True)
class PlaneCouetteBox(ShearBox):
    """A gap of height L_y between plates at y = 0 (at rest) and y = L_y (moving at γ̇ L_y e_x),
    periodic in x and z.

    Parameters
    ----------
    lengths : (L_x, L_y, L_z) [m]; L_y is the gap H
    shear_rate : γ̇ [1/s]
    """

    periodic = (True, False, True)

    @property
    def gap(self) -> float:
        """H = L_y [m]."""
        return self.lengths[1]

    def offset(self, strain: float) -> float:
        """No sliding images: 0 [m]."""
        return 0.0


@njit(cache=True)
def _plates(y, a, gap):
    """The two plates' rows of a particle at height y [m]: (separation from the foot point d_y [m],
    normal n_y, gap h [m]) for the bottom and the top plate."""
    return (y, 1.0, y - a), (y - gap, -1.0, gap - y - a)


@njit(cache=True)
def wall_table(pos, radius, gap, eta, h_min, h_max):
    """The films' rows: every particle within h_max of a plate, as (particle int64[W], d (W, 3) = x_i −
    foot point [m], normals (W, 3), coef (W, 5) = (A_sq, A_sh, A_pu, ℓ = a/4, 0)) in the layout of
    :func:`primer.shearcell.hydro.pair_table` (the plate a partner of zero spin and lever)."""
    n = pos.shape[0]
    particle = np.empty(2 * n, np.int64)
    d = np.zeros((2 * n, 3))
    normals = np.zeros((2 * n, 3))
    coef = np.zeros((2 * n, 5))
    w = 0
    for i in range(n):
        a = radius[i]
        for dy, ny, h in _plates(pos[i, 1], a, gap):
            if h >= h_max:
                continue
            a_sq, a_sh, a_pu, lev = wall_coefficients(a, h, eta, h_min, h_max)
            particle[w] = i
            d[w, 1] = dy
            normals[w, 1] = ny
            coef[w, 0] = a_sq
            coef[w, 1] = a_sh
            coef[w, 2] = a_pu
            coef[w, 3] = lev
            w += 1
    return particle[:w].copy(), d[:w].copy(), normals[:w].copy(), coef[:w].copy()


@njit(cache=True)
def wall_contacts(pos, radius, gap, stretch, kn, kt, mu, dt, force, torque):
    """The plates' spring contacts (:func:`primer.shearcell.contact.spring_contact` with the plate a
    partner of zero radius at the foot point), added to ``force``, ``torque`` (N, 3). ``stretch`` (N, 2,
    3) [m]: each particle's tangential stretch against the bottom [0] and the top [1] plate.

    Returns (σ_xy of these forces [Pa·m³, to divide by V] as (y_w − y_i) F_x + T_z/2 summed, the top
    plate's x-force [N], contacts, the largest overlap over the radius, and the springs' rows for the
    implicit step: particle, d, normals, coef = (Δt k_n, Δt k_t while sticking, 0, a, 0))."""
    n = pos.shape[0]
    particle = np.empty(2 * n, np.int64)
    d = np.zeros((2 * n, 3))
    normals = np.zeros((2 * n, 3))
    coef = np.zeros((2 * n, 5))
    s = 0.0
    top = 0.0
    w = 0
    worst = 0.0
    for i in range(n):
        a = radius[i]
        side = 0
        for dy, ny, h in _plates(pos[i, 1], a, gap):
            if h < 0.0:
                st = (stretch[i, side, 0], stretch[i, side, 1], stretch[i, side, 2])
                f, ti, _ = spring_contact((0.0, dy, 0.0), a, 0.0, st, kn, kt, mu)
                for k in range(3):
                    force[i, k] += f[k]
                    torque[i, k] += ti[k]
                s += -dy * f[0] + 0.5 * ti[2]
                if side == 1:
                    top += f[0]
                worst = max(worst, -h / a)
                particle[w] = i
                d[w, 1] = dy
                normals[w, 1] = ny
                coef[w, 0] = dt * kn
                sl = math.sqrt(st[0] ** 2 + st[1] ** 2 + st[2] ** 2)
                if mu > 0.0 and kt * sl < mu * kn * (-h):
                    coef[w, 1] = dt * kt
                coef[w, 3] = a
                w += 1
            side += 1
    return s, top, w, worst, (particle[:w].copy(), d[:w].copy(), normals[:w].copy(), coef[:w].copy())


@njit(cache=True)
def advance_wall_stretch(pos, radius, gap, stretch, vel, omg, shear_rate, dt, kn, kt, mu):
    """Every particle's stretch against each plate after the step (zero where it does not touch)."""
    n = pos.shape[0]
    out = np.zeros_like(stretch)
    for i in range(n):
        a = radius[i]
        side = 0
        for dy, ny, h in _plates(pos[i, 1], a, gap):
            if h < 0.0 and mu > 0.0:
                dv, wi = wall_motion(i, dy, vel, omg, shear_rate)
                st = advance_stretch((0.0, dy, 0.0), a, 0.0, (stretch[i, side, 0], stretch[i, side, 1],
                                                              stretch[i, side, 2]),
                                     dv, wi, (0.0, 0.0, 0.0), dt, kn, kt, mu)
                out[i, side, 0] = st[0]
                out[i, side, 1] = st[1]
                out[i, side, 2] = st[2]
            side += 1
    return out


def plate_traction(pos, radius, vel, omg, top_force_x, box: PlaneCouetteBox, viscosity: float, phi: float) -> float:
    """σ_top [Pa] from the one-body drag (the module's first form): η γ̇ (1 + 5φ/2) + (1/V) Σ [F^d_x y −
    T^d_z/2] + (1/A) F^top_x, for fluctuation velocities ``vel`` [m/s] and spins ``omg`` [rad/s] and the
    top plate's total direct force on the particles ``top_force_x`` [N]. The cell records the second
    form (by carrier); this one is its check."""
    a = np.asarray(radius, float)
    fd = -6.0 * math.pi * viscosity * a * vel[:, 0]
    td = -8.0 * math.pi * viscosity * a**3 * omg[:, 2]
    area = box.lengths[0] * box.lengths[2]
    g = viscosity * box.shear_rate
    return float(g * (1.0 + 2.5 * phi) + (fd * pos[:, 1] - 0.5 * td).sum() / box.volume + top_force_x / area)


class GapProfile(Tracker):
    """Profiles across the gap of a cell between plates, kept per strain unit (a tracker: ``handle`` after
    every few steps): the number density of centres n(y) [1/m³] and the mean particle velocity
    u_x(y) [m/s] (fluctuation + affine) in ``bins`` slabs of the gap; :meth:`result` averages the strain
    units from a given strain on."""

    def __init__(self, gap: float, bins: int):
        self.gap = positive("gap", gap, "m")
        if int(bins) != bins or bins < 2:
            raise ValueError(f"bins = {bins!r} is not allowed: it must be an integer >= 2")
        self.bins = int(bins)
        self.blocks = {}

    def handle(self, strain, cell):
        y = cell.pos[:, 1]
        k = np.clip((y / self.gap * self.bins).astype(np.int64), 0, self.bins - 1)
        ux = cell.vel[:, 0] + cell.params.shear_rate * y
        block = self.blocks.setdefault(int(math.floor(strain)), [0, np.zeros(self.bins), np.zeros(self.bins)])
        block[0] += 1
        block[1] += np.bincount(k, minlength=self.bins)
        block[2] += np.bincount(k, weights=ux, minlength=self.bins)

    def result(self, from_strain: float, area: float, shear_rate: float) -> dict:
        """{"y" (bin centres [m]), "number_density" [1/m³], "velocity" u_x/(γ̇ H) [-], "strain_units"}
        over the strain units that start at or after ``from_strain``; ``area`` L_x L_z [m²]."""
        keep = [b for s, b in self.blocks.items() if s >= from_strain]
        if not keep:
            raise ValueError(f"from_strain = {from_strain!r} leaves no strain unit of the profile: run longer")
        samples = sum(b[0] for b in keep)
        counts = sum(b[1] for b in keep)
        speed = sum(b[2] for b in keep)
        width = self.gap / self.bins
        y = (np.arange(self.bins) + 0.5) * width
        with np.errstate(invalid="ignore", divide="ignore"):
            velocity = np.where(counts > 0, speed / counts, np.nan) / (shear_rate * self.gap)
        return {"y": y, "number_density": counts / samples / (area * width), "velocity": velocity,
                "strain_units": len(keep)}
