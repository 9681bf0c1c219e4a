r"""An independent solver of the swirl equation: finite differences in py-pde on ``CylindricalSymGrid``.

Newtonian spin-up, v = v_θ(r, z, t):

    ∂v/∂t = ν (∇²v − v/r²),   ∇²v = ∂²v/∂r² + (1/r) ∂v/∂r + ∂²v/∂z²  (py-pde's scalar Laplacian),

v = 0 on the bottom, v = rΩ on the top from t = 0 (impulsive start), and on the rim either
traction free, τ_rθ = η (∂v/∂r − v/R) = 0 (py-pde's "mixed" condition ∂v/∂r − v/R = 0), or "slip",
∂v/∂r = 0. Nothing is shared with primer's finite elements: strong form (not weak), cell-centred
central differences, ghost cells for the boundary conditions, py-pde's time stepping (scipy's RK45
with tight tolerances, so the time error is far below the space error). On the axis py-pde's centred
stencil needs no condition: at the first cell centre r = Δr/2 the ghost-cell coefficient
1/Δr² − 1/(2 r Δr) vanishes.

What the two codes catch that the other would not: see :data:`CATCHES` (also in the report).
"""
from __future__ import annotations

import time
from functools import partial

import numpy as np
from pde import CylindricalSymGrid, PDEBase, ScalarField

from primer.analytic import spin_up_velocity
from primer.fem import solve_swirl_transient
from primer.geometry import ParallelPlate
from primer.rheology import Newtonian

from .orders import Check, Row, Study

#: what each of the two codes would catch that the other would not (Markdown; printed in the report)
CATCHES = """\
* The FD code solves the strong form with the rim condition imposed explicitly; the FEM code gets the
  traction-free rim for free from the weak form and the −v/r² content from s_r = ∂v/∂r − v/r. A
  wrong weak form (missing −v/r, wrong r-weight, wrong natural condition, a "slip" term of the wrong
  sign) moves FEM away from FD; FD alone cannot see it.
* FEM has no ghost cells and no axis stencil. An error in FD's boundary discretisation (ghost value
  of the mixed condition, the value condition at the plate, the axis) moves FD away from FEM;
  FEM alone cannot see it.
* The analytic series checks the problem statement (ν = η/ρ, the impulsive start, t measured from
  the jump) but only for v ∝ r, where the radial operator vanishes; the "slip" rim has no analytic
  solution and a radial structure, and there only the two codes can check each other.
* Time: FD integrates with an adaptive RK45 at tight tolerance, FEM with BDF2 and a damped
  (Rannacher) start for the impulsive jump. A fault in FEM's start-up or scheme (CN's undamped
  oscillation, a source sampled at the wrong time) shows against FD at the same instants.
* MMS (`verification.orders`) checks that the FEM solves *its* equations; it would not notice the
  equations being the wrong ones as long as the sympy strong form has the same mistake. The FD code
  starts from py-pde's Laplacian, an implementation of the operator that does not pass through
  primer's strong form at all.
* Both directions are tested (`tests/test_verification.py`): FEM with −v/r dropped from s_r leaves
  FD's error band; FD with −v/r² dropped fails its own comparison with the analytic series.
"""

#: the paper's gap and water, with a short plate (R = 4H) so that the slip rim's layer (width ≈ H)
#: is a sizeable part of the domain.
PLATE = ParallelPlate(radius=2e-3, gap=0.5e-3)
VISCOSITY, DENSITY, OMEGA = 1e-3, 1000.0, 1.0      # Pa s, kg/m³, rad/s
NU = VISCOSITY / DENSITY
SAFETY_FACTOR = 1.25


