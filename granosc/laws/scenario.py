"""Scenarios: named, shipped model files.

A scenario is the text of a model file (TOML, the format of
:mod:`granosc.io.modelfile`) with a name and a summary, registered by a plugin
through ``granosc_register_scenarios``.  ``granosc run`` analyses the default
scenario; ``granosc run --scenario NAME`` any other.  A scenario may also be
the default of other commands (``default_for=("booming",)``): which scenario
a command starts from is a fact of the plugin that ships it, never of the
CLI (the registry allows one default per command).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from importlib import resources
from typing import Any

__all__ = ["Scenario"]


@dataclass(frozen=True)
class Scenario:
    """A named model file.

    Parameters
    ----------
    name : str
        Registry name, an identifier (``"fig6"``).
    summary : str
        One line on what it reproduces and under which reading.
    text : str
        The model file's TOML text.
    default : bool
        Whether this is the model ``granosc run`` uses without arguments.
    default_for : tuple of str
        Other commands that use this scenario without arguments
        (``("booming",)`` for ``granosc booming``).
    source : str
        Where the text came from, for error messages.
    claims : callable, optional
        ``claims(result) -> list of granosc.experiment.Claim``: checks the
        claims the scenario's experiment tests (``granosc reproduce``).

    Examples
    --------
    >>> s = Scenario("tiny", "a cubic alone", '[model]\\nextends = "fig6"\\n')
    >>> s.name, s.default, s.default_for
    ('tiny', False, ())
    """

    name: str
    summary: str
    text: str
    default: bool = False
    source: str = ""
    claims: Callable[[Any], list] | None = None
    default_for: tuple[str, ...] = ()

    @classmethod
    def from_resource(
        cls,
        package: str,
        filename: str,
        summary: str,
        *,
        name: str | None = None,
        default: bool = False,
        claims: Callable[[Any], list] | None = None,
        default_for: tuple[str, ...] = (),
    ) -> Scenario:
        """A scenario whose text is the package data file ``filename`` of ``package``.

        Parameters
        ----------
        package : str
            The importable package holding the file (``"my_plugin.scenarios"``).
        filename : str
            The TOML file's name in it.
        summary : str
            One line on what it reproduces.
        name : str, optional
            Registry name; the file's name without its suffix by default.
        default, claims, default_for
            As in :class:`Scenario`.

        Examples
        --------
        >>> s = Scenario.from_resource("granosc_plugins.scenarios", "fig6.toml", "the paper's fig. 6")
        >>> s.name, s.source
        ('fig6', 'granosc_plugins.scenarios/fig6.toml')
        """
        text = resources.files(package).joinpath(filename).read_text(encoding="utf-8")
        return cls(
            name=name or filename.rsplit(".", 1)[0],
            summary=summary,
            text=text,
            default=default,
            source=f"{package}/{filename}",
            claims=claims,
            default_for=default_for,
        )

    def to_dict(self) -> dict[str, object]:
        """The scenario as plain data for JSON (its text left out).

        Examples
        --------
        >>> Scenario("tiny", "a test", "").to_dict()
        {'name': 'tiny', 'summary': 'a test', 'default': False, 'source': '', 'checks_claims': False}
        """
        return {
            "name": self.name,
            "summary": self.summary,
            "default": self.default,
            "source": self.source,
            "checks_claims": self.claims is not None,
        }
