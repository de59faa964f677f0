"""The plugin system: in-process plugins, isolation of broken ones, duplicates,
disabling, and the real entry-point path (example distribution, a broken one)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
import types
from pathlib import Path

import pytest
import sympy as sp

import granosc
from granosc import hookimpl, symbols
from granosc.plugin.registry import DEFAULT_PLUGINS, PluginWarning, Registry
from granosc.testing import check_law, registered

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "docs" / "examples" / "granosc-example-plugin"


def wall_plugin(name="quadratic_wall"):
    """A plugin module adding a quadratic repulsive wall past nu_w."""
    mod = types.ModuleType(f"test_plugin_{name}")
    spec = granosc.LawSpec(
        name=name,
        summary="quadratic wall past nu_w (test plugin)",
        parameters=(
            granosc.Parameter("B", "Pa", "wall stiffness", lower=0.0),
            granosc.Parameter("nu_w", "1", "wall position", lower=0.0, upper=1.0),
        ),
        pressure=lambda B, nu_w: B * (symbols.nu - nu_w) ** 2,
        domain=lambda B, nu_w: granosc.Domain(lower=nu_w),
        role="contact",
    )

    @hookimpl
    def granosc_register_laws(register):
        register(spec)

    mod.granosc_register_laws = granosc_register_laws
    return mod


def test_builtins_are_ordinary_plugins(registry):
    names = {p.name for p in registry.plugins() if p.distribution == "granosc"}
    assert {m.rsplit(".", 1)[-1] for m in DEFAULT_PLUGINS} <= names
    assert registry.origin("law", "cubic").module == "granosc_plugins.cubic"
    assert set(registry.names("law")) >= {"cubic", "linear_contact", "hertz_chain", "hertz_nonlinear"}
    assert registry.provider("T0").name == "jenkins_berzi_temperature"
    assert registry.provider("p0").name == "hydrostatic_pressure"
    assert registry.default_scenario().name == "fig6"


def test_no_discovery_at_import():
    code = (
        "import granosc, granosc.plugin.registry as r, sys; "
        "assert r._REGISTRY is None; assert 'granosc_plugins.cubic' not in sys.modules; print('lazy')"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "lazy"


# Run granosc as from a source checkout that was never installed: the shipped
# plugins' package (plugins/, installed as granosc_plugins) cannot be imported.
_UNINSTALLED = textwrap.dedent("""
    import importlib.abc, sys
    class Hide(importlib.abc.MetaPathFinder):
        def find_spec(self, name, path=None, target=None):
            if name.split(".")[0] == "granosc_plugins":
                raise ModuleNotFoundError(f'No module named {name!r}', name=name)
            return None
    sys.meta_path.insert(0, Hide())
    from granosc import cli
    sys.exit(cli.main(sys.argv[1:]))
