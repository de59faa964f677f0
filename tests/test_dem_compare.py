"""``granosc dem compare`` and ``granosc fit``: a DEM run beside the model, and the model fitted to runs
(issue 11, item 4).

Decks are written by :mod:`granosc.dem.deck` (fig. 6's grains at 19.5 and
20.5 deg, ``K = 4e4 mg/d`` as the real runs), with synthetic ``series.dat``
and ``slabs.dat`` in LAMMPS's formats whose band line has a chosen frequency
and amplitude.  The model's side is computed here again through the public
API (``Model.with_layer``, ``with_parameter``, :func:`granosc.orbit`), not
through the module under test.  No LAMMPS run here.
"""

from __future__ import annotations

import doctest
import functools
import json
import math
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import granosc
from granosc import cli
from granosc.dem import compare as cmp
from granosc.dem import deck as dk
from granosc.dem import fit as fit_module
from granosc.errors import ConfigError, ParameterError, UnknownNameError

from .conftest import cli_status

#: Samples at the target inclination in a synthetic run (0.1 sqrt(d/g) each).
STAGE_SAMPLES = 2000
#: A recovered frequency or fitted value more than this many standard errors from the truth is wrong.
COVERAGE = 4.0
#: The deck's stiffness (the model's K; kn = 2e4 m g/d), as the real runs'.
STIFFNESS = "4e4 mg/d"


def _g(x: float) -> str:
    return f"{x:.6g}"  # LAMMPS's default format of fix ave/time and ave/chunk


def write_deck(where, angle: float):
    settings = dk.ChuteSettings(angle=angle, length=4.0, width=4.0, prep_time=20.0, run_time=200.0)
    dk.write_deck(dk.chute_setup(granosc.scenario_model("fig6"), settings, stiffness=STIFFNESS), where)
    return where


