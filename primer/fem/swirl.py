"""Torsional (swirl-only) flow v_θ(r, z) in the rheometer: steady (Newton) and transient solvers.

Boundaries: bottom v = 0; top v = rΩ; axis v = 0 (regularity); rim one of
``"free"`` (traction free, τ_rθ = 0: the analytic case, natural in the weak form), ``"wall"``
(stationary cylinder, v = 0: the edge error) or ``"slip"`` (∂v_θ/∂r = 0, the plain "slip" of many
finite-volume set-ups; not the same as traction free since τ_rθ = η (∂v/∂r - v/r)).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property, lru_cache

import numpy as np
from scipy.sparse.linalg import splu
from skfem import Basis, ElementTriP1, ElementTriP2, FacetBasis

from .._validate import finite, positive
from ..rheology import Newtonian
from . import forms
from .mesh import rheometer_mesh
from .newton import newton
from ..trackers import TrackerCollection

RIMS = ("free", "wall", "slip")
ELEMENTS = {1: ElementTriP1, 2: ElementTriP2}


def _check_common(plate, law, shear_rate, omega, order, rim):
    if (shear_rate is None) == (omega is None):
        raise ValueError("give exactly one of shear_rate [1/s] or omega [rad/s]")
    if omega is None:
        omega = plate.angular_velocity(finite("shear_rate", shear_rate, "1/s"))
    omega = finite("omega", omega, "rad/s")
    if order not in ELEMENTS:
        raise ValueError(f"order = {order!r} is not allowed: use 1 (P1) or 2 (P2)")
    if rim not in RIMS:
        raise ValueError(f"rim = {rim!r} is not allowed: use one of {RIMS}")
    if not (hasattr(law, "viscosity") and hasattr(law, "viscosity_derivative")):
        raise ValueError(f"law = {law!r} is not a viscosity law (see primer.rheology)")
    return float(omega)


class SwirlDiscretisation:
    """Mesh, bases and boundary DOFs of the swirl problem (built once, reused across solves)."""

    def __init__(self, plate, mesh="M1", order=2, rim="free", intorder=None, refine=0):
        self.plate, self.order, self.rim = plate, order, rim
        self.mesh = rheometer_mesh(plate, mesh, refine=refine)
        element = ELEMENTS[order]()
        self.intorder = intorder if intorder is not None else 2 * order + 4
        self.basis = Basis(self.mesh, element, intorder=self.intorder)
        self.facet = {name: FacetBasis(self.mesh, element, facets=self.mesh.boundaries[name], intorder=self.intorder + 4)
                      for name in ("top", "bottom", "rim")}
        self.r = self.basis.doflocs[0]
        self.top = self.basis.get_dofs("top").all()
        self.bottom = np.setdiff1d(self.basis.get_dofs("bottom").all(), self.top)
        fixed = [self.top, self.bottom, self.basis.get_dofs("axis").all()]
        if rim == "wall":
            fixed.append(self.basis.get_dofs("rim").all())
        self.fixed = np.unique(np.concatenate(fixed))
        self.free = np.setdiff1d(np.arange(self.basis.N), self.fixed)

    def lifting(self, omega):
        """DOF vector that is rΩ on the top plate and zero elsewhere."""
        x = np.zeros(self.basis.N)
        x[self.top] = omega * self.r[self.top]
        return x

    def viscous_residual(self, law, x):
        F = forms.swirl_viscous_residual.assemble(self.basis, **forms.swirl_fields(self.basis, law, x))
        if self.rim == "slip":
            fb = self.facet["rim"]
            F = F + forms.swirl_slip_residual.assemble(fb, **forms.swirl_fields(fb, law, x))
        return F

    def viscous_jacobian(self, law, x, picard=False):
        """Jacobian of the viscous residual; with ``picard`` the dη/dγ̇ term is dropped."""
        fields = forms.swirl_fields(self.basis, law, x)
        if picard:
            fields["deta"] = np.zeros_like(fields["eta"])
        J = forms.swirl_viscous_jacobian.assemble(self.basis, **fields)
        if self.rim == "slip":
            fb = self.facet["rim"]
            J = J + forms.swirl_slip_jacobian.assemble(fb, **forms.swirl_fields(fb, law, x))
        return J

    def load(self, body_force=None, rim_traction=None, t=None):
        """Load vector ∫ f w r + ∫_rim h w r for callables f(r, z[, t]) [N/m³], h(r, z[, t]) [Pa]."""
        F = np.zeros(self.basis.N)
        for fun, b in ((body_force, self.basis), (rim_traction, self.facet["rim"])):
            if fun is not None:
                r, z = b.global_coordinates()
                values = fun(r, z) if t is None else fun(r, z, t)
                F += forms.swirl_load.assemble(b, f=np.broadcast_to(values, r.shape).copy())
        return F

    def boundary_values(self, dirichlet, t=None):
        """DOF vector with g(r, z[, t]) [m/s] on the Dirichlet DOFs and zero elsewhere."""
        x = np.zeros(self.basis.N)
        r, z = self.basis.doflocs[:, self.fixed]
        x[self.fixed] = dirichlet(r, z) if t is None else dirichlet(r, z, t)
        return x

    @cached_property
    def mass(self):
        """Mass matrix ∫ v w r (density 1)."""
        return forms.swirl_mass.assemble(self.basis, density=1.0)

    def plate_torque(self, law, x, plate="top"):
        """Torque [N m] by the surface integral of Eq 7: 2π ∫ r τ_θz r dr on z = H (or z = 0)."""
        fb = self.facet[plate]
        return 2.0 * np.pi * forms.swirl_torque.assemble(fb, **forms.swirl_fields(fb, law, x))

    def rim_torque(self, law, x, residual_vector):
        """Torque [N m] the fluid puts on the rim cylinder: -2π ∫ R τ_rθ R dz.

        Evaluated so that the discrete balance T_top = T_bottom + T_rim (reaction torques) holds to
        round-off: a rigid rotation v = r has no strain, so Σᵢ Rᵢ rᵢ = 0 over all DOFs. For the wall,
        from the residual at the rim DOFs (the corners belong to the plates); for "slip", from the
        rim term ∫ η v w dz itself (τ_rθ = -η v/R there); zero for the traction-free rim.
        """
        if self.rim == "wall":
            dofs = np.setdiff1d(self.basis.get_dofs("rim").all(), np.concatenate([self.top, self.bottom]))
            return -2.0 * np.pi * float(residual_vector[dofs] @ self.r[dofs])
        if self.rim == "slip":
            fb = self.facet["rim"]
            term = forms.swirl_slip_residual.assemble(fb, **forms.swirl_fields(fb, law, x))
            return 2.0 * np.pi * float(term @ self.r)
        return 0.0

    def reaction_torque(self, residual_vector, plate="top"):
        """Torque [N m] from the residual at the plate's DOFs: 2π Σᵢ Rᵢ rᵢ (top), -2π Σᵢ Rᵢ rᵢ (bottom)."""
        dofs = self.top if plate == "top" else self.bottom
        sign = 1.0 if plate == "top" else -1.0
        return sign * 2.0 * np.pi * float(residual_vector[dofs] @ self.r[dofs])

    def probe(self, x, r, z):
        """Interpolate the DOF vector x at points (r, z) [m]."""
        pts = np.vstack([np.ravel(r), np.ravel(z)])
        return (self.basis.probes(pts) @ x).reshape(np.shape(r))


