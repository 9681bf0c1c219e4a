r"""The Stokes-limit shear cell: lubrication-resolved, frictional, overdamped, in a Lees–Edwards box or
between plates.

Each step of strain Δγ = γ̇ Δt (the model of Mari, Seto, Morris & Denn 2014, *J. Rheol.* 58, 1693, with
the lubrication of :mod:`primer.dem.lubrication`):

1. the pairs within the lubrication cut-off h_max of their nearest sliding image
   (:func:`~primer.shearcell.lees_edwards.pairs_within`), their tangential stretch carried over;
2. the contact forces F_C (:func:`~primer.shearcell.contact.spring_contact`) at the current positions;
3. the force balance without inertia at the end of the step, 0 = −R u' + F_lub(U∞) + F_C − Δt K (u' + U∞)
   (the springs linearly implicit: K their stiffness on the contact points' relative motion, the normal
   k_n and, while a contact sticks, the tangential k_t), solved for the fluctuation velocities u' by
   conjugate gradients ((R + Δt K): :mod:`~primer.shearcell.hydro`, the springs as extra pair rows);
4. the stress: σ = 2ηE∞ (the fluid) + the one-body stresslets (20/3)πη a³ E∞ summed (Einstein's 5φ/2,
   reported apart) + −(1/V) Σ_pairs (F_lub + F_C − Δt K V) ⊗ d (the pair virial, symmetrised);
5. x += (u' + γ̇ y e_x) Δt, the stretch advanced with the contact's relative motion (so the springs' forces
   at the step's end are those the solve assumed, to first order), the box slid by γ̇ L_y Δt.

Why implicit springs: an explicit spring relaxes through the resistance of its own mode, and the
tangential mode of a contact has little (one-body drag and the log-weak shear lubrication: about
12πη a / 7 for equal spheres without lubrication), so explicit Euler needs k_t Δt below ~2 of it — for
the default stiffness a strain step under ~2e-4 — and beyond that the stretch oscillates and is held only by
the Coulomb cap (frictional runs then depend on the step). Linearly implicit, an overlap relaxes by
1/(1 + 2 k_n Δt/(ζ + 2 A_sq)) per step, monotonically for any step (tested). The relative viscosity is
η_r = σ_xy / (η γ̇).

Between plates (a :class:`~primer.shearcell.walls.PlaneCouetteBox`) the same step adds the plates' rows:
the sphere–plane films in R, the springs against the plates (explicit force, implicit rows), and their
part of the stress, so that σ_xy is the top plate's traction (derivation and its two tests in
:mod:`~primer.shearcell.walls`); y is then not periodic and the box does not slide.

Units: SI throughout (lengths [m], η [Pa s], γ̇ [1/s], forces [N], stresses [Pa], stiffness [N/m]).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from .._threads import numba_threads
from .._validate import in_range, positive
from ..convergence import SeriesMean, batch_means
from ..trackers import ProgressBar, SteadyState, Tracker, TrackerCollection
from .contact import advance_stretch, spring_contact
from .hydro import (lubrication_sums, no_walls, pair_motion, pair_stress, pair_table, solve_resistance, wall_stress,
                    wall_sums)
from ..dem.neighbours import cell_grid, spatial_order
from .lees_edwards import LeesEdwardsBox, image_shifts, pairs_within, separations, wrap
from .walls import advance_wall_stretch, wall_contacts, wall_table

__all__ = ["ShearCellParameters", "ShearCell", "CellRecord"]


@dataclass(frozen=True)
class ShearCellParameters:
    """The model's parameters (SI), validated when built.

    viscosity : η of the fluid [Pa s]
    shear_rate : γ̇ [1/s]
    h_min, h_max : lubrication regularisation gap and cut-off [m] (coefficients use max(h, h_min); zero
        beyond h_max)
    normal_stiffness, tangential_stiffness : k_n, k_t [N/m]
    friction : Coulomb μ [-] (0: frictionless)
    strain_step : Δγ = γ̇ Δt [-]
    cg_rtol : relative residual at which conjugate gradients stop [-]
    lubrication : False leaves only the one-body drag (and contacts): the pair resistance is switched off
    """

    viscosity: float
    shear_rate: float
    h_min: float
    h_max: float
    normal_stiffness: float
    tangential_stiffness: float
    friction: float = 0.0
    strain_step: float = 2e-3
    cg_rtol: float = 1e-6
    lubrication: bool = True

    def __post_init__(self):
        for name, unit in (("viscosity", "Pa s"), ("shear_rate", "1/s"), ("h_min", "m"), ("h_max", "m"),
                           ("normal_stiffness", "N/m"), ("tangential_stiffness", "N/m")):
            object.__setattr__(self, name, positive(name, getattr(self, name), unit))
        if not self.h_min < self.h_max:
            raise ValueError(f"h_min = {self.h_min!r} m is not allowed with h_max = {self.h_max!r} m: "
                             "it must lie in (0, h_max)")
        object.__setattr__(self, "friction", in_range("friction", self.friction, 0.0, 10.0))
        object.__setattr__(self, "strain_step", in_range("strain_step", self.strain_step, 0.0, 0.1, lo_open=True))
        object.__setattr__(self, "cg_rtol", in_range("cg_rtol", self.cg_rtol, 0.0, 1e-2, lo_open=True))
        if not isinstance(self.lubrication, (bool, np.bool_)):
            raise ValueError(f"lubrication = {self.lubrication!r} is not allowed: it must be True or False")

    @classmethod
    def scaled(cls, radius: float, viscosity: float = 1.0, shear_rate: float = 1.0, stiffness: float = 1e4,
               h_min: float = 1e-3, h_max: float = 0.5, friction: float = 0.0, strain_step: float = 2e-3,
               **kw) -> "ShearCellParameters":
        """Parameters in units of the (smaller) radius a [m] and the force 6πη a² γ̇: k_n = ``stiffness``
        × 6πη a γ̇, k_t = 2/7 k_n, h_min and h_max as fractions of a."""
        a = positive("radius", radius, "m")
        kn = positive("stiffness", stiffness) * 6.0 * math.pi * viscosity * a * shear_rate
        return cls(viscosity=viscosity, shear_rate=shear_rate, h_min=positive("h_min", h_min) * a,
                   h_max=positive("h_max", h_max) * a, normal_stiffness=kn, tangential_stiffness=2.0 / 7.0 * kn,
                   friction=friction, strain_step=strain_step, **kw)


@dataclass
class CellRecord:
    """One sample of the cell's state: strain [-], the shear stress split [Pa] (fluid ηγ̇, one-body
    stresslets, lubrication, contact; symmetrised σ_xy), the particle normal stress differences
    N1 = σ_xx − σ_yy, N2 = σ_yy − σ_zz [Pa] and particle pressure [Pa], contacts, the largest overlap
    over the smaller radius, and the conjugate-gradient iterations of the step. Between plates
    (:class:`~primer.shearcell.walls.PlaneCouetteBox`) σ_xy is the top plate's traction, ``wall`` the part
    of the lubrication and contact stress carried by the plates' rows (included in those two; the normal
    stresses and pressure are the pairs' alone)."""

    strain: float
    fluid: float
    one_body: float
    lubrication: float
    contact: float
    n1: float
    n2: float
    pressure: float
    contacts: int
    max_overlap: float
    cg_iterations: int
    wall: float = 0.0

    @property
    def total(self) -> float:
        """σ_xy [Pa] of the suspension: fluid + one-body + lubrication + contact."""
        return self.fluid + self.one_body + self.lubrication + self.contact


