"""Figures (matplotlib): time series, phase portraits, pressure laws,
and the spectra of measured series (``granosc spectrum --plot``; the DEM figures use its panel).

Each figure has two faces: ``figure_<name>`` builds and returns the
matplotlib :class:`~matplotlib.figure.Figure` (to inspect, test, or show in a
notebook), and ``plot_<name>`` writes it to a file (PNG, or any format
matplotlib knows from the file name) and returns the path.  No backend is
chosen here: a library that forced one would take a notebook's inline figures
(or a script's windows) away from its user.  The ``granosc`` command writes
files only and draws with Agg (:func:`granosc.cli.main`); elsewhere
matplotlib's own choice holds (Agg where there is no display).

What the figures show, beyond the curves:

* on every volume-fraction axis, the model's equilibria by stability (filled:
  centre, open: saddle, square: fold, cross: on a law edge) and the law edges
  (dotted: the onset of a law, e.g. the force chains' ``nu*``) that lie in
  view; those off the axis are named at its edge, so that a small orbit keeps
  an axis that shows it;
* orbits much smaller than the range all orbits of a figure cover get a panel
  of their own (a contracted axis moves each orbit elsewhere);
* the pressure-law figure zooms on the law edge the orbits cross (the chain
  region, against ``nu - nu*``), where the laws of the curves differ;
* an orbit that goes where the model no longer describes a granular layer
  (:func:`granosc.analysis.validity.range_warnings`) is drawn with a red warning under the figure and
  the region shaded.

Volume fractions are dimensionless, pressures in Pa, rates in 1/s.
"""

from __future__ import annotations

import dataclasses
import math
import re
import textwrap
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import sympy as sp
from matplotlib.lines import Line2D

from ..analysis.validity import RangeIssue, RangeWarning, experiment_warnings, range_warnings
from ..model.domains import edge_name
from ..numeric.compile import compiled
from ..units import ReducedUnits
from .files import save_figure

if TYPE_CHECKING:
    from matplotlib.typing import FillStyleType

    from ..analysis.spectrum import SeriesSpectrum

__all__ = [
    "plot_trajectory",
    "plot_experiment",
    "plot_eos",
    "plot_bifurcation",
    "plot_sweep",
    "figure_trajectory",
    "figure_experiment",
    "figure_eos",
    "figure_bifurcation",
    "figure_sweep",
    "tex_label",
    "tex_name",
    "TINY_FRACTION",
    "NEAR_SPANS",
    "spectrum_panel",
    "figure_signals",
    "plot_signals",
]

_MARKERS: dict[str, tuple[str, FillStyleType]] = {
    "centre": ("o", "full"),
    "saddle": ("o", "none"),
    "degenerate": ("s", "full"),
    "boundary": ("X", "full"),
}

#: An orbit whose range of ``nu`` is below this fraction of the range that all
#: orbits of a figure cover together gets a panel of its own: drawn on the
#: common axis it would be a line (fig6_contracted: orbits of 1e-4 placed
#: 0.05 apart by the contraction).
TINY_FRACTION = 1 / 20
"""Below this fraction of the range all orbits cover, an orbit gets its own panel.

Examples
--------
>>> 1e-4 / 0.05 < TINY_FRACTION  # fig6_contracted: orbits of 1e-4, 0.05 apart
True
"""
#: Equilibria and law edges within this many orbit widths of a panel's orbits
#: are drawn in the panel (its axis widened to hold them); farther ones are
#: named at the axis edge.  Half a width keeps the orbit over at least half the
#: axis, so its shape stays readable.
NEAR_SPANS = 0.5
"""Orbit widths within which equilibria and law edges are drawn in a panel.

Examples
--------
>>> NEAR_SPANS
0.5
"""
#: Margin around the data on a volume-fraction axis, as a fraction of its span.
_PAD = 0.08
_WARN_COLOUR = "darkred"
_STATE = {
    "nu": r"volume fraction $\nu$",
    "rate": r"rate $\mathrm{d}\nu/\mathrm{d}t$ (1/s)",
    "t": r"time $t$ (s)",
    "p1": r"pressure perturbation $p_1$ (Pa)",
}


# -- names and labels in mathtext ------------------------------------------------------------


def tex_name(name: str) -> str:
    """Mathtext (without ``$``) of a quantity name: ``nu0`` -> ``\\nu_0``,
    ``nu_star`` -> ``\\nu^*``, ``nu1(0)`` -> ``\\nu_1(0)``, ``rho_s`` -> ``\\rho_s``,
    ``linear_contact.K`` -> ``K`` (the law's parameter).

    Parameters
    ----------
    name : str
        A quantity name as granosc writes it.

    Examples
    --------
    >>> print(tex_name("nu0"), tex_name("nu_star"), tex_name("linear_contact.K"), tex_name("rho_s"))
    \\nu_0 \\nu^* K \\rho_s
    """
    m = re.fullmatch(r"([A-Za-z][A-Za-z0-9_]*)(\(.*\))?", name.rsplit(".", 1)[-1])
    if m is None:
        return name
    base, call = m.group(1), m.group(2) or ""
    star = base.endswith("_star")
    tex = sp.latex(sp.Symbol(base[: -len("_star")] if star else base)) + ("^*" if star else "")
    return re.sub(r"_\{(\w)\}", r"_\1", tex) + call


def _tex_value(text: str) -> str:
    m = re.fullmatch(r"([+-]?[0-9.]+)(?:[eE]([+-]?\d+))?\s*(.*)", text.strip())
    if m is None:
        return text
    mantissa, exponent, unit = m.groups()
    number = mantissa.replace("-", "{-}")
    if exponent is not None:
        power = f"10^{{{int(exponent)}}}"
        number = power if mantissa == "1" else rf"{number}\times{power}"
    if unit:
        number += rf"\,{_tex_unit(unit)}"
    return number


def _tex_unit(unit: str) -> str:
    """A reduced unit is a product of the grain's symbols (``mg/d``: mass times
    gravity over diameter), italic; an SI unit upright."""
    try:
        ReducedUnits(d=1.0, g=1.0, m=1.0).factor(unit)  # the one list of reduced units
    except KeyError:
        return rf"\mathrm{{{unit}}}"
    return re.sub(r"sqrt\((.*?)\)", r"\\sqrt{\1}", unit)


