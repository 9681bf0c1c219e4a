"""The records the DEM kernels receive: a few NamedTuples of arrays and numbers instead of dozens of
positional arguments (numba passes a NamedTuple to a jitted function as one typed argument).

* :class:`Particles` — what every particle carries (structure of arrays, SI units);
* :class:`PairList` — the half Verlet list in CSR form with its per-slot contact state;
* :class:`Walls` — the wall contacts of every particle and the walls' parameters;
* :class:`Box` — the domain's box, its cell grid and periodicity, the sector's rotations;
* :class:`External` — forces applied from outside the contacts (a fluid, gravity).

The contact law's record is :class:`~primer.dem.submodels.ContactModel`. A kernel with a ``prange`` loop
unpacks the arrays it needs before the loop (a function inlined into a ``prange`` body must not read
its arrays out of a record: numba 0.68 can then drop the function's writes).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np


class Particles(NamedTuple):
    """Per particle: ``pos``, ``vel``, ``omg``, ``force``, ``torque`` (N, 3) [m, m/s, rad/s, N, N m] —
    force and torque of the last step —, ``radius``, ``mass``, ``inv_mass``, ``inv_inertia`` (N,)
    [m, kg, 1/kg, 1/(kg m^2)]."""

    pos: np.ndarray
    vel: np.ndarray
    omg: np.ndarray
    force: np.ndarray
    torque: np.ndarray
    radius: np.ndarray
    mass: np.ndarray
    inv_mass: np.ndarray
    inv_inertia: np.ndarray


class PairList(NamedTuple):
    """The half Verlet list: ``start`` (N + 1,) the CSR row pointer, ``first`` (P,) and ``second`` (P,)
    the members of each slot, ``image`` (P,) int8 the sector image code of the partner (empty outside a
    sector); per slot ``flag`` (1 contact, 2 damping window only, 0 none), ``hist`` (P, H) the contact
    history (H = :attr:`~primer.dem.submodels.ContactModel.history`) and ``ft`` (P, 6) the force on
    the first member [N] and tq = -n x F_t [N]. The pair pass's chunks
    (:func:`~primer.dem.neighbours.chunk_windows`): ``chunk_lo`` (C,), ``chunk_offset`` (C + 1,), ``chunk_mask`` (N,) uint64, and ``acc`` (A, 6) the
    accumulator of their windows (force [N] and torque [N m]; zero between steps)."""

    start: np.ndarray
    first: np.ndarray
    second: np.ndarray
    image: np.ndarray
    flag: np.ndarray
    hist: np.ndarray
    ft: np.ndarray
    chunk_lo: np.ndarray
    chunk_offset: np.ndarray
    chunk_mask: np.ndarray
    acc: np.ndarray


class Walls(NamedTuple):
    """Wall contacts: ``flag`` (N, W), ``hist`` (N, W, H) and ``force`` (N, W, 3) per particle and wall
    (bottom, top, rim); ``params`` the walls' parameters and ``active`` their flags
    (:meth:`~primer.dem.walls.Domain.wall_params`, :meth:`~primer.dem.walls.Domain.wall_flags`); ``model``
    the composed contact law of particle–wall contacts (:class:`~primer.dem.submodels.ContactModel`: the
    pairs' law, or one with the walls' own friction, as LIGGGHTS's per-type-pair coefficients give)."""

    flag: np.ndarray
    hist: np.ndarray
    force: np.ndarray
    params: np.ndarray
    active: np.ndarray
    model: object


class Box(NamedTuple):
    """The domain: ``lo``, ``hi``, ``length`` (3,) [m], ``periodic`` (3,) int; the cell grid ``cell``
    (3,) [m] and ``ncell`` (3,) int; ``sectors`` k of a rotationally periodic wedge (0: none), ``rot``
    (k, 2) its rotation table, ``reach`` [m] the list's largest cut-off, ``skin`` [m]."""

    lo: np.ndarray
    hi: np.ndarray
    length: np.ndarray
    periodic: np.ndarray
    cell: np.ndarray
    ncell: np.ndarray
    sectors: int
    rot: np.ndarray
    reach: float
    skin: float


class External(NamedTuple):
    """Non-contact forces: ``force``, ``torque`` (N, 3) [N, N m] added every step (read only if
    ``has_force``), ``gravity`` (3,) [m/s^2] (read only if ``has_gravity``)."""

    force: np.ndarray
    torque: np.ndarray
    has_force: int
    gravity: np.ndarray
    has_gravity: int
