"""``granosc dem deck``: the LAMMPS input of a model's chute flow (issue 11, item 1).

The contact law is checked against hand calculations and against the
equation of motion of one collision integrated numerically; the deck is read
back and its numbers compared with what was asked for; the base is checked
for reproducibility, overlaps and its stated area fraction; every error path
of the command is one line and status 2.  Where LAMMPS (``lmp``) is
installed, a tiny deck runs in it and one collision in LAMMPS itself gives
the restitution the damping was made for.
"""

from __future__ import annotations

import doctest
import itertools
import json
import math
import re
import shutil
import subprocess

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

import granosc
from granosc import cli
from granosc.dem import deck as dk
from granosc.errors import ConfigError, ParameterError
from granosc.units import ReducedUnits

from .conftest import cli_status

#: e recovered by integrating one collision (tight tolerances) against the formula.
RESTITUTION_TOLERANCE = 1e-6
#: The formula and its inverse agree to rounding (a few ulps of exp and log through sqrt).
INVERSE_TOLERANCE = 1e-12
#: LAMMPS's velocity Verlet is first order in the damping: at 50 steps per
#: contact it gives e = 0.5953 for 0.6 (0.8 % low), at 500 steps 0.5995.
VERLET_RESTITUTION_TOLERANCE = 0.01
#: LAMMPS prints the series with 6 significant digits.
PRINTED_DIGITS = 1e-5
#: An angle read back from its gravity vector (deg).
ANGLE_TOLERANCE = 1e-9

LMP = shutil.which("lmp") or shutil.which("lmp_serial") or shutil.which("lmp_stable")
needs_lammps = pytest.mark.skipif(LMP is None, reason="LAMMPS (lmp) is not installed")

#: The fig. 6 grains by hand: d = 0.4 mm, rho_s = 2500 kg/m^3, g = 9.81 m/s^2.
FIG6_MASS = 2500 * math.pi * (0.4e-3) ** 3 / 6  # kg, 8.37758e-8
FIG6_MGD = FIG6_MASS * 9.81 / 0.4e-3  # N/m, 2.05460e-3


@pytest.fixture(scope="module")
def fig6():
    return granosc.scenario_model("fig6")


def small_settings(**changes) -> dk.ChuteSettings:
    """A deck small enough to write (and run) in a test."""
    base = dict(
        angle=19.5, length=4.0, width=4.0, prep_time=0.05, run_time=0.05, sample_interval=0.005, restart_interval=0.025
    )
    return dk.ChuteSettings(**{**base, **changes})


# -- the contact law ----------------------------------------------------------------------------------------


def test_stiffness_convention_by_hand(fig6):
    """The paper's K is per grain deflection: K = 2e5 mg/d is kn = 1e5 m g/d of overlap."""
    units = ReducedUnits(d=0.4e-3, g=9.81, m=FIG6_MASS)
    assert FIG6_MGD == pytest.approx(2.054601595e-3, rel=1e-9)
    K = 2e5 * FIG6_MGD  # 410.920 N/m
    assert dk.dem_normal_stiffness(K, units) == pytest.approx(1e5, rel=1e-12)
    # the model's own K goes through the same mapping
    setup = dk.chute_setup(fig6, dk.ChuteSettings(angle=19.5))
    assert setup.K == pytest.approx(410.920319089545, rel=1e-12)
    assert setup.contact.kn == pytest.approx(1e5, rel=1e-12)
    assert setup.contact.kt == pytest.approx(2 / 7 * 1e5, rel=1e-12)


@pytest.mark.parametrize("K", [0.0, -1.0, math.inf, math.nan, "stiff"])
def test_stiffness_refuses_nonsense(K):
    with pytest.raises(ParameterError, match="K ="):
        dk.dem_normal_stiffness(K, ReducedUnits(d=0.4e-3, g=9.81, m=FIG6_MASS))


