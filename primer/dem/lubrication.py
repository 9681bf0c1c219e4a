r"""Pairwise and sphere–plane lubrication laws: the near-contact (singular) Stokes resistances as small
pure ``@njit`` functions (laws only: the kernel that sums them over pairs and walls is
:func:`primer.dem.step_forces.full_lubrication`).

Units are SI throughout: lengths [m], velocities [m/s], angular velocities [rad/s], viscosity η [Pa s],
forces [N], torques [N m]; translational resistances [N s/m], rotational ones [N m s].

**The singular part of the Stokes resistance.**
For two spheres of radii a_i, a_j with surface gap h and unit normal n = (x_i − x_j)/r (from j to i), the
resistance functions of Jeffrey & Onishi (1984, *J. Fluid Mech.* 139, 261), in Kim & Karrila's (1991,
*Microhydrodynamics*) notation, are expanded in ξ = 2h/(a_i + a_j) with β = a_j/a_i; their
singular parts are (J–O nondimensionalisation: 11-terms by 6πa_i, 4πa_i², 8πa_i³)

    X^A_11 = 2β²/(1+β)³ · 1/ξ  +  β(1+7β+β²)/(5(1+β)³) · ln(1/ξ)      (squeeze, 1/h and log)
    Y^A_11 = 4β(2+β+2β²)/(15(1+β)³) · ln(1/ξ)                           (shear)
    Y^B_11 = −β(4+β)/(5(1+β)²) · ln(1/ξ)                                (shear–rotation coupling)
    Y^C_11 = 2β/(5(1+β)) · ln(1/ξ),   Y^C_12 (×π(a_i+a_j)³) = 4β²/(5(1+β)⁴) · ln(1/ξ)   (rotation)

(the g1, g2 and g4 coefficients of J–O's near-contact forms; as also coded in LF_DEM's
``LubricationCoefficients.cpp`` by Seto & Mari, and re-derived with J–O's errata by Townsend 2018,
arXiv:1802.08226). The papers' own texts were not at hand here, so no equation numbers are quoted:
the coefficients were taken from that code, LAMMPS's, and checked against each other, against
translation invariance, and against the sphere–plane limit (the tests). X^C has no singular part and
is left out. The 12-, 21- and 22-terms follow from the J–O symmetry relations and from translation
invariance at this order (X^A_12 = −2/(1+β) X^A_11, etc.).

**Written as a dissipation.**
At this order the whole resistance matrix is the dissipation (Stokes' power, ≥ 0)

    Φ = A_sq u_n² + A_sh |u_t|² + A_pu |w_t|²,

    u_n = (v_i − v_j)·n,
    u_t = (I − nn)(v_i − v_j) − (ℓ_i ω_i + ℓ_j ω_j) × n      (relative surface velocity at the lever point),
    w_t = (I − nn)(ω_i − ω_j),

with three coefficients and one lever split fixed by the five functions above (so the J–O values are
reproduced exactly; ``tests/test_dem_lubrication_laws.py`` checks it):

    A_sq = 6πη [ a*²/h + a_i a_j (a_i² + 7a_i a_j + a_j²) / (5 (a_i+a_j)³) · ln(1/ξ) ],   a* = a_i a_j/(a_i+a_j)
    A_sh = (8/5) πη a_i a_j (2a_i² + a_i a_j + 2a_j²) / (a_i+a_j)³ · ln(1/ξ)
    A_pu = 6πη a_i³ a_j³ / ((a_i+a_j)(2a_i² + a_i a_j + 2a_j²)) · ln(1/ξ)
    ℓ_i/(ℓ_i+ℓ_j) = a_i (4a_i + a_j) / (2 (2a_i² + a_i a_j + 2a_j²))      (= 1/2 for equal spheres)

(A_sh ℓ_i = 4πη a_i² |Y^B_11|, A_sh ℓ_i² + A_pu = 8πη a_i³ Y^C_11, A_sh ℓ_i ℓ_j − A_pu = the 12-term).
The forces are the (negative) gradients of Φ/2 with respect to the velocities:

    F_i = −A_sq u_n n − A_sh u_t = −F_j,
    T_i = ℓ_i A_sh n × u_t − A_pu w_t,     T_j = ℓ_j A_sh n × u_t + A_pu w_t,

so F_i·(v_i − v_j) + T_i·ω_i + T_j·ω_j = −Φ ≤ 0 for every input (never positive work).

**Choices, and where this differs from LAMMPS ``pair lubricate`` (FLAGLOG = 1).**
Ness & Sun (2015) state that they use these Kim & Karrila forms as LAMMPS implements them; their
paper was not checked here, the comparison is with the LAMMPS source (``src/FLD``).

* The levers: J–O give ℓ_i + ℓ_j = a_i + a_j; here they are scaled by r/(a_i + a_j) so that
  ℓ_i + ℓ_j = r. That changes the forces at O(h ln h) — the order already dropped — and makes the law
  exactly objective (a rigid rotation of the pair gives no force) and angular-momentum conserving
  (T_i + T_j + (x_i − x_j) × F_i = 0). LAMMPS applies the shear force at the contact radius a_i.
* The log argument is J–O's ξ = 2h/(a_i+a_j) (symmetric in i, j). LAMMPS ``lubricate/poly`` uses
  h/a_i, so its i–j and j–i forces differ by an O(1) term (it has no Newton's-third-law pass).
* The squeeze, shear and their coupling are those of LAMMPS (identical for equal spheres:
  a_sq = 6πηa(1/(4ξ) + 9/40 ln 1/ξ), a_sh = 6πηa · 1/6 ln 1/ξ, torque through the contact point).
  The rotational ("pumping") coefficient is not: J–O's Y^C give A_pu = (3/5)πηa³ ln(1/ξ) for equal
  spheres; LAMMPS ``lubricate`` uses 8πηa³ · 3/160 ln = (3/20)πηa³ ln, and ``lubricate/poly`` uses
  8πηa³ β(4+β)/(10(1+β)²) ln (= πηa³ ln at β = 1) — the two LAMMPS styles disagree with each other, and
  both with Y^C_11, Y^C_12 (the test reconstructs these from the law).
* The O(ξ ln ξ) terms (LAMMPS poly keeps them) and all O(1) terms (the far field) are dropped.
* ln(1/ξ) is clipped at 0, so every coefficient is ≥ 0 whatever h_max is (dissipative for any input;
  the log terms vanish for ξ ≥ 1, i.e. h ≥ (a_i + a_j)/2, where they would change sign).
* Below h_min (and while the spheres overlap) the coefficients use h_min: the force stays finite and
  continuous there; at h ≥ h_max it is zero (a jump at h_max, as in LAMMPS and in
  :mod:`primer.coupling.lubrication`). The geometry (n, r, the levers) always uses the true r.

Consistency with :mod:`primer.coupling.lubrication` (lesson 9): its force is exactly
``−pair_squeeze_leading(η, a_i, a_j, h) u_n n`` with the same clip and cut; the full law adds the
log squeeze term (for equal spheres at h = 0.01 a it adds (9/40) ln(100) / (1/(4·0.01)) = 4.1 %),
the shear and the rotational terms.

**Sphere–plane.**
The limit a_j → ∞ (a plane), with the log argument a/h (Cox & Brenner 1967; Goldman, Cox & Brenner
1967; O'Neill & Stewartson 1967):

    A_sq = 6πη (a²/h + (a/5) ln(a/h)),   A_sh = (16/5) πη a ln(a/h),   A_pu = 3πη a³ ln(a/h),   ℓ = a/4,

which reproduce the squeeze force 6πηa U (a/h + (1/5) ln(a/h) + O(1)) and Goldman–Cox–Brenner's
ln terms f_t = (8/15), f_r = (2/15), t_t = (1/10), t_r = (2/5) (force/6πηaU, force/6πηa²Ω,
torque/8πηa²U, torque/8πηa³Ω). They are the a_j → ∞ limits of the pair coefficients (the pair's log
argument ξ is not uniform in that limit: J–O's expansion is in ξ at fixed β).
"""
from __future__ import annotations

