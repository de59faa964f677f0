"""What the figures show, inspected on the matplotlib Figure the ``figure_*``
functions build: equilibria and law edges where the analysis puts them, the
chain-region zoom, axes that show a tiny (contracted) orbit, mathtext legends,
and the warning of an orbit outside the range where the model describes a
granular layer (in the figure and in ``summary.md``/``summary.json``)."""

from __future__ import annotations

import dataclasses
import math
import os
import subprocess
import sys

import matplotlib.figure
import numpy as np
import pytest

import granosc
from granosc.analysis.experiment import run_experiment
from granosc.analysis.oscillator import solve
from granosc.analysis.validity import RangeIssue, experiment_warnings, range_warnings
from granosc.numeric.compile import compiled
from granosc.output.plot import (
    NEAR_SPANS,
    figure_eos,
    figure_experiment,
    figure_trajectory,
    plot_eos,
    plot_experiment,
    plot_trajectory,
    tex_label,
    tex_name,
)
from granosc.output.reproduce import experiment_summary, summary_markdown

#: Samples per curve: enough to draw, few enough to keep the module quick.
SAMPLES = 400


@pytest.fixture(scope="module")
def experiments():
    cache = {}

    def get(name):
        if name not in cache:
            cache[name] = run_experiment(granosc.scenario_model(name), samples=SAMPLES)
        return cache[name]

    return get


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


def _tagged(ax, prefix):
    return [a for a in ax.get_children() if (a.get_gid() or "").startswith(prefix)]


def _axes(fig, gid):
    return [ax for ax in fig.axes if ax.get_gid() == gid]


def _legend_texts(ax):
    legend = ax.get_legend()
    return [t.get_text() for t in legend.get_texts()] if legend is not None else []


def _warning_texts(fig):
    return [t.get_text() for t in fig.texts if t.get_gid() == "range warning"]


# -- the run figure ------------------------------------------------------------------------


@pytest.fixture(scope="module")
def fig6_run():
    mf = granosc.scenario_model("fig6")
    tr = solve(mf.model, nu=mf.initial.nu, rate=mf.initial.rate, duration=mf.solve.duration, samples=SAMPLES)
    return mf.model, tr


def test_run_figure_marks_equilibria_and_the_chain_onset(fig6_run):
    model, tr = fig6_run
    analysis = model.equilibria()
    fig = figure_trajectory(tr, model=model)
    series, phase = fig.axes
    lo, hi = phase.get_xlim()
    markers = {(a.get_gid().split()[-1], float(a.get_xdata()[0])) for a in _tagged(phase, "equilibrium")}
    in_view = {(str(e.kind), float(e.nu)) for e in analysis.equilibria if lo <= float(e.nu) <= hi}
    # the contact centre just past nu_star is in view, on rate = 0, where the analysis puts it
    assert markers == in_view
    assert [nu for kind, nu in markers if kind == "centre"] == [pytest.approx(0.600935, abs=1e-6)]
    assert all(a.get_ydata()[0] == 0.0 for a in _tagged(phase, "equilibrium"))
    # the others (nu_a, and the saddle nu_b = nu0) are named at the axis edge, not drawn off the orbit's scale
    (aside,) = _tagged(phase, "off-axis marks")
    assert "centre 0.5660" in aside.get_text() and "saddle 0.6000" in aside.get_text()
    nu_star = analysis.edges[0].nu
    (onset,) = _tagged(phase, "edge")
    assert list(onset.get_xdata()) == [nu_star, nu_star]
    (level,) = _tagged(series, "edge")  # the same onset on the time series, as a level of nu
    assert list(level.get_ydata()) == [nu_star, nu_star]
    assert r"onset of linear_contact ($\nu^*$)" in _legend_texts(phase)
    # the orbit fills the axis: no equilibrium half a period of nu away widens it
    assert hi - lo <= (1 + 2 * NEAR_SPANS) * 1.2 * (tr.nu_max - tr.nu_min)
    assert not _warning_texts(fig)


def test_run_figure_without_a_model_draws_only_the_orbit(fig6_run):
    _, tr = fig6_run
    fig = figure_trajectory(tr, title="t")
    assert not any(_tagged(ax, "equilibrium") or _tagged(ax, "edge") for ax in fig.axes)


def test_plot_functions_write_the_figures(fig6_run, experiments, tmp_path):
    model, tr = fig6_run
    result = experiments("fig6")
    for path in (
        plot_trajectory(tr, tmp_path / "run.png", model=model),
        plot_experiment(result, tmp_path / "fig6.png"),
        plot_eos(result, tmp_path / "eos.svg"),
    ):
        assert path.exists() and path.stat().st_size > 10_000
    assert (tmp_path / "eos.svg").read_text(encoding="utf-8").lstrip().startswith("<?xml")


