"""Richardson / GCI (Celik et al. 2008) on synthetic data with known answers."""
import numpy as np
import pytest

from primer.convergence import gci, observed_order, pairwise_orders, richardson_extrapolate


@pytest.mark.parametrize("p", [1.0, 2.0, 3.0])
def test_gci_recovers_order_and_limit_of_exact_power_series(p):
    h = np.array([0.1, 0.2, 0.4])
    phi = 3.0 + 0.7 * h**p
    g = gci(h, phi)
    assert g.observed_order == pytest.approx(p, rel=1e-9)
    assert g.extrapolated == pytest.approx(3.0, rel=1e-12)
    # for an exact power series GCI32/(r^p GCI21) = φ1/φ2 (the relative errors use different denominators)
    assert g.asymptotic_ratio == pytest.approx(phi[0] / phi[1], rel=1e-9)
    assert not g.oscillatory


def test_gci_non_uniform_ratio():
    h = np.array([1.0, 1.5, 3.3])
    phi = 1.0 + 0.1 * h**2
    g = gci(h, phi)
    assert g.observed_order == pytest.approx(2.0, rel=1e-8)
    assert g.gci_fine == pytest.approx(1.25 * g.approx_relative_error / (1.5**2 - 1), rel=1e-8)


def test_celik_table1_example():
    """Celik et al. 2008, Table 1, column φ = (x_r/D): p = 1.53, φ_ext^21 = 6.1685 (reported to 4 digits)."""
    N = np.array([18000, 8000, 4500])
    h = 1.0 / np.sqrt(N)   # 2-D representative size
    phi = np.array([6.063, 5.972, 5.863])
    g = gci(h, phi)
    assert g.observed_order == pytest.approx(1.53, abs=0.01)
    assert g.extrapolated == pytest.approx(6.1685, abs=1e-3)
    assert g.gci_fine == pytest.approx(0.022, abs=0.001)


def test_roundoff_differences_give_nan_with_note():
    g = gci([1, 2, 4], [1.0, 1.0, 1.0 + 1e-17])
    assert np.isnan(g.observed_order) and "round-off" in g.note


def test_fits():
    h = np.array([0.1, 0.05, 0.025, 0.0125])
    e = 2 * h**3
    assert observed_order(h, e) == pytest.approx(3.0, rel=1e-12)
    np.testing.assert_allclose(pairwise_orders(h, e), 3.0, rtol=1e-12)
    assert richardson_extrapolate(h, 5 + e, 3) == pytest.approx(5.0, rel=1e-12)


def test_bad_input():
    with pytest.raises(ValueError):
        gci([1, 2], [1, 2])
    with pytest.raises(ValueError):
        gci([1, 1, 2], [1, 2, 3])


@pytest.mark.parametrize("r21, r32, p", [(1.36, 2.31, 2.43), (2.5, 1.3, 1.7), (1.3, 2.5, 0.8), (2.0, 2.0, 3.2)])
def test_gci_order_for_very_different_ratios(r21, r32, p):
    """Celik's fixed-point iteration can land on a spurious root (p = 0.054 for the first case);
    the bracketed solve finds the one root of the exact power series."""
    h1 = 0.01
    h = np.array([h1, h1 * r21, h1 * r21 * r32])
    g = gci(h, 1.0 + 0.3 * h**p)
    assert g.observed_order == pytest.approx(p, rel=1e-8)
    assert g.extrapolated == pytest.approx(1.0, rel=1e-10)
