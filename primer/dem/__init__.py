"""primer.dem — a Numba soft-sphere DEM (Hertz–Mindlin with history and Coulomb friction).

Physics (pure ``@njit`` laws): :mod:`.submodels` (the contact sub-models — normal Hertz/Hooke, damping,
tangential history, rolling cdt/epsd2 — each declaring its coefficients and history width, and
:func:`~.submodels.compose` for the model record), :mod:`.contact` (the composed contact law),
:mod:`.walls` (plates, rim, slab). Numerics: :mod:`.neighbours` (cell + Verlet
lists), :mod:`.forces` (pair kernel), :mod:`.integrate` (velocity Verlet). Composition:
:mod:`.simulation` (driver, trackers, outputs), :mod:`.step_forces` (external forces re-evaluated
every step: drag against a held fluid velocity, squeeze lubrication), :mod:`.impact` (two-body impacts),
:mod:`.packing` (random packings), :mod:`.state` (arrays, checkpoints, VTK).

Stable interface:

    from primer.dem import Material, impact
    beads = Material(youngs_modulus=3e9, poisson_ratio=0.33, restitution=0.9, friction=0.3, density=1000.0)
    res = impact(beads, radius=100e-6, speed=0.1, angle_deg=0.0, target="sphere")   # or "wall"
    res.restitution, res.contact_time, res.max_overlap, res.tangential_velocity, res.spin
"""

from ._cacheguard import invalidate_stale_caches as _invalidate_stale_caches

_invalidate_stale_caches()

from .._threads import prefer_openmp as _prefer_openmp

_prefer_openmp()

from .impact import ImpactResult, impact, restitution_error
from .material import (Material, TimeStepWarning, check_time_step, damping_ratio, hertz_contact_time,
                       hertz_max_overlap, rayleigh_time)
from .packing import GROWTH_REACH, RSA_REACH, Packing, pack_gap, pack_slab
from .simulation import Recorder, Simulation, SimulationError
from .state import State, write_vtk
from .step_forces import StepForces
from .submodels import ContactModel, compose
from .walls import Domain, free_space, periodic_slab, rheometer_gap, rheometer_sector

__all__ = [
    "Material", "impact", "ImpactResult", "restitution_error", "TimeStepWarning", "check_time_step", "damping_ratio",
    "hertz_contact_time", "hertz_max_overlap", "rayleigh_time", "Packing", "pack_gap", "pack_slab",
    "RSA_REACH", "GROWTH_REACH", "Simulation", "SimulationError", "Recorder", "State", "StepForces", "write_vtk",
    "ContactModel", "compose", "Domain", "free_space", "periodic_slab", "rheometer_gap", "rheometer_sector",
]
