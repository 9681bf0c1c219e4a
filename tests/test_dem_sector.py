"""Rotationally periodic sector of the rheometer gap (primer.dem.walls.rheometer_sector): the wedge
0 <= theta < 2 pi / k with particles periodic in theta must carry exactly the physics of the full disk
made of its k rotated copies.

Tolerances. The sector and the k-fold symmetric full disk do the same arithmetic up to rounding: the
full disk's replicas are rotated coordinates (rounded), the sector rotates the partner's image every
step, and the force sums run in different orders. Those ulp-level differences grow through the
contact dynamics; with contacts that start and end during the run they stay below 1e-11 (relative to
R, max |v|, max |omega|, the torque) over the runs here, so 1e-9 is asserted. A defect — a missed image,
a wrong sign of a rotation, a history not rotated at a fold — shows at 1e-4 or more. The runs start with
every particle a little smaller than the packing's radius: the packing leaves pairs and rim contacts
touching at zero overlap, where the tangential force switches on with the sign of an ulp (it is a
discontinuity of the contact model, not of the sector), which would hide the comparison.
"""
import numba
import numpy as np
import pytest

from primer.dem import Material, Simulation, State, pack_gap, rheometer_gap, rheometer_sector
from primer.dem.neighbours import build_sector_list, cell_grid, sector_fold
from primer.dem.walls import sector_rotations

r = 100e-6
PR, H = 1.0e-3, 0.5e-3
MAT = Material(youngs_modulus=5e6, poisson_ratio=0.33, restitution=0.7, friction=0.4, density=1000.0,
               rolling_friction=0.05)
DT = 0.1 * MAT.rayleigh_time(r)
TOL = 1e-9
HIST_TOL = 1e-7
"""The tangential history of a contact at its Coulomb limit is -(F_t + gamma_t v_t) / k_t with
k_t ~ sqrt(delta), and a plate overlap delta = r - (H - z) is a difference of nearly equal lengths: its
rounding is ulp(H) / delta relative, 1e-7 for a contact that has just begun, 1e-12 m deep. Histories are
compared at that level (a history left unrotated at a fold is off by the sector angle, order one)."""


def rotate(a, c, s):
    """x, y components of (..., 3) vectors rotated by the angle with cosine c, sine s."""
    b = np.array(a, float, copy=True)
    b[..., 0] = c * a[..., 0] - s * a[..., 1]
    b[..., 1] = s * a[..., 0] + c * a[..., 1]
    return b


def replicate(a, k):
    """The k rotated copies (m = 0 ... k-1, blocks of N rows) of the (N, 3) vectors ``a``."""
    rot = sector_rotations(k)
    return np.concatenate([rotate(a, *rot[m]) for m in range(k)])


def swirling_sector(k, phi=0.45, seed=3, omega=1500.0, shrink=0.985, material=MAT, gravity=(0, 0, -9.81),
                    full=True, **kw):
    """A sector packing with swirling, spinning particles and an external force, and (``full``) the
    k-fold symmetric full disk made of its rotated copies (particle i of the sector is particle i of the
    disk's first block)."""
    pk = pack_gap(phi, PR, H, r, seed=seed, sector=k, method="growth")
    n = len(pk.pos)
    rng = np.random.default_rng(seed)
    pos = pk.pos
    vel = np.column_stack([-300.0 * pos[:, 1], 300.0 * pos[:, 0], np.zeros(n)]) + rng.normal(0, 0.05, (n, 3))
    omg = rng.normal(0, 200, (n, 3))
    ext = rng.normal(0, 2e-8, (n, 3))
    sec = Simulation(material, State.from_positions(pos, shrink * r, 1000.0, vel=vel, omg=omg),
                     rheometer_sector(PR, H, omega, k), dt=DT, gravity=gravity, **kw)
    sec.step(1, external_force=ext)
    if not full:
        return sec
    disk = Simulation(material, State.from_positions(replicate(pos, k), shrink * r, 1000.0, vel=replicate(vel, k),
                                                     omg=replicate(omg, k)),
                      rheometer_gap(PR, H, omega), dt=DT, gravity=gravity, **kw)
    disk.step(1, external_force=replicate(ext, k))
    return sec, disk


