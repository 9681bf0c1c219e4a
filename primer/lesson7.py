"""Lesson 7 — fluid–particle forces: Di Felice drag, void fraction on the paper's meshes, one particle.

Run: ``python -m primer.lesson7 [--out DIR] [--quick]``.
"""
from __future__ import annotations

import sys

import numpy as np

from . import fem
from ._lesson import figure, lesson_main, print_table, save, status
from .coupling import build_kernel, di_felice, di_felice_exponent, schiller_naumann, stokes, terminal_velocity
from .coupling.single import single_particle
from .geometry import ParallelPlate

TITLE = "Fluid–particle forces"
D, ETA, RHO = 200e-6, 1e-3, 1000.0
PARAMETERS = {"quick": dict(diameter=D, viscosity=ETA, density=RHO, phi=0.10),
              "full": dict(diameter=D, viscosity=ETA, density=RHO, phi=0.10)}
SUMMARY = "summary"
EPSILONS = (1.0, 0.9, 0.7, 0.5)
MESHES = ("M1", "M2", "M3")


def compute(params: dict, seed: int = 0) -> dict:
    """Drag laws against Stokes, void fraction on M1–M3, one particle against exact answers."""
    from . import dem
    d, eta, rho = params["diameter"], params["viscosity"], params["density"]
    plate = ParallelPlate(15e-3, 0.5e-3)
    fd = {}

    # (1) drag laws against Stokes
    re = np.geomspace(1e-3, 1e3, 200)
    w = re * eta / (rho * d)
    beta_st = stokes(w, d, 1.0, eta, rho)
    fd["re"] = re
    for eps in EPSILONS:
        # at fixed superficial Re the interstitial Re_p = ε Re; plot against Re_p
        fd[f"di_felice_eps{eps}"] = di_felice(w / eps, d, eps, eta, rho) / beta_st
    fd["schiller_naumann"] = schiller_naumann(w, d, 1.0, eta, rho) / beta_st
    fd["chi"] = di_felice_exponent(re)
    low_re_ratio = float(di_felice(np.array([1e-12]), d, 1.0, eta, rho)[0] / (3 * np.pi * eta * d))
    chi0 = float(di_felice_exponent(np.array([1e-12]))[0])
    crowding = {f"{eps}": float(eps ** (2 - chi0)) for eps in (0.9, 0.5)}     # ε^(2-χ) as Re_p → 0

    # (2) void fraction: particle-centre vs kernel on M1–M3 (φ = 0.10 random packing)
    pack = dem.pack_gap(params["phi"], plate.radius, plate.gap, d / 2, seed=seed)
    r, z = np.hypot(pack.pos[:, 0], pack.pos[:, 1]), pack.pos[:, 2]
    vp = np.full(r.size, np.pi * d**3 / 6)
    peaks = {}
    for m in MESHES:
        mesh = fem.rheometer_mesh(plate, m)
        fd[f"mesh_{m}_p"], fd[f"mesh_{m}_t"] = mesh.p, mesh.t
        for method in ("centre", "kernel"):
            k = build_kernel(mesh, r, z, method=method, diameter=d)
            alpha = k.solid_fraction(vp)
            fd[f"alpha_{method}_{m}"] = alpha
            peaks[f"{method}_{m}"] = {"max_solid_fraction": float(alpha.max()),
                                      "min_void_fraction": float(1 - alpha.max()),
                                      "volume_error": float((alpha * k.vertex_volume).sum() / vp.sum() - 1)}

    # (3) one particle: settling to the Di Felice terminal speed, relaxation with Stokes drag
    tau = d**2 * 1050.0 / (18 * eta)
    settle = {law: single_particle(drag=law, particle_density=1050.0, t_end=8 * tau) for law in ("di_felice", "stokes")}
    w_exact = {"di_felice": terminal_velocity(di_felice, d, 1050.0, eta, rho),
               "stokes": terminal_velocity(stokes, d, 1050.0, eta, rho)}
    relax = single_particle((0.01, 0.0, 0.0), drag="stokes", particle_density=1000.0, gravity=0.0,
                            t_end=5 * d**2 * 1000 / (18 * eta))
    for law, run_ in settle.items():
        fd[f"settle_{law}_t"], fd[f"settle_{law}_w"] = run_.times, -run_.velocity[:, 2]
    tp = relax.response_time
    fd["relax_t"], fd["relax_v"] = relax.times, relax.velocity[:, 0]
    settle_err = {law: float(-settle[law].velocity[-1, 2] / w_exact[law] - 1) for law in settle}
    relax_err = float(np.abs(relax.velocity[:, 0] / 0.01 - (1 - np.exp(-relax.times / tp))).max())
    worst_settle = max(abs(v) for v in settle_err.values())
    return {"di_felice_low_re_over_stokes": low_re_ratio, "di_felice_exponent_low_re": chi0,
            "crowding_factor_low_re": crowding, "void_fraction": peaks,
            "terminal_velocity": w_exact, "settling_rel_error": settle_err, "response_time": tp,
            "relaxation_max_error_over_U": relax_err, "packing_phi": pack.phi,
            "summary": [dict(figure="§3.2", quantity="Di Felice / Stokes at Re_p → 0", paper="23.04/24 = 0.96",
                             primer=f"{low_re_ratio:.4f}", mesh="—", time="—",
                             status=status(abs(low_re_ratio - 0.96) < 1e-4)),
                        dict(figure="§3.2", quantity="settling speed vs force balance", paper="(exact)",
                             primer=f"{worst_settle:.1e}", mesh="(fluid held)", time=f"{8 * tau:.3g} s",
                             status=status(worst_settle < 1e-2))],
            "figure_data": fd}


