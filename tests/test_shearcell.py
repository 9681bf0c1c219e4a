"""The Stokes-limit Lees–Edwards shear cell (primer.shearcell): its box, pair search, contact, solver."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from primer.dem.lubrication import pair_lubrication, pair_squeeze_resistance
from primer.shearcell import LeesEdwardsBox, ShearCell, ShearCellParameters, pack_periodic
from primer.shearcell.contact import advance_stretch, spring_contact
from primer.shearcell.hydro import PAIR_BLOCKS, apply_resistance, no_walls, pair_table
from primer.shearcell.lees_edwards import pairs_within, wrap

A = 1e-4      # the smaller radius [m]


def _brute_pairs(pos, radius, lengths, offset, gap_cut):
    """Every pair's nearest Lees–Edwards image, by trying the images n_x L_x + n_y δ, n_y L_y, n_z L_z
    with n_y, n_z in {-1, 0, 1} and n_x in {-2 … 2} (the slid layer may need one more period in x)."""
    i, j = np.triu_indices(len(pos), 1)
    shifts = np.array([[nx * lengths[0] + ny * offset, ny * lengths[1], nz * lengths[2]]
                       for nx in range(-2, 3) for ny in (-1, 0, 1) for nz in (-1, 0, 1)])
    d = (pos[i] - pos[j])[:, None, :] - shifts[None, :, :]
    dist = np.linalg.norm(d, axis=2)
    k = dist.argmin(axis=1)
    best = d[np.arange(len(i)), k]
    near = dist[np.arange(len(i)), k] - radius[i] - radius[j] < gap_cut
    return {(int(a), int(b)): dd for a, b, dd in zip(i[near], j[near], best[near])}


@pytest.mark.parametrize("strain", [0.0, 0.13, 0.5, 0.77, 1.4])
def test_pair_search_finds_the_nearest_sliding_image(strain):
    rng = np.random.default_rng(3)
    lengths = np.array([17.0, 16.0, 18.0]) * A
    box = LeesEdwardsBox(tuple(lengths), 1.0)
    pos = rng.random((200, 3)) * lengths
    radius = np.where(rng.random(200) < 0.5, A, 1.4 * A)
    offset = box.offset(strain)
    first, second, d = pairs_within(pos, radius, box, offset, 0.5 * A)
    got = {(int(i), int(j)): dd for i, j, dd in zip(first, second, d)}
    want = _brute_pairs(pos, radius, lengths, offset, 0.5 * A)
    assert set(got) == set(want)
    for k in want:
        np.testing.assert_allclose(got[k], want[k], atol=1e-12 * A)


def test_wrap_moves_a_particle_to_its_own_image():
    lengths = np.array([10.0, 10.0, 10.0]) * A
    box = LeesEdwardsBox(tuple(lengths), 2.0)
    offset = box.offset(0.37)
    pos = np.array([[3.0, 10.4, 2.0], [5.0, 5.0, 5.0]]) * A
    other = pos[1].copy()
    before = _brute_pairs(pos, np.full(2, A), lengths, offset, np.inf)[(0, 1)]
    wrap(pos, lengths, offset)
    assert 0 <= pos[0, 1] < lengths[1]
    np.testing.assert_allclose(pos[0], [(3.0 - offset / A) % 10.0 * A, 0.4 * A, 2.0 * A], atol=1e-15)
    np.testing.assert_array_equal(pos[1], other)
    after = _brute_pairs(pos, np.full(2, A), lengths, offset, np.inf)[(0, 1)]
    np.testing.assert_allclose(after, before, atol=1e-15)


def _params(**kw):
    return ShearCellParameters.scaled(A, **kw)


def test_two_spheres_on_the_compression_axis_follow_the_models_exact_mobility():
    """Two equal spheres in the shear: the normal relative velocity of the model is exactly
    u∞_n ζ/(ζ + 2 A_sq(h)) (the normal mode decouples from the tangential ones), solved to CG tolerance."""
    p = _params()
    lengths = (30 * A, 30 * A, 30 * A)
    box = LeesEdwardsBox(lengths, p.shear_rate)
    for h in (0.3 * A, 0.05 * A, 0.01 * A, 0.002 * A):
        r = 2 * A + h
        n = np.array([1.0, -1.0, 0.0]) / math.sqrt(2)     # the compression axis of u = γ̇ y e_x
        centre = np.array(lengths) / 2
        pos = np.array([centre + 0.5 * r * n, centre - 0.5 * r * n])
        cell = ShearCell(pos, A, box, p)
        cell.step()
        u_inf = p.shear_rate * (r * n[1]) * n[0]             # (γ̇ d_y e_x)·n
        zeta = 6 * math.pi * p.viscosity * A
        a_sq = pair_squeeze_resistance(p.viscosity, A, A, h)
        vel = cell.vel[np.argsort(cell.ids)]        # rows in the order given (the cell sorts them)
        rel = (vel[0] - vel[1]) @ n + u_inf
        assert rel == pytest.approx(u_inf * zeta / (zeta + 2 * a_sq), rel=1e-7)


def test_a_pair_across_the_sliding_face_moves_as_inside_the_box():
    """The same pair placed inside the box and straddling y = L_y (its partner an image slid by δ) gets the
    same fluctuation velocities, spins and stress: nothing is special at the sliding boundary."""
    p = _params(friction=0.5)
    lengths = (20 * A, 20 * A, 20 * A)
    box = LeesEdwardsBox(lengths, p.shear_rate)
    d = np.array([0.9, 1.7, 0.4]) * A          # i − j, overlapping slightly? |d| = 1.96 a < 2 a: in contact
    inside = np.array([[8.0, 10.0, 5.0], [8.0, 10.0, 5.0]]) * A
    inside[0] += d
    strain = 0.3
    offset = box.offset(strain)
    across = np.array([[8.0, 0.5, 5.0], [0.0, 0.0, 5.0]]) * A
    across[0] = across[0]
    # j sits just below y = L_y; its image above the box is at y_j - L_y, x_j - δ
    across[1] = across[0] - d + np.array([offset, lengths[1], 0.0])
    runs = []
    for pos in (inside, across):
        cell = ShearCell(pos, A, box, p, strain=strain)
        for _ in range(3):
            rec = cell.step()
        back = np.argsort(cell.ids)
        runs.append((cell.vel[back], cell.omg[back], rec))
    np.testing.assert_allclose(runs[0][0], runs[1][0], rtol=1e-6, atol=1e-12)
    np.testing.assert_allclose(runs[0][1], runs[1][1], rtol=1e-6, atol=1e-9)
    assert runs[0][2].contacts == runs[1][2].contacts == 1
    assert runs[0][2].lubrication == pytest.approx(runs[1][2].lubrication, rel=1e-6)
    assert runs[0][2].contact == pytest.approx(runs[1][2].contact, rel=1e-6)


@pytest.fixture(scope="module")
def sheared_cell():
    pk = pack_periodic(0.35, 300, A, seed=2)
    p = _params(friction=0.5, cg_rtol=1e-11)
    cell = ShearCell(pk.pos, pk.radius, LeesEdwardsBox((pk.length,) * 3, p.shear_rate), p)
    cell.run(0.3)
    return cell


def test_force_free_particles_carry_no_net_drag(sheared_cell):
    """Every pair force is equal and opposite, so the one-body drags sum to zero: Σ 6πη a_i u'_i = 0 —
    momentum is exchanged only between particles, also through the sliding faces (to the CG tolerance of
    1e-11: a lost image force would leave a net drag of the order of one pair force)."""
    c = sheared_cell
    drag = (6 * math.pi * c.params.viscosity * c.radius[:, None] * c.vel).sum(0)
    scale = (6 * math.pi * c.params.viscosity * c.radius[:, None] * np.abs(c.vel)).sum(0)
    assert np.all(np.abs(drag) <= 1e-8 * scale)


def test_the_solve_is_the_force_balance(sheared_cell):
    """R u' equals the right-hand side rebuilt independently from pair_lubrication and the contacts."""
    c = sheared_cell
    p = c.params
    first, second, d = pairs_within(c.pos, c.radius, c.box, c.box.offset(c.strain), p.h_max)
    normals, coef = pair_table(first, second, d, c.radius, p.viscosity, p.h_min, p.h_max)
    x = np.random.default_rng(0).standard_normal(6 * c.n) * 1e-4
    out = np.empty_like(x)
    acc = np.empty((PAIR_BLOCKS + 1, c.n, 6))
    apply_resistance(x, (first, second, d, normals, coef), no_walls(), c.radius, p.viscosity, out, acc)
    v, w = x[:3 * c.n].reshape(-1, 3), x[3 * c.n:].reshape(-1, 3)
    f = 6 * math.pi * p.viscosity * c.radius[:, None] * v
    t = 8 * math.pi * p.viscosity * c.radius[:, None] ** 3 * w
    for i, j, dd in zip(first, second, d):
        fi, ti, tj = pair_lubrication(tuple(dd), tuple(v[i] - v[j]), tuple(w[i]), tuple(w[j]), c.radius[i],
                                      c.radius[j], p.viscosity, p.h_min, p.h_max)
        f[i] -= fi
        f[j] += fi
        t[i] -= ti
        t[j] -= tj
    np.testing.assert_allclose(out, np.concatenate([f.ravel(), t.ravel()]), rtol=1e-10, atol=1e-22)
    # R is symmetric positive definite
    y = np.random.default_rng(1).standard_normal(6 * c.n) * 1e-4
    ry = np.empty_like(y)
    apply_resistance(y, (first, second, d, normals, coef), no_walls(), c.radius, p.viscosity, ry, acc)
    assert x @ ry == pytest.approx(y @ out, rel=1e-10)
    assert x @ out > 0


