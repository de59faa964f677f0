"""``granosc new-plugin``: write a complete, installable plugin distribution.

:func:`new_plugin` writes, into a new (or empty) folder,

* ``pyproject.toml``: the distribution's metadata, a dependency on granosc
  and the entry point in the group ``granosc`` that makes granosc find it;
* ``<package>/__init__.py``: one contact law with a domain (zero below its
  onset), parameters with units and ranges, and the hook that registers it;
* ``tests/test_<law>.py``: its tests with :mod:`granosc.testing`
  (``check_law`` and ``plugin_fixture``), which pass as written;
* ``README.md``: how to install it (granosc by path or VCS while it is not on
  the package index), test it and use the law.

Names follow from ``NAME``, the distribution's name: the package is ``NAME``
normalised (``granosc-wall`` gives ``granosc_wall``), the law and the entry
point are the package name without a leading ``granosc_`` and a trailing
``_plugin`` (``wall``).  Nothing is ever overwritten.
"""

from __future__ import annotations

import importlib.util
import keyword
import re
from dataclasses import dataclass
from pathlib import Path
from string import Template
from typing import TYPE_CHECKING

from .errors import ParameterError, PluginError
from .plugin.registry import default_registry

if TYPE_CHECKING:
    from .plugin.registry import Registry

__all__ = ["PluginScaffold", "new_plugin", "plugin_names"]

#: A distribution name as packaging accepts it (PEP 508), compared case-insensitively.
_DISTRIBUTION_NAME = re.compile(r"^([A-Z0-9]|[A-Z0-9][A-Z0-9._-]*[A-Z0-9])$", re.IGNORECASE)

#: Packages a plugin must never shadow: granosc itself and its shipped laws.
_RESERVED_PACKAGES = ("granosc", "granosc_plugins")


@dataclass(frozen=True)
class PluginScaffold:
    """What :func:`new_plugin` wrote.

    Parameters
    ----------
    distribution : str
        The distribution's name (``NAME``), as in ``pip install`` and
        ``granosc plugins``.
    package : str
        The importable package holding the hooks (``granosc_wall``).
    law : str
        The registered name of its law (``wall``; the ``law =`` key of model
        files).
    entry_point : str
        The plugin's name: the entry point in the group ``granosc``.
    directory : Path
        The folder written.
    files : tuple of Path
        Every file written, relative to ``directory``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from granosc.scaffold import new_plugin
    >>> out = new_plugin("granosc-doc-wall", pathlib.Path(tempfile.mkdtemp()) / "wall")
    >>> out.package, out.law, [str(f) for f in out.files][:2]
    ('granosc_doc_wall', 'doc_wall', ['pyproject.toml', 'README.md'])
    """

    distribution: str
    package: str
    law: str
    entry_point: str
    directory: Path
    files: tuple[Path, ...]

    def to_dict(self) -> dict[str, object]:
        """Plain data for JSON: every field, paths as strings.

        Returns
        -------
        dict
            ``distribution``, ``package``, ``law``, ``entry_point``,
            ``directory`` and ``files``.

        Examples
        --------
        >>> from pathlib import Path
        >>> PluginScaffold("w", "w", "w", "w", Path("w"), (Path("README.md"),)).to_dict()["files"]
        ['README.md']
        """
        return {
            "distribution": self.distribution,
            "package": self.package,
            "law": self.law,
            "entry_point": self.entry_point,
            "directory": str(self.directory),
            "files": [str(f) for f in self.files],
        }


def plugin_names(name: str) -> tuple[str, str]:
    """The package and the law (and entry-point) name that ``NAME`` gives.

    Parameters
    ----------
    name : str
        A distribution name: letters, digits, ``-``, ``_`` and ``.``,
        starting and ending with a letter or digit.

    Returns
    -------
    tuple of str
        ``(package, law)``: ``name`` lower-cased with every run of ``-_.``
        made one ``_``; the law is that without a leading ``granosc_`` and a
        trailing ``_plugin`` (or the package name, if nothing is left).

    Raises
    ------
    granosc.ParameterError
        When ``name`` is not a distribution name, or its package would not
        be a Python identifier (it starts with a digit, or is a keyword).

    Examples
    --------
    >>> from granosc.scaffold import plugin_names
    >>> plugin_names("granosc-wall-plugin")
    ('granosc_wall_plugin', 'wall')
    >>> plugin_names("Stiff.Contacts")
    ('stiff_contacts', 'stiff_contacts')
    """
    if not _DISTRIBUTION_NAME.match(name):
        raise ParameterError(
            f"plugin name {name!r} is not a distribution name; expected letters, digits, '-', '_' "
            "and '.', starting and ending with a letter or digit (granosc-wall)"
        )
    package = re.sub(r"[-_.]+", "_", name).lower()
    if not package.isidentifier() or keyword.iskeyword(package):
        raise ParameterError(
            f"plugin name {name!r} gives the package {package!r}, which is not a Python identifier; "
            "expected a name starting with a letter (granosc-wall)"
        )
    law = re.sub(r"_plugins?$", "", re.sub(r"^granosc_", "", package))
    return package, (law if law.isidentifier() and not keyword.iskeyword(law) else package)


