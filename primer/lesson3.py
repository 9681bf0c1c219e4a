"""Lesson 3 — shear-thinning fluids: power law (paper Fig 6), other GNF laws, Newton vs Picard.

Run: ``python -m primer.lesson3 [--out DIR] [--quick]``.
"""
from __future__ import annotations

import sys

import numpy as np

from . import analytic, fem
from ._lesson import Timer, figure, lesson_main, print_table, save, status
from .geometry import ParallelPlate
from .rheology import Carreau, Cross, HerschelBulkley, PowerLaw

TITLE = "Shear thinning"
K = 1e-3
PARAMETERS = {"quick": dict(k=K, radius=15e-3, gap=0.5e-3, rates=[1.0, 10.0, 40.0, 70.0, 100.0]),
              "full": dict(k=K, radius=15e-3, gap=0.5e-3, rates=np.linspace(10.0, 100.0, 10).tolist())}
SUMMARY = "summary"
FLOW_INDICES = (0.3, 0.6, 0.9)


def _laws():
    return {"Carreau": Carreau(eta0=1e-2, eta_inf=1e-3, time_constant=0.05, n=0.4),
            "Cross": Cross(eta0=1e-2, eta_inf=1e-3, time_constant=0.05, m=1.0),
            "Herschel-Bulkley": HerschelBulkley(yield_stress=5e-3, k=1e-3, n=0.8, regularisation=1e3)}


def compute(params: dict, seed: int = 0) -> dict:
    """Power-law torques against Eq 9 (P2 on M1), Newton vs Picard, other GNF laws against quadrature."""
    plate = ParallelPlate(params["radius"], params["gap"])
    R, H, k = plate.radius, plate.gap, params["k"]
    rates = np.unique(np.concatenate([[1.0], np.asarray(params["rates"], float)]))
    torque, errors, bias = {}, {}, {}
    with Timer() as timer:
        for n in FLOW_INDICES:
            law = PowerLaw(k, n)
            torque[n] = np.array([fem.solve_swirl(plate, law, g, mesh="M1", order=2).torque for g in rates])
            exact = analytic.torque_power_law(plate.angular_velocity(rates), k, n, R, H)
            errors[n] = torque[n] / exact - 1
            bias[n] = law.torque_bias_bound(rates.min())
    g_line = np.linspace(0, 100, 201)
    fd = {"g_line": g_line}
    for n in FLOW_INDICES:
        fd[f"eq9_n{n}"] = analytic.torque_power_law(plate.angular_velocity(g_line), k, n, R, H)
        fd[f"error_n{n}"] = errors[n]

    # Newton vs Picard at n = 0.3 (stationary rim wall: the field is not the trivial linear one)
    history = {}
    for lin in ("newton", "picard"):
        try:
            s = fem.solve_swirl(plate, PowerLaw(k, 0.3), 100.0, mesh="M2", rim="wall", linearisation=lin, initial="lifting",
                                max_iterations=20 if lin == "newton" else 60)
            history[lin] = [h[0] for h in s.history]
        except fem.NewtonError as e:
            history[lin] = [h[0] for h in e.history]

    # other generalised-Newtonian fluids: solver vs the exact quadrature of Eq 6
    gnf, gnf_torque = {}, {}
    for name, law in _laws().items():
        T = np.array([fem.solve_swirl(plate, law, g, mesh="M1").torque for g in rates])
        exact = np.array([analytic.torque_gnf(plate.angular_velocity(g), law, R, H) for g in rates])
        gnf[name] = float(np.max(np.abs(T / exact - 1)))
        gnf_torque[name] = {"solver": T, "exact": exact}

    worst = {n: float(np.max(np.abs(e))) for n, e in errors.items()}
    top = max(worst.values())
    return {"rates": rates, "torque": {f"n{n}": t for n, t in torque.items()},
            "max_rel_error_vs_eq9": {f"n{n}": v for n, v in worst.items()},
            "regularisation_bias_bound_at_min_rate": {f"n{n}": v for n, v in bias.items()},
            "iterations": {k_: len(v) for k_, v in history.items()},
            "final_update": {k_: v[-1] for k_, v in history.items()}, "update_history": history,
            "gnf_max_rel_error": gnf, "gnf_torque": gnf_torque, "sweep_seconds": timer.seconds,
            "summary": [dict(figure="Fig 6", quantity="power-law torque error n = 0.3–0.9",
                             paper="'remarkable agreement'", primer=f"{top:.1e}", mesh="M1 (P2)", time="steady",
                             status=status(top < 1e-6))],
            "figure_data": fd}


