"""Quantities of a model by name: a layer quantity or a law parameter.

Sweeps, bifurcation diagrams, experiments, contraction rules and the command
line all name what they read or change as ``"nu0"`` (a layer quantity),
``"linear_contact.K"`` (parameter ``K`` of the law labelled
``linear_contact``) or, where exactly one law has it, ``"K"``.  This module
is the one place such a name is parsed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..errors import ParameterError, clip, unknown_name
from ..laws import Parameter, Value
from .layer import LAYER_PARAMETERS

__all__ = ["Quantity", "resolve_quantity"]


@dataclass(frozen=True)
class Quantity:
    """A named quantity of a model (made by :func:`resolve_quantity`).

    Parameters
    ----------
    name : str
        Its full name: ``"nu0"`` or ``"<law label>.<parameter>"``.
    parameter : Parameter
        Its SI unit, description and valid range.
    law : str or None
        The label of the law it belongs to (``None`` for a layer quantity).

    Examples
    --------
    >>> import granosc
    >>> model = granosc.scenario_model("fig6").model
    >>> K = resolve_quantity(model, "K")
    >>> K.name, K.law, K.unit
    ('linear_contact.K', 'linear_contact', 'N/m')
    """

    name: str
    parameter: Parameter
    law: str | None = None

    @property
    def key(self) -> str:
        """The bare name: ``"nu0"``, or the law parameter's own name (``"K"``).

        Examples
        --------
        >>> from granosc.laws import LAYER_PARAMETERS, Parameter
        >>> Quantity("chains.K", Parameter("K", "N/m", "stiffness"), "chains").key
        'K'
        """
        return self.parameter.name

    @property
    def unit(self) -> str:
        """SI unit (``"1"`` for dimensionless).

        Examples
        --------
        >>> Quantity("nu0", LAYER_PARAMETERS["nu0"]).unit, Quantity("H0", LAYER_PARAMETERS["H0"]).unit
        ('1', 'm')
        """
        return self.parameter.unit

    def value(self, model: Any) -> Value:
        """Its value in ``model`` (SI; a sympy expression where symbolic).

        Parameters
        ----------
        model : granosc.Model
            A model that has this quantity.

        Examples
        --------
        >>> import granosc
        >>> model = granosc.scenario_model("fig6").model
        >>> resolve_quantity(model, "linear_contact.K").value(model)  # N/m
        410.920319089545
        """
        if self.law is None:
            return model.constant(self.name)
        return next(law for law in model.laws if law.label == self.law).values[self.key]


def resolve_quantity(model: Any, name: str, role: str = "quantity") -> Quantity:
    """The quantity of ``model`` called ``name``.

    ``name`` is a layer quantity, ``<law label>.<parameter>``, or a parameter
    name owned by exactly one law.  ``role`` names the quantity in the error
    (``"quantity to vary"``).

    Parameters
    ----------
    model : granosc.Model
        The model whose laws and layer are looked in.
    name : str
        ``"nu0"``, ``"linear_contact.K"`` or ``"K"``.
    role : str
        What the quantity is for, in messages.

    Returns
    -------
    Quantity

    Raises
    ------
    UnknownNameError
        For an unknown label, parameter or name, suggesting close matches.
    ParameterError
        For a bare name that several laws have.

    Examples
    --------
    >>> import granosc
    >>> model = granosc.scenario_model("fig6").model
    >>> resolve_quantity(model, "nu0").parameter.range_text()
    '0 < nu0 < 1'
    >>> resolve_quantity(model, "nu_0", "quantity to vary")
    Traceback (most recent call last):
    ...
    granosc.errors.UnknownNameError: unknown quantity to vary 'nu_0' (did you mean 'nu0'?); known: ...
    """
    if not isinstance(name, str) or not name:
        raise ParameterError(f"{role} {clip(repr(name))}: expected a name such as nu0 or <law>.<parameter>")
    if name in LAYER_PARAMETERS:
        return Quantity(name=name, parameter=LAYER_PARAMETERS[name])
    laws = {law.label: law for law in model.laws}
    if "." in name:
        label, _, key = name.partition(".")
        if label not in laws:
            raise unknown_name("law label", label, laws)
        law = laws[label]
        if key not in law.values:
            raise unknown_name(f"parameter of law {label!r}", key, law.values)
        return Quantity(name=name, parameter=law.construction.parameter(key), law=label)
    owners = [law.label for law in model.laws if name in law.values]
    if len(owners) == 1:
        return resolve_quantity(model, f"{owners[0]}.{name}", role)
    if not owners:
        known = sorted(LAYER_PARAMETERS) + [f"{law.label}.{p}" for law in model.laws for p in law.values]
        raise unknown_name(role, name, known)
    raise ParameterError(f"{name} is a parameter of several laws ({', '.join(owners)}); name it as <law>.{name}")
