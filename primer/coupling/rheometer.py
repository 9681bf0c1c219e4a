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
from scipy.sparse import csr_matrix

from ..fem.navier_stokes import ns_discretisation
from ..fem.newton import newton
from ..geometry import ParallelPlate
from ..rheology import Newtonian, PowerLaw
from . import drag as drag_laws
from .fluid import VolumeAveragedFluid
from .kernel import build_kernel, cylindrical
from .lubrication import lubrication_forces
from .._threads import numba_threads
from ..trackers import ProgressBar, SteadyState

FORCE_UPDATES = ("held", "every_step")


@dataclass(frozen=True)
class SuspensionCase:
    """Everything that defines a coupled rheometer run (SI units). Defaults: the paper's §4 case,
    except the *scaled* stiffness and time steps (see :meth:`paper`), which keep overlaps < 1 % of
    the diameter and make a run take minutes instead of days."""

    phi: float = 0.10                 # particle volume fraction [-]
    shear_rate: float = 100.0         # rim shear rate γ̇_R [1/s]
    plate_radius: float = 15e-3       # R [m]
    gap: float = 0.5e-3               # H [m]
    particle_radius: float = 100e-6   # r_p [m]
    particle_density: float = 1000.0  # ρ_p [kg/m³]
    viscosity: float = 1e-3           # η [Pa s]; for a power-law fluid the consistency k [Pa sⁿ]
    flow_index: float = 1.0           # n [-]: 1 = Newtonian, otherwise the power law η = k γ̇ⁿ⁻¹ (regularised)
    fluid_density: float = 1000.0     # ρ [kg/m³]
    youngs_modulus: float = 1e5       # E [Pa]; the paper: 3e9
    poisson_ratio: float = 0.33
    restitution: float = 0.9
    friction: float = 0.3
    dem_dt: float = 2e-6              # [s]; the paper: 1e-7
    cfd_dt: float = 4e-4              # [s]; the paper: 1e-5 (interval 100)
    t_end: float = 0.5                # [s]
    gravity: float = 9.81             # [m/s²], along -z
    drag: str = "di_felice"
    void_fraction: str = "kernel"     # "kernel" | "centre"
    kernel_width: float = 0.0         # b [m]; 0 = the particle diameter
    void_fraction_min: float = 0.3
    force_update: str = "held"
    mesh: str = "M1"
    seed: int = 0
    dem_threads: int = 1              # DEM threads (at most numba's thread count; results do not depend on
                                      # it); 1: the fluid step is serial anyway, and on a busy 2-core machine
                                      # a parallel DEM region waits for the other core (measured 2-4× slower)
    lubrication: bool = False         # add the squeeze lubrication force of .lubrication (lesson 9)
    lubrication_min_gap: float = 0.01  # h_min / a [-]
    lubrication_cutoff: float = 0.05   # h_max / a [-]

    def __post_init__(self):
        if not (0.0 <= self.phi < 0.6):
            raise ValueError(f"phi = {self.phi!r} is not allowed: it must lie in [0, 0.6)")
        if not (self.particle_radius > 0 and 2 * self.particle_radius < self.gap):
            raise ValueError(f"particle_radius = {self.particle_radius!r} m is not allowed: the particle must be "
                             f"smaller than the gap, 0 < 2 r_p < {self.gap!r} m")
        for name in ("dem_dt", "cfd_dt", "t_end", "viscosity", "fluid_density", "particle_density"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} = {v!r} is not allowed: it must be finite and > 0")
        n = self.cfd_dt / self.dem_dt
        if n < 1 - 1e-9:
            raise ValueError(f"coupling interval cfd_dt/dem_dt = {n:.4g} is not allowed: it must be ≥ 1")
        if abs(n - round(n)) > 1e-6 * n:
            raise ValueError(f"cfd_dt = {self.cfd_dt!r} s is not a whole multiple of dem_dt = {self.dem_dt!r} s")
        drag_laws.drag_law(self.drag)
        if self.void_fraction not in ("kernel", "centre"):
            raise ValueError(f"void_fraction = {self.void_fraction!r} is not allowed: use 'kernel' or 'centre'")
        if not (0 < self.lubrication_min_gap < self.lubrication_cutoff):
            raise ValueError(f"lubrication_min_gap = {self.lubrication_min_gap!r} is not allowed: it must lie in "
                             f"(0, lubrication_cutoff = {self.lubrication_cutoff!r})")
        if not (0.0 < self.flow_index <= 2.0):
            raise ValueError(f"flow_index = {self.flow_index!r} is not allowed: it must lie in (0, 2]")
        if int(self.dem_threads) < 1:
            raise ValueError(f"dem_threads = {self.dem_threads!r} is not allowed: it must be an integer ≥ 1")
        if self.force_update not in FORCE_UPDATES:
            raise ValueError(f"force_update = {self.force_update!r} is not allowed: use one of {FORCE_UPDATES}")

    @property
    def coupling_interval(self) -> int:
        return int(round(self.cfd_dt / self.dem_dt))

    @classmethod
    def paper(cls, **kw) -> "SuspensionCase":
        """The paper's exact parameters (E = 3 GPa, DEM dt 1e-7 s, CFD dt 1e-5 s)."""
        return cls(**({"youngs_modulus": 3e9, "dem_dt": 1e-7, "cfd_dt": 1e-5} | kw))

    def as_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_toml(cls, path) -> "SuspensionCase":
        """Read a case from a TOML file: top-level keys are field names, ``paper = true`` starts from
        :meth:`paper`. Unknown keys are an error that names them."""
        from .._toml import tomllib
        with open(path, "rb") as f:
            data = tomllib.load(f)
        unknown = set(data) - set(cls.__dataclass_fields__) - {"paper"}
        if unknown:
            raise ValueError(f"unknown case keys {sorted(unknown)} in {path}; allowed: {sorted(cls.__dataclass_fields__)}")
        paper = data.pop("paper", False)
        return cls.paper(**data) if paper else cls(**data)