def matching_copies(sec, disk, k):
    """For each sector particle, the index of the full-disk copy it stands for (folds may have rotated
    it onto another copy of particle i) and that copy's number m."""
    n = sec.state.n
    d = np.linalg.norm(disk.state.pos.reshape(k, n, 3) - sec.state.pos[None], axis=2)
    m = d.argmin(0)
    return m * n + np.arange(n), m


def rel(a, b):
    return float(np.abs(a - b).max() / max(np.abs(b).max(), 1e-300))


# ------------------------------------------------------------------------------------------- the list
@pytest.mark.parametrize("k", [3, 8, 16])
def test_sector_list_equals_brute_force_over_all_images(k):
    """Every triple (i, j, m) with |x_i - R(m alpha) x_j| < r_i + r_j + skin, j > i or (j = i,
    0 < 2m <= k), is in the list once; near the axis a pair meets several images and a particle its own."""
    rng = np.random.default_rng(k)
    n = 300
    alpha = 2 * np.pi / k
    rho = PR * np.sqrt(rng.random(n))
    rho[:20] = rng.random(20) * 3 * r            # crowd the axis, where the wedge is narrower than the cutoff
    th = rng.random(n) * alpha
    pos = np.column_stack([rho * np.cos(th), rho * np.sin(th), rng.random(n) * H])
    rad = rng.uniform(0.5, 1.0, n) * r
    skin = 0.3 * r
    dom = rheometer_sector(PR, H, 0.0, k)
    lo, hi = np.array(dom.lo), np.array(dom.hi)
    reach = 2 * rad.max() + skin
    ncell, cell = cell_grid(lo, hi, reach, (0, 0, 0))
    rot = sector_rotations(k)
    start, nbj, nbm = build_sector_list(pos, rad, skin, lo, cell, ncell, rot, reach)
    got = [(i, int(nbj[p]), int(nbm[p])) for i in range(n) for p in range(start[i], start[i + 1])]
    ref = set()
    for m in range(k):
        img = rotate(pos, *rot[m])
        dist = np.linalg.norm(pos[:, None, :] - img[None, :, :], axis=2)
        cut = rad[:, None] + rad[None, :] + skin
        for i, j in zip(*np.nonzero(dist < cut)):
            if j > i or (j == i and 0 < 2 * m <= k):
                ref.add((int(i), int(j), m))
    assert len(got) == len(set(got)) and set(got) == ref
    many = {}
    for i, j, m in ref:
        many.setdefault((i, j), set()).add(m)
    assert any(len(v) > 1 for v in many.values())                     # several images of one partner
    assert any(i == j for i, j, m in ref)                             # a particle and its own image
    keys = [nbj[start[i]:start[i + 1]] * k + nbm[start[i]:start[i + 1]] for i in range(n)]
    assert all(np.all(np.diff(row) > 0) for row in keys)               # rows sorted by (j, m)


def test_fold_brings_every_centre_into_the_wedge():
    k = 5
    rng = np.random.default_rng(0)
    pos = rng.normal(0, 1e-3, (500, 3))
    before = pos.copy()
    q = sector_fold(pos, sector_rotations(k))
    th = np.arctan2(pos[:, 1], pos[:, 0])
    assert th.min() >= -1e-15 and th.max() < 2 * np.pi / k + 1e-15
    assert np.array_equal(pos[:, 2], before[:, 2]) and np.any(q > 0) and np.all(q[q > 0] < k)
    np.testing.assert_allclose(rotate(before, *sector_rotations(k)[q].T), pos, rtol=0, atol=1e-18)