def tex_label(label: str) -> str:
    """A curve label ``"name = value, ..."`` (as experiments write them) in
    mathtext: ``"nu0 = 0.58, nu1(0) = -0.001"`` -> ``"$\\nu_0 = 0.58$, $\\nu_1(0) = {-}0.001$"``;
    ``"K = 2e4 mg/d"`` -> ``"$K = 2\\times10^{4}\\,mg/d$"``.  Any other text is
    returned with its ``$`` escaped.

    Parameters
    ----------
    label : str
        A curve's label.

    Examples
    --------
    >>> print(tex_label("K = 2e4 mg/d"))
    $K = 2\\times10^{4}\\,mg/d$
    >>> print(tex_label("nu0 = 0.58, nu1(0) = -0.001"))
    $\\nu_0 = 0.58$, $\\nu_1(0) = {-}0.001$
    """
    parts = []
    for part in label.split(", "):
        name, sep, value = part.partition(" = ")
        if not sep or not re.fullmatch(r"[A-Za-z][\w.]*(\(.*\))?", name):
            return label.replace("$", r"\$")
        parts.append(f"${tex_name(name)} = {_tex_value(value)}$")
    return ", ".join(parts)


def _show_warnings(fig, warnings: Sequence[RangeWarning]) -> None:
    if not warnings:
        return
    head = "Warning: outside the range where the model describes a granular layer (shaded)"
    if any(w.issue == RangeIssue.TENSION for w in warnings):
        head += ":\nthere the laws give a tensile pressure p0 + p1 < 0, which a cohesionless granular layer cannot bear"
    body = "\n".join(textwrap.fill("- " + w.brief, 140, subsequent_indent="    ") for w in warnings)
    fig.text(
        0.08,
        -0.01,
        f"{head}\n{body}",
        ha="left",
        va="top",
        fontsize=8,
        color=_WARN_COLOUR,
        gid="range warning",
        bbox=dict(boxstyle="round", facecolor="mistyrose", edgecolor=_WARN_COLOUR),
    )


def _shade_tension(ax, warnings: Sequence[RangeWarning], vertical: bool = True) -> None:
    """Shade the tension stretches on a volume-fraction axis (x if ``vertical``, else y)."""
    for w in warnings:
        if w.issue == RangeIssue.TENSION:
            span = ax.axvspan if vertical else ax.axhspan
            span(w.lower, w.upper, color="red", alpha=0.07, lw=0, gid="tension")


# -- what is where on a volume-fraction axis -------------------------------------------------


@dataclass(frozen=True)
class _Mark:
    """An equilibrium or a law edge of a curve's model, to draw at ``nu``."""

    nu: float
    kind: str  # an equilibrium kind, or "edge"
    colour: str
    text: str


def _edge_text(model, edge) -> str:
    """``onset of linear_contact ($\\nu^*$)`` for a law's lower edge, by its symbol if it has one."""
    law = next((x for x in model.laws if x.label == edge.law), None)
    name = None
    if law is not None and edge.side in ("lower", "upper"):
        # a contracted law's edge is its own edge moved with the axis: the same symbol
        name = edge_name(dataclasses.replace(law, axis_scale=1.0), str(edge.side))
    what = {"lower": "onset", "upper": "end"}.get(str(edge.side), str(edge.side))
    return f"{what} of {edge.law}" + (f" (${tex_name(name)}$)" if name else "")


def _marks(model, colour: str) -> list[_Mark]:
    analysis = model.equilibria()
    out = [_Mark(float(e.nu), str(e.kind), colour, f"{e.kind} {float(e.nu):.4f}") for e in analysis.equilibria]
    return out + [_Mark(float(e.nu), "edge", colour, _edge_text(model, e)) for e in analysis.edges]


def _view(lo: float, hi: float, marks: Sequence[_Mark]) -> tuple[float, float, list[_Mark], list[_Mark]]:
    """Axis limits for orbits over ``[lo, hi]``: widened to the marks within
    :data:`NEAR_SPANS` widths, padded; the marks inside and those left out."""
    width = hi - lo if hi > lo else max(abs(hi), 1.0) * 1e-6
    near = [m for m in marks if lo - NEAR_SPANS * width <= m.nu <= hi + NEAR_SPANS * width]
    a, b = min([lo] + [m.nu for m in near]), max([hi] + [m.nu for m in near])
    pad = _PAD * (b - a)
    return a - pad, b + pad, near, [m for m in marks if m not in near]


def _draw_marks(
    ax,
    inside: Sequence[_Mark],
    outside: Sequence[_Mark],
    lo: float,
    hi: float,
    vertical: bool = True,
    equilibria: bool = True,
) -> None:
    """Equilibria (on ``rate = 0``) and edges inside the view; the rest named at its edges."""
    seen = set()
    # a mark the curves share (nu_a, the uncontracted nu_star) is drawn once, in grey, not in the last curve's colour
    colours: dict[tuple[float, str], set[str]] = {}
    for m in inside:
        colours.setdefault((round(m.nu, 12), m.kind), set()).add(m.colour)
    for m in inside:
        shared = len(colours[(round(m.nu, 12), m.kind)]) > 1
        key = (round(m.nu, 12), m.kind, "shared" if shared else m.colour)
        if key in seen:
            continue
        seen.add(key)
        colour = "0.3" if shared else m.colour
        if m.kind == "edge":
            line = ax.axvline if vertical else ax.axhline
            line(m.nu, color=colour, ls=":", lw=1.0, gid="edge")
        elif equilibria:
            marker, fill = _MARKERS.get(m.kind, ("d", "full"))
            ax.plot(
                [m.nu],
                [0.0],
                marker=marker,
                fillstyle=fill,
                color=colour,
                ms=7,
                mew=1.5,
                ls="none",
                zorder=5,
                gid=f"equilibrium {m.kind}",
            )
    if not vertical:
        return
    for side, names in (("left", [m for m in outside if m.nu < lo]), ("right", [m for m in outside if m.nu > hi])):
        texts = list(dict.fromkeys(m.text for m in sorted(names, key=lambda m: m.nu) if m.kind != "edge" or equilibria))
        if texts:
            texts = texts[:3] + (["..."] if len(texts) > 3 else [])
            text = "\n".join(f"\u2190 {t}" if side == "left" else f"{t} \u2192" for t in texts)
            ax.text(
                0.01 if side == "left" else 0.99,
                0.02,
                text,
                transform=ax.transAxes,
                ha=side,
                va="bottom",
                fontsize=7,
                color="0.25",
                gid="off-axis marks",
                bbox=dict(boxstyle="round,pad=0.2", facecolor="white", edgecolor="none", alpha=0.8),
            )


