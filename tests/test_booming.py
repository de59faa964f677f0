"""The paper's conclusion: bulk Hertz stiffness gives frequencies far above booming."""

from __future__ import annotations

import json
import math

import pytest

import granosc
from granosc.analysis.booming import booming, chain_frequency
from granosc.io.modelfile import loads


@pytest.fixture(scope="module")
def quartz():
    mf = granosc.scenario_model("booming_quartz")
    return mf, booming(mf)


def test_quartz_hertz_stiffness_by_hand(quartz):
    _mf, b = quartz
    d, nu0 = 0.4e-3, 0.6
    p0 = 0.5 * 40 * d * 2650 * nu0 * 9.81 * math.cos(math.radians(17.5))
    M = 2 / (9 * math.sqrt(3)) * 44e9 * d**2 / (1 - 0.08)
    K = 9 * M / d * (math.pi * d**2 * p0 / (4 * nu0 * M)) ** (1 / 3)
    assert b.p0 == pytest.approx(p0, rel=1e-12)
    assert b.hertz_stiffness == pytest.approx(K, rel=1e-12)
    m = 2650 * math.pi * d**3 / 6
    assert b.hertz_stiffness_mg_d == pytest.approx(K / (m * 9.81 / d), rel=1e-12)


def test_paper_conclusion_and_feedback(quartz):
    mf, b = quartz
    low, high = b.band_hz
    assert (low, high) == (70.0, 110.0)
    # bulk Hertz contacts: far above the booming band
    assert b.chain_frequency_hz > 10 * high and not b.in_band
    # the stiffness that lands in the band, fed back, lands in it
    assert low <= b.target_check_hz <= high
    assert b.target_check_hz == pytest.approx(b.target_hz, rel=1e-9)
    assert b.needed_stiffness_mg_d[0] < b.target_stiffness_mg_d < b.needed_stiffness_mg_d[1]
    model = mf.model.with_parameter("linear_contact.K", b.needed_stiffness[0])
    assert chain_frequency(model) == pytest.approx(low, rel=1e-9)
    # far softer than bulk: surface layers would be needed (paper's conclusion)
    assert b.hertz_stiffness_mg_d / b.needed_stiffness_mg_d[1] > 100


def test_chain_frequency_is_the_linear_contact_centre(quartz):
    mf, _ = quartz
    centre = next(e for e in mf.model.equilibria().equilibria if "linear_contact" in e.branch)
    assert chain_frequency(mf.model) == centre.frequency_hz
    assert centre.kind == "centre"


def test_booming_command(run_cli, write_model):
    status, out, err = run_cli("booming")
    assert status == 0, err
    assert "2.981e+07 mg/d" in out and "above it" in out and "fed back" in out
    softer = '[model]\nextends = "booming_quartz"\n\n[booming]\nG = "0.3 GPa"\n'
    status, out, err = run_cli("booming", write_model(softer), "--json")
    assert status == 0, err
    data = json.loads(out)
    assert data["hertz_stiffness_mg_d"] < 2.981e7 and data["in_band"] in (True, False)


@pytest.mark.parametrize(
    "table, fragment",
    [
        ('[booming]\nG = "44 GPa"\npsi = 0.08\ncontacts = 4\n', "'band' is missing"),
        ('[booming]\nG = "44 GPa"\npsi = 0.7\ncontacts = 4\nband = ["70 Hz", "110 Hz"]\n', "psi = 0.7"),
        ('[booming]\nG = "44 GPa"\npsi = 0.08\ncontacts = 4\nband = ["110 Hz", "70 Hz"]\n', "low < high"),
        ('[booming]\nG = "44 GPa"\npsi = 0.08\ncontacts = 4\nband = ["70 mm", "110 Hz"]\n', "frequency"),
        ('[booming]\nG = "44 GPa"\npsi = 0.08\ncontacts = 4\nband = [70]\n', "two frequencies"),
        ('[booming]\nG = "44 GPa"\npsi = 0.08\nk = 4\nband = ["70 Hz", "110 Hz"]\n', "unknown key 'k'"),
    ],
)
def test_bad_booming_tables(table, fragment):
    with pytest.raises(granosc.ConfigError) as exc:
        loads('[model]\nextends = "fig6"\n\n' + table, source="g.toml")
    assert fragment in str(exc.value) and "[booming]" in str(exc.value)


def test_booming_needs_its_table(run_cli):
    status, _, err = run_cli("booming", "--scenario", "fig6")
    assert status == 2 and "no [booming] table" in err