""")


@pytest.mark.parametrize("argv", [["run"], ["laws"], ["run", "--scenario", "fig6"]])
def test_uninstalled_checkout_is_one_clear_error(argv, tmp_path):
    out = subprocess.run(
        [sys.executable, "-c", _UNINSTALLED, *argv],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env={**os.environ, "MPLBACKEND": "Agg"},
    )
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr
    assert "granosc_plugins" in lines[0] and "not installed" in lines[0] and "pip install -e ." in lines[0]
    assert "warning" not in out.stderr and "known: none" not in out.stderr


def test_in_process_plugin_composes_and_analyses(layer, fig6_cubic):
    with registered(wall_plugin()) as info:
        assert info.provides["law"] == ["quadratic_wall"]
        wall = granosc.law("quadratic_wall", B=5e3, nu_w=0.61)
        analysis = granosc.Model(fig6_cubic + wall, layer).equilibria()
        assert any(e.branch == "cubic+quadratic_wall" for e in analysis.equilibria)
        assert [e.nu for e in analysis.edges] == [0.61]
        check_law(granosc.get_registry().law_spec("quadratic_wall"), B=5e3, nu_w=0.61)
    with pytest.raises(granosc.UnknownNameError):
        granosc.law("quadratic_wall", B=1.0, nu_w=0.5)


def test_duplicate_name_rejected_naming_both(registry):
    dup = wall_plugin("cubic")
    with pytest.raises(granosc.PluginError, match=r"duplicate law 'cubic'.*'dup'.*'cubic' \(granosc\)"):
        with registered(dup, "dup"):
            pass
    assert "dup" not in {p.name for p in registry.plugins()}
    assert registry.origin("law", "cubic").name == "cubic"


def _broken_modules():
    raising = types.ModuleType("raising")

    @hookimpl
    def granosc_register_laws(register):
        raise RuntimeError("boom")

    raising.granosc_register_laws = granosc_register_laws

    garbage = types.ModuleType("garbage")

    @hookimpl
    def granosc_register_laws(register):
        register("not a law")

    garbage.granosc_register_laws = granosc_register_laws

    stray = types.ModuleType("stray")
    x = sp.Symbol("x_unknown")

    @hookimpl
    def granosc_register_laws(register):
        register(
            granosc.LawSpec(
                name="stray_law", summary="uses an unknown symbol", parameters=(), pressure=lambda: x * symbols.nu
            )
        )

    stray.granosc_register_laws = granosc_register_laws

    misnamed = types.ModuleType("misnamed")

    @hookimpl
    def granosc_register_lawz(register):
        pass

    misnamed.granosc_register_lawz = granosc_register_lawz

    partial = types.ModuleType("partial")

    @hookimpl
    def granosc_register_laws(register):
        register(
            wall_plugin("half_ok").__dict__["granosc_register_laws"]
            and granosc.LawSpec(name="half_ok", summary="fine", parameters=(), pressure=lambda: symbols.p0 * symbols.nu)
        )
        register(
            granosc.LawSpec(
                name="half_bad",
                summary="bad default",
                parameters=(granosc.Parameter("q", "1", "q", default=0.5, lower=0.0, upper=1.0),),
                pressure=lambda q: symbols.p0 * (1 / (q - 0.5) + symbols.nu),
                check=lambda owner, q: (_ for _ in ()).throw(granosc.ParameterError(f"{owner}: q must not be 0.5")),
            )
        )

    partial.granosc_register_laws = granosc_register_laws
    return {
        "raising": (raising, "boom"),
        "garbage": (garbage, "not a law"),
        "stray": (stray, "x_unknown"),
        "misnamed": (misnamed, "granosc_register_lawz"),
        "partial": (partial, "defaults are not valid"),
    }


@pytest.mark.parametrize("which", ["raising", "garbage", "stray", "misnamed", "partial"])
def test_broken_plugin_skipped_with_warning(which):
    mod, why = _broken_modules()[which]
    reg = Registry(entry_points=False, strict=False, disabled=())
    reg.load()
    with pytest.warns(PluginWarning, match=why) as record:
        info = reg.add_plugin(mod, which, distribution="broken-dist")
    assert "broken-dist" in str(record[0].message)
    assert info.status == "skipped"
    # nothing of it is registered (not even the valid part) and the host still works
    assert "half_ok" not in reg.names("law")
    assert reg.law("cubic", nu_a=0.5, nu_b=0.6, nu_c=0.7, C1=1.0).name == "cubic"


@pytest.mark.parametrize("which", ["raising", "garbage", "stray", "misnamed", "partial"])
def test_broken_plugin_fatal_in_strict_mode(which):
    mod, why = _broken_modules()[which]
    reg = Registry(entry_points=False, strict=True, disabled=())
    reg.load()
    with pytest.raises(granosc.PluginError, match=why):
        reg.add_plugin(mod, which, distribution="broken-dist")


def test_strict_mode_from_environment(monkeypatch):
    monkeypatch.setenv("GRANOSC_STRICT_PLUGINS", "1")
    assert Registry(entry_points=False).strict is True
    monkeypatch.setenv("GRANOSC_STRICT_PLUGINS", "0")
    assert Registry(entry_points=False).strict is False


def test_disable_plugins(monkeypatch):
    monkeypatch.setenv("GRANOSC_DISABLE_PLUGINS", "contact, scenarios")
    reg = Registry(entry_points=False).load()
    assert "linear_contact" not in reg.names("law")
    assert {p.name: p.status for p in reg.plugins()}["contact"] == "disabled"
    assert "cubic" in reg.names("law")


def test_two_providers_of_a_quantity_rejected(registry):
    mod = types.ModuleType("second_T0")
    rel = granosc.Relation(
        name="other_temperature",
        quantity="T0",
        unit="m^2/s^2",
        summary="another T0",
        parameters=(granosc.LAYER_PARAMETERS["H0"],),
        formula=lambda H0: H0,
        provides=True,
    )

    @hookimpl
    def granosc_register_relations(register):
        register(rel)

    mod.granosc_register_relations = granosc_register_relations
    with pytest.raises(granosc.PluginError, match=r"provides T0.*jenkins_berzi_temperature"):
        with registered(mod):
            pass


def _plugin(name, relations=(), scenarios=()):
    mod = types.ModuleType(name)

    @hookimpl
    def granosc_register_relations(register):
        for rel in relations:
            register(rel)

    @hookimpl
    def granosc_register_scenarios(register):
        for sc in scenarios:
            register(sc)

    mod.granosc_register_relations = granosc_register_relations
    mod.granosc_register_scenarios = granosc_register_scenarios
    return mod


def test_one_plugin_providing_a_quantity_twice_is_rejected_naming_both(registry):
    rels = [
        granosc.Relation(
            name=f"pressure_{i}",
            quantity="p0",
            unit="Pa",
            summary="a p0",
            parameters=(granosc.LAYER_PARAMETERS["H0"],),
            formula=lambda H0: H0,
            provides=True,
        )
        for i in (1, 2)
    ]
    with registered(_plugin("no_p0_clash")):
        pass  # nothing claimed: loads
    reg = Registry(builtins=(), entry_points=False, strict=True)
    with pytest.raises(
        granosc.PluginError,
        match=r"relation 'pressure_1' of plugin 'twice' \(\(in process\)\) provides "
        r"p0, which relation 'pressure_2' of plugin 'twice' provides already",
    ):
        reg.add_plugin(_plugin("twice", relations=rels), "twice")


def test_second_default_scenario_is_rejected(registry):
    sc = granosc.Scenario(name="my_default", summary="x", text="[model]\n", default=True)
    with pytest.raises(
        granosc.PluginError,
        match=r"scenario 'my_default' of plugin 'defaults' \(\(test\)\) is marked "
        r"default, but scenario 'fig6' is the default already",
    ):
        with registered(_plugin("defaults", scenarios=[sc]), "defaults"):
            pass
    two = [granosc.Scenario(name=f"d{i}", summary="x", text="[model]\n", default=True) for i in (1, 2)]
    reg = Registry(builtins=(), entry_points=False, strict=True)
    with pytest.raises(
        granosc.PluginError, match=r"scenario 'd1' .* is marked default, but scenario 'd2' is the default"
    ):
        reg.add_plugin(_plugin("two_defaults", scenarios=two), "two_defaults")


def test_every_hook_is_documented_and_exercised():
    from granosc.plugin.hookspecs import GranoscSpec

    hooks = [n for n in dir(GranoscSpec) if n.startswith("granosc_")]
    assert set(hooks) == {"granosc_register_laws", "granosc_register_relations", "granosc_register_scenarios"}
    for name in hooks:
        doc = getattr(GranoscSpec, name).__doc__
        assert doc and "register" in doc and "Parameters" in doc
    guide = (ROOT / "docs" / "plugin-guide.md").read_text(encoding="utf-8")
    for name in hooks:
        assert name in guide, f"{name} is not in the plugin-author guide"


# -- the real entry-point path -------------------------------------------------------------


def _env(extra_path: Path, **env):
    out = {k: v for k, v in os.environ.items() if not k.startswith("GRANOSC_") or k == "GRANOSC_CACHE_DIR"}
    out["PYTHONPATH"] = str(extra_path) + os.pathsep + out.get("PYTHONPATH", "")
    out.update(env)
    return out


@pytest.fixture(scope="module")
def installed_example(tmp_path_factory):
    target = tmp_path_factory.mktemp("example-site")
    build = tmp_path_factory.mktemp("example-src")
    # build from a copy, so no build/ or egg-info lands in the source tree
    import shutil

    src = build / "pkg"
    shutil.copytree(EXAMPLE, src, ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "install",
            "--quiet",
            "--no-deps",
            "--no-build-isolation",
            "--target",
            str(target),
            str(src),
        ],
        check=True,
        capture_output=True,
        text=True,
    )
    return target


def test_example_distribution_installs_and_is_listed(installed_example):
    out = subprocess.run(
        [sys.executable, "-m", "granosc", "laws", "--json"], env=_env(installed_example), capture_output=True, text=True
    )
    assert out.returncode == 0, out.stderr
    laws = {law["name"]: law for law in json.loads(out.stdout)["laws"]}
    assert laws["power_contact"]["distribution"] == "granosc-example-plugin"
    assert laws["power_contact"]["plugin"] == "example"
    plugins = subprocess.run(
        [sys.executable, "-m", "granosc", "plugins"], env=_env(installed_example), capture_output=True, text=True
    )
    assert "granosc-example-plugin 0.1.0" in plugins.stdout


def test_example_scenario_runs(installed_example):
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "granosc",
            "run",
            "--scenario",
            "example_power_contact",
            "--json",
            "--out",
            str(installed_example / "figures"),
        ],
        env=_env(installed_example),
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert any("power_contact" in e["branch"] for e in data["equilibria"])


def test_example_disabled_by_distribution_name(installed_example):
    out = subprocess.run(
        [sys.executable, "-m", "granosc", "laws", "--json"],
        env=_env(installed_example, GRANOSC_DISABLE_PLUGINS="granosc-example-plugin"),
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0
    assert "power_contact" not in {law["name"] for law in json.loads(out.stdout)["laws"]}


@pytest.fixture
def broken_distribution(tmp_path):
    """A hand-made installed distribution whose entry point fails to import."""
    info = tmp_path / "brokenplug-0.3.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: brokenplug\nVersion: 0.3\n")
    (info / "entry_points.txt").write_text("[granosc]\nbroken = brokenplug_mod\n")
    (tmp_path / "brokenplug_mod.py").write_text("raise ImportError('missing dependency frobnicate')\n")
    return tmp_path


def test_broken_entry_point_is_skipped_with_warning(broken_distribution):
    out = subprocess.run(
        [sys.executable, "-m", "granosc", "laws"], env=_env(broken_distribution), capture_output=True, text=True
    )
    assert out.returncode == 0
    assert "cubic" in out.stdout
    warning = [line for line in out.stderr.splitlines() if line.strip()]
    assert len(warning) == 1
    assert "brokenplug" in warning[0] and "0.3" in warning[0] and "frobnicate" in warning[0]
    assert "Traceback" not in out.stderr


def test_broken_entry_point_fatal_in_strict_mode(broken_distribution):
    out = subprocess.run(
        [sys.executable, "-m", "granosc", "laws"],
        env=_env(broken_distribution, GRANOSC_STRICT_PLUGINS="1"),
        capture_output=True,
        text=True,
    )
    assert out.returncode == 2
    lines = [line for line in out.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("granosc: error:") and "brokenplug" in lines[0]


def test_reserved_parameter_names_rejected():
    for reserved in ("nu", "nu1", "T0", "d"):
        mod = types.ModuleType(f"reserved_{reserved}")
        spec = granosc.LawSpec(
            name=f"weird_{reserved}",
            summary="shadows a state or layer symbol",
            parameters=(granosc.Parameter(reserved, "1", "oops", lower=0.0, upper=1.0),),
            pressure=lambda **kw: symbols.nu**2,
        )

        @hookimpl
        def granosc_register_laws(register, spec=spec):
            register(spec)

        mod.granosc_register_laws = granosc_register_laws
        with pytest.raises(granosc.PluginError, match=f"parameter name '{reserved}' is reserved"):
            with registered(mod):
                pass


def test_strict_failure_does_not_leave_a_half_loaded_registry(broken_distribution):
    code = textwrap.dedent("""
        import granosc
        try:
            granosc.get_registry()
        except granosc.PluginError as exc:
            print("raised")
        try:
            granosc.get_registry()
        except granosc.PluginError:
            print("raised again")
    """)
    out = subprocess.run(
        [sys.executable, "-c", code],
        env=_env(broken_distribution, GRANOSC_STRICT_PLUGINS="1"),
        capture_output=True,
        text=True,
    )
    assert out.stdout.split() == ["raised", "raised", "again"], out.stderr


def test_example_plugin_own_tests_pass(installed_example):
    out = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", str(EXAMPLE / "tests")],
        env=_env(installed_example),
        capture_output=True,
        text=True,
        cwd=str(EXAMPLE),
    )
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