def _legend_handles(kinds: set[str], edges: set[str]) -> list[Line2D]:
    handles = []
    for kind in ("centre", "saddle", "degenerate", "boundary"):
        if kind in kinds:
            marker, fill = _MARKERS[kind]
            handles.append(
                Line2D(
                    [],
                    [],
                    marker=marker,
                    fillstyle=fill,
                    color="0.3",
                    ls="none",
                    ms=6,
                    label={"degenerate": "fold", "boundary": "equilibrium on an edge"}.get(kind, kind),
                )
            )
    handles += [Line2D([], [], color="0.3", ls=":", lw=1.0, label=text) for text in sorted(edges)]
    return handles


def _series(tr):
    if len(tr.sample_t):
        return tr.sample_t, tr.sample_nu, tr.sample_rate
    return tr.t, tr.nu, tr.rate


def _save(fig, path) -> Path:
    try:  # under a temporary name, renamed when complete (granosc.output.files)
        return save_figure(fig, path, dpi=130, bbox_inches="tight")
    finally:
        plt.close(fig)


def _no_orbit(ax) -> None:
    """An empty panel: no curve of the experiment gave an orbit (the warning says why)."""
    ax.text(0.5, 0.5, "no orbit", transform=ax.transAxes, ha="center", va="center", color=_WARN_COLOUR)
    ax.set_xticks([])
    ax.set_yticks([])


def _phase_panel(ax, runs, marks: Sequence[_Mark], warnings: Sequence[RangeWarning] = ()) -> None:
    """Orbits ``(trajectory, colour, style, start, rate)`` in the phase plane,
    with the marks in view and the tension stretches shaded."""
    lo = min(r[0].nu_min for r in runs)
    hi = max(r[0].nu_max for r in runs)
    a, b, inside, outside = _view(lo, hi, marks)
    for tr, colour, style, start, rate in runs:
        _, nu, w = _series(tr)
        ax.plot(nu, w, color=colour, ls=style, lw=1.0)
        ax.plot([start], [rate], "k.", ms=5, zorder=6)
    ax.set_xlim(a, b)
    _draw_marks(ax, inside, outside, a, b)
    _shade_tension(ax, warnings)
    ax.axhline(0.0, color="k", lw=0.4)
    ax.set_xlabel(_STATE["nu"])
    ax.set_ylabel(_STATE["rate"])
    ax.ticklabel_format(axis="x", useOffset=False)
    ax.tick_params(axis="x", labelrotation=30)  # long volume-fraction labels would overlap
    ax.grid(alpha=0.3)
    handles = _legend_handles({m.kind for m in inside}, {m.text for m in inside if m.kind == "edge"})
    if handles:
        ax.legend(handles=handles, fontsize=7, loc="upper right")


# -- the run figure -----------------------------------------------------------------------


def figure_trajectory(tr, title: str = "", model=None):
    """Volume fraction against time, and the orbit in the phase plane; with
    ``model``, its equilibria and law edges on both and a warning where the
    orbit leaves the range where the model describes a granular layer.

    Parameters
    ----------
    tr : granosc.Trajectory
        The run (its samples if any, else its steps).
    title : str
        Above the time series (default: frequency in Hz and amplitude).
    model : granosc.Model, optional
        The model run, for its equilibria, law edges and warnings.

    Returns
    -------
    matplotlib.figure.Figure
        Time series (s) and phase plane (1/s).

    Examples
    --------
    >>> import granosc
    >>> fig6 = granosc.scenario_model("fig6").model
    >>> run = granosc.solve(fig6, nu=0.6007, duration=0.05, samples=200)
    >>> [ax.get_title() for ax in figure_trajectory(run, model=fig6).axes]
    ['$f$ = 26.08 Hz, amplitude 0.00013', 'phase plane']
    """
    t, nu, _rate = _series(tr)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4), gridspec_kw={"width_ratios": [2, 1]})
    marks = _marks(model, "k") if model is not None else []
    warnings = range_warnings(model, tr) if model is not None else ()
    ax1.plot(t, nu, lw=1.2)
    a, b, inside, _ = _view(tr.nu_min, tr.nu_max, marks)
    ax1.set_ylim(a, b)
    _draw_marks(ax1, inside, [], a, b, vertical=False, equilibria=False)
    _shade_tension(ax1, warnings, vertical=False)
    ax1.set_xlabel(_STATE["t"])
    ax1.set_ylabel(_STATE["nu"])
    ax1.set_title(title or f"$f$ = {tr.frequency_hz:.4g} Hz, amplitude {tr.amplitude:.3g}")
    ax1.ticklabel_format(axis="y", useOffset=False)
    ax1.grid(alpha=0.3)
    start = (tr.nu[0], tr.rate[0]) if len(tr.nu) else (math.nan, math.nan)
    _phase_panel(ax2, [(tr, "tab:blue", "-", *start)], marks, warnings)
    ax2.set_title("phase plane")
    _show_warnings(fig, warnings)
    return fig


def plot_trajectory(tr, path, title: str = "", model=None) -> Path:
    """Write :func:`figure_trajectory` to ``path``.

    Parameters
    ----------
    tr, title, model
        As :func:`figure_trajectory`.
    path : str or path-like
        The file; its suffix picks the format (``.png``, ``.svg``, ``.pdf``).

    Returns
    -------
    pathlib.Path
        The file written.

    Examples
    --------
    >>> import granosc, pathlib, tempfile
    >>> run = granosc.solve(granosc.scenario_model("fig6").model, nu=0.6007, duration=0.05, samples=200)
    >>> plot_trajectory(run, pathlib.Path(tempfile.mkdtemp()) / "run.png").name
    'run.png'
    """
    return _save(figure_trajectory(tr, title, model), path)


