"""Model solutions, lesson 2 (independent of primer)."""
import math

import numpy as np


def observed_order(h, phi):
    h1, h2, h3 = map(float, h)
    f1, f2, f3 = map(float, phi)
    r21, r32 = h2 / h1, h3 / h2
    e21, e32 = f2 - f1, f3 - f2
    s = math.copysign(1.0, e32 / e21)
    p = 1.0
    for _ in range(1000):
        q = math.log((r21**p - s) / (r32**p - s))
        new = abs(math.log(abs(e32 / e21)) + q) / math.log(r21)
        if abs(new - p) < 1e-14:
            return new
        p = new
    return p


def gci_fine(h, phi):
    p = observed_order(h, phi)
    r21 = float(h[1]) / float(h[0])
    ea = abs((float(phi[0]) - float(phi[1])) / float(phi[0]))
    return 1.25 * ea / (r21**p - 1.0)


def swirl_strain(v, dv_dr, dv_dz, r):
    return np.asarray(dv_dr) - np.asarray(v) / np.asarray(r), np.asarray(dv_dz, float)


def swirl_viscous_integrand(eta, v, v_grad, w, w_grad, r):
    sv_r, sv_z = swirl_strain(v, v_grad[0], v_grad[1], r)
    sw_r, sw_z = swirl_strain(w, w_grad[0], w_grad[1], r)
    return eta * (sv_r * sw_r + sv_z * sw_z) * r
