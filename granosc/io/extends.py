"""``[model] extends = "<scenario>"``: a model file that starts from a registered scenario.

:func:`parse` reads TOML text and, when it extends a scenario, merges it onto
the scenario's own (recursively resolved) document, so the table readers see
one plain document and never know it was merged.

Merging rules:

* a table of the extending file updates the base's key by key; a key
  replaces its alternative (``nu1`` the base's ``nu``, ``periods`` its
  ``duration``, ``scale`` the base's ``rule`` and its inputs);
* each of its ``[[laws]]`` updates the base law with the same ``label`` (or,
  without one, the same ``law`` name), removes it with ``remove = true``, or
  is added;
* ``[experiment]`` is not inherited: an experiment names its own figure.
"""

from __future__ import annotations

import tomllib
from typing import TYPE_CHECKING, Any

from ..errors import ConfigError, GranoscError, clip

if TYPE_CHECKING:
    from ..plugin import Registry

__all__ = ["parse", "ALTERNATIVES", "MAX_NESTING", "nesting_depth"]

#: Per table, groups of keys that exclude each other: giving one group in the
#: extending file drops the base's other groups.
ALTERNATIVES: dict[str, tuple[set[str], ...]] = {
    "initial": ({"nu"}, {"nu1"}),
    "solve": ({"duration"}, {"periods"}),
    "contraction": ({"scale"}, {"rule", "K", "K_ref", "beta"}),
}


#: The UTF-8 byte-order mark, as decoded text: accepted (and dropped) at the start of a file.
BOM = "\ufeff"
#: Arrays and tables nested deeper than this are refused: a model file needs
#: four levels (the document, [[laws]], a table, an array of values); thousands would
#: exhaust the recursion of the TOML parser and of everything after it.
MAX_NESTING = 32


def _too_deep(source: str) -> ConfigError:
    return ConfigError(
        f"{source}: not a model file: arrays or tables nested more than {MAX_NESTING} deep "
        f"(a model file needs four: the document, [[laws]], a table, an array of values)"
    )


def nesting_depth(value: Any) -> int:
    """How deep arrays and tables nest in ``value`` (a scalar is 0), without recursion."""
    deepest, stack = 0, [(value, 0)]
    while stack:
        item, level = stack.pop()
        if isinstance(item, dict):
            item = list(item.values())
        if isinstance(item, list):
            if level + 1 > deepest:
                deepest = level + 1
                if deepest > MAX_NESTING:
                    return deepest
            stack.extend((x, level + 1) for x in item)
    return deepest


def parse(text: str, source: str, registry: Registry, chain: tuple[str, ...] = ()) -> dict[str, Any]:
    """The TOML ``text`` as a document, with ``[model] extends`` resolved.

    ``chain`` holds the scenarios being extended already (a cycle is an
    error naming it).

    Raises
    ------
    ConfigError
        For text that is not TOML, an ``extends`` that is not a registered
        scenario's name or makes a cycle, and a ``[[laws]]`` entry that
        removes a law the base does not have.
    """
    if text.startswith(BOM):  # Windows editors write one; TOML has no place for it
        text = text[len(BOM) :]
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{source}: not valid TOML: {exc}") from None
    except RecursionError:  # arrays or inline tables nested thousands deep
        raise _too_deep(source) from None
    if nesting_depth(data) > MAX_NESTING:
        raise _too_deep(source)
    meta = data.get("model")
    base_name = meta.get("extends") if isinstance(meta, dict) else None
    if base_name is None:
        return data
    if not isinstance(base_name, str):
        raise ConfigError(f"{source}: [model]: extends = {clip(repr(base_name))}: expected a scenario name")
    if base_name in chain:
        raise ConfigError(
            f"{source}: [model]: extends = {clip(repr(base_name))} makes a cycle ({' -> '.join(chain + (base_name,))})"
        )
    try:
        base_scenario = registry.scenario(base_name)
    except GranoscError as exc:
        raise ConfigError(f"{source}: [model]: extends: {exc}") from None
    base = parse(base_scenario.text, f"scenario {base_name}", registry, chain + (base_name,))
    merged: dict[str, Any] = {k: (dict(v) if isinstance(v, dict) else v) for k, v in base.items()}
    merged.pop("experiment", None)
    for key, value in data.items():
        if key == "laws" and isinstance(value, list) and isinstance(merged.get("laws"), list):
            merged["laws"] = _merge_laws(merged["laws"], value, source, base_name)
        elif isinstance(value, dict) and isinstance(merged.get(key), dict):
            merged[key] = _merge_table(key, merged[key], value)
        else:
            merged[key] = value
    merged["model"] = {k: v for k, v in merged.get("model", {}).items() if k != "extends"}
    return merged


def _merge_table(name: str, base: dict[str, Any], update: dict[str, Any]) -> dict[str, Any]:
    table = dict(base)
    groups = ALTERNATIVES.get(name, ())
    for group in groups:
        if group & set(update):
            for other in groups:
                if other is not group:
                    for k in other:
                        table.pop(k, None)
    return {**table, **update}


def _merge_laws(base: list, entries: list, source: str, base_name: str) -> list[dict[str, Any]]:
    laws = [dict(e) for e in base]

    def key_of(entry: dict) -> Any:
        # the label names a law in the model; without one, its law name does
        return entry.get("label") or entry.get("law")

    for entry in entries:
        if not isinstance(entry, dict):
            raise ConfigError(f"{source}: 'laws' must be an array of tables, [[laws]], one per law")
        match = [e for e in laws if key_of(e) == key_of(entry)]
        if entry.get("remove") is True:
            if not match:
                raise ConfigError(
                    f"{source}: [[laws]] {key_of(entry)!r}: remove = true, but the base "
                    f"scenario {clip(repr(base_name))} has no such law"
                )
            laws.remove(match[0])
        elif match:
            match[0].update(entry)
        else:
            laws.append(dict(entry))
    return laws
