"""Lubrication laws (primer.dem.lubrication): hypothesis properties, the Jeffrey–Onishi and
Goldman–Cox–Brenner resistance coefficients they are built to reproduce, and the squeeze force against
Brenner's (1961) exact series for two equal spheres and for a sphere and a plane.

Rounding tolerances: the laws are a few dozen flops on numbers of one scale, so two evaluations that are
equal in exact arithmetic agree to ~1e-15 of the largest term; the tests allow 1e-9 of it (ROUND), far
below any physical difference they look for (the smallest is the h_min clip, O(1)).
"""
import math

import mpmath as mp
import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from primer.coupling.lubrication import lubrication_forces
from primer.dem.lubrication import (WALL_LEVER_FRACTION, pair_lever_fraction, pair_lubrication,
                                    pair_pump_resistance, pair_shear_resistance, pair_squeeze_leading,
                                    pair_squeeze_resistance, wall_lubrication, wall_pump_resistance,
                                    wall_shear_resistance, wall_squeeze_resistance)

ETA = 1e-3           # Pa s
A0 = 100e-6          # m, the suite's particle radius
ROUND = 1e-9
PROPS = settings(max_examples=100, deadline=None, derandomize=True, database=None)   # the same examples on every run (CI)

radius = st.floats(0.5 * A0, 2.0 * A0)
_flush = lambda x: 0.0 if abs(x) < 1e-12 else x       # no subnormal speeds (their squares underflow)
speed = st.floats(-1e-2, 1e-2).map(_flush)         # m/s
spin = st.floats(-100.0, 100.0).map(_flush)        # rad/s
vec3 = st.tuples(speed, speed, speed)
spin3 = st.tuples(spin, spin, spin)
unit_raw = st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1))
gap_frac = st.floats(-0.05, 0.2)                   # h / a_mean: overlaps, clipped, active and cut
hmin_frac = st.floats(1e-4, 1e-2)
hmax_frac = st.floats(0.02, 0.6)


def _unit(raw):
    v = np.array(raw, dtype=float)
    norm = np.linalg.norm(v)
    assume(norm > 1e-3)
    return v / norm


def _rotation(q):
    q = np.array(q, dtype=float)
    norm = np.linalg.norm(q)
    assume(norm > 1e-3)
    w, x, y, z = q / norm
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def _pair(raw_n, gap, ai, aj):
    n = _unit(raw_n)
    r = ai + aj + gap * 0.5 * (ai + aj)
    return tuple(r * n)


def _force_scale(ai, aj, h_min, dv, *spins):
    """An upper bound on the law's force for these inputs: A_sq(h_min) (|dv| + Σ (a_i + a_j) |ω|) [N]
    (torques are below it times a_i + a_j). Rounding tolerances are ROUND of it: a zero output (say a
    twist, ω ∥ n, which the law ignores) must then be zero to ROUND of what the speeds could give."""
    s = ai + aj
    return pair_squeeze_resistance(ETA, ai, aj, h_min) * (np.linalg.norm(dv) + s * sum(np.linalg.norm(w) for w in spins)) + 1e-300


# ---------------------------------------------------------------------------------------------------
# pair law: properties
# ---------------------------------------------------------------------------------------------------

@PROPS
@given(unit_raw, gap_frac, radius, radius, vec3, vec3, spin3, spin3, hmin_frac, hmax_frac)
def test_pair_newton_angular_momentum_and_swap(raw_n, gap, ai, aj, vi, vj, wi, wj, hmin, hmax):
    """Swapping i and j (d → −d, dv → −dv, ω_i ↔ ω_j, a_i ↔ a_j) gives the force −F_i on j and the same
    two torques, swapped (Newton's third law and i–j symmetry); the torques balance the couple of the
    pair forces, T_i + T_j + (x_i − x_j) × F_i = 0 (angular momentum about any common point: the law's
    levers add up to r). Tolerance: ROUND of the torque scale (_force_scale × 2(a_i + a_j))."""
    d = _pair(raw_n, gap, ai, aj)
    dv = tuple(np.subtract(vi, vj))
    am = 0.5 * (ai + aj)
    f, ti, tj = pair_lubrication(d, dv, wi, wj, ai, aj, ETA, hmin * am, hmax * am)
    g, sj, si = pair_lubrication(tuple(-np.array(d)), tuple(-np.array(dv)), wj, wi, aj, ai, ETA,
                                 hmin * am, hmax * am)
    sc = _force_scale(ai, aj, hmin * am, dv, wi, wj) * (ai + aj) * 2     # torques and d × F [N m]
    np.testing.assert_allclose(g, -np.array(f), rtol=0, atol=ROUND * sc)
    np.testing.assert_allclose(si, ti, rtol=0, atol=ROUND * sc)
    np.testing.assert_allclose(sj, tj, rtol=0, atol=ROUND * sc)
    total = np.array(ti) + np.array(tj) + np.cross(d, f)
    np.testing.assert_allclose(total, 0.0, rtol=0, atol=ROUND * sc)


