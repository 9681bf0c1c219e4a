"""The composed contact model: the sub-model registry, the record the kernels receive, and the epsd2
rolling spring (LIGGGHTS ``rolling_friction epsd2``) added through it — its law's properties, a sphere
rolling on a plate against theory, and the DEM's invariances with a 6-float history."""
import math

import numba
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from primer.dem import Material, Simulation, State, free_space, pack_slab, periodic_slab
from primer.dem.contact import rolling_epsd2
from primer.dem.submodels import REGISTRY, SubModel, compose, describe, register

R = 100e-6
ROLLER = Material(youngs_modulus=5e6, poisson_ratio=0.33, restitution=0.7, friction=0.5, density=1000.0,
                  rolling_friction=0.1)
finite = dict(allow_nan=False, allow_infinity=False)
_no_tiny = lambda x: 0.0 if x < 1e-100 else x     # normal forces whose squares do not underflow (found: 2.3e-154 N)
vec = lambda s: st.tuples(*[st.floats(-s, s, **finite)] * 3)


def test_compose_reads_the_registry_and_names_bad_choices():
    m = compose(ROLLER)
    assert describe(m) == dict(normal="hertz", damping="viscoelastic", tangential="history", rolling="cdt",
                               cohesion="none", lubrication="none")
    assert m.history == 3 and m.rolling_column == 3
    e = compose(ROLLER, rolling="epsd2", normal="hooke", tangential="history_endpoint")
    assert describe(e)["rolling"] == "epsd2" and e.history == 6 and e.rolling_column == 3
    assert compose(Material(5e6, 0.33, 0.7, 0.5, 1000.0)).rolling == REGISTRY["rolling"]["none"].code
    with pytest.raises(ValueError, match=r"rolling='epsd3' is outside the allowed range \['cdt', 'epsd2', 'none'\]"):
        compose(ROLLER, rolling="epsd3")
    with pytest.raises(ValueError, match="normal_model='jkr'"):
        Simulation(ROLLER, State.from_positions([[0, 0, 1e-3]], R, 1000.0), free_space((-1e-2,) * 3, (1e-2,) * 3),
                   dt=1e-7, normal_model="jkr")
    with pytest.raises(ValueError, match="code 1 is taken"):
        register(SubModel("rolling", "another", 1))
    with pytest.raises(ValueError, match="multiple of 3"):
        SubModel("rolling", "odd", 9, history=2)


@settings(max_examples=200, deadline=None, derandomize=True, database=None)
@given(m=vec(1e-9), w=vec(500.0), n=vec(1.0).filter(lambda v: np.linalg.norm(v) > 1e-3),
       kt=st.floats(1e2, 1e6), fn=st.floats(0.0, 1e-2).map(_no_tiny), mu_r=st.floats(0.0, 0.5), dtc=st.floats(0.0, 1e-6))
def test_epsd2_law_capped_elastic_and_reversible(m, w, n, kt, fn, mu_r, dtc):
    """The spring torque never exceeds mu_r R* |F_n|; below the cap the law is linear elasticity of
    stiffness k_r = k_t R*^2 in the tangential part of the relative spin (a spin about the normal, a
    twist, loads nothing), the torque on i is -M, and rolling back undoes rolling forth exactly (up to
    round-off: no dissipation below the cap)."""
    n = np.asarray(n) / np.linalg.norm(n)
    rs = 50e-6
    cap = mu_r * rs * fn
    tx, ty, tz, mx, my, mz = rolling_epsd2(*m, *w, *n, kt, rs, mu_r, fn, dtc)
    mnew = np.array([mx, my, mz])
    assert np.linalg.norm(mnew) <= cap * (1 + 1e-12) + 1e-300
    assert np.array_equal(np.array([tx, ty, tz]), -mnew)
    wt = np.asarray(w) - np.dot(w, n) * n
    elastic = np.asarray(m) + kt * rs * rs * wt * dtc
    if np.linalg.norm(elastic) < 0.5 * cap:
        np.testing.assert_allclose(mnew, elastic, rtol=1e-12, atol=1e-12 * np.abs(elastic).max() + 1e-300)
        back = rolling_epsd2(mx, my, mz, *(-np.asarray(w)), *n, kt, rs, mu_r, fn, dtc)[3:]
        np.testing.assert_allclose(back, m, rtol=0, atol=1e-9 * (np.abs(m).max() + np.abs(mnew).max()) + 1e-300)
    twist = rolling_epsd2(*m, *(7.0 * n), *n, kt, rs, 0.5, 1.0, dtc)[3:]     # cap 2.5e-5 N m: far above |M|
    np.testing.assert_allclose(twist, m, rtol=1e-12, atol=1e-14 * kt * rs * rs * 7.0 * dtc + 1e-300)   # round-off of w - (w.n) n