@dataclass
class CouplingRecord:
    """What one coupling step of :class:`CoupledRheometer` records (SI units; times in s of wall clock)."""

    time: float
    fluid_torque: float           # Eq 7 on the top plate [N m]
    contact_torque: float         # particle–top-plate contacts, torque the motor supplies [N m]
    total_torque: float
    min_void_fraction: float
    clipped_vertices: int
    momentum_imbalance: float     # |Σ fluid loss - Σ particle gain| / Σ|F| of this coupling step
    max_overlap: float            # / diameter
    fluid_seconds: float
    dem_seconds: float
    coupling_seconds: float


class CoupledRheometer:
    """A coupled run of a :class:`SuspensionCase`. ``run()`` advances to t_end; ``step()`` one coupling step."""

    def __init__(self, case: SuspensionCase, packing=None, state=None):
        """packing: a :class:`primer.dem.Packing` (default: a seeded one at ``case.phi``); state: a DEM
        :class:`primer.dem.State` to continue from instead (used by :meth:`restart`)."""
        from .. import dem

        self.case = c = case
        self.plate = ParallelPlate(c.plate_radius, c.gap)
        self.omega = self.plate.angular_velocity(c.shear_rate)
        self.law = Newtonian(c.viscosity) if c.flow_index == 1.0 else PowerLaw(c.viscosity, c.flow_index)
        self.material = dem.Material(youngs_modulus=c.youngs_modulus, poisson_ratio=c.poisson_ratio,
                                     restitution=c.restitution, friction=c.friction, density=c.particle_density)
        fresh = state is None
        if fresh:
            if packing is None and c.phi > 0:
                packing = dem.pack_gap(c.phi, c.plate_radius, c.gap, c.particle_radius, seed=c.seed)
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
        self.sim = None if not self.n else dem.Simulation(
            self.material, state, dem.rheometer_gap(c.plate_radius, c.gap, self.omega), c.dem_dt,
            gravity=(0.0, 0.0, -c.gravity))
        if fresh and self.n:
            # particles in cell order: neighbours close in memory (coupled DEM at φ = 0.30: 0.288 -> 0.228 s
            # per coupling step on one thread, 0.253 -> 0.130 s on two)
            self.sim.sort_spatially()
        self.volume = 4.0 / 3.0 * math.pi * self.state.radius**3
        self.d = ns_discretisation(self.plate, c.mesh)
        self.fluid = VolumeAveragedFluid(self.d, self.law, c.fluid_density)
        self.fluid.dt = c.cfd_dt
        self.x = self.d.torsional_guess(self.omega)
        self.drag_law = drag_laws.drag_law(c.drag)
        self.time = 0.0
        self.records: list[CouplingRecord] = []
        self.eps_prev = None
        self.forces = np.zeros((self.n, 3))
        self._lu = None     # LU factors of the fluid Jacobian, reused across coupling steps while they serve

    # -- pieces of a coupling step ---------------------------------------------------------------
    def _kernel(self):
        r, th, z = cylindrical(self.state.pos)
        c = self.case
        k = build_kernel(self.d.mesh, np.minimum(r, c.plate_radius), np.clip(z, 0, c.gap), method=c.void_fraction,
                         width=c.kernel_width or 2 * c.particle_radius)
        return k, r, th, z

    @staticmethod
    def _to_local(vec, th):
        """Cartesian (N, 3) -> local cylindrical (e_r, e_θ, e_z) components at angle θ."""
        cs, sn = np.cos(th), np.sin(th)
        return np.column_stack([cs * vec[:, 0] + sn * vec[:, 1], -sn * vec[:, 0] + cs * vec[:, 1], vec[:, 2]])

    @staticmethod
    def _to_cartesian(loc, th):
        cs, sn = np.cos(th), np.sin(th)
        return np.column_stack([cs * loc[:, 0] - sn * loc[:, 1], sn * loc[:, 0] + cs * loc[:, 1], loc[:, 2]])

    def _drag_operator(self, k, beta, v_local):
        """C = Σ βᵢ sᵢ sᵢᵀ and load Σ βᵢ vᵢ sᵢ per velocity component on the vertex DOFs, divided by 2π
        (the weak forms drop 2π)."""
        N = self.d.basis.N
        S = k.weights
        SB = S.T @ csr_matrix((beta, (np.arange(self.n), np.arange(self.n))), shape=(self.n, self.n))
        block = (SB @ S).tocoo()
        rows, cols, vals, load = [], [], [], np.zeros(N)
        for comp, dofs in enumerate(self.fluid.vertex_dofs):
            rows.append(dofs[block.row]), cols.append(dofs[block.col]), vals.append(block.data)
            load[dofs] += SB @ v_local[:, comp]
        C = csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(N, N))
        return C / (2 * math.pi), load / (2 * math.pi)

    def _fluid_at_particles(self, k, x):
        return k.interpolate(self.fluid.vertex_velocity(x))          # (N, 3) local (u_r, u_θ, u_z)

    def _pressure_and_stress_forces(self, k, x, r, th, z):
        """−V∇p and −V∇·τ at the particles [N], Cartesian. ∇·τ from the lumped weak divergence at the vertices."""
        d = self.d
        c = self.case
        iu, ip = d.basis.split_indices()
        pb = d.pbasis
        # pressure gradient per triangle (P1), at each particle's triangle
        from .kernel import _trifinder
        pts_r, pts_z = np.minimum(r, c.plate_radius), np.clip(z, 0, c.gap)
        tri = _trifinder(d.mesh)(pts_r, pts_z)
        p_vert = x[ip][pb.nodal_dofs[0]] if pb.nodal_dofs.shape[0] == 1 else x[ip]
        P = d.mesh.p[:, d.mesh.t[:, tri]]                 # (2, 3, n)
        pv = p_vert[d.mesh.t[:, tri]]                      # (3, n)
        T = np.stack([P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]], axis=-1)   # (2, n, 2)
        dp = np.stack([pv[1] - pv[0], pv[2] - pv[0]], axis=-1)          # (n, 2)
        grad = np.linalg.solve(np.transpose(T, (1, 2, 0)), dp[..., None])[..., 0]   # (n, 2): (∂p/∂r, ∂p/∂z)
        fp = -self.volume[:, None] * np.column_stack([grad[:, 0], np.zeros(self.n), grad[:, 1]])
        # ∇·τ at vertices: the viscous residual (ρ = 0, p = 0) is ∫ τ:∇w r = -∫ (∇·τ)·w r + walls
        xv = x.copy()
        xv[ip] = 0.0
        Rv = d.features.residual(self.law, 0.0, xv)
        divtau = np.column_stack([-Rv[dofs] / (k.vertex_volume / (2 * math.pi)) for dofs in self.fluid.vertex_dofs])
        fv = -self.volume[:, None] * k.interpolate(divtau)
        return self._to_cartesian(fp, th) + self._to_cartesian(fv, th)


    def _dem_substeps(self, beta, u_new, f_drag_local, th) -> None:
        """The DEM steps of one coupling step, with the fluid forces held or updated every step."""
        c = self.case
        if c.lubrication:
            a = c.particle_radius
            held = self.forces if c.force_update == "held" else None
            u_cart = self._to_cartesian(u_new, th)
            other = self.forces - self._to_cartesian(f_drag_local, th)
            s = self.state
            for _ in range(c.coupling_interval):
                f = held.copy() if held is not None else beta[:, None] * (u_cart - s.vel) + other
                lubrication_forces(s.pos, s.vel, s.radius, s.nb_start, s.nb_j, c.viscosity,
                                   c.lubrication_min_gap * a, c.lubrication_cutoff * a, f)
                self.sim.step(1, external_force=f)
        elif c.force_update == "held":
            self.sim.step(c.coupling_interval, external_force=self.forces)
        else:
            other = self.forces - self._to_cartesian(f_drag_local, th)
            u_cart = self._to_cartesian(u_new, th)
            for _ in range(c.coupling_interval):
                f = beta[:, None] * (u_cart - self.state.vel) + other
                self.sim.step(1, external_force=f)

    def step(self):
        """One coupling step; returns its :class:`CouplingRecord`."""
        c = self.case
        t0 = time.perf_counter()
        if self.n:
            k, r, th, z = self._kernel()
            eps, clipped = k.void_fraction(self.volume, c.void_fraction_min)
            self.fluid.eps = eps
            self.fluid.deps_dt = np.zeros_like(eps) if self.eps_prev is None else (eps - self.eps_prev) / c.cfd_dt
            self.eps_prev = eps
            u_p = self._fluid_at_particles(k, self.x)
            v_local = self._to_local(self.state.vel, th)
            eps_p = k.interpolate(eps)
            beta = self.drag_law(np.linalg.norm(u_p - v_local, axis=1), 2 * c.particle_radius, eps_p,
                                 c.viscosity, c.fluid_density)
            self.fluid.drag = self._drag_operator(k, beta, v_local)
        else:
            eps, clipped, k = np.ones(self.d.mesh.p.shape[1]), 0, None
        t1 = time.perf_counter()
        self.fluid.u_old = self.x.copy()
        base = self.d.lifting(self.omega)
        x0 = base.copy()
        x0[self.d.free] = self.x[self.d.free]
        self.x, report = newton(x0, self.d.free, self.fluid.residual, self.fluid.jacobian, tol=1e-10,
                                reuse_jacobian=True, factorisation=self._lu)
        self._lu = report.lu
        t2 = time.perf_counter()
        imbalance = 0.0
        if self.n:
            u_new = self._fluid_at_particles(k, self.x)
            f_drag_local = beta[:, None] * (u_new - v_local)
            # action = reaction: what the fluid lost (its drag term at the new field) vs what the particles gain
            C, load = self.fluid.drag
            lost = C @ self.x - load
            lost_local = np.array([lost[dofs].sum() for dofs in self.fluid.vertex_dofs]) * 2 * math.pi
            gained = f_drag_local.sum(axis=0)
            imbalance = float(np.abs(lost_local - gained).max() / max(np.abs(f_drag_local).sum(), 1e-300))
            buoyancy = np.zeros((self.n, 3))
            buoyancy[:, 2] = c.fluid_density * self.volume * c.gravity
            self.forces = (self._to_cartesian(f_drag_local, th) + buoyancy
                           + self._pressure_and_stress_forces(k, self.x, r, th, z))
        t3 = time.perf_counter()
        # hold the DEM's thread count over the substeps (changing it per one-step call costs a new
        # thread team each time)
        if self.n:
            with numba_threads(min(int(c.dem_threads), numba.config.NUMBA_NUM_THREADS)):
                self._dem_substeps(beta, u_new, f_drag_local, th)
        t4 = time.perf_counter()
        self.time += c.cfd_dt
        fluid_T = self.d.plate_torque(self.law, self.x, "top")
        contact_T = -float(self.sim.wall_torques()[1, 2]) if self.n else 0.0
        max_ov = float(self.sim.outputs().get("max_overlap_ratio", 0.0)) if self.n else 0.0
        rec = CouplingRecord(self.time, fluid_T, contact_T, fluid_T + contact_T, float(eps.min()), clipped,
                             imbalance, max_ov, t2 - t1, t4 - t3, (t1 - t0) + (t3 - t2))
        self.records.append(rec)
        return rec

    def run(self, t_end=None, trackers=(), checkpoint=None, checkpoint_every=0, until=None):
        """Advance to ``t_end`` [s], calling each tracker ``tracker(time, self)`` after every coupling
        step; ``until(self)`` returning true after a step (and its trackers) ends the run there. With
        ``checkpoint`` (a path), a checkpoint is written every ``checkpoint_every`` coupling steps and
        when the run is interrupted (Ctrl-C), before the KeyboardInterrupt is passed on; :meth:`restart`
        continues bit-identically."""
        t_end = self.case.t_end if t_end is None else t_end
        n = int(round((t_end - self.time) / self.case.cfd_dt))
        try:
            for k in range(max(n, 0)):
                self.step()
                for tr in trackers:
                    tr(self.time, self)
                if checkpoint is not None and checkpoint_every and (k + 1) % checkpoint_every == 0:
                    self.save(checkpoint)
                if until is not None and until(self):
                    break
        except KeyboardInterrupt:
            if checkpoint is not None:
                self.save(checkpoint)
            raise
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
                 case=json.dumps(self.case.as_dict()), records=json.dumps([asdict(r) for r in self.records]),
                 has_dem=self.n > 0)
        self._lu = None
        return path

    @classmethod
    def restart(cls, path) -> "CoupledRheometer":
        """Continue from a checkpoint written by :meth:`save`."""
        from .. import dem
        path = Path(path)
        with np.load(path, allow_pickle=False) as z:
            case = SuspensionCase(**json.loads(str(z["case"])))
            x, t, eps_prev = z["x"].copy(), float(z["time"]), z["eps_prev"].copy()
            records = [CouplingRecord(**r) for r in json.loads(str(z["records"]))]
            has_dem = bool(z["has_dem"])
        state = dem.State.load(path.with_suffix(".dem.npz")) if has_dem else None
        self = cls(case, state=state)
        self.x, self.time, self.records = x, t, records
        self.eps_prev = eps_prev if eps_prev.size else None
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
        keys = ("time", "fluid_torque", "contact_torque", "total_torque")
        return {k: np.array([getattr(r, k) for r in self.records]) for k in keys}


