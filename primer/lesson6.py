"""Lesson 6 — many particles: packing, neighbour search, time step, a dry sheared slab and its stress.

Run: ``python -m primer.lesson6 [--out DIR] [--quick]``. Figures: ``gap_views.png`` (bottom and top views of
the φ = 0.10 packing in the rheometer gap, as Fig. 8 of the paper shows them), ``neighbour_search.png``
(Verlet-list build time per particle vs N, listed pairs per particle vs φ against two estimates),
``youngs_modulus.png`` (wall stress, largest overlap and steps of a sheared φ = 0.45 slab vs Young's
modulus at dt = 0.2 T_R(E)), ``slab_stress.png`` (particle stress σ_xz against the plate tractions);
``packing_phi010.vtk`` (the gap packing for ParaView: Glyph filter, scale by ``radius``).
"""

from __future__ import annotations

import math
import sys
import warnings

import numpy as np

from ._lesson import figure, lesson_main, print_table, save, status
from .convergence import batch_means
from .trackers import History
from .dem import Material, Recorder, Simulation, State, pack_gap, pack_slab, periodic_slab, write_vtk
from .dem.neighbours import build_verlet_list, cell_grid, list_build_seconds

TITLE = "Many particles"
R = 100e-6            # sphere radius [m]
H = 0.5e-3            # gap [m]
U = 0.05              # top-wall speed of the slabs [m/s]
SKIN = 0.3 * R        # Verlet skin [m]
PAPER_DT = 1e-7       # the paper's DEM step [s]
PAPER_E = 3e9         # the paper's Young's modulus [Pa]
PARAMETERS = {
    "quick": dict(plate_radius=5e-3, list_lengths=[2e-3, 4e-3, 8e-3], pair_phis=[0.05, 0.3, 0.55],
                  modulus_phi=0.45, modulus_length=3e-3, modulus_time=0.004, moduli=[3e9, 3e8, 3e7, 3e6],
                  slab_phi=0.45, slab_length=3e-3, slab_modulus=3e6, slab_time=0.01),
    "full": dict(plate_radius=15e-3, list_lengths=[2e-3, 4e-3, 8e-3, 16e-3],
                 pair_phis=[0.05, 0.1, 0.2, 0.3, 0.45, 0.55],
                 modulus_phi=0.45, modulus_length=4e-3, modulus_time=0.02, moduli=[3e9, 3e8, 3e7, 3e6],
                 slab_phi=0.45, slab_length=3e-3, slab_modulus=3e7, slab_time=0.05),
}
SUMMARY = "summary"
BALANCE_TOLERANCE = 0.15   # |<σ_xz> + dG/dt/V - top traction| / top: sampling error of ~1,000 snapshots


def beads(youngs=PAPER_E):
    return Material(youngs_modulus=youngs, poisson_ratio=0.33, restitution=0.9, friction=0.3, density=1000.0)


def sheared_slab(youngs, phi, length, speed, seed=0, dt_factor=0.2):
    """Slab at φ with an affine initial velocity profile U z/H, dt = dt_factor T_R(E)."""
    mat = beads(youngs)
    pk = pack_slab(phi, length, length, H, R, seed=seed)
    vel = np.zeros_like(pk.pos)
    vel[:, 0] = speed * pk.pos[:, 2] / H
    st = State.from_positions(pk.pos, R, mat.density, vel=vel)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")     # dt = 0.2 T_R is the warning's threshold (round-off above it)
        sim = Simulation(mat, st, periodic_slab(length, length, H, speed), dt=dt_factor * mat.rayleigh_time(R))
    sim.sort_spatially()
    return sim