@PROPS
@given(unit_raw, gap_frac, radius, radius, vec3, spin3, spin3, st.tuples(*[st.floats(-1, 1)] * 4),
       hmin_frac, hmax_frac)
def test_pair_frame_invariance(raw_n, gap, ai, aj, dv, wi, wj, q, hmin, hmax):
    """Rotating every input vector by a proper rotation Q rotates every output by Q (ω and T are axial,
    so proper rotations only). Tolerance: ROUND of the force scale (_force_scale). A gap at the cut-off
    itself is left out: the law jumps to zero there, and the rotation's round-off decides the side
    (hypothesis found h = h_max = 0.0625 a: 2.2e-10 N one way, 0 the other)."""
    assume(abs(gap - hmax) > 1e-9)
    Q = _rotation(q)
    d = _pair(raw_n, gap, ai, aj)
    am = 0.5 * (ai + aj)
    out = pair_lubrication(d, dv, wi, wj, ai, aj, ETA, hmin * am, hmax * am)
    rot = pair_lubrication(tuple(Q @ d), tuple(Q @ dv), tuple(Q @ wi), tuple(Q @ wj), ai, aj, ETA,
                           hmin * am, hmax * am)
    sc = _force_scale(ai, aj, hmin * am, dv, wi, wj)
    for a, b, unit in zip(out, rot, (1.0, ai + aj, ai + aj)):
        np.testing.assert_allclose(b, Q @ np.array(a), rtol=0, atol=ROUND * sc * unit)


@PROPS
@given(unit_raw, gap_frac, radius, radius, vec3, spin3, spin3, hmin_frac, hmax_frac)
def test_pair_is_dissipative(raw_n, gap, ai, aj, dv, wi, wj, hmin, hmax):
    """The power of the lubrication forces and torques on the pair, F_i·(v_i − v_j) + T_i·ω_i + T_j·ω_j,
    equals −Φ = −(A_sq u_n² + A_sh |u_t|² + A_pu |w_t|²) ≤ 0 for every input: never positive work.
    Tolerance: ROUND of the sum of the power's terms' magnitudes (rounding only); for the comparison with
    −Φ also ROUND of Φ's scale before the projections on n and the tangent plane, (A_sq + A_sh)
    (|v| + r(|ω_i| + |ω_j|))² + A_pu (|ω_i| + |ω_j|)²: a spin almost along n has a tangential part that is
    a difference of nearly equal numbers, rounded relative to the spin, not to its tiny remainder
    (hypothesis found n = (0, 1.9e-30, 1) with ω_j = (0, 0, 1): Φ ~ 1e-74, its rounding ~1e-83 of the
    power's terms but 1e-16 of the spin's)."""
    d = _pair(raw_n, gap, ai, aj)
    am = 0.5 * (ai + aj)
    h_min, h_max = hmin * am, hmax * am
    f, ti, tj = pair_lubrication(d, dv, wi, wj, ai, aj, ETA, h_min, h_max)
    terms = np.array([np.dot(f, dv), np.dot(ti, wi), np.dot(tj, wj)])
    power = terms.sum()
    tol = ROUND * np.abs(terms).sum() + 1e-300
    assert power <= tol
    r = np.linalg.norm(d)
    h = r - ai - aj
    if h >= h_max:
        assert power == 0.0
        return
    hc = max(h, h_min)
    n = np.array(d) / r
    li = r * pair_lever_fraction(ai, aj)
    un = np.dot(dv, n)
    ut = np.array(dv) - un * n - np.cross(li * np.array(wi) + (r - li) * np.array(wj), n)
    wt = np.array(wi) - np.array(wj)
    wt = wt - np.dot(wt, n) * n
    phi = (pair_squeeze_resistance(ETA, ai, aj, hc) * un * un + pair_shear_resistance(ETA, ai, aj, hc) * ut @ ut
           + pair_pump_resistance(ETA, ai, aj, hc) * wt @ wt)
    a_sq, a_sh, a_pu = (pair_squeeze_resistance(ETA, ai, aj, hc), pair_shear_resistance(ETA, ai, aj, hc),
                        pair_pump_resistance(ETA, ai, aj, hc))
    spin = np.linalg.norm(wi) + np.linalg.norm(wj)
    scale = (a_sq + a_sh) * (np.linalg.norm(dv) + r * spin) ** 2 + a_pu * spin**2
    assert power == pytest.approx(-phi, rel=1e-9, abs=tol + ROUND * scale)


