# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Lesson 10 — A lubrication-resolved suspension in a Lees–Edwards cell
#
# The notebook of lesson 10: run it top to bottom (under a minute once numba has compiled the cell's
# kernels). The text of the lesson is on its page; here are the same library calls — `compute`, `report`,
# `plot` — on a run small enough for a notebook.
#
# **This notebook's run is not the lesson's result.** The lesson shears every case until its η_r is
# *steady* and then on to twice that strain (tens of strain units); `PARAMETERS["notebook"]` shears one
# φ for a single strain unit, far too short: the table marks it *NOT STEADY*, and a value that is not
# steady is never used as a result.

# %%
from pathlib import Path

from IPython.display import Image, display

from primer import lesson10 as lesson

# %% [markdown]
# The notebook's parameters (`lesson.PARAMETERS["quick"]` and `["full"]` are the lesson's runs):

# %%
params = lesson.PARAMETERS["notebook"]
params

# %% [markdown]
# `compute` packs the spheres, shears the cell and returns every number the lesson reports — the same
# dict that `python -m primer.lesson10` writes to `results.json`; `report` prints its table. Look at the
# column *status*.

# %%
results = lesson.compute(params)
lesson.report(results)

# %%
results["summary"]

# %% [markdown]
# `plot` draws the lesson's figure from those results alone (a case that is not steady is drawn hollow
# and grey, as no result):

# %%
out = Path("lesson10-output")
out.mkdir(exist_ok=True)
lesson.plot(results, out)
for png in sorted(out.glob("*.png")):
    display(Image(filename=str(png)))

# %% [markdown]
# The lesson's own runs, from a terminal (each writes its figure and `results.json`):
#
# ```bash
# python -m primer.lesson10 --quick   # φ = 0.3, 0.4, 0.5 with and without friction, each to a verified steady η_r (up to 60 strain units); φ = 0.3 between plates
# python -m primer.lesson10           # φ = 0.1 … 0.55, the checks of the numerics; φ = 0.3, 0.4 between plates at H/d = 2.5, 5, 10
# ```
#
# ## Exercise
#
# Boyer, Guazzelli & Pouliquen's fit η_s(φ), the curve the cell is compared with. Replace the `raise` with
# your code and run the cell: `check` grades it with the inputs, tolerances and hints of
# `primer check lesson10` (all the exercises are in `lessons/exercises/lesson10.py`).

# %%
import numpy as np
from primer.exercises import check


def relative_viscosity_boyer(phi):
    raise NotImplementedError("your code here")


check("lesson10", relative_viscosity_boyer)
