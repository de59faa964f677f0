"""Figures (matplotlib, headless): time series, phase portraits, pressure laws.

Every function writes a PNG (or any format matplotlib knows from the file
name) and returns the path.  The Agg backend is used, so no display is
needed.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..numeric.compile import compiled  # noqa: E402

__all__ = ["plot_trajectory", "plot_experiment", "plot_eos", "plot_bifurcation", "plot_sweep"]

_MARKERS = {"centre": ("o", "full"), "saddle": ("o", "none"), "degenerate": ("s", "full"), "boundary": ("X", "full")}


def _series(tr):
    if len(tr.sample_t):
        return tr.sample_t, tr.sample_nu, tr.sample_rate
    return tr.t, tr.nu, tr.rate


def _save(fig, path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130, bbox_inches="tight")
    plt.close(fig)
    return path


def plot_trajectory(tr, path, title: str = "") -> Path:
    """Volume fraction against time, and the orbit in the phase plane."""
    t, nu, rate = _series(tr)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4), gridspec_kw={"width_ratios": [2, 1]})
    ax1.plot(t, nu, lw=1.2)
    ax1.set_xlabel("time t (s)")
    ax1.set_ylabel("volume fraction ν")
    ax1.set_title(title or f"f = {tr.frequency_hz:.4g} Hz, amplitude {tr.amplitude:.3g}")
    ax1.ticklabel_format(axis="y", useOffset=False)
    ax2.plot(nu, rate, lw=1.0)
    ax2.set_xlabel("volume fraction ν")
    ax2.set_ylabel("rate dν/dt (1/s)")
    ax2.set_title("phase plane")
    ax2.ticklabel_format(axis="x", useOffset=False)
    ax2.tick_params(axis="x", labelrotation=30)  # long volume-fraction labels would overlap
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
    return _save(fig, path)


def plot_experiment(result, path) -> Path:
    """Every curve of an experiment: volume fraction against time (the paper's figures)."""
    fig, ax = plt.subplots(figsize=(9, 4.8))
    styles = ["-", "--", ":", "-."]
    values = sorted({c.value for c in result.curves})
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for c in result.curves:
        if c.trajectory is None:
            continue
        t, nu, _ = _series(c.trajectory)
        k = values.index(c.value)
        both_signs = len({cc.nu1 > 0 for cc in result.curves}) > 1
        style = ("--" if c.nu1 > 0 else "-") if both_signs else styles[k % len(styles)]
        ax.plot(t, nu, style, color=colours[k % len(colours)], lw=1.3,
                label=f"{c.label}: {c.trajectory.frequency_hz:.3g} Hz")
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("volume fraction ν")
    ax.set_title(result.title or result.figure, fontsize=10)
    ax.ticklabel_format(axis="y", useOffset=False)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    return _save(fig, path)


def plot_eos(result, path) -> Path:
    """The pressure law ``p1(nu)`` of each curve with its equilibria marked by
    stability (filled: centre, open: saddle, square: fold, cross: on an edge)
    and the law edges, beside the orbits in the phase plane."""
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.8))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    models, seen = [], set()
    for c in result.curves:
        if id(c.model) not in seen:
            seen.add(id(c.model))
            models.append(c)
    lo = min([nu for c in result.curves for nu, _ in c.equilibria]
             + [c.trajectory.nu_min for c in result.curves if c.trajectory is not None])
    hi = max([nu for c in result.curves for nu, _ in c.equilibria]
             + [c.trajectory.nu_max for c in result.curves if c.trajectory is not None])
    pad = 0.08 * (hi - lo) if hi > lo else 0.01
    grid = np.linspace(lo - pad, hi + pad, 1500)
    for k, c in enumerate(models):
        cm = compiled(c.model)
        colour = colours[k % len(colours)]
        name = c.label.split(",")[0]
        ax1.plot(grid, cm.p1_array(grid), color=colour, lw=1.2, label=name)
        for e in c.model.equilibria().equilibria:
            marker, fill = _MARKERS.get(e.kind, ("d", "full"))
            ax1.plot([e.nu], [0.0], marker=marker, fillstyle=fill, color=colour, ms=7, mew=1.5, ls="none")
        for e in c.model.equilibria().edges:
            ax1.axvline(e.nu, color=colour, ls=":", lw=0.8)
    # scale the axis to the collisional part: a stiff chain would flatten it
    first_edge = min((float(e.nu) for c in models for e in c.model.equilibria().edges), default=math.inf)
    soft = grid < first_edge
    if np.count_nonzero(soft) > 10:
        span = 1.5 * max(float(np.max(np.abs(compiled(c.model).p1_array(grid[soft])))) for c in models)
        if span > 0:
            ax1.set_ylim(-span, span)
    ax1.axhline(0.0, color="k", lw=0.6)
    ax1.set_xlabel("volume fraction ν")
    ax1.set_ylabel("pressure perturbation p₁ (Pa)")
    ax1.set_title("pressure law; ● centre  ○ saddle  ■ fold  ✕ edge; dotted: law edges", fontsize=9)
    ax1.ticklabel_format(axis="x", useOffset=False)
    ax1.legend(fontsize=8)
    both_signs = len({c.nu1 > 0 for c in result.curves}) > 1
    for c in result.curves:
        if c.trajectory is None:
            continue
        k = [m.value for m in models].index(c.value)
        t, nu, rate = _series(c.trajectory)
        ax2.plot(nu, rate, color=colours[k % len(colours)], lw=1.0, ls="--" if both_signs and c.nu1 > 0 else "-")
        ax2.plot([c.start], [c.rate], "k.", ms=5)
    ax2.set_xlabel("volume fraction ν")
    ax2.set_ylabel("rate dν/dt (1/s)")
    ax2.set_title("orbits in the phase plane (dots: starts)", fontsize=9)
    ax2.ticklabel_format(axis="x", useOffset=False)
    ax2.tick_params(axis="x", labelrotation=30)
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
    fig.suptitle(result.title or result.figure, fontsize=10)
    return _save(fig, path)


