"""Forces re-evaluated every DEM step inside the kernel (primer.dem.StepForces) against the Python
loop they replace (one ``Simulation.step(1)`` per DEM step, the coupled driver's code until 2026-12-18),
and the record's checks."""
import math

import numpy as np
import pytest

from primer import dem
from primer.coupling.kernel import to_cartesian
from primer.coupling.lubrication import lubrication_forces
from primer.coupling.rheometer import CoupledRheometer, SuspensionCase

# R = 3 mm, so the case is small (~85 particles full disk at phi = 0.3); the lubrication cut-off raised so
# that many pairs carry the squeeze force
CASE = dict(phi=0.30, shear_rate=400.0, plate_radius=3e-3, viscosity=1e-2, cfd_dt=5e-5, t_end=1.0,
            lubrication_cutoff=0.5)
COUPLING_STEPS = 12


def follow_folds(pos, th, k, *vectors):
    """``(th_now, vectors)``: the azimuths [rad] of the particles at ``pos`` now, and the Cartesian
    ``vectors`` (each (N, 3) or None) made when they were at ``th``, turned with the particles of a sector
    of 2π/k that a list rebuild has since folded back into the wedge (a fold turns a particle by a
    multiple of 2π/k, far more than it moves in a step)."""
    alpha = 2.0 * math.pi / k
    th_now = np.arctan2(pos[:, 1], pos[:, 0])
    turn = np.rint((th_now - th) / alpha) * alpha
    folded = np.flatnonzero(turn != 0.0)
    if not folded.size:
        return th_now, vectors
    cs, sn = np.cos(turn[folded]), np.sin(turn[folded])
    out = []
    for v in vectors:
        if v is not None:
            v = v.copy()
            x, y = v[folded, 0].copy(), v[folded, 1].copy()
            v[folded, 0], v[folded, 1] = cs * x - sn * y, sn * x + cs * y
        out.append(v)
    return th_now, tuple(out)


def _python_loop(self, beta, u_new, f_drag_local, th):
    """The reference: the DEM stepped one step at a time from Python, the per-step force made with numpy."""
    c = self.case
    a = c.particle_radius
    held = self.forces if c.force_update == "held" else None
    u_cart = to_cartesian(u_new, th)
    other = self.forces - to_cartesian(f_drag_local, th)
    s = self.state
    rebuilds = self.sim.rebuilds
    for _ in range(c.coupling_interval):
        if self.multiplicity > 1 and self.sim.rebuilds != rebuilds:     # folds happen at rebuilds only
            th, (held, u_cart, other) = follow_folds(s.pos, th, self.multiplicity, held, u_cart, other)
            rebuilds = self.sim.rebuilds
        f = held.copy() if held is not None else beta[:, None] * (u_cart - s.vel) + other
        if c.lubrication:
            lubrication_forces(s.pos, s.vel, s.radius, s.nb_start, s.nb_j, c.viscosity, c.lubrication_min_gap * a,
                               c.lubrication_cutoff * a, f, self.sim.nsec, self.sim.rot, s.nb_m)
        self.sim.step(1, external_force=f)


def _run(monkeypatch, reference, **kw):
    with monkeypatch.context() as m:
        if reference:
            m.setattr(CoupledRheometer, "_dem_substeps", _python_loop)
        sim = CoupledRheometer(SuspensionCase(**(CASE | kw)))
        for _ in range(COUPLING_STEPS):
            sim.step()
    return sim


@pytest.mark.parametrize("force_update, lubrication", [("held", True), ("every_step", False), ("every_step", True)])
def test_kernel_step_forces_equal_the_python_loop_on_the_full_disk(monkeypatch, force_update, lubrication):
    """Same operations in the same order: bit-identical positions, velocities, spins and torques."""
    kernel = _run(monkeypatch, False, force_update=force_update, lubrication=lubrication)
    loop = _run(monkeypatch, True, force_update=force_update, lubrication=lubrication)
    assert kernel.sim.rebuilds > 0 and kernel.state.step == COUPLING_STEPS * kernel.case.coupling_interval
    for name in ("pos", "vel", "omg", "force", "ext_force"):
        assert np.array_equal(getattr(kernel.state, name), getattr(loop.state, name)), name
    assert [r.total_torque for r in kernel.records] == [r.total_torque for r in loop.records]


