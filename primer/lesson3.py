"""Lesson 3 — shear-thinning fluids: power law (paper Fig 6), other GNF laws, Newton vs Picard.

Run: ``python -m primer.lesson3 [--out DIR] [--quick]``.
"""
from __future__ import annotations

import numpy as np

from . import analytic, fem
from ._lesson import Timer, figure, parse_args, print_table, save, status, write_results
from .geometry import ParallelPlate
from .rheology import Carreau, Cross, HerschelBulkley, PowerLaw

K = 1e-3


def run(argv=None) -> dict:
    args = parse_args(3, __doc__.splitlines()[0], argv)
    plate = ParallelPlate(15e-3, 0.5e-3)
    R, H = plate.radius, plate.gap
    rates = np.array([1.0, 10.0, 40.0, 70.0, 100.0]) if args.quick else np.linspace(10.0, 100.0, 10)
    rates = np.unique(np.concatenate([[1.0], rates]))
    flow_indices = (0.3, 0.6, 0.9)

    # Fig 6: torque vs shear rate, P2 on M1, with the relative error
    torque, errors, bias = {}, {}, {}
    with Timer() as timer:
        for n in flow_indices:
            law = PowerLaw(K, n)
            torque[n] = np.array([fem.solve_swirl(plate, law, g, mesh="M1", order=2).torque for g in rates])
            exact = analytic.torque_power_law(plate.angular_velocity(rates), K, n, R, H)
            errors[n] = torque[n] / exact - 1
            bias[n] = law.torque_bias_bound(rates.min())
    fig, (a, b) = figure(2, 1, figsize=(6, 6), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    g_line = np.linspace(0, 100, 201)
    for i, n in enumerate(flow_indices):
        c = f"C{i}"
        a.plot(g_line, analytic.torque_power_law(plate.angular_velocity(g_line), K, n, R, H) * 1e6, "-", color=c,
               label=f"Eq 9, n = {n}")
        a.plot(rates, torque[n] * 1e6, "o", color=c, mfc="none", label=f"P2 M1, n = {n}")
        b.semilogy(rates, np.abs(errors[n]), "o-", color=c, mfc="none")
    a.set(ylabel="torque [µN m]", title="Power-law torque, k = 1 mPa sⁿ (paper Fig 6)")
    b.set(xlabel="$\\dot\\gamma_R$ [1/s]", ylabel="|relative error|")
    b.axhline(1e-6, color="r", lw=0.8, label="target 1e-6")
    b.legend(fontsize=8)
    a.legend(fontsize=8, ncol=2)
    save(fig, args.out, "fig6_power_law.png")

    # Newton vs Picard at n = 0.3 (stationary rim wall: the field is not the trivial linear one)
    history = {}
    for lin in ("newton", "picard"):
        try:
            s = fem.solve_swirl(plate, PowerLaw(K, 0.3), 100.0, mesh="M2", rim="wall", linearisation=lin, initial="lifting",
                                max_iterations=20 if lin == "newton" else 60)
            history[lin] = [h[0] for h in s.history]
        except fem.NewtonError as e:
            history[lin] = [h[0] for h in e.history]
    fig, ax = figure(figsize=(5.5, 3.8))
    for lin, h in history.items():
        ax.semilogy(np.arange(1, len(h) + 1), h, "o-", ms=3, label=lin)
    ax.axhline(1e-10, color="k", lw=0.8, ls=":")
    ax.set(xlabel="iteration", ylabel="relative update ‖δv‖/‖v‖", title="n = 0.3, M2, rim wall: Newton vs Picard")
    ax.legend()
    save(fig, args.out, "lesson3_newton_picard.png")

    # other generalised-Newtonian fluids: solver vs the exact quadrature of Eq 6
    laws = {"Carreau": Carreau(eta0=1e-2, eta_inf=1e-3, time_constant=0.05, n=0.4),
            "Cross": Cross(eta0=1e-2, eta_inf=1e-3, time_constant=0.05, m=1.0),
            "Herschel-Bulkley": HerschelBulkley(yield_stress=5e-3, k=1e-3, n=0.8, regularisation=1e3)}
    gnf = {}
    fig, ax = figure(figsize=(5.5, 4))
    for i, (name, law) in enumerate(laws.items()):
        T = np.array([fem.solve_swirl(plate, law, g, mesh="M1").torque for g in rates])
        exact = np.array([analytic.torque_gnf(plate.angular_velocity(g), law, R, H) for g in rates])
        gnf[name] = float(np.max(np.abs(T / exact - 1)))
        ax.plot(rates, exact * 1e6, "-", color=f"C{i}", label=f"{name}: exact")
        ax.plot(rates, T * 1e6, "o", color=f"C{i}", mfc="none", label=f"{name}: P2 M1")
    ax.set(xlabel="$\\dot\\gamma_R$ [1/s]", ylabel="torque [µN m]", title="Other generalised-Newtonian fluids")
    ax.legend(fontsize=8)
    save(fig, args.out, "lesson3_gnf.png")

    worst = {n: float(np.max(np.abs(e))) for n, e in errors.items()}
    results = {"rates": rates, "torque": {f"n{n}": t for n, t in torque.items()},
               "max_rel_error_vs_eq9": {f"n{n}": v for n, v in worst.items()},
               "regularisation_bias_bound_at_min_rate": {f"n{n}": v for n, v in bias.items()},
               "iterations": {k: len(v) for k, v in history.items()},
               "final_update": {k: v[-1] for k, v in history.items()},
               "gnf_max_rel_error": gnf, "sweep_seconds": timer.seconds}
    write_results(args.out, results)
    print_table("Lesson 3: power law, P2 on M1, γ̇_R = 1…100 1/s", ["n", "max |T/T_Eq9 - 1|", "regularisation bound", "status"],
                [[n, worst[n], bias[n], status(worst[n] <= 1e-6)] for n in flow_indices])
    print_table("Newton vs Picard (n = 0.3)", ["method", "iterations", "final update"],
                [[k, len(v), v[-1]] for k, v in history.items()])
    print_table("Other GNF fluids", ["law", "max rel. error"], [[k, v] for k, v in gnf.items()])
    return results


if __name__ == "__main__":
    run()
