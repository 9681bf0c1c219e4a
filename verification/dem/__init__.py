"""Verification of the DEM (primer.dem): contact-law properties, physical impacts, golden forces.

Every check returns :class:`CheckRecord` (name, passed, value, tolerance, detail); tests in
``tests/test_dem_*.py`` assert on them. Run all with ``python -m verification.dem``.
"""

from .contact_laws import (CheckRecord, all_contact_law_checks, check_coulomb_bound, check_damping_mean,
                           check_frame_invariance,
                           check_momentum_periodic, check_newton_third_law)
from .golden_forces import check_golden, golden_cases
from .stick_slip import (check_issue_case, check_slip_regime, check_stick_regime, stick_slip_checks,
                         stick_slip_table)
from .impacts import (all_impact_checks, check_continuous_restitution, check_elastic_hertz, check_oblique_coulomb, check_restitution,
                      check_restitution_order, restitution_error,
                      check_sliding_to_rolling, oblique_deviation, sliding_to_rolling)

__all__ = ["studies", "check_issue_case", "check_slip_regime", "check_stick_regime", "stick_slip_checks",
           "stick_slip_table", "CheckRecord", "all_contact_law_checks", "all_impact_checks", "check_coulomb_bound",
           "check_damping_mean",
           "check_continuous_restitution", "check_elastic_hertz", "check_frame_invariance", "check_golden", "check_momentum_periodic",
           "check_newton_third_law", "check_oblique_coulomb", "check_restitution", "check_restitution_order",
           "restitution_error",
           "check_sliding_to_rolling", "golden_cases", "oblique_deviation", "sliding_to_rolling"]


def studies(quick=True):
    """The DEM checks as studies for ``python -m verification``: contact-law properties, golden forces,
    impacts against Hertz and Coulomb, and the time-step convergence of oblique impacts across the
    stick–slip transition (about 10 s; in the quick run too)."""
    return [all_contact_law_checks, check_golden, all_impact_checks, stick_slip_checks]
