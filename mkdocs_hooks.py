"""mkdocs hooks: the lessons' outputs (cached), numbers from runs, the lesson navigation, MathJax.

* Navigation: the lessons, their teacher's notes and notebooks come from :mod:`primer.registry` (one
  list of lessons), inserted into mkdocs.yml's ``nav`` after Home.
* Before the build, each lesson runs at its quick parameters into ``lessons/img/generated/lessonN/``
  (ignored by git): figures, ``results.json``. A lesson runs only when the code it ran last time (the
  primer modules it imported), its settings or the numerical libraries changed, so a warm build with
  unchanged code runs nothing (:func:`primer.registry.run_cached`). ``PRIMER_SITE_LESSONS="1 2 3"``
  chooses the lessons (default: all); ``PRIMER_SITE_CACHE=0`` runs them even when cached;
  ``PRIMER_SITE_FROM=DIR`` takes a lesson's outputs from ``DIR/lessonN`` of a quick ``primer reproduce``
  when that run's stamp matches the code as it is now (:func:`primer.registry.adopt`).
* Numbers from runs: in a page, ``{{ lesson2/gci_p1_at_100/reaction/observed_order :.3f }}`` is the
  value at that path of lesson 2's ``results.json`` (keys and list indices, ``/``-separated), formatted
  by a Python format spec or by ``P`` (per cent with a space: ``:.1P`` → ``4.6 %``) or ``L`` (TeX powers
  of ten, for maths: ``:.1L`` → ``4.2\\times10^{-9}``). ``{{ exercises/lesson3 }}`` is the table of
  lesson 3's exercises with an expected answer each (teacher's notes). The values put in each page are
  listed in ``primer-numbers.json`` of the built site for ``.ci/check_site.py``, which fails on a number
  in a page with ``check_numbers: true`` (front matter) that neither a run nor the page's ``constants``
  produced.
* A lesson's full run, committed (``lessons/full-runs/lessonN/``: its ``results.json`` and figures, with the
  commit and date it ran at): ``{{ lesson8_full/page/... }}`` reads that file as ``{{ lesson8/... }}`` reads
  the quick run's. The build never runs a full lesson.
* The benchmarks page (``lessons/benchmarks.md``): ``{{ benchmarks/dem_table }}`` and the other names of
  ``benchmarks/page.py``'s ``MAKERS`` are tables made from the committed measurement files
  ``benchmarks/results/*.json``, and its figures are drawn from them into ``lessons/img/generated/benchmarks/``
  (again only when those files or ``page.py`` changed). The build never runs a benchmark. The tables are
  listed in ``primer-numbers.json`` too, with their names, so that ``.ci/check_site.py`` can remake them
  from the files.
* MathJax 3 (tex-chtml + its fonts) is copied from the installed package into the built site, so
  pages render maths with no network at view time.
"""
from __future__ import annotations

import importlib.util
import json
import logging
import os
import re
import shutil
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))    # this checkout's primer, whatever is installed
from primer import registry  # noqa: E402

log = logging.getLogger("mkdocs.hooks.primer")
GENERATED = Path("img") / "generated"
BENCHMARKS = Path(__file__).resolve().parent / "benchmarks" / "page.py"
_MANIFEST: dict = {}
_PLACEHOLDER = re.compile(r"\{\{\s*([A-Za-z0-9_./+=\-]+?)\s*(?::\s*([^}\s]*)\s*)?\}\}")


def _chosen() -> list:
    chosen = os.environ.get("PRIMER_SITE_LESSONS")
    known = [l.number for l in registry.lessons()]
    return [int(n) for n in chosen.split() if int(n) in known] if chosen is not None else known


# --- navigation ---------------------------------------------------------------------------------

def on_config(config, **kwargs):
    docs = Path(config["docs_dir"])
    entries = [{f"{l.number} · {l.title}": l.page} for l in registry.lessons()]
    notes = [{f"{l.number} · {l.title}": f"teachers/{l.name}.md"} for l in registry.lessons()
             if (docs / "teachers" / f"{l.name}.md").exists()]
    notebooks = [{f"{l.number} · {l.title}": f"notebooks/{l.name}.ipynb"} for l in registry.lessons() if l.notebook]
    nav = list(config["nav"] or [])
    home = next((i for i, e in enumerate(nav) if isinstance(e, dict) and "Home" in e), -1)
    nav[home + 1:home + 1] = entries
    after = next((i for i, e in enumerate(nav) if isinstance(e, dict) and "Exercises" in e), len(nav) - 1)
    extra = ([{"Notebooks": notebooks}] if notebooks else []) + ([{"Teacher's notes": notes}] if notes else [])
    nav[after + 1:after + 1] = extra
    config["nav"] = nav
    return config


