r"""External forces re-evaluated at every DEM step inside the stepping kernel.

A fluid coupling hands the DEM a force per particle for a whole coupling interval. Two parts of it change
faster than the interval and must follow the particles step by step: the drag against a held fluid
field, and the squeeze lubrication between nearly touching particles (stiff: its relaxation time m/β
can be shorter than a coupling interval). :class:`StepForces` carries what they need, and
:func:`~primer.dem.integrate.run_steps` evaluates, at the start of every step (positions x(t),
velocities v(t)),

    F_ext,i = F_base,i + β_i (u_i − v_i) + Σ_j F^lub_ij (+ Σ_walls F^lub_iw),

with F^lub either the squeeze force of :func:`squeeze_lubrication_forces` (the law of
:mod:`primer.coupling.lubrication`, lesson 9) or, with :data:`LUBRICATION_FULL`, the whole singular
lubrication of :mod:`primer.dem.lubrication` — squeeze, shear and rotation between every pair
(:func:`~primer.dem.lubrication.pair_lubrication`) and between each particle and the plates and rim
(:func:`~primer.dem.lubrication.wall_lubrication`), forces and torques (:func:`full_lubrication`).
Evaluating them here rather than from Python between one-step calls changes no arithmetic (the same
operations in the same order: bit-identical on the full disk, ``tests/test_dem_step_forces.py``) and
removes one Python call per DEM step.

SI units: forces [N], drag coefficients β [kg/s], velocities [m/s], viscosity [Pa s], gaps [m].
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from .lubrication import pair_lubrication, pair_squeeze_leading, wall_lubrication
from .neighbours import _min_image
from .walls import N_WALLS, WALL_TOP, wall_geometry

LUBRICATION_SQUEEZE = 0
"""The leading squeeze term between pairs only (:mod:`primer.coupling.lubrication`, lesson 9)."""
LUBRICATION_FULL = 1
"""Squeeze, shear and rotation between pairs and between particles and walls, forces and torques."""
LUBRICATION_MODELS = {"squeeze": LUBRICATION_SQUEEZE, "full": LUBRICATION_FULL}


class StepForces(NamedTuple):
    """What :func:`~primer.dem.integrate.run_steps` needs to re-evaluate the external force every step.

    ``base`` (N, 3) [N]: held over the call (pressure, stress, buoyancy; or the whole held fluid force);
    ``drag_coefficient`` (N,) [kg/s] and ``fluid_velocity`` (N, 3) [m/s] (Cartesian): the linear drag
    β (u − v), absent if empty; ``lubrication`` [η (Pa s), h_min (m), h_max (m), model]: the lubrication
    force (model :data:`LUBRICATION_SQUEEZE` or :data:`LUBRICATION_FULL`), absent if empty;
    ``wall_load`` (3, 4): written by every evaluation of the full model, the lubrication load on the
    bottom, top and rim walls — force [N] x3 and torque about the z axis [N m]. In a sector the rows of
    ``base`` and ``fluid_velocity`` are turned with the particles that a list rebuild folds back into the
    wedge (so, like the state, they may come back rotated)."""

    base: np.ndarray
    drag_coefficient: np.ndarray
    fluid_velocity: np.ndarray
    lubrication: np.ndarray
    wall_load: np.ndarray

    @classmethod
    def none(cls) -> "StepForces":
        """No per-step force: the external force of the state is held (the default)."""
        return cls(np.zeros((0, 3)), np.zeros(0), np.zeros((0, 3)), np.zeros(0), np.zeros((N_WALLS, 4)))

    @classmethod
    def make(cls, base, drag_coefficient=None, fluid_velocity=None, viscosity=0.0, h_min=0.0,
             h_max=0.0, model="squeeze") -> "StepForces":
        """Checked record: ``base`` (N, 3) [N]; a drag needs both ``drag_coefficient`` (N,) [kg/s, ≥ 0]
        and ``fluid_velocity`` (N, 3) [m/s]; lubrication is on for ``viscosity`` > 0 [Pa s] with
        0 < ``h_min`` < ``h_max`` [m], ``model`` "squeeze" or "full" (:data:`LUBRICATION_MODELS`)."""
        base = np.ascontiguousarray(base, float).copy()
        if base.ndim != 2 or base.shape[1] != 3:
            raise ValueError(f"base has shape {base.shape}: it must be (N, 3)")
        n = base.shape[0]
        if (drag_coefficient is None) != (fluid_velocity is None):
            raise ValueError("drag_coefficient and fluid_velocity go together: give both or neither")
        if drag_coefficient is None:
            beta, u = np.zeros(0), np.zeros((0, 3))
        else:
            beta = np.ascontiguousarray(drag_coefficient, float).reshape(-1).copy()
            u = np.ascontiguousarray(fluid_velocity, float).copy()
            if beta.shape != (n,) or u.shape != (n, 3):
                raise ValueError(f"drag_coefficient {beta.shape} and fluid_velocity {u.shape} must be ({n},) "
                                 f"and ({n}, 3)")
            if not np.all(beta >= 0):
                raise ValueError(f"drag_coefficient = {float(beta[~(beta >= 0)][0])!r} kg/s is not allowed: it "
                                 "must lie in [0, inf)")
        if not viscosity >= 0:
            raise ValueError(f"viscosity = {viscosity!r} Pa s is not allowed: it must lie in [0, inf)")
        if model not in LUBRICATION_MODELS:
            raise ValueError(f"model = {model!r} is not allowed: use one of {tuple(LUBRICATION_MODELS)}")
        lub = np.zeros(0)
        if viscosity > 0:
            if not 0 < h_min < h_max:
                raise ValueError(f"h_min = {h_min!r} m, h_max = {h_max!r} m are not allowed: 0 < h_min < h_max")
            lub = np.array([float(viscosity), float(h_min), float(h_max), float(LUBRICATION_MODELS[model])])
        return cls(base, beta, u, lub, np.zeros((N_WALLS, 4)))

    @property
    def active(self) -> bool:
        return self.base.shape[0] > 0


@njit(cache=True, inline="always")
def _slot_partner(s, pos, nb_j, nb_m, nsec, rot):
    """Slot s's partner: (j, m, cos, sin of m α, x, y of j's image) — in a sector (``nsec`` = k > 0) j rotated
    by ``rot[nb_m[s]]``, elsewhere j itself (m = 0)."""
    j = nb_j[s]
    xj, yj = pos[j, 0], pos[j, 1]
    c, sn, m = 1.0, 0.0, 0
    if nsec:
        m = nb_m[s]
        if m != 0:
            c, sn = rot[m, 0], rot[m, 1]
            xj, yj = c * xj - sn * yj, sn * xj + c * yj
    return j, m, c, sn, xj, yj


@njit(cache=True)
def squeeze_lubrication_forces(pos, vel, radius, nb_start, nb_j, viscosity, h_min, h_max, out, nsec, rot, nb_m):
    """Add the squeeze lubrication force of every listed pair to ``out`` (N, 3) [N]; returns the pair count.

    F_i = −(6π η a*² / max(h, h_min)) ((v_i − v_j)·n) n for surface gaps h < ``h_max`` [m]
    (:func:`~primer.dem.lubrication.pair_squeeze_leading`; :mod:`primer.coupling.lubrication`), j receiving
    the opposite force. In a sector (``nsec`` = k > 0)
    slot s's partner is nb_j[s] rotated by (cos, sin) = ``rot[nb_m[s]]``."""
    n = pos.shape[0]
    count = 0
    for i in range(n):
        for s in range(nb_start[i], nb_start[i + 1]):
            j, m, c, sn, xj, yj = _slot_partner(s, pos, nb_j, nb_m, nsec, rot)
            vxj, vyj = vel[j, 0], vel[j, 1]
            if m != 0:
                vxj, vyj = c * vxj - sn * vyj, sn * vxj + c * vyj
            dx = pos[i, 0] - xj
            dy = pos[i, 1] - yj
            dz = pos[i, 2] - pos[j, 2]
            dist = math.sqrt(dx * dx + dy * dy + dz * dz)
            h = dist - radius[i] - radius[j]
            if h >= h_max or dist == 0.0:
                continue
            h = max(h, h_min)
            nx, ny, nz = dx / dist, dy / dist, dz / dist
            vn = (vel[i, 0] - vxj) * nx + (vel[i, 1] - vyj) * ny + (vel[i, 2] - vel[j, 2]) * nz
            f = -pair_squeeze_leading(viscosity, radius[i], radius[j], h) * vn
            fx, fy, fz = f * nx, f * ny, f * nz
            out[i, 0] += fx
            out[i, 1] += fy
            out[i, 2] += fz
            if not (j == i and 2 * m == nsec):
                # the image's force rotated back by -m α onto j
                out[j, 0] -= c * fx + sn * fy
                out[j, 1] -= c * fy - sn * fx
                out[j, 2] -= fz
            count += 1
    return count


