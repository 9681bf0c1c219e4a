"""The steady-state rule and its statistics: batch means against a process with a known correlation,
the verdict on signals whose answer is known, and the claim "steady" tested on a coupled run."""
import math

import numpy as np
import pytest

from primer.convergence import batch_means
from primer.trackers import SteadyState


def ar1(n, rho, seed=0, sigma=1.0):
    """x_k = rho x_{k-1} + sigma sqrt(1 - rho²) e_k: unit variance, correlation time (1 + rho)/(1 - rho)."""
    rng = np.random.default_rng(seed)
    e = rng.standard_normal(n) * sigma * math.sqrt(1 - rho**2)
    x = np.empty(n)
    x[0] = rng.standard_normal() * sigma
    for k in range(1, n):
        x[k] = rho * x[k - 1] + e[k]
    return x


def test_batch_means_error_of_a_correlated_series():
    """For AR(1) with rho = 0.9 the true standard error of the mean is σ √((1+ρ)/(1-ρ)/n) = 4.36 σ/√n:
    over 200 independent series the batch-means SE must match the scatter of the means within 15 %
    (the scatter of 200 sample standard deviations is ±5 %, the batch estimate's bias ≤ 5 % at 20
    batches of 1,000), while the naive std/√n is 4.4× too small."""
    rho, n = 0.9, 20_000
    means, errors, naive, ineff = [], [], [], []
    for seed in range(200):
        x = ar1(n, rho, seed)
        sm = batch_means(x, 20)
        means.append(sm.mean), errors.append(sm.standard_error), ineff.append(sm.statistical_inefficiency)
        naive.append(x.std() / math.sqrt(n))
    truth = math.sqrt((1 + rho) / (1 - rho) / n)
    assert np.std(means) == pytest.approx(truth, rel=0.15)
    assert np.mean(errors) == pytest.approx(truth, rel=0.15)
    assert np.mean(naive) < truth / 3
    assert np.mean(ineff) == pytest.approx((1 + rho) / (1 - rho), rel=0.2)


def test_batch_means_refuses_bad_batching():
    with pytest.raises(ValueError, match="n_batches"):
        batch_means(np.ones(10), 1)
    with pytest.raises(ValueError, match="cannot fill"):
        batch_means(np.ones(3), 4)


def _run(t, x, **kw):
    """A SteadyState fed the signal x(t) (its value callable reads the state it is handed)."""
    tracker = SteadyState(lambda t, value: value, **kw)
    for ti, xi in zip(t, x):
        tracker.handle(ti, xi)
    return tracker


def test_steady_state_verdicts():
    t = np.linspace(1e-3, 10.0, 10_000)
    noise = 1e-3 * ar1(t.size, 0.8, 3)
    # a stationary signal: steady once past min_time, not before
    st = _run(t, 1.0 + noise, min_time=4.0, rtol=1e-3)
    assert st.steady and 4.0 <= st.at_time < 4.5
    # the same noise on a drift of 0.5 % per unit time (at the first test, t = 1, the window and the
    # quarter before it differ by ~8 combined standard errors, and more later): never steady
    st = _run(t, 1.0 + 5e-3 * t + noise, min_time=1.0, rtol=1e-2)
    assert not st.steady
    # steady but not precise enough for the asked rtol
    st = _run(t, 1.0 + 30 * noise, min_time=1.0, rtol=1e-5)
    assert not st.steady
    # a noiseless exponential approach (a particle-free fluid): its batch-means errors shrink with its
    # drift, so the one-error test alone fails for ever (drift ~ 3 errors at any t); steady once the
    # drift between the window and the quarter before is below rtol/50 of the mean, not before
    signal = 1.0 + 0.1 * np.exp(-5.0 * t)
    st = _run(t, signal, min_time=1.0, rtol=5e-3)
    assert st.steady and st.drift_abs <= 1e-4 and abs(st.drift) > 1.0     # by the floor, not by one error
    assert 4.0 < st.at_time < 4.5          # ~ where 0.1 e^{-5t/4} (the quarter's excess) falls to ~1e-4
    with pytest.raises(ValueError, match="n_batches"):
        SteadyState(lambda t, s: 0.0, min_time=1.0, n_batches=3)
    with pytest.raises(ValueError, match="min_time"):
        SteadyState(lambda t, s: 0.0, min_time=-1.0)


