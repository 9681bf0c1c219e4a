"""Lesson 2 — a Newtonian solve with scikit-fem: profiles, torque by Eq 7, meshes M1–M3 and the GCI.

Run: ``python -m primer.lesson2 [--out DIR] [--quick]``. Reproduces the paper's Figs 3, 4 and 5 in
the meridian plane (r, z) and writes a Celik-style GCI table for P1 on M1–M3.
"""
from __future__ import annotations

import sys

import numpy as np

from . import analytic, fem
from ._lesson import Timer, figure, lesson_main, print_table, save, status
from .convergence import gci
from .geometry import ParallelPlate
from .rheology import Newtonian

TITLE = "Newtonian FEM"
ETA = 1e-3
PARAMETERS = {"quick": dict(viscosity=ETA, radius=15e-3, gap=0.5e-3, n_rates=4),
              "full": dict(viscosity=ETA, radius=15e-3, gap=0.5e-3, n_rates=10)}
SUMMARY = "summary"
MESHES = ("M1", "M2", "M3")


def compute(params: dict, seed: int = 0) -> dict:
    """P1/P2 solves on M1–M3: profiles, the velocity field, torque by Eq 7 and by reaction, the GCI."""
    plate = ParallelPlate(params["radius"], params["gap"])
    R, H, eta = plate.radius, plate.gap, params["viscosity"]
    law = Newtonian(eta)
    om = plate.angular_velocity(100.0)
    fd = {}

    # Fig 3: v_θ(z) and τ_θz(z) at several radii, P1 on M1 (P2 is exact: nothing to see)
    sol = fem.solve_swirl(plate, law, 100.0, mesh="M1", order=1)
    z = np.linspace(0, H, 9)
    fd["z"], fd["radii"] = z, np.array([0.25, 0.5, 0.75, 0.95]) * R
    v_ex, v_num, tau_ex, tau_num = [], [], [], []
    for r in fd["radii"]:
        v_ex.append(analytic.velocity_torsional(r, z, om, H))
        v_num.append(sol.velocity(np.full_like(z, r), z))
        dz = 1e-3 * H
        zz = np.clip(z, dz, H - dz)
        dvdz = (sol.velocity(np.full_like(z, r), zz + dz) - sol.velocity(np.full_like(z, r), zz - dz)) / (2 * dz)
        tau_ex.append(np.full_like(z, analytic.shear_stress_newtonian(r, om, eta, H)))
        tau_num.append(eta * dvdz)
    fd |= {"v_exact": np.array(v_ex), "v_p1": np.array(v_num), "tau_exact": np.array(tau_ex), "tau_p1": np.array(tau_num)}

    # Fig 4: velocity magnitude, meridian plane and a top view of the mid-plane
    sol2 = fem.solve_swirl(plate, law, 100.0, mesh="M2", order=2)
    rr, zz = np.meshgrid(np.linspace(0, R, 121), np.linspace(0, H, 41))
    fd["meridian_r"], fd["meridian_z"], fd["meridian_speed"] = rr, zz, np.abs(sol2.velocity(rr, zz))
    x, y = np.meshgrid(np.linspace(-R, R, 161), np.linspace(-R, R, 161))
    rad = np.hypot(x, y)
    fd["top_x"], fd["top_y"] = x, y
    fd["top_speed"] = np.where(rad <= R, sol2.velocity(np.minimum(rad, R), np.full_like(rad, 0.5 * H)), np.nan)

    # Fig 5: torque vs shear rate on M1–M3, P1 and P2, both estimates
    rates = np.linspace(10.0, 100.0, params["n_rates"])
    torque = {(o, m): [] for o in (1, 2) for m in MESHES}
    reaction = {(o, m): [] for o in (1, 2) for m in MESHES}
    with Timer() as timer:
        for o in (1, 2):
            for m in MESHES:
                for g in rates:
                    s = fem.solve_swirl(plate, law, g, mesh=m, order=o)
                    torque[o, m].append(s.torque)
                    reaction[o, m].append(s.torque_reaction)
    exact = analytic.torque_newtonian(plate.angular_velocity(rates), eta, R, H)
    g_line = np.linspace(0, 100, 101)
    fd["g_line"], fd["exact_line"] = g_line, analytic.torque_newtonian(plate.angular_velocity(g_line), eta, R, H)

    # the rim: a "slip" condition brakes the fluid, a stationary wall makes an edge singularity (P2, reaction)
    T100 = analytic.torque_newtonian(om, eta, R, H)
    rim = {"slip_M2": fem.solve_swirl(plate, law, 100.0, mesh="M2", order=2, rim="slip").torque_reaction / T100 - 1,
           "wall": {m: fem.solve_swirl(plate, law, 100.0, mesh=m, order=2, rim="wall").torque_reaction / T100 - 1
                    for m in MESHES}}

    # GCI on M1–M3 (Celik et al. 2008) for P1, both torque estimates, at γ̇_R = 100
    h = [fem.cell_size(fem.rheometer_mesh(plate, m)) for m in MESHES]
    table = {}
    for name, data in (("surface", torque), ("reaction", reaction)):
        res = gci(h, [data[1, m][-1] for m in MESHES])
        table[name] = res.as_dict() | {"exact": float(exact[-1]),
                                       "true_error_of_extrapolation": float(res.extrapolated / exact[-1] - 1)}
    p2_err = max(abs(t / e - 1) for t, e in zip(torque[2, "M1"], exact))
    err100 = {f"P{o}_{m}": {"surface": abs(torque[o, m][-1] / exact[-1] - 1),
                            "reaction": abs(reaction[o, m][-1] / exact[-1] - 1)} for o in (1, 2) for m in MESHES}
    err_m3 = err100["P1_M3"]["reaction"]
    g = table["reaction"]
    summary = [
        dict(figure="Fig 5", quantity="Newtonian torque error", paper="< 0.15 %", primer=f"{100 * err_m3:.4f} % (P1)",
             mesh="M3", time="steady", status=status(err_m3 < 1.5e-3)),
        dict(figure="Fig 5", quantity="Newtonian torque error, P2", paper="—", primer=f"{p2_err:.1e}",
             mesh="M1", time="steady", status=status(p2_err < 1e-10)),
        dict(figure="GCI", quantity="P1 observed order (reaction torque)", paper="2 (theory)",
             primer=f"{g['observed_order']:.3f}", mesh="M1–M3", time="steady",
             status=status(abs(g["observed_order"] - 2) < 0.1)),
    ]
    return {
        "rates": rates, "exact": exact,
        "torque": {f"P{o}_{m}": v for (o, m), v in torque.items()},
        "torque_reaction": {f"P{o}_{m}": v for (o, m), v in reaction.items()},
        "rel_error_at_100": err100, "rim_conditions": rim,
        "p2_m1_max_rel_error": p2_err, "gci_p1_at_100": table, "sweep_seconds": timer.seconds,
        "summary": summary, "figure_data": fd,
    }


