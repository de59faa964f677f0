"""A DEM run beside the model's prediction (issue 11, item 4).

``granosc dem compare DIR`` puts the oscillation a LAMMPS run shows
(:func:`granosc.dem.analyse.analyse_run`: the dominant line of the volume
fraction in the paper's slab ``33 d < z < 35 d``, its uncertainty and its
amplitude) beside what a model predicts for the same flow (the fit of a model to runs is
:mod:`granosc.dem.fit`'s).

The model at the deck's conditions
----------------------------------
:func:`model_at_deck` rebuilds the model (through its public API:
``Model.with_layer``, ``Model.with_parameter``) with the deck's grains
(``d``, ``rho_s``, ``g``), depth ``H0``, inclination ``phi`` (which moves
``T0`` and the steady pressure, so the calibrated cubic's ``C1`` with them),
restitution ``e`` (the ``[flow] e`` of the relations if the model has one,
else its one law parameter ``e``: the order the deck took it in) and contact
stiffness ``K``.  The ``K`` is ``deck.json``'s, the model's ``K`` the deck
was written from; it is checked against the deck's own ``kn`` by the one
mapping :func:`granosc.dem.deck.dem_normal_stiffness` (``K = 2 kn``, the
paper's ``K`` being per grain deflection).  Only what differs is changed, so
a deck written from a model at its own angle gives that model back.

Three predictions per reading of the paper
------------------------------------------
(a) **start**: the exact orbit (:func:`granosc.orbit`) from the model file's
    own ``[initial]`` state, moved with a contracted axis (``ModelFile.start``):
    the frequency and amplitude ``granosc run`` gives (its integration agrees
    with the exact orbit to 1e-6).
(b) **amplitude**: the exact orbit about the same centre whose amplitude
    (``(nu_max - nu_min)/2``) is the DEM's.  The centre is the centre
    equilibrium inside orbit (a) nearest its middle (without (a), the one
    nearest ``nu0``).  The orbit is sought at rest on either side of the
    centre (the side of the model's start first): the largest orbit that
    stays in the centre's own well (between its neighbouring equilibria) is
    found by bisection, and the start giving the DEM's amplitude by bracketing
    (``scipy.optimize.brentq``, to :data:`AMPLITUDE_RTOL`).  Where the DEM's
    amplitude is larger than the largest orbit of the well, there is no such
    orbit and the report gives that largest amplitude instead.
(c) **linear**: the linear frequency ``sqrt(p1'/(rho_s H0^2)) / 2 pi`` at that centre.

The DEM amplitude is that of a sinusoid carrying the line's power
(:mod:`granosc.analysis.spectrum`), i.e. half its peak-to-peak swing, as
the orbit's is.

The criterion (stated, not tuned)
---------------------------------
A prediction **agrees** when ``|f_model - f_DEM| <= FREQUENCY_SIGMAS
sigma_DEM + MODEL_TOLERANCE f_model``.  :data:`FREQUENCY_SIGMAS` = 2.8 is the
95 % interval of the spectrum's frequency (Student's t with about 3.5 degrees
of freedom, :mod:`granosc.analysis.spectrum`); :data:`MODEL_TOLERANCE` = 20 %
is a stated choice for the paper's "close to", which it does not quantify
(the lumped oscillator itself differs from a continuous layer's fundamental
mode by more: ``pi/2``, physics notes section 8).  The ratio ``f_model /
f_DEM`` is reported beside it for any other reading.  A reading's verdict is
that of prediction (b), the like-for-like one (same centre, same amplitude);
where (b) does not exist, that of (a), and the report says so.  Amplitudes
are shown side by side and not judged.  Without a significant DEM line there
is nothing to compare: the model's side is still given.

The readings compared by default are every registered scenario whose
``[experiment] figure`` begins with ``fig6`` (:data:`READING_PREFIX`): the
adopted and literal readings of the paper's fig. 6, with and without the
stated contraction.

:func:`granosc.dem.fit.fit_runs` (``granosc fit``) calibrates a model's quantities to
runs with these predictions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..analysis.spectrum import FALSE_ALARM, HANN_BIN_CORRELATION, SeriesSpectrum
from ..errors import AnalysisError, ConfigError, GranoscError, ParameterError
from ..kinds import Kind
from ..units import ReducedUnits
from .analyse import DemAnalysis, analyse_run
from .deck import dem_normal_stiffness, read_deck, read_meta

__all__ = [
    "AMPLITUDE_RTOL",
    "FREQUENCY_SIGMAS",
    "MODEL_TOLERANCE",
    "READING_PREFIX",
    "SAME_RTOL",
    "SMALL_START",
    "STIFFNESS_RTOL",
    "WELL_BISECTIONS",
    "Agreement",
    "DeckConditions",
    "DemComparison",
    "DemLine",
    "Prediction",
    "ReadingComparison",
    "amplitude_orbit",
    "amplitude_uncertainty",
    "compare_run",
    "deck_conditions",
    "dem_line",
    "fig6_readings",
    "model_at_deck",
    "predictions",
]

#: A prediction agrees when ``|f_model - f_DEM| <= FREQUENCY_SIGMAS sigma_DEM + MODEL_TOLERANCE f_model``:
#: the spectrum's 95 % interval (Student's t, about 3.5 degrees of freedom) ...
FREQUENCY_SIGMAS = 2.8
#: ... plus a stated tolerance of the model, relative (the paper's "close to" is not quantified).
MODEL_TOLERANCE = 0.20
#: The readings compared by default: scenarios whose ``[experiment] figure`` begins with this.
READING_PREFIX = "fig6"
#: The amplitude-matched orbit's amplitude is the DEM's to this relative tolerance.
AMPLITUDE_RTOL = 1e-10
#: Bisections locating the largest orbit of a centre's well (each halves the interval: 1e-15 of it after 50).
WELL_BISECTIONS = 50
#: deck.json's K and in.chute's kn agree under ``K = 2 kn`` to this relative tolerance (both written by repr).
STIFFNESS_RTOL = 1e-9
#: A quantity of the deck differs from the model's beyond this relative difference (else the model is kept).
SAME_RTOL = 1e-12
#: Starts a small orbit this fraction of the target amplitude from the centre (its amplitude is below the target).
SMALL_START = 1e-3


class Agreement(Kind):
    """Whether a prediction (or a reading) agrees with the DEM run.

    Examples
    --------
    >>> str(Agreement("does not agree"))
    'does not agree'
    """

    AGREES = "agrees"
    DISAGREES = "does not agree"
    #: The DEM run has no significant line: nothing to compare.
    NO_LINE = "no DEM line"
    #: The model gives no such prediction (no start, no centre, no orbit of that amplitude).
    NO_PREDICTION = "no prediction"


def _agreement(f_model: float | None, f_dem: float | None, sigma: float | None) -> Agreement:
    if f_dem is None or sigma is None:
        return Agreement.NO_LINE
    if f_model is None or not math.isfinite(f_model):
        return Agreement.NO_PREDICTION
    return (
        Agreement.AGREES
        if abs(f_model - f_dem) <= FREQUENCY_SIGMAS * sigma + MODEL_TOLERANCE * abs(f_model)
        else Agreement.DISAGREES
    )


# -- the deck's conditions -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class DeckConditions:
    """The flow a deck simulates, from its ``deck.json`` (SI unless said).

    Attributes
    ----------
    directory : pathlib.Path
        The deck.
    source, name : str
        The model file (or ``"scenario fig6"``) the deck was written from, and its name.
    d, g, m, rho_s : float
        Grain diameter (m), gravity (m/s^2), grain mass (kg), density (kg/m^3).
    H0 : float
        Layer depth, m.
    K : float
        The model's contact stiffness the deck was written from, N/m (``kn = K/2``).
    kn : float
        The deck's normal stiffness, ``m g/d``.
    restitution : float
        ``e`` of a collision of two free grains.
    angle : float
        Target inclination, deg.

    Examples
    --------
    >>> c = DeckConditions(Path("d"), "scenario fig6", "fig6", 4e-4, 9.81, 2500 * math.pi * 4e-4**3 / 6, 2500.0,
    ...                    0.016, 82.184063817909, 2e4, 0.6, 19.5)
    >>> round(c.K / c.units.stiffness)  # m g/d
    40000
    """

    directory: Path
    source: str
    name: str
    d: float
    g: float
    m: float
    rho_s: float
    H0: float
    K: float
    kn: float
    restitution: float
    angle: float

    @property
    def units(self) -> ReducedUnits:
        """The grains' reduced units.

        Examples
        --------
        >>> DeckConditions(Path("d"), "", "", 1.0, 1.0, 1.0, 1.0, 1.0, 2.0, 1.0, 0.6, 20.0).units.stiffness
        1.0
        """
        return ReducedUnits(d=self.d, g=self.g, m=self.m)

    def to_dict(self) -> dict[str, Any]:
        """The fields, with ``K`` and ``H0`` in reduced units beside.

        Examples
        --------
        >>> DeckConditions(Path("d"), "", "", 1.0, 1.0, 1.0, 1.0, 40.0, 2.0, 1.0, 0.6, 20.0).to_dict()["K_mg_d"]
        2.0
        """
        u = self.units
        return {
            "directory": str(self.directory),
            "model": {"source": self.source, "name": self.name},
            "d": self.d,
            "g": self.g,
            "m": self.m,
            "rho_s": self.rho_s,
            "H0": self.H0,
            "H0_d": self.H0 / self.d,
            "K": self.K,
            "K_mg_d": self.K / u.stiffness,
            "kn_mg_d": self.kn,
            "restitution": self.restitution,
            "angle_deg": self.angle,
        }


def deck_conditions(directory) -> DeckConditions:
    """The conditions of the deck in ``directory`` (its ``deck.json``), its
    ``K`` checked against ``in.chute``'s ``kn`` through :func:`dem_normal_stiffness`.

    Parameters
    ----------
    directory : str or path-like
        A directory ``granosc dem deck`` wrote.

    Raises
    ------
    ConfigError
        Not such a directory, a ``deck.json`` without the numbers, or a ``K``
        that the deck's ``kn`` does not match.

    Examples
    --------
    >>> deck_conditions("/nonexistent")
    Traceback (most recent call last):
    ...
    granosc.errors.ConfigError: /nonexistent: no such directory; expected a deck granosc dem deck wrote
    """
    directory = Path(directory)

    def pick(meta):
        si, reduced, model = meta["si"], meta["reduced"], meta.get("model", {})
        return DeckConditions(
            directory=directory,
            source=str(model.get("source", "")),
            name=str(model.get("name", "")),
            d=float(si["d"]),
            g=float(si["g"]),
            m=float(si["m"]),
            rho_s=float(si["rho_s"]),
            H0=float(si["H0"]),
            K=float(si["K"]),
            kn=float(reduced["kn"]),
            restitution=float(reduced["restitution"]),
            angle=float(reduced["angle_deg"]),
        )

    c = read_meta(directory, pick)
    kn = read_deck(directory).kn
    mapped = dem_normal_stiffness(c.K, c.units)
    if not math.isclose(mapped, kn, rel_tol=STIFFNESS_RTOL):
        raise ConfigError(
            f"{directory}: deck.json's K = {c.K / c.units.stiffness:.9g} m g/d maps to kn = "
            f"{mapped:.9g} m g/d (K = 2 kn), in.chute has kn = {kn:.9g}; expected the deck as "
            "granosc dem deck wrote it"
        )
    return c


def _differs(a: float | None, b: float) -> bool:
    return a is None or not math.isclose(float(a), b, rel_tol=SAME_RTOL)


def model_at_deck(model_file, conditions: DeckConditions):
    """The model of ``model_file`` at the deck's grains, depth, angle,
    restitution and stiffness (the module's notes), and what was changed.

    Parameters
    ----------
    model_file : granosc.io.modelfile.ModelFile
        The model (a file or a scenario).
    conditions : DeckConditions
        From :func:`deck_conditions`.

    Returns
    -------
    tuple of (granosc.Model, dict)
        The model, and ``{name: (model's value, deck's value)}`` for each quantity changed (SI; angles in deg).

    Raises
    ------
    ParameterError
        The model has no contact stiffness ``K`` (or the deck's values are out of its ranges).

    Examples
    --------
    >>> import granosc
    >>> c = DeckConditions(Path("d"), "", "", 4e-4, 9.81, 2500 * math.pi * 4e-4**3 / 6, 2500.0, 0.016,
    ...                    410.920319089545, 1e5, 0.6, 17.5)
    >>> model, changed = model_at_deck(granosc.scenario_model("fig6"), c)
    >>> changed  # the deck of fig6 itself
    {}
    """
    model = model_file.model
    source = model_file.source
    changes: dict[str, tuple[float | None, float]] = {}
    layer: dict[str, float] = {}
    for name, value in (("d", conditions.d), ("rho_s", conditions.rho_s), ("g", conditions.g), ("H0", conditions.H0)):
        if _differs(model.number(name), value):
            layer[name] = value
            changes[name] = (model.number(name), value)
    phi = model.number("phi")
    if phi is None or _differs(math.degrees(phi), conditions.angle):
        layer["phi"] = math.radians(conditions.angle)
        changes["phi"] = (None if phi is None else math.degrees(phi), conditions.angle)
    relation_e = model.layer.relation_parameters.get("e")
    if relation_e is not None and _differs(relation_e, conditions.restitution):
        layer["e"] = conditions.restitution
        changes["e"] = (float(relation_e), conditions.restitution)
    try:
        if layer:
            model = model.with_layer(**layer)
        if relation_e is None:  # the deck took the one law parameter e
            try:
                q = model.quantity("e", role="restitution")
            except GranoscError:
                q = None
            if q is not None and _differs(float(q.value(model)), conditions.restitution):
                changes[q.name] = (float(q.value(model)), conditions.restitution)
                model = model.with_parameter(q.name, conditions.restitution)
        try:
            k = model.quantity("K", role="contact stiffness")
        except GranoscError:
            raise ParameterError(
                f"{source}: no law has a contact stiffness K; the deck {conditions.directory} was "
                f"written with K = {conditions.K / conditions.units.stiffness:g} m g/d"
            ) from None
        if _differs(float(k.value(model)), conditions.K):
            changes[k.name] = (float(k.value(model)), conditions.K)
            model = model.with_parameter(k.name, conditions.K)
    except GranoscError as exc:
        if str(exc).startswith(source):
            raise
        raise type(exc)(f"{source} at the deck's conditions: {exc}") from None
    return model, changes


# -- the DEM side ----------------------------------------------------------------------------------------------


def amplitude_uncertainty(spectrum: SeriesSpectrum) -> float | None:
    """An estimate of the standard deviation of a line's amplitude.

    The line's power is a sum of spectral estimates, each ``chi^2`` with
    ``nu = spectrum.dof`` degrees of freedom, over about ``n = max(1, 2 x half
    width / (df x HANN_BIN_CORRELATION))`` independent bins: its relative
    standard deviation is ``sqrt(2 / (nu n))``, and the amplitude's (``A`` goes
    as the root of the power) half of it.  The background's own error is
    neglected: an estimate, stated as such.

    Parameters
    ----------
    spectrum : SeriesSpectrum
        A series' analysis with a line.

    Returns
    -------
    float or None
        In the signal's unit (None without a line).

    Examples
    --------
    >>> import numpy as np
    >>> from granosc.analysis.spectrum import analyse_series
    >>> t = np.arange(4000) * 0.1
    >>> s = analyse_series(t, np.sin(2 * np.pi * 0.4 * t) + np.random.default_rng(1).normal(0, 1, t.size))
    >>> 0 < amplitude_uncertainty(s) < 0.3 * s.line.amplitude
    True
    """
    line = spectrum.line
    if line is None:
        return None
    bins = max(1.0, 2.0 * line.width / (spectrum.resolution * HANN_BIN_CORRELATION))
    return line.amplitude * 0.5 * math.sqrt(2.0 / (spectrum.dof * bins))


@dataclass(frozen=True)
class DemLine:
    """The band's volume-fraction line of a DEM run (from :func:`granosc.dem.analyse.analyse_run`).

    Attributes
    ----------
    directory : pathlib.Path
        The run.
    band : tuple of float
        The band's faces, d.
    significant : bool
        Whether the band's volume fraction has a significant line.
    verdict : str
        The spectrum's verdict.
    frequency, uncertainty : float or None
        The line's frequency and its standard error, ``sqrt(g/d)`` (the candidate's, when not significant).
    hz_per_unit : float
        ``sqrt(g/d)`` in Hz for the deck's grains.
    amplitude, amplitude_uncertainty : float or None
        The line's amplitude of ``nu`` and its estimated standard deviation (:func:`amplitude_uncertainty`).
    mean : float
        The band's mean volume fraction.
    flow : str
        The flow's state (steady, stopping, ...).
    finished : bool
        Whether the run reached its last step.
    time_analysed : float
        The band's record analysed, ``sqrt(d/g)``.

    Examples
    --------
    >>> line = DemLine(Path("r"), (33.0, 35.0), True, "line", 0.38, 0.01, 156.6, 0.005, 0.001, 0.58, "steady",
    ...                True, 400.0)
    >>> round(line.frequency_hz, 3), round(line.uncertainty_hz, 3)  # Hz
    (59.508, 1.566)
    """

    directory: Path
    band: tuple[float, float]
    significant: bool
    verdict: str
    frequency: float | None
    uncertainty: float | None
    hz_per_unit: float
    amplitude: float | None
    amplitude_uncertainty: float | None
    mean: float
    flow: str
    finished: bool
    time_analysed: float

    @property
    def frequency_hz(self) -> float | None:
        """The line's frequency, Hz.

        Examples
        --------
        >>> DemLine(Path("r"), (33.0, 35.0), True, "line", 1.0, 0.1, 2.0, 0.01, 0.0, 0.6, "steady", True,
        ...         1.0).frequency_hz
        2.0
        """
        return None if self.frequency is None else self.frequency * self.hz_per_unit

    @property
    def uncertainty_hz(self) -> float | None:
        """Its standard error, Hz.

        Examples
        --------
        >>> DemLine(Path("r"), (33.0, 35.0), True, "line", 1.0, 0.1, 2.0, 0.01, 0.0, 0.6, "steady", True,
        ...         1.0).uncertainty_hz
        0.2
        """
        return None if self.uncertainty is None else self.uncertainty * self.hz_per_unit

    def to_dict(self) -> dict[str, Any]:
        """The fields and the frequencies in Hz, for JSON.

        Examples
        --------
        >>> DemLine(Path("r"), (33.0, 35.0), False, "no significant line", 1.0, 0.1, 2.0, 0.01, 0.0, 0.6,
        ...         "steady", True, 1.0).to_dict()["significant"]
        False
        """
        return {
            "directory": str(self.directory),
            "band": list(self.band),
            "significant": self.significant,
            "verdict": self.verdict,
            "frequency": self.frequency,
            "uncertainty": self.uncertainty,
            "frequency_hz": self.frequency_hz,
            "uncertainty_hz": self.uncertainty_hz,
            "amplitude": self.amplitude,
            "amplitude_uncertainty": self.amplitude_uncertainty,
            "mean": self.mean,
            "flow": self.flow,
            "finished": self.finished,
            "time_analysed": self.time_analysed,
        }


def dem_line(analysis: DemAnalysis) -> DemLine:
    """The band's line of an analysed run.

    Parameters
    ----------
    analysis : DemAnalysis
        From :func:`granosc.dem.analyse.analyse_run`.

    Examples
    --------
    >>> dem_line.__name__
    'dem_line'
    """
    s = analysis.signals["nu_band"]
    ln = s.line
    return DemLine(
        directory=analysis.directory,
        band=analysis.band,
        significant=s.significant,
        verdict=str(s.verdict),
        frequency=ln.frequency if ln else None,
        uncertainty=ln.uncertainty if ln else None,
        hz_per_unit=1.0 / analysis.units.time,
        amplitude=ln.amplitude if ln else None,
        amplitude_uncertainty=amplitude_uncertainty(s),
        mean=s.mean,
        flow=str(analysis.flow.state),
        finished=analysis.finished,
        time_analysed=s.duration,
    )


# -- the model side ------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Prediction:
    """One of the model's predictions (the module's (a), (b), (c)).

    Attributes
    ----------
    kind : str
        ``start``, ``amplitude`` or ``linear``.
    frequency_hz : float or None
        Hz (None: no such prediction).
    frequency : float or None
        ``sqrt(g/d)``.
    amplitude : float or None
        ``(nu_max - nu_min)/2`` of the orbit (None for the linear one).
    start : float or None
        The orbit's start at rest (volume fraction).
    nu_min, nu_max : float or None
        Its turning points.
    agreement : Agreement
        Against the DEM line, by the module's criterion.
    ratio : float or None
        ``f_model / f_DEM``.
    note : str
        Why there is no prediction, or what it is.

    Examples
    --------
    >>> p = Prediction("linear", 60.0, 0.383, None, None, None, None, Agreement.AGREES, 1.01, "")
    >>> p.to_dict()["agreement"]
    'agrees'
    """

    kind: str
    frequency_hz: float | None
    frequency: float | None
    amplitude: float | None
    start: float | None
    nu_min: float | None
    nu_max: float | None
    agreement: Agreement
    ratio: float | None
    note: str = ""

    def to_dict(self) -> dict[str, Any]:
        """The fields, for JSON.

        Examples
        --------
        >>> Prediction("start", None, None, None, None, None, None, Agreement.NO_PREDICTION, None, "x").to_dict()["kind"]
        'start'
        """  # noqa: E501 (doctest output is one line, as printed)
        return {
            "kind": self.kind,
            "frequency_hz": self.frequency_hz,
            "frequency": self.frequency,
            "amplitude": self.amplitude,
            "start": self.start,
            "nu_min": self.nu_min,
            "nu_max": self.nu_max,
            "agreement": str(self.agreement),
            "ratio": self.ratio,
            "note": self.note,
        }


def _none(kind: str, note: str, line: DemLine | None) -> Prediction:
    return Prediction(
        kind,
        None,
        None,
        None,
        None,
        None,
        None,
        Agreement.NO_LINE if line is None or not line.significant else Agreement.NO_PREDICTION,
        None,
        note,
    )


def _predicted(
    kind: str,
    f_hz: float,
    hz_per_unit: float,
    line: DemLine | None,
    *,
    amplitude=None,
    start=None,
    nu_min=None,
    nu_max=None,
    note: str = "",
) -> Prediction:
    f = f_hz / hz_per_unit
    seen = line if line is not None and line.significant else None
    agreement = _agreement(f, seen.frequency if seen else None, seen.uncertainty if seen else None)
    ratio = f / seen.frequency if seen and seen.frequency else None
    return Prediction(kind, f_hz, f, amplitude, start, nu_min, nu_max, agreement, ratio, note)


def _centres(model):
    from ..analysis.results import EquilibriumKind

    eqs = model.equilibria(symbolic=False).equilibria
    return eqs, [e for e in eqs if e.kind == EquilibriumKind.CENTRE]


def _well(model, centre: float, eqs) -> tuple[float, float]:
    """The neighbouring equilibria of ``centre`` (or the physical range's ends)."""
    rng = model.physical_range
    below = [float(e.nu) for e in eqs if float(e.nu) < centre]
    above = [float(e.nu) for e in eqs if float(e.nu) > centre]
    return (max(below) if below else float(rng.lower)), (min(above) if above else float(rng.upper))


@dataclass(frozen=True)
class _AmplitudeOrbit:
    orbit: Any
    start: float | None
    largest: float


def amplitude_orbit(model, centre: float, amplitude: float, side: float = 1.0):
    """The exact orbit about ``centre`` whose amplitude is ``amplitude``, at
    rest on one side of it (``side`` first), staying in the centre's own well.

    Parameters
    ----------
    model : granosc.Model
        A numeric model.
    centre : float
        A centre equilibrium of it.
    amplitude : float
        The target ``(nu_max - nu_min)/2``.
    side : float
        Start above (> 0) or below (< 0) the centre first.

    Returns
    -------
    tuple of (granosc.Orbit or None, float or None, float)
        The orbit and its start (None, None where no orbit of the well is that
        large), and the largest amplitude of an orbit of the well.

    Examples
    --------
    >>> import granosc
    >>> fig6 = granosc.scenario_model("fig6").model
    >>> o, start, largest = amplitude_orbit(fig6, 0.566, 0.005)
    >>> round(o.amplitude, 12), str(o.kind)
    (0.005, 'periodic')
    """
    from scipy.optimize import brentq

    from ..analysis.orbits import OrbitKind, orbit

    eqs, _ = _centres(model)
    lo, hi = _well(model, centre, eqs)

    def at(x: float, s: float):
        return orbit(model, centre + s * x)

    def in_well(x: float, s: float) -> bool:
        try:
            o = at(x, s)
        except AnalysisError:  # within rounding of the separatrix: not resolved, taken as its edge
            return False
        return (
            o.kind == OrbitKind.PERIODIC
            and o.nu_min is not None
            and o.nu_max is not None
            and o.nu_min > lo
            and o.nu_max < hi
        )

    largest = 0.0
    for s in (1.0 if side >= 0 else -1.0, -1.0 if side >= 0 else 1.0):
        reach = (hi - centre) if s > 0 else (centre - lo)
        if not (math.isfinite(reach) and reach > 0):
            continue
        small = min(SMALL_START * amplitude, reach / 2)
        if not in_well(small, s):
            continue
        good, bad = small, reach
        far = reach * (1 - 1e-12)
        if in_well(far, s):
            good = far
        else:
            for _ in range(WELL_BISECTIONS):
                mid = 0.5 * (good + bad)
                if in_well(mid, s):
                    good = mid
                else:
                    bad = mid
        top = at(good, s).amplitude
        largest = max(largest, top)
        if top < amplitude or at(small, s).amplitude > amplitude:
            continue
        x = brentq(
            lambda x, s=s: at(x, s).amplitude - amplitude,
            small,
            good,
            xtol=1e-300,
            rtol=max(AMPLITUDE_RTOL * amplitude / reach, 4 * np.finfo(float).eps),
            maxiter=200,
        )
        return at(x, s), centre + s * x, largest
    return None, None, largest


def predictions(model_file, model, line: DemLine | None, hz_per_unit: float) -> tuple[float | None, list[Prediction]]:
    """The three predictions (module notes) of ``model`` (``model_file``'s, at a deck's conditions).

    Parameters
    ----------
    model_file : granosc.io.modelfile.ModelFile
        Where the start ``[initial]`` comes from.
    model : granosc.Model
        The model at the deck's conditions (:func:`model_at_deck`).
    line : DemLine or None
        The DEM's line (its amplitude for (b), its frequency for the verdicts).
    hz_per_unit : float
        ``sqrt(g/d)`` in Hz.

    Returns
    -------
    tuple of (float or None, list of Prediction)
        The centre, and the predictions start, amplitude, linear.

    Examples
    --------
    >>> predictions.__name__
    'predictions'
    """
    from ..analysis.orbits import OrbitKind, orbit

    out: list[Prediction] = []
    _, centres = _centres(model)
    a_range: tuple[float, float] | None = None  # the start's periodic orbit, nu_min to nu_max
    if model_file.initial is None:
        out.append(_none("start", f"{model_file.source} has no [initial] start", line))
    else:
        nu, rate = model_file.start(model)
        a = orbit(model, nu, rate)
        if a.kind != OrbitKind.PERIODIC or a.nu_min is None or a.nu_max is None:
            out.append(_none("start", f"the orbit from nu = {nu:.6g} is {a.kind}", line))
        else:
            out.append(
                _predicted(
                    "start",
                    a.frequency_hz,
                    hz_per_unit,
                    line,
                    amplitude=a.amplitude,
                    start=nu,
                    nu_min=a.nu_min,
                    nu_max=a.nu_max,
                )
            )
            a_range = (a.nu_min, a.nu_max)
    inside = [e for e in centres if a_range is not None and a_range[0] <= float(e.nu) <= a_range[1]]
    if inside:
        assert a_range is not None  # nothing is inside without the start's orbit
        middle = 0.5 * (a_range[0] + a_range[1])
        centre_eq = min(inside, key=lambda e: abs(float(e.nu) - middle))
    elif centres:
        centre_eq = min(centres, key=lambda e: abs(float(e.nu) - float(model.nu0)))
    else:
        centre_eq = None
    if centre_eq is None:
        out.append(_none("amplitude", "the model has no centre", line))
        out.append(_none("linear", "the model has no centre", line))
        return None, out
    centre = float(centre_eq.nu)
    if line is None or line.amplitude is None or not line.significant:
        out.append(_none("amplitude", "no DEM amplitude to match", line))
    else:
        side = 1.0
        if out[0].start is not None and out[0].start < centre:
            side = -1.0
        o, start, largest = amplitude_orbit(model, centre, line.amplitude, side)
        if o is None:
            out.append(
                _none(
                    "amplitude",
                    f"no orbit about the centre nu = {centre:.6g} has the DEM's amplitude "
                    f"{line.amplitude:.3g}: the largest in its well has {largest:.3g}",
                    line,
                )
            )
        else:
            out.append(
                _predicted(
                    "amplitude",
                    o.frequency_hz,
                    hz_per_unit,
                    line,
                    amplitude=o.amplitude,
                    start=start,
                    nu_min=o.nu_min,
                    nu_max=o.nu_max,
                )
            )
    out.append(
        _predicted(
            "linear",
            float(centre_eq.frequency_hz),
            hz_per_unit,
            line,
            note=f"linear frequency at the centre nu = {centre:.6g}",
        )
    )
    return centre, out


@dataclass(frozen=True)
class ReadingComparison:
    """One reading of the paper (a model) against the DEM run.

    Attributes
    ----------
    source, name : str
        The model file or scenario, and its name.
    changes : dict
        What was changed to put the model at the deck's conditions (``{name: (model's, deck's)}``).
    centre : float or None
        The centre of predictions (b) and (c).
    predictions : list of Prediction
        (a) start, (b) amplitude, (c) linear.
    verdict : Agreement
        That of (b), else (a) (:attr:`basis` says which).
    basis : str
        The prediction the verdict rests on.
    error : str
        Why the model could not be put at the deck's conditions or analysed (then no predictions).

    Examples
    --------
    >>> ReadingComparison("scenario x", "x", {}, None, [], Agreement.NO_PREDICTION, "", "boom").to_dict()["error"]
    'boom'
    """

    source: str
    name: str
    changes: dict[str, tuple[float | None, float]]
    centre: float | None
    predictions: list[Prediction]
    verdict: Agreement
    basis: str
    error: str = ""

    def prediction(self, kind: str) -> Prediction | None:
        """The prediction of that kind (``start``, ``amplitude``, ``linear``).

        Examples
        --------
        >>> ReadingComparison("s", "x", {}, None, [], Agreement.NO_PREDICTION, "").prediction("start") is None
        True
        """
        return next((p for p in self.predictions if p.kind == kind), None)

    def to_dict(self) -> dict[str, Any]:
        """For JSON.

        Examples
        --------
        >>> ReadingComparison("s", "x", {"phi": (17.5, 19.5)}, None, [], Agreement.AGREES, "start").to_dict()["changes"]
        {'phi': [17.5, 19.5]}
        """
        return {
            "source": self.source,
            "name": self.name,
            "changes": {k: [a, b] for k, (a, b) in self.changes.items()},
            "centre": self.centre,
            "predictions": [p.to_dict() for p in self.predictions],
            "verdict": str(self.verdict),
            "basis": self.basis,
            "error": self.error,
        }


def _verdict(preds: list[Prediction], line: DemLine | None) -> tuple[Agreement, str]:
    if line is None or not line.significant:
        return Agreement.NO_LINE, ""
    for kind in ("amplitude", "start"):
        p = next((p for p in preds if p.kind == kind), None)
        if p is not None and p.frequency is not None:
            return p.agreement, kind
    return Agreement.NO_PREDICTION, ""


def _compare_reading(model_file, conditions: DeckConditions, line: DemLine) -> ReadingComparison:
    source, name = model_file.source, model_file.name or model_file.source
    try:
        model, changes = model_at_deck(model_file, conditions)
        centre, preds = predictions(model_file, model, line, line.hz_per_unit)
    except GranoscError as exc:
        return ReadingComparison(source, name, {}, None, [], Agreement.NO_PREDICTION, "", str(exc))
    verdict, basis = _verdict(preds, line)
    return ReadingComparison(source, name, changes, centre, preds, verdict, basis)


@dataclass(frozen=True)
class DemComparison:
    """What :func:`compare_run` finds: the DEM line and each reading's predictions.

    Attributes
    ----------
    conditions : DeckConditions
        The deck's flow.
    line : DemLine
        The run's band line.
    readings : list of ReadingComparison
        One per model compared.

    Examples
    --------
    >>> DemComparison.__name__
    'DemComparison'
    """

    conditions: DeckConditions
    line: DemLine
    readings: list[ReadingComparison] = field(default_factory=list)

    @property
    def criterion(self) -> str:
        """The agreement criterion, in words.

        Examples
        --------
        >>> DemComparison.criterion.fget.__name__
        'criterion'
        """
        return (
            f"|f_model - f_DEM| <= {FREQUENCY_SIGMAS:g} sigma_DEM + {MODEL_TOLERANCE:g} f_model "
            f"({FREQUENCY_SIGMAS:g} sigma: the spectrum's 95 % interval; {100 * MODEL_TOLERANCE:g} %: a stated "
            "tolerance of the model); a reading's verdict is that of its amplitude-matched orbit (b), else of "
            "its start (a)"
        )

    def to_dict(self) -> dict[str, Any]:
        """For JSON (``granosc dem compare --json``).

        Examples
        --------
        >>> c = DeckConditions(Path("d"), "", "", 1.0, 1.0, 1.0, 1.0, 40.0, 2.0, 1.0, 0.6, 20.0)
        >>> ln = DemLine(Path("d"), (33.0, 35.0), False, "no significant line", None, None, 1.0, None, None, 0.58,
        ...              "steady", True, 100.0)
        >>> sorted(DemComparison(c, ln).to_dict())
        ['conditions', 'criterion', 'dem', 'frequency_sigmas', 'model_tolerance', 'readings']
        """
        return {
            "conditions": self.conditions.to_dict(),
            "dem": self.line.to_dict(),
            "criterion": self.criterion,
            "frequency_sigmas": FREQUENCY_SIGMAS,
            "model_tolerance": MODEL_TOLERANCE,
            "readings": [r.to_dict() for r in self.readings],
        }

    def report(self) -> list[str]:
        """The lines ``granosc dem compare`` prints.

        Examples
        --------
        >>> DemComparison.report.__name__
        'report'
        """
        c, ln = self.conditions, self.line
        u = c.units
        hz = ln.hz_per_unit
        out = [
            (
                f"deck: {c.directory} (from {c.source}): {c.angle:g} deg, K = {c.K / u.stiffness:.6g} m g/d (kn = "
                f"{c.kn:.6g}, K = 2 kn), H0 = {c.H0 / c.d:g} d, d = {c.d:g} m, rho_s = {c.rho_s:g} kg/m^3, e = "
                f"{c.restitution:g}; sqrt(g/d) = {hz:.4g} Hz"
            )
        ]
        band = f"nu({ln.band[0]:g}-{ln.band[1]:g} d)"
        state = (
            f"flow {ln.flow}{'' if ln.finished else ', run not finished'}, {ln.time_analysed:.5g} sqrt(d/g) analysed"
        )
        if ln.significant:
            out.append(
                f"DEM: {band}: line at {ln.frequency:.4g} +- {ln.uncertainty:.2g} sqrt(g/d) = "
                f"{ln.frequency_hz:.4g} +- {ln.uncertainty_hz:.2g} Hz, amplitude {ln.amplitude:.3g} "
                f"(+- {ln.amplitude_uncertainty:.2g}, estimated), mean nu {ln.mean:.4f}; {state}"
            )
        else:
            cand = (
                f"; its candidate at {ln.frequency:.4g} sqrt(g/d) = {ln.frequency_hz:.4g} Hz is not significant"
                if ln.frequency is not None
                else ""
            )
            out.append(f"DEM: {band}: no significant line{cand}: nothing to compare the model with; {state}")
        out.append(f"agreement: {self.criterion}")
        labels = {
            "start": "(a) from the model's start",
            "amplitude": "(b) at the DEM's amplitude",
            "linear": "(c) linear at the centre",
        }
        for r in self.readings:
            head = f"{r.name} ({r.source})"
            if r.error:
                out.append(f"{head}: no prediction: {r.error}")
                continue
            changed = ", ".join(_change_text(k, a, b, u) for k, (a, b) in r.changes.items()) or "none"
            out.append(f"{head}: at the deck's conditions (changed: {changed})")
            for p in r.predictions:
                if p.frequency is None:
                    out.append(f"  {labels[p.kind]}: none: {p.note}")
                    continue
                text = f"  {labels[p.kind]}: {p.frequency_hz:.4g} Hz = {p.frequency:.4g} sqrt(g/d)"
                if p.amplitude is not None:
                    text += f", amplitude {p.amplitude:.3g}, nu {p.nu_min:.5f} to {p.nu_max:.5f}"
                if p.kind == "linear" and r.centre is not None:
                    text += f" (centre nu = {r.centre:.6g})"
                if p.ratio is not None:
                    text += f"; f_model/f_DEM = {p.ratio:.3g}: {p.agreement}"
                out.append(text)
            if r.verdict == Agreement.NO_LINE:
                out.append(f"  verdict: {r.name}: the DEM has no line to compare with")
            elif r.verdict == Agreement.NO_PREDICTION:
                out.append(f"  verdict: {r.name}: no prediction to compare")
            else:
                basis = "(b)" if r.basis == "amplitude" else "(a), there being no orbit of the DEM's amplitude (b)"
                out.append(f"  verdict: {r.name} {r.verdict} with the DEM (by {basis})")
        return out


def _change_text(name: str, old, new, u: ReducedUnits) -> str:
    if name.endswith("K"):
        return f"{name} {old / u.stiffness:.6g} -> {new / u.stiffness:.6g} m g/d"
    if name == "phi":
        return f"phi {old:g} -> {new:g} deg"
    return f"{name} {old:g} -> {new:g}"


def fig6_readings(registry=None) -> list:
    """The model files of every registered scenario whose ``[experiment]
    figure`` begins with :data:`READING_PREFIX`, in the registry's order.

    Examples
    --------
    >>> sorted(mf.name for mf in fig6_readings())
    ['fig6', 'fig6_contracted', 'fig6_literal', 'fig6_literal_contracted', 'fig6_literal_near']
    """
    from ..io.modelfile import load_scenario
    from ..plugin import default_registry

    registry = default_registry(registry)
    out = []
    for sc in registry.scenarios():
        mf = load_scenario(sc.name, registry=registry)
        if mf.experiment is not None and mf.experiment.figure.startswith(READING_PREFIX):
            out.append(mf)
    return out


def compare_run(
    directory, model_files=None, *, registry=None, false_alarm: float = FALSE_ALARM, analysis: DemAnalysis | None = None
) -> DemComparison:
    """The DEM run in ``directory`` beside each model's predictions (module notes).

    Parameters
    ----------
    directory : str or path-like
        A deck's directory with its run's outputs (only read).
    model_files : list of ModelFile, optional
        The models to compare (default: :func:`fig6_readings`).
    registry : Registry, optional
        Where the scenarios are found.
    false_alarm : float
        The false-alarm level of the DEM line's verdict.
    analysis : DemAnalysis, optional
        The run already analysed (else :func:`analyse_run` is called).

    Raises
    ------
    ConfigError, AnalysisError
        Not a deck, no outputs, too few samples (as :func:`analyse_run`).

    Examples
    --------
    >>> compare_run("/nonexistent")
    Traceback (most recent call last):
    ...
    granosc.errors.ConfigError: /nonexistent: no such directory; expected a deck granosc dem deck wrote
    """
    conditions = deck_conditions(directory)
    result = analysis if analysis is not None else analyse_run(directory, false_alarm=false_alarm)
    line = dem_line(result)
    models = model_files if model_files is not None else fig6_readings(registry)
    return DemComparison(
        conditions=conditions, line=line, readings=[_compare_reading(mf, conditions, line) for mf in models]
    )


# -- the fit ---------------------------------------------------------------------------------------------------