def test_far_apart_spheres_give_einsteins_viscosity():
    p = _params()
    box = LeesEdwardsBox((30 * A, 30 * A, 30 * A), p.shear_rate)
    cell = ShearCell(np.array([[5, 5, 5], [20, 20, 20]]) * A, A, box, p)
    rec = cell.step()
    assert rec.lubrication == 0.0 and rec.contact == 0.0
    assert rec.total / (p.viscosity * p.shear_rate) == pytest.approx(1 + 2.5 * cell.phi, rel=1e-14)
    np.testing.assert_allclose(cell.vel, 0.0, atol=1e-30)


def test_a_tighter_solve_changes_the_stress_by_less_than_its_tolerance():
    pk = pack_periodic(0.4, 300, A, seed=5)
    out = []
    for rtol in (1e-8, 1e-11):
        p = _params(cg_rtol=rtol)
        cell = ShearCell(pk.pos, pk.radius, LeesEdwardsBox((pk.length,) * 3, p.shear_rate), p)
        cell.run(0.05)
        out.append(cell.records[-1].total)
    assert out[0] == pytest.approx(out[1], rel=1e-6)


@settings(max_examples=60, deadline=None)
@given(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1), st.floats(0.001, 0.05), st.just(0.0) | st.floats(0.01, 1),
       st.floats(-3, 3), st.floats(-3, 3), st.floats(-3, 3))
