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
# # Lesson 11 — A sensitivity atlas
#
# The notebook of lesson 11: the same library calls as the lesson (`compute`, `report`, `plot`) on a run
# small enough for a notebook (about a minute once numba has cached the coupled kernels).
#
# **This notebook's run is not the lesson's result.** `PARAMETERS["notebook"]` runs two rows of the atlas
# (`default` and `no_buoyancy`) at φ = 10 % and 100 s⁻¹ for 0.05 s: a fifth of the fluid's diffusion time
# H²ρ/η = 0.25 s, far too short to be steady. Every number it prints is marked *NOT STEADY*: the numbers of a
# transient, not results. The lesson's quick run (`python -m primer.lesson11 --quick`) runs each case to a
# steady torque.

# %%
from pathlib import Path

from IPython.display import Image, display

from primer import lesson11 as lesson

# %% [markdown]
# The rows of the atlas, each a change of the default case (from `primer/atlas.toml`):

# %%
lesson.notes()

# %% [markdown]
# The notebook's parameters (`lesson.PARAMETERS["quick"]` and `["full"]` are the lesson's runs). The cases
# go to a folder per version of the code, one file each: run the cell again and nothing is recomputed.

# %%
params = lesson.PARAMETERS["notebook"]
params

# %%
results = lesson.compute(params)
lesson.report(results)

# %% [markdown]
# Each run gives four torques (`lesson.MEASURES`); the table compares each with the same measure of the pure
# fluid. Look at the column *status*, and at the summary rows, whose status says "NOT STEADY":

# %%
results["summary"]

# %%
out = Path("lesson11-output")
out.mkdir(exist_ok=True)
lesson.plot(results, out)
for png in sorted(out.glob("*.png")):
    display(Image(filename=str(png)))

# %% [markdown]
# The lesson's own runs, from a terminal:
#
# ```bash
# python -m primer.lesson11 --quick   # 4 rows at φ = 10 %, 100 and 20 1/s, each to a steady torque
# python -m primer.lesson11           # every row at φ = 10 % and 30 %, up to the paper's 4 s
# ```
