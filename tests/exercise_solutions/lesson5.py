"""Model solutions, lesson 5 (independent of primer)."""
import math

import numpy as np


def damping_ratio(restitution):
    le = math.log(restitution)
    return le / math.sqrt(le * le + math.pi**2)


def hertz_normal_coefficients(ystar, rstar, mstar, beta, overlap):
    root = math.sqrt(rstar * overlap)
    kn = 4.0 / 3.0 * ystar * root
    sn = 2.0 * ystar * root
    return kn, -2.0 * math.sqrt(5.0 / 6.0) * beta * math.sqrt(sn * mstar)


def tangential_history(h, n, v_t, k_t, gamma_t, fscrit, dt):
    h, n, v = (np.array(a, float) for a in (h, n, v_t))
    length = np.linalg.norm(h)
    h = h - h.dot(n) * n
    if np.linalg.norm(h) > 0:
        h *= length / np.linalg.norm(h)
    h = h + v * dt
    f = -k_t * h - gamma_t * v
    if np.linalg.norm(f) > fscrit:
        if np.any(h != 0):
            f *= fscrit / np.linalg.norm(f)
            h = -(f + gamma_t * v) / k_t
        else:
            f = np.zeros(3)
    return f, h