@PROPS
@given(unit_raw, gap_frac, radius, radius, st.floats(-5e-3, 5e-3), spin3, vec3, hmin_frac, hmax_frac)
def test_pair_rigid_body_motion_gives_no_force(raw_n, gap, ai, aj, u, omega, vel, hmin, hmax):
    """Objectivity: the pair translating with any velocity and rotating as one rigid body with Ω
    (v_i − v_j = Ω × (x_i − x_j), ω_i = ω_j = Ω) feels no lubrication force or torque — only relative
    motion dissipates. (The J–O levers with ℓ_i + ℓ_j = a_i + a_j would leave a force O(h ln h) here.)
    Tolerance: ROUND of the force the same speeds give as a squeeze."""
    d = _pair(raw_n, gap, ai, aj)
    am = 0.5 * (ai + aj)
    dv = tuple(np.cross(omega, d))
    f, ti, tj = pair_lubrication(d, dv, omega, omega, ai, aj, ETA, hmin * am, hmax * am)
    ref = pair_squeeze_resistance(ETA, ai, aj, hmin * am) * (np.linalg.norm(dv) + am * np.linalg.norm(omega) + 1e-6)
    for out in (f, np.array(ti) / am, np.array(tj) / am):
        np.testing.assert_allclose(out, 0.0, rtol=0, atol=ROUND * ref)


@PROPS
@given(unit_raw, st.floats(0.0, 0.5), radius, radius, vec3, spin3, spin3, hmin_frac, hmax_frac)
def test_pair_zero_at_and_beyond_h_max(raw_n, extra, ai, aj, dv, wi, wj, hmin, hmax):
    """h ≥ h_max: exactly zero force and torques (the cut)."""
    am = 0.5 * (ai + aj)
    d = _pair(raw_n, (hmax + extra) * 1.0000001, ai, aj)   # gap ≥ h_max (gap_frac is in units of a_mean)
    out = pair_lubrication(d, dv, wi, wj, ai, aj, ETA, hmin * am, hmax * am)
    assert all(c == 0.0 for v in out for c in v)


@PROPS
@given(unit_raw, st.floats(-0.05, 1.0), radius, radius, vec3, spin3, spin3, hmin_frac)
def test_pair_clipped_and_continuous_at_h_min(raw_n, below, ai, aj, dv, wi, wj, hmin):
    """For h ≤ h_min the resistances are those at h_min: with no rotation the force is exactly the
    force at h = h_min (the geometry n is the same; only the levers, which rotation needs, scale with
    r). Across h_min the law is continuous: h_min(1 ± 1e-9) differ by O(1e-9) relative (here ≤ 1e-7,
    the resistance's relative slope being ≤ 1 per relative gap change)."""
    am = 0.5 * (ai + aj)
    h_min, h_max = hmin * am, 0.3 * am
    h = -0.05 * am + (h_min + 0.05 * am) * below      # from a 5 % overlap up to h_min
    n = _unit(raw_n)
    zero = (0.0, 0.0, 0.0)
    f_below, _, _ = pair_lubrication(tuple((ai + aj + h) * n), dv, zero, zero, ai, aj, ETA, h_min, h_max)
    f_at, _, _ = pair_lubrication(tuple((ai + aj + h_min) * n), dv, zero, zero, ai, aj, ETA, h_min, h_max)
    np.testing.assert_allclose(f_below, f_at, rtol=0, atol=ROUND * _force_scale(ai, aj, h_min, dv))
    lo = pair_lubrication(tuple((ai + aj + h_min * (1 - 1e-9)) * n), dv, wi, wj, ai, aj, ETA, h_min, h_max)
    hi = pair_lubrication(tuple((ai + aj + h_min * (1 + 1e-9)) * n), dv, wi, wj, ai, aj, ETA, h_min, h_max)
    sc = _force_scale(ai, aj, h_min, dv, wi, wj)
    for a, b, unit in zip(lo, hi, (1.0, ai + aj, ai + aj)):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-7 * sc * unit)