# -- experiments ---------------------------------------------------------------------------


def _colours() -> list[str]:
    return plt.rcParams["axes.prop_cycle"].by_key()["color"]


def _groups(curves) -> list[list]:
    """The curves with an orbit, by value (one group per model of the experiment)."""
    groups: dict[float, list] = {}
    for c in curves:
        if c.trajectory is not None:
            groups.setdefault(c.value, []).append(c)
    return list(groups.values())


def _split(groups) -> bool:
    """One panel per group when some orbit is tiny beside what all orbits cover."""
    runs = [c.trajectory for g in groups for c in g]
    if len(groups) < 2:
        return False
    union = max(tr.nu_max for tr in runs) - min(tr.nu_min for tr in runs)
    return any(tr.nu_max - tr.nu_min < TINY_FRACTION * union for tr in runs)


def _style(curves, c, k: int) -> str:
    both_signs = len({cc.nu1 > 0 for cc in curves}) > 1
    return ("--" if c.nu1 > 0 else "-") if both_signs else ["-", "--", ":", "-."][k % 4]


def figure_experiment(result):
    """Every curve of an experiment: volume fraction against time (the paper's
    figures), with the law edges in view; one panel per value when an orbit
    would be too small to see on a common axis.

    Parameters
    ----------
    result : granosc.ExperimentResult
        What :func:`granosc.run_experiment` gave.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import granosc
    >>> from granosc.io.modelfile import loads
    >>> short = loads('[model]\\nextends = "fig6"\\n[experiment]\\nfigure = "k"\\nvary = "linear_contact.K"\\n'
    ...               'values = ["2e4 mg/d", "2e6 mg/d"]\\n[solve]\\nduration = "0.05 s"\\n')
    >>> fig = figure_experiment(granosc.run_experiment(short, samples=100))
    >>> fig.axes[0].get_xlabel()
    'time $t$ (s)'
    """
    colours, groups = _colours(), _groups(result.curves)
    values = sorted({c.value for c in result.curves})
    split = _split(groups)
    panels = groups if split else [[c for g in groups for c in g]]
    fig, axes = plt.subplots(
        len(panels), 1, figsize=(9, 4.8 if not split else 2.3 * len(panels) + 0.8), sharex=True, squeeze=False
    )
    warnings = experiment_warnings(result)
    for ax, panel in zip(axes[:, 0], panels, strict=True):
        if not panel:
            _no_orbit(ax)
            continue
        marks, seen = [], set()
        for c in panel:
            k = values.index(c.value)
            t, nu, _ = _series(c.trajectory)
            ax.plot(
                t,
                nu,
                _style(result.curves, c, k),
                color=colours[k % len(colours)],
                lw=1.3,
                label=f"{tex_label(c.label)}: {c.trajectory.frequency_hz:.3g} Hz",
            )
            if id(c.model) not in seen:
                seen.add(id(c.model))
                marks += [m for m in _marks(c.model, colours[k % len(colours)]) if m.kind == "edge"]
        a, b, inside, _ = _view(min(c.trajectory.nu_min for c in panel), max(c.trajectory.nu_max for c in panel), marks)
        ax.set_ylim(a, b)
        _draw_marks(ax, inside, [], a, b, vertical=False)
        _shade_tension(ax, [w for w in warnings if w.label in {c.label for c in panel}], vertical=False)
        ax.set_ylabel(_STATE["nu"])
        ax.ticklabel_format(axis="y", useOffset=False)
        ax.grid(alpha=0.3)
        handles, _ = ax.get_legend_handles_labels()
        handles += _legend_handles(set(), {m.text for m in inside})
        # beside the axes: inside, it would hide the peaks a time series is read for
        ax.legend(handles=handles, fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    axes[-1, 0].set_xlabel(_STATE["t"])
    axes[0, 0].set_title(result.title or result.figure, fontsize=10)
    _show_warnings(fig, warnings)
    return fig


def plot_experiment(result, path) -> Path:
    """Write :func:`figure_experiment` to ``path``.

    Parameters
    ----------
    result : granosc.ExperimentResult
        As :func:`figure_experiment`.
    path : str or path-like
        The file; its suffix picks the format.

    Returns
    -------
    pathlib.Path

    Examples
    --------
    >>> import granosc, pathlib, tempfile
    >>> from granosc.io.modelfile import loads
    >>> short = loads('[model]\\nextends = "fig6"\\n[experiment]\\nfigure = "k"\\nvary = "linear_contact.K"\\n'
    ...               'values = ["2e4 mg/d"]\\n[solve]\\nduration = "0.05 s"\\n')
    >>> plot_experiment(granosc.run_experiment(short, samples=100), pathlib.Path(tempfile.mkdtemp()) / "k.png").name
    'k.png'
    """
    return _save(figure_experiment(result), path)


def _models(curves) -> list:
    """One curve per distinct model, in order."""
    out, seen = [], set()
    for c in curves:
        if id(c.model) not in seen:
            seen.add(id(c.model))
            out.append(c)
    return out


def _crossed_edge(c):
    """The first law edge inside the curve's orbit (the chain onset of fig. 6), or ``None``."""
    tr = c.trajectory
    if tr is None:
        return None
    inside = [e for e in c.model.equilibria().edges if tr.nu_min < e.nu < tr.nu_max]
    return min(inside, key=lambda e: e.nu) if inside else None


def _eos_main(ax, result, models, colours, warnings) -> None:
    # the equilibria, the orbits and the starts (all a run that failed still has)
    lo = min(
        [nu for c in result.curves for nu, _ in c.equilibria]
        + [c.start for c in result.curves]
        + [c.trajectory.nu_min for c in result.curves if c.trajectory is not None]
    )
    hi = max(
        [nu for c in result.curves for nu, _ in c.equilibria]
        + [c.start for c in result.curves]
        + [c.trajectory.nu_max for c in result.curves if c.trajectory is not None]
    )
    pad = _PAD * (hi - lo) if hi > lo else 0.01
    grid = np.linspace(lo - pad, hi + pad, 1500)
    kinds, edges, marks = set(), set(), []
    for k, c in enumerate(models):
        cm = compiled(c.model)
        colour = colours[k % len(colours)]
        ax.plot(grid, cm.p1_array(grid), color=colour, lw=1.2, label=tex_label(c.label.split(",")[0]))
        for tr in (cc.trajectory for cc in result.curves if cc.model is c.model and cc.trajectory is not None):
            # the stretch of the law each orbit visits, bold
            part = np.linspace(tr.nu_min, tr.nu_max, 400)
            ax.plot(part, cm.p1_array(part), color=colour, lw=3.2, alpha=0.45, solid_capstyle="butt")
        marks += _marks(c.model, colour)
    _draw_marks(ax, marks, [], grid[0], grid[-1])
    kinds |= {m.kind for m in marks}
    edges |= {m.text for m in marks if m.kind == "edge"}
    # scale the axis to the collisional part: a stiff chain would flatten it
    first_edge = min((float(e.nu) for c in models for e in c.model.equilibria().edges), default=math.inf)
    soft = grid < first_edge
    if np.count_nonzero(soft) > 10:
        span = 1.5 * max(float(np.max(np.abs(compiled(c.model).p1_array(grid[soft])))) for c in models)
        if span > 0:
            ax.set_ylim(-span, span)
    tension = [w for w in warnings if w.issue == RangeIssue.TENSION]
    if tension:
        ax.axhline(
            -tension[0].steady_pressure,
            color=_WARN_COLOUR,
            ls="--",
            lw=0.9,
            gid="tension level",
            label=r"$p_1 = -p_0$: tension below",
        )
    _shade_tension(ax, warnings)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xlabel(_STATE["nu"])
    ax.set_ylabel(_STATE["p1"])
    ax.set_title(r"pressure law $p_1(\nu)$; bold: the stretch each orbit visits", fontsize=9)
    ax.ticklabel_format(axis="x", useOffset=False)
    ax.grid(alpha=0.3)
    handles, _ = ax.get_legend_handles_labels()
    ax.legend(handles=handles + _legend_handles(kinds, edges), fontsize=7.5, loc="upper left")


def _eos_zoom(ax, result, models, colours) -> bool:
    """``p1`` against ``nu - nu*`` about the edge the orbits cross (each
    curve's own, which a contraction moves); ``False`` if none is crossed."""
    crossed = [(c, _crossed_edge(c)) for c in result.curves]
    crossed = [(c, e) for c, e in crossed if e is not None]
    if not crossed:
        return False
    reach = max(c.trajectory.nu_max - e.nu for c, e in crossed)
    below = 0.5 * reach
    ymin, ymax = math.inf, -math.inf
    for k, c in enumerate(models):
        edge = next((e for cc, e in crossed if cc.model is c.model), None)
        if edge is None:
            continue
        cm = compiled(c.model)
        colour = colours[k % len(colours)]
        x = np.linspace(-below, 1.3 * reach, 800)
        ax.plot(x, cm.p1_array(edge.nu + x), color=colour, lw=1.2, label=tex_label(c.label.split(",")[0]))
        ymin = min(ymin, float(np.min(cm.p1_array(edge.nu + x[x <= 0]))))
        for cc, e in crossed:
            if cc.model is c.model:
                top = cc.trajectory.nu_max - e.nu
                p_top = float(cm.p1(e.nu + top))
                ax.plot([top], [p_top], marker="^", color=colour, ms=7, ls="none", zorder=5, gid="turning point")
                ymax = max(ymax, p_top)
    edge_text = _edge_text(crossed[0][0].model, crossed[0][1])
    ax.axvline(0.0, color="0.3", ls=":", lw=1.0, gid="edge")
    ax.axhline(0.0, color="k", lw=0.6)
    lo, hi = min(ymin, 0.0), max(ymax, 0.0)
    ax.set_ylim(lo - 0.1 * (hi - lo), hi + 0.15 * (hi - lo))
    ax.set_xlim(-below, 1.3 * reach)
    name = re.search(r"\$(.*)\$", edge_text)
    ax.set_xlabel(rf"$\nu - {name.group(1)}$" if name else r"$\nu - \nu_{\mathrm{edge}}$")
    ax.set_ylabel(_STATE["p1"])
    ax.set_title(f"zoom on the {edge_text.split(' (')[0]}; \u25b2: turning points", fontsize=9)
    ax.ticklabel_format(axis="x", style="sci", scilimits=(-3, 3))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7.5, loc="center right")
    ax.set_gid("edge zoom")
    return True