@njit(cache=True)
def full_lubrication(pos, vel, omg, radius, nb_start, nb_j, nb_m, nsec, rot, length, periodic, wp, wflags,
                     viscosity, h_min, h_max, fout, tout, wall_load):
    """Add the full singular lubrication to ``fout``, ``tout`` (N, 3) [N, N m]: every listed pair by
    :func:`~primer.dem.lubrication.pair_lubrication` (partner j's image in a sector, the nearest image in
    a periodic box), every particle and wall of ``wflags`` (bottom, top, rim) by
    :func:`~primer.dem.lubrication.wall_lubrication` (the top plate turning at ``wp[3]`` [rad/s] or
    sliding at ``wp[1:3]``). Sets ``wall_load`` (3, 4) to what the walls receive: −F [N] and the torque
    about the z axis −(x × F + T)_z [N m] (of the wedge, in a sector). Returns the number of pairs."""
    n = pos.shape[0]
    count = 0
    for i in range(n):
        ai = radius[i]
        for s in range(nb_start[i], nb_start[i + 1]):
            j, m, c, sn, xj, yj = _slot_partner(s, pos, nb_j, nb_m, nsec, rot)
            dx = _min_image(pos[i, 0] - xj, length[0], periodic[0])
            dy = _min_image(pos[i, 1] - yj, length[1], periodic[1])
            dz = pos[i, 2] - pos[j, 2]
            cut = ai + radius[j] + h_max
            if dx * dx + dy * dy + dz * dz >= cut * cut:
                continue
            vxj, vyj = vel[j, 0], vel[j, 1]
            wxj, wyj = omg[j, 0], omg[j, 1]
            if m != 0:
                vxj, vyj = c * vxj - sn * vyj, sn * vxj + c * vyj
                wxj, wyj = c * wxj - sn * wyj, sn * wxj + c * wyj
            f, ti, tj = pair_lubrication((dx, dy, dz), (vel[i, 0] - vxj, vel[i, 1] - vyj, vel[i, 2] - vel[j, 2]),
                                         (omg[i, 0], omg[i, 1], omg[i, 2]), (wxj, wyj, omg[j, 2]), ai, radius[j],
                                         viscosity, h_min, h_max)
            for k in range(3):
                fout[i, k] += f[k]
                tout[i, k] += ti[k]
            if not (j == i and 2 * m == nsec):
                # the image's force and torque rotated back by -m α onto j
                fout[j, 0] -= c * f[0] + sn * f[1]
                fout[j, 1] -= c * f[1] - sn * f[0]
                fout[j, 2] -= f[2]
                tout[j, 0] += c * tj[0] + sn * tj[1]
                tout[j, 1] += c * tj[1] - sn * tj[0]
                tout[j, 2] += tj[2]
            count += 1
    for w in range(N_WALLS):
        for k in range(4):
            wall_load[w, k] = 0.0
    for i in range(n):
        a = radius[i]
        for w in range(N_WALLS):
            if wflags[w] == 0:
                continue
            ov, nx, ny, nz, cx, cy, cz, vwx, vwy, vwz = wall_geometry(w, pos[i, 0], pos[i, 1], pos[i, 2], a, wp)
            h = -ov
            if h >= h_max:
                continue
            om = wp[3] if w == WALL_TOP else 0.0
            f, t = wall_lubrication((nx, ny, nz), h, (vel[i, 0] - vwx, vel[i, 1] - vwy, vel[i, 2] - vwz),
                                    (omg[i, 0], omg[i, 1], omg[i, 2]), (0.0, 0.0, om), a, viscosity, h_min, h_max)
            for k in range(3):
                fout[i, k] += f[k]
                tout[i, k] += t[k]
                wall_load[w, k] -= f[k]
            wall_load[w, 3] -= pos[i, 0] * f[1] - pos[i, 1] * f[0] + t[2]
    return count