@dataclass
class SwirlResult:
    """Steady swirl solution. Torques [N m]: ``torque`` by the surface integral of Eq 7 on the top
    plate, ``torque_reaction`` from the discrete residual, ``torque_bottom`` on the fixed plate,
    ``torque_rim`` on the rim (0 when traction free)."""

    torque: float
    torque_reaction: float
    torque_bottom: float
    torque_bottom_reaction: float
    torque_rim: float
    iterations: int
    history: list
    omega: float
    law: object
    discretisation: SwirlDiscretisation = field(repr=False)
    x: np.ndarray = field(repr=False)

    def velocity(self, r, z):
        """v_θ [m/s] at points (r, z) [m]."""
        return self.discretisation.probe(self.x, r, z)

    @property
    def n_dofs(self) -> int:
        return self.discretisation.basis.N


_cached = lru_cache(maxsize=64)(SwirlDiscretisation)


def discretisation(plate, mesh="M1", order=2, rim="free", intorder=None, refine=0) -> SwirlDiscretisation:
    """Cached :class:`SwirlDiscretisation` for named or (nr, nz) meshes (a mesh object is not cached)."""
    if not isinstance(mesh, (str, tuple, list)):
        return SwirlDiscretisation(plate, mesh, order, rim, intorder, refine)
    return _cached(plate, mesh if isinstance(mesh, str) else tuple(mesh), order, rim, intorder, refine)


