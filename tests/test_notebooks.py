"""The lessons' notebooks: kept as jupytext text, one per lesson of the registry, and they run."""
from pathlib import Path

import pytest

from primer import registry

jupytext = pytest.importorskip("jupytext")
pytest.importorskip("nbclient")


@pytest.mark.parametrize("lesson", [l for l in registry.lessons() if l.number <= 7], ids=lambda l: l.name)
def test_notebook_is_percent_text_that_calls_its_lesson_and_grades_an_exercise(lesson):
    assert lesson.notebook is not None, f"notebooks/{lesson.name}.py is missing"
    nb = jupytext.read(lesson.notebook)
    code = "\n".join(c.source for c in nb.cells if c.cell_type == "code")
    assert f"from primer import {lesson.name} as lesson" in code
    assert f'check("{lesson.name}",' in code
    if lesson.shaped:
        assert 'lesson.PARAMETERS["quick"]' in code and "lesson.compute(" in code and "lesson.plot(" in code


def test_notebook_of_lesson1_runs_top_to_bottom(tmp_path):
    """Executed in a fresh kernel: its figures are outputs and the exercise cell grades the stub."""
    from primer import notebooks
    nb = notebooks.execute(registry.get(1).notebook)
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    assert not [o for o in outputs if o.get("output_type") == "error"]
    assert sum("image/png" in o.get("data", {}) for o in outputs) == 3
    assert any("not implemented yet" in o.get("text", "") for o in outputs)
