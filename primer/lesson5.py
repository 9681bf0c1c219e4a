"""Lesson 5 — contact mechanics: two-sphere and sphere–wall impacts with the DEM kernels.

Run: ``python -m primer.lesson5 [--out DIR] [--quick]``. Figures: ``overlap_history.png`` (overlap vs time
of head-on impacts for e = 1, 0.9, 0.5, 0.1, scaled by the elastic Hertz maximum overlap and contact time),
``hertz_scaling.png`` (contact time and maximum overlap vs impact speed, e = 1, against Hertz theory),
``restitution.png`` (error of the recovered restitution vs e at dt = t_c/50 over every phase of the
contact's start and end within a step, damping sampled at the step points as LAMMPS/LIGGGHTS do or averaged
over the step as primer does; and vs the time step at e = 0.1), ``oblique.png`` (rebound tangential velocity
and spin of oblique sphere–wall impacts vs the rigid-body Coulomb model, μ = 0.1 and 0.3),
``stick_slip.png`` (rebound spin against the impact angle with the rigid-body limit of Maw, Barber &
Fawcett (1976), and the error at dt = t_c/50 of primer's tangential history update and of the previous,
LAMMPS/LIGGGHTS-like one).
"""

from __future__ import annotations

import math
import sys
import warnings

import numpy as np

from ._lesson import figure, lesson_main, print_table, save, status
from .analytic import rigid_coulomb_rebound as rigid_coulomb
from .convergence import observed_order
from .dem import Material, TimeStepWarning, impact, restitution_error

TITLE = "Contact mechanics"
R = 100e-6            # sphere radius [m]
SPEED = 0.1           # impact speed of the restitution and oblique impacts [m/s]
HISTORY_RESTITUTIONS = (1.0, 0.9, 0.5, 0.1)
RESTITUTION_TARGET = 5e-3    # the target: |error of e| at dt <= t_c/50, every e
PARAMETERS = {
    "quick": dict(hertz_speeds=4, restitutions=[0.1, 0.3, 0.5, 0.7, 0.9, 0.99],
                  steps_per_contact=[25, 50, 100, 200, 400], oblique_angles=[10, 30, 50, 65, 75, 85.0],
                  stick_slip_angles=[5, 10, 20, 30, 45, 60, 80.0], stick_slip_reference=1600,
                  stick_slip_restitutions=[0.9]),
    "full": dict(hertz_speeds=7, restitutions=np.linspace(0.1, 0.99, 12).tolist(),
                 steps_per_contact=[25, 35, 50, 70, 100, 140, 200, 280, 400],
                 oblique_angles=[5, 10, 20, 30, 40, 50, 60, 65, 70, 75, 80, 85.0],
                 stick_slip_angles=np.arange(5, 90, 5.0).tolist(), stick_slip_reference=3200,
                 stick_slip_restitutions=[0.9, 0.5]),
}
SUMMARY = "summary"
PHASES = [(50 + f, o) for f in (0.0, 0.5, 1.0, 1.5) for o in (0.0, 0.5)]
"""Every position of the contact's start and end within a step: dt = t_c/k, k = 50 … 51.5 (the end moves
through a whole step) and the start at 0 or ½ of a step."""
MODES = {"damping sampled at t (LAMMPS/LIGGGHTS)": dict(damping_quadrature="point"),
         "damping averaged over the step (primer)": dict(damping_quadrature="window")}
POINT, WINDOW = MODES


def beads(e=0.9, mu=0.3):
    return Material(youngs_modulus=3e9, poisson_ratio=0.33, restitution=e, friction=mu, density=1000.0)


def _error(e, per, onset=0.5, **kw):
    with warnings.catch_warnings():
        # t_c/25 is above the recommended 0.2 T_R on purpose: the convergence study starts there
        warnings.simplefilter("ignore", TimeStepWarning)
        return restitution_error(beads(e), R, SPEED, per, onset_phase=onset, **kw)


def _histories(fd):
    """Head-on sphere–sphere impacts at 0.1 m/s for e = 1 … 0.1: overlap histories and their measures."""
    rows = []
    for e in HISTORY_RESTITUTIONS:
        r = impact(beads(e), R, SPEED, target="sphere")
        t = np.arange(len(r.overlap_history)) * r.dt - r.contact_start
        fd[f"history_t_{e:g}"] = t / r.hertz_contact_time
        fd[f"history_overlap_{e:g}"] = r.overlap_history / r.hertz_max_overlap
        rows.append(dict(e=e, restitution=r.restitution, contact_time_over_hertz=r.contact_time / r.hertz_contact_time,
                         max_overlap_over_hertz=r.max_overlap / r.hertz_max_overlap))
    return rows


