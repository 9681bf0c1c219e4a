"""Observers called by long-running drivers (the py-pde tracker idea): progress, history, output.

A tracker is any callable ``tracker(t, state)``; it may also have ``finalize()``. Solvers call
trackers and never print. Combine several with :class:`Trackers`.
"""
from __future__ import annotations

import sys
from dataclasses import dataclass, field

from tqdm.auto import tqdm


class Trackers:
    """Call several trackers in turn; ``finalize`` them all at the end."""

    def __init__(self, *trackers):
        self.trackers = [t for t in trackers if t is not None]

    def __call__(self, t, state):
        for tr in self.trackers:
            tr(t, state)

    def finalize(self):
        for tr in self.trackers:
            if hasattr(tr, "finalize"):
                tr.finalize()


class ProgressBar:
    """A tqdm progress bar over simulated time [s], with ETA; silent when ``disable`` or not a TTY."""

    def __init__(self, t_end: float, description: str = "", disable: bool | None = None, unit: str = "s"):
        self.t_end = float(t_end)
        self.last = 0.0
        self.bar = tqdm(total=self.t_end, desc=description, unit=unit, leave=False,
                        disable=(not sys.stderr.isatty()) if disable is None else disable,
                        bar_format="{l_bar}{bar}| {n:.3g}/{total:.3g} {unit} [{elapsed}<{remaining}]")

    def __call__(self, t, state=None):
        self.bar.update(max(0.0, float(t) - self.last))
        self.last = float(t)

    def finalize(self):
        self.bar.close()


@dataclass
class Every:
    """Call ``fn(t, state)`` every ``interval`` calls (e.g. every 100 steps)."""

    interval: int
    fn: object
    _count: int = field(default=0, init=False)

    def __call__(self, t, state):
        self._count += 1
        if self._count % self.interval == 0:
            self.fn(t, state)


@dataclass
class History:
    """Record ``quantity(t, state)`` (a float or a dict of floats) at every call."""

    quantity: object
    times: list = field(default_factory=list)
    values: list = field(default_factory=list)

    def __call__(self, t, state):
        self.times.append(float(t))
        self.values.append(self.quantity(t, state))


class SteadyState:
    """Detect a statistically steady signal: the means of the last two windows of ``window`` samples
    agree within ``rtol`` of their magnitude plus two standard errors. ``value(t, state)`` is sampled
    at every call; ``steady`` becomes True once the test passes (and stays True)."""

    def __init__(self, value, window: int = 50, rtol: float = 5e-3):
        self.value, self.window, self.rtol = value, int(window), float(rtol)
        self.samples: list = []
        self.steady = False
        self.at_time = None

    def __call__(self, t, state):
        self.samples.append(float(self.value(t, state)))
        w = self.window
        if self.steady or len(self.samples) < 2 * w:
            return
        import numpy as np
        a, b = np.array(self.samples[-2 * w:-w]), np.array(self.samples[-w:])
        se = np.sqrt(a.var() / w + b.var() / w)
        if abs(b.mean() - a.mean()) <= self.rtol * abs(b.mean()) + 2 * se:
            self.steady, self.at_time = True, float(t)

    def mean_and_error(self):
        """Mean of the last window and its standard error (samples treated as independent)."""
        import numpy as np
        b = np.array(self.samples[-self.window:])
        return float(b.mean()), float(b.std() / np.sqrt(max(len(b), 1)))
