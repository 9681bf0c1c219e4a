"""Impacts with the real kernels vs Hertz theory, restitution, rigid-body Coulomb, rolling.

Tolerances (see verification/dem/impacts.py for the reasons): Hertz t_c and delta_max 0.5 %, energy at
e = 1 1e-6, restitution 0.5 % at any dt <= T_c/50 for e in [0.1, 0.99] (with the step-averaged normal
damping; the point-sampled damping of LAMMPS/LIGGGHTS misses this for e < 0.7, which a test shows),
observed order 2 +- 0.3, oblique gross sliding 0.1 % (e = 0.99) and 0.3 % (e = 0.9), 5/7 v0 rolling
0.5 %.
"""
import os

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from primer.dem import Material, impact
from verification.dem import (check_continuous_restitution, check_elastic_hertz, check_oblique_coulomb, check_restitution,
                              check_restitution_order, check_sliding_to_rolling, oblique_deviation,
                              restitution_error)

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


@settings(max_examples=25, deadline=None, derandomize=True, database=None)
@given(e=st.floats(0.1, 0.99), v=st.floats(1e-3, 1.0), target=st.sampled_from(["sphere", "wall"]),
       k=st.floats(50.0, 100.0), onset=st.floats(0.0, 0.999))
def test_restitution_random_at_tc50(e, v, target, k, onset):
    """Any dt <= T_c/50 (k >= 50) and any onset phase, so that the start and the end of contact fall
    anywhere within a step."""
    mat = Material(3e9, 0.33, e, 0.3, 1000.0)
    res = impact(mat, 100e-6, v, target=target, dt=mat.hertz_contact_time(100e-6, v, target) / k,
                 onset_phase=onset)
    assert res.restitution == pytest.approx(e, rel=5e-3)


def test_restitution_error_is_second_order():
    _assert(check_restitution_order())


def test_point_sampled_damping_misses_the_target_at_low_e():
    """Why the damping is averaged over the step: sampled at the step points (as LAMMPS/LIGGGHTS do),
    e = 0.1 at dt = T_c/51 is 1.7 % off (first order, phase dependent), the average gives -0.3 %."""
    point = restitution_error(0.1, 51.0, damping_quadrature="point", onset_phase=0.0)
    window = restitution_error(0.1, 51.0, damping_quadrature="window", onset_phase=0.0)
    assert 1e-2 < abs(point) < 2.5e-2
    assert abs(window) < 4e-3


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


def test_library_restitution_error_is_the_impact_at_that_step():
    from primer.dem import restitution_error as error_of
    mat = Material(3e9, 0.33, 0.5, 0.3, 1000.0)
    dt = mat.hertz_contact_time(100e-6, 0.1, "wall") / 60.0
    res = impact(mat, 100e-6, 0.1, target="wall", dt=dt, onset_phase=0.25)
    assert error_of(mat, 100e-6, 0.1, 60.0, target="wall", onset_phase=0.25) == res.restitution / 0.5 - 1
    with pytest.raises(ValueError, match=r"steps_per_contact=-1.*\(0, inf\)"):
        error_of(mat, 100e-6, 0.1, -1)


def test_stick_friction_issue_case_second_order():
    """Issue 13: 10 deg, e = 0.9 (sticks) within 1 % of T_c/3200 at T_c/50 (was +22 %, first order)."""
    from verification.dem import check_issue_case
    _assert(check_issue_case())


def test_stick_regime_converges_at_second_order():
    from verification.dem import check_stick_regime
    _assert(check_stick_regime(restitutions=(0.9, 0.5), angles=(5.0, 10.0)))


def test_gross_slip_within_one_percent_at_tc50():
    from verification.dem import check_slip_regime
    _assert(check_slip_regime(angles=(70.0, 85.0)))


def test_endpoint_update_is_the_previous_first_order_one():
    """tangential_quadrature="endpoint" keeps the previous update: the spins of the issue (55.1, 49.9
    rad/s at T_c/50, T_c/100) and first order in dt."""
    mat = Material(3e9, 0.33, 0.9, 0.3, 1000.0)
    tc = mat.hertz_contact_time(100e-6, 0.1 * __import__("math").cos(__import__("math").radians(10)), "wall")
    spins = [impact(mat, 100e-6, 0.1, 10.0, "wall", dt=tc / k, tangential_quadrature="endpoint").spin
             for k in (50, 100)]
    assert spins[0] == pytest.approx(55.1, abs=0.05) and spins[1] == pytest.approx(49.9, abs=0.05)
    with pytest.raises(ValueError, match=r"tangential_quadrature='x'.*allowed range"):
        impact(mat, 100e-6, 0.1, 10.0, "wall", tangential_quadrature="x")
