"""Lesson 7 — fluid–particle forces: Di Felice drag, void fraction on the paper's meshes, one particle.

Run: ``python -m primer.lesson7 [--out DIR] [--quick]``.
"""
from __future__ import annotations

import numpy as np

from . import fem
from ._lesson import figure, parse_args, print_table, save, status, write_results
from .coupling import build_kernel, di_felice, di_felice_exponent, schiller_naumann, stokes, terminal_velocity
from .coupling.single import single_particle
from .geometry import ParallelPlate

D, ETA, RHO = 200e-6, 1e-3, 1000.0


def run(argv=None) -> dict:
    args = parse_args(7, __doc__.splitlines()[0], argv)
    plate = ParallelPlate(15e-3, 0.5e-3)

    # (1) drag laws against Stokes
    re = np.geomspace(1e-3, 1e3, 200)
    w = re * ETA / (RHO * D)
    beta_st = stokes(w, D, 1.0, ETA, RHO)
    fig, (a, b) = figure(1, 2, figsize=(10, 3.8))
    for eps in (1.0, 0.9, 0.7, 0.5):
        # at fixed superficial Re the interstitial Re_p = ε Re; plot against Re_p
        a.loglog(re, di_felice(w / eps, D, eps, ETA, RHO) / beta_st, label=f"Di Felice, ε = {eps}")
    a.loglog(re, schiller_naumann(w, D, 1.0, ETA, RHO) / beta_st, "k--", label="Schiller–Naumann")
    a.axhline(23.04 / 24, color="0.5", lw=0.8, ls=":")
    a.set(xlabel="$Re_p$ (Eq 32)", ylabel="β / 3πηd", title="(a) drag relative to Stokes")
    a.legend(fontsize=8)
    b.semilogx(re, di_felice_exponent(re))
    b.set(xlabel="$Re_p$", ylabel="χ (Eq 33)", title="(b) the voidage exponent")
    save(fig, args.out, "lesson7_drag.png")
    low_re_ratio = float(di_felice(np.array([1e-12]), D, 1.0, ETA, RHO)[0] / (3 * np.pi * ETA * D))

    # (2) void fraction: particle-centre vs kernel on M1–M3 (φ = 0.10 random packing)
    from . import dem
    pack = dem.pack_gap(0.10, plate.radius, plate.gap, D / 2, seed=args.seed)
    r, z = np.hypot(pack.pos[:, 0], pack.pos[:, 1]), pack.pos[:, 2]
    vp = np.full(r.size, np.pi * D**3 / 6)
    fig, axes = figure(2, 3, figsize=(12, 5), sharex=True, sharey=True)
    peaks = {}
    for j, m in enumerate(("M1", "M2", "M3")):
        mesh = fem.rheometer_mesh(plate, m)
        for i, method in enumerate(("centre", "kernel")):
            k = build_kernel(mesh, r, z, method=method, diameter=D)
            alpha = k.solid_fraction(vp)
            peaks[f"{method}_{m}"] = {"max_solid_fraction": float(alpha.max()),
                                      "volume_error": float((alpha * k.vertex_volume).sum() / vp.sum() - 1)}
            ax = axes[i, j]
            tc = ax.tripcolor(mesh.p[0] * 1e3, mesh.p[1] * 1e3, mesh.t.T, 1 - alpha, shading="gouraud",
                              vmin=0.2, vmax=1.0, cmap="viridis")
            ax.set_xlim(10, 15)
            ax.grid(False)
            ax.set_title(f"{method}, {m}: min ε = {1 - alpha.max():.2f}", fontsize=9)
            if j == 0:
                ax.set_ylabel("z [mm]")
            if i == 1:
                ax.set_xlabel("r [mm]")
    fig.colorbar(tc, ax=axes, label="void fraction ε", shrink=0.8)
    save(fig, args.out, "lesson7_void_fraction.png")

    # (3) one particle: settling to the Di Felice terminal speed, relaxation with Stokes drag
    tau = D**2 * 1050.0 / (18 * ETA)
    settle = {law: single_particle(drag=law, particle_density=1050.0, t_end=8 * tau) for law in ("di_felice", "stokes")}
    w_exact = {"di_felice": terminal_velocity(di_felice, D, 1050.0, ETA, RHO),
               "stokes": terminal_velocity(stokes, D, 1050.0, ETA, RHO)}
    relax = single_particle((0.01, 0.0, 0.0), drag="stokes", particle_density=1000.0, gravity=0.0, t_end=5 * D**2 * 1000 / (18 * ETA))
    fig, (a, b) = figure(1, 2, figsize=(10, 3.6))
    for i, (law, run_) in enumerate(settle.items()):
        a.plot(run_.times * 1e3, -run_.velocity[:, 2] * 1e3, color=f"C{i}", label=f"{law}: DEM")
        a.axhline(w_exact[law] * 1e3, color=f"C{i}", ls=":", label=f"{law}: force balance")
    a.set(xlabel="t [ms]", ylabel="settling speed [mm/s]", title="(a) ρ_p = 1050 kg/m³, d = 200 µm")
    a.legend(fontsize=8)
    tp = relax.response_time
    b.plot(relax.times / tp, relax.velocity[:, 0] / 0.01, "o", ms=3, mfc="none", label="DEM + Stokes drag")
    b.plot(relax.times / tp, 1 - np.exp(-relax.times / tp), "k-", label="1 − exp(−t/τ_p)")
    b.set(xlabel="t / τ_p", ylabel="v / U", title="(b) relaxation to a uniform flow")
    b.legend(fontsize=8)
    save(fig, args.out, "lesson7_single_particle.png")
    settle_err = {law: float(-settle[law].velocity[-1, 2] / w_exact[law] - 1) for law in settle}
    relax_err = float(np.abs(relax.velocity[:, 0] / 0.01 - (1 - np.exp(-relax.times / tp))).max())

    results = {"di_felice_low_re_over_stokes": low_re_ratio, "void_fraction": peaks,
               "terminal_velocity": w_exact, "settling_rel_error": settle_err,
               "relaxation_max_error_over_U": relax_err, "packing_phi": pack.phi,
               "summary": [["§3.2", "Di Felice / Stokes at Re_p → 0", "23.04/24 = 0.96", f"{low_re_ratio:.4f}",
                            status(abs(low_re_ratio - 0.96) < 1e-4)],
                           ["§3.2", "settling speed vs force balance", "(exact)", f"{max(abs(v) for v in settle_err.values()):.1e}",
                            status(max(abs(v) for v in settle_err.values()) < 1e-2)]]}
    write_results(args.out, results)
    print_table("Lesson 7: drag and one particle", ["check", "value", "status"], [
        ["Di Felice/Stokes at Re_p → 0 (0.96)", low_re_ratio, status(abs(low_re_ratio - 0.96) < 1e-4)],
        *[[f"settling, {k}: rel. error", v, status(abs(v) < 1e-2)] for k, v in settle_err.items()],
        ["relaxation: max |v/U - exact|", relax_err, status(relax_err < 1e-2)]])
    print_table("Void fraction, φ = %.3f packing" % pack.phi, ["method, mesh", "max solid fraction", "volume error"],
                [[k, v["max_solid_fraction"], v["volume_error"]] for k, v in peaks.items()])
    return results


if __name__ == "__main__":
    run()
