"""The sub-model registry and the composed model record the kernels receive.

A contact model is one sub-model of each kind in :data:`KINDS` (LAMMPS GRANULAR's ``normal``,
``damping``, ``tangential``, ``rolling``, with room for ``cohesion`` and ``lubrication``). Each
sub-model module declares its laws with :class:`SubModel` — its kind, name, integer code (how the
composed law in :mod:`primer.dem.contact` tells it apart inside a kernel), the coefficients it reads
from :class:`ContactModel`, and its history width (floats kept per contact between steps) — and
:func:`register` adds it. :func:`compose` turns a choice of names and a
:class:`~primer.dem.material.Material` into a :class:`ContactModel`: a NamedTuple of numbers, passed
to every kernel as one argument.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

KINDS = ("normal", "damping", "tangential", "rolling", "cohesion", "lubrication")

TANGENTIAL_HISTORY_WIDTH = 3
"""Columns 0–2 of every contact's history: the tangential spring's displacement [m]. A sub-model with a
history of its own gets the columns after them (:attr:`ContactModel.rolling_column`)."""


@dataclass(frozen=True)
class SubModel:
    """A contact sub-model's declaration.

    ``kind`` one of :data:`KINDS`; ``name`` what users write (``compose(rolling="epsd2")``); ``code``
    the integer the composed law dispatches on (unique within its kind); ``coefficients`` the
    :class:`ContactModel` fields it reads; ``history`` its number of history floats per contact, each
    a component of a 3-vector in the frame of the contact's first member (so a sector can rotate
    them); ``summary`` one line on the law and where it comes from."""

    kind: str
    name: str
    code: int
    coefficients: tuple = ()
    history: int = 0
    summary: str = ""

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"kind={self.kind!r} is outside the allowed range {KINDS}")
        if self.history % 3:
            raise ValueError(f"history={self.history!r} must be a multiple of 3 (histories are 3-vectors)")


REGISTRY: dict = {kind: {} for kind in KINDS}
"""kind -> name -> :class:`SubModel`, filled by the sub-model modules."""


def register(sub: SubModel) -> SubModel:
    """Add a sub-model to :data:`REGISTRY` (its name and code must be new within its kind)."""
    table = REGISTRY[sub.kind]
    if sub.name in table:
        raise ValueError(f"{sub.kind} sub-model {sub.name!r} is registered already")
    if any(s.code == sub.code for s in table.values()):
        raise ValueError(f"{sub.kind} sub-model code {sub.code} is taken")
    table[sub.name] = sub
    return sub


def lookup(kind: str, name: str) -> SubModel:
    """The registered sub-model, or a ValueError naming the parameter and the allowed names."""
    table = REGISTRY[kind]
    if name not in table:
        raise ValueError(f"{kind}={name!r} is outside the allowed range {sorted(table)}")
    return table[name]


class ContactModel(NamedTuple):
    """A composed contact model, as the kernels receive it (built by :func:`compose`).

    Codes of the chosen sub-models, then the coefficients [SI] they read (of a contact between two
    bodies of one material, or a body and a wall of the same material), then the history layout."""

    normal: int
    damping: int
    tangential: int
    rolling: int
    cohesion: int
    lubrication: int
    ystar: float            # Y* [Pa]
    gstar: float            # G* [Pa]
    beta: float             # damping ratio β(e) [-]
    restitution: float      # e [-]
    char_speed: float       # characteristic impact speed of the Hooke stiffness [m/s]
    friction: float         # μ [-]
    rolling_friction: float  # μ_r [-]
    history: int            # history floats per contact: 3 (tangential) + the rolling model's
    rolling_column: int     # first history column of the rolling model (= history if it has none)


def compose(material, normal: str = "hertz", damping: str = "viscoelastic", tangential: str = "history",
            rolling: str | None = None, cohesion: str = "none", lubrication: str = "none",
            char_speed: float = 1.0) -> ContactModel:
    """The :class:`ContactModel` of ``material`` (a :class:`~primer.dem.material.Material`) with the
    named sub-models. ``rolling=None`` means ``"cdt"`` if the material has a rolling friction
    coefficient, else ``"none"``. ``char_speed`` [m/s] (> 0) is read by the Hooke stiffness only."""
    from . import damping as _d, normal as _n, rolling as _r, tangential as _t  # noqa: F401 (registration)
    if rolling is None:
        rolling = "cdt" if material.rolling_friction > 0 else "none"
    if not char_speed > 0:
        raise ValueError(f"char_speed={char_speed!r} is outside the allowed range (0, inf) m/s")
    chosen = {kind: lookup(kind, name) for kind, name in
              zip(KINDS, (normal, damping, tangential, rolling, cohesion, lubrication))}
    if chosen["rolling"].history and chosen["tangential"].history != TANGENTIAL_HISTORY_WIDTH:
        raise ValueError(f"rolling={rolling!r} keeps a history: it needs a tangential model with history")
    width = TANGENTIAL_HISTORY_WIDTH
    return ContactModel(
        normal=chosen["normal"].code, damping=chosen["damping"].code, tangential=chosen["tangential"].code,
        rolling=chosen["rolling"].code, cohesion=chosen["cohesion"].code, lubrication=chosen["lubrication"].code,
        ystar=float(material.effective_youngs_modulus), gstar=float(material.effective_shear_modulus),
        beta=float(material.beta), restitution=float(material.restitution), char_speed=float(char_speed),
        friction=float(material.friction), rolling_friction=float(material.rolling_friction),
        history=width + chosen["rolling"].history, rolling_column=width)


def describe(model: ContactModel) -> dict:
    """kind -> name of the sub-models of a composed model (for outputs and error messages)."""
    from . import damping as _d, normal as _n, rolling as _r, tangential as _t  # noqa: F401
    codes = model[:len(KINDS)]
    return {kind: next(s.name for s in REGISTRY[kind].values() if s.code == code)
            for kind, code in zip(KINDS, codes)}


def contact_model(normal: int, tangential: int, ystar: float, gstar: float, beta: float, restitution: float,
                  char_speed: float, friction: float, rolling: int = 0, rolling_friction: float = 0.0) -> ContactModel:
    """A :class:`ContactModel` from sub-model codes and coefficients directly, without a material (for
    calling the composed law on given coefficients: golden cases, property tests). The damping is the
    viscoelastic one; the history layout follows the rolling model's declaration."""
    from . import damping as _d, normal as _n, rolling as _r, tangential as _t  # noqa: F401
    roll = next((s for s in REGISTRY["rolling"].values() if s.code == rolling), None)
    if roll is None:
        raise ValueError(f"rolling={rolling!r} is outside the allowed range "
                         f"{sorted(s.code for s in REGISTRY['rolling'].values())}")
    return ContactModel(normal=int(normal), damping=0, tangential=int(tangential), rolling=int(rolling), cohesion=0,
                        lubrication=0, ystar=float(ystar), gstar=float(gstar), beta=float(beta),
                        restitution=float(restitution), char_speed=float(char_speed), friction=float(friction),
                        rolling_friction=float(rolling_friction), history=TANGENTIAL_HISTORY_WIDTH + roll.history,
                        rolling_column=TANGENTIAL_HISTORY_WIDTH)
