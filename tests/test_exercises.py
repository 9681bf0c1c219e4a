"""The classroom exercises: every checker fails on its untouched stub and passes on a correct solution;
the import guard refuses files that reach for primer (where the reference solutions live)."""
from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from primer.__main__ import main as primer_main
from primer.exercises import EXERCISES, lesson_numbers
from primer.exercises.grader import grade, scan_source

ROOT = Path(__file__).resolve().parents[1]
STUBS = ROOT / "lessons" / "exercises"
SOLUTIONS = Path(__file__).parent / "exercise_solutions"
LESSONS = lesson_numbers()


def test_every_lesson_has_at_least_two_exercises():
    assert LESSONS == list(range(1, 11))
    for n in LESSONS:
        assert len(EXERCISES[n]) >= 2, n


@pytest.mark.parametrize("n", LESSONS)
def test_stub_defines_every_exercise_and_only_raises(n):
    tree = ast.parse((STUBS / f"lesson{n}.py").read_text())
    defs = {f.name: f for f in tree.body if isinstance(f, ast.FunctionDef)}
    for ex in EXERCISES[n]:
        assert ex.name in defs, f"lesson{n}.py lacks a stub for {ex.name}"
        body = [s for s in defs[ex.name].body if not (isinstance(s, ast.Expr) and isinstance(s.value, ast.Constant))]
        assert len(body) == 1 and isinstance(body[0], ast.Raise), f"the stub of {ex.name} should only raise"


@pytest.mark.parametrize("n", LESSONS)
def test_checker_fails_on_untouched_stub(n):
    report = grade(n, STUBS / f"lesson{n}.py")
    assert not report.passed
    assert [o.status for o in report.outcomes] == ["todo"] * len(EXERCISES[n])
    assert "not implemented yet" in report.text()


@pytest.mark.parametrize("n", LESSONS)
def test_checker_passes_on_correct_solution(n):
    report = grade(n, SOLUTIONS / f"lesson{n}.py")
    assert report.passed, report.text()
    assert all(o.cases >= 10 for o in report.outcomes)
    assert "well done" in report.text()


def test_solutions_do_not_import_primer():
    for n in LESSONS:
        assert scan_source((SOLUTIONS / f"lesson{n}.py").read_text()) == []
        imported = [a.name for node in ast.walk(ast.parse((SOLUTIONS / f"lesson{n}.py").read_text()))
                    if isinstance(node, ast.Import) for a in node.names]
        imported += [node.module for node in ast.walk(ast.parse((SOLUTIONS / f"lesson{n}.py").read_text()))
                     if isinstance(node, ast.ImportFrom)]
        assert set(imported) <= {"math", "numpy"}, (n, imported)


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.integers(0, 2**31 - 1), n=st.sampled_from(LESSONS))
def test_correct_solutions_pass_for_any_seed(seed, n):
    """The random inputs change with the seed; a correct solution passes whatever they are."""
    report = grade(n, SOLUTIONS / f"lesson{n}.py", seed=seed)
    assert report.passed, report.text()


# --- wrong answers get friendly messages -----------------------------------------------------------

def _write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_wrong_answer_reports_expected_got_and_hint(tmp_path):
    src = (SOLUTIONS / "lesson7.py").read_text().replace("np.log10(", "np.log(")    # natural log: a classic slip
    report = grade(7, _write(tmp_path, "lesson7.py", src))
    assert not report.passed
    status = {o.exercise.name: o.status for o in report.outcomes}
    assert status == {"di_felice_exponent": "fail", "di_felice_drag_coefficient": "ok", "particle_reynolds": "ok"}
    text = report.text()
    for word in ("FAIL", "input:", "expected:", "got:", "hint:", "log₁₀"):
        assert word in text


def test_history_without_rotation_fails(tmp_path):
    """Dropping the rotation of the history into the tangent plane is caught by the random contacts."""
    src = (SOLUTIONS / "lesson5.py").read_text().replace("h = h - h.dot(n) * n", "h = h")
    report = grade(5, _write(tmp_path, "lesson5.py", src))
    assert {o.exercise.name: o.status for o in report.outcomes}["tangential_history"] == "fail"