def test_kernel_step_forces_equal_the_python_loop_in_a_sector(monkeypatch):
    """In a sector the held vectors turn with the folds: the kernel turns them with the rotation table,
    the loop with cos/sin of the turn (follow_folds), so the two agree to round-off, not bit for bit.
    The tolerance 1e-9 of the largest value allows round-off grown by the contacts over 12 coupling
    steps (measured below 1e-12); a fold turned the wrong way would differ by the vector itself."""
    kw = dict(force_update="every_step", lubrication=True, sector=4)
    kernel = _run(monkeypatch, False, **kw)
    loop = _run(monkeypatch, True, **kw)
    assert kernel.sim.rebuilds > 0
    for name in ("pos", "vel", "omg"):
        a, b = getattr(kernel.state, name), getattr(loop.state, name)
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-9 * np.abs(b).max(), err_msg=name)
    t_k = np.array([r.total_torque for r in kernel.records])
    t_l = np.array([r.total_torque for r in loop.records])
    np.testing.assert_allclose(t_k, t_l, rtol=1e-9)


def test_follow_folds_turns_the_vectors_of_folded_particles_only():
    """The reference's own piece: a particle folded back into a 2π/8 wedge (turned by +α or −α) gets its
    held Cartesian vectors turned by the same angle; one that moved a little in θ keeps them."""
    k, a = 8, 2 * math.pi / 8
    th0 = np.array([0.01, a - 0.02, 0.3])
    th_now = np.array([0.01 + a, a - 0.02 - a, 0.3 + 1e-3])        # folded forward, folded back, moved
    r = 1e-3
    pos = np.column_stack([r * np.cos(th_now), r * np.sin(th_now), np.full(3, 2e-4)])
    f = np.array([[1.0, 2.0, 3.0]] * 3)
    th, (g, none) = follow_folds(pos, th0, k, f, None)
    np.testing.assert_allclose(th, np.arctan2(pos[:, 1], pos[:, 0]))
    assert none is None
    for i, turn in enumerate([a, -a, 0.0]):
        c, s = math.cos(turn), math.sin(turn)
        np.testing.assert_allclose(g[i], [c * 1 - s * 2, s * 1 + c * 2, 3.0], rtol=0, atol=1e-15)
    assert np.array_equal(f, np.array([[1.0, 2.0, 3.0]] * 3))         # the inputs are not changed


def test_step_forces_record_names_what_is_wrong():
    with pytest.raises(ValueError, match="base has shape"):
        dem.StepForces.make(np.zeros(3))
    with pytest.raises(ValueError, match="give both or neither"):
        dem.StepForces.make(np.zeros((2, 3)), drag_coefficient=np.ones(2))
    with pytest.raises(ValueError, match="must be \\(2,\\) and \\(2, 3\\)"):
        dem.StepForces.make(np.zeros((2, 3)), np.ones(3), np.zeros((2, 3)))
    with pytest.raises(ValueError, match="drag_coefficient = -1.0 kg/s"):
        dem.StepForces.make(np.zeros((2, 3)), np.array([1.0, -1.0]), np.zeros((2, 3)))
    with pytest.raises(ValueError, match="0 < h_min < h_max"):
        dem.StepForces.make(np.zeros((2, 3)), viscosity=1e-3, h_min=1e-6, h_max=1e-7)
    assert not dem.StepForces.none().active and dem.StepForces.make(np.zeros((2, 3))).active


