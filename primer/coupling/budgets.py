r"""The coupled model's budgets: angular momentum carried across the gap, and power, per coupling step.

Both are read from a :class:`~primer.coupling.rheometer.CoupledRheometer` after a coupling step (the
fluid solution, the fluid's ε, drag operator and u_old of that step, the DEM state and
``rheo.exchange``, the fluid–particle forces of the step). Nothing here changes the run. SI units:
torques [N m], powers [W], energies [J], lengths [m].

**Which stress the fluid carries.** The momentum equation of set II (paper Eq 27) has ε ∇·τ. The
solver's weak form (:mod:`.fluid`) integrates it as ∫ ε τ:∇v + ∫ (τ·∇ε)·v, so its flux — the traction
across a surface, and its natural boundary condition — is **ε τ**; the remainder -τ·∇ε is a body force
on the fluid ("ε-gradient term") that nothing on the particle side balances. Set II gives the particles
-V ∇·τ (Eq 35, the sign as printed; :mod:`.forces`), which is not the reaction of that body force either.
So the budget below carries ε τ and books the ε-gradient term and the particles' viscous force as
*sources*, not fluxes.

**Angular momentum (item 1).** The bins are the fluid mesh's element layers (M1: 4 layers of H/4).
For bin b with edges z_b < z_{b+1} let χ_b(z) be 0 below it, 1 above it and linear across it. Testing
the θ-momentum equation of the fluid with v = r χ_b e_θ (a function of the P2 space: the identity is
exact to the Newton tolerance) and summing χ_b over the particles' angular momenta
ℓ_i = m_i (x_i × v_i)_z + I_i ω_{z,i} gives, for the bin-averaged torque D_b that the material above
exerts on the material below (positive when transmitted downwards, like the plate torque),

    carriers_b = T_top + sources_b      (the storage terms booked among the sources),

* carriers: ``fluid_viscous`` (1/Δz) ∫_bin 2π ∫ r² ε τ_θz dr dz; ``fluid_advection`` (the solver's
  convection term tested with r χ_b: the advective flux ρ ε r u_θ u_z up to the discrete continuity
  error); ``contact`` (pair forces and contact torques, each end weighted by χ_b at its centre: the
  pairs that straddle the bin, plus the lever-arm defect of the overlap for pairs above it);
  ``wall_contact`` (plate contacts between the plate and the particle's centre: a contact with the top
  plate carries its torque down to the centre, one with the bottom plate up to it — they enter at the
  plates and cross only the planes within one radius of them); ``lubrication`` (squeeze pair forces,
  as the contacts); ``kinetic`` -(1/Δz) Σ_{centres in bin} v_z ℓ (the Reynolds flux);
* T_top: the fluid's plate torque (the reaction of the discrete equations at the top plate, the
  consistent torque; ``CouplingRecord.fluid_torque`` is the stress form of Eq 7 and is reported beside
  it) plus the particles' top-plate contact torque;
* sources (torques on the material above the bin, χ_b-weighted): ``eps_gradient`` (-τ·∇ε on the
  fluid), ``drag_on_fluid`` (the implicit drag, spread by the kernel weights) and ``fluid_on_particles``
  (the held fluid force on the particles: drag, -V∇p, -V∇·τ, buoyancy; of it ``viscous_on_particles``
  is the -V∇·τ part) and ``rim`` (particle–rim contacts, which act at the particle's height);
* storage: ``fluid_storage`` (the solver's time-derivative term) and ``particle_storage`` (the change of
  the particles' χ_b-weighted angular momentum over the coupling step, :class:`AngularMomentumFlux`),
  booked as sources with a minus sign. Both average to zero at a strict steady state; a slow drift of
  the particles (outward migration) leaves the second measurable when the torque is already steady.

**Over a coupling step.** The tracker (:class:`AngularMomentumFlux`) books the particles' contact, wall and
rim terms as their averages over the step's DEM steps — the trapezoid sum that velocity Verlet applies,
which the DEM's kernel keeps per particle and the rheometer averages every coupling step
(:meth:`~primer.dem.Simulation.mean_axis_torques`) — each particle weighted by χ̄, the mean of its χ_b at
the step's two ends, and the kinetic flux as the step's exact
-Σ Δχ_b ℓ̄ / Δt (ℓ̄ the mean of ℓ at the ends). As χ_end ℓ_end - χ_start ℓ_start = χ̄ Δℓ + Δχ ℓ̄, the
particles' part then closes per step, up to the held force's torque by the midpoint of each path.
Values at the step's end alone sample one phase of the coupling step: biased where the particles answer
the held force's jumps in step with it (heavy particles resting on a plate).

The drag appears on both sides and cancels in the combined budget except for the kernel's smoothing
(the fluid feels it spread over ~ the kernel width, the particle at its centre): ``drag_on_fluid`` +
the drag part of ``fluid_on_particles`` is what is left. ``transmitted`` = carriers - sources must then
be the same in every bin and equal the plate torque (time-averaged). A case may be a sector (2π/k):
particle sums are multiplied by k.

**Power (item 2).** The fluid's equations tested with its own velocity give, per step exactly,

    T_fluid Ω = K + C + Φ + W_ε + W_p + P_drag,

K = ∫ ρ ε (u - u_old)/Δt·u (backward Euler), C = ∫ ρ ε (u·∇u)·u, Φ = ∫ ε τ:∇u (the viscous
dissipation), W_ε = ∫ (τ·∇ε)·u, W_p = -∫ p (ε div u + u·∇ε) = ∫ p ∂ε/∂t (discrete continuity tested
with p), P_drag = Σ β (ũ - v)·ũ. With E_f = ∫ ρ ε |u|²/2, K = dE_f/dt + N + ∫ ρ(ε^n - ε^{n-1}) |u_old|²/(2Δt),
N = ∫ ρ ε |u - u_old|²/(2Δt) ≥ 0 the numerical dissipation of backward Euler: O(Δt) wherever u is smooth
in time. So K + C = dE_f/dt + N + (C - ε part of K), the bracket zero in the continuum (continuity makes
C = ∫ ρ |u|²/2 ∂ε/∂t) and a discrete continuity error here. The solver's viscous power is Φ + W_ε =
∫ τ:∇(ε u), not Φ alone: the budget "motor = Φ + P_drag + dE_f/dt" misses W_ε (and W_p) wherever ε varies.

The particle side: the DEM's contact dissipation (damping, friction, pairs and walls) is *not*
accumulated in the pair kernel; it is computed as a **residual**,

    D_contact = T_contact Ω + W_fluid + W_gravity + P_lubrication - dE_p/dt - dE_elastic/dt,

W_fluid = Σ f_held·Δx/Δt (exact work of the held force over the coupling step), W_gravity likewise,
P_lubrication = Σ F_lub·v < 0 (sampled at the end of the step, it is re-evaluated every DEM step),
E_p the particles' kinetic energy, E_elastic the Hertz normal (8/15 Y* √R* δ^{5/2}) and tangential-spring
(k_t |ξ|²/2, or |s|²/(2 k_t) for the force history of ``tangential = "history_force"``) energy of the
contacts. T_contact Ω is the record's: the top plate's contact torque averaged over the step's DEM steps
(:class:`~primer.coupling.rheometer.CouplingRecord`). The drag's own dissipation is the exchange
P_drag - W_drag (fluid loss minus particle gain); β|ũ - v|² with the velocities of the step's start is the
model's instantaneous value. Both trackers need
``force_update="held"`` (the particle side's work is that of the held force) and no rolling friction.
"""
from __future__ import annotations

