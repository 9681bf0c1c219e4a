"""The exercise grader: ``primer check lessonN [--file PATH]`` (or ``python -m primer.exercises lessonN``).

It loads the student's file by path, refuses it if it imports :mod:`primer` (the reference solutions
live there), calls each exercise function on fixed and random inputs, compares with the reference at
the exercise's tolerance and prints, for each function, ``ok`` or what was expected, what came back
and a hint. Exit status 0 when every exercise of the lesson passes.

The import guard has three layers:

1. the file's syntax tree is scanned before it runs (``import primer…``, ``from primer… import``,
   ``importlib.import_module("primer…")``, ``__import__("primer…")``, ``exec("import primer…")``);
2. the file, and every call of its functions, runs *sealed*: the ``primer`` modules are taken out of
   ``sys.modules`` and an import hook refuses them, and the module's ``__import__`` refuses them too,
   so imports built at run time (``importlib.import_module("pri" + "mer")``) fail as well;
3. the graded functions must be defined in the student's file (an alias of a library function is
   refused).
"""
from __future__ import annotations

import argparse
import ast
import builtins
import contextlib
import copy
import csv
import functools
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
import traceback
import types
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .catalog import EXERCISES, Exercise, lesson_numbers

FORBIDDEN_ROOT = "primer"
_DYNAMIC_IMPORTERS = {"import_module", "__import__", "find_spec", "spec_from_file_location", "run_module",
                      "exec", "eval", "compile", "SourceFileLoader"}


class ForbiddenImport(ImportError):
    """The student's file tried to import primer (where the reference solutions live)."""


def _forbidden(name) -> bool:
    return isinstance(name, str) and (name == FORBIDDEN_ROOT or name.startswith(FORBIDDEN_ROOT + "."))


def scan_source(source: str, filename: str = "<exercise>") -> list[str]:
    """Lines of the source that import primer (statically or through importlib / __import__ / exec)."""
    tree = ast.parse(source, filename)
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [f"line {node.lineno}: import {a.name}" for a in node.names if _forbidden(a.name)]
        elif isinstance(node, ast.ImportFrom):
            if node.level == 0 and _forbidden(node.module):
                found.append(f"line {node.lineno}: from {node.module} import …")
            elif node.level > 0:
                found.append(f"line {node.lineno}: relative import (from {'.' * node.level}{node.module or ''} import …)")
        elif isinstance(node, ast.Call):
            fn = node.func
            name = fn.attr if isinstance(fn, ast.Attribute) else getattr(fn, "id", "")
            if name in _DYNAMIC_IMPORTERS:
                for arg in ast.walk(node):
                    if isinstance(arg, ast.Constant) and isinstance(arg.value, str) and (
                            _forbidden(arg.value.strip()) or "import primer" in arg.value
                            or "from primer" in arg.value or "primer.exercises" in arg.value):
                        found.append(f"line {node.lineno}: {name}({arg.value!r})")
                        break
    return found


class _RefusePrimer:
    """A ``sys.meta_path`` finder that refuses every primer module."""

    @staticmethod
    def find_spec(name, path=None, target=None):
        if _forbidden(name):
            raise ForbiddenImport(f"exercise files may not import {name!r}: the reference solutions live in primer. "
                                  "Use numpy, scipy and math only.")
        return None


@contextlib.contextmanager
def sealed():
    """Run student code with primer out of reach: hidden from sys.modules and refused by an import hook."""
    hidden = {k: sys.modules.pop(k) for k in [k for k in sys.modules if _forbidden(k)]}
    finder = _RefusePrimer()
    sys.meta_path.insert(0, finder)
    try:
        yield
    finally:
        try:
            sys.meta_path.remove(finder)
        except ValueError:
            pass
        for k in [k for k in sys.modules if _forbidden(k)]:    # whatever got imported meanwhile
            del sys.modules[k]
        sys.modules.update(hidden)


def sealed_call(fn):
    """``fn`` wrapped so that each call runs :func:`sealed`."""
    @functools.wraps(fn)
    def call(*args, **kwargs):
        with sealed():
            return fn(*args, **kwargs)
    return call


def _guarded_import(name, globals=None, locals=None, fromlist=(), level=0):
    if level > 0 or _forbidden(name):
        raise ForbiddenImport(f"exercise files may not import {name!r}: the reference solutions live in primer. "
                              "Use numpy, scipy and math only.")
    return builtins.__import__(name, globals, locals, fromlist, level)


@dataclass
class LoadResult:
    module: types.ModuleType | None
    refused: list[str] = field(default_factory=list)
    error: str = ""


