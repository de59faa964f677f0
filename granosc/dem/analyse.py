"""What a LAMMPS chute-flow run shows: ``granosc dem analyse`` (issue 11, item 3).

Reads the outputs of a deck :mod:`granosc.dem.deck` wrote (``series.dat``
from ``fix ave/time``, ``slabs.dat`` from ``fix ave/chunk``; the run may
still be going), converts them to reduced and SI units as its ``deck.json``
says, and analyses the stage at the target inclination with
:func:`granosc.analysis.spectrum.analyse_series`: the volume fraction in
every slab and its oscillation amplitude, the dominant frequency of the
paper's slab (``33 d < z < 35 d``) and of the centre-of-mass height with
their uncertainties, and whether the flow is steady, stopping or
accelerating.  Figures of the series and the spectra (matplotlib, Agg).

Readers
-------
:func:`read_ave_time` and :func:`read_ave_chunk` (from
:mod:`granosc.dem.lammps_files`, the one reader of these formats, which the
stitcher of :mod:`granosc.dem.run` uses too) read LAMMPS's own formats
(``fix ave/time`` in scalar mode: comment lines, the second naming the
columns, then one row per sample; ``fix ave/chunk``: three comment lines,
then per sample a line ``step chunks count`` and one row per chunk).  A file
a run is still writing may end in a line without its newline, or a block with
fewer rows than chunks: that last sample is left out (``partial``).  A file
that holds a step twice keeps the last rows written for it.  A run that
``granosc dem run`` resumed and that is still going has its newest samples
in the part files its ``run.json`` lists (``parts``, stitched into
``series.dat`` and ``slabs.dat`` when it ends): they are read after the
stitched files, each replacing what came before from its first step on.
Anything else that is not the format is a :class:`ConfigError` naming the
file and the line.

Conventions
-----------
Times are ``step x timestep`` (exact, where LAMMPS's printed ``v_t`` has six
digits); reduced units ``d = m = g = 1`` (times in ``sqrt(d/g)``,
frequencies in ``sqrt(g/d)``: cycles per ``sqrt(d/g)``), SI from
``deck.json``'s ``unit_of_time`` and ``unit_of_length`` (frequencies in Hz
of the model's grains).  The volume fraction of a slab is ``nu = (pi/6) n``
(``n`` its number density in ``1/d^3``); that of a band of slabs the mean of
the slabs whose faces lie in it.  Only the stage at the target inclination
(from ``steps.prep_end``) is analysed, from the end of the flow's settling
transient: the latest of the transients MSER-5 finds in its series
(:func:`granosc.analysis.spectrum.settling_transient`; the flow has settled
when all of them have, and a spectrum of the band while the velocity still
falls would mix the states it passes through).

Flow state
    A straight line fitted to the mean velocity ``vx`` after its transient
    (its second half when it never settled).  The flow is **stopped** when
    the mean velocity is below :data:`STOPPED_VELOCITY`; else **stopping**
    (or **accelerating**) when the line falls (rises) by more than
    :data:`TREND_TOLERANCE` of the mean velocity over the window analysed
    *and* its slope is :data:`TREND_SIGNIFICANCE` standard errors from zero
    (the error of an ordinary least-squares slope times the square root of
    the residuals' integrated autocorrelation time, so that a slow
    oscillation is not taken for a trend); otherwise **steady**.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..analysis.spectrum import (
    FALSE_ALARM,
    MIN_SAMPLES,
    SeriesSpectrum,
    Transient,
    analyse_series,
    band_amplitude,
    settling_transient,
)
from ..errors import AnalysisError, ConfigError, ParameterError
from ..kinds import Kind
from .deck import GRAIN_VOLUME, SERIES_FILE, SLABS_FILE, read_meta

# the readers of LAMMPS's formats live in lammps_files (one reader for the analyses and the stitcher), re-exported
from .lammps_files import AveChunk, AveTime, read_ave_chunk, read_ave_time, read_text

__all__ = [
    "EMPTY_SLAB",
    "PAPER_BAND",
    "STOPPED_VELOCITY",
    "TREND_SIGNIFICANCE",
    "TREND_TOLERANCE",
    "AveChunk",
    "AveTime",
    "DemAnalysis",
    "DemUnits",
    "FlowState",
    "FlowTrend",
    "SlabResult",
    "analyse_run",
    "figure_series",
    "figure_slabs",
    "figure_spectra",
    "plot_run",
    "read_ave_chunk",
    "read_ave_time",
]

#: The slab of the paper's volume fraction: ``33 d < z < 35 d``.
PAPER_BAND = (33.0, 35.0)
#: Below this mean velocity (``sqrt(g d)``) the flow has stopped.
STOPPED_VELOCITY = 0.01
#: A trend of the mean velocity that changes it by more than this fraction over the window analysed.
TREND_TOLERANCE = 0.05
#: ... and whose slope is this many standard errors from zero, makes the flow stopping or accelerating.
TREND_SIGNIFICANCE = 3.0
#: A slab whose mean volume fraction is below this holds (almost) no grains: above the surface.
EMPTY_SLAB = 0.05
#: The series analysed for a line, by their column in ``series.dat`` (deck.py's SERIES_COLUMNS after the step).
SIGNALS = {
    "z_com": ("v_zcm", "d"),
    "vx_mean": ("v_vx", "sqrt(g d)"),
    "ke_per_grain": ("v_ke", "m g d"),
    "coordination": ("c_coord", "1"),
}


class FlowState(Kind):
    """What the mean velocity does after the transient.

    Examples
    --------
    >>> FlowState("steady") is FlowState.STEADY
    True
    """

    STEADY = "steady"
    STOPPING = "stopping"
    ACCELERATING = "accelerating"
    STOPPED = "stopped"


# -- the run ------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class DemUnits:
    """The reduced units of a deck's grains in SI, and its run's steps (from ``deck.json``).

    Attributes
    ----------
    d : float
        Grain diameter, m (the unit of length).
    time : float
        ``sqrt(d/g)``, s.
    timestep : float
        LAMMPS's timestep, ``sqrt(d/g)``.
    prep_end, total : int
        The steps the preparation and the run end at.
    slab_width : float
        Thickness of the slabs, d.
    angle : float
        The target inclination, deg.
    kn : float
        The normal contact stiffness, ``m g/d``.
    name : str
        The model's name.

    Examples
    --------
    >>> u = DemUnits(4e-4, 0.0063855, 3.18e-4, 314314, 3456198, 1.0, 19.5, 2e4, "fig6")
    >>> round(u.hz(0.4), 2), round(u.velocity, 4)  # Hz, m/s
    (62.64, 0.0626)
    """

    d: float
    time: float
    timestep: float
    prep_end: int
    total: int
    slab_width: float
    angle: float
    kn: float
    name: str

    @property
    def velocity(self) -> float:
        """``sqrt(g d)``, m/s.

        Examples
        --------
        >>> DemUnits(1.0, 1.0, 1e-3, 0, 10, 1.0, 20.0, 1e4, "x").velocity
        1.0
        """
        return self.d / self.time

    def hz(self, frequency: float) -> float:
        """A frequency in ``sqrt(g/d)`` in Hz.

        Parameters
        ----------
        frequency : float
            Cycles per ``sqrt(d/g)``.

        Examples
        --------
        >>> DemUnits(1.0, 0.5, 1e-3, 0, 10, 1.0, 20.0, 1e4, "x").hz(1.0)
        2.0
        """
        return frequency / self.time


def _deck_units(directory: Path) -> DemUnits:
    def pick(meta):
        si, reduced, steps = meta["si"], meta["reduced"], meta["steps"]
        return DemUnits(
            d=float(si["unit_of_length"]),
            time=float(si["unit_of_time"]),
            timestep=float(reduced["timestep"]),
            prep_end=int(steps["prep_end"]),
            total=int(steps["total"]),
            slab_width=float(meta["outputs"]["slabs"]["slab_width"]),
            angle=float(reduced["angle_deg"]),
            kn=float(reduced["kn"]),
            name=str(meta.get("model", {}).get("name", "")),
        )

    return read_meta(directory, pick)


@dataclass(frozen=True)
class FlowTrend:
    """The mean velocity's trend after its transient (the module's "Flow state").

    Attributes
    ----------
    state : FlowState
        Steady, stopping, accelerating or stopped.
    start : float
        Where the fitted window starts, ``sqrt(d/g)``.
    duration : float
        Its length, ``sqrt(d/g)``.
    mean : float
        Mean velocity over it, ``sqrt(g d)``.
    slope, slope_error : float
        The fitted line's slope and its standard error, ``sqrt(g d)`` per ``sqrt(d/g)`` (i.e. ``g``).
    change : float
        ``slope x duration / mean``: the relative change over the window.
    settled : bool
        Whether the velocity's transient ended in the first half of the stage.

    Examples
    --------
    >>> FlowTrend(FlowState.STEADY, 100.0, 500.0, 2.0, 1e-5, 1e-5, 0.0025, True).to_dict()["state"]
    'steady'
    """

    state: FlowState
    start: float
    duration: float
    mean: float
    slope: float
    slope_error: float
    change: float
    settled: bool

    def to_dict(self) -> dict[str, Any]:
        """The fields, for JSON.

        Examples
        --------
        >>> FlowTrend(FlowState.STOPPING, 0.0, 1.0, 1.0, -1.0, 0.1, -1.0, False).to_dict()["change"]
        -1.0
        """
        return {
            "state": str(self.state),
            "start": self.start,
            "duration": self.duration,
            "mean": self.mean,
            "slope": self.slope,
            "slope_error": self.slope_error,
            "change": self.change,
            "settled": self.settled,
            "tolerance": TREND_TOLERANCE,
            "significance": TREND_SIGNIFICANCE,
        }


def _integrated_autocorrelation(r: np.ndarray) -> float:
    """``1 + 2 sum rho_k`` over the initial positive run of the autocorrelation of ``r`` (Geyer's cut)."""
    r = r - r.mean()
    n = r.size
    spectrum = np.fft.rfft(r, 2 * n)
    acf = np.fft.irfft(spectrum * np.conj(spectrum))[:n]
    if acf[0] <= 0:
        return 1.0
    acf = acf / acf[0]
    negative = np.flatnonzero(acf[1:] <= 0)
    stop = int(negative[0]) + 1 if negative.size else n
    return float(max(1.0, 1.0 + 2.0 * acf[1:stop].sum()))


def _flow_trend(t: np.ndarray, v: np.ndarray, transient: Transient) -> FlowTrend:
    tt, vv = t[transient.end_index :], v[transient.end_index :]
    mean = float(vv.mean())
    centred = tt - tt.mean()
    slope = float(centred @ (vv - mean) / (centred @ centred))
    residual = vv - mean - slope * centred
    dof = max(1, vv.size - 2)
    error = math.sqrt(float(residual @ residual) / dof / float(centred @ centred))
    error *= math.sqrt(_integrated_autocorrelation(residual))
    duration = float(tt[-1] - tt[0])
    change = slope * duration / mean if mean != 0 else 0.0  # no flow: STOPPED below, whatever the slope
    if abs(mean) < STOPPED_VELOCITY:
        state = FlowState.STOPPED
    elif abs(change) > TREND_TOLERANCE and abs(slope) > TREND_SIGNIFICANCE * error:
        state = FlowState.STOPPING if change < 0 else FlowState.ACCELERATING
    else:
        state = FlowState.STEADY
    return FlowTrend(
        state=state,
        start=float(tt[0]),
        duration=duration,
        mean=mean,
        slope=slope,
        slope_error=error,
        change=float(change),
        settled=transient.settled,
    )


@dataclass(frozen=True)
class SlabResult:
    """The volume fraction of one slab over the target stage.

    Attributes
    ----------
    chunk : int
        LAMMPS's chunk number (1 at the floor).
    z_low, z_high : float
        Its faces, d.
    mean, rms : float
        Mean volume fraction and its standard deviation after the slab's transient.
    amplitude : float
        Amplitude of its oscillation at the paper slab's line (within the line's half width, at least
        two resolution bins), from the slab's own spectrum.
    spectrum : SeriesSpectrum or None
        Its own analysis (None for a slab with too few grains, mean below :data:`EMPTY_SLAB`).

    Examples
    --------
    >>> SlabResult(34, 33.0, 34.0, 0.57, 0.02, 0.004, None).to_dict()["z_low"]
    33.0
    """

    chunk: int
    z_low: float
    z_high: float
    mean: float
    rms: float
    amplitude: float
    spectrum: SeriesSpectrum | None = field(repr=False)

    def to_dict(self) -> dict[str, Any]:
        """Plain data for JSON (the slab's own line and verdict, not its spectrum).

        Examples
        --------
        >>> SlabResult(1, 0.0, 1.0, 0.0, 0.0, 0.0, None).to_dict()["verdict"] is None
        True
        """
        s = self.spectrum
        return {
            "chunk": self.chunk,
            "z_low": self.z_low,
            "z_high": self.z_high,
            "mean": self.mean,
            "rms": self.rms,
            "amplitude": self.amplitude,
            "verdict": str(s.verdict) if s else None,
            "frequency": s.line.frequency if s and s.line else None,
            "transient_end": s.transient.end_time if s else None,
        }


@dataclass(frozen=True)
class DemAnalysis:
    """What :func:`analyse_run` finds in a run's outputs.

    Attributes
    ----------
    directory : pathlib.Path
        The deck's directory.
    units : DemUnits
        The grains' units and the run's steps.
    last_step : int
        The last step in both files.
    partial : bool
        A file ended in a sample being written (left out).
    stage_start : float
        Where the target stage starts, ``sqrt(d/g)``.
    time : numpy.ndarray
        Sample times, ``sqrt(d/g)`` (the whole run).
    series : dict of str to numpy.ndarray
        ``z_com`` (d), ``vx_mean`` (``sqrt(g d)``), ``ke_per_grain`` (``m g d``), ``coordination``, and
        ``nu_band`` (the volume fraction in the band), over the whole run.
    band : tuple of float
        The band's faces, d.
    signals : dict of str to SeriesSpectrum
        The analysis of each series over the target stage.
    flow : FlowTrend
        Steady, stopping or accelerating.
    slabs : list of SlabResult
        Every slab.
    false_alarm : float
        The false-alarm level of the verdicts.
    transient : Transient
        The flow's settling transient: the latest of its series' own (MSER-5), used for all of them.
    own_transients : dict of str to float
        Where each series' own transient ends, ``sqrt(d/g)``.

    Examples
    --------
    >>> DemAnalysis.__name__
    'DemAnalysis'
    """

    directory: Path
    units: DemUnits
    last_step: int
    partial: bool
    stage_start: float
    time: np.ndarray = field(repr=False)
    series: dict[str, np.ndarray] = field(repr=False)
    band: tuple[float, float]
    signals: dict[str, SeriesSpectrum] = field(repr=False)
    flow: FlowTrend
    slabs: list[SlabResult] = field(repr=False)
    false_alarm: float = FALSE_ALARM
    transient: Transient | None = None
    own_transients: dict[str, float] = field(default_factory=dict, repr=False)

    @property
    def finished(self) -> bool:
        """Whether the outputs reach the run's last step.

        Examples
        --------
        >>> DemAnalysis.finished.__doc__.split()[0]
        'Whether'
        """
        return self.last_step >= self.units.total

    def _line_dict(self, s: SeriesSpectrum) -> dict[str, Any]:
        out = s.to_dict()
        if s.line is not None:
            out["line"].update(
                frequency_hz=self.units.hz(s.line.frequency),
                uncertainty_hz=self.units.hz(s.line.uncertainty),
                width_hz=self.units.hz(s.line.width),
            )
        out["transient"]["end_time_s"] = s.transient.end_time * self.units.time
        return out

    def to_dict(self) -> dict[str, Any]:
        """Plain data for JSON (``granosc dem analyse --json``): reduced units, with ``_hz``/``_s``/``_si`` beside.

        Examples
        --------
        >>> "flow" in DemAnalysis.to_dict.__doc__
        True
        """
        u = self.units
        return {
            "directory": str(self.directory),
            "model": u.name,
            "angle_deg": u.angle,
            "kn": u.kn,
            "units": {
                "d_m": u.d,
                "time_s": u.time,
                "velocity_m_s": u.velocity,
                "frequency": "sqrt(g/d)",
                "frequency_hz_per_unit": 1.0 / u.time,
            },
            "last_step": self.last_step,
            "total_steps": u.total,
            "finished": self.finished,
            "partial": self.partial,
            "stage_start": self.stage_start,
            "time_analysed_to": float(self.time[-1]),
            "band": list(self.band),
            "false_alarm_level": self.false_alarm,
            "transient": {**self.transient.to_dict(), "own": self.own_transients} if self.transient else None,
            "flow": {**self.flow.to_dict(), "mean_si": self.flow.mean * u.velocity},
            "signals": {name: self._line_dict(s) for name, s in self.signals.items()},
            "slabs": [s.to_dict() for s in self.slabs],
        }

    def report(self) -> list[str]:
        """The lines ``granosc dem analyse`` prints.

        Examples
        --------
        >>> "report" in dir(DemAnalysis)
        True
        """
        u = self.units
        out = [
            (
                f"deck: {self.directory} ({u.name}, {u.angle:g} deg, kn = {u.kn:g} m g/d); d = {u.d:g} m, "
                f"sqrt(d/g) = {u.time:.4g} s, sqrt(g/d) = {1 / u.time:.4g} Hz"
            ),
            (
                f"run: step {self.last_step} of {u.total} ({'finished' if self.finished else 'not finished'}"
                f"{'; a sample being written left out' if self.partial else ''}); target stage from t = "
                f"{self.stage_start:g} to {self.time[-1]:.6g} sqrt(d/g)"
            ),
        ]
        if self.transient is not None:
            tr = self.transient
            out.append(
                f"settled: from t = {tr.end_time:.6g} sqrt(d/g) ({tr.method}"
                f"{'' if tr.settled else '; it never settled: its second half'}); own transients end at "
                + ", ".join(f"{name} {end:.5g}" for name, end in self.own_transients.items())
            )
        f = self.flow
        out.append(
            f"flow: {f.state}: mean velocity {f.mean:.4g} sqrt(g d) ({f.mean * u.velocity:.4g} m/s) over "
            f"t = {f.start:.5g} to {f.start + f.duration:.5g}; trend {f.slope:.3g} +- {f.slope_error:.2g} "
            f"g, {100 * f.change:+.3g} % over the window (threshold {100 * TREND_TOLERANCE:g} % and "
            f"{TREND_SIGNIFICANCE:g} standard errors){'' if f.settled else '; the velocity never settled'}"
        )
        if f.state != FlowState.STEADY:
            out.append(
                f"note: the flow is {f.state}: the lines below are those of a changing flow, not of a steady one"
            )
        labels = {
            "nu_band": f"nu({self.band[0]:g}-{self.band[1]:g} d)",
            "z_com": "z_com (d)",
            "vx_mean": "vx (sqrt(g d))",
            "ke_per_grain": "ke (m g d)",
            "coordination": "coordination",
        }
        for name, s in self.signals.items():
            out.append(f"{labels.get(name, name)}: " + self._line_text(s))
        band = self.signals["nu_band"]
        at = (
            f"at the line of nu({self.band[0]:g}-{self.band[1]:g} d)"
            if band.significant
            else f"at the candidate frequency of nu({self.band[0]:g}-{self.band[1]:g} d), which has no significant line"
        )
        out.append(f"slabs (nu = pi/6 n; amplitude {at}):")
        out.append("   z (d)     mean nu   rms      amplitude  own line")
        for slab in self.slabs:
            if slab.spectrum is None:
                continue
            own = slab.spectrum
            mark = f"{own.line.frequency:.3g} sqrt(g/d)" if own.significant and own.line is not None else "none"
            out.append(
                f"  {slab.z_low:4g}-{slab.z_high:<4g}  {slab.mean:.4f}    {slab.rms:.4f}   "
                f"{slab.amplitude:.2e}   {mark}"
            )
        return out

    def _line_text(self, s: SeriesSpectrum) -> str:
        u = self.units
        head = f"mean {s.mean:.5g}, rms {s.rms:.3g} over {s.duration:.5g} sqrt(d/g)"
        if s.line is None:
            return head + "; constant"
        ln = s.line
        verdict = "significant" if s.significant else "not significant"
        return (
            head + f"; line at {ln.frequency:.4g} +- {ln.uncertainty:.2g} sqrt(g/d) = "
            f"{u.hz(ln.frequency):.4g} +- {u.hz(ln.uncertainty):.2g} Hz (half width {ln.width:.2g}), "
            f"{ln.ratio:.3g} x background, {verdict} (threshold {ln.threshold:.3g} at false alarm "
            f"{self.false_alarm:g}), amplitude {ln.amplitude:.3g}"
        )


def _aligned(series: AveTime, slabs: AveChunk) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Steps present in both files, and where they are in each."""
    common, a, b = np.intersect1d(series.steps, slabs.steps, assume_unique=True, return_indices=True)
    return common, a, b


def _unstitched_parts(directory: Path) -> list[tuple[int, Path, Path]]:
    """The resumed parts ``granosc dem run`` has not stitched into series.dat and slabs.dat yet (a run
    resumed and still going): ``(first step, series file, slabs file)`` from its ``run.json``, in order."""
    from .run import STATE_FILE

    path = directory / STATE_FILE
    if not path.is_file():
        return []
    try:
        parts = json.loads(read_text(path)).get("parts", [])
        found = [(int(p["from"]), directory / str(p["series"]), directory / str(p["slabs"])) for p in parts]
    except (json.JSONDecodeError, AttributeError, KeyError, TypeError, ValueError):
        raise ConfigError(f"{path}: its 'parts' are not those granosc dem run writes") from None
    return sorted(p for p in found if p[1].is_file() and p[2].is_file())


def _joined_time(base: AveTime, part: AveTime, start: int) -> AveTime:
    """``base`` up to step ``start`` (what an interrupted part wrote past it is replaced), then ``part``."""
    if part.names != base.names:
        raise ConfigError(f"{part.path}: columns {', '.join(part.names)}; {base.path} has {', '.join(base.names)}")
    keep = base.steps < start
    return AveTime(
        path=base.path,
        names=base.names,
        steps=np.concatenate([base.steps[keep], part.steps]),
        values={n: np.concatenate([base.values[n][keep], part.values[n]]) for n in base.names},
        partial=part.partial,
    )


def _joined_chunk(base: AveChunk, part: AveChunk, start: int) -> AveChunk:
    """As :func:`_joined_time`, for ``fix ave/chunk`` files."""
    if part.names != base.names or (part.steps.size and base.steps.size and part.chunks != base.chunks):
        raise ConfigError(f"{part.path}: not the chunks and columns of {base.path}")
    keep = base.steps < start
    values = np.concatenate([base.values[keep], part.values]) if base.steps.size else part.values
    return AveChunk(
        path=base.path,
        names=base.names,
        steps=np.concatenate([base.steps[keep], part.steps]),
        values=values,
        partial=part.partial,
    )


def analyse_run(directory, *, false_alarm: float = FALSE_ALARM, band: tuple[float, float] = PAPER_BAND) -> DemAnalysis:
    """Analyse the outputs of a run of a deck granosc wrote (the module's notes).

    Parameters
    ----------
    directory : str or path-like
        The deck's directory (``deck.json``, ``series.dat``, ``slabs.dat``); only read.
    false_alarm : float
        The false-alarm level of the line verdicts.
    band : tuple of float
        The band of slabs whose volume fraction is analysed (d; default :data:`PAPER_BAND`).

    Raises
    ------
    ConfigError
        Not a deck's directory, no outputs yet, a file not in LAMMPS's format, a column missing.
    AnalysisError
        Fewer than :data:`granosc.analysis.spectrum.MIN_SAMPLES` samples at the target inclination.
    ParameterError
        A band that holds no slab.

    Examples
    --------
    >>> analyse_run("/nonexistent")
    Traceback (most recent call last):
    ...
    granosc.errors.ConfigError: /nonexistent: no such directory; expected a deck granosc dem deck wrote
    """
    directory = Path(directory)
    u = _deck_units(directory)
    for name in (SERIES_FILE, SLABS_FILE):
        if not (directory / name).is_file():
            raise ConfigError(
                f"{directory}: no {name} yet; expected the outputs of a LAMMPS run of the deck "
                f"(run it: cd {directory} && lmp -in in.chute)"
            )
    ser = read_ave_time(directory / SERIES_FILE)
    slabs = read_ave_chunk(directory / SLABS_FILE)
    for start, series_part, slabs_part in _unstitched_parts(directory):
        ser = _joined_time(ser, read_ave_time(series_part), start)
        slabs = _joined_chunk(slabs, read_ave_chunk(slabs_part), start)
    for name, _unit in SIGNALS.values():
        if name not in ser.names:
            raise ConfigError(
                f"{ser.path}: no column {name!r}; it has {', '.join(ser.names)} (not a series granosc "
                "dem deck asked for)"
            )
    for name in ("Coord1", "density/number"):
        slabs.column(name)
    steps, ia, ib = _aligned(ser, slabs)
    t = steps * u.timestep
    stage = steps >= u.prep_end
    count = int(stage.sum())
    if count < MIN_SAMPLES:
        raise AnalysisError(
            f"{directory}: {count} samples at the target inclination (from step {u.prep_end}, the "
            f"outputs reach step {int(steps[-1]) if steps.size else 0}); expected at least "
            f"{MIN_SAMPLES}: let the run go on"
        )
    coords = slabs.column("Coord1")[0]
    half = u.slab_width / 2
    lo, hi = float(band[0]), float(band[1])
    if not lo < hi:
        raise ParameterError(f"band = {lo:g}:{hi:g} d; expected low < high")
    eps = 1e-9 * u.slab_width
    inside = np.flatnonzero((coords - half >= lo - eps) & (coords + half <= hi + eps))
    if inside.size == 0:
        raise ParameterError(
            f"band = {lo:g}:{hi:g} d holds no whole slab (slabs of {u.slab_width:g} d from "
            f"{coords[0] - half:g} to {coords[-1] + half:g} d); expected a band holding one or more slabs"
        )
    nu = GRAIN_VOLUME * slabs.column("density/number")[ib]
    series = {key: ser.values[name][ia] for key, (name, _unit) in SIGNALS.items()}
    series["nu_band"] = nu[:, inside].mean(axis=1)
    ts = t[stage]
    names = ("nu_band", "z_com", "vx_mean", "ke_per_grain", "coordination")
    # the flow has settled when all its series have: a spectrum of the band while the velocity still falls
    # would mix the states the flow passes through
    own = {name: settling_transient(series[name][stage], ts) for name in names}
    last = max(names, key=lambda name: own[name].end_index)
    transient = Transient(
        own[last].end_index,
        own[last].end_time,
        all(tr.settled for tr in own.values()),
        f"MSER-5, the latest of the flow's series: {last}",
    )
    signals: dict[str, SeriesSpectrum] = {}
    for name in names:
        signals[name] = analyse_series(
            ts, series[name][stage], name, false_alarm=false_alarm, transient=transient, label=f"{directory}: {name}"
        )
    flow = _flow_trend(ts, series["vx_mean"][stage], transient)
    ref = signals["nu_band"]
    reach = max(ref.line.width, 2 * ref.resolution) if ref.line else 0.0
    slab_results = []
    for c in range(nu.shape[1]):
        values = nu[stage, c]
        mean = float(values.mean())
        if mean < EMPTY_SLAB:
            slab_results.append(
                SlabResult(
                    c + 1, float(coords[c] - half), float(coords[c] + half), mean, float(values.std()), 0.0, None
                )
            )
            continue
        slab = analyse_series(ts, values, f"slab {c + 1}", false_alarm=false_alarm, transient=transient)
        amplitude = band_amplitude(slab, ref.line.frequency - reach, ref.line.frequency + reach) if ref.line else 0.0
        slab_results.append(
            SlabResult(c + 1, float(coords[c] - half), float(coords[c] + half), slab.mean, slab.rms, amplitude, slab)
        )
    return DemAnalysis(
        directory=directory,
        units=u,
        last_step=int(steps[-1]),
        partial=ser.partial or slabs.partial,
        stage_start=float(ts[0]),
        time=t,
        series=series,
        band=(lo, hi),
        signals=signals,
        flow=flow,
        slabs=slab_results,
        false_alarm=false_alarm,
        transient=transient,
        own_transients={name: own[name].end_time for name in names},
    )


# -- figures ------------------------------------------------------------------------------------------------


def _pyplot():
    # no backend forced (see granosc.output.plot): the CLI draws with Agg, a notebook inline
    import matplotlib.pyplot as plt

    return plt


def figure_series(result: DemAnalysis):
    """The run's series against time, the preparation and each transient shaded.

    Parameters
    ----------
    result : DemAnalysis
        From :func:`analyse_run`.

    Examples
    --------
    >>> figure_series.__name__
    'figure_series'
    """
    plt = _pyplot()
    names = ("nu_band", "z_com", "vx_mean", "ke_per_grain", "coordination")
    labels = {
        "nu_band": f"nu, {result.band[0]:g}-{result.band[1]:g} d",
        "z_com": "z_com (d)",
        "vx_mean": "vx (sqrt(g d))",
        "ke_per_grain": "ke per grain (m g d)",
        "coordination": "coordination",
    }
    fig, axes = plt.subplots(len(names), 1, figsize=(9, 2.0 * len(names)), sharex=True)
    t = result.time
    for ax, name in zip(axes, names, strict=True):
        ax.plot(t, result.series[name], lw=0.6)
        ax.axvspan(t[0], result.stage_start, color="0.85", lw=0)
        s = result.signals[name]
        ax.axvspan(result.stage_start, s.transient.end_time, color="C1", alpha=0.2, lw=0)
        ax.set_ylabel(labels[name], fontsize=8)
    f = result.flow
    axes[2].plot(
        [f.start, f.start + f.duration],
        [f.mean - f.slope * f.duration / 2, f.mean + f.slope * f.duration / 2],
        color="C3",
        lw=1,
        label=f"{f.state}: {100 * f.change:+.3g} % over the window",
    )
    axes[2].legend(fontsize=7)
    axes[-1].set_xlabel("t (sqrt(d/g)); grey: preparation, orange: settling transient")
    fig.suptitle(f"{result.units.name} at {result.units.angle:g} deg, kn = {result.units.kn:g} m g/d", fontsize=10)
    fig.tight_layout()
    return fig


def figure_spectra(result: DemAnalysis):
    """The spectra of the band's volume fraction, the centre-of-mass height and the others.

    Parameters
    ----------
    result : DemAnalysis
        From :func:`analyse_run`.

    Examples
    --------
    >>> figure_spectra.__name__
    'figure_spectra'
    """
    from ..output.plot import spectrum_panel

    plt = _pyplot()
    names = list(result.signals)
    fig, axes = plt.subplots(len(names), 1, figsize=(9, 2.4 * len(names)))
    for ax, name in zip(axes, names, strict=True):
        spectrum_panel(ax, result.signals[name], name, 1.0 / result.units.time)
    axes[-1].set_xlabel("frequency (sqrt(g/d))")
    fig.tight_layout()
    return fig


def figure_slabs(result: DemAnalysis):
    """Mean volume fraction and oscillation amplitude against height.

    Parameters
    ----------
    result : DemAnalysis
        From :func:`analyse_run`.

    Examples
    --------
    >>> figure_slabs.__name__
    'figure_slabs'
    """
    plt = _pyplot()
    z = np.array([(s.z_low + s.z_high) / 2 for s in result.slabs])
    mean = np.array([s.mean for s in result.slabs])
    rms = np.array([s.rms for s in result.slabs])
    amp = np.array([s.amplitude for s in result.slabs])
    fig, (a, b) = plt.subplots(1, 2, figsize=(8, 5), sharey=True)
    a.errorbar(mean, z, xerr=rms, fmt="o-", ms=2, lw=0.8, elinewidth=0.5)
    a.axhspan(*result.band, color="C1", alpha=0.2)
    a.set_xlabel("volume fraction (bars: rms)")
    a.set_ylabel("z (d)")
    b.plot(amp, z, "o-", ms=2, lw=0.8)
    b.axhspan(*result.band, color="C1", alpha=0.2)
    b.set_xlabel("amplitude at the band's line")
    fig.tight_layout()
    return fig


def plot_run(result: DemAnalysis, out, *, force: bool = False) -> list[Path]:
    """Write ``series.png``, ``spectra.png`` and ``slabs.png`` into the directory ``out``.

    Parameters
    ----------
    result : DemAnalysis
        From :func:`analyse_run`.
    out : str or path-like
        The directory (created if needed; holding only files granosc wrote, unless ``force``).
    force : bool
        Write into a directory holding other files.

    Raises
    ------
    ParameterError
        ``out`` is the run's own directory, or holds files granosc did not write (without ``force``).

    Examples
    --------
    >>> plot_run.__name__
    'plot_run'
    """
    from ..output.files import OutputDir, same_file, save_figure

    if same_file(out, result.directory):
        raise ParameterError(f"--plot {out}: the run's own directory; granosc never writes into it, give another")
    plt = _pyplot()
    directory = OutputDir(out, force=force)
    paths = []
    for name, make in (("series.png", figure_series), ("spectra.png", figure_spectra), ("slabs.png", figure_slabs)):
        fig = make(result)
        try:
            paths.append(save_figure(fig, directory.file(name), dpi=120))
        finally:
            plt.close(fig)
    directory.finish()
    return paths
