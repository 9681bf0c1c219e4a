"""Many-particle machinery: neighbour lists, history across rebuilds, threads, restarts, outputs,
failure handling, packing and input validation."""
import os
import warnings

import numba
import numpy as np
import pytest

from primer.dem import (Domain, Material, Recorder, Simulation, SimulationError, State, TimeStepWarning,
                        free_space, pack_gap, pack_slab, periodic_slab, rheometer_gap)
from primer.dem.neighbours import build_verlet_list, cell_grid
from primer.trackers import Every, Tracker

slow = pytest.mark.skipif(os.environ.get("PRIMER_SLOW") != "1", reason="slow: set PRIMER_SLOW=1")
R = 100e-6
SOFT = Material(youngs_modulus=5e6, poisson_ratio=0.33, restitution=0.7, friction=0.4, density=1000.0)


def dense_slab(seed=0, length=2.0e-3, phi=0.45, speed=0.3, skin=0.3 * R, material=SOFT, min_parallel_n=4096):
    pk = pack_slab(phi, length, length, 0.5e-3, R, seed=seed, method="growth")
    rng = np.random.default_rng(seed)
    st = State.from_positions(pk.pos, R, material.density, vel=rng.normal(0, 0.05, pk.pos.shape))
    return Simulation(material, st, periodic_slab(length, length, 0.5e-3, speed),
                      dt=0.1 * material.rayleigh_time(R), skin=skin, min_parallel_n=min_parallel_n)


def snapshot(sim):
    s = sim.state
    return [a.copy() for a in (s.pos, s.vel, s.omg, s.force, s.torque, s.wall_hist)]


def same(a, b):
    return all(np.array_equal(x, y) for x, y in zip(a, b))


def test_verlet_list_equals_brute_force_periodic():
    rng = np.random.default_rng(1)
    length = np.array([2e-3, 1.5e-3, 0.5e-3])
    pos = rng.random((400, 3)) * length
    rad = rng.uniform(0.5, 1.0, 400) * R
    skin = 0.3 * R
    per = np.array([1, 1, 0])
    ncell, cell = cell_grid(np.zeros(3), length, 2 * rad.max() + skin, per)
    start, nbj = build_verlet_list(pos, rad, skin, np.zeros(3), cell, ncell, per, length)
    got = {(i, int(j)) for i in range(400) for j in nbj[start[i]:start[i + 1]]}
    d = pos[:, None, :] - pos[None, :, :]
    d[..., :2] -= length[:2] * np.rint(d[..., :2] / length[:2])
    dist = np.linalg.norm(d, axis=2)
    cut = rad[:, None] + rad[None, :] + skin
    ref = {(i, j) for i in range(400) for j in range(i + 1, 400) if dist[i, j] < cut[i, j]}
    assert got == ref and len(ref) > 100
    assert all(np.all(np.diff(nbj[start[i]:start[i + 1]]) > 0) for i in range(400))


def test_list_stays_valid_between_rebuilds():
    """The rebuild trigger bounds every particle's displacement since the build by
    list_travel = sum(dt max|v|) <= skin/2; so after any step every pair closer than
    r_i + r_j + skin - 2 list_travel (in particular every contact) must be in the list."""
    sim = dense_slab(speed=2.0)
    s = sim.state
    length = sim.length
    checked = 0
    for _ in range(12):
        sim.step(60)
        assert 0.0 <= s.list_travel <= 0.5 * sim.skin
        listed = {(i, int(j)) for i in range(s.n) for j in s.nb_j[s.nb_start[i]:s.nb_start[i + 1]]}
        d = s.pos[:, None, :] - s.pos[None, :, :]
        d[..., :2] -= length[:2] * np.rint(d[..., :2] / length[:2])
        dist = np.linalg.norm(d, axis=2)
        reach = s.radius[:, None] + s.radius[None, :] + sim.skin - 2.0 * s.list_travel
        need = {(i, j) for i, j in zip(*np.nonzero(np.triu(dist < reach, 1)))}
        assert need <= listed
        checked += len(need)
    assert sim.rebuilds >= 3 and checked > 1000


