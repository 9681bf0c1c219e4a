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
# # Lesson 4 — Time and inertia
#
# The notebook of lesson 4: run it top to bottom (quick parameters, a few seconds
# to minutes). The text of the lesson is on its page; here are the same library calls and the same figures.

# %%
from pathlib import Path

from IPython.display import Image, display

from primer import lesson4 as lesson

# %% [markdown]
# The parameters of the quick run (`primer.lesson4.PARAMETERS["full"]` are the paper's full ones):

# %%
params = lesson.PARAMETERS["quick"]
params

# %% [markdown]
# `compute` runs the numerics and returns every number the lesson reports (the same dict that
# `python -m primer.lesson4` writes to `results.json`); `report` prints its tables.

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
out = Path("lesson4-output")
out.mkdir(exist_ok=True)
lesson.plot(results, out)
for png in sorted(out.glob("*.png")):
    display(Image(filename=str(png)))

# %% [markdown]
# ## Exercise
#
# f(z, t) = v_θ/(rΩ) [-] for a fluid at rest set in motion by the top plate at t = 0. Replace the `raise` with your code and run the cell: `check` grades it with the inputs,
# tolerances and hints of `primer check lesson4` (all the exercises are in `lessons/exercises/lesson4.py`).

# %%
import numpy as np
from primer.exercises import check


def spin_up_profile(z, t, gap, kinematic_viscosity):
    raise NotImplementedError("your code here")


check("lesson4", spin_up_profile)
