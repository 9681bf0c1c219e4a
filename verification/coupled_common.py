"""Helpers the coupled studies (:mod:`.coupled_sector`, :mod:`.coupled_long_run`, :mod:`.coupled_stiffness`)
share: block means of a series along the strain, and writing a study's page with its committed files."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np


def block_means(strain, width: float, *series) -> tuple:
    """The blocks [0, w), [w, 2w), … of ``strain`` [rim strain units] that hold more than one sample: their
    centres and the mean of each of ``series`` (arrays beside ``strain``) over each. Returns (centres,
    means of the first series, means of the second, …) as lists."""
    strain = np.asarray(strain, float)
    edges = np.arange(0.0, strain[-1] + 1e-9, width)
    idx = np.digitize(strain, edges) - 1
    full = [b for b in range(len(edges) - 1) if (idx == b).sum() > 1]
    return ([float(0.5 * (edges[b] + edges[b + 1])) for b in full],
            *([float(np.asarray(y)[idx == b].mean()) for b in full] for y in series))


def publish(page: Path, text: str, copies=()) -> None:
    """Write a study's site page ``page`` and copy each (made, committed) file of ``copies`` — its figure, its
    results — to where the site and the lessons read it."""
    for made, committed in copies:
        Path(committed).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(made, committed)
    Path(page).write_text(text)
