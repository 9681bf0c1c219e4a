"""Structure-of-arrays particle state, checkpoints (``.npz``) and VTK output.

Every per-particle quantity is its own contiguous array (``(N,)`` or ``(N, 3)``), every per-pair
quantity is indexed by the slot of the CSR Verlet list. SI units throughout: m, m/s, rad/s, kg, N, N m.
A checkpoint stores *everything* the step needs (including the Verlet list, contact history and the
forces of the last step), so a restarted run continues bit-identically.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from pathlib import Path

import numpy as np

from .walls import N_WALLS

__all__ = ["State", "write_vtk"]


def _empty_pairs(npairs: int = 0):
    return dict(pair_flag=np.zeros(npairs, np.uint8), pair_hist=np.zeros((npairs, 3)),
                pair_ft=np.zeros((npairs, 6)))


@dataclass
class State:
    """DEM state. Create with :meth:`from_positions`."""

    pos: np.ndarray            # (N, 3) centre positions [m]
    vel: np.ndarray            # (N, 3) velocities [m/s]
    omg: np.ndarray            # (N, 3) angular velocities [rad/s]
    radius: np.ndarray         # (N,) radii [m]
    mass: np.ndarray           # (N,) masses [kg]
    ids: np.ndarray            # (N,) permanent particle ids
    force: np.ndarray = None   # (N, 3) total force of the last step [N]
    torque: np.ndarray = None  # (N, 3) total torque of the last step [N m]
    ext_force: np.ndarray = None   # (N, 3) external force added every step (e.g. fluid) [N]
    ext_torque: np.ndarray = None  # (N, 3) external torque [N m]
    wall_flag: np.ndarray = None   # (N, 3) bottom/top/rim wall: 1 in contact, 2 damping window only
    wall_hist: np.ndarray = None   # (N, 3, 3) tangential history of wall contacts [m]
    wall_force: np.ndarray = None  # (N, 3, 3) wall contact force on the particle [N]
    nb_start: np.ndarray = None    # (N+1,) CSR row pointer of the half Verlet list
    nb_j: np.ndarray = None        # (P,) second member of each pair slot
    nb_m: np.ndarray = None        # (P,) int8, sector only (else empty): partner = nb_j's image rotated m alpha
    pair_i: np.ndarray = None      # (P,) first member of each pair slot (neighbours.pair_first_index)
    pair_flag: np.ndarray = None   # (P,) 1 in contact, 2 inside the damping window only, 0 no force
    pair_hist: np.ndarray = None   # (P, 3) tangential history [m]
    pair_ft: np.ndarray = None     # (P, 6) contact force on i [N] and tq = -n x F_t [N]
    time: float = 0.0              # [s]
    list_travel: float = 0.0       # bound on any particle's displacement since the list build [m]
    step: int = 0
    list_built: bool = False
    meta: dict = field(default_factory=dict)

    @classmethod
    def from_positions(cls, pos, radius, density: float, vel=None, omg=None) -> "State":
        """State of solid spheres of ``density`` [kg/m^3] at ``pos`` [m] with ``radius`` [m]."""
        pos = np.ascontiguousarray(pos, dtype=float).reshape(-1, 3)
        n = pos.shape[0]
        radius = np.broadcast_to(np.asarray(radius, float), (n,)).copy()
        if np.any(~np.isfinite(radius)) or np.any(radius <= 0):
            bad = float(radius[~(np.isfinite(radius) & (radius > 0))][0])
            raise ValueError(f"radius={bad!r} is outside the allowed range (0, inf) m")
        if not (np.isfinite(density) and density > 0):
            raise ValueError(f"density={density!r} is outside the allowed range (0, inf) kg/m^3")
        mass = 4.0 / 3.0 * np.pi * radius**3 * density
        z3 = lambda a: np.zeros((n, 3)) if a is None else np.ascontiguousarray(a, float).reshape(n, 3).copy()
        return cls(pos=pos.copy(), vel=z3(vel), omg=z3(omg), radius=radius, mass=mass,
                   ids=np.arange(n, dtype=np.int64), force=np.zeros((n, 3)), torque=np.zeros((n, 3)),
                   ext_force=np.zeros((n, 3)), ext_torque=np.zeros((n, 3)),
                   wall_flag=np.zeros((n, N_WALLS), np.uint8), wall_hist=np.zeros((n, N_WALLS, 3)),
                   wall_force=np.zeros((n, N_WALLS, 3)), nb_start=np.zeros(n + 1, np.int64),
                   nb_j=np.zeros(0, np.int64), nb_m=np.zeros(0, np.int8), pair_i=np.zeros(0, np.int32),
                   **_empty_pairs())

    @property
    def n(self) -> int:
        return self.pos.shape[0]

    @property
    def inv_mass(self) -> np.ndarray:
        return 1.0 / self.mass

    @property
    def inertia(self) -> np.ndarray:
        """Moments of inertia of solid spheres, 2/5 m r^2 [kg m^2]."""
        return 0.4 * self.mass * self.radius**2

    @property
    def pair_force(self) -> np.ndarray:
        """(P, 3) view: contact force on the first member of each pair slot [N]."""
        return self.pair_ft[:, :3]

    @property
    def pair_tq(self) -> np.ndarray:
        """(P, 3) view: -n x F_t of each pair slot [N]."""
        return self.pair_ft[:, 3:]

    def permute(self, order: np.ndarray) -> None:
        """Reorder particles (only before the Verlet list exists: pair slots refer to indices)."""
        if self.list_built:
            raise RuntimeError("permute() must be called before the first step")
        for name in ("pos", "vel", "omg", "radius", "mass", "ids", "force", "torque", "ext_force",
                     "ext_torque", "wall_flag", "wall_hist", "wall_force"):
            setattr(self, name, np.ascontiguousarray(getattr(self, name)[order]))

    # ---------------------------------------------------------------- checkpoints
    def save(self, path) -> Path:
        """Write every array and scalar to ``path`` (.npz)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        data = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "meta"}
        data["meta_json"] = np.array(__import__("json").dumps(self.meta))
        np.savez(path, **data)
        return path

    @classmethod
    def load(cls, path) -> "State":
        """Read a checkpoint written by :meth:`save`."""
        import json
        with np.load(path, allow_pickle=False) as z:
            kw = {}
            for f in fields(cls):
                if f.name == "meta":
                    continue
                if f.name == "nb_m" and f.name not in z.files:
                    kw[f.name] = np.zeros(0, np.int8)      # written before sectors existed
                    continue
                a = z[f.name]
                if f.name in ("time", "list_travel"):
                    kw[f.name] = float(a)
                elif f.name == "step":
                    kw[f.name] = int(a)
                elif f.name == "list_built":
                    kw[f.name] = bool(a)
                else:
                    kw[f.name] = np.ascontiguousarray(a)
            kw["meta"] = json.loads(str(z["meta_json"]))
        return cls(**kw)

    def contact_counts(self) -> np.ndarray:
        """Number of particle–particle + particle–wall contacts of each particle."""
        cnt = (self.wall_flag == 1).sum(axis=1).astype(np.int64)
        if self.nb_j.size:
            on = self.pair_flag == 1
            cnt += np.bincount(self.pair_i[on], minlength=self.n) + np.bincount(self.nb_j[on], minlength=self.n)
        return cnt


