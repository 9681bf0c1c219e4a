"""Test-suite settings shared by every module.

Hypothesis: the same examples on every run (``derandomize``) and no example database, so that CI on a clean
clone tests exactly what a developer's run tested; a property test that fails does so on every run, with its
example printed. ``deadline=None``: the first call of a numba kernel compiles it."""

from hypothesis import settings

settings.register_profile("primer", derandomize=True, database=None, deadline=None)
settings.load_profile("primer")