def _packings(params, seed, fd):
    plate = params["plate_radius"]
    rows = []
    for phi in (0.10, 0.30):
        pk = pack_gap(phi, plate, H, R, seed=seed)
        n_target = phi * math.pi * plate**2 * H / (4 / 3 * math.pi * R**3)
        rows.append(dict(target=phi, n=len(pk.pos), n_target=n_target, phi=pk.phi, method=pk.method,
                         max_overlap_ratio=pk.max_overlap_ratio))
        if phi == 0.10:
            fd["gap_pos"] = pk.pos
    pos = fd["gap_pos"]
    views = dict(bottom=int((pos[:, 2] < 1.1 * R).sum()), top=int((pos[:, 2] > H - 1.1 * R).sum()))
    # two counts of one random packing differ by their Poisson noise, sqrt(bottom + top) standard deviations
    views["difference_in_sd"] = abs(views["bottom"] - views["top"]) / math.sqrt(max(1, views["bottom"] + views["top"]))
    return rows, views


def _neighbours(params):
    """List build time per particle vs N (one thread, best of 7) and listed pairs per particle vs φ."""
    per = np.array([1, 1, 0])
    ns, ns_per_particle = [], []
    for length in params["list_lengths"]:
        p = pack_slab(0.30, length, length, H, R, seed=1, method="rsa").pos
        seconds = list_build_seconds(p, R, SKIN, np.zeros(3), [length, length, H], per, repeats=7, threads=1)
        ns.append(len(p))
        ns_per_particle.append(seconds / len(p) * 1e9)
    phis = np.array(params["pair_phis"], float)
    pairs = []
    for phi in phis:
        p = pack_slab(phi, 4e-3, 4e-3, H, R, seed=2).pos
        ncell, cell = cell_grid(np.zeros(3), [4e-3, 4e-3, H], 2 * R + SKIN, per)
        _, nb_j = build_verlet_list(p, np.full(len(p), R), SKIN, np.zeros(3), cell, ncell, per,
                                    np.array([4e-3, 4e-3, H]))
        pairs.append(len(nb_j) / len(p))
    cut = 2 + SKIN / R
    return dict(n=ns, build_ns_per_particle=ns_per_particle, 
                build_ns_range_beyond_smallest=[min(ns_per_particle[1:]), max(ns_per_particle[1:])],
                phi=phis, pairs_per_particle=pairs, uniform_estimate=0.5 * phis * cut**3,
                shell_estimate=0.5 * phis * (cut**3 - 8), skin_over_radius=SKIN / R)