import math

import numpy as np
from skfem.helpers import ddot

from ..convergence import batch_means
from ..fem.forms import convection, divergence, strain_rate
from ..dem.simulation import AXIS_BOTTOM, AXIS_PAIRS, AXIS_RIM, AXIS_TOP
from ..dem.submodels.tangential import TANGENTIAL_FORCE
from ..trackers import Tracker
from . import forces as fp
from .kernel import to_cartesian

TWO_PI = 2.0 * math.pi

CARRIERS = ("fluid_viscous", "fluid_advection", "contact", "wall_contact", "lubrication", "kinetic")
SOURCES = ("fluid_storage", "particle_storage", "eps_gradient", "drag_on_fluid", "fluid_on_particles", "rim")
EXTRA = ("viscous_on_particles", "drag_on_particles")


# --- geometry of the bins ---------------------------------------------------------------------------

def layer_edges(mesh) -> np.ndarray:
    """The z of the mesh's horizontal vertex lines [m]: the bin edges of the flux profile. Requires a
    layered mesh (every triangle between two neighbouring lines, as :func:`primer.fem.mesh.rheometer_mesh`
    makes them)."""
    z = np.unique(np.round(mesh.p[1], 15))
    zt = mesh.p[1][mesh.t]
    lo = np.searchsorted(z, zt.min(axis=0) - 1e-15 * z[-1])
    hi = np.searchsorted(z, zt.max(axis=0) - 1e-15 * z[-1])
    if np.any(hi - lo != 1):
        raise ValueError("the mesh is not layered in z: a triangle spans more than one layer")
    return z


def ramps(z, edges):
    """χ_b(z) (n_bins, *z.shape) [-] and dχ_b/dz [1/m]: 0 below bin b, 1 above it, linear across it."""
    z = np.asarray(z, float)
    lo = edges[:-1].reshape((-1,) + (1,) * z.ndim)
    dz = np.diff(edges).reshape(lo.shape)
    s = (z[None] - lo) / dz
    chi = np.clip(s, 0.0, 1.0)
    dchi = np.where((s > 0.0) & (s < 1.0), 1.0 / dz, 0.0)
    return chi, dchi


# --- the fluid at the quadrature points -------------------------------------------------------------

def _fluid_fields(rheo) -> dict:
    fl, d = rheo.fluid, rheo.d
    F = d.features
    u, p = F.interpolate(rheo.x)
    u_old = F.interpolate(fl.u_old)[0]
    r = F.r
    D = strain_rate(u, r)
    rate = np.sqrt(2.0 * ddot(D, D))
    eps = fl.p1.interpolate(fl.eps)
    return {"u": u, "p": np.asarray(p), "u_old": np.asarray(u_old), "r": r, "z": d.basis.global_coordinates()[1],
            "w": F.weight, "D": D, "eta": rheo.law.viscosity(rate), "eps": np.asarray(eps),
            "eps_r": eps.grad[0], "eps_z": eps.grad[1], "rho": fl.density,
            "inv_dt": 0.0 if not np.isfinite(fl.dt) else 1.0 / fl.dt}


def _eps_traction(f):
    """τ·∇ε (3, e, q) [Pa/m] (divided by nothing: τ = 2ηD)."""
    D, er, ez = f["D"], f["eps_r"], f["eps_z"]
    return 2.0 * f["eta"] * np.array([D[k, 0] * er + D[k, 2] * ez for k in range(3)])


def plate_reaction_torque(rheo) -> float:
    """The torque [N m] the top plate exerts on the fluid: the reaction of the discrete equations at the
    plate's u_θ DOFs (consistent with the budgets; Eq 7's stress integral is ``CouplingRecord.fluid_torque``)."""
    return rheo.d.reaction_torque(rheo.fluid.residual(rheo.x), "top")


def plate_weighted_mean(mesh, vertex_values, plate="top") -> float:
    """∫ r³ f dr / ∫ r³ dr of a P1 field f along a plate (z = max or min of ``mesh``): f weighted as the plate
    torque of the torsional flow weighs it (τ_θz ∝ r, so r² τ ∝ r³). Exact for P1 (3-point Gauss per edge)."""
    if plate not in ("top", "bottom"):
        raise ValueError(f"plate = {plate!r} is not allowed: use 'top' or 'bottom'")
    p = mesh.p
    on = np.flatnonzero(np.isclose(p[1], p[1].max() if plate == "top" else p[1].min()))
    on = on[np.argsort(p[0, on])]
    r, f = p[0, on], np.asarray(vertex_values, float)[on]
    nodes, weights = np.polynomial.legendre.leggauss(3)
    h = np.diff(r)[:, None]
    x = r[:-1, None] + 0.5 * h * (nodes + 1.0)
    fx = f[:-1, None] + (f[1:, None] - f[:-1, None]) * (x - r[:-1, None]) / h
    return float(np.sum(0.5 * h * weights * x**3 * fx)) / ((r[-1] ** 4 - r[0] ** 4) / 4.0)