def test_pair_coefficients_are_symmetric_and_nonnegative():
    """A_sq, A_sh, A_pu are symmetric in (a_i, a_j) and ≥ 0 for every gap (ln(1/ξ) clipped at 0 for
    ξ = 2h/(a_i + a_j) ≥ 1); the lever fractions of i and j add up to 1. Exact up to rounding (1e-14)."""
    for ai, aj in [(1.0, 1.0), (1.0, 1.7), (0.3, 2.0)]:
        assert pair_lever_fraction(ai, aj) + pair_lever_fraction(aj, ai) == pytest.approx(1.0, rel=1e-14)
        for h in [1e-6, 1e-2, 0.5, 0.99 * (ai + aj) / 2, 2.0 * (ai + aj)]:
            for fn in (pair_squeeze_resistance, pair_shear_resistance, pair_pump_resistance):
                assert fn(ETA, ai, aj, h) == pytest.approx(fn(ETA, aj, ai, h), rel=1e-14)
                assert fn(ETA, ai, aj, h) >= 0.0
    assert pair_shear_resistance(ETA, 1.0, 1.0, 1.0) == 0.0 and pair_pump_resistance(ETA, 1.0, 1.0, 1.0) == 0.0


# ---------------------------------------------------------------------------------------------------
# pair law against Jeffrey & Onishi's singular resistance matrix
# ---------------------------------------------------------------------------------------------------

def _eps_dot(d):
    """(ε·d)_jk = ε_jkl d_l."""
    return np.array([[0.0, d[2], -d[1]], [-d[2], 0.0, d[0]], [d[1], -d[0], 0.0]])


def _jeffrey_onishi_singular(a1, a2, h, n, mu):
    """The 12×12 resistance matrix (F1, F2, T1, T2) = −R (U1, U2, Ω1, Ω2) from the singular terms of
    Jeffrey & Onishi (1984) in Kim & Karrila's (1991) notation, d = (x2 − x1)/r = −n, written out
    independently of the law: X^A_11 = g1/ξ + g2 ln(1/ξ), Y^A_11, Y^B_11, Y^C_11 = g2 ln(1/ξ),
    Y^C_12 = g4 ln(1/ξ), with the 12-, 21-, 22-terms from the J–O symmetries
    (X_22(β) = X_11(1/β), Y^B_22(β) = −Y^B_11(1/β), Y^B_21(β) = −Y^B_12(1/β)) and translation invariance
    (X^A_12 = −2/(1+β) X^A_11, Y^A_12 likewise, Y^B_12 = −4/(1+β)² Y^B_11)."""
    b, s, pi = a2 / a1, a1 + a2, math.pi
    xi = 2 * h / s
    L = math.log(1 / xi)
    xa = lambda l: 2 * l * l / (1 + l) ** 3 / xi + l * (1 + 7 * l + l * l) / (5 * (1 + l) ** 3) * L
    ya = lambda l: 4 * l * (2 + l + 2 * l * l) / (15 * (1 + l) ** 3) * L
    yb = lambda l: -l * (4 + l) / (5 * (1 + l) ** 2) * L
    yc = lambda l: 2 * l / (5 * (1 + l)) * L
    yc12 = 4 * b * b / (5 * (1 + b) ** 4) * L
    d = -np.asarray(n)
    dd = np.outer(d, d)
    P = np.eye(3) - dd
    E = _eps_dot(d)
    A11 = 6 * pi * mu * a1 * (xa(b) * dd + ya(b) * P)
    A12 = 3 * pi * mu * s * (-2 / (1 + b)) * (xa(b) * dd + ya(b) * P)
    A22 = 6 * pi * mu * a2 * (xa(1 / b) * dd + ya(1 / b) * P)
    B11 = 4 * pi * mu * a1 ** 2 * yb(b) * E
    B12 = pi * mu * s ** 2 * (-4 / (1 + b) ** 2) * yb(b) * E
    B21 = pi * mu * s ** 2 * (4 / (1 + 1 / b) ** 2) * yb(1 / b) * E
    B22 = 4 * pi * mu * a2 ** 2 * (-yb(1 / b)) * E
    C11 = 8 * pi * mu * a1 ** 3 * yc(b) * P
    C12 = pi * mu * s ** 3 * yc12 * P
    C22 = 8 * pi * mu * a2 ** 3 * yc(1 / b) * P
    return np.block([[A11, A12, B11.T, B21.T], [A12.T, A22, B12.T, B22.T],
                     [B11, B12, C11, C12], [B21, B22, C12.T, C22]])


def _law_matrix(a1, a2, h, n, mu):
    d = tuple((a1 + a2 + h) * np.asarray(n))
    R = np.zeros((12, 12))
    for k in range(12):
        x = np.zeros(12)
        x[k] = 1.0
        f, ti, tj = pair_lubrication(d, tuple(x[0:3] - x[3:6]), tuple(x[6:9]), tuple(x[9:12]), a1, a2, mu, 0.0, a1)
        R[:, k] = -np.concatenate([f, -np.array(f), ti, tj])
    return R


