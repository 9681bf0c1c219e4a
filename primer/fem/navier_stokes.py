"""Steady axisymmetric Navier–Stokes with swirl, u = (u_r, u_θ, u_z), p; Taylor–Hood P2/P1; Newton.

Inertia makes the flow three-component: the centrifugal term -ρu_θ²/r drives fluid outwards near the
spinning plate and inwards near the fixed one (the secondary flow). Boundaries: bottom no-slip; top
u = (0, rΩ, 0); axis u_r = u_θ = 0 (regularity, u_z free); rim ``"free"`` = flat free surface
(u_r = 0, zero shear tractions τ_rθ = τ_rz = 0) or ``"wall"`` (stationary cylinder, u = 0). The
pressure is fixed to 0 at the bottom of the axis (it is otherwise defined up to a constant).

Open for extra terms: subclass :class:`NavierStokesDiscretisation` and extend ``residual`` /
``jacobian`` (the coupled CFD-DEM adds a void fraction and a drag source this way).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property, lru_cache

import numpy as np
from skfem import Basis, ElementTriP1, ElementTriP2, ElementVector, FacetBasis

from ..rheology import Newtonian
from .._validate import positive
from . import forms
from .fast import TaylorHoodFeatures
from .mesh import rheometer_mesh
from .newton import NewtonError, newton
from .swirl import _check_common

NS_RIMS = ("free", "wall")


class NavierStokesDiscretisation:
    """Taylor–Hood bases and boundary DOFs for the axisymmetric flow with swirl."""

    assembly = "fast"    # or "forms": skfem's decorated forms, the readable reference (10× slower)

    def __init__(self, plate, mesh="M1", rim="free", intorder=None, refine=0):
        if rim not in NS_RIMS:
            raise ValueError(f"rim = {rim!r} is not allowed for the Navier–Stokes solver: use one of {NS_RIMS}")
        self.plate, self.rim = plate, rim
        self.mesh = rheometer_mesh(plate, mesh, refine=refine)
        self.element = ElementVector(ElementTriP2(), 3) * ElementTriP1()
        self.intorder = intorder if intorder is not None else 6
        self.basis = Basis(self.mesh, self.element, intorder=self.intorder)
        self.ubasis, self.pbasis = self.basis.split_bases()
        self.scalar_basis = Basis(self.mesh, ElementTriP2())
        self.facet = {}
        for name in ("top", "bottom", "rim"):
            kw = dict(facets=self.mesh.boundaries[name], intorder=self.intorder + 4)
            self.facet[name] = (FacetBasis(self.mesh, self.element, **kw),
                                (FacetBasis(self.mesh, ElementVector(ElementTriP2(), 3), **kw),
                                 FacetBasis(self.mesh, ElementTriP1(), **kw)))
        b = self.basis
        self.r = b.doflocs[0]
        ur, ut, uz = "u^1^1", "u^2^1", "u^3^1"
        dofs = lambda name, comps: b.get_dofs(name).all(comps)
        self.top_theta = dofs("top", [ut])
        self.bottom_theta = np.setdiff1d(dofs("bottom", [ut]), self.top_theta)
        fixed = [dofs("top", [ur, ut, uz]), dofs("bottom", [ur, ut, uz]), dofs("axis", [ur, ut])]
        fixed.append(dofs("rim", [ur, ut, uz] if rim == "wall" else [ur]))
        p_nodes = b.get_dofs().nodal["u^2"]
        corner = p_nodes[np.argmin(b.doflocs[0, p_nodes] ** 2 + b.doflocs[1, p_nodes] ** 2)]
        self.pressure_pin = corner
        fixed.append(np.array([corner]))
        self.fixed = np.unique(np.concatenate(fixed))
        self.free = np.setdiff1d(np.arange(b.N), self.fixed)
        iu = b.split_indices()[0]
        self.radial_dofs, self.theta_dofs, self.axial_dofs = (iu[c] for c in self.ubasis.split_indices())

    def lifting(self, omega):
        x = np.zeros(self.basis.N)
        x[self.top_theta] = omega * self.r[self.top_theta]
        return x

    def torsional_guess(self, omega):
        """u_θ = rΩz/H everywhere (Eq 6): the exact Stokes solution, a good Newton start."""
        x = np.zeros(self.basis.N)
        d = self.theta_dofs
        x[d] = omega * self.r[d] * self.basis.doflocs[1, d] / self.plate.gap
        return x

    @cached_property
    def features(self) -> TaylorHoodFeatures:
        return TaylorHoodFeatures(self.basis)

    def residual(self, law, density, x):
        """Residual vector of :func:`forms.ns_residual` (vectorised unless ``assembly == "forms"``)."""
        if self.assembly == "forms":
            return forms.ns_residual.assemble(self.basis, density=density, **forms.ns_fields(self.basis, law, x))
        return self.features.residual(law, density, x)

    def jacobian(self, law, density, x):
        """Jacobian of :func:`forms.ns_jacobian`."""
        if self.assembly == "forms":
            return forms.ns_jacobian.assemble(self.basis, density=density, **forms.ns_fields(self.basis, law, x))
        return self.features.jacobian(law, density, x)

    def load(self, body_force=None, rim_traction=None, mass_source=None):
        """Load vector for body_force(r, z) -> (f_r, f_θ, f_z) [N/m³], rim_traction(r, z) -> (t_r, t_θ, t_z)
        [Pa] (σ·e_r on the rim; only the components not fixed by Dirichlet data act) and
        mass_source(r, z) = div u [1/s] (manufactured solutions that are not solenoidal)."""
        F = np.zeros(self.basis.N)
        for fun, b in ((body_force, self.basis), (rim_traction, self.facet["rim"][0])):
            if fun is not None:
                r, z = b.global_coordinates()
                fr, ft, fz = (np.broadcast_to(c, r.shape).copy() for c in fun(r, z))
                F += forms.ns_load.assemble(b, f_r=fr, f_t=ft, f_z=fz, g=np.zeros_like(r))
        if mass_source is not None:
            r, z = self.basis.global_coordinates()
            zero = np.zeros_like(r)
            F += forms.ns_load.assemble(self.basis, f_r=zero, f_t=zero, f_z=zero,
                                        g=-np.broadcast_to(mass_source(r, z), r.shape).copy())
        return F

    def boundary_values(self, dirichlet):
        """DOF vector with dirichlet(r, z) -> (u_r, u_θ, u_z) on the fixed velocity DOFs (pressure pin: 0)."""
        x = np.zeros(self.basis.N)
        for k, comp in enumerate((self.radial_dofs, self.theta_dofs, self.axial_dofs)):
            dofs = np.intersect1d(comp, self.fixed)
            x[dofs] = dirichlet(*self.basis.doflocs[:, dofs])[k]
        return x

    def plate_torque(self, law, x, plate="top"):
        """Eq 7 on a plate [N m]: 2π ∫ r² τ_θz dr at the iterate x. For a Newtonian law T is linear in x,
        2π η g·x with g from :func:`~.forms.ns_torque_weights` (assembled once per plate)."""
        if isinstance(law, Newtonian):
            return 2.0 * np.pi * law.viscosity_value * float(self._torque_weights(plate) @ x)
        fb, subs = self.facet[plate]
        return 2.0 * np.pi * forms.ns_torque.assemble(fb, **forms.ns_fields(fb, law, x, subs))

    @lru_cache(maxsize=None)
    def _torque_weights(self, plate):
        return forms.ns_torque_weights.assemble(self.facet[plate][0])

    def reaction_torque(self, residual_vector, plate="top"):
        dofs = self.top_theta if plate == "top" else self.bottom_theta
        sign = 1.0 if plate == "top" else -1.0
        return sign * 2.0 * np.pi * float(residual_vector[dofs] @ self.r[dofs])

    def probe(self, x, r, z, component="theta"):
        """Velocity component ("r", "theta", "z") [m/s] or "p" [Pa] at points (r, z) [m]."""
        pts = np.vstack([np.ravel(r), np.ravel(z)])
        iu, ip = self.basis.split_indices()
        if component == "p":
            return (self.pbasis.probes(pts) @ x[ip]).reshape(np.shape(r))
        k = {"r": 0, "theta": 1, "z": 2}[component]
        scalar = self.scalar_basis
        comp = self.ubasis.split_indices()[k]
        return (scalar.probes(pts) @ x[iu][comp]).reshape(np.shape(r))


@dataclass
class NavierStokesResult:
    """Steady flow with inertia. Torques [N m] as in :class:`primer.fem.swirl.SwirlResult`;
    ``secondary_flow`` = max |u_r| / (RΩ) [-]; ``reynolds`` = ρΩH²/η(γ̇_R)."""

    torque: float
    torque_reaction: float
    torque_bottom: float
    torque_bottom_reaction: float
    iterations: int
    history: list
    omega: float
    density: float
    reynolds: float
    secondary_flow: float
    continuation_steps: int
    discretisation: NavierStokesDiscretisation = field(repr=False)
    x: np.ndarray = field(repr=False)

    def velocity(self, r, z, component="theta"):
        return self.discretisation.probe(self.x, r, z, component)


_cached = lru_cache(maxsize=32)(NavierStokesDiscretisation)


def ns_discretisation(plate, mesh="M1", rim="free", intorder=None, refine=0):
    """Cached :class:`NavierStokesDiscretisation` for named or (nr, nz) meshes (a mesh object is not cached)."""
    if not isinstance(mesh, (str, tuple, list)):
        return NavierStokesDiscretisation(plate, mesh, rim, intorder, refine)
    return _cached(plate, mesh if isinstance(mesh, str) else tuple(mesh), rim, intorder, refine)


def solve_navier_stokes(plate, law=None, shear_rate=None, *, omega=None, density=1000.0, mesh="M1",
                        rim="free", refine=0, intorder=None, initial=None, tol=1e-10, max_iterations=25,
                        max_continuation=8, body_force=None, rim_traction=None, mass_source=None,
                        dirichlet=None, pressure_pin=0.0) -> NavierStokesResult:
    """Steady Navier–Stokes with swirl by Newton, with continuation in density where Newton needs it.

    density ρ [kg/m³] (0 gives Stokes flow); other arguments as :func:`primer.fem.solve_swirl`.
    Start: ``initial`` — a DOF vector, or the :class:`NavierStokesResult` of a neighbouring case of a
    sweep (scaled by the ratio of plate speeds) — or by default the torsional field of Eq 6.
    If Newton fails from there, ρ is raised in steps (ρ/2^k, …, ρ) from the Stokes solution — unless
    it failed by stagnating at round-off (``tol`` too small: ``NewtonError.stagnated``), which is
    raised at once.
    Manufactured-solution data: body_force, rim_traction, mass_source, dirichlet (see
    :meth:`NavierStokesDiscretisation.load`) and pressure_pin, the pressure [Pa] at (r, z) = (0, 0).
    """
    law = Newtonian() if law is None else law
    omega = _check_common(plate, law, shear_rate, omega, 2, "free" if rim == "free" else "wall")
    if density < 0 or not np.isfinite(density):
        raise ValueError(f"density = {density!r} kg/m^3 is not allowed: it must be finite and ≥ 0")
    d = ns_discretisation(plate, mesh, rim, intorder, refine)

    base = d.lifting(omega) if dirichlet is None else d.boundary_values(dirichlet)
    base[d.pressure_pin] = pressure_pin
    has_load = any(f is not None for f in (body_force, rim_traction, mass_source))
    load = d.load(body_force, rim_traction, mass_source) if has_load else 0.0

    def solve(rho, x_start):
        x0 = base.copy()
        x0[d.free] = x_start[d.free]
        return newton(x0, d.free, lambda x: d.residual(law, rho, x) - load, lambda x: d.jacobian(law, rho, x),
                      tol=tol, max_iterations=max_iterations, reuse_jacobian=True)

    if initial is None:
        start = d.torsional_guess(omega)
    elif isinstance(initial, NavierStokesResult):
        # continuation along a sweep: the neighbouring solution, scaled to the new plate speed
        start = initial.x * (omega / initial.omega if initial.omega != 0 else 0.0)
        if initial.omega == 0:
            start = d.torsional_guess(omega)
    else:
        start = np.asarray(initial, float)
    steps = 0
    try:
        x, report = solve(density, start)
    except NewtonError as err:
        if density == 0 or max_continuation < 1 or err.stagnated:
            raise                     # a tolerance below round-off: continuation in ρ cannot help
        # continuation in ρ from the Stokes solution: grow the step after a success, halve it after a failure
        x_done, rho_done, step = solve(0.0, d.torsional_guess(omega))[0], 0.0, density / 2
        while rho_done < density:
            rho = min(rho_done + step, density)
            try:
                x_try, report = solve(rho, x_done)
            except NewtonError:
                step /= 2
                if step < density / 2**max_continuation:
                    raise
                continue
            steps += 1
            x_done, rho_done, step = x_try, rho, 2 * step
        x = x_done
    F = d.residual(law, density, x) - load
    rate_rim = plate.shear_rate(abs(omega))
    eta_rim = float(law.viscosity(np.array(rate_rim)))
    ur = np.abs(x[d.radial_dofs]).max() / (plate.radius * abs(omega)) if omega != 0 else 0.0
    return NavierStokesResult(
        torque=d.plate_torque(law, x, "top"), torque_reaction=d.reaction_torque(F, "top"),
        torque_bottom=d.plate_torque(law, x, "bottom"), torque_bottom_reaction=d.reaction_torque(F, "bottom"),
        iterations=report.iterations, history=report.history, omega=omega, density=density,
        reynolds=plate.reynolds(omega, density, eta_rim), secondary_flow=float(ur),
        continuation_steps=steps, discretisation=d, x=x)