@njit(cache=True)
def _contact_sums(first, second, d, radius, stretch, kn, kt, mu, force, torque):
    """Add the contact forces and torques to ``force``, ``torque`` (N, 3); return their virial (3, 3)
    Σ F ⊗ d [N m], the contact count and the largest overlap over the smaller radius."""
    s = np.zeros((3, 3))
    contacts = 0
    worst = 0.0
    for p in range(first.shape[0]):
        i = first[p]
        j = second[p]
        dp = (d[p, 0], d[p, 1], d[p, 2])
        f, ti, tj = spring_contact(dp, radius[i], radius[j], (stretch[p, 0], stretch[p, 1], stretch[p, 2]),
                                   kn, kt, mu)
        if f[0] == 0.0 and f[1] == 0.0 and f[2] == 0.0:
            continue
        contacts += 1
        r = math.sqrt(dp[0] ** 2 + dp[1] ** 2 + dp[2] ** 2)
        worst = max(worst, (radius[i] + radius[j] - r) / min(radius[i], radius[j]))
        for k in range(3):
            force[i, k] += f[k]
            force[j, k] -= f[k]
            torque[i, k] += ti[k]
            torque[j, k] += tj[k]
            for b in range(3):
                s[k, b] += f[k] * dp[b]
    return s, contacts, worst


