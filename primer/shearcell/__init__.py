"""A Lees–Edwards shear cell for lubrication-resolved suspensions in the Stokes limit (issue 14).

Layers, each importing only those above it:

* :mod:`~primer.shearcell.lees_edwards` — the sliding periodic box (Lees & Edwards 1972): its offset,
  positions wrapped through the sliding faces, and the pair search (the DEM's cell list, run in the
  box's sheared coordinates).
* :mod:`~primer.shearcell.contact` — the frictional spring contact of the overdamped model (no
  dashpot: the fluid dissipates).
* :mod:`~primer.shearcell.hydro` — the hydrodynamic resistance: the one-body Stokes drag plus the pair
  lubrication of :mod:`primer.dem.lubrication`, applied matrix-free, and its block preconditioner.
* :mod:`~primer.shearcell.walls` — the gap between two plates instead of the sliding images (a
  rheometer's gap, locally): the sphere–plane films and contacts, the top plate's traction, the
  profiles across the gap.
* :mod:`~primer.shearcell.packing` — random packings in a periodic cube or between plates.
* :mod:`~primer.shearcell.cell` — :class:`ShearCell`, the driver: at every step the force balance
  R (U − U∞) = F_contact + F_lubrication(U∞) is solved for the particle velocities (conjugate
  gradients), the particles move, and the stress is the virial of the pair forces.
"""
from .cell import CellRecord, ShearCell, ShearCellParameters
from .lees_edwards import LeesEdwardsBox
from .packing import pack_between_plates, pack_periodic
from .walls import PlaneCouetteBox

__all__ = ["ShearCell", "ShearCellParameters", "CellRecord", "LeesEdwardsBox", "PlaneCouetteBox", "pack_periodic",
           "pack_between_plates"]
