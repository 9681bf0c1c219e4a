"""Newton's method with backtracking on the residual norm, for the nonlinear FEM systems."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.sparse.linalg import spsolve


class NewtonError(RuntimeError):
    """Newton did not converge; ``history`` holds (relative update, residual norm) per iteration."""

    def __init__(self, message, history):
        super().__init__(message + "\n  iteration  relative update   residual\n" + "\n".join(
            f"  {i:9d}  {du:15.3e}  {res:10.3e}" for i, (du, res) in enumerate(history, 1)))
        self.history = history


@dataclass
class NewtonReport:
    iterations: int
    history: list = field(default_factory=list)   # (relative update, residual norm after the step)


def newton(x, free, residual, jacobian, *, tol=1e-10, max_iterations=20, line_search=True):
    """Solve residual(x)[free] = 0 for x[free]; Dirichlet entries of x are left as given.

    residual(x) -> full residual vector; jacobian(x) -> full sparse matrix. Convergence: relative
    update ‖δx‖/‖x‖ ≤ tol. With ``line_search`` the step is halved (≤ 8 times) until the residual
    norm decreases. Returns (x, NewtonReport); raises NewtonError with the history on failure.
    """
    x = x.copy()
    history = []
    F = residual(x)[free]
    fnorm = np.linalg.norm(F)
    scale = max(np.linalg.norm(x), 1e-300)
    for it in range(1, max_iterations + 1):
        J = jacobian(x)[free][:, free].tocsc()
        dx = spsolve(J, -F)
        if not np.all(np.isfinite(dx)):
            raise NewtonError("Newton step is not finite (singular Jacobian?)", history)
        step = 1.0
        for _ in range(9 if line_search else 1):
            trial = x.copy()
            trial[free] += step * dx
            F_trial = residual(trial)[free]
            f_trial = np.linalg.norm(F_trial)
            if not line_search or (np.isfinite(f_trial) and f_trial <= (1.0 - 1e-4 * step) * fnorm) or fnorm == 0:
                break
            step *= 0.5
        x, F, fnorm = trial, F_trial, f_trial
        scale = max(np.linalg.norm(x), 1e-300)
        rel = np.linalg.norm(dx) / scale   # full Newton step: a damped step never fakes convergence
        history.append((rel, fnorm))
        if rel <= tol:
            return x, NewtonReport(it, history)
    raise NewtonError(f"Newton did not reach a relative update ≤ {tol:g} in {max_iterations} iterations", history)