import math

from numba import njit

_ZERO3 = (0.0, 0.0, 0.0)


@njit(cache=True)
def _log_inv(x):
    """ln(1/x) clipped at 0 (so a log coefficient never changes sign)."""
    return -math.log(x) if x < 1.0 else 0.0


# --------------------------------------------------------------------------------------------------
# pair resistances (Jeffrey & Onishi 1984 singular terms)
# --------------------------------------------------------------------------------------------------

@njit(cache=True)
def pair_squeeze_leading(eta, ai, aj, h):
    r"""Leading squeeze resistance 6πη a*²/h [N s/m], a* = a_i a_j/(a_i + a_j) [m], gap h > 0 [m].

    Jeffrey & Onishi (1984) X^A_11 first term, g1/ξ with g1 = 2β²/(1+β)³, ξ = 2h/(a_i+a_j),
    β = a_j/a_i, times 6πη a_i (Reynolds' lubrication; = :mod:`primer.coupling.lubrication`'s law)."""
    astar = ai * aj / (ai + aj)
    return 6.0 * math.pi * eta * astar * astar / h


@njit(cache=True)
def pair_squeeze_resistance(eta, ai, aj, h):
    r"""Squeeze resistance A_sq [N s/m] for the normal relative velocity, gap h > 0 [m]:

        A_sq = 6πη [ a*²/h + a_i a_j (a_i² + 7 a_i a_j + a_j²) / (5 (a_i+a_j)³) · ln(1/ξ) ],
        ξ = 2h/(a_i + a_j).

    Jeffrey & Onishi (1984) X^A_11 = g1/ξ + g2 ln(1/ξ), g2 = β(1+7β+β²)/(5(1+β)³), times 6πη a_i
    (LAMMPS ``lubricate/poly``'s a_sq without its ξ ln ξ term). Equal spheres:
    6πηa (1/(4ξ) + (9/40) ln(1/ξ)), LAMMPS ``lubricate``'s a_sq."""
    s = ai + aj
    c_log = ai * aj * (ai * ai + 7.0 * ai * aj + aj * aj) / (5.0 * s * s * s)
    return pair_squeeze_leading(eta, ai, aj, h) + 6.0 * math.pi * eta * c_log * _log_inv(2.0 * h / s)


