"""``python -m verification.dem``: run every DEM check and print a pass/fail table."""
import sys

from . import all_contact_law_checks, all_impact_checks, check_golden, stick_slip_checks


def main() -> int:
    recs = all_contact_law_checks() + all_impact_checks() + check_golden() + stick_slip_checks()
    for r in recs:
        print(f"{'PASS' if r.passed else 'FAIL'}  {r.name:55s} {r.value:10.3e}  (tol {r.tolerance:.1e})")
    nfail = sum(not r.passed for r in recs)
    print(f"{len(recs) - nfail} passed, {nfail} failed")
    return int(nfail > 0)


if __name__ == "__main__":
    sys.exit(main())