class SwirlSpinUp(PDEBase):
    """∂v/∂t = ν (∇²v − v/r²) on a ``CylindricalSymGrid`` with the rheometer's boundary conditions."""

    def __init__(self, grid: CylindricalSymGrid, plate=PLATE, kinematic_viscosity=NU, omega=OMEGA, rim="free"):
        super().__init__()
        if rim not in ("free", "slip"):
            raise ValueError(f"rim = {rim!r} is not allowed: use 'free' (τ_rθ = 0) or 'slip' (∂v/∂r = 0)")
        self.nu = kinematic_viscosity
        rim_bc = {"type": "mixed", "value": -1.0 / plate.radius, "const": 0.0} if rim == "free" else {"derivative": 0.0}
        bc = {"r": rim_bc, "z-": {"value": 0.0}, "z+": {"value": omega * grid.axes_coords[0]}}
        self.bcs = grid.get_boundary_conditions(bc)    # parsed once: py-pde re-parses dicts on every call
        self.inv_r2 = 1.0 / grid.cell_coords[..., 0] ** 2

    def evolution_rate(self, state, t=0):
        return self.nu * (state.laplace(self.bcs) - state * self.inv_r2)


def grid(nr, nz, plate=PLATE) -> CylindricalSymGrid:
    return CylindricalSymGrid(plate.radius, (0.0, plate.gap), (nr, nz))


def solve_fd(nr, nz, times, rim="free", plate=PLATE, rtol=1e-9):
    """FD fields at ``times`` [s] (increasing), from rest at t = 0."""
    g = grid(nr, nz, plate)
    eq = SwirlSpinUp(g, plate, rim=rim)
    state, t_prev, out = ScalarField(g, 0.0), 0.0, {}
    for t in times:
        state = eq.solve(state, t_range=(t_prev, t), solver="scipy", method="RK45", rtol=rtol, atol=1e-14 * OMEGA,
                         tracker=None)
        out[t], t_prev = state.copy(), t
    return out


def analytic_study(quick=True) -> Study:
    """py-pde FD against ``primer.analytic.spin_up_velocity``: max-norm error, observed order 2."""
    H, R = PLATE.gap, PLATE.radius
    levels = (8, 16, 32, 64) if quick else (8, 16, 32, 64, 128)
    times = (0.025, 0.1)            # ν t / H² = 0.1 and 0.4
    start = time.perf_counter()
    errors = {t: [] for t in times}
    radial_spread = 0.0
    for n in levels:
        fields = solve_fd(4, n, times)      # the radial direction is exact for v ∝ r (checked below)
        c = fields[times[0]].grid.cell_coords
        for t in times:
            exact = spin_up_velocity(c[..., 0], c[..., 1], t, OMEGA, H, NU)
            errors[t].append(np.abs(fields[t].data - exact).max() / (R * OMEGA))
            f = fields[t].data / c[..., 0]                      # v / r, should not depend on r
            radial_spread = max(radial_spread, np.abs(f - f.mean(axis=0)).max() / np.abs(f).max())
    h = H / np.array(levels)
    study = Study("pypde-analytic", "py-pde finite differences vs the spin-up series",
                  f"SwirlSpinUp (py-pde PDEBase, CylindricalSymGrid 4 × n_z, n_z = {list(levels)}), R = {R * 1e3:g} mm, "
                  f"H = {H * 1e3:g} mm, ν = {NU:g} m²/s, Ω = {OMEGA:g} rad/s, impulsive start, traction-free rim; "
                  "max over cell centres of |v − v_exact| / (RΩ).")
    for t in times:
        study.rows.append(Row("py-pde FD (RK45)", f"max|e|/(RΩ), t = {t:g} s", h, np.array(errors[t]), 2.0,
                              fit=slice(-4, None)))
    smallest = min(min(e) for e in errors.values())
    study.checks.append(Check("radial error: max |v/r − mean_r(v/r)| / max|v/r|", radial_spread, 1e-3 * smallest,
                              "10⁻³ × the smallest axial error measured"))
    study.notes.append("v = rΩ f(z, t) is reproduced in r by the space discretisation exactly: the centred "
                       "r-stencil of ∇²v − v/r² vanishes on v ∝ r, and so does the ghost value of the mixed rim "
                       "condition. What is left of an r-dependence of v/r (the check) is RK45's tolerance — it "
                       "scales with rtol (4e-9, 3e-11, 1e-11 for rtol = 1e-7, 1e-9, 1e-11 on 4 × 32) — and is "
                       "below 10⁻³ of the axial error, so 4 radial cells suffice and h = Δz is the abscissa.")
    study.seconds = time.perf_counter() - start
    return study