@njit(cache=True)
def pair_shear_resistance(eta, ai, aj, h):
    r"""Shear resistance A_sh [N s/m] for the tangential relative surface velocity, gap h > 0 [m]:

        A_sh = (8/5) πη a_i a_j (2a_i² + a_i a_j + 2a_j²) / (a_i+a_j)³ · ln(1/ξ).

    Jeffrey & Onishi (1984) Y^A_11 = g2 ln(1/ξ), g2 = 4β(2+β+2β²)/(15(1+β)³), times 6πη a_i
    (LAMMPS ``lubricate/poly`` a_sh without its ξ ln ξ term). Equal spheres: 6πηa · (1/6) ln(1/ξ)."""
    s = ai + aj
    c = 1.6 * math.pi * eta * ai * aj * (2.0 * ai * ai + ai * aj + 2.0 * aj * aj) / (s * s * s)
    return c * _log_inv(2.0 * h / s)


@njit(cache=True)
def pair_pump_resistance(eta, ai, aj, h):
    r"""Rotational resistance A_pu [N m s] for the tangential relative angular velocity, gap h > 0 [m]:

        A_pu = 6πη a_i³ a_j³ / ((a_i+a_j)(2a_i² + a_i a_j + 2a_j²)) · ln(1/ξ).

    What is left of Jeffrey & Onishi's (1984) Y^C_11 = (2β/(5(1+β))) ln(1/ξ) (×8πη a_i³) once the shear
    term's share A_sh ℓ_i² is taken out: A_pu = 8πη a_i³ Y^C_11 − A_sh ℓ_i², with ℓ_i from
    :func:`pair_lever_fraction`; the same A_pu then reproduces Y^C_12 = 4β²/(5(1+β)⁴) (×π(a_i+a_j)³)
    and Y^C_22. Equal spheres: (3/5)πηa³ ln(1/ξ) — not LAMMPS's a_pu (see the module docstring)."""
    s = ai + aj
    c = 6.0 * math.pi * eta * (ai * aj) ** 3 / (s * (2.0 * ai * ai + ai * aj + 2.0 * aj * aj))
    return c * _log_inv(2.0 * h / s)


