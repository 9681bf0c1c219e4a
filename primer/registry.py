"""The one list of lessons: ``primer``, the site, the notebooks and the report all discover lessons here.

A lesson is the module ``primer/lessonN.py`` with its page ``lessons/lessonN.md`` (and, optionally, its
notebook ``notebooks/lessonN.py``): adding lesson 10 is adding those files, nothing else. Modules are
found by name, without importing them (``primer --help`` stays fast).

A lesson module in the *lesson shape* declares

* ``TITLE`` — the short title (navigation, report, ``primer --help``);
* ``PARAMETERS = {"quick": {...}, "full": {...}}`` — its parameters (``primer``, ``primer reproduce`` and
  the site run "quick" or "full" only; a lesson whose quick run is too long for a notebook adds a
  ``"notebook"`` set, smaller and declared, that its notebook runs — lessons 8 and 9);
* ``compute(params, seed=0) -> dict`` — runs the numerics and returns the results (JSON-able; arrays that
  only figures need under ``results["figure_data"]``, a flat dict of arrays written to
  ``figure_data.npz``); a lesson that keeps intermediate files (lesson 11's sweep cases) declares
  ``compute(params, seed=0, out=None)`` and keeps them in ``out``, the lesson's output folder;
* ``plot(results, out)`` — draws the figures from those results alone;
* ``report(results)`` (optional) — prints its tables;
* ``SUMMARY = "summary"`` — the field of the results that holds its rows of the paper-vs-primer table,
  each ``{"figure", "quantity", "paper", "primer", "mesh", "time", "status"}``.

A module that offers only ``run(argv)`` (the older shape, writing ``results.json`` itself) still works:
:meth:`Lesson.run` calls it, and its summary rows are ``results["summary"]`` (lists of five: figure,
quantity, paper, primer, status).
"""
from __future__ import annotations

import ast
import importlib
import json
import re
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
ROOT = PACKAGE.parent
PAGES = ROOT / "lessons"
NOTEBOOKS = ROOT / "notebooks"
SUMMARY_COLUMNS = ("figure", "quantity", "paper", "primer", "mesh", "time", "status")


@dataclass(frozen=True)
class Lesson:
    """One lesson: its number, module name and files (page, notebook)."""

    number: int

    @property
    def name(self) -> str:
        return f"lesson{self.number}"

    @property
    def module_name(self) -> str:
        return f"primer.{self.name}"

    @property
    def source(self) -> Path:
        return PACKAGE / f"{self.name}.py"

    @property
    def page(self) -> str:
        """The page, relative to the site's docs folder."""
        return f"{self.name}.md"

    @property
    def notebook(self) -> Path | None:
        p = NOTEBOOKS / f"{self.name}.py"
        return p if p.exists() else None

    @property
    def title(self) -> str:
        """``TITLE`` of the module, else the page's heading after the dash, else the docstring's."""
        return _static_title(self.source, PAGES / self.page, self.number)

    def load(self):
        return importlib.import_module(self.module_name)

    @property
    def shaped(self) -> bool:
        """True when the module has the lesson shape (compute / plot), False for a bare ``run(argv)``."""
        return _defines(self.source, {"compute", "plot", "PARAMETERS"})

    def run(self, out, quick: bool = True, seed: int = 0) -> dict:
        """Run the lesson into ``out`` (figures, ``results.json``); returns the results."""
        out = Path(out)
        mod = self.load()
        if self.shaped:
            from ._lesson import run_shaped
            return run_shaped(mod, out, quick=quick, seed=seed)
        return mod.run(["--out", str(out), "--seed", str(seed)] + (["--quick"] if quick else []))

    def summary(self, results: dict | None) -> list[dict]:
        """This lesson's rows of the paper-vs-primer table, from the declared field of its results."""
        if not results:
            return []
        field = _static_value(self.source, "SUMMARY") or "summary"
        rows = results.get(field) or []
        return [summary_row(r) for r in rows]