# -- the pressure-law figure: chain zoom and phase panels ----------------------------------


def test_eos_zoom_covers_the_chain_region_and_separates_the_k_curves(experiments):
    result = experiments("fig6")
    fig = figure_eos(result)
    (zoom,) = _axes(fig, "edge zoom")
    nu_star = result.curves[0].model.equilibria().edges[0].nu
    reach = max(c.trajectory.nu_max for c in result.curves) - nu_star
    x0, x1 = zoom.get_xlim()
    # nu - nu_star: from below the onset to past the deepest turning point, and no wider than a few reaches
    assert x0 < 0 < reach <= x1 and x1 - x0 < 3 * reach
    main = fig.axes[0]
    assert (main.get_xlim()[1] - main.get_xlim()[0]) > 100 * (x1 - x0)  # it is a zoom
    # every orbit's turning point is in view, on its own law: p1(nu_max) of its model
    y0, y1 = zoom.get_ylim()
    tops = _tagged(zoom, "turning point")
    assert len(tops) == 3
    for c, top in zip(result.curves, tops, strict=True):
        x, y = float(top.get_xdata()[0]), float(top.get_ydata()[0])
        assert x == pytest.approx(c.trajectory.nu_max - nu_star, abs=1e-15)
        assert y == pytest.approx(compiled(c.model).p1(c.trajectory.nu_max)) and y0 < y < y1
    # the three K laws are told apart there: at the reach their p1 differ by more than a tenth of the axis
    laws = [ln for ln in zoom.get_lines() if ln.get_label().startswith("$K")]
    at_reach = sorted(float(np.interp(reach, ln.get_xdata(), ln.get_ydata())) for ln in laws)
    assert len(at_reach) == 3 and min(np.diff(at_reach)) > 0.1 * (y1 - y0)


def test_eos_has_no_zoom_without_a_crossed_edge(experiments):
    fig = figure_eos(experiments("fig4"))
    assert not _axes(fig, "edge zoom")


def test_overlapping_orbits_share_one_phase_plane(experiments):
    fig = figure_eos(experiments("fig6"))
    (phase,) = _axes(fig, "phase")
    assert len([ln for ln in phase.get_lines() if len(ln.get_xdata()) > 10]) == 3


def test_a_contracted_tiny_orbit_gets_an_axis_that_shows_it(experiments):
    result = experiments("fig6_contracted")
    phases = _axes(figure_eos(result), "phase")
    series = figure_experiment(result).axes
    assert len(phases) == len(series) == 3
    for c, phase, ts in zip(result.curves, phases, series, strict=True):
        width = c.trajectory.nu_max - c.trajectory.nu_min  # twice the amplitude
        assert width == pytest.approx(2 * c.trajectory.amplitude, rel=1e-3)
        for lo, hi in (phase.get_xlim(), ts.get_ylim()):
            assert lo <= c.trajectory.nu_min and c.trajectory.nu_max <= hi
            assert hi - lo <= 3 * width, (c.label, hi - lo, width)
    # the K = 2e6 mg/d orbit (amplitude 6e-5, at nu = 0.5834) is where its panel looks
    assert c.trajectory.amplitude < 1e-4


def test_fig4_small_oscillation_gets_its_own_panel(experiments):
    result = experiments("fig4")
    axes = figure_experiment(result).axes
    assert len(axes) == 3  # one per nu0
    lo, hi = axes[0].get_ylim()
    small = [c for c in result.curves if c.value == pytest.approx(0.58)]
    assert hi - lo <= 3 * max(c.trajectory.nu_max - c.trajectory.nu_min for c in small)


# -- mathtext ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "label, tex",
    [
        ("K = 2e4 mg/d", r"$K = 2\times10^{4}\,mg/d$"),
        ("K = 1e6 mg/d", r"$K = 10^{6}\,mg/d$"),
        ("nu0 = 0.58, nu1(0) = -0.001", r"$\nu_0 = 0.58$, $\nu_1(0) = {-}0.001$"),
        ("phi = 17.5 deg", r"$\phi = 17.5\,\mathrm{deg}$"),
        ("H0 = 40 d", r"$H_0 = 40\,d$"),  # reduced units are the grain's symbols, italic
        ("f = 3 sqrt(g/d)", r"$f = 3\,\sqrt{g/d}$"),
        ("d = 0.4 mm", r"$d = 0.4\,\mathrm{mm}$"),
        ("a plain $ title", r"a plain \$ title"),
    ],
)
def test_tex_label(label, tex):
    assert tex_label(label) == tex
    fig = matplotlib.figure.Figure()
    fig.text(0.5, 0.5, tex)
    fig.canvas.draw()  # mathtext that matplotlib parses