def plate_solid_fraction(rheo, plate="top") -> float:
    """The solid fraction 1 - ε on a plate [-], weighted as the plate torque weighs it
    (:func:`plate_weighted_mean`), ε the void fraction of the case's coupling method at the particles'
    present positions.

    The fluid of set II carries ε τ (module docstring): where the void fraction puts solid on a plate, the
    fluid's own reaction falls short of Eq 7's ∫ r² τ by about this fraction. Spheres touching a plane cover
    none of its area, so a value above zero is the coupling method's smoothing, not the particles."""
    eps = rheo._void_fraction()[2] if rheo.n else np.ones(rheo.d.mesh.p.shape[1])
    return plate_weighted_mean(rheo.d.mesh, 1.0 - eps, plate)


def _drag_residual(rheo):
    drag = rheo.fluid.drag
    return drag.apply(rheo.x) - drag.load


def fluid_torque_terms(rheo, edges) -> dict:
    """The fluid's terms of the angular-momentum budget per bin (n_bins,) [N m] (see the module
    docstring): ``fluid_viscous``, ``fluid_advection``, and the sources ``fluid_storage``,
    ``eps_gradient``, ``drag_on_fluid`` (signs: torques on the fluid above the bin), with ``plate_fluid``
    (the reaction torque) and ``identity`` (carriers - sources - plate torque: zero to the Newton tolerance)."""
    _check_fluid_model(rheo)
    f = _fluid_fields(rheo)
    chi, dchi = ramps(f["z"], edges)
    r, w, eps, rho = f["r"], f["w"], f["eps"], f["rho"]
    u = np.asarray(f["u"])
    tau_tz = f["eta"] * f["u"].grad[1][1]
    visc = TWO_PI * np.einsum("beq,eq->b", dchi, eps * tau_tz * r * w)
    conv = np.asarray(convection(f["u"], f["u"], r))[1]
    adv = TWO_PI * np.einsum("beq,eq->b", chi, rho * eps * conv * r * w)
    storage = TWO_PI * np.einsum("beq,eq->b", chi, rho * eps * (u[1] - f["u_old"][1]) * f["inv_dt"] * r * w)
    epsg = TWO_PI * np.einsum("beq,eq->b", chi, _eps_traction(f)[1] * r * w)
    mesh = rheo.d.mesh
    th = rheo.fluid.vertex_dofs[1]
    chi_v, _ = ramps(mesh.p[1], edges)
    drag = TWO_PI * chi_v @ (_drag_residual(rheo)[th] * mesh.p[0])
    plate = plate_reaction_torque(rheo)
    out = {"fluid_viscous": visc, "fluid_advection": adv, "fluid_storage": -storage, "eps_gradient": -epsg,
           "drag_on_fluid": -drag, "plate_fluid": plate}
    out["identity"] = visc + adv - (-storage - epsg - drag) - plate
    return out


# --- the particles ---------------------------------------------------------------------------------

def _check_fluid_model(rheo):
    if rheo.fluid.viscous_stress != "eps_div_tau":
        raise NotImplementedError(f"viscous_stress = {rheo.fluid.viscous_stress!r} is not in the budgets: they book "
                                  "the τ·∇ε term of ε ∇·τ (set II as Eq 27 prints it) as a source")
    if rheo.fluid.momentum_set != "II":
        raise NotImplementedError(f"momentum_set = {rheo.fluid.momentum_set!r} is not in the budgets: they book the "
                                  "fluid's stress terms with ε (set II) and the drag as its only exchange")


def _check_particle_model(rheo):
    if rheo.case.force_update != "held":
        raise NotImplementedError("the budgets' particle side needs force_update = 'held' (the work of the held "
                                  "force); 'every_step' re-evaluates the drag inside the DEM substeps")
    if rheo.sim is not None and rheo.sim.model.rolling:
        raise NotImplementedError("rolling friction torques are not in the budgets")
    if rheo.case.lubrication and rheo.case.lubrication_model != "squeeze":
        raise NotImplementedError(f"lubrication_model = {rheo.case.lubrication_model!r} is not in the budgets: they "
                                  "carry the squeeze term between pairs only (no shear, rotation or wall terms)")


def unbooked(rheo) -> str | None:
    """Why the budgets cannot book this run's model (the message they would raise), or None if they can."""
    for check in (_check_fluid_model, _check_particle_model):
        try:
            check(rheo)
        except NotImplementedError as e:
            return str(e)
    return None


def _cross_z(x, F):
    return x[:, 0] * F[:, 1] - x[:, 1] * F[:, 0]


def axial_angular_momenta(state) -> np.ndarray:
    """ℓ_i = m_i (x_i × v_i)_z + I_i ω_{z,i} [kg m²/s]: each particle's angular momentum about the z axis."""
    return state.mass * _cross_z(state.pos, state.vel) + state.inertia * state.omg[:, 2]


def lubrication_pairs(sim, case):
    """The squeeze lubrication force of every listed pair as :func:`.lubrication.lubrication_forces`
    computes it: (i, j, x_i, x_j, v_j (j's image), F on i [N] (Cartesian), v_n [m/s], self-half mask)."""
    s = sim.state
    i = s.pair_i.astype(np.int64)
    j = s.nb_j.astype(np.int64)
    xj, vj = s.pos[j].copy(), s.vel[j].copy()
    m = np.zeros(i.size, np.int64)
    if sim.nsec:
        m = s.nb_m.astype(np.int64)
        c, sn = sim.rot[m, 0], sim.rot[m, 1]
        for a in (xj, vj):
            x0, y0 = a[:, 0].copy(), a[:, 1].copy()
            a[:, 0], a[:, 1] = c * x0 - sn * y0, sn * x0 + c * y0
    d = s.pos[i] - xj
    dist = np.linalg.norm(d, axis=1)
    a_ = case.particle_radius
    h_min, h_max = case.lubrication_min_gap * a_, case.lubrication_cutoff * a_
    h = dist - s.radius[i] - s.radius[j]
    keep = (h < h_max) & (dist > 0)
    i, j, xj, vj, d, dist, h, m = i[keep], j[keep], xj[keep], vj[keep], d[keep], dist[keep], h[keep], m[keep]
    n = d / dist[:, None]
    vn = ((s.vel[i] - vj) * n).sum(axis=1)
    astar = s.radius[i] * s.radius[j] / (s.radius[i] + s.radius[j])
    f = -6.0 * math.pi * case.viscosity * astar**2 / np.maximum(h, h_min) * vn
    half = (i == j) & (2 * m == sim.nsec) if sim.nsec else np.zeros(i.size, bool)
    return i, j, s.pos[i], xj, vj, f[:, None] * n, vn, half