def test_history_survives_rebuilds_bitwise():
    """A tiny skin rebuilds the list every few steps, a large one almost never: because the history
    is carried across rebuilds and the force sums run over contacts in a fixed order, the two
    trajectories are bit-identical (losing history would change them at the first rebuild)."""
    a = dense_slab(skin=0.02 * R)
    b = dense_slab(skin=0.6 * R)
    a.step(300)
    b.step(300)
    assert a.rebuilds > 10 * max(b.rebuilds, 1)
    assert int(a.state.pair_flag.sum()) > 50 and np.abs(a.state.pair_hist).max() > 0
    assert same(snapshot(a), snapshot(b))


def test_one_and_two_threads_agree_bitwise():
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("numba has a single thread here")
    res = []
    for th in (1, 2):
        numba.set_num_threads(th)
        sim = dense_slab(seed=2, min_parallel_n=0)
        sim.step(200)
        res.append(snapshot(sim))
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    assert same(res[0], res[1])


def test_checkpoint_restart_and_chunking_bit_identical(tmp_path):
    ref = dense_slab(seed=3)
    ref.step(240)
    a = dense_slab(seed=3)
    for _ in range(3):
        a.step(40)
    path = a.save(tmp_path / "ck.npz")
    b = Simulation(SOFT, State.load(path), a.domain, dt=a.dt, skin=a.skin)
    b.step(120)
    assert b.state.step == 240
    assert same(snapshot(ref), snapshot(b))


def test_vtk_writer(tmp_path):
    sim = dense_slab(seed=4)
    sim.step(10)
    p = sim.write_vtk(tmp_path / "p.vtk")
    head = p.read_bytes()[:200].decode("ascii", "replace")
    assert head.startswith("# vtk DataFile Version 3.0") and f"POINTS {sim.state.n} double" in head
    data = p.read_bytes()
    for key in (b"SCALARS radius", b"SCALARS contacts", b"VECTORS velocity", b"VECTORS omega"):
        assert key in data
    off = data.index(b"double\n") + 7
    xyz = np.frombuffer(data[off:off + 24 * sim.state.n], ">f8").reshape(-1, 3)
    assert np.array_equal(xyz, sim.state.pos)


def test_nan_stops_with_step_particle_and_checkpoint(tmp_path):
    st = State.from_positions([[0, 0, 1e-3], [5e-4, 0, 1e-3]], R, 1000.0)
    sim = Simulation(SOFT, st, free_space((-2e-3,) * 3, (2e-3,) * 3), dt=1e-7, failure_dir=tmp_path)
    sim.step(5)
    sim.state.vel[1, 0] = np.nan
    with pytest.raises(SimulationError) as exc:
        sim.step(10)
    assert exc.value.particle_id == 1 and exc.value.step == 5 and "non-finite" in exc.value.cause
    assert exc.value.checkpoint.exists() and "step 5" in str(exc.value)


def test_runaway_overlap_stops(tmp_path):
    st = State.from_positions([[0, 0, 1e-3], [1.5 * R, 0, 1e-3]], R, 1000.0, vel=[[1, 0, 0], [-1, 0, 0]])
    st.ids[:] = [7, 8]
    sim = Simulation(SOFT, st, free_space((-2e-3,) * 3, (2e-3,) * 3), dt=1e-7, failure_dir=tmp_path)
    with pytest.raises(SimulationError) as exc:
        sim.step(10)
    assert "overlap" in exc.value.cause and exc.value.particle_id in (7, 8) and exc.value.step == 1


