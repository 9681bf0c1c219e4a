r"""Solution verification on the paper's meshes: Richardson extrapolation and GCI of the torque.

The paper (§2.3) estimates its torque error on M1–M3 by Richardson extrapolation (its ref. 38,
Celik et al. 2008). Here the same procedure (``primer.convergence.gci``) is applied to primer's
torque (Eq 7, the surface integral on the top plate) with P1 elements on M1–M3 (15×4, 30×8, 60×16),
at the paper's top shear rate γ̇_R = 100 s⁻¹, R = 15 mm, H = 0.5 mm, η = k = 1e-3 (Pa s, Pa sⁿ), and
tabulated as Celik et al. 2008, Table 1. Because Eq 6 is exact for every GNF law, the exact torque is
known (Eqs 8, 9; ``torque_gnf``), so the table can also show how good the extrapolation is.

P2 is not tabulated with numbers: the torsional field v = rΩz/H lies in the P2 space, so P2 is exact
for the Newtonian case (differences at round-off, the GCI is undefined — ``gci`` says so) and exact
up to the quadrature of η(γ̇) for the power law (relative errors ≤ 1e-9 on M1, see the note).
"""
from __future__ import annotations

import time

import numpy as np

from primer.analytic import torque_gnf
from primer.convergence import gci
from primer.fem import cell_size, rheometer_mesh, solve_swirl
from primer.geometry import ParallelPlate
from primer.rheology import Newtonian, PowerLaw

from .orders import Check, Study

PLATE = ParallelPlate()          # R = 15 mm, H = 0.5 mm (paper §2.3)
SHEAR_RATE = 100.0               # 1/s
MESHES = ("M3", "M2", "M1")      # fine to coarse: mesh 1 is the finest (Celik's numbering)
CASES = {"Newtonian": Newtonian(1e-3), "power law n = 0.3": PowerLaw(1e-3, 0.3),
         "power law n = 0.6": PowerLaw(1e-3, 0.6), "power law n = 0.9": PowerLaw(1e-3, 0.9)}


class GCITable:
    """One column per case, rows as Celik et al. 2008 Table 1 (plus the exact torque and true errors)."""

    def __init__(self, order=1):
        self.order = order
        meshes = [rheometer_mesh(PLATE, m) for m in MESHES]
        self.cells = [m.t.shape[1] for m in meshes]
        self.h = [cell_size(m) for m in meshes]
        omega = PLATE.angular_velocity(SHEAR_RATE)
        self.columns = {}
        for name, law in CASES.items():
            T = [solve_swirl(PLATE, law, shear_rate=SHEAR_RATE, mesh=m, order=order).torque for m in MESHES]
            exact = float(torque_gnf(omega, law, PLATE.radius, PLATE.gap))
            self.columns[name] = (gci(self.h, T), exact)

    def plot(self, ax):
        """True relative torque error on M1–M3 with the GCI band of M3 and a slope-1 reference."""
        h = np.array(self.h)
        for k, (name, (res, exact)) in enumerate(self.columns.items()):
            err = np.abs(np.array(res.phi) / exact - 1.0)
            ax.loglog(h, err, "o-", color=f"C{k}", label=f"{name}: p = {res.observed_order:.2f}")
            ax.errorbar(h[0] * (0.94 + 0.04 * k), err[0], yerr=[[0.0], [res.gci_fine * abs(res.phi[0] / exact)]],
                        color=f"C{k}", capsize=3, lw=1)
        ref = 0.5 * err[0] * h / h[0]
        ax.loglog(h, ref, "k--", lw=1, label="slope 1 (offset)")
        ax.set_xlabel("cell size h (Celik Eq 1) [m]")
        ax.set_ylabel("|T_h / T_exact − 1| [-] (bar: GCI_fine on M3)")
        for x, m in zip(h, MESHES):
            ax.annotate(m, (x, ax.get_ylim()[0]), textcoords="offset points", xytext=(-6, 4), fontsize=8)

    def markdown(self) -> str:
        names = list(self.columns)
        head = "| Celik et al. 2008, Table 1 | " + " | ".join(names) + " |\n|---|" + "---|" * len(names) + "\n"
        g = lambda f: " | ".join(f(*self.columns[n]) for n in names)
        rows = [
            ("$N_1, N_2, N_3$ (triangles)", lambda r, e: ", ".join(str(c) for c in self.cells)),
            ("$h_1, h_2, h_3$ [mm]", lambda r, e: ", ".join(f"{h * 1e3:.4f}" for h in r.h)),
            ("$r_{21}$, $r_{32}$", lambda r, e: f"{r.refinement_ratios[0]:.3f}, {r.refinement_ratios[1]:.3f}"),
            ("$\\phi_1$ [N m]", lambda r, e: f"{r.phi[0]:.6e}"),
            ("$\\phi_2$ [N m]", lambda r, e: f"{r.phi[1]:.6e}"),
            ("$\\phi_3$ [N m]", lambda r, e: f"{r.phi[2]:.6e}"),
            ("$p$", lambda r, e: f"{r.observed_order:.4f}"),
            ("$\\phi_{ext}^{21}$ [N m]", lambda r, e: f"{r.extrapolated:.6e}"),
            ("$e_a^{21}$", lambda r, e: f"{100 * r.approx_relative_error:.4f} %"),
            ("$e_{ext}^{21}$", lambda r, e: f"{100 * r.extrapolated_relative_error:.4f} %"),
            ("$GCI_{fine}^{21}$", lambda r, e: f"{100 * r.gci_fine:.4f} %"),
            ("asymptotic ratio $GCI^{32}/(r_{21}^p GCI^{21})$", lambda r, e: f"{r.asymptotic_ratio:.4f}"),
            ("exact torque (Eq 8/9) [N m]", lambda r, e: f"{e:.6e}"),
            ("true error of $\\phi_1$", lambda r, e: f"{100 * abs(r.phi[0] / e - 1):.4f} %"),
            ("true error of $\\phi_{ext}^{21}$", lambda r, e: f"{100 * abs(r.extrapolated / e - 1):.2e} %"),
            ("exact inside $\\phi_1 \\pm GCI_{fine}^{21}$?", lambda r, e: "yes" if abs(r.phi[0] - e) <= r.gci_fine * abs(r.phi[0]) else "**no**"),
        ]
        return head + "".join(f"| {label} | {g(f)} |\n" for label, f in rows)


