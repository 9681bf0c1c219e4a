"""The lessons' notebooks: kept as jupytext text, one per lesson of the registry, and they run."""
from pathlib import Path

import pytest

from primer import registry

jupytext = pytest.importorskip("jupytext")
pytest.importorskip("nbclient")


@pytest.mark.parametrize("lesson", registry.lessons(), ids=lambda l: l.name)
def test_notebook_is_percent_text_that_calls_its_lesson_and_grades_an_exercise(lesson):
    """Every lesson has a notebook; it runs its lesson's own calls at a declared parameter set — the quick
    one, or the lesson's "notebook" set when it declares one (lessons whose quick run is minutes long) —
    and grades an exercise when the lesson has some."""
    from primer.exercises import EXERCISES
    assert lesson.notebook is not None, f"notebooks/{lesson.name}.py is missing"
    nb = jupytext.read(lesson.notebook)
    code = "\n".join(c.source for c in nb.cells if c.cell_type == "code")
    assert f"from primer import {lesson.name} as lesson" in code
    if EXERCISES.get(lesson.number):
        assert f'check("{lesson.name}",' in code
    if lesson.shaped:
        chosen = "notebook" if "notebook" in lesson.load().PARAMETERS else "quick"
        assert f'lesson.PARAMETERS["{chosen}"]' in code and "lesson.compute(" in code and "lesson.plot(" in code


@pytest.mark.parametrize("number", [8, 9])
def test_notebook_parameters_of_the_coupled_lessons_are_a_declared_short_run(number):
    """Lessons 8 and 9 declare the notebook's set beside quick and full: the same keys as their quick run,
    shorter; it is never the lesson's result (``primer reproduce`` and the site run quick or full only)."""
    mod = registry.get(number).load()
    quick, nbp = mod.PARAMETERS["quick"], mod.PARAMETERS["notebook"]
    assert set(nbp) == set(quick)
    assert nbp["t_end"] < quick["t_end"] and len(nbp["phis"]) <= len(quick["phis"])
    from primer.coupling.case import SuspensionCase
    from primer.coupling.rheometer import steady_min_time
    case = SuspensionCase(phi=max(nbp["phis"]), shear_rate=max(nbp.get("rates", [nbp.get("rate")])),
                          sector=nbp["sector"], t_end=nbp["t_end"])
    assert nbp["t_end"] < steady_min_time(case)      # shorter than the rule's minimum: it cannot be called steady
    text = registry.get(number).notebook.read_text()
    assert "not steady" in text and "python -m primer.lesson%d --quick" % number in text


def test_notebook_of_lesson1_runs_top_to_bottom(tmp_path):
    """Executed in a fresh kernel: its figures are outputs and the exercise cell grades the stub."""
    from primer import notebooks
    nb = notebooks.execute(registry.get(1).notebook)
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    assert not [o for o in outputs if o.get("output_type") == "error"]
    assert sum("image/png" in o.get("data", {}) for o in outputs) == 3
    assert any("not implemented yet" in o.get("text", "") for o in outputs)
