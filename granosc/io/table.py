"""One table of a model file, and every message about it.

A :class:`Table` wraps the keys of one TOML table with the names an error
needs: the source (file name or ``scenario fig6``) and the place in the file
(``[flow]``, ``[[laws]] #2 (linear_contact)``, ``[experiment] values``).  The
readers of :mod:`granosc.io.readers` check values through it, so every
message has one shape, ``"<source>: <place>: <what is wrong>"``, on one line,
naming the key, the value and what was expected, and unknown keys get a
"did you mean" suggestion where one is close.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterator, Mapping, Sequence
from fractions import Fraction
from typing import Any, Literal, overload

from ..errors import ConfigError, GranoscError, clip
from ..laws import Parameter
from ..units import ReducedUnits, parse_number

__all__ = ["Table", "suggestion"]


def suggestion(name: object, known: Sequence[str]) -> str:
    """``" (did you mean 'nu0'?)"`` when one of ``known`` is close to ``name``, else ``""``.

    Same matching as :func:`granosc.errors.unknown_name` (difflib, one match).
    """
    close = difflib.get_close_matches(str(name), list(known), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


class Table:
    """The keys of one table of a model file, for reading and for messages.

    Parameters
    ----------
    source : str
        What the file is called in messages (``"fig6.toml"``, ``"scenario fig6"``).
    where : str
        The place in the file (``"[flow]"``); empty for the top level.
    data : mapping
        The table's keys and values as TOML gave them.

    An empty table reads as absent (``not table``): ``[initial]`` with no key
    is no initial state.
    """

    def __init__(self, source: str, where: str, data: Mapping[str, Any]) -> None:
        self.source = source
        self.where = where
        self.data = data

    @classmethod
    def of(cls, source: str, document: Mapping[str, Any], name: str, *, required: bool = False) -> Table:
        """The table ``[name]`` of a whole ``document``; an empty one when it
        is absent and not ``required``."""
        value = document.get(name)
        if value is None:
            if required:
                raise ConfigError(f"{source}: the table [{name}] is missing")
            return cls(source, f"[{name}]", {})
        if not isinstance(value, dict):
            raise ConfigError(f"{source}: [{name}] must be a table, got {type(value).__name__} {clip(repr(value))}")
        return cls(source, f"[{name}]", value)

    def at(self, where: str) -> Table:
        """The same keys at another place name (``"[experiment] values"``)."""
        return Table(self.source, where, self.data)

    # -- mapping ----------------------------------------------------------------------

    def __bool__(self) -> bool:
        return bool(self.data)

    def __contains__(self, key: object) -> bool:
        return key in self.data

    def __iter__(self) -> Iterator[str]:
        return iter(self.data)

    def __getitem__(self, key: str) -> Any:
        return self.data[key]

    def get(self, key: str, default: Any = None) -> Any:
        return self.data.get(key, default)

    def items(self, allowed: Sequence[str] | None = None) -> Iterator[tuple[str, Any]]:
        """The keys and values in file order; with ``allowed``, the first key
        not in it is :meth:`unknown` when the loop reaches it (so a bad value
        before it is reported first, as the file reads)."""
        for key, value in self.data.items():
            if allowed is not None and key not in allowed:
                raise self.unknown(key, allowed)
            yield key, value

    # -- messages ---------------------------------------------------------------------

    def fail(self, message: str) -> ConfigError:
        """``ConfigError("<source>: <where>: <message>")`` (without ``where`` at the top level)."""
        return ConfigError(f"{self.source}: {self.where}: {message}" if self.where else f"{self.source}: {message}")

    def unknown(self, key: str, allowed: Sequence[str], expected: str | None = None) -> ConfigError:
        """``"unknown key 'nu_zero' (did you mean 'nu0'?); expected phi, H0, nu0, ..."``.

        ``expected`` replaces the tail after ``"; "`` (default: ``"expected "``
        and ``allowed`` in their order); the suggestion is drawn from ``allowed``.
        """
        tail = expected if expected is not None else "expected " + ", ".join(allowed)
        return self.fail(f"unknown key {clip(repr(key))}{suggestion(key, allowed)}; {tail}")

    def allow(self, *keys: str, expected: str | None = None) -> None:
        """Every key is one of ``keys``; else :meth:`unknown` for the first that is not."""
        for key in self.data:
            if key not in keys:
                raise self.unknown(key, keys, expected)

    def require(self, *keys: str, detail: Mapping[str, str] | None = None) -> None:
        """Each of ``keys`` is given; else ``"key 'x' is missing"`` plus
        ``detail[x]`` (``" (grain diameter, m)"``) for the first missing one."""
        for key in keys:
            if key not in self.data:
                raise self.fail(f"key {clip(repr(key))} is missing{(detail or {}).get(key, '')}")

    def one_of(
        self, a: str, b: str, *, required: bool = True, both: str | None = None, neither: str | None = None
    ) -> str | None:
        """Which of the alternative keys ``a``, ``b`` is given.

        Both given: ``both`` (default ``"give a or b, not both"``); neither
        and ``required``: ``neither`` (default ``"give a or b"``).
        """
        given = [key for key in (a, b) if key in self.data]
        if len(given) == 2:
            raise self.fail(both or f"give {a} or {b}, not both")
        if not given and required:
            raise self.fail(neither or f"give {a} or {b}")
        return given[0] if given else None

    # -- values -----------------------------------------------------------------------

    @overload
    def number(
        self, value: Any, parameter: Parameter, units: ReducedUnits | None, exact: Literal[False] = False
    ) -> float: ...
    @overload
    def number(self, value: Any, parameter: Parameter, units: ReducedUnits | None, exact: bool) -> float | Fraction: ...

    def number(
        self, value: Any, parameter: Parameter, units: ReducedUnits | None, exact: bool = False
    ) -> float | Fraction:
        """``value`` (a number in SI or a string with a unit) as ``parameter``
        in SI, range-checked; reduced units (``"40 d"``) need ``units``.
        With ``exact``, an integer or a ratio (``"6/5"``) is returned as an
        ``int`` or a ``Fraction`` (law parameters and layer quantities keep
        exactness for symbolic work; settings are floats)."""
        try:
            number = parse_number(value, parameter.unit, name=parameter.name, reduced=units)
            if not exact:
                number = float(number)
        except GranoscError as exc:
            raise self.fail(str(exc)) from None
        try:
            parameter.validate(number, f"{self.source}: {self.where}")
        except GranoscError as exc:
            raise ConfigError(str(exc)) from None
        return number

    @overload
    def quantity(
        self, key: str, parameter: Parameter, units: ReducedUnits | None, exact: Literal[False] = False
    ) -> float: ...
    @overload
    def quantity(self, key: str, parameter: Parameter, units: ReducedUnits | None, exact: bool) -> float | Fraction: ...

    def quantity(
        self, key: str, parameter: Parameter, units: ReducedUnits | None, exact: bool = False
    ) -> float | Fraction:
        """The value of ``key`` as ``parameter``, SI (see :meth:`number`)."""
        return self.number(self.data[key], parameter, units, exact)

    @overload
    def string(self, key: str) -> str | None: ...
    @overload
    def string(self, key: str, default: str) -> str: ...
    @overload
    def string(self, key: str, default: str | None) -> str | None: ...

    def string(self, key: str, default: str | None = None) -> str | None:
        """The value of ``key``, which must be a string (``default`` when absent)."""
        value = self.data.get(key, default)
        if value is not None and not isinstance(value, str):
            raise self.fail(f"{key} = {clip(repr(value))}: expected a string")
        return value

    def boolean(self, key: str, default: bool) -> bool:
        """The value of ``key``, which must be ``true`` or ``false`` (``default`` when absent)."""
        value = self.data.get(key, default)
        if not isinstance(value, bool):
            raise self.fail(f"{key} = {clip(repr(value))}: expected true or false")
        return value

    def identifier(self, key: str, why: str, default: str | None = None) -> str | None:
        """The value of ``key``, a string that is an identifier; ``why`` says
        what for (``"letters, digits, _"``, ``"it names the file"``)."""
        value = self.string(key, default)
        if value is not None and not value.isidentifier():
            raise self.fail(f"{key} = {clip(repr(value))}: expected an identifier ({why})")
        return value