@njit(cache=True)
def pair_lever_fraction(ai, aj):
    r"""ℓ_i/(ℓ_i + ℓ_j) = a_i (4a_i + a_j) / (2 (2a_i² + a_i a_j + 2a_j²)) [-]: where along the line of
    centres the shear force acts, fixed by Jeffrey & Onishi's (1984) Y^B_11/Y^A_11 ratio
    (4πη a_i² |Y^B_11| = A_sh ℓ_i with ℓ_i + ℓ_j = a_i + a_j). 1/2 for equal spheres (the contact
    point); ℓ_i → a_i/4 for a sphere beside a much larger one (the sphere–plane value)."""
    return ai * (4.0 * ai + aj) / (2.0 * (2.0 * ai * ai + ai * aj + 2.0 * aj * aj))


# --------------------------------------------------------------------------------------------------
# sphere–plane resistances (Cox & Brenner 1967; Goldman, Cox & Brenner 1967)
# --------------------------------------------------------------------------------------------------

@njit(cache=True)
def wall_squeeze_resistance(eta, a, h):
    r"""Sphere–plane squeeze resistance A_sq = 6πη (a²/h + (a/5) ln(a/h)) [N s/m], gap h > 0 [m].

    Cox & Brenner (1967, *Chem. Eng. Sci.* 22, 1753) small-gap expansion of Brenner's (1961) exact
    result, F = 6πηaU [a/h + (1/5) ln(a/h) + 0.971 + O(h/a ln h)]; the a_j → ∞ limit of
    :func:`pair_squeeze_resistance` (with ln(a/h) for ln(1/ξ))."""
    return 6.0 * math.pi * eta * (a * a / h + 0.2 * a * _log_inv(h / a))


@njit(cache=True)
def wall_shear_resistance(eta, a, h):
    r"""Sphere–plane shear resistance A_sh = (16/5) πη a ln(a/h) [N s/m], gap h > 0 [m].

    Goldman, Cox & Brenner (1967, *Chem. Eng. Sci.* 22, 637) / O'Neill & Stewartson (1967): a sphere
    translating parallel to a plane, F = −6πηaU [(8/15) ln(a/h) + O(1)]."""
    return 3.2 * math.pi * eta * a * _log_inv(h / a)


@njit(cache=True)
def wall_pump_resistance(eta, a, h):
    r"""Sphere–plane rotational resistance A_pu = 3πη a³ ln(a/h) [N m s], gap h > 0 [m].

    Goldman, Cox & Brenner (1967): a sphere rotating about an axis parallel to a plane,
    T = −8πηa³Ω [(2/5) ln(a/h) + O(1)], less the shear term's share A_sh ℓ² with ℓ = a/4 (their
    coupling coefficients, force/6πηa²Ω = (2/15) ln and torque/8πηa²U = (1/10) ln, give ℓ = a/4)."""
    return 3.0 * math.pi * eta * a * a * a * _log_inv(h / a)


WALL_LEVER_FRACTION = 0.25
"""ℓ/a for the sphere–plane shear force (Goldman, Cox & Brenner 1967: (2/15)/(8/15))."""


# --------------------------------------------------------------------------------------------------
# the laws
# --------------------------------------------------------------------------------------------------

