"""pytest configuration of the exercise folder: registers the ``exercise`` mark.

The default ``pytest`` run collects ``tests/`` only (pyproject's testpaths), so these graders run only
when asked: ``pytest lessons/exercises`` or ``pytest lessons/exercises -k lesson3``.
"""


def pytest_configure(config):
    config.addinivalue_line("markers", "exercise: grades a student's exercise file (lessons/exercises)")