def test_a_steady_verdict_holds_when_the_run_is_continued():
    """The claim tested: a coupled case declared steady by run_to_steady_state, continued to twice its
    time, moves by at most two combined standard errors. A small plate (R = 3 mm, ~340 particles), a
    viscosity of 10 mPa s (diffusion time 25 ms; the particles stay neutrally buoyant, τ_p = 0.22 ms,
    so the coupling step is 0.1 ms) and γ̇_R = 400/s (20 strain units in 50 ms) keep it short; the rule
    is the lessons' own. (A run with ρ_f = 100 kg/m³ and heavy particles was never steady by 200 strain
    units: its contact torque kept growing as the particles were flung outwards.)"""
    from primer.coupling.rheometer import SuspensionCase, run_to_steady_state, steady_min_time
    case = SuspensionCase(phi=0.10, shear_rate=400.0, plate_radius=3e-3, viscosity=1e-2, cfd_dt=1e-4, t_end=1.0)
    res, _, sim = run_to_steady_state(case, verify=True, rtol=5e-3)
    assert res["steady"] and res["steady_at"] >= steady_min_time(case)
    assert res["strain_units"] >= 20.0 - 1e-9
    v = res["verdict"]
    assert v["continued_to"] == pytest.approx(2 * v["declared_at"], abs=2 * case.cfd_dt)
    assert v["moved_by_standard_errors"] <= 2.0


class _StandIn:
    """A stand-in for :class:`CoupledRheometer` with a torque whose answer is known: white noise of 1 %
    about 1 N m, and, in the run that continues a declared case (the only call that names ``t_end``),
    about ``1 + shift``."""

    def __init__(self, case, shift, shift_at=None, noise=0.01):
        from primer.coupling.rheometer import CouplingRecord
        self.case, self.shift, self.n, self.time, self.records, self.noise = case, shift, 1, 0.0, [], noise
        self.shift_at = shift_at      # if given: the torque steps to 1 + shift at this time [s], whoever calls
        self._record, self._rng = CouplingRecord, np.random.default_rng(3)

    def failures_to(self, folder, name):
        """No DEM here: nothing can stop."""

    def run(self, t_end=None, trackers=(), checkpoint=None, until=None):
        from primer.trackers import TrackerCollection
        level = 1.0 if t_end is None else 1.0 + self.shift
        t_end = self.case.t_end if t_end is None else t_end
        observers = TrackerCollection(trackers)
        observers.initialize(self.time, self)
        while self.time < t_end - 1e-12:
            self.time += self.case.cfd_dt
            if self.shift_at is not None:
                level = 1.0 + self.shift * (self.time > self.shift_at)
            T = level * (1.0 + self.noise * self._rng.standard_normal())
            self.records.append(self._record(self.time, T, 0.0, T, 1.0, 0, 0.0, 0.0, 0.0, 0.0, 0.0, T, T))
            observers.handle(self.time, self)
            if until is not None and until(self):
                break
        observers.finalize(self.time, self)
        return self.records

    def torque_history(self):
        from primer.coupling.rheometer import CoupledRheometer
        return CoupledRheometer.torque_history(self)          # the real one: it reads the records only


@pytest.mark.parametrize("shift, held", [(0.0, True), (0.02, False)])
def test_a_verdict_that_does_not_hold_is_not_steady(shift, held):
    """run_to_steady_state(verify=True) on a signal whose answer is known: stationary noise is declared
    steady and holds when continued; a torque that moves by 2 % (about 40 of its standard errors) after
    the verdict makes the case not steady, with the verdict kept in the summary. The end time (0.5 s)
    leaves no time to search on after the continuation: the record is then that of the whole run."""
    from primer.coupling.rheometer import SuspensionCase, run_to_steady_state
    case = SuspensionCase(phi=0.10, t_end=0.5, cfd_dt=1e-3)
    res, _, sim = run_to_steady_state(case, verify=True, sim=_StandIn(case, shift))
    v = res["verdict"]
    assert res["declared_steady"] and v["held"] is held and res["steady"] is held
    assert res["refused_verdicts"] == []
    if not held:
        assert res["t_end"] == pytest.approx(sim.time) and sim.time >= case.t_end - 1e-9
    assert (v["moved_by_standard_errors"] <= 2.0) is held
    assert v["continued_to"] == pytest.approx(2 * v["declared_at"], abs=2 * case.cfd_dt)


