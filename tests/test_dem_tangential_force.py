"""The incremental tangential spring (``tangential="history_force"``): the history is the elastic force.

Checked against the displacement history it replaces: the same model where k_t is constant (Hooke),
the Mindlin property it has and the displacement form lacks (at a fixed tangential displacement the
elastic force does not follow the normal load), and the first-touch singularity of the displacement
form's rescale that it removes. Its time-step convergence at every impact angle is
``verification.dem.check_force_history`` (in the quick verification study)."""
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from primer.dem import Material, Simulation, State, free_space
from primer.dem.contact import contact_force_call
from primer.dem.submodels import compose
from primer.dem.submodels.normal import hooke_coefficients

MAT = Material(youngs_modulus=3e9, poisson_ratio=0.33, restitution=0.5, friction=0.3, density=1000.0)
RS, MS = 50e-6, 2e-9          # R* [m], m* [kg]
DT = 1e-8                     # [s]
finite = dict(allow_nan=False, allow_infinity=False)
vec = lambda s: st.tuples(*[st.floats(-s, s, **finite)] * 3)
Z3 = (0.0, 0.0, 0.0)


def _law(model, overlap, dv, wsum, hist, ur, n=(0.0, 0.0, 1.0), hw=0.5 * DT):
    f, tq, h, fn, m, rh = contact_force_call(model, n, overlap, dv, wsum, Z3, Z3, RS, MS, hist, Z3, DT, hw, ur)
    return np.array(f), np.array(h), fn


@settings(max_examples=200, deadline=None, derandomize=True, database=None)
@given(overlap=st.floats(1e-8, 1e-6), vt=vec(0.05), vn=st.floats(-0.05, 0.0), h=vec(1e-7), dur=vec(0.05))
def test_same_model_as_the_displacement_history_for_a_constant_stiffness(overlap, vt, vn, h, dur):
    """Hooke (k_t constant), a step inside the contact: F_t and the new history of the two models are
    the same with s = -k_t xi, stuck or capped (relative 1e-12, round-off of the different sums)."""
    disp = compose(MAT, normal="hooke", tangential="history", char_speed=0.1)
    force = compose(MAT, normal="hooke", tangential="history_force", char_speed=0.1)
    kt = hooke_coefficients(disp.ystar, RS, MS, disp.restitution, disp.char_speed)[2]
    dv = (vt[0], vt[1], vn)
    ur = (vt[0] + dur[0], vt[1] + dur[1], vn)         # the half-step velocity: another tangential value
    h = (h[0], h[1], 0.0)
    assume(overlap > 4 * abs(vn) * DT)                # window and step inside the contact
    f1, h1, fn1 = _law(disp, overlap, dv, Z3, h, ur)
    f2, s2, fn2 = _law(force, overlap, dv, Z3, tuple(-kt * np.array(h)), ur)
    assert fn1 == fn2
    big = lambda x: np.abs(x).max()                   # (not a norm: squares of 1e-248 underflow)
    assert np.allclose(f2, f1, rtol=0, atol=1e-12 * big(f1))
    assert np.allclose(s2, -kt * h1, rtol=0, atol=1e-12 * big(-kt * h1))


def test_elastic_force_does_not_follow_the_normal_load_at_fixed_displacement():
    """Mindlin: no tangential motion in the step (v_t = 0), the overlap going from delta to 4 delta:
    the incremental spring keeps its force; the displacement form's -k_t xi doubles with
    k_t ~ delta^(1/2)."""
    force = compose(MAT, tangential="history_force")
    disp = compose(MAT, tangential="history")
    s = (4e-6, -2e-6, 0.0)                               # [N], under the cap at both overlaps
    delta = 2e-8
    fa, sa, fna = _law(force, delta, Z3, Z3, s, Z3)
    fb, sb, fnb = _law(force, 4 * delta, Z3, Z3, s, Z3)
    assert 0.3 * fna > np.linalg.norm(s)
    assert np.array_equal(sa, np.array(s)) and np.array_equal(sb, np.array(s))
    assert np.array_equal(fa[:2], np.array(s[:2])) and np.array_equal(fb[:2], np.array(s[:2]))
    xi = (1e-9, 0.0, 0.0)
    ga, _, _ = _law(disp, delta, Z3, Z3, xi, Z3)
    gb, _, _ = _law(disp, 4 * delta, Z3, Z3, xi, Z3)
    assert gb[0] / ga[0] == pytest.approx(2.0, rel=1e-12)


def test_first_touch_capped_history_is_bounded_where_the_displacement_rescale_is_singular():
    """A first step capped by a dashpot above mu |F_n| (60 deg, both histories zero before): the
    displacement rescale stores xi = -(F_t + gamma_t v_t)/k_t ~ delta^(-1/4), so 100 x less overlap
    stores 100^(1/4) x more; the force history stores s = F_t + gamma_t v_t ~ delta^(1/4)."""
    force = compose(MAT, tangential="history_force")
    disp = compose(MAT, tangential="history")
    vn, vt = 0.05, 0.05 * math.tan(math.radians(60))
    dv = (vt, 0.0, -vn)
    stored = {}
    for name, model in (("force", force), ("disp", disp)):
        for delta in (1e-12, 1e-14):
            f, h, fn = _law(model, delta, dv, Z3, Z3, dv, hw=0.0)
            assert np.linalg.norm(f[:2]) == pytest.approx(0.3 * fn, rel=1e-12)      # capped
            stored[name, delta] = np.linalg.norm(h)
    assert stored["disp", 1e-14] / stored["disp", 1e-12] == pytest.approx(100 ** 0.25, rel=1e-6)
    assert stored["force", 1e-14] / stored["force", 1e-12] == pytest.approx(100 ** -0.25, rel=1e-6)


def test_bad_tangential_name_is_refused():
    with pytest.raises(ValueError, match=r"tangential='mindlin' is outside the allowed range \['history', "
                                         r"'history_endpoint', 'history_force'\]"):
        Simulation(MAT, State.from_positions([[0, 0, 1e-3]], 1e-4, 1000.0), free_space((-1e-2,) * 3, (1e-2,) * 3),
                   dt=1e-8, tangential="mindlin")
