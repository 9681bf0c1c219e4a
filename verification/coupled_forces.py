r"""Fluid–particle forces and the coupled step against exact answers.

The coupled driver (:mod:`primer.coupling.rheometer`) computes, for particles of volume V at (r, θ, z):

* −V∇p from the P1 pressure: the gradient of the pressure triangle holding the particle. For the
  nodal interpolant of a smooth p its error is O(h) at a generic point (order 1);
* −V∇·τ from the "lumped weak divergence" at the vertices, (∇·τ)ⱼ = −Rⱼ / (Vⱼ/2π), Rⱼ the viscous
  residual (ρ = 0, p = 0) at the velocity DOFs of vertex j, interpolated to the particles with the
  kernel weights. A lumped weak divergence is second order in the interior of a uniform mesh if R
  is tested with the P1 hat φⱼ whose lumped mass Vⱼ/2π = ∫ φⱼ r dr dz it is divided by;
* the drag operator and the fluid velocity at a particle ũᵢ = Σⱼ sᵢⱼ uⱼ (:mod:`primer.coupling.kernel`),
  spread back with the same weights; the centre method's weights are the P1 hats (interpolation
  order 2); the Gaussian kernel of width b converges, as h → 0 at fixed b, to the ring-averaged,
  truncated Gaussian mean of the field (order 2 for a vertex quadrature of a smooth integrand).

The driver's functions are called on minimal host objects (:func:`drag_operator`,
:func:`pressure_and_stress_forces`): the numerics tested are the driver's own.

The coupled step (:func:`coupled_step_study`): one neutrally buoyant particle released at rest in a
manufactured uniform axial flow U e_z (held: a one-way check of the particle side of the step), with
Stokes drag β = 3πηd, the driver's kernel interpolation, drag operator and held forces over
N DEM steps. The closed form v_z(t) = U (1 − e^{−t/τ_p}), τ_p = m/β, and the exchanged momentum
m v_z(t); with forces held over a coupling interval Δt_c the particle sees the explicit Euler
update v ← v + (Δt_c/τ_p)(U − v): a first-order splitting error in Δt_c. The real driver is run
too, for its buoyancy: a neutrally buoyant particle must not settle.
"""
from __future__ import annotations

import math
import time
from functools import partial
from types import SimpleNamespace

import numpy as np
import sympy as sp

from primer.coupling.fluid import VolumeAveragedFluid
from primer.coupling.kernel import build_kernel
from primer.fem.navier_stokes import ns_discretisation
from primer.geometry import ParallelPlate
from primer.rheology import Newtonian

from .mms import MMS_PLATE, _P, _UR, _UT, _UZ, r, z
from primer.convergence import pairwise_orders

from .orders import Check, Row, Study


# --- the driver's numerics on minimal hosts --------------------------------------------------------

def _driver():
    from primer.coupling.rheometer import CoupledRheometer
    return CoupledRheometer


def drag_operator(fluid, kernel, beta, v_local):
    """The coupled driver's implicit drag operator (C, load) for particles with weights ``kernel``,
    coefficients β [kg/s] and local velocities (u_r, u_θ, u_z) ``v_local`` [m/s]: the library's
    :func:`primer.coupling.forces.drag_operator`, as the driver calls it."""
    from primer.coupling import forces
    return forces.drag_operator(kernel.weights, np.asarray(beta, float), np.asarray(v_local, float),
                                fluid.vertex_dofs, fluid.d.basis.N)


def pressure_and_stress_forces(fluid, kernel, x, r_, theta, z_, volume, law, plate):
    """The driver's −V∇p − V∇·τ on particles at (r, θ, z) [m] with volumes ``volume`` [m³] for the
    fluid DOF vector x: Cartesian (n, 3) [N], the driver's own method on a minimal host object."""
    from primer.coupling import forces
    from primer.coupling.case import SuspensionCase
    D = _driver()
    iu, ip = fluid.d.basis.split_indices()
    host = SimpleNamespace(d=fluid.d, n=len(r_), fluid=fluid, volume=np.asarray(volume, float), law=law,
                           case=SimpleNamespace(viscous_force=SuspensionCase.viscous_force),   # the default sign
                           _pressure_vertex_dofs=ip[fluid.d.pbasis.nodal_dofs[0]],
                           _viscous_operator=forces.viscous_operator(fluid.d, law))
    return _to_cartesian(D._pressure_and_stress_forces(host, kernel, x), np.asarray(theta, float))


