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
