"""Lesson 1 — the exact answers: torsional flow, shear stress and torque (paper Eqs 6–9).

Run: ``python -m primer.lesson1 [--out DIR] [--quick]``. Writes lesson1_profiles.png,
lesson1_torque.png, lesson1_inversion.png and results.json; prints the torque table.
"""
from __future__ import annotations

import numpy as np

from . import analytic
from ._lesson import figure, parse_args, print_table, save, status, write_results
from .geometry import ParallelPlate

PAPER = dict(radius=15e-3, gap=0.5e-3, viscosity=1e-3, k=1e-3, flow_indices=(0.3, 0.6, 0.9))


def run(argv=None) -> dict:
    args = parse_args(1, __doc__.splitlines()[0], argv)
    plate = ParallelPlate(PAPER["radius"], PAPER["gap"])
    R, H, eta, k = plate.radius, plate.gap, PAPER["viscosity"], PAPER["k"]
    rates = np.linspace(0.0, 100.0, 11 if args.quick else 101)
    omega = plate.angular_velocity(rates)

    # profiles (Fig 3 of the paper, exact): v_θ linear in z, τ_θz constant in z, both ∝ r
    om100 = plate.angular_velocity(100.0)
    z = np.linspace(0.0, H, 50)
    radii = np.array([0.25, 0.5, 0.75, 1.0]) * R
    fig, (a, b) = figure(1, 2, figsize=(9, 3.6))
    for r in radii:
        a.plot(analytic.velocity_torsional(r, z, om100, H) * 1e3, z * 1e3, label=f"r = {r * 1e3:.2f} mm")
        b.plot(np.full_like(z, analytic.shear_stress_newtonian(r, om100, eta, H)), z * 1e3)
    a.set(xlabel="$v_\\theta$ [mm/s]", ylabel="z [mm]", title="(a) azimuthal velocity, Eq 6")
    b.set(xlabel="$\\tau_{\\theta z}$ [Pa]", ylabel="z [mm]", title="(b) shear stress, η = 1 mPa s")
    a.legend(fontsize=8)
    save(fig, args.out, "lesson1_profiles.png")

    # torque curves (Figs 5 and 6 of the paper, exact lines)
    curves = {"newtonian": analytic.torque_newtonian(omega, eta, R, H)}
    for n in PAPER["flow_indices"]:
        curves[f"power_law_n{n}"] = analytic.torque_power_law(omega, k, n, R, H)
    fig, ax = figure(figsize=(5.5, 4))
    ax.plot(rates, curves["newtonian"] * 1e6, "k-", label="Newtonian, Eq 8")
    for n in PAPER["flow_indices"]:
        ax.plot(rates, curves[f"power_law_n{n}"] * 1e6, label=f"power law n = {n}, Eq 9")
    ax.set(xlabel="rim shear rate $\\dot\\gamma_R$ [1/s]", ylabel="torque T [µN m]",
           title="Torque on the top plate (R = 15 mm, H = 0.5 mm, k = η = 1 mPa s)")
    ax.legend()
    save(fig, args.out, "lesson1_torque.png")

    # Weissenberg–Rabinowitsch: from a torque curve back to the true rim stress
    g = np.geomspace(1.0, 100.0, 12)
    fig, ax = figure(figsize=(5.5, 4))
    inversion = {}
    for n, color in zip(PAPER["flow_indices"], ("C0", "C1", "C2")):
        T = analytic.torque_power_law(plate.angular_velocity(g), k, n, R, H)
        tau = analytic.rim_shear_stress_weissenberg_rabinowitsch(g, T, R)
        apparent = 2 * T / (np.pi * R**3)   # the Newtonian shortcut τ_a = 2T/(πR³)
        inversion[f"n{n}"] = float(np.max(np.abs(tau / (k * g**n) - 1)))
        ax.loglog(g, k * g**n, "-", color="0.6")
        ax.loglog(g, tau, "o", ms=4, color=color, label=f"n = {n}: W–R")
        ax.loglog(g, apparent, "x", ms=5, color=color, label=f"n = {n}: 2T/(πR³)")
    ax.set(xlabel="$\\dot\\gamma_R$ [1/s]", ylabel="rim shear stress [Pa]",
           title="Recovering $k\\dot\\gamma^n$ (grey) from T($\\dot\\gamma_R$)")
    ax.legend(fontsize=7, ncol=2)
    save(fig, args.out, "lesson1_inversion.png")

    at100 = {name: float(c[-1]) for name, c in curves.items()}
    results = {
        "parameters": PAPER, "omega_at_100_per_s": om100, "torque_at_100_per_s": at100,
        "weissenberg_rabinowitsch_max_rel_error": inversion,
        "checks": {"newtonian_T_at_100": at100["newtonian"],
                   "newtonian_closed_form": np.pi * om100 * eta * R**4 / (2 * H)},
    }
    write_results(args.out, results)
    print_table("Lesson 1: torque at γ̇_R = 100 1/s (Ω = %.4f rad/s)" % om100, ["fluid", "T [N m]"],
                [[k_, v] for k_, v in at100.items()])
    print_table("Weissenberg–Rabinowitsch inversion", ["fluid", "max rel. error", "status"],
                [[k_, v, status(v < 1e-10)] for k_, v in inversion.items()])
    return results


if __name__ == "__main__":
    run()