def test_weak_form_with_wrong_strain_fails_the_assembly(tmp_path):
    src = (SOLUTIONS / "lesson2.py").read_text().replace("- np.asarray(v) / np.asarray(r)", "+ 0.0 * np.asarray(r)")
    report = grade(2, _write(tmp_path, "lesson2.py", src))
    status = {o.exercise.name: o.status for o in report.outcomes}
    assert status["swirl_strain"] == "fail" and status["swirl_viscous_integrand"] == "fail"


def test_exception_in_student_code_is_reported(tmp_path):
    src = "def torque_newtonian(omega, viscosity, radius, gap):\n    return 1 / 0\n"
    report = grade(1, _write(tmp_path, "lesson1.py", src))
    st_ = {o.exercise.name: o.status for o in report.outcomes}
    assert st_["torque_newtonian"] == "error" and st_["torque_power_law"] == "missing"
    assert "ZeroDivisionError" in report.text()


# --- the anti-import guard -------------------------------------------------------------------------

CHEATS = {
    "star": "from primer.exercises.reference import *\n",
    "module": "import primer.exercises.reference as r\ntorque_newtonian = r.torque_newtonian\n",
    "library": "from primer.analytic import torque_newtonian, torque_power_law\n",
    "package": "from primer.exercises import reference\n",
    "importlib": "import importlib\nr = importlib.import_module('primer.exercises.reference')\n",
    "dunder": "r = __import__('primer.exercises.reference')\n",
    "exec": "exec('from primer.exercises.reference import torque_newtonian')\n",
    # built at run time: the syntax scan cannot see it, the sealed import can
    "runtime_module": "import importlib\nr = importlib.import_module('pri' + 'mer.exercises.reference')\n"
                      "def torque_newtonian(**kw):\n    return r.torque_newtonian(**kw)\n",
}


@pytest.mark.parametrize("name", sorted(CHEATS))
def test_guard_refuses_files_that_import_primer(tmp_path, name):
    report = grade(1, _write(tmp_path, "lesson1.py", CHEATS[name]))
    assert not report.passed
    assert report.refused, report.text()
    assert "REFUSED" in report.text() and "numpy, scipy and math only" in report.text()


def test_guard_refuses_imports_inside_the_functions(tmp_path):
    src = ("import importlib\n"
           "def torque_newtonian(**kw):\n"
           "    return importlib.import_module('pri' + 'mer.analytic').torque_newtonian(**kw)\n"
           "def torque_power_law(**kw):\n"
           "    return __import__('pri' + 'mer.analytic', fromlist=['x']).torque_power_law(**kw)\n"
           "def rim_shear_stress(**kw):\n"
           "    import sys\n"
           "    return sys.modules['primer.exercises.reference'].rim_shear_stress(**kw)\n")
    report = grade(1, _write(tmp_path, "lesson1.py", src))
    status = {o.exercise.name: o.status for o in report.outcomes}
    assert status["torque_newtonian"] == "refused" and status["torque_power_law"] == "refused"
    assert status["rim_shear_stress"] == "error"          # primer is not in sys.modules while student code runs
    assert not report.passed
    # and primer is intact afterwards
    import primer.analytic
    assert sys.modules["primer.analytic"] is primer.analytic


def test_guard_does_not_flag_docstrings_that_mention_primer():
    assert scan_source('"""Exercises of primer.analytic; see primer check."""\nimport numpy as np\n') == []


# --- command line ------------------------------------------------------------------------------------

def test_primer_check_exit_codes(tmp_path, capsys):
    assert primer_main(["check", "lesson3", "--file", str(SOLUTIONS / "lesson3.py"), "--out", str(tmp_path)]) == 0
    assert "2/2 passed" in capsys.readouterr().out
    assert (tmp_path / "check_lesson3.json").exists()
    assert primer_main(["check", "lesson3"]) == 1                # the untouched stub
    assert "TODO" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        primer_main(["check", "lesson12"])
    assert "lesson = 'lesson12' is not allowed" in capsys.readouterr().err


