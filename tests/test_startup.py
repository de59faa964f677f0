"""Start-up (issue 10, item 5): what ``granosc --help`` and ``granosc laws``
import, and the listing cache behind ``granosc laws``.

``--help`` (and every sub-command's) imports none of numpy, sympy, scipy,
matplotlib; ``import granosc`` imports no sympy yet keeps every public name;
``granosc laws`` prints what the plugins give, to the byte, from a cold cache,
a warm one and none, for the shipped plugins, a broken plugin and a disabled
one, and follows every edit of a plugin.  Times are in
``benchmarks/bench_startup.py``, not here.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from granosc import cache

HEAVY = ("numpy", "sympy", "scipy", "matplotlib")

# Runs the command in process and reports on stderr, last, which heavy libraries it imported.
_CLI = textwrap.dedent("""
    import sys
    from granosc import cli
    try:
        status = cli.main(sys.argv[1:])
    except SystemExit as exc:
        status = exc.code
    sys.stdout.flush()
    print("IMPORTED " + ",".join(m for m in {heavy!r} if m in sys.modules), file=sys.stderr)
    sys.exit(status)
""").format(heavy=HEAVY)

# The listing as `granosc laws` printed it before the cache (commit 98ba6d0), from the registry's objects:
# the hand-written reference the cached output is compared with.
_REFERENCE = textwrap.dedent("""
    import json, sys, warnings
    from granosc.errors import GranoscError
    from granosc.plugin.registry import PluginWarning, get_registry
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", PluginWarning)
            reg = get_registry()
    except GranoscError as exc:
        print(f"granosc: error: {exc}", file=sys.stderr)
        sys.exit(2)
    for w in caught:
        if issubclass(w.category, PluginWarning):
            print(f"granosc: warning: {w.message}", file=sys.stderr)

    def origin(kind, name):
        info = reg.origin(kind, name)
        return {"plugin": info.name, "distribution": info.distribution, "version": info.version}

    if "--json" in sys.argv:
        print(json.dumps({
            "laws": [{**spec.to_dict(), **origin("law", spec.name)} for spec in reg.laws()],
            "relations": [{**rel.to_dict(), **origin("relation", rel.name)} for rel in reg.relations()],
            "scenarios": [{**sc.to_dict(), **origin("scenario", sc.name)} for sc in reg.scenarios()],
        }, indent=2, allow_nan=False))
        sys.exit(0)
    for title, kind, items in (("laws", "law", reg.laws()), ("relations", "relation", reg.relations()),
                               ("scenarios", "scenario", reg.scenarios())):
        print(f"{title}:")
        for item in items:
            o = origin(kind, item.name)
            extra = ""
            if kind == "law":
                extra = " (" + ", ".join(p.name for p in item.parameters) + ")"
                if len(item.constructions) > 1:
                    extra += f" [constructions: {', '.join(item.construction_names)}]"
            elif kind == "scenario" and item.default:
                extra = " [default]"
            print(f"  {item.name}{extra}: {item.summary}")
            print(f"      from plugin {o['plugin']} ({o['distribution']} {o['version']})")
        print()
""")


def _environment(cache_dir: Path | None, *paths: Path, **extra: str) -> dict[str, str]:
    """A subprocess's environment: no GRANOSC_* switches but ``extra``, the cache in ``cache_dir``
    (off when None), ``paths`` first on PYTHONPATH."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("GRANOSC_")}
    env["PYTHONPATH"] = os.pathsep.join([*map(str, paths), env.get("PYTHONPATH", "")])
    env["MPLBACKEND"] = "Agg"
    if cache_dir is None:
        env["GRANOSC_NO_CACHE"] = "1"
    else:
        env["GRANOSC_CACHE_DIR"] = str(cache_dir)
    env.update(extra)
    return env


def granosc_cli(env: dict[str, str], *argv: str, cwd: Path) -> tuple[int, str, str, set[str]]:
    """``granosc ARGV`` in a fresh process: (status, stdout, stderr, heavy libraries imported)."""
    done = subprocess.run([sys.executable, "-c", _CLI, *argv], env=env, cwd=cwd, capture_output=True, text=True)
    err, marker, last = done.stderr.rpartition("IMPORTED ")
    assert marker, done.stderr
    # a plugin slow to load on a busy machine is warned about: the timing's, not the command's
    err = "".join(line for line in err.splitlines(keepends=True) if not _SLOW_LOAD.match(line))
    return done.returncode, done.stdout, err, set(filter(None, last.strip().split(",")))