def _roller(rolling, v0=0.02, steps=6000):
    """A sphere rolling without slip on the plate z = 0 under gravity; returns (times [s], v_x [m/s])."""
    g = 9.81
    m = ROLLER.mass(R)
    # start at the static overlap so no bounce: Hertz m g = 4/3 Y* sqrt(R) d^1.5
    d = (m * g / (4.0 / 3.0 * ROLLER.effective_youngs_modulus * math.sqrt(R))) ** (2.0 / 3.0)
    st = State.from_positions([[0.0, 0.0, R - d]], R, ROLLER.density, vel=[[v0, 0.0, 0.0]], omg=[[0.0, v0 / R, 0.0]])
    dt = 0.1 * ROLLER.rayleigh_time(R)
    sim = Simulation(ROLLER, st, free_space((-1e-2, -1e-2, -1e-3), (1e-2, 1e-2, 1e-2), bottom_wall=True), dt=dt,
                     gravity=(0.0, 0.0, -g), rolling=rolling)
    t, v = [], []
    for _ in range(steps // 100):
        sim.step(100)
        t.append(sim.state.time)
        v.append(sim.state.vel[0, 0])
    return np.array(t), np.array(v), sim


@pytest.mark.parametrize("rolling", ["cdt", "epsd2"])
def test_rolling_sphere_decelerates_at_five_sevenths_mu_r_g(rolling):
    """Rolling without slip against a resisting torque M = mu_r R m g (cdt always, epsd2 once its spring
    has reached the cap): m a = F_t, I alpha = -R F_t - M with a = alpha R and I = 2/5 m R^2 give
    a = -(5/7) mu_r g. The fitted slope of v(t) over the later part of the run (the epsd2 spring loads in
    its first k_r-time) within 1e-8: velocity Verlet integrates a constant deceleration exactly, so what
    is left is round-off (measured 1.1e-11 for both models); a wrong torque arm, sign or cap would be
    O(1)."""
    t, v, sim = _roller(rolling)
    late = t > 0.3 * t[-1]
    slope = np.polyfit(t[late], v[late], 1)[0]
    theory = -5.0 / 7.0 * ROLLER.rolling_friction * 9.81
    assert abs(slope / theory - 1) < 1e-8, (slope, theory)
    assert v[-1] > 0          # still rolling (the test measures the deceleration, not a stop)
    if rolling == "epsd2":
        m = sim.state.wall_hist[0, 0, 3:6]
        cap = ROLLER.rolling_friction * R * ROLLER.mass(R) * 9.81
        assert abs(np.linalg.norm(m) / cap - 1) < 0.01      # the spring sits at its cap while rolling


def _slab(rolling="epsd2", seed=2, min_parallel_n=4096, skin=0.3 * R):
    pk = pack_slab(0.45, 1.5e-3, 1.5e-3, 0.5e-3, R, seed=seed, method="growth")
    rng = np.random.default_rng(seed)
    st = State.from_positions(pk.pos, R, ROLLER.density, vel=rng.normal(0, 0.05, pk.pos.shape))
    return Simulation(ROLLER, st, periodic_slab(1.5e-3, 1.5e-3, 0.5e-3, 0.3), dt=0.1 * ROLLER.rayleigh_time(R),
                      skin=skin, min_parallel_n=min_parallel_n, rolling=rolling)


def _snap(sim):
    s = sim.state
    return [a.copy() for a in (s.pos, s.vel, s.omg, s.force, s.torque, s.wall_hist)]


def test_epsd2_histories_survive_rebuilds_threads_and_restarts(tmp_path):
    """With a 6-float history (tangential + rolling spring), the DEM's invariances hold bit for bit: a
    tiny and a large skin (many rebuilds against almost none), one and two threads, a run against a
    checkpoint continued; and every contact's spring torque within its cap mu_r R* |F_n|."""
    a, b = _slab(skin=0.02 * R), _slab(skin=0.6 * R)
    a.step(300)
    b.step(300)
    assert a.rebuilds > 10 * max(b.rebuilds, 1)
    s = a.state
    assert s.pair_hist.shape[1] == 6 and s.wall_hist.shape[2] == 6
    roll = np.linalg.norm(s.pair_hist[:, 3:6], axis=1)
    assert roll.max() > 0
    assert all(np.array_equal(x, y) for x, y in zip(_snap(a), _snap(b)))
    on = s.pair_flag == 1
    fn = np.abs(np.einsum("pk,pk->p", s.pair_ft[:, :3], _normals(a)))
    assert np.all(roll[on] <= ROLLER.rolling_friction * 0.5 * R * fn[on] * (1 + 1e-9))
    if numba.config.NUMBA_NUM_THREADS >= 2:
        res = []
        for th in (1, 2):
            numba.set_num_threads(th)
            sim = _slab(min_parallel_n=0)
            sim.step(200)
            res.append(_snap(sim))
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
        assert all(np.array_equal(x, y) for x, y in zip(*res))
    ref = _slab(seed=3)
    ref.step(200)
    c = _slab(seed=3)
    c.step(80)
    path = c.save(tmp_path / "ck.npz")
    d = Simulation(ROLLER, State.load(path), c.domain, dt=c.dt, skin=c.skin, rolling="epsd2")
    d.step(120)
    assert all(np.array_equal(x, y) for x, y in zip(_snap(ref), _snap(d)))


def _normals(sim):
    s = sim.state
    d = s.pos[s.pair_i] - s.pos[s.nb_j]
    for k in range(2):
        if sim.periodic[k]:
            d[:, k] -= sim.length[k] * np.rint(d[:, k] / sim.length[k])
    return d / np.linalg.norm(d, axis=1)[:, None]