@njit(cache=True)
def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@njit(cache=True)
def _resist(n, un, dv, c, w, a_sq, a_sh, a_pu):
    """The force −A_sq u_n n − A_sh u_t, the shear moment arm direction A_sh n × u_t and the pumping
    torque A_pu w_t, given u_t = (I − nn) dv − c × n and w (its tangential part is taken)."""
    cxn = _cross(c, n)
    utx = dv[0] - un * n[0] - cxn[0]
    uty = dv[1] - un * n[1] - cxn[1]
    utz = dv[2] - un * n[2] - cxn[2]
    f = (-a_sq * un * n[0] - a_sh * utx, -a_sq * un * n[1] - a_sh * uty, -a_sq * un * n[2] - a_sh * utz)
    m = _cross(n, (a_sh * utx, a_sh * uty, a_sh * utz))
    wn = w[0] * n[0] + w[1] * n[1] + w[2] * n[2]
    p = (a_pu * (w[0] - wn * n[0]), a_pu * (w[1] - wn * n[1]), a_pu * (w[2] - wn * n[2]))
    return f, m, p


@njit(cache=True)
def pair_coefficients(d, ai, aj, eta, h_min, h_max):
    r"""The pair's geometry and resistances: ``(r, A_sq, A_sh, A_pu, ℓ_i, ℓ_j)`` [m, N s/m, N s/m,
    N m s, m, m] for d = x_i − x_j [m] (3-tuple), radii a_i, a_j [m], η [Pa s], h_min, h_max [m]: the
    coefficients at max(h, h_min), all zero (and r = 0) for h ≥ h_max or r = 0. With
    :func:`pair_response` they are :func:`pair_lubrication` (split so that a solver applying the same
    resistance many times computes them once)."""
    r = math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
    h = r - ai - aj
    if h >= h_max or r == 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    hc = max(h, h_min)
    li = r * pair_lever_fraction(ai, aj)
    return (r, pair_squeeze_resistance(eta, ai, aj, hc), pair_shear_resistance(eta, ai, aj, hc),
            pair_pump_resistance(eta, ai, aj, hc), li, r - li)


@njit(cache=True)
def pair_response(n, a_sq, a_sh, a_pu, li, lj, dv, wi, wj):
    r"""``(F_i, T_i, T_j)`` of :func:`pair_lubrication` from the unit normal n = d/|d| and the
    coefficients of :func:`pair_coefficients`, for dv = v_i − v_j, ω_i, ω_j (3-tuples)."""
    un = dv[0] * n[0] + dv[1] * n[1] + dv[2] * n[2]
    c = (li * wi[0] + lj * wj[0], li * wi[1] + lj * wj[1], li * wi[2] + lj * wj[2])
    w = (wi[0] - wj[0], wi[1] - wj[1], wi[2] - wj[2])
    f, m, p = _resist(n, un, dv, c, w, a_sq, a_sh, a_pu)
    ti = (li * m[0] - p[0], li * m[1] - p[1], li * m[2] - p[2])
    tj = (lj * m[0] + p[0], lj * m[1] + p[1], lj * m[2] + p[2])
    return f, ti, tj


@njit(cache=True)
def pair_lubrication(d, dv, wi, wj, ai, aj, eta, h_min, h_max):
    r"""Lubrication between spheres i and j: returns ``(F_i, T_i, T_j)``, three 3-tuples [N, N m, N m].

    d = x_i − x_j [m] (any periodic image already chosen), dv = v_i − v_j [m/s], wi, wj = ω_i, ω_j
    [rad/s] (3-tuples), radii a_i, a_j [m], viscosity η [Pa s], gap clip h_min and cut h_max [m].
    The force on j is −F_i. Zero for h = |d| − a_i − a_j ≥ h_max; the coefficients use max(h, h_min).

    F_i = −A_sq u_n n − A_sh u_t,  T_i = ℓ_i A_sh n × u_t − A_pu w_t,  T_j = ℓ_j A_sh n × u_t + A_pu w_t
    with n = d/|d|, u_n = dv·n, u_t = (I − nn)dv − (ℓ_i ω_i + ℓ_j ω_j) × n, w_t = (I − nn)(ω_i − ω_j),
    ℓ_i = r · :func:`pair_lever_fraction`, ℓ_j = r − ℓ_i, and A_sq, A_sh, A_pu from
    :func:`pair_squeeze_resistance`, :func:`pair_shear_resistance`, :func:`pair_pump_resistance`
    (Jeffrey & Onishi 1984's singular terms; see the module docstring for the derivation and for the
    differences from LAMMPS). Dissipates F_i·dv + T_i·ω_i + T_j·ω_j = −Φ ≤ 0; conserves linear and
    angular momentum (T_i + T_j + d × F_i = 0) exactly."""
    r, a_sq, a_sh, a_pu, li, lj = pair_coefficients(d, ai, aj, eta, h_min, h_max)
    if r == 0.0:
        return _ZERO3, _ZERO3, _ZERO3
    n = (d[0] / r, d[1] / r, d[2] / r)
    return pair_response(n, a_sq, a_sh, a_pu, li, lj, dv, wi, wj)


