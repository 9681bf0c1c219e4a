"""The coupled CFD-DEM rheometer: particles (primer.dem) in the volume-averaged fluid (.fluid).

One coupling step (CFDEM's order): particle positions → kernel weights and void fraction on the
fluid mesh → drag coefficients βᵢ → implicit fluid step (backward Euler, drag implicit in u) →
fluid-particle forces (drag, pressure gradient −V∇p, viscous −V∇·τ, buoyancy) → ``coupling_interval``
DEM steps with those forces held (``force_update="held"``, CFDEM's way, default) or with the drag
re-evaluated every DEM step against the held fluid field (``"every_step"``) → trackers.

The fluid pressure carries no hydrostatic part (gravity is not in the fluid equations), so the
hydrostatic buoyancy −ρ_f V g is added to the particles explicitly; a neutrally buoyant particle feels
no net gravity.
"""
from __future__ import annotations

import csv
import json
import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numba
import numpy as np

from ..fem.navier_stokes import ns_discretisation
from ..fem.newton import newton
from ..geometry import ParallelPlate
from ..rheology import Newtonian, PowerLaw
from .._threads import numba_threads
from ..convergence import batch_means
from ..dem.simulation import AXIS_TOP
from ..dem.step_forces import StepForces
from ..trackers import ProgressBar, SteadyState, Tracker, TrackerCollection
from . import drag as drag_laws
from . import forces as fp
from .case import FORCE_UPDATES, SuspensionCase
from .fluid import VolumeAveragedFluid
from .kernel import build_kernel, cylindrical, to_cartesian, to_local

__all__ = ["SuspensionCase", "CouplingRecord", "CoupledRheometer", "HeldDragError", "run_to_steady_state",
           "case_file", "FORCE_UPDATES"]


class HeldDragError(RuntimeError):
    """A coupled run stopped because a drag held over the coupling interval amplified a particle's slip instead
    of relaxing it (β Δt/m above :data:`~primer.coupling.forces.HELD_DRAG_LIMIT` until the slip had grown past
    :data:`~primer.coupling.forces.SLIP_GROWTH_LIMIT`); the message names the particle, its void fraction and
    the remedies."""


CHORD_CONTRACTION = 0.05
"""A reused fluid Jacobian is refactorised when a chord update is not below this fraction of the last."""


@dataclass
class CouplingRecord:
    """What one coupling step of :class:`CoupledRheometer` records (SI units; times in s of wall clock)."""

    time: float
    fluid_torque: float           # Eq 7 on the top plate [N m]
    contact_torque: float         # particle–top-plate contacts, torque the motor supplies [N m], averaged over
    # the coupling step's DEM steps as velocity Verlet applies it (a value at the step's end alone samples one
    # phase of the particles' answer to the held force's jumps)
    total_torque: float
    min_void_fraction: float
    clipped_vertices: int
    momentum_imbalance: float     # |Σ fluid loss - Σ particle gain| / Σ|F| of this coupling step
    max_overlap: float            # / diameter
    fluid_seconds: float
    dem_seconds: float
    coupling_seconds: float
    # the torque the motor supplies [N m]: the reaction of the discrete fluid equations at the top plate's
    # u_θ degrees of freedom (the fluid carries ε τ, and the implicit drag of particles next to the plate
    # acts on those degrees of freedom; consistent with the power budget) plus the contacts; NaN in
    # records written before it was kept
    motor_fluid_torque: float = math.nan
    motor_torque: float = math.nan
    # the torque the motor supplies against the lubrication between the particles and the top plate [N m]
    # (lubrication_model = "full"; in total_torque and motor_torque)
    lubrication_torque: float = 0.0
    # <r²>/R² of the particle centres after the step [-] (1/2 for particles spread evenly over the disk; it
    # falls when they migrate toward the axis); NaN without particles and in records written before it was kept
    radial_moment: float = math.nan


GEOMETRY_FIELDS = ("phi", "plate_radius", "gap", "particle_radius", "particle_density", "mesh", "sector", "seed")
"""The :class:`SuspensionCase` fields a continued run (:meth:`CoupledRheometer.restart`) cannot change: the
fluid's mesh and state, the wedge and the particles (number, size, mass) are those of the checkpoint."""


