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
# # Lesson 6 — Many particles
#
# The notebook of lesson 6: run it top to bottom (quick parameters, about a minute
# on two cores). The text of the lesson is on its page; here are the same library calls and the same figures.

# %%
from pathlib import Path

from IPython.display import Image, display

from primer import lesson6 as lesson

# %% [markdown]
# The parameters of the quick run (`primer.lesson6.PARAMETERS["full"]` is the full run: the paper's 15 mm plate, longer shearing):

# %%
params = lesson.PARAMETERS["quick"]
params

# %% [markdown]
# `compute` runs the numerics and returns every number the lesson reports (the same dict that
# `python -m primer.lesson6` writes to `results.json`); `report` prints its tables.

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
out = Path("lesson6-output")
out.mkdir(exist_ok=True)
lesson.plot(results, out)
for png in sorted(out.glob("*.png")):
    display(Image(filename=str(png)))

# %% [markdown]
# ## Exercise
#
# Rayleigh time T_R = π r sqrt(ρ/G)/(0.1631 ν + 0.8766) [s]. Replace the `raise` with your code and run the cell: `check` grades it with the inputs,
# tolerances and hints of `primer check lesson6` (all the exercises are in `lessons/exercises/lesson6.py`).

# %%
import math
from primer.exercises import check


def rayleigh_time(radius, density, shear_modulus, poisson_ratio):
    raise NotImplementedError("your code here")


check("lesson6", rayleigh_time)
