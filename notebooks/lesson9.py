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
# # Lesson 9 — Beyond the paper: relative viscosity
#
# The notebook of lesson 9: run it top to bottom (about a minute on two cores once numba has compiled
# and cached the coupled kernels; the first run in a fresh checkout compiles them first, which takes
# several minutes). The text of the lesson is on its page; here are the same library calls —
# `compute`, `report`, `plot` — on a run small enough for a notebook.
#
# **This notebook's run is not the lesson's result.** The lesson runs every case until its torque is
# *steady* (at least one diffusion time and 20 rim strain units, then no drift and a standard error
# ≤ 0.5 %); its quick run takes several minutes. Here `PARAMETERS["notebook"]` runs one φ,
# with and without lubrication, against the pure fluid, for 0.05 s on a narrow wedge (2π/32): a fifth of
# the fluid's diffusion time H²ρ/η = 0.25 s, so far too short to be steady. The lesson says so: its table
# prints the ratios this short run reached, each marked *NOT STEADY* — numbers of a transient, not results
# — and a relative viscosity that is not steady is never used as one (it is not drawn, and the summary
# says "not steady").

# %%
from pathlib import Path

from IPython.display import Image, display

from primer import lesson9 as lesson

# %% [markdown]
# The notebook's parameters (`lesson.PARAMETERS["quick"]` and `["full"]` are the lesson's runs):

# %%
params = lesson.PARAMETERS["notebook"]
params

# %% [markdown]
# `compute` runs the pure fluid and each φ with and without lubrication (each in its own process) and
# returns every number the lesson reports — the same dict that `python -m primer.lesson9` writes to
# `results.json`; `report` prints its table. Look at the column *steady*.

# %%
results = lesson.compute(params)
lesson.report(results)

# %% [markdown]
# How the lesson reports a run that is not steady: the flag and the time run of each case, and the
# paper-vs-primer rows, whose value is the text "not steady" instead of a number:

# %%
[(r["phi"], r["lubrication"], round(r["t_end"], 3), r["steady"]) for r in results["runs"]]

# %%
results["summary"]

# %% [markdown]
# `plot` draws the lesson's figure from those results alone: the theories and the paper's points, and
# only the steady primer points — none, for this run:

# %%
out = Path("lesson9-output")
out.mkdir(exist_ok=True)
lesson.plot(results, out)
for png in sorted(out.glob("*.png")):
    display(Image(filename=str(png)))

# %% [markdown]
# The lesson's own runs, from a terminal (each writes its figure and `results.json`):
#
# ```bash
# python -m primer.lesson9 --quick   # φ = 0.10, 0.30 with and without lubrication, each to a steady torque
# python -m primer.lesson9           # φ = 0.05, 0.10, 0.20, 0.30, each to a steady torque (up to 4 s of flow)
# ```
#
# ## Exercise
#
# The sphere–plane squeeze resistance of the plate films (Cox & Brenner 1967). Replace the `raise` with
# your code and run the cell: `check` grades it with the inputs, tolerances and hints of
# `primer check lesson9` (all the exercises are in `lessons/exercises/lesson9.py`).

# %%
import numpy as np
from primer.exercises import check


def wall_squeeze_resistance(viscosity, radius, gap):
    raise NotImplementedError("your code here")


check("lesson9", wall_squeeze_resistance)