def p1_stress_divergence(d, law, x, vertex_volume):
    """(n_vertices, 3) lumped weak divergence of τ with the residual tested by the P1 hats,
    −(Eᵀ R) / (Vⱼ/2π), E the P1 hats in the P2 basis (1 at the vertex, ½ at the midpoints of its
    edges), computed here independently of the library (:func:`primer.coupling.forces.vertex_stress_divergence`),
    without its treatment of Dirichlet vertices."""
    ip = d.basis.split_indices()[1]
    xv = x.copy()
    xv[ip] = 0.0
    R = d.features.residual(law, 0.0, xv)
    mesh = d.mesh
    mid = 0.5 * (mesh.p[:, mesh.facets[0]] + mesh.p[:, mesh.facets[1]])
    cols = []
    for comp in (d.radial_dofs, d.theta_dofs, d.axial_dofs):
        key = {tuple(np.round(c, 12)): k for k, c in zip(comp, d.basis.doflocs[:, comp].T)}
        vertex = np.array([key[tuple(np.round(c, 12))] for c in mesh.p.T])
        edge = np.array([key[tuple(np.round(c, 12))] for c in mid.T])
        Rp1 = R[vertex] + 0.5 * (np.bincount(mesh.facets[0], R[edge], mesh.p.shape[1])
                                 + np.bincount(mesh.facets[1], R[edge], mesh.p.shape[1]))
        cols.append(-Rp1 / (vertex_volume / (2 * math.pi)))
    return np.column_stack(cols)


def _to_cartesian(loc, th):
    from primer.coupling.kernel import to_cartesian
    return to_cartesian(loc, th)


def _to_local(vec, th):
    from primer.coupling.kernel import to_local
    return to_local(vec, th)


# --- manufactured fields --------------------------------------------------------------------------

FORCE_MESHES = ((8, 16, 32, 64), (8, 16, 32, 64, 128, 256))
N_PARTICLES = 300


def _particles(seed=2024, lo=0.1, hi=0.9, n=N_PARTICLES):
    """Seeded particle centres (r, θ, z) in [lo, hi]² of the unit section (away from the walls)."""
    rng = np.random.default_rng(seed)
    return rng.uniform(lo, hi, n), rng.uniform(-np.pi, np.pi, n), rng.uniform(lo, hi, n)


def _rms_relative(F, exact):
    return float(np.sqrt(np.mean(np.sum((F - exact) ** 2, axis=1)) / np.mean(np.sum(exact**2, axis=1))))


def _dofs_of(d, fields):
    """DOF vector with velocity components and pressure from callables of (r, z) (nodal interpolants)."""
    x = np.zeros(d.basis.N)
    locs = d.basis.doflocs
    for f, comp in zip(fields[:3], (d.radial_dofs, d.theta_dofs, d.axial_dofs)):
        x[comp] = f(locs[0, comp], locs[1, comp])
    ip = d.basis.split_indices()[1]
    x[ip] = fields[3](locs[0, ip], locs[1, ip])
    return x


def _lam(e):
    f = sp.lambdify((r, z), e, "numpy")
    return lambda a, b: np.broadcast_to(np.asarray(f(a, b), float), np.broadcast(a, b).shape).copy()


def _stress_divergence_exprs(u, law):
    from .coupled_mms import VolumeAveragedMMS
    T = VolumeAveragedMMS("τ", u, sp.Integer(0), sp.Integer(1), law).stress
    return (sp.diff(r * T[0, 0], r) / r + sp.diff(T[0, 2], z) - T[1, 1] / r,
            sp.diff(r**2 * T[0, 1], r) / r**2 + sp.diff(T[1, 2], z),
            sp.diff(r * T[0, 2], r) / r + sp.diff(T[2, 2], z))


