"""Model solutions, lesson 6 (independent of primer)."""
import math


def rayleigh_time(radius, density, shear_modulus, poisson_ratio):
    return math.pi * radius * math.sqrt(density / shear_modulus) / (0.1631 * poisson_ratio + 0.8766)


def hertz_contact_time(mstar, rstar, ystar, speed):
    return 2.868 * (mstar**2 / (rstar * ystar**2 * speed)) ** 0.2


def effective_moduli(youngs_modulus, poisson_ratio):
    nu, y = poisson_ratio, youngs_modulus
    return y / (2.0 * (1.0 - nu * nu)), y / (4.0 * (2.0 - nu) * (1.0 + nu))