def _unfolded_end_positions(rheo):
    """End-of-step positions rotated back into the frame of the step's start (a sector folds particles
    by multiples of 2π/k at list rebuilds)."""
    x0 = rheo.exchange["position"]
    x1 = rheo.state.pos.copy()
    k = rheo.sim.nsec
    if k:
        alpha = TWO_PI / k
        dth = np.arctan2(x1[:, 1], x1[:, 0]) - np.arctan2(x0[:, 1], x0[:, 0])
        fold = np.round(dth / alpha) * alpha
        c, sn = np.cos(-fold), np.sin(-fold)
        x, y = x1[:, 0].copy(), x1[:, 1].copy()
        x1[:, 0], x1[:, 1] = c * x - sn * y, sn * x + c * y
    return x0, x1


def _fluid_force_parts(rheo):
    """The held fluid force on each particle (Cartesian, start frame) [N] split in drag, pressure + viscous, buoyancy."""
    ex, c = rheo.exchange, rheo.case
    drag = to_cartesian(ex["drag"], ex["theta"])
    pv = to_cartesian(ex["pressure_viscous"], ex["theta"])
    buoy = fp.buoyancy(rheo.volume, c.fluid_density, c.gravity)
    return drag, pv, buoy


def _viscous_force(rheo):
    """The viscous force at the particles (Cartesian, start frame) [N], recomputed from the step's fields and kernel
    with the case's sign (:data:`~.forces.VISCOUS_FORCE_SIGNS`)."""
    ex = rheo.exchange
    k = ex["kernel"]
    divtau = fp.vertex_stress_divergence(rheo.d, rheo.law, rheo.x, k.vertex_volume, rheo.fluid.vertex_dofs,
                                         rheo.fluid.edge_dofs)
    sign = fp.VISCOUS_FORCE_SIGNS[rheo.case.viscous_force]
    return to_cartesian(fp.viscous_force(rheo.volume, k.interpolate(divtau), sign), ex["theta"])


def step_start(rheo) -> dict:
    """What :func:`particle_torque_terms` needs of a coupling step's start for its step averages: the
    particles' heights z [m] and angular momenta ℓ [kg m²/s]."""
    s = rheo.state
    return {"z": s.pos[:, 2].copy(), "ell": axial_angular_momenta(s)}


def particle_torque_terms(rheo, edges, start=None) -> dict:
    """The particles' terms of the angular-momentum budget per bin (n_bins,) [N m]: carriers
    ``contact``, ``wall_contact``, ``lubrication``, ``kinetic`` and sources ``fluid_on_particles`` (of it
    ``viscous_on_particles`` and ``drag_on_particles``), ``rim``; with ``plate_contact`` (top plate on
    the particles). The fluid forces' torques are taken at the midpoint of each particle's path over the
    step (exact for the held force if the path is straight).

    With ``start`` (:func:`step_start` of the coupling step's start; the DEM's axis torques averaged over
    the step, :meth:`~primer.dem.Simulation.mean_axis_torques`, as the rheometer begins them) the contact,
    wall and rim terms are their averages over the step's DEM steps, each particle weighted by
    χ̄ = (χ(z_start) + χ(z_end))/2, and the kinetic flux is the step's exact -Σ (χ(z_end) - χ(z_start)) ℓ̄ / Δt,
    ℓ̄ the mean of ℓ at the two ends: then
    χ_end ℓ_end - χ_start ℓ_start = χ̄ Δℓ + Δχ ℓ̄ makes the particles' part of the budget close per step
    up to the held force's midpoint rule. Without it, all but the fluid force are the values at the step's
    end: samples at one phase of the coupling step, which miss by a bias where the particles' response
    to the held force's jumps does not die out within the step (heavy particles resting on the bottom
    plate, ``tests/test_coupling_budgets.py``). The lubrication term is that of the step's end either way."""
    _check_particle_model(rheo)
    nb = len(edges) - 1
    zero = np.zeros(nb)
    if not rheo.n:
        return {k: zero.copy() for k in ("contact", "wall_contact", "lubrication", "kinetic", "fluid_on_particles",
                                         "viscous_on_particles", "drag_on_particles", "rim")} | {"plate_contact": 0.0}
    sim, s, mult = rheo.sim, rheo.state, rheo.multiplicity
    chi = ramps(s.pos[:, 2], edges)[0]
    ell = axial_angular_momenta(s)
    x0, x1 = _unfolded_end_positions(rheo)
    xm = 0.5 * (x0 + x1)                         # the held fluid force acts along the step's path
    if start is None:
        # values at the step's end; the fluid force's weight at the path's midpoint
        tau, w, w_fluid = sim.axis_torques(), chi, ramps(xm[:, 2], edges)[0]
        kinetic = -mult * ramps(s.pos[:, 2], edges)[1] @ (s.vel[:, 2] * ell)
    else:
        # the step averages (see the docstring): every term of a particle weighted by its χ̄
        chi0 = ramps(start["z"], edges)[0]
        tau, w = sim.mean_axis_torques(), 0.5 * (chi0 + chi)
        w_fluid = w
        kinetic = -mult * (chi - chi0) @ (0.5 * (ell + start["ell"])) / rheo.case.cfd_dt
    out = {"contact": -mult * w @ tau[:, AXIS_PAIRS],
           "wall_contact": mult * ((1.0 - w) @ tau[:, AXIS_TOP] - w @ tau[:, AXIS_BOTTOM]),
           "rim": mult * w @ tau[:, AXIS_RIM], "plate_contact": float(mult * tau[:, AXIS_TOP].sum()),
           "kinetic": kinetic}
    if rheo.case.lubrication:
        i, j, xi, xj, vj, F, vn, half = lubrication_pairs(sim, rheo.case)
        Tij, Tji = _cross_z(xi, F), -_cross_z(xj, F)
        Tji[half] = 0.0
        out["lubrication"] = -mult * (ramps(s.pos[i, 2], edges)[0] @ Tij + ramps(s.pos[j, 2], edges)[0] @ Tji)
    else:
        out["lubrication"] = zero.copy()
    drag, pv, buoy = _fluid_force_parts(rheo)
    out["fluid_on_particles"] = mult * w_fluid @ _cross_z(xm, drag + pv + buoy)
    out["drag_on_particles"] = mult * w_fluid @ _cross_z(xm, drag)
    out["viscous_on_particles"] = mult * w_fluid @ _cross_z(xm, _viscous_force(rheo))
    return out