def test_damping_by_hand():
    """gamma_n = 2 L w0 / sqrt(pi^2 + L^2), worked out with the numbers written down."""
    L = 0.5108256237659907  # -ln 0.6
    w0 = 447.21359549995793  # sqrt(1e5 / 0.5)
    assert dk.normal_damping(1e5, 0.6) == pytest.approx(2 * L * w0 / math.sqrt(9.869604401089358 + L * L), rel=1e-14)
    assert dk.normal_damping(1e5, 0.6) == pytest.approx(143.5493449, rel=1e-9)
    # Silbert et al.'s kn = 2e5, gamma_n = 50 is their e = 0.88
    assert dk.restitution_of(2e5, 50.0) == pytest.approx(0.883133, abs=1e-6)
    assert dk.contact_duration(2e5, 50.0) == pytest.approx(math.pi / math.sqrt(4e5 - 625.0), rel=1e-14)
    # a perfectly elastic contact has no damping
    assert dk.normal_damping(1e5, 1.0) == 0.0


def collide(kn: float, gamma_n: float, m_eff: float) -> float:
    """e = v_out / v_in of one Hookean collision: m_eff x'' = -kn x - gamma_n m_eff x',
    x the overlap, from x = 0 at the approach speed 1 until the overlap is gone."""

    def rhs(t, y):
        return [y[1], -kn / m_eff * y[0] - gamma_n * y[1]]

    def parted(t, y):
        return y[0]

    parted.terminal, parted.direction = True, -1
    t_c = dk.contact_duration(kn, gamma_n, m_eff)
    sol = solve_ivp(rhs, (0.0, 3 * t_c), [0.0, 1.0], events=parted, rtol=1e-12, atol=1e-15, method="DOP853")
    assert sol.t_events[0].size == 1, "the grains did not part"
    assert sol.t_events[0][0] == pytest.approx(t_c, rel=1e-9)  # the contact lasts t_c
    return -sol.y_events[0][0][1]


@pytest.mark.parametrize("kn, e", [(1e5, 0.6), (1e4, 0.6), (2e5, 0.88), (1e5, 0.1), (1e3, 0.95)])
def test_restitution_recovered_by_integrating_a_collision(kn, e):
    gamma_n = dk.normal_damping(kn, e)
    assert collide(kn, gamma_n, dk.PAIR_EFFECTIVE_MASS) == pytest.approx(e, abs=RESTITUTION_TOLERANCE)


def test_base_restitution_by_integration():
    """Against a frozen grain or the floor m_eff = m: the same gamma_n gives a lower e, as deck.json states."""
    c = dk.contact_parameters(1e5, 0.6)
    e_base = collide(c.kn, c.gamma_n, dk.WALL_EFFECTIVE_MASS)
    assert e_base == pytest.approx(c.base_restitution, abs=RESTITUTION_TOLERANCE)
    assert 0.47 < e_base < 0.49


@settings(max_examples=60, deadline=None)
@given(kn=st.floats(10.0, 1e7), e=st.floats(0.01, 1.0), m_eff=st.floats(0.1, 10.0))
def test_damping_and_restitution_are_inverse(kn, e, m_eff):
    assert dk.restitution_of(kn, dk.normal_damping(kn, e, m_eff), m_eff) == pytest.approx(e, abs=INVERSE_TOLERANCE)