def test_a_step_forces_record_of_the_wrong_size_is_refused():
    state = dem.State.from_positions(np.array([[0.0, 0.0, 2e-4], [1e-3, 0.0, 2e-4]]), 1e-4, 1000.0)
    mat = dem.Material(youngs_modulus=1e5, poisson_ratio=0.33, restitution=0.9, friction=0.3, density=1000.0)
    sim = dem.Simulation(mat, state, dem.rheometer_gap(3e-3, 5e-4, 1.0), 2e-6)
    with pytest.raises(ValueError, match="3 rows: it must have one per particle \\(2\\)"):
        sim.step(1, step_forces=dem.StepForces.make(np.zeros((3, 3))))
    with pytest.raises(ValueError, match="exclusive"):
        sim.step(1, external_force=np.zeros((2, 3)), step_forces=dem.StepForces.make(np.zeros((2, 3))))
    with pytest.raises(ValueError, match="h_max = 0.0001 m is not allowed with skin = 3e-05 m"):
        sim.step(1, step_forces=dem.StepForces.make(np.zeros((2, 3)), viscosity=1e-3, h_min=1e-6, h_max=1e-4))


# --- the full lubrication (pairs and walls, forces and torques) -----------------------------------

from primer.dem.lubrication import pair_lubrication, wall_lubrication   # noqa: E402
from primer.dem.step_forces import full_lubrication                      # noqa: E402
from primer.dem.walls import wall_geometry                               # noqa: E402

A = 100e-6
ETA, H_MIN, H_MAX = 1e-3, 0.01 * A, 0.5 * A
MAT = dem.Material(youngs_modulus=1e5, poisson_ratio=0.33, restitution=0.9, friction=0.3, density=1000.0)


def _crowd(domain, seed=0, omega_spin=300.0):
    """A packing (φ = 0.35) of the 0.5 mm gap of a 2 mm disk (or its sector), random velocities and spins; the
    Simulation's list (skin 0.3 a + h_max) holds every pair within the cut-off."""
    rng = np.random.default_rng(seed)
    pk = dem.pack_gap(0.35, 2e-3, 0.5e-3, A, seed=seed, sector=domain.sector or None)
    pos = pk.pos
    vel = rng.normal(0, 1e-3, (len(pos), 3))
    omg = rng.normal(0, omega_spin, (len(pos), 3))
    sim = dem.Simulation(MAT, dem.State.from_positions(pos, A, 1000.0, vel=vel, omg=omg), domain, 2e-6,
                         skin=0.3 * A + H_MAX)
    return sim


def _full(sim):
    s = sim.state
    f, t, load = np.zeros((s.n, 3)), np.zeros((s.n, 3)), np.zeros((3, 4))
    count = full_lubrication(s.pos, s.vel, s.omg, s.radius, s.nb_start, s.nb_j, s.nb_m, sim.nsec, sim.rot, sim.length,
                             sim.periodic, sim.wp, sim.wflags, ETA, H_MIN, H_MAX, f, t, load)
    return f, t, load, count


