"""Impacts with the real kernels vs Hertz theory, restitution, rigid-body Coulomb, rolling.

Tolerances (see verification/dem/impacts.py for the reasons): Hertz t_c and delta_max 0.5 %, energy at
e = 1 1e-6, restitution 0.5 % (dt = T_c/50 for e >= 0.7, T_c/200 below: the issue asks T_c/50 for
all e; e < 0.7 misses that at T_c/50, see test_restitution_low_e_at_tc50_is_outside_target),
oblique gross sliding 0.1 %, 5/7 v0 rolling 0.5 %.
"""
import os

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from primer.dem import Material, impact
from verification.dem import (check_continuous_restitution, check_elastic_hertz, check_oblique_coulomb, check_restitution,
                              check_sliding_to_rolling, oblique_deviation)

slow = pytest.mark.skipif(os.environ.get("PRIMER_SLOW") != "1", reason="slow: set PRIMER_SLOW=1")


def _assert(recs):
    bad = [(r.name, r.value, r.tolerance) for r in recs if not r.passed]
    assert recs and not bad, bad


def test_interface_of_the_issue():
    beads = Material(youngs_modulus=3e9, poisson_ratio=0.33, restitution=0.9, friction=0.3, density=1000.0)
    res = impact(beads, radius=100e-6, speed=0.1, angle_deg=0.0, target="sphere")
    assert res.restitution == pytest.approx(0.9, rel=5e-3)
    assert res.contact_time > 0 and res.max_overlap > 0
    assert res.tangential_velocity == 0.0 and res.spin == 0.0
    assert res.dt == pytest.approx(res.hertz_contact_time / 100)


def test_damped_hertz_law_gives_input_restitution_in_continuous_time():
    _assert(check_continuous_restitution())


def test_elastic_impacts_match_hertz():
    _assert(check_elastic_hertz())


def test_restitution_grid():
    _assert(check_restitution(speeds=(1e-3, 1.0)))


@settings(max_examples=15, deadline=None, derandomize=True, database=None)
@given(e=st.floats(0.7, 0.99), v=st.floats(1e-3, 1.0), target=st.sampled_from(["sphere", "wall"]),
       k=st.floats(50.0, 100.0))
def test_restitution_random_at_tc50(e, v, target, k):
    """Any dt <= T_c/50 (k >= 50), so that the end of contact falls anywhere within a step."""
    mat = Material(3e9, 0.33, e, 0.3, 1000.0)
    res = impact(mat, 100e-6, v, target=target, dt=mat.hertz_contact_time(100e-6, v, target) / k)
    assert res.restitution == pytest.approx(e, rel=5e-3)


@settings(max_examples=15, deadline=None, derandomize=True, database=None)
@given(e=st.floats(0.1, 0.7), v=st.floats(1e-3, 1.0), target=st.sampled_from(["sphere", "wall"]),
       k=st.floats(200.0, 300.0))
def test_restitution_random_low_e_at_tc200(e, v, target, k):
    mat = Material(3e9, 0.33, e, 0.3, 1000.0)
    res = impact(mat, 100e-6, v, target=target, dt=mat.hertz_contact_time(100e-6, v, target) / k)
    assert res.restitution == pytest.approx(e, rel=5e-3)


def test_restitution_low_e_at_tc50_is_outside_target():
    """Documents the shortfall against the issue: e = 0.1 at dt = T_c/50 misses 0.5 % (0.85 %, and
    1.7 % at T_c/51, where the contact ends at another point of a step)."""
    mat = Material(3e9, 0.33, 0.1, 0.3, 1000.0)
    res = impact(mat, 100e-6, 0.1, dt=mat.hertz_contact_time(100e-6, 0.1) / 50)
    assert 5e-3 < abs(res.restitution / 0.1 - 1) < 2e-2


def test_oblique_gross_sliding_matches_rigid_body_coulomb():
    _assert(check_oblique_coulomb(restitutions=(0.9, 0.99), angles=(70.0, 85.0)))


def test_strongly_damped_oblique_departs_from_rigid_body():
    # e = 0.5: the tangential spring lags the cap mu|F_n| in the damping-dominated end of contact
    assert -0.1 < oblique_deviation(0.5, 80.0) < -0.01


def test_sliding_sphere_rolls_at_five_sevenths():
    _assert(check_sliding_to_rolling())


@slow
def test_full_impact_verification():
    _assert(check_elastic_hertz(speeds=(1e-3, 1e-2, 1e-1, 1.0)))
    _assert(check_restitution(speeds=(1e-3, 1e-2, 1e-1, 1.0)))
    _assert(check_oblique_coulomb())
