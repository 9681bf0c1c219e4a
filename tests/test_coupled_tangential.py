"""The coupled rheometer's choice of the DEM's tangential sub-model (``SuspensionCase.tangential``): the
case passes it to the particles and their walls, refuses an unknown one by name, and the power budget books
the elastic-force history's spring energy as the displacement history's (the same spring, stored as its
force); the power budget on a steady case with it is in tests/test_coupling_budgets.py."""
import numpy as np
import pytest

from primer.coupling import budgets as B
from primer.coupling.rheometer import CoupledRheometer, SuspensionCase
from primer.dem.submodels.tangential import TANGENTIAL_FORCE, TANGENTIAL_MIDPOINT

SMALL = dict(phi=0.10, shear_rate=400.0, plate_radius=3e-3, viscosity=1e-2, cfd_dt=1e-4, t_end=1.0)


def test_the_case_chooses_the_tangential_model_of_pairs_and_walls():
    default = CoupledRheometer(SuspensionCase(**SMALL)).sim
    force = CoupledRheometer(SuspensionCase(**(SMALL | dict(tangential="history_force", wall_friction=0.1)))).sim
    assert default.model.tangential == TANGENTIAL_MIDPOINT and default.wall_model.tangential == TANGENTIAL_MIDPOINT
    assert force.model.tangential == TANGENTIAL_FORCE and force.wall_model.tangential == TANGENTIAL_FORCE
    assert force.wall_model.friction == 0.1 and force.model.friction == SuspensionCase().friction
    with pytest.raises(ValueError, match=r"tangential = 'mindlin' is not allowed: use one of \('history', "):
        SuspensionCase(tangential="mindlin")
    with pytest.raises(ValueError, match="tangential = 3 is not allowed"):
        SuspensionCase(tangential=3)


def test_spring_energy_of_a_force_history_is_that_of_the_same_displacement():
    """A state with pair and wall contacts (the small case after 4 strain units), its displacement
    histories ξ rewritten as the elastic forces s = -k_t ξ of ``history_force``: the elastic energy must not
    change (to round-off), and its tangential part must be a real share of it (else the test would see
    nothing)."""
    rheo = CoupledRheometer(SuspensionCase(**SMALL))
    rheo.run(t_end=0.01)
    sim = rheo.sim
    s = sim.state
    assert (s.pair_flag == 1).sum() > 10 and (s.wall_flag == 1).sum() > 2
    before = B.elastic_energy(sim)
    hist = s.pair_hist.copy()
    s.pair_hist[:, :3] = 0.0
    normal = B.elastic_energy(sim)
    s.pair_hist[:] = hist
    assert before - normal > 1e-3 * before
    gstar = sim.model.gstar
    first, second, ov, _, on = sim.pair_overlaps()
    rs = s.radius[first] * s.radius[second] / (s.radius[first] + s.radius[second])
    kt = np.where(ov > 0, 8.0 * gstar * np.sqrt(rs * np.maximum(ov, 0.0)), 0.0)
    s.pair_hist[on, :3] *= -kt[:, None]
    z, rho = s.pos[:, 2], np.hypot(s.pos[:, 0], s.pos[:, 1])
    for w, wov in enumerate((s.radius - z, s.radius - (sim.domain.gap - z), s.radius - (sim.domain.rim_radius - rho))):
        k = 8.0 * gstar * np.sqrt(s.radius * np.maximum(wov, 0.0))
        s.wall_hist[:, w] *= -k[:, None]
    sim.model = sim.model._replace(tangential=TANGENTIAL_FORCE)
    assert B.elastic_energy(sim) == pytest.approx(before, rel=1e-12)

