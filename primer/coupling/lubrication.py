r"""A short-range lubrication force between near-contacting particles (Ness & Sun 2015 style).

Unresolved CFD-DEM sees the fluid only on the scale of the mesh; the thin films between nearly
touching spheres, where a suspension's extra dissipation lives, are below it. The leading (squeeze)
term of the lubrication force between spheres i, j with surface gap h is

    F_i = -(6π η a*² / h) ((v_i - v_j)·n) n,     a* = a_i a_j / (a_i + a_j),   n = (x_i - x_j)/|x_i - x_j|,

regularised below h_min (also used while the spheres overlap, as Ness & Sun do) and switched off above
h_max. The force acts between particles only (equal and opposite: the particles' total momentum is
unchanged). It is stiff — its relaxation time m/β can be shorter than a coupling interval — so the
driver re-evaluates it every DEM step, inside the DEM's stepping kernel
(:class:`primer.dem.step_forces.StepForces`; the kernel is
:func:`primer.dem.step_forces.squeeze_lubrication_forces`, ``lubrication_forces`` here). Pairs are
taken from the DEM's Verlet list, which holds every pair within r_i + r_j + skin at its last build: the
coupled driver widens the skin by h_max, and the DEM rebuilds the list before a pair it does not hold
can come within h_max (h_max must lie below the skin).
Separations are plain differences x_i - x_j (the rheometer has no periodic box); in a rotationally
periodic sector a slot's partner is the image of j rotated by its slot's m α, as in the DEM's own pair
kernel (:func:`primer.dem.forces.pair_forces`).
"""
from __future__ import annotations

from ..dem.step_forces import squeeze_lubrication_forces as lubrication_forces

__all__ = ["lubrication_forces"]