class CoupledRheometer:
    """A coupled run of a :class:`SuspensionCase`. ``run()`` advances to t_end; ``step()`` one coupling step.

    With ``case.sector = k > 1`` the particles fill a wedge of angle 2π/k, periodic in θ
    (:func:`primer.dem.rheometer_sector`); each stands for k particles in the fluid's ring average
    (void fraction, drag operator) and in the contact torque on the plate."""

    def __init__(self, case: SuspensionCase, packing=None, state=None, failure_dir=".", failure_name="dem-failure"):
        """packing: a :class:`primer.dem.Packing` (default: a seeded one at ``case.phi``); state: a DEM
        :class:`primer.dem.State` to continue from instead (used by :meth:`restart`); a DEM run that stops
        (:class:`primer.dem.SimulationError`) leaves its checkpoint ``failure_dir/failure_name-step{N}.npz``
        (:meth:`failures_to` moves it)."""
        from .. import dem

        self.case = c = case
        self.plate = ParallelPlate(c.plate_radius, c.gap)
        self.omega = self.plate.angular_velocity(c.shear_rate)
        self.law = Newtonian(c.viscosity) if c.flow_index == 1.0 else PowerLaw(c.viscosity, c.flow_index)
        self.material = dem.Material(youngs_modulus=c.youngs_modulus, poisson_ratio=c.poisson_ratio,
                                     restitution=c.restitution, friction=c.friction, density=c.particle_density)
        self.multiplicity = k = int(c.sector)
        fresh = state is None
        if fresh:
            if packing is None and c.phi > 0:
                packing = (dem.pack_gap(c.phi, c.plate_radius, c.gap, c.particle_radius, seed=c.seed) if k == 1 else
                           dem.pack_gap(c.phi, c.plate_radius, c.gap, c.particle_radius, seed=c.seed, sector=k))
            pos = packing.pos if packing is not None else np.zeros((0, 3))
            state = dem.State.from_positions(pos, c.particle_radius, c.particle_density)
            if state.n:
                # start the particles with the local fluid velocity of Eq 6 (no start-up transient)
                r, th, z = cylindrical(state.pos)
                vt = r * self.omega * z / c.gap
                state.vel[:, 0] = -np.sin(th) * vt
                state.vel[:, 1] = np.cos(th) * vt
        self.state = state
        self.n = state.n
        domain = (dem.rheometer_gap(c.plate_radius, c.gap, self.omega) if k == 1 else
                  dem.rheometer_sector(c.plate_radius, c.gap, self.omega, k))
        # dem_threads > 1 is the user's choice: the DEM runs on that many threads whatever its size (the
        # DEM's own default keeps systems below 4,096 particles on one thread; a sector's 1-3 thousand
        # particles gain from two)
        # the Verlet list must hold every pair that can come within the lubrication cut-off before the next
        # rebuild, not only those that can touch: the skin is widened by the cut-off (and the DEM rebuilds
        # before an unlisted pair can come closer than it)
        skin = 0.3 * c.particle_radius + (c.lubrication_cutoff * c.particle_radius if c.lubrication else 0.0)
        self.sim = None if not self.n else dem.Simulation(self.material, state, domain, c.dem_time_step, skin=skin,
                                                          gravity=(0.0, 0.0, -c.gravity),
                                                          wall_friction=c.wall_friction, tangential=c.tangential,
                                                          failure_dir=failure_dir,
                                                          failure_name=failure_name,
                                                          **({"min_parallel_n": 0} if c.dem_threads > 1 else {}))
        self._step_forces = None     # the StepForces of the last coupling step (its wall_load: lubrication)
        if self.n:
            self.sim.keep_axis_torques(True)     # the record's contact torque: its average over the DEM steps
        if fresh and self.n:
            # particles in cell order: neighbours close in memory
            self.sim.sort_spatially()
        self.volume = 4.0 / 3.0 * math.pi * self.state.radius**3
        self.d = ns_discretisation(self.plate, c.mesh)
        self.fluid = VolumeAveragedFluid(self.d, self.law, c.fluid_density)
        self.fluid.dt = c.cfd_dt
        self.fluid.viscous_stress = c.viscous_stress
        self.fluid.momentum_set = c.momentum_set
        iu, ip = self.d.basis.split_indices()
        self._pressure_vertex_dofs = ip[self.d.pbasis.nodal_dofs[0]]
        self.x = self.d.torsional_guess(self.omega)
        self.drag_law = drag_laws.drag_law(c.drag)
        self._viscous_operator = fp.viscous_operator(self.d, self.law)   # None for a power law
        self.time = 0.0
        self.records: list[CouplingRecord] = []
        self.eps_prev = None
        self.slip_growth = np.ones(self.n)   # what a held drag has amplified each slip by (see _check_held_drag)
        self.forces = np.zeros((self.n, 3))
        self._lu = None     # LU factors of the fluid Jacobian, reused across coupling steps while they serve
        # the fluid-particle exchange of the last coupling step, at its start (local components at the
        # angles ``theta``; forces [N], velocities [m/s], positions [m]); read by .budgets
        self.exchange = None

    def failures_to(self, folder, name: str) -> None:
        """Where the checkpoint of a DEM run that stops is written from now on:
        ``folder/name-step{N}.npz``."""
        if self.sim is not None:
            self.sim.failure_dir, self.sim.failure_name = Path(folder), str(name)

    # -- pieces of a coupling step ---------------------------------------------------------------
    def _kernel(self):
        r, th, z = cylindrical(self.state.pos)
        c = self.case
        k = build_kernel(self.d.mesh, np.minimum(r, c.plate_radius), np.clip(z, 0, c.gap), method=c.void_fraction,
                         width=c.kernel_width or 2 * c.particle_radius)
        return k, th

    def _void_fraction(self):
        """The coupling kernel at the particles' present positions, their angles θ, the P1 void fraction of
        the case's method (each particle counted ``multiplicity`` times) and the number of clipped vertices."""
        k, th = self._kernel()
        eps, clipped = k.void_fraction(self.volume * self.multiplicity, self.case.void_fraction_min)
        return k, th, eps, clipped

    def _fluid_at_particles(self, k, x):
        return k.interpolate(self.fluid.vertex_velocity(x))          # (N, 3) local (u_r, u_θ, u_z)

    def _pressure_and_stress_forces(self, k, x):
        """−V∇p and −V∇·τ at the particles [N], local components (see :mod:`.forces`)."""
        grad_p = k.gradient_at_particles(self.d.mesh, x[self._pressure_vertex_dofs])
        divtau = fp.vertex_stress_divergence(self.d, self.law, x, k.vertex_volume, self.fluid.vertex_dofs,
                                             self.fluid.edge_dofs, self._viscous_operator)
        return (fp.pressure_gradient_force(self.volume, grad_p)
                + fp.viscous_force(self.volume, k.interpolate(divtau), fp.VISCOUS_FORCE_SIGNS[self.case.viscous_force]))

    def _dem_substeps(self, beta, u_new, f_drag_local, th) -> None:
        """The DEM steps of one coupling step: the fluid forces held (``force_update="held"``, CFDEM's way),
        or the drag re-evaluated at every DEM step against the held fluid velocity (``"every_step"``); with
        ``lubrication`` the squeeze force is added at every step. The per-step forms run inside the DEM's
        stepping kernel (:class:`primer.dem.StepForces`: one call per coupling step, not one per DEM step)."""
        c = self.case
        if not c.lubrication and c.force_update == "held":
            self.sim.step(c.coupling_interval, external_force=self.forces)
            return
        a = c.particle_radius
        lub = (dict(viscosity=c.viscosity, h_min=c.lubrication_min_gap * a, h_max=c.lubrication_cutoff * a,
                    model=c.lubrication_model) if c.lubrication else {})
        if c.force_update == "held":
            forces = StepForces.make(self.forces, **lub)
        else:
            forces = StepForces.make(self.forces - to_cartesian(f_drag_local, th), beta, to_cartesian(u_new, th),
                                         **lub)
        self.sim.step(c.coupling_interval, step_forces=forces)
        self._step_forces = forces

    def _check_held_drag(self, beta, eps_at_particles) -> None:
        """Stop a run whose held drag amplifies a slip instead of relaxing it: each coupling step multiplies a
        particle's slip by |1 - β Δt/m|, above 1 when β Δt/m > :data:`~.forces.HELD_DRAG_LIMIT`; the run stops
        when the product has grown past :data:`~.forces.SLIP_GROWTH_LIMIT`. The case's own check
        (``SuspensionCase.slip_relaxation_time``) uses the mean void fraction; a crowded cell (a clipped centre
        void fraction on cells smaller than a particle) shortens the relaxation far below it, and the
        alternative to stopping here is a runaway overlap some thousands of DEM steps later."""
        c = self.case
        ratio = fp.held_drag_ratio(beta, self.state.mass, c.cfd_dt)
        self.slip_growth = fp.held_drag_growth(self.slip_growth, ratio)
        i = int(np.argmax(self.slip_growth))
        if self.slip_growth[i] > fp.SLIP_GROWTH_LIMIT:
            relax = self.state.mass[i] / beta[i]
            raise HeldDragError(
                f"held drag is unstable at t = {self.time:.4g} s: it has amplified the slip of particle {i} "
                f"{self.slip_growth[i]:.3g}-fold (β Δt/m = {ratio[i]:.2f} > {fp.HELD_DRAG_LIMIT:g} now, void fraction "
                f"{eps_at_particles[i]:.3f}, drag = {c.drag!r}): its drag relaxation time m/β = {relax:.3g} s is "
                f"shorter than half the coupling interval cfd_dt = {c.cfd_dt:g} s, so the drag held over it "
                f"overshoots the slip it relaxes. Use force_update = 'every_step', or cfd_dt < "
                f"{fp.HELD_DRAG_LIMIT * relax:.2g} s")

    def step(self):
        """One coupling step; returns its :class:`CouplingRecord`."""
        c = self.case
        m = self.multiplicity
        t0 = time.perf_counter()
        if self.n:
            k, th, eps, clipped = self._void_fraction()
            self.fluid.eps = eps
            self.fluid.deps_dt = np.zeros_like(eps) if self.eps_prev is None else (eps - self.eps_prev) / c.cfd_dt
            self.eps_prev = eps
            v_local = to_local(self.state.vel, th)
            eps_at_particles = k.interpolate(eps)
            beta = fp.drag_coefficients(self.drag_law, self._fluid_at_particles(k, self.x), v_local,
                                        eps_at_particles, 2 * c.particle_radius, c.viscosity, c.fluid_density)
            if c.force_update == "held":
                self._check_held_drag(beta, eps_at_particles)
            self.fluid.drag = fp.drag_operator(k.weights, beta, v_local, self.fluid.vertex_dofs, self.d.basis.N, m)
            if c.momentum_set == "I":
                # set I: the fluid takes back the particles' -V∇p - V∇·τ, explicit in the coupling step as the
                # drag coefficients are (at the fluid and the particles of the step's start)
                self.fluid.exchange_load = fp.exchange_load(k.weights, self._pressure_and_stress_forces(k, self.x),
                                                            self.fluid.vertex_dofs, self.d.basis.N, m)
        else:
            eps, clipped, k = np.ones(self.d.mesh.p.shape[1]), 0, None
        t1 = time.perf_counter()
        self.fluid.u_old = self.x.copy()
        base = self.d.lifting(self.omega)
        x0 = base.copy()
        x0[self.d.free] = self.x[self.d.free]
        # chord steps on the LU of an earlier coupling step, refactorised when they contract poorly
        self.x, report = newton(x0, self.d.free, self.fluid.residual, self.fluid.jacobian, tol=1e-10,
                                reuse_jacobian=True, factorisation=self._lu, contraction=CHORD_CONTRACTION)
        self._lu = report.lu
        t2 = time.perf_counter()
        imbalance = 0.0
        if self.n:
            u_new = self._fluid_at_particles(k, self.x)
            f_drag_local = fp.drag_force(beta, u_new, v_local)
            # action = reaction: what the fluid lost (its drag term at the new field) vs what the particles gain
            drag = self.fluid.drag
            lost = drag.apply(self.x) - drag.load
            lost_local = np.array([lost[dofs].sum() for dofs in self.fluid.vertex_dofs]) * 2 * math.pi
            gained = m * f_drag_local.sum(axis=0)
            imbalance = float(np.abs(lost_local - gained).max() / max(m * np.abs(f_drag_local).sum(), 1e-300))
            pressure_viscous = self._pressure_and_stress_forces(k, self.x)
            local = f_drag_local + pressure_viscous
            self.forces = to_cartesian(local, th)
            if c.buoyancy:
                self.forces = self.forces + fp.buoyancy(self.volume, c.fluid_density, c.gravity)
            # what the budgets (primer.coupling.budgets) read after the step; nothing here feeds back
            self.exchange = {"beta": beta, "fluid_velocity": u_new, "particle_velocity": v_local,
                             "drag": f_drag_local, "pressure_viscous": pressure_viscous, "theta": th,
                             "position": self.state.pos.copy(), "held_force": self.forces, "kernel": k}
        t3 = time.perf_counter()
        # hold the DEM's thread count over the substeps (changing it per one-step call costs a new
        # thread team each time)
        if self.n:
            self.sim.begin_axis_average()
            with numba_threads(min(int(c.dem_threads), numba.config.NUMBA_NUM_THREADS)):
                self._dem_substeps(beta, u_new, f_drag_local, th)
        t4 = time.perf_counter()
        self.time += c.cfd_dt
        fluid_T = self.d.plate_torque(self.law, self.x, "top")
        motor_fluid_T = self.d.reaction_torque(report.residual, "top")
        # the torque the motor supplies against the particles' contacts, per copy: the particles' torque from the
        # top plate (= -(torque on the plate)), averaged over the DEM steps
        contact_T = m * float(self.sim.mean_axis_torques()[:, AXIS_TOP].sum()) if self.n else 0.0
        # and against the lubrication of the top plate (full model; its load of the last DEM step)
        lub_T = (-m * float(self._step_forces.wall_load[1, 3])
                 if self.n and c.lubrication and c.lubrication_model == "full" else 0.0)
        max_ov = self.sim.max_overlap_ratio() if self.n else 0.0
        pos = self.state.pos
        radial = float(np.mean(pos[:, 0] ** 2 + pos[:, 1] ** 2)) / c.plate_radius**2 if self.n else math.nan
        rec = CouplingRecord(self.time, fluid_T, contact_T, fluid_T + contact_T + lub_T, float(eps.min()), clipped,
                             imbalance, max_ov, t2 - t1, t4 - t3, (t1 - t0) + (t3 - t2),
                             motor_fluid_T, motor_fluid_T + contact_T + lub_T, lub_T, radial)
        self.records.append(rec)
        return rec

    def run(self, t_end=None, trackers=(), checkpoint=None, checkpoint_every=0, until=None):
        """Advance to ``t_end`` [s]. ``trackers`` (:class:`primer.trackers.Tracker` or callables
        ``f(t, self)``) are told ``initialize`` before the first step, ``handle`` after every coupling
        step and ``finalize`` at the end, also on an interrupt; ``until(self)`` returning true after a
        step (and its trackers) ends the run there. With ``checkpoint`` (a path), a checkpoint is written
        every ``checkpoint_every`` coupling steps and when the run is interrupted (Ctrl-C), before the
        KeyboardInterrupt is passed on; :meth:`restart` continues bit-identically."""
        t_end = self.case.t_end if t_end is None else t_end
        n = int(round((t_end - self.time) / self.case.cfd_dt))
        observers = TrackerCollection(trackers)
        observers.initialize(self.time, self)
        try:
            for k in range(max(n, 0)):
                self.step()
                observers.handle(self.time, self)
                if checkpoint is not None and checkpoint_every and (k + 1) % checkpoint_every == 0:
                    self.save(checkpoint)
                if until is not None and until(self):
                    break
        except KeyboardInterrupt:
            if checkpoint is not None:
                self.save(checkpoint)
            raise
        finally:
            observers.finalize(self.time, self)
        return self.records

    def save(self, path):
        """Write the whole coupled state to ``path`` (.npz): particles, fluid, time, records, case.

        The fluid Jacobian's LU factors cannot be stored, so they are dropped here in the running
        simulation too: a restart then follows exactly the same path (bit-identical continuation)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        dem_path = path.with_suffix(".dem.npz")
        if self.n:
            self.sim.save(dem_path)
        np.savez(path, x=self.x, time=self.time, eps_prev=np.array([]) if self.eps_prev is None else self.eps_prev,
                 slip_growth=self.slip_growth,
                 case=json.dumps(self.case.as_dict()), records=json.dumps([asdict(r) for r in self.records]),
                 has_dem=self.n > 0)
        self._lu = None
        return path

    @classmethod
    def restart(cls, path, **changes) -> "CoupledRheometer":
        """Continue from a checkpoint written by :meth:`save`: the fluid, the particles, their contact
        histories, the time and the records as stored. Without ``changes`` the continuation is bit-identical
        to the run that was not stopped. ``changes`` are :class:`SuspensionCase` fields to change from here
        on (e.g. ``youngs_modulus``: the same state with stiffer particles, the DEM step following the new
        case; ``t_end``; ``dem_threads``), checked as the case is built; the fields that set the geometry, the
        mesh or the particles themselves (``GEOMETRY_FIELDS``) cannot change in a continuation."""
        from .. import dem
        path = Path(path)
        fixed = sorted(set(changes) & set(GEOMETRY_FIELDS))
        if fixed:
            raise ValueError(f"{', '.join(fixed)} cannot change when a run is continued (they set the fluid's mesh "
                             f"or the particles): change only fields other than {', '.join(GEOMETRY_FIELDS)}")
        with np.load(path, allow_pickle=False) as z:
            case = SuspensionCase(**(json.loads(str(z["case"])) | changes))
            x, t, eps_prev = z["x"].copy(), float(z["time"]), z["eps_prev"].copy()
            slip_growth = z["slip_growth"].copy() if "slip_growth" in z.files else None
            records = [CouplingRecord(**r) for r in json.loads(str(z["records"]))]
            has_dem = bool(z["has_dem"])
        state = dem.State.load(path.with_suffix(".dem.npz")) if has_dem else None
        self = cls(case, state=state)
        self.x, self.time, self.records = x, t, records
        self.eps_prev = eps_prev if eps_prev.size else None
        if slip_growth is not None:
            self.slip_growth = slip_growth
        self._lu = None
        return self

    def write_fluid_vtk(self, path):
        """The fluid on the (r, z) mesh as legacy VTK: velocity (u_r, u_θ, u_z) [m/s], pressure [Pa], ε."""
        from ..io import write_mesh_vtk
        ip = self.d.basis.split_indices()[1]
        pb = self.d.pbasis
        p_vertex = self.x[ip][pb.nodal_dofs[0]]
        eps = self.eps_prev if self.eps_prev is not None else np.ones(self.d.mesh.p.shape[1])
        return write_mesh_vtk(path, self.d.mesh, {"velocity_r_theta_z": self.fluid.vertex_velocity(self.x),
                                                  "pressure": p_vertex, "void_fraction": eps})

    def torque_history(self) -> dict:
        keys = ("time", "fluid_torque", "contact_torque", "total_torque", "motor_fluid_torque", "motor_torque",
                "lubrication_torque")
        return {k: np.array([getattr(r, k) for r in self.records]) for k in keys}


class Snapshots(Tracker):
    """Tracker: particle positions (N, 3) [m] at the first step at or after each of ``times`` [s]."""

    def __init__(self, times):
        self.wanted = sorted(times)
        self.taken = {}

    def handle(self, t, sim):
        while self.wanted and t >= self.wanted[0] - 1e-12:
            self.taken[self.wanted.pop(0)] = sim.state.pos.copy() if sim.n else np.zeros((0, 3))


def case_file(case: SuspensionCase, out, kind: str, suffix: str):
    """``out/{kind}_phi{φ}_rate{γ̇}{suffix}``: where :func:`run_to_steady_state` writes a case's files."""
    return Path(out) / f"{kind}_phi{case.phi:.2f}_rate{case.shear_rate:g}{suffix}"