def test_full_lubrication_is_the_law_summed_over_pairs_and_walls():
    """The kernel against the laws called pair by pair and wall by wall from Python (all pairs by brute
    force, not the list: so the list is shown to hold every pair within the cut-off)."""
    sim = _crowd(dem.rheometer_gap(2e-3, 0.5e-3, 40.0))
    s = sim.state
    f, t, load, count = _full(sim)
    rf, rt, rload, pairs = np.zeros_like(f), np.zeros_like(t), np.zeros((3, 4)), 0
    for i in range(s.n):
        for j in range(i + 1, s.n):
            d = s.pos[i] - s.pos[j]
            if np.linalg.norm(d) - 2 * A >= H_MAX:
                continue
            fi, ti, tj = pair_lubrication(tuple(d), tuple(s.vel[i] - s.vel[j]), tuple(s.omg[i]), tuple(s.omg[j]),
                                          A, A, ETA, H_MIN, H_MAX)
            rf[i] += fi
            rf[j] -= fi
            rt[i] += ti
            rt[j] += tj
            pairs += 1
        for w in range(3):
            ov, nx, ny, nz, cx, cy, cz, vx, vy, vz = wall_geometry(w, *s.pos[i], A, sim.wp)
            if -ov >= H_MAX:
                continue
            fw, tw = wall_lubrication((nx, ny, nz), -ov, tuple(s.vel[i] - (vx, vy, vz)), tuple(s.omg[i]),
                                      (0.0, 0.0, 40.0 if w == 1 else 0.0), A, ETA, H_MIN, H_MAX)
            rf[i] += fw
            rt[i] += tw
            rload[w, :3] -= fw
            rload[w, 3] -= np.cross(s.pos[i], fw)[2] + tw[2]
    assert count == pairs > 10 and np.abs(rload[:, 3]).min() > 0
    scale = np.abs(rf).max()
    np.testing.assert_allclose(f, rf, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(t, rt, rtol=0, atol=1e-12 * np.abs(rt).max())
    np.testing.assert_allclose(load, rload, rtol=1e-12, atol=1e-12 * np.abs(rload).max())


def test_full_lubrication_conserves_momentum_and_dissipates():
    """Walls at rest: what the particles gain the walls lose (force, and torque about the axis, pairs
    conserving angular momentum exactly), and the power Σ F·v + T·ω is ≤ 0 (the law's −Φ)."""
    sim = _crowd(dem.rheometer_gap(2e-3, 0.5e-3, 0.0), seed=1)
    s = sim.state
    f, t, load, _ = _full(sim)
    np.testing.assert_allclose(f.sum(0) + load[:, :3].sum(0), 0.0, atol=1e-12 * np.abs(f).sum())
    lz = (np.cross(s.pos, f)[:, 2] + t[:, 2]).sum()
    assert abs(lz + load[:, 3].sum()) <= 1e-12 * (np.abs(np.cross(s.pos, f)[:, 2]).sum() + np.abs(t[:, 2]).sum())
    power = (f * s.vel).sum() + (t * s.omg).sum()
    assert power < 0


def test_full_lubrication_in_a_sector_equals_the_symmetric_full_disk():
    """A 2π/4 sector and the full disk made of its four rotated copies: every particle of the wedge gets
    the force and torque of its copy in the disk (pairs across the cuts through the rotated images, the
    torques rotated back), and the walls receive a quarter of the disk's torque about the axis."""
    import sys
    sys.path.insert(0, str(__import__("pathlib").Path(__file__).parent))
    from test_dem_sector import replicate
    k = 4
    sec = _crowd(dem.rheometer_sector(2e-3, 0.5e-3, 40.0, k), seed=2)
    s = sec.state
    disk = dem.Simulation(MAT, dem.State.from_positions(replicate(s.pos, k), A, 1000.0, vel=replicate(s.vel, k),
                                                        omg=replicate(s.omg, k)),
                          dem.rheometer_gap(2e-3, 0.5e-3, 40.0), 2e-6, skin=0.3 * A + H_MAX)
    fs, ts, ls, _ = _full(sec)
    fd, td, ld, _ = _full(disk)
    first = np.argsort(disk.state.ids)[:s.n]           # the disk's first block, in the sector's order
    by_id = np.argsort(s.ids)
    np.testing.assert_allclose(fs[by_id], fd[first], rtol=0, atol=1e-9 * np.abs(fd).max())
    np.testing.assert_allclose(ts[by_id], td[first], rtol=0, atol=1e-9 * np.abs(td).max())
    np.testing.assert_allclose(k * ls[:, 3], ld[:, 3], rtol=1e-9)


def test_full_lubrication_in_the_coupled_rheometer_loads_the_plate():
    """lubrication_model = 'full' in a coupled run: the torque the motor supplies against the top plate's
    lubrication is recorded and in the total; squeeze-only records none."""
    kw = dict(lubrication=True, force_update="held")
    full = CoupledRheometer(SuspensionCase(**(CASE | kw | dict(lubrication_model="full"))))
    squeeze = CoupledRheometer(SuspensionCase(**(CASE | kw)))
    for _ in range(4):
        rf, rs = full.step(), squeeze.step()
    assert rs.lubrication_torque == 0.0
    assert rf.lubrication_torque != 0.0
    assert rf.total_torque == rf.fluid_torque + rf.contact_torque + rf.lubrication_torque
    with pytest.raises(ValueError, match="lubrication_model = 'ful' is not allowed"):
        SuspensionCase(**(CASE | dict(lubrication_model="ful")))


def test_the_list_of_a_lubricated_run_holds_every_pair_within_the_cut_off():
    """The cut-off here is half a radius, beyond the 0.3 a skin the DEM takes for contacts alone: the
    coupled driver widens the skin by the cut-off, so after a run every pair closer than h_max (found by
    brute force) is a slot of the list (with the old skin, pairs 0.3–0.5 a apart were missing)."""
    run = CoupledRheometer(SuspensionCase(**(CASE | dict(lubrication=True))))
    for _ in range(6):
        run.step()
    s, h_max = run.state, run.case.lubrication_cutoff * run.case.particle_radius
    assert run.sim.skin == pytest.approx(0.3 * run.case.particle_radius + h_max)
    gap = np.linalg.norm(s.pos[:, None] - s.pos[None], axis=2) - s.radius[:, None] - s.radius[None]
    i, j = np.nonzero(np.triu(gap < h_max, 1))
    listed = set(zip(np.minimum(s.pair_i, s.nb_j).tolist(), np.maximum(s.pair_i, s.nb_j).tolist()))
    assert len(i) > 100 and set(zip(i.tolist(), j.tolist())) <= listed


def test_plate_films_dissipate_in_the_turning_plate_frame():
    """Walls only, the top plate turning: each particle's film power measured against the plate's own
    motion, F·(v − v_w(x − ℓn)) + T·(ω − Ω e_z) − ℓ (n × F)·Ω e_z, is ≤ 0 (the law's −Φ), and a particle
    turning rigidly with the plate feels nothing — so the kernel hands the law the plate's velocity at
    the right point and in the right frame."""
    omega = 40.0
    sim = _crowd(dem.rheometer_gap(2e-3, 0.5e-3, omega), seed=3)
    s = sim.state
    empty = np.zeros(s.n + 1, np.int64)

    def walls_only(vel, omg):
        f, t, load = np.zeros((s.n, 3)), np.zeros((s.n, 3)), np.zeros((3, 4))
        full_lubrication(s.pos, vel, omg, s.radius, empty, s.nb_j[:0], s.nb_m[:0], sim.nsec, sim.rot, sim.length,
                         sim.periodic, sim.wp, np.array([0, 1, 0, 0, 0]), ETA, H_MIN, H_MAX, f, t, load)
        return f, t
    f, t = walls_only(s.vel, s.omg)
    near = np.flatnonzero(np.linalg.norm(f, axis=1) > 0)
    assert near.size > 10
    n = np.array([0.0, 0.0, -1.0])
    lev = 0.25 * A
    x_lever = s.pos[near] - lev * n                                  # the point x − ℓn the law reads
    v_w = omega * np.column_stack([-x_lever[:, 1], x_lever[:, 0], np.zeros(near.size)])
    w_w = np.array([0.0, 0.0, omega])
    power = ((f[near] * (s.vel[near] - v_w)).sum(1) + (t[near] * (s.omg[near] - w_w)).sum(1)
             - lev * (np.cross(n, f[near]) * w_w).sum(1))
    assert np.all(power <= 1e-12 * np.abs(power).max())
    rigid_v = omega * np.column_stack([-s.pos[:, 1], s.pos[:, 0], np.zeros(s.n)])
    rigid_w = np.tile(w_w, (s.n, 1))
    f0, t0 = walls_only(rigid_v, rigid_w)
    assert np.abs(f0).max() <= 1e-12 * np.abs(f).max() and np.abs(t0).max() <= 1e-12 * np.abs(t).max()
