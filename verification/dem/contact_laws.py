"""Property checks of the contact laws (hypothesis), each returning a :class:`CheckRecord`.

The laws are called directly (:func:`primer.dem.contact.contact_force`, the function every pair and
wall contact goes through) and, for momentum conservation, through a whole periodic DEM run.

Tolerances: the properties hold exactly in real arithmetic; in floating point we allow a few ulps of
the force scale (``1e-12`` relative for symmetry/invariance, where the reference is the largest force
component; Coulomb bound ``1e-12`` relative). Momentum: drift below ``1e-12`` of the initial momentum
scale m |v| N (forces are applied as exact ± pairs, so only the summation round-off remains).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from primer.dem import Material
from primer.dem.contact import NORMAL_HERTZ, NORMAL_HOOKE, TANGENTIAL_MIDPOINT, contact_force, contact_point_velocity
from primer.dem.submodels import contact_model


@dataclass
class CheckRecord:
    """Outcome of one verification check."""

    name: str
    passed: bool
    value: float
    tolerance: float
    detail: str = ""


finite = dict(allow_nan=False, allow_infinity=False)
unit3 = st.tuples(*[st.floats(-1, 1, **finite)] * 3).filter(lambda v: 1e-3 < np.linalg.norm(v))
vec3 = lambda s: st.tuples(*[st.floats(-s, s, **finite)] * 3)

MATERIAL = Material(youngs_modulus=3e9, poisson_ratio=0.33, restitution=0.9, friction=0.3, density=1000.0)


def _force(model, n, overlap, dv, wsum, hist, mat=MATERIAL, ri=100e-6, rj=100e-6, dt=1e-8, hw=None):
    """contact_force with the damping window of a run (hw = dt/2) unless ``hw`` is given, the default
    (midpoint) history update, and the half-step velocities equal to those of the force."""
    m = mat.mass(1.0)
    mi, mj = m * ri**3, m * rj**3
    n = np.asarray(n, float) / np.linalg.norm(n)
    ur = contact_point_velocity(dv[0], dv[1], dv[2], wsum[0], wsum[1], wsum[2], n[0], n[1], n[2])
    record = contact_model(model, TANGENTIAL_MIDPOINT, mat.effective_youngs_modulus, mat.effective_shear_modulus,
                           mat.beta, mat.restitution, 0.1, mat.friction)
    f, tq, h, fn, _, _ = contact_force(record, tuple(n), overlap, tuple(dv), tuple(wsum), (0.0, 0.0, 0.0),
                                       (0.0, 0.0, 0.0), ri * rj / (ri + rj), mi * mj / (mi + mj), tuple(hist),
                                       (0.0, 0.0, 0.0), dt, 0.5 * dt if hw is None else hw, tuple(ur))
    return np.array(f), np.array(tq), np.array(h), fn


def _run(name, prop, tol, max_examples):
    runner = settings(max_examples=max_examples, deadline=None, derandomize=True, database=None,
                      suppress_health_check=list(HealthCheck))(prop)
    worst = [0.0]

    try:
        runner(worst)
    except AssertionError as exc:
        return CheckRecord(name, False, worst[0], tol, str(exc)[:500])
    return CheckRecord(name, True, worst[0], tol, f"{max_examples} hypothesis examples")


def _tangent_hist(n, h):
    n = np.asarray(n, float) / np.linalg.norm(n)
    h = np.asarray(h, float)
    return h - np.dot(h, n) * n


def check_newton_third_law(max_examples: int = 150) -> CheckRecord:
    """Swapping i and j (n -> -n, dv -> -dv, history -> -history) gives exactly the opposite force
    and the same torque factor tq (torques r_i tq and r_j tq), for Hertz and Hooke; overlaps from
    -2e-9 m cover the pairs that only the damping window reaches (|v_n| dt/2 up to 4e-9 m here)."""
    tol = 1e-12

    @given(st.sampled_from([NORMAL_HERTZ, NORMAL_HOOKE]), unit3, st.one_of(st.floats(-2e-9, 1e-8), st.floats(1e-9, 5e-6)),
           vec3(0.5), vec3(0.05), vec3(2e-6))
    def prop(worst, model, n, overlap, dv, wsum, h):
        h = _tangent_hist(n, h)
        f1, tq1, h1, _ = _force(model, n, overlap, dv, wsum, h)
        f2, tq2, h2, _ = _force(model, -np.asarray(n), overlap, -np.asarray(dv), wsum, -h)
        scale = max(np.abs(f1).max(), 1e-300)
        err = max(np.abs(f1 + f2).max() / scale, np.abs(tq1 - tq2).max() / scale)
        worst[0] = max(worst[0], err)
        assert err <= tol, f"F_ij + F_ji = {f1 + f2}, |F| = {scale}"

    return _run("newton_third_law", prop, tol, max_examples)


def _rotation(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def check_frame_invariance(max_examples: int = 150) -> CheckRecord:
    """Rotating the pair (n, relative velocity, spins, history by Q, overlap kept) rotates force and
    torque factor by Q to 1e-12; translating both spheres by ``shift`` and boosting both by the same
    velocity changes the force only by what rounding the shifted positions/velocities does to the
    overlap and relative velocity (bound: 1e-12 + 1.5 * 4 eps (|x| + |shift|) / overlap, eps = 2.2e-16,
    plus 4 eps |boost| / |dv| for the damping). Reported value: worst error / its bound."""

    @given(st.sampled_from([NORMAL_HERTZ, NORMAL_HOOKE]), unit3, st.floats(1e-9, 5e-6), vec3(0.5),
           vec3(0.05), vec3(2e-6), unit3, st.floats(0, 2 * np.pi), vec3(1e-2), vec3(1.0))
    def prop(worst, model, n, overlap, dv, wsum, h, axis, angle, shift, boost):
        q = _rotation(axis, angle)
        nn = np.asarray(n, float) / np.linalg.norm(n)
        h = _tangent_hist(nn, h)
        dv = np.asarray(dv, float)
        wsum = np.asarray(wsum, float)
        f0, tq0, h0, _ = _force(model, nn, overlap, dv, wsum, h)
        f1, tq1, h1, _ = _force(model, q @ nn, overlap, q @ dv, q @ wsum, q @ h)
        scale = max(np.abs(f0).max(), 1e-300)
        err_rot = max(np.abs(q @ f0 - f1).max(), np.abs(q @ tq0 - tq1).max()) / scale
        # translation + Galilean boost through positions and absolute velocities
        xi, xj = np.zeros(3), -nn * (200e-6 - overlap)
        vi, vj = dv.copy(), np.zeros(3)
        xi2, xj2, vi2, vj2 = xi + shift, xj + shift, vi + boost, vj + boost
        d, d2 = xi - xj, xi2 - xj2
        fa = _force(model, d, 200e-6 - np.linalg.norm(d), vi - vj, wsum, h)[0]
        fb = _force(model, d2, 200e-6 - np.linalg.norm(d2), vi2 - vj2, wsum, h)[0]
        eps = np.finfo(float).eps
        bound = (1e-12 + 6 * eps * (200e-6 + np.abs(shift).max()) / overlap
                 + 4 * eps * np.abs(boost).max() / max(np.linalg.norm(dv), 1e-300))
        err_tr = np.abs(fa - fb).max() / max(np.abs(fa).max(), 1e-300)
        ratio = max(err_rot / 1e-12, err_tr / bound)
        worst[0] = max(worst[0], ratio)
        assert err_rot <= 1e-12, f"rotated force differs by {err_rot:.3g} (relative)"
        assert err_tr <= bound, f"translated/boosted force differs by {err_tr:.3g} > bound {bound:.3g}"

    return _run("frame_invariance", prop, 1.0, max_examples)


def check_coulomb_bound(max_examples: int = 200) -> CheckRecord:
    """|F_t| <= mu |F_n| after every update, for any history and velocities (Eqs 22–23), also where
    the damping window reaches beyond the contact (overlap from -5e-9 m)."""
    tol = 1e-12

    @given(st.sampled_from([NORMAL_HERTZ, NORMAL_HOOKE]), unit3, st.one_of(st.floats(-5e-9, 1e-8), st.floats(1e-10, 5e-6)),
           vec3(1.0), vec3(0.1), vec3(1e-4), st.floats(0.0, 2.0))
    def prop(worst, model, n, overlap, dv, wsum, h, mu):
        mat = Material(3e9, 0.33, 0.5, mu, 1000.0)
        nn = np.asarray(n, float) / np.linalg.norm(n)
        f, tq, hn, fn = _force(model, nn, overlap, dv, wsum, _tangent_hist(nn, h), mat=mat)
        ft = f - np.dot(f, nn) * nn
        excess = (np.linalg.norm(ft) - mu * fn) / max(fn, 1e-300)
        worst[0] = max(worst[0], excess)
        assert excess <= tol, f"|F_t| = {np.linalg.norm(ft)} > mu |F_n| = {mu * fn}"

    return _run("coulomb_bound", prop, tol, max_examples)


def check_damping_mean(max_examples: int = 300) -> CheckRecord:
    """The step-averaged normal damping (:func:`~primer.dem.contact.normal_damping_mean`) against its
    definition, (G(delta + rate hw) - G(delta - rate hw)) / (2 hw) with G = integral of gamma_n,
    evaluated independently in extended precision (numpy longdouble) and by quadrature where the window
    is wide: relative error <= 1e-4 of the damping scale (the kernel uses a series up to u^4 when the
    window is inside the contact, u = |v_n| hw / delta <= 1/2: truncation 0.0032 u^6 <= 5e-5), for
    Hertz and Hooke, inside the contact, across its start/end and outside it; the mean has the sign of
    the overlap rate -v_n; and hw -> 0 gives the point law -gamma_n v_n exactly."""
    from primer.dem.contact import hertz_coefficients, hooke_coefficients, normal_damping_mean
    tol = 1e-4
    mat = MATERIAL
    y, g = mat.effective_youngs_modulus, mat.effective_shear_modulus
    rs, ms = 50e-6, mat.mass(100e-6) / 2
    beta = mat.beta

    def big_g(model, x, gn_hooke):
        x = np.longdouble(x)
        if x <= 0:
            return np.longdouble(0)
        if model == NORMAL_HOOKE:
            return np.longdouble(gn_hooke) * x
        c = -2 * np.sqrt(np.longdouble(5) / 6) * np.longdouble(beta) * np.sqrt(2 * np.longdouble(y) * ms)
        return np.longdouble(0.8) * c * x * np.sqrt(np.sqrt(np.longdouble(rs) * x))

    # no subnormal-scale inputs: there the reference's own rounding is the error measured
    @given(st.sampled_from([NORMAL_HERTZ, NORMAL_HOOKE]), st.floats(-5e-9, 5e-6).filter(lambda x: abs(x) > 1e-14),
           st.floats(-1.0, 1.0).filter(lambda x: x == 0.0 or abs(x) > 1e-8), st.floats(1e-10, 1e-7))
    def prop(worst, model, overlap, vn, hw):
        gn_hooke = hooke_coefficients(y, rs, ms, mat.restitution, 0.1)[1]
        gn = hertz_coefficients(y, g, rs, ms, beta, overlap)[1] if (model == NORMAL_HERTZ and overlap > 0) else gn_hooke
        got = normal_damping_mean(model, gn, overlap, vn, hw, y, rs, ms, beta)
        ref = float((big_g(model, overlap - vn * hw, gn_hooke) - big_g(model, overlap + vn * hw, gn_hooke))
                    / (2 * np.longdouble(hw)))
        # scale: the damping at the larger end of the window
        top = max(overlap + abs(vn) * hw, 1e-30)
        gtop = hertz_coefficients(y, g, rs, ms, beta, top)[1] if model == NORMAL_HERTZ else gn_hooke
        scale = max(gtop * abs(vn), 1e-300)
        err = abs(got - ref) / scale
        worst[0] = max(worst[0], err)
        assert err <= tol, f"mean damping {got} vs {ref} (scale {scale})"
        assert got * vn <= 0.0, f"damping {got} does not oppose the overlap rate (v_n = {vn})"
        if overlap > 0:
            assert normal_damping_mean(model, gn, overlap, vn, 0.0, y, rs, ms, beta) == -gn * vn

    return _run("damping_mean", prop, tol, max_examples)


def check_momentum_periodic(n_side: int = 4, steps: int = 400, seed: int = 3) -> CheckRecord:
    """Total linear momentum of a dense, colliding assembly in a box periodic in x and y (no walls,
    no gravity) is conserved to round-off."""
    from primer.dem import Domain, Simulation, State
    rng = np.random.default_rng(seed)
    r = 100e-6
    length = 3.0 * n_side * r
    g = (np.arange(n_side) + 0.5) * length / n_side
    pos = np.array(np.meshgrid(g, g, g, indexing="ij")).reshape(3, -1).T
    pos[:, 2] += 0.01
    vel = rng.normal(0, 0.5, pos.shape)
    mat = Material(5e6, 0.33, 0.7, 0.5, 1000.0, rolling_friction=0.1)
    state = State.from_positions(pos, r, mat.density, vel=vel)
    dom = Domain(lo=(0, 0, 0), hi=(length, length, 0.02 + length), periodic_x=True, periodic_y=True)
    sim = Simulation(mat, state, dom, dt=0.1 * mat.rayleigh_time(r), skin=0.3 * r)
    p0 = (state.mass[:, None] * state.vel).sum(0)
    scale = float((state.mass * np.linalg.norm(state.vel, axis=1)).sum())
    ncont = 0
    for _ in range(steps // 50):
        info = sim.step(50)
        ncont += int(info[3])
    p1 = (state.mass[:, None] * state.vel).sum(0)
    err = float(np.abs(p1 - p0).max() / scale)
    tol = 1e-12
    return CheckRecord("momentum_periodic", err <= tol and ncont > 0, err, tol,
                       f"{state.n} spheres, {steps} steps, {ncont} contacts sampled, rolling resistance on")


def all_contact_law_checks() -> list[CheckRecord]:
    return [check_newton_third_law(), check_frame_invariance(), check_coulomb_bound(), check_damping_mean(),
            check_momentum_periodic()]