STEADY_DIFFUSION_TIMES = 1.0
"""Default least run length in fluid diffusion times H²ρ/η before a steady state may be declared: the
slowest viscous mode of the gap decays as exp(-π² t ν/H²), to e^-π² ≈ 5e-5 of its start in one."""
VERDICT_STANDARD_ERRORS = 2.0
"""A steady verdict holds when the case, continued to twice its time, moves by at most this many combined
standard errors."""
STEADY_STRAIN_UNITS = 20.0
"""Default least run length in rim strain units γ̇_R t: the particle microstructure (pair contacts,
layering) is renewed on the scale of a few to tens of strain units."""


CONTACT_RELAXATION_STRAIN = 500.0
"""Rim strain units within which the particle–plate contact torque of the densest default case is still
relaxing (φ = 0.30 at 100 1/s: from its peak at a few tens of strain units down to its lowest, near this strain;
``python -m verification.coupled_long_run``). A verdict made earlier, by a case whose contact torque carries
more than :data:`CONTACT_SHARE` of its total, is refused by :func:`refuse_within_relaxation`: the test of a run
to twice its time cannot see a relaxation this long (that study refutes such a verdict). Running this long is
necessary, not sufficient: the verdict must still pass the rule."""
CONTACT_SHARE = 0.01
"""The share of the total torque above which a case's contact torque must have had
:data:`CONTACT_RELAXATION_STRAIN` to relax; at φ = 0.10 the contacts carry about a tenth of a percent."""