def test_trackers_given_to_the_run_see_every_step_the_continuation_too():
    """run_to_steady_state's ``trackers`` observe every coupling step, those of a verdict's continuation
    included (the long-run study records its layer counts this way)."""
    from primer.coupling.rheometer import SuspensionCase, run_to_steady_state
    from primer.trackers import Tracker

    class Count(Tracker):
        def __init__(self):
            self.times = []

        def handle(self, t, state):
            self.times.append(t)

    case = SuspensionCase(phi=0.10, t_end=0.5, cfd_dt=1e-3)
    count = Count()
    res, _, sim = run_to_steady_state(case, verify=True, sim=_StandIn(case, 0.0), trackers=(count,))
    assert "verdict" in res and res["verdict"]["continued_to"] > res["verdict"]["declared_at"]
    assert count.times == [r.time for r in sim.records]


def test_a_refused_verdict_searches_on_to_the_next_plateau():
    """A torque that steps by 2 % at 0.4 s: the verdict declared before the step is refused when
    continued, the case runs on, and the rule finds the new plateau — declared on the second half of
    the longer run, tested again, held — so the case is steady at 1.02, with the refused verdict kept."""
    from primer.coupling.rheometer import SuspensionCase, run_to_steady_state
    case = SuspensionCase(phi=0.10, t_end=8.0, cfd_dt=1e-3)
    res, _, sim = run_to_steady_state(case, verify=True, sim=_StandIn(case, 0.02, shift_at=0.4))
    assert res["steady"] and res["declared_steady"]
    assert len(res["refused_verdicts"]) >= 1
    first = res["refused_verdicts"][0]
    assert first["declared_at"] < 0.4 < first["continued_to"] and not first["held"]
    v = res["verdict"]
    assert v["held"] and v["declared_at"] > first["continued_to"] - 1e-9
    assert res["total_torque"] == pytest.approx(1.02, abs=3 * res["total_torque_error"])
    assert sim.time < case.t_end          # it stopped once a verdict held



def test_a_noiseless_converged_torque_is_verified():
    """A torque that is constant to the last digit (the particle-free fluid at a low rate reaches it): its
    standard errors are 0, it did not move, and the verdict holds (lesson 8's full run divided by the
    zero combined error here)."""
    from primer.coupling.rheometer import SuspensionCase, run_to_steady_state
    case = SuspensionCase(phi=0.10, t_end=2.0, cfd_dt=1e-3)
    res, _, _ = run_to_steady_state(case, verify=True, sim=_StandIn(case, 0.0, noise=0.0))
    assert res["steady"] and res["verdict"]["held"] and res["verdict"]["moved_by_standard_errors"] == 0.0


def test_run_to_the_end_time_tests_the_rule_once_on_its_second_half():
    """stop_when_steady=False: the run goes to t_end although stationary noise was steady long before,
    and the record is that of the whole run's second half; with verify it is refused by name."""
    from primer.coupling.rheometer import SuspensionCase, run_to_steady_state
    case = SuspensionCase(phi=0.10, t_end=1.5, cfd_dt=1e-3)
    res, _, sim = run_to_steady_state(case, sim=_StandIn(case, 0.0), stop_when_steady=False)
    assert sim.time == pytest.approx(case.t_end) and res["t_end"] == pytest.approx(case.t_end)
    assert res["steady"] and res["steady_at"] == pytest.approx(case.t_end)
    assert res["total_torque"] == pytest.approx(1.0, abs=3 * res["total_torque_error"])
    with pytest.raises(ValueError, match="verify = True is not allowed with stop_when_steady = False"):
        run_to_steady_state(case, sim=_StandIn(case, 0.0), stop_when_steady=False, verify=True)


def test_a_continued_run_is_judged_on_its_whole_history():
    """A run continued from its records (as a restart from a checkpoint or a run's last state gives it) must
    get the verdict, the drift and the second-half values of the same run made in one go: the rule's
    windows are fractions of the whole run. Before, the continuation's tracker held only its own samples:
    its 'quarter before' the window was empty (no drift, never steady) or a part of it."""
    from primer.coupling.rheometer import SuspensionCase, run_to_steady_state
    case = SuspensionCase(phi=0.10, t_end=1.5, cfd_dt=1e-3)
    one, _, _ = run_to_steady_state(case, sim=_StandIn(case, 0.0), stop_when_steady=False)
    first = _StandIn(case, 0.0)
    run_to_steady_state(SuspensionCase(phi=0.10, t_end=0.75, cfd_dt=1e-3), sim=first, stop_when_steady=False)
    first.case = case
    two, _, _ = run_to_steady_state(case, sim=first, stop_when_steady=False)
    assert one["steady"] and two["steady"]
    for key in ("drift_standard_errors", "total_torque", "total_torque_error", "t_end"):
        assert two[key] == pytest.approx(one[key], rel=1e-12), key
