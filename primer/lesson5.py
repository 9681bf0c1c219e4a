"""Lesson 5 — contact mechanics: two-sphere and sphere–wall impacts with the DEM kernels.

``python -m primer.lesson5 [--out DIR] [--quick]`` writes to DIR (default ``primer-output/lesson5``):

* ``overlap_history.png`` — overlap vs time of head-on impacts for e = 1, 0.9, 0.5, 0.1, scaled by the
  elastic Hertz maximum overlap and contact time;
* ``hertz_scaling.png`` — contact time and maximum overlap vs impact speed (e = 1) against Hertz theory;
* ``restitution.png`` — error of the recovered restitution: vs input e at dt = T_c/50 over every phase of
  the contact's start and end within a step, damping sampled at the step points (LAMMPS/LIGGGHTS) or
  averaged over the step (primer's default); and vs the time step at e = 0.1 (first vs second order);
* ``oblique.png`` — rebound tangential velocity and spin of oblique sphere–wall impacts vs the
  rigid-body Coulomb model, for mu = 0.1 and 0.3;
* ``stick_slip.png`` — the stick–slip transition: rebound spin against the impact angle (mu = 0.3,
  e = 0.9; and 0.5 in the full run) with the rigid-body limit of Maw, Barber & Fawcett (1976), and the
  error at dt = t_c/50 of the history update consistent with velocity Verlet (primer) and of the
  previous, LAMMPS/LIGGGHTS-like one;
* ``results.json`` — every number quoted in the lesson page.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from primer._lesson import figure, parse_args, print_table, save, write_results
from primer.convergence import observed_order
from primer.dem import Material, TimeStepWarning, impact, restitution_error

R = 100e-6


def beads(e=0.9, mu=0.3):
    return Material(youngs_modulus=3e9, poisson_ratio=0.33, restitution=e, friction=mu, density=1000.0)


def rigid_coulomb(tan_theta, mu, e):
    """Rigid-body sphere–wall impact (Coulomb friction, no tangential compliance): rebound tangential
    velocity and r omega, both divided by the incoming tangential velocity."""
    tan_theta = np.asarray(tan_theta, float)
    sliding = tan_theta > 3.5 * mu * (1 + e)
    vt = np.where(sliding, 1 - mu * (1 + e) / tan_theta, 5.0 / 7.0)
    rw = np.where(sliding, 2.5 * mu * (1 + e) / tan_theta, 5.0 / 7.0)
    return vt, rw


def main(argv=None):
    args = parse_args(5, "Contact mechanics: impacts with the DEM kernels", argv)
    out = args.out
    quick = args.quick
    res = {}

    # 1. overlap histories -------------------------------------------------------------------
    fig, ax = figure(figsize=(6, 4))
    v = 0.1
    rows = []
    for e in (1.0, 0.9, 0.5, 0.1):
        r = impact(beads(e), R, v, target="sphere")
        t = np.arange(len(r.overlap_history)) * r.dt - r.contact_start
        ax.plot(t / r.hertz_contact_time, r.overlap_history / r.hertz_max_overlap, label=f"e = {e}")
        rows.append([e, r.restitution, r.contact_time / r.hertz_contact_time, r.max_overlap / r.hertz_max_overlap])
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel(r"time / elastic Hertz contact time $t_c$ [-]")
    ax.set_ylabel(r"overlap / elastic Hertz $\delta_{max}$ [-]")
    ax.set_title("Head-on sphere–sphere impact, v = 0.1 m/s, r = 100 µm, E = 3 GPa")
    ax.legend()
    save(fig, out, "overlap_history.png")
    res["overlap_history"] = [dict(e=a, restitution=b, contact_time_over_hertz=c, max_overlap_over_hertz=d)
                              for a, b, c, d in rows]
    print_table("Head-on impacts at 0.1 m/s (sphere on sphere)", ["e", "e measured", "t/t_c", "delta/delta_max"], rows)

    # 2. Hertz scaling ---------------------------------------------------------------------------
    speeds = np.logspace(-3, 0, 4 if quick else 7)
    tc, dm, tch, dmh, en = [], [], [], [], []
    for s in speeds:
        with warnings.catch_warnings():
            # at 1 mm/s, t_c/100 is 0.21 T_R: the Rayleigh limit guards waves through many contacts;
            # one contact resolved in 100 steps is what this check measures (see the lesson page)
            warnings.simplefilter("ignore", TimeStepWarning)
            r = impact(beads(1.0), R, s, target="wall")
        tc.append(r.contact_time)
        dm.append(r.max_overlap)
        tch.append(r.hertz_contact_time)
        dmh.append(r.hertz_max_overlap)
        en.append(abs(r.energy_ratio - 1))
    tc, dm, tch, dmh = map(np.array, (tc, dm, tch, dmh))
    fig, (a1, a2) = figure(1, 2, figsize=(9, 3.6))
    a1.loglog(speeds, tch * 1e6, "k-", label=r"Hertz $2.87(m^{*2}/(R^*Y^{*2}v))^{1/5}$")
    a1.loglog(speeds, tc * 1e6, "o", label="DEM (e = 1)")
    a1.set_xlabel("impact speed v [m/s]")
    a1.set_ylabel(r"contact time [µs]")
    a1.legend()
    a2.loglog(speeds, dmh * 1e9, "k-", label=r"Hertz $(15 m^* v^2/(16 Y^*\sqrt{R^*}))^{2/5}$")
    a2.loglog(speeds, dm * 1e9, "o", label="DEM (e = 1)")
    a2.set_xlabel("impact speed v [m/s]")
    a2.set_ylabel("maximum overlap [nm]")
    a2.legend()
    fig.suptitle("Sphere–wall impact, r = 100 µm, E = 3 GPa, dt = t_c/100")
    save(fig, out, "hertz_scaling.png")
    res["hertz"] = dict(speeds=speeds, max_rel_error_contact_time=float(np.abs(tc / tch - 1).max()),
                        max_rel_error_max_overlap=float(np.abs(dm / dmh - 1).max()),
                        max_energy_error=float(max(en)))
    print_table("Elastic impacts vs Hertz theory", ["quantity", "max relative error"],
                [["contact time", res["hertz"]["max_rel_error_contact_time"]],
                 ["max overlap", res["hertz"]["max_rel_error_max_overlap"]],
                 ["energy (e = 1)", res["hertz"]["max_energy_error"]]])

    # 3. restitution -------------------------------------------------------------------------------
    # every position of the contact's start and end within a step: dt = t_c/k, k = 50 ... 51.5 (the end
    # moves through a whole step) and the start at 0 or 1/2 of a step
    es = np.array([0.1, 0.3, 0.5, 0.7, 0.9, 0.99]) if quick else np.linspace(0.1, 0.99, 12)
    phases = [(50 + f, o) for f in (0.0, 0.5, 1.0, 1.5) for o in (0.0, 0.5)]
    modes = {"damping sampled at t (LAMMPS/LIGGGHTS)": dict(damping_quadrature="point"),
             "damping averaged over the step (primer)": dict(damping_quadrature="window")}

    def error(e, per, onset=0.5, **kw):
        with warnings.catch_warnings():
            # t_c/25 is above the recommended 0.2 T_R on purpose: the convergence study starts there
            warnings.simplefilter("ignore", TimeStepWarning)
            return restitution_error(beads(e), R, 0.1, per, onset_phase=onset, **kw)

    spread = {label: np.array([[error(e, k, o, **kw) for k, o in phases] for e in es]) for label, kw in modes.items()}
    half_step = np.array([error(e, 50, damping_quadrature="point", velocity_estimate="half_step") for e in es])
    pers = np.array([25, 50, 100, 200, 400] if quick else [25, 35, 50, 70, 100, 140, 200, 280, 400])
    conv = {label: np.array([[abs(error(0.1, k, o, **kw)) for o in (0.0, 0.25, 0.5, 0.75)] for k in pers])
            for label, kw in modes.items()}
    fig, (a1, a2) = figure(1, 2, figsize=(11, 4.2))
    for (label, err), col, dx in zip(spread.items(), ("C3", "C0"), (-0.008, 0.008)):
        lo, hi = err.min(1) * 100, err.max(1) * 100
        a1.errorbar(es + dx, (lo + hi) / 2, yerr=(hi - lo) / 2, fmt="o", ms=3, color=col, ecolor=col,
                    elinewidth=5, alpha=0.75, capsize=3, label=label)
    a1.plot(es, half_step * 100, "k^--", ms=5, lw=1, label="sampled, half-step velocity (LIGGGHTS)")
    a1.axhspan(-0.5, 0.5, color="g", alpha=0.1, label="target ±0.5 %")
    a1.axhline(0, color="k", lw=0.5)
    a1.set_ylim(-5.0, 3.0)
    a1.set_xlabel("input restitution e [-]")
    a1.set_ylabel("error of recovered restitution [%]")
    a1.set_title("dt = t_c/50 … t_c/51.5 (bars: every phase), v = 0.1 m/s", fontsize=10)
    a1.legend(fontsize=7.5, loc="lower right")
    for (label, err), col in zip(conv.items(), ("C3", "C0")):
        a2.fill_between(pers, err.min(1) * 100, err.max(1) * 100, color=col, alpha=0.3)
        a2.loglog(pers, err.max(1) * 100, "o-", color=col, label=label)
    ref = conv["damping averaged over the step (primer)"].max(1)[1] * 100
    a2.loglog(pers, ref * (50 / pers) ** 2, "k:", lw=1, label="slope -2")
    a2.loglog(pers, 3 * ref * (50 / pers) ** 1.25, "k--", lw=1, label="slope -5/4")
    a2.axhline(0.5, color="g", lw=1)
    a2.set_xticks(pers[::2] if not quick else pers)
    a2.xaxis.set_major_formatter("{x:.0f}")
    a2.xaxis.set_minor_formatter("")
    a2.set_xlabel("t_c / dt [-]")
    a2.set_ylabel("|error| at e = 0.1 [%] (band: onset phase)")
    a2.set_title("Convergence in the time step, e = 0.1")
    a2.legend(fontsize=7.5)
    save(fig, out, "restitution.png")
    window = spread["damping averaged over the step (primer)"]
    point = spread["damping sampled at t (LAMMPS/LIGGGHTS)"]
    wmax = conv["damping averaged over the step (primer)"].max(1)
    order = observed_order(1.0 / pers[pers >= 50], wmax[pers >= 50])      # h = dt ~ 1/k
    res["restitution"] = dict(
        e=es, phases=phases, window_min=window.min(1), window_max=window.max(1), point_min=point.min(1),
        point_max=point.max(1), half_step=half_step, conv_dt_over=pers, conv_window_max=wmax,
        conv_point_max=conv["damping sampled at t (LAMMPS/LIGGGHTS)"].max(1),
        max_error_tc50=float(np.abs(window).max()), max_error_tc50_point=float(np.abs(point).max()),
        max_error_half_step_tc50=float(np.abs(half_step).max()), observed_order=order)
    print_table("Restitution recovered at t_c/50 ... t_c/51.5 (max relative error over e and phase)",
                ["damping", "max error"],
                [["averaged over the step (default)", res["restitution"]["max_error_tc50"]],
                 ["sampled at t", res["restitution"]["max_error_tc50_point"]],
                 ["sampled, half-step velocity", res["restitution"]["max_error_half_step_tc50"]],
                 ["observed order (averaged)", res["restitution"]["observed_order"]]])

    # 4. oblique impacts ---------------------------------------------------------------------------
    angles = np.array([10, 30, 50, 65, 75, 85.0]) if quick else np.array([5, 10, 20, 30, 40, 50, 60, 65, 70, 75, 80, 85.0])
    fig, (a1, a2) = figure(1, 2, figsize=(10, 3.8))
    res["oblique"] = {}
    e = 0.9
    for mu, col in ((0.1, "C0"), (0.3, "C1")):
        vt, rw = [], []
        for ang in angles:
            m = beads(e, mu)
            dt = m.hertz_contact_time(R, 0.1 * math.cos(math.radians(ang)), "wall") / 200
            r = impact(m, R, 0.1, angle_deg=ang, target="wall", dt=dt)
            vt.append(r.tangential_velocity / r.tangential_velocity_in)
            rw.append(r.spin * R / r.tangential_velocity_in)
        tt = np.tan(np.radians(angles))
        grid = np.tan(np.radians(np.linspace(1, 86, 300)))
        tv, trw = rigid_coulomb(grid, mu, e)
        a1.plot(grid, tv, "-", color=col, lw=1, label=f"rigid-body Coulomb, μ = {mu}")
        a1.plot(tt, vt, "o", color=col, label=f"DEM, μ = {mu}")
        a2.plot(grid, trw, "-", color=col, lw=1)
        a2.plot(tt, rw, "o", color=col)
        pv, prw = rigid_coulomb(tt, mu, e)
        slide = tt > 3.5 * mu * (1 + e)
        res["oblique"][f"mu={mu}"] = dict(angles_deg=angles, vt_ratio=vt, r_omega_ratio=rw,
                                          max_dev_sliding=float(np.abs(np.array(vt)[slide] - pv[slide]).max()) if slide.any() else None)
    for a in (a1, a2):
        a.set_xscale("log")
        a.set_xlabel(r"$\tan\theta = v_{t,in}/v_{n,in}$ [-]")
    a1.set_ylabel(r"$v_{t,out}/v_{t,in}$ [-]")
    a2.set_ylabel(r"$r\,\omega_{out}/v_{t,in}$ [-]")
    a1.legend(fontsize=8)
    fig.suptitle("Oblique sphere–wall impacts, e = 0.9, v = 0.1 m/s (rolling at 5/7 below the sliding limit)")
    save(fig, out, "oblique.png")
    print_table("Oblique impacts: max |DEM - rigid-body| of v_t,out/v_t,in in gross sliding",
                ["mu", "max deviation"], [[k, v["max_dev_sliding"]] for k, v in res["oblique"].items()])
    # 5. stick-slip transition ------------------------------------------------------------------------
    from verification.dem.stick_slip import convergence
    angles = np.array([5, 10, 20, 30, 45, 60, 80.0]) if quick else np.arange(5, 90, 5.0)
    ref_per = 1600 if quick else 3200
    fig, (a1, a2) = figure(1, 2, figsize=(11, 4.2))
    res["stick_slip"] = {}
    grid = np.linspace(1, 89, 400)
    for e, col in ((0.9, "C0"),) if quick else ((0.9, "C0"), (0.5, "C3")):
        new = convergence(e, angles, (50,), ref_per)
        old = convergence(e, angles, (50,), ref_per, tangential_quadrature="endpoint")
        _, trw = rigid_coulomb(np.tan(np.radians(grid)), 0.3, e)
        a1.plot(grid, trw, "-", color=col, lw=1, label=f"rigid body (MBF limit), e = {e}")
        a1.plot(angles, new["spin_ref"], "o", color=col, mfc="none", label=f"DEM, dt = t_c/{ref_per}, e = {e}")
        a1.plot(angles, new["spin"][:, 0], "x", color=col, label=f"DEM, dt = t_c/50, e = {e}")
        a2.semilogy(angles, np.abs(new["spin_err"][:, 0]) * 100, "o-", color=col, label=f"midpoint (primer), e = {e}")
        a2.semilogy(angles, np.abs(old["spin_err"][:, 0]) * 100, "^--", color=col, mfc="none",
                    label=f"endpoint (previous), e = {e}")
        res["stick_slip"][f"e={e}"] = dict(angles_deg=angles, reference_dt_over=ref_per,
                                          r_omega_ratio_ref=new["spin_ref"], r_omega_ratio_tc50=new["spin"][:, 0],
                                          err_tc50_midpoint=new["spin_err"][:, 0],
                                          err_tc50_endpoint=old["spin_err"][:, 0])
    a1.axvline(math.degrees(math.atan(1 / 3)), color="k", lw=0.5, ls=":")
    a1.set_xlabel(r"impact angle $\theta$ from the normal [deg]")
    a1.set_ylabel(r"$r\,\omega_{out}/v_{t,in}$ [-]")
    a1.set_title("Rebound spin, μ = 0.3, v = 0.1 m/s (dotted: 3 tan θ = 1)", fontsize=10)
    a1.legend(fontsize=7)
    a2.axhline(1.0, color="g", lw=1, label="target 1 %")
    a2.set_xlabel(r"impact angle $\theta$ [deg]")
    a2.set_ylabel(f"|spin error| at dt = t_c/50 vs t_c/{ref_per} [%]")
    a2.set_title("Time-step error of the tangential history update", fontsize=10)
    a2.legend(fontsize=7)
    save(fig, out, "stick_slip.png")
    print_table("Stick-slip: |spin error| at t_c/50 (max over angles)", ["e", "midpoint", "endpoint"],
                [[k, float(np.abs(v["err_tc50_midpoint"]).max()), float(np.abs(v["err_tc50_endpoint"]).max())]
                 for k, v in res["stick_slip"].items()])
    path = write_results(out, res)
    print(f"\nwrote {path} and 5 figures to {out}")
    return res


run = main   # the name every lesson module offers (primer reproduce, the site build)


if __name__ == "__main__":
    main()
