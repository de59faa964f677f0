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
"""Characters of a user's value a message echoes at most (see :func:`clip`).

Examples
--------
>>> len(clip("x" * 1000)) <= ECHO_LIMIT + len(" (1000 characters)")
True
"""


def clip(text: object, limit: int = ECHO_LIMIT) -> str:
    """``str(text)`` cut to ``limit`` characters (:data:`ECHO_LIMIT`), with
    ``...`` and the full length when cut, for echoing a user's value in a
    message: ``clip(repr(value))``.

    Parameters
    ----------
    text : object
        What to echo (its ``str``).
    limit : int
        Characters kept at most, ``...`` included.

    Examples
    --------
    >>> clip("abc")
    'abc'
    >>> clip("abcdefghij", 8)
    'abcde... (10 characters)'
    """
    text = str(text)
    if len(text) <= limit:
        return text
    return f"{text[: limit - 3]}... ({len(text)} characters)"


class GranoscError(Exception):
    """Base class of every error caused by input to granosc.

    Catch it to report any bad input (the CLI prints it and exits with status 2).

    Parameters
    ----------
    message : str
        One line naming the thing, the value and what was expected.

    Examples
    --------
    >>> import granosc
    >>> try:
    ...     granosc.law("cubik")
    ... except granosc.GranoscError as error:
    ...     print(error)
    unknown law 'cubik' (did you mean 'cubic'?); known: ...
    """


class ParameterError(GranoscError, ValueError):
    """A parameter value is missing, of the wrong kind or outside its range.

    Also a ``ValueError``.

    Parameters
    ----------
    message : str
        Names the parameter, the value (with its unit) and the allowed range.

    Examples
    --------
    >>> import granosc
    >>> granosc.law("linear_contact", K=-1.0, nu_star=0.6)
    Traceback (most recent call last):
    ...
    granosc.errors.ParameterError: linear_contact: K = -1 (N/m) is out of range; expected 0 < K
    """


class UnknownNameError(GranoscError, KeyError):
    """A law, relation, scenario, construction or key name is not known.

    Also a ``KeyError``; its text is the message, unquoted.  Build one with
    :func:`unknown_name`.

    Parameters
    ----------
    message : str
        Names the kind and the name, a close known name, and the known ones.

    Examples
    --------
    >>> import granosc
    >>> granosc.relation("jenkins")
    Traceback (most recent call last):
    ...
    granosc.errors.UnknownNameError: unknown relation 'jenkins'...
    """

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class ConfigError(GranoscError, ValueError):
    """A model file cannot be read or does not describe a valid model.

    Also a ``ValueError``.

    Parameters
    ----------
    message : str
        Names the file, the table, the key, the value and what was expected.

    Examples
    --------
    >>> from granosc.io.modelfile import loads
    >>> loads('[model]\\nextends = "fig6"\\n[grains]\\nd = -1\\n', source="bad.toml")
    Traceback (most recent call last):
    ...
    granosc.errors.ConfigError: bad.toml: [grains]: d = -1 (m) is out of range; expected 0 < d
    """


class PluginError(GranoscError):
    """A plugin failed to load or registered something malformed.

    Raised by ``register`` in a hook, and by the registry under
    ``GRANOSC_STRICT_PLUGINS=1`` (otherwise the plugin is skipped with a
    warning).

    Parameters
    ----------
    message : str
        Names the plugin, its distribution and what is wrong.

    Examples
    --------
    >>> raise PluginError("plugin 'mine' (my-dist): law 'x' has no pressure")
    Traceback (most recent call last):
    ...
    granosc.errors.PluginError: plugin 'mine' (my-dist): law 'x' has no pressure
    """


class AnalysisError(GranoscError, ValueError):
    """An analysis was asked for something it cannot decide or compute.

    Also a ``ValueError`` (an orbit through a state outside the laws'
    domains, a quantity a sweep cannot vary, ...).

    Parameters
    ----------
    message : str
        Names the analysis, the value and why it cannot be done.

    Examples
    --------
    >>> issubclass(AnalysisError, GranoscError), issubclass(AnalysisError, ValueError)
    (True, True)
    """


def unknown_name(kind: str, name: object, known: Iterable[str]) -> UnknownNameError:
    """Build the error for an unknown ``kind`` called ``name``.

    The message lists the known names and, where one is close, suggests it.

    Parameters
    ----------
    kind : str
        What was looked up (``"law"``, ``"parameter of law 'cubic'"``).
    name : object
        The name given (echoed clipped, :func:`clip`).
    known : iterable of str
        The names that exist.

    Returns
    -------
    UnknownNameError
        To raise.

    Examples
    --------
    >>> print(unknown_name("law", "cubik", ["cubic", "hertz"]))
    unknown law 'cubik' (did you mean 'cubic'?); known: cubic, hertz
    """
    known = sorted(known)
    message = f"unknown {kind} {clip(repr(name))}"
    close = difflib.get_close_matches(str(name)[: ECHO_LIMIT * 4], known, n=1)
    if close:
        message += f" (did you mean {close[0]!r}?)"
    message += "; known: " + (", ".join(known) if known else "none")
    return UnknownNameError(message)


def expect_real(name: str, value: object) -> float:
    """``value`` as a float, or a :class:`ParameterError` naming ``name``: for
    the numeric arguments of the Python API (a string, a boolean, a list or
    ``None`` is not a number; an int past the float range is refused).

    Parameters
    ----------
    name : str
        The argument named in the message (``"rtol"``).
    value : object
        What was passed.

    Raises
    ------
    ParameterError
        Not a real number, or not representable as a float.

    Examples
    --------
    >>> expect_real("rtol", 1e-9)
    1e-09
    >>> expect_real("rtol", "1e-9")
    Traceback (most recent call last):
    ...
    granosc.errors.ParameterError: rtol = '1e-9': expected a number, got str
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(f"{name} = {clip(repr(value))}: expected a number, got {type(value).__name__}")
    try:
        return float(value)
    except (OverflowError, TypeError, ValueError):
        raise ParameterError(f"{name} = {clip(repr(value))}: not representable as a float") from None


def expect_count(name: str, value: object, lower: int = 0) -> int:
    """``value`` as a whole number ``>= lower``, or a :class:`ParameterError` naming ``name``.

    Parameters
    ----------
    name : str
        The argument named in the message (``"samples"``).
    value : object
        What was passed.
    lower : int
        The smallest count allowed.

    Raises
    ------
    ParameterError
        Not a whole number (a bool or float is not), or below ``lower``.

    Examples
    --------
    >>> expect_count("samples", 5, lower=1)
    5
    >>> expect_count("samples", 0, lower=1)
    Traceback (most recent call last):
    ...
    granosc.errors.ParameterError: samples = 0: expected a whole number >= 1
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ParameterError(f"{name} = {clip(repr(value))}: expected a whole number, got {type(value).__name__}")
    if value < lower:
        raise ParameterError(f"{name} = {value}: expected a whole number >= {lower}")
    return int(value)