_SLOW_LOAD = re.compile(r"granosc: warning: granosc plugin .* took \S+ s to load ")


def reference(env: dict[str, str], *argv: str, cwd: Path) -> tuple[int, str, str]:
    done = subprocess.run([sys.executable, "-c", _REFERENCE, *argv], env=env, cwd=cwd, capture_output=True, text=True)
    return done.returncode, done.stdout, done.stderr


def entries(cache_dir: Path) -> list[Path]:
    return sorted((cache_dir / "listing").glob("*.json"))


@pytest.fixture
def cwd(tmp_path):
    """An empty working directory for the commands: ``python -c`` puts it on
    sys.path, so a file created in it (the cache, a fixture) would change the
    listing's key."""
    (tmp_path / "cwd").mkdir()
    return tmp_path / "cwd"


# -- fixtures: distributions made by hand ---------------------------------------------------------


def _distribution(site: Path, name: str, version: str, entry: str, files: dict[str, str]) -> Path:
    info = site / f"{name}-{version}.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: {version}\n", encoding="utf-8")
    (info / "entry_points.txt").write_text(f"[granosc]\n{entry}\n", encoding="utf-8")
    for rel, text in files.items():
        (site / rel).parent.mkdir(parents=True, exist_ok=True)
        (site / rel).write_text(text, encoding="utf-8")
    return site


WALL = textwrap.dedent("""
    import granosc
    from granosc.symbols import nu

    @granosc.hookimpl
    def granosc_register_laws(register):
        register(granosc.LawSpec(name="tmp_wall", summary="SUMMARY", pressure=lambda B: B * nu,
                                 parameters=(granosc.Parameter("PARAM", "Pa", "scale", lower=0.0),)))
""")


def wall_source(summary: str = "wall version one", param: str = "B") -> str:
    return (
        WALL.replace("SUMMARY", summary)
        .replace('"PARAM"', repr(param))
        .replace("B * nu", f"{param} * nu")
        .replace("lambda B", f"lambda {param}")
    )


@pytest.fixture
def wall_site(tmp_path):
    """An installed distribution ``tmpwall 1.0`` whose plugin (a package) registers the law ``tmp_wall``."""
    return _distribution(
        tmp_path / "wall-site",
        "tmpwall",
        "1.0",
        "wall = tmpwall.laws",
        {"tmpwall/__init__.py": "", "tmpwall/laws.py": wall_source()},
    )


@pytest.fixture
def broken_site(tmp_path):
    """An installed distribution whose entry point fails to import."""
    return _distribution(
        tmp_path / "broken-site",
        "brokenplug",
        "0.3",
        "broken = brokenplug_mod",
        {"brokenplug_mod.py": "raise ImportError('missing dependency frobnicate')\n"},
    )


# -- --help and import granosc ---------------------------------------------------------------------


@pytest.mark.parametrize(
    "argv",
    [
        ["--help"],
        ["--version"],
        ["laws", "--help"],
        ["run", "--help"],
        ["sweep", "--help"],
        ["show", "--help"],
        ["bifurcation", "--help"],
    ],
)
def test_help_imports_no_numeric_library(tmp_path, cwd, argv):
    status, out, err, heavy = granosc_cli(_environment(tmp_path / "cache"), *argv, cwd=cwd)
    assert status == 0 and err == "" and ("usage: granosc" in out or out.startswith("granosc "))
    assert heavy == set(), f"granosc {' '.join(argv)} imported {heavy}"


def test_help_check_can_fail(tmp_path, cwd):
    # the same check on a command that needs sympy sees it
    status, _out, _, heavy = granosc_cli(_environment(None), "show", "linear_contact", cwd=cwd)
    assert status == 0 and "sympy" in heavy


