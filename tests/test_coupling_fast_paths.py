"""The coupled step's shortcuts give what the general paths give (to round-off, 1e-12 relative: both
are sums of the same products in another order; ~1e-15 measured).

* the drag operator applied from the coupling weights, C x = m/2π Σ_i β_i s_i (s_i · x), without forming C;
* Eq 7's plate torque for a Newtonian fluid as a fixed linear functional 2π η g·x;
* ∇·τ at the vertices from the assembled viscous operator of a Newtonian fluid.
"""
import numpy as np
import pytest

from primer.coupling import forces as fp
from primer.coupling.fluid import VolumeAveragedFluid
from primer.coupling.kernel import build_kernel, vertex_volumes
from primer.fem import forms
from primer.fem.navier_stokes import ns_discretisation
from primer.geometry import ParallelPlate
from primer.rheology import Newtonian, PowerLaw


@pytest.fixture(scope="module")
def setting():
    d = ns_discretisation(ParallelPlate(3e-3, 0.5e-3), "M1")
    rng = np.random.default_rng(1)
    x = d.torsional_guess(d.plate.angular_velocity(100.0)) + 1e-3 * rng.standard_normal(d.basis.N)
    return d, x, rng


def test_drag_operator_applied_equals_its_matrix(setting):
    d, x, rng = setting
    fluid = VolumeAveragedFluid(d, Newtonian(1e-3), 1000.0)
    n = 60
    r, z = rng.uniform(0, 3e-3, n), rng.uniform(1e-4, 4e-4, n)
    k = build_kernel(d.mesh, r, z, method="kernel", width=2e-4)
    op = fp.drag_operator(k.weights, rng.uniform(1e-6, 1e-5, n), rng.standard_normal((n, 3)), fluid.vertex_dofs,
                          d.basis.N, multiplicity=4)
    C, load = op
    assert C.nnz > 0 and load is op.load
    assert np.linalg.norm(op.apply(x) - C @ x) <= 1e-12 * np.linalg.norm(C @ x)


@pytest.mark.parametrize("plate", ["top", "bottom"])
def test_newtonian_plate_torque_is_the_stress_integral(setting, plate):
    d, x, _ = setting
    law = Newtonian(2e-3)
    fb, subs = d.facet[plate]
    integral = 2 * np.pi * forms.ns_torque.assemble(fb, **forms.ns_fields(fb, law, x, subs))
    assert d.plate_torque(law, x, plate) == pytest.approx(integral, rel=1e-12)
    # a power law still takes the integral (its torque is not linear in x)
    power = PowerLaw(1e-3, 0.5)
    assert d.plate_torque(power, x, plate) == 2 * np.pi * forms.ns_torque.assemble(fb, **forms.ns_fields(fb, power, x, subs))


def test_stress_divergence_from_the_viscous_operator(setting):
    d, x, _ = setting
    law = Newtonian(1e-3)
    fluid = VolumeAveragedFluid(d, law, 1000.0)
    V = vertex_volumes(d.mesh)
    general = fp.vertex_stress_divergence(d, law, x, V, fluid.vertex_dofs, fluid.edge_dofs)
    fast = fp.vertex_stress_divergence(d, law, x, V, fluid.vertex_dofs, fluid.edge_dofs, fp.viscous_operator(d, law))
    assert np.abs(general).max() > 0
    assert np.abs(fast - general).max() <= 1e-12 * np.abs(general).max()
    assert fp.viscous_operator(d, PowerLaw(1e-3, 0.5)) is None