@pytest.mark.parametrize("a1,a2", [(1.0, 1.0), (1.0, 2.0), (1.0, 5.0), (3.0, 1.0)])
def test_pair_law_is_jeffrey_onishi_singular_matrix(a1, a2):
    """The law's linear response (all 144 entries: squeeze, shear, shear–rotation coupling, rotation,
    for both spheres) equals Jeffrey & Onishi's singular resistance matrix. The two differ only by the
    lever scaling ℓ → ℓ r/(a1 + a2) (relative O(h/a)), so at h = 1e-6 a1 the tolerance is 1e-5 of the
    largest rotational entry, plus a relative 1e-8 for the 1/h entries, whose gap h = |d| − a1 − a2 is
    known to ε_mach (a1 + a2)/h ≈ 4e-10 (observed: ≤ 1.4e-6 of the rotational scale off the 1/h entries,
    1.4e-10 relative on them)."""
    n = np.array([0.36, -0.48, 0.8])
    h = 1e-6 * a1
    Rj = _jeffrey_onishi_singular(a1, a2, h, n, ETA)
    Rl = _law_matrix(a1, a2, h, n, ETA)
    scale = np.abs(Rj[6:, 6:]).max()
    np.testing.assert_allclose(Rl, Rj, rtol=1e-8, atol=1e-5 * scale)
    assert np.abs(Rl - Rl.T).max() <= 1e-12 * np.abs(Rl).max()      # reciprocal (symmetric) resistance
    assert np.linalg.eigvalsh(Rl).min() >= -1e-12 * np.abs(Rl).max()  # positive semi-definite


def test_equal_sphere_coefficients_and_lammps():
    """Equal spheres: A_sq = 6πηa (1/(4ξ) + (9/40) ln 1/ξ) and A_sh = 6πηa (1/6) ln 1/ξ are LAMMPS
    ``pair lubricate``'s a_sq and a_sh (FLAGLOG = 1, ξ = h/a); A_pu = (3/5) πηa³ ln 1/ξ = 4 × LAMMPS's
    a_pu = 8πηa³ (3/160) ln 1/ξ (the J–O Y^C values; see the module docstring). Exact to 1e-14."""
    a, xi = A0, 0.01
    h, L = xi * a, math.log(1 / xi)
    assert pair_squeeze_resistance(ETA, a, a, h) == pytest.approx(6 * math.pi * ETA * a * (1 / (4 * xi) + 9 / 40 * L), rel=1e-14)
    assert pair_shear_resistance(ETA, a, a, h) == pytest.approx(6 * math.pi * ETA * a * L / 6, rel=1e-14)
    assert pair_pump_resistance(ETA, a, a, h) == pytest.approx(0.6 * math.pi * ETA * a ** 3 * L, rel=1e-14)
    assert pair_pump_resistance(ETA, a, a, h) == pytest.approx(4 * 8 * math.pi * ETA * a ** 3 * 3 / 160 * L, rel=1e-14)
    assert pair_lever_fraction(a, a) == 0.5


def test_pair_tends_to_wall_log_coefficients():
    """a_j → ∞: the pair's log coefficients (d A / d ln(1/h)) and lever ℓ_i tend to the sphere–plane
    ones (A_sh = (16/5)πηa, A_pu = 3πηa³, ℓ = a/4, A_sq's log part (1/5)·6πηa).
    At a_j = 1e6 a_i the relative difference is O(a_i/a_j) = 1e-6; tolerance 1e-5."""
    a, big = A0, 1e6 * A0
    h1, h2 = 1e-3 * a, 1e-4 * a
    dL = math.log(h1 / h2)
    for pair, wall in [(pair_shear_resistance, wall_shear_resistance), (pair_pump_resistance, wall_pump_resistance)]:
        cp = (pair(ETA, a, big, h2) - pair(ETA, a, big, h1)) / dL
        cw = (wall(ETA, a, h2) - wall(ETA, a, h1)) / dL
        assert cp == pytest.approx(cw, rel=1e-5)
    sq = lambda fn, *args: fn(ETA, *args, h2) - pair_squeeze_leading(ETA, *args, h2) \
        - (fn(ETA, *args, h1) - pair_squeeze_leading(ETA, *args, h1))
    wall_log = (wall_squeeze_resistance(ETA, a, h2) - 6 * math.pi * ETA * a * a / h2
                - wall_squeeze_resistance(ETA, a, h1) + 6 * math.pi * ETA * a * a / h1) / dL
    assert sq(pair_squeeze_resistance, a, big) / dL == pytest.approx(wall_log, rel=1e-5)
    assert pair_lever_fraction(a, big) * (a + big) == pytest.approx(WALL_LEVER_FRACTION * a, rel=1e-5)


