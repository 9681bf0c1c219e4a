"""Contact sub-models, composed into one contact law as LAMMPS GRANULAR does.

A contact model is a normal (:mod:`.normal`), a damping (:mod:`.damping`), a tangential
(:mod:`.tangential`) and a rolling (:mod:`.rolling`) sub-model, with room for cohesion and
lubrication; each module declares its sub-models (:class:`~.registry.SubModel`: name, code,
coefficients, history width) and registers them. :func:`compose` gives the :class:`ContactModel`
record that every kernel receives; :func:`primer.dem.contact.contact_force` chains the chosen laws.

Adding a sub-model: write its law and declaration in the module of its kind (or a new module
imported here), give the composed law in :mod:`primer.dem.contact` its branch, and test it.

>>> from primer.dem import Material
>>> from primer.dem.submodels import compose, describe
>>> model = compose(Material(3e9, 0.33, 0.9, 0.3, 1000.0, rolling_friction=0.05), rolling="epsd2")
>>> describe(model)["rolling"], model.history
('epsd2', 6)
"""
from . import damping, normal, rolling, tangential  # noqa: F401  (each registers its sub-models)
from .registry import KINDS, REGISTRY, ContactModel, SubModel, compose, contact_model, describe, lookup, register

# the cohesion and lubrication kinds have no law in the contact yet (lubrication lives in
# primer.dem.lubrication and primer.dem.step_forces); "none" marks their place in the record
register(SubModel("cohesion", "none", 0, (), 0, "no cohesion"))
register(SubModel("lubrication", "none", 0, (), 0,
                  "no lubrication in the contact (see primer.dem.step_forces for the fluid's films)"))

__all__ = ["KINDS", "REGISTRY", "ContactModel", "SubModel", "compose", "contact_model", "describe", "lookup", "register"]