@pytest.mark.parametrize(
    "name, tex",
    [("nu_star", r"\nu^*"), ("rho_s", r"\rho_s"), ("linear_contact.K", "K"), ("nu1(0)", r"\nu_1(0)"), ("T0", "T_0")],
)
def test_tex_name(name, tex):
    assert tex_name(name) == tex


def test_legends_are_mathtext_and_render(experiments):
    fig = figure_experiment(experiments("fig4"))
    texts = [t for ax in fig.axes for t in _legend_texts(ax)]
    assert r"$\nu_0 = 0.58$, $\nu_1(0) = {-}0.001$: 8.46 Hz" in texts
    eos = figure_eos(experiments("fig6"))
    assert r"$K = 2\times10^{4}\,mg/d$" in _legend_texts(eos.axes[0])
    for f in (fig, eos):
        f.canvas.draw()  # a mathtext error raises here


# -- orbits outside the range where the model describes a granular layer -------------------


def test_literal_reading_warns_of_tension_in_figure_and_summary(experiments):
    result = experiments("fig6_literal")
    warnings = experiment_warnings(result)
    assert [w.issue for w in warnings] == [RangeIssue.TENSION] * 3
    stiff = warnings[-1]
    curve = result.curves[-1]
    assert stiff.label == curve.label == "K = 2e6 mg/d"
    # the orbit swings down to nu = 0.196; the tension reaches from there to where p0 + p1 = 0
    assert stiff.lower == pytest.approx(curve.trajectory.nu_min) and stiff.lower < 0.2
    cm, p0 = compiled(curve.model), stiff.steady_pressure
    assert p0 == pytest.approx(curve.model.number("p0"))
    assert abs(cm.p1(stiff.upper) + p0) < 1e-9 * p0
    assert cm.p1(stiff.upper + 1e-4) + p0 > 0 > cm.p1(stiff.upper - 1e-4) + p0
    assert stiff.pressure == pytest.approx(cm.p1(stiff.lowest_at) + p0) and stiff.pressure < -3e4
    for fig in (figure_eos(result), figure_experiment(result)):
        (text,) = _warning_texts(fig)
        assert text.startswith("Warning") and "K = 2e6 mg/d: p0 + p1 < 0 for nu from 0.1964" in text
        assert any(_tagged(ax, "tension") for ax in fig.axes)
    md = summary_markdown([result])
    assert md.count("**WARNING**") == 3 and "K = 2e6 mg/d: from nu = 0.1964 to" in md
    data = experiment_summary(result)
    assert [w["issue"] for w in data["warnings"]] == ["tension"] * 3
    assert data["warnings"][-1]["lower"] == pytest.approx(stiff.lower)


def test_adopted_reading_has_no_warning(experiments):
    result = experiments("fig6")
    assert experiment_warnings(result) == ()
    for fig in (figure_eos(result), figure_experiment(result)):
        assert not _warning_texts(fig) and not any(_tagged(ax, "tension") for ax in fig.axes)
    assert "WARNING" not in summary_markdown([result])
    assert experiment_summary(result) == result.to_dict()


def test_contracted_literal_reading_compares_with_the_uncontracted_steady_pressure(experiments):
    # the contraction only changes the volume-fraction variable: its laws keep p0 of fig6_literal
    result = experiments("fig6_literal_contracted")
    warnings = experiment_warnings(result)
    assert len(warnings) == 3
    p0 = granosc.scenario_model("fig6").model.number("p0")
    assert [w.steady_pressure for w in warnings] == [pytest.approx(p0, rel=1e-12)] * 3


def test_a_run_that_leaves_the_physical_range_is_a_no_orbit_warning(experiments):
    mf = granosc.scenario_model("fig6_literal")
    # a bulk-Hertz stiffness throws the literal reading's layer past nu = 0 (docs/physics-notes.md, section 7)
    stiff = dataclasses.replace(mf.experiment, values=(mf.units.factor("mg/d") * 2.3e7,), labels=("2.3e7 mg/d",))
    result = run_experiment(dataclasses.replace(mf, experiment=stiff), samples=SAMPLES)
    (curve,) = result.curves
    assert curve.trajectory is None and curve.error
    (warning,) = experiment_warnings(result)
    assert warning.issue == RangeIssue.NO_ORBIT and warning.message == f"K = 2.3e7 mg/d: no orbit: {curve.error}"
    fig = figure_experiment(result)
    (text,) = _warning_texts(fig)
    assert "no orbit" in text
    assert "**WARNING**: K = 2.3e7 mg/d: no orbit" in summary_markdown([result])