# --- the studies -----------------------------------------------------------------------------------

def pressure_force_study(quick=True) -> Study:
    """−V∇p of the driver for the nodal P1 interpolant of a manufactured p: order 1."""
    meshes = FORCE_MESHES[0 if quick else 1]
    start = time.perf_counter()
    pr, th, pz = _particles()
    V = np.full(pr.size, 1.0)
    zero = lambda a, b: np.zeros_like(a)
    dp = (_lam(sp.diff(_P, r)), _lam(sp.diff(_P, z)))
    exact = _to_cartesian(-np.column_stack([dp[0](pr, pz), np.zeros_like(pr), dp[1](pr, pz)]), th)
    errors = []
    for n in meshes:
        d = ns_discretisation(MMS_PLATE, (n, n))
        fluid = VolumeAveragedFluid(d, Newtonian(1.0), 0.0)
        x = _dofs_of(d, (zero, zero, zero, _lam(_P)))
        k = build_kernel(d.mesh, pr, pz, method="centre")
        errors.append(_rms_relative(pressure_and_stress_forces(fluid, k, x, pr, th, pz, V, Newtonian(1.0),
                                                               MMS_PLATE), exact))
    h = 1.0 / np.array(meshes)
    study = Study("coupled-force-pressure", "force −V∇p on particles (P1 pressure gradient)",
                  f"$p = {sp.latex(_P)}$ as its nodal P1 interpolant, u = 0; {N_PARTICLES} seeded particles at "
                  "random (r, θ, z) in [0.1, 0.9]² m of the unit section, V = 1 m³ (the force is linear in V); "
                  "error: RMS over the particles of |F − (−V∇p)| relative to the RMS of V|∇p|, Cartesian "
                  f"components (the rotation by θ included); meshes {list(meshes)}². The gradient of a P1 "
                  "interpolant at a generic point is first order.")
    study.rows.append(Row("driver −V∇p", "RMS rel |ΔF|", h, np.array(errors), 1.0, fit=slice(-4, None)))
    study.seconds = time.perf_counter() - start
    return study