@settings(max_examples=40, deadline=None)
@given(e=st.floats(0.05, 0.99), kn=st.floats(1e3, 1e6))
def test_stiffer_or_more_elastic_means_less_damping_time(e, kn):
    """dt = t_c/50 falls as kn grows (t_c ~ 1/sqrt(kn)); gamma_n grows with kn and falls with e."""
    c, stiffer, bouncier = (
        dk.contact_parameters(kn, e),
        dk.contact_parameters(4 * kn, e),
        dk.contact_parameters(kn, min(0.999, e + 0.01)),
    )
    assert stiffer.timestep == pytest.approx(c.timestep / 2, rel=1e-12)
    assert stiffer.gamma_n == pytest.approx(2 * c.gamma_n, rel=1e-12)
    assert bouncier.gamma_n < c.gamma_n
    assert c.timestep == pytest.approx(c.contact_time / dk.STEPS_PER_CONTACT, rel=1e-15)
    assert c.gamma_t == pytest.approx(c.gamma_n / 2, rel=1e-15)


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: dk.normal_damping(1e5, 0.0), "restitution e = 0 is out of range"),
        (lambda: dk.normal_damping(1e5, 1.5), "restitution e = 1.5 is out of range"),
        (lambda: dk.normal_damping(-1.0, 0.6), "kn = -1"),
        (lambda: dk.contact_duration(1e5, 1e4), "expected gamma_n < 894.4"),
        (lambda: dk.contact_parameters(1e5, 0.6, friction=-0.1), "friction mu = -0.1"),
    ],
)
def test_contact_law_errors(call, match):
    with pytest.raises(ParameterError, match=match):
        call()


# -- the set-up from a model --------------------------------------------------------------------------------


def test_setup_from_fig6(fig6):
    setup = dk.chute_setup(fig6)
    assert setup.angle == pytest.approx(17.5, abs=1e-12)  # the model's phi when no angle is given
    assert setup.depth == 40.0 and setup.nu0 == 0.6 and setup.contact.restitution == 0.6
    assert setup.flow_grains == round(0.6 * 40 * 100 / (math.pi / 6)) == 4584  # the "about 4,600"
    softer = dk.chute_setup(fig6, dk.ChuteSettings(angle=19.5), stiffness="2e4 mg/d", restitution=0.9)
    assert softer.contact.kn == pytest.approx(1e4, rel=1e-12) and softer.contact.restitution == 0.9


def test_setup_errors(fig6):
    with pytest.raises(ParameterError, match="no law has a contact stiffness K"):
        dk.chute_setup(granosc.scenario_model("fig4"))
    with pytest.raises(ParameterError, match="stiffness K = '2 Pa'"):
        dk.chute_setup(fig6, stiffness="2 Pa")
    with pytest.raises(ParameterError, match="restitution e = 2 is out of range"):
        dk.chute_setup(fig6, restitution=2.0)


@pytest.mark.parametrize(
    "changes, match",
    [
        (dict(angle=90.0), "angle = 90 deg is out of range"),
        (dict(angle=0.0), "angle = 0 deg is out of range"),
        (dict(angle=-3.0), "angle = -3 deg is out of range"),
        (dict(angle="19.5"), "angle = '19.5': expected a number, got str"),
        (dict(seed=2**63), "seed = 9223372036854775808 is out of range"),
        (dict(prep_angle=120.0), "prep_angle = 120 deg"),
        (dict(prep_time=0.0), "prep_time = 0"),
        (dict(run_time=-1.0), "run_time = -1"),
        (dict(sample_interval=math.nan), "sample_interval = nan"),
        (dict(width=1.5), "width = 1.5 d is out of range"),
        (dict(seed=-1), "seed = -1"),
        (dict(seed=1.5), "seed = 1.5"),
        (dict(base_area_fraction=0.6), "jamming limit"),
        (dict(loose_fraction=0.7), "loose_fraction = 0.7"),
    ],
)
def test_settings_errors(changes, match):
    with pytest.raises(ParameterError, match=match):
        dk.ChuteSettings(**changes)


# -- the grains ---------------------------------------------------------------------------------------------


def periodic_min_distance(points: np.ndarray, box: np.ndarray) -> float:
    gap = points[:, None, :] - points[None, :, :]
    gap -= box * np.round(gap / box)
    dist = np.sqrt(np.einsum("ijk,ijk->ij", gap, gap))
    return float(dist[~np.eye(len(points), dtype=bool)].min())


BASE_CASES = [(10.0, 10.0, 0.5), (4.0, 4.0, 0.5), (12.0, 7.0, 0.3), (2.0, 2.0, 0.5), (2.5, 9.0, 0.45)]