def _well(layer, start):
    """The fig. 6 cubic alone, started at rest at ``start`` below nu_a: an orbit in the random-branch well."""
    cubic = granosc.law("cubic", nu_a=0.566, nu_b=0.600, nu_c=0.667, C1=1.16326e7)
    model = granosc.Model(cubic, layer)
    return model, solve(model, nu=start, rate=0.0, periods=2, samples=50)


def test_tension_needs_a_steady_pressure(layer):
    # with the inclination, p0 follows from the hydrostatic relation, and the swing to 0.53 is in tension
    model, tr = _well(layer, 0.53)
    (w,) = range_warnings(model, tr, "deep")
    assert w.lower == pytest.approx(tr.nu_min) and w.upper < 0.566 and w.pressure < 0
    assert math.isfinite(w.steady_pressure) and w.message.startswith("deep: from nu = 0.5300")
    # a layer given T0 but no inclination has no p0 to compare with: nothing is claimed
    bare = granosc.Layer(
        d=layer.get("d"),
        rho_s=layer.get("rho_s"),
        g=layer.get("g"),
        H0=layer.get("H0"),
        nu0=0.600,
        T0=model.number("T0"),
    )
    model, tr = _well(bare, 0.53)
    assert model.number("p0") is None and range_warnings(model, tr) == ()
    # a shallow swing stays in compression
    model, tr = _well(layer, 0.56)
    assert range_warnings(model, tr) == ()


@pytest.mark.parametrize("argv", [("run",), ("solve", "--scenario", "fig6", "--samples", "200")])
def test_cli_figures_carry_the_model(argv, run_cli, tmp_path, monkeypatch):
    from granosc.output import plot

    built = []
    original = plot.figure_trajectory
    monkeypatch.setattr(plot, "figure_trajectory", lambda *a, **k: built.append(original(*a, **k)) or built[-1])
    extra = ("--out", str(tmp_path)) if argv[0] == "run" else ("--plot", str(tmp_path / "o.png"))
    status, _, err = run_cli(*argv, *extra)
    assert status == 0, err
    (fig,) = built
    assert _tagged(fig.axes[1], "equilibrium centre") and _tagged(fig.axes[1], "edge")


def test_bifurcation_and_sweep_axes_name_the_quantity_in_mathtext():
    from concurrent.futures import ThreadPoolExecutor

    from granosc.analysis.bifurcation import bifurcation
    from granosc.analysis.sweep import sweep
    from granosc.output.plot import figure_bifurcation, figure_sweep

    fig4 = granosc.scenario_model("fig4").model
    fig = figure_bifurcation(bifurcation(fig4, "nu0", np.linspace(0.57, 0.63, 25)))
    assert fig.axes[0].get_xlabel() == r"$\nu_0$" and fig.axes[0].get_ylabel() == r"equilibrium volume fraction $\nu$"
    fig6 = granosc.scenario_model("fig6")
    k = np.array([200.0, 400.0])
    result = sweep(fig6.model, {"K": k, "phi": [0.30, 0.31]}, nu=fig6.initial.nu, executor=ThreadPoolExecutor(1))
    fig = figure_sweep(result, unit="N/m")
    assert fig.axes[1].get_xlabel() == "$K$ (N/m)"
    assert _legend_texts(fig.axes[0]) == [r"$\phi = 0.3$", r"$\phi = 0.31$"]
    fig.canvas.draw()


@pytest.mark.parametrize("module", ["granosc.output.plot", "granosc.dem.analyse"])
def test_importing_granosc_s_figures_leaves_the_user_s_backend_alone(module):
    # a notebook's inline backend (here: svg, chosen before the import) must survive granosc's
    # figures, which used to force Agg at import and left a notebook's figures as '<Figure ...>' text
    code = (
        "import matplotlib; matplotlib.use('svg'); import importlib; "
        f"m = importlib.import_module('{module}'); "
        "getattr(m, '_pyplot', lambda: None)(); import matplotlib.pyplot as plt; "
        "fig, ax = plt.subplots(); print(matplotlib.get_backend())"
    )
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=False)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "svg"


def test_the_command_draws_with_agg_unless_told_otherwise(tmp_path):
    # the CLI writes files and opens no window, with no MPLBACKEND set and a display-less backend
    # chosen for it; an explicit MPLBACKEND is the user's
    code = (
        "import sys, matplotlib; from granosc import cli; "
        f"status = cli.main(['solve', '--scenario', 'fig6', '--plot', r'{tmp_path / 'f.png'}']); "
        "print(status, matplotlib.get_backend())"
    )
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=False)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split()[-2:] == ["0", "agg"]
    assert (tmp_path / "f.png").stat().st_size > 0
