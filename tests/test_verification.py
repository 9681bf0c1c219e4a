"""The verification suite as tests: every quick study must pass, and a broken operator must fail.

Each quick study asserts its observed orders within ±0.1 of theory (``verification.orders``
explains the tolerance) and its code-to-code / GCI checks. The broken-operator tests patch one term
of primer's discretisation and show that the study built for that term then fails, while a study
that does not contain the term still passes: the suite can fail, and it fails in the right place.
"""
from __future__ import annotations

import numpy as np
import pytest
from skfem import BilinearForm

import primer.fem.fast as fast
import primer.fem.forms as forms
import primer.fem.navier_stokes as navier_stokes
import primer.fem.swirl as swirl
from verification import collect_studies, orders, pypde_swirl
from verification.__main__ import write_report

QUICK = collect_studies(quick=True)


def _id(study):
    return "-".join([study.func.__name__] + [getattr(a, "__name__", str(a)) for a in study.args
                                             if not isinstance(a, bool)])


def _table(study):
    lines = [f"{r.solver} {r.norm}: observed {r.observed:.3f}, expected {r.expected:g} (pairwise "
             f"{np.round(r.pairwise, 3).tolist()})" for r in study.rows]
    lines += [f"{c.name}: {c.difference:.3e} vs bound {c.bound:.3e}" for c in study.checks]
    return "\n".join(lines)


@pytest.mark.parametrize("run", QUICK, ids=[_id(s) for s in QUICK])
def test_quick_study_passes(run):
    study = run()
    assert study.rows or study.checks
    for row in study.rows:
        assert len(row.h[row.fit]) >= 4, "an observed order needs ≥ 4 meshes"
    assert study.passed, f"{study.title} failed:\n{_table(study)}"


@pytest.fixture
def fresh_caches(monkeypatch):
    """Discretisations (and their cached mass matrices and features) must be rebuilt with the patch,
    and none built with it may outlive the test."""
    for cache in (swirl._cached, navier_stokes._cached):
        cache.cache_clear()
    yield
    for cache in (swirl._cached, navier_stokes._cached):
        cache.cache_clear()


def test_dropping_the_hoop_strain_fails_the_swirl_study(monkeypatch, fresh_caches):
    """s_r = ∂v/∂r − v/r → ∂v/∂r (the −v/r² content of the operator lost): the P2 errors stall."""
    monkeypatch.setattr(forms, "swirl_strain", lambda v, r: np.array([v.grad[0], v.grad[1]]))
    study = orders.swirl_study("newtonian", 2, quick=True)
    assert not study.passed
    l2 = next(r for r in study.rows if r.norm == "L2(v)")
    assert l2.observed < 1.0, f"the L2 error should stall (order ≈ 0), got {l2.observed:.2f}"


def test_dropping_the_centrifugal_term_fails_only_the_convective_study(monkeypatch, fresh_caches):
    """(u·∇)u without −u_θ²/r: the convective NS study fails, the viscous one (ρ = 0) still passes."""
    exact = fast.convection

    def broken(a, b, r):
        c = exact(a, b, r)
        return np.array([c[0] + np.asarray(a)[1] * np.asarray(b)[1] / r, c[1], c[2]])

    monkeypatch.setattr(fast, "convection", broken)
    assert not orders.navier_stokes_study("convective", quick=True).passed
    assert orders.navier_stokes_study("viscous", quick=True).passed


def test_mass_matrix_weighted_by_the_wrong_coordinate_fails_the_time_study(monkeypatch, fresh_caches):
    """∫ ρ v w r dr dz → ∫ ρ v w z dr dz (r weight at the wrong coordinate): no scheme converges."""
    @BilinearForm
    def wrong_mass(v, w_, w):
        return w.density * v * w_ * w.x[1]

    monkeypatch.setattr(forms, "swirl_mass", wrong_mass)
    study = orders.time_study(quick=True, nonlinear=False)
    assert len(study.rows) == 3 and not any(row.passed for row in study.rows)


def test_fem_without_hoop_strain_disagrees_with_the_fd_code(monkeypatch, fresh_caches):
    """The code-to-code check catches a wrong weak form: drop −v/r from s_r and FEM leaves FD's band."""
    monkeypatch.setattr(forms, "swirl_strain", lambda v, r: np.array([v.grad[0], v.grad[1]]))
    study = pypde_swirl.comparison_study(quick=True, rims=("free",), times=(0.05,))
    assert not study.passed


def test_fd_without_the_hoop_term_fails_the_analytic_study(monkeypatch):
    """The py-pde code itself can fail: without −v/r² it no longer reproduces the spin-up series."""
    monkeypatch.setattr(pypde_swirl.SwirlSpinUp, "evolution_rate",
                        lambda self, state, t=0: self.nu * state.laplace(self.bcs))
    assert not pypde_swirl.analytic_study(quick=True).passed


def test_report_names_the_failure_and_by_how_much(tmp_path):
    h = np.array([0.4, 0.2, 0.1, 0.05])
    bad = orders.Study("fake", "a failing study", "synthetic")
    bad.rows.append(orders.Row("solver X", "L2(v)", h, 1e-2 * h**2, 3.0))
    good = orders.Study("fine", "a passing study", "synthetic")
    good.rows.append(orders.Row("solver Y", "L2(v)", h, 1e-2 * h**3, 3.0))
    text = write_report([good, bad], tmp_path / "report.md", "quick", 1.0).read_text()
    assert "1 of 2 studies pass" in text and "`fake`" in text
    assert "observed 2.000, expected 3 (off by -1.000" in text