def write_run(directory, frequency: float, amplitude: float, *, seed: int = 1, noise: float | None = None) -> None:
    """Synthetic series.dat and slabs.dat for the deck in ``directory``: a line of ``frequency`` (sqrt(g/d)) and
    amplitude ``amplitude`` in the band's slabs (33-35 d) over noise of ``noise`` (default amplitude/20); with
    ``amplitude = 0`` noise alone (``noise`` then needed)."""
    meta = json.loads((directory / "deck.json").read_text())
    dt, every, prep = meta["reduced"]["timestep"], meta["steps"]["sample_every"], meta["steps"]["prep_end"]
    noise = amplitude / 20 if noise is None else noise
    rng = np.random.default_rng(seed)
    steps = np.arange(prep // every + STAGE_SAMPLES) * every
    t = steps * dt
    wave = np.sin(2 * np.pi * frequency * t + 0.3)
    z = 20.0 + 0.05 * wave + rng.normal(0, 0.02, t.size)
    vx = 2.0 + rng.normal(0, 0.02, t.size)
    rows = [
        f"{s} {_g(a)} {_g(b)} {_g(c)} {_g(0.5 * c * c)} {_g(0.03)} {_g(3.4)}"
        for s, a, b, c in zip(steps, t, z, vx, strict=True)
    ]
    (directory / "series.dat").write_text(
        "# Time-averaged data for fix series\n# TimeStep v_t v_zcm v_vx v_ke v_erot c_coord\n" + "\n".join(rows) + "\n"
    )
    chunks = 36
    coords = np.arange(chunks) + 0.5
    nu = np.where(coords > 30, 0.58, 0.0)  # a few full slabs about the band, the rest empty (not analysed)
    band = (coords > 33) & (coords < 35)
    area = meta["reduced"]["length"] * meta["reduced"]["width"]
    blocks = [
        "# Chunk-averaged data for fix slabs and group flow",
        "# Timestep Number-of-chunks Total-count",
        "# Chunk Coord1 Ncount density/number vx",
    ]
    for i, s in enumerate(steps):
        this = nu + np.where(band, amplitude * wave[i], 0.0) + np.where(nu > 0, rng.normal(0, noise, chunks), 0.0)
        density = this / (math.pi / 6)
        count = density * area
        blocks.append(f"{s} {chunks} {_g(count.sum())}")
        blocks += [f"  {c + 1} {_g(coords[c])} {_g(count[c])} {_g(density[c])} {_g(vx[i])}" for c in range(chunks)]
    (directory / "slabs.dat").write_text("\n".join(blocks) + "\n")


def model_at(angle: float, name: str = "fig6", **values):
    """The scenario's model at a deck's angle and stiffness, by the public API alone."""
    mf = granosc.scenario_model(name)
    model = mf.model.with_layer(phi=math.radians(angle)).with_parameter("linear_contact.K", 4e4 * mf.units.stiffness)
    for key, value in values.items():
        model = model.with_parameter(key, value)
    return mf, model


def own_orbit(angle: float, name: str = "fig6", **values):
    """The orbit ``granosc run`` gives (the exact one from the file's start), at the deck's conditions."""
    mf, model = model_at(angle, name, **values)
    return granosc.orbit(model, *mf.start(model))


@pytest.fixture(scope="module")
def deck19(tmp_path_factory):
    return write_deck(tmp_path_factory.mktemp("a19.5"), 19.5)


@pytest.fixture(scope="module")
def own_run(tmp_path_factory):
    """A run at 19.5 deg whose line is the fig6 model's own prediction there, and its comparison."""
    where = write_deck(tmp_path_factory.mktemp("own"), 19.5)
    o = own_orbit(19.5)
    write_run(where, o.frequency_reduced, o.amplitude)
    fig6 = granosc.scenario_model("fig6")
    return where, o, cmp.compare_run(where, [fig6, granosc.scenario_model("fig6_literal")])


@pytest.fixture(scope="module")
def fast_run(tmp_path_factory):
    """The same with three times the model's frequency."""
    where = write_deck(tmp_path_factory.mktemp("fast"), 19.5)
    o = own_orbit(19.5)
    write_run(where, 3 * o.frequency_reduced, o.amplitude)
    return where, o, cmp.compare_run(where, [granosc.scenario_model("fig6")])


# -- the deck's conditions ----------------------------------------------------------------------------------------


def test_deck_conditions_and_the_stiffness_convention(deck19):
    c = cmp.deck_conditions(deck19)
    u = c.units
    assert c.angle == 19.5 and c.H0 == pytest.approx(0.016, rel=1e-12) and c.restitution == 0.6
    assert c.K / u.stiffness == pytest.approx(4e4, rel=1e-12)
    assert c.kn == pytest.approx(2e4, rel=1e-12)  # K = 2 kn, by hand
    assert dk.dem_normal_stiffness(c.K, u) == pytest.approx(c.kn, rel=1e-12)


def test_a_deck_json_whose_K_is_not_the_decks_kn(tmp_path, deck19):
    where = tmp_path / "bad"
    where.mkdir()
    for name in ("in.chute", "grains.data"):
        (where / name).write_bytes((deck19 / name).read_bytes())
    meta = json.loads((deck19 / "deck.json").read_text())
    meta["si"]["K"] *= 2  # as if the deck had been written with kn = K, not K/2
    (where / "deck.json").write_text(json.dumps(meta))
    with pytest.raises(ConfigError, match=r"maps to kn = 40000 m g/d \(K = 2 kn\), in.chute has kn = 20000"):
        cmp.deck_conditions(where)


def test_the_model_at_the_decks_conditions(deck19):
    c = cmp.deck_conditions(deck19)
    model, changes = cmp.model_at_deck(granosc.scenario_model("fig6"), c)
    assert set(changes) == {"phi", "linear_contact.K"}
    assert changes["phi"] == (pytest.approx(17.5), 19.5)
    assert math.degrees(model.number("phi")) == pytest.approx(19.5, rel=1e-12)
    assert float(model.quantity("K").value(model)) == pytest.approx(c.K, rel=1e-12)
    # the angle moves T0 (Jenkins-Berzi's tan^9), so it is not the file's model
    assert model.number("T0") > 1.5 * granosc.scenario_model("fig6").model.number("T0")
    # a contracted reading keeps its contraction, with the rule seeing the deck's K
    contracted, _ = cmp.model_at_deck(granosc.scenario_model("fig6_contracted"), c)
    assert contracted.contraction.scale == pytest.approx((4e4 / 2e5) ** -0.3, rel=1e-12)


# -- compare ---------------------------------------------------------------------------------------------------------


def test_the_models_own_frequency_agrees(own_run):
    _where, o, result = own_run
    ln = result.line
    assert ln.significant
    assert abs(ln.frequency - o.frequency_reduced) <= COVERAGE * ln.uncertainty
    fig6 = result.readings[0]
    a, b, c = (fig6.prediction(k) for k in ("start", "amplitude", "linear"))
    # (a) is granosc run's orbit, computed here through the public API
    assert a.frequency_hz == pytest.approx(o.frequency_hz, rel=1e-12)
    assert a.frequency == pytest.approx(o.frequency_reduced, rel=1e-12) and a.amplitude == o.amplitude
    assert a.agreement == cmp.Agreement.AGREES
    assert b.frequency is not None and b.agreement == cmp.Agreement.AGREES
    assert fig6.verdict == cmp.Agreement.AGREES and fig6.basis == "amplitude"
    assert c.frequency_hz > b.frequency_hz  # the chains' stiff side: the linear frequency is above the orbit's


def test_three_times_the_frequency_does_not_agree(fast_run):
    _where, o, result = fast_run
    assert result.line.significant
    assert abs(result.line.frequency - 3 * o.frequency_reduced) <= COVERAGE * result.line.uncertainty
    fig6 = result.readings[0]
    assert fig6.prediction("start").agreement == cmp.Agreement.DISAGREES
    assert fig6.prediction("start").ratio == pytest.approx(1 / 3, rel=0.05)
    assert fig6.verdict == cmp.Agreement.DISAGREES


def test_the_criterion_is_the_stated_one(own_run):
    _where, o, result = own_run
    ln = result.line
    bound = cmp.FREQUENCY_SIGMAS * ln.uncertainty + cmp.MODEL_TOLERANCE * o.frequency_reduced
    assert cmp._agreement(ln.frequency + 0.999 * bound, ln.frequency, ln.uncertainty) == cmp.Agreement.AGREES
    assert (
        cmp._agreement(o.frequency_reduced, o.frequency_reduced + 1.01 * bound, ln.uncertainty)
        == cmp.Agreement.DISAGREES
    )


@pytest.mark.parametrize("reading", [0, 1])
def test_the_amplitude_matched_orbit_is_granoscs_orbit(own_run, reading):
    _where, _o, result = own_run
    r = result.readings[reading]
    b = r.prediction("amplitude")
    _, model = model_at(19.5, r.name)
    direct = granosc.orbit(model, b.start)
    assert direct.amplitude == pytest.approx(result.line.amplitude, rel=1e-8)
    assert direct.frequency_hz == pytest.approx(b.frequency_hz, rel=1e-12)
    assert direct.nu_min < r.centre < direct.nu_max
    centres = [e for e in model.equilibria().equilibria if str(e.kind) == "centre"]
    assert r.centre in [float(e.nu) for e in centres]
    # nothing but the centre inside the orbit: it is an orbit of the centre's own well
    assert all(
        not direct.nu_min < float(e.nu) < direct.nu_max
        for e in model.equilibria().equilibria
        if float(e.nu) != r.centre
    )
    assert r.prediction("linear").frequency_hz == pytest.approx(
        next(float(e.frequency_hz) for e in centres if float(e.nu) == r.centre), rel=1e-12
    )


@pytest.mark.parametrize("amplitude", [1e-3, 5e-3, 2e-2])
def test_amplitude_orbit_on_the_literal_reading(amplitude):
    _, model = model_at(19.5, "fig6_literal")
    o, start, _largest = cmp.amplitude_orbit(model, 0.566, amplitude)
    assert o.amplitude == pytest.approx(amplitude, rel=1e-8) and start > 0.566
    assert granosc.orbit(model, start).period == pytest.approx(o.period, rel=1e-12)
    small = granosc.orbit(model, 0.566 + 1e-6)
    if o.edges_inside:  # the orbit reaches the chains: stiffer than the cubic's linear frequency
        assert o.nu_max > o.edges_inside[0] and o.frequency_hz > small.frequency_hz
    else:  # the cubic alone softens: larger orbits are slower
        assert o.frequency_hz < small.frequency_hz


@functools.lru_cache(maxsize=1)
def _adopted_at_19_5():
    _, model = model_at(19.5)
    centre = next(float(e.nu) for e in model.equilibria().equilibria if str(e.kind) == "centre" and e.nu > 0.6)
    return model, centre, cmp.amplitude_orbit(model, centre, 1.0)[2]


@settings(max_examples=8, deadline=None)
@given(fraction=st.floats(min_value=0.01, max_value=0.99))
def test_every_amplitude_of_the_well_has_its_orbit(fraction):
    """For any amplitude below the well's largest, the orbit found has it and stays between the saddle nu_b
    and the physical range's top (the centre's neighbours)."""
    model, centre, largest = _adopted_at_19_5()
    o, start, again = cmp.amplitude_orbit(model, centre, fraction * largest)
    assert again == pytest.approx(largest, rel=1e-2)  # each side's bisection stops where the separatrix is resolved
    assert o.amplitude == pytest.approx(fraction * largest, rel=1e-8)
    assert 0.6 < o.nu_min < centre < o.nu_max and start in (pytest.approx(o.nu_min), pytest.approx(o.nu_max))


def test_an_amplitude_beyond_the_centres_well(deck19):
    """Under the adopted reading the chains' centre sits just past the saddle nu_b: its well holds only
    small orbits, and a larger amplitude has no orbit about it (the report says how large they go)."""
    _, model = model_at(19.5)
    centre = next(float(e.nu) for e in model.equilibria().equilibria if str(e.kind) == "centre" and e.nu > 0.6)
    o, start, largest = cmp.amplitude_orbit(model, centre, 5e-3)
    assert o is None and start is None and 1e-4 < largest < 5e-3
    o, start, _ = cmp.amplitude_orbit(model, centre, 0.9 * largest)
    assert o.amplitude == pytest.approx(0.9 * largest, rel=1e-8) and o.nu_min > 0.6


def test_json_and_every_reading_by_default(own_run, capsys):
    where, _o, _ = own_run
    assert cli.main(["dem", "compare", str(where), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    names = [r["name"] for r in data["readings"]]
    assert names == [mf.name for mf in cmp.fig6_readings()]
    assert {"fig6", "fig6_literal", "fig6_literal_near", "fig6_contracted", "fig6_literal_contracted"} == set(names)
    assert data["dem"]["significant"] and data["readings"][0]["verdict"] == "agrees"
    assert data["frequency_sigmas"] == cmp.FREQUENCY_SIGMAS and data["model_tolerance"] == cmp.MODEL_TOLERANCE
    assert data["conditions"]["K_mg_d"] == pytest.approx(4e4)


def test_cli_text_says_agrees_and_does_not_agree(own_run, fast_run, capsys):
    assert cli.main(["dem", "compare", str(own_run[0]), "--scenario", "fig6"]) == 0
    out = capsys.readouterr().out
    assert "DEM: nu(33-35 d): line at " in out and "verdict: fig6 agrees with the DEM (by (b))" in out
    assert "changed: phi 17.5 -> 19.5 deg, linear_contact.K 200000 -> 40000 m g/d" in out
    assert cli.main(["dem", "compare", str(fast_run[0]), "--scenario", "fig6"]) == 0
    assert "verdict: fig6 does not agree with the DEM" in capsys.readouterr().out


# -- fit ---------------------------------------------------------------------------------------------------------------

#: The value the synthetic runs of the fit are made at (the model's own is 0.636).
TRUE_NU_RCP = 0.62


@pytest.fixture(scope="module")
def fit_runs(tmp_path_factory):
    """Runs at 19.5 and 20.5 deg made from the fig6 model itself with cubic.nu_rcp = TRUE_NU_RCP."""
    dirs = []
    for i, angle in enumerate((19.5, 20.5)):
        where = write_deck(tmp_path_factory.mktemp(f"fit{angle}"), angle)
        o = own_orbit(angle, **{"cubic.nu_rcp": TRUE_NU_RCP})
        write_run(where, o.frequency_reduced, o.amplitude, seed=10 + i)
        dirs.append(where)
    return dirs


def test_fit_recovers_a_known_value(fit_runs):
    result = fit_module.fit_runs(fit_runs, granosc.scenario_model("fig6"), ["nu_rcp"], amplitudes=False)
    assert result.converged and result.data == 2 and result.dof == 1 and not result.exactly_determined
    p = result.parameters[0]
    assert (
        p.name == "cubic.nu_rcp"
        and p.initial == pytest.approx(0.636)
        and (p.lower, p.upper) == pytest.approx((0.55, 0.66), abs=1e-8)
    )
    assert p.uncertainty is not None and p.uncertainty > 0 and p.measurement_uncertainty > 0 and not p.at_bound
    assert abs(p.value - TRUE_NU_RCP) <= COVERAGE * p.uncertainty
    assert abs(p.value - p.initial) > 10 * p.uncertainty  # it moved: the test can fail
    assert [r.quantity for r in result.residuals] == ["frequency", "frequency"]
    for r in result.residuals:
        assert r.residual == pytest.approx((r.model - r.measured) / r.sigma, rel=1e-12)
    assert "finite differences of the model's exact orbit" in result.sensitivities
    assert json.dumps(result.to_dict(), allow_nan=False)


def test_fit_exactly_determined_gives_no_uncertainty(fit_runs, capsys):
    assert cli.main(["fit", str(fit_runs[0]), "--free", "cubic.nu_rcp", "--frequencies-only"]) == 0
    out = capsys.readouterr().out
    assert "to 1 datum" in out and "exactly determined: no uncertainty" in out
    assert cli.main(["fit", str(fit_runs[0]), "--free", "cubic.nu_rcp", "--frequencies-only", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["exactly_determined"] and data["parameters"][0]["uncertainty"] is None
    # one frequency, one parameter: the model's frequency is the measured one
    assert data["residuals"][0]["residual"] == pytest.approx(0.0, abs=1e-3)


def test_fit_free_names(deck19):
    fig6 = granosc.scenario_model("fig6")
    with pytest.raises(UnknownNameError, match=r"unknown quantity to fit 'nu_rcpp' \(did you mean 'cubic.nu_rcp'\?\)"):
        fit_module._free_quantity(fig6.model, "nu_rcpp")
    with pytest.raises(
        ParameterError, match=re.escape("cubic.C1 is derived by the cubic law's 'calibrated' construction")
    ):
        fit_module._free_quantity(fig6.model, "C1")
    beta = fit_module._free_quantity(granosc.scenario_model("fig6_contracted").model, "beta")
    assert beta.name == "contraction.beta" and beta.contraction and beta.initial == 0.3 and beta.lower == 0.0
    model = fit_module._with_free(granosc.scenario_model("fig6_contracted").model, [beta], [0.5])
    assert model.contraction.rule.inputs[-1] == ("beta", 0.5)
    assert model.contraction.scale == pytest.approx(1.0)  # K = K_ref in the file's model: no contraction whatever beta


# -- every error path: one line, status 2 ------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def noise_run(tmp_path_factory):
    where = write_deck(tmp_path_factory.mktemp("noise"), 20.5)
    write_run(where, 0.2, 0.0, noise=1e-3)
    return where


def run(argv, capsys) -> tuple[int, str, str]:
    status = cli_status(argv)
    out, err = capsys.readouterr()
    return status, out, err


def test_compare_without_a_line_prints_the_model_then_fails(noise_run, capsys):
    status, out, err = run(["dem", "compare", str(noise_run), "--scenario", "fig6"], capsys)
    assert status == 2
    assert "no significant line" in out and "(a) from the model's start: 23.5" in out
    assert "verdict: fig6: the DEM has no line to compare with" in out
    assert err.count("\n") == 1 and err.startswith("granosc: error: ") and "no significant line" in err


@pytest.mark.parametrize(
    "argv, match",
    [
        (["dem", "compare", "{missing}"], "no such directory; expected a deck granosc dem deck wrote"),
        (["dem", "compare", "{deck}"], "no series.dat yet"),
        (
            ["dem", "compare", "{own}", "--model", "x.toml", "--scenario", "fig6"],
            "give --model or --scenario, not both",
        ),
        (["fit", "{missing}", "--free", "nu_rcp"], "no such directory"),
        (
            ["fit", "{noise}", "--free", "nu_rcp"],
            "has no significant line in nu(33-35 d); a fit needs one in every run",
        ),
        (["fit", "{own}", "--free", "nu_rcpp"], "unknown quantity to fit 'nu_rcpp' (did you mean 'cubic.nu_rcp'?)"),
        (["fit", "{own}", "--free", "C1"], "cubic.C1 is derived"),
        (["fit", "{own}", "--free", "nu_rcp", "nu_star", "--frequencies-only"], "1 data for 2 free quantities"),
        (
            ["fit", "{own}", "{fast}", "--free", "nu_rcp", "--frequencies-only", "--max-evaluations", "1"],
            "fit did not converge after 1 evaluations",
        ),
        (["fit", "{own}", "--free", "nu_rcp", "nu_rcp"], "a quantity named twice"),
    ],
)
def test_errors_are_one_line_and_status_2(argv, match, tmp_path, deck19, own_run, fast_run, noise_run, capsys):
    names = {
        "missing": tmp_path / "nothing",
        "deck": deck19,
        "own": own_run[0],
        "fast": fast_run[0],
        "noise": noise_run,
    }
    status, _out, err = run([a.format(**names) for a in argv], capsys)
    assert status == 2, err
    assert err.count("\n") == 1 and err.startswith("granosc: error: ") and match in err, err


@pytest.mark.parametrize("module", [cmp, fit_module], ids=["compare", "fit"])
def test_the_examples_in_the_docstrings_run(module):
    failures, tried = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert tried > 5 and failures == 0