def write_vtk(state: State, path) -> Path:
    """Legacy-VTK (binary, POLYDATA) file of the particles: points plus ``id``, ``radius``,
    ``velocity`` [m/s], ``omega`` [rad/s], ``contacts``. Opens in ParaView (use a Glyph filter with
    the ``radius`` array as scale)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    n = state.n
    with open(path, "wb") as f:
        w = lambda s: f.write(s.encode("ascii"))
        w("# vtk DataFile Version 3.0\nprimer.dem particles\nBINARY\nDATASET POLYDATA\n")
        w(f"POINTS {n} double\n")
        f.write(np.ascontiguousarray(state.pos, ">f8").tobytes())
        w(f"\nVERTICES {n} {2 * n}\n")
        f.write(np.column_stack([np.ones(n, np.int64), np.arange(n)]).astype(">i4").tobytes())
        w(f"\nPOINT_DATA {n}\n")
        w("SCALARS id int 1\nLOOKUP_TABLE default\n")
        f.write(state.ids.astype(">i4").tobytes())
        w("\nSCALARS radius double 1\nLOOKUP_TABLE default\n")
        f.write(state.radius.astype(">f8").tobytes())
        w("\nSCALARS contacts int 1\nLOOKUP_TABLE default\n")
        f.write(state.contact_counts().astype(">i4").tobytes())
        w("\nVECTORS velocity double\n")
        f.write(np.ascontiguousarray(state.vel, ">f8").tobytes())
        w("\nVECTORS omega double\n")
        f.write(np.ascontiguousarray(state.omg, ">f8").tobytes())
        w("\n")
    return path