def test_stretch_stays_tangent_and_on_the_cone(nx, ny, nz, overlap, mu, vx, vy, vz):
    nrm = math.sqrt(nx * nx + ny * ny + nz * nz)
    if nrm < 1e-3:
        return
    n = np.array([nx, ny, nz]) / nrm
    d = tuple((2 * A - overlap * A) * n)
    kn, kt = 1.0, 2 / 7
    s = advance_stretch(d, A, A, (0.3 * A, -0.2 * A, 0.1 * A), (vx * A, vy * A, vz * A), (1.0, 0.0, 2.0),
                        (0.0, -1.0, 0.5), 0.1, kn, kt, mu)
    s = np.array(s)
    assert abs(s @ n) <= 1e-12 * A
    assert np.linalg.norm(s) <= mu * kn * overlap * A / kt * (1 + 1e-12)
    f, ti, tj = spring_contact(d, A, A, tuple(s), kn, kt, mu)
    f = np.array(f)
    # the normal part is the spring, the tangential part on the cone; torques −r n × F on both (equal radii)
    assert f @ n == pytest.approx(kn * overlap * A, rel=1e-9)
    assert np.linalg.norm(f - (f @ n) * n) <= mu * kn * overlap * A * (1 + 1e-9) + 1e-12 * kn * A
    np.testing.assert_allclose(ti, -A * np.cross(n, f), rtol=1e-9, atol=1e-12 * kn * A * A)
    np.testing.assert_allclose(ti, tj, rtol=1e-12, atol=0)


def test_bad_parameters_are_refused_by_name():
    with pytest.raises(ValueError, match="viscosity"):
        ShearCellParameters.scaled(A, viscosity=0.0)
    with pytest.raises(ValueError, match="h_min"):
        ShearCellParameters.scaled(A, h_min=0.6, h_max=0.5)
    with pytest.raises(ValueError, match="friction"):
        ShearCellParameters.scaled(A, friction=-1)
    with pytest.raises(ValueError, match="strain_step"):
        ShearCellParameters.scaled(A, strain_step=0.5)
    with pytest.raises(ValueError, match="box.lengths"):
        p = ShearCellParameters.scaled(A)
        ShearCell(np.array([[1, 1, 1], [5, 5, 5]]) * A, A, LeesEdwardsBox((10 * A,) * 3, p.shear_rate), p)
    with pytest.raises(ValueError, match="phi"):
        pack_periodic(0.7, 100, A)
    with pytest.raises(ValueError, match="lengths"):
        LeesEdwardsBox((1.0, -1.0, 1.0), 1.0)