def torque_profile(rheo, edges=None, start=None) -> dict:
    """All terms of the angular-momentum budget of the current coupling step (see the module docstring):
    per-bin arrays [N m], ``carriers`` and ``sources`` sums, ``transmitted`` = carriers - sources, and
    the plate torques ``plate_fluid`` (reaction), ``plate_fluid_stress`` (Eq 7, the record's),
    ``plate_contact`` and ``plate_total`` = plate_fluid + plate_contact. ``start``: the particles' terms as
    step averages (:func:`particle_torque_terms`)."""
    edges = layer_edges(rheo.d.mesh) if edges is None else np.asarray(edges, float)
    out = fluid_torque_terms(rheo, edges) | particle_torque_terms(rheo, edges, start)
    out["particle_storage"] = np.zeros(len(edges) - 1)   # a difference over the step: AngularMomentumFlux adds it
    out["carriers"] = sum(out[k] for k in CARRIERS)
    out["sources"] = sum(out[k] for k in SOURCES)
    out["transmitted"] = out["carriers"] - out["sources"]
    out["plate_fluid_stress"] = rheo.records[-1].fluid_torque if rheo.records else float("nan")
    out["plate_total"] = out["plate_fluid"] + out["plate_contact"]
    return out


class AngularMomentumFlux(Tracker):
    """Accumulate :func:`torque_profile` at every ``every``-th coupling step after ``t_start`` [s], the
    particles' terms as averages over the step's DEM steps (the rheometer's average of the axis torques,
    :meth:`~primer.dem.Simulation.mean_axis_torques`, which it begins every coupling step); :meth:`result`
    gives batch-means means and standard errors of every term per bin (z [m] the bin centres)."""

    def __init__(self, t_start: float = 0.0, every: int = 1):
        self.t_start, self.every = float(t_start), max(1, int(every))
        self.samples: list = []
        self.times: list = []
        self.edges = None
        self._count = 0

    def initialize(self, t, rheo):
        _check_particle_model(rheo)
        self.edges = layer_edges(rheo.d.mesh)
        self._start = step_start(rheo) if rheo.n else None

    def _angular_momentum(self, snapshot, rheo) -> np.ndarray:
        """L_b = k Σ χ_b(z_i) ℓ_i [kg m²/s] per bin of a :func:`step_start` snapshot: the particles' angular
        momentum about the axis weighted by each bin's ramp (times the sector multiplicity k)."""
        if snapshot is None:
            return np.zeros(len(self.edges) - 1)
        return rheo.multiplicity * ramps(snapshot["z"], self.edges)[0] @ snapshot["ell"]

    def handle(self, t, rheo):
        start, self._start = self._start, (step_start(rheo) if rheo.n else None)
        if t <= self.t_start:
            return
        self._count += 1
        if self._count % self.every:
            return
        out = torque_profile(rheo, self.edges, start)
        # the particles' storage over the coupling step (a source with the minus sign of storage)
        out["particle_storage"] = -(self._angular_momentum(self._start, rheo)
                                    - self._angular_momentum(start, rheo)) / rheo.case.cfd_dt
        out["sources"] = out["sources"] + out["particle_storage"]
        out["transmitted"] = out["carriers"] - out["sources"]
        self.samples.append(out)
        self.times.append(float(t))

    def series(self, key) -> np.ndarray:
        """(n_samples, n_bins) or (n_samples,) of one term."""
        return np.array([s[key] for s in self.samples])

    def result(self, n_batches: int = 10) -> dict:
        """{term: {"mean", "error"}} (per bin or scalar) by batch means, and ``deviation``: the per-step
        transmitted - plate_total, whose batch means test flatness (the plate's own noise cancels)."""
        if len(self.samples) < 2 * n_batches:
            raise ValueError(f"{len(self.samples)} samples cannot make {n_batches} batches of ≥ 2")
        keys = (*CARRIERS, *SOURCES, *EXTRA, "carriers", "sources", "transmitted", "plate_fluid",
                "plate_fluid_stress", "plate_contact", "plate_total", "identity")
        out = {"z": 0.5 * (self.edges[1:] + self.edges[:-1]), "edges": self.edges, "n_samples": len(self.samples),
               "t_start": self.times[0], "t_end": self.times[-1]}
        series = {k: self.series(k) for k in keys}
        series["deviation"] = series["transmitted"] - series["plate_total"][:, None]
        series["fluid_viscous_deviation"] = series["fluid_viscous"] - series["plate_total"][:, None]
        for k, x in series.items():
            out[k] = _batch(x, n_batches)
        return out


PER_STEP_CLOSURE = 1e-6
"""How far the angular-momentum budget of one coupling step may miss, per bin, as a share of the plate torque
[-], with the particles' terms as step averages (:class:`AngularMomentumFlux`): what is left is the held
force's torque by the midpoint of each path, the chord's error Δθ²/8 of that force's torque, Δθ = Ω Δt the
step's turn (~1e-3 to 1e-2 in the suite's cases: below 1e-5 of the held forces' torque, a part of the plate
torque). A lubricated run's term is the step end's, so its closure is statistical instead."""

CARRIER_GROUPS = {"fluid": ("fluid_viscous", "fluid_advection"),
                  "particles": ("contact", "wall_contact", "lubrication", "kinetic")}
"""The carriers of :data:`CARRIERS` by medium: the fluid's stress and advection, the particles' contacts (pairs and
plates), lubrication and kinetic flux."""