def _check_free(name: str, package: str, law: str, registry: Registry) -> None:
    """Raise where the new names would clash with what is installed or registered."""
    if package in _RESERVED_PACKAGES:
        raise ParameterError(
            f"plugin name {name!r} gives the package {package!r}, which is granosc's own; choose another name"
        )
    found = importlib.util.find_spec(package)
    if found is not None:
        where = found.origin or ", ".join(found.submodule_search_locations or ()) or "an installed module"
        raise ParameterError(
            f"plugin name {name!r} gives the package {package!r}, which would shadow the "
            f"importable module {package} ({where}); choose another name"
        )
    if law in registry.names("law"):
        info = registry.origin("law", law)
        raise PluginError(
            f"plugin name {name!r} gives the law {law!r}, which plugin {info.name!r} "
            f"({info.distribution} {info.version}) registers already; choose another name"
        )
    taken = {p.name: p for p in registry.plugins()}
    if law in taken:
        other = taken[law]
        raise PluginError(
            f"plugin name {name!r} gives the entry point {law!r}, the name of plugin {other.name!r} "
            f"({other.distribution} {other.version}) already; choose another name"
        )


def _target(directory: str | Path | None, name: str) -> Path:
    """The folder to write: new, or an existing empty folder."""
    target = Path(name if directory is None else directory)
    if target.exists():
        if not target.is_dir():
            raise ParameterError(f"--dir {target}: exists and is not a folder; give a new or empty folder")
        if any(target.iterdir()):
            raise ParameterError(
                f"--dir {target}: exists and is not empty; granosc new-plugin never overwrites "
                "files, give a new or empty folder"
            )
    return target


def new_plugin(name: str, directory: str | Path | None = None, *, registry: Registry | None = None) -> PluginScaffold:
    """Write a complete plugin distribution called ``name``.

    Parameters
    ----------
    name : str
        The distribution's name (``granosc-wall``); the package, the law and
        the entry point follow from it (:func:`plugin_names`).
    directory : str or Path, optional
        The folder to write; default ``./name``.  It must not exist, or be
        empty.
    registry : Registry, optional
        Whose laws and plugins the new names must not clash with (default
        the process-wide one).

    Returns
    -------
    PluginScaffold
        The names chosen and the files written.

    Raises
    ------
    granosc.ParameterError
        When ``name`` is not a distribution name, its package is not an
        identifier or would shadow an importable module, or ``directory``
        exists and is not an empty folder.
    granosc.PluginError
        When its law or entry-point name is registered already.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from granosc.scaffold import new_plugin
    >>> out = new_plugin("granosc-doc-contact", pathlib.Path(tempfile.mkdtemp()) / "contact")
    >>> sorted(str(f) for f in out.files)
    ['README.md', 'granosc_doc_contact/__init__.py', 'pyproject.toml', 'tests/test_doc_contact.py']
    >>> 'doc_contact = "granosc_doc_contact"' in (out.directory / "pyproject.toml").read_text()
    True
    """
    package, law = plugin_names(name)
    target = _target(directory, name)
    _check_free(name, package, law, default_registry(registry))
    from . import __version__

    major_minor = ".".join(__version__.split(".")[:2])
    fields = {
        "dist": name,
        "package": package,
        "law": law,
        "entry": law,
        "granosc_version": __version__,
        "granosc_requirement": f"granosc>={major_minor}",
    }
    files = {
        Path("pyproject.toml"): _PYPROJECT,
        Path("README.md"): _README,
        Path(package) / "__init__.py": _MODULE,
        Path("tests") / f"test_{law}.py": _TEST,
    }
    target.mkdir(parents=True, exist_ok=True)
    for rel, template in files.items():
        path = target / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("x", encoding="utf-8") as f:  # "x": never overwrite
            f.write(Template(template).substitute(fields))
    return PluginScaffold(
        distribution=name, package=package, law=law, entry_point=law, directory=target, files=tuple(files)
    )