def test_packing_has_no_overlap_and_the_volume_fraction_asked():
    pk = pack_periodic(0.5, 200, A, seed=4)
    vol = (4 / 3 * np.pi * pk.radius**3).sum()
    assert vol / pk.length**3 == pytest.approx(0.5, rel=1e-12)
    box = LeesEdwardsBox((pk.length,) * 3, 1.0)
    first, second, d = pairs_within(pk.pos, pk.radius, box, 0.0, 0.0)
    gaps = np.linalg.norm(d, axis=1) - pk.radius[first] - pk.radius[second]
    assert gaps.size == 0 or gaps.min() > -2e-3 * A
    assert np.isclose(pk.radius, 1.4 * A).sum() == round(200 / (1 + 1.4**3))


def test_the_kept_list_holds_every_pair_a_fresh_search_finds():
    """Between builds the list (unwrapped centres, images kept, the slide growing) gives, at every step,
    exactly the pairs within h_max and the separations that a fresh search of the wrapped centres gives."""
    pk = pack_periodic(0.4, 300, A, seed=7)
    p = _params(friction=0.5, strain_step=5e-3)
    cell = ShearCell(pk.pos, pk.radius, LeesEdwardsBox((pk.length,) * 3, p.shear_rate), p)
    def by_id(ids, first, second, d):
        # keyed by the original numbering (a build re-sorts the rows); d flips with the order
        out = {}
        for i, j, dd in zip(ids[first], ids[second], d):
            out[(int(i), int(j)) if i < j else (int(j), int(i))] = dd if i < j else -dd
        return out

    for _ in range(120):
        wrapped, ids, radius = cell.wrapped_positions(), cell.ids.copy(), cell.radius.copy()
        cell.step()
        got = by_id(cell.ids, *cell.last_pairs)
        want = by_id(ids, *pairs_within(wrapped, radius, cell.box, cell.box.offset(cell.strain - p.strain_step),
                                        p.h_max))
        assert set(got) == set(want)
        for k in want:
            np.testing.assert_allclose(got[k], want[k], rtol=0, atol=1e-9 * A)
    assert cell.rebuilds >= 3


class _Synthetic(ShearCell):
    """A cell whose step emits a prescribed η_r(γ) plus white noise (tests the verdict's logic alone)."""

    signal = staticmethod(lambda g: 2.0)
    noise = 0.02

    def step(self):
        from primer.shearcell.cell import CellRecord
        eg = self.params.viscosity * self.params.shear_rate
        value = (self.signal(self.strain) + self.noise * self._rng.standard_normal()) * eg
        rec = CellRecord(strain=self.strain, fluid=eg, one_body=0.0, lubrication=value - eg, contact=0.0, n1=0.0,
                         n2=0.0, pressure=0.0, contacts=0, max_overlap=0.0, cg_iterations=0)
        self.records.append(rec)
        self.strain += self.params.strain_step
        return rec


def _synthetic(signal, seed=0):
    p = _params(strain_step=0.01)
    cell = _Synthetic(np.array([[1, 1, 1], [9, 9, 9]]) * A, A, LeesEdwardsBox((20 * A,) * 3, p.shear_rate), p)
    cell._rng = np.random.default_rng(seed)
    cell.signal = signal
    return cell


def test_the_steady_verdict_is_tested_twice_as_long():
    """A series found steady at strain S is sheared on to 2S and called verified only if the added half
    agrees within two standard errors; a slow relaxation's early verdict is refused and the search goes on;
    a run capped before 2S is not called verified."""
    flat = _synthetic(lambda g: 2.0).run_to_steady_state(2.0, 40.0, rtol=0.01)
    assert flat["steady"] and flat["verified"] and flat["strain"] == pytest.approx(2 * flat["steady_at"])
    assert flat["eta_r"] == pytest.approx(2.0, abs=3 * flat["standard_error"])
    # relaxing over 6 strain units by 4 % of the value: the first window may look flat, the doubled run not
    slow = _synthetic(lambda g: 2.0 + 0.08 * np.exp(-g / 6.0), seed=3).run_to_steady_state(2.0, 200.0, rtol=0.01)
    assert slow["verified"] and slow["strain"] > 12.0
    assert slow["eta_r"] == pytest.approx(2.0, abs=max(3 * slow["standard_error"], 0.01))
    capped = _synthetic(lambda g: 2.0).run_to_steady_state(2.0, 3.0, rtol=0.01)
    assert capped["verified"] is False
    from primer.shearcell.study import CellCase
    with pytest.raises(ValueError, match="max_strain"):
        CellCase(phi=0.3, min_strain=5.0, max_strain=2.0)
    with pytest.raises(ValueError, match="n = 2.5"):
        CellCase(phi=0.3, n=2.5)