def load_student(path) -> LoadResult:
    """Run the student's file as a fresh module (not put in sys.modules) under the import guard."""
    path = Path(path)
    if not path.is_file():
        return LoadResult(None, error=f"file = {str(path)!r} does not exist (give --file PATH to your exercise file)")
    source = path.read_text(encoding="utf-8")
    try:
        refused = scan_source(source, str(path))
    except SyntaxError as e:
        return LoadResult(None, error=f"{path}: syntax error on line {e.lineno}: {e.msg}")
    if refused:
        return LoadResult(None, refused=refused)
    mod = types.ModuleType(f"_primer_exercise_{path.stem}")
    mod.__file__ = str(path)
    guarded = dict(builtins.__dict__)
    guarded["__import__"] = _guarded_import
    mod.__dict__["__builtins__"] = guarded
    try:
        with sealed():
            exec(compile(source, str(path), "exec"), mod.__dict__)
    except ForbiddenImport as e:
        return LoadResult(None, refused=[str(e)])
    except Exception as e:   # noqa: BLE001 - a student's file can raise anything
        return LoadResult(None, error=f"{path} raised while loading: {type(e).__name__}: {e}")
    return LoadResult(mod)


# --- grading -------------------------------------------------------------------------------------

@dataclass
class Outcome:
    exercise: Exercise
    status: str            # "ok" | "fail" | "todo" | "missing" | "error" | "refused"
    message: str = ""
    cases: int = 0


def _fmt(x) -> str:
    if isinstance(x, np.ndarray):
        with np.printoptions(precision=10, threshold=12, edgeitems=3, linewidth=100):
            return np.array2string(x, separator=", ")
    if isinstance(x, (float, np.floating)):
        return f"{float(x):.12g}"
    if isinstance(x, (tuple, list)):
        return "(" + ", ".join(_fmt(v) for v in x) + ")"
    return repr(x)


def _as_outputs(x):
    return list(x) if isinstance(x, (tuple, list)) else [x]


def _compare(got, expected, rtol, atol, scales=None) -> str | None:
    """None when ``got`` matches ``expected``; else a sentence that says why not."""
    exp, g = _as_outputs(expected), _as_outputs(got)
    if len(exp) > 1 and len(g) != len(exp):
        return f"expected {len(exp)} values (a tuple), got {len(g)}"
    for i, (e, v) in enumerate(zip(exp, g)):
        which = f"output {i + 1}: " if len(exp) > 1 else ""
        e = np.asarray(e, dtype=float)
        try:
            v = np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            return f"{which}could not turn {type(v).__name__} into numbers"
        if v.shape != e.shape:
            try:
                np.broadcast_to(v, e.shape)
            except ValueError:
                return f"{which}expected shape {e.shape}, got shape {v.shape}"
            if v.size != e.size:
                return f"{which}expected shape {e.shape}, got shape {v.shape}"
            v = v.reshape(e.shape)
        if not np.all(np.isfinite(v) == np.isfinite(e)):
            return f"{which}non-finite values (NaN/inf) where none are expected, or the other way round"
        fin = np.isfinite(e)
        if not np.all(v[~fin] == e[~fin]):
            return f"{which}infinite values differ"
        if fin.any():
            scale = np.max(np.abs(e[fin]))
            if scales is not None:
                scale = max(scale, float(scales[i]))
            err = np.max(np.abs(v[fin] - e[fin]))
            bound = rtol * scale if scale > 0 else atol
            if not err <= max(bound, atol):
                rel = err / scale if scale > 0 else err
                return f"{which}off by {rel:.3e} {'(relative)' if scale > 0 else '(absolute)'}; tolerance {rtol:g}"
    return None


def grade_exercise(ex: Exercise, module, seed: int = 0) -> Outcome:
    """Grade the function ``ex.name`` of the student's ``module`` (it must be defined in that file)."""
    fn = getattr(module, ex.name, None)
    if fn is None:
        return Outcome(ex, "missing", f"no function called {ex.name!r} in your file")
    if not callable(fn):
        return Outcome(ex, "missing", f"{ex.name!r} in your file is not a function")
    code = getattr(fn, "__code__", None)
    if code is None or Path(code.co_filename).resolve() != Path(module.__file__).resolve():
        return Outcome(ex, "refused", f"{ex.name!r} is not defined in your file (it is an alias of a function "
                                      "from elsewhere): write it yourself")
    return grade_function(ex, fn, seed)