def test_a_wall_contact_is_counted_and_a_runaway_wall_overlap_stops(tmp_path):
    """The walls' contact count and overlap check (summed in the gather's parallel loop: numba's parfor
    once lost both sums, so a sphere half a radius into a plate ran on, counted as no contact)."""
    from primer.dem import periodic_slab
    box = periodic_slab(2e-3, 2e-3, 5e-4)
    touching = State.from_positions([[1e-3, 1e-3, 0.999 * R]], R, 1000.0)      # 0.1 % of r into the bottom plate
    info = Simulation(SOFT, touching, box, dt=1e-7, failure_dir=tmp_path).step(1)
    assert info[4] == 1 and info[0] == 0
    st = State.from_positions([[1e-3, 1e-3, 5e-4 - 0.5 * R], [1.5e-3, 1.5e-3, 0.999 * R]], R, 1000.0)
    st.ids[:] = [3, 4]
    sim = Simulation(SOFT, st, box, dt=1e-7, failure_dir=tmp_path, failure_name="slab")
    with pytest.raises(SimulationError) as exc:
        sim.step(10)
    assert "overlap" in exc.value.cause and exc.value.particle_id == 3 and exc.value.step == 1
    assert exc.value.checkpoint == tmp_path / "slab-step1.npz" and exc.value.checkpoint.exists()


def test_external_force_hook_and_trackers():
    st = State.from_positions([[0, 0, 1e-3]], R, 1000.0)
    sim = Simulation(SOFT, st, free_space((-1e-2,) * 3, (1e-2,) * 3), dt=1e-6)
    f = np.array([[1e-9, -2e-9, 3e-9]])
    calls = []
    sim.step(1, external_force=f)
    sim.run(99, trackers=[lambda t, s: calls.append((s.state.step, t))], interval=11)
    assert calls == [(k, k * 1e-6) for k in (12, 23, 34, 45, 56, 67, 78, 89, 100)]
    np.testing.assert_allclose(st.vel[0], f[0] / st.mass[0] * 100 * 1e-6, rtol=1e-12)
    np.testing.assert_allclose(st.pos[0], [0, 0, 1e-3] + 0.5 * f[0] / st.mass[0] * (1e-4) ** 2, rtol=1e-9)


class _Log(Tracker):
    def __init__(self):
        self.calls = []

    def initialize(self, t, sim):
        self.calls.append(("initialize", sim.state.step, t))

    def handle(self, t, sim):
        self.calls.append(("handle", sim.state.step, t))

    def finalize(self, t, sim):
        self.calls.append(("finalize", sim.state.step, t))


def test_run_tells_trackers_the_protocol_every_interval_and_every_k():
    sim = dense_slab(seed=6)
    log, every = _Log(), _Log()
    sim.run(250, trackers=[log, Every(2, every)], interval=60)      # 4 whole intervals, then 10 steps
    dt = sim.dt
    assert log.calls == [("initialize", 0, 0.0), *[("handle", k, k * dt) for k in (60, 120, 180, 240)],
                         ("finalize", 250, 250 * dt)]
    assert every.calls == [("initialize", 0, 0.0), ("handle", 120, 120 * dt), ("handle", 240, 240 * dt),
                           ("finalize", 250, 250 * dt)]
    with pytest.raises(ValueError, match="interval = 0 is not allowed"):
        sim.run(10, interval=0)


def test_run_finalizes_trackers_when_the_run_stops(tmp_path):
    st = State.from_positions([[1e-3, 1e-3, 2.5e-4], [1e-3 + 1.5 * R, 1e-3, 2.5e-4]], R, 1000.0)
    sim = Simulation(SOFT, st, periodic_slab(2e-3, 2e-3, 0.5e-3), dt=1e-7, overlap_limit=0.2,
                     failure_dir=tmp_path)
    log = _Log()
    with pytest.raises(SimulationError):
        sim.run(10, trackers=[log], interval=5)
    assert [c[0] for c in log.calls] == ["initialize", "finalize"]


def test_run_with_trackers_is_bit_identical_to_stepping_by_hand():
    """A Recorder told every 1,572 steps (one call of 1,572 steps) records what stepping in calls of
    1,000 + 572 steps and reading the outputs gives, to the bit: the calls' length does not change results."""
    a, b = dense_slab(seed=7), dense_slab(seed=7)
    rec = Recorder(["stress", "wall_force", "kinetic_energy"])
    a.run(2 * 1572 + 100, trackers=[rec], interval=1572)
    by_hand = []
    for _ in range(2):
        b.step(1000)
        b.step(572)
        by_hand.append(b.outputs())
    b.step(100)
    assert same(snapshot(a), snapshot(b))
    for key in ("time", "step", "stress", "wall_force", "kinetic_energy"):
        assert np.array_equal(rec.series(key), np.array([o[key] for o in by_hand]))