@pytest.mark.parametrize("length, width, fraction", BASE_CASES)
def test_bumpy_base_has_no_overlap_and_the_stated_area_fraction(length, width, fraction):
    base = dk.bumpy_base(length, width, fraction, np.random.default_rng(5))
    assert len(base) == round(fraction * length * width / (math.pi / 4))
    assert np.all((base >= 0) & (base < [length, width]))
    assert periodic_min_distance(base, np.array([length, width])) >= 1.0


def adsorb_by_brute_force(length, width, fraction, rng):
    """Random sequential adsorption checking every pair, drawing as bumpy_base does."""
    count, box, placed = round(fraction * length * width / (math.pi / 4)), np.array([length, width]), []
    while len(placed) < count:
        for c in rng.random((dk.BASE_BATCH, 2)) * box:
            if len(placed) == count:
                break
            gap = c - np.array(placed).reshape(-1, 2)
            gap -= box * np.round(gap / box)
            if not len(placed) or np.min(np.sum(gap * gap, axis=1)) >= 1.0:
                placed.append(c)
    return np.array(placed)


@pytest.mark.parametrize("length, width, fraction", BASE_CASES)
def test_bumpy_base_is_the_adsorption_of_every_pair(length, width, fraction):
    """The cell grid only speeds the check up: the base is the one every pair's check gives."""
    assert np.array_equal(
        dk.bumpy_base(length, width, fraction, np.random.default_rng(8)),
        adsorb_by_brute_force(length, width, fraction, np.random.default_rng(8)),
    )


def test_bumpy_base_too_dense_is_refused():
    with pytest.raises(ParameterError, match="random adsorption placed"):
        dk.bumpy_base(4.0, 4.0, 0.9, np.random.default_rng(1))


@pytest.mark.parametrize("count, length, width", [(733, 4.0, 4.0), (500, 10.0, 10.0), (37, 3.0, 7.0)])
def test_loose_packing_has_no_overlap(count, length, width):
    xyz = dk.loose_packing(count, length, width, 1.6, 0.3, np.random.default_rng(2))
    assert xyz.shape == (count, 3) and xyz[:, 2].min() >= 1.6
    box = np.array([length, width, 1e9])  # periodic in x and y only
    assert periodic_min_distance(xyz, box) >= 1.0
    # volume fraction of the full layers at most the one asked for
    height = np.ptp(xyz[:, 2]) + 1.0
    assert count * math.pi / 6 / (length * width * height) <= 0.3 * 1.05


# -- the deck, read back ------------------------------------------------------------------------------------


def test_deck_round_trip(tmp_path, fig6):
    setup = dk.chute_setup(fig6, dk.ChuteSettings(angle=19.5, seed=7))
    deck = dk.write_deck(setup, tmp_path / "deck")
    assert [f.name for f in deck.files] == ["in.chute", "grains.data", "deck.json"]
    back = dk.read_deck(tmp_path / "deck" / "in.chute")
    c = setup.contact
    assert (back.kn, back.kt, back.gamma_n, back.gamma_t, back.friction) == (c.kn, c.kt, c.gamma_n, c.gamma_t, 0.5)
    assert back.tangential_damping
    assert back.floor == (c.kn, c.kt, c.gamma_n, c.gamma_t, 0.5, 1.0)  # the floor has the grains' contact law
    assert back.timestep == c.timestep == pytest.approx(c.contact_time / 50, rel=1e-15)
    assert back.angle == pytest.approx(19.5, abs=ANGLE_TOLERANCE)
    assert back.prep_angle == pytest.approx(dk.PREP_ANGLE, abs=ANGLE_TOLERANCE)
    assert back.depth == 40.0 and back.nu0 == 0.6 and back.seed == 7
    assert back.box[:4] == (0.0, 10.0, 0.0, 10.0) and back.box[4] == 0.0
    assert back.flow_grains == deck.flow_grains == 4584 and len(back.base) == deck.base_grains == 64
    assert np.all(back.base[:, 2] == 0.5)  # resting on the floor
    assert back.flow[:, 2].min() >= 1.5 + dk.START_CLEARANCE  # above the base, clear of it
    # the stages end where the settings say, on a sample
    assert back.prep_steps == deck.prep_steps and back.prep_steps % back.sample_every == 0
    assert back.prep_steps * back.timestep == pytest.approx(dk.PREP_TIME, rel=1e-2)
    assert (back.total_steps - back.prep_steps) * back.timestep == pytest.approx(dk.RUN_TIME, rel=1e-3)
    assert back.sample_every * back.timestep == pytest.approx(dk.SAMPLE_INTERVAL, rel=1e-2)
    assert back.restart_every % back.sample_every == 0