def test_a_case_runs_from_its_description():
    from primer.shearcell.study import CellCase, run_case
    res = run_case(CellCase(phi=0.3, n=300, min_strain=0.5, max_strain=0.5), keep_series=50)
    assert res["steps"] == 250 and len(res["series_eta_r"]) <= 50
    total = sum(res["parts"][k]["mean"] for k in ("fluid", "one_body", "lubrication", "contact"))
    assert res["eta_r"] == pytest.approx(total, rel=1e-2)       # the same window, up to the batches dropped
    assert res["parts"]["one_body"]["mean"] == pytest.approx(2.5 * 0.3, rel=1e-9)


def test_implicit_springs_relax_an_overlap_at_the_backward_euler_rate_for_any_step():
    """Two touching spheres on a line along z (the shear gives them no relative motion): each step the
    overlap shrinks by exactly 1/(1 + 2 k_n Δt/(6πηa + 2 A_sq(h_min))) — linearly implicit Euler of the
    overdamped spring — monotonically also for steps far beyond where explicit Euler would overshoot
    (2 k_n Δt/(ζ + 2A) = 6 here: explicit, the overlap would become a gap five times as large)."""
    from dataclasses import replace
    p = _params(stiffness=1e5, strain_step=1e-3)
    box = LeesEdwardsBox((20 * A,) * 3, p.shear_rate)
    pos = np.array([[10, 10, 10 - 0.995], [10, 10, 10 + 0.995]]) * A         # overlap 0.01 a
    zeta = 6 * math.pi * p.viscosity * A
    a_sq = pair_squeeze_resistance(p.viscosity, A, A, p.h_min)
    big = 3.0 * (zeta + 2 * a_sq) / p.normal_stiffness * p.shear_rate
    for step in (1e-3, big):
        cell = ShearCell(pos, A, box, replace(p, strain_step=step))
        overlaps = [0.01 * A]
        for _ in range(4):
            cell.step()
            overlaps.append(2 * A - np.linalg.norm(cell.pos[0] - cell.pos[1]))
        factor = 1 / (1 + 2 * p.normal_stiffness * cell.dt / (zeta + 2 * a_sq))
        np.testing.assert_allclose(np.array(overlaps[1:]) / np.array(overlaps[:-1]), factor, rtol=1e-6)
    assert factor == pytest.approx(1 / 7)


def test_a_sticking_contact_is_implicit_in_its_tangential_spring():
    """Two touching spheres sheared past each other with friction: after one step from zero stretch the
    stretch is exactly the tangential motion of the contact points that the solve produced,
    v_t Δt with v_t = (I − nn)(v_i − v_j) − (a ω_i + a ω_j) × n (affine part included) — the spring force the
    implicit solve assumed — and it is smaller than the unresisted slide γ̇ d_y Δt; a step 100× longer
    still leaves the stretch on the Coulomb cone."""
    from dataclasses import replace
    p = _params(friction=1.0, stiffness=1e4, strain_step=1e-3)
    box = LeesEdwardsBox((20 * A,) * 3, p.shear_rate)
    d = np.array([0.0, 1.99, 0.0]) * A                  # i above j: the shear slides them along x
    pos = np.array([[10, 10, 10], [10, 10, 10]]) * A
    pos[0] += d / 2
    pos[1] -= d / 2
    for step in (1e-3, 0.1):
        cell = ShearCell(pos, A, box, replace(p, strain_step=step))
        cell.step()
        back = np.argsort(cell.ids)
        v, w = cell.vel[back], cell.omg[back] + np.array([0.0, 0.0, -0.5 * p.shear_rate])
        n = d / np.linalg.norm(d)
        dv = v[0] - v[1] + np.array([p.shear_rate * d[1], 0.0, 0.0])
        vt = dv - (dv @ n) * n - np.cross(A * w[0] + A * w[1], n)
        stretch = cell._slot_stretch[np.abs(cell._slot_stretch).sum(1) > 0]
        assert stretch.shape == (1, 3)
        ids = cell.ids[cell._list[0]][np.abs(cell._slot_stretch).sum(1) > 0]
        sign = 1.0 if ids[0] == 0 else -1.0             # the slot's first member may be the other sphere
        cap = p.friction * p.normal_stiffness * 0.01 * A / p.tangential_stiffness
        assert np.linalg.norm(stretch[0]) <= cap * (1 + 1e-12)
        if step == 1e-3:
            np.testing.assert_allclose(sign * stretch[0], vt * cell.dt, rtol=1e-6, atol=1e-12 * A)
            assert abs(stretch[0, 0]) < 1.99 * A * step      # resisted by the spring