def test_pytest_grades_the_exercise_folder():
    """`pytest lessons/exercises -k lesson3` collects one test and fails it with the grader's report."""
    r = subprocess.run([sys.executable, "-m", "pytest", str(STUBS), "-k", "lesson3", "-q", "-p", "no:cacheprovider"],
                       cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert r.returncode == 1, r.stdout + r.stderr
    assert "1 failed, 9 deselected" in r.stdout
    assert "power_law_viscosity" in r.stdout and "TODO" in r.stdout


def test_truncated_spin_up_series_fails(tmp_path):
    """Too few terms of the series fail at the shortest times (νt/H² = 1e-3 needs about 60)."""
    src = (SOLUTIONS / "lesson4.py").read_text().replace("return int(np.sqrt(37.0 / (np.pi**2 * tau))) + 3", "return 8")
    report = grade(4, _write(tmp_path, "lesson4.py", src))
    assert [o.status for o in report.outcomes] == ["fail", "fail"]


# --- a class: every file in its own process, with a time limit ----------------------------------------

def test_class_grader_grades_a_folder_with_broken_files(tmp_path, capsys):
    """A correct file, the stub, an endless loop, a hard crash and a syntax error: each gets a grade in
    the CSV and the grader itself finishes (exit 1: not every file passed)."""
    import csv
    folder = tmp_path / "class"
    folder.mkdir()
    (folder / "ada.py").write_text((SOLUTIONS / "lesson3.py").read_text())
    (folder / "bob.py").write_text((STUBS / "lesson3.py").read_text())
    (folder / "cy.py").write_text("def power_law_viscosity(rate, k, n, rate_floor):\n    while True:\n        pass\n")
    (folder / "dee.py").write_text("import os\nos._exit(3)\n")
    (folder / "eve.py").write_text("def power_law_viscosity(:\n")
    grades = tmp_path / "grades.csv"
    code = primer_main(["check", "lesson3", "--file", str(folder), "--csv", str(grades), "--timeout", "8",
                        "--jobs", "2"])
    assert code == 1
    rows = {Path(r["file"]).name: r for r in csv.DictReader(grades.open())}
    assert {k: r["status"] for k, r in rows.items()} == {
        "ada.py": "passed", "bob.py": "failed", "cy.py": "timeout", "dee.py": "crashed", "eve.py": "load error"}
    assert rows["ada.py"]["score"] == "2" and rows["ada.py"]["out_of"] == "2"
    assert rows["bob.py"]["power_law_viscosity"] == "todo"
    assert float(rows["cy.py"]["seconds"]) >= 8
    assert "exit code 3" in rows["dee.py"]["detail"] and "syntax error" in rows["eve.py"]["detail"]
    assert "1 of 5 passed" in capsys.readouterr().out


def test_class_grader_refuses_bad_settings(tmp_path):
    from primer.exercises.grader import grade_class
    with pytest.raises(ValueError, match="timeout = 0"):
        grade_class("lesson3", [SOLUTIONS / "lesson3.py"], timeout=0)
    with pytest.raises(ValueError, match="hold no .py file"):
        grade_class("lesson3", [tmp_path])


def test_check_from_a_notebook_cell(capsys):
    """primer.exercises.check grades function objects by name; only the ones given."""
    import numpy as np
    from primer import exercises

    def power_law_viscosity(rate, k, n, rate_floor):
        return k * (np.asarray(rate, float) ** 2 + rate_floor**2) ** ((n - 1) / 2)

    def wrong(rate, k, n, rate_floor):
        return k * (np.abs(np.asarray(rate, float)) + 1.0) ** (n - 1)

    report = exercises.check("lesson3", power_law_viscosity)
    assert report.passed and [o.exercise.name for o in report.outcomes] == ["power_law_viscosity"]
    assert "well done" in capsys.readouterr().out
    bad = exercises.check("lesson3", power_law_viscosity=wrong)
    assert not bad.passed and bad.outcomes[0].status in ("fail", "error")
    with pytest.raises(ValueError, match="not exercises of lesson3"):
        exercises.check("lesson3", wrong)
    from primer.rheology import PowerLaw
    assert exercises.check("lesson3", power_law_viscosity=PowerLaw.viscosity).outcomes[0].status == "refused"