def refuse_within_relaxation(summary: dict) -> dict:
    """A steady ``summary`` (of :func:`run_to_steady_state`) whose contact torque carries more than
    :data:`CONTACT_SHARE` of its total and that ran fewer than :data:`CONTACT_RELAXATION_STRAIN` rim strain
    units is made not steady, with the reason in ``summary["within_relaxation"]``; returns it. Lessons 8, 9 and
    11 apply it to their runs' summaries (it does not run a case on: a refused case stops where the rule
    stopped it, and is reported not steady)."""
    share = summary["contact_torque"] / summary["total_torque"] if summary.get("total_torque") else 0.0
    if summary["steady"] and share > CONTACT_SHARE and summary["strain_units"] < CONTACT_RELAXATION_STRAIN:
        summary["steady"] = False
        summary["within_relaxation"] = (f"its contacts carry {100 * share:.1f} % of the torque, still relaxing "
                                        f"within {CONTACT_RELAXATION_STRAIN:g} strain units; it ran "
                                        f"{summary['strain_units']:.0f}")
    return summary


def steady_min_time(case: SuspensionCase, diffusion_times=STEADY_DIFFUSION_TIMES,
                    strain_units=STEADY_STRAIN_UNITS) -> float:
    """The least simulated time [s] before a steady state is tested: max(n_D H²ρ/η, n_γ / γ̇_R)."""
    return max(diffusion_times * case.diffusion_time, strain_units / case.shear_rate)


