"""Contact laws: formulas vs LIGGGHTS definitions, hypothesis properties, golden forces."""
import math
import os

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from primer.dem import Material, damping_ratio
from primer.dem.contact import hertz_coefficients, hooke_coefficients, tangential_history
from verification.dem import (check_coulomb_bound, check_damping_mean, check_frame_invariance, check_golden,
                              check_momentum_periodic, check_newton_third_law)

slow = pytest.mark.skipif(os.environ.get("PRIMER_SLOW") != "1", reason="slow: set PRIMER_SLOW=1")
BEADS = Material(youngs_modulus=3e9, poisson_ratio=0.33, restitution=0.9, friction=0.3, density=1000.0)


def test_effective_properties_match_liggghts_definitions():
    y, nu = 3e9, 0.33
    assert BEADS.effective_youngs_modulus == pytest.approx(1 / (2 * (1 - nu**2) / y), rel=1e-15)
    assert BEADS.effective_shear_modulus == pytest.approx(1 / (2 * 2 * (2 - nu) * (1 + nu) / y), rel=1e-15)
    # beta = ln e / sqrt(ln^2 e + pi^2); e = 1 -> 0
    assert damping_ratio(0.5) == pytest.approx(math.log(0.5) / math.sqrt(math.log(0.5) ** 2 + math.pi**2))
    assert damping_ratio(1.0) == 0.0


def test_hertz_coefficients_formulas():
    ys, gs, rs, ms, b, d = 1.7e9, 6.6e8, 5e-5, 2e-9, -0.0335, 1e-7
    kn, gn, kt, gt = hertz_coefficients(ys, gs, rs, ms, b, d)
    sn, st = 2 * ys * math.sqrt(rs * d), 8 * gs * math.sqrt(rs * d)
    assert kn == pytest.approx(4 / 3 * ys * math.sqrt(rs * d), rel=1e-14)
    assert gn == pytest.approx(-2 * math.sqrt(5 / 6) * b * math.sqrt(sn * ms), rel=1e-14)
    assert kt == pytest.approx(st, rel=1e-14)
    assert gt == pytest.approx(-2 * math.sqrt(5 / 6) * b * math.sqrt(st * ms), rel=1e-14)


def test_hooke_coefficients_give_exact_linear_restitution():
    # linear spring-dashpot: e = exp(-pi zeta / sqrt(1 - zeta^2)), zeta = gamma / (2 sqrt(m k))
    kn, gn, kt, gt = hooke_coefficients(1.7e9, 5e-5, 2e-9, 0.4, 0.1)
    zeta = gn / (2 * math.sqrt(2e-9 * kn))
    assert math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2)) == pytest.approx(0.4, rel=1e-12)
    assert (kt, gt) == (kn, gn)


def test_tangential_history_stick_then_slip_rescale():
    n = (0.0, 0.0, 1.0)
    # stick: below the cap the force is -kt h - gt vt with h advanced by vt dt
    fx, fy, fz, hx, hy, hz = tangential_history(1e-9, 0.0, 0.0, *n, 0.01, 0.0, 0.0, 1e4, 1e-4, 1.0, 1e-8)
    assert hx == pytest.approx(1e-9 + 1e-10, rel=1e-14)
    assert fx == pytest.approx(-1e4 * hx - 1e-4 * 0.01, rel=1e-14)
    # slip: capped at fscrit, and the stored history reproduces the capped force next time
    fx, fy, fz, hx, hy, hz = tangential_history(1e-6, 0.0, 0.0, *n, 0.01, 0.0, 0.0, 1e4, 1e-4, 1e-3, 1e-8)
    assert math.hypot(fx, fy, fz) == pytest.approx(1e-3, rel=1e-14)
    assert -1e4 * hx - 1e-4 * 0.01 == pytest.approx(fx, rel=1e-12)
    # history with a normal component is rotated into the tangent plane, keeping its length
    fx, fy, fz, hx, hy, hz = tangential_history(3e-9, 0.0, 4e-9, *n, 0.0, 0.0, 0.0, 1e4, 0.0, 1.0, 1e-8)
    assert hz == 0.0 and hx == pytest.approx(5e-9, rel=1e-14)


@settings(max_examples=200, deadline=None, derandomize=True, database=None)
@given(st.tuples(*[st.floats(-1.0, 1.0)] * 3).filter(lambda v: np.linalg.norm(v) > 1e-3),
       st.tuples(*[st.floats(-1.0, 1.0)] * 3).filter(lambda v: np.linalg.norm(v) > 1e-3),
       st.floats(-12.0, 0.0), st.floats(1e-12, 1e-6))
def test_history_rotation_keeps_length_and_is_tangent(h_dir, tilt_dir, log_tilt, h_len):
    """The history rotated into a new tangent plane keeps its length and loses its normal part, for
    tilts from 1e-12 rad (the square-root-free small-tilt branch) to 1 rad (the exact branch): length
    to 4 ulp, normal part below 1e-15 |h|."""
    h = np.asarray(h_dir, float)
    n0 = np.cross(h, np.asarray(tilt_dir, float))
    assume(np.linalg.norm(n0) > 1e-6)
    n0 /= np.linalg.norm(n0)                      # h is tangent to n0 ...
    h = h / np.linalg.norm(h) * h_len
    t = np.cross(n0, h) / np.linalg.norm(np.cross(n0, h))
    ang = 10.0**log_tilt                          # ... and n is n0 tilted by ang towards h
    n = np.cos(ang) * n0 + np.sin(ang) * h / h_len
    n /= np.linalg.norm(n)
    out = tangential_history(*h, *n, 0.0, 0.0, 0.0, 1e4, 0.0, 1e30, 1e-8)
    hn = np.array(out[3:6])
    assert abs(np.linalg.norm(hn) / h_len - 1) <= 4 * np.finfo(float).eps
    assert abs(np.dot(hn, n)) <= 1e-15 * h_len
    assert abs(np.dot(hn, t)) <= 1e-15 * h_len


def test_newton_third_law():
    rec = check_newton_third_law(max_examples=100)
    assert rec.passed, rec.detail


def test_frame_invariance():
    rec = check_frame_invariance(max_examples=100)
    assert rec.passed, rec.detail


def test_coulomb_bound():
    rec = check_coulomb_bound(max_examples=150)
    assert rec.passed, rec.detail


def test_step_averaged_damping_matches_its_definition():
    rec = check_damping_mean(max_examples=200)
    assert rec.passed, rec.detail


def test_momentum_conserved_in_periodic_box():
    rec = check_momentum_periodic()
    assert rec.passed, (rec.value, rec.detail)


def test_golden_forces():
    recs = check_golden()
    bad = [(r.name, r.value, r.detail) for r in recs if not r.passed]
    assert len(recs) == 12 and not bad, bad
