"""Lesson 8 — the suspension rheometer: coupled CFD-DEM torque curves (paper Figs 7 and 8).

Run: ``python -m primer.lesson8 [--out DIR] [--quick]``. Each case (φ, γ̇_R) runs the coupled driver
of :mod:`primer.coupling.rheometer` with the scaled default (E = 0.1 MPa, DEM dt 2 µs, CFD dt 0.4 ms:
see the lesson page) until the total torque is steady or t_end is reached; writes results.json with the
Fig 7 table, fig7_torque.png, fig8_particles.png, a CSV torque history per case and a VTK file of the
particles of the last case.
"""
from __future__ import annotations

import numpy as np

from . import analytic
from ._lesson import figure, parse_args, print_table, save, write_results
from .coupling.rheometer import SuspensionCase, case_file, run_to_steady_state

PAPER_INCREASE_AT_100 = {0.10: 0.05, 0.30: 0.35}
DEFAULT_SECTOR = 1
"""k of the rotationally periodic sector the lesson runs by default (see SuspensionCase.sector)."""


def run(argv=None) -> dict:
    args = parse_args(8, __doc__.splitlines()[0], argv)
    if args.quick:
        phis, rates, t_end = (0.0, 0.10, 0.30), (20.0, 60.0, 100.0), 0.03
    else:
        phis, rates, t_end = (0.0, 0.10, 0.30), (10.0, 30.0, 50.0, 70.0, 100.0), 0.2
    rows, snaps = [], {}
    last = None
    for phi in phis:
        for g in rates:
            case = SuspensionCase(phi=phi, shear_rate=g, t_end=t_end, seed=args.seed)
            times = tuple(np.linspace(t_end / 4, t_end, 4)) if (phi == 0.10 and g == rates[-1]) else ()
            try:
                res, s, last = run_to_steady_state(case, args.out, times)
            except KeyboardInterrupt:      # nothing lost: CoupledRheometer.restart(path) continues this case
                print(f"\ninterrupted: checkpoint written to {case_file(case, args.out, 'checkpoint', '.npz')}")
                raise
            snaps.update(s)
            rows.append(res)
    stiffness = None
    if not args.quick:
        # stiffness insensitivity: the top case again with E × 10 (DEM step ÷ √10, kept a divisor of the CFD step)
        ref = next(r for r in rows if r["phi"] == phis[-1] and r["shear_rate"] == rates[-1])
        base_case = SuspensionCase(phi=phis[-1], shear_rate=rates[-1], t_end=t_end, seed=args.seed)
        n_sub = round(base_case.coupling_interval * 10**0.5)
        stiff, _, _ = run_to_steady_state(SuspensionCase(phi=phis[-1], shear_rate=rates[-1], t_end=t_end,
                                                         seed=args.seed, youngs_modulus=10 * base_case.youngs_modulus,
                                                         dem_dt=base_case.cfd_dt / n_sub))
        err = (ref["total_torque_error"] ** 2 + stiff["total_torque_error"] ** 2) ** 0.5
        stiffness = {"youngs_modulus": [base_case.youngs_modulus, 10 * base_case.youngs_modulus],
                     "total_torque": [ref["total_torque"], stiff["total_torque"]],
                     "difference": stiff["total_torque"] - ref["total_torque"], "combined_standard_error": err,
                     "max_overlap": [ref["max_overlap"], stiff["max_overlap"]]}
        print(f"\nstiffness check (φ = {phis[-1]}, {rates[-1]:g}/s): E × 10 moves the torque by "
              f"{stiffness['difference']:.3e} N m (standard error {err:.3e}); max overlap/d "
              f"{ref['max_overlap']:.2e} → {stiff['max_overlap']:.2e}")
    if last is not None and last.n:
        last.sim.write_vtk(args.out / "particles_last_case.vtk")
        last.write_fluid_vtk(args.out / "fluid_last_case.vtk")

    # Fig 7: torque vs shear rate with first-order fits
    fig, (ax, rel) = figure(2, 1, figsize=(6, 7), sharex=True, gridspec_kw={"height_ratios": [2, 1.2]})
    fits = {}
    base_by_rate = {r["shear_rate"]: r["total_torque"] for r in rows if r["phi"] == 0.0}
    for i, phi in enumerate(phis):
        sel = [r for r in rows if r["phi"] == phi]
        g = np.array([r["shear_rate"] for r in sel])
        T = np.array([r["total_torque"] for r in sel])
        err = np.array([r["total_torque_error"] for r in sel])
        slope, intercept = np.polyfit(g, T, 1)
        fits[f"{phi:.2f}"] = {"slope": float(slope), "intercept": float(intercept)}
        ax.errorbar(g, T * 1e6, yerr=2 * err * 1e6, fmt="os^"[i], color=f"C{i}", mfc="none", label=f"φ = {phi:.0%}")
        gl = np.linspace(0, max(rates), 50)
        ax.plot(gl, (slope * gl + intercept) * 1e6, "-", color=f"C{i}", lw=0.8)
        if phi > 0 and base_by_rate:
            b = np.array([base_by_rate[x] for x in g])
            rel.errorbar(g, (T / b - 1) * 100, yerr=2 * err / b * 100, fmt="os^"[i] + "-", color=f"C{i}", mfc="none",
                         label=f"φ = {phi:.0%}: primer")
            paper = PAPER_INCREASE_AT_100.get(round(phi, 2))
            if paper is not None:
                rel.plot([100.0], [paper * 100], "*", ms=12, color=f"C{i}", label=f"φ = {phi:.0%}: paper at 100/s")
    ax.set(ylabel="torque on the top plate [µN m]", title="Coupled CFD-DEM torque (paper Fig 7), fluid + contact")
    ax.legend()
    rel.set(xlabel="$\\dot\\gamma_R$ [1/s]", ylabel="increase over φ = 0 [%]")
    rel.legend(fontsize=8)
    save(fig, args.out, "fig7_torque.png")

    # the increase at the highest rate against φ = 0
    base = {r["shear_rate"]: r["total_torque"] for r in rows if r["phi"] == 0.0}
    top = max(rates)
    increase = {f"{phi:.2f}": next(r["total_torque"] for r in rows if r["phi"] == phi and r["shear_rate"] == top) / base[top] - 1
                for phi in phis if phi > 0}

    # Fig 8: particles seen from below (within one diameter of the fixed plate) and from above
    if snaps:
        times = sorted(snaps)
        fig, axes = figure(2, len(times), figsize=(3 * len(times), 6.2))
        case = SuspensionCase()
        for j, t in enumerate(times):
            p = snaps[t]
            layer = 1.5 * case.particle_radius   # centres within half a radius of touching the plate
            for i, (name, sel) in enumerate((("from below", p[:, 2] < layer), ("from above", p[:, 2] > case.gap - layer))):
                ax = axes[i, j]
                ax.scatter(p[sel, 0] * 1e3, p[sel, 1] * 1e3, s=0.3, c="k")
                ax.add_patch(__import__("matplotlib.patches", fromlist=["Circle"]).Circle((0, 0), case.plate_radius * 1e3, fill=False))
                ax.set_aspect("equal")
                ax.grid(False)
                ax.set_title(f"{name}, t = {t * 1e3:.0f} ms: {sel.sum()} particles", fontsize=9)
                ax.set_xticks([]), ax.set_yticks([])
        save(fig, args.out, "fig8_particles.png")

    T_single = analytic.torque_newtonian(np.array(rates) * 0.5e-3 / 15e-3, 1e-3, 15e-3, 0.5e-3)
    summary = [["Fig 7", f"torque increase at {top:g}/s, φ = {k}", f"+{100 * PAPER_INCREASE_AT_100.get(float(k), np.nan):.0f} %",
                f"{100 * v:+.2f} %", "note"] for k, v in increase.items()]
    results = {"cases": rows, "fits": fits, "stiffness_check": stiffness, "increase_at_top_rate": increase, "paper_increase_at_100": PAPER_INCREASE_AT_100,
               "single_phase_eq8": dict(zip(map(str, rates), T_single)), "summary": summary}
    write_results(args.out, results)
    print_table("Lesson 8: coupled torque (Fig 7 table)", ["φ", "γ̇_R", "fluid T [N m]", "contact T [N m]", "total [N m]",
                                                          "±", "steady", "max overlap/d", "wall s"],
                [[r["phi"], r["shear_rate"], r["fluid_torque"], r["contact_torque"], r["total_torque"],
                  r["total_torque_error"], str(r["steady"]), r["max_overlap"], r["wall_seconds"]] for r in rows])
    print_table("Increase at the highest rate vs φ = 0", ["φ", "primer", "paper (γ̇ = 100)"],
                [[k, f"{100 * v:+.2f} %", f"+{100 * PAPER_INCREASE_AT_100.get(float(k), np.nan):.0f} %"] for k, v in increase.items()])
    return results


if __name__ == "__main__":
    run()