def _axis_label(name: str, unit: str) -> str:
    return name if unit in ("", "1") else f"{name} ({unit})"


def plot_bifurcation(result, path, unit: str = "1", scale: float = 1.0, log: bool = False) -> Path:
    """Equilibria against the varied quantity, by stability, with the folds.

    ``scale`` divides the values for display (e.g. the size of ``mg/d``)."""
    fig, ax = plt.subplots(figsize=(8, 5))
    styles = {"centre": dict(color="tab:blue", label="centre (stable)"),
              "saddle": dict(color="tab:red", label="saddle (unstable)"),
              "boundary": dict(color="k", marker="x", label="on a law edge")}
    for kind, style in styles.items():
        xs = [v / scale for v, eqs in zip(result.values, result.equilibria) for e in eqs if e.kind == kind]
        ys = [e.nu for eqs in result.equilibria for e in eqs if e.kind == kind]
        if xs:
            ax.scatter(xs, ys, s=4 if kind != "boundary" else 20, **{k: v for k, v in style.items()})
    for f in result.folds:
        ax.plot([f.value / scale], [f.nu], marker="*", ms=13, color="gold", mec="k", ls="none")
        ax.annotate(f"{f.kind} ({f.value / scale:.4g}, {f.nu:.4f})", (f.value / scale, f.nu), fontsize=7,
                    xytext=(5, 5), textcoords="offset points")
    if log:
        ax.set_xscale("log")
    ax.set_xlabel(_axis_label(result.name, unit))
    ax.set_ylabel("equilibrium volume fraction ν")
    ax.set_title("bifurcation diagram (★ spinodals)", fontsize=10)
    ax.ticklabel_format(axis="y", useOffset=False)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, markerscale=3)
    return _save(fig, path)


def plot_sweep(result, path, unit: str = "1", scale: float = 1.0, log: bool = False) -> Path:
    """Frequency (Hz) and amplitude against the first swept quantity (one line
    per value of a second one, if any)."""
    name = result.names[0]
    x = result.column(name) / scale
    freq, amp = result.column("frequency_hz"), result.column("amplitude")
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    if len(result.names) == 1:
        groups = [("", np.ones(len(x), dtype=bool))]
    else:
        other = result.column(result.names[1])
        groups = [(f"{result.names[1]} = {v:.4g}", other == v) for v in np.unique(other)[:12]]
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
    return _save(fig, path)