def _hertz(params):
    """Elastic (e = 1) sphere–wall impacts from 1 mm/s to 1 m/s at dt = t_c/100 against Hertz theory."""
    speeds = np.logspace(-3, 0, params["hertz_speeds"])
    tc, dm, tch, dmh, en, dts = [], [], [], [], [], []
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
        dts.append(r.dt)
    tc, dm, tch, dmh = map(np.array, (tc, dm, tch, dmh))
    return dict(speeds=speeds, contact_time=tc, max_overlap=dm, hertz_contact_time=tch, hertz_max_overlap=dmh,
                max_rel_error_contact_time=float(np.abs(tc / tch - 1).max()),
                max_rel_error_max_overlap=float(np.abs(dm / dmh - 1).max()), max_energy_error=float(max(en)),
                max_overlap_nm_range=[float(dm.min() * 1e9), float(dm.max() * 1e9)],
                contact_time_us_range=[float(tc.min() * 1e6), float(tc.max() * 1e6)],
                slowest_dt_over_rayleigh=dts[0] / beads(1.0).rayleigh_time(R))


def _restitution(params):
    """The recovered e at dt = t_c/50 … t_c/51.5 over every phase, by damping quadrature, and its
    convergence in the time step at e = 0.1; the damped Hertz law's own e (continuous time)."""
    from verification.dem.impacts import continuous_restitution
    es = np.array(params["restitutions"], float)
    spread = {label: np.array([[_error(e, k, o, **kw) for k, o in PHASES] for e in es]) for label, kw in MODES.items()}
    half_step = np.array([_error(e, 50, damping_quadrature="point", velocity_estimate="half_step") for e in es])
    pers = np.array(params["steps_per_contact"])
    conv = {label: np.array([[abs(_error(0.1, k, o, **kw)) for o in (0.0, 0.25, 0.5, 0.75)] for k in pers])
            for label, kw in MODES.items()}
    window, point = spread[WINDOW], spread[POINT]
    wmax = conv[WINDOW].max(1)
    order = observed_order(1.0 / pers[pers >= 50], wmax[pers >= 50])      # h = dt ~ 1/k
    worst = lambda err: float(es[np.abs(err).reshape(len(es), -1).max(1).argmax()])
    mid = int(np.abs(es - 0.5).argmin())
    continuous = [abs(continuous_restitution(e) / e - 1) for e in es]
    return dict(
        e=es, phases=PHASES, window_min=window.min(1), window_max=window.max(1), point_min=point.min(1),
        point_max=point.max(1), half_step=half_step, conv_dt_over=pers, conv_window_max=wmax,
        conv_window_min=conv[WINDOW].min(1), conv_point_max=conv[POINT].max(1), conv_point_min=conv[POINT].min(1),
        max_error_tc50=float(np.abs(window).max()), max_error_tc50_point=float(np.abs(point).max()),
        max_error_half_step_tc50=float(np.abs(half_step).max()), observed_order=order,
        worst_e_window=worst(window), worst_e_point=worst(point), worst_e_half_step=worst(half_step),
        e_mid=float(es[mid]), max_error_tc50_point_mid=float(np.abs(point[mid]).max()),
        max_error_tc50_high_e=float(np.abs(window[es >= 0.9]).max()),
        target=RESTITUTION_TARGET, margin=1 - float(np.abs(window).max()) / RESTITUTION_TARGET,
        continuous_max_error=float(max(continuous)))


