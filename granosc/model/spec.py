"""A model as plain data (law names and numbers) and back: for other processes and files."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ..errors import ParameterError, clip
from ..laws import Law, as_value
from .layer import Layer

if TYPE_CHECKING:
    from ..plugin import Registry
    from .model import Model

__all__ = ["to_spec", "parts_from_spec"]


def to_spec(model: Model) -> dict[str, Any]:
    """The model as plain data (law names and numbers), to rebuild it
    elsewhere with :meth:`Model.from_spec`: in another process, say, where
    compiled functions cannot be sent."""
    if model.contraction is not None:
        raise ParameterError("a contracted model has no spec; use its base (model.contraction.base)")
    laws = []
    for law in model.laws:
        values = {}
        for k, v in law.values.items():
            f = as_value(v)
            if f is None:
                raise ParameterError(f"law {law.label}: {k} = {v} is symbolic; only numeric models have a spec")
            values[k] = f
        laws.append(
            {
                "law": law.name,
                "construction": law.construction.name,
                "label": law.label,
                "subtract_steady": law.subtract_steady,
                "values": values,
            }
        )
    layer = {}
    for k, v in model.layer.values.items():
        f = as_value(v)
        if f is None:
            raise ParameterError(f"layer: {k} = {v} is symbolic; only numeric models have a spec")
        layer[k] = f
    return {
        "name": model.name,
        "laws": laws,
        "layer": layer,
        "relation_parameters": dict(model.layer.relation_parameters),
    }


def parts_from_spec(data: dict[str, Any], registry: Registry) -> tuple[list[Law], Layer, str]:
    """The laws, layer and name that :func:`to_spec` data describe.

    Raises
    ------
    ParameterError
        For data that are not what :func:`to_spec` writes (naming what is missing).
    """
    if not isinstance(data, dict):
        raise ParameterError(f"model spec = {clip(repr(data))}: expected the dict Model.to_spec() gives")
    missing = [k for k in ("laws", "layer", "relation_parameters") if k not in data]
    if missing:
        raise ParameterError(f"model spec: missing {', '.join(missing)}; expected the dict Model.to_spec() gives")
    try:
        laws = [
            registry.law_spec(e["law"]).make(
                e["construction"], e["label"], subtract_steady=e["subtract_steady"], **e["values"]
            )
            for e in data["laws"]
        ]
    except (KeyError, TypeError) as exc:
        raise ParameterError(
            f"model spec: a law entry lacks {exc}; expected the entries Model.to_spec() gives"
        ) from None
    layer = Layer(**data["layer"], **data["relation_parameters"])
    return laws, layer, data.get("name", "")
