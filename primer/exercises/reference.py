"""Reference solutions of the classroom exercises: thin wrappers around the library functions.

Each function here has the signature of the exercise the student implements (see
``lessons/exercises/lessonN.py``) and calls the library code that the lessons use, so the grader
compares the student's work with exactly what primer computes. Students' files may not import this
module (or any part of :mod:`primer`): :mod:`primer.exercises.grader` refuses them.

All quantities in SI units.
"""
from __future__ import annotations

import numpy as np
from scipy.sparse import csr_matrix
from skfem.assembly.form.form import FormExtraParams
from skfem.element import DiscreteField

from .. import analytic
from ..convergence import gci
from ..coupling import drag
from ..coupling.kernel import CouplingKernel
from ..dem import contact, lubrication, material
from ..fem import forms
from ..rheology import PowerLaw

# --- lesson 1: exact torques ---------------------------------------------------------------------
torque_newtonian = analytic.torque_newtonian            # Eq 8 [N m]
torque_power_law = analytic.torque_power_law            # Eq 9 [N m]


def rim_shear_stress(shear_rate, torque, radius):
    """Weissenberg–Rabinowitsch rim stress τ_R = T/(2πR³)(3 + d ln T/d ln γ̇_R) [Pa]."""
    return analytic.rim_shear_stress_weissenberg_rabinowitsch(shear_rate, torque, radius)


# --- lesson 2: GCI and the swirl weak form -------------------------------------------------------
def observed_order(h, phi):
    """Apparent order p of Celik et al. (2008) from three meshes (h fine → coarse) [-]."""
    return gci(h, phi).observed_order


def gci_fine(h, phi):
    """GCI_fine^21 = 1.25 e_a^21 / (r21^p - 1) [-] (a relative uncertainty)."""
    return gci(h, phi).gci_fine


def swirl_strain(v, dv_dr, dv_dz, r):
    """(s_r, s_z) = (∂v/∂r - v/r, ∂v/∂z) [1/s], via :func:`primer.fem.forms.swirl_strain`."""
    field = DiscreteField(np.asarray(v, float), grad=np.array([dv_dr, dv_dz], dtype=float))
    s = forms.swirl_strain(field, np.asarray(r, float))
    return s[0], s[1]


def swirl_viscous_integrand(eta, v, v_grad, w, w_grad, r):
    """η (s(v)·s(w)) r: the integrand of :data:`primer.fem.forms.swirl_viscous_residual` [Pa/s · m]."""
    v_h = DiscreteField(np.asarray(v, float), grad=np.asarray(v_grad, float))
    w_ = DiscreteField(np.asarray(w, float), grad=np.asarray(w_grad, float))
    r = np.asarray(r, float)
    params = FormExtraParams({"eta": np.asarray(eta, float), "v_h": v_h, "x": np.array([r, np.zeros_like(r)])})
    return forms.swirl_viscous_residual.form(w_, params)


# --- lesson 3: power-law viscosity ---------------------------------------------------------------
def power_law_viscosity(rate, k, n, rate_floor):
    """η = k (γ̇² + γ̇_ε²)^((n-1)/2) [Pa s]."""
    return PowerLaw(k, n, rate_floor).viscosity(rate)


def power_law_viscosity_derivative(rate, k, n, rate_floor):
    """dη/dγ̇ at γ̇ = |rate| [Pa s²]."""
    return PowerLaw(k, n, rate_floor).viscosity_derivative(rate)


# --- lesson 4: spin-up ---------------------------------------------------------------------------
def spin_up_profile(z, t, gap, kinematic_viscosity):
    """f(z, t) = v_θ/(rΩ) of Newtonian spin-up from rest [-]."""
    return analytic.spin_up_profile(z, t, gap, kinematic_viscosity)


def spin_up_torque_top(t, omega, viscosity, density, radius, gap):
    """Torque on the top plate during spin-up [N m]."""
    return analytic.spin_up_torque(t, omega, viscosity, density, radius, gap, plate="top")


# --- lesson 5: contact mechanics -----------------------------------------------------------------
damping_ratio = material.damping_ratio


def hertz_normal_coefficients(ystar, rstar, mstar, beta, overlap):
    """(k_n [N/m], γ_n [kg/s]) of LIGGGHTS ``model hertz``."""
    kn, gn, _, _ = contact.hertz_coefficients(float(ystar), float(ystar) / 3.0, float(rstar), float(mstar),
                                              float(beta), float(overlap))
    return kn, gn


