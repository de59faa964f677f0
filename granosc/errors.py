"""Errors granosc raises for bad input.

Every error a user can cause by what they pass in (a law name, a parameter
value, a model file, a plugin) is a :class:`GranoscError`.  Its message is one
line that names the thing, the value and what was expected; the CLI prints it
and exits with status 2.  Anything else escaping granosc is a bug.
"""

from __future__ import annotations

import difflib
import numbers
from collections.abc import Iterable

__all__ = [
    "GranoscError",
    "ParameterError",
    "UnknownNameError",
    "ConfigError",
    "PluginError",
    "AnalysisError",
    "unknown_name",
    "clip",
    "ECHO_LIMIT",
    "expect_real",
    "expect_count",
]

#: Characters of a user's value echoed back in a message at most (a 1 MB
#: value in a file is named, not printed).
ECHO_LIMIT = 60


def clip(text: object, limit: int = ECHO_LIMIT) -> str:
    """``str(text)`` cut to ``limit`` characters (:data:`ECHO_LIMIT`), with
    ``...`` and the full length when cut, for echoing a user's value in a
    message: ``clip(repr(value))``."""
    text = str(text)
    if len(text) <= limit:
        return text
    return f"{text[:limit - 3]}... ({len(text)} characters)"


class GranoscError(Exception):
    """Base class of every error caused by input to granosc."""


class ParameterError(GranoscError, ValueError):
    """A parameter value is missing, of the wrong kind or outside its range."""


class UnknownNameError(GranoscError, KeyError):
    """A law, relation, scenario, construction or key name is not known."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class ConfigError(GranoscError, ValueError):
    """A model file cannot be read or does not describe a valid model."""


class PluginError(GranoscError):
    """A plugin failed to load or registered something malformed."""


class AnalysisError(GranoscError, ValueError):
    """An analysis was asked for something it cannot decide or compute."""


def unknown_name(kind: str, name: object, known: Iterable[str]) -> UnknownNameError:
    """Build the error for an unknown ``kind`` called ``name``.

    The message lists the known names and, where one is close, suggests it.
    """
    known = sorted(known)
    message = f"unknown {kind} {clip(repr(name))}"
    close = difflib.get_close_matches(str(name)[:ECHO_LIMIT * 4], known, n=1)
    if close:
        message += f" (did you mean {close[0]!r}?)"
    message += "; known: " + (", ".join(known) if known else "none")
    return UnknownNameError(message)


def expect_real(name: str, value: object) -> float:
    """``value`` as a float, or a :class:`ParameterError` naming ``name``: for
    the numeric arguments of the Python API (a string, a boolean, a list or
    ``None`` is not a number; an int past the float range is refused)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(f"{name} = {clip(repr(value))}: expected a number, got {type(value).__name__}")
    try:
        return float(value)
    except (OverflowError, TypeError, ValueError):
        raise ParameterError(f"{name} = {clip(repr(value))}: not representable as a float") from None


def expect_count(name: str, value: object, lower: int = 0) -> int:
    """``value`` as a whole number ``>= lower``, or a :class:`ParameterError` naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ParameterError(f"{name} = {clip(repr(value))}: expected a whole number, got {type(value).__name__}")
    if value < lower:
        raise ParameterError(f"{name} = {value}: expected a whole number >= {lower}")
    return int(value)