def test_deck_runs_in_resumable_segments(tmp_path, fig6):
    """Each segment: its label, a run to an absolute step, a restart file (alternately a and b) and the line
    that says it is written; the resume branch reads a restart file and jumps to the segment's label."""
    deck = dk.write_deck(dk.chute_setup(fig6, small_settings(prep_time=0.04, restart_interval=0.02)), tmp_path)
    text = (tmp_path / "in.chute").read_text()
    back = dk.read_deck(tmp_path)
    assert back.resumable
    ends = back.segment_ends
    assert ends == dk.segment_ends(deck.prep_steps, deck.total_steps, deck.restart_every)
    assert deck.prep_steps in ends and ends[-1] == deck.total_steps and deck.prep_steps % deck.restart_every != 0
    segments = text.split("label           step")[1:]
    assert len(segments) == len(ends)
    for index, (segment, start, end) in enumerate(zip(segments, (0, *ends[:-1]), ends, strict=True)):
        lines = segment.strip().splitlines()
        assert lines[0] == str(start)
        runs = [line for line in lines if line.startswith("run ")]
        assert runs == [f"run             {end} upto"]
        assert f"write_restart   {dk.restart_file(index)}" in lines
        assert lines[-1] == f'print           "granosc-restart {dk.restart_file(index)} {end}"'
        # the contact computes are made again before each segment but the first
        assert ("uncompute       contacts" in lines) == (start > 0)
        # the target inclination from the preparation's end on
        assert ("unfix           tilt" in lines) == (start == deck.prep_steps)
    assert segments[ends.index(deck.prep_steps)].count("write_restart   prepared.restart") == 1
    assert segments[-1].count("write_restart   final.restart") == 1
    for needed in (
        "variable        resume_from index 0",
        "read_restart    ${restart_file}",
        'if "${resume_from} > 0" then "jump SELF step${resume_from}"',
        "atom_modify     sort 0 0.0",
        f'if "${{resume_from}} > {deck.prep_steps}" then "unfix tilt"',
        "file ${series_file}",
        "file ${slabs_file}",
        'format " %.17g"',
    ):
        assert needed in text, needed
    assert "\nrestart " not in text  # no periodic restart command: the segments write them
    meta = json.loads((tmp_path / "deck.json").read_text())
    assert meta["resume"]["segment_ends"] == list(ends)


@settings(max_examples=100, deadline=None)
@given(restart=st.integers(1, 50), prep=st.integers(1, 400), more=st.integers(1, 400))
def test_segment_ends(restart, prep, more):
    total = prep + more
    ends = dk.segment_ends(prep, total, restart)
    assert list(ends) == sorted(set(ends)) and ends[-1] == total and prep in ends
    assert all(e % restart == 0 or e in (prep, total) for e in ends)
    assert max(b - a for a, b in itertools.pairwise((0, *ends))) <= restart  # no segment longer than restart_every


def test_same_seed_same_base_other_seed_other_base(tmp_path, fig6):
    def base(seed, where):
        dk.write_deck(dk.chute_setup(fig6, small_settings(seed=seed)), tmp_path / where)
        return dk.read_deck(tmp_path / where).base

    first, again, other = base(3, "a"), base(3, "b"), base(4, "c")
    assert np.array_equal(first, again)
    assert (tmp_path / "a" / "grains.data").read_bytes() == (tmp_path / "b" / "grains.data").read_bytes()
    assert first.shape != other.shape or not np.allclose(first, other)


