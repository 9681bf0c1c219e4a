"""The DEM driver: composes material, contact laws, walls, neighbour list and integrator.

>>> sim = Simulation(material, state, periodic_slab(L, L, H, U), dt=1e-7)      # doctest: +SKIP
>>> sim.run(10_000, trackers=[recorder], interval=100)                          # doctest: +SKIP

* :meth:`Simulation.step` advances N steps with an optional extra per-particle force [N] and torque
  [N m] held constant over the N steps (the hook for the fluid coupling), or with a force re-evaluated
  every step (:class:`~primer.dem.step_forces.StepForces`: drag against a held fluid velocity, squeeze
  lubrication).
* :meth:`Simulation.run` tells trackers (:mod:`primer.trackers`: ``initialize / handle / finalize``,
  as the coupled driver and the swirl solver do) after every ``interval`` steps; :class:`Recorder` is
  a tracker that stores :meth:`Simulation.outputs`. No prints inside the solver: the progress bar
  (tqdm) is the only output, and only when asked for (or for runs of >= 20,000 steps).
* NaN, a particle leaving the domain or a runaway overlap stop the run with :class:`SimulationError`
  naming the step, the particle id and the cause, after writing a checkpoint.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path
from typing import Iterable

import numpy as np

from .forces import pair_forces
from .integrate import (STATUS_NAMES, STATUS_OK, STATUS_OVERLAP, damping_window, gather_and_integrate,
                        rebuild, rebuild_sector, run_steps)
from .material import Material, check_time_step
from .neighbours import cell_grid, chunk_windows, spatial_order
from .neighbours import pair_chunks as default_pair_chunks
from .records import Box, External, PairList, Particles, Walls
from .state import State, write_vtk
from .step_forces import StepForces
from .submodels import REGISTRY, compose, describe
from .._threads import numba_threads
from ..trackers import ProgressBar, Tracker, TrackerCollection
from .walls import WALL_BOTTOM, WALL_RIM, WALL_TOP, Domain

__all__ = ["Simulation", "SimulationError", "Recorder"]

TANGENTIAL_QUADRATURES = {"midpoint": "history", "endpoint": "history_endpoint"}
"""The tangential sub-model (:mod:`primer.dem.submodels.tangential`) of each ``tangential_quadrature``."""
_NO_STEP_FORCES = StepForces.none()
AXIS_PAIRS, AXIS_BOTTOM, AXIS_TOP, AXIS_RIM = range(4)
"""The columns of the axis torques (:meth:`Simulation.axis_torques`): pair contacts, then the walls."""
NO_AXIS_TORQUE = np.zeros((0, 4))
"""An empty ``axis_torque``: the kernels keep no axis torques (:meth:`Simulation.keep_axis_torques`)."""


class SimulationError(RuntimeError):
    """A DEM run stopped: ``step``, ``particle_id``, ``cause`` and the ``checkpoint`` written."""

    def __init__(self, step, particle_id, cause, checkpoint):
        self.step, self.particle_id, self.cause, self.checkpoint = step, particle_id, cause, checkpoint
        super().__init__(f"DEM run stopped at step {step}: {cause} (particle id {particle_id}); "
                         f"checkpoint written to {checkpoint}")

    def __reduce__(self):
        # picklable, so that a worker process can hand it back (primer sweep, the lessons' pools)
        return type(self), (self.step, self.particle_id, self.cause, self.checkpoint)


class Simulation:
    """A DEM system of spheres of one :class:`Material` in a :class:`~primer.dem.walls.Domain`.

    Parameters
    ----------
    material, state, domain
    dt : time step [s]; checked against the Rayleigh time (warning > 0.2 T_R, ValueError > T_R).
    skin : Verlet skin [m] (default 0.3 r_max).
    gravity : (3,) [m/s^2].
    normal_model : "hertz" (Eq 24, default) or "hooke" (Eq 12).
    char_speed : characteristic impact speed [m/s]: sets the Hooke stiffness and the Hertz contact
        time quoted by the time-step check.
    rolling : the rolling sub-model (:mod:`primer.dem.submodels.rolling`): "none", "cdt" (the constant
        directional torque) or "epsd2" (the elastic-plastic spring); True means "cdt", False "none";
        default: "cdt" if material.rolling_friction > 0, else "none".
    overlap_limit : stop if an overlap exceeds this fraction of r_i + r_j (default 0.1).
    failure_dir : the folder the checkpoint of a failed run is written to (default: the working folder).
    failure_name : the checkpoint's name before ``-step{N}.npz`` (default "dem-failure"); a driver that
        runs several systems into one folder gives each its own.
    min_parallel_n : systems with fewer particles step on one thread (a parallel region costs more
        than it saves for them, and much more on a loaded machine); others use numba's thread count.
    pair_chunks : the number of chunks of rows the pair pass is split into, 1 ... 64 (at most that many
        threads share it); default :func:`~primer.dem.neighbours.pair_chunks` of N (2, then one per
        4,096 particles). The order of the force sums follows the chunks, so results depend on it at
        round-off — never on the number of threads.
    velocity_estimate : "predicted" (v(t) to O(dt^2), default) or "half_step" (LAMMPS/LIGGGHTS) for
        the velocity-dependent contact terms; see :mod:`primer.dem.integrate`.
    damping_quadrature : "window" (default): the normal damping force of a step is its mean over
        t +- dt/2 (:func:`~primer.dem.contact.normal_damping_mean`), which integrates the switch-on
        and -off of the Hertz damping and makes the restitution error second order in dt;
        "point": the damping sampled at t, as LAMMPS/LIGGGHTS do (first order at contact start/end).
    tangential_quadrature : "midpoint" (default): the tangential history advances over a step by the
        displacement of the contact points, v_t(t - dt/2) times the part of the step in contact (the
        midpoint rule that advances the positions), and the tangential dashpot follows
        ``damping_quadrature``: oblique impacts converge at second order in dt, stick and slip;
        "endpoint": by v_t dt with the velocity of the force, the dashpot sampled at t, as LAMMPS and
        LIGGGHTS do (with the default predicted velocity this history is half a step ahead of the
        positions: first order). See :func:`~primer.dem.contact.contact_force`.
    tangential : the tangential sub-model by its registered name, instead of ``tangential_quadrature``:
        "history" (= "midpoint"), "history_endpoint" (= "endpoint") or "history_force", the
        incremental spring whose history is the elastic force (advanced by the midpoint rule, no
        division by k_t at first touch; converges at second order through stick, slip and the
        transition: :func:`~primer.dem.submodels.tangential.tangential_force_history`).
    wall_friction : the Coulomb coefficient of particle–wall contacts [-], >= 0 (default None: the
        material's ``friction``, walls and particles of one material). Every other coefficient of the wall
        law is the material's (LIGGGHTS's ``coefficientFriction`` entry of the particle–wall type pair).

    Notes
    -----
    In a rotationally periodic sector (:func:`~primer.dem.walls.rheometer_sector`) the particles are
    folded into the wedge at every list rebuild (so between :meth:`step` calls a particle's position,
    velocity, spin, external force and histories may come back rotated by a multiple of 2 pi / k: the
    fluid coupling reads them afresh after each call). Outputs are those of the wedge: the torques
    about the axis and the axial wall forces, the kinetic energy and the particle count times
    ``domain.replicas`` (k) are the full disk's; :meth:`stress` is already the full disk's. Gravity
    must be along z.
    """

    def __init__(self, material: Material, state: State, domain: Domain, dt: float,
                 skin: float | None = None, gravity=(0.0, 0.0, 0.0), normal_model: str = "hertz",
                 char_speed: float = 1.0, rolling: bool | None = None, overlap_limit: float = 0.1,
                 failure_dir=".", velocity_estimate: str = "predicted", min_parallel_n: int = 4096,
                 damping_quadrature: str = "window", tangential_quadrature: str = "midpoint",
                 pair_chunks: int | None = None, tangential: str | None = None,
                 wall_friction: float | None = None, failure_name: str = "dem-failure"):
        self.material = material
        self.state = state
        self.domain = domain
        rmax = float(state.radius.max()) if state.n else 0.0
        rmin = float(state.radius.min()) if state.n else 1.0
        if domain.top_wall and 2 * rmax >= domain.gap:
            raise ValueError(f"radius={rmax!r} m is larger than the gap allows: allowed range "
                             f"(0, {domain.gap / 2:.4g}) m")
        if domain.rim_radius > 0 and 2 * rmax >= domain.rim_radius:
            raise ValueError(f"radius={rmax!r} m is outside the allowed range (0, {domain.rim_radius / 2:.4g}) m")
        self.dt_over_rayleigh = check_time_step(dt, material, rmin, char_speed)
        self.dt = float(dt)
        self.skin = 0.3 * rmax if skin is None else float(skin)
        if not self.skin > 0:
            raise ValueError(f"skin={skin!r} is outside the allowed range (0, inf) m")
        self.gravity = np.asarray(gravity, float).reshape(3)
        if velocity_estimate not in ("predicted", "half_step"):
            raise ValueError(f"velocity_estimate={velocity_estimate!r} is outside the allowed range "
                             "{'predicted', 'half_step'}")
        self.predict = int(velocity_estimate == "predicted")
        if damping_quadrature not in ("window", "point"):
            raise ValueError(f"damping_quadrature={damping_quadrature!r} is outside the allowed range "
                             "{'window', 'point'}")
        self.average = int(damping_quadrature == "window")
        if tangential_quadrature not in TANGENTIAL_QUADRATURES:
            raise ValueError(f"tangential_quadrature={tangential_quadrature!r} is outside the allowed range "
                             f"{set(TANGENTIAL_QUADRATURES)}")
        self.min_parallel_n = int(min_parallel_n)
        if pair_chunks is None:
            pair_chunks = default_pair_chunks(state.n)
        if isinstance(pair_chunks, bool) or not isinstance(pair_chunks, (int, np.integer)) or not 1 <= pair_chunks <= 64:
            raise ValueError(f"pair_chunks={pair_chunks!r} is outside the allowed range: an integer in [1, 64]")
        self.pair_chunks = int(pair_chunks)
        if normal_model not in REGISTRY["normal"]:
            raise ValueError(f"normal_model={normal_model!r} is outside the allowed range {sorted(REGISTRY['normal'])}")
        if rolling is True or rolling is False:
            rolling = "cdt" if rolling else "none"
        if tangential is not None and tangential not in REGISTRY["tangential"]:
            raise ValueError(f"tangential={tangential!r} is outside the allowed range {sorted(REGISTRY['tangential'])}")
        self.model = compose(material, normal=normal_model,
                             tangential=TANGENTIAL_QUADRATURES[tangential_quadrature] if tangential is None else tangential,
                             rolling=rolling, char_speed=char_speed)
        """The composed contact model (:class:`~primer.dem.submodels.ContactModel`) every kernel receives."""
        if wall_friction is not None and (isinstance(wall_friction, bool) or not isinstance(wall_friction, (int, float))
                                          or not math.isfinite(wall_friction) or wall_friction < 0):
            raise ValueError(f"wall_friction={wall_friction!r} is outside the allowed range [0, inf) (or None: "
                             "the material's friction)")
        self.wall_friction = material.friction if wall_friction is None else float(wall_friction)
        self.wall_model = self.model if wall_friction is None else self.model._replace(friction=self.wall_friction)
        """The particle–wall contact law: :attr:`model` with the walls' friction coefficient."""
        self._fit_history_width(state)
        self.overlap_limit = float(overlap_limit)
        self.axis_torque = NO_AXIS_TORQUE
        self._axis_steps, self._axis_start = 0, None
        self.failure_dir = Path(failure_dir)
        self.failure_name = str(failure_name)
        self.periodic = np.array([int(domain.periodic_x), int(domain.periodic_y), 0], np.int64)
        self.nsec = int(domain.sector)
        self.rot = domain.sector_rotations()
        self.reach = 2 * rmax + self.skin
        if self.nsec and (self.gravity[0] != 0.0 or self.gravity[1] != 0.0):
            raise ValueError(f"gravity={tuple(self.gravity)!r} is outside the allowed range of a sector: "
                             "(0, 0, g_z) m/s^2 (a sideways gravity is not periodic in theta)")
        self.lo = np.asarray(domain.lo, float)
        self.hi = np.asarray(domain.hi, float)
        self.length = self.hi - self.lo
        self.ncell, self.cell = cell_grid(self.lo, self.hi, 2 * rmax + self.skin, self.periodic)
        self.wp = domain.wall_params()
        self.wflags = domain.wall_flags()
        # largest wall speed [m/s]: the top plate's translation plus its rotation at the farthest point
        reach = float(np.hypot(*np.maximum(np.abs(self.lo[:2]), np.abs(self.hi[:2]))))
        if domain.rim_radius > 0:
            reach = min(reach, float(domain.rim_radius))
        self.wall_speed = float(np.hypot(self.wp[1], self.wp[2]) + abs(self.wp[3]) * reach)
        self.last_info = np.zeros(6, np.int64)
        self.rebuilds = 0
        if state.list_built and not self._list_fits(state):
            # a list built for another domain (another sector, box or skin): its slots and image codes
            # mean nothing here; rebuild it (the contact history of the pairs it still holds is kept)
            state.list_built = False
        if not state.list_built:
            self._setup()
        else:
            self._chunk_pairs()

    # ------------------------------------------------------------------ internals
    def _list_key(self) -> dict:
        """What the neighbour list depends on: the sector, the box, its periodicity and the skin."""
        return {"sector": self.nsec, "lo": self.lo.tolist(), "hi": self.hi.tolist(),
                "periodic": self.periodic.tolist(), "skin": self.skin}

    def _list_fits(self, state: State) -> bool:
        """Whether the state's list was built for this domain: by the key stored when it was built, or,
        for a state saved before keys were kept, by whether its slots carry sector image codes."""
        key = state.meta.get("list_for")
        if key is not None:
            return key == self._list_key()
        return (state.nb_m.size > 0) == bool(self.nsec) or state.nb_j.size == 0

    def sort_spatially(self) -> None:
        """Reorder particles by cell (memory locality); only before the first step."""
        order = spatial_order(self.state.pos, self.lo, self.cell, self.ncell, self.periodic)
        self.state.list_built = False
        self.state.permute(order)
        self._setup()

    def _fit_history_width(self, state: State) -> None:
        """Give the state's contact histories the model's width (3 tangential floats, plus the rolling
        model's): columns the model does not have are dropped, new ones start at zero."""
        h = self.model.history
        for name in ("pair_hist", "wall_hist"):
            a = getattr(state, name)
            if a.shape[-1] != h:
                b = np.zeros(a.shape[:-1] + (h,))
                k = min(h, a.shape[-1])
                b[..., :k] = a[..., :k]
                setattr(state, name, b)

    @property
    def contact_model(self) -> dict:
        """kind -> name of the composed contact model's sub-models."""
        return describe(self.model)

    def _particles(self) -> Particles:
        s = self.state
        return Particles(s.pos, s.vel, s.omg, s.force, s.torque, s.radius, s.mass, self._inv_mass, self._inv_inertia)

    def _pairs(self) -> PairList:
        s = self.state
        return PairList(s.nb_start, s.pair_i, s.nb_j, s.nb_m, s.pair_flag, s.pair_hist, s.pair_ft, *self._chunks)

    def _chunk_pairs(self) -> None:
        """The pair pass's chunks of the state's list and their (zero) accumulator
        (:func:`~primer.dem.neighbours.chunk_windows`; not saved, recomputed from the list)."""
        s = self.state
        lo, offset, mask = chunk_windows(s.nb_start, s.nb_j, self.pair_chunks)
        self._chunks = (lo, offset, mask, np.zeros((int(offset[-1]), 6)))

    def _walls(self) -> Walls:
        s = self.state
        return Walls(s.wall_flag, s.wall_hist, s.wall_force, self.wp, self.wflags, self.wall_model)

    def _box(self) -> Box:
        return Box(self.lo, self.hi, self.length, self.periodic, self.cell, self.ncell, self.nsec, self.rot,
                   float(self.reach), float(self.skin))

    def _external(self, has_force: int) -> External:
        s = self.state
        return External(s.ext_force, s.ext_torque, int(has_force), self.gravity, self._has_gravity())

    def _setup(self) -> None:
        """Build the list and compute the forces at t without advancing (dt = 0: no history update)."""
        s = self.state
        if self.nsec:
            status, bad, *lists, _fold = rebuild_sector(
                s.pos, s.vel, s.omg, s.force, s.torque, s.ext_force, s.ext_torque, s.wall_hist, s.wall_force,
                s.radius, self.skin, self.lo, self.hi, self.cell, self.ncell, self.periodic, s.nb_start, s.nb_j,
                s.nb_m, s.pair_flag, s.pair_hist, self.rot, self.reach)
            s.nb_start, s.nb_j, s.nb_m, s.pair_i, s.pair_flag, s.pair_hist = lists
        else:
            status, bad, *lists = rebuild(s.pos, s.vel, s.radius, self.skin, self.lo, self.hi, self.cell,
                                          self.ncell, self.periodic, self.length, s.nb_start,
                                          s.nb_j, s.pair_flag, s.pair_hist)
            s.nb_start, s.nb_j, s.pair_i, s.pair_flag, s.pair_hist = lists
            s.nb_m = np.zeros(0, np.int8)       # no image codes outside a sector (a list from one is gone)
        if status != STATUS_OK:
            raise ValueError(f"initial state: {STATUS_NAMES[status]} (particle id {s.ids[bad]})")
        s.list_travel = 0.0
        p = s.nb_j.shape[0]
        s.pair_ft = np.zeros((p, 6))
        self._chunk_pairs()
        self._inv_mass = 1.0 / s.mass
        self._inv_inertia = 1.0 / s.inertia
        # forces at t from v(t) (no prediction, no history increment); the damping window as in a step
        vmax = float(np.sqrt((s.vel**2).sum(1).max())) if s.n else 0.0
        hw, margin = damping_window(self.dt, vmax, self.wall_speed, self.average)
        box = self._box()
        pair_forces(self._particles(), self._pairs(), self.model, 0.0, 0.0, hw, margin, box,
                    self.overlap_limit)
        gather_and_integrate(self._particles(), self._external(self._has_ext()), self._pairs(), self._walls(), self.wall_model,
                             0.0, 0.0, hw, margin, False, box, self.overlap_limit, NO_AXIS_TORQUE)
        s.list_built = True
        s.meta["list_for"] = self._list_key()

    def keep_axis_torques(self, on: bool = True) -> None:
        """Keep each particle's torque about the z axis from its pair contacts and the bottom, top and rim walls
        (:meth:`axis_torques`), summed over the steps (each step's end value) in ``axis_torque`` (N, 4) [N m]
        by the kernel (:func:`~primer.dem.integrate.gather_and_integrate`), for averages over a span of steps
        (:meth:`begin_axis_average`, :meth:`mean_axis_torques`). Off (the default) nothing is kept; the motion
        is the same either way. Turning it on begins an average."""
        if on:
            self.axis_torque = np.zeros((self.state.n, 4))
            self.begin_axis_average()
        else:
            self.axis_torque = NO_AXIS_TORQUE

    def begin_axis_average(self) -> None:
        """Begin a new average of the axis torques at the present state (:meth:`mean_axis_torques`)."""
        if self.axis_torque.shape != (self.state.n, 4):
            raise RuntimeError("the DEM keeps no axis torques: call keep_axis_torques() first")
        self.axis_torque[:] = 0.0
        self._axis_steps = 0
        self._axis_start = self.axis_torques()

    def axis_torques(self) -> np.ndarray:
        """(N, 4) [N m]: each particle's torque about the z axis, (x × F)_z + T_z, at the end of the last step,
        from its pair contacts and the bottom, top and rim walls (columns :data:`AXIS_PAIRS` ...
        :data:`AXIS_RIM`), read from the state: the pairs' as the total less the walls and the external force
        and torque (gravity has no torque about the axis)."""
        s = self.state
        walls = np.empty((s.n, 3))
        for w in (WALL_BOTTOM, WALL_TOP):
            walls[:, w] = s.pos[:, 0] * s.wall_force[:, w, 1] - s.pos[:, 1] * s.wall_force[:, w, 0]
        # the rim's at the particle's outer point (x (1 + r/ρ)): its spin torque is r e_ρ × F, as the kernel's
        rho = np.maximum(np.hypot(s.pos[:, 0], s.pos[:, 1]), 1e-300)
        orbital = s.pos[:, 0] * s.wall_force[:, WALL_RIM, 1] - s.pos[:, 1] * s.wall_force[:, WALL_RIM, 0]
        walls[:, WALL_RIM] = (1.0 + s.radius / rho) * orbital
        f, t = s.force - s.ext_force, s.torque - s.ext_torque
        total = s.pos[:, 0] * f[:, 1] - s.pos[:, 1] * f[:, 0] + t[:, 2]
        return np.column_stack([total - walls.sum(axis=1), walls])

    def mean_axis_torques(self) -> np.ndarray:
        """(N, 4) [N m]: the axis torques (:meth:`axis_torques`) averaged over the steps since
        :meth:`begin_axis_average` as velocity Verlet applies them — the trapezoid: the kept sum of the steps'
        end values, less half the last one's, plus half the first state's — over the number of steps."""
        if self.axis_torque.shape != (self.state.n, 4):
            raise RuntimeError("the DEM keeps no axis torques: call keep_axis_torques() first")
        if not self._axis_steps:
            raise RuntimeError("no step since begin_axis_average(): there is nothing to average")
        return (self.axis_torque - 0.5 * self.axis_torques() + 0.5 * self._axis_start) / self._axis_steps

    def _has_ext(self) -> int:
        s = self.state
        return int(bool(s.ext_force.any() or s.ext_torque.any()))

    def _has_gravity(self) -> int:
        return int(bool(self.gravity.any()))

    # ------------------------------------------------------------------ stepping
    def step(self, nsteps: int = 1, external_force=None, external_torque=None, step_forces=None) -> np.ndarray:
        """Advance ``nsteps`` steps. ``external_force`` (N, 3) [N] / ``external_torque`` (N, 3) [N m]
        are added to every particle on every step (kept until replaced; ``None`` keeps the current
        ones). ``step_forces`` (:class:`~primer.dem.step_forces.StepForces`) instead re-evaluates the
        external force at the start of every step (a drag against a held fluid velocity, squeeze
        lubrication); the state's external force is then the last step's. Returns
        ``[status, steps, particle, contacts, wall contacts, rebuilds]``."""
        s = self.state
        if nsteps < 1:
            return self.last_info
        if step_forces is None:
            step_forces = _NO_STEP_FORCES
        elif external_force is not None:
            raise ValueError("external_force and step_forces are exclusive: put the held part in step_forces.base")
        elif step_forces.base.shape[0] != s.n:
            raise ValueError(f"step_forces.base has {step_forces.base.shape[0]} rows: it must have one per "
                             f"particle ({s.n})")
        elif step_forces.lubrication.size and not step_forces.lubrication[2] < self.skin:
            raise ValueError(f"h_max = {float(step_forces.lubrication[2])!r} m is not allowed with skin = {self.skin!r} m: the "
                             "lubrication cut-off must lie below the neighbour list's skin, (0, skin) m")
        if not hasattr(self, "_inv_mass"):
            self._inv_mass = 1.0 / s.mass
            self._inv_inertia = 1.0 / s.inertia
        # the stored total force of time t is updated too, so the first half kick already uses the
        # new external force (exact for forces evaluated at t, as a fluid coupling provides them)
        if external_force is not None:
            new = np.asarray(external_force, float).reshape(s.n, 3)
            s.force += new - s.ext_force
            s.ext_force[:] = new
        if external_torque is not None:
            new = np.asarray(external_torque, float).reshape(s.n, 3)
            s.torque += new - s.ext_torque
            s.ext_torque[:] = new
        with numba_threads(1 if s.n < self.min_parallel_n else None):
            info, travel, pairs = run_steps(
                int(nsteps), self._particles(), self._pairs(), self._walls(), self._box(), self.model,
                self._external(int(step_forces.active) or self._has_ext()), s.list_travel, self.dt,
                self.predict, self.average, self.wall_speed, self.overlap_limit, step_forces, self.axis_torque)
        s.nb_start, s.pair_i, s.nb_j, s.nb_m, s.pair_flag, s.pair_hist, s.pair_ft, *chunks = pairs
        self._chunks = tuple(chunks)
        s.list_travel = float(travel)
        if self.axis_torque.shape[0]:
            self._axis_steps += int(info[1])
        s.step += int(info[1])
        s.time = s.step * self.dt
        self.rebuilds += int(info[5])
        self.last_info = info
        if info[0] != STATUS_OK:
            self._fail(info)
        return info

    def _fail(self, info) -> None:
        s = self.state
        status = int(info[0])
        particle = int(info[2])
        if status == STATUS_OVERLAP:
            particle = self._worst_overlap_particle()
        ck = self.failure_dir / f"{self.failure_name}-step{s.step}.npz"
        s.save(ck)
        pid = int(s.ids[particle]) if 0 <= particle < s.n else -1
        raise SimulationError(s.step, pid, STATUS_NAMES[status], ck)

    def run(self, nsteps: int, trackers=(), interval: int = 1000, progress: bool | None = None) -> None:
        """Advance ``nsteps`` steps in calls of ``interval`` steps, telling the ``trackers`` (the protocol of
        :mod:`primer.trackers`: :class:`~primer.trackers.Tracker` objects or plain callables ``f(t, sim)``).

        Each tracker is told ``initialize(t, sim)`` before the first step, ``handle(t, sim)`` after every
        ``interval`` steps counted from the start of this call, and ``finalize(t, sim)`` at the end — also
        when the run stops with an error; ``t`` is ``sim.state.time`` [s]. A last call shorter than
        ``interval`` is not handled (only finalized). :class:`~primer.trackers.Every` ``(k, tracker)`` tells
        a tracker every k-th time, i.e. every k x ``interval`` steps. ``progress``: a progress bar over
        simulated time (default: for runs of >= 20,000 steps, when stderr is a terminal)."""
        if isinstance(interval, (bool, np.bool_)) or not isinstance(interval, (int, np.integer)) or interval < 1:
            raise ValueError(f"interval = {interval!r} is not allowed: it must be an integer >= 1 (steps)")
        nsteps, interval = int(nsteps), int(interval)
        told = TrackerCollection(trackers)
        if progress or (progress is None and nsteps >= 20_000):    # asked for, or a long run on a terminal
            told.trackers.append(ProgressBar(self.state.time + nsteps * self.dt, "DEM",
                                             disable=None if progress is None else False))
        told.initialize(self.state.time, self)
        try:
            done = 0
            while done < nsteps:
                n = min(interval, nsteps - done)
                self.step(n)
                done += n
                if n == interval:
                    told.handle(self.state.time, self)
        finally:
            told.finalize(self.state.time, self)

    # ------------------------------------------------------------------ outputs
    def pair_overlaps(self):
        """(first, second, overlap [m], branch x_i - x_j [m], mask of the slots) of the pairs that carry
        a force: those in contact (overlap > 0) and those inside the damping window (overlap <= 0). In
        a sector x_j is the partner's image (rotated by its slot's m alpha), so the branch is in the
        frame of the first member, as the slot's force."""
        s = self.state
        on = s.pair_flag.astype(bool)
        first = s.pair_i[on]
        second = s.nb_j[on]
        d = s.pos[first] - s.pos[second]
        if self.nsec:
            m = s.nb_m[on].astype(np.int64)
            c, sn = self.rot[m, 0], self.rot[m, 1]
            xs, ys = s.pos[second, 0], s.pos[second, 1]
            d[:, 0] = s.pos[first, 0] - (c * xs - sn * ys)
            d[:, 1] = s.pos[first, 1] - (sn * xs + c * ys)
        for k in range(2):
            if self.periodic[k]:
                d[:, k] -= self.length[k] * np.rint(d[:, k] / self.length[k])
        ov = s.radius[first] + s.radius[second] - np.linalg.norm(d, axis=1)
        return first, second, ov, d, on

    def contact_points(self, wall: int) -> np.ndarray:
        """Contact points [m] of every particle with ``wall`` (0 bottom, 1 top, 2 rim)."""
        p = self.state.pos.copy()
        if wall == WALL_BOTTOM:
            p[:, 2] = 0.0
        elif wall == WALL_TOP:
            p[:, 2] = self.domain.gap
        else:
            rho = np.hypot(p[:, 0], p[:, 1])
            rho[rho == 0] = 1.0
            p[:, 0] *= self.domain.rim_radius / rho
            p[:, 1] *= self.domain.rim_radius / rho
        return p

    def stress(self, include_walls: bool = True) -> np.ndarray:
        """Volume-averaged particle stress tensor [Pa] (tension positive), contact + kinetic:

        sigma_ab = -(1/V) [ sum_pairs f_a r_b + sum_walls f_a (x_i - x_c)_b + sum_i m v'_a v'_b ],
        with f the contact force on i, r = x_i - x_j, v' = v - <v> (mass-weighted mean) and V the
        domain volume. With the wall terms the time-averaged sigma_xz equals the shear traction on the
        top wall (a momentum balance used in lesson 6).

        Sector: the full disk's stress, the mean of R sigma R^T over the k rotations R of the wedge
        (with <v> of the full disk, which is along z), sigma from the wedge's sums and volume."""
        s = self.state
        first, second, ov, d, on = self.pair_overlaps()
        sig = np.einsum("pa,pb->ab", s.pair_force[on], d)
        if include_walls:
            for w in range(3):
                if self.wflags[w]:
                    m = s.wall_flag[:, w].astype(bool)
                    br = s.pos[m] - self.contact_points(w)[m]
                    sig += np.einsum("pa,pb->ab", s.wall_force[m, w], br)
        vmean = (s.mass[:, None] * s.vel).sum(0) / s.mass.sum()
        if self.nsec:
            vmean[:2] = 0.0
        dv = s.vel - vmean
        sig += np.einsum("p,pa,pb->ab", s.mass, dv, dv)
        if self.nsec:
            rots = np.zeros((self.nsec, 3, 3))
            rots[:, 0, 0] = rots[:, 1, 1] = self.rot[:, 0]
            rots[:, 1, 0] = self.rot[:, 1]
            rots[:, 0, 1] = -self.rot[:, 1]
            rots[:, 2, 2] = 1.0
            sig = np.einsum("mab,bc,mdc->ad", rots, sig, rots) / self.nsec
        return -sig / self.domain.volume

    def kinetic_energy(self) -> float:
        """Translational + rotational kinetic energy [J]."""
        s = self.state
        return float(0.5 * (s.mass * (s.vel**2).sum(1)).sum() + 0.5 * (s.inertia * (s.omg**2).sum(1)).sum())

    def wall_forces(self) -> np.ndarray:
        """(3, 3) contact force on the bottom, top and rim walls [N] (reaction of the particles)."""
        return -self.state.wall_force.sum(axis=0)

    def wall_torques(self) -> np.ndarray:
        """(3, 3) torque on the bottom, top and rim walls about the origin [N m]; [:, 2] is the
        torque about the rheometer axis."""
        s = self.state
        out = np.zeros((3, 3))
        for w in range(3):
            if self.wflags[w]:
                out[w] = np.cross(self.contact_points(w), -s.wall_force[:, w]).sum(0)
        return out

    def max_overlap_ratio(self) -> float:
        """Largest overlap of the current step [-]: pairs over r_i + r_j, walls over the diameter."""
        s = self.state
        first, second, ov, d, on = self.pair_overlaps()
        ratio = max(0.0, float((ov / (s.radius[first] + s.radius[second])).max())) if ov.size else 0.0
        for w in range(3):
            if self.wflags[w]:
                m = s.wall_flag[:, w] == 1
                if m.any():
                    if w == WALL_BOTTOM:
                        wov = s.radius[m] - s.pos[m, 2]
                    elif w == WALL_TOP:
                        wov = s.radius[m] - (self.domain.gap - s.pos[m, 2])
                    else:
                        wov = s.radius[m] - (self.domain.rim_radius - np.hypot(s.pos[m, 0], s.pos[m, 1]))
                    ratio = max(ratio, float((wov / (2 * s.radius[m])).max()))
        return ratio

    def outputs(self) -> dict:
        """Instantaneous diagnostics of the current step (SI units)."""
        s = self.state
        return dict(time=s.time, step=s.step, wall_force=self.wall_forces(), wall_torque=self.wall_torques(),
                    stress=self.stress(), kinetic_energy=self.kinetic_energy(),
                    n_contacts=int((s.pair_flag == 1).sum()), n_wall_contacts=int((s.wall_flag == 1).sum()),
                    max_overlap_ratio=self.max_overlap_ratio())

    def _worst_overlap_particle(self) -> int:
        first, second, ov, d, on = self.pair_overlaps()
        s = self.state
        best, who = -np.inf, -1
        if ov.size:
            k = int(np.argmax(ov / (s.radius[first] + s.radius[second])))
            best, who = ov[k] / (s.radius[first[k]] + s.radius[second[k]]), int(first[k])
        wov = np.stack([s.radius - s.pos[:, 2], s.radius - (self.domain.gap - s.pos[:, 2])], 1)
        wov = np.where(s.wall_flag[:, :2].astype(bool), wov, -np.inf).max(1) / (2 * s.radius)
        if wov.size and wov.max() > best:
            who = int(np.argmax(wov))
        return who

    def save(self, path) -> Path:
        """Checkpoint (see :meth:`State.save`)."""
        return self.state.save(path)

    def write_vtk(self, path) -> Path:
        return write_vtk(self.state, path)


class Recorder(Tracker):
    """Tracker storing :meth:`Simulation.outputs` (or the selected ``keys``, with ``time`` and ``step``)
    each time it is handled."""

    def __init__(self, keys: Iterable[str] | None = None):
        self.keys = None if keys is None else list(keys)
        self.records: list[dict] = []

    def handle(self, t, sim: Simulation) -> None:
        out = sim.outputs()
        if self.keys is not None:
            out = {k: out[k] for k in ["time", "step", *self.keys]}
        self.records.append(out)

    def series(self, key: str) -> np.ndarray:
        """The recorded values of ``key`` as an array (first axis: the records)."""
        return np.array([r[key] for r in self.records])