def carrier_split(flux: "AngularMomentumFlux", t_from: float = 0.0, t_to: float = math.inf,
                  n_batches: int = 10) -> dict:
    """The share of the plate torque each medium carries across the gap, from the samples of ``flux`` at times
    ``t_from`` < t ≤ ``t_to`` [s] (a steady summary's window: the second half of its run): per sample the carriers of :data:`CARRIER_GROUPS` and the sources, averaged over the bins
    (the gap's layers, equal heights), over the plate torque of the window's mean; batch-means standard errors
    [-]. ``fluid + particles - sources = 1`` per sample up to the budget's closure, reported as ``closure``
    (the bins' largest |mean(transmitted - plate)| over the plate, with its standard error): the fluid carries a
    share, the particles another, and what the sources (drag, the ε-gradient term, storage) take or give within
    the gap is the rest."""
    keep = [i for i, t in enumerate(flux.times) if t_from < t <= t_to]
    if len(keep) < 2 * n_batches:
        raise ValueError(f"{len(keep)} samples in {t_from:g} s < t ≤ {t_to:g} s cannot make {n_batches} batches of ≥ 2")
    samples = [flux.samples[i] for i in keep]
    plate = np.array([s["plate_total"] for s in samples])
    scale = float(np.mean(plate))
    series = {name: np.array([sum(np.mean(s[k]) for k in keys) for s in samples]) / scale
              for name, keys in CARRIER_GROUPS.items()}
    series["sources"] = np.array([np.mean(s["sources"]) for s in samples]) / scale
    out = {k: _batch(x, n_batches) for k, x in series.items()}
    deviation = np.array([s["transmitted"] - s["plate_total"] for s in samples]) / scale
    dev = _batch(deviation, n_batches)
    worst = int(np.argmax(np.abs(dev["mean"])))
    out["closure"] = {"mean": float(dev["mean"][worst]), "error": float(dev["error"][worst])}
    out.update(n_samples=len(samples), t_from=float(flux.times[keep[0]]), t_to=float(flux.times[keep[-1]]),
               plate_total=scale)
    return out


def _batch(x, n_batches):
    x = np.asarray(x, float)
    if x.ndim == 1:
        sm = batch_means(x, n_batches)
        return {"mean": sm.mean, "error": sm.standard_error}
    res = [batch_means(x[:, b], n_batches) for b in range(x.shape[1])]
    return {"mean": np.array([r.mean for r in res]), "error": np.array([r.standard_error for r in res])}


def plot_torque_profile(result, ax=None, carriers=CARRIERS):
    """The profile of a :meth:`AngularMomentumFlux.result`: each carrier, the sources and the
    transmitted torque against z/H with ±1 standard error, and the plate torque as a band."""
    import matplotlib.pyplot as plt
    ax = plt.subplots(figsize=(5.5, 4))[1] if ax is None else ax
    z = result["z"] / result["edges"][-1]
    scale = 1e6
    for k in carriers:
        ax.errorbar(scale * result[k]["mean"], z, xerr=scale * result[k]["error"], marker="o", ms=3, capsize=2,
                    label=k.replace("_", " "))
    ax.errorbar(scale * result["sources"]["mean"], z, xerr=scale * result["sources"]["error"], marker="s", ms=3,
                capsize=2, ls="--", label="sources above z")
    ax.errorbar(scale * result["transmitted"]["mean"], z, xerr=scale * result["transmitted"]["error"], marker="D",
                ms=4, capsize=2, color="k", label="carriers − sources")
    pt = result["plate_total"]
    ax.axvspan(scale * (pt["mean"] - pt["error"]), scale * (pt["mean"] + pt["error"]), color="0.8", zorder=0,
               label="plate torque")
    ax.set_xlabel("torque carried across z [µN m]")
    ax.set_ylabel("z / H (bin centres)")
    ax.legend(fontsize=7)
    return ax


# --- power ------------------------------------------------------------------------------------------

def fluid_kinetic_energy(rheo, x=None, eps=None) -> float:
    """E_f = 2π ∫ ρ ε |u|²/2 r dr dz [J] of the DOF vector ``x`` (default the current) with ``eps`` (vertex values)."""
    F = rheo.d.features
    u = np.asarray(F.interpolate(rheo.x if x is None else x)[0])
    e = np.asarray(rheo.fluid.p1.interpolate(rheo.fluid.eps if eps is None else eps))
    return float(TWO_PI * np.sum(0.5 * rheo.fluid.density * e * (u**2).sum(axis=0) * F.weight))


def fluid_power_terms(rheo) -> dict:
    """The fluid's power budget of the current coupling step [W] (see the module docstring): ``motor_fluid``
    (reaction torque × Ω), ``motor_fluid_stress`` (Eq 7 torque × Ω), ``kinetic_term`` K,
    ``convection_work`` C, ``viscous_dissipation`` Φ, ``eps_gradient_work`` W_ε, ``pressure_work`` W_p,
    ``drag_power_fluid`` P_drag, ``backward_euler_dissipation`` N, ``eps_change_energy`` (the ε part of
    K) and ``identity`` = motor_fluid - (K + C + Φ + W_ε + W_p + P_drag) (zero to the Newton tolerance)."""
    _check_fluid_model(rheo)
    f = _fluid_fields(rheo)
    u, uo, w, eps, rho = np.asarray(f["u"]), f["u_old"], f["w"], f["eps"], f["rho"]
    out = {}
    out["kinetic_term"] = TWO_PI * np.sum(rho * eps * ((u - uo) * u).sum(axis=0) * f["inv_dt"] * w)
    out["convection_work"] = TWO_PI * np.sum(rho * eps * (np.asarray(convection(f["u"], f["u"], f["r"])) * u).sum(axis=0) * w)
    out["viscous_dissipation"] = TWO_PI * np.sum(2.0 * f["eta"] * eps * ddot(f["D"], f["D"]) * w)
    out["eps_gradient_work"] = TWO_PI * np.sum((_eps_traction(f) * u).sum(axis=0) * w)
    div_eps = eps * divergence(f["u"], f["r"]) + u[0] * f["eps_r"] + u[2] * f["eps_z"]
    out["pressure_work"] = -TWO_PI * np.sum(f["p"] * div_eps * w)
    xu = rheo.x.copy()
    xu[rheo.d.basis.split_indices()[1]] = 0.0
    out["drag_power_fluid"] = TWO_PI * float(_drag_residual(rheo) @ xu)
    out["backward_euler_dissipation"] = TWO_PI * np.sum(0.5 * rho * eps * ((u - uo) ** 2).sum(axis=0) * f["inv_dt"] * w)
    out["motor_fluid"] = plate_reaction_torque(rheo) * rheo.omega
    out["motor_fluid_stress"] = (rheo.records[-1].fluid_torque if rheo.records else float("nan")) * rheo.omega
    out["identity"] = out["motor_fluid"] - sum(out[k] for k in ("kinetic_term", "convection_work", "viscous_dissipation",
                                                              "eps_gradient_work", "pressure_work", "drag_power_fluid"))
    return out