def _moduli(params):
    """The sheared slab at each E with dt = 0.2 T_R(E): wall stress, largest overlap, contacts."""
    length, t_end = params["modulus_length"], params["modulus_time"]
    rows = []
    for youngs in params["moduli"]:
        sim = sheared_slab(youngs, params["modulus_phi"], length, U, seed=3)
        nsteps = int(t_end / sim.dt)
        rec = Recorder(["wall_force", "max_overlap_ratio", "n_contacts", "n_wall_contacts"])
        sim.run(nsteps, trackers=[rec], interval=max(1, nsteps // 200), progress=False)
        late = rec.series("time") > 0.25 * t_end
        tau = -rec.series("wall_force")[late, 1, 0].mean() / length**2
        tau_se = batch_means(-rec.series("wall_force")[late, 1, 0] / length**2, 10).standard_error
        contacts = (2 * rec.series("n_contacts") + rec.series("n_wall_contacts"))[late].mean() / sim.state.n
        rows.append(dict(E=youngs, dt=sim.dt, steps=nsteps, n=sim.state.n, wall_shear_stress=tau,
                         wall_shear_stress_se=tau_se,
                         max_overlap_ratio=float(rec.series("max_overlap_ratio").max()),
                         contacts_per_particle=float(contacts)))
    e = np.array([r["E"] for r in rows])
    tau = np.array([r["wall_shear_stress"] for r in rows])
    se = np.array([r["wall_shear_stress_se"] for r in rows])
    overlap = np.array([r["max_overlap_ratio"] for r in rows])
    pooled = float((tau / se**2).sum() / (1 / se**2).sum())      # the standard-error-weighted mean
    return dict(rows=rows, phi=params["modulus_phi"], length=length, length_mm=length * 1e3, t_end=t_end,
                t_end_ms=t_end * 1e3,
                stress_spread=float(np.abs(tau - tau.mean()).max() / tau.mean()),
                stress_pooled=pooled, stress_max_deviation_in_se=float((np.abs(tau - pooled) / se).max()),
                overlap_exponent=float(np.polyfit(np.log(e), np.log(overlap), 1)[0]),
                steps_ratio=rows[0]["steps"] / rows[-1]["steps"], modulus_ratio=float(e[0] / e[-1]))


def _slab(params, fd):
    """The dry slab: particle stress σ_xz against the plate tractions, and the exact momentum balance."""
    youngs, phi, length, t_end = params["slab_modulus"], params["slab_phi"], params["slab_length"], params["slab_time"]
    sim = sheared_slab(youngs, phi, length, U, seed=4)
    nsteps = int(t_end / sim.dt)
    rec = Recorder(["stress", "wall_force", "kinetic_energy"])
    # G = sum_i m_i v_x,i z_i [kg m^2/s]: its rate closes the momentum balance exactly
    moment = History(lambda t, s: float((s.state.mass * s.state.vel[:, 0] * s.state.pos[:, 2]).sum()))
    sim.run(nsteps, trackers=[rec, moment], interval=max(1, nsteps // 1000), progress=False)
    t = rec.series("time")
    moment = np.array(moment.values)
    sxz = rec.series("stress")[:, 0, 2]
    top = rec.series("wall_force")[:, 1, 0] / length**2
    bot = rec.series("wall_force")[:, 0, 0] / length**2
    late = t > 0.3 * t_end
    m_sxz, m_top, m_bot = sxz[late].mean(), -top[late].mean(), bot[late].mean()
    # <sigma_xz> + (1/V) dG/dt = top traction exactly (time averages); dG/dt from the end points
    tl = t[late]
    dgdt = (moment[late][-1] - moment[late][0]) / (tl[-1] - tl[0])
    m_corr = m_sxz + dgdt / (length**2 * H)
    fd.update(slab_t=t, slab_sigma_xz=sxz, slab_top=top, slab_bottom=bot)
    return dict(E=youngs, phi=phi, t_end=t_end, t_end_ms=t_end * 1e3, n=sim.state.n, strain=U * t_end / H, samples=int(t.size),
                samples_averaged=int(late.sum()), mean_sigma_xz=m_sxz, mean_top_traction=m_top,
                mean_bottom_traction=m_bot, rel_diff_sigma_top=abs(m_sxz - m_top) / abs(m_top),
                sigma_xz_plus_moment_rate=m_corr, rel_diff_balance=abs(m_corr - m_top) / abs(m_top),
                mean_kinetic_energy=float(rec.series("kinetic_energy")[late].mean()),
                stress_tensor_mean=rec.series("stress")[late].mean(0))


def compute(params: dict, seed: int = 0) -> dict:
    """Packings in the gap, the neighbour search, the time step against E, the dry slab's stress."""
    fd = {}
    packing, views = _packings(params, seed, fd)
    neighbours = _neighbours(params)
    t_r = beads(PAPER_E).rayleigh_time(R)
    soft = beads(min(params["moduli"])).rayleigh_time(R)
    time_step = dict(rayleigh_time=t_r, rayleigh_time_us=t_r * 1e6, paper_dt=PAPER_DT, paper_dt_over_rayleigh=PAPER_DT / t_r,
                     softest_modulus=min(params["moduli"]), softest_rayleigh_time=soft, rayleigh_ratio=soft / t_r)
    moduli = _moduli(params)
    slab = _slab(params, fd)
    worst_n = max(abs(p["n"] - p["n_target"]) for p in packing)
    plate = f"R = {params['plate_radius'] * 1e3:g} mm"
    return {"plate_radius": params["plate_radius"], "plate_radius_mm": params["plate_radius"] * 1e3, "packing": packing, "views": views, "neighbours": neighbours, "time_step": time_step,
            "youngs_modulus": moduli, "slab_stress": slab,
            "summary": [
                dict(figure="Fig 8", quantity="gap packings φ = 0.10, 0.30: spheres from the target",
                     paper="φ = 0.10, 0.30", primer=f"{worst_n:.1f} spheres", mesh=f"(DEM, {plate})", time="—",
                     status=status(worst_n <= 1)),
                dict(figure="§4", quantity="dry slab: <σ_xz> + dG/dt/V against the top traction", paper="(exact)",
                     primer=f"{100 * slab['rel_diff_balance']:.1f} %", mesh="(DEM slab)", time=f"{slab['t_end']:g} s",
                     status=status(slab["rel_diff_balance"] < BALANCE_TOLERANCE))],
            "figure_data": fd}


def plot(results: dict, out) -> None:
    import matplotlib.patches
    import matplotlib.ticker
    fd = results["figure_data"]
    pos = fd["gap_pos"]
    plate = results["plate_radius"]
    write_vtk(State.from_positions(pos, R, 1000.0), out / "packing_phi010.vtk")
    fig, axes = figure(1, 2, figsize=(10, 5))
    for ax, (name, sel) in zip(axes, [("bottom view (z < 1.1 r)", pos[:, 2] < 1.1 * R),
                                      ("top view (z > H - 1.1 r)", pos[:, 2] > H - 1.1 * R)]):
        p = pos[sel] * 1e3
        ax.scatter(p[:, 0], p[:, 1], s=2 if len(pos) > 3000 else 4, color="C0")
        ax.add_patch(matplotlib.patches.Circle((0, 0), plate * 1e3, fill=False, color="k"))
        ax.set_aspect("equal")
        ax.set(xlabel="x [mm]", ylabel="y [mm]", title=f"{name}: {sel.sum()} spheres")
    fig.suptitle(f"Random packing φ = {results['packing'][0]['phi']:.3f} in the gap, N = {len(pos)}")
    save(fig, out, "gap_views.png")

    nb = results["neighbours"]
    fig, (a1, a2) = figure(1, 2, figsize=(10, 3.8))
    fig.subplots_adjust(wspace=0.3)
    a1.semilogx(nb["n"], nb["build_ns_per_particle"], "o-")
    a1.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    a1.set_ylim(0, max(nb["build_ns_per_particle"]) * 1.3)
    a1.set(xlabel="number of particles N [-]", ylabel="list build time per particle [ns]",
           title="cell list + Verlet list, φ = 0.30, one thread, best of 7")
    a2.plot(nb["phi"], nb["pairs_per_particle"], "o", label="measured (half list)")
    fine = np.linspace(0, 0.6, 50)
    cut = 2 + nb["skin_over_radius"]
    a2.plot(fine, 0.5 * fine * cut**3, "k-", label=r"uniform $\frac{1}{2}\phi(2+s/r)^3$")
    a2.plot(fine, 0.5 * fine * (cut**3 - 8), "k--", label=r"shell $\frac{1}{2}\phi[(2+s/r)^3-2^3]$ (dilute)")
    a2.set(xlabel="volume fraction φ [-]", ylabel="Verlet pairs per particle [-]",
           title=f"skin s = {nb['skin_over_radius']:g} r, slab H = 0.5 mm")
    a2.legend()
    save(fig, out, "neighbour_search.png")

    ym = results["youngs_modulus"]
    rows = ym["rows"]
    fig, (a1, a2, a3) = figure(1, 3, figsize=(12, 3.6))
    ev = np.array([r["E"] for r in rows])
    a1.errorbar(ev, [r["wall_shear_stress"] for r in rows], yerr=[r["wall_shear_stress_se"] for r in rows],
                fmt="o-", capsize=3, label="mean ± batch-means SE")
    a1.set_xscale("log")
    a1.set_ylim(0, max(r["wall_shear_stress"] for r in rows) * 1.4)
    a1.set(xlabel="Young's modulus E [Pa]", ylabel="top-wall shear stress [Pa]")
    a1.legend(fontsize=8)
    a2.loglog(ev, [r["max_overlap_ratio"] for r in rows], "o-", label="DEM")
    a2.loglog(ev, rows[0]["max_overlap_ratio"] * (ev / ev[0]) ** -0.4, "k--", label=r"$\propto E^{-2/5}$")
    a2.set(xlabel="Young's modulus E [Pa]", ylabel="largest overlap / diameter [-]")
    a2.legend()
    a3.loglog(ev, [r["steps"] for r in rows], "o-")
    a3.set(xlabel="Young's modulus E [Pa]", ylabel=f"steps for t = {ym['t_end']:g} s [-]")
    fig.subplots_adjust(wspace=0.45)
    fig.suptitle("Reducing E: same stress, larger (still small) overlaps, far fewer steps (dt = 0.2 T_R)")
    save(fig, out, "youngs_modulus.png")

    sl = results["slab_stress"]
    t, sxz, top, bot = fd["slab_t"], fd["slab_sigma_xz"], fd["slab_top"], fd["slab_bottom"]
    late = t > 0.3 * sl["t_end"]
    fig, ax = figure(figsize=(7, 4))
    ax.plot(t * 1e3, sxz, lw=0.6, label=r"particle stress $\sigma_{xz}$ (contact + kinetic)")
    ax.plot(t * 1e3, -top, lw=0.6, label=r"traction on top plate $-F_x/A$")
    ax.plot(t * 1e3, bot, lw=0.6, label=r"traction on bottom plate $F_x/A$")
    ax.axvline(0.3 * sl["t_end"] * 1e3, color="k", lw=0.5, ls=":")
    hi_lim = np.percentile(np.abs(np.concatenate([sxz[late], top[late], bot[late]])), 99.5)
    ax.set_ylim(-0.6 * hi_lim, 1.6 * hi_lim)     # the start-up transient is off scale
    ax.set(xlabel="time [ms]", ylabel="shear stress [Pa]")
    ax.set_title(f"Dry slab φ = {sl['phi']}, U = {U} m/s, E = {sl['E']:.0e} Pa; averages after the dotted line:\n"
                 f"σ_xz = {sl['mean_sigma_xz']:.3g} Pa (+ dG/dt/V: {sl['sigma_xz_plus_moment_rate']:.3g} Pa), "
                 f"top {sl['mean_top_traction']:.3g} Pa, bottom {sl['mean_bottom_traction']:.3g} Pa", fontsize=9)
    ax.legend(fontsize=8)
    save(fig, out, "slab_stress.png")


def report(results: dict) -> None:
    print_table("Packings in the gap (H = 0.5 mm, r = 100 µm)",
                ["phi target", "N", "N target", "phi achieved", "method", "max overlap/d"],
                [[p["target"], p["n"], p["n_target"], p["phi"], p["method"], p["max_overlap_ratio"]]
                 for p in results["packing"]])
    nb = results["neighbours"]
    print_table("Neighbour search", ["N", "build ns/particle"], list(zip(nb["n"], nb["build_ns_per_particle"])))
    print_table("Verlet pairs per particle", ["phi", "measured", "uniform", "shell"],
                list(zip(nb["phi"], nb["pairs_per_particle"], nb["uniform_estimate"], nb["shell_estimate"])))
    ym = results["youngs_modulus"]
    print_table(f"Sheared slab φ = {ym['phi']}, U = {U} m/s, L = {ym['length'] * 1e3:g} mm, t = {ym['t_end']} s",
                ["E [Pa]", "dt [s]", "steps", "tau_wall [Pa]", "max overlap/d", "contacts/p"],
                [[r["E"], r["dt"], r["steps"], r["wall_shear_stress"], r["max_overlap_ratio"],
                  r["contacts_per_particle"]] for r in ym["rows"]])
    sl = results["slab_stress"]
    print_table("Dry sheared slab: shear stress averages",
                ["sigma_xz [Pa]", "sigma_xz + dG/dt/V [Pa]", "top plate [Pa]", "bottom plate [Pa]", "balance"],
                [[sl["mean_sigma_xz"], sl["sigma_xz_plus_moment_rate"], sl["mean_top_traction"],
                  sl["mean_bottom_traction"], status(sl["rel_diff_balance"] < BALANCE_TOLERANCE)]])


def run(argv=None) -> dict:
    return lesson_main(sys.modules[__name__], argv)


if __name__ == "__main__":
    run()