def solve_swirl(plate, law=None, shear_rate=None, *, omega=None, mesh="M1", order=2, rim="free",
                refine=0, intorder=None, initial=None, tol=1e-10, max_iterations=20,
                body_force=None, rim_traction=None, dirichlet=None, linearisation="newton") -> SwirlResult:
    """Steady torsional flow by Newton's method; returns torques and the field.

    plate: :class:`primer.ParallelPlate`; law: viscosity law (default water, η = 1e-3 Pa s);
    shear_rate: rim shear rate γ̇_R [1/s] (or ``omega`` [rad/s]); mesh: "M1"–"M3", (nr, nz) or a
    MeshTri; order: 1 or 2; rim: "free" | "wall" | "slip"; initial: Newton's start, "torsional"
    (Eq 6 inside, exact for the free rim; the default for the rheometer's own data), "lifting"
    (boundary data, zero inside; the default when ``dirichlet`` is given) or a DOF vector;
    tol: Newton's relative update.
    body_force f(r, z) [N/m³], rim_traction h(r, z) [Pa] (τ_rθ on the rim) and dirichlet g(r, z)
    [m/s] (replaces rΩ on every Dirichlet DOF) are data for manufactured solutions; the torques
    then still integrate the computed field. linearisation: "newton" (default) or "picard" (the
    viscosity frozen at the last iterate, dη/dγ̇ dropped: linear convergence, slow for small n).
    """
    law = Newtonian() if law is None else law
    omega = _check_common(plate, law, shear_rate, omega, order, rim)
    d = discretisation(plate, mesh, order, rim, intorder, refine)
    x0 = d.lifting(omega) if dirichlet is None else d.boundary_values(dirichlet)
    if initial is None:
        initial = "torsional" if dirichlet is None else "lifting"
    if isinstance(initial, str):
        if initial not in ("torsional", "lifting"):
            raise ValueError(f"initial = {initial!r} is not allowed: use 'torsional', 'lifting' or a DOF vector")
        if initial == "torsional":
            x0[d.free] = omega * d.r[d.free] * d.basis.doflocs[1, d.free] / plate.gap
    elif initial is not None:
        x0[d.free] = np.asarray(initial)[d.free]
    if linearisation not in ("newton", "picard"):
        raise ValueError(f"linearisation = {linearisation!r} is not allowed: use 'newton' or 'picard'")
    load = d.load(body_force, rim_traction) if (body_force or rim_traction) else 0.0
    x, report = newton(x0, d.free, lambda x: d.viscous_residual(law, x) - load,
                       lambda x: d.viscous_jacobian(law, x, picard=linearisation == "picard"),
                       tol=tol, max_iterations=max_iterations, line_search=linearisation == "newton")
    F = d.viscous_residual(law, x) - load
    return SwirlResult(
        torque=d.plate_torque(law, x, "top"), torque_reaction=d.reaction_torque(F, "top"),
        torque_bottom=d.plate_torque(law, x, "bottom"), torque_bottom_reaction=d.reaction_torque(F, "bottom"),
        torque_rim=d.rim_torque(law, x, F),
        iterations=report.iterations, history=report.history, omega=omega, law=law, discretisation=d, x=x)


# --- transient -------------------------------------------------------------------------------------

@dataclass
class TransientResult:
    """Time history of a swirl run: times [s], top/bottom plate torques [N m] (Eq 7), final field."""

    times: np.ndarray
    torque: np.ndarray
    torque_bottom: np.ndarray
    scheme: str
    dt: float
    discretisation: SwirlDiscretisation = field(repr=False)
    x: np.ndarray = field(repr=False)
    snapshots: dict = field(default_factory=dict, repr=False)

    def velocity(self, r, z):
        return self.discretisation.probe(self.x, r, z)


SCHEMES = ("BE", "CN", "BDF2")