# --- lesson outputs, cached ---------------------------------------------------------------------

def on_pre_build(config, **kwargs):
    docs = Path(config["docs_dir"])
    use_cache = os.environ.get("PRIMER_SITE_CACHE", "1") != "0"
    source = Path(os.environ["PRIMER_SITE_FROM"]) if os.environ.get("PRIMER_SITE_FROM") else None
    for n in _chosen():
        lesson = registry.get(n)
        target = docs / GENERATED / lesson.name
        if use_cache and source and not registry.cached(lesson, target) and registry.adopt(
                lesson, source / lesson.name, target):
            log.info(f"primer: lesson {n} taken from {source} (made by the same code)")
            continue
        ran = registry.run_cached(lesson, target, quick=True, use_cache=use_cache)
        log.info(f"primer: lesson {n} {'ran' if ran else 'cached (code unchanged)'}")
    _write_notebooks(docs)
    _benchmark_figures(docs, use_cache)
    _MANIFEST.clear()


def benchmarks_page():
    """``benchmarks/page.py`` of this checkout (loaded from its file: ``benchmarks/`` is not a package)."""
    name = "primer_benchmarks_page"
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, BENCHMARKS)
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    return sys.modules[name]


def _benchmark_figures(docs: Path, use_cache: bool = True) -> None:
    """The benchmarks page's figures from the committed measurement files, redrawn only when those files or
    ``benchmarks/page.py`` changed (a stamp beside the figures). Reads files; never runs a benchmark."""
    bench = benchmarks_page()
    target = docs / bench.FIGURES
    stamp_file = target / "stamp.json"
    stamp = bench.stamp()
    if use_cache and stamp_file.exists():
        old = json.loads(stamp_file.read_text())
        if old.get("stamp") == stamp and all((target / name).exists() for name in old.get("figures", ["dem.png"])):
            log.info("primer: benchmark figures cached (measurement files unchanged)")
            return
    written = bench.plot(target)
    stamp_file.write_text(json.dumps({"stamp": stamp, "figures": [p.name for p in written]}) + "\n")
    log.info(f"primer: benchmark figures drawn from benchmarks/results ({', '.join(p.name for p in written)})")


def _write_notebooks(docs: Path) -> None:
    """Each lesson's notebook (jupytext percent text in notebooks/) as an .ipynb with its outputs, executed
    at quick parameters — only when the notebook text or its lesson's code changed (same stamps)."""
    with_nb = [l for l in registry.lessons() if l.notebook and l.number in _chosen()]
    if not with_nb:
        return
    from primer import notebooks
    for lesson in with_nb:
        target = docs / "notebooks" / f"{lesson.name}.ipynb"
        notebooks.build_cached(lesson, target, docs / GENERATED / lesson.name)


# --- numbers from runs --------------------------------------------------------------------------

FULL_RUNS = Path("full-runs")
"""Committed results of lessons' full runs (``lessons/full-runs/lessonN/results.json`` and figures), too long
for a build: ``{{ lesson8_full/... }}`` reads them. The build never runs them."""


def _results(docs: Path, name: str):
    if name.endswith("_full"):
        p = docs / FULL_RUNS / name.removesuffix("_full") / "results.json"
        return json.loads(p.read_text()) if p.exists() else None
    p = docs / GENERATED / name / "results.json"
    return json.loads(p.read_text()) if p.exists() else None


def _lookup(data, path: list):
    for part in path:
        if isinstance(data, list):
            data = data[int(part)]
        else:
            data = data[part]
    return data