def plot(results: dict, out) -> None:
    fd, rates = results["figure_data"], np.asarray(results["rates"])
    fig, (a, b) = figure(2, 1, figsize=(6, 6), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    for i, n in enumerate(FLOW_INDICES):
        c = f"C{i}"
        a.plot(fd["g_line"], fd[f"eq9_n{n}"] * 1e6, "-", color=c, label=f"Eq 9, n = {n}")
        a.plot(rates, np.asarray(results["torque"][f"n{n}"]) * 1e6, "o", color=c, mfc="none", label=f"P2 M1, n = {n}")
        b.semilogy(rates, np.abs(fd[f"error_n{n}"]), "o-", color=c, mfc="none")
    a.set(ylabel="torque [µN m]", title="Power-law torque, k = 1 mPa sⁿ (paper Fig 6)")
    b.set(xlabel="$\\dot\\gamma_R$ [1/s]", ylabel="|relative error|")
    b.axhline(1e-6, color="r", lw=0.8, label="target 1e-6")
    b.legend(fontsize=8)
    a.legend(fontsize=8, ncol=2)
    save(fig, out, "fig6_power_law.png")

    fig, ax = figure(figsize=(5.5, 3.8))
    for lin, h in results["update_history"].items():
        ax.semilogy(np.arange(1, len(h) + 1), h, "o-", ms=3, label=lin)
    ax.axhline(1e-10, color="k", lw=0.8, ls=":")
    ax.set(xlabel="iteration", ylabel="relative update ‖δv‖/‖v‖", title="n = 0.3, M2, rim wall: Newton vs Picard")
    ax.legend()
    save(fig, out, "lesson3_newton_picard.png")

    fig, ax = figure(figsize=(5.5, 4))
    for i, (name, t) in enumerate(results["gnf_torque"].items()):
        ax.plot(rates, np.asarray(t["exact"]) * 1e6, "-", color=f"C{i}", label=f"{name}: exact")
        ax.plot(rates, np.asarray(t["solver"]) * 1e6, "o", color=f"C{i}", mfc="none", label=f"{name}: P2 M1")
    ax.set(xlabel="$\\dot\\gamma_R$ [1/s]", ylabel="torque [µN m]", title="Other generalised-Newtonian fluids")
    ax.legend(fontsize=8)
    save(fig, out, "lesson3_gnf.png")


def report(results: dict) -> None:
    worst, bias = results["max_rel_error_vs_eq9"], results["regularisation_bias_bound_at_min_rate"]
    print_table("Lesson 3: power law, P2 on M1, γ̇_R = 1…100 1/s", ["n", "max |T/T_Eq9 - 1|", "regularisation bound", "status"],
                [[n, worst[f"n{n}"], bias[f"n{n}"], status(worst[f"n{n}"] <= 1e-6)] for n in FLOW_INDICES])
    print_table("Newton vs Picard (n = 0.3)", ["method", "iterations", "final update"],
                [[k, len(v), v[-1]] for k, v in results["update_history"].items()])
    print_table("Other GNF fluids", ["law", "max rel. error"], [[k, v] for k, v in results["gnf_max_rel_error"].items()])


def run(argv=None) -> dict:
    return lesson_main(sys.modules[__name__], argv)


if __name__ == "__main__":
    run()
