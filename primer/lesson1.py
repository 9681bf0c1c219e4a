"""Lesson 1 — the exact answers: torsional flow, shear stress and torque (paper Eqs 6–9).

Run: ``python -m primer.lesson1 [--out DIR] [--quick]``. Writes lesson1_profiles.png,
lesson1_torque.png, lesson1_inversion.png and results.json; prints the torque table.
"""
from __future__ import annotations

import sys

import numpy as np

from . import analytic
from ._lesson import figure, lesson_main, print_table, save, status
from .geometry import ParallelPlate

TITLE = "Exact torque"
PAPER = dict(radius=15e-3, gap=0.5e-3, viscosity=1e-3, k=1e-3, flow_indices=(0.3, 0.6, 0.9))
PARAMETERS = {"quick": dict(PAPER, n_rates=11), "full": dict(PAPER, n_rates=101)}
SUMMARY = "summary"


def compute(params: dict, seed: int = 0) -> dict:
    """Torques (Eqs 8–9), profiles (Eq 6) and the Weissenberg–Rabinowitsch inversion, all exact."""
    plate = ParallelPlate(params["radius"], params["gap"])
    R, H, eta, k = plate.radius, plate.gap, params["viscosity"], params["k"]
    flow_indices = params["flow_indices"]
    rates = np.linspace(0.0, 100.0, params["n_rates"])
    omega = plate.angular_velocity(rates)
    om100 = plate.angular_velocity(100.0)
    fig = {"rates": rates, "z": np.linspace(0.0, H, 50), "radii": np.array([0.25, 0.5, 0.75, 1.0]) * R}
    fig["v_theta"] = np.array([analytic.velocity_torsional(r, fig["z"], om100, H) for r in fig["radii"]])
    fig["tau"] = np.array([analytic.shear_stress_newtonian(r, om100, eta, H) for r in fig["radii"]])
    curves = {"newtonian": analytic.torque_newtonian(omega, eta, R, H)}
    for n in flow_indices:
        curves[f"power_law_n{n}"] = analytic.torque_power_law(omega, k, n, R, H)
    fig |= {f"torque_{name}": c for name, c in curves.items()}
    # Weissenberg–Rabinowitsch: from a torque curve back to the true rim stress
    g = np.geomspace(1.0, 100.0, 12)
    fig["wr_rates"] = g
    inversion, shortcut = {}, {}
    for n in flow_indices:
        T = analytic.torque_power_law(plate.angular_velocity(g), k, n, R, H)
        tau = analytic.rim_shear_stress_weissenberg_rabinowitsch(g, T, R)
        apparent = 2 * T / (np.pi * R**3)   # the Newtonian shortcut τ_a = 2T/(πR³)
        inversion[f"n{n}"] = float(np.max(np.abs(tau / (k * g**n) - 1)))
        shortcut[f"n{n}"] = float(np.mean(apparent / tau) - 1)
        fig[f"wr_tau_n{n}"], fig[f"wr_apparent_n{n}"] = tau, apparent
    at100 = {name: float(c[-1]) for name, c in curves.items()}
    closed = np.pi * om100 * eta * R**4 / (2 * H)
    return {
        "parameters": {k_: v for k_, v in params.items() if k_ in PAPER}, "omega_at_100_per_s": om100,
        "torque_at_100_per_s": at100,
        "weissenberg_rabinowitsch_max_rel_error": inversion,
        "weissenberg_rabinowitsch_worst": max(inversion.values()),
        "newtonian_shortcut_overestimate": shortcut,
        "checks": {"newtonian_T_at_100": at100["newtonian"], "newtonian_closed_form": closed},
        "summary": [dict(figure="Eq 8", quantity="T at γ̇_R = 100 1/s [N m]", paper="(closed form)",
                         primer=f"{at100['newtonian']:.4e}", mesh="exact", time="steady",
                         status=status(abs(at100["newtonian"] / closed - 1) < 1e-12))],
        "figure_data": fig,
    }


def plot(results: dict, out) -> None:
    fd, p = results["figure_data"], results["parameters"]
    flow_indices = p["flow_indices"]
    # profiles (Fig 3 of the paper, exact): v_θ linear in z, τ_θz constant in z, both ∝ r
    fig, (a, b) = figure(1, 2, figsize=(9, 3.6))
    for r, v, tau in zip(fd["radii"], fd["v_theta"], fd["tau"]):
        a.plot(v * 1e3, fd["z"] * 1e3, label=f"r = {r * 1e3:.2f} mm")
        b.plot(np.full_like(fd["z"], tau), fd["z"] * 1e3)
    a.set(xlabel="$v_\\theta$ [mm/s]", ylabel="z [mm]", title="(a) azimuthal velocity, Eq 6")
    b.set(xlabel="$\\tau_{\\theta z}$ [Pa]", ylabel="z [mm]", title="(b) shear stress, η = 1 mPa s")
    a.legend(fontsize=8)
    save(fig, out, "lesson1_profiles.png")

    # torque curves (Figs 5 and 6 of the paper, exact lines)
    rates = fd["rates"]
    fig, ax = figure(figsize=(5.5, 4))
    ax.plot(rates, fd["torque_newtonian"] * 1e6, "k-", label="Newtonian, Eq 8")
    for n in flow_indices:
        ax.plot(rates, fd[f"torque_power_law_n{n}"] * 1e6, label=f"power law n = {n}, Eq 9")
    ax.set(xlabel="rim shear rate $\\dot\\gamma_R$ [1/s]", ylabel="torque T [µN m]",
           title="Torque on the top plate (R = 15 mm, H = 0.5 mm, k = η = 1 mPa s)")
    ax.legend()
    save(fig, out, "lesson1_torque.png")

    g = fd["wr_rates"]
    fig, ax = figure(figsize=(5.5, 4))
    for n, color in zip(flow_indices, ("C0", "C1", "C2")):
        ax.loglog(g, p["k"] * g**n, "-", color="0.6")
        ax.loglog(g, fd[f"wr_tau_n{n}"], "o", ms=4, color=color, label=f"n = {n}: W–R")
        ax.loglog(g, fd[f"wr_apparent_n{n}"], "x", ms=5, color=color, label=f"n = {n}: 2T/(πR³)")
    ax.set(xlabel="$\\dot\\gamma_R$ [1/s]", ylabel="rim shear stress [Pa]",
           title="Recovering $k\\dot\\gamma^n$ (grey) from T($\\dot\\gamma_R$)")
    ax.legend(fontsize=7, ncol=2)
    save(fig, out, "lesson1_inversion.png")


def report(results: dict) -> None:
    at100, inversion = results["torque_at_100_per_s"], results["weissenberg_rabinowitsch_max_rel_error"]
    print_table("Lesson 1: torque at γ̇_R = 100 1/s (Ω = %.4f rad/s)" % results["omega_at_100_per_s"],
                ["fluid", "T [N m]"], [[k_, v] for k_, v in at100.items()])
    print_table("Weissenberg–Rabinowitsch inversion", ["fluid", "max rel. error", "status"],
                [[k_, v, status(v < 1e-10)] for k_, v in inversion.items()])


def run(argv=None) -> dict:
    return lesson_main(sys.modules[__name__], argv)


if __name__ == "__main__":
    run()