def test_coupling_squeeze_is_the_leading_term():
    """primer.coupling.lubrication (lesson 9's squeeze-only force) is exactly the law's leading term:
    F = −pair_squeeze_leading(η, a_i, a_j, max(h, h_min)) u_n n with the same clip and cut, for unequal
    spheres, closing, opening, clipped and overlapping; the full law's normal force with no rotation is
    the same times 1 + (log term)/(leading term). Tolerance 1e-12 (same flops, different order)."""
    rng = np.random.default_rng(14)
    h_min, h_max = 0.01 * A0, 0.05 * A0
    for ai, aj, gap in [(A0, A0, 0.02 * A0), (A0, 1.6 * A0, 0.03 * A0), (0.7 * A0, A0, 0.005 * A0),
                        (A0, A0, -0.01 * A0), (A0, 2 * A0, 0.049 * A0)]:
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        pos = np.array([[0.0, 0.0, 0.0], -(ai + aj + gap) * n])           # x_i − x_j = (ai + aj + gap) n
        vel = rng.normal(size=(2, 3)) * 1e-3
        out = np.zeros((2, 3))
        count = lubrication_forces(pos, vel, np.array([ai, aj]), np.array([0, 1, 1]), np.array([1]), ETA,
                                   h_min, h_max, out, 0, np.zeros((1, 2)), np.zeros(1, dtype=np.int64))
        assert count == 1
        hc = max(gap, h_min)
        un = np.dot(vel[0] - vel[1], n)
        expected = -pair_squeeze_leading(ETA, ai, aj, hc) * un * n
        np.testing.assert_allclose(out[0], expected, rtol=1e-12)
        np.testing.assert_allclose(out[1], -expected, rtol=1e-12)
        zero = (0.0, 0.0, 0.0)
        f, _, _ = pair_lubrication(tuple(pos[0] - pos[1]), tuple(un * n), zero, zero, ai, aj, ETA, h_min, h_max)
        ratio = pair_squeeze_resistance(ETA, ai, aj, hc) / pair_squeeze_leading(ETA, ai, aj, hc)
        np.testing.assert_allclose(f, ratio * expected, rtol=1e-12)


# ---------------------------------------------------------------------------------------------------
# wall law: properties and Goldman–Cox–Brenner
# ---------------------------------------------------------------------------------------------------

@PROPS
@given(unit_raw, gap_frac, radius, vec3, spin3, spin3, st.tuples(*[st.floats(-1, 1)] * 4), hmin_frac, hmax_frac)
def test_wall_frame_invariance_and_dissipation(raw_n, gap, a, dv, w, ww, q, hmin, hmax):
    """Rotating n, dv, ω, ω_wall by Q rotates F and T by Q (tolerance ROUND of the largest output), and
    the power on sphere + wall, F·(v − v_w(x − ℓn)) + T·(ω − ω_w) − ℓ (n × F)·ω_w, is ≤ 0 (tolerance
    ROUND of its terms' magnitudes); zero at and beyond h_max. Rotation tolerance: ROUND of
    A_sq(h_min)(|dv| + 2a(|ω| + |ω_w|)), a bound on the force (times a for the torque)."""
    Q = _rotation(q)
    n = _unit(raw_n)
    h = gap * a
    h_min, h_max = hmin * a, hmax * a
    f, t = wall_lubrication(tuple(n), h, dv, w, ww, a, ETA, h_min, h_max)
    g, s = wall_lubrication(tuple(Q @ n), h, tuple(Q @ dv), tuple(Q @ w), tuple(Q @ ww), a, ETA, h_min, h_max)
    sc = wall_squeeze_resistance(ETA, a, h_min) * (np.linalg.norm(dv) + 2 * a * (np.linalg.norm(w) + np.linalg.norm(ww))) + 1e-300
    np.testing.assert_allclose(g, Q @ np.array(f), rtol=0, atol=ROUND * sc)
    np.testing.assert_allclose(s, Q @ np.array(t), rtol=0, atol=ROUND * sc * a)
    lev = WALL_LEVER_FRACTION * a
    dvp = np.array(dv) - np.cross(ww, (a + h - lev) * n)
    terms = np.array([np.dot(f, dvp), np.dot(t, np.subtract(w, ww)), -lev * np.dot(np.cross(n, f), ww)])
    assert terms.sum() <= ROUND * np.abs(terms).sum() + 1e-300
    if h >= h_max:
        assert all(c == 0.0 for v in (f, t) for c in v)


