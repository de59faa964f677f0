"""The layer quantities of a model: given, or computed by the relations that provide them."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import sympy as sp

from .. import symbols
from ..errors import ParameterError, unknown_name
from ..laws import Law, Value
from .layer import LAYER_PARAMETERS, Layer

if TYPE_CHECKING:
    from ..plugin import Registry

__all__ = ["resolve_constants"]


def _needed(laws: tuple[Law, ...]) -> set[str]:
    need = {"rho_s", "H0", "nu0"}
    layer_syms = set(symbols.LAYER_SYMBOLS.values())
    for law in laws:
        exprs = [law.pressure] + [e for _, e in law.domain.edges] + list(law.derived.values())
        for e in exprs:
            need |= {x.name for x in sp.sympify(e).free_symbols & layer_syms}
    return need


def resolve_constants(
    laws: tuple[Law, ...], layer: Layer, registry: Registry
) -> tuple[dict[str, Value], dict[str, str]]:
    """The layer quantities the laws and the oscillator need, and where each came from.

    Each is taken as given in ``layer`` or computed by the relation of
    ``registry`` that provides it (``T0`` by Jenkins-Berzi from ``phi``,
    ...), recursively; quantities given but not needed are kept.  Returns
    ``(constants, provenance)``: values (sympy numbers or expressions) and,
    per name, ``"given"`` or the relation's name.

    Raises
    ------
    ParameterError
        When a needed quantity is neither given nor computable.
    UnknownNameError
        For a relation parameter in ``layer`` that no relation takes.
    """
    constants: dict[str, Value] = {}
    provenance: dict[str, str] = {}
    options = dict(layer.relation_parameters)
    used_options: set[str] = set()

    def get(name: str, why: str, stack: tuple[str, ...] = ()) -> Value:
        if name in constants:
            return constants[name]
        given = layer.get(name)
        if given is not None:
            constants[name], provenance[name] = given, "given"
            return given
        rel = registry.provider(name) if name not in stack else None
        p = LAYER_PARAMETERS[name]
        if rel is None:
            raise ParameterError(f"the model needs {name} ({p.description}, {p.unit}) for {why}; give it")
        inputs: dict[str, Any] = {}
        for q in rel.parameters:
            if q.name in LAYER_PARAMETERS:
                inputs[q.name] = get(q.name, f"{name} from relation {rel.name}", stack + (name,))
            elif q.name in options:
                inputs[q.name] = options[q.name]
                used_options.add(q.name)
        value = rel.evaluate(**inputs)
        value = LAYER_PARAMETERS[name].validate(value, f"{name} from relation {rel.name}")
        constants[name], provenance[name] = value, rel.name
        return value

    for name in sorted(_needed(laws), key=list(LAYER_PARAMETERS).index):
        users = [law.label for law in laws if _uses(law, name)]
        get(name, "law " + ", ".join(users) if users else "the oscillator")
    # quantities given but not needed are kept: they are still the layer
    for name, value in layer.values.items():
        if name not in constants:
            constants[name], provenance[name] = value, "given"
    known_options = {q.name for rel in registry.relations() if rel.provides for q in rel.parameters} - set(
        LAYER_PARAMETERS
    )
    for key in options:
        if key not in known_options:
            raise unknown_name("layer or relation parameter", key, set(LAYER_PARAMETERS) | known_options)
    return constants, provenance


def _uses(law: Law, name: str) -> bool:
    sym = symbols.LAYER_SYMBOLS[name]
    exprs = [law.pressure] + [e for _, e in law.domain.edges] + list(law.derived.values())
    return any(sym in sp.sympify(e).free_symbols for e in exprs)