@njit(cache=True)
def wall_coefficients(a, h, eta, h_min, h_max):
    r"""The sphere–plane resistances ``(A_sq, A_sh, A_pu, ℓ)`` [N s/m, N s/m, N m s, m] of a sphere of
    radius a [m] at gap h [m] (η [Pa s]): the coefficients at max(h, h_min), ℓ = a/4; all zero for
    h ≥ h_max. With :func:`pair_response` (the wall as a partner of zero spin, ℓ_j = 0) they give the
    force and torque of :func:`wall_lubrication` for a translating wall."""
    if h >= h_max:
        return 0.0, 0.0, 0.0, 0.0
    hc = max(h, h_min)
    return (wall_squeeze_resistance(eta, a, hc), wall_shear_resistance(eta, a, hc), wall_pump_resistance(eta, a, hc),
            WALL_LEVER_FRACTION * a)


@njit(cache=True)
def wall_lubrication(n, h, dv, w, w_wall, a, eta, h_min, h_max):
    r"""Lubrication between a sphere and a plane wall: returns ``(F, T)`` on the sphere [N, N m].

    n: unit normal of the plane pointing into the fluid, towards the sphere (3-tuple); h: gap, the
    distance from the sphere's centre x to the plane minus a [m]; dv = v − v_w [m/s], the sphere's
    velocity less the wall's material velocity at the foot point x − (a + h) n; w = ω, w_wall = the
    wall's angular velocity [rad/s] (zero for a translating plate; Ω e_z for a plate turning about z);
    radius a [m]; η [Pa s]; h_min, h_max [m] as in :func:`pair_lubrication`.

    F = −A_sq u_n n − A_sh u_t,  T = ℓ A_sh n × u_t − A_pu w_t, with ℓ = a/4, u_n = dv·n,
    u_t = (I − nn)(dv − ω_w × (a + h − ℓ) n) − ℓ ω × n (the relative velocity at x − ℓ n, where the
    wall moves at v_w + ω_w × (a + h − ℓ) n), w_t = (I − nn)(ω − ω_w); A's from
    :func:`wall_squeeze_resistance`, :func:`wall_shear_resistance`, :func:`wall_pump_resistance`.
    The wall receives −F and, about any point O, the torque −((x − O) × F + T) (momentum balance);
    the power F·(v − v_w(x − ℓn)) + T·(ω − ω_w) − ℓ (n × F)·ω_w = −Φ ≤ 0. Sphere co-moving rigidly
    with the wall: no force. A curved wall (the rim) is taken as its tangent plane (error O(a/R))."""
    if h >= h_max:
        return _ZERO3, _ZERO3
    a_sq, a_sh, a_pu, lev = wall_coefficients(a, h, eta, h_min, h_max)
    arm = a + h - lev
    wn = _cross(w_wall, n)
    dvp = (dv[0] - arm * wn[0], dv[1] - arm * wn[1], dv[2] - arm * wn[2])
    un = dvp[0] * n[0] + dvp[1] * n[1] + dvp[2] * n[2]
    c = (lev * w[0], lev * w[1], lev * w[2])
    wr = (w[0] - w_wall[0], w[1] - w_wall[1], w[2] - w_wall[2])
    f, m, p = _resist(n, un, dvp, c, wr, a_sq, a_sh, a_pu)
    t = (lev * m[0] - p[0], lev * m[1] - p[1], lev * m[2] - p[2])
    return f, t