def gci_study(quick=True) -> Study:
    """The P1 GCI table; checks that the exact torque lies inside φ₁ ± GCI and that P2 is exact.

    Pass criteria (not tolerances on an order: the GCI is solution verification): for every case
    the exact torque is inside the GCI band of the fine solution and the asymptotic ratio is within
    0.05 of 1 (Celik's test that the three meshes are in the asymptotic range); for P2 Newtonian the
    three torques agree with Eq 8 to 1e-12 (P2 contains the exact field).
    """
    start = time.perf_counter()
    table = GCITable(order=1)
    study = Study("gci", "Richardson / GCI of the torque on M1–M3 (P1)",
                  f"R = {PLATE.radius * 1e3:g} mm, H = {PLATE.gap * 1e3:g} mm, γ̇_R = {SHEAR_RATE:g} 1/s, surface "
                  "torque (Eq 7), P1; mesh 1 = M3 (finest).")
    study.markdown = table.markdown()
    for name, (res, exact) in table.columns.items():
        err = abs(res.phi[0] - exact) / abs(res.phi[0])
        study.checks.append(Check(f"{name}: |φ1 − T_exact|/φ1 vs GCI_fine", err, res.gci_fine))
        study.checks.append(Check(f"{name}: |asymptotic ratio − 1|", abs(res.asymptotic_ratio - 1), 0.05))
    omega = PLATE.angular_velocity(SHEAR_RATE)
    exact = float(torque_gnf(omega, CASES["Newtonian"], PLATE.radius, PLATE.gap))
    p2 = [solve_swirl(PLATE, CASES["Newtonian"], shear_rate=SHEAR_RATE, mesh=m, order=2).torque for m in MESHES]
    dev = max(abs(t / exact - 1) for t in p2)
    study.checks.append(Check("Newtonian P2: max |T/T_Eq8 − 1| on M1–M3 (exact)", dev, 1e-12))
    res_p2 = gci(table.h, p2)
    pl = [solve_swirl(PLATE, CASES["power law n = 0.6"], shear_rate=SHEAR_RATE, mesh=m, order=2).torque for m in MESHES]
    exact_pl = table.columns["power law n = 0.6"][1]
    study.notes.append(f"P2, Newtonian: gci() returns p = {res_p2.observed_order} with the note '{res_p2.note}'; "
                       f"max relative error against Eq 8 on M1–M3 = {dev:.1e}. P2, power law n = 0.6: relative "
                       f"errors {', '.join(f'{abs(t / exact_pl - 1):.1e}' for t in pl)} on M3, M2, M1 — "
                       "the field is exact, what is left is the quadrature of η(γ̇) ∝ rⁿ⁻¹ near the axis.")
    study.plot = table.plot
    study.seconds = time.perf_counter() - start
    return study
