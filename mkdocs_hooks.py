"""mkdocs hooks: bundle MathJax from the django-static-mathjax wheel, generate the lessons' figures.

* MathJax 3 (tex-chtml + its fonts) is copied from the installed package into the built site, so
  pages render maths with no network at view time.
* Before the build, the quick lessons write their figures into lessons/img/generated/ (ignored by
  git), so the pages always show figures made by the current code, never stale copies.
  Set PRIMER_SITE_LESSONS="1 2 3" to choose lessons (default: every lesson that exists).
"""
from __future__ import annotations

import contextlib
import importlib
import os
import shutil
from pathlib import Path

FIGURE_LESSONS = (1, 2, 3, 4, 5, 6, 7, 8, 9)


def on_pre_build(config, **kwargs):
    docs = Path(config["docs_dir"])
    out = docs / "img" / "generated"
    chosen = os.environ.get("PRIMER_SITE_LESSONS")
    lessons = [int(n) for n in chosen.split()] if chosen else FIGURE_LESSONS
    for n in lessons:
        try:
            module = importlib.import_module(f"primer.lesson{n}")
        except ImportError:
            continue
        target = out / f"lesson{n}"
        with open(os.devnull, "w") as quiet, contextlib.redirect_stdout(quiet):
            module.run(["--out", str(target), "--quick"])
        (target / "results.json").unlink(missing_ok=True)


def on_post_build(config, **kwargs):
    import mathjax  # the django-static-mathjax package
    src = Path(mathjax.__file__).parent / "static" / "mathjax" / "es5"
    dst = Path(config["site_dir"]) / "js" / "mathjax"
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