def solve_swirl_transient(plate, law=None, shear_rate=None, *, omega=None, density=1000.0, t_end, dt,
                          scheme="CN", ramp_time=0.0, mesh="M3", order=2, rim="free", refine=0,
                          intorder=None, snapshot_times=(), tracker=None, body_force=None,
                          rim_traction=None, dirichlet=None, initial=None, damped_steps=None) -> TransientResult:
    """Spin-up from rest: the top plate starts at t = 0 and the fluid follows.

    The plate speed is Ω·g(t) with g = 1 (impulsive start, ``ramp_time = 0``: the boundary data jump
    at t = 0) or the smooth ramp g(t) = 1 - exp(-(t/ramp_time)²), which starts from rest with zero
    slope (the data the order-in-time studies need). Schemes: "BE" (backward Euler, order 1), "CN" (Crank–Nicolson, order 2, undamped),
    "BDF2" (order 2, damped; its first step is CN). density ρ [kg/m³], t_end, dt [s].
    ``tracker``: a :class:`primer.trackers.Tracker` (or a callable ``f(t, x)``), told every step's
    iterate x (initialize / handle / finalize).
    Manufactured-solution data: body_force f(r, z, t) [N/m³], rim_traction h(r, z, t) [Pa],
    dirichlet g(r, z, t) [m/s] (replaces the plate speed on every Dirichlet DOF), initial v₀(r, z).
    Sources are sampled at the scheme's own times (θ-weighted for CN, at t_{n+1} for BE and BDF2).
    damped_steps: how many first steps are taken as two backward-Euler half steps (Rannacher's
    start; default 2 for an impulsive start with CN or BDF2, 0 otherwise). Keeps second order for the
    impulsive start, whose boundary data jump at t = 0; set 0 to see CN's undamped error.
    """
    law = Newtonian() if law is None else law
    omega = _check_common(plate, law, shear_rate, omega, order, rim)
    positive("density", density, "kg/m^3"), positive("t_end", t_end, "s"), positive("dt", dt, "s")
    if scheme not in SCHEMES:
        raise ValueError(f"scheme = {scheme!r} is not allowed: use one of {SCHEMES}")
    n_steps = int(round(t_end / dt))
    if abs(n_steps * dt - t_end) > 1e-9 * t_end or n_steps < 1:
        raise ValueError(f"t_end = {t_end!r} s must be a whole number (≥ 1) of steps dt = {dt!r} s")
    if damped_steps is None:
        damped_steps = 2 if (ramp_time <= 0 and scheme != "BE" and dirichlet is None and initial is None) else 0
    d = discretisation(plate, mesh, order, rim, intorder, refine)
    M = density * d.mass
    ramp = (lambda t: 1.0) if ramp_time <= 0 else (lambda t: -np.expm1(-(t / ramp_time) ** 2))
    free = d.free
    linear = isinstance(law, Newtonian)
    K = d.viscous_jacobian(law, np.zeros(d.basis.N)) if linear else None
    factor_cache = {}

    has_load = body_force is not None or rim_traction is not None
    load = (lambda t: d.load(body_force, rim_traction, t)) if has_load else (lambda t: 0.0)

    def step(x_old, x_older, t_new, kind, h):
        x = d.lifting(omega * ramp(t_new)) if dirichlet is None else d.boundary_values(dirichlet, t_new)
        if kind == "BE":
            a, b, c, theta = 1.0 / h, -1.0 / h, 0.0, 1.0
        elif kind == "CN":
            a, b, c, theta = 1.0 / h, -1.0 / h, 0.0, 0.5
        else:  # BDF2
            a, b, c, theta = 1.5 / h, -2.0 / h, 0.5 / h, 1.0
        history = M @ (b * x_old + c * x_older)
        if theta < 1.0:
            history = history + (1.0 - theta) * (K @ x_old if linear else d.viscous_residual(law, x_old))
        if has_load:
            history = history - theta * load(t_new) - ((1.0 - theta) * load(t_new - h) if theta < 1.0 else 0.0)
        if linear:
            key = (kind, h)
            if key not in factor_cache:
                factor_cache[key] = splu((a * M + theta * K)[free][:, free].tocsc())
            rhs = -(history + (a * M + theta * K) @ x)[free]
            x[free] = factor_cache[key].solve(rhs)
            return x
        x[free] = x_old[free]
        x, _ = newton(x, free, lambda y: a * (M @ y) + history + theta * d.viscous_residual(law, y),
                      lambda y: a * M + theta * d.viscous_jacobian(law, y), tol=1e-12, max_iterations=30)
        return x

    times = [0.0]
    x = np.zeros(d.basis.N)
    if initial is not None:
        x = initial(*d.basis.doflocs).astype(float)
    torques, torques_bottom = [d.plate_torque(law, x, "top")], [d.plate_torque(law, x, "bottom")]
    snapshots = {}
    wanted = sorted(snapshot_times)
    x_prev = x
    trackers = TrackerCollection([tracker])
    trackers.initialize(0.0, x)
    try:
        for k in range(1, n_steps + 1):
            t = k * dt
            if k <= damped_steps:
                # Rannacher start: each of the first steps as two backward-Euler half steps, which damp
                # the incompatible (impulsive) data that CN would carry on as an undamped oscillation
                x_half = step(x, x, t - 0.5 * dt, "BE", 0.5 * dt)
                x_new = step(x_half, x_half, t, "BE", 0.5 * dt)
            else:
                kind = "CN" if (scheme == "BDF2" and k == 1) else scheme   # BDF2 needs two past states
                x_new = step(x, x_prev, t, kind, dt)
            x_prev, x = x, x_new
            times.append(t)
            torques.append(d.plate_torque(law, x, "top"))
            torques_bottom.append(d.plate_torque(law, x, "bottom"))
            while wanted and wanted[0] <= t + 1e-12 * t_end:
                snapshots[wanted.pop(0)] = x.copy()
            trackers.handle(t, x)
    finally:
        trackers.finalize(times[-1], x)
    return TransientResult(np.array(times), np.array(torques), np.array(torques_bottom), scheme, dt, d, x, snapshots)