@njit(cache=True)
def _spring_rows(first, second, d, radius, stretch, kn, kt, mu, dt):
    """The contacts' springs as resistance rows for the implicit step: for every touching pair its normal and
    coefficients (Δt k_n, Δt k_t, 0, r_i, r_j) in the layout of :func:`~primer.shearcell.hydro.pair_table`
    (squeeze, shear, pumping, levers to the contact point), so that R + Δt K acts on the relative velocity
    of the contact points; Δt k_t only while the contact sticks (|k_t ξ| < μ k_n δ), a sliding contact's
    force μ F_n is explicit."""
    m = first.shape[0]
    keep = np.zeros(m, np.bool_)
    normals = np.zeros((m, 3))
    coef = np.zeros((m, 5))
    for p in range(m):
        i = first[p]
        j = second[p]
        r = math.sqrt(d[p, 0] ** 2 + d[p, 1] ** 2 + d[p, 2] ** 2)
        overlap = radius[i] + radius[j] - r
        if overlap <= 0.0 or r == 0.0:
            continue
        keep[p] = True
        for k in range(3):
            normals[p, k] = d[p, k] / r
        coef[p, 0] = dt * kn
        s = math.sqrt(stretch[p, 0] ** 2 + stretch[p, 1] ** 2 + stretch[p, 2] ** 2)
        if mu > 0.0 and kt * s < mu * kn * overlap:
            coef[p, 1] = dt * kt
        coef[p, 3] = radius[i]
        coef[p, 4] = radius[j]
    return keep, normals, coef


@njit(cache=True)
def _advance(first, second, d, radius, stretch, vel, omg, shear_rate, dt, kn, kt, mu):
    """Every pair's stretch after the step (relative motion: fluctuation + affine)."""
    out = np.zeros_like(stretch)
    for p in range(first.shape[0]):
        i, j, dv, wi, wj = pair_motion(p, first, second, d, vel, omg, shear_rate)
        s = advance_stretch((d[p, 0], d[p, 1], d[p, 2]), radius[i], radius[j],
                            (stretch[p, 0], stretch[p, 1], stretch[p, 2]), dv, wi, wj, dt, kn, kt, mu)
        out[p, 0] = s[0]
        out[p, 1] = s[1]
        out[p, 2] = s[2]
    return out


class _Relative(Tracker):
    """Hands a tracker the strain since ``start`` instead of the cell's total strain."""

    def __init__(self, tracker, start):
        self.tracker, self.start = tracker, start

    def handle(self, t, state):
        self.tracker.handle(t - self.start, state)


class _Every(Tracker):
    """Tells ``trackers`` on every ``interval``-th call only (their initialize/finalize left to the caller)."""

    def __init__(self, trackers, interval):
        self.trackers, self.interval, self.calls = list(trackers), max(1, int(interval)), 0

    def handle(self, t, state):
        self.calls += 1
        if self.calls % self.interval == 0:
            for tracker in self.trackers:
                tracker.handle(t, state)


def _active_stretch(first, second, n, slot_stretch):
    """(sorted keys, stretches) of the listed pairs that carry a stretch (those in contact)."""
    keep = np.flatnonzero(np.abs(slot_stretch).sum(1) > 0)
    keys = first[keep] * n + second[keep]
    k = np.argsort(keys)
    return keys[k], slot_stretch[keep][k]


def _carry(old_keys, old_values, new_keys):
    """Values of the new pairs from the old list (matched by key), zero for new pairs."""
    out = np.zeros((new_keys.size, old_values.shape[1]))
    if old_keys.size:
        k = np.searchsorted(old_keys, new_keys)
        k = np.minimum(k, old_keys.size - 1)
        hit = old_keys[k] == new_keys
        out[hit] = old_values[k[hit]]
    return out