def run_to_steady_state(case: SuspensionCase, out=None, snapshot_times=(), *, diffusion_times=STEADY_DIFFUSION_TIMES,
                        strain_units=STEADY_STRAIN_UNITS, rtol: float = 5e-3, verify: bool = False, sim=None,
                        stop_when_steady: bool = True, failure_dir=None, failure_name=None, trackers=()):
    """Run one case until its total torque is steady by :class:`~primer.trackers.SteadyState`, or to
    ``case.t_end``; returns ``(summary, snapshots, sim)``.

    The steady state is tested only after :func:`steady_min_time` (``diffusion_times`` × H²ρ/η and
    ``strain_units`` / γ̇_R) and when every snapshot is taken; the window is then the second half of
    the run, its mean agrees with the quarter before it within one standard error and its standard
    error is ≤ ``rtol`` × the mean. ``summary`` holds the window's mean torques [N m] with their batch-means standard errors,
    ``steady`` (False: the values are *not* steady results), the time run [s] in strain units and
    diffusion times, the largest overlap / diameter, momentum imbalance, smallest void fraction, the
    particles' <r²>/R² (after the first step, over the window, and its trend there per rim strain unit:
    a torque can look steady while the particles migrate) and the wall-clock split [s]; ``snapshots``
    maps each of ``snapshot_times`` [s] to the particle positions.

    ``verify``: after a steady verdict, continue to twice the time and report in ``summary["verdict"]``
    how far the mean of the new second half moved, in combined standard errors (the claim "steady"
    tested), and whether it ``held``: moved by at most :data:`VERDICT_STANDARD_ERRORS`, or by less than
    the drift that :class:`~primer.trackers.SteadyState` counts as none. A verdict that did not hold is
    refused and the search goes on from there (the rule again, on the second half of the longer run),
    until a verdict holds or ``case.t_end`` is reached; ``summary["refused_verdicts"]`` lists the refused
    ones. If none held, ``summary["steady"]`` is False (``"declared_steady"`` says whether any verdict
    was declared): the values are then not results. With ``out`` (a folder) the torque history is written to
    ``torque_phi{φ}_rate{γ̇}.csv`` and an interrupted run (Ctrl-C) leaves
    ``checkpoint_phi{φ}_rate{γ̇}.npz`` there for :meth:`CoupledRheometer.restart` (:func:`case_file`).
    ``sim``: continue this :class:`CoupledRheometer` instead of starting a new one (the rule then reads its
    records since the start, e.g. of a run restarted from its checkpoint). ``stop_when_steady``
    False: run to ``case.t_end`` whatever the verdict and test the rule once, on the whole run's second
    half, with a drift up to :data:`VERDICT_STANDARD_ERRORS` (cases compared over one and the same window;
    not with ``verify``). A DEM run that stops leaves its checkpoint in ``failure_dir`` (default: ``out``, else
    the working folder) as ``failure_name-step{N}.npz`` (default ``dem-failure_phi{φ}_rate{γ̇}``). ``trackers``
    (:class:`~primer.trackers.Tracker`) observe every coupling step of the run, a verdict's continuation too."""
    if verify and not stop_when_steady:
        raise ValueError("verify = True is not allowed with stop_when_steady = False: a verdict is tested by "
                         "continuing a run that stopped at it")
    sim = CoupledRheometer(case) if sim is None else sim
    failure_dir = (out if out is not None else ".") if failure_dir is None else failure_dir
    sim.failures_to(failure_dir, failure_name or case_file(case, ".", "dem-failure", "").name)
    t_min = steady_min_time(case, diffusion_times, strain_units)
    steady = SteadyState(lambda t, s: s.records[-1].total_torque, min_time=t_min, rtol=rtol)
    # a continued run (``sim`` restarted from a checkpoint or a run's last state): the rule reads its whole history
    steady.extend([r.time for r in sim.records], [r.total_torque for r in sim.records])
    snaps = Snapshots(snapshot_times)
    label = f"φ = {case.phi:.2f}, γ̇ = {case.shear_rate:g}"
    bar = ProgressBar(case.t_end, label, postfix=lambda t, s: f"γ̇t = {case.shear_rate * t:.1f}"
                      + (", steady" if steady.steady else ""))
    checkpoint = None if out is None else case_file(case, out, "checkpoint", ".npz")
    t0 = time.perf_counter()
    refused, declared = [], False
    while True:
        sim.run(trackers=(steady, bar, snaps, *trackers), checkpoint=checkpoint,
                until=(lambda s: steady.steady and not snaps.wanted) if stop_when_steady else None)
        if not stop_when_steady:
            # the rule once, on the second half of the whole run (not its first verdict on the way), the
            # drift allowed as a verdict's test allows it (a single test at one error fails noise 1 in 3)
            steady.steady = steady.judge_once(VERDICT_STANDARD_ERRORS)
            steady.at_time = sim.time if steady.steady else None
        res = _summary(case, sim, steady, t_min, time.perf_counter() - t0)
        declared = declared or bool(steady.steady)
        if not (verify and steady.steady):
            break
        t_verdict, before, t1 = sim.time, res, time.perf_counter()
        check = SteadyState(lambda t, s: s.records[-1].total_torque, min_time=0.0, rtol=rtol)
        check.extend([r.time for r in sim.records], [r.total_torque for r in sim.records])
        sim.run(t_end=2 * t_verdict, trackers=(check, steady, *trackers))     # steady keeps every sample for a search on
        after = check.result()
        combined = math.hypot(after.standard_error, before["total_torque_error"])
        moved = abs(after.mean - before["total_torque"])
        held = moved <= VERDICT_STANDARD_ERRORS * combined or check.negligible(moved, before["total_torque"])
        verdict = {"declared_at": t_verdict, "continued_to": sim.time, "mean_then": before["total_torque"],
                   "mean_continued": after.mean, "error_continued": after.standard_error,
                   "moved_by_standard_errors": (moved / combined if combined > 0
                                                else (0.0 if moved == 0 else math.inf)), "held": bool(held),
                   "wall_seconds": time.perf_counter() - t1}
        res["verdict"] = verdict
        res["steady"] = bool(held)
        if held:
            break
        if sim.time >= case.t_end - 0.5 * case.cfd_dt:
            # no time left to search on: the record of the whole run, not steady
            steady.steady, steady.at_time = False, None
            res = _summary(case, sim, steady, t_min, time.perf_counter() - t0)
            res["verdict"] = verdict
            break
        # refused: search on from here, the rule on the second half of the longer run
        refused.append(verdict)
        steady.steady, steady.at_time, steady.min_time = False, None, sim.time
    res["declared_steady"] = declared
    res["refused_verdicts"] = refused
    if out is not None:
        h = sim.torque_history()
        with open(case_file(case, out, "torque", ".csv"), "w", newline="") as f:
            wr = csv.writer(f)
            wr.writerow(["time_s", "fluid_torque_Nm", "contact_torque_Nm", "total_torque_Nm", "motor_fluid_torque_Nm",
                         "motor_torque_Nm", "lubrication_torque_Nm"])
            wr.writerows(zip(h["time"], h["fluid_torque"], h["contact_torque"], h["total_torque"],
                             h["motor_fluid_torque"], h["motor_torque"], h["lubrication_torque"]))
    return res, snaps.taken, sim


