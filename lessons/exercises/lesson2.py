"""Lesson 2 exercises — solution verification (GCI) and the swirl weak form.

Fill in each function, then: ``primer check lesson2`` (or ``pytest lessons/exercises -k lesson2``).
Use numpy, scipy and math only (the grader refuses files that import primer).
"""
import numpy as np


def observed_order(h, phi):
    """Observed (apparent) order of convergence p of Celik et al. (2008), from three meshes.

    h: three representative cell sizes h1 < h2 < h3 [m] (fine to coarse); phi: the solution on each
    (e.g. a torque). With r21 = h2/h1, r32 = h3/h2, ε21 = φ2 − φ1, ε32 = φ3 − φ2 and s = sign(ε32/ε21),
    solve p = |ln|ε32/ε21| + q(p)| / ln r21, q(p) = ln((r21ᵖ − s)/(r32ᵖ − s)), by fixed-point iteration.
    Return p (a float).
    """
    raise NotImplementedError("your code here")


def gci_fine(h, phi):
    """Grid convergence index of the finest mesh, GCI_fine^21 = 1.25 e_a^21/(r21ᵖ − 1) [-].

    h, phi: as in :func:`observed_order`; e_a^21 = |(φ1 − φ2)/φ1|; p from :func:`observed_order`.
    """
    raise NotImplementedError("your code here")


def swirl_strain(v, dv_dr, dv_dz, r):
    """The two strain components of swirl flow v_θ = v(r, z): (s_r, s_z) [1/s].

    s_r = r ∂(v/r)/∂r = ∂v/∂r − v/r and s_z = ∂v/∂z. All inputs are numpy arrays of one shape (values at
    quadrature points): v [m/s], dv_dr and dv_dz [1/s], r [m] (> 0). Return the tuple (s_r, s_z).
    """
    raise NotImplementedError("your code here")


def swirl_viscous_integrand(eta, v, v_grad, w, w_grad, r):
    """Integrand of the viscous term of the swirl weak form: η (s(v)·s(w)) r.

    The weak form of the swirl equation is ∫ η(γ̇) (s_r(v) s_r(w) + s_z(v) s_z(w)) r dr dz = 0 for every
    test function w (dV = 2π r dr dz, the 2π dropped). eta [Pa s], v, w, r: arrays of one shape;
    v_grad, w_grad: arrays with a leading axis of 2, (∂/∂r, ∂/∂z). Return an array of the shape of v.
    The grader also assembles your integrand into the stiffness matrix on mesh M1 and compares it with
    primer's.
    """
    raise NotImplementedError("your code here")