def summary_row(row) -> dict:
    """A row as a dict of :data:`SUMMARY_COLUMNS` (an older list of five gets "—" for mesh and time)."""
    if isinstance(row, dict):
        return {k: row.get(k, "—") for k in SUMMARY_COLUMNS}
    figure, quantity, paper, primer, status = row
    return dict(figure=figure, quantity=quantity, paper=paper, primer=primer, mesh="—", time="—", status=status)


def lessons() -> list[Lesson]:
    """Every lesson module of the package, in order of its number."""
    found = [int(m.group(1)) for p in PACKAGE.glob("lesson*.py") if (m := re.fullmatch(r"lesson(\d+)\.py", p.name))]
    return [Lesson(n) for n in sorted(found)]


def get(number) -> Lesson:
    """The lesson ``number`` (an int, "3" or "lesson3"); a ValueError names the lessons there are."""
    s = str(number).lower().removeprefix("lesson")
    known = {l.number: l for l in lessons()}
    if not s.isdigit() or int(s) not in known:
        raise ValueError(f"lesson = {number!r} is not allowed: use one of {sorted(known)}")
    return known[int(s)]


def load_results(folder) -> dict | None:
    """A lesson's ``results.json`` in ``folder`` (None when absent), with ``figure_data.npz`` if there."""
    folder = Path(folder)
    p = folder / "results.json"
    if not p.exists():
        return None
    results = json.loads(p.read_text())
    npz = folder / "figure_data.npz"
    if npz.exists():
        import numpy as np
        with np.load(npz, allow_pickle=False) as data:
            results["figure_data"] = {k: data[k] for k in data.files}
    return results


# --- reading a module without importing it ------------------------------------------------------

@dataclass(frozen=True)
class _Static:
    names: frozenset
    values: dict
    doc: str


_STATIC_CACHE: dict = {}


def _static(path: Path) -> _Static:
    key = (path, path.stat().st_mtime_ns if path.exists() else None)
    if key not in _STATIC_CACHE:
        tree = ast.parse(path.read_text(encoding="utf-8")) if path.exists() else ast.Module(body=[], type_ignores=[])
        names, values = set(), {}
        for node in tree.body:
            if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
                names.add(node.name)
            elif isinstance(node, ast.Assign):
                for t in node.targets:
                    if isinstance(t, ast.Name):
                        names.add(t.id)
                        try:
                            values[t.id] = ast.literal_eval(node.value)
                        except ValueError:
                            pass
        _STATIC_CACHE[key] = _Static(frozenset(names), values, ast.get_docstring(tree) or "")
    return _STATIC_CACHE[key]


def _defines(path: Path, names: set) -> bool:
    return names <= _static(path).names


def _static_value(path: Path, name: str):
    return _static(path).values.get(name)


def _static_title(source: Path, page: Path, number: int) -> str:
    title = _static_value(source, "TITLE")
    if isinstance(title, str):
        return title
    if page.exists():
        for line in page.read_text(encoding="utf-8").splitlines():
            if line.startswith("# "):
                head = line[2:].split("—", 1)[-1].strip()
                return head.split(":")[0].strip()
    doc = _static(source).doc.splitlines()
    return (doc[0].split("—", 1)[-1].strip() if doc else f"lesson {number}")


# --- outputs cached by a hash of the code they run ------------------------------------------------

STAMP = ".primer-cache.json"


def _versions() -> dict:
    from importlib.metadata import PackageNotFoundError, version
    found = {}
    for pkg in ("numpy", "scipy", "scikit-fem", "numba", "matplotlib", "py-pde"):
        try:
            found[pkg] = version(pkg)
        except PackageNotFoundError:
            found[pkg] = None
    return found