def stress_force_study(quick=True) -> Study:
    """−V∇·τ of the driver against the exact divergence of stress of a manufactured u; and the
    P1-tested lumped divergence (the consistent operator) as a reference."""
    meshes = FORCE_MESHES[0 if quick else 1]
    start = time.perf_counter()
    law = Newtonian(1.0)
    u = (_UR, _UT, _UZ)
    pr, th, pz = _particles(lo=0.2, hi=0.8)
    V = np.full(pr.size, 1.0)
    div = [_lam(e) for e in _stress_divergence_exprs(u, law)]
    exact_local = -np.column_stack([f(pr, pz) for f in div])
    exact = _to_cartesian(exact_local, th)
    zero = lambda a, b: np.zeros_like(a)
    driver, consistent, driver_norm = [], [], []
    for n in meshes:
        d = ns_discretisation(MMS_PLATE, (n, n))
        fluid = VolumeAveragedFluid(d, law, 0.0)
        x = _dofs_of(d, tuple(_lam(c) for c in u) + (zero,))
        k = build_kernel(d.mesh, pr, pz, method="centre")
        F = pressure_and_stress_forces(fluid, k, x, pr, th, pz, V, law, MMS_PLATE)
        driver.append(_rms_relative(F, exact))
        driver_norm.append(float(np.sqrt(np.mean(np.sum(F**2, axis=1)) / np.mean(np.sum(exact**2, axis=1)))))
        Fc = -V[:, None] * k.interpolate(p1_stress_divergence(d, law, x, k.vertex_volume))
        consistent.append(_rms_relative(_to_cartesian(Fc, th), exact))
    h = 1.0 / np.array(meshes)
    study = Study("coupled-force-stress", "force −V∇·τ on particles (lumped weak divergence)",
                  f"$u = ({sp.latex(_UR)}, {sp.latex(_UT)}, {sp.latex(_UZ)})$ as its nodal P2 interpolant, "
                  f"η = 1 Pa s, p = 0; {N_PARTICLES} seeded particles in [0.2, 0.8]² m (interior vertices only "
                  "in their triangles on every mesh), centre weights, V = 1 m³; error as for −V∇p. "
                  "Expected: the lumped weak divergence is second order in the interior of a uniform mesh.")
    study.rows.append(Row("driver −V∇·τ", "RMS rel |ΔF|", h, np.array(driver), 2.0, fit=slice(-4, None)))
    study.rows.append(Row("P1-tested lumped divergence, independent code", "RMS rel |ΔF|", h,
                          np.array(consistent), 2.0, fit=slice(-4, None)))
    study.notes.append(
        "The driver tests the viscous residual with each vertex's P1 hat, φⱼ^P1 = φⱼ^P2 + ½ Σ (its edges' "
        "P2 functions), and divides by the lumped volume Vⱼ/2π = ∫ φⱼ^P1 r (this study found the earlier "
        "version, tested with the P2 vertex function alone, whose integral over every triangle is zero: its "
        "force tended to zero). Its size relative to the exact force is now "
        + ", ".join(f"{v:.3g}" for v in driver_norm) + f" on {list(meshes)}². On Dirichlet vertices (plates, "
        "axis) the residual is the wall's reaction; the driver takes the mean of the free neighbours there "
        "(first order next to a wall); the interior particles here do not see it.")
    study.seconds = time.perf_counter() - start
    return study


#: the field interpolated by the kernel study (smooth, even/odd parts, all components alike)
KERNEL_FIELD = sp.cos(r**2) * sp.exp(z) / 2 + r * z


def _ring_gaussian_mean(f, ri, zi, b, cutoff=3.0, nq=64):
    """Mean of f over the θ-averaged 3-D Gaussian of width b centred at (ri, zi), truncated like the
    kernel to |r − rᵢ| ≤ cutoff·b, |z − zᵢ| ≤ cutoff·b inside [0, 1]²: tensor Gauss–Legendre, nq² points
    per unit box — the reference, independent of the mesh. Weight exp(−|Δ|²/2b²) I₀e(r rᵢ/b²) r."""
    from scipy.special import i0e
    x, w = np.polynomial.legendre.leggauss(nq)
    out = np.empty(ri.size)
    for i in range(ri.size):
        lo_r, hi_r = max(ri[i] - cutoff * b, 0.0), min(ri[i] + cutoff * b, 1.0)
        lo_z, hi_z = max(zi[i] - cutoff * b, 0.0), min(zi[i] + cutoff * b, 1.0)
        rr = 0.5 * (hi_r - lo_r) * x + 0.5 * (hi_r + lo_r)
        zz = 0.5 * (hi_z - lo_z) * x + 0.5 * (hi_z + lo_z)
        R, Z = np.meshgrid(rr, zz, indexing="ij")
        W = np.outer(w, w) * np.exp(-((R - ri[i]) ** 2 + (Z - zi[i]) ** 2) / (2 * b * b)) * i0e(R * ri[i] / b**2) * R
        out[i] = np.sum(W * f(R, Z)) / np.sum(W)
    return out


KERNEL_MESHES = ((8, 16, 32, 64), (8, 16, 32, 64, 128, 256))
KERNEL_CUTOFF = 6.0