def test_results_do_not_depend_on_the_thread_count():
    pk = pack_periodic(0.45, 400, A, seed=8)
    out = []
    for threads in (1, 2):
        p = _params(friction=1.0)
        cell = ShearCell(pk.pos, pk.radius, LeesEdwardsBox((pk.length,) * 3, p.shear_rate), p, threads=threads)
        cell.run(0.04)
        out.append((cell.pos.copy(), cell.vel.copy(), [r.total for r in cell.records]))
    np.testing.assert_array_equal(out[0][0], out[1][0])
    np.testing.assert_array_equal(out[0][1], out[1][1])
    assert out[0][2] == out[1][2]


def _pair_ode_velocity(d, p):
    """Relative velocity of two equal spheres at separation d in the shear, by the model's two-body
    force balance built independently: the 12×12 resistance from pair_lubrication probed with unit
    motions plus the drag, solved by numpy."""
    def lub(x):
        v1, w1, v2, w2 = x[0:3], x[3:6], x[6:9], x[9:12]
        f, t1, t2 = pair_lubrication(tuple(d), tuple(v1 - v2), tuple(w1), tuple(w2), A, A, p.viscosity, p.h_min,
                                     p.h_max)
        return np.concatenate([f, t1, -np.array(f), t2])
    drag = np.tile([6 * math.pi * p.viscosity * A] * 3 + [8 * math.pi * p.viscosity * A**3] * 3, 2)
    r = np.diag(drag) - np.column_stack([lub(e) for e in np.eye(12)])
    g = p.shear_rate
    affine = np.zeros(12)
    affine[0] = g * d[1]          # particle 1 moves at γ̇ d_y relative to particle 2 (put at rest)
    affine[5] = affine[11] = -0.5 * g
    rhs = lub(affine)
    u = np.linalg.solve(r, rhs)
    return u[0:3] - u[6:9] + np.array([g * d[1], 0.0, 0.0])


def test_a_pair_passing_in_the_shear_follows_the_two_body_ode_at_first_order():
    """Two spheres on neighbouring streamlines approach, slide past each other under the lubrication and
    separate. The cell's trajectory of their separation against the same model's two-body ODE integrated
    by scipy (RK45, rtol 1e-10): Euler, so the error at the end halves with the strain step (order
    0.8–1.3 accepted; the bound on its size, 0.05 a at Δγ = 1e-3, is about twice what it is)."""
    from scipy.integrate import solve_ivp
    p = _params(strain_step=2e-3)
    box = LeesEdwardsBox((30 * A,) * 3, p.shear_rate)
    d0 = np.array([-5.0, 0.8, 0.3]) * A
    strain = 10.0
    ref = solve_ivp(lambda t, d: _pair_ode_velocity(d, p), (0, strain), d0, rtol=1e-10, atol=1e-10 * A)
    gap_min = min(np.linalg.norm(ref.y[:, k]) - 2 * A for k in range(ref.y.shape[1]))
    assert gap_min < 0.1 * A                       # the pair came close: the lubrication acted
    errors = []
    for step in (2e-3, 1e-3):
        centre = np.array([15.0, 15.0, 15.0]) * A
        cell = ShearCell(np.array([centre + d0 / 2, centre - d0 / 2]), A, box, _params(strain_step=step))
        cell.run(strain)
        back = np.argsort(cell.ids)
        pos = cell.pos[back]
        d = pos[0] - pos[1]
        d -= 30 * A * np.round(d / (30 * A))          # the nearest image (a build wraps the centres)
        errors.append(np.linalg.norm(d - ref.y[:, -1]) / A)
    assert errors[1] < 0.05
    order = math.log2(errors[0] / errors[1])
    assert 0.8 < order < 1.3, (errors, order)
