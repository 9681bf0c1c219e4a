"""Lesson 6 — many particles: packing, neighbour search, time step, a dry sheared slab and its stress.

``python -m primer.lesson6 [--out DIR] [--quick]`` writes to DIR (default ``primer-output/lesson6``):

* ``gap_views.png`` — bottom and top views of the φ = 0.10 packing in the rheometer gap (spheres
  touching the plates), as Fig. 8 of the paper shows them;
* ``neighbour_search.png`` — Verlet-list build time per particle vs N (O(N)) and listed pairs per
  particle vs φ against the uniform and dilute-shell estimates;
* ``youngs_modulus.png`` — wall shear stress, largest overlap and cost of a sheared φ = 0.30 slab vs
  Young's modulus E (φ = 0.45 slab, dt = 0.2 T_R(E));
* ``slab_stress.png`` — time series of the particle shear stress σ_xz (contact + kinetic virial) and of
  the shear traction on the two plates;
* ``packing_phi010.vtk`` — the gap packing for ParaView (Glyph filter, scale by ``radius``);
* ``results.json`` — every number quoted in the lesson page.
"""

from __future__ import annotations

import math
import time
import warnings

import numpy as np

from primer._lesson import figure, parse_args, print_table, save, write_results
from primer.dem import (Material, Recorder, Simulation, State, pack_gap, pack_slab, periodic_slab, write_vtk)
from primer.dem.neighbours import build_verlet_list, cell_grid

R = 100e-6
H = 0.5e-3


def beads(youngs=3e9):
    return Material(youngs_modulus=youngs, poisson_ratio=0.33, restitution=0.9, friction=0.3, density=1000.0)


def sheared_slab(youngs, phi, length, speed, seed=0, dt_factor=0.2):
    """Slab at φ with an affine initial velocity profile U z/H, dt = dt_factor T_R(E)."""
    mat = beads(youngs)
    pk = pack_slab(phi, length, length, H, R, seed=seed)
    vel = np.zeros_like(pk.pos)
    vel[:, 0] = speed * pk.pos[:, 2] / H
    st = State.from_positions(pk.pos, R, mat.density, vel=vel)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sim = Simulation(mat, st, periodic_slab(length, length, H, speed), dt=dt_factor * mat.rayleigh_time(R))
    sim.sort_spatially()
    return sim


