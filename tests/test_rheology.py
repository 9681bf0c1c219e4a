"""Viscosity laws: derivatives, limits, conventions, validation."""
import numpy as np
import pytest
from hypothesis import given, strategies as st

from primer import ParallelPlate, analytic
from primer.rheology import (Bingham, Carreau, Cross, HerschelBulkley, Newtonian, PowerLaw,
                             shear_rate_magnitude)

LAWS = [Newtonian(1e-3), PowerLaw(1e-3, 0.3), PowerLaw(2e-3, 1.4), Carreau(), Cross(m=1.5),
        HerschelBulkley(n=0.8), Bingham(0.01, 1e-3)]


@pytest.mark.parametrize("law", LAWS, ids=lambda l: type(l).__name__)
def test_derivative_matches_central_difference(law):
    g = np.geomspace(1e-2, 1e3, 40)
    h = 1e-6 * g
    fd = (law.viscosity(g + h) - law.viscosity(g - h)) / (2 * h)
    # central differences err by truncation O(h²) (relative ~1e-12 here) plus cancellation ≈ eps·η/h:
    # allow 1e-6 relative and 50 eps η/h absolute, point by point
    err = np.abs(law.viscosity_derivative(g) - fd)
    assert np.all(err <= 1e-6 * np.abs(fd) + 50 * np.finfo(float).eps * np.abs(law.viscosity(g)) / h)


@pytest.mark.parametrize("law", LAWS, ids=lambda l: type(l).__name__)
def test_finite_at_zero_rate(law):
    assert np.isfinite(law.viscosity(np.array([0.0]))).all()
    assert np.isfinite(law.viscosity_derivative(np.array([0.0]))).all()


def test_shear_rate_convention_reproduces_eq9():
    """γ̇ = sqrt(2 D:D) of the torsional field (D_θz = rΩ/(2H)) is rΩ/H, the rate behind Eq 9."""
    plate = ParallelPlate()
    om, r = plate.angular_velocity(100.0), np.linspace(0, plate.radius, 9)
    D = np.zeros((3, 3, r.size))
    D[1, 2] = D[2, 1] = r * om / (2 * plate.gap)
    rate = shear_rate_magnitude(D)
    np.testing.assert_allclose(rate, r * om / plate.gap, rtol=1e-14)
    law = PowerLaw(1e-3, 0.3, rate_floor=0.0)
    T = 2 * np.pi * np.trapezoid(law.viscosity(rate[1:]) * rate[1:] * r[1:] ** 2, r[1:])  # coarse, only a sanity check
    assert T == pytest.approx(analytic.torque_power_law(om, 1e-3, 0.3, plate.radius, plate.gap), rel=0.05)


@given(st.floats(0.2, 1.0), st.floats(1.0, 100.0))
def test_power_law_regularisation_bias_below_bound(n, rate):
    plate = ParallelPlate()
    law = PowerLaw(1e-3, n, rate_floor=1e-2 * rate)      # a large floor so the bias is measurable
    om = plate.angular_velocity(rate)
    exact = analytic.torque_power_law(om, 1e-3, n, plate.radius, plate.gap)
    bias = abs(analytic.torque_gnf(om, law, plate.radius, plate.gap) / exact - 1)
    assert bias <= law.torque_bias_bound(rate) * (1 + 1e-6) + 1e-13


def test_limits():
    c = Carreau(eta0=1.0, eta_inf=0.1, time_constant=1.0, n=0.5)
    assert c.viscosity(np.array(0.0)) == pytest.approx(1.0)
    assert c.viscosity(np.array(1e9)) == pytest.approx(0.1, rel=1e-3)
    b = Bingham(0.5, 1e-3, regularisation=1e4)
    g = np.array([10.0])
    assert (b.viscosity(g) * g)[0] == pytest.approx(0.5 + 1e-2, rel=1e-6)   # τ = τ_y + μ_p γ̇ once mγ̇ ≫ 1


@pytest.mark.parametrize("make, name", [
    (lambda: Newtonian(0.0), "viscosity"), (lambda: PowerLaw(k=-1), "k"), (lambda: PowerLaw(n=0.0), "n"),
    (lambda: PowerLaw(n=3.0), "n"), (lambda: Carreau(time_constant=-1), "time_constant"),
    (lambda: Cross(m=0.5), "m"), (lambda: HerschelBulkley(yield_stress=-1), "yield_stress"),
])
def test_bad_parameters(make, name):
    with pytest.raises(ValueError, match=name):
        make()