def plot(results: dict, out) -> None:
    fd = results["figure_data"]
    fig, (a, b) = figure(1, 2, figsize=(10, 3.8))
    for eps in EPSILONS:
        a.loglog(fd["re"], fd[f"di_felice_eps{eps}"], label=f"Di Felice, ε = {eps}")
    a.loglog(fd["re"], fd["schiller_naumann"], "k--", label="Schiller–Naumann")
    a.axhline(23.04 / 24, color="0.5", lw=0.8, ls=":")
    a.set(xlabel="$Re_p$ (Eq 32)", ylabel="β / 3πηd", title="(a) drag relative to Stokes")
    a.legend(fontsize=8)
    b.semilogx(fd["re"], fd["chi"])
    b.set(xlabel="$Re_p$", ylabel="χ (Eq 33)", title="(b) the voidage exponent")
    save(fig, out, "lesson7_drag.png")

    fig, axes = figure(2, 3, figsize=(12, 5), sharex=True, sharey=True)
    for j, m in enumerate(MESHES):
        p, t = fd[f"mesh_{m}_p"], fd[f"mesh_{m}_t"]
        for i, method in enumerate(("centre", "kernel")):
            alpha = fd[f"alpha_{method}_{m}"]
            ax = axes[i, j]
            tc = ax.tripcolor(p[0] * 1e3, p[1] * 1e3, t.T, 1 - alpha, shading="gouraud", vmin=0.2, vmax=1.0,
                              cmap="viridis")
            ax.set_xlim(10, 15)
            ax.grid(False)
            ax.set_title(f"{method}, {m}: min ε = {1 - alpha.max():.2f}", fontsize=9)
            if j == 0:
                ax.set_ylabel("z [mm]")
            if i == 1:
                ax.set_xlabel("r [mm]")
    fig.colorbar(tc, ax=axes, label="void fraction ε", shrink=0.8)
    save(fig, out, "lesson7_void_fraction.png")

    fig, (a, b) = figure(1, 2, figsize=(10, 3.6))
    for i, law in enumerate(("di_felice", "stokes")):
        a.plot(fd[f"settle_{law}_t"] * 1e3, fd[f"settle_{law}_w"] * 1e3, color=f"C{i}", label=f"{law}: DEM")
        a.axhline(results["terminal_velocity"][law] * 1e3, color=f"C{i}", ls=":", label=f"{law}: force balance")
    a.set(xlabel="t [ms]", ylabel="settling speed [mm/s]", title="(a) ρ_p = 1050 kg/m³, d = 200 µm")
    a.legend(fontsize=8)
    tp, t = results["response_time"], fd["relax_t"]
    b.plot(t / tp, fd["relax_v"] / 0.01, "o", ms=3, mfc="none", label="DEM + Stokes drag")
    b.plot(t / tp, 1 - np.exp(-t / tp), "k-", label="1 − exp(−t/τ_p)")
    b.set(xlabel="t / τ_p", ylabel="v / U", title="(b) relaxation to a uniform flow")
    b.legend(fontsize=8)
    save(fig, out, "lesson7_single_particle.png")


def report(results: dict) -> None:
    low_re_ratio, settle_err, relax_err = (results["di_felice_low_re_over_stokes"], results["settling_rel_error"],
                                           results["relaxation_max_error_over_U"])
    print_table("Lesson 7: drag and one particle", ["check", "value", "status"], [
        ["Di Felice/Stokes at Re_p → 0 (0.96)", low_re_ratio, status(abs(low_re_ratio - 0.96) < 1e-4)],
        *[[f"settling, {k}: rel. error", v, status(abs(v) < 1e-2)] for k, v in settle_err.items()],
        ["relaxation: max |v/U - exact|", relax_err, status(relax_err < 1e-2)]])
    print_table("Void fraction, φ = %.3f packing" % results["packing_phi"], ["method, mesh", "max solid fraction", "volume error"],
                [[k, v["max_solid_fraction"], v["volume_error"]] for k, v in results["void_fraction"].items()])


def run(argv=None) -> dict:
    return lesson_main(sys.modules[__name__], argv)


if __name__ == "__main__":
    run()
