r"""The hydrodynamic resistance of the Stokes-limit cell, applied matrix-free.

The force and torque that the fluid exerts on the particles are linear in their velocities:

    F_H = −R (U − U∞) + F_lub(U∞),

with U = (v_1 … v_N, ω_1 … ω_N) [m/s, rad/s]. R is

* the one-body Stokes drag of an isolated sphere, 6πη a_i on v_i − u∞(x_i) and 8πη a_i³ on ω_i − Ω∞ (the
  far field's leading, O(1) term; without it R would be singular for a particle with no near neighbour),
* plus the pair lubrication of :func:`primer.dem.lubrication.pair_lubrication` (Jeffrey & Onishi's
  singular terms: squeeze, shear, pumping), which acts on the particles' relative surface motion only,
* plus, between plates (:mod:`~primer.shearcell.walls`), the sphere–plane lubrication of each particle
  within h_max of a plate: the same response with the plate as the partner, of zero spin, at the foot
  point x_i − (a + h) n (so the "separation" of a wall row is d = x_i − foot, ℓ_j = 0).

F_lub(U∞) is the lubrication force of the affine motion itself: a pair at separation d moves apart at
γ̇ d_y e_x, spinning with Ω∞ = −γ̇/2 e_z. So :func:`lubrication_sums` takes fluctuation velocities
u' = U − U∞ and a shear rate: with the shear rate it gives the lubrication of the full motion, with 0 the
linear response R_lub u' that :func:`apply_resistance` needs inside conjugate gradients. R is symmetric
positive definite (the lubrication dissipates, the drag is positive), so CG applies;
:func:`block_preconditioner` gives the inverse of each particle's own 3×3 translational and rotational
blocks (the translation–rotation coupling is left out of the preconditioner, not of R).

Rows are passed as two tuples: ``pairs = (first, second, d, normals, coef)`` (:func:`pair_table`) and
``walls = (particle, d, normals, coef)`` (:func:`primer.shearcell.walls.wall_table`; empty arrays in a
Lees–Edwards box). Each wall row's plate moves with the affine flow at its foot point (u∞ is γ̇ y e_x,
the plates at y = 0 and y = L_y), so its relative affine velocity is γ̇ d_y e_x and its spin is zero.

Units: SI; vectors are stored as flat (6N,) arrays [v (N×3), ω (N×3)] for the solver.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ..dem.lubrication import pair_coefficients, pair_response

__all__ = ["pair_table", "pair_motion", "wall_motion", "lubrication_sums", "wall_sums", "apply_resistance",
           "block_preconditioner", "apply_preconditioner", "pair_stress", "wall_stress", "solve_resistance", "no_walls",
           "PAIR_BLOCKS"]

PAIR_BLOCKS = 4
"""The pair loop of :func:`apply_resistance` runs in this many fixed blocks of slots, each into its own
accumulator, summed in block order: the result does not depend on the number of threads."""


@njit(cache=True)
def pair_table(first, second, d, radius, eta, h_min, h_max):
    """Every pair's unit normal n = d/|d| (P, 3) and coefficients (P, 5) = (A_sq, A_sh, A_pu, ℓ_i, ℓ_j)
    (:func:`primer.dem.lubrication.pair_coefficients`; zero beyond h_max), computed once per step."""
    m = first.shape[0]
    normals = np.zeros((m, 3))
    coef = np.zeros((m, 5))
    for p in range(m):
        r, a_sq, a_sh, a_pu, li, lj = pair_coefficients((d[p, 0], d[p, 1], d[p, 2]), radius[first[p]],
                                                        radius[second[p]], eta, h_min, h_max)
        if r == 0.0:
            continue
        for k in range(3):
            normals[p, k] = d[p, k] / r
        coef[p, 0] = a_sq
        coef[p, 1] = a_sh
        coef[p, 2] = a_pu
        coef[p, 3] = li
        coef[p, 4] = lj
    return normals, coef


@njit(cache=True)
def pair_motion(p, first, second, d, vel, omg, shear_rate):
    """(i, j, v_i − v_j, ω_i, ω_j) of pair slot p for fluctuation velocities [m/s] and spins [rad/s] plus
    the affine shear γ̇ y e_x (relative part γ̇ d_y e_x) and its rotation Ω∞ = −γ̇/2 e_z."""
    i = first[p]
    j = second[p]
    dv = (vel[i, 0] - vel[j, 0] + shear_rate * d[p, 1], vel[i, 1] - vel[j, 1], vel[i, 2] - vel[j, 2])
    wz = -0.5 * shear_rate
    return i, j, dv, (omg[i, 0], omg[i, 1], omg[i, 2] + wz), (omg[j, 0], omg[j, 1], omg[j, 2] + wz)


@njit(cache=True)
def _pair_force(p, first, second, d, normals, coef, vel, omg, shear_rate):
    """(i, j, F_i, T_i, T_j) of pair slot p for the motion of :func:`pair_motion`."""
    i, j, dv, wi, wj = pair_motion(p, first, second, d, vel, omg, shear_rate)
    f, ti, tj = pair_response((normals[p, 0], normals[p, 1], normals[p, 2]), coef[p, 0], coef[p, 1], coef[p, 2],
                              coef[p, 3], coef[p, 4], dv, wi, wj)
    return i, j, f, ti, tj


@njit(cache=True)
def wall_motion(i, dy, vel, omg, shear_rate):
    """(v_i − v_wall, ω_i) of particle i against a plate at height y_i − dy: the fluctuation velocity plus
    the affine velocity relative to the plate, γ̇ dy e_x, and the full spin ω_i' + Ω∞ (the plate does
    not spin)."""
    return ((vel[i, 0] + shear_rate * dy, vel[i, 1], vel[i, 2]),
            (omg[i, 0], omg[i, 1], omg[i, 2] - 0.5 * shear_rate))


@njit(cache=True)
def _wall_force(q, particle, d, normals, coef, vel, omg, shear_rate):
    """(i, F_i, T_i) of wall row q: :func:`primer.dem.lubrication.pair_response` with the plate as the
    partner (zero spin, ℓ_j = 0)."""
    i = particle[q]
    dv, wi = wall_motion(i, d[q, 1], vel, omg, shear_rate)
    f, ti, _ = pair_response((normals[q, 0], normals[q, 1], normals[q, 2]), coef[q, 0], coef[q, 1], coef[q, 2],
                             coef[q, 3], 0.0, dv, wi, (0.0, 0.0, 0.0))
    return i, f, ti


def no_walls():
    """The empty wall rows of a Lees–Edwards box."""
    return (np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 5)))


@njit(cache=True)
def wall_sums(walls, vel, omg, shear_rate, force, torque):
    """Add to ``force``, ``torque`` (N, 3) the force and torque of every wall row for fluctuation
    velocities ``vel`` [m/s], spins ``omg`` [rad/s] and the affine shear at ``shear_rate`` [1/s]."""
    particle, d, normals, coef = walls
    for q in range(particle.shape[0]):
        i, f, ti = _wall_force(q, particle, d, normals, coef, vel, omg, shear_rate)
        for k in range(3):
            force[i, k] += f[k]
            torque[i, k] += ti[k]


@njit(cache=True)
def wall_stress(walls, vel, omg, shear_rate, volume):
    r"""The wall rows' part of the shear stress the top plate measures [Pa], for the full motion:
    (1/V) Σ_rows [(y_w − y_i) F_x + T_z/2] = (1/V) Σ [−d_y F_x + T_z/2] (F, T on the particle).

    Why this form: in Stokes flow between plates, a force g at height y on the fluid reaches the top
    plate in the share y/L_y and a torque L_z there adds L_z/(2 L_y) (the x–z-averaged flow); with every
    particle force- and torque-free, the top plate's traction is η γ̇ (1 + 5φ/2) plus the symmetrised pair
    virial plus these wall terms (derivation in :mod:`primer.shearcell.walls`).

    Returns (that stress [Pa], the top plate's x-force on the particles [N]: the rows with n_y < 0)."""
    particle, d, normals, coef = walls
    s = 0.0
    top = 0.0
    for q in range(particle.shape[0]):
        i, f, ti = _wall_force(q, particle, d, normals, coef, vel, omg, shear_rate)
        s += -d[q, 1] * f[0] + 0.5 * ti[2]
        if normals[q, 1] < 0.0:
            top += f[0]
    return s / volume, top


@njit(cache=True)
def lubrication_sums(pairs, vel, omg, shear_rate, force, torque):
    """Add to ``force`` (N, 3) [N] and ``torque`` (N, 3) [N m] the lubrication of every pair (``pairs`` =
    (first, second, separation d = x_i − x_j [m], normals, coef), :func:`pair_table`) for fluctuation
    velocities ``vel`` [m/s], spins ``omg`` [rad/s] and the affine shear at ``shear_rate`` [1/s] (0: the
    fluctuation's alone)."""
    first, second, d, normals, coef = pairs
    for p in range(first.shape[0]):
        i, j, f, ti, tj = _pair_force(p, first, second, d, normals, coef, vel, omg, shear_rate)
        for k in range(3):
            force[i, k] += f[k]
            force[j, k] -= f[k]
            torque[i, k] += ti[k]
            torque[j, k] += tj[k]


@njit(cache=True, parallel=True)
def apply_resistance(x, pairs, walls, radius, eta, out, acc):
    """out = R x for a flat (6N,) vector x = (v, ω) [m/s, rad/s]: one-body drag minus the lubrication
    response of the pair and wall rows (forces [N], torques [N m]). The pairs run in :data:`PAIR_BLOCKS`
    fixed blocks (on as many threads as numba has), ``acc`` (PAIR_BLOCKS + 1, N, 6) their scratch
    accumulators (the last one the wall rows', summed serially)."""
    first, second, d, normals, coef = pairs
    particle, wd, wn, wc = walls
    n = radius.shape[0]
    m = first.shape[0]
    vel = x[:3 * n].reshape(n, 3)
    omg = x[3 * n:].reshape(n, 3)
    for b in prange(PAIR_BLOCKS):
        acc[b, :, :] = 0.0
        for p in range(b * m // PAIR_BLOCKS, (b + 1) * m // PAIR_BLOCKS):
            i, j, f, ti, tj = _pair_force(p, first, second, d, normals, coef, vel, omg, 0.0)
            for k in range(3):
                acc[b, i, k] += f[k]
                acc[b, j, k] -= f[k]
                acc[b, i, 3 + k] += ti[k]
                acc[b, j, 3 + k] += tj[k]
    nb = PAIR_BLOCKS + 1 if particle.shape[0] > 0 else PAIR_BLOCKS     # no zeroing or summing without walls
    if nb > PAIR_BLOCKS:
        acc[PAIR_BLOCKS, :, :] = 0.0
    for q in range(particle.shape[0]):
        iw, fw, tw = _wall_force(q, particle, wd, wn, wc, vel, omg, 0.0)
        for k in range(3):
            acc[PAIR_BLOCKS, iw, k] += fw[k]
            acc[PAIR_BLOCKS, iw, 3 + k] += tw[k]
    for i in prange(n):
        a = radius[i]
        ct = 6.0 * math.pi * eta * a
        cr = 8.0 * math.pi * eta * a * a * a
        for k in range(3):
            f = 0.0
            t = 0.0
            for b in range(nb):
                f += acc[b, i, k]
                t += acc[b, i, 3 + k]
            out[3 * i + k] = ct * vel[i, k] - f
            out[3 * n + 3 * i + k] = cr * omg[i, k] - t


@njit(cache=True)
def _add_block(block, i, c_iso, c_nn, n):
    """block[i] += c_iso I + c_nn n n."""
    for a in range(3):
        block[i, a, a] += c_iso
        for b in range(3):
            block[i, a, b] += c_nn * n[a] * n[b]


@njit(cache=True)
def block_preconditioner(pairs, walls, radius, eta):
    """Inverses of every particle's diagonal 3×3 blocks of R: translation (N, 3, 3) [m/(N s)] and
    rotation (N, 3, 3) [1/(N m s)], from the drag and each pair's and wall row's A_sq n n + A_sh (I − n n)
    and (ℓ² A_sh + A_pu)(I − n n) (:mod:`primer.dem.lubrication`)."""
    first, second, d, normals, coef = pairs
    particle, wd, wn, wc = walls
    n = radius.shape[0]
    bt = np.zeros((n, 3, 3))
    br = np.zeros((n, 3, 3))
    for i in range(n):
        a = radius[i]
        for k in range(3):
            bt[i, k, k] = 6.0 * math.pi * eta * a
            br[i, k, k] = 8.0 * math.pi * eta * a * a * a
    for p in range(first.shape[0]):
        i = first[p]
        j = second[p]
        nv = (normals[p, 0], normals[p, 1], normals[p, 2])
        a_sq, a_sh, a_pu, li, lj = coef[p, 0], coef[p, 1], coef[p, 2], coef[p, 3], coef[p, 4]
        _add_block(bt, i, a_sh, a_sq - a_sh, nv)
        _add_block(bt, j, a_sh, a_sq - a_sh, nv)
        _add_block(br, i, li * li * a_sh + a_pu, -(li * li * a_sh + a_pu), nv)
        _add_block(br, j, lj * lj * a_sh + a_pu, -(lj * lj * a_sh + a_pu), nv)
    for q in range(particle.shape[0]):
        i = particle[q]
        nv = (wn[q, 0], wn[q, 1], wn[q, 2])
        a_sq, a_sh, a_pu, li = wc[q, 0], wc[q, 1], wc[q, 2], wc[q, 3]
        _add_block(bt, i, a_sh, a_sq - a_sh, nv)
        _add_block(br, i, li * li * a_sh + a_pu, -(li * li * a_sh + a_pu), nv)
    for i in range(n):
        bt[i] = np.linalg.inv(bt[i])
        br[i] = np.linalg.inv(br[i])
    return bt, br


@njit(cache=True)
def apply_preconditioner(x, bt, br, out):
    """out = blockdiag(bt, br) x for a flat (6N,) vector."""
    n = bt.shape[0]
    for i in range(n):
        for a in range(3):
            st = 0.0
            sr = 0.0
            for b in range(3):
                st += bt[i, a, b] * x[3 * i + b]
                sr += br[i, a, b] * x[3 * n + 3 * i + b]
            out[3 * i + a] = st
            out[3 * n + 3 * i + a] = sr


@njit(cache=True)
def pair_stress(pairs, vel, omg, shear_rate, volume):
    """The lubrication part of the particle stress [Pa] for the full motion (fluctuation + affine):
    σ_ab = −(1/V) Σ_pairs F_a d_b with F the lubrication force on i and d = x_i − x_j (tension
    positive; the torques' antisymmetric part is left to the caller's symmetrisation)."""
    first, second, d, normals, coef = pairs
    s = np.zeros((3, 3))
    for p in range(first.shape[0]):
        i, j, f, ti, tj = _pair_force(p, first, second, d, normals, coef, vel, omg, shear_rate)
        for a in range(3):
            for b in range(3):
                s[a, b] -= f[a] * d[p, b]
    return s / volume


@njit(cache=True)
def _dot(a, b):
    s = 0.0
    for k in range(a.shape[0]):
        s += a[k] * b[k]
    return s


@njit(cache=True)
def solve_resistance(pairs, walls, radius, eta, rhs, x0, rtol, maxiter):
    """Solve R x = ``rhs`` (flat (6N,): forces [N], torques [N m]) by conjugate gradients preconditioned
    with :func:`block_preconditioner`, from ``x0``, until |rhs − R x| <= ``rtol`` |rhs| (Hestenes &
    Stiefel 1952; the algorithm of ``scipy.sparse.linalg.cg``, compiled here because scipy's Python
    loop cost as much as the products at N = 2,000; the dot products are plain loops, as BLAS threads
    beside numba's stalled the solve). Returns (x, iterations, converged)."""
    n = radius.shape[0]
    m = rhs.shape[0]
    bt, br = block_preconditioner(pairs, walls, radius, eta)
    acc = np.empty((PAIR_BLOCKS + 1, n, 6))
    x = x0.copy()
    r = np.empty(m)
    apply_resistance(x, pairs, walls, radius, eta, r, acc)
    for k in range(m):
        r[k] = rhs[k] - r[k]
    bnorm = math.sqrt(_dot(rhs, rhs))
    if bnorm == 0.0:
        return np.zeros(m), 0, True
    z = np.empty(m)
    apply_preconditioner(r, bt, br, z)
    p = z.copy()
    rz = _dot(r, z)
    ap = np.empty(m)
    for it in range(1, maxiter + 1):
        apply_resistance(p, pairs, walls, radius, eta, ap, acc)
        alpha = rz / _dot(p, ap)
        rr = 0.0
        for k in range(m):
            x[k] += alpha * p[k]
            r[k] -= alpha * ap[k]
            rr += r[k] * r[k]
        if math.sqrt(rr) <= rtol * bnorm:
            return x, it, True
        apply_preconditioner(r, bt, br, z)
        rz_new = _dot(r, z)
        beta = rz_new / rz
        rz = rz_new
        for k in range(m):
            p[k] = z[k] + beta * p[k]
    return x, maxiter, False