_PYPROJECT = """\
# A granosc plugin distribution, written by `granosc new-plugin $dist`.

[build-system]
requires = ["setuptools>=68"]
build-backend = "setuptools.build_meta"

[project]
name = "$dist"
version = "0.1.0"
description = "granosc plugin: the $law contact law, zero below its onset"
readme = "README.md"
requires-python = ">=3.11"
# granosc is not on the package index: install it first (pip then finds this
# requirement satisfied), or, for a distribution you will not upload, name it
# directly (the index refuses uploads with such direct references):
#   "granosc @ file:///absolute/path/to/granosc"
#   "granosc @ git+https://HOST/OWNER/granosc.git@v$granosc_version"
dependencies = ["$granosc_requirement"]

[project.optional-dependencies]
test = ["pytest>=7.4"]

# granosc finds plugins through this entry-point group.  The name on the left
# ("$entry") is the plugin's name in `granosc plugins` and in
# GRANOSC_DISABLE_PLUGINS; the value is the module holding the hooks.
[project.entry-points.granosc]
$entry = "$package"

[tool.setuptools]
# Listed explicitly so that tests/ never lands in site-packages.
packages = ["$package"]

[tool.pytest.ini_options]
testpaths = ["tests"]
"""

_MODULE = '''\
"""The granosc plugin $dist: the law ``$law``, contacts that stiffen past an onset.

Past the onset ``nu_star`` the grains touch, and the contacts add a pressure
that grows with the square of the compression,

    p = A ((nu - nu_star) / (1 - nu_star))^2     (Pa, for nu >= nu_star),

and nothing below ``nu_star``.  ``A`` (Pa) is the pressure scale: the
contacts' pressure at ``nu = 1``.  The square makes the pressure and its
slope continuous at the onset (a linear law would have a kink there).

Change the formula, the parameters and the names to your law's, and keep the
tests in ``tests/`` passing.  granosc finds this module through the entry
point ``$entry`` in the group ``granosc`` (see ``pyproject.toml``); nothing
here runs until granosc asks.
"""

from __future__ import annotations

import granosc
from granosc.symbols import nu

__all__ = ["LAW", "PRESSURE_SCALE", "ONSET", "${law}_pressure", "granosc_register_laws"]

__version__ = "0.1.0"

PRESSURE_SCALE = granosc.Parameter(
    "A", "Pa", "pressure scale of the contacts: their pressure at nu = 1", lower=0.0,
)
# The onset of the shipped chain laws: the same name, declared shared as they
# declare it, so that symbolic models mixing them share one onset symbol.  A
# parameter not shared (A here) gets a symbol of its law's own in a model.
ONSET = granosc.Parameter(
    "nu_star", "1", "volume fraction at which the contacts start", lower=0.0, upper=1.0, shared=True,
)


def ${law}_pressure(A, nu_star):
    """``A ((nu - nu_star)/(1 - nu_star))^2`` in Pa, inside the domain ``nu >= nu_star``.

    Parameters
    ----------
    A : sympy number or symbol
        Pressure scale, Pa.
    nu_star : sympy number or symbol
        Onset volume fraction (dimensionless).
    """
    return A * ((nu - nu_star) / (1 - nu_star)) ** 2


def _onset_domain(A, nu_star):
    # "zero" outside (the Domain default): below the onset the grains do not
    # touch, so the law adds nothing rather than being undefined there.
    return granosc.Domain(lower=nu_star)


LAW = granosc.LawSpec(
    name="$law",
    summary="contacts past nu_star with pressure A ((nu - nu_star)/(1 - nu_star))^2",
    parameters=(PRESSURE_SCALE, ONSET),
    pressure=${law}_pressure,
    domain=_onset_domain,
    role="contact",
    reference="written by granosc new-plugin; replace with your law's source",
)


@granosc.hookimpl
def granosc_register_laws(register):
    """Register the law ``$law`` (granosc calls this once, on first use)."""
    register(LAW)
'''