def test_stress_of_static_pair_and_wall_forces():
    d = 1.9 * R
    st = State.from_positions([[1e-3, 1e-3, 2.5e-4], [1e-3 + d, 1e-3, 2.5e-4]], R, 1000.0)
    sim = Simulation(SOFT, st, periodic_slab(2e-3, 2e-3, 0.5e-3), dt=1e-7)
    out = sim.outputs()
    fn = st.pair_force[st.pair_flag.astype(bool)][0]
    assert fn[0] < 0 and out["n_contacts"] == 1   # force on the first sphere points away from the second
    vol = 2e-3 * 2e-3 * 0.5e-3
    assert out["stress"][0, 0] == pytest.approx(-(fn[0] * -d) / vol, rel=1e-12)
    assert out["stress"][0, 0] < 0    # compressive, tension-positive convention
    assert np.abs(out["stress"][1:, :]).max() < 1e-12 * abs(out["stress"][0, 0])
    assert out["max_overlap_ratio"] == pytest.approx(0.1 * R / (2 * R), rel=1e-9)


def test_rheometer_top_plate_torque_opposes_rotation():
    rho, omega, h = 5e-3, 20.0, 0.5e-3
    st = State.from_positions([[rho, 0, h - R + 2e-7]], R, 1000.0)   # pressed onto the top plate
    sim = Simulation(SOFT, st, rheometer_gap(7.5e-3, h, omega), dt=1e-7)
    sim.step(1)
    tq = sim.wall_torques()
    fw = sim.wall_forces()
    assert tq[1, 2] < 0 and fw[1, 2] > 0           # drag on the plate, normal force pushes it up
    assert tq[1, 2] == pytest.approx(rho * fw[1, 1] - 0 * fw[1, 0], rel=1e-6)


def test_packing_slab_and_gap():
    pk = pack_slab(0.30, 3e-3, 3e-3, 0.5e-3, R, seed=5, method="rsa")
    n = len(pk.pos)
    assert abs(pk.phi - 0.30) < 1.0 / n
    d = pk.pos[:, None] - pk.pos[None]
    d[..., :2] -= 3e-3 * np.rint(d[..., :2] / 3e-3)
    dist = np.linalg.norm(d, axis=2) + np.eye(n)
    assert dist.min() >= 2 * R * (1 - 1e-12)
    assert pk.pos[:, 2].min() >= R and pk.pos[:, 2].max() <= 0.5e-3 - R
    pg = pack_gap(0.10, 3e-3, 0.5e-3, R, seed=1)
    assert np.hypot(pg.pos[:, 0], pg.pos[:, 1]).max() <= 3e-3 - R
    assert abs(pg.phi - 0.10) < 1.0 / len(pg.pos)
    # same seed -> same packing
    assert np.array_equal(pack_slab(0.30, 3e-3, 3e-3, 0.5e-3, R, seed=5, method="rsa").pos, pk.pos)


def test_growth_packing_reaches_055():
    pk = pack_slab(0.55, 2.5e-3, 2.5e-3, 0.5e-3, R, seed=0, method="growth")
    assert pk.phi == pytest.approx(0.55, abs=2e-3) and pk.max_overlap_ratio < 1e-3