@PROPS
@given(unit_raw, st.floats(-0.05, 0.3), radius, vec3, spin3, hmin_frac)
def test_wall_rigid_co_motion_gives_no_force(raw_n, gap, a, v_foot, omega, hmin):
    """A sphere moving rigidly with the wall (ω = ω_w = Ω, v = v_w(foot) + Ω × (a + h) n) feels nothing:
    for a rotating plate the wall velocity is taken where the shear force acts. Tolerance: ROUND of the
    force the same speeds give as a squeeze."""
    n = _unit(raw_n)
    h = gap * a
    dv = tuple(np.cross(omega, (a + h) * n))
    f, t = wall_lubrication(tuple(n), h, dv, omega, omega, a, ETA, hmin * a, 0.5 * a)
    ref = wall_squeeze_resistance(ETA, a, hmin * a) * (np.linalg.norm(dv) + a * np.linalg.norm(omega) + 1e-6)
    np.testing.assert_allclose(f, 0.0, rtol=0, atol=ROUND * ref)
    np.testing.assert_allclose(np.array(t) / a, 0.0, rtol=0, atol=ROUND * ref)


def test_wall_reproduces_goldman_cox_brenner_log_terms():
    """A sphere beside a fixed plane (n = e_z): translating along x, the law's ln(a/h) coefficients are
    Goldman, Cox & Brenner's (1967) F_x/(6πηaU) = −(8/15), T_y/(8πηa²U) = +(1/10); rotating about y,
    F_x/(6πηa²Ω) = +(2/15), T_y/(8πηa³Ω) = −(2/5) (signs for the sphere above the wall, n = e_z; the
    two coupling terms equal, as reciprocity requires).
    Also the squeeze 6πηa(a/h + (1/5) ln(a/h)). Coefficients of ln taken between h = 1e-3 a and 1e-4 a:
    exact (the law is linear in ln h), tolerance 1e-12."""
    a = A0
    h1, h2 = 1e-3 * a, 1e-4 * a
    dL = math.log(h1 / h2)
    ez, zero = (0.0, 0.0, 1.0), (0.0, 0.0, 0.0)

    def coeffs(dv, w):
        f1, t1 = wall_lubrication(ez, h1, dv, w, zero, a, ETA, 0.0, a)
        f2, t2 = wall_lubrication(ez, h2, dv, w, zero, a, ETA, 0.0, a)
        return (np.array(f2) - f1) / dL, (np.array(t2) - t1) / dL

    u, om = 1e-3, 10.0
    df, dt = coeffs((u, 0.0, 0.0), zero)
    assert df[0] / (6 * math.pi * ETA * a * u) == pytest.approx(-8 / 15, rel=1e-12)
    assert dt[1] / (8 * math.pi * ETA * a * a * u) == pytest.approx(1 / 10, rel=1e-12)
    df, dt = coeffs(zero, (0.0, om, 0.0))
    # ω_y > 0 moves the sphere's bottom, ω × (−a e_z) = −a ω_y e_x, along −x over the fixed wall: the
    # film's shear stress on it points +x, F_x = +(2/15) 6πηa²Ω ln(a/h)
    assert df[0] / (6 * math.pi * ETA * a * a * om) == pytest.approx(2 / 15, rel=1e-12)
    assert dt[1] / (8 * math.pi * ETA * a ** 3 * om) == pytest.approx(-2 / 5, rel=1e-12)
    f, _ = wall_lubrication(ez, h1, (0.0, 0.0, -u), zero, zero, a, ETA, 0.0, a)
    assert f[2] / (6 * math.pi * ETA * a * u) == pytest.approx(a / h1 + 0.2 * math.log(a / h1), rel=1e-12)


# ---------------------------------------------------------------------------------------------------
# squeeze against Brenner's exact series
# ---------------------------------------------------------------------------------------------------

