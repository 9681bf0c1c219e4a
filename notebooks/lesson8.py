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
# # Lesson 8 — The suspension rheometer
#
# The notebook of lesson 8: run it top to bottom (about a minute on two cores once numba has compiled
# and cached the coupled kernels; the first run in a fresh checkout compiles them first, which takes
# several minutes). The text of the lesson is on its page; here are the same library calls —
# `compute`, `report`, `plot` — on a run small enough for a notebook.
#
# **This notebook's run is not the lesson's result.** The lesson runs every case until its torque is
# *steady* (at least one diffusion time and 20 rim strain units, then no drift and a standard error
# ≤ 0.5 %); its quick run takes several minutes. Here `PARAMETERS["notebook"]` runs one φ
# against the pure fluid at one rate for 0.05 s on a narrow wedge (2π/32): a fifth of the fluid's diffusion
# time H²ρ/η = 0.25 s, so far too short to be steady. The lesson says so: the tables print the torques
# this short run reached, each marked *NOT STEADY* — numbers of a transient, not results — and a value
# that is not steady is never used as one (no increase over the fluid, no fit, grey points in the figure,
# "not steady" in the summary).

# %%
from pathlib import Path

from IPython.display import Image, display

from primer import lesson8 as lesson

# %% [markdown]
# The notebook's parameters (`lesson.PARAMETERS["quick"]` and `["full"]` are the lesson's runs):

# %%
params = lesson.PARAMETERS["notebook"]
params

# %% [markdown]
# `compute` runs the cases (each in its own process) and returns every number the lesson reports — the
# same dict that `python -m primer.lesson8` writes to `results.json`; `report` prints its tables. Look
# at the column *steady* and at `t [s]`, the time each case ran.

# %%
results = lesson.compute(params)
lesson.report(results)

# %% [markdown]
# How the lesson reports a run that is not steady: the flag of each case, and the paper-vs-primer row,
# whose value is the text "not steady" instead of a number:

# %%
[(c["phi"], c["shear_rate"], round(c["t_end"], 3), c["steady"]) for c in results["cases"]]

# %%
results["summary"]

# %% [markdown]
# `plot` draws the lesson's figures from those results alone (the torque points are grey: not steady;
# the particle views are those of the notebook's short run, not of the paper's 4 s):

# %%
out = Path("lesson8-output")
out.mkdir(exist_ok=True)
lesson.plot(results, out)
for png in sorted(out.glob("*.png")):
    display(Image(filename=str(png)))

# %% [markdown]
# The lesson's own runs, from a terminal (each writes its figures and `results.json`):
#
# ```bash
# python -m primer.lesson8 --quick   # three φ × two rates, each to a steady torque
# python -m primer.lesson8           # three φ × five rates, Fig 8 to 4 s with three seeds, the checks, the sector study
# ```
#
# ## Exercise
#
# First-order fit T = a γ̇_R + b of a torque curve (the lesson's fits of Fig 7). Replace the `raise` with
# your code and run the cell: `check` grades it with the inputs, tolerances and hints of
# `primer check lesson8` (all the exercises are in `lessons/exercises/lesson8.py`).

# %%
import numpy as np
from primer.exercises import check


def first_order_fit(shear_rate, torque):
    raise NotImplementedError("your code here")


check("lesson8", first_order_fit)