def grade_function(ex: Exercise, fn, seed: int = 0) -> Outcome:
    """Call ``fn`` on the exercise's inputs (each call :func:`sealed`) and compare with the reference."""
    fn = sealed_call(fn)
    rng = np.random.default_rng([seed, ex.lesson, sum(map(ord, ex.name))])
    n = 0
    for kwargs in ex.cases(rng):
        expected = ex.reference(**copy.deepcopy(kwargs))
        try:
            got = fn(**copy.deepcopy(kwargs))
        except NotImplementedError:
            return Outcome(ex, "todo", "not implemented yet (the function still raises NotImplementedError)", n)
        except ForbiddenImport as e:
            return Outcome(ex, "refused", str(e), n)
        except Exception as e:   # noqa: BLE001
            tb = traceback.extract_tb(e.__traceback__)[-1]
            return Outcome(ex, "error", f"raised {type(e).__name__}: {e} (line {tb.lineno} of {Path(tb.filename).name})\n"
                                        f"    input:    {_inputs(kwargs)}", n)
        why = _compare(got, expected, ex.rtol, ex.atol, ex.scales(kwargs) if ex.scales else None)
        n += 1
        if why is not None:
            return Outcome(ex, "fail", f"{why}\n    input:    {_inputs(kwargs)}\n    expected: {_fmt(expected)}\n"
                                       f"    got:      {_fmt(got)}", n)
    for extra in ex.extra_checks:
        try:
            why = extra(fn)
        except NotImplementedError:
            return Outcome(ex, "todo", "not implemented yet (the function still raises NotImplementedError)", n)
        except ForbiddenImport as e:
            return Outcome(ex, "refused", str(e), n)
        except Exception as e:   # noqa: BLE001
            return Outcome(ex, "error", f"raised {type(e).__name__}: {e} in the assembled check", n)
        if why is not None:
            return Outcome(ex, "fail", why, n)
        n += 1
    return Outcome(ex, "ok", f"{n} cases", n)


def _inputs(kwargs) -> str:
    return ", ".join(f"{k}={_fmt(v)}" for k, v in kwargs.items())


@dataclass(repr=False)
class Report:
    lesson: int
    path: Path
    outcomes: list[Outcome]
    load_error: str = ""
    refused: list[str] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        return not self.load_error and not self.refused and all(o.status == "ok" for o in self.outcomes)

    def as_dict(self) -> dict:
        return {"lesson": self.lesson, "file": str(self.path), "passed": self.passed, "load_error": self.load_error,
                "refused": self.refused,
                "exercises": [{"name": o.exercise.name, "status": o.status, "message": o.message, "cases": o.cases}
                              for o in self.outcomes]}

    def __repr__(self) -> str:
        n_ok = sum(o.status == "ok" for o in self.outcomes)
        return f"<Report lesson{self.lesson} {self.path}: {n_ok}/{len(self.outcomes)} passed>"

    def text(self) -> str:
        lines = [f"lesson {self.lesson} exercises — {self.path}"]
        if self.refused:
            lines.append("  REFUSED: your file imports primer, where the reference solutions live. Exercise files may "
                         "use numpy, scipy and math only:")
            lines += [f"    {r}" for r in self.refused]
            return "\n".join(lines)
        if self.load_error:
            lines.append(f"  could not load your file: {self.load_error}")
            return "\n".join(lines)
        marks = {"ok": "ok  ", "todo": "TODO", "fail": "FAIL", "missing": "MISS", "error": "ERR ", "refused": "REFUSED"}
        for o in self.outcomes:
            lines.append(f"  [{marks[o.status]}] {o.exercise.name} — {o.exercise.title}: {o.message.splitlines()[0] if o.message else ''}")
            lines += [f"  {line}" for line in o.message.splitlines()[1:]]
            if o.status in ("fail", "error") and o.exercise.hint:
                lines.append(f"      hint: {o.exercise.hint}")
        n_ok = sum(o.status == "ok" for o in self.outcomes)
        lines.append(f"  {n_ok}/{len(self.outcomes)} passed" + ("  — well done!" if self.passed else ""))
        return "\n".join(lines)


def default_file(lesson: int) -> Path:
    """lessons/exercises/lessonN.py in the current folder, else in the primer checkout."""
    here = Path.cwd() / "lessons" / "exercises" / f"lesson{lesson}.py"
    if here.exists():
        return here
    return Path(__file__).resolve().parents[2] / "lessons" / "exercises" / f"lesson{lesson}.py"


def _lesson_number(lesson) -> int:
    s = str(lesson).lower().removeprefix("lesson")
    try:
        n = int(s)
    except ValueError:
        n = -1
    if n not in EXERCISES:
        raise ValueError(f"lesson = {lesson!r} is not allowed: use one of "
                         f"{', '.join(f'lesson{k}' for k in lesson_numbers())}")
    return n


