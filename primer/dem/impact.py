"""Two-body impacts run with the real DEM kernels (:class:`~primer.dem.simulation.Simulation`).

``impact(material, radius, speed, angle_deg, target)`` shoots a sphere of ``radius`` [m] at ``speed``
[m/s] onto an identical resting sphere (``target="sphere"``) or onto the plate z = 0
(``target="wall"``); ``angle_deg`` is the angle between the incoming velocity and the contact normal
(0 = head-on). The sphere starts a gap (1 + ``onset_phase``) v_n dt away, so the contact begins
``onset_phase`` of a step after the first step (0 <= onset_phase < 1): the phase of contact start and
end within a step is what the time-step error of an impact depends on, and a start from rest outside
the damping window (:func:`~primer.dem.contact.normal_damping_mean`) is what a real run sees. Measured:

* ``restitution`` e = -v_n,out / v_n,in (relative normal velocity along the final line of centres),
  once the contact and its damping window have ended;
* ``contact_time`` [s]: start and end of contact found by linear interpolation of the overlap
  between steps;
* ``max_overlap`` [m]: parabola through the three largest sampled overlaps;
* ``tangential_velocity`` [m/s]: tangential velocity of the projectile's centre after the impact
  (in the plane of incidence, positive along the incoming tangential direction);
* ``spin`` [rad/s]: projectile's angular velocity about the axis normal to the plane of incidence
  (positive = the sense that rolling in the incoming tangential direction would have).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .material import Material
from .simulation import Simulation
from .state import State
from .walls import free_space

__all__ = ["ImpactResult", "impact", "restitution_error"]


@dataclass(frozen=True)
class ImpactResult:
    """Outcome of :func:`impact` (SI units)."""

    restitution: float
    contact_time: float
    max_overlap: float
    tangential_velocity: float
    spin: float
    normal_velocity_in: float
    normal_velocity_out: float
    tangential_velocity_in: float
    energy_ratio: float          # kinetic energy after / before
    dt: float
    steps_in_contact: int
    hertz_contact_time: float    # elastic Hertz theory at this speed
    hertz_max_overlap: float
    contact_start: float         # time [s] at which the overlap becomes positive (interpolated)
    # overlap [m] at t = k dt, k = 0, 1, ... (negative before and after the contact)
    overlap_history: np.ndarray = field(default=None, repr=False)


def impact(material: Material, radius: float, speed: float, angle_deg: float = 0.0,
           target: str = "sphere", dt: float | None = None, normal_model: str = "hertz",
           char_speed: float | None = None, max_steps: int = 1_000_000,
           velocity_estimate: str = "predicted", damping_quadrature: str = "window",
           onset_phase: float = 0.5, tangential_quadrature: str = "midpoint",
           tangential: str | None = None) -> ImpactResult:
    """Run one impact with the DEM kernels; ``dt`` defaults to T_c/100 (T_c = Hertz contact time at
    ``speed``). ``velocity_estimate``, ``damping_quadrature``, ``tangential_quadrature`` and ``tangential`` are passed to
    :class:`~primer.dem.simulation.Simulation`. See the module docstring for what is measured."""
    if not (math.isfinite(radius) and radius > 0):
        raise ValueError(f"radius={radius!r} is outside the allowed range (0, inf) m")
    if not (math.isfinite(speed) and speed > 0):
        raise ValueError(f"speed={speed!r} is outside the allowed range (0, inf) m/s")
    if not (0.0 <= angle_deg < 90.0):
        raise ValueError(f"angle_deg={angle_deg!r} is outside the allowed range [0, 90) degrees")
    if target not in ("sphere", "wall"):
        raise ValueError(f"target={target!r} is outside the allowed range {{'sphere', 'wall'}}")
    if not (0.0 <= onset_phase < 1.0):
        raise ValueError(f"onset_phase={onset_phase!r} is outside the allowed range [0, 1)")
    tc = material.hertz_contact_time(radius, speed * math.cos(math.radians(angle_deg)), target)
    dmax = material.hertz_max_overlap(radius, speed * math.cos(math.radians(angle_deg)), target)
    if dt is None:
        dt = tc / 100.0
    th = math.radians(angle_deg)
    vn, vt = speed * math.cos(th), speed * math.sin(th)
    r = radius
    box = 40.0 * r
    gap = (1.0 + onset_phase) * vn * dt
    if target == "wall":
        pos = np.array([[0.0, 0.0, r + gap]])
        vel = np.array([[vt, 0.0, -vn]])
        domain = free_space((-box, -box, 0.0), (box, box, box), bottom_wall=True)
    else:
        # projectile (0) moves along +x onto the target (1); contact normal = x
        pos = np.array([[-r - gap, 0.0, 0.0], [r, 0.0, 0.0]])
        vel = np.array([[vn, vt, 0.0], [0.0, 0.0, 0.0]])
        domain = free_space((-box, -box, -box), (box, box, box))
    state = State.from_positions(pos, r, material.density, vel=vel)
    sim = Simulation(material, state, domain, dt=dt, skin=0.5 * r, normal_model=normal_model,
                     char_speed=speed if char_speed is None else char_speed, overlap_limit=0.5,
                     velocity_estimate=velocity_estimate, damping_quadrature=damping_quadrature,
                     tangential_quadrature=tangential_quadrature, tangential=tangential)
    ke0 = sim.kinetic_energy()

    def overlap():
        p = sim.state.pos
        if target == "wall":
            return r - p[0, 2]
        return 2 * r - float(np.linalg.norm(p[0] - p[1]))

    ovs = [overlap()]
    in_contact = 0
    last = -1                                 # last sample in contact
    for k in range(max_steps):
        sim.step(1)
        ov = overlap()
        ovs.append(ov)
        if ov > 0:
            in_contact += 1
            last = k + 1
        elif last >= 0 and not sim.state.force.any():
            break                             # contact and damping window over: no force left
    else:
        raise RuntimeError(f"impact did not end within max_steps={max_steps}")
    ovs = np.array(ovs)
    first = int(np.argmax(ovs > 0))           # first sample in contact
    t_start = (first - ovs[first] / (ovs[first] - ovs[first - 1])) * dt
    duration = (last + ovs[last] / (ovs[last] - ovs[last + 1])) * dt - t_start
    kmax = int(np.argmax(ovs))
    if 1 <= kmax < len(ovs) - 1:
        a, b, c = ovs[kmax - 1], ovs[kmax], ovs[kmax + 1]
        den = a - 2 * b + c
        dmax_meas = b - 0.125 * (a - c) ** 2 / den if den != 0 else b
    else:
        dmax_meas = ovs[kmax]
    s = sim.state
    if target == "wall":
        n = np.array([0.0, 0.0, 1.0])
        vrel = s.vel[0]
        t_dir = np.array([1.0, 0.0, 0.0])
        spin = float(s.omg[0, 1])
    else:
        n = s.pos[1] - s.pos[0]
        n /= np.linalg.norm(n)
        vrel = s.vel[0] - s.vel[1]
        t_dir = np.array([0.0, 1.0, 0.0])
        spin = float(-s.omg[0, 2])
    # outgoing normal speed: separation velocity along the final normal
    vn_out = float(np.dot(vrel, n)) if target == "wall" else float(-np.dot(vrel, n))
    v_n_in = vn
    e = vn_out / v_n_in
    vt_out = float(np.dot(s.vel[0], t_dir))
    return ImpactResult(restitution=e, contact_time=float(duration), max_overlap=float(dmax_meas),
                        tangential_velocity=vt_out, spin=spin, normal_velocity_in=v_n_in,
                        normal_velocity_out=vn_out, tangential_velocity_in=vt,
                        energy_ratio=sim.kinetic_energy() / ke0, dt=float(dt),
                        steps_in_contact=in_contact, hertz_contact_time=tc, hertz_max_overlap=dmax,
                        contact_start=float(t_start),
                        overlap_history=ovs)


def restitution_error(material: Material, radius: float, speed: float, steps_per_contact: float,
                      target: str = "sphere", **impact_options) -> float:
    """Relative restitution error e_DEM / e - 1 [-] of one head-on impact at dt = T_c / ``steps_per_contact``
    (T_c = Hertz contact time at ``speed`` [m/s], ``radius`` [m]); ``impact_options`` (``onset_phase``,
    ``damping_quadrature``, ``velocity_estimate``, ...) go to :func:`impact`."""
    if not (math.isfinite(steps_per_contact) and steps_per_contact > 0):
        raise ValueError(f"steps_per_contact={steps_per_contact!r} is outside the allowed range (0, inf)")
    dt = material.hertz_contact_time(radius, speed, target) / steps_per_contact
    res = impact(material, radius=radius, speed=speed, target=target, dt=dt, **impact_options)
    return res.restitution / material.restitution - 1
