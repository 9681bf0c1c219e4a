"""The particle side of the coupling against exact answers (one particle, real DEM kernels)."""
import numpy as np
import pytest

from primer.coupling.drag import di_felice, terminal_velocity
from primer.coupling.single import single_particle

D, ETA, RHO = 200e-6, 1e-3, 1000.0


def test_settling_reaches_di_felice_terminal_velocity():
    """Quiescent fluid; (ρ_p - ρ) V g = β(w) w solved independently by Brent's method. 1 % asked,
    ~1e-4 reached (the time integration error of velocity Verlet at dt = τ_p/200)."""
    run = single_particle(drag="di_felice", particle_density=1050.0, t_end=10 * D**2 * 1050 / (18 * ETA))
    w = terminal_velocity(di_felice, D, 1050.0, ETA, RHO)
    assert -run.velocity[-1, 2] == pytest.approx(w, rel=1e-2)
    assert -run.velocity[-1, 2] == pytest.approx(w, rel=1e-3)


def test_relaxation_follows_the_stokes_response_time():
    """Released at rest in a uniform flow U: v = U (1 - exp(-t/τ_p)), τ_p = d²ρ_p/(18η); fitted τ within 1 %."""
    U = 0.01
    run = single_particle((U, 0.0, 0.0), drag="stokes", particle_density=1000.0, gravity=0.0, t_end=0.01)
    tau = run.response_time
    assert tau == pytest.approx(D**2 * 1000.0 / (18 * ETA))
    mask = (run.times > 0.2 * tau) & (run.times < 3 * tau)
    fitted = -run.times[mask] / np.log(1 - run.velocity[mask, 0] / U)
    assert np.all(np.abs(fitted / tau - 1) < 1e-2)


def test_neutrally_buoyant_particle_moves_with_a_linear_shear_flow():
    """u = (γ̇ z, 0, 0), ρ_p = ρ, started with the fluid: no drift across the streamlines."""
    rate, z0 = 100.0, 2.5e-4
    run = single_particle(lambda x: (rate * x[2], 0.0, 0.0), drag="di_felice", particle_density=RHO, t_end=0.02,
                          start=(0.0, 0.0, z0), initial_velocity=(rate * z0, 0.0, 0.0))
    assert np.abs(run.position[:, 2] - z0).max() < 1e-12
    np.testing.assert_allclose(run.velocity[:, 0], rate * z0, rtol=1e-12)