def format_value(value, spec: str | None) -> str:
    """``value`` formatted by ``spec``: a Python format spec, or one ending in ``P`` (per cent, with a
    space before %) or ``L`` (scientific in TeX: ``4.2\\times10^{-9}``)."""
    if isinstance(value, str):
        return value
    if value is None:
        return "—"
    spec = spec or ""
    if spec.endswith("P"):
        inner = spec[:-1] or ".1f"
        inner += "" if inner[-1].isalpha() else "f"
        return f"{100 * value:{inner}} %"
    if spec.endswith("L"):
        mantissa, exponent = f"{value:{spec[:-1] or '.1'}e}".split("e")
        exponent = int(exponent)
        if exponent == 0:
            return mantissa
        if float(mantissa) in (1.0, -1.0):
            return ("-" if mantissa.startswith("-") else "") + f"10^{{{exponent}}}"
        return f"{mantissa}\\times10^{{{exponent}}}"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return str(value)
    if not spec and isinstance(value, float):
        spec = ".4g"
    return format(value, spec)


def _exercise_table(lesson: str) -> str:
    """Teacher's notes: lesson's exercises with the first fixed input and the reference answer."""
    import numpy as np
    from primer.exercises import EXERCISES
    from primer.exercises.grader import _fmt, _inputs, _lesson_number
    rows = ["| function | what | example input | expected answer | rtol |", "|---|---|---|---|---|"]
    for ex in EXERCISES[_lesson_number(lesson)]:
        case = next(iter(ex.cases(np.random.default_rng(0))))
        answer = ex.reference(**case)
        cell = lambda s: s.replace("|", "\\|").replace("\n", " ")
        rows.append(f"| `{ex.name}` | {cell(ex.title)} | `{cell(_inputs(case))}` | `{cell(_fmt(answer))}` | {ex.rtol:g} |")
    return "\n".join(rows)


def on_page_markdown(markdown, page, config, files, **kwargs):
    docs = Path(config["docs_dir"])
    used, benchmarks = [], {}

    def replace(m):
        path, spec = m.group(1).split("/"), m.group(2)
        if path[0] == "exercises" and len(path) == 2:
            table = _exercise_table(path[1])
            used.append(table)
            return table
        if path[0] == "benchmarks" and len(path) == 2:
            try:
                text = benchmarks_page().markdown(path[1])
            except ValueError as e:
                log.warning(f"{page.file.src_uri}: {{{{ {m.group(1)} }}}}: {e}")
                return "(missing)"
            used.append(text)
            benchmarks[path[1]] = text
            return text
        data = _results(docs, path[0])
        if data is None:
            log.warning(f"{page.file.src_uri}: {{{{ {m.group(1)} }}}} needs {path[0]}'s results, which this build "
                        f"did not make (PRIMER_SITE_LESSONS?)")
            return "(not run)"
        try:
            text = format_value(_lookup(data, path[1:]), spec)
        except (KeyError, IndexError, ValueError, TypeError) as e:
            log.warning(f"{page.file.src_uri}: {{{{ {m.group(1)} }}}} is not in {path[0]}'s results.json ({e!r})")
            return "(missing)"
        used.append(text)
        return text

    out = _PLACEHOLDER.sub(replace, markdown)
    meta = page.meta or {}
    _MANIFEST[page.url or "index.html"] = {"source": page.file.src_uri, "check": bool(meta.get("check_numbers")),
                                           "values": used, "constants": [str(c) for c in meta.get("constants", [])]}
    if benchmarks:
        _MANIFEST[page.url or "index.html"]["benchmarks"] = benchmarks
    return out


def on_post_build(config, **kwargs):
    site = Path(config["site_dir"])
    (site / "primer-numbers.json").write_text(json.dumps(_MANIFEST, indent=1, ensure_ascii=False) + "\n")
    import mathjax  # the django-static-mathjax package
    src = Path(mathjax.__file__).parent / "static" / "mathjax" / "es5"
    dst = site / "js" / "mathjax"
    dst.mkdir(parents=True, exist_ok=True)
    shutil.copy2(src / "tex-chtml.js", dst / "tex-chtml.js")
    fonts = dst / "output" / "chtml" / "fonts"
    if fonts.exists():
        shutil.rmtree(fonts)
    shutil.copytree(src / "output" / "chtml" / "fonts", fonts)
    ext = dst / "input" / "tex" / "extensions"    # autoloaded TeX packages (\\boldsymbol, …)
    if ext.exists():
        shutil.rmtree(ext)
    shutil.copytree(src / "input" / "tex" / "extensions", ext)
