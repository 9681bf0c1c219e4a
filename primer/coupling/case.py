"""What defines a coupled rheometer run: :class:`SuspensionCase`, validated when it is built, and its
TOML reader. A 30-minute sweep must not die at case 7 on a typo, so every field is checked here, with
the parameter, the value and the allowed range named."""
from __future__ import annotations

import math
import numbers
from dataclasses import asdict, dataclass, fields

from ..dem.submodels import REGISTRY as SUBMODELS
from ..fem.mesh import PAPER_MESHES
from . import drag as drag_laws

FORCE_UPDATES = ("held", "every_step")
VOID_FRACTIONS = ("kernel", "centre")
LUBRICATION_MODELS = ("squeeze", "full")
VISCOUS_STRESS = ("eps_div_tau", "div_eps_tau")   # primer.coupling.fluid.VISCOUS_STRESS_FORMS
MOMENTUM_SETS = ("II", "I")                        # primer.coupling.fluid.MOMENTUM_SETS
VISCOUS_FORCES = ("printed", "physical")           # primer.coupling.forces.VISCOUS_FORCE_SIGNS


FLUID_FIELDS = ("shear_rate", "plate_radius", "gap", "viscosity", "flow_index", "fluid_density", "cfd_dt", "t_end",
                "mesh")      # (viscous_stress, momentum_set: the same fluid where ε ≡ 1 and nothing is exchanged)
"""The fields a run without particles reads (:meth:`SuspensionCase.pure_fluid`)."""


def _number(name, value, lo=-math.inf, hi=math.inf, *, lo_open=False, hi_open=False, integer=False):
    """Check that ``value`` is a real number (an integer if asked) in the interval; raise a ValueError
    that names the parameter, the value and the allowed range."""
    left, right = "(" if lo_open else "[", ")" if hi_open else "]"
    allowed = f"{left}{lo:g}, {hi:g}{right}"
    kind = "an integer" if integer else "a number"
    ok_type = isinstance(value, numbers.Integral if integer else numbers.Real) and not isinstance(value, bool)
    if not ok_type or not math.isfinite(value) and not (math.isinf(value) and math.isinf(hi) and value > 0):
        raise ValueError(f"{name} = {value!r} is not allowed: it must be {kind} in {allowed}")
    below = value <= lo if lo_open else value < lo
    above = value >= hi if hi_open else value > hi
    if below or above:
        raise ValueError(f"{name} = {value!r} is not allowed: it must lie in {allowed}")


