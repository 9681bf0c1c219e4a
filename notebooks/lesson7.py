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
# # Lesson 7 — Fluid–particle forces
#
# The notebook of lesson 7: run it top to bottom (quick parameters, a few seconds
# to minutes). The text of the lesson is on its page; here are the same library calls and the same figures.

# %%
from pathlib import Path

from IPython.display import Image, display

from primer import lesson7 as lesson

# %% [markdown]
# The parameters of the quick run (`primer.lesson7.PARAMETERS["full"]` are the paper's full ones):

# %%
params = lesson.PARAMETERS["quick"]
params

# %% [markdown]
# `compute` runs the numerics and returns every number the lesson reports (the same dict that
# `python -m primer.lesson7` writes to `results.json`); `report` prints its tables.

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
out = Path("lesson7-output")
out.mkdir(exist_ok=True)
lesson.plot(results, out)
for png in sorted(out.glob("*.png")):
    display(Image(filename=str(png)))

# %% [markdown]
# ## Exercise
#
# Voidage exponent χ = 3.7 − 0.65 exp(−(1.5 − log₁₀ Re_p)²/2) [-] (Eq 33); reynolds: array of Re_p > 0. Replace the `raise` with your code and run the cell: `check` grades it with the inputs,
# tolerances and hints of `primer check lesson7` (all the exercises are in `lessons/exercises/lesson7.py`).

# %%
import numpy as np
from primer.exercises import check


def di_felice_exponent(reynolds):
    raise NotImplementedError("your code here")


check("lesson7", di_felice_exponent)
