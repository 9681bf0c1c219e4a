"""Lesson 4 — time and inertia: spin-up from rest, the secondary flow, when torque stops measuring viscosity.

Run: ``python -m primer.lesson4 [--out DIR] [--quick]``.
"""
from __future__ import annotations

import numpy as np

from . import analytic, fem
from ._lesson import Timer, figure, parse_args, print_table, save, status, write_results
from .geometry import ParallelPlate
from .rheology import Newtonian, PowerLaw

ETA, RHO, K = 1e-3, 1000.0, 1e-3


def run(argv=None) -> dict:
    args = parse_args(4, __doc__.splitlines()[0], argv)
    plate = ParallelPlate(15e-3, 0.5e-3)
    R, H = plate.radius, plate.gap
    nu = ETA / RHO
    t_visc = H**2 / nu                      # viscous time H²ρ/η = 0.25 s
    om = plate.angular_velocity(100.0)

    # (1) spin-up: torque on both plates against the series, three ways of starting
    t_end, dt = 0.5 * t_visc, t_visc / 400
    runs = {"CN, Rannacher start": dict(scheme="CN"), "CN, undamped": dict(scheme="CN", damped_steps=0),
            "BDF2": dict(scheme="BDF2")}
    spin = {name: fem.solve_swirl_transient(plate, Newtonian(ETA), 100.0, density=RHO, t_end=t_end, dt=dt,
                                            snapshot_times=(0.02 * t_visc, 0.1 * t_visc, 0.3 * t_visc), **kw)
            for name, kw in runs.items()}
    T_inf = analytic.torque_newtonian(om, ETA, R, H)
    t = spin["BDF2"].times[1:]
    fig, (a, b) = figure(1, 2, figsize=(10, 3.8))
    a.plot(t / t_visc, analytic.spin_up_torque(t, om, ETA, RHO, R, H) / T_inf, "k-", lw=2, label="series, top")
    a.plot(t / t_visc, analytic.spin_up_torque(t, om, ETA, RHO, R, H, plate="bottom") / T_inf, "k--", lw=2, label="series, bottom")
    for i, (name, res) in enumerate(spin.items()):
        a.plot(res.times[1:] / t_visc, res.torque[1:] / T_inf, "-", color=f"C{i}", lw=1, label=f"{name}, top")
        a.plot(res.times[1:] / t_visc, res.torque_bottom[1:] / T_inf, ":", color=f"C{i}", lw=1)
    a.set(xlabel="t / (H²ρ/η)", ylabel="T / T_Eq8", ylim=(0, 3), title="(a) spin-up torque, M3, P2, Δt = H²ρ/(400η)")
    a.legend(fontsize=7)
    zz = np.linspace(0, H, 81)
    res = spin["CN, Rannacher start"]
    for i, (ts, x) in enumerate(res.snapshots.items()):
        f_num = res.discretisation.probe(x, np.full_like(zz, R / 2), zz) / (R / 2 * om)
        b.plot(analytic.spin_up_profile(zz, ts, H, nu), zz / H, "-", color=f"C{i}", label=f"t = {ts / t_visc:.2f} H²ρ/η")
        b.plot(f_num[::8], zz[::8] / H, "o", color=f"C{i}", mfc="none")
    b.set(xlabel="$v_\\theta/(r\\Omega)$", ylabel="z / H", title="(b) profiles: series (lines), FEM (circles)")
    b.legend(fontsize=8)
    save(fig, args.out, "lesson4_spin_up.png")
    probe_t = 0.1 * t_visc
    x_ref = res.snapshots[min(res.snapshots, key=lambda s: abs(s - probe_t))]
    rr, zg = np.meshgrid(np.linspace(0, R, 16), np.linspace(0, H, 41))
    spin_err = float(np.abs(res.discretisation.probe(x_ref, rr, zg)
                            - analytic.spin_up_velocity(rr, zg, probe_t, om, H, nu)).max() / (R * om))

    # (2) inertia, Newtonian: torque change ∝ Re², secondary flow ∝ Re
    mesh = "M1" if args.quick else "M2"
    re_values = np.array([0.1, 0.3, 1, 3, 10, 30]) if not args.quick else np.array([0.3, 3, 10, 30])
    rows = []
    x_prev = None
    with Timer() as timer:
        for re in re_values:
            omega = re * ETA / (RHO * H**2)
            ns = fem.solve_navier_stokes(plate, Newtonian(ETA), omega=omega, density=RHO, mesh=mesh, initial=x_prev)
            x_prev = ns
            T0 = fem.solve_swirl(plate, Newtonian(ETA), omega=omega, mesh=mesh).torque_reaction
            rows.append((re, ns.torque_reaction / T0 - 1, ns.secondary_flow, ns))
    fig, (a, b) = figure(1, 2, figsize=(10, 3.8), gridspec_kw={"width_ratios": [1, 1.4]})
    re_arr = np.array([r[0] for r in rows])
    dT = np.array([r[1] for r in rows])
    a.loglog(re_arr, dT, "o-", label="ΔT/T (full NS)")
    a.loglog(re_arr, [r[2] for r in rows], "s-", label="max|u_r|/(RΩ)")
    a.loglog(re_arr, dT[0] * (re_arr / re_arr[0]) ** 2, "k:", label="∝ Re²")
    a.set(xlabel="Re = ρΩH²/η", ylabel="relative size", title=f"(a) inertia, Newtonian, {mesh}")
    a.legend(fontsize=8)
    ns10 = min(rows, key=lambda r: abs(r[0] - 10))[3]
    rg, zg2 = np.meshgrid(np.linspace(0, R, 150), np.linspace(0, H, 40))
    ur, uz = ns10.velocity(rg, zg2, "r"), ns10.velocity(rg, zg2, "z")
    cs = b.contourf(rg * 1e3, zg2 * 1e3, ur * 1e3, levels=21, cmap="RdBu_r")
    b.streamplot(rg * 1e3, zg2 * 1e3, ur, uz, color="k", density=1.2, linewidth=0.6, arrowsize=0.6)
    fig.colorbar(cs, ax=b, label="$u_r$ [mm/s]")
    b.grid(False)
    b.set(xlabel="r [mm]", ylabel="z [mm]", title=f"(b) secondary flow at Re = {ns10.reynolds:.0f} (z stretched)")
    save(fig, args.out, "lesson4_inertia.png")

    # (3) the paper's power-law runs at ρ = 1000: with the rim viscosity, Re_R = ρΩH²/(k γ̇_R^(n-1))
    rates = np.array([10.0, 40.0, 70.0, 100.0]) if args.quick else np.linspace(10.0, 100.0, 10)
    thinning = {}
    fig, ax = figure(figsize=(5.5, 4))
    for i, n in enumerate((0.3, 0.6, 0.9, 1.0)):
        law = PowerLaw(K, n) if n < 1 else Newtonian(K)
        x_prev, dev, re_rim = None, [], []
        for g in rates:
            ns = fem.solve_navier_stokes(plate, law, g, density=RHO, mesh=mesh, initial=x_prev)
            x_prev = ns
            exact = analytic.torque_power_law(ns.omega, K, n, R, H)
            dev.append(ns.torque_reaction / exact - 1)
            re_rim.append(ns.reynolds)
        dev, re_rim = np.array(dev), np.array(re_rim)
        above = rates[np.abs(dev) > 0.01]
        thinning[f"n{n}"] = {"rates": rates, "deviation_from_eq9": dev, "reynolds_rim": re_rim,
                             "first_rate_above_1pct": float(above[0]) if above.size else None}
        ax.plot(rates, dev * 100, "o-", color=f"C{i}", label=f"n = {n}: Re_R = {re_rim[-1]:.1f} at 100 1/s")
    ax.axhline(1.0, color="k", lw=0.8, ls=":")
    ax.set(xlabel="$\\dot\\gamma_R$ [1/s]", ylabel="(T_NS − T_Eq9)/T_Eq9 [%]",
           title=f"Paper's Fig 6 fluids with inertia, ρ = 1000, {mesh}")
    ax.legend(fontsize=8)
    save(fig, args.out, "lesson4_shear_thinning_inertia.png")

    results = {"spin_up_max_error_over_R_Omega_at_0.1_tvisc": spin_err,
               "newtonian_inertia": {"reynolds": re_arr, "torque_change": dT,
                                     "secondary_flow": [r[2] for r in rows], "mesh": mesh,
                                     "re2_coefficient": float(dT[0] / re_arr[0] ** 2)},
               "power_law_inertia": thinning, "ns_sweep_seconds": timer.seconds}
    write_results(args.out, results)
    print(f"\nLesson 4: spin-up max|v - series|/(RΩ) at t = 0.1 H²ρ/η: {spin_err:.1e} ({status(spin_err <= 1e-4)})")
    print_table("Inertia, Newtonian (torque change vs Re)", ["Re", "ΔT/T", "max|u_r|/RΩ"], [r[:3] for r in rows])
    print_table("Paper's power-law fluids at ρ = 1000", ["fluid", "Re_R at 100/s", "ΔT/T at 100/s", "1 % reached at γ̇_R"],
                [[k, v["reynolds_rim"][-1], v["deviation_from_eq9"][-1], v["first_rate_above_1pct"] or "never"]
                 for k, v in thinning.items()])
    return results


if __name__ == "__main__":
    run()
