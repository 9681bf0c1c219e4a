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
# The notebook of lesson 6: run it top to bottom (quick parameters, a few seconds
# to minutes). The text of the lesson is on its page; here are the same library calls and the same figures.

# %%
from pathlib import Path

from IPython.display import Image, display

from primer import lesson6 as lesson

# %% [markdown]
# This lesson runs as one call (quick parameters); it writes its figures and `results.json` to `out`:

# %%
out = Path("lesson6-output")
results = lesson.run(["--quick", "--out", str(out)])

# %%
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
