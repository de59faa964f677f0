"""Errors granosc raises for bad input.

Every error a user can cause by what they pass in (a law name, a parameter
value, a model file, a plugin) is a :class:`GranoscError`.  Its message is one
line that names the thing, the value and what was expected; the CLI prints it
and exits with status 2.  Anything else escaping granosc is a bug.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable

__all__ = [
    "GranoscError",
    "ParameterError",
    "UnknownNameError",
    "ConfigError",
    "PluginError",
    "AnalysisError",
    "unknown_name",
]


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
    message = f"unknown {kind} {name!r}"
    close = difflib.get_close_matches(str(name), known, n=1)
    if close:
        message += f" (did you mean {close[0]!r}?)"
    message += "; known: " + (", ".join(known) if known else "none")
    return UnknownNameError(message)