def _choice(name, value, allowed):
    if value not in allowed:
        raise ValueError(f"{name} = {value!r} is not allowed: use one of {tuple(allowed)}")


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
    wall_friction: float | None = None  # μ of particle–plate contacts [-]; None: ``friction`` (one material)
    tangential: str = "history"       # the DEM's tangential sub-model (primer.dem.submodels.tangential): "history"
    #                                   (displacement history), "history_force" (elastic-force history, second order
    #                                   through stick and slip), "history_endpoint" (as LAMMPS/LIGGGHTS advance it)
    dem_dt: float = 0.0               # [s]; 0: chosen from the contact time (:attr:`dem_time_step`); paper: 1e-7
    steps_per_contact: float = 50.0   # DEM steps per Hertz contact time when dem_dt = 0
    cfd_dt: float = 4e-4              # [s]; the paper: 1e-5 (interval 100)
    t_end: float = 0.5                # [s]
    gravity: float = 9.81             # [m/s²], along -z
    buoyancy: bool = True             # add the hydrostatic buoyancy ρ_f V g to the particles (the fluid pressure has
    #                                   no hydrostatic part); False leaves it out, as a CFD pressure without its
    #                                   hydrostatic part and no buoyancy force would: the particles are then heavy
    drag: str = "di_felice"
    void_fraction: str = "kernel"     # "kernel" | "centre"
    kernel_width: float = 0.0         # b [m]; 0 = the particle diameter
    void_fraction_min: float = 0.3
    force_update: str = "held"
    viscous_stress: str = "eps_div_tau"  # "eps_div_tau": ε ∇·τ (Eq 27); "div_eps_tau": ∇·(ε τ), as CFDEM assembles it
    momentum_set: str = "II"          # "II": -ε∇p + ε∇·τ, the drag exchanged (Eq 27, "form A"); "I": -∇p + ∇·τ, the
    #                                   particles' -V∇p and -V∇·τ returned to the fluid too (Zhou et al. 2010)
    viscous_force: str = "printed"    # the particles' viscous force: "printed" -V∇·τ (Eq 35 as printed); "physical"
    #                                   +V∇·τ (the stress divergence's force, what CFDEM's viscForce applies)
    mesh: str = "M1"
    seed: int = 0
    dem_threads: int = 1              # DEM threads (at most numba's thread count; results do not depend on it)
    sector: int = 1                   # k: particles in a wedge of angle 2π/k, periodic in θ (1: the full disk)
    lubrication: bool = False         # add the lubrication force (lesson 9)
    lubrication_model: str = "squeeze"  # "squeeze": pairs' squeeze term (.lubrication); "full": squeeze, shear and
    #                                     rotation, pairs and walls (primer.dem.lubrication), forces and torques
    lubrication_min_gap: float = 0.01  # h_min / a [-]
    lubrication_cutoff: float = 0.05   # h_max / a [-]

    def __post_init__(self):
        _number("phi", self.phi, 0.0, 0.6, hi_open=True)
        _number("shear_rate", self.shear_rate, 0.0, math.inf, lo_open=True, hi_open=True)
        for name in ("plate_radius", "gap", "particle_radius", "particle_density", "viscosity", "fluid_density",
                     "youngs_modulus", "cfd_dt", "t_end"):
            _number(name, getattr(self, name), 0.0, math.inf, lo_open=True, hi_open=True)
        _number("dem_dt", self.dem_dt, 0.0, math.inf, hi_open=True)
        _number("steps_per_contact", self.steps_per_contact, 10.0, 1e5)
        if not 2 * self.particle_radius < self.gap:
            raise ValueError(f"particle_radius = {self.particle_radius!r} m is not allowed: the particle must be "
                             f"smaller than the gap, 0 < 2 r_p < {self.gap!r} m")
        if not self.gap < self.plate_radius:
            raise ValueError(f"gap = {self.gap!r} m is not allowed: it must be smaller than plate_radius = "
                             f"{self.plate_radius!r} m")
        _number("flow_index", self.flow_index, 0.0, 2.0, lo_open=True)
        _number("poisson_ratio", self.poisson_ratio, -1.0, 0.5, lo_open=True, hi_open=True)
        _number("restitution", self.restitution, 0.0, 1.0, lo_open=True)
        _number("friction", self.friction, 0.0, math.inf, hi_open=True)
        if self.wall_friction is not None:
            _number("wall_friction", self.wall_friction, 0.0, math.inf, hi_open=True)
        _number("gravity", self.gravity, 0.0, math.inf, hi_open=True)
        _number("kernel_width", self.kernel_width, 0.0, self.gap)
        _number("void_fraction_min", self.void_fraction_min, 0.0, 1.0, lo_open=True, hi_open=True)
        _number("seed", self.seed, 0, 2**63 - 1, integer=True)
        _number("dem_threads", self.dem_threads, 1, 1024, integer=True)
        from ..dem.walls import SECTOR_MAX, SECTOR_MIN
        _number("sector", self.sector, 1, SECTOR_MAX, integer=True)
        if 1 < self.sector < SECTOR_MIN:
            raise ValueError(f"sector = {self.sector!r} is not allowed: use 1 (the full disk) or k in "
                             f"[{SECTOR_MIN}, {SECTOR_MAX}] (a wedge of 2π/k)")
        for name in ("lubrication", "buoyancy"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name} = {getattr(self, name)!r} is not allowed: use true or false")
        _number("lubrication_cutoff", self.lubrication_cutoff, 0.0, 1.0, lo_open=True)
        _number("lubrication_min_gap", self.lubrication_min_gap, 0.0, self.lubrication_cutoff, lo_open=True,
                hi_open=True)
        for name, value, allowed in (("tangential", self.tangential, tuple(SUBMODELS["tangential"])),
                                     ("drag", self.drag, drag_laws.LAWS), ("void_fraction", self.void_fraction,
                                     VOID_FRACTIONS), ("force_update", self.force_update, FORCE_UPDATES),
                                     ("lubrication_model", self.lubrication_model, LUBRICATION_MODELS),
                                     ("viscous_stress", self.viscous_stress, VISCOUS_STRESS),
                                     ("momentum_set", self.momentum_set, MOMENTUM_SETS),
                                     ("viscous_force", self.viscous_force, VISCOUS_FORCES),
                                     ("mesh", self.mesh, PAPER_MESHES)):
            if not isinstance(value, str):
                raise ValueError(f"{name} = {value!r} is not allowed: use one of {tuple(allowed)}")
            _choice(name, value, allowed)
        tau = self.slip_relaxation_time
        if self.phi > 0 and self.force_update == "held" and self.cfd_dt > tau:
            raise ValueError(f"cfd_dt = {self.cfd_dt!r} s is not allowed with force_update = 'held': the drag held "
                             f"over a coupling step is explicit, and the slip between particles and fluid relaxes in "
                             f"{tau:.3g} s here (slip_relaxation_time); use cfd_dt ≤ {tau:.3g} s")
        if self.dem_dt > 0:
            n = self.cfd_dt / self.dem_dt
            if n < 1 - 1e-9:
                raise ValueError(f"coupling interval cfd_dt/dem_dt = {n:.4g} is not allowed: it must be ≥ 1")
            if abs(n - round(n)) > 1e-6 * n:
                raise ValueError(f"cfd_dt = {self.cfd_dt!r} s is not a whole multiple of dem_dt = {self.dem_dt!r} s")

    @property
    def particle_relaxation_time(self) -> float:
        """τ_p = ρ_p d² / (18 η) [s], the Stokes relaxation time of a particle's velocity to the fluid's
        (for a power-law fluid, η at γ̇_R); the drag of dense regions shortens it a few times."""
        eta = self.viscosity * self.shear_rate ** (self.flow_index - 1.0)
        return self.particle_density * (2 * self.particle_radius) ** 2 / (18.0 * eta)

    @property
    def slip_relaxation_time(self) -> float:
        """τ_s [s], the time in which the slip u - v between particles and fluid relaxes: the Stokes τ_p
        shortened by the drag law's crowding factor at small Re_p (Di Felice 0.96 ε^(2-χ), χ = 3.7, ε = 1 - φ;
        the paper's printed form 0.96 ε^(-χ); 1 for the laws without a voidage factor) and by the fluid's
        own response, 1 + φ ρ_p / ((1 - φ) ρ_f) (both phases move). Held (explicit) drag relaxes the slip
        monotonically only for cfd_dt ≤ τ_s (a run at 1.13 τ_s diverged)."""
        eps = 1.0 - self.phi
        crowding = {"di_felice": 0.96 * eps ** (2.0 - 3.7), "di_felice_paper": 0.96 * eps ** -3.7}.get(self.drag, 1.0)
        mutual = 1.0 + self.phi * self.particle_density / (eps * self.fluid_density)
        return self.particle_relaxation_time / (crowding * mutual)

    @property
    def contact_speed(self) -> float:
        """v_ref [m/s], the relative speed the DEM step is chosen for: the larger of twice the shear
        velocity across one diameter at the rim, 2 γ̇_R d, and twice the Stokes settling speed (with the
        particle's weight less its buoyancy, or its whole weight when ``buoyancy`` is False)."""
        return max(2.0 * self.shear_rate * 2 * self.particle_radius, 2.0 * self.settling_speed)

    @property
    def settling_speed(self) -> float:
        """The Stokes settling speed 2/9 |ρ_p - ρ_f| g a² / η [m/s] of one particle (ρ_f only when ``buoyancy``
        adds it: without, the particle carries its whole weight)."""
        heavy = self.particle_density - (self.fluid_density if self.buoyancy else 0.0)
        return 2.0 / 9.0 * abs(heavy) * self.gravity * self.particle_radius**2 / self.viscosity

    @property
    def dem_time_step(self) -> float:
        """The DEM step [s]: ``dem_dt`` if given, else the largest whole divisor of ``cfd_dt`` below
        min(T_c(v_ref) / steps_per_contact, 0.2 T_R), with T_c the Hertz contact time of two particles
        meeting at :attr:`contact_speed` and T_R the Rayleigh time."""
        if self.dem_dt > 0:
            return float(self.dem_dt)
        from ..dem import Material
        m = Material(youngs_modulus=self.youngs_modulus, poisson_ratio=self.poisson_ratio,
                     restitution=self.restitution, friction=self.friction, density=self.particle_density)
        a = self.particle_radius
        target = min(m.hertz_contact_time(a, self.contact_speed) / self.steps_per_contact, 0.2 * m.rayleigh_time(a))
        return self.cfd_dt / math.ceil(self.cfd_dt / target * (1 - 1e-12))

    @property
    def coupling_interval(self) -> int:
        """DEM steps per coupling (CFD) step."""
        return int(round(self.cfd_dt / self.dem_time_step))

    @property
    def diffusion_time(self) -> float:
        """H² ρ / η [s]: the time momentum needs to diffuse across the gap (for a power-law fluid, η at γ̇_R)."""
        eta = self.viscosity * self.shear_rate ** (self.flow_index - 1.0)
        return self.gap**2 * self.fluid_density / eta

    @classmethod
    def paper(cls, **kw) -> "SuspensionCase":
        """The paper's exact parameters (E = 3 GPa, DEM dt 1e-7 s, CFD dt 1e-5 s)."""
        return cls(**({"youngs_modulus": 3e9, "dem_dt": 1e-7, "cfd_dt": 1e-5} | kw))

    def pure_fluid(self) -> "SuspensionCase":
        """The same fluid set-up without particles: φ = 0 and every field only the particles read at its
        default (:data:`FLUID_FIELDS` kept), so one pure-fluid run serves every particle option."""
        return type(self)(**{k: v for k, v in self.as_dict().items() if k in FLUID_FIELDS} | {"phi": 0.0})

    def replace(self, **kw) -> "SuspensionCase":
        """A copy with some fields changed (validated again)."""
        return type(self)(**(self.as_dict() | kw))

    def as_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_toml(cls, path) -> "SuspensionCase":
        """Read a case from a TOML file: top-level keys are field names, ``paper = true`` starts from
        :meth:`paper`. Unknown keys are an error that names them; values are checked as in the
        constructor (a TOML integer is accepted where a float is expected)."""
        from .._toml import load_toml
        data = load_toml(path)
        names = {f.name: f for f in fields(cls)}
        unknown = set(data) - set(names) - {"paper"}
        if unknown:
            raise ValueError(f"unknown case keys {sorted(unknown)} in {path}; allowed: {sorted(names)}")
        paper = data.pop("paper", False)
        for key, value in data.items():
            if names[key].type in ("float", "float | None") and isinstance(value, int) and not isinstance(value, bool):
                data[key] = float(value)
        return cls.paper(**data) if paper else cls(**data)
