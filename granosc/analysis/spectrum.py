"""The dominant oscillation of a measured time series (issue 11, item 3).

For any evenly sampled series, experimental or simulated (a CSV file through
:func:`read_series_csv`, or arrays), :func:`analyse_series` finds and removes
the settling transient, estimates the power spectrum, and reports the
dominant spectral line: its frequency with an uncertainty, its width, its
significance against the background and its amplitude, with a verdict on
whether there is a line at all.  ``granosc spectrum`` prints it; ``granosc
dem analyse`` applies it to a LAMMPS run's series.

The method, step by step (every number is a named constant below)
-----------------------------------------------------------------
Sampling
    The times must be increasing and evenly spaced: no gap between two
    samples may differ from the median gap by more than twice
    :data:`EVEN_SAMPLING_TOLERANCE` of it, and no sample may lie more than
    :data:`EVEN_SAMPLING_TOLERANCE` of a step off the uniform grid from the
    first time to the last (that leaves room for times printed with few
    digits, and none for a missing or repeated sample).  Every value must be
    finite.
Settling transient: MSER-5
    The Marginal Standard Error Rule of White (1997, Simulation 69, 323), the
    usual warm-up detector of simulation output analysis: the series is cut
    into batches of :data:`MSER_BATCH` samples, and the number ``d`` of
    leading batches dropped is the one that minimises the squared standard
    error of the mean of what remains, ``MSER(d) = sum_{j>d} (Z_j -
    mean)^2 / (b - d)^2`` (``Z_j`` the batch means, ``b`` their count).
    Dropping a batch that lies off the eventual level lowers it; dropping a
    batch of the stationary part raises it (fewer samples, same spread).  The
    minimum is sought over all ``d`` but the last :data:`MSER_TAIL` batches;
    when it falls in the second half of the series, the series has **not
    settled** (a trend or a transient as long as the record): it is reported
    so (``Transient.settled`` false), and the second half is analysed.
Spectrum: Welch
    ``scipy.signal.welch`` on what remains: :data:`SEGMENTS` segments with
    half overlap, Hann windows, each segment's linear trend removed; power
    spectral density in (unit of the signal)^2 per (unit of frequency).  Its
    resolution is ``df = 1/(segment length)``; its equivalent degrees of
    freedom ``nu`` follow from the window's overlap correlation (Percival &
    Walden 1993, eq. 292b: ``nu = 2K / (1 + 2 sum_m (1 - m/K) rho_m^2)``).
Background and significance
    The background ``B`` is the running median of the spectrum over a window
    symmetric about each bin, ``+-``:data:`BACKGROUND_FRACTION` of its
    frequency (at least :data:`BACKGROUND_MIN_BINS` bins either side where
    the spectrum has them, at most :data:`BACKGROUND_MAX_BINS`, never below
    bin :data:`BACKGROUND_FIRST_BIN`),
    divided by the median of ``chi^2_nu / nu`` so that it estimates the
    mean.  A median over a symmetric window is not pulled up by a line
    narrower than half of it, and gives a monotone (red) background its value
    at the centre.  Without a line, ``S/B`` is a ``chi^2_nu / nu`` over an
    independent estimate of its mean, F-distributed with ``(nu, nu_B)``
    degrees of freedom, ``nu_B`` those of the median (:data:`MEDIAN_EFFICIENCY`
    times ``nu`` times the window's independent bins, its bins over
    :data:`HANN_BIN_CORRELATION`).  The candidate line is the least likely
    ratio under that law among the ``M`` bins from :data:`LOW_BINS` ``df`` up
    to (not including) the Nyquist frequency, and it is **significant** when
    pure noise would show one as unlikely somewhere among them with
    probability below ``false_alarm`` (default :data:`FALSE_ALARM`, 1 %):
    its ratio exceeds the F quantile at ``1 - p``, ``p = 1 - (1 -
    false_alarm)^(1/M)`` (the threshold reported).  The false-alarm
    probability of the observed ratio, ``1 - (1 - P(F > ratio))^M``, is
    reported beside it.  Checked on white and on red (AR(1), 0.95) noise of
    4000 samples: 1.3 % of 300 series each were declared lines at 1 %.
Frequency and its uncertainty
    In each Welch segment's own periodogram (zero-padded :data:`PAD` times)
    the highest point within :data:`SEARCH_WIDTHS` half widths of the line
    (at least :data:`SEARCH_BINS` ``df``) of the candidate, refined by a
    parabola through the logarithms of the three points about it.  The
    frequency is the mean of the segments' peaks, its uncertainty the
    standard error of that mean: their standard deviation over the square
    root of the number of segment lengths the record holds (``(K + 1)/2``
    for ``K`` half-overlapping segments: overlapping segments see the same
    wandering of a quasi-periodic line), with :data:`PEAK_BIAS` ``df`` added
    in quadrature (a bound on the bias of a noise-free peak's location, so
    that a clean line is not given an uncertainty below it).  It shrinks as
    the record grows (longer segments, sharper peaks).  Measured over 40
    seeded series each (the errors over the stated uncertainties, rms): 1.02,
    1.13 and 1.24 for noise-driven resonators of quality factor 15, 50 and 5
    (quasi-periodic lines, as a granular flow's); 0.43-0.44 for sinusoids
    of amplitude 0.3-0.5 in white noise of 1 and 0.28 for a stronger one (on
    the safe side: there the errors of overlapping segments are
    anticorrelated).  The spread rests on few independent segments (4.5):
    a 95 % interval is about +-2.8 standard errors (Student's t with 3.5
    degrees of freedom), not +-2.
Width and amplitude
    The line's half width at half its height above the background (at least
    the Hann window's own, :data:`HANN_HALF_WIDTH` ``df``), and its
    amplitude ``A = sqrt(2 sum (S - B) df)`` over the bins about the peak
    where ``S > B`` (at least the window's main lobe, :data:`MAIN_LOBE_BINS`
    bins either side): the amplitude of a sinusoid ``A sin(2 pi f t)`` that
    carries the line's power.

Limits
    A line broader than about half the background's window (a quality
    factor ``f / (2 x half width)`` below about 1.5) raises the median with
    it and is partly taken for background; MSER looks at batch means of
    :data:`MSER_BATCH` samples, so a transient in the amplitude alone of an
    oscillation about a constant mean is cut only as far as it shows in them
    (for a period of 25 samples a decay of the amplitude from 6 to 1 with
    time constant 200 samples was cut at 510, for a period of 4 samples at
    350; for a period of one batch it would average out); a spectrum is
    that of a stationary signal, so the lines of a flow that is slowing down
    are those of a changing state (``granosc dem analyse`` says so).

Nothing here knows of DEM or of units: times and frequencies are in the
series' own units (1 / the time column's unit).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import (
    AnalysisError,
    ConfigError,
    ParameterError,
    UnknownNameError,
    clip,
    expect_real,
    unknown_name,
)
from ..kinds import Kind

__all__ = [
    "BACKGROUND_FIRST_BIN",
    "BACKGROUND_FRACTION",
    "BACKGROUND_MAX_BINS",
    "BACKGROUND_MIN_BINS",
    "DELIMITERS",
    "EVEN_SAMPLING_TOLERANCE",
    "FALSE_ALARM",
    "HANN_BIN_CORRELATION",
    "HANN_HALF_WIDTH",
    "LOW_BINS",
    "MAIN_LOBE_BINS",
    "MEDIAN_EFFICIENCY",
    "MIN_SAMPLES",
    "MIN_SEGMENT_SAMPLES",
    "MSER_BATCH",
    "MSER_TAIL",
    "PAD",
    "PEAK_BIAS",
    "SEARCH_BINS",
    "SEARCH_WIDTHS",
    "SEGMENTS",
    "LineVerdict",
    "Series",
    "SeriesSpectrum",
    "SpectralLine",
    "Transient",
    "analyse_series",
    "band_amplitude",
    "read_series_csv",
    "sampling_step",
    "settling_transient",
    "spectrum",
]

#: A sample more than this fraction of a step off the fitted uniform grid makes the sampling uneven.
EVEN_SAMPLING_TOLERANCE = 0.25
#: Samples per batch of MSER (MSER-5, White 1997).
MSER_BATCH = 5
#: Batches at the end of a series never dropped by MSER (its statistic is noise on a short tail).
MSER_TAIL = 10
#: Welch segments (half overlap): about 16 degrees of freedom per frequency.
SEGMENTS = 8
#: The shortest Welch segment, samples (a few periods of a line above LOW_BINS df).
MIN_SEGMENT_SAMPLES = 32
#: The fewest samples an analysis takes, after the transient: SEGMENTS segments of MIN_SEGMENT_SAMPLES.
MIN_SAMPLES = MIN_SEGMENT_SAMPLES * (SEGMENTS + 1) // 2
#: Half width of the running-median background window, as a fraction of the frequency (+-35 %).
BACKGROUND_FRACTION = 0.35
#: The background window holds at least this many bins either side of a frequency, where there are as many.
BACKGROUND_MIN_BINS = 8
#: ... and at most this many (a window of +-35 % of the frequency in a long record's fine bins would make
#: the median's cost grow as the square of the record: 1e6 samples would take a minute, not seconds).
BACKGROUND_MAX_BINS = 256
#: The lowest bin a background window reaches (bins 0 and 1 lose power to each segment's linear detrend).
BACKGROUND_FIRST_BIN = 2
#: Lines are sought from this many resolution bins up (below, a segment holds fewer than 4 periods, and
#: the background's window, symmetric and from BACKGROUND_FIRST_BIN, would be narrower than 5 bins).
LOW_BINS = 4
#: Default probability that pure noise shows a "significant" line (the false-alarm level).
FALSE_ALARM = 0.01
#: Zero padding of each segment's periodogram when its peak is located.
PAD = 8
#: A segment's peak is sought within this many bins of the candidate line, or ...
SEARCH_BINS = 2.0
#: ... this many of its half widths, if farther: a quasi-periodic line's peak wanders across it from
#: segment to segment, and a narrower search would clip the spread (its uncertainty came out 2-3 times too
#: small for a resonator of quality factor 5 with one half width).
SEARCH_WIDTHS = 3.0
#: A bound on the bias of a segment's peak frequency for a noise-free sinusoid, in bins of df: at most
#: 0.0032 df at LOW_BINS (the line's image at -f leaks into it), 0.0002 df at 8 bins, 3e-6 df at 32
#: (measured over phases and offsets from the bins); it is added to the spread in quadrature, so that a
#: clean line's uncertainty is never below its bias.
PEAK_BIAS = 0.005
#: Half width at half maximum of the Hann window's line, in bins of df.
HANN_HALF_WIDTH = 0.72
#: The precision of a median relative to a mean of as many samples (2/pi for normal data; the
#: background's degrees of freedom are this fraction of those of a mean of its window).
MEDIAN_EFFICIENCY = 2.0 / math.pi
#: Hann-windowed bins one apart overlap: a window of m bins holds about m / HANN_BIN_CORRELATION independent
#: ones (a round figure for the Hann window's leakage into its neighbours; the false-alarm rates measured
#: with it, in the module's notes, are the check).
HANN_BIN_CORRELATION = 1.5
#: Half width of the Hann window's main lobe, bins: a line's power is summed at least over these either side.
MAIN_LOBE_BINS = 2


class LineVerdict(Kind):
    """Whether a series shows a spectral line.

    Examples
    --------
    >>> LineVerdict("line") is LineVerdict.LINE
    True
    """

    #: The largest ratio to the background exceeds the false-alarm threshold.
    LINE = "line"
    #: It does not: no significant line at the stated false-alarm level.
    NO_LINE = "no significant line"
    #: The signal is constant after the transient: no spectrum to speak of.
    CONSTANT = "constant"


@dataclass(frozen=True)
class Transient:
    """The settling transient found by MSER-5 (:func:`settling_transient`).

    Attributes
    ----------
    end_index : int
        The first sample kept.
    end_time : float
        Its time (the series' time unit).
    settled : bool
        False when MSER's minimum falls in the second half of the series (a
        trend, or a transient as long as the record); ``end_index`` is then
        the middle of the series.
    method : str
        How it was found.

    Examples
    --------
    >>> Transient(10, 1.0, True).to_dict()["end_time"]
    1.0
    """

    end_index: int
    end_time: float
    settled: bool
    method: str = f"MSER-{MSER_BATCH}"

    def to_dict(self) -> dict[str, Any]:
        """The fields, for JSON.

        Examples
        --------
        >>> sorted(Transient(0, 0.0, True).to_dict())
        ['end_index', 'end_time', 'method', 'settled']
        """
        return {"end_index": self.end_index, "end_time": self.end_time, "settled": self.settled, "method": self.method}


@dataclass(frozen=True)
class SpectralLine:
    """The candidate line of a spectrum: the largest ratio to the background.

    Attributes
    ----------
    frequency : float
        Mean of the segments' peak frequencies (1 / time unit).
    uncertainty : float
        Its standard error.
    width : float
        Half width at half height above the background (1 / time unit).
    ratio : float
        Spectrum over background at the peak.
    threshold : float
        The ratio pure noise exceeds somewhere in the band with probability ``false_alarm_level``.
    false_alarm : float
        The probability that pure noise shows a ratio this large somewhere in the band.
    amplitude : float
        ``sqrt(2 x`` the line's power above the background``)``: the amplitude of a sinusoid of that power.
    significant : bool
        ``ratio > threshold``.

    Examples
    --------
    >>> SpectralLine(0.4, 0.001, 0.01, 50.0, 9.0, 1e-9, 0.2, True).to_dict()["significant"]
    True
    """

    frequency: float
    uncertainty: float
    width: float
    ratio: float
    threshold: float
    false_alarm: float
    amplitude: float
    significant: bool

    def to_dict(self) -> dict[str, Any]:
        """The fields, for JSON.

        Examples
        --------
        >>> SpectralLine(0.4, 0.001, 0.01, 50.0, 9.0, 1e-9, 0.2, True).to_dict()["frequency"]
        0.4
        """
        return {
            "frequency": self.frequency,
            "uncertainty": self.uncertainty,
            "width": self.width,
            "ratio": self.ratio,
            "threshold": self.threshold,
            "false_alarm": self.false_alarm,
            "amplitude": self.amplitude,
            "significant": self.significant,
        }


@dataclass(frozen=True)
class SeriesSpectrum:
    """What :func:`analyse_series` finds in one signal.

    Attributes
    ----------
    name : str
        The signal's name.
    samples : int
        Samples given.
    step : float
        Sampling interval (time unit).
    transient : Transient
        Where the settling transient ends.
    analysed : int
        Samples analysed (after the transient).
    duration : float
        Their time span, ``analysed x step``.
    mean, rms : float
        Mean and standard deviation of the analysed samples.
    verdict : LineVerdict
        Line, no significant line, or constant.
    line : SpectralLine or None
        The candidate line (None for a constant signal).
    false_alarm_level : float
        The false-alarm probability the verdict is taken at.
    segments : int
        Welch segments.
    dof : float
        Equivalent degrees of freedom of the spectrum at each frequency.
    resolution : float
        ``df``, 1 / segment length (1 / time unit).
    frequencies, power, background : numpy.ndarray
        The Welch spectrum (power spectral density) and its background.
    segment_peaks : numpy.ndarray
        Each segment's peak frequency (empty for a constant signal).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(2000) * 0.1
    >>> r = analyse_series(t, np.sin(2 * np.pi * 0.4 * t), "x")
    >>> r.verdict, round(r.line.frequency, 3), round(r.line.amplitude, 2)
    ('line', 0.4, 1.0)
    """

    name: str
    samples: int
    step: float
    transient: Transient
    analysed: int
    duration: float
    mean: float
    rms: float
    verdict: LineVerdict
    line: SpectralLine | None
    false_alarm_level: float
    segments: int
    dof: float
    resolution: float
    frequencies: np.ndarray = field(repr=False, compare=False)
    power: np.ndarray = field(repr=False, compare=False)
    background: np.ndarray = field(repr=False, compare=False)
    segment_peaks: np.ndarray = field(repr=False, compare=False)

    @property
    def significant(self) -> bool:
        """Whether there is a significant line.

        Examples
        --------
        >>> import numpy as np
        >>> analyse_series(np.arange(300.0), np.zeros(300), "flat").significant
        False
        """
        return self.verdict == LineVerdict.LINE

    def summary(self) -> str:
        """One line: the transient, the line and its verdict (``granosc spectrum`` prints it).

        Examples
        --------
        >>> import numpy as np
        >>> t = np.arange(2000) * 0.1
        >>> print(analyse_series(t, np.sin(2 * np.pi * 0.4 * t), "x").summary())  # doctest: +ELLIPSIS
        x: mean ..., rms 0.707; no transient (MSER-5), 200 analysed; line at 0.4 +- 0.00011 (half width 0.018), ...
        """
        tr = self.transient
        if not tr.settled:
            where = f"never settled (MSER-5 minimum past the middle): second half analysed from t = {tr.end_time:.6g}"
        elif tr.end_index == 0:
            where = f"no transient ({tr.method})"
        else:
            where = f"transient to t = {tr.end_time:.6g} ({tr.method}, {tr.end_index} samples dropped)"
        head = f"{self.name}: mean {self.mean:.6g}, rms {self.rms:.3g}; {where}, {self.duration:.6g} analysed"
        if self.line is None:
            return head + "; constant: no spectrum"
        ln = self.line
        verdict = (
            f"significant (false alarm {ln.false_alarm:.2g} < {self.false_alarm_level:g})"
            if self.significant
            else f"no significant line (false alarm {ln.false_alarm:.2g} >= {self.false_alarm_level:g})"
        )
        return (
            head + f"; line at {ln.frequency:.6g} +- {ln.uncertainty:.2g} (half width {ln.width:.2g}), "
            f"{ln.ratio:.3g} x background (threshold {ln.threshold:.3g}): {verdict}; amplitude {ln.amplitude:.3g}"
        )

    def to_dict(self, spectrum: bool = False) -> dict[str, Any]:
        """Plain data for JSON; with ``spectrum``, the spectrum's arrays too.

        Parameters
        ----------
        spectrum : bool
            Include ``frequencies``, ``power``, ``background`` and ``segment_peaks``.

        Examples
        --------
        >>> import numpy as np
        >>> t = np.arange(2000) * 0.1
        >>> d = analyse_series(t, np.sin(2 * np.pi * 0.4 * t), "x").to_dict()
        >>> d["verdict"], d["transient"]["settled"]
        ('line', True)
        """
        out = {
            "name": self.name,
            "samples": self.samples,
            "step": self.step,
            "transient": self.transient.to_dict(),
            "analysed": self.analysed,
            "duration": self.duration,
            "mean": self.mean,
            "rms": self.rms,
            "verdict": str(self.verdict),
            "line": self.line.to_dict() if self.line else None,
            "false_alarm_level": self.false_alarm_level,
            "segments": self.segments,
            "dof": self.dof,
            "resolution": self.resolution,
        }
        if spectrum:
            out.update(
                frequencies=self.frequencies.tolist(),
                power=self.power.tolist(),
                background=self.background.tolist(),
                segment_peaks=self.segment_peaks.tolist(),
            )
        return out


# -- sampling and the transient ------------------------------------------------------------------------------


def sampling_step(time, name: str = "time") -> float:
    """The sampling interval of increasing, evenly spaced ``time``.

    Parameters
    ----------
    time : array_like
        The sample times (finite).
    name : str
        What they are called in a message (``"file.csv: column 't'"``).

    Raises
    ------
    AnalysisError
        Fewer than two samples, times not increasing, or a sample more than
        :data:`EVEN_SAMPLING_TOLERANCE` of a step off the uniform grid.

    Examples
    --------
    >>> sampling_step([0.0, 0.5, 1.0, 1.5])
    0.5
    >>> sampling_step([0.0, 0.1, 0.3, 0.4], "t")
    Traceback (most recent call last):
    ...
    granosc.errors.AnalysisError: t: uneven sampling: sample 2 at 0.3 is 0.2 after sample 1, the usual step is 0.1; expected evenly spaced times (within 0.25 of a step)
    """  # noqa: E501 (doctest output is one line, as printed)
    t = np.asarray(time, dtype=float)
    if t.size < 2:
        raise AnalysisError(f"{name}: {t.size} sample(s); expected at least 2 to have a sampling interval")
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise AnalysisError(f"{name}: sample {bad[0]} is {t[bad[0]]}; expected finite times")
    gaps = np.diff(t)
    if not np.all(gaps > 0):
        i = int(np.flatnonzero(gaps <= 0)[0]) + 1
        raise AnalysisError(
            f"{name}: sample {i} at {t[i]:.6g} does not follow sample {i - 1} at {t[i - 1]:.6g}; "
            "expected increasing times"
        )
    n = t.size
    step = (t[-1] - t[0]) / (n - 1)
    # a gap of two steps (a missing sample) or of none (a repeated one) is named where it is; a slow drift of
    # the step by the grid's offsets
    wrong = np.flatnonzero(np.abs(gaps / float(np.median(gaps)) - 1) > 2 * EVEN_SAMPLING_TOLERANCE)
    if wrong.size:
        i = int(wrong[0]) + 1
        raise AnalysisError(
            f"{name}: uneven sampling: sample {i} at {t[i]:.6g} is {gaps[i - 1]:.6g} after sample "
            f"{i - 1}, the usual step is {float(np.median(gaps)):.6g}; expected evenly spaced times "
            f"(within {EVEN_SAMPLING_TOLERANCE:g} of a step)"
        )
    off = (t - (t[0] + step * np.arange(n))) / step
    worst = int(np.argmax(np.abs(off)))
    if abs(off[worst]) > EVEN_SAMPLING_TOLERANCE:
        raise AnalysisError(
            f"{name}: uneven sampling: sample {worst} at {t[worst]:.6g} is {abs(off[worst]):.2g} "
            f"steps off the even grid (step {step:.6g}); expected evenly spaced times "
            f"(within {EVEN_SAMPLING_TOLERANCE:g} of a step)"
        )
    return float(step) if n > 2 else float(gaps[0])


def settling_transient(values, time=None) -> Transient:
    """Where the settling transient of ``values`` ends, by MSER-5 (see the module's notes).

    Parameters
    ----------
    values : array_like
        The signal, evenly sampled, finite.
    time : array_like, optional
        Its times (default: the sample numbers).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(1000) * 0.1
    >>> x = 5 * np.exp(-t / 5) + np.random.default_rng(1).normal(0, 0.1, t.size)
    >>> tr = settling_transient(x, t)
    >>> tr.settled, 10 < tr.end_time < 40
    (True, True)
    >>> settling_transient(t, t).settled  # a trend never settles
    False
    """
    x = np.asarray(values, dtype=float)
    t = np.arange(x.size, dtype=float) if time is None else np.asarray(time, dtype=float)
    b = x.size // MSER_BATCH
    if b <= MSER_TAIL + 1:
        return Transient(0, float(t[0]), True)
    # batches counted from the end, so that a remainder of fewer than MSER_BATCH samples falls in the first batch
    start = x.size - b * MSER_BATCH
    z = x[start:].reshape(b, MSER_BATCH).mean(axis=1)
    z = z - z.mean()  # sums of squares about a level near zero: no cancellation on a signal with a large mean
    # tails z[d:], d = 0 .. b-1: their sums and sums of squares, by reversed cumulative sums
    s1 = np.cumsum(z[::-1])[::-1]
    s2 = np.cumsum((z * z)[::-1])[::-1]
    k = np.arange(b, 0, -1, dtype=float)
    mser = (s2 - s1 * s1 / k) / (k * k)
    d = int(np.argmin(mser[: b - MSER_TAIL]))
    if d > b // 2:
        index = x.size // 2
        return Transient(index, float(t[index]), False)
    index = 0 if d == 0 else start + d * MSER_BATCH
    return Transient(index, float(t[index]), True)


# -- the spectrum -------------------------------------------------------------------------------------------


def _welch_dof(segments: int, length: int, shift: int) -> float:
    """Equivalent degrees of freedom of a Welch estimate with Hann windows (Percival & Walden, eq. 292b)."""
    from scipy.signal import windows

    h = windows.hann(length, sym=False)
    h2 = float(h @ h)
    total = 0.0
    for m in range(1, segments):
        lag = m * shift
        if lag >= length:
            break
        rho = float(h[: length - lag] @ h[lag:]) / h2
        total += (1 - m / segments) * rho * rho
    return 2.0 * segments / (1.0 + 2.0 * total)


def _background(f: np.ndarray, power: np.ndarray, dof: float) -> tuple[np.ndarray, np.ndarray]:
    """The running median of ``power`` over a window symmetric about each bin
    (see :data:`BACKGROUND_FRACTION`), as a mean level, and the degrees of
    freedom of that estimate at each bin (see :data:`MEDIAN_EFFICIENCY`)."""
    from scipy.stats import chi2

    n = f.size
    idx = np.arange(n)
    # symmetric in bins: the median of a monotone background over it is its value at the centre (a red
    # spectrum is not biased); no wider than the bins from BACKGROUND_FIRST_BIN and below Nyquist allow
    half = np.clip(np.rint(BACKGROUND_FRACTION * idx), BACKGROUND_MIN_BINS, BACKGROUND_MAX_BINS).astype(int)
    half = np.maximum(0, np.minimum(half, np.minimum(idx - BACKGROUND_FIRST_BIN, n - 1 - idx)))
    out = np.array([np.median(power[i - h : i + h + 1]) for i, h in zip(idx, half, strict=True)])
    # the median of chi^2_nu / nu is below its mean 1: the median of noise is this fraction of its mean
    background = out / (chi2.ppf(0.5, dof) / dof)
    # the bins of a window, correlated by the Hann window's leakage, are worth fewer independent ones, and a
    # median is worth MEDIAN_EFFICIENCY of a mean of as many
    background_dof = MEDIAN_EFFICIENCY * dof * (2 * half + 1) / HANN_BIN_CORRELATION
    return background, background_dof


def _parabola_peak(y: np.ndarray, k: int) -> float:
    """Offset (bins, within +-0.5) of the vertex of the parabola through y[k-1], y[k], y[k+1]."""
    if k <= 0 or k >= y.size - 1:
        return 0.0
    a, b, c = y[k - 1], y[k], y[k + 1]
    den = a - 2 * b + c
    return 0.0 if den >= 0 else float(np.clip(0.5 * (a - c) / den, -0.5, 0.5))


def _half_width(f: np.ndarray, excess: np.ndarray, k: int, df: float) -> float:
    """Half width at half height of the excess power about bin k (at least the Hann window's own)."""
    half = excess[k] / 2.0
    left = k
    while left > 0 and excess[left - 1] > half:
        left -= 1
    right = k
    while right < f.size - 1 and excess[right + 1] > half:
        right += 1

    def edge(inner: int, outer: int) -> float:
        if outer < 0 or outer >= f.size:
            return f[inner]
        a, b = excess[inner], excess[outer]
        return f[inner] + (f[outer] - f[inner]) * (a - half) / (a - b) if a != b else f[inner]

    width = (edge(right, right + 1) - edge(left, left - 1)) / 2.0
    return float(max(width, HANN_HALF_WIDTH * df))


def _line_bins(excess: np.ndarray, k: int) -> tuple[int, int]:
    """The bins [lo, hi) of the line about bin k: contiguous with S > B, at least the main lobe."""
    lo, hi = k, k + 1
    while lo > 0 and (excess[lo - 1] > 0 or k - (lo - 1) <= MAIN_LOBE_BINS):
        lo -= 1
    while hi < excess.size and (excess[hi] > 0 or hi - k <= MAIN_LOBE_BINS):
        hi += 1
    return lo, hi


def band_amplitude(result: SeriesSpectrum, low: float, high: float) -> float:
    """The amplitude ``sqrt(2 sum (S - B)+ df)`` of what a spectrum holds above
    its background between the frequencies ``low`` and ``high``: the
    amplitude of a signal at a frequency found in another series (the
    volume fraction of every slab at the line of the paper's slab).

    Parameters
    ----------
    result : SeriesSpectrum
        From :func:`analyse_series`.
    low, high : float
        The band (1 / time unit); bins whose centre lies in it count.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(4000) * 0.1
    >>> r = analyse_series(t, 0.5 * np.sin(2 * np.pi * 0.4 * t), "x")
    >>> round(band_amplitude(r, 0.35, 0.45), 2), round(band_amplitude(r, 1.0, 1.5), 2)
    (0.5, 0.0)
    """
    f = result.frequencies
    if f.size == 0:
        return 0.0
    inside = (f >= low) & (f <= high)
    excess = np.clip(result.power[inside] - result.background[inside], 0.0, None)
    return float(math.sqrt(2.0 * excess.sum() * result.resolution))


def analyse_series(
    time,
    values,
    name: str = "signal",
    *,
    false_alarm: float = FALSE_ALARM,
    transient: Transient | None = None,
    label: str | None = None,
) -> SeriesSpectrum:
    """The settling transient, the spectrum and the dominant line of one
    evenly sampled signal (the method is the module's notes).

    Parameters
    ----------
    time : array_like
        Sample times, increasing and evenly spaced (any unit; frequencies are in its inverse).
    values : array_like
        The signal (finite numbers), as many as ``time``.
    name : str
        The signal's name (in messages and in the result).
    false_alarm : float
        Probability that pure noise is declared a line, ``0 < false_alarm < 1`` (:data:`FALSE_ALARM`).
    transient : Transient, optional
        Where the transient ends, instead of detecting it.
    label : str, optional
        What messages call the signal (default ``name``; ``"file.csv: column 'x'"``).

    Raises
    ------
    AnalysisError
        Uneven sampling, a non-finite value, or fewer than :data:`MIN_SAMPLES` samples to analyse.
    ParameterError
        ``false_alarm`` outside (0, 1), ``time`` and ``values`` of different lengths.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(3000) * 0.1
    >>> x = 0.2 * np.sin(2 * np.pi * 0.45 * t) + np.random.default_rng(0).normal(0, 0.5, t.size)
    >>> r = analyse_series(t, x, "x")
    >>> r.verdict, abs(r.line.frequency - 0.45) < 3 * r.line.uncertainty
    ('line', True)
    >>> analyse_series(t, np.random.default_rng(0).normal(0, 1, t.size), "noise").verdict
    'no significant line'
    """
    from scipy import signal
    from scipy.stats import f as fdist

    alpha = expect_real("false_alarm", false_alarm)
    if not 0 < alpha < 1:
        raise ParameterError(f"false_alarm = {alpha:g} is out of range; expected 0 < false_alarm < 1")
    label = name if label is None else label
    t = np.asarray(time, dtype=float).ravel()
    x = np.asarray(values, dtype=float).ravel()
    if t.size != x.size:
        raise ParameterError(f"{label}: {x.size} values for {t.size} times; expected one value per time")
    if t.size < MIN_SAMPLES:
        raise AnalysisError(
            f"{label}: {t.size} samples; expected at least {MIN_SAMPLES} "
            f"({SEGMENTS} half-overlapping segments of {MIN_SEGMENT_SAMPLES})"
        )
    step = sampling_step(t, label)
    bad = np.flatnonzero(~np.isfinite(x))
    if bad.size:
        raise AnalysisError(f"{label}: sample {bad[0]} (t = {t[bad[0]]:.6g}) is {x[bad[0]]}; expected finite values")
    tr = settling_transient(x, t) if transient is None else transient
    y = x[tr.end_index :]
    if y.size < MIN_SAMPLES:
        raise AnalysisError(
            f"{label}: {y.size} samples after the settling transient (which ends at t = "
            f"{tr.end_time:.6g}); expected at least {MIN_SAMPLES}"
        )
    mean, rms = float(y.mean()), float(y.std())
    length = 2 * y.size // (SEGMENTS + 1)
    shift = length // 2
    count = (y.size - length) // shift + 1
    dof = _welch_dof(count, length, shift)
    df = 1.0 / (length * step)
    # the fields every spectrum of this series has, line or not
    common: dict[str, Any] = {
        "name": name,
        "samples": t.size,
        "step": step,
        "transient": tr,
        "analysed": int(y.size),
        "duration": y.size * step,
        "mean": mean,
        "rms": rms,
        "false_alarm_level": alpha,
        "segments": count,
        "dof": dof,
        "resolution": df,
    }
    empty = np.empty(0)
    if rms == 0.0 or rms <= 1e-14 * abs(mean):  # constant to rounding: no spectrum to speak of
        return SeriesSpectrum(
            verdict=LineVerdict.CONSTANT,
            line=None,
            frequencies=empty,
            power=empty,
            background=empty,
            segment_peaks=empty,
            **common,
        )
    f, power = signal.welch(
        y, fs=1.0 / step, window="hann", nperseg=length, noverlap=length - shift, detrend="linear", scaling="density"
    )
    background, background_dof = _background(f, power, dof)
    ratio = power / background
    band = np.arange(LOW_BINS, f.size - 1)  # from LOW_BINS df, the Nyquist bin left out
    # S/B of noise: a chi^2_nu/nu over an independent estimate of its mean, F-distributed
    log_tail = fdist.logsf(ratio[band], dof, background_dof[band])
    # the least likely under noise; where that underflows (a clean line's ratio of 1e9), the largest ratio
    at = int(np.lexsort((ratio[band], -log_tail))[-1])
    k = int(band[at])
    trials = band.size
    p_one = -math.expm1(math.log1p(-alpha) / trials)  # 1 - (1 - alpha)^(1/M), accurate for small alpha
    threshold = float(fdist.isf(p_one, dof, background_dof[k]))
    # 1 - (1 - p)^M for the observed tail p
    observed = float(-math.expm1(trials * math.log1p(-min(math.exp(float(log_tail[at])), 1 - 1e-16))))
    excess = power - background
    width = _half_width(f, excess, k, df) if excess[k] > 0 else HANN_HALF_WIDTH * df
    lo, hi = _line_bins(excess, k)
    amplitude = float(math.sqrt(2.0 * np.clip(excess[lo:hi], 0.0, None).sum() * df))
    # each segment's own peak near the candidate
    fs_, _, seg = signal.spectrogram(
        y,
        fs=1.0 / step,
        window="hann",
        nperseg=length,
        noverlap=length - shift,
        nfft=PAD * length,
        detrend="linear",
        scaling="density",
        mode="psd",
    )
    reach = max(SEARCH_BINS * df, SEARCH_WIDTHS * width)
    near = np.flatnonzero(np.abs(fs_ - f[k]) <= reach)
    fine = fs_[1] - fs_[0]
    peaks = np.empty(seg.shape[1])
    for j in range(seg.shape[1]):
        column = seg[near, j]
        i = int(np.argmax(column))
        logs = np.log(np.maximum(seg[:, j], np.finfo(float).tiny))
        peaks[j] = fs_[near[i]] + fine * _parabola_peak(logs, int(near[i]))
    frequency = float(peaks.mean())
    # the spread of the segments' peaks over the root of the segments' lengths the record holds (half-
    # overlapping segments see the same wandering of a quasi-periodic line), and the bias a noise-free
    # peak's location may have
    independent = y.size / length
    uncertainty = float(math.hypot(peaks.std(ddof=1) / math.sqrt(independent), PEAK_BIAS * df))
    line = SpectralLine(
        frequency=frequency,
        uncertainty=uncertainty,
        width=width,
        ratio=float(ratio[k]),
        threshold=threshold,
        false_alarm=observed,
        amplitude=amplitude,
        significant=bool(ratio[k] > threshold),
    )
    return SeriesSpectrum(
        verdict=LineVerdict.LINE if line.significant else LineVerdict.NO_LINE,
        line=line,
        frequencies=f,
        power=power,
        background=background,
        segment_peaks=peaks,
        **common,
    )


# -- a CSV series ------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Series:
    """An evenly sampled table of signals: what :func:`read_series_csv` reads.

    Attributes
    ----------
    source : str
        Where it came from (a file name).
    time_name : str
        The time column's name.
    time : numpy.ndarray
        The sample times.
    signals : dict of str to numpy.ndarray
        The signals, by column name, in the file's order.

    Examples
    --------
    >>> import numpy as np
    >>> Series("x.csv", "t", np.arange(3.0), {"x": np.zeros(3)}).names
    ('x',)
    """

    source: str
    time_name: str
    time: np.ndarray = field(repr=False)
    signals: dict[str, np.ndarray] = field(repr=False)

    @property
    def names(self) -> tuple[str, ...]:
        """The signals' names.

        Examples
        --------
        >>> import numpy as np
        >>> Series("x.csv", "t", np.arange(3.0), {"a": np.zeros(3), "b": np.ones(3)}).names
        ('a', 'b')
        """
        return tuple(self.signals)


def _cell(text: str, where: str) -> float:
    cell = text.strip()
    if not cell:
        raise ConfigError(f"{where}: an empty cell; expected a finite number")
    try:
        value = float(cell)
    except ValueError:
        raise ConfigError(f"{where}: {clip(repr(cell))} is not a number; expected a finite number") from None
    if not math.isfinite(value):
        raise ConfigError(f"{where}: {clip(repr(cell))}; expected a finite number (no NaN or infinity)")
    return value


#: The cell separators a CSV file may use (the header's most frequent one is taken).
DELIMITERS = (",", ";", "\t")


def _delimiter(lines: list[str]) -> str:
    """The separator the header (the first line neither blank nor a ``#`` comment) holds most of."""
    for line in lines:
        if line.strip() and not line.lstrip().startswith("#"):
            return max(DELIMITERS, key=line.count)
    return DELIMITERS[0]


def read_series_csv(path, time: str | None = None, columns=None) -> Series:
    """Read a CSV file of signals against time: a header row naming the
    columns, then one row of numbers per sample.  Lines starting with ``#``
    before the header, and blank lines, are skipped.  The cells are
    separated by commas, semicolons or tabs: whichever of them the header
    holds most of (:data:`DELIMITERS`).

    Parameters
    ----------
    path : str or path-like
        The file.
    time : str, optional
        The time column's name (default: the first column).
    columns : iterable of str, optional
        The signals to read (default: every column but the time).

    Raises
    ------
    ConfigError
        The file cannot be read, has no header or no signal column, a row of
        the wrong length, an empty or non-numeric cell, NaN or infinity.
    UnknownNameError
        A named column is not in the header.
    AnalysisError
        The times are not increasing and evenly spaced (:func:`sampling_step`).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "s.csv"
    >>> _ = p.write_text("t,x,y\\n0,1,2\\n0.5,1,3\\n1.0,0,4\\n")
    >>> s = read_series_csv(p)
    >>> s.time_name, s.names, s.time.tolist()
    ('t', ('x', 'y'), [0.0, 0.5, 1.0])
    >>> read_series_csv(p, columns=["z"])
    Traceback (most recent call last):
    ...
    granosc.errors.UnknownNameError: .../s.csv: unknown column 'z'; known: t, x, y
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: cannot be read: {getattr(exc, 'strerror', None) or exc}") from None
    rows = []
    header: list[str] | None = None
    lines = text.splitlines()
    for number, row in enumerate(csv.reader(lines, delimiter=_delimiter(lines)), start=1):
        if not row or all(not c.strip() for c in row):
            continue
        if header is None:
            if row[0].lstrip().startswith("#"):
                continue
            header = [c.strip() for c in row]
            continue
        rows.append((number, row))
    if header is None:
        raise ConfigError(f"{path}: no header row; expected a first row naming the columns (time first)")
    seen: set[str] = set()
    for name in header:
        if not name:
            raise ConfigError(f"{path}: the header has an empty column name; expected a name for every column")
        if name in seen:
            raise ConfigError(f"{path}: column {clip(repr(name))} appears twice in the header; expected unique names")
        seen.add(name)
    time_name = header[0] if time is None else str(time)
    if time_name not in header:
        raise UnknownNameError(f"{path}: {unknown_name('time column', time_name, header)}")
    wanted = [c for c in header if c != time_name] if columns is None else [str(c) for c in columns]
    if not wanted:
        raise ConfigError(f"{path}: only the time column {time_name!r}; expected one or more signal columns")
    for name in wanted:
        if name not in header:
            raise UnknownNameError(f"{path}: {unknown_name('column', name, header)}")
        if name == time_name:
            raise ConfigError(f"{path}: column {name!r} is the time column; expected a signal column")
    at = {name: header.index(name) for name in [time_name, *wanted]}
    data = {name: np.empty(len(rows)) for name in at}
    for r, (number, row) in enumerate(rows):
        if len(row) != len(header):
            raise ConfigError(f"{path}: line {number}: {len(row)} cells; expected {len(header)} (one per column)")
        for name, i in at.items():
            data[name][r] = _cell(row[i], f"{path}: line {number}, column {name!r}")
    sampling_step(data[time_name], f"{path}: column {time_name!r}")
    return Series(
        source=str(path),
        time_name=time_name,
        time=data[time_name],
        signals={name: data[name] for name in dict.fromkeys(wanted)},
    )


def spectrum(series: Series, *, false_alarm: float = FALSE_ALARM) -> list[SeriesSpectrum]:
    """:func:`analyse_series` for every signal of ``series``.

    Parameters
    ----------
    series : Series
        From :func:`read_series_csv`.
    false_alarm : float
        The false-alarm probability of the verdicts.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(1000) * 0.1
    >>> s = Series("demo", "t", t, {"a": np.sin(2 * np.pi * 0.5 * t), "b": np.cos(2 * np.pi * 1.5 * t)})
    >>> [round(r.line.frequency, 3) for r in spectrum(s)]
    [0.5, 1.5]
    """
    return [
        analyse_series(
            series.time,
            values,
            name,
            false_alarm=false_alarm,
            label=f"{series.source}: column {name!r}" if series.source else name,
        )
        for name, values in series.signals.items()
    ]