def tangential_spring_energy(history_sq, stiffness, tangential) -> np.ndarray:
    """Energy [J] of tangential springs of stiffness k_t [N/m] whose histories have squared lengths
    ``history_sq``: k_t |ξ|²/2 for a displacement history ξ [m] (``history``, ``history_endpoint``), |s|²/(2 k_t)
    for the elastic-force history s = -k_t ξ [N] of ``history_force`` (:data:`TANGENTIAL_FORCE`): the same
    energy of the same spring, stored as its force."""
    if tangential == TANGENTIAL_FORCE:
        return 0.5 * history_sq / stiffness
    return 0.5 * stiffness * history_sq


def elastic_energy(sim) -> float:
    """Elastic energy [J] of the wedge's contacts (pairs and walls, overlap > 0, Hertz): 8/15 Y* √R* δ^{5/2}
    normal + the tangential spring's (:func:`tangential_spring_energy`, k_t = 8 G* √(R* δ))."""
    if sim is None:
        return 0.0
    s = sim.state
    ystar, gstar = sim.model.ystar, sim.model.gstar
    law = sim.model.tangential
    first, second, ov, d, on = sim.pair_overlaps()
    inside = ov > 0
    rs = (s.radius[first] * s.radius[second] / (s.radius[first] + s.radius[second]))[inside]
    dl = ov[inside]
    h2 = (s.pair_hist[on][inside] ** 2).sum(axis=1)
    weight = np.ones(dl.size)
    if sim.nsec:
        m = s.nb_m[on][inside].astype(np.int64)
        weight[(first[inside] == second[inside]) & (2 * m == sim.nsec)] = 0.5
    e = (weight * (8.0 / 15.0 * ystar * np.sqrt(rs) * dl**2.5
                   + tangential_spring_energy(h2, 8.0 * gstar * np.sqrt(rs * dl), law))).sum()
    gap, rim = sim.domain.gap, sim.domain.rim_radius
    rho = np.hypot(s.pos[:, 0], s.pos[:, 1])
    overlaps = (s.radius - s.pos[:, 2], s.radius - (gap - s.pos[:, 2]),
                s.radius - (rim - rho) if rim > 0 else np.full(s.n, -1.0))
    for w, wov in enumerate(overlaps):
        if not sim.wflags[w]:
            continue
        k = (s.wall_flag[:, w] == 1) & (wov > 0)
        r, dl = s.radius[k], wov[k]
        h2 = (s.wall_hist[k, w] ** 2).sum(axis=1)
        e += (8.0 / 15.0 * ystar * np.sqrt(r) * dl**2.5
              + tangential_spring_energy(h2, 8.0 * gstar * np.sqrt(r * dl), law)).sum()
    return float(e)


def particle_kinetic_energy(sim) -> float:
    """Translational + rotational kinetic energy of the wedge's particles [J]."""
    return 0.0 if sim is None else sim.kinetic_energy()


def particle_power_terms(rheo) -> dict:
    """The particles' powers over the current coupling step [W], times the sector multiplicity:
    ``motor_contact`` (the record's contact torque × Ω: the top plate's, averaged over the step's DEM steps),
    ``drag_work_particles``,
    ``pressure_viscous_work``, ``buoyancy_work`` (held forces · Δx / Δt), ``gravity_work``,
    ``lubrication_power`` (Σ F_lub·v at the end, ≤ 0) and ``lubrication_dissipation`` (Σ over pairs
    6π η a*²/h v_n², = -lubrication_power), ``drag_dissipation_model`` (Σ β|ũ - v|², start velocities)
    and ``drag_power_check`` (Σ β(ũ - v)·ũ, the particle side's copy of the fluid's drag power)."""
    _check_particle_model(rheo)
    keys = ("motor_contact", "drag_work_particles", "pressure_viscous_work", "buoyancy_work", "gravity_work",
            "lubrication_power", "lubrication_dissipation", "drag_dissipation_model", "drag_power_check")
    if not rheo.n:
        return dict.fromkeys(keys, 0.0)
    mult, dt, s = rheo.multiplicity, rheo.case.cfd_dt, rheo.state
    out = {"motor_contact": rheo.records[-1].contact_torque * rheo.omega}
    x0, x1 = _unfolded_end_positions(rheo)
    dx = (x1 - x0) / dt
    drag, pv, buoy = _fluid_force_parts(rheo)
    out["drag_work_particles"] = mult * float((drag * dx).sum())
    out["pressure_viscous_work"] = mult * float((pv * dx).sum())
    out["buoyancy_work"] = mult * float((buoy * dx).sum())
    out["gravity_work"] = mult * float((s.mass[:, None] * rheo.sim.gravity[None, :] * dx).sum())
    if rheo.case.lubrication:
        i, j, xi, xj, vj, F, vn, half = lubrication_pairs(rheo.sim, rheo.case)
        pw = (F * s.vel[i]).sum(axis=1) - np.where(half, 0.0, (F * vj).sum(axis=1))
        out["lubrication_power"] = mult * float(pw.sum())
        fn = np.linalg.norm(F, axis=1)
        out["lubrication_dissipation"] = mult * float((np.where(half, 0.5, 1.0) * fn * np.abs(vn)).sum())
    else:
        out["lubrication_power"] = out["lubrication_dissipation"] = 0.0
    ex = rheo.exchange
    slip = ex["fluid_velocity"] - ex["particle_velocity"]
    out["drag_dissipation_model"] = mult * float((ex["beta"] * (slip**2).sum(axis=1)).sum())
    out["drag_power_check"] = mult * float((ex["beta"][:, None] * slip * ex["fluid_velocity"]).sum())
    return out


