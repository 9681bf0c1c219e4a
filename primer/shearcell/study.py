"""One shear-cell case from its description to its steady numbers: what lessons, benchmarks and sweeps run.

>>> res = run_case(CellCase(phi=0.45, n=500, friction=1.0))          # doctest: +SKIP
>>> res["eta_r"], res["standard_error"], res["steady"], res["verified"]   # doctest: +SKIP
"""
from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass

import numpy as np

from .._validate import in_range, positive
from ..convergence import batch_means
from .cell import ShearCell, ShearCellParameters
from .lees_edwards import LeesEdwardsBox
from .packing import pack_between_plates, pack_periodic
from .walls import GapProfile, PlaneCouetteBox

__all__ = ["CellCase", "run_case"]

RADIUS = 1e-4
"""The smaller radius a [m] of every case (the results are in units of a, η and γ̇: η_r does not depend
on it)."""


@dataclass(frozen=True)
class CellCase:
    """A shear-cell case (validated when built). Lengths in units of the smaller radius a, the stiffness
    in units of 6πη a γ̇ (:meth:`ShearCellParameters.scaled`), strains in strain units.

    phi, n, friction, seed : volume fraction, particle count, Coulomb μ, packing seed
    size_ratio : the larger radius over a (equal volumes; 1 for monodisperse)
    stiffness, h_min, h_max, strain_step : the model (see :class:`ShearCellParameters`)
    lubrication : False for the one-body drag alone
    min_strain, max_strain, rtol : the steady-state search (:meth:`ShearCell.run_to_steady_state`)
    plate_gap : None for the Lees–Edwards box; else the gap H between plates in diameters 2a of the smaller
        sphere (:mod:`~primer.shearcell.walls`; the paper's gap is 2.5), φ then of the gap's volume
    """

    phi: float
    n: int = 500
    friction: float = 0.0
    seed: int = 0
    size_ratio: float = 1.4
    stiffness: float = 1e4
    h_min: float = 1e-3
    h_max: float = 0.5
    strain_step: float = 2e-3
    lubrication: bool = True
    min_strain: float = 10.0
    max_strain: float = 80.0
    rtol: float = 0.02
    plate_gap: float | None = None

    def __post_init__(self):
        in_range("phi", self.phi, 0.0, 0.60, lo_open=True)
        if isinstance(self.n, bool) or int(self.n) != self.n or self.n < 2:
            raise ValueError(f"n = {self.n!r} is not allowed: it must be an integer >= 2")
        if isinstance(self.seed, bool) or int(self.seed) != self.seed:
            raise ValueError(f"seed = {self.seed!r} is not allowed: it must be an integer")
        positive("min_strain", self.min_strain)
        if not self.max_strain >= self.min_strain:
            raise ValueError(f"max_strain = {self.max_strain!r} is not allowed: it must be >= min_strain = "
                             f"{self.min_strain!r}")
        in_range("rtol", self.rtol, 0.0, 1.0, lo_open=True)
        if self.plate_gap is not None:
            in_range("plate_gap", self.plate_gap, 2.0 * self.size_ratio, 1e3)    # two largest diameters
        self.params()                     # validates the model's fields

    def params(self) -> ShearCellParameters:
        return ShearCellParameters.scaled(RADIUS, stiffness=self.stiffness, h_min=self.h_min, h_max=self.h_max,
                                          friction=self.friction, strain_step=self.strain_step,
                                          lubrication=self.lubrication)


def run_case(case: CellCase, verify: bool = True, keep_series: int = 400) -> dict:
    """Pack, shear to a steady η_r (tested twice as long with ``verify``) and return the numbers:
    the case, the verdict, η_r ± its standard error, its parts (fluid, one-body, lubrication, contact),
    the plates' share (between plates), the particle pressure and normal stress differences over η γ̇,
    contacts per particle, the largest
    overlap, run length and cost (wall seconds, ns per particle-step, CG iterations per step), and the
    η_r series thinned to ``keep_series`` points (for figures); between plates also "profile": n(y) a³ and
    u_x/(γ̇ H) against y/a over the second half of the run."""
    t0 = time.perf_counter()
    p = case.params()
    trackers, profile = (), None
    if case.plate_gap is None:
        pk = pack_periodic(case.phi, case.n, RADIUS, size_ratio=case.size_ratio, seed=case.seed)
        cell = ShearCell(pk.pos, pk.radius, LeesEdwardsBox((pk.length,) * 3, p.shear_rate), p)
    else:
        gap = case.plate_gap * 2.0 * RADIUS
        pk = pack_between_plates(case.phi, case.n, RADIUS, gap, size_ratio=case.size_ratio, seed=case.seed)
        cell = ShearCell(pk.pos, pk.radius, PlaneCouetteBox((pk.length, gap, pk.length), p.shear_rate), p)
        profile = GapProfile(gap, int(round(gap / (0.2 * RADIUS))))
        trackers = (profile,)
    t1 = time.perf_counter()
    verdict = cell.run_to_steady_state(case.min_strain, case.max_strain, rtol=case.rtol, verify=verify,
                                       trackers=trackers)
    wall = time.perf_counter() - t1
    eg = p.viscosity * p.shear_rate
    strain, total = cell.series("total")
    window = strain >= strain[-1] / 2.0
    parts = {}
    for key in ("fluid", "one_body", "lubrication", "contact", "wall", "pressure", "n1", "n2", "contacts",
                "max_overlap", "cg_iterations"):
        values = cell.series(key)[1][window]
        scale = 1.0 if key in ("contacts", "max_overlap", "cg_iterations") else eg
        parts[key] = batch_means(values / scale, 10).as_dict() if values.size >= 20 else None
    steps = len(cell.records)
    stride = max(1, steps // keep_series)
    extra = {}
    if profile is not None:
        area = pk.length**2
        prof = profile.result(strain[-1] / 2.0, area, p.shear_rate)
        extra["profile"] = {"y": (prof["y"] / RADIUS).tolist(),
                            "number_density": (prof["number_density"] * RADIUS**3).tolist(),
                            "velocity": prof["velocity"].tolist(), "area": area / RADIUS**2,
                            "strain_units": prof["strain_units"]}
    return dict(case=asdict(case), **verdict, parts=parts,
                contacts_per_particle=float(parts["contacts"]["mean"] * 2.0 / case.n) if parts["contacts"] else math.nan,
                max_overlap=float(cell.series("max_overlap")[1].max()), steps=steps, wall_seconds=wall,
                setup_seconds=t1 - t0, ns_per_particle_step=wall / (steps * case.n) * 1e9,
                cg_iterations_per_step=float(np.mean(cell.series("cg_iterations")[1])),
                rebuilds=cell.rebuilds, series_strain=strain[::stride].tolist(),
                series_eta_r=(total[::stride] / eg).tolist(), **extra)