def figure_eos(result):
    """The pressure law ``p1(nu)`` of each curve with its equilibria by
    stability and the law edges; beside it, a zoom on the edge the orbits
    cross (the chain region); below, the orbits in the phase plane (one panel
    per value when an orbit would be too small on a common axis).

    Parameters
    ----------
    result : granosc.ExperimentResult
        What :func:`granosc.run_experiment` gave.

    Returns
    -------
    matplotlib.figure.Figure
        ``p1`` in Pa against ``nu``; rates in 1/s.

    Examples
    --------
    >>> import granosc
    >>> from granosc.io.modelfile import loads
    >>> short = loads('[model]\\nextends = "fig6"\\n[experiment]\\nfigure = "k"\\nvary = "linear_contact.K"\\n'
    ...               'values = ["2e4 mg/d", "2e6 mg/d"]\\n[solve]\\nduration = "0.05 s"\\n')
    >>> fig = figure_eos(granosc.run_experiment(short, samples=100))
    >>> fig.axes[0].get_ylabel()
    'pressure perturbation $p_1$ (Pa)'
    """
    colours, models = _colours(), _models(result.curves)
    values = [m.value for m in models]
    groups = _groups(result.curves)
    split = _split(groups)
    panels = groups if split else [[c for g in groups for c in g]]
    zoom = any(_crossed_edge(c) is not None for c in result.curves)
    warnings = experiment_warnings(result)
    fig = plt.figure(figsize=(12, 8.6))
    rows = fig.add_gridspec(2, 1, height_ratios=[1.15, 1], hspace=0.42, top=0.91)
    top = rows[0].subgridspec(1, 2 if zoom else 1, width_ratios=[3, 2] if zoom else [1], wspace=0.28)
    _eos_main(fig.add_subplot(top[0, 0]), result, models, colours, warnings)
    if zoom:
        _eos_zoom(fig.add_subplot(top[0, 1]), result, models, colours)
    bottom = rows[1].subgridspec(1, max(len(panels), 1), wspace=0.35)
    both_signs = len({c.nu1 > 0 for c in result.curves}) > 1
    for j, panel in enumerate(panels):
        ax = fig.add_subplot(bottom[0, j])
        if not panel:
            _no_orbit(ax)
            continue
        runs, marks, seen = [], [], set()
        for c in panel:
            colour = colours[values.index(c.value) % len(colours)]
            runs.append((c.trajectory, colour, "--" if both_signs and c.nu1 > 0 else "-", c.start, c.rate))
            if id(c.model) not in seen:
                seen.add(id(c.model))
                marks += _marks(c.model, colour)
        _phase_panel(ax, runs, marks, [w for w in warnings if w.label in {c.label for c in panel}])
        ax.set_title(
            tex_label(panel[0].label.split(",")[0]) if split else "orbits in the phase plane (dots: starts)", fontsize=9
        )
        ax.set_gid("phase")
        if j:
            ax.set_ylabel("")
    fig.suptitle(result.title or result.figure, fontsize=10)
    _show_warnings(fig, warnings)
    return fig


