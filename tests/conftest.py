"""Shared fixtures: the paper's fig. 6 layer and cubic, and a CLI runner."""

from __future__ import annotations

import math

import pytest

import granosc
from granosc import cli

# Paper fig. 6: depth 40 d, d = 0.4 mm, phi = 17.5 deg, equilibria 0.566, 0.600, 0.667.
D = 0.4e-3
G = 9.81
RHO = 2500.0
H0 = 40 * D
PHI = math.radians(17.5)
ROOTS = (0.566, 0.600, 0.667)
C1 = 1.16326e7


#: Fixtures of these scopes are made once per module (or class): under ``pytest -n`` the tests of a
#: module that use one run on one worker, so that it is made once, not once on every worker that got
#: one of them (the documentation site, the samples' processes, an installed distribution: tens of
#: seconds each).  A session fixture is made once per worker whatever the split.
_SHARED_SCOPES = ("module", "class", "package")


def pytest_collection_modifyitems(config, items):
    """Under ``pytest -n`` (pyproject.toml's ``--dist loadgroup``): every test that uses a
    module-scoped fixture in its module's xdist group.  Without -n the mark is inert."""
    for item in items:
        info = getattr(item, "_fixtureinfo", None)  # doctest items have none
        if info is None:
            continue
        shared = any(defs and defs[-1].scope in _SHARED_SCOPES for defs in info.name2fixturedefs.values())
        if shared:
            item.add_marker(pytest.mark.xdist_group(item.nodeid.split("::")[0]))


@pytest.fixture(scope="session", autouse=True)
def granosc_cache_dir(tmp_path_factory):
    """granosc's on-disk cache (granosc.cache) in a temporary directory for the
    whole session, in process and in every subprocess the tests start, so that
    the suite never reads or writes the user's ~/.cache/granosc."""
    path = tmp_path_factory.mktemp("granosc-cache")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("GRANOSC_CACHE_DIR", str(path))
        mp.delenv("GRANOSC_NO_CACHE", raising=False)
        yield path


@pytest.fixture
def registry():
    """The process's registry as it is for this test: a test that resets it (``reset_registry``,
    ``granosc.testing.registered``) leaves a new one, which a registry kept for the session
    would not be (``test_io_roles`` then failed, after some plugin tests, on the old one)."""
    return granosc.get_registry()


@pytest.fixture
def layer():
    return granosc.Layer(d=D, rho_s=RHO, g=G, phi=PHI, H0=H0, nu0=ROOTS[1])


@pytest.fixture
def fig6_cubic():
    a, b, c = ROOTS
    return granosc.law("cubic", nu_a=a, nu_b=b, nu_c=c, C1=C1)


def cli_status(argv) -> int:
    """``cli.main``'s status, or the parser's (argparse ends a bad command line by SystemExit)."""
    try:
        return cli.main(list(argv))
    except SystemExit as stop:
        return stop.code


@pytest.fixture
def run_cli(capsys):
    """Run the CLI in process; returns (status, stdout, stderr)."""

    def run(*argv):
        status = cli.main(list(argv))  # argparse's SystemExit propagates (tests of --help expect it)
        out = capsys.readouterr()
        return status, out.out, out.err

    return run


@pytest.fixture
def write_model(tmp_path):
    """Write a model file from TOML text; returns its path as a string."""

    def write(text, name="model.toml"):
        path = tmp_path / name
        path.write_text(text, encoding="utf-8")
        return str(path)

    return write


FIG6_TOML = """
[grains]
d = "0.4 mm"
rho_s = "2500 kg/m^3"
g = 9.81

[flow]
phi = "17.5 deg"
H0 = "40 d"
nu0 = 0.600

[[laws]]
law = "cubic"
nu_a = 0.566
nu_b = 0.600
nu_c = 0.667
C1 = 1.16326e7

[[laws]]
law = "linear_contact"
K = "2e5 mg/d"
nu_star = 0.6009335
"""
