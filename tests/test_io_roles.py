"""The paper's names out of the framework: relations found by role, the
[booming] stiffness key, the default scenario of a command, and the order of
reproduced figures."""

from __future__ import annotations

import dataclasses
import types

import pytest

import granosc
from granosc import Scenario, hookimpl
from granosc.analysis.booming import booming
from granosc.io import roles
from granosc.io.modelfile import BoomingSettings, loads
from granosc.plugin.registry import DEFAULT_PLUGINS, Registry
from granosc.testing import registered

FIG6 = '[model]\nextends = "fig6"\n\n'
BOOM = '[booming]\nG = "44 GPa"\npsi = 0.08\ncontacts = 4\nband = ["70 Hz", "110 Hz"]\n'


def plugin(name, **hooks):
    mod = types.ModuleType(name)
    for hook, items in hooks.items():

        def impl(register, items=items):
            for item in items:
                register(item)

        setattr(mod, hook, hookimpl(impl))
    return mod


def other_stiffness(name="dem_stiffness"):
    g, psi, k = (
        granosc.Parameter(n, u, n, lower=lo) for n, u, lo in (("G", "Pa", 0.0), ("psi", "1", -1.0), ("k", "1", 0.0))
    )
    return granosc.Relation(
        name=name,
        quantity="K",
        unit="N/m",
        summary="a stiffness",
        parameters=(g, psi, k),
        formula=lambda G, psi, k: G * 1e-6 * k,
    )


# -- roles -------------------------------------------------------------------------------------------


def test_roles_find_the_shipped_relations(registry):
    assert roles.relation_for(registry, roles.GRAIN_MASS).name == "particle_mass"
    assert roles.relation_for(registry, roles.CONTACT_STIFFNESS).name == "hertz_stiffness"
    units = roles.reduced_units(registry, d=0.4e-3, g=9.81, rho_s=2500.0)
    assert units.m == pytest.approx(2500.0 * 3.141592653589793 * 0.4e-3**3 / 6, rel=1e-12)


def test_role_none_and_several(registry):
    nothing = roles.Role("a frobnication", "Q", "N", ("G",))
    with pytest.raises(granosc.UnknownNameError) as exc:
        roles.relation_for(registry, nothing)
    assert str(exc.value) == "no registered relation gives a frobnication (Q in N from G)"
    with registered(plugin("second_stiffness", granosc_register_relations=[other_stiffness()])):
        with pytest.raises(granosc.UnknownNameError) as exc:
            roles.relation_for(registry, roles.CONTACT_STIFFNESS, choose="pick one")
        assert str(exc.value) == (
            "several relations give a contact stiffness from the grain material (K in N/m from "
            "G, psi, k): dem_stiffness, hertz_stiffness; pick one"
        )


def test_check_role_says_what_the_relation_gives(registry):
    with pytest.raises(granosc.UnknownNameError) as exc:
        roles.check_role(registry.relation("hertz_modulus"), roles.CONTACT_STIFFNESS)
    assert str(exc.value) == (
        "relation 'hertz_modulus' gives M in N from G, psi, d; expected a contact stiffness "
        "from the grain material (K in N/m from G, psi, k)"
    )


# -- [booming] stiffness -----------------------------------------------------------------------------


def test_booming_without_the_key_finds_the_stiffness_by_role():
    mf = loads(FIG6 + BOOM, source="g.toml")
    assert mf.booming.stiffness == "hertz_stiffness"
    assert granosc.scenario_model("booming_quartz").booming.stiffness == "hertz_stiffness"


def test_booming_key_names_the_relation_and_changes_the_number():
    with registered(plugin("second_stiffness", granosc_register_relations=[other_stiffness()])):
        mf = loads(FIG6 + BOOM + 'stiffness = "dem_stiffness"\n', source="g.toml")
        assert mf.booming.stiffness == "dem_stiffness"
        b = booming(mf)
        assert b.hertz_stiffness == pytest.approx(44e9 * 1e-6 * 4, rel=1e-12)
        # two relations fit and the file names none: one clear error naming both and the key
        with pytest.raises(granosc.ConfigError) as exc:
            loads(FIG6 + BOOM, source="g.toml")
        assert str(exc.value) == (
            "g.toml: [booming]: several relations give a contact stiffness from the grain "
            "material (K in N/m from G, psi, k): dem_stiffness, hertz_stiffness; "
            'name one with stiffness = "<relation>"'
        )
        # the shipped scenario names its relation, so it still reads
        assert granosc.scenario_model("booming_quartz").booming.stiffness == "hertz_stiffness"


@pytest.mark.parametrize(
    "value, expected",
    [
        ('"nope"', "g.toml: [booming]: stiffness: unknown relation 'nope'"),
        ("3", "g.toml: [booming]: stiffness = 3: expected a relation name"),
        (
            '"hertz_modulus"',
            "g.toml: [booming]: stiffness = 'hertz_modulus': relation 'hertz_modulus' gives M in N "
            "from G, psi, d; expected a contact stiffness from the grain material (K in N/m from G, psi, k)",
        ),
    ],
)
def test_bad_booming_stiffness(value, expected):
    with pytest.raises(granosc.ConfigError) as exc:
        loads(FIG6 + BOOM + f"stiffness = {value}\n", source="g.toml")
    assert str(exc.value).startswith(expected)


