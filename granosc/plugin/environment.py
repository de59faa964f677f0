"""What the process's environment says about plugins: the switches
``GRANOSC_STRICT_PLUGINS`` and ``GRANOSC_DISABLE_PLUGINS`` (the defaults of
:class:`~granosc.plugin.registry.Registry`'s ``strict`` and ``disabled``) and
granosc's installed version.

Kept apart from the registry so that the modules which key a cache on
granosc's version (:mod:`.validation`, the array engine, the sweep stores)
and the listing's key read them without the registry's loading code; all are
re-exported by :mod:`granosc.plugin.registry`.
"""

from __future__ import annotations

import os
from importlib import metadata

from ..cache import env_switch
from ..errors import PluginError

__all__ = ["disabled_from_env", "granosc_version", "strict_from_env"]


def strict_from_env() -> bool:
    """Whether ``GRANOSC_STRICT_PLUGINS`` asks for strict loading (a broken
    plugin is an error): the default of :class:`Registry`'s ``strict``.

    Returns
    -------
    bool

    Raises
    ------
    granosc.PluginError
        When the variable is neither on nor off.

    Examples
    --------
    >>> import os
    >>> from unittest import mock
    >>> from granosc.plugin.registry import strict_from_env
    >>> with mock.patch.dict(os.environ, GRANOSC_STRICT_PLUGINS="1"):
    ...     strict_from_env()
    True
    >>> with mock.patch.dict(os.environ, GRANOSC_STRICT_PLUGINS="no"):
    ...     strict_from_env()
    False
    """
    return env_switch("GRANOSC_STRICT_PLUGINS", PluginError)


def disabled_from_env() -> set[str]:
    """The plugin and distribution names ``GRANOSC_DISABLE_PLUGINS`` blocks
    (comma-separated): the default of :class:`Registry`'s ``disabled``.

    Returns
    -------
    set of str

    Examples
    --------
    >>> import os
    >>> from unittest import mock
    >>> from granosc.plugin.registry import disabled_from_env
    >>> with mock.patch.dict(os.environ, GRANOSC_DISABLE_PLUGINS="contact, granosc-example-plugin,"):
    ...     sorted(disabled_from_env())
    ['contact', 'granosc-example-plugin']
    """
    return {x.strip() for x in os.environ.get("GRANOSC_DISABLE_PLUGINS", "").split(",") if x.strip()}


def granosc_version() -> str:
    """The installed granosc distribution's version, as the shipped plugins' origin shows it.

    Returns
    -------
    str
        ``"unknown"`` when granosc runs without its distribution's metadata.

    Examples
    --------
    >>> import granosc
    >>> from granosc.plugin.registry import granosc_version
    >>> granosc_version() == granosc.__version__
    True
    """
    try:
        return metadata.version("granosc")
    except metadata.PackageNotFoundError:
        return "unknown"