def kernel_study(quick=True) -> Study:
    """Interpolation (and, by adjointness, spreading) orders of the centre and Gaussian kernels."""
    meshes = KERNEL_MESHES[0 if quick else 1]
    start = time.perf_counter()
    f = _lam(KERNEL_FIELD)
    pr, _, pz = _particles(seed=7, n=200)
    b = 0.1
    exact_centre = f(pr, pz)
    exact_kernel = _ring_gaussian_mean(f, pr, pz, b, KERNEL_CUTOFF)
    exact_kernel3 = _ring_gaussian_mean(f, pr, pz, b, 3.0)
    centre, kern, kern3, adjoint, totals = [], [], [], 0.0, 0.0
    rng = np.random.default_rng(3)
    F = rng.standard_normal(pr.size)
    for n in meshes:
        d = ns_discretisation(MMS_PLATE, (n, n))
        values = f(*d.mesh.p)
        kc = build_kernel(d.mesh, pr, pz, method="centre")
        kg = build_kernel(d.mesh, pr, pz, method="kernel", width=b, cutoff=KERNEL_CUTOFF)
        k3 = build_kernel(d.mesh, pr, pz, method="kernel", width=b)
        centre.append(float(np.sqrt(np.mean((kc.interpolate(values) - exact_centre) ** 2))))
        kern.append(float(np.sqrt(np.mean((kg.interpolate(values) - exact_kernel) ** 2))))
        kern3.append(float(np.sqrt(np.mean((k3.interpolate(values) - exact_kernel3) ** 2))))
        for k in (kc, kg, k3):
            loads = k.spread(F)
            totals = max(totals, abs(loads.sum() - F.sum()) / np.abs(F).sum())
            adjoint = max(adjoint, abs(loads @ values - F @ k.interpolate(values)) / (np.abs(F) @ np.abs(k.interpolate(values))))
    h = 1.0 / np.array(meshes)
    study = Study("coupled-kernel", "kernel interpolation and spreading",
                  f"$f = {sp.latex(KERNEL_FIELD)}$ at the vertices of {list(meshes)}² meshes; 200 seeded particles "
                  "in [0.1, 0.9]² m. Centre method: ũ = Σ sᵢⱼ fⱼ against f(rᵢ, zᵢ) (P1 interpolation, order 2). "
                  f"Gaussian kernel, width b = {b:g} m fixed: against the θ-averaged Gaussian mean of f truncated "
                  f"like the kernel (tensor Gauss–Legendre quadrature, 64² points per particle); the kernel is a "
                  f"vertex quadrature of it, order 2 for a smooth integrand: with the truncation at {KERNEL_CUTOFF:g}b "
                  "(a jump of e^{−18} at the edge). Spreading is the adjoint: "
                  "⟨spread F, f⟩ = ⟨F, interpolate f⟩ and Σ loads = Σ F to round-off (checks), so its error on a "
                  "smooth test field is the interpolation error above.")
    study.rows += [Row("kernel centre (P1 hats)", "RMS |Δũ|", h, np.array(centre), 2.0, fit=slice(-4, None)),
                   Row(f"kernel Gaussian b = {b:g} m, cutoff {KERNEL_CUTOFF:g}b", "RMS |Δũ|", h, np.array(kern), 2.0, fit=slice(-4, None))]
    study.notes.append("With the driver's truncation at 3b the integrand jumps by e^{−4.5} ≈ 1.1 % of its peak at the "
                       "edge of the box, and the vertex quadrature of a jump is first order: errors "
                       + ", ".join(f"{e:.2e}" for e in kern3) + " (pairwise orders "
                       + ", ".join(f"{p:.2f}" for p in pairwise_orders(h, kern3)) + "), erratic between 1 and 2 as "
                       "vertices cross the edge. No order is claimed for it; its size (≤ 1e-3 of the field here) "
                       "is what the truncation costs.")
    eps64 = 64 * np.finfo(float).eps
    study.checks += [Check("spreading preserves the total force (max relative, all meshes)", totals, eps64 * pr.size,
                           "64 ε × number of particles (summation round-off)"),
                     Check("spreading is the adjoint of interpolation (max relative)", adjoint, eps64 * pr.size,
                           "64 ε × number of particles")]
    study.seconds = time.perf_counter() - start
    return study


# --- the coupled step -----------------------------------------------------------------------------

