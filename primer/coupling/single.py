"""One particle in a prescribed fluid velocity field, stepped by the real DEM kernels.

The fluid is held (one-way coupling): the drag βᵢ(u - v) is re-evaluated at every DEM step, with
gravity and buoyancy (ρ_p - ρ) V g. These are the exact-answer checks of the coupling's particle side:
terminal settling velocity (an independent force balance, :func:`primer.coupling.drag.terminal_velocity`)
and relaxation to a uniform flow with Stokes drag, v = u (1 - exp(-t/τ_p)), τ_p = d²ρ_p/(18η).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import drag as drag_laws


@dataclass
class SingleParticleRun:
    times: np.ndarray        # [s]
    velocity: np.ndarray     # (n, 3) [m/s]
    position: np.ndarray     # (n, 3) [m]
    response_time: float     # τ_p = d²ρ_p/(18η) [s]


def single_particle(fluid_velocity=(0.0, 0.0, 0.0), *, drag="di_felice", diameter=200e-6, particle_density=1050.0,
                    viscosity=1e-3, fluid_density=1000.0, gravity=9.81, t_end=0.02, dt=None, start=(0.0, 0.0, 2.5e-4),
                    gap=0.5e-3, record_every=10, youngs_modulus=1e4, initial_velocity=(0.0, 0.0, 0.0)) -> SingleParticleRun:
    """Release a particle at ``start`` [m] (velocity ``initial_velocity``) in a fluid whose velocity is
    the constant vector or the callable ``fluid_velocity(position) -> (3,)`` [m/s]; returns its history.
    youngs_modulus only sets the DEM's time-step check (nothing touches).

    The particle lives in the rheometer gap (plates at 0 and ``gap``), far from the walls for the
    times of the checks. dt defaults to τ_p/200.
    """
    from .. import dem

    law = drag_laws.drag_law(drag)
    tau = diameter**2 * particle_density / (18.0 * viscosity)
    dt = tau / 200.0 if dt is None else dt
    mat = dem.Material(youngs_modulus=youngs_modulus, poisson_ratio=0.33, restitution=0.9, friction=0.3,
                       density=particle_density)
    state = dem.State.from_positions(np.array([start], float), diameter / 2, particle_density,
                                     vel=np.array([initial_velocity], float))
    sim = dem.Simulation(mat, state, dem.free_space((-1.0, -1.0, 0.0), (1.0, 1.0, gap)), dt,
                         gravity=(0.0, 0.0, -gravity))
    volume = math.pi * diameter**3 / 6.0
    field = fluid_velocity if callable(fluid_velocity) else (lambda x, c=np.asarray(fluid_velocity, float): c)
    buoyancy = np.array([0.0, 0.0, fluid_density * volume * gravity])
    n = int(round(t_end / dt))
    times, vel, pos = [0.0], [state.vel[0].copy()], [state.pos[0].copy()]
    for k in range(1, n + 1):
        w = np.asarray(field(state.pos[0]), float) - state.vel[0]
        beta = law(np.array([np.linalg.norm(w)]), diameter, 1.0, viscosity, fluid_density)[0]
        sim.step(1, external_force=(beta * w + buoyancy)[None, :])
        if k % record_every == 0 or k == n:
            times.append(k * dt)
            vel.append(state.vel[0].copy())
            pos.append(state.pos[0].copy())
    return SingleParticleRun(np.array(times), np.array(vel), np.array(pos), tau)