def main(argv=None):
    args = parse_args(6, "Many particles: packing, neighbour search, time step, sheared slab", argv)
    out, quick = args.out, args.quick
    res = {}

    # 1. packings in the gap ----------------------------------------------------------------------
    plate = 5e-3 if quick else 15e-3
    rows = []
    packs = {}
    for phi in (0.10, 0.30):
        t0 = time.perf_counter()
        pk = pack_gap(phi, plate, H, R, seed=args.seed)
        packs[phi] = pk
        rows.append([phi, len(pk.pos), pk.phi, pk.method, pk.max_overlap_ratio, time.perf_counter() - t0])
    res["packing"] = [dict(target=a, n=b, phi=c, method=d, max_overlap_ratio=e, seconds=f) for a, b, c, d, e, f in rows]
    print_table(f"Packings in the gap (R = {plate * 1e3:g} mm, H = 0.5 mm, r = 100 µm)",
                ["phi target", "N", "phi achieved", "method", "max overlap/d", "time [s]"], rows)
    pk = packs[0.10]
    write_vtk(State.from_positions(pk.pos, R, 1000.0), out / "packing_phi010.vtk")
    fig, axes = figure(1, 2, figsize=(10, 5))
    for ax, (name, sel) in zip(axes, [("bottom view (z < 1.1 r)", pk.pos[:, 2] < 1.1 * R),
                                      ("top view (z > H - 1.1 r)", pk.pos[:, 2] > H - 1.1 * R)]):
        p = pk.pos[sel] * 1e3
        ax.scatter(p[:, 0], p[:, 1], s=2 if not quick else 4, color="C0")
        ax.add_patch(__import__("matplotlib").patches.Circle((0, 0), plate * 1e3, fill=False, color="k"))
        ax.set_aspect("equal")
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("y [mm]")
        ax.set_title(f"{name}: {sel.sum()} spheres")
    fig.suptitle(f"Random packing φ = {pk.phi:.3f} in the gap, N = {len(pk.pos)}")
    save(fig, out, "gap_views.png")
    res["views"] = dict(bottom=int((pk.pos[:, 2] < 1.1 * R).sum()), top=int((pk.pos[:, 2] > H - 1.1 * R).sum()))

    # 2. neighbour search -------------------------------------------------------------------------------
    skin = 0.3 * R
    ns, tper = [], []
    import numba
    threads = numba.get_num_threads()
    numba.set_num_threads(1)          # timing on one thread (the machine may be shared)
    for length in ([2e-3, 4e-3, 8e-3] if quick else [2e-3, 4e-3, 8e-3, 16e-3]):
        p = pack_slab(0.30, length, length, H, R, seed=1, method="rsa").pos
        rad = np.full(len(p), R)
        per = np.array([1, 1, 0])
        ncell, cell = cell_grid(np.zeros(3), [length, length, H], 2 * R + skin, per)
        build_verlet_list(p, rad, skin, np.zeros(3), cell, ncell, per, np.array([length, length, H]))
        best = math.inf
        for _ in range(7):           # best of 7: the machine may be busy with other work
            t0 = time.perf_counter()
            build_verlet_list(p, rad, skin, np.zeros(3), cell, ncell, per, np.array([length, length, H]))
            best = min(best, time.perf_counter() - t0)
        ns.append(len(p))
        tper.append(best / len(p) * 1e9)
    numba.set_num_threads(threads)
    phis = np.array([0.05, 0.1, 0.2, 0.3, 0.45, 0.55]) if not quick else np.array([0.1, 0.3, 0.5])
    npp = []
    for phi in phis:
        p = pack_slab(phi, 4e-3, 4e-3, H, R, seed=2).pos
        per = np.array([1, 1, 0])
        ncell, cell = cell_grid(np.zeros(3), [4e-3, 4e-3, H], 2 * R + skin, per)
        st, nbj = build_verlet_list(p, np.full(len(p), R), skin, np.zeros(3), cell, ncell, per, np.array([4e-3, 4e-3, H]))
        npp.append(len(nbj) / len(p))
    fig, (a1, a2) = figure(1, 2, figsize=(10, 3.8))
    fig.subplots_adjust(wspace=0.3)
    a1.semilogx(ns, tper, "o-")
    a1.xaxis.set_minor_formatter(__import__("matplotlib").ticker.NullFormatter())
    a1.set_ylim(0, max(tper) * 1.3)
    a1.set_xlabel("number of particles N [-]")
    a1.set_ylabel("list build time per particle [ns]")
    a1.set_title("cell list + Verlet list, φ = 0.30, one thread, best of 7")
    a2.plot(phis, npp, "o", label="measured (half list)")
    fine = np.linspace(0, 0.6, 50)
    a2.plot(fine, 0.5 * fine * (2 + skin / R) ** 3, "k-", label=r"uniform $\frac{1}{2}\phi(2+s/r)^3$")
    a2.plot(fine, 0.5 * fine * ((2 + skin / R) ** 3 - 8), "k--",
            label=r"shell $\frac{1}{2}\phi[(2+s/r)^3-2^3]$ (dilute)")
    a2.set_xlabel("volume fraction φ [-]")
    a2.set_ylabel("Verlet pairs per particle [-]")
    a2.set_title("skin s = 0.3 r, slab H = 0.5 mm")
    a2.legend()
    save(fig, out, "neighbour_search.png")
    res["neighbours"] = dict(n=ns, build_ns_per_particle=tper, phi=phis, pairs_per_particle=npp)
    print_table("Neighbour search", ["N", "build ns/particle"], list(zip(ns, tper)))

    # 3. Young's modulus and time step ---------------------------------------------------------------
    U = 0.05
    length = 3e-3 if quick else 4e-3
    phi_e = 0.45
    t_end = 0.004 if quick else 0.02
    es = [3e8, 3e7, 3e6] if quick else [3e9, 3e8, 3e7, 3e6]
    rows = []
    erec = []
    for youngs in es:
        sim = sheared_slab(youngs, phi_e, length, U, seed=3)
        nsteps = int(t_end / sim.dt)
        rec = Recorder(["wall_force", "max_overlap_ratio", "n_contacts", "n_wall_contacts"])
        t0 = time.perf_counter()
        sim.run(nsteps, observers=[(max(1, nsteps // 200), rec)], progress=False)
        wall = time.perf_counter() - t0
        late = rec.series("time") > 0.25 * t_end
        tau = -rec.series("wall_force")[late, 1, 0].mean() / length**2
        ovm = float(rec.series("max_overlap_ratio").max())
        cont = float((2 * rec.series("n_contacts") + rec.series("n_wall_contacts"))[late].mean() / sim.state.n)
        rows.append([youngs, sim.dt, nsteps, tau, ovm, cont, wall])
        erec.append(dict(E=youngs, dt=sim.dt, steps=nsteps, wall_shear_stress=tau, max_overlap_ratio=ovm,
                         contacts_per_particle=cont, seconds=wall))
    res["youngs_modulus"] = erec
    print_table(f"Sheared slab φ = {phi_e}, U = {U} m/s, L = {length * 1e3:g} mm, t = {t_end} s",
                ["E [Pa]", "dt [s]", "steps", "tau_wall [Pa]", "max overlap/d", "contacts/p", "time [s]"], rows)
    fig, (a1, a2, a3) = figure(1, 3, figsize=(12, 3.6))
    ev = np.array([r[0] for r in rows])
    a1.semilogx(ev, [r[3] for r in rows], "o-")
    a1.set_ylim(0, max(r[3] for r in rows) * 1.4)
    a1.set_xlabel("Young's modulus E [Pa]")
    a1.set_ylabel("top-wall shear stress [Pa]")
    a2.loglog(ev, [r[4] for r in rows], "o-", label="DEM")
    a2.loglog(ev, rows[0][4] * (ev / ev[0]) ** -0.4, "k--", label=r"$\propto E^{-2/5}$")
    a2.set_xlabel("Young's modulus E [Pa]")
    a2.set_ylabel("largest overlap / diameter [-]")
    a2.legend()
    a3.loglog(ev, [r[2] for r in rows], "o-")
    a3.set_xlabel("Young's modulus E [Pa]")
    a3.set_ylabel(f"steps for t = {t_end} s [-]")
    fig.subplots_adjust(wspace=0.45)
    fig.suptitle("Reducing E: same stress, larger (still small) overlaps, far fewer steps (dt = 0.2 T_R)")
    save(fig, out, "youngs_modulus.png")

    # 4. dry sheared slab: particle stress vs wall traction -----------------------------------------
    youngs = 3e6 if quick else 3e7
    phi = 0.45
    length = 3e-3
    sim = sheared_slab(youngs, phi, length, U, seed=4)
    t_end2 = 0.01 if quick else 0.05
    nsteps = int(t_end2 / sim.dt)
    rec = Recorder(["stress", "wall_force", "kinetic_energy"])
    moment = []      # G = sum_i m_i v_x,i z_i [kg m^2/s]: its rate closes the momentum balance exactly
    grab = lambda s: moment.append(float((s.state.mass * s.state.vel[:, 0] * s.state.pos[:, 2]).sum()))
    every = max(1, nsteps // 1000)
    sim.run(nsteps, observers=[(every, rec), (every, grab)], progress=False)
    t = rec.series("time")
    moment = np.array(moment)
    sxz = rec.series("stress")[:, 0, 2]
    top = rec.series("wall_force")[:, 1, 0] / length**2
    bot = rec.series("wall_force")[:, 0, 0] / length**2
    late = t > 0.3 * t_end2
    m_sxz, m_top, m_bot = sxz[late].mean(), -top[late].mean(), bot[late].mean()
    # <sigma_xz> + (1/V) dG/dt = top traction exactly (time averages); dG/dt from the end points
    tl = t[late]
    vol = length**2 * H
    dgdt = (moment[late][-1] - moment[late][0]) / (tl[-1] - tl[0])
    m_corr = m_sxz + dgdt / vol
    fig, ax = figure(figsize=(7, 4))
    ax.plot(t * 1e3, sxz, lw=0.6, label=r"particle stress $\sigma_{xz}$ (contact + kinetic)")
    ax.plot(t * 1e3, -top, lw=0.6, label=r"traction on top plate $-F_x/A$")
    ax.plot(t * 1e3, bot, lw=0.6, label=r"traction on bottom plate $F_x/A$")
    ax.axvline(0.3 * t_end2 * 1e3, color="k", lw=0.5, ls=":")
    hi_lim = np.percentile(np.abs(np.concatenate([sxz[late], top[late], bot[late]])), 99.5)
    ax.set_ylim(-0.6 * hi_lim, 1.6 * hi_lim)     # the start-up transient is off scale
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("shear stress [Pa]")
    ax.set_title(f"Dry slab φ = {phi}, U = {U} m/s, E = {youngs:.0e} Pa; averages after the dotted line:\n"
                 f"σ_xz = {m_sxz:.3g} Pa (+ dG/dt/V: {m_corr:.3g} Pa), top {m_top:.3g} Pa, bottom {m_bot:.3g} Pa",
                 fontsize=9)
    ax.legend(fontsize=8)
    save(fig, out, "slab_stress.png")
    res["slab_stress"] = dict(E=youngs, phi=phi, t_end=t_end2, mean_sigma_xz=m_sxz, mean_top_traction=m_top,
                              mean_bottom_traction=m_bot, rel_diff_sigma_top=abs(m_sxz - m_top) / abs(m_top),
                              sigma_xz_plus_moment_rate=m_corr,
                              rel_diff_balance=abs(m_corr - m_top) / abs(m_top),
                              mean_kinetic_energy=float(rec.series("kinetic_energy")[late].mean()),
                              stress_tensor_mean=rec.series("stress")[late].mean(0))
    print_table("Dry sheared slab: shear stress averages",
                ["sigma_xz [Pa]", "sigma_xz + dG/dt/V [Pa]", "top plate [Pa]", "bottom plate [Pa]"],
                [[m_sxz, m_corr, m_top, m_bot]])
    path = write_results(out, res)
    print(f"\nwrote {path}, 4 figures and packing_phi010.vtk to {out}")
    return res


run = main   # the name every lesson module offers (primer reproduce, the site build)


if __name__ == "__main__":
    main()