STEP_PLATE = ParallelPlate(radius=2e-3, gap=2e-3)
STEP_PARTICLE = dict(diameter=200e-6, density=1000.0)     # neutrally buoyant in water
STEP_FLUID = dict(viscosity=1e-3, density=1000.0, speed=1e-3)   # U [m/s] along e_z
STEP_INTERVALS = ((10, 20, 40, 80), (5, 10, 20, 40, 80, 160))   # coupling steps per τ_p


def relaxation_in_uniform_flow(steps_per_tau, dem_steps=640, mesh=(8, 8), force_update="held", gravity=9.81,
                               buoyancy_sign=1.0):
    """One neutrally buoyant particle released at rest in the held uniform axial flow U e_z, integrated
    to t = τ_p by the real DEM with the driver's kernel interpolation, Stokes drag, drag operator and
    buoyancy ρ_f V g, the forces held over each coupling interval (or re-evaluated every DEM step).
    Returns (v_z(τ_p) [m/s], momentum the fluid lost [kg m/s] from the driver's drag operator,
    momentum the particle gained, τ_p [s], U [m/s], m [kg])."""
    from primer import dem
    from primer.coupling.drag import stokes

    d_p, rho_p = STEP_PARTICLE["diameter"], STEP_PARTICLE["density"]
    eta, rho_f, U = STEP_FLUID["viscosity"], STEP_FLUID["density"], STEP_FLUID["speed"]
    volume = math.pi * d_p**3 / 6
    m = rho_p * volume
    beta = float(stokes(np.array([0.0]), d_p, 1.0, eta, rho_f)[0])
    tau = m / beta
    n_dem = dem_steps // steps_per_tau
    dt = tau / dem_steps
    d = ns_discretisation(STEP_PLATE, mesh)
    fluid = VolumeAveragedFluid(d, Newtonian(eta), rho_f)
    zero = lambda a, b: np.zeros_like(a)
    x = _dofs_of(d, (zero, zero, lambda a, b: np.full_like(a, U), zero))
    mat = dem.Material(youngs_modulus=1e4, poisson_ratio=0.33, restitution=0.9, friction=0.3, density=rho_p)
    start = np.array([[1e-3, 0.0, 1e-3]])
    state = dem.State.from_positions(start, d_p / 2, rho_p, vel=np.zeros((1, 3)))
    sim = dem.Simulation(mat, state, dem.free_space((-1.0, -1.0, -1.0), (1.0, 1.0, 1.0)), dt,
                         gravity=(0.0, 0.0, -gravity))
    buoyancy = np.array([[0.0, 0.0, buoyancy_sign * rho_f * volume * gravity]])
    lost = 0.0
    gained0 = m * state.vel[0, 2]
    for _ in range(steps_per_tau):
        rr, th, zz = np.hypot(*state.pos[:, :2].T), np.arctan2(state.pos[:, 1], state.pos[:, 0]), state.pos[:, 2]
        k = build_kernel(d.mesh, rr, zz, method="centre")
        u_p = k.interpolate(fluid.vertex_velocity(x))
        v_local = _to_local(state.vel, th)
        C, load = drag_operator(fluid, k, np.array([beta]), v_local)
        f_drag = beta * (u_p - v_local)
        fl = C @ x - load
        lost += 2 * math.pi * float(fl[fluid.vertex_dofs[2]].sum()) * n_dem * dt
        if force_update == "held":
            sim.step(n_dem, external_force=_to_cartesian(f_drag, th) + buoyancy)
        else:
            for _ in range(n_dem):
                w = _to_cartesian(u_p, th) - state.vel
                sim.step(1, external_force=beta * w + buoyancy)
    return float(state.vel[0, 2]), lost, m * state.vel[0, 2] - gained0, tau, U, m


