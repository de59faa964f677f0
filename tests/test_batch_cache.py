"""The array engine's compiled models in the on-disk cache (issue 10, item 5):
a second compilation of the same model takes no derivative, and a law whose
formula changed under the same name is never served a stale entry."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest
import sympy as sp

import granosc
from granosc import symbols
from granosc.analysis.parametric import ParametricModel
from granosc.numeric import batch_compile
from granosc.numeric.batch import batch_orbits
from granosc.testing import registered


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    """A cache of this test's own, so that counting its entries means something."""
    monkeypatch.setenv("GRANOSC_CACHE_DIR", str(tmp_path))
    return tmp_path / batch_compile.CACHE_NAMESPACE


def entries(cache_dir) -> list:
    return sorted(cache_dir.glob("*.json")) if cache_dir.exists() else []


def compiled_again(monkeypatch, model, names):
    """The batch model of ``model`` with ``names`` free, from a new ParametricModel
    whose compilation must not compile."""

    def refused(*args, **kwargs):
        raise AssertionError("compiled again: the cache was not used")

    with monkeypatch.context() as mp:
        mp.setattr(batch_compile, "_compile", refused)
        return ParametricModel(model, names).batch


@pytest.mark.parametrize("names", [["linear_contact.K"], ["linear_contact.K", "nu0"]])
def test_a_second_compilation_reads_the_cache_and_gives_the_same_bits(monkeypatch, cache_dir, names):
    fig6 = granosc.scenario_model("fig6")
    first = ParametricModel(fig6.model, names).batch
    assert len(entries(cache_dir)) == 1
    again = compiled_again(monkeypatch, fig6.model, names)
    K = np.geomspace(20.0, 2e4, 40)
    values = [K] if len(names) == 1 else [K, np.full(len(K), 0.6)]
    start = np.full(len(K), fig6.initial.nu)
    a, b = batch_orbits(first, values, start), batch_orbits(again, values, start)
    assert np.array_equal(a.period, b.period) and np.array_equal(a.nu_max, b.nu_max)
    assert np.all(a.deferred == 0)


def test_a_corrupt_or_foreign_entry_is_compiled_again(cache_dir):
    fig6 = granosc.scenario_model("fig6")
    reference = ParametricModel(fig6.model, ["linear_contact.K"]).batch
    (entry,) = entries(cache_dir)
    for text in ("{not json", json.dumps({"format": 1, "key": "another", "files": [], "value": {}})):
        entry.write_text(text)
        bm = ParametricModel(fig6.model, ["linear_contact.K"]).batch
        K = np.array([41.0, 4109.0])
        assert np.array_equal(
            batch_orbits(bm, [K], np.full(2, fig6.initial.nu)).period,
            batch_orbits(reference, [K], np.full(2, fig6.initial.nu)).period,
        )
    # a well-formed entry of the right key whose value is of another shape: a miss, not an error
    data = json.loads(entries(cache_dir)[0].read_text())
    data["value"] = {"branches": "nonsense"}
    entries(cache_dir)[0].write_text(json.dumps(data))
    assert ParametricModel(fig6.model, ["linear_contact.K"]).batch is not None


def _wall(factor: float):
    """A contact law ``wall`` of stiffness ``factor K`` past ``nu_w`` (Pa): the
    same name and parameters, another formula for each factor."""
    K = granosc.Parameter("K", "N/m", "stiffness", default=1e4, lower=0.0)
    nu_w = granosc.Parameter("nu_w", "1", "onset", default=0.62, lower=0.5, upper=0.7)

    def pressure(K, nu_w):
        return sp.Piecewise((0, symbols.nu < nu_w), (factor * K * (symbols.nu - nu_w) / symbols.d, True))

    class Plugin:
        @granosc.hookimpl
        def granosc_register_laws(self, register):
            register(granosc.LawSpec(name="wall", summary="test wall", parameters=(K, nu_w), pressure=pressure))

    return Plugin()


def test_a_law_whose_formula_changed_under_the_same_name_is_not_served_the_old_entry(cache_dir):
    fig4 = granosc.scenario_model("fig4")
    K = np.geomspace(1e3, 1e5, 9)
    periods = []
    for factor in (1.0, 2.0):
        with registered(_wall(factor), "wall"):
            model = fig4.model.with_laws(fig4.model.laws + (granosc.law("wall", K=1e4, nu_w=0.62),))
            bm = ParametricModel(model, ["wall.K"]).batch
            start = np.full(len(K), 0.63)
            periods.append(batch_orbits(bm, [K], start).period)
            # the same numbers as a compilation that never saw the cache
            os.environ["GRANOSC_NO_CACHE"] = "1"
            try:
                fresh = ParametricModel(model, ["wall.K"]).batch
            finally:
                del os.environ["GRANOSC_NO_CACHE"]
            assert np.array_equal(batch_orbits(fresh, [K], start).period, periods[-1], equal_nan=True)
    assert len(entries(cache_dir)) == 2
    # twice the stiffness: the contact's part of the orbit is stiffer, every period shorter
    assert np.all(periods[1][:-1] < periods[0][:-1])
