"""Observers of long runs, with one protocol for every driver (py-pde's trackers): a tracker is told
``initialize(t, state)`` before the first step, ``handle(t, state)`` after every step and
``finalize(t, state)`` at the end — also when the run is interrupted. Solvers call trackers and never
print. A plain callable ``f(t, state)`` is accepted wherever a tracker is (:func:`as_tracker`).

``state`` is whatever the driver advances: the coupled rheometer, a DEM simulation, a swirl iterate.
"""
from __future__ import annotations

import math
import sys

import numpy as np
from tqdm.auto import tqdm

from .convergence import SeriesMean, batch_means


class Tracker:
    """Base class: override :meth:`handle` (and :meth:`initialize` / :meth:`finalize` if needed)."""

    def initialize(self, t, state) -> None:
        pass

    def handle(self, t, state) -> None:
        raise NotImplementedError

    def finalize(self, t, state) -> None:
        pass


class CallbackTracker(Tracker):
    """A plain function ``fn(t, state)`` called at every step."""

    def __init__(self, fn):
        self.fn = fn

    def handle(self, t, state):
        self.fn(t, state)


def as_tracker(tracker) -> Tracker:
    """``tracker`` itself if it is a :class:`Tracker`, else a :class:`CallbackTracker` around the callable."""
    if isinstance(tracker, Tracker):
        return tracker
    if callable(tracker):
        return CallbackTracker(tracker)
    raise TypeError(f"tracker = {tracker!r} is not allowed: give a Tracker or a callable f(t, state)")


class TrackerCollection(Tracker):
    """Several trackers told in turn (``None`` entries are skipped)."""

    def __init__(self, trackers=()):
        self.trackers = [as_tracker(t) for t in trackers if t is not None]

    def initialize(self, t, state):
        for tr in self.trackers:
            tr.initialize(t, state)

    def handle(self, t, state):
        for tr in self.trackers:
            tr.handle(t, state)

    def finalize(self, t, state):
        for tr in self.trackers:
            tr.finalize(t, state)


class ProgressBar(Tracker):
    """A tqdm progress bar over simulated time [s], with ETA; silent when ``disable`` or not a TTY.
    ``postfix(t, state)`` (optional) returns a short status text shown beside the bar."""

    def __init__(self, t_end: float, description: str = "", disable: bool | None = None, unit: str = "s",
                 postfix=None):
        self.t_end, self.description, self.unit, self.postfix = float(t_end), description, unit, postfix
        self.disable = (not sys.stderr.isatty()) if disable is None else disable
        self.bar = None
        self.last = 0.0

    def initialize(self, t, state=None):
        self.last = float(t)
        self.bar = tqdm(total=self.t_end, initial=float(t), desc=self.description, unit=self.unit, leave=False,
                        disable=self.disable,
                        bar_format="{l_bar}{bar}| {n:.3g}/{total:.3g} {unit} [{elapsed}<{remaining}]{postfix}")

    def handle(self, t, state=None):
        if self.bar is None:
            self.initialize(0.0, state)
        self.bar.update(max(0.0, float(t) - self.last))
        self.last = float(t)
        if self.postfix is not None and not self.disable:
            self.bar.set_postfix_str(self.postfix(t, state), refresh=False)

    def finalize(self, t=None, state=None):
        if self.bar is not None:
            self.bar.close()


class Every(Tracker):
    """Tell ``tracker`` only every ``interval`` steps (initialize and finalize always)."""

    def __init__(self, interval: int, tracker):
        if int(interval) < 1:
            raise ValueError(f"interval = {interval!r} is not allowed: it must be an integer ≥ 1")
        self.interval, self.tracker, self.count = int(interval), as_tracker(tracker), 0

    def initialize(self, t, state):
        self.tracker.initialize(t, state)

    def handle(self, t, state):
        self.count += 1
        if self.count % self.interval == 0:
            self.tracker.handle(t, state)

    def finalize(self, t, state):
        self.tracker.finalize(t, state)


class History(Tracker):
    """Record ``quantity(t, state)`` (a float or a dict of floats) at every step."""

    def __init__(self, quantity):
        self.quantity = quantity
        self.times: list = []
        self.values: list = []

    def handle(self, t, state):
        self.times.append(float(t))
        self.values.append(self.quantity(t, state))


