"""Model solutions, lesson 4 (independent of primer)."""
import numpy as np


def _terms(tau):
    # exp(-n² π² τ) < 1e-16 beyond this n
    return int(np.sqrt(37.0 / (np.pi**2 * tau))) + 3


def spin_up_profile(z, t, gap, kinematic_viscosity):
    z = np.asarray(z, float)
    tau = kinematic_viscosity * t / gap**2
    f = z / gap
    for n in range(1, _terms(tau) + 1):
        f = f + 2.0 * (-1.0) ** n / (n * np.pi) * np.sin(n * np.pi * z / gap) * np.exp(-(n * np.pi) ** 2 * tau)
    return f


def spin_up_torque_top(t, omega, viscosity, density, radius, gap):
    t = np.asarray(t, float)
    tau = viscosity / density * t / gap**2
    n = np.arange(1, _terms(tau.min()) + 1)[:, None]
    series = np.exp(-(n * np.pi) ** 2 * tau[None, :]).sum(axis=0)
    t_inf = np.pi * omega * viscosity * radius**4 / (2.0 * gap)
    return t_inf * (1.0 + 2.0 * series)
