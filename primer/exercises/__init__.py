"""Classroom exercises: one set per lesson, graded against the library (``primer check lessonN``,
or ``python -m primer.exercises lessonN``, or :func:`check` from a notebook cell).

The student's files are ``lessons/exercises/lesson1.py`` … ``lesson10.py``; :mod:`.catalog` lists the
exercises, :mod:`.reference` holds the reference solutions (thin wrappers of the library functions),
:mod:`.grader` loads a student's file under an import guard and grades it, or grades a class's files
each in its own process (``primer check lesson3 --file a.py b.py --csv grades.csv``).
"""
from .catalog import EXERCISES, Exercise, lesson_numbers

__all__ = ["EXERCISES", "Exercise", "check", "lesson_numbers"]


def check(lesson, *functions, seed: int = 0, **named):
    """Grade functions written in a notebook cell and print the report; returns it (``.passed``).

    ``check("lesson3", power_law_viscosity)`` grades the function of that name against lesson 3's
    exercise of the same name (``check("lesson3", power_law_viscosity=my_eta)`` for another name); only
    the functions given are graded. The inputs, tolerances and hints are those of ``primer check``.
    A self-check for students: the import guard of the file grader does not apply in a notebook (primer
    is already imported there); a class is graded from files with ``primer check --file``.
    """
    from .grader import check_functions
    report = check_functions(lesson, functions, named, seed)
    print(report.text())
    return report
