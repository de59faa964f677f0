"""The stiffness contraction of the volume-fraction axis (paper section 3.2).

Stiffer grains overlap less in collisions, so the same state has a lower
effective volume fraction; the paper models this by "contracting the axis of
volume fraction relative to the left-most equilibrium point".  Here that is an
explicit map with a scale factor ``s`` about an origin ``nu_o`` (by default the
leftmost equilibrium of the uncontracted model): every law of the chosen
roles (collisional and contact, alike) acts as

    p_s(nu) = p(nu_o + (nu - nu_o)/s),

and the steady state and any start move with the axis,
``nu -> nu_o + s (nu - nu_o)``.  With ``x = nu_o + (nu - nu_o)/s`` the
oscillator becomes ``x'' = -p(x)/(s rho_s H0^2)``: every orbit's amplitude
scales by ``s`` and its frequency by ``1/sqrt(s)``.

The scale is a number, or a rule: a registered relation of the model's
quantities (``contraction_power_rule``: ``s = (K/K_ref)^(-beta)``), a named,
documented choice and never a hidden fit.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import sympy as sp

from .. import symbols
from ..errors import AnalysisError, GranoscError, ParameterError
from .model import Model

__all__ = ["Contraction", "ContractionRule", "contract", "ROLES"]

#: The laws the contraction acts on, by role.
ROLES = ("collisional", "contact")


@dataclass(frozen=True)
class ContractionRule:
    """A scale factor from a registered relation of the model's quantities.

    ``inputs`` maps each input of the relation to a number (SI) or to a
    quantity of the model (``"linear_contact.K"``, ``"nu0"``), read from the
    uncontracted model each time the rule is applied.
    """

    relation: str
    inputs: tuple[tuple[str, Any], ...]

    def __call__(self, model: Model) -> float:
        rel = model.registry.relation(self.relation)
        args = {}
        for name, source in self.inputs:
            if isinstance(source, str):
                try:
                    args[name] = model.quantity(source).value(model)
                except GranoscError:
                    raise ParameterError(f"contraction rule {self.relation}: {name} = {source!r} names no "
                                         f"quantity of the model") from None
            else:
                args[name] = source
        return rel.evaluate(**args)

    def text(self) -> str:
        return f"{self.relation}(" + ", ".join(f"{k} = {v}" for k, v in self.inputs) + ")"


@dataclass(frozen=True)
class Contraction:
    """A contraction applied to a model: ``nu -> origin + scale (nu - origin)``.

    ``base`` is the uncontracted model; ``rule`` recomputes the scale from a
    model (``None`` for a fixed scale); ``about`` the origin if given, else the
    leftmost equilibrium of the base.
    """

    scale: float
    origin: float
    base: Model = field(repr=False)
    rule: Callable[[Any], float] | None = field(default=None, repr=False)
    about: float | None = None
    roles: tuple[str, ...] = ROLES
    description: str = ""

    def reapply(self, base: Model) -> Model:
        """The same contraction applied to another base model (its rule, if
        any, sees the new base's values)."""
        return contract(base, None if self.rule else self.scale, rule=self.rule, about=self.about,
                        roles=self.roles, description=self.description)

    def map(self, nu: float) -> float:
        """Where a volume fraction of the uncontracted axis lands."""
        return self.origin + self.scale * (nu - self.origin)

    def to_dict(self) -> dict:
        return {"scale": self.scale, "origin": self.origin, "roles": list(self.roles),
                "description": self.description}


def contract(model, scale: float | None = None, *, rule: Callable[[Any], float] | None = None,
             about: float | None = None, roles=ROLES, description: str = ""):
    """``model`` with its volume-fraction axis contracted (see the module docs).

    Give ``scale`` (a number > 0) or ``rule`` (``rule(model) -> scale``).
    """
    if (scale is None) == (rule is None):
        raise ParameterError("give a contraction scale or a rule, not both or neither")
    if getattr(model, "contraction", None) is not None:
        raise ParameterError("the model is contracted already; contract its base model instead")
    s = float(rule(model)) if rule is not None else float(scale)
    if not s > 0:
        raise ParameterError(f"contraction scale = {s!r}: expected a scale > 0")
    if about is None:
        eqs = model.equilibria(symbolic=False).equilibria
        if not eqs:
            raise AnalysisError("the model has no equilibrium to contract about; give the origin")
        origin = float(eqs[0].nu)
    else:
        origin = float(about)
    # the laws keep the layer quantities of the uncontracted model (nu0 in the
    # chain density, p0 in a calibration), so the map is a pure change of variable
    frozen = {}
    for law in model.laws:
        used = law.pressure.free_symbols | {x for _, e in law.domain.edges for x in sp.sympify(e).free_symbols}
        for name, sym in symbols.LAYER_SYMBOLS.items():
            if sym in used and name in model.constants:
                frozen[name] = float(model.constants[name])
    laws = [law.with_axis(s, origin, frozen) if law.spec.role in roles else law for law in model.laws]
    contraction = Contraction(scale=s, origin=origin, base=model, rule=rule, about=about, roles=tuple(roles),
                              description=description)
    return Model(laws, model.layer.replace(nu0=origin + s * (float(model.nu0) - origin)),
                 registry=model.registry, name=model.name, contraction=contraction)