def test_deck_json(tmp_path, fig6):
    setup = dk.chute_setup(fig6, small_settings(seed=9))
    dk.write_deck(setup, tmp_path)
    meta = json.loads((tmp_path / "deck.json").read_text())
    assert meta["seed"] == 9 and meta["lammps"]["version"] == dk.LAMMPS_VERSION == "20220106"
    assert meta["si"]["K"] == pytest.approx(410.920319089545, rel=1e-12)
    assert meta["si"]["kn"] == pytest.approx(410.920319089545 / 2, rel=1e-12)  # N/m, the factor 2
    assert meta["reduced"]["kn"] == pytest.approx(1e5, rel=1e-12)
    assert meta["si"]["timestep"] == pytest.approx(setup.contact.timestep * math.sqrt(0.4e-3 / 9.81), rel=1e-12)
    assert "kn = K / (2 m g/d)" in meta["mapping"]["stiffness"]
    assert meta["reduced"]["base_restitution"] == pytest.approx(setup.contact.base_restitution)
    assert meta["outputs"]["series"]["columns"][0] == "step"


def test_deck_refuses_a_directory_of_other_files_unless_forced(tmp_path, fig6):
    (tmp_path / "log.lammps").write_text("a run's log\n")
    setup = dk.chute_setup(fig6, small_settings())
    with pytest.raises(ParameterError, match=re.escape("'log.lammps' is not a file granosc wrote here")):
        dk.write_deck(setup, tmp_path)
    dk.write_deck(setup, tmp_path, force=True)
    dk.write_deck(setup, tmp_path / "again")
    dk.write_deck(setup, tmp_path / "again")  # its own files it may replace


def test_read_deck_errors(tmp_path):
    with pytest.raises(ConfigError, match="no such deck"):
        dk.read_deck(tmp_path / "in.chute")
    (tmp_path / "in.chute").write_text("units lj\npair_style gran/hooke/history 1 1 1 1 0.5 1\n")
    with pytest.raises(ConfigError, match=r"not a deck granosc dem deck wrote .*timestep"):
        dk.read_deck(tmp_path)


