"""Lesson 4 — time and inertia: spin-up from rest, the secondary flow, when torque stops measuring viscosity.

Run: ``python -m primer.lesson4 [--out DIR] [--quick]``.
"""
from __future__ import annotations

import sys

import numpy as np

from . import analytic, fem
from ._lesson import Timer, figure, lesson_main, print_table, save, status
from .geometry import ParallelPlate
from .rheology import Newtonian, PowerLaw

TITLE = "Time and inertia"
ETA, RHO, K = 1e-3, 1000.0, 1e-3
PARAMETERS = {
    "quick": dict(viscosity=ETA, density=RHO, k=K, mesh="M1", reynolds=[0.3, 3, 10, 30], rates=[10.0, 40.0, 70.0, 100.0]),
    "full": dict(viscosity=ETA, density=RHO, k=K, mesh="M2", reynolds=[0.1, 0.3, 1, 3, 10, 30],
                 rates=np.linspace(10.0, 100.0, 10).tolist()),
}
SUMMARY = "summary"


def compute(params: dict, seed: int = 0) -> dict:
    """Spin-up against the series, Newtonian inertia vs Re, the paper's power-law fluids with inertia."""
    plate = ParallelPlate(15e-3, 0.5e-3)
    R, H = plate.radius, plate.gap
    eta, rho, k, mesh = params["viscosity"], params["density"], params["k"], params["mesh"]
    nu = eta / rho
    t_visc = H**2 / nu                      # viscous time H²ρ/η = 0.25 s
    om = plate.angular_velocity(100.0)
    fd = {}

    # (1) spin-up: torque on both plates against the series, three ways of starting
    t_end, dt = 0.5 * t_visc, t_visc / 400
    runs = {"CN, Rannacher start": dict(scheme="CN"), "CN, undamped": dict(scheme="CN", damped_steps=0),
            "BDF2": dict(scheme="BDF2")}
    spin = {name: fem.solve_swirl_transient(plate, Newtonian(eta), 100.0, density=rho, t_end=t_end, dt=dt,
                                            snapshot_times=(0.02 * t_visc, 0.1 * t_visc, 0.3 * t_visc), **kw)
            for name, kw in runs.items()}
    T_inf = analytic.torque_newtonian(om, eta, R, H)
    t = spin["BDF2"].times[1:]
    fd["series_t"] = t
    fd["series_top"] = analytic.spin_up_torque(t, om, eta, rho, R, H) / T_inf
    fd["series_bottom"] = analytic.spin_up_torque(t, om, eta, rho, R, H, plate="bottom") / T_inf
    for i, res in enumerate(spin.values()):
        fd[f"spin{i}_t"], fd[f"spin{i}_top"] = res.times[1:], res.torque[1:] / T_inf
        fd[f"spin{i}_bottom"] = res.torque_bottom[1:] / T_inf
    zz = np.linspace(0, H, 81)
    res = spin["CN, Rannacher start"]
    fd["profile_z"], fd["profile_times"] = zz, np.array(list(res.snapshots))
    fd["profile_series"] = np.array([analytic.spin_up_profile(zz, ts, H, nu) for ts in res.snapshots])
    fd["profile_fem"] = np.array([res.discretisation.probe(x, np.full_like(zz, R / 2), zz) / (R / 2 * om)
                                  for x in res.snapshots.values()])
    probe_t = 0.1 * t_visc
    x_ref = res.snapshots[min(res.snapshots, key=lambda s: abs(s - probe_t))]
    rr, zg = np.meshgrid(np.linspace(0, R, 16), np.linspace(0, H, 41))
    spin_err = float(np.abs(res.discretisation.probe(x_ref, rr, zg)
                            - analytic.spin_up_velocity(rr, zg, probe_t, om, H, nu)).max() / (R * om))

    # (2) inertia, Newtonian: torque change ∝ Re², secondary flow ∝ Re
    re_values = np.array(params["reynolds"], float)
    rows = []
    x_prev = None
    with Timer() as timer:
        for re in re_values:
            omega = re * eta / (rho * H**2)
            ns = fem.solve_navier_stokes(plate, Newtonian(eta), omega=omega, density=rho, mesh=mesh, initial=x_prev)
            x_prev = ns
            T0 = fem.solve_swirl(plate, Newtonian(eta), omega=omega, mesh=mesh).torque_reaction
            rows.append((re, ns.torque_reaction / T0 - 1, ns.secondary_flow, ns))
    re_arr = np.array([r[0] for r in rows])
    dT = np.array([r[1] for r in rows])
    # Daily & Nece (1960), laminar rotor–stator: C_M = π/(G Re_R) merged (Eq 8), 1.85 G^(1/10) Re_R^(-1/2)
    # separate boundary layers, G = H/R, Re_R = ΩR²/ν = Re (R/H)²: their ratio is the torque ratio
    gap_ratio = H / R
    re_rotor = re_arr / gap_ratio**2
    daily_nece = 1.85 * gap_ratio**0.1 * re_rotor**-0.5 / (np.pi / (gap_ratio * re_rotor))
    ns10 = min(rows, key=lambda r: abs(r[0] - 10))[3]
    rg, zg2 = np.meshgrid(np.linspace(0, R, 150), np.linspace(0, H, 40))
    fd["flow_r"], fd["flow_z"] = rg, zg2
    fd["flow_ur"], fd["flow_uz"] = ns10.velocity(rg, zg2, "r"), ns10.velocity(rg, zg2, "z")

    # (3) the paper's power-law runs at ρ = 1000: with the rim viscosity, Re_R = ρΩH²/(k γ̇_R^(n-1))
    rates = np.array(params["rates"], float)
    thinning = {}
    for n in (0.3, 0.6, 0.9, 1.0):
        law = PowerLaw(k, n) if n < 1 else Newtonian(k)
        x_prev, dev, re_rim = None, [], []
        for g in rates:
            ns = fem.solve_navier_stokes(plate, law, g, density=rho, mesh=mesh, initial=x_prev)
            x_prev = ns
            exact = analytic.torque_power_law(ns.omega, k, n, R, H)
            dev.append(ns.torque_reaction / exact - 1)
            re_rim.append(ns.reynolds)
        dev, re_rim = np.array(dev), np.array(re_rim)
        above = rates[np.abs(dev) > 0.01]
        thinning[f"n{n}"] = {"rates": rates, "deviation_from_eq9": dev, "reynolds_rim": re_rim,
                             "first_rate_above_1pct": float(above[0]) if above.size else None}
    d = thinning["n0.3"]
    summary = [
        dict(figure="§2.3", quantity="spin-up error at t = 0.1 H²ρ/η", paper="(series)", primer=f"{spin_err:.1e}",
             mesh="M3 (P2)", time=f"{probe_t:.3g} s of {t_end:.3g} s", status=status(spin_err <= 1e-4)),
        dict(figure="Fig 6", quantity="n = 0.3 at ρ = 1000, γ̇_R = 100: inertia", paper="not discussed",
             primer=f"+{100 * d['deviation_from_eq9'][-1]:.1f} % (Re_R = {d['reynolds_rim'][-1]:.0f})",
             mesh=mesh, time="steady", status="note"),
    ]
    return {"spin_up_max_error_over_R_Omega_at_0.1_tvisc": spin_err, "viscous_time": t_visc,
            "spin_up_probe_time": probe_t,
            "newtonian_inertia": {"reynolds": re_arr, "torque_change": dT,
                                  "secondary_flow": [r[2] for r in rows], "mesh": mesh,
                                  "re2_coefficient": float(dT[0] / re_arr[0] ** 2),
                                  "reynolds_of_flow_figure": ns10.reynolds,
                                  "torque_over_eq8": {f"{re:g}": 1 + d for re, d in zip(re_arr, dT)},
                                  "daily_nece_separate_over_merged": {f"{re:g}": v for re, v in zip(re_arr, daily_nece)}},
            "power_law_inertia": thinning, "ns_sweep_seconds": timer.seconds,
            "summary": summary, "figure_data": fd}