POWER_KEYS = ("motor_fluid", "motor_fluid_stress", "motor_contact", "motor_total", "viscous_dissipation",
              "eps_gradient_work", "pressure_work", "convection_work", "drag_power_fluid", "kinetic_term",
              "fluid_ke_rate", "backward_euler_dissipation", "eps_change_energy", "kinetic_flux_error", "viscous_power",
              "fluid_closure", "fluid_closure_eps_tau", "identity",
              "drag_work_particles", "pressure_viscous_work", "buoyancy_work", "gravity_work", "lubrication_power",
              "lubrication_dissipation", "drag_dissipation_model", "drag_power_check", "drag_dissipation",
              "particle_ke_rate", "elastic_energy_rate", "contact_dissipation_residual")


class PowerBudget(Tracker):
    """Every term of the power budget at every coupling step after ``t_start`` [s] (see the module
    docstring and :func:`fluid_power_terms`, :func:`particle_power_terms`); adds ``motor_total``,
    ``fluid_ke_rate`` dE_f/dt, ``eps_change_energy`` [E(u_old, ε^n) - E(u_old, ε^{n-1})]/Δt,
    ``viscous_power`` Φ + W_ε = ∫ τ:∇(ε u) (the solver's viscous power), ``fluid_closure`` =
    motor_fluid - (Φ + W_ε + W_p + P_drag + dE_f/dt), which equals N + ``kinetic_flux_error``
    (C - eps_change_energy: zero in the continuum, where C = ∫ ρ |u|²/2 ∂ε/∂t; here the discrete
    continuity error), ``fluid_closure_eps_tau`` = motor_fluid - (Φ + P_drag + dE_f/dt) (without W_ε
    and W_p: does not close when ε varies), ``drag_dissipation`` (P_drag -
    drag_work_particles, the exchange's loss), ``particle_ke_rate``, ``elastic_energy_rate`` and the
    residual ``contact_dissipation_residual``. Rates are differences over the coupling step."""

    def __init__(self, t_start: float = 0.0):
        self.t_start = float(t_start)
        self.samples: list = []
        self.times: list = []
        self._prev = None

    def _energies(self, rheo):
        mult = rheo.multiplicity
        return {"E_f": fluid_kinetic_energy(rheo), "E_p": mult * particle_kinetic_energy(rheo.sim),
                "E_el": mult * elastic_energy(rheo.sim), "x": rheo.x.copy(), "eps": rheo.fluid.eps.copy()}

    def initialize(self, t, rheo):
        _check_particle_model(rheo)
        self._prev = self._energies(rheo)

    def handle(self, t, rheo):
        now = self._energies(rheo)
        prev, self._prev = self._prev, now
        if t <= self.t_start:
            return
        dt = rheo.case.cfd_dt
        out = fluid_power_terms(rheo) | particle_power_terms(rheo)
        out["motor_total"] = out["motor_fluid"] + out["motor_contact"]
        out["fluid_ke_rate"] = (now["E_f"] - prev["E_f"]) / dt
        # K = [E(u, ε^n) - E(u_old, ε^n)]/Δt + N; E(u_old, ε^n) - E(u_old, ε^{n-1}) is the ε part
        out["eps_change_energy"] = (fluid_kinetic_energy(rheo, prev["x"], now["eps"]) - prev["E_f"]) / dt
        out["viscous_power"] = out["viscous_dissipation"] + out["eps_gradient_work"]
        out["fluid_closure"] = out["motor_fluid"] - (out["viscous_power"] + out["pressure_work"]
                                                     + out["drag_power_fluid"] + out["fluid_ke_rate"])
        out["fluid_closure_eps_tau"] = out["motor_fluid"] - (out["viscous_dissipation"] + out["drag_power_fluid"]
                                                             + out["fluid_ke_rate"])
        out["kinetic_flux_error"] = out["convection_work"] - out["eps_change_energy"]
        out["drag_dissipation"] = out["drag_power_fluid"] - out["drag_work_particles"]
        out["particle_ke_rate"] = (now["E_p"] - prev["E_p"]) / dt
        out["elastic_energy_rate"] = (now["E_el"] - prev["E_el"]) / dt
        out["contact_dissipation_residual"] = (out["motor_contact"] + out["drag_work_particles"]
                                               + out["pressure_viscous_work"] + out["buoyancy_work"]
                                               + out["gravity_work"] + out["lubrication_power"]
                                               - out["particle_ke_rate"] - out["elastic_energy_rate"])
        self.samples.append(out)
        self.times.append(float(t))

    def series(self, key) -> np.ndarray:
        return np.array([s[key] for s in self.samples])

    def result(self, n_batches: int = 10) -> dict:
        """{term: {"mean", "error"}} [W] over the recorded steps, by batch means."""
        if len(self.samples) < 2 * n_batches:
            raise ValueError(f"{len(self.samples)} samples cannot make {n_batches} batches of ≥ 2")
        return {k: _batch(self.series(k), n_batches) for k in POWER_KEYS} | {"n_samples": len(self.samples)}


def plot_power_budget(result, ax=None):
    """Bars of the mean power terms of a :meth:`PowerBudget.result` [W] with ±1 standard error: what
    the motor supplies and where it goes."""
    import matplotlib.pyplot as plt
    ax = plt.subplots(figsize=(6, 4))[1] if ax is None else ax
    keys = ("motor_fluid", "motor_contact", "viscous_dissipation", "drag_dissipation", "contact_dissipation_residual",
            "lubrication_dissipation", "eps_gradient_work", "pressure_work", "fluid_ke_rate", "particle_ke_rate",
            "backward_euler_dissipation")
    scale = 1e6
    y = np.arange(len(keys))
    ax.barh(y, [scale * result[k]["mean"] for k in keys], xerr=[scale * result[k]["error"] for k in keys],
            color=["C0", "C0"] + ["C1"] * (len(keys) - 2), capsize=2)
    ax.set_yticks(y, [k.replace("_", " ") for k in keys], fontsize=7)
    ax.set_xlabel("power [µW]")
    ax.invert_yaxis()
    return ax
