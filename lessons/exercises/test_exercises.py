"""Grade your exercise files with pytest: ``pytest lessons/exercises -k lesson3``.

Each test runs the grader of :mod:`primer.exercises.grader` on ``lessons/exercises/lessonN.py`` (the file
next to this one) and fails with the grader's report (expected, got, hint) until every exercise passes.
"""
from pathlib import Path

import pytest

from primer.exercises import lesson_numbers
from primer.exercises.grader import grade

HERE = Path(__file__).parent

pytestmark = pytest.mark.exercise


@pytest.mark.parametrize("lesson", [f"lesson{n}" for n in lesson_numbers()])
def test_exercises(lesson):
    report = grade(lesson, HERE / f"{lesson}.py")
    if not report.passed:
        pytest.fail("\n" + report.text(), pytrace=False)