class SteadyState(Tracker):
    """Steady state of a noisy signal ``value(t, state)``, with physics in the rule.

    The verdict is tested only once ``t ≥ min_time`` — the caller states it from the physics (fluid
    diffusion times H²ρ/η, strain units γ̇ t, relaxation times). At time t the *window* is the second
    half of the run, (t/2, t]; it is steady when

    * its mean agrees within one combined standard error with the mean of the quarter before it,
      (t/4, t/2] — the check "run it twice as long", applied to the run so far: a signal that still
      drifts moves between the two, whatever the noise does at any one instant — and
    * the standard error of its mean is at most ``rtol`` × |mean| (the result is as precise as asked),

    with every standard error from batch means (:func:`primer.convergence.batch_means`), not std/√n of
    correlated samples. A drift below ``rtol`` / 50 of the mean counts as none: a noiseless signal
    (a particle-free fluid approaching its steady state) has batch-means errors that shrink with its
    drift, and the one-error test alone would wait for round-off. :attr:`drift_abs` keeps the last
    |window − quarter| difference, a systematic error to quote beside the standard error. The test runs
    every ``check_every`` samples; ``steady`` stays True once set. :meth:`result` gives the window's
    mean, standard error and statistical inefficiency."""

    DRIFT_FLOOR = 1.0 / 50.0
    """The drift that counts as none, as a fraction of ``rtol`` × |mean|."""

    def __init__(self, value, min_time: float, rtol: float = 5e-3, n_batches: int = 10, check_every: int = 25):
        for name, v in (("min_time", min_time), ("rtol", rtol)):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"{name} = {v!r} is not allowed: it must be a finite number ≥ 0")
        if int(n_batches) < 4:
            raise ValueError(f"n_batches = {n_batches!r} is not allowed: it must be an integer ≥ 4")
        self.value, self.min_time, self.rtol = value, float(min_time), float(rtol)
        self.n_batches, self.check_every = int(n_batches), max(1, int(check_every))
        self.times: list = []
        self.samples: list = []
        self.steady = False
        self.at_time = None
        self.drift = None         # (mean of the window - mean of the quarter before) / combined SE
        self.drift_abs = None     # |mean of the window - mean of the quarter before|, in the signal's units

    def extend(self, times, samples) -> None:
        """Samples observed before this tracker was attached (a run continued from its history): the
        rule's windows are fractions of the whole run, so they must hold the samples since its start."""
        self.times.extend(float(t) for t in times)
        self.samples.extend(float(x) for x in samples)

    def judge_once(self, drift_tolerance: float) -> bool:
        """The rule applied once to the whole series (a run to its end time, or a stored history): at least
        :attr:`min_time` run, and :meth:`test` with the drift allowed up to ``drift_tolerance``."""
        return bool(self.times and self.times[-1] >= self.min_time and self.test(drift_tolerance))

    def handle(self, t, state):
        self.times.append(float(t))
        self.samples.append(float(self.value(t, state)))
        if self.steady or t < self.min_time or len(self.samples) % self.check_every:
            return
        if self.test():
            self.steady, self.at_time = True, float(t)

    def _part(self, lo: float, hi: float) -> np.ndarray:
        t = np.asarray(self.times)
        return np.asarray(self.samples)[(t > lo * t[-1]) & (t <= hi * t[-1])] if t.size else np.zeros(0)

    def window(self) -> np.ndarray:
        """The samples of the second half of the run (by time)."""
        return self._part(0.5, 1.0)

    def test(self, drift_tolerance: float = 1.0) -> bool:
        """The drift and precision test on the current window (see the class docstring); the drift may be
        up to ``drift_tolerance`` combined standard errors (1 as the run goes: it is tested again and
        again until it passes; a test made once needs more, or stationary noise fails it one time in three)."""
        w, before = self.window(), self._part(0.25, 0.5)
        if before.size < self.n_batches:
            return False
        a, b = batch_means(before, self.n_batches // 2), batch_means(w, self.n_batches)
        combined = math.hypot(a.standard_error, b.standard_error)
        self.drift = (b.mean - a.mean) / combined if combined > 0 else (0.0 if b.mean == a.mean else math.inf)
        self.drift_abs = abs(b.mean - a.mean)
        no_drift = abs(self.drift) <= drift_tolerance or self.negligible(self.drift_abs, b.mean)
        return no_drift and b.standard_error <= self.rtol * abs(b.mean)

    def negligible(self, difference: float, mean: float) -> bool:
        """Whether a change of the mean by ``difference`` is below the drift that counts as none."""
        return abs(difference) <= self.DRIFT_FLOOR * self.rtol * abs(mean)

    def result(self) -> SeriesMean:
        """Mean of the window and its batch-means standard error."""
        w = self.window()
        return batch_means(w, min(self.n_batches, max(2, w.size)))