def _oblique(params):
    """Oblique sphere–wall impacts at 0.1 m/s, dt = t_c(v_n)/200: rebound ratios against rigid-body
    Coulomb for μ = 0.1, 0.3 at e = 0.9; the gross-sliding deviation at e = 0.99 and 0.5 too."""
    angles = np.array(params["oblique_angles"], float)
    tt = np.tan(np.radians(angles))
    res = {}

    def ratios(e, mu):
        vt, rw = [], []
        for ang in angles:
            m = beads(e, mu)
            dt = m.hertz_contact_time(R, SPEED * math.cos(math.radians(ang)), "wall") / 200
            r = impact(m, R, SPEED, angle_deg=ang, target="wall", dt=dt)
            vt.append(r.tangential_velocity / r.tangential_velocity_in)
            rw.append(r.spin * R / r.tangential_velocity_in)
        return np.array(vt), np.array(rw)

    def sliding_deviation(e, mu, vt):
        pv, _ = rigid_coulomb(tt, mu, e)
        slide = tt > 3.5 * mu * (1 + e)
        return float(np.abs(vt[slide] - pv[slide]).max()) if slide.any() else None

    e = 0.9
    for mu in (0.1, 0.3):
        vt, rw = ratios(e, mu)
        res[f"mu={mu}"] = dict(angles_deg=angles, vt_ratio=vt, r_omega_ratio=rw,
                               max_dev_sliding=sliding_deviation(e, mu, vt))
    devs = [v["max_dev_sliding"] for v in res.values() if v["max_dev_sliding"] is not None]
    res["max_dev_sliding"] = max(devs) if devs else None
    # the same impacts at e = 0.99 (nearly elastic) and e = 0.5 (strongly damped), in gross sliding only
    for e_other in (0.99, 0.5):
        d = [sliding_deviation(e_other, mu, ratios(e_other, mu)[0]) for mu in (0.1, 0.3)]
        d = [x for x in d if x is not None]
        res[f"max_dev_sliding_e={e_other}"] = max(d) if d else None
    return res


STICK_SLIP_MODELS = {"history": "midpoint", "history_endpoint": "endpoint", "history_force": "force"}
"""The tangential sub-models of the stick–slip study and their keys in ``results.json``."""


def _stick_slip(params):
    """Rebound spin against the angle (μ = 0.3) at dt = t_c/50 against a reference step, for the three
    tangential sub-models: primer's default displacement history with the midpoint update
    (``history``), the previous endpoint update (``history_endpoint``) and the incremental force
    history (``history_force``)."""
    from verification.dem.stick_slip import convergence
    angles = np.array(params["stick_slip_angles"], float)
    ref_per = params["stick_slip_reference"]
    res = {}
    for e in params["stick_slip_restitutions"]:
        runs = {name: convergence(e, angles, (50,), ref_per, tangential=name) for name in STICK_SLIP_MODELS}
        new = runs["history"]
        res[f"e={e}"] = dict(angles_deg=angles, reference_dt_over=ref_per, r_omega_ratio_ref=new["spin_ref"],
                             r_omega_ratio_tc50=new["spin"][:, 0],
                             r_omega_ratio_ref_force=runs["history_force"]["spin_ref"],
                             **{f"err_tc50_{key}": runs[name]["spin_err"][:, 0] for name, key in STICK_SLIP_MODELS.items()},
                             **{f"max_err_{key}": float(np.abs(runs[name]["spin_err"][:, 0]).max())
                                for name, key in STICK_SLIP_MODELS.items()})
    return res


def _rolling():
    """A sphere put down sliding at v0 on a plate under gravity: its speed once rolling against 5/7 v0."""
    from verification.dem.impacts import sliding_to_rolling
    v0 = 0.01
    ts, vs, ws, t_roll = sliding_to_rolling(v0)
    late = ts > 1.3 * t_roll
    return dict(v0=v0, rolling_time=t_roll, rel_error=float(abs(vs[late].mean() / (5 / 7 * v0) - 1)),
                max_slip_over_v0=float(np.abs(vs[late] - ws[late]).max() / v0))


def compute(params: dict, seed: int = 0) -> dict:
    """Head-on impacts, Hertz scaling, restitution by damping quadrature, oblique impacts, stick–slip,
    sliding to rolling. Deterministic: ``seed`` is not used."""
    fd = {}
    histories = _histories(fd)
    hertz = _hertz(params)
    rest = _restitution(params)
    oblique = _oblique(params)
    stick = _stick_slip(params)
    rolling = _rolling()
    summary = [
        dict(figure="Eq 24", quantity="elastic impact vs Hertz: contact time, max overlap (worst)", paper="(theory)",
             primer=f"{max(hertz['max_rel_error_contact_time'], hertz['max_rel_error_max_overlap']):.1e}",
             mesh="(DEM, dt = t_c/100)", time="one contact",
             status=status(max(hertz["max_rel_error_contact_time"], hertz["max_rel_error_max_overlap"]) < 5e-3)),
        dict(figure="Eq 24", quantity="restitution at dt = t_c/50, every e and phase (worst)", paper="(input e)",
             primer=f"{100 * rest['max_error_tc50']:.2f} %", mesh="(DEM, dt = t_c/50)", time="one contact",
             status=status(rest["max_error_tc50"] < RESTITUTION_TARGET)),
        dict(figure="Eqs 18–23", quantity="oblique impact in gross sliding vs rigid-body Coulomb, e = 0.9",
             paper="(theory)", primer=f"{oblique['max_dev_sliding']:.1e}", mesh="(DEM, dt = t_c/200)",
             time="one contact", status=status(oblique["max_dev_sliding"] < 2e-3))]
    return {"overlap_history": histories, "hertz": hertz, "restitution": rest, "oblique": oblique,
            "stick_slip": stick, "rolling": rolling, "summary": summary, "figure_data": fd}