def test_bad_inputs_raise_value_error_naming_parameter():
    with pytest.raises(ValueError, match=r"restitution=0.*\(0, 1\]"):
        Material(3e9, 0.33, 0.0, 0.3, 1000.0)
    with pytest.raises(ValueError, match=r"restitution=1.5"):
        Material(3e9, 0.33, 1.5, 0.3, 1000.0)
    with pytest.raises(ValueError, match=r"friction=-0.1.*\[0, inf\)"):
        Material(3e9, 0.33, 0.9, -0.1, 1000.0)
    with pytest.raises(ValueError, match=r"radius=-0.0001"):
        State.from_positions([[0, 0, 0]], -1e-4, 1000.0)
    with pytest.raises(ValueError, match=r"phi=0.7.*0.6"):
        pack_slab(0.7, 3e-3, 3e-3, 0.5e-3, R)
    with pytest.raises(ValueError, match=r"phi=0.4.*0.35"):
        pack_slab(0.4, 3e-3, 3e-3, 0.5e-3, R, method="rsa")
    with pytest.raises(ValueError, match=r"radius=0.0003.*gap"):
        pack_gap(0.1, 3e-3, 0.5e-3, 3e-4)
    st = State.from_positions([[1e-3, 1e-3, 2.5e-4]], 3e-4, 1000.0)
    with pytest.raises(ValueError, match=r"radius=0.0003.*gap"):
        Simulation(SOFT, st, periodic_slab(2e-3, 2e-3, 0.5e-3), dt=1e-7)


def test_time_step_checked_against_rayleigh_time():
    tr = SOFT.rayleigh_time(R)
    st = lambda: State.from_positions([[0, 0, 1e-3]], R, 1000.0)
    dom = free_space((-1e-2,) * 3, (1e-2,) * 3)
    with pytest.raises(ValueError, match=rf"dt={1.5 * tr:.4g} s.*T_R={tr:.4g} s"):
        Simulation(SOFT, st(), dom, dt=1.5 * tr)
    with pytest.warns(TimeStepWarning, match="Rayleigh"):
        Simulation(SOFT, st(), dom, dt=0.5 * tr)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        Simulation(SOFT, st(), dom, dt=0.1 * tr)


def test_contacts_and_shear_in_a_sheared_slab():
    sim = dense_slab(seed=6, speed=0.5)
    rec = Recorder(["n_contacts", "kinetic_energy", "stress", "wall_force"])
    sim.run(400, trackers=[rec], interval=100)
    assert len(rec.records) == 4
    assert rec.series("n_contacts").min() > 0
    # the particles resist the top wall moving in +x: the force on the wall points to -x
    fx_top = rec.series("wall_force")[:, 1, 0]
    assert fx_top.mean() < 0


@pytest.mark.parametrize("target", ["sphere", "wall"])
def test_damping_window_reaches_a_pair_before_it_touches(target):
    """Spheres closing at v a gap g < v dt/2 apart are inside the step's damping window: they feel a
    repulsive normal force (the damping impulse of the half step after they touch), flag 2, and are not
    counted as a contact; with the sampled damping ('point') there is no force yet."""
    mat = Material(3e9, 0.33, 0.3, 0.3, 1000.0)
    v, dt = 0.1, 2e-9
    gap = 0.25 * v * dt
    out = {}
    for quad in ("window", "point"):
        if target == "wall":
            st = State.from_positions([[0.0, 0.0, R + gap]], R, 1000.0, vel=[[0.0, 0.0, -v]])
            dom = free_space((-40 * R,) * 2 + (0.0,), (40 * R,) * 3, bottom_wall=True)
        else:
            st = State.from_positions([[-R - gap, 0.0, 0.0], [R, 0.0, 0.0]], R, 1000.0,
                                      vel=[[v, 0.0, 0.0], [0.0, 0.0, 0.0]])
            dom = free_space((-40 * R,) * 3, (40 * R,) * 3)
        sim = Simulation(mat, st, dom, dt=dt, damping_quadrature=quad)
        flag = st.wall_flag[0, 0] if target == "wall" else st.pair_flag[0]
        push = st.force[0, 2] if target == "wall" else -st.force[0, 0]
        out[quad] = (int(flag), push, sim.outputs()["n_contacts"] + sim.outputs()["n_wall_contacts"],
                     int(st.contact_counts().sum()))
    flag, push, ncont, counts = out["window"]
    assert flag == 2 and push > 0 and ncont == 0 and counts == 0
    assert out["point"][0] == 0 and out["point"][1] == 0.0
