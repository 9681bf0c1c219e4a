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
# # Lesson 2 — A Newtonian solve with scikit-fem
#
# The notebook of lesson 2: run it top to bottom (quick parameters, a few seconds
# to minutes). The text of the lesson is on its page; here are the same library calls and the same figures.

# %%
from pathlib import Path

from IPython.display import Image, display

from primer import lesson2 as lesson

# %% [markdown]
# The parameters of the quick run (`primer.lesson2.PARAMETERS["full"]` are the paper's full ones):

# %%
params = lesson.PARAMETERS["quick"]
params

# %% [markdown]
# `compute` runs the numerics and returns every number the lesson reports (the same dict that
# `python -m primer.lesson2` writes to `results.json`); `report` prints its tables.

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
out = Path("lesson2-output")
out.mkdir(exist_ok=True)
lesson.plot(results, out)
for png in sorted(out.glob("*.png")):
    display(Image(filename=str(png)))

# %% [markdown]
# ## Exercise
#
# Observed (apparent) order of convergence p of Celik et al. (2008), from three meshes. Replace the `raise` with your code and run the cell: `check` grades it with the inputs,
# tolerances and hints of `primer check lesson2` (all the exercises are in `lessons/exercises/lesson2.py`).

# %%
import numpy as np
from primer.exercises import check


def observed_order(h, phi):
    raise NotImplementedError("your code here")


check("lesson2", observed_order)