def test_booming_settings_built_in_python_ask_the_registry():
    mf = granosc.scenario_model("booming_quartz")
    by_file = booming(mf)
    settings = BoomingSettings(G=mf.booming.G, psi=mf.booming.psi, contacts=mf.booming.contacts, band=mf.booming.band)
    by_role = booming(dataclasses.replace(mf, booming=settings))
    assert by_role == by_file
    bad = dataclasses.replace(mf, booming=dataclasses.replace(settings, stiffness="hertz_modulus"))
    with pytest.raises(granosc.UnknownNameError, match="relation 'hertz_modulus' gives M"):
        booming(bad)


# -- default scenario per command ---------------------------------------------------------------------


def test_booming_default_comes_from_the_scenario(registry):
    assert registry.default_scenario("booming").name == "booming_quartz"
    assert registry.default_scenario().name == "fig6"
    with pytest.raises(granosc.PluginError) as exc:
        registry.default_scenario("sweep")
    assert (
        str(exc.value)
        == "no plugin provides a default scenario for granosc sweep; give a model file or --scenario NAME"
    )


def test_two_defaults_for_one_command_rejected():
    reg = Registry(DEFAULT_PLUGINS, entry_points=False, strict=True, disabled=())
    reg.load()
    mine = Scenario(name="my_booming", summary="x", text=FIG6 + BOOM, default_for=("booming",))
    with pytest.raises(granosc.PluginError) as exc:
        reg.add_plugin(plugin("mine", granosc_register_scenarios=[mine]), distribution="my-dist")
    assert str(exc.value).endswith(
        "scenario 'my_booming' of plugin 'mine' (my-dist) is marked the default of granosc booming, but scenario "
        "'booming_quartz' of plugin 'scenarios' (granosc) is its default already"
    )
    assert reg.default_scenario("booming").name == "booming_quartz"


def test_two_defaults_in_one_plugin_rejected():
    reg = Registry((), entry_points=False, strict=True, disabled=())
    a = Scenario(name="a", summary="a", text="", default_for=("booming",))
    b = Scenario(name="b", summary="b", text="", default_for=("booming",))
    with pytest.raises(granosc.PluginError, match=r"scenario 'a' .* default of granosc booming, but scenario 'b'"):
        reg.add_plugin(plugin("both", granosc_register_scenarios=[a, b]))


@pytest.mark.parametrize("value", ["booming", ["booming"], ("not a name",)])
def test_default_for_must_be_a_tuple_of_command_names(value):
    reg = Registry((), entry_points=False, strict=True, disabled=())
    sc = Scenario(name="s", summary="s", text="", default_for=value)
    with pytest.raises(granosc.PluginError) as exc:
        reg.add_plugin(plugin("typo", granosc_register_scenarios=[sc]), distribution="typo-dist")
    assert f"plugin 'typo' (typo-dist): scenario 's' has default_for = {value!r}; expected a tuple" in str(exc.value)


def test_booming_command_without_a_default_is_one_line(monkeypatch, capsys):
    from granosc import cli
    from granosc.plugin.registry import reset_registry

    monkeypatch.setenv("GRANOSC_DISABLE_PLUGINS", "scenarios")
    reset_registry()
    try:
        status = cli.main(["booming"])
    finally:
        monkeypatch.delenv("GRANOSC_DISABLE_PLUGINS")
        reset_registry()
    err = capsys.readouterr().err
    assert status == 2
    assert err == (
        "granosc: error: no plugin provides a default scenario for granosc booming; "
        "give a model file or --scenario NAME\n"
    )


# -- reproduce: figures in the order of their names ---------------------------------------------------


def test_figures_sort_by_name_with_numbers_as_numbers():
    from granosc.output.reproduce import figure_order

    names = ["fig6_literal", "fig10", "fig6", "fig4", "fig6_contracted", "fig6_literal_near", "fig6_literal_contracted"]
    assert sorted(names, key=figure_order) == [
        "fig4",
        "fig6",
        "fig6_contracted",
        "fig6_literal",
        "fig6_literal_contracted",
        "fig6_literal_near",
        "fig10",
    ]


def test_booming_without_a_p0_provider_says_so():
    from .conftest import FIG6_TOML

    reg = Registry(
        [m for m in DEFAULT_PLUGINS if not m.endswith(".kinetic")], entry_points=False, strict=True, disabled=()
    )
    text = FIG6_TOML.replace("nu0 = 0.600", 'nu0 = 0.600\nT0 = "4.9e-3 g d"') + "\n" + BOOM
    mf = loads(text, source="g.toml", registry=reg)
    assert "p0" not in mf.model.constants
    with pytest.raises(granosc.ParameterError) as exc:
        booming(mf, registry=reg)
    assert str(exc.value) == "booming needs the steady pressure p0: give it in [flow] (no relation provides it)"


def test_grains_without_a_mass_relation_say_so():
    from .conftest import FIG6_TOML

    reg = Registry(
        [m for m in DEFAULT_PLUGINS if not m.endswith(".hertz")], entry_points=False, strict=True, disabled=()
    )
    with pytest.raises(granosc.ConfigError) as exc:
        loads(FIG6_TOML, source="g.toml", registry=reg)
    assert (
        str(exc.value) == "g.toml: [grains]: no registered relation gives the mass of one grain (m in kg from rho_s, d)"
    )