# -------------------------------------------------------------------------- the sector = the full disk
@pytest.mark.parametrize("k,gz", [(4, -9.81), (8, 30.0)])
def test_sector_follows_the_k_fold_symmetric_full_disk(k, gz):
    """The key check: gravity (toward the fixed or toward the rotating plate), a fast top plate, rolling
    resistance and an external force; particles cross the cuts and touch across them. Every sector
    particle follows its full-disk copy, the top plate torque times k is the full disk's and the stress
    is the full disk's, to round-off."""
    sec, disk = swirling_sector(k, gravity=(0, 0, gz))
    torqued = 0
    cross_contacts = 0
    crossed = set()
    worst = 0.0
    for _ in range(16):
        sec.step(40)
        disk.step(40)
        s = sec.state
        cross_contacts += int(((s.nb_m != 0) & (s.pair_flag == 1)).sum())
        idx, m = matching_copies(sec, disk, k)
        crossed |= set(np.nonzero(m)[0].tolist())
        tq_s, tq_d = sec.wall_torques()[:, 2] * k, disk.wall_torques()[:, 2]
        worst = max(worst, float(np.abs(tq_s - tq_d).max() / max(np.abs(tq_d).max(), 1e-300)))
        torqued += int(tq_d[1] != 0.0)
        for name in ("pos", "vel", "omg"):
            assert rel(getattr(s, name), getattr(disk.state, name)[idx]) < TOL, name
        # the same wall forces and contact histories (the sector's particle is in its copy's frame)
        assert rel(s.wall_force, disk.state.wall_force[idx]) < TOL
        assert np.abs(s.wall_hist - disk.state.wall_hist[idx]).max() <= HIST_TOL * np.abs(disk.state.wall_hist).max()
        np.testing.assert_allclose(sec.stress(), disk.stress(), rtol=0, atol=TOL * np.abs(disk.stress()).max())
    assert worst < TOL
    assert torqued >= 8 and sec.state.step == 641
    assert len(crossed) >= 3 and cross_contacts >= 10 and sec.rebuilds >= 5
    # what multiplies by k: the axial plate forces, the kinetic energy, the particle count; the volume
    np.testing.assert_allclose(sec.wall_forces()[:, 2] * k, disk.wall_forces()[:, 2], rtol=TOL,
                               atol=TOL * np.abs(disk.wall_forces()).max())
    assert sec.kinetic_energy() * k == pytest.approx(disk.kinetic_energy(), rel=TOL)
    assert sec.domain.replicas == k and sec.domain.volume * k == pytest.approx(disk.domain.volume, rel=1e-15)


def test_own_image_near_the_axis_matches_the_full_disk():
    """A particle close enough to the axis to touch its own images (it is pushed off the axis by them,
    and meets a neighbour's images there): the sector's self-image slot gives the forces of the full
    disk's k copies."""
    k = 4
    rho = 1.40 * r           # copies m = 1, 3 at 2 rho sin(pi/4) = 1.98 r: in contact
    pos = np.array([[rho * np.cos(0.6), rho * np.sin(0.6), 0.4 * H], [3.2 * r, 1.1 * r, 0.45 * H]])
    vel = np.array([[0.02, -0.05, 0.01], [-0.1, 0.3, 0.0]])
    omg = np.array([[100.0, -50.0, 300.0], [0.0, 20.0, -10.0]])
    kw = dict(gravity=(0, 0, -9.81), skin=0.05 * r)
    sec = Simulation(MAT, State.from_positions(pos, r, 1000.0, vel=vel, omg=omg), rheometer_sector(PR, H, 800.0, k),
                     dt=DT, **kw)
    disk = Simulation(MAT, State.from_positions(replicate(pos, k), r, 1000.0, vel=replicate(vel, k),
                                                omg=replicate(omg, k)), rheometer_gap(PR, H, 800.0), dt=DT, **kw)
    s = sec.state
    self_slots = (s.pair_i == s.nb_j) & (s.pair_flag == 1)
    assert self_slots.sum() == 1 and s.nb_m[self_slots][0] == 1
    for _ in range(10):
        sec.step(30)
        disk.step(30)
        idx, m = matching_copies(sec, disk, k)
        for name in ("pos", "vel", "omg", "force", "torque"):
            assert rel(getattr(s, name), getattr(disk.state, name)[idx]) < TOL, name
    assert sec.rebuilds >= 3 and np.abs(disk.state.pos[:, :2] - disk.state.pos[0, :2]).max() > 0


# ---------------------------------------------------------------------------------- across the cut
def angles_between(pa, pb):
    """Per particle, the rotation about z taking position pa to pb."""
    return np.arctan2(pb[:, 1], pb[:, 0]) - np.arctan2(pa[:, 1], pa[:, 0])