@dataclass
class ShearCell:
    """Spheres of radii ``radius`` [m] at ``pos`` [m] in a Lees–Edwards ``box`` (or between the plates of a
    :class:`~primer.shearcell.walls.PlaneCouetteBox`) sheared with ``params``.

    The pair list holds the gaps below h_max + ``skin`` (default 0.3 a_min) [m] and is rebuilt when a
    pair outside it could have come within h_max; at each build the centres are wrapped and sorted by
    cell (so ``pos``, ``radius``, ``vel``, ``omg`` are reordered; ``ids`` [i] is the original index of
    row i; between builds the centres are not wrapped, :meth:`wrapped_positions`). ``threads``: numba
    threads of the resistance product (default: one below 4,096 particles, as the DEM's
    ``min_parallel_n``, else numba's count); the result does not depend on it.

    :meth:`run` advances a strain and tells trackers (``initialize / handle / finalize`` of
    :mod:`primer.trackers`) after every ``interval`` steps; :attr:`records` holds a :class:`CellRecord`
    per step. :meth:`relative_viscosity` gives η_r with its batch-means error over a strain window."""

    pos: np.ndarray
    radius: np.ndarray
    box: LeesEdwardsBox
    params: ShearCellParameters
    strain: float = 0.0
    skin: float | None = None
    threads: int | None = None
    records: list = field(default_factory=list)

    def __post_init__(self):
        self.pos = np.array(self.pos, float).reshape(-1, 3)
        n = self.pos.shape[0]
        self.radius = np.broadcast_to(np.asarray(self.radius, float), (n,)).copy()
        if n < 2:
            raise ValueError(f"pos holds {n} particle(s): the cell needs at least 2")
        if np.any(self.radius <= 0):
            raise ValueError("radius must be > 0 m for every particle")
        if abs(self.box.shear_rate - self.params.shear_rate) > 1e-12 * abs(self.params.shear_rate):
            raise ValueError(f"box.shear_rate = {self.box.shear_rate!r} 1/s differs from params.shear_rate = "
                             f"{self.params.shear_rate!r} 1/s: they must be equal")
        self.lengths = np.asarray(self.box.lengths, float)
        self.walls = not self.box.periodic[1]
        if self.walls:
            y, a = self.pos[:, 1], self.radius
            if np.any(y < 0.0) or np.any(y > self.lengths[1]):
                raise ValueError(f"pos[:, 1] spans [{y.min():.4g}, {y.max():.4g}] m: between plates every centre "
                                 f"must lie in [0, {self.lengths[1]:.4g}] m (the gap)")
            if self.lengths[1] < 2.0 * float(a.max()):
                raise ValueError(f"box.lengths[1] = {self.lengths[1]!r} m is not allowed: the gap must be >= the "
                                 f"largest diameter {2.0 * float(a.max()):.4g} m")
        wrap(self.pos, self.lengths, self.box.offset(self.strain), not self.walls)
        self.ids = np.arange(n)
        self.skin = 0.3 * float(self.radius.min()) if self.skin is None else positive("skin", self.skin, "m")
        self._list = None
        self.rebuilds = 0
        g = self.params.h_max + self.skin
        rmax = float(self.radius.max())
        slide = 0.0 if self.walls else 0.5 * self.lengths[0] / self.lengths[1] * (2.0 * rmax + g)
        need = 3.0 * (2.0 * rmax + g + slide)
        periodic_lengths = self.lengths[np.array(self.box.periodic, bool)]
        if periodic_lengths.min() < need:
            raise ValueError(f"box.lengths = {tuple(self.box.lengths)!r} m are not allowed for these spheres and gaps: "
                             f"each periodic one must be >= {need:.4g} m (three cells of the search reach 2 r_max + "
                             "h_max + skin, widened by the slide); use more particles")
        self.vel = np.zeros((n, 3))
        self.omg = np.zeros((n, 3))
        self._keys = np.zeros(0, np.int64)
        self._stretch = np.zeros((0, 3))
        self._wall_stretch = np.zeros((n, 2, 3))
        self.phi = float((4.0 / 3.0 * np.pi * self.radius**3).sum() / self.box.volume)

    @property
    def n(self) -> int:
        return self.pos.shape[0]

    @property
    def dt(self) -> float:
        """The time step Δγ / γ̇ [s]."""
        return self.params.strain_step / self.params.shear_rate

    # ------------------------------------------------------------------ one step
    def _solve(self, pairs, walls, rhs):
        p = self.params
        x0 = np.concatenate([self.vel.ravel(), self.omg.ravel()])
        threads = self.threads if self.threads is not None else (1 if self.n < 4096 else None)
        with numba_threads(threads):
            x, iterations, converged = solve_resistance(pairs, walls, self.radius, p.viscosity, rhs, x0, p.cg_rtol,
                                                        20 * self.n)
        if not converged:
            raise RuntimeError(f"conjugate gradients did not converge at strain {self.strain:.4g} ({iterations} "
                               "iterations)")
        return x, iterations

    def _build(self) -> None:
        """Wrap the centres, sort them by cell (memory locality; ``ids`` keeps the original numbering) and
        build the pair list for gaps below h_max + skin, carrying each pair's stretch by its key."""
        p = self.params
        n = self.n
        offset = self.box.offset(self.strain)
        wrap(self.pos, self.lengths, offset, not self.walls)
        per = np.array(self.box.periodic, np.int64)
        ncell, cell = cell_grid(np.zeros(3), self.lengths, 2.0 * float(self.radius.max()) + p.h_max, per)
        order = spatial_order(self.pos, np.zeros(3), cell, ncell, per)
        inverse = np.empty(n, np.int64)
        inverse[order] = np.arange(n)
        for name in ("pos", "radius", "vel", "omg", "ids", "_wall_stretch"):
            setattr(self, name, getattr(self, name)[order].copy())
        # the kept stretches under the new numbering: a pair whose members swap order changes sign
        i_old, j_old = np.divmod(self._keys, n)
        i_new, j_new = inverse[i_old], inverse[j_old]
        flip = i_new > j_new
        keys = np.where(flip, j_new * n + i_new, i_new * n + j_new)
        stretch = np.where(flip[:, None], -self._stretch, self._stretch)
        k = np.argsort(keys)
        self._keys, self._stretch = keys[k], stretch[k]
        first, second, d = pairs_within(self.pos, self.radius, self.box, offset, p.h_max + self.skin)
        self._list = (first, second, image_shifts(self.pos, first, second, d, self.lengths, offset))
        self._slot_stretch = _carry(self._keys, self._stretch, first * n + second)
        self._slide = offset
        self._built_at = self.strain
        self._moved = np.zeros((n, 3))
        self.rebuilds += 1

    def _needs_build(self) -> bool:
        """Whether a pair not in the list could now be within h_max: twice the largest fluctuation
        displacement since the build plus the affine one across the widest listed separation."""
        if self._list is None:
            return True
        reach = 2.0 * float(self.radius.max()) + self.params.h_max + self.skin
        moved = float(np.sqrt((self._moved**2).sum(1).max()))
        return 2.0 * moved + (self.strain - self._built_at) * reach >= self.skin

    def step(self) -> CellRecord:
        """Advance one strain step; returns (and keeps) its :class:`CellRecord`."""
        p = self.params
        n = self.n
        if self._needs_build():
            if self._list is not None:
                first, second, _ = self._list
                self._keys, self._stretch = _active_stretch(first, second, n, self._slot_stretch)
            self._build()
        first_all, second_all, shifts = self._list
        slide = self._slide + (self.strain - self._built_at) * self.lengths[1]
        d_all = separations(self.pos, first_all, second_all, shifts, self.lengths, slide)
        active = np.flatnonzero(np.linalg.norm(d_all, axis=1) - self.radius[first_all] - self.radius[second_all]
                                < p.h_max)
        first, second, d = first_all[active], second_all[active], d_all[active]
        self.last_pairs = (first, second, d)
        stretch = self._slot_stretch[active]
        force = np.zeros((n, 3))
        torque = np.zeros((n, 3))
        virial_c, contacts, worst = _contact_sums(first, second, d, self.radius, stretch, p.normal_stiffness,
                                                  p.tangential_stiffness, p.friction, force, torque)
        normals, coef = pair_table(first, second, d, self.radius, p.viscosity, p.h_min, p.h_max)
        if not p.lubrication:
            coef[:] = 0.0
        # the springs implicit (linearly implicit Euler): their stiffness times Δt joins R as extra rows
        keep, c_normals, c_coef = _spring_rows(first, second, d, self.radius, stretch, p.normal_stiffness,
                                               p.tangential_stiffness, p.friction, self.dt)
        m = first.shape[0]
        rows = (np.concatenate([first, first[keep]]), np.concatenate([second, second[keep]]),
                np.concatenate([d, d[keep]]), np.concatenate([normals, c_normals[keep]]),
                np.concatenate([coef, c_coef[keep]]))
        volume = self.box.volume
        walls, w_lub = no_walls(), 0
        if self.walls:
            # the plates: films (rows) and springs (explicit force + implicit rows), the plate a partner
            films = wall_table(self.pos, self.radius, self.lengths[1], p.viscosity, p.h_min, p.h_max)
            if not p.lubrication:
                films[3][:] = 0.0
            s_wc, top_c, w_contacts, w_worst, springs = wall_contacts(
                self.pos, self.radius, self.lengths[1], self._wall_stretch, p.normal_stiffness,
                p.tangential_stiffness, p.friction, self.dt, force, torque)
            contacts, worst = contacts + w_contacts, max(worst, w_worst)
            walls = tuple(np.concatenate([f, s]) for f, s in zip(films, springs))
            w_lub = films[0].shape[0]
        zero = np.zeros((n, 3))
        lubrication_sums(rows, zero, zero, p.shear_rate, force, torque)
        wall_sums(walls, zero, zero, p.shear_rate, force, torque)
        x, iterations = self._solve(rows, walls, np.concatenate([force.ravel(), torque.ravel()]))
        self.vel = x[:3 * n].reshape(n, 3).copy()
        self.omg = x[3 * n:].reshape(n, 3).copy()
        s_lub = pair_stress(tuple(r[:m] for r in rows), self.vel, self.omg, p.shear_rate, volume)
        s_c = -virial_c / volume + pair_stress(tuple(r[m:] for r in rows), self.vel, self.omg, p.shear_rate, volume)
        s_p = s_lub + s_c
        sym = lambda s: 0.5 * (s[0, 1] + s[1, 0])      # noqa: E731
        lub, con, wall = float(sym(s_lub)), float(sym(s_c)), 0.0
        if self.walls:
            w_l, top_l = wall_stress(tuple(r[:w_lub] for r in walls), self.vel, self.omg, p.shear_rate, volume)
            w_c, top_s = wall_stress(tuple(r[w_lub:] for r in walls), self.vel, self.omg, p.shear_rate, volume)
            w_c += s_wc / volume
            lub, con, wall = lub + w_l, con + w_c, w_l + w_c
            self.last_plate_force = top_l + top_s + top_c
        eta_g = p.viscosity * p.shear_rate
        record = CellRecord(strain=self.strain, fluid=eta_g, one_body=2.5 * self.phi * eta_g,
                            lubrication=lub, contact=con,
                            n1=float(s_p[0, 0] - s_p[1, 1]), n2=float(s_p[1, 1] - s_p[2, 2]),
                            pressure=float(-np.trace(s_p) / 3.0), contacts=int(contacts), max_overlap=float(worst),
                            cg_iterations=int(iterations), wall=wall)
        self._slot_stretch[active] = _advance(first, second, d, self.radius, stretch, self.vel, self.omg,
                                              p.shear_rate, self.dt, p.normal_stiffness, p.tangential_stiffness,
                                              p.friction)
        if self.walls:
            self._wall_stretch = advance_wall_stretch(self.pos, self.radius, self.lengths[1], self._wall_stretch,
                                                      self.vel, self.omg, p.shear_rate, self.dt, p.normal_stiffness,
                                                      p.tangential_stiffness, p.friction)
        step = self.vel * self.dt
        self._moved += step
        self.pos[:, 0] += p.shear_rate * self.pos[:, 1] * self.dt
        self.pos += step
        self.strain += p.strain_step
        self.records.append(record)
        if worst > 0.1:
            raise RuntimeError(f"overlap {worst:.3g} of the smaller radius at strain {self.strain:.4g}: the springs "
                               "are too soft for these forces (raise the stiffness)")
        return record

    def wrapped_positions(self) -> np.ndarray:
        """The centres [m] brought into the box (between list builds they are kept unwrapped)."""
        pos = self.pos.copy()
        wrap(pos, self.lengths, self.box.offset(self.strain), not self.walls)
        return pos

    # ------------------------------------------------------------------ runs
    def run(self, strain: float, trackers=(), interval: int = 100, progress: bool | None = None) -> None:
        """Advance by ``strain`` [-] (rounded to whole steps), telling ``trackers`` after every
        ``interval`` steps (and ``finalize`` also when the run stops with an error)."""
        strain = positive("strain", strain)
        nsteps = max(1, int(round(strain / self.params.strain_step)))
        told = TrackerCollection(trackers)
        if progress:
            told.trackers.append(ProgressBar(self.strain + strain, "cell", disable=False, unit="strain"))
        told.initialize(self.strain, self)
        try:
            for k in range(1, nsteps + 1):
                self.step()
                if k % interval == 0:
                    told.handle(self.strain, self)
        finally:
            told.finalize(self.strain, self)

    def run_to_steady_state(self, min_strain: float, max_strain: float, rtol: float = 0.02,
                            verify: bool = True, progress: bool | None = None, trackers=(),
                            interval: int = 10) -> dict:
        """Shear until η_r is steady by :class:`primer.trackers.SteadyState` (window: the second half of
        the strain of this call; no drift against the quarter before it beyond one standard error; its
        batch-means error ≤ ``rtol`` of the mean), tested from ``min_strain`` on, at most to
        ``max_strain``. With ``verify`` the verdict is tested: a case found steady at strain S is sheared
        on to 2S, and the mean over (S, 2S] must lie within two combined standard errors of the value at
        S; if it does not, the search goes on from 2S (the window grows with the run).

        Returns {"steady", "verified", "strain", "eta_r", "standard_error", "drift", "steady_at",
        "steady_value", "steady_error"}: ``eta_r`` ± ``standard_error`` is the last window's mean (with
        ``verify``, over (S, 2S]); ``steady_value`` ± ``steady_error`` the value when found steady at
        ``steady_at``. A case not steady, or steady and not verified, is labelled so. ``trackers`` are
        told every ``interval`` steps of the whole run (the strain they see is the cell's)."""
        min_strain = positive("min_strain", min_strain)
        if not max_strain >= min_strain:
            raise ValueError(f"max_strain = {max_strain!r} is not allowed: it must be >= min_strain = {min_strain!r}")
        eg = self.params.viscosity * self.params.shear_rate
        start = self.strain
        tracker = SteadyState(lambda t, c: c.records[-1].total / eg, min_time=min_strain, rtol=rtol)
        relative = _Relative(tracker, start)
        chunk = max(1.0, 0.1 * min_strain)
        done = lambda: self.strain - start      # noqa: E731
        out = {"steady": False, "verified": False, "steady_at": None, "steady_value": None, "steady_error": None}
        every = _Every(trackers, interval)
        self.run(min_strain, trackers=[relative, every], interval=1, progress=progress)
        while True:
            while not tracker.steady and done() < max_strain - 1e-9:
                self.run(min(chunk, max_strain - done()), trackers=[relative, every], interval=1, progress=progress)
            if not tracker.steady:
                break
            found = tracker.result()
            out.update(steady=True, steady_at=float(done()), steady_value=found.mean, steady_error=found.standard_error)
            if not verify:
                out["verified"] = None
                break
            at = done()
            if 2 * at > max_strain + 1e-9:
                break                               # steady, but its verdict cannot be tested within max_strain
            self.run(at, trackers=[relative, every], interval=1, progress=progress)
            strain, values = self.series("total")
            later = batch_means(values[strain - start >= at] / eg, 10)
            moved = abs(later.mean - found.mean)
            if moved <= 2.0 * math.hypot(later.standard_error, found.standard_error) or tracker.negligible(moved, found.mean):
                out["verified"] = True
                break
            tracker.steady = False                  # it moved: search on from 2S
            out["steady"] = False
        if out["steady"] is False:
            tracker.test()
        res = tracker.result()
        out.update(strain=float(done()), eta_r=res.mean, standard_error=res.standard_error, drift=tracker.drift)
        return out

    def series(self, key: str) -> tuple[np.ndarray, np.ndarray]:
        """(strain, values) of a :class:`CellRecord` field or ``"total"``."""
        strain = np.array([r.strain for r in self.records])
        return strain, np.array([getattr(r, key) for r in self.records], float)

    def relative_viscosity(self, from_strain: float, part: str = "total", n_batches: int = 10) -> SeriesMean:
        """η_r = σ_xy/(η γ̇) of ``part`` (a :class:`CellRecord` field or "total") averaged over the
        records from ``from_strain`` on, with its batch-means standard error."""
        strain, values = self.series(part)
        keep = strain >= from_strain
        if keep.sum() < 2 * n_batches:
            raise ValueError(f"from_strain = {from_strain!r} leaves {int(keep.sum())} records: at least "
                             f"{2 * n_batches} are needed (run longer)")
        return batch_means(values[keep] / (self.params.viscosity * self.params.shear_rate), n_batches)
