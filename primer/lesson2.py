"""Lesson 2 — a Newtonian solve with scikit-fem: profiles, torque by Eq 7, meshes M1–M3 and the GCI.

Run: ``python -m primer.lesson2 [--out DIR] [--quick]``. Reproduces the paper's Figs 3, 4 and 5 in
the meridian plane (r, z) and writes a Celik-style GCI table for P1 on M1–M3.
"""
from __future__ import annotations

import numpy as np

from . import analytic, fem
from ._lesson import Timer, figure, parse_args, print_table, save, status, write_results
from .convergence import gci
from .geometry import ParallelPlate
from .rheology import Newtonian

ETA = 1e-3


def run(argv=None) -> dict:
    args = parse_args(2, __doc__.splitlines()[0], argv)
    plate = ParallelPlate(15e-3, 0.5e-3)
    R, H = plate.radius, plate.gap
    law = Newtonian(ETA)
    om = plate.angular_velocity(100.0)

    # Fig 3: v_θ(z) and τ_θz(z) at several radii, P1 on M1 (P2 is exact: nothing to see)
    sol = fem.solve_swirl(plate, law, 100.0, mesh="M1", order=1)
    z = np.linspace(0, H, 9)
    fig, (a, b) = figure(1, 2, figsize=(9, 3.6))
    for i, frac in enumerate((0.25, 0.5, 0.75, 0.95)):
        r = frac * R
        c = f"C{i}"
        a.plot(analytic.velocity_torsional(r, z, om, H) * 1e3, z * 1e3, "-", color=c)
        a.plot(sol.velocity(np.full_like(z, r), z) * 1e3, z * 1e3, "o", color=c, ms=4, label=f"r = {r*1e3:.2f} mm")
        dz = 1e-3 * H
        zz = np.clip(z, dz, H - dz)
        dvdz = (sol.velocity(np.full_like(z, r), zz + dz) - sol.velocity(np.full_like(z, r), zz - dz)) / (2 * dz)
        b.plot(np.full_like(z, analytic.shear_stress_newtonian(r, om, ETA, H)), z * 1e3, "-", color=c)
        b.plot(ETA * dvdz, z * 1e3, "o", color=c, ms=4)
    a.set(xlabel="$v_\\theta$ [mm/s]", ylabel="z [mm]", title="(a) $v_\\theta$: Eq 6 (lines), P1 on M1 (dots)")
    b.set(xlabel="$\\tau_{\\theta z}$ [Pa]", ylabel="z [mm]", title="(b) $\\tau_{\\theta z}$ at $\\dot\\gamma_R$ = 100 1/s")
    a.legend(fontsize=8)
    save(fig, args.out, "fig3_profiles.png")

    # Fig 4: velocity magnitude, meridian plane and a top view of the mid-plane
    sol2 = fem.solve_swirl(plate, law, 100.0, mesh="M2", order=2)
    rr, zz = np.meshgrid(np.linspace(0, R, 121), np.linspace(0, H, 41))
    speed = np.abs(sol2.velocity(rr, zz))
    fig, (a, b) = figure(1, 2, figsize=(10, 3.8), gridspec_kw={"width_ratios": [2.2, 1]})
    cs = a.contourf(rr * 1e3, zz * 1e3, speed * 1e3, levels=20, cmap="viridis")
    fig.colorbar(cs, ax=a, label="|v| [mm/s]")
    a.set(xlabel="r [mm]", ylabel="z [mm]", title="(a) |v| in the meridian plane (z stretched)")
    a.grid(False)
    x, y = np.meshgrid(np.linspace(-R, R, 161), np.linspace(-R, R, 161))
    rad = np.hypot(x, y)
    top = np.where(rad <= R, sol2.velocity(np.minimum(rad, R), np.full_like(rad, 0.5 * H)), np.nan)
    cs2 = b.contourf(x * 1e3, y * 1e3, top * 1e3, levels=20, cmap="viridis")
    b.set_aspect("equal")
    b.grid(False)
    b.set(xlabel="x [mm]", ylabel="y [mm]", title="(b) |v| at z = H/2")
    fig.colorbar(cs2, ax=b, label="|v| [mm/s]")
    save(fig, args.out, "fig4_velocity.png")

    # Fig 5: torque vs shear rate, analytic line vs markers, relative error panel
    rates = np.linspace(10.0, 100.0, 4 if args.quick else 10)
    meshes = ("M1", "M2", "M3")
    torque = {(o, m): [] for o in (1, 2) for m in meshes}
    reaction = {(o, m): [] for o in (1, 2) for m in meshes}
    with Timer() as timer:
        for o in (1, 2):
            for m in meshes:
                for g in rates:
                    s = fem.solve_swirl(plate, law, g, mesh=m, order=o)
                    torque[o, m].append(s.torque)
                    reaction[o, m].append(s.torque_reaction)
    exact = analytic.torque_newtonian(plate.angular_velocity(rates), ETA, R, H)
    fig, (a, b) = figure(2, 1, figsize=(6, 6.5), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    g_line = np.linspace(0, 100, 101)
    a.plot(g_line, analytic.torque_newtonian(plate.angular_velocity(g_line), ETA, R, H) * 1e6, "k-", label="Eq 8")
    marks = {"M1": "o", "M2": "s", "M3": "^"}
    for m in meshes:
        a.plot(rates, np.array(torque[1, m]) * 1e6, marks[m], mfc="none", label=f"P1 {m}, Eq 7")
        b.semilogy(rates, np.abs(np.array(torque[1, m]) / exact - 1) * 100, marks[m] + "-", mfc="none", label=f"P1 {m}, Eq 7")
        b.semilogy(rates, np.abs(np.array(reaction[1, m]) / exact - 1) * 100, marks[m] + "--", label=f"P1 {m}, reaction")
    b.semilogy(rates, np.maximum(np.abs(np.array(torque[2, "M1"]) / exact - 1), 1e-16) * 100, "k*", label="P2 M1 (exact)")
    b.axhline(0.15, color="r", lw=0.8, label="paper, OpenFOAM 3-D FV: < 0.15 %")
    a.set(ylabel="torque [µN m]", title="Newtonian torque (paper Fig 5)")
    b.set(xlabel="$\\dot\\gamma_R$ [1/s]", ylabel="|relative error| [%]")
    a.legend(fontsize=8)
    b.set_ylim(1e-15, 30)
    b.legend(fontsize=7, ncol=3, loc="upper center", bbox_to_anchor=(0.5, -0.3))
    save(fig, args.out, "fig5_torque.png")

    # GCI on M1–M3 (Celik et al. 2008) for P1, both torque estimates, at γ̇_R = 100
    h = [fem.cell_size(fem.rheometer_mesh(plate, m)) for m in meshes]
    table = {}
    for name, data in (("surface", torque), ("reaction", reaction)):
        res = gci(h, [data[1, m][-1] for m in meshes])
        table[name] = res.as_dict() | {"exact": float(exact[-1]),
                                       "true_error_of_extrapolation": float(res.extrapolated / exact[-1] - 1)}
    p2_err = max(abs(t / e - 1) for t, e in zip(torque[2, "M1"], exact))
    results = {
        "rates": rates, "exact": exact,
        "torque": {f"P{o}_{m}": v for (o, m), v in torque.items()},
        "torque_reaction": {f"P{o}_{m}": v for (o, m), v in reaction.items()},
        "p2_m1_max_rel_error": p2_err, "gci_p1_at_100": table, "sweep_seconds": timer.seconds,
    }
    write_results(args.out, results)
    rows = [[f"P1 {m}"] + [abs(torque[1, m][-1] / exact[-1] - 1), abs(reaction[1, m][-1] / exact[-1] - 1)] for m in meshes]
    rows.append(["P2 M1", abs(torque[2, "M1"][-1] / exact[-1] - 1), abs(reaction[2, "M1"][-1] / exact[-1] - 1)])
    print_table("Lesson 2: |relative torque error| at γ̇_R = 100 1/s", ["mesh", "Eq 7 surface", "reaction"], rows)
    print_table("GCI (Celik 2008), P1 on M1–M3", ["estimate", "p", "φ_ext", "GCI_fine", "true err of φ_ext", "status"],
                [[k, v["observed_order"], v["extrapolated"], v["gci_fine"], v["true_error_of_extrapolation"],
                  status(abs(v["true_error_of_extrapolation"]) < v["gci_fine"] + 1e-12)] for k, v in table.items()])
    print(f"  P2 on M1: max |relative error| {p2_err:.1e} ({status(p2_err < 1e-10)}); sweep {timer.seconds:.1f} s")
    return results


if __name__ == "__main__":
    run()
