"""Classroom exercises: one set per lesson, graded against the library (``primer check lessonN``,
or ``python -m primer.exercises lessonN``).

The student's files are ``lessons/exercises/lesson1.py`` … ``lesson8.py``; :mod:`.catalog` lists the
exercises, :mod:`.reference` holds the reference solutions (thin wrappers of the library functions),
:mod:`.check` loads a student's file under an import guard and grades it.
"""
from .catalog import EXERCISES, Exercise, lesson_numbers

__all__ = ["EXERCISES", "Exercise", "lesson_numbers"]