_TEST = '''\
"""Tests of the law ``$law``: they pass as ``granosc new-plugin`` wrote them.

``check_law`` is granosc's conformance check (compiled and symbolic pressure
agree, dp/dnu matches finite differences, zero outside the domain, out-of-range
values rejected).  ``plugin_fixture`` registers this plugin for every test,
strictly (a broken plugin fails the test), in a fresh registry without the
installed copy, so the tests mean the same installed or not.

Run with ``python -m pytest`` from this distribution's folder once
``$package`` is importable (installed, or on ``PYTHONPATH``).
"""

from __future__ import annotations

import pytest
import sympy as sp

import granosc
import $package
from granosc.symbols import nu
from granosc.testing import check_law, plugin_fixture

A = 3.3e5  # Pa
NU_STAR = 0.61

# Every test runs with this plugin registered (the value is its PluginInfo).
plugin = plugin_fixture($package)


@pytest.mark.parametrize("nu_star", [0.55, NU_STAR, 0.7])
def test_conformance(nu_star):
    check_law($package.LAW, A=A, nu_star=nu_star)


def test_registered_by_this_plugin(plugin):
    assert plugin.provides["law"] == ["$law"]
    assert granosc.get_registry().law_spec("$law") is $package.LAW


def test_zero_below_the_onset_and_A_at_nu_1():
    law = granosc.law("$law", A=A, nu_star=NU_STAR)
    assert float(law.domain.lower) == pytest.approx(NU_STAR) and law.domain.outside == "zero"
    assert float(law.pressure.subs(nu, 1)) == pytest.approx(A, rel=1e-12)
    assert float(law.pressure.subs(nu, NU_STAR)) == 0.0
    assert float(sp.diff(law.pressure, nu).subs(nu, NU_STAR)) == 0.0  # no kink at the onset


@pytest.mark.parametrize("bad", [{"A": 0.0}, {"A": -1.0}, {"nu_star": 0.0}, {"nu_star": 1.0}])
def test_out_of_range_values_are_rejected(bad):
    (name,) = bad
    with pytest.raises(granosc.ParameterError, match=rf"$law: {name} = .* out of range"):
        granosc.law("$law", **{"A": A, "nu_star": NU_STAR, **bad})


def test_stiffer_contacts_give_a_faster_centre_closer_to_the_onset():
    # The paper's fig. 6 cubic (equilibria 0.566, 0.600, 0.667) about its
    # unstable root: the contacts add a centre just above nu_star.
    cubic = granosc.law("cubic", nu_a=0.566, nu_b=0.600, nu_c=0.667, C1=1.16326e7)
    layer = granosc.Layer(d=0.4e-3, rho_s=2500, g=9.81, phi="17.5 deg", H0=0.016, nu0=0.600)
    centres = []
    for a in (1e5, 1e6):
        found = granosc.Model(cubic + granosc.law("$law", A=a, nu_star=NU_STAR), layer).equilibria()
        (centre,) = [e for e in found.equilibria if e.branch == "cubic+$law"]
        assert centre.kind == "centre" and NU_STAR < centre.nu < 0.667
        centres.append(centre)
    soft, stiff = centres
    assert stiff.nu < soft.nu and stiff.frequency_hz > soft.frequency_hz
'''

_README = """\
# $dist

A granosc plugin: the law `$law`, contacts that stiffen past an onset,

    p = A ((nu - nu_star) / (1 - nu_star))^2     (Pa, for nu >= nu_star; 0 below),

with `A` (Pa, `0 < A`) the contacts' pressure at `nu = 1` and `nu_star`
(`0 < nu_star < 1`) the onset. Written by `granosc new-plugin $dist`; change
the law in `$package/__init__.py` to yours and keep `tests/` passing.

## Layout

    pyproject.toml              metadata, the dependency on granosc, the entry point
    $package/__init__.py        the law and the hook that registers it
    tests/test_$law.py          its tests, with granosc.testing

The line that makes granosc find the plugin is the entry point in the group
`granosc`; its name (`$entry`) is the plugin's name in `granosc plugins` and in
`GRANOSC_DISABLE_PLUGINS`:

```toml
[project.entry-points.granosc]
$entry = "$package"
```

## Install

granosc is not on the package index. Install it first, from a checkout or from
its repository, then this folder; pip finds the requirement `$granosc_requirement`
satisfied:

```console
$$ pip install /path/to/granosc             # from a checkout, or
$$ pip install "granosc @ git+https://HOST/OWNER/granosc.git@v$granosc_version"   # from its repository
$$ pip install -e ".[test]"                 # then this plugin and pytest
$$ granosc laws | grep -A1 "$law"
```

In CI, the same; or, for a distribution you will not upload to an index, name
granosc directly in `pyproject.toml` (`dependencies = ["granosc @
git+https://HOST/OWNER/granosc.git@v$granosc_version"]`, or `"granosc @
file:///absolute/path/to/granosc"`), and one `pip install -e ".[test]"` does
both. granosc's plugin guide (`docs/plugin-guide.md`, sections 7 and 11) has
the rest: the test helpers, and a CI workflow.

## Test

```console
$$ python -m pytest -q
```

## Use

In a model file:

```toml
[[laws]]
law = "$law"
A = "330 kPa"
nu_star = 0.61
```

From Python: `granosc.law("$law", A=3.3e5, nu_star=0.61)`.
"""
