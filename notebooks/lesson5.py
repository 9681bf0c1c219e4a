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
# # Lesson 5 — Contact mechanics
#
# The notebook of lesson 5: run it top to bottom (quick parameters, under a minute
# on two cores). The text of the lesson is on its page; here are the same library calls and the same figures.

# %%
from pathlib import Path

from IPython.display import Image, display

from primer import lesson5 as lesson

# %% [markdown]
# The parameters of the quick run (`primer.lesson5.PARAMETERS["full"]` is the full run: more speeds,
# restitutions, time steps and angles, and e = 0.5 in the stick–slip study):

# %%
params = lesson.PARAMETERS["quick"]
params

# %% [markdown]
# `compute` runs the impacts and returns every number the lesson reports (the same dict that
# `python -m primer.lesson5` writes to `results.json`); `report` prints its tables.

# %%
results = lesson.compute(params)
lesson.report(results)

# %% [markdown]
# The paper-vs-primer rows of this lesson (figure, quantity, paper, primer, mesh, simulated time, status):

# %%
results["summary"]

# %% [markdown]
# `plot` draws the lesson's figures from those results alone:

# %%
out = Path("lesson5-output")
out.mkdir(exist_ok=True)
lesson.plot(results, out)
for png in sorted(out.glob("*.png")):
    display(Image(filename=str(png)))

# %% [markdown]
# ## Exercise
#
# LIGGGHTS damping ratio β = ln e / sqrt(ln² e + π²) [-] of a restitution coefficient e ∈ (0, 1]. Replace the `raise` with your code and run the cell: `check` grades it with the inputs,
# tolerances and hints of `primer check lesson5` (all the exercises are in `lessons/exercises/lesson5.py`).

# %%
import math
import numpy as np
from primer.exercises import check


def damping_ratio(restitution):
    raise NotImplementedError("your code here")


check("lesson5", damping_ratio)