def grade(lesson, path=None, seed: int = 0) -> Report:
    """Grade the exercise file of ``lesson`` (1–8 or "lessonN") at ``path`` (default: :func:`default_file`)."""
    n = _lesson_number(lesson)
    path = Path(path) if path is not None else default_file(n)
    loaded = load_student(path)
    if loaded.refused or loaded.module is None:
        return Report(n, path, [], loaded.error, loaded.refused)
    return Report(n, path, [grade_exercise(ex, loaded.module, seed) for ex in EXERCISES[n]])


def check_functions(lesson, functions=(), named=None, seed: int = 0) -> Report:
    """Grade functions given as objects (a notebook cell's): see :func:`primer.exercises.check`."""
    n = _lesson_number(lesson)
    by_name = {ex.name: ex for ex in EXERCISES[n]}
    given = {getattr(f, "__name__", repr(f)): f for f in functions} | dict(named or {})
    if not given:
        raise ValueError(f"functions = () is not allowed: give at least one of lesson{n}'s functions "
                         f"({', '.join(by_name)})")
    unknown = [k for k in given if k not in by_name]
    if unknown:
        raise ValueError(f"function name(s) {unknown} are not exercises of lesson{n}: allowed {list(by_name)}")
    outcomes = []
    for name, fn in given.items():
        ex = by_name[name]
        if not callable(fn):
            outcomes.append(Outcome(ex, "missing", f"{name!r} is not a function"))
        elif _forbidden(getattr(fn, "__module__", "") or ""):
            outcomes.append(Outcome(ex, "refused", f"{name!r} comes from {fn.__module__}: write it yourself"))
        else:
            outcomes.append(grade_function(ex, fn, seed))
    return Report(n, Path("<notebook>"), outcomes)


# --- a class of files: each in its own process, with a time limit ---------------------------------

@dataclass
class FileGrade:
    """The grade of one file of a class: ``status`` is "passed", "failed", "refused", "load error",
    "timeout" (over the time limit: an endless loop) or "crashed" (the process died without a report)."""

    path: Path
    status: str
    seconds: float
    report: dict | None = None
    detail: str = ""

    @property
    def score(self) -> int:
        return sum(e["status"] == "ok" for e in (self.report or {}).get("exercises", []))


def class_files(paths) -> list[Path]:
    """The files to grade: each path itself, or a folder's ``*.py`` files (sorted; no ``__init__.py``,
    ``conftest.py``)."""
    files = []
    for p in map(Path, paths):
        if p.is_dir():
            files += sorted(f for f in p.glob("*.py") if f.name not in ("__init__.py", "conftest.py"))
        else:
            files.append(p)
    return files


def _tail(path: Path, limit: int = 1200) -> str:
    data = path.read_bytes()[-limit:] if path.exists() else b""
    return data.decode("utf-8", errors="replace").strip()


def grade_in_process(lesson: int, path: Path, timeout: float, seed: int = 0) -> FileGrade:
    """Grade one file in a fresh ``python -m primer.exercises`` process, killed (with all it started)
    after ``timeout`` seconds. A crash or a timeout is this file's grade, never the grader's failure."""
    path = Path(path)
    env = dict(os.environ)
    root = str(Path(__file__).resolve().parents[2])          # the same primer as this process
    env["PYTHONPATH"] = root + os.pathsep + env.get("PYTHONPATH", "") if env.get("PYTHONPATH") else root
    env.setdefault("MPLBACKEND", "Agg")
    with tempfile.TemporaryDirectory(prefix="primer-grade-") as tmp:
        tmp = Path(tmp)
        err = tmp / "stderr.txt"
        cmd = [sys.executable, "-m", "primer.exercises", f"lesson{lesson}", "--file", str(path), "--seed", str(seed),
               "--out", str(tmp)]
        t0 = time.perf_counter()
        with open(err, "wb") as err_f:
            proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=err_f,
                                    env=env, start_new_session=True)
            try:
                code = proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
                return FileGrade(path, "timeout", time.perf_counter() - t0,
                                 detail=f"stopped after the time limit of {timeout:g} s (an endless loop?)")
        seconds = time.perf_counter() - t0
        report_file = tmp / f"check_lesson{lesson}.json"
        if not report_file.exists():
            why = f"signal {-code}" if code < 0 else f"exit code {code}"
            tail = _tail(err).splitlines()
            return FileGrade(path, "crashed", seconds, detail=f"the process ended ({why}) without a report"
                             + (f": {tail[-1]}" if tail else ""))
        report = json.loads(report_file.read_text())
    if report["refused"]:
        return FileGrade(path, "refused", seconds, report, "imports primer: " + "; ".join(report["refused"]))
    if report["load_error"]:
        return FileGrade(path, "load error", seconds, report, report["load_error"])
    first = next((e for e in report["exercises"] if e["status"] != "ok"), None)
    return FileGrade(path, "passed" if report["passed"] else "failed", seconds, report,
                     f"{first['name']}: {first['status']}: {first['message'].splitlines()[0] if first['message'] else ''}"
                     if first else "")


