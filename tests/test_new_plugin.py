"""``granosc new-plugin`` writes a distribution that installs, is listed and
passes its own tests; bad names and folders are one clear error; and the
``granosc.testing`` helpers its tests use (``plugin_fixture``,
``isolated_registry``) keep a test the same whether the plugin is installed
or not."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import textwrap
import types
from pathlib import Path

import pytest

import granosc
from granosc.plugin.registry import PluginStatus, reset_registry
from granosc.scaffold import new_plugin, plugin_names
from granosc.symbols import nu
from granosc.testing import installed_copies, isolated_registry, registered

NAME = "granosc-scaffold-wall"
PACKAGE, LAW = "granosc_scaffold_wall", "scaffold_wall"
#: What the generated tests collect: three conformance values, one
#: registration, one shape, four rejected values, one model.
GENERATED_TESTS = 10


def _env(*paths: Path, **extra: str) -> dict[str, str]:
    """The environment of a subprocess: no GRANOSC_* switches (the tests' cache directory kept), ``paths`` first
    on PYTHONPATH."""
    out = {k: v for k, v in os.environ.items() if not k.startswith("GRANOSC_") or k == "GRANOSC_CACHE_DIR"}
    out["PYTHONPATH"] = os.pathsep.join([*map(str, paths), out.get("PYTHONPATH", "")])
    out.update(extra)
    return out


def _pytest(tests: Path, cwd: Path, env: dict[str, str]) -> subprocess.CompletedProcess:
    # cwd is not the distribution's folder, so its package is imported from
    # where the environment puts it (the installed copy), not from the source
    return subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", str(tests)],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
    )


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    """The distribution written by the real command, in a fresh folder."""
    src = tmp_path_factory.mktemp("new-plugin") / NAME
    out = subprocess.run(
        [sys.executable, "-m", "granosc", "new-plugin", NAME, "--dir", str(src)],
        env=_env(),
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stderr
    return src, out.stdout


@pytest.fixture(scope="module")
def installed(generated, tmp_path_factory):
    """The generated distribution installed into a target folder: no index,
    no build isolation (setuptools comes from the test extra), no deps."""
    src, _ = generated
    build = tmp_path_factory.mktemp("new-plugin-build") / "pkg"
    shutil.copytree(src, build)  # so no build/ or egg-info lands beside the sources
    target = tmp_path_factory.mktemp("new-plugin-site")
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "install",
            "--quiet",
            "--no-index",
            "--no-deps",
            "--no-build-isolation",
            "--target",
            str(target),
            str(build),
        ],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stdout + out.stderr
    return target


def test_writes_the_distribution_and_says_what_next(generated):
    src, stdout = generated
    files = sorted(str(p.relative_to(src)) for p in src.rglob("*") if p.is_file())
    assert files == ["README.md", "granosc_scaffold_wall/__init__.py", "pyproject.toml", "tests/test_scaffold_wall.py"]
    assert f"distribution {NAME}, package {PACKAGE}, law {LAW}" in stdout
    assert f"cd {src} && pip install" in stdout
    pyproject = (src / "pyproject.toml").read_text()
    assert f'name = "{NAME}"' in pyproject
    assert f'[project.entry-points.granosc]\n{LAW} = "{PACKAGE}"' in pyproject
    assert 'dependencies = ["granosc>=0.1"]' in pyproject
    readme = (src / "README.md").read_text()
    assert "granosc @ git+https://" in readme and "file:///" in readme  # granosc by VCS or path


def test_installed_distribution_passes_its_own_tests(installed, generated, tmp_path):
    src, _ = generated
    out = _pytest(src / "tests", tmp_path, _env(installed))
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-2000:]
    assert f"{GENERATED_TESTS} passed" in out.stdout


def test_installed_distribution_is_listed_with_its_name(installed, tmp_path):
    out = subprocess.run(
        [sys.executable, "-m", "granosc", "laws", "--json"],
        env=_env(installed),
        cwd=tmp_path,
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stderr
    laws = {law["name"]: law for law in json.loads(out.stdout)["laws"]}
    assert laws[LAW]["distribution"] == NAME and laws[LAW]["plugin"] == LAW and laws[LAW]["version"] == "0.1.0"
    assert set(laws[LAW]["parameters"]) == {"A", "nu_star"}
    text = subprocess.run(
        [sys.executable, "-m", "granosc", "laws"], env=_env(installed), cwd=tmp_path, capture_output=True, text=True
    ).stdout
    assert f"from plugin {LAW} ({NAME} 0.1.0)" in text


def test_generated_tests_can_fail(generated, tmp_path):
    # A law with a kink at its onset (linear, not quadratic) must fail them;
    # run from the sources, uninstalled, as an author does before installing.
    src, _ = generated
    broken = tmp_path / "broken"
    shutil.copytree(src, broken)
    module = broken / PACKAGE / "__init__.py"
    text = module.read_text()
    assert "/ (1 - nu_star)) ** 2\n" in text
    module.write_text(text.replace("/ (1 - nu_star)) ** 2\n", "/ (1 - nu_star))\n"))
    out = _pytest(broken / "tests", tmp_path, _env(broken))
    assert out.returncode == 1, out.stdout[-3000:]
    failed = [line for line in out.stdout.splitlines() if line.startswith("FAILED")]
    assert len(failed) == 1 and "test_zero_below_the_onset_and_A_at_nu_1" in failed[0], out.stdout[-3000:]


def test_generated_law_in_process_is_the_quadratic_contact(tmp_path, monkeypatch):
    out = new_plugin("granosc-inproc-wall", tmp_path / "d")
    monkeypatch.syspath_prepend(str(out.directory))
    module = __import__(out.package)
    spec = module.LAW
    law = spec.make(A=2.0e5, nu_star=0.6)
    assert spec.role == "contact" and law.domain.outside == "zero"
    assert float(law.pressure.subs(nu, 0.8)) == pytest.approx(2.0e5 * (0.2 / 0.4) ** 2, rel=1e-12)
    assert {p.name: p.unit for p in spec.parameters} == {"A": "Pa", "nu_star": "1"}
    sys.modules.pop(out.package, None)


@pytest.mark.parametrize(
    "name, package, law",
    [
        ("granosc-wall", "granosc_wall", "wall"),
        ("granosc-wall-plugin", "granosc_wall_plugin", "wall"),
        ("Stiff.Contacts", "stiff_contacts", "stiff_contacts"),
        ("granosc-plugin", "granosc_plugin", "plugin"),
        ("granosc-3d", "granosc_3d", "granosc_3d"),  # what is left is no identifier
        ("granosc-class", "granosc_class", "granosc_class"),  # or a keyword
        ("w", "w", "w"),
    ],
)
def test_names_follow_from_the_distribution_name(name, package, law):
    assert plugin_names(name) == (package, law)


@pytest.mark.parametrize(
    "name, message",
    [
        ("-wall", "is not a distribution name"),
        ("wall-", "is not a distribution name"),
        ("my wall", "is not a distribution name"),
        ("", "is not a distribution name"),
        ("3d-wall", "is not a Python identifier"),
        ("class", "is not a Python identifier"),
        ("granosc", "granosc's own"),
        ("Granosc.Plugins", "granosc's own"),
        ("numpy", "would shadow the importable module numpy"),
        ("cubic", "gives the law 'cubic', which plugin 'cubic' (granosc"),
        ("granosc-linear-contact-plugin", "gives the law 'linear_contact', which plugin 'contact' (granosc"),
        ("granosc-hertz", "gives the entry point 'hertz', the name of plugin 'hertz' (granosc"),
    ],
)
def test_bad_name_is_one_clear_error_and_writes_nothing(name, message, run_cli, tmp_path):
    target = tmp_path / "out"
    status, out, err = run_cli("new-plugin", "--dir", str(target), "--", name)  # "--": "-wall" is no option
    assert status == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("granosc: error: ") and message in lines[0], err
    assert not target.exists()


def test_non_empty_folder_is_refused_and_left_alone(run_cli, tmp_path):
    (tmp_path / "pyproject.toml").write_text("mine\n")
    status, _, err = run_cli("new-plugin", "granosc-wall", "--dir", str(tmp_path))
    assert status == 2 and err.count("\n") == 1
    assert f"--dir {tmp_path}: exists and is not empty" in err and "never overwrites" in err
    assert [p.name for p in tmp_path.iterdir()] == ["pyproject.toml"]
    assert (tmp_path / "pyproject.toml").read_text() == "mine\n"


def test_a_file_as_the_folder_is_refused(run_cli, tmp_path):
    path = tmp_path / "a-file"
    path.write_text("x")
    status, _, err = run_cli("new-plugin", "granosc-wall", "--dir", str(path))
    assert status == 2 and "exists and is not a folder" in err and path.read_text() == "x"


def test_empty_folder_and_default_folder_are_used(run_cli, tmp_path, monkeypatch):
    empty = tmp_path / "empty"
    empty.mkdir()
    status, out, _ = run_cli("new-plugin", "granosc-wall", "--dir", str(empty))
    assert status == 0 and (empty / "granosc_wall" / "__init__.py").exists()
    monkeypatch.chdir(tmp_path)
    status, out, _ = run_cli("new-plugin", "granosc-other-wall")
    assert status == 0 and (tmp_path / "granosc-other-wall" / "tests" / "test_other_wall.py").exists()
    assert "wrote granosc-other-wall:" in out


def test_help(run_cli):
    with pytest.raises(SystemExit) as exit_:
        run_cli("new-plugin", "--help")
    assert exit_.value.code == 0


# -- the helpers the generated tests use ----------------------------------------------------


def _wall_module(module_name: str, law_name: str) -> types.ModuleType:
    mod = types.ModuleType(module_name)
    mod.LAW = granosc.LawSpec(
        name=law_name,
        summary="a quadratic wall past nu_w",
        parameters=(
            granosc.Parameter("k_w", "Pa", "wall stiffness", default=1e5, lower=0.0),
            granosc.Parameter("nu_w", "1", "onset", default=0.62, lower=0.0, upper=1.0),
        ),
        pressure=lambda k_w, nu_w: k_w * (nu - nu_w) ** 2,
        domain=lambda k_w, nu_w: granosc.Domain(lower=nu_w),
    )

    @granosc.hookimpl
    def granosc_register_laws(register):
        register(mod.LAW)

    mod.granosc_register_laws = granosc_register_laws
    return mod


@pytest.fixture
def installed_wall(tmp_path, monkeypatch):
    """A hand-installed distribution (dist-info and module on sys.path) whose
    entry point has the module's own name, as ``granosc new-plugin`` writes
    when ``NAME`` has no ``granosc-`` prefix."""
    info = tmp_path / "helperwall-0.2.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: helperwall\nVersion: 0.2\n")
    (info / "entry_points.txt").write_text("[granosc]\nhelperwall_mod = helperwall_mod\n")
    (tmp_path / "helperwall_mod.py").write_text(
        textwrap.dedent("""
        import granosc
        from granosc.symbols import nu

        LAW = granosc.LawSpec(name="helper_wall", summary="a quadratic wall past nu_w",
                              parameters=(granosc.Parameter("k_w", "Pa", "wall stiffness", default=1e5,
                                                            lower=0.0),
                                          granosc.Parameter("nu_w", "1", "onset", default=0.62,
                                                            lower=0.0, upper=1.0)),
                              pressure=lambda k_w, nu_w: k_w * (nu - nu_w) ** 2,
                              domain=lambda k_w, nu_w: granosc.Domain(lower=nu_w))

        @granosc.hookimpl
        def granosc_register_laws(register):
            register(LAW)
    """)
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delenv("GRANOSC_DISABLE_PLUGINS", raising=False)
    import helperwall_mod

    yield helperwall_mod
    sys.modules.pop("helperwall_mod", None)
    reset_registry()  # the registry may have loaded it


def test_without_isolation_an_installed_plugin_is_a_duplicate(installed_wall):
    # what the helper is for: the installed copy registered on load
    reset_registry()
    assert granosc.get_registry().origin("law", "helper_wall").distribution == "helperwall"
    with pytest.raises(granosc.PluginError, match=r"is registered already|duplicate law 'helper_wall'"):
        with registered(installed_wall):
            pass


def test_isolated_registry_blocks_the_installed_copy_and_restores(installed_wall, monkeypatch):
    assert installed_copies(installed_wall) == ["helperwall_mod"]
    assert installed_copies(installed_wall.__name__) == ["helperwall_mod"]
    monkeypatch.setenv("GRANOSC_DISABLE_PLUGINS", "someone_else")
    with isolated_registry(installed_wall) as reg:
        assert os.environ["GRANOSC_DISABLE_PLUGINS"] == "someone_else,helperwall_mod"
        assert "helper_wall" not in reg.names("law") and "cubic" in reg.names("law")
        assert "helperwall_mod" not in {p.name for p in reg.plugins()}  # the name is free again
        with registered(installed_wall) as info:  # same name as the entry point
            assert info.name == "helperwall_mod" and reg.origin("law", "helper_wall").distribution == "(test)"
        assert "helper_wall" not in reg.names("law")
    assert os.environ["GRANOSC_DISABLE_PLUGINS"] == "someone_else"
    monkeypatch.delenv("GRANOSC_DISABLE_PLUGINS")
    with isolated_registry(installed_wall):
        pass
    assert "GRANOSC_DISABLE_PLUGINS" not in os.environ
    # and the next registry is the full one again
    assert granosc.get_registry().origin("law", "helper_wall").distribution == "helperwall"


def test_isolated_registry_by_distribution_name(installed_wall):
    with isolated_registry(block=["helperwall"]) as reg:
        assert "helper_wall" not in reg.names("law")
        assert all(p.status != PluginStatus.DISABLED or p.distribution != "helperwall" for p in reg.plugins())


def test_isolated_registry_restores_after_a_failure(installed_wall):
    with pytest.raises(RuntimeError):
        with isolated_registry(installed_wall):
            raise RuntimeError("a failing test body")
    assert "GRANOSC_DISABLE_PLUGINS" not in os.environ


def test_not_installed_has_no_copies():
    assert installed_copies(_wall_module("nowhere_installed", "nowhere_wall")) == []

    class Plugin:
        pass

    assert installed_copies(Plugin()) == installed_copies(Plugin) == []


def test_importing_granosc_testing_does_not_import_pytest():
    code = "import sys, granosc.testing; print('pytest' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], env=_env(), capture_output=True, text=True)
    assert out.stdout.strip() == "False", out.stderr


def test_plugin_fixture_in_a_test_module(tmp_path):
    """The one-line fixture: registered in every test, its PluginInfo as the
    value, gone afterwards; without a plugin, a fresh registry; with
    ``autouse=False``, only where asked for."""
    (tmp_path / "fixture_wall_mod.py").write_text(
        textwrap.dedent("""
        import granosc
        from granosc.symbols import nu

        LAW = granosc.LawSpec(name="fixture_wall", summary="a wall",
                              parameters=(granosc.Parameter("k_w", "Pa", "wall stiffness", default=1e5,
                                                            lower=0.0),
                                          granosc.Parameter("nu_w", "1", "onset", default=0.62,
                                                            lower=0.0, upper=1.0)),
                              pressure=lambda k_w, nu_w: k_w * (nu - nu_w) ** 2,
                              domain=lambda k_w, nu_w: granosc.Domain(lower=nu_w))

        @granosc.hookimpl
        def granosc_register_laws(register):
            register(LAW)
    """)
    )
    (tmp_path / "test_auto.py").write_text(
        textwrap.dedent("""
        import granosc
        import fixture_wall_mod
        from granosc.testing import plugin_fixture

        wall = plugin_fixture(fixture_wall_mod)

        def test_value_is_the_info(wall):
            assert wall.provides["law"] == ["fixture_wall"] and wall.distribution == "(test)"

        def test_registered_without_asking():
            assert granosc.law("fixture_wall").values["nu_w"] == 0.62
    """)
    )
    (tmp_path / "test_manual.py").write_text(
        textwrap.dedent("""
        import granosc
        import fixture_wall_mod
        from granosc.testing import plugin_fixture

        wall = plugin_fixture(fixture_wall_mod, "my_wall", distribution="mine", autouse=False)
        fresh = plugin_fixture()

        def test_not_registered_unless_asked(fresh):
            assert fresh is None and "fixture_wall" not in granosc.get_registry().names("law")

        def test_asked(wall):
            assert wall.name == "my_wall" and granosc.get_registry().origin("law", "fixture_wall").name == "my_wall"
    """)
    )
    out = _pytest(tmp_path, tmp_path, _env(tmp_path))
    assert out.returncode == 0, out.stdout[-3000:]
    assert "4 passed" in out.stdout
