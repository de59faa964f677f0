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
from ..errors import AnalysisError, GranoscError, ParameterError, clip, expect_real
from .model import Model

__all__ = ["Contraction", "ContractionRule", "contract", "ROLES"]

#: The laws the contraction acts on, by role.
ROLES = ("collisional", "contact")
"""The roles (:attr:`granosc.LawSpec.role`) of the laws a contraction acts
on by default: collisional and contact laws alike.

Examples
--------
>>> ROLES
('collisional', 'contact')
"""


@dataclass(frozen=True)
class ContractionRule:
    """A scale factor from a registered relation of the model's quantities.

    ``inputs`` maps each input of the relation to a number (SI) or to a
    quantity of the model (``"linear_contact.K"``, ``"nu0"``), read from the
    uncontracted model each time the rule is applied.  Called with a model,
    it gives the scale factor (dimensionless).

    Parameters
    ----------
    relation : str
        A registered relation giving the scale (``"contraction_power_rule"``).
    inputs : tuple of (str, float or str)
        Each input of the relation: a number in its SI unit, or a quantity
        name of the model.

    Raises
    ------
    granosc.ParameterError
        When applied: an input names no quantity of the model, or a value
        is out of the relation's range.

    Examples
    --------
    >>> import granosc
    >>> model = granosc.scenario_model("fig6").model
    >>> rule = ContractionRule("contraction_power_rule", (("K", "linear_contact.K"), ("K_ref", 400.0), ("beta", 0.1)))
    >>> rule(model)  # (410.92 / 400)^-0.1
    0.99731014638...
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
                    raise ParameterError(
                        f"contraction rule {self.relation}: {name} = {source!r} names no quantity of the model"
                    ) from None
            else:
                args[name] = source
        return rel.evaluate(**args)

    def text(self) -> str:
        """The rule as one line, for reports.

        Examples
        --------
        >>> ContractionRule("contraction_power_rule", (("K", "linear_contact.K"), ("beta", 0.1))).text()
        'contraction_power_rule(K = linear_contact.K, beta = 0.1)'
        """
        return f"{self.relation}(" + ", ".join(f"{k} = {v}" for k, v in self.inputs) + ")"


@dataclass(frozen=True)
class Contraction:
    """A contraction applied to a model: ``nu -> origin + scale (nu - origin)``.

    ``base`` is the uncontracted model; ``rule`` recomputes the scale from a
    model (``None`` for a fixed scale); ``about`` the origin if given, else the
    leftmost equilibrium of the base.  Made by :func:`contract`; a contracted
    model keeps it as ``model.contraction``.

    Parameters
    ----------
    scale : float
        The scale factor ``s`` (dimensionless, > 0).
    origin : float
        The volume fraction that stays in place.
    base : granosc.Model
        The uncontracted model.
    rule : callable, optional
        ``rule(model) -> scale``, e.g. a :class:`ContractionRule`.
    about : float, optional
        The origin as given (``None``: the base's leftmost equilibrium).
    roles : tuple of str
        The roles of the laws contracted.
    description : str
        One line on the choice, for reports.

    Examples
    --------
    >>> import granosc
    >>> contracted = contract(granosc.scenario_model("fig6").model, 0.5)
    >>> contracted.contraction
    Contraction(scale=0.5, origin=0.566, about=None, roles=('collisional', 'contact'), description='')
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
        any, sees the new base's values).

        Parameters
        ----------
        base : granosc.Model
            An uncontracted model (the old base with a value changed).

        Examples
        --------
        >>> import granosc
        >>> fig6 = granosc.scenario_model("fig6").model
        >>> stiffer = fig6.with_parameter("linear_contact.K", 821.84)
        >>> contract(fig6, 0.5).contraction.reapply(stiffer).contraction.scale
        0.5
        """
        return contract(
            base,
            None if self.rule else self.scale,
            rule=self.rule,
            about=self.about,
            roles=self.roles,
            description=self.description,
        )

    def map(self, nu: float) -> float:
        """Where a volume fraction of the uncontracted axis lands.

        Parameters
        ----------
        nu : float
            A volume fraction of the base model.

        Examples
        --------
        >>> Contraction(scale=0.5, origin=0.566, base=None).map(0.6)
        0.583
        """
        return self.origin + self.scale * (nu - self.origin)

    def to_dict(self) -> dict:
        """The contraction as plain data for JSON (the base model left out).

        Examples
        --------
        >>> Contraction(scale=0.5, origin=0.566, base=None).to_dict()
        {'scale': 0.5, 'origin': 0.566, 'roles': ['collisional', 'contact'], 'description': ''}
        """
        return {"scale": self.scale, "origin": self.origin, "roles": list(self.roles), "description": self.description}


def contract(
    model,
    scale: float | None = None,
    *,
    rule: Callable[[Any], float] | None = None,
    about: float | None = None,
    roles=ROLES,
    description: str = "",
):
    """``model`` with its volume-fraction axis contracted (see the module docs).

    Give ``scale`` (a number > 0) or ``rule`` (``rule(model) -> scale``).

    Parameters
    ----------
    model : granosc.Model
        An uncontracted model.
    scale : float, optional
        The scale factor ``s``, dimensionless, > 0 (``s < 1`` contracts).
    rule : callable, optional
        ``rule(model) -> scale`` instead of ``scale`` (a :class:`ContractionRule`).
    about : float, optional
        The origin ``nu_o``; by default the leftmost equilibrium of ``model``.
    roles : tuple of str
        The roles of the laws contracted (:data:`ROLES`).
    description : str
        One line on the choice, for reports.

    Returns
    -------
    granosc.Model
        The contracted model, its steady state moved with the axis and its
        :class:`Contraction` as ``.contraction``.

    Raises
    ------
    granosc.ParameterError
        Both or neither of ``scale`` and ``rule``, a scale not > 0, or a
        model contracted already.
    granosc.AnalysisError
        No equilibrium to contract about and no ``about``.

    Examples
    --------
    >>> import granosc
    >>> fig6 = granosc.scenario_model("fig6").model
    >>> half = granosc.contract(fig6, 0.5)
    >>> half.nu0  # 0.566 + 0.5 (0.600 - 0.566)
    0.583000000000000
    >>> granosc.contract(fig6, 0.0)
    Traceback (most recent call last):
    ...
    granosc.errors.ParameterError: contraction scale = 0.0: expected a scale > 0
    """
    if not isinstance(model, Model):
        raise ParameterError(f"contract: model = {clip(repr(model))}: expected a granosc.Model")
    if (scale is None) == (rule is None):
        raise ParameterError("give a contraction scale or a rule, not both or neither")
    if getattr(model, "contraction", None) is not None:
        raise ParameterError("the model is contracted already; contract its base model instead")
    s = expect_real("contraction scale", rule(model) if rule is not None else scale)
    if not s > 0:
        raise ParameterError(f"contraction scale = {s!r}: expected a scale > 0")
    if about is None:
        eqs = model.equilibria(symbolic=False).equilibria
        if not eqs:
            raise AnalysisError("the model has no equilibrium to contract about; give the origin")
        origin = float(eqs[0].nu)
    else:
        origin = expect_real("contraction origin (about)", about)
    # the laws keep the layer quantities of the uncontracted model (nu0 in the
    # chain density, p0 in a calibration), so the map is a pure change of variable
    frozen = {}
    for law in model.laws:
        used = law.pressure.free_symbols | {x for _, e in law.domain.edges for x in sp.sympify(e).free_symbols}
        for name, sym in symbols.LAYER_SYMBOLS.items():
            if sym in used and name in model.constants:
                frozen[name] = float(model.constants[name])
    laws = [law.with_axis(s, origin, frozen) if law.spec.role in roles else law for law in model.laws]
    contraction = Contraction(
        scale=s, origin=origin, base=model, rule=rule, about=about, roles=tuple(roles), description=description
    )
    return Model(
        laws,
        model.layer.replace(nu0=origin + s * (float(model.nu0) - origin)),
        registry=model.registry,
        name=model.name,
        contraction=contraction,
    )