def grade_class(lesson, paths, timeout: float = 60.0, seed: int = 0, jobs: int = 1) -> list[FileGrade]:
    """Grade every file of ``paths`` (files or folders) for ``lesson``, each in its own process."""
    n = _lesson_number(lesson)
    if not timeout > 0:
        raise ValueError(f"timeout = {timeout!r} is not allowed: the time limit per file must be > 0 s")
    if not (isinstance(jobs, int) and jobs >= 1):
        raise ValueError(f"jobs = {jobs!r} is not allowed: give a whole number of processes >= 1")
    files = class_files(paths)
    if not files:
        raise ValueError(f"paths = {[str(p) for p in paths]!r} hold no .py file to grade")
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        return list(pool.map(lambda f: grade_in_process(n, f, timeout, seed), files))


def write_grades_csv(grades, lesson, path) -> Path:
    """One row per file: file, status, score, out of, seconds, each exercise's status, detail."""
    n = _lesson_number(lesson)
    names = [ex.name for ex in EXERCISES[n]]
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(["file", "status", "score", "out_of", "seconds", *names, "detail"])
        for g in grades:
            per = {e["name"]: e["status"] for e in (g.report or {}).get("exercises", [])}
            w.writerow([str(g.path), g.status, g.score, len(names), f"{g.seconds:.1f}",
                        *[per.get(k, "" if per else g.status) for k in names], g.detail])
    return path


def main(argv=None) -> int:
    p = argparse.ArgumentParser(
        prog="primer check", description="Grade your solutions of a lesson's exercises; with several files, a "
        "folder or --csv, grade a class: each file in its own process, with a time limit.")
    p.add_argument("lesson", help="lesson1 … lesson10 (or just the number)")
    p.add_argument("--file", type=Path, nargs="+", default=None, metavar="PATH",
                   help="your exercise file (default: lessons/exercises/lessonN.py); several files or folders "
                        "grade a class")
    p.add_argument("--seed", type=int, default=0, help="seed of the random test inputs (default: %(default)s)")
    p.add_argument("--out", type=Path, default=None,
                   help="also write the report to OUT/check_lessonN.json (default: print only)")
    p.add_argument("--csv", type=Path, default=None, help="class mode: write one row per file to this CSV file")
    p.add_argument("--timeout", type=float, default=60.0,
                   help="class mode: time limit per file in seconds (default: %(default)s)")
    p.add_argument("--jobs", type=int, default=1, help="class mode: files graded at once (default: %(default)s)")
    args = p.parse_args(argv)
    files = args.file or []
    if len(files) > 1 or args.csv is not None or any(f.is_dir() for f in files):
        try:
            grades = grade_class(args.lesson, files or [default_file(_lesson_number(args.lesson))],
                                 args.timeout, args.seed, args.jobs)
        except ValueError as e:
            p.error(str(e))
        n = _lesson_number(args.lesson)
        total = len(EXERCISES[n])
        print(f"lesson {n}: {len(grades)} files, time limit {args.timeout:g} s each")
        width = max(len(str(g.path)) for g in grades)
        for g in grades:
            print(f"  {str(g.path):{width}s}  {g.score}/{total}  {g.status:10s} {g.seconds:5.1f} s  {g.detail}")
        print(f"  {sum(g.status == 'passed' for g in grades)} of {len(grades)} passed every exercise")
        if args.csv is not None:
            print(f"  grades: {write_grades_csv(grades, n, args.csv)}")
        if args.out is not None:
            args.out.mkdir(parents=True, exist_ok=True)
            (args.out / f"class_lesson{n}.json").write_text(json.dumps(
                [{"file": str(g.path), "status": g.status, "score": g.score, "seconds": g.seconds, "detail": g.detail,
                  "report": g.report} for g in grades], indent=2, ensure_ascii=False))
        return 0 if all(g.status == "passed" for g in grades) else 1
    try:
        report = grade(args.lesson, files[0] if files else None, args.seed)
    except ValueError as e:
        p.error(str(e))
    print(report.text())
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / f"check_lesson{report.lesson}.json").write_text(json.dumps(report.as_dict(), indent=2, ensure_ascii=False))
    return 0 if report.passed else 1


if __name__ == "__main__":
    sys.exit(main())