def plot(results: dict, out) -> None:
    fd = results["figure_data"]
    fig, ax = figure(figsize=(6, 4))
    for e in HISTORY_RESTITUTIONS:
        ax.plot(fd[f"history_t_{e:g}"], fd[f"history_overlap_{e:g}"], label=f"e = {e}")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel(r"time / elastic Hertz contact time $t_c$ [-]")
    ax.set_ylabel(r"overlap / elastic Hertz $\delta_{max}$ [-]")
    ax.set_title("Head-on sphere–sphere impact, v = 0.1 m/s, r = 100 µm, E = 3 GPa")
    ax.legend()
    save(fig, out, "overlap_history.png")

    h = results["hertz"]
    speeds, tc, dm, tch, dmh = (np.asarray(h[k]) for k in ("speeds", "contact_time", "max_overlap",
                                                          "hertz_contact_time", "hertz_max_overlap"))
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

    rs = results["restitution"]
    es, pers = np.asarray(rs["e"]), np.asarray(rs["conv_dt_over"])
    fig, (a1, a2) = figure(1, 2, figsize=(11, 4.2))
    for label, key, col, dx in ((POINT, "point", "C3", -0.008), (WINDOW, "window", "C0", 0.008)):
        lo, hi = np.asarray(rs[f"{key}_min"]) * 100, np.asarray(rs[f"{key}_max"]) * 100
        a1.errorbar(es + dx, (lo + hi) / 2, yerr=(hi - lo) / 2, fmt="o", ms=3, color=col, ecolor=col,
                    elinewidth=5, alpha=0.75, capsize=3, label=label)
    a1.plot(es, np.asarray(rs["half_step"]) * 100, "k^--", ms=5, lw=1, label="sampled, half-step velocity (LIGGGHTS)")
    a1.axhspan(-0.5, 0.5, color="g", alpha=0.1, label="target ±0.5 %")
    a1.axhline(0, color="k", lw=0.5)
    a1.set_ylim(-5.0, 3.0)
    a1.set_xlabel("input restitution e [-]")
    a1.set_ylabel("error of recovered restitution [%]")
    a1.set_title("dt = t_c/50 … t_c/51.5 (bars: every phase), v = 0.1 m/s", fontsize=10)
    a1.legend(fontsize=7.5, loc="lower right")
    for label, key, col in ((POINT, "point", "C3"), (WINDOW, "window", "C0")):
        lo, hi = np.asarray(rs[f"conv_{key}_min"]), np.asarray(rs[f"conv_{key}_max"])
        a2.fill_between(pers, lo * 100, hi * 100, color=col, alpha=0.3)
        a2.loglog(pers, hi * 100, "o-", color=col, label=label)
    ref = rs["conv_window_max"][1] * 100
    a2.loglog(pers, ref * (50 / pers) ** 2, "k:", lw=1, label="slope -2")
    a2.loglog(pers, 3 * ref * (50 / pers) ** 1.25, "k--", lw=1, label="slope -5/4")
    a2.axhline(0.5, color="g", lw=1)
    a2.set_xticks(pers[::2] if len(pers) > 5 else pers)
    a2.xaxis.set_major_formatter("{x:.0f}")
    a2.xaxis.set_minor_formatter("")
    a2.set_xlabel("t_c / dt [-]")
    a2.set_ylabel("|error| at e = 0.1 [%] (band: onset phase)")
    a2.set_title("Convergence in the time step, e = 0.1")
    a2.legend(fontsize=7.5)
    save(fig, out, "restitution.png")

    fig, (a1, a2) = figure(1, 2, figsize=(10, 3.8))
    e = 0.9
    grid = np.tan(np.radians(np.linspace(1, 86, 300)))
    for mu, col in ((0.1, "C0"), (0.3, "C1")):
        ob = results["oblique"][f"mu={mu}"]
        tt = np.tan(np.radians(np.asarray(ob["angles_deg"])))
        tv, trw = rigid_coulomb(grid, mu, e)
        a1.plot(grid, tv, "-", color=col, lw=1, label=f"rigid-body Coulomb, μ = {mu}")
        a1.plot(tt, ob["vt_ratio"], "o", color=col, label=f"DEM, μ = {mu}")
        a2.plot(grid, trw, "-", color=col, lw=1)
        a2.plot(tt, ob["r_omega_ratio"], "o", color=col)
    for a in (a1, a2):
        a.set_xscale("log")
        a.set_xlabel(r"$\tan\theta = v_{t,in}/v_{n,in}$ [-]")
    a1.set_ylabel(r"$v_{t,out}/v_{t,in}$ [-]")
    a2.set_ylabel(r"$r\,\omega_{out}/v_{t,in}$ [-]")
    a1.legend(fontsize=8)
    fig.suptitle("Oblique sphere–wall impacts, e = 0.9, v = 0.1 m/s (rolling at 5/7 below the sliding limit)")
    save(fig, out, "oblique.png")

    fig, (a1, a2) = figure(1, 2, figsize=(11, 4.2))
    grid = np.linspace(1, 89, 400)
    ref_per = None
    for (key, st), col in zip(results["stick_slip"].items(), ("C0", "C3")):
        e = float(key.split("=")[1])
        angles, ref_per = np.asarray(st["angles_deg"]), st["reference_dt_over"]
        _, trw = rigid_coulomb(np.tan(np.radians(grid)), 0.3, e)
        a1.plot(grid, trw, "-", color=col, lw=1, label=f"rigid body (MBF limit), e = {e}")
        a1.plot(angles, st["r_omega_ratio_ref"], "o", color=col, mfc="none", label=f"DEM, dt = t_c/{ref_per}, e = {e}")
        a1.plot(angles, st["r_omega_ratio_tc50"], "x", color=col, label=f"DEM, dt = t_c/50, e = {e}")
        a1.plot(angles, st["r_omega_ratio_ref_force"], "s", color=col, ms=3, label=f"force history, t_c/{ref_per}, e = {e}")
        a2.semilogy(angles, np.abs(st["err_tc50_midpoint"]) * 100, "o-", color=col, label=f"midpoint (default), e = {e}")
        a2.semilogy(angles, np.abs(st["err_tc50_endpoint"]) * 100, "^--", color=col, mfc="none",
                    label=f"endpoint (previous), e = {e}")
        a2.semilogy(angles, np.abs(st["err_tc50_force"]) * 100, "s:", color=col, ms=4,
                    label=f"force history, e = {e}")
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