def _summary(case, sim, steady, t_min, wall_seconds) -> dict:
    """The record of one run to a steady state (see :func:`run_to_steady_state`)."""
    h = sim.torque_history()
    res = {"phi": case.phi, "shear_rate": case.shear_rate, "sector": case.sector, "mesh": case.mesh,
           "n_particles": sim.n, "t_end": sim.time, "strain_units": case.shear_rate * sim.time,
           "diffusion_times": sim.time / case.diffusion_time, "min_time": t_min,
           "steady": steady.steady, "steady_at": steady.at_time, "wall_seconds": wall_seconds}
    window = h["time"] > 0.5 * sim.time
    n_b = steady.n_batches if window.sum() >= steady.n_batches else 2
    for key in ("fluid_torque", "contact_torque", "total_torque", "motor_fluid_torque", "motor_torque",
                "lubrication_torque"):
        if window.sum() >= 2:
            sm = batch_means(h[key][window], n_b)
            res[key], res[key + "_error"] = sm.mean, sm.standard_error
            if key == "total_torque":
                res["statistical_inefficiency"] = sm.statistical_inefficiency
        else:
            res[key], res[key + "_error"] = float(h[key][-1]), float("nan")
    res["drift_standard_errors"] = steady.drift
    res["total_torque_drift"] = steady.drift_abs
    if steady.steady and steady.drift is not None and abs(steady.drift) > 1.0 and window.sum() >= 2:
        # steady by the drift floor (a nearly noiseless signal): its error is the drift, not the
        # batch-means error that shrank with it
        res["total_torque_error"] = max(res["total_torque_error"], steady.drift_abs)
    recs = sim.records
    # the particles' radial distribution, <r²>/R²: after the first coupling step, over the window, and its trend
    # over the window per rim strain unit (a torque can look steady while the particles still migrate)
    radial = np.array([r.radial_moment for r in recs])
    res["radial_moment_start"] = float(radial[0])
    res["radial_moment"] = float(radial[window].mean()) if window.sum() >= 2 else float(radial[-1])
    res["radial_moment_trend_per_strain"] = (float(np.polyfit(h["time"][window] * case.shear_rate, radial[window], 1)[0])
                                             if window.sum() >= 2 and np.isfinite(radial[window]).all() else math.nan)
    res["max_overlap"] = float(max(r.max_overlap for r in recs))
    res["max_momentum_imbalance"] = float(max(r.momentum_imbalance for r in recs))
    res["min_void_fraction"] = float(min(r.min_void_fraction for r in recs))
    res["max_clipped_vertices"] = int(max(r.clipped_vertices for r in recs))
    res["seconds_fluid"] = float(sum(r.fluid_seconds for r in recs))
    res["seconds_dem"] = float(sum(r.dem_seconds for r in recs))
    res["seconds_coupling"] = float(sum(r.coupling_seconds for r in recs))
    return res