def plot(results: dict, out) -> None:
    fd = results["figure_data"]
    fig, (a, b) = figure(1, 2, figsize=(10, 3.8))
    t_visc = results["viscous_time"]
    a.plot(fd["series_t"] / t_visc, fd["series_top"], "k-", lw=2, label="series, top")
    a.plot(fd["series_t"] / t_visc, fd["series_bottom"], "k--", lw=2, label="series, bottom")
    for i, name in enumerate(("CN, Rannacher start", "CN, undamped", "BDF2")):
        a.plot(fd[f"spin{i}_t"] / t_visc, fd[f"spin{i}_top"], "-", color=f"C{i}", lw=1, label=f"{name}, top")
        a.plot(fd[f"spin{i}_t"] / t_visc, fd[f"spin{i}_bottom"], ":", color=f"C{i}", lw=1)
    a.set(xlabel="t / (H²ρ/η)", ylabel="T / T_Eq8", ylim=(0, 3), title="(a) spin-up torque, M3, P2, Δt = H²ρ/(400η)")
    a.legend(fontsize=7)
    zz, H = fd["profile_z"], fd["profile_z"][-1]
    for i, ts in enumerate(fd["profile_times"]):
        b.plot(fd["profile_series"][i], zz / H, "-", color=f"C{i}", label=f"t = {ts / t_visc:.2f} H²ρ/η")
        b.plot(fd["profile_fem"][i][::8], zz[::8] / H, "o", color=f"C{i}", mfc="none")
    b.set(xlabel="$v_\\theta/(r\\Omega)$", ylabel="z / H", title="(b) profiles: series (lines), FEM (circles)")
    b.legend(fontsize=8)
    save(fig, out, "lesson4_spin_up.png")

    ni = results["newtonian_inertia"]
    mesh = ni["mesh"]
    fig, (a, b) = figure(1, 2, figsize=(10, 3.8), gridspec_kw={"width_ratios": [1, 1.4]})
    re_arr, dT = np.asarray(ni["reynolds"]), np.asarray(ni["torque_change"])
    a.loglog(re_arr, dT, "o-", label="ΔT/T (full NS)")
    a.loglog(re_arr, ni["secondary_flow"], "s-", label="max|u_r|/(RΩ)")
    a.loglog(re_arr, dT[0] * (re_arr / re_arr[0]) ** 2, "k:", label="∝ Re²")
    a.set(xlabel="Re = ρΩH²/η", ylabel="relative size", title=f"(a) inertia, Newtonian, {mesh}")
    a.legend(fontsize=8)
    rg, zg2, ur, uz = fd["flow_r"], fd["flow_z"], fd["flow_ur"], fd["flow_uz"]
    cs = b.contourf(rg * 1e3, zg2 * 1e3, ur * 1e3, levels=21, cmap="RdBu_r")
    b.streamplot(rg * 1e3, zg2 * 1e3, ur, uz, color="k", density=1.2, linewidth=0.6, arrowsize=0.6)
    fig.colorbar(cs, ax=b, label="$u_r$ [mm/s]")
    b.grid(False)
    b.set(xlabel="r [mm]", ylabel="z [mm]",
          title=f"(b) secondary flow at Re = {ni['reynolds_of_flow_figure']:.0f} (z stretched)")
    save(fig, out, "lesson4_inertia.png")

    fig, ax = figure(figsize=(5.5, 4))
    for i, (name, v) in enumerate(results["power_law_inertia"].items()):
        ax.plot(v["rates"], np.asarray(v["deviation_from_eq9"]) * 100, "o-", color=f"C{i}",
                label=f"n = {name[1:]}: Re_R = {v['reynolds_rim'][-1]:.1f} at 100 1/s")
    ax.axhline(1.0, color="k", lw=0.8, ls=":")
    ax.set(xlabel="$\\dot\\gamma_R$ [1/s]", ylabel="(T_NS − T_Eq9)/T_Eq9 [%]",
           title=f"Paper's Fig 6 fluids with inertia, ρ = 1000, {mesh}")
    ax.legend(fontsize=8)
    save(fig, out, "lesson4_shear_thinning_inertia.png")


def report(results: dict) -> None:
    spin_err, ni, thinning = (results["spin_up_max_error_over_R_Omega_at_0.1_tvisc"], results["newtonian_inertia"],
                              results["power_law_inertia"])
    print(f"\nLesson 4: spin-up max|v - series|/(RΩ) at t = 0.1 H²ρ/η: {spin_err:.1e} ({status(spin_err <= 1e-4)})")
    print_table("Inertia, Newtonian (torque change vs Re)", ["Re", "ΔT/T", "max|u_r|/RΩ"],
                [list(r) for r in zip(ni["reynolds"], ni["torque_change"], ni["secondary_flow"])])
    print_table("Paper's power-law fluids at ρ = 1000", ["fluid", "Re_R at 100/s", "ΔT/T at 100/s", "1 % reached at γ̇_R"],
                [[k, v["reynolds_rim"][-1], v["deviation_from_eq9"][-1], v["first_rate_above_1pct"] or "never"]
                 for k, v in thinning.items()])


def run(argv=None) -> dict:
    return lesson_main(sys.modules[__name__], argv)


if __name__ == "__main__":
    run()