class _Snapshots:
    """Tracker: particle positions (N, 3) [m] at the first step at or after each of ``times`` [s]."""

    def __init__(self, times):
        self.wanted = sorted(times)
        self.taken = {}

    def __call__(self, t, sim):
        while self.wanted and t >= self.wanted[0] - 1e-12:
            self.taken[self.wanted.pop(0)] = sim.state.pos.copy() if sim.n else np.zeros((0, 3))


def case_file(case: SuspensionCase, out, kind: str, suffix: str):
    """``out/{kind}_phi{φ}_rate{γ̇}{suffix}``: where :func:`run_to_steady_state` writes a case's files."""
    return Path(out) / f"{kind}_phi{case.phi:.2f}_rate{case.shear_rate:g}{suffix}"


def run_to_steady_state(case: SuspensionCase, out=None, snapshot_times=(), min_time: float = 0.02):
    """Run one case until its total torque is steady, or to ``case.t_end``; returns
    ``(summary, snapshots, sim)``.

    Steady: :class:`~primer.trackers.SteadyState` on the total torque over a window of
    max(10, 0.01 s / cfd_dt) coupling steps, relative tolerance 2e-3, and at least ``min_time`` [s]
    simulated and every snapshot taken. ``summary`` holds the mean torques [N m] over that window
    with their standard errors, the largest overlap / diameter, momentum imbalance, smallest void
    fraction and the wall-clock split [s]; ``snapshots`` maps each of ``snapshot_times`` [s] to the
    particle positions then. With ``out`` (a folder) the torque history is written to
    ``torque_phi{φ}_rate{γ̇}.csv`` there, and an interrupted run (Ctrl-C) leaves
    ``checkpoint_phi{φ}_rate{γ̇}.npz`` for :meth:`CoupledRheometer.restart` (:func:`case_file`)."""
    sim = CoupledRheometer(case)
    steady = SteadyState(lambda t, s: s.records[-1].total_torque, window=max(10, int(0.01 / case.cfd_dt)), rtol=2e-3)
    snaps = _Snapshots(snapshot_times)
    bar = ProgressBar(case.t_end, f"φ = {case.phi:.2f}, γ̇ = {case.shear_rate:g}")
    checkpoint = None if out is None else case_file(case, out, "checkpoint", ".npz")
    t0 = time.perf_counter()
    try:
        sim.run(trackers=(steady, bar, snaps), checkpoint=checkpoint,
                until=lambda s: steady.steady and s.time >= min_time and not snaps.wanted)
    finally:
        bar.finalize()
    h = sim.torque_history()
    w = steady.window
    res = {"phi": case.phi, "shear_rate": case.shear_rate, "n_particles": sim.n, "t_end": sim.time,
           "steady": steady.steady, "steady_at": steady.at_time, "wall_seconds": time.perf_counter() - t0}
    for key in ("fluid_torque", "contact_torque", "total_torque"):
        tail = h[key][-w:]
        res[key] = float(tail.mean())
        res[key + "_error"] = float(tail.std() / np.sqrt(len(tail)))
    recs = sim.records
    res["max_overlap"] = float(max(r.max_overlap for r in recs))
    res["max_momentum_imbalance"] = float(max(r.momentum_imbalance for r in recs))
    res["min_void_fraction"] = float(min(r.min_void_fraction for r in recs))
    res["seconds_fluid"] = float(sum(r.fluid_seconds for r in recs))
    res["seconds_dem"] = float(sum(r.dem_seconds for r in recs))
    res["seconds_coupling"] = float(sum(r.coupling_seconds for r in recs))
    if out is not None:
        with open(case_file(case, out, "torque", ".csv"), "w", newline="") as f:
            wr = csv.writer(f)
            wr.writerow(["time_s", "fluid_torque_Nm", "contact_torque_Nm", "total_torque_Nm"])
            wr.writerows(zip(h["time"], h["fluid_torque"], h["contact_torque"], h["total_torque"]))
    return res, snaps.taken, sim