def test_module_examples_run():
    result = doctest.testmod(dk, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 30 and result.failed == 0


# -- the command --------------------------------------------------------------------------------------------


def test_cli_writes_a_deck(tmp_path, capsys):
    out = tmp_path / "deck"
    assert (
        cli.main(
            [
                "dem",
                "deck",
                "--scenario",
                "fig6",
                "--angle",
                "20.5",
                "--stiffness",
                "2e4 mg/d",
                "--width",
                "5",
                "--length",
                "6",
                "--seed",
                "2",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    text = capsys.readouterr().out
    assert "kn = 10000 m g/d" in text and "lmp -in in.chute" in text
    back = dk.read_deck(out)
    assert back.angle == pytest.approx(20.5, abs=ANGLE_TOLERANCE) and back.seed == 2
    assert back.box[1] == 6.0 and back.box[3] == 5.0 and back.kn == pytest.approx(1e4, rel=1e-12)


def test_cli_model_file_and_json(tmp_path, capsys):
    model = tmp_path / "shallow.toml"
    model.write_text('[model]\nextends = "fig6"\n[flow]\nH0 = "12 d"\n')
    assert (
        cli.main(
            [
                "dem",
                "deck",
                str(model),
                "--out",
                str(tmp_path / "d"),
                "--prep-time",
                "50",
                "--duration",
                "200",
                "--prep-angle",
                "26",
                "--json",
            ]
        )
        == 0
    )
    data = json.loads(capsys.readouterr().out)
    assert data["reduced"]["depth"] == 12.0 and data["model"]["source"] == str(model)
    back = dk.read_deck(tmp_path / "d")
    assert back.prep_angle == pytest.approx(26.0, abs=ANGLE_TOLERANCE)
    assert back.angle == pytest.approx(17.5, abs=ANGLE_TOLERANCE)  # the model's phi


def status(argv) -> int:
    return cli_status(argv)


@pytest.mark.parametrize(
    "argv, match",
    [
        (["--scenario", "fig6", "--angle", "95"], "angle = 95 deg is out of range; expected 0 < angle < 90 deg"),
        (["--scenario", "fig6", "--angle", "0"], "angle = 0 deg is out of range"),
        (["--scenario", "fig6", "--angle", "-3"], "angle = -3 deg is out of range"),
        (["--scenario", "fig6", "--angle", "nan"], "angle = nan deg is out of range"),
        (["--scenario", "fig6", "--angle", "steep"], "argument --angle: invalid float value"),
        (["--scenario", "fig66"], "unknown scenario 'fig66' (did you mean 'fig6'"),
        (["--scenario", "fig4"], "no law has a contact stiffness K"),
        (["--scenario", "fig6", "--stiffness", "0 mg/d"], "stiffness K"),
        (["--scenario", "fig6", "--restitution", "0"], "restitution e = 0 is out of range"),
        (["--scenario", "fig6", "--width", "1"], "width = 1 d is out of range"),
        ([], "dem deck needs a MODEL.toml (or --scenario NAME)"),
    ],
)
def test_cli_bad_input_is_one_line_and_status_2(tmp_path, capsys, argv, match):
    assert status(["dem", "deck", *argv, "--out", str(tmp_path / "d")]) == 2
    assert not (tmp_path / "d").exists()  # refused before anything is written
    err = capsys.readouterr().err
    assert err.startswith("granosc: error: ") and err.count("\n") == 1, err
    assert match in err


def test_cli_out_that_is_a_file(tmp_path, capsys):
    target = tmp_path / "a-file"
    target.write_text("not a directory\n")
    assert cli.main(["dem", "deck", "--scenario", "fig6", "--out", str(target)]) == 2
    err = capsys.readouterr().err
    assert err == f"granosc: error: {target}: exists and is not a directory; expected an output directory\n"
    assert target.read_text() == "not a directory\n"


def test_cli_missing_model_file_and_action(tmp_path, capsys):
    assert cli.main(["dem", "deck", str(tmp_path / "none.toml"), "--out", str(tmp_path / "d")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no such model file" in err
    assert status(["dem"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "ACTION" in err


# -- in LAMMPS itself (where it is installed) ---------------------------------------------------------------


def run_lammps(directory, deck="in.chute", *args) -> str:
    done = subprocess.run(
        [LMP, "-in", deck, "-log", "log.lammps", *args], cwd=directory, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    return done.stdout


@needs_lammps
def test_lammps_runs_a_tiny_deck(tmp_path):
    """4 d x 4 d x 6 d, a few hundred steps: LAMMPS accepts every command and writes every output."""
    model = tmp_path / "tiny.toml"
    model.write_text('[model]\nextends = "fig6"\n[flow]\nH0 = "6 d"\n')
    setup = dk.chute_setup(granosc.load_model(model), small_settings(), stiffness="2e4 mg/d")
    deck = dk.write_deck(setup, tmp_path / "run")
    assert 100 < deck.total_steps < 1000
    stdout = run_lammps(tmp_path / "run")
    assert "WARNING" not in stdout and "ERROR" not in stdout
    for name in (
        "series.dat",
        "slabs.dat",
        "restart.a",
        "restart.b",
        "prepared.restart",
        "final.restart",
        "log.lammps",
    ):
        assert (tmp_path / "run" / name).stat().st_size > 0, name
    series = np.loadtxt(tmp_path / "run" / "series.dat")
    assert series.shape == (deck.total_steps // deck.sample_every + 1, 1 + len(dk.SERIES_COLUMNS))
    assert np.array_equal(series[:, 0], np.arange(0, deck.total_steps + 1, deck.sample_every))
    assert series[:, 1] == pytest.approx(series[:, 0] * setup.contact.timestep, rel=1e-5)
    # gravity, tilted by 24 deg and then by 19.5 deg: the centre of mass starts at rest and, in free fall
    # (internal contacts only; the column is still above the base), it follows the stages' accelerations
    t = series[:, 1]
    prep = series[:, 0] <= deck.prep_steps
    tp = deck.prep_steps * setup.contact.timestep
    a_prep, a_run = (np.array([math.sin(math.radians(a)), -math.cos(math.radians(a))]) for a in (24.0, 19.5))
    vx = np.where(prep, a_prep[0] * t, a_prep[0] * tp + a_run[0] * (t - tp))
    dz = np.where(
        prep, a_prep[1] * t**2 / 2, a_prep[1] * tp**2 / 2 + a_prep[1] * tp * (t - tp) + a_run[1] * (t - tp) ** 2 / 2
    )
    assert series[:, 3] == pytest.approx(vx, rel=PRINTED_DIGITS, abs=1e-15 + PRINTED_DIGITS * vx.max())
    assert series[:, 2] - series[0, 2] == pytest.approx(dz, abs=PRINTED_DIGITS * series[0, 2])
    # the initial kinetic energy per grain is 3/2 of the spread squared
    assert series[0, 4] == pytest.approx(1.5 * dk.INITIAL_VELOCITY_SPREAD**2, rel=0.15)
    # slabs: number density of the flowing grains below the slabs' top, each counted once in a sample
    # (at the start the loose column reaches above the top, 1.5 (H0 + 1) d; the settled layer does not)
    text = (tmp_path / "run" / "slabs.dat").read_text().splitlines()
    first = next(i for i, line in enumerate(text) if not line.startswith("#"))
    step, chunks, count = (int(v) for v in text[first].split())
    assert step == 0 and chunks == math.ceil(dk.SLAB_HEADROOM * (6 + 1))
    below = np.sum(dk.read_deck(tmp_path / "run").flow[:, 2] < chunks * dk.SLAB_WIDTH)
    assert count == below
    rows = np.array([line.split() for line in text[first + 1 : first + 1 + chunks]], dtype=float)
    nu = math.pi / 6 * rows[:, 3]  # the volume fraction of each slab, as the module says
    assert np.all((nu >= 0) & (nu < 0.75))
    assert rows[:, 3].sum() * 4.0 * 4.0 * dk.SLAB_WIDTH == pytest.approx(count)


@needs_lammps
@pytest.mark.parametrize("frozen", [False, True])
def test_lammps_gives_the_restitution(tmp_path, frozen):
    """One collision in LAMMPS with the deck's contact law, timestep and m_eff rules."""
    c = dk.contact_parameters(1e5, 0.6)
    other = 2 if frozen else 1
    (tmp_path / "in.collide").write_text(f"""\
units lj
atom_style sphere
atom_modify map array
boundary p p p
newton off
comm_modify vel yes
region box block -5 5 -5 5 -5 5
create_box 2 box
create_atoms 1 single -0.75 0 0
create_atoms {other} single 0.75 0 0
set group all diameter 1.0
set group all density {dk.UNIT_DENSITY!r}
group mover id 1
group frozen type 2
group free type 1
velocity mover set 1.0 0 0
pair_style gran/hooke/history {c.kn!r} {c.kt!r} {c.gamma_n!r} {c.gamma_t!r} {c.friction!r} 1
pair_coeff * *
timestep {c.timestep!r}
fix move free nve/sphere
fix hold frozen freeze
run {round(1.0 / c.timestep)}
variable v1 equal vx[1]
variable v2 equal vx[2]
print "VELOCITIES ${{v1}} ${{v2}}"
""")
    stdout = run_lammps(tmp_path, "in.collide")
    v1, v2 = (float(v) for v in next(line for line in stdout.splitlines() if line.startswith("VELOCITIES")).split()[1:])
    target = c.base_restitution if frozen else c.restitution
    assert v2 - v1 == pytest.approx(target, rel=VERLET_RESTITUTION_TOLERANCE)