def plot(results: dict, out) -> None:
    fd = results["figure_data"]
    fig, (a, b) = figure(1, 2, figsize=(9, 3.6))
    for i, r in enumerate(fd["radii"]):
        c = f"C{i}"
        a.plot(fd["v_exact"][i] * 1e3, fd["z"] * 1e3, "-", color=c)
        a.plot(fd["v_p1"][i] * 1e3, fd["z"] * 1e3, "o", color=c, ms=4, label=f"r = {r*1e3:.2f} mm")
        b.plot(fd["tau_exact"][i], fd["z"] * 1e3, "-", color=c)
        b.plot(fd["tau_p1"][i], fd["z"] * 1e3, "o", color=c, ms=4)
    a.set(xlabel="$v_\\theta$ [mm/s]", ylabel="z [mm]", title="(a) $v_\\theta$: Eq 6 (lines), P1 on M1 (dots)")
    b.set(xlabel="$\\tau_{\\theta z}$ [Pa]", ylabel="z [mm]", title="(b) $\\tau_{\\theta z}$ at $\\dot\\gamma_R$ = 100 1/s")
    a.legend(fontsize=8)
    save(fig, out, "fig3_profiles.png")

    fig, (a, b) = figure(1, 2, figsize=(10, 3.8), gridspec_kw={"width_ratios": [2.2, 1]})
    cs = a.contourf(fd["meridian_r"] * 1e3, fd["meridian_z"] * 1e3, fd["meridian_speed"] * 1e3, levels=20, cmap="viridis")
    fig.colorbar(cs, ax=a, label="|v| [mm/s]")
    a.set(xlabel="r [mm]", ylabel="z [mm]", title="(a) |v| in the meridian plane (z stretched)")
    a.grid(False)
    cs2 = b.contourf(fd["top_x"] * 1e3, fd["top_y"] * 1e3, fd["top_speed"] * 1e3, levels=20, cmap="viridis")
    b.set_aspect("equal")
    b.grid(False)
    b.set(xlabel="x [mm]", ylabel="y [mm]", title="(b) |v| at z = H/2")
    fig.colorbar(cs2, ax=b, label="|v| [mm/s]")
    save(fig, out, "fig4_velocity.png")

    rates, exact = np.asarray(results["rates"]), np.asarray(results["exact"])
    torque = {k: np.asarray(v) for k, v in results["torque"].items()}
    reaction = {k: np.asarray(v) for k, v in results["torque_reaction"].items()}
    fig, (a, b) = figure(2, 1, figsize=(6, 6.5), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    a.plot(fd["g_line"], fd["exact_line"] * 1e6, "k-", label="Eq 8")
    marks = {"M1": "o", "M2": "s", "M3": "^"}
    for m in MESHES:
        a.plot(rates, torque[f"P1_{m}"] * 1e6, marks[m], mfc="none", label=f"P1 {m}, Eq 7")
        b.semilogy(rates, np.abs(torque[f"P1_{m}"] / exact - 1) * 100, marks[m] + "-", mfc="none", label=f"P1 {m}, Eq 7")
        b.semilogy(rates, np.abs(reaction[f"P1_{m}"] / exact - 1) * 100, marks[m] + "--", label=f"P1 {m}, reaction")
    b.semilogy(rates, np.maximum(np.abs(torque["P2_M1"] / exact - 1), 1e-16) * 100, "k*", label="P2 M1 (exact)")
    b.axhline(0.15, color="r", lw=0.8, label="paper, OpenFOAM 3-D FV: < 0.15 %")
    a.set(ylabel="torque [µN m]", title="Newtonian torque (paper Fig 5)")
    b.set(xlabel="$\\dot\\gamma_R$ [1/s]", ylabel="|relative error| [%]")
    a.legend(fontsize=8)
    b.set_ylim(1e-15, 30)
    b.legend(fontsize=7, ncol=3, loc="upper center", bbox_to_anchor=(0.5, -0.3))
    save(fig, out, "fig5_torque.png")


def report(results: dict) -> None:
    e, table, p2_err = results["rel_error_at_100"], results["gci_p1_at_100"], results["p2_m1_max_rel_error"]
    rows = [[f"P1 {m}", e[f"P1_{m}"]["surface"], e[f"P1_{m}"]["reaction"]] for m in MESHES]
    rows.append(["P2 M1", e["P2_M1"]["surface"], e["P2_M1"]["reaction"]])
    print_table("Lesson 2: |relative torque error| at γ̇_R = 100 1/s", ["mesh", "Eq 7 surface", "reaction"], rows)
    print_table("GCI (Celik 2008), P1 on M1–M3", ["estimate", "p", "φ_ext", "GCI_fine", "true err of φ_ext", "status"],
                [[k, v["observed_order"], v["extrapolated"], v["gci_fine"], v["true_error_of_extrapolation"],
                  status(abs(v["true_error_of_extrapolation"]) < v["gci_fine"] + 1e-12)] for k, v in table.items()])
    print(f"  P2 on M1: max |relative error| {p2_err:.1e} ({status(p2_err < 1e-10)}); "
          f"sweep {results['sweep_seconds']:.1f} s")


def run(argv=None) -> dict:
    return lesson_main(sys.modules[__name__], argv)


if __name__ == "__main__":
    run()