def test_import_granosc_is_lazy_and_keeps_every_public_name():
    code = textwrap.dedent("""
        import sys
        import granosc
        assert not any(m in sys.modules for m in ("sympy", "scipy", "matplotlib", "granosc.laws")), sorted(
            m for m in ("sympy", "scipy", "matplotlib", "granosc.laws") if m in sys.modules)
        assert set(granosc.__all__) <= set(dir(granosc))
        from granosc import symbols, hookimpl, LAYER_PARAMETERS
        assert symbols is sys.modules["granosc.symbols"] and "sympy" in sys.modules
        assert "scipy" not in sys.modules
        assert granosc.solve.__module__ == "granosc.analysis.oscillator" and "scipy" in sys.modules
        for name in granosc.__all__:
            getattr(granosc, name)
        assert granosc.scenario_model("fig6").model.layer.number("nu0") == 0.6
        try:
            granosc.no_such_name
        except AttributeError as exc:
            assert "no_such_name" in str(exc)
        else:
            raise AssertionError("no AttributeError")
        print("ok")
    """)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0 and done.stdout.strip() == "ok", done.stderr


# -- granosc laws: the same bytes from the cache ---------------------------------------------------


@pytest.mark.parametrize("case", ["shipped", "broken", "disabled"])
def test_laws_prints_the_same_bytes_cold_and_warm(tmp_path, cwd, broken_site, case):
    paths, extra = {
        "shipped": ((), {}),
        "broken": ((broken_site,), {}),
        "disabled": ((broken_site,), {"GRANOSC_DISABLE_PLUGINS": "contact,brokenplug"}),
    }[case]
    cache_dir = tmp_path / "cache"
    env = _environment(cache_dir, *paths, **extra)
    want = {argv: reference(env, *argv, cwd=cwd) for argv in (("laws",), ("laws", "--json"))}
    assert want[("laws",)][0] == 0 and ("brokenplug" in want[("laws",)][2]) == (case == "broken")
    cold = granosc_cli(env, "laws", cwd=cwd)
    assert cold[:3] == want[("laws",)] and "sympy" in cold[3]
    assert len(entries(cache_dir)) == 1
    warm = granosc_cli(env, "laws", cwd=cwd)
    assert warm[:3] == want[("laws",)] and not set(HEAVY) & warm[3]
    # the text's listing has no JSON records (no LaTeX made): --json makes them once, and its listing serves both
    cold = granosc_cli(env, "laws", "--json", cwd=cwd)
    assert cold[:3] == want[("laws", "--json")] and "sympy" in cold[3]
    assert len(entries(cache_dir)) == 1
    for argv, expected in want.items():
        warm = granosc_cli(env, *argv, cwd=cwd)
        assert warm[:3] == expected and not set(HEAVY) & warm[3]
    if case == "disabled":
        assert "linear_contact" not in want[("laws",)][1] and "cubic" in want[("laws",)][1]


def test_strict_mode_with_a_broken_plugin_is_the_same_error_and_never_cached(tmp_path, cwd, broken_site):
    cache_dir = tmp_path / "cache"
    env = _environment(cache_dir, broken_site, GRANOSC_STRICT_PLUGINS="1")
    want = reference(env, "laws", cwd=cwd)
    assert want[0] == 2 and want[2].startswith("granosc: error:") and "brokenplug" in want[2]
    for _ in range(2):
        assert granosc_cli(env, "laws", cwd=cwd)[:3] == want
    assert entries(cache_dir) == []
    # strict without a broken plugin is cached like any listing, apart from the lenient one
    ok = _environment(cache_dir, GRANOSC_STRICT_PLUGINS="1")
    first, second = granosc_cli(ok, "laws", cwd=cwd), granosc_cli(ok, "laws", cwd=cwd)
    assert first[0] == 0 and first[:3] == second[:3] and "sympy" not in second[3]
    assert len(entries(cache_dir)) == 1


@pytest.mark.parametrize("switch", ["GRANOSC_STRICT_PLUGINS", "GRANOSC_NO_CACHE"])
def test_a_switch_neither_on_nor_off_is_one_error(tmp_path, cwd, switch):
    env = _environment(tmp_path / "cache", **{switch: "maybe"})
    for _ in range(2):  # also with a warm cache from a valid run
        status, out, err, _ = granosc_cli(env, "laws", cwd=cwd)
        assert status == 2 and out == "" and err.count("\n") == 1
        assert err.startswith(f"granosc: error: {switch} = 'maybe': expected one of")
        granosc_cli(_environment(tmp_path / "cache"), "laws", cwd=cwd)