def tangential_history(h, n, v_t, k_t, gamma_t, fscrit, dt):
    """(F_t [N], new history h [m]) of one step of the history model with the Coulomb cap."""
    h, n, v = (np.asarray(a, float) for a in (h, n, v_t))
    out = contact.tangential_history(h[0], h[1], h[2], n[0], n[1], n[2], v[0], v[1], v[2],
                                     float(k_t), float(gamma_t), float(fscrit), float(dt))
    return np.array(out[:3]), np.array(out[3:])


# --- lesson 6: time scales -----------------------------------------------------------------------
rayleigh_time = material.rayleigh_time
hertz_contact_time = material.hertz_contact_time


def effective_moduli(youngs_modulus, poisson_ratio):
    """(Y*, G*) [Pa] of a contact between two bodies of one material (LIGGGHTS definitions)."""
    m = material.Material(youngs_modulus=youngs_modulus, poisson_ratio=poisson_ratio, restitution=0.9,
                          friction=0.3, density=1000.0)
    return m.effective_youngs_modulus, m.effective_shear_modulus


# --- lesson 7: Di Felice drag --------------------------------------------------------------------
di_felice_exponent = drag.di_felice_exponent
di_felice_drag_coefficient = drag.di_felice_drag_coefficient
particle_reynolds = drag.particle_reynolds


# --- lesson 8: void fraction and the torque curve ------------------------------------------------
def _kernel(weights, vertex_volume):
    return CouplingKernel(csr_matrix(np.asarray(weights, float)), np.asarray(vertex_volume, float), "kernel", 0.0)


def solid_fraction(weights, particle_volume, vertex_volume):
    """α_j = Σ_i V_p,i s_ij / V_j [-]."""
    return _kernel(weights, vertex_volume).solid_fraction(particle_volume)


def void_fraction(weights, particle_volume, vertex_volume, minimum):
    """(ε_j = max(1 - α_j, ε_min), number of vertices clipped)."""
    eps, clipped = _kernel(weights, vertex_volume).void_fraction(particle_volume, minimum)
    return eps, clipped


def first_order_fit(shear_rate, torque):
    """(slope [N m s], intercept [N m]) of the least-squares line T = a γ̇ + b (lesson 8's Fig 7 fits)."""
    slope, intercept = np.polyfit(np.asarray(shear_rate, float), np.asarray(torque, float), 1)
    return float(slope), float(intercept)


# --- lesson 9: lubrication resistances -----------------------------------------------------------
def pair_squeeze_resistance(viscosity, radius_i, radius_j, gap):
    """Squeeze resistance A_sq of two spheres [N s/m] (Jeffrey & Onishi 1984, 1/h and ln terms)."""
    return np.array([lubrication.pair_squeeze_resistance(viscosity, radius_i, radius_j, h) for h in np.atleast_1d(gap)])


def wall_squeeze_resistance(viscosity, radius, gap):
    """Sphere–plane squeeze resistance A_sq [N s/m] (Cox & Brenner 1967)."""
    return np.array([lubrication.wall_squeeze_resistance(viscosity, radius, h) for h in np.atleast_1d(gap)])


def wall_shear_resistance(viscosity, radius, gap):
    """Sphere–plane shear resistance A_sh [N s/m] (Goldman, Cox & Brenner 1967)."""
    return np.array([lubrication.wall_shear_resistance(viscosity, radius, h) for h in np.atleast_1d(gap)])


# --- lesson 10: viscosity of suspensions, the plate's traction -----------------------------------
relative_viscosity_krieger_dougherty = analytic.relative_viscosity_krieger_dougherty
relative_viscosity_boyer = analytic.relative_viscosity_boyer


def plate_traction(y, radius, velocity_x, spin_z, top_force_x, lengths, viscosity, shear_rate, phi):
    """The top plate's traction σ_top [Pa] of a gap between plates (primer.shearcell.walls)."""
    from ..shearcell.walls import PlaneCouetteBox, plate_traction as traction
    y = np.asarray(y, float)
    n = y.size
    pos = np.zeros((n, 3))
    pos[:, 1] = y
    vel = np.zeros((n, 3))
    vel[:, 0] = velocity_x
    omg = np.zeros((n, 3))
    omg[:, 2] = spin_z
    return traction(pos, np.broadcast_to(radius, (n,)), vel, omg, top_force_x, PlaneCouetteBox(tuple(lengths), shear_rate),
                    viscosity, phi)