def plot_eos(result, path) -> Path:
    """Write :func:`figure_eos` to ``path``.

    Parameters
    ----------
    result : granosc.ExperimentResult
        As :func:`figure_eos`.
    path : str or path-like
        The file; its suffix picks the format.

    Returns
    -------
    pathlib.Path

    Examples
    --------
    >>> import granosc, pathlib, tempfile
    >>> from granosc.io.modelfile import loads
    >>> short = loads('[model]\\nextends = "fig6"\\n[experiment]\\nfigure = "k"\\nvary = "linear_contact.K"\\n'
    ...               'values = ["2e4 mg/d"]\\n[solve]\\nduration = "0.05 s"\\n')
    >>> plot_eos(granosc.run_experiment(short, samples=100), pathlib.Path(tempfile.mkdtemp()) / "eos.svg").name
    'eos.svg'
    """
    return _save(figure_eos(result), path)


# -- bifurcations and sweeps -----------------------------------------------------------------


def _axis_label(name: str, unit: str) -> str:
    symbol = f"${tex_name(name)}$"
    return symbol if unit in ("", "1") else f"{symbol} ({unit})"


def figure_bifurcation(result, unit: str = "1", scale: float = 1.0, log: bool = False):
    """Equilibria against the varied quantity, by stability, with the folds.

    ``scale`` divides the values for display (e.g. the size of ``mg/d``).

    Parameters
    ----------
    result : granosc.Bifurcation
        What :func:`granosc.bifurcation` gave.
    unit : str
        The unit of the values shown, for the axis label.
    scale : float
        The SI size of that unit (the values are divided by it).
    log : bool
        A logarithmic axis for the values.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import granosc
    >>> diagram = granosc.bifurcation(granosc.scenario_model("fig6").model, "K", [41.0, 410.9, 4109.0])
    >>> figure_bifurcation(diagram, "N/m", log=True).axes[0].get_xlabel()
    '$K$ (N/m)'
    """
    fig, ax = plt.subplots(figsize=(8, 5))
    styles: dict[str, dict[str, Any]] = {
        "centre": dict(color="tab:blue", label="centre (stable)"),
        "saddle": dict(color="tab:red", label="saddle (unstable)"),
        "boundary": dict(color="k", marker="x", label="on a law edge"),
    }
    for kind, style in styles.items():
        xs = [v / scale for v, eqs in zip(result.values, result.equilibria, strict=True) for e in eqs if e.kind == kind]
        ys = [e.nu for eqs in result.equilibria for e in eqs if e.kind == kind]
        if xs:
            ax.scatter(xs, ys, s=4 if kind != "boundary" else 20, **style)
    for f in result.folds:
        ax.plot([f.value / scale], [f.nu], marker="*", ms=13, color="gold", mec="k", ls="none")
        ax.annotate(
            f"{f.kind} ({f.value / scale:.4g}, {f.nu:.4f})",
            (f.value / scale, f.nu),
            fontsize=7,
            xytext=(5, 5),
            textcoords="offset points",
        )
    if log:
        ax.set_xscale("log")
    ax.set_xlabel(_axis_label(result.name, unit))
    ax.set_ylabel(r"equilibrium volume fraction $\nu$")
    ax.set_title("bifurcation diagram (★ spinodals)", fontsize=10)
    ax.ticklabel_format(axis="y", useOffset=False)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, markerscale=3)
    return fig


def plot_bifurcation(result, path, unit: str = "1", scale: float = 1.0, log: bool = False) -> Path:
    """Write :func:`figure_bifurcation` to ``path``.

    Parameters
    ----------
    result, unit, scale, log
        As :func:`figure_bifurcation`.
    path : str or path-like
        The file; its suffix picks the format.

    Returns
    -------
    pathlib.Path

    Examples
    --------
    >>> import granosc, pathlib, tempfile
    >>> diagram = granosc.bifurcation(granosc.scenario_model("fig6").model, "K", [41.0, 410.9, 4109.0])
    >>> plot_bifurcation(diagram, pathlib.Path(tempfile.mkdtemp()) / "K.png", "N/m").name
    'K.png'
    """
    return _save(figure_bifurcation(result, unit, scale, log), path)