def driver_buoyancy_run(steps=10):
    """The real coupled driver with one neutrally buoyant particle at mid-gap in a slow rheometer
    flow (γ̇_R = 10 1/s, Stokes drag): returns (|v_z| [m/s] after ``steps`` coupling steps, g τ_p [m/s],
    the settling speed scale a missing buoyancy would give)."""
    from primer.coupling.rheometer import CoupledRheometer, SuspensionCase
    case = SuspensionCase(phi=0.0, shear_rate=10.0, cfd_dt=2e-4, dem_dt=2e-6, t_end=steps * 2e-4, drag="stokes")
    run = CoupledRheometer(case, packing=SimpleNamespace(pos=np.array([[7.5e-3, 0.0, 0.25e-3]])))
    for _ in range(steps):
        run.step()
    tau = (2 * case.particle_radius) ** 2 * case.particle_density / (18 * case.viscosity)
    return abs(float(run.state.vel[0, 2])), case.gravity * tau


def coupled_step_study(quick=True) -> Study:
    """First-order splitting error of held forces, momentum exchange, and the driver's buoyancy."""
    intervals = STEP_INTERVALS[0 if quick else 1]
    start = time.perf_counter()
    errors, momentum, balance = [], [], 0.0
    for n in intervals:
        vz, lost, gained, tau, U, m = relaxation_in_uniform_flow(n)
        exact = U * (1 - math.exp(-1.0))
        errors.append(abs(vz - exact) / exact)
        momentum.append(abs(lost - m * exact) / (m * exact))
        balance = max(balance, abs(lost - gained) / abs(gained))
    every, *_ = relaxation_in_uniform_flow(intervals[0], force_update="every_step")
    every_err = abs(every - U * (1 - math.exp(-1.0))) / (U * (1 - math.exp(-1.0)))
    dt_c = tau / np.array(intervals)
    vz_drv, g_tau = driver_buoyancy_run()
    study = Study("coupled-step", "the coupled step: held forces, exchanged momentum, buoyancy",
                  "One neutrally buoyant particle (d = 200 µm, ρ_p = ρ_f = 1000 kg/m³) released at rest in a held "
                  f"uniform flow U = {STEP_FLUID['speed']:g} m/s e_z (η = 1 mPa s), Stokes drag, gravity with the "
                  "buoyancy ρ_f V g; the driver's kernel interpolation, drag operator and held forces, the real "
                  f"DEM (640 steps per τ_p); coupling interval Δt_c = τ_p/{list(intervals)} (τ_p = m/β = "
                  f"{tau * 1e3:.3f} ms). Closed form at t = τ_p: v_z = U (1 − 1/e), exchanged momentum m v_z. "
                  "Held forces are explicit Euler in Δt_c: first order.")
    study.rows += [Row("held forces, particle response", "|Δv_z|/v_z at τ_p", dt_c, np.array(errors), 1.0,
                       variable="Δt", fit=slice(-4, None)),
                   Row("held forces, exchanged momentum (fluid side)", "|ΔP|/P at τ_p", dt_c, np.array(momentum), 1.0,
                       variable="Δt", fit=slice(-4, None))]
    study.checks += [
        Check("fluid's loss = particle's gain (drag operator vs DEM)", balance, 1e-9,
              "1e-9: round-off of the DEM's velocity update summed over the steps"),
        Check("forces re-evaluated every DEM step, Δt_c = τ_p/10", every_err, 2e-3,
              "2e-3 ≥ the explicit Euler error of the DEM step, ≈ Δt/(2τ_p) e⁻¹/(1 − e⁻¹) = 6e-4",
              note=f"held forces at the same Δt_c: {errors[0]:.3g}"),
        Check("driver: a neutrally buoyant particle does not settle, |v_z| / (g τ_p)", vz_drv / g_tau, 1e-4,
              "1e-4 (a missing buoyancy gives ≈ 0.3 in 10 steps = 0.9 τ_p; the secondary flow ≈ 1e-6)"),
    ]
    study.check_label = "relative difference [-]"
    study.seconds = time.perf_counter() - start
    return study


def studies(quick=True):
    return [partial(pressure_force_study, quick), partial(stress_force_study, quick), partial(kernel_study, quick),
            partial(coupled_step_study, quick)]