def test_no_cache_switch_reads_and_writes_nothing(tmp_path, cwd):
    cache_dir = tmp_path / "cache"
    warm = granosc_cli(_environment(cache_dir), "laws", "--json", cwd=cwd)
    entries(cache_dir)[0].write_text("{}")  # a miss would be repaired: none must be
    env = _environment(cache_dir, GRANOSC_NO_CACHE="1")
    status, out, err, heavy = granosc_cli(env, "laws", "--json", cwd=cwd)
    assert (status, out, err) == warm[:3] and "sympy" in heavy
    assert entries(cache_dir)[0].read_text() == "{}"


# -- a stale cache never gives a wrong listing ------------------------------------------------------


def _law_line(out: str) -> str:
    lines = out.splitlines()
    return next((line + "\n" + lines[i + 1] for i, line in enumerate(lines) if "tmp_wall" in line), "")


def test_an_edited_plugin_is_listed_as_it_now_is(tmp_path, cwd, wall_site):
    cache_dir = tmp_path / "cache"
    env = _environment(cache_dir, wall_site)
    module = wall_site / "tmpwall" / "laws.py"
    assert "tmp_wall (B): wall version one" in _law_line(granosc_cli(env, "laws", cwd=cwd)[1])
    stat = module.stat()
    # the same law, the same size and the same mtime: only the content tells the edit
    module.write_text(wall_source("wall version two"), encoding="utf-8")
    os.utime(module, ns=(stat.st_atime_ns, stat.st_mtime_ns))
    assert module.stat().st_size == stat.st_size
    _status, out, _, heavy = granosc_cli(env, "laws", cwd=cwd)
    assert "tmp_wall (B): wall version two" in _law_line(out) and "sympy" in heavy
    assert "sympy" not in granosc_cli(env, "laws", cwd=cwd)[3]  # cached again
    module.write_text(wall_source("wall version two", param="A"), encoding="utf-8")
    assert "tmp_wall (A): wall version two" in _law_line(granosc_cli(env, "laws", cwd=cwd)[1])
    # a new module of the plugin's package that its module now imports
    (wall_site / "tmpwall" / "words.py").write_text('SUMMARY = "wall from another module"\n', encoding="utf-8")
    module.write_text(
        "from .words import SUMMARY\n"
        + wall_source("wall version two").replace('summary="wall version two"', "summary=SUMMARY"),
        encoding="utf-8",
    )
    assert "wall from another module" in _law_line(granosc_cli(env, "laws", cwd=cwd)[1])
    words = wall_site / "tmpwall" / "words.py"
    stat = words.stat()
    words.write_text('SUMMARY = "wall from anothe2 module"\n', encoding="utf-8")
    os.utime(words, ns=(stat.st_atime_ns, stat.st_mtime_ns))
    assert "wall from anothe2 module" in _law_line(granosc_cli(env, "laws", cwd=cwd)[1])


def test_a_distribution_installed_upgraded_or_removed_is_followed(tmp_path, cwd, wall_site):
    cache_dir = tmp_path / "cache"
    site = tmp_path / "site"
    site.mkdir()
    env = _environment(cache_dir, site)
    assert "tmp_wall" not in granosc_cli(env, "laws", cwd=cwd)[1]
    import shutil

    for item in wall_site.iterdir():
        shutil.copytree(item, site / item.name)
    assert "from plugin wall (tmpwall 1.0)" in _law_line(granosc_cli(env, "laws", cwd=cwd)[1])
    (site / "tmpwall-1.0.dist-info").rename(site / "tmpwall-1.1.dist-info")
    meta = site / "tmpwall-1.1.dist-info" / "METADATA"
    meta.write_text(meta.read_text().replace("Version: 1.0", "Version: 1.1"))
    assert "from plugin wall (tmpwall 1.1)" in _law_line(granosc_cli(env, "laws", cwd=cwd)[1])
    shutil.rmtree(site / "tmpwall-1.1.dist-info")
    assert "tmp_wall" not in granosc_cli(env, "laws", cwd=cwd)[1]