def figure_sweep(
    result, unit: str = "1", scale: float = 1.0, log: bool = False, second_unit: str = "SI", second_scale: float = 1.0
):
    """Frequency (Hz) and amplitude against the first swept quantity (one line
    per value of a second one, if any); for a full grid of two quantities with
    at least :data:`MAP_VALUES` values each, heat maps over the grid instead,
    with the separatrix (where orbits start to pass over the saddle) and the
    folds (where the number of equilibria changes) drawn.

    Parameters
    ----------
    result : granosc.SweepResult
        What :func:`granosc.sweep` gave.
    unit : str
        The unit of the first swept quantity as shown, for the axis label.
    scale : float
        The SI size of that unit (the values are divided by it).
    log : bool
        A logarithmic axis for the values (on a map, for the second quantity
        too where its values are geometric).
    second_unit, second_scale : str, float
        The second quantity's unit as shown on a map, and its SI size.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import granosc, numpy as np
    >>> from concurrent.futures import ThreadPoolExecutor
    >>> swept = granosc.sweep(granosc.scenario_model("fig6").model, {"K": [41.0, 410.9, 4109.0]}, nu=0.6007,
    ...                       executor=ThreadPoolExecutor(1))
    >>> [ax.get_ylabel() for ax in figure_sweep(swept, "N/m", log=True).axes]
    ['frequency (Hz)', 'amplitude (volume fraction)']
    >>> grid = granosc.sweep(granosc.scenario_model("fig6").model, {"K": np.geomspace(41.0, 4109.0, 5),
    ...                      "nu0": np.linspace(0.595, 0.602, 5)}, nu1=0.0007)
    >>> [ax.get_xlabel() for ax in figure_sweep(grid, "N/m", log=True, second_unit="1").axes[:2]]
    ['$K$ (N/m)', '$K$ (N/m)']
    """
    if _is_map(result):
        return _figure_sweep_map(result, unit, scale, log, second_unit, second_scale)
    name = result.names[0]
    x = result.column(name) / scale
    freq, amp = result.column("frequency_hz"), result.column("amplitude")
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    if len(result.names) == 1:
        groups = [("", np.ones(len(x), dtype=bool))]
    else:
        other = result.column(result.names[1])
        groups = [(f"${tex_name(result.names[1])} = {v:.4g}$", other == v) for v in np.unique(other)[:12]]
    for label, mask in groups:
        ax1.plot(x[mask], freq[mask], lw=1.2, label=label or None)
        ax2.plot(x[mask], amp[mask], lw=1.2, label=label or None)
    ax1.set_ylabel("frequency (Hz)")
    ax2.set_ylabel("amplitude (volume fraction)")
    ax2.set_xlabel(_axis_label(name, unit))
    for ax in (ax1, ax2):
        if log:
            ax.set_xscale("log")
        ax.grid(alpha=0.3, which="both")
    if len(groups) > 1:
        ax1.legend(fontsize=7)
    kinds = sorted(set(result.column("kind")))
    ax1.set_title(f"sweep ({result.method}); orbits: {', '.join(kinds)}", fontsize=10)
    return fig


#: A two-quantity sweep with at least this many values of each is drawn as heat maps.
MAP_VALUES = 5


def _is_map(result) -> bool:
    if len(result.names) != 2:
        return False
    a, b = (np.unique(result.column(n)) for n in result.names)
    return len(a) >= MAP_VALUES and len(b) >= MAP_VALUES and len(a) * len(b) == len(result.column("kind"))


def _geometric(values: np.ndarray) -> bool:
    """Positive values with a constant ratio (a ``--log`` range)."""
    if len(values) < 3 or not np.all(values > 0):
        return False
    steps = np.diff(np.log(values))
    return bool(np.allclose(steps, steps[0], rtol=1e-6))


def _figure_sweep_map(result, unit: str, scale: float, log: bool, second_unit: str = "SI", second_scale: float = 1.0):
    """Heat maps of frequency and amplitude over a grid of two quantities, with
    the separatrix and fold curves (contours of the ``orbit`` and
    ``equilibria`` columns)."""
    first, second = result.names
    xs, ys = np.unique(result.column(first)), np.unique(result.column(second))
    shape = (len(xs), len(ys))  # grid order: the second quantity fastest

    def grid(key, dtype=float):
        return np.asarray(result.column(key), dtype=dtype).reshape(shape).T  # rows: the second quantity

    X, Y = xs / scale, ys / second_scale
    over = (np.asarray(result.column("orbit")) == "over the saddle").reshape(shape).T.astype(float)
    count = grid("equilibria")
    fig, axes = plt.subplots(1, 2, figsize=(12, 5), sharey=True)
    for ax, key, label in (
        (axes[0], "frequency_hz", "frequency (Hz)"),
        (axes[1], "amplitude", "amplitude (volume fraction)"),
    ):
        values = np.ma.masked_invalid(grid(key))
        ax.set_facecolor("0.85")  # points with no value: failed, unbounded, at rest
        finite = values.compressed()
        positive = finite[finite > 0]
        # a colour scale in decades where the values span more than a decade and a half
        norm = (
            matplotlib.colors.LogNorm(positive.min(), positive.max())
            if len(positive) == len(finite) and len(positive) and positive.max() > 30 * positive.min()
            else None
        )
        mesh = ax.pcolormesh(X, Y, values, shading="nearest", cmap="viridis", norm=norm)
        fig.colorbar(mesh, ax=ax, label=label)
        handles = []
        if np.any(over > 0) and np.any(over == 0):
            ax.contour(X, Y, over, levels=[0.5], colors="k", linewidths=1.4)
            handles.append(Line2D([], [], color="k", lw=1.4, label="separatrix"))
        known = count >= 0
        if np.any(known) and len(np.unique(count[known])) > 1:
            levels = np.unique(count[known])[:-1] + 0.5
            ax.contour(
                X, Y, np.where(known, count, np.nan), levels=levels, colors="tab:red", linestyles="--", linewidths=1.2
            )
            handles.append(Line2D([], [], color="tab:red", ls="--", lw=1.2, label="fold"))
        if handles:
            ax.legend(handles=handles, fontsize=8, loc="best")
        ax.set_xlabel(_axis_label(first, unit))
        if log:
            ax.set_xscale("log")
            if _geometric(Y):
                ax.set_yscale("log")
    axes[0].set_ylabel(_axis_label(second, second_unit))
    kinds = sorted(set(result.column("orbit")))
    fig.suptitle(
        f"sweep ({result.method}), {len(result.column('kind'))} points; orbits: {', '.join(kinds)}", fontsize=10
    )
    return fig