def _brenner(gap_over_a, free_surface):
    """Brenner (1961, Chem. Eng. Sci. 16, 242) exact drag factor λ = F/(6πηaU) of a sphere moving along
    the normal of a plane at distance d = a + δ (cosh α = d/a): a rigid plane, or a plane free surface —
    which is the symmetry plane of two equal spheres approaching each other at ±U (gap 2δ). Summed in
    30-digit arithmetic until a term is below 1e-25 of the sum."""
    mp.mp.dps = 30
    al = mp.acosh(1 + mp.mpf(gap_over_a))
    total, k = mp.mpf(0), 1
    while True:
        c = mp.mpf(k * (k + 1)) / ((2 * k - 1) * (2 * k + 3))
        if free_surface:
            br = (4 * mp.cosh((k + mp.mpf(1) / 2) * al) ** 2 + (2 * k + 1) ** 2 * mp.sinh(al) ** 2) \
                / (2 * mp.sinh((2 * k + 1) * al) - (2 * k + 1) * mp.sinh(2 * al)) - 1
        else:
            br = (2 * mp.sinh((2 * k + 1) * al) + (2 * k + 1) * mp.sinh(2 * al)) \
                / (4 * mp.sinh((k + mp.mpf(1) / 2) * al) ** 2 - (2 * k + 1) ** 2 * mp.sinh(al) ** 2) - 1
        term = c * br
        total += term
        if k > 10 and abs(term) < mp.mpf(10) ** -25 * abs(total):
            return float(4 * mp.sinh(al) / 3 * total)
        k += 1


def test_brenner_series_far_field():
    """The series as coded has the right far field (reflections, a/d = 0.01): rigid plane
    1 + (9/8)(a/d), free surface (two spheres 2d apart) 1 + (3/4)(a/d); next term O((a/d)³) ≤ 1e-5 +
    the (a/d)² … tolerance 2e-4 absolute."""
    assert _brenner(99.0, False) == pytest.approx(1 + 9 / 8 * 0.01, abs=2e-4)
    assert _brenner(99.0, True) == pytest.approx(1 + 3 / 4 * 0.01, abs=2e-4)


@pytest.mark.parametrize("xi", [0.01, 0.001])
def test_equal_sphere_squeeze_against_brenner(xi):
    """Two equal spheres approaching at ±U with gap h = ξa: the exact λ = F/(6πηaU) (Brenner 1961's free-
    surface series at δ = h/2) approaches the law's λ = 2 A_sq/(6πηa) = 1/(2ξ) + (9/20) ln(1/ξ), i.e.
    F → (3/2)πηa² (2U)/h. What the law drops is J–O's O(1) constant, X^A_11 − X^A_12 → 0.9954 + 0.3502
    = 1.3456 (Jeffrey & Onishi 1984, equal spheres), then (3/56) ξ ln(1/ξ) + O(ξ). So the test asserts
    |λ_exact − λ_law − 1.3456| ≤ ξ ln(1/ξ) (a bound on the next order; observed 0.0044 at ξ = 0.01,
    0.0005 at 0.001), and the relative error of the law, ≈ 1.35/λ: 2.5 % at ξ = 0.01, 0.27 % at 0.001."""
    a, u = A0, 1e-3
    exact = _brenner(xi / 2, True)
    d = (0.0, 0.0, (2 + xi) * a)
    zero = (0.0, 0.0, 0.0)
    f, _, _ = pair_lubrication(d, (0.0, 0.0, -2 * u), zero, zero, a, a, ETA, 0.0, 0.5 * a)
    law = f[2] / (6 * math.pi * ETA * a * u)
    assert law == pytest.approx(1 / (2 * xi) + 0.45 * math.log(1 / xi), rel=1e-12)
    assert abs(exact - law - 1.3456) <= xi * math.log(1 / xi)
    assert (exact - law) / exact == pytest.approx(1.3456 / exact, abs=xi * math.log(1 / xi) / exact)


@pytest.mark.parametrize("eps", [0.01, 0.001])
def test_wall_squeeze_against_brenner(eps):
    """A sphere approaching a rigid plane, gap h = εa: Brenner's exact λ approaches the law's
    a/h + (1/5) ln(a/h); the dropped O(1) constant is Cox & Brenner's (1967) 0.971, then O(ε ln ε). The
    test asserts |λ_exact − λ_law − 0.971| ≤ ε ln(1/ε) (observed 0.004 at ε = 0.01, 0.0005 at 0.001; the
    constant known to 3 digits adds ≤ 5e-4); the law's relative error is ≈ 0.97/λ: 0.96 % at
    ε = 0.01, 0.097 % at 0.001."""
    a, u = A0, 1e-3
    exact = _brenner(eps, False)
    zero = (0.0, 0.0, 0.0)
    f, _ = wall_lubrication((0.0, 0.0, 1.0), eps * a, (0.0, 0.0, -u), zero, zero, a, ETA, 0.0, 0.5 * a)
    law = f[2] / (6 * math.pi * ETA * a * u)
    assert abs(exact - law - 0.971) <= eps * math.log(1 / eps) + 5e-4