def test_a_dependency_installed_heals_a_broken_plugin(tmp_path, cwd):
    site = _distribution(
        tmp_path / "site",
        "needy",
        "1.0",
        "needy = needy_mod",
        {"needy_mod.py": "import needy_dependency\n" + wall_source()},
    )
    env = _environment(tmp_path / "cache", site)
    _status, out, err, _ = granosc_cli(env, "laws", cwd=cwd)
    assert "needy_dependency" in err and "tmp_wall" not in out
    assert granosc_cli(env, "laws", cwd=cwd)[2] == err  # the warning, from the cache
    (site / "needy_dependency.py").write_text("", encoding="utf-8")
    _status, out, err, _ = granosc_cli(env, "laws", cwd=cwd)
    assert err == "" and "tmp_wall" in out


def test_a_plugin_that_cannot_be_found_without_importing_it_is_never_cached(tmp_path, cwd):
    site = _distribution(tmp_path / "site", "oddplug", "0.1", "odd = ???", {})  # names no module
    env = _environment(tmp_path / "cache", site)
    want = reference(env, "laws", cwd=cwd)
    assert want[0] == 0 and "oddplug" in want[2] and "cubic" in want[1]
    got = granosc_cli(env, "laws", cwd=cwd)
    assert got[:3] == want and "sympy" in got[3]
    assert entries(tmp_path / "cache") == []


# -- a broken cache is no error --------------------------------------------------------------------


def test_a_corrupt_or_unwritable_cache_is_ignored(tmp_path, cwd):
    cache_dir = tmp_path / "cache"
    env = _environment(cache_dir)
    want = granosc_cli(env, "laws", "--json", cwd=cwd)
    [entry] = entries(cache_dir)
    for garbage in (b"\xff{not json", json.dumps({"format": 1, "key": None, "files": [], "value": 3}).encode()):
        entry.write_bytes(garbage)
        assert granosc_cli(env, "laws", "--json", cwd=cwd)[:3] == want[:3]
    # the right key, but a value of the wrong shape
    data = json.loads(entry.read_text())
    data["value"] = {"items": {"law": [{"record": 5}]}, "warnings": []}
    entry.write_text(json.dumps(data))
    assert granosc_cli(env, "laws", "--json", cwd=cwd)[:3] == want[:3]
    # a file where the cache directory should be, and a directory that cannot be written
    blocker = tmp_path / "a-file"
    blocker.write_text("not a directory")
    assert granosc_cli(_environment(blocker), "laws", "--json", cwd=cwd)[:3] == want[:3]
    if os.geteuid() != 0:  # root writes anywhere
        readonly = tmp_path / "readonly"
        readonly.mkdir()
        readonly.chmod(0o500)
        try:
            assert granosc_cli(_environment(readonly), "laws", "--json", cwd=cwd)[:3] == want[:3]
        finally:
            readonly.chmod(0o700)


def test_an_in_process_registry_is_listed_as_it_is(run_cli):
    from granosc.testing import registered
    from tests.test_plugins import wall_plugin

    with registered(wall_plugin()):
        status, out, _ = run_cli("laws")
    assert status == 0 and "quadratic_wall" in out
    status, out, _ = run_cli("laws")
    assert status == 0 and "quadratic_wall" not in out


# -- granosc.cache --------------------------------------------------------------------------------


@pytest.fixture
def store(tmp_path, monkeypatch):
    monkeypatch.setenv("GRANOSC_CACHE_DIR", str(tmp_path / "store"))
    return tmp_path / "store"


def test_the_suite_keeps_its_cache_out_of_the_home(granosc_cache_dir):
    assert cache.cache_dir() == granosc_cache_dir
    assert not granosc_cache_dir.resolve().is_relative_to((Path.home() / ".cache").resolve())