def plot_sweep(
    result,
    path,
    unit: str = "1",
    scale: float = 1.0,
    log: bool = False,
    second_unit: str = "SI",
    second_scale: float = 1.0,
) -> Path:
    """Write :func:`figure_sweep` to ``path``.

    Parameters
    ----------
    result, unit, scale, log, second_unit, second_scale
        As :func:`figure_sweep`.
    path : str or path-like
        The file; its suffix picks the format.

    Returns
    -------
    pathlib.Path

    Examples
    --------
    >>> import granosc, pathlib, tempfile
    >>> from concurrent.futures import ThreadPoolExecutor
    >>> swept = granosc.sweep(granosc.scenario_model("fig6").model, {"K": [41.0, 410.9]}, nu=0.6007,
    ...                       executor=ThreadPoolExecutor(1))
    >>> plot_sweep(swept, pathlib.Path(tempfile.mkdtemp()) / "sweep.png").name
    'sweep.png'
    """
    return _save(figure_sweep(result, unit, scale, log, second_unit, second_scale), path)


# -- spectra of measured series (granosc.analysis.spectrum) ----------------------------------


def spectrum_panel(ax, s: SeriesSpectrum, label: str, hz_per_unit: float | None = None) -> None:
    """Draw one signal's spectrum on ``ax``: the Welch spectrum, its
    running-median background, the significance threshold and the line with
    its uncertainty (red when significant, grey when not), log-log.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    s : granosc.analysis.spectrum.SeriesSpectrum
        The analysis (:func:`granosc.analysis.spectrum.analyse_series`).
    label : str
        The panel's title (and what a constant signal is called).
    hz_per_unit : float, optional
        Hz per unit of the frequency axis: a second axis in Hz on top (a DEM run's ``1 / sqrt(d/g)``).

    Examples
    --------
    >>> import numpy as np
    >>> from granosc.analysis.spectrum import analyse_series
    >>> t = np.arange(2000) * 0.1
    >>> s = analyse_series(t, np.sin(2 * np.pi * 0.5 * t) + np.random.default_rng(1).normal(0, 0.3, t.size), "x")
    >>> fig, ax = plt.subplots()
    >>> spectrum_panel(ax, s, "x")
    >>> ax.get_title(), ax.get_xscale()
    ('x', 'log')
    >>> plt.close(fig)
    """
    if s.frequencies.size == 0:
        ax.text(0.5, 0.5, f"{label}: constant", transform=ax.transAxes, ha="center")
        return
    f = s.frequencies[1:]
    ax.loglog(f, s.power[1:], lw=0.8, label="spectrum (Welch)")
    ax.loglog(f, s.background[1:], lw=0.8, color="0.4", label="background (running median)")
    if s.line is not None:
        ax.loglog(
            f,
            s.background[1:] * s.line.threshold,
            lw=0.6,
            ls="--",
            color="0.4",
            label=f"threshold, false alarm {s.false_alarm_level:g}",
        )
        ln = s.line
        colour = "C3" if s.significant else "0.6"
        ax.axvspan(ln.frequency - ln.uncertainty, ln.frequency + ln.uncertainty, color=colour, alpha=0.3)
        ax.axvline(
            ln.frequency,
            color=colour,
            lw=0.8,
            label=f"{'line' if s.significant else 'no significant line'}: {ln.frequency:.4g} +- {ln.uncertainty:.2g}",
        )
    ax.set_title(label, fontsize=9)
    ax.legend(fontsize=7)
    if hz_per_unit:
        top = ax.secondary_xaxis("top", functions=(lambda x: x * hz_per_unit, lambda x: x / hz_per_unit))
        top.set_xlabel("Hz", fontsize=8)


def figure_signals(time, results: list[SeriesSpectrum], values: dict[str, np.ndarray] | None = None):
    """For ``granosc spectrum --plot``: each signal (its transient shaded) beside its spectrum.

    Parameters
    ----------
    time : array_like
        The sample times.
    results : list of granosc.analysis.spectrum.SeriesSpectrum
        From :func:`granosc.analysis.spectrum.spectrum`.
    values : dict of str to array_like, optional
        The signals, by the results' names (without them, the left panels are empty).

    Returns
    -------
    matplotlib.figure.Figure
        One row per signal: the signal against time, its spectrum (frequency in 1 / unit of time).

    Examples
    --------
    >>> import numpy as np
    >>> from granosc.analysis.spectrum import Series, spectrum
    >>> t = np.arange(1000) * 0.1
    >>> series = Series("demo", "t", t, {"a": np.sin(2 * np.pi * 0.5 * t)})
    >>> fig = figure_signals(t, spectrum(series), series.signals)
    >>> [ax.get_title() for ax in fig.axes]
    ['a (orange: settling transient)', 'a']
    >>> plt.close(fig)
    """
    t = np.asarray(time, dtype=float)
    fig, axes = plt.subplots(len(results), 2, figsize=(11, 2.6 * len(results)), squeeze=False)
    for (left, right), r in zip(axes, results, strict=True):
        if values is not None and r.name in values:
            left.plot(t, values[r.name], lw=0.6)
            left.axvspan(t[0], r.transient.end_time, color="C1", alpha=0.2, lw=0)
        left.set_title(f"{r.name} (orange: settling transient)", fontsize=9)
        spectrum_panel(right, r, r.name)
    axes[-1, 0].set_xlabel("t")
    axes[-1, 1].set_xlabel("frequency (1 / unit of t)")
    fig.tight_layout()
    return fig


def plot_signals(time, results: list[SeriesSpectrum], values: dict[str, np.ndarray], path) -> Path:
    """Write :func:`figure_signals` to ``path`` (a figure format by its extension).

    Parameters
    ----------
    time : array_like
        The sample times.
    results : list of granosc.analysis.spectrum.SeriesSpectrum
        The analyses.
    values : dict of str to array_like
        The signals, by the results' names.
    path : str or path-like
        The file.

    Returns
    -------
    pathlib.Path

    Examples
    --------
    >>> import numpy as np, pathlib, tempfile
    >>> from granosc.analysis.spectrum import Series, spectrum
    >>> t = np.arange(1000) * 0.1
    >>> series = Series("demo", "t", t, {"a": np.sin(2 * np.pi * 0.5 * t)})
    >>> plot_signals(t, spectrum(series), series.signals, pathlib.Path(tempfile.mkdtemp()) / "a.png").name
    'a.png'
    """
    fig = figure_signals(time, results, values)
    try:
        return save_figure(fig, path, dpi=120)
    finally:
        plt.close(fig)
