"""The lessons as notebooks: ``notebooks/lessonN.py`` (jupytext percent format, kept in git as text)
becomes an executed ``.ipynb`` — for the site, or for a student: ``python -m primer.notebooks lesson3``
writes ``lesson3.ipynb`` to open in Jupyter (``jupytext --to ipynb notebooks/lesson3.py`` does the same
without running it).

A notebook runs its lesson's own calls — ``compute``, ``report``, ``plot`` — at the quick parameters, or at
the lesson's declared ``PARAMETERS["notebook"]`` when its quick run is minutes long (lessons 8 and 9: a short
run that is not steady, and says so), and ends with an exercise cell graded by :func:`primer.exercises.check`
when the lesson has exercises.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import sys
import tempfile
from pathlib import Path

from . import registry


def execute(source: Path, timeout: float = 1200.0):
    """The notebook of a jupytext text file, executed top to bottom in a fresh kernel (this checkout's
    primer first on its path), in a temporary folder. Raises on the first failing cell."""
    import jupytext
    from nbclient import NotebookClient
    nb = jupytext.read(source)
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    old = os.environ.get("PYTHONPATH")
    os.environ["PYTHONPATH"] = str(registry.ROOT) + (os.pathsep + old if old else "")
    os.environ.setdefault("MPLBACKEND", "Agg")
    try:
        with tempfile.TemporaryDirectory(prefix="primer-nb-") as tmp:
            NotebookClient(nb, timeout=timeout, kernel_name="python3", resources={"metadata": {"path": tmp}}).execute()
    finally:
        if old is None:
            os.environ.pop("PYTHONPATH", None)
        else:
            os.environ["PYTHONPATH"] = old
    return nb


def _key(lesson: registry.Lesson, lesson_out: Path | None) -> str:
    h = hashlib.sha256(lesson.notebook.read_bytes())
    stamp = Path(lesson_out) / registry.STAMP if lesson_out is not None else None
    if stamp is not None and stamp.exists() and registry.cached(lesson, lesson_out):
        h.update(json.loads(stamp.read_text())["key"].encode())     # the lesson's code, as cached
    else:
        h.update(os.urandom(8))                                       # unknown code: always run
    return h.hexdigest()


def build_cached(lesson: registry.Lesson, target: Path, lesson_out: Path | None = None) -> bool:
    """Write the executed notebook to ``target`` unless it was made from the same notebook text and the
    same lesson code (the lesson's cache stamp in ``lesson_out``); returns True when it ran."""
    import nbformat
    target = Path(target)
    key = _key(lesson, lesson_out)
    if target.exists():
        try:
            if nbformat.read(target, as_version=4).metadata.get("primer_key") == key:
                return False
        except Exception:  # noqa: BLE001 - an unreadable notebook is rebuilt
            pass
    nb = execute(lesson.notebook)
    nb.metadata["primer_key"] = key
    target.parent.mkdir(parents=True, exist_ok=True)
    nbformat.write(nb, target)
    return True


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m primer.notebooks", description="Run a lesson's notebook and "
                                "write it as .ipynb with its outputs.")
    p.add_argument("lesson", help="lesson1 … (or the number)")
    p.add_argument("--out", type=Path, default=Path("."), help="folder of the .ipynb (default: here)")
    args = p.parse_args(argv)
    try:
        lesson = registry.get(args.lesson)
    except ValueError as e:
        p.error(str(e))
    if lesson.notebook is None:
        p.error(f"lesson = {args.lesson!r} has no notebook (notebooks/{lesson.name}.py)")
    import nbformat
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / f"{lesson.name}.ipynb"
    nbformat.write(execute(lesson.notebook), path)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