def code_key(files, quick: bool, seed: int) -> str | None:
    """SHA-256 of the given source files (paths relative to the package's parent), the run's settings
    and the versions of the numerical libraries; None when a file is gone."""
    import hashlib
    import sys
    h = hashlib.sha256()
    h.update(json.dumps({"quick": quick, "seed": seed, "python": sys.version_info[:2], "versions": _versions()},
                        sort_keys=True).encode())
    for rel in sorted(files):
        p = ROOT / rel
        if not p.is_file():
            return None
        h.update(rel.encode() + b"\0" + p.read_bytes() + b"\0")
    return h.hexdigest()


def cached(lesson: Lesson, out, quick: bool = True, seed: int = 0) -> bool:
    """True when ``out`` holds this lesson's outputs made by the code as it is now (same source files —
    the primer modules the run imported, recorded in its stamp — same settings, same library versions)."""
    stamp = Path(out) / STAMP
    if not stamp.exists() or not (Path(out) / "results.json").exists():
        return False
    try:
        recorded = json.loads(stamp.read_text())
    except json.JSONDecodeError:
        return False
    return recorded.get("key") is not None and recorded["key"] == code_key(recorded.get("files", []), quick, seed)


def run_recorded(number: int, out, quick: bool = True, seed: int = 0) -> None:
    """Run lesson ``number`` into ``out`` (its printing silenced) and write the stamp: the primer source
    files that were imported, and their key. Called in a fresh process by :func:`run_cached`, so the
    recorded files are exactly this lesson's."""
    import contextlib
    import os
    import sys
    out = Path(out)
    stamp = out / STAMP
    stamp.unlink(missing_ok=True)
    with open(os.devnull, "w") as quiet, contextlib.redirect_stdout(quiet):
        get(number).run(out, quick=quick, seed=seed)
    write_stamp(number, out, quick, seed)


def write_stamp(number: int, out, quick: bool = True, seed: int = 0) -> None:
    """Record in ``out`` that lesson ``number`` made it with the code as it is now: the primer source files
    imported in this process (all of them the lesson's, or more when several lessons ran in one process:
    a superset only makes the stamp more careful) and their key (:func:`code_key`)."""
    import sys
    files = set()
    for mod in list(sys.modules.values()):
        f = getattr(mod, "__file__", None)
        if f and Path(f).resolve().is_relative_to(PACKAGE) and Path(f).suffix == ".py":
            files.add(Path(f).resolve().relative_to(ROOT).as_posix())
    (Path(out) / STAMP).write_text(json.dumps({"lesson": number, "files": sorted(files),
                                               "key": code_key(files, quick, seed)}, indent=1) + "\n")


def adopt(lesson: Lesson, source, out, quick: bool = True, seed: int = 0) -> bool:
    """Copy the outputs of ``lesson`` from ``source`` (a folder a run stamped, e.g. ``primer reproduce``'s
    ``lessonN``) into ``out`` when they are :func:`cached` there — made by the code as it is now with the
    same settings; returns True when copied. Nothing is copied from a stale or unstamped folder."""
    import shutil
    if not cached(lesson, source, quick, seed):
        return False
    shutil.rmtree(out, ignore_errors=True)
    shutil.copytree(source, out)
    return True


def run_cached(lesson: Lesson, out, quick: bool = True, seed: int = 0, use_cache: bool = True) -> bool:
    """Make the lesson's outputs in ``out`` unless :func:`cached`; returns True when it ran. The run is a
    fresh Python process (so the stamp records the modules this lesson imports, no other's)."""
    import os
    import subprocess
    import sys
    if use_cache and cached(lesson, out, quick, seed):
        return False
    Path(out).mkdir(parents=True, exist_ok=True)
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    env.setdefault("MPLBACKEND", "Agg")
    code = f"from primer.registry import run_recorded; run_recorded({lesson.number}, {str(out)!r}, {quick!r}, {seed!r})"
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"lesson {lesson.number} failed:\n{proc.stderr[-3000:]}")
    return True
