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
# The notebook of lesson 5: run it top to bottom (quick parameters, a few seconds
# to minutes). The text of the lesson is on its page; here are the same library calls and the same figures.

# %%
from pathlib import Path

from IPython.display import Image, display

from primer import lesson5 as lesson

# %% [markdown]
# This lesson runs as one call (quick parameters); it writes its figures and `results.json` to `out`:

# %%
out = Path("lesson5-output")
results = lesson.run(["--quick", "--out", str(out)])

# %%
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