@njit(cache=True)
def apply_step_forces(sf, scratch, tscratch, pos, vel, omg, radius, nb_start, nb_j, nb_m, nsec, rot, length, periodic,
                      wp, wflags, force, torque, ext_force, ext_torque):
    """Set the external force of this step from ``sf`` (:class:`StepForces`) at the current positions and
    velocities, updating the stored total force of t by the change (as
    :meth:`~primer.dem.simulation.Simulation.step` does for a new external force): ``force += new −
    ext_force``, ``ext_force = new``; with the full lubrication also the external torque (the
    lubrication torques; the base has none). ``scratch``, ``tscratch`` (N, 3) hold the new force and
    torque."""
    n = pos.shape[0]
    drag = sf.drag_coefficient.shape[0] > 0
    beta = sf.drag_coefficient
    u = sf.fluid_velocity
    base = sf.base
    for i in range(n):
        for k in range(3):
            if drag:
                scratch[i, k] = beta[i] * (u[i, k] - vel[i, k]) + base[i, k]
            else:
                scratch[i, k] = base[i, k]
    lub = sf.lubrication
    full = lub.shape[0] > 0 and lub[3] == LUBRICATION_FULL
    if full:
        for i in range(n):
            for k in range(3):
                tscratch[i, k] = 0.0
        full_lubrication(pos, vel, omg, radius, nb_start, nb_j, nb_m, nsec, rot, length, periodic, wp, wflags,
                         lub[0], lub[1], lub[2], scratch, tscratch, sf.wall_load)
    elif lub.shape[0] > 0:
        squeeze_lubrication_forces(pos, vel, radius, nb_start, nb_j, lub[0], lub[1], lub[2], scratch, nsec, rot,
                                   nb_m)
    for i in range(n):
        for k in range(3):
            force[i, k] += scratch[i, k] - ext_force[i, k]
            ext_force[i, k] = scratch[i, k]
    if full:
        for i in range(n):
            for k in range(3):
                torque[i, k] += tscratch[i, k] - ext_torque[i, k]
                ext_torque[i, k] = tscratch[i, k]