def report(results: dict) -> None:
    print_table("Head-on impacts at 0.1 m/s (sphere on sphere)", ["e", "e measured", "t/t_c", "delta/delta_max"],
                [[r["e"], r["restitution"], r["contact_time_over_hertz"], r["max_overlap_over_hertz"]]
                 for r in results["overlap_history"]])
    h = results["hertz"]
    print_table("Elastic impacts vs Hertz theory", ["quantity", "max relative error"],
                [["contact time", h["max_rel_error_contact_time"]], ["max overlap", h["max_rel_error_max_overlap"]],
                 ["energy (e = 1)", h["max_energy_error"]]])
    rs = results["restitution"]
    print_table("Restitution recovered at t_c/50 ... t_c/51.5 (max relative error over e and phase)",
                ["damping", "max error"],
                [["averaged over the step (default)", rs["max_error_tc50"]],
                 ["sampled at t", rs["max_error_tc50_point"]],
                 ["sampled, half-step velocity", rs["max_error_half_step_tc50"]],
                 ["observed order (averaged)", rs["observed_order"]],
                 ["damped Hertz law in continuous time", rs["continuous_max_error"]]])
    ob = results["oblique"]
    print_table("Oblique impacts: max |DEM - rigid-body| of v_t,out/v_t,in in gross sliding",
                ["case", "max deviation"],
                [[k, v["max_dev_sliding"]] for k, v in ob.items() if k.startswith("mu=")]
                + [[f"{k.removeprefix('max_dev_sliding_')}, μ = 0.1 and 0.3", v] for k, v in ob.items()
                   if k.startswith("max_dev_sliding_")])
    print_table("Stick-slip: |spin error| at t_c/50 (max over angles)", ["e", "midpoint", "endpoint", "force history"],
                [[k, v["max_err_midpoint"], v["max_err_endpoint"], v["max_err_force"]]
                 for k, v in results["stick_slip"].items()])
    ro = results["rolling"]
    print_table("Sliding to rolling on a plate", ["quantity", "value"],
                [["v rolling / (5/7 v0) - 1", ro["rel_error"]], ["max |v - r ω| / v0", ro["max_slip_over_v0"]]])


def run(argv=None) -> dict:
    return lesson_main(sys.modules[__name__], argv)


main = run   # the older name


if __name__ == "__main__":
    run()