def rotate_each(v, ang):
    return np.stack([np.cos(ang) * v[:, 0] - np.sin(ang) * v[:, 1],
                     np.sin(ang) * v[:, 0] + np.cos(ang) * v[:, 1], v[:, 2]], 1)


def pair_on_a_plate(theta0, k, steps, skin=0.02 * r):
    """Two touching particles resting on the bottom plate, pressed together by external forces and
    sliding (with spin) in the +theta direction; the pair's centre starts at angle ``theta0``.
    Returns the simulation after ``steps`` steps, its positions and forces at the start, and the image
    codes its pair slot had."""
    c, s = np.cos(theta0), np.sin(theta0)
    rc = 0.6 * PR
    centre = np.array([rc * c, rc * s, r - 1e-8])
    t = np.array([-s, c, 0.0])                  # azimuthal direction at the centre
    e = np.array([c, s, 0.0])
    pos = np.array([centre - (r - 2e-8) * t, centre + (r - 2e-8) * t])
    vel = np.array([0.25 * t + 0.01 * e, 0.25 * t - 0.02 * e])
    z = np.array([0.0, 0.0, 1.0])
    omg = np.array([30.0 * e - 40.0 * t + 200.0 * z, -20.0 * e + 10.0 * t - 150.0 * z])
    sim = Simulation(MAT, State.from_positions(pos, r, 1000.0, vel=vel, omg=omg),
                     rheometer_sector(PR, H, 0.0, k), dt=DT, gravity=(0, 0, -9.81), skin=skin)
    pos0, f0 = sim.state.pos.copy(), sim.state.force.copy()
    # the push toward the partner, given in each particle's current frame (the set-up may have folded it)
    push = rotate_each(2e-7 * np.array([t, -t]), angles_between(pos, pos0))
    sim.step(1, external_force=push)
    codes = set()
    for _ in range(steps // 20):
        sim.step(20)
        codes |= set(sim.state.nb_m[sim.state.pair_flag == 1].tolist())
    return sim, pos0, f0, codes


def test_pair_across_the_cut_equals_the_same_pair_away_from_it():
    """Same pair, once straddling the cut theta = 0 (one particle folded to theta ~ alpha at the start,
    so the slot's partner is an image) and sliding across it (the fold at a rebuild renames the image
    code and rotates the pair and wall histories), once in the middle of the wedge. The forces at the
    start, and the whole trajectory — positions, velocities, spins, forces, wall and pair histories —
    agree after rotating each particle by the angle between the two runs; the pair stays in contact."""
    k = 6
    alpha = 2 * np.pi / k
    half = np.arcsin((r - 2e-8) / (0.6 * PR) / np.hypot(1, (r - 2e-8) / (0.6 * PR)))   # centre -> particle
    a, pa0, fa, codes_a = pair_on_a_plate(0.5 * alpha, k, 400)
    b, pb0, fb, codes_b = pair_on_a_plate(half - 0.04, k, 400)        # particle 0 starts at theta = -0.04
    assert codes_a == {0} and codes_b == {0, 1}          # the image code changed when particle 0 came back
    ang0 = angles_between(pa0, pb0)
    assert np.count_nonzero(np.abs(ang0 - ang0[1]) > 1) == 1          # at the start one of them is folded
    assert rel(fb, rotate_each(fa, ang0)) < TOL                       # the same (rotated) contact forces
    sa, sb = a.state, b.state
    ang = angles_between(sa.pos, sb.pos)
    assert abs(ang[0] - ang[1]) < 1e-9                                # both in the wedge's middle frame now
    for name in ("pos", "vel", "omg", "force", "torque"):
        assert rel(getattr(sb, name), rotate_each(getattr(sa, name), ang)) < TOL, name
    assert np.abs(sa.wall_hist[:, 0]).max() > 0
    assert rel(sb.wall_hist[:, 0], rotate_each(sa.wall_hist[:, 0], ang)) < TOL
    on_a, on_b = sa.pair_flag == 1, sb.pair_flag == 1
    assert on_a.sum() == on_b.sum() == 1 and np.abs(sa.pair_hist[on_a]).max() > 0
    assert rel(sb.pair_hist[on_b], rotate_each(sa.pair_hist[on_a], ang[:1])) < TOL
    assert b.kinetic_energy() == pytest.approx(a.kinetic_energy(), rel=TOL)


def test_angular_momentum_about_the_axis_conserved_across_the_cut():
    """Frictionless spheres in the mid-plane (no plate contact; rim forces are radial): only central
    pair forces act, so L_z = sum m (x v_y - y v_x) + I omega_z is conserved — across the cut only if the
    image's force is rotated back correctly — and a fold does not change it (L_z is invariant under a
    rotation about z)."""
    k = 5
    smooth = Material(youngs_modulus=5e6, poisson_ratio=0.33, restitution=0.7, friction=0.0, density=1000.0)
    rng = np.random.default_rng(2)
    alpha = 2 * np.pi / k
    plate = 2 * PR
    n = 25                     # a 2-D gas in the wedge at an area fraction of 0.3, images counted
    pts = []
    for _ in range(100_000):
        if len(pts) == n:
            break
        p = np.array([*(rng.random(2) * plate), 0.0])
        th, rr = np.arctan2(p[1], p[0]), np.hypot(p[0], p[1])
        if not (0 <= th < alpha and 3 * r < rr < plate - 1.2 * r):
            continue
        imgs = [rotate(np.array(pts), *sector_rotations(k)[m]) for m in range(k)] if pts else []
        if all(np.linalg.norm(im - p, axis=1).min() > 2.1 * r for im in imgs):
            pts.append(p)
    pos = np.array(pts)
    pos[:, 2] = 0.5 * H
    vel = np.column_stack([rng.normal(0, 0.6, (n, 2)), np.zeros(n)])
    vel += np.column_stack([-400 * pos[:, 1], 400 * pos[:, 0], np.zeros(n)])
    assert len(pts) == n
    sim = Simulation(smooth, State.from_positions(pos, r, 1000.0, vel=vel), rheometer_sector(plate, H, 0.0, k),
                     dt=DT, skin=0.1 * r)
    s = sim.state

    def lz():
        return float((s.mass * (s.pos[:, 0] * s.vel[:, 1] - s.pos[:, 1] * s.vel[:, 0])).sum()
                     + (s.inertia * s.omg[:, 2]).sum())

    scale = float((s.mass * np.hypot(s.pos[:, 0], s.pos[:, 1]) * np.linalg.norm(s.vel, axis=1)).sum())
    l0 = lz()
    cross = 0
    ke = []
    for _ in range(120):
        sim.step(10)
        cross += int(((s.nb_m != 0) & (s.pair_flag == 1)).sum())
        assert abs(lz() - l0) < 1e-12 * scale
        ke.append(sim.kinetic_energy())
    assert cross >= 5 and sim.rebuilds >= 5 and np.all(s.wall_flag[:, :2] == 0)
    assert ke[-1] < ke[0]                             # dissipative contacts (e = 0.7)


# ------------------------------------------------------------------------------- restarts, threads
def test_sector_checkpoint_restart_bit_identical(tmp_path):
    ref = swirling_sector(4, full=False)
    ref.step(300)
    a = swirling_sector(4, full=False)
    a.step(120)
    b = Simulation(MAT, State.load(a.save(tmp_path / "ck.npz")), a.domain, dt=DT, gravity=(0, 0, -9.81))
    b.step(180)
    assert b.state.step == ref.state.step and ref.rebuilds >= 3
    for name in ("pos", "vel", "omg", "force", "torque", "wall_hist", "pair_hist", "nb_j", "nb_m", "ext_force"):
        assert np.array_equal(getattr(b.state, name), getattr(ref.state, name)), name


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs 2 numba threads")
def test_sector_one_and_two_threads_bit_identical():
    res = []
    for threads in (1, 2):
        numba.set_num_threads(threads)
        try:
            sim = swirling_sector(8, full=False, min_parallel_n=0)
            sim.step(300)
        finally:
            numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
        res.append([getattr(sim.state, n).copy() for n in ("pos", "vel", "omg", "pair_hist", "wall_hist")])
    assert all(np.array_equal(x, y) for x, y in zip(*res))


# ----------------------------------------------------------------------------------- packing, input
@pytest.mark.parametrize("k,phi,method", [(3, 0.25, "rsa"), (8, 0.45, "growth")])
def test_sector_packing_reaches_phi_without_overlap_across_the_cut(k, phi, method):
    pk = pack_gap(phi, PR, H, r, seed=1, sector=k, method=method)
    n = len(pk.pos)
    vol = np.pi * PR**2 * H / k
    assert pk.phi == pytest.approx(n * 4 / 3 * np.pi * r**3 / vol) and abs(pk.phi - phi) < 4 / 3 * np.pi * r**3 / vol
    th = np.arctan2(pk.pos[:, 1], pk.pos[:, 0])
    assert th.min() >= -1e-15 and th.max() < 2 * np.pi / k
    # the full disk of the k copies: the smallest gap between any two spheres, images counted
    disk = replicate(pk.pos, k)
    d = np.linalg.norm(disk[:, None] - disk[None], axis=2) + np.eye(len(disk)) * 1e9
    worst = max(0.0, 2 * r - d.min())
    assert worst <= 1e-3 * r + 1e-18 and pk.max_overlap_ratio == pytest.approx(worst / (2 * r), abs=1e-12)
    assert np.all(np.hypot(disk[:, 0], disk[:, 1]) <= PR - r + 1e-15)
    assert np.all((disk[:, 2] >= r - 1e-15) & (disk[:, 2] <= H - r + 1e-15))


def test_sector_inputs_validated():
    for bad in (2, 0, 128, 3.5, True, "4"):
        with pytest.raises(ValueError, match=r"k=.*allowed range"):
            rheometer_sector(PR, H, 1.0, bad)
        with pytest.raises(ValueError, match=r"sector=.*allowed range"):
            pack_gap(0.2, PR, H, r, sector=bad)
    st = State.from_positions([[0.5 * PR, 0.1 * PR, 0.5 * H]], r, 1000.0)
    with pytest.raises(ValueError, match=r"gravity=.*allowed range"):
        Simulation(MAT, st, rheometer_sector(PR, H, 1.0, 4), dt=DT, gravity=(1.0, 0, -9.81))
    dom = rheometer_sector(PR, H, 1.0, 6)
    assert dom.replicas == 6 and dom.sector_angle == pytest.approx(np.pi / 3)
    assert rheometer_gap(PR, H).replicas == 1


def test_a_state_moved_to_another_domain_gets_a_new_list():
    """A state whose list was built in a 2π/4 sector (slots with image codes), handed to a Simulation of
    the full disk, would have its slots read as plain pairs (partners a quarter turn away taken as
    neighbours, real neighbours missed): the list is rebuilt for the new domain, so the run behaves as a
    fresh one. Without the rebuild the full disk stopped with a runaway overlap 2 steps later (measured
    before the fix); a state handed to a Simulation of the domain it was built for keeps its list."""
    sec = swirling_sector(4, full=False)
    sec.step(20)
    state = sec.state
    assert state.nb_m.size > 0 and np.any(state.nb_m != 0)
    fresh = State.from_positions(state.pos, state.radius, 1000.0, vel=state.vel, omg=state.omg)
    disk = Simulation(MAT, state, rheometer_gap(PR, H, 1500.0), dt=DT, gravity=(0, 0, -9.81))
    ref = Simulation(MAT, fresh, rheometer_gap(PR, H, 1500.0), dt=DT, gravity=(0, 0, -9.81))
    assert state.nb_m.size == 0 and state.meta["list_for"]["sector"] == 0
    np.testing.assert_array_equal(state.nb_j, ref.state.nb_j)
    disk.step(200)
    ref.step(200)
    assert disk.max_overlap_ratio() < 0.05   # the runaway stops at 0.1 (overlap_limit); a healthy run stays well below 0.01
    # a Simulation of the domain the list was built for keeps the list it finds
    again = Simulation(MAT, ref.state, rheometer_gap(PR, H, 1500.0), dt=DT, gravity=(0, 0, -9.81))
    assert again.state.nb_j is ref.state.nb_j