def _fem(nr, nz, times, rim, dt):
    # primer's transient, P2, BDF2 with its default damped (Rannacher) start for the impulsive jump
    res = solve_swirl_transient(PLATE, Newtonian(VISCOSITY), omega=OMEGA, density=DENSITY, t_end=max(times), dt=dt,
                                scheme="BDF2", mesh=(nr, nz), order=2, rim=rim, snapshot_times=times)
    return {t: res.snapshots[t] for t in times}, res.discretisation


def comparison_study(quick=True, rims=("free", "slip"), times=(0.02, 0.05, 0.1)) -> Study:
    """py-pde FD against primer's scikit-fem transient at the same times and points.

    Each code reports its own discretisation error by Richardson on its own pair of grids (both
    second order: FD in Δr, Δz, verified by :func:`analytic_study`; FEM in Δt, BDF2 — P2 in space is
    higher, so order 2 over-estimates its error): e = |φ_fine − φ_coarse| / (2² − 1). The codes agree
    when max |φ_FD − φ_FEM| ≤ F_s (e_FD + e_FEM) over the probes at each time, with F_s = 1.25 the
    safety factor of the GCI (Celik et al. 2008): a Richardson estimate is an estimate, and when one
    code's error dominates the bound is otherwise met with equality in exact arithmetic.
    """
    H, R = PLATE.gap, PLATE.radius
    pr, pz = np.meshgrid([0.5 * R, 0.75 * R, 0.9 * R], [0.25 * H, 0.5 * H, 0.75 * H], indexing="ij")
    points = np.stack([pr.ravel(), pz.ravel()], axis=1)
    fd_levels = ((32, 8), (64, 16)) if quick else ((64, 16), (128, 32))
    fem_levels = (((8, 4), 2e-3), ((16, 8), 1e-3)) if quick else (((16, 8), 1e-3), ((32, 16), 5e-4))
    start = time.perf_counter()
    study = Study("pypde-fem", "py-pde finite differences vs primer's scikit-fem transient",
                  f"R = {R * 1e3:g} mm, H = {H * 1e3:g} mm, water, impulsive start; probes r/R ∈ {{0.5, 0.75, 0.9}} × "
                  f"z/H ∈ {{0.25, 0.5, 0.75}}, t ∈ {list(times)} s; FD grids {list(fd_levels)}, FEM P2 meshes "
                  f"and BDF2 steps {[(m, f'{dt:g} s') for m, dt in fem_levels]}. Scale: RΩ = {R * OMEGA * 1e3:g} mm/s.")
    for rim in rims:
        # RK45 at rtol 1e-8: its error is 10⁴ below the FD space error compared here (≥ 1e-4 RΩ)
        fd = [solve_fd(nr, nz, times, rim, rtol=1e-8) for nr, nz in fd_levels]
        fem = [_fem(nr, nz, times, rim, dt) for (nr, nz), dt in fem_levels]
        for t in times:
            v_fd = [f[t].interpolate(points) for f in fd]
            v_fem = [d.probe(snaps[t], points[:, 0], points[:, 1]) for snaps, d in fem]
            e_fd = np.abs(v_fd[1] - v_fd[0]).max() / 3.0
            e_fem = np.abs(v_fem[1] - v_fem[0]).max() / 3.0
            gap = np.abs(v_fd[1] - v_fem[1]).max()
            study.checks.append(Check(f"rim = {rim}, t = {t:g} s: max |v_FD − v_FEM| / (RΩ)", gap / (R * OMEGA),
                                      SAFETY_FACTOR * (e_fd + e_fem) / (R * OMEGA),
                                      f"1.25 × (e_FD = {e_fd / (R * OMEGA):.2e} + e_FEM = {e_fem / (R * OMEGA):.2e})"))
    study.markdown = "### What each code would catch that the other would not\n\n" + CATCHES
    study.check_label = "max |v_FD − v_FEM| / (RΩ) and its bound 1.25 (e_FD + e_FEM) / (RΩ) [-]"
    study.seconds = time.perf_counter() - start
    return study


def studies(quick=True):
    return [partial(analytic_study, quick), partial(comparison_study, quick)]