def test_cache_location_follows_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv("GRANOSC_CACHE_DIR", str(tmp_path / "own"))
    assert cache.cache_dir() == tmp_path / "own"
    monkeypatch.setenv("GRANOSC_CACHE_DIR", "")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache.cache_dir() == tmp_path / "xdg" / "granosc"
    monkeypatch.delenv("XDG_CACHE_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert cache.cache_dir() == tmp_path / "home" / ".cache" / "granosc"


def test_an_entry_is_plain_json_with_its_key_and_files(store, tmp_path):
    source = tmp_path / "law.py"
    source.write_text("x = 1\n")
    assert cache.write(
        "model", {"spec": [1, 2], "sympy": "1.14"}, {"code": "__import__('os')"}, files=[(str(source), True)]
    )
    [path] = list((store / "model").glob("*.json"))
    entry = json.loads(path.read_text())
    assert entry["format"] == cache.CACHE_FORMAT and entry["key"] == {"spec": [1, 2], "sympy": "1.14"}
    assert entry["files"][0][:2] == [str(source), 6] and len(entry["files"][0][3]) == 64
    assert path.stat().st_mode & 0o777 == 0o600
    assert cache.read("model", {"sympy": "1.14", "spec": [1, 2]}) == {"code": "__import__('os')"}  # data, not code
    assert [p.name for p in (store / "model").iterdir()] == [path.name]  # no temporary file left


def test_another_key_at_the_same_name_is_a_miss(store):
    cache.write("model", "one", 1)
    [path] = list((store / "model").glob("*.json"))
    entry = json.loads(path.read_text())
    entry["key"] = "two"  # as if two keys hashed alike
    path.write_text(json.dumps(entry))
    assert cache.read("model", "one") is None


def test_a_file_changed_or_gone_is_a_miss(store, tmp_path):
    source = tmp_path / "dependency.txt"
    source.write_text("abc")
    cache.write("model", "k", "v", files=[(str(source), False)])
    assert cache.read("model", "k") == "v"
    source.write_text("abcd")
    assert cache.read("model", "k") is None
    cache.write("model", "k", "v", files=[(str(source), False)])
    source.unlink()
    assert cache.read("model", "k") is None
    assert not cache.write("model", "k", "v", files=[(str(source), False)])  # a file that is not there


def test_a_value_computed_while_its_file_changed_is_not_stored(store, tmp_path):
    import time

    began = time.time_ns()
    source = tmp_path / "edited-meanwhile.txt"
    source.write_text("new")
    assert not cache.write("model", "k", "v", files=[(str(source), True)], since=began)
    assert cache.read("model", "k") is None
    assert cache.write("model", "k", "v", files=[(str(source), True)], since=time.time_ns() + 10**9)


def test_no_cache_switch_and_bad_namespace(store, monkeypatch):
    monkeypatch.setenv("GRANOSC_NO_CACHE", "yes")
    assert not cache.write("model", "k", "v") and cache.read("model", "k") is None and not store.exists()
    monkeypatch.delenv("GRANOSC_NO_CACHE")
    assert not cache.write("../escape", "k", "v") and cache.read("../escape", "k") is None
    assert not store.exists()


def test_old_entries_are_pruned(store, monkeypatch):
    monkeypatch.setattr(cache, "MAX_ENTRIES", 3)
    for i in range(6):
        assert cache.write("model", i, i)
        path = store / "model" / f"{cache.key_hash(i)}.json"
        os.utime(path, ns=(i * 10**9, i * 10**9))  # distinct ages whatever the clock's resolution
    assert len(list((store / "model").glob("*.json"))) == 3
    assert [cache.read("model", i) for i in range(6)] == [None, None, None, 3, 4, 5]


_json = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False, allow_infinity=False) | st.text(max_size=8),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=6), inner, max_size=4),
    max_leaves=12,
)


@settings(max_examples=60, deadline=None)
@given(material=_json, value=_json, other=_json)
def test_what_is_written_is_read_back_under_its_key_only(tmp_path_factory, material, value, other):
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("GRANOSC_CACHE_DIR", str(tmp_path_factory.mktemp("prop")))
        assert cache.write("prop", material, value)
        assert cache.read("prop", material) == value
        if cache.key_hash(other) != cache.key_hash(material):
            assert cache.read("prop", other) is None


def test_key_hash_ignores_key_order_only():
    assert cache.key_hash({"a": 1, "b": {"c": [1, 2]}}) == cache.key_hash({"b": {"c": [1, 2]}, "a": 1})
    assert cache.key_hash({"a": [1, 2]}) != cache.key_hash({"a": [2, 1]})
    assert cache.key_hash(1) != cache.key_hash("1")
    with pytest.raises(ValueError):
        cache.key_hash(float("nan"))
