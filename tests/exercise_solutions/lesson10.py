"""Model solutions, lesson 10 (independent of primer)."""
import math

import numpy as np


def relative_viscosity_krieger_dougherty(phi, max_packing, intrinsic_viscosity):
    return (1 - np.asarray(phi, float) / max_packing) ** (-intrinsic_viscosity * max_packing)


def relative_viscosity_boyer(phi):
    phi = np.asarray(phi, float)
    pc, m1, m2, i0 = 0.585, 0.32, 0.7, 0.005
    inv_i = (phi / (pc - phi)) ** 2
    mu_c = m1 + (m2 - m1) / (1 + i0 * inv_i)
    return 1 + 2.5 * phi / (1 - phi / pc) + mu_c * inv_i


def plate_traction(y, radius, velocity_x, spin_z, top_force_x, lengths, viscosity, shear_rate, phi):
    lx, h, lz = lengths
    fx = -6 * math.pi * viscosity * radius * np.asarray(velocity_x, float)
    tz = -8 * math.pi * viscosity * radius**3 * np.asarray(spin_z, float)
    volume = lx * h * lz
    return (viscosity * shear_rate * (1 + 2.5 * phi) + np.sum(fx * np.asarray(y, float) - tz / 2) / volume
            + top_force_x / (lx * lz))
