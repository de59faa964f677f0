"""A DEM run beside the model's prediction, and the model calibrated to DEM runs (issue 11, item 4).

``granosc dem compare DIR`` puts the oscillation a LAMMPS run shows
(:func:`granosc.dem.analyse.analyse_run`: the dominant line of the volume
fraction in the paper's slab ``33 d < z < 35 d``, its uncertainty and its
amplitude) beside what a model predicts for the same flow; ``granosc fit
DIR ...`` calibrates the model's free choices to one or more runs by least
squares.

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

The fit
-------
:func:`fit_runs` adjusts the named quantities of a model (any parameter of
its laws or layer that ``Model.quantity`` resolves, such as
``cubic.nu_rcp``, which sets the calibrated cubic's ``C1``, or
``linear_contact.nu_star``; and the numeric inputs of a contraction rule as
``contraction.beta``) within each parameter's own range, by
``scipy.optimize.least_squares`` on the residuals ``(f_model - f_DEM) /
sigma_f`` (and ``(A_model - A_DEM) / sigma_A`` with amplitudes) of every run,
the model rebuilt at each run's conditions.  The model side is prediction
(a) (``match="start"``), or (b) (``match="amplitude"``: frequencies only,
the amplitude being matched by construction).  The sensitivities are finite
differences of the model's exact orbit (``least_squares``'s 2-point scheme,
relative step :data:`FD_STEP`): the compiled model's own derivatives with
respect to a law parameter are not available through the public API.  The
uncertainties are the square roots of the diagonal of ``(J^T J)^-1 s^2``,
``J`` the Jacobian of the weighted residuals at the solution and ``s^2 = sum
r^2 / (m - n)`` the residual variance, for ``m`` data and ``n`` parameters;
with ``m = n`` the fit is exactly determined and no uncertainty is given;
``m < n`` is refused.  The amplitude's uncertainty is an estimate
(:func:`amplitude_uncertainty`).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..analysis.spectrum import FALSE_ALARM, HANN_BIN_CORRELATION, SeriesSpectrum
from ..errors import (
    AnalysisError,
    ConfigError,
    GranoscError,
    ParameterError,
    UnknownNameError,
    clip,
    unknown_name,
)
from ..kinds import Kind
from ..units import ReducedUnits
from .analyse import DemAnalysis, analyse_run
from .deck import META_FILE, dem_normal_stiffness, read_deck

__all__ = [
    "AMPLITUDE_RTOL",
    "CONTRACTION_PREFIX",
    "FD_STEP",
    "FREQUENCY_SIGMAS",
    "MAX_EVALUATIONS",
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
    "FitParameter",
    "FitResidual",
    "FitResult",
    "Prediction",
    "ReadingComparison",
    "amplitude_orbit",
    "amplitude_uncertainty",
    "compare_run",
    "deck_conditions",
    "dem_line",
    "fig6_readings",
    "fit_runs",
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
#: Relative step of the fit's finite differences (the exact orbit's period is good to about 1e-12).
FD_STEP = 1e-6
#: Evaluations of the residuals the fit may take before it is said not to converge.
MAX_EVALUATIONS = 200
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
    return (Agreement.AGREES if abs(f_model - f_dem) <= FREQUENCY_SIGMAS * sigma + MODEL_TOLERANCE * abs(f_model)
            else Agreement.DISAGREES)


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
        return {"directory": str(self.directory), "model": {"source": self.source, "name": self.name},
                "d": self.d, "g": self.g, "m": self.m, "rho_s": self.rho_s, "H0": self.H0, "H0_d": self.H0 / self.d,
                "K": self.K, "K_mg_d": self.K / u.stiffness, "kn_mg_d": self.kn, "restitution": self.restitution,
                "angle_deg": self.angle}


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
    path = directory / META_FILE
    if not directory.is_dir():
        raise ConfigError(f"{directory}: no such directory; expected a deck granosc dem deck wrote")
    if not path.is_file():
        raise ConfigError(f"{directory}: no {META_FILE}; expected a directory granosc dem deck wrote")
    try:
        meta = json.loads(path.read_text(encoding="utf-8"))
        si, reduced, model = meta["si"], meta["reduced"], meta.get("model", {})
        c = DeckConditions(directory=directory, source=str(model.get("source", "")), name=str(model.get("name", "")),
                           d=float(si["d"]), g=float(si["g"]), m=float(si["m"]), rho_s=float(si["rho_s"]),
                           H0=float(si["H0"]), K=float(si["K"]), kn=float(reduced["kn"]),
                           restitution=float(reduced["restitution"]), angle=float(reduced["angle_deg"]))
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: cannot be read: {exc}") from None
    except json.JSONDecodeError as exc:
        raise ConfigError(f"{path}: not JSON ({exc.msg}, line {exc.lineno}); expected the deck.json granosc dem "
                          "deck wrote") from None
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise ConfigError(f"{path}: no usable {clip(exc)} in it; expected the deck.json granosc dem deck wrote") \
            from None
    kn = read_deck(directory).kn
    mapped = dem_normal_stiffness(c.K, c.units)
    if not math.isclose(mapped, kn, rel_tol=STIFFNESS_RTOL):
        raise ConfigError(f"{directory}: deck.json's K = {c.K / c.units.stiffness:.9g} m g/d maps to kn = "
                          f"{mapped:.9g} m g/d (K = 2 kn), in.chute has kn = {kn:.9g}; expected the deck as "
                          "granosc dem deck wrote it")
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
    for name, value in (("d", conditions.d), ("rho_s", conditions.rho_s), ("g", conditions.g),
                        ("H0", conditions.H0)):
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
            raise ParameterError(f"{source}: no law has a contact stiffness K; the deck {conditions.directory} was "
                                 f"written with K = {conditions.K / conditions.units.stiffness:g} m g/d") from None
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
        return {"directory": str(self.directory), "band": list(self.band), "significant": self.significant,
                "verdict": self.verdict, "frequency": self.frequency, "uncertainty": self.uncertainty,
                "frequency_hz": self.frequency_hz, "uncertainty_hz": self.uncertainty_hz,
                "amplitude": self.amplitude, "amplitude_uncertainty": self.amplitude_uncertainty, "mean": self.mean,
                "flow": self.flow, "finished": self.finished, "time_analysed": self.time_analysed}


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
    return DemLine(directory=analysis.directory, band=analysis.band, significant=s.significant,
                   verdict=str(s.verdict), frequency=ln.frequency if ln else None,
                   uncertainty=ln.uncertainty if ln else None, hz_per_unit=1.0 / analysis.units.time,
                   amplitude=ln.amplitude if ln else None, amplitude_uncertainty=amplitude_uncertainty(s),
                   mean=s.mean, flow=str(analysis.flow.state), finished=analysis.finished, time_analysed=s.duration)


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
        """
        return {"kind": self.kind, "frequency_hz": self.frequency_hz, "frequency": self.frequency,
                "amplitude": self.amplitude, "start": self.start, "nu_min": self.nu_min, "nu_max": self.nu_max,
                "agreement": str(self.agreement), "ratio": self.ratio, "note": self.note}


def _none(kind: str, note: str, line: DemLine | None) -> Prediction:
    return Prediction(kind, None, None, None, None, None, None,
                      Agreement.NO_LINE if line is None or not line.significant else Agreement.NO_PREDICTION, None,
                      note)


def _predicted(kind: str, f_hz: float, hz_per_unit: float, line: DemLine | None, *, amplitude=None, start=None,
               nu_min=None, nu_max=None, note: str = "") -> Prediction:
    f = f_hz / hz_per_unit
    have = line is not None and line.significant
    agreement = _agreement(f, line.frequency if have else None, line.uncertainty if have else None)
    ratio = f / line.frequency if have and line.frequency else None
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
        return (o.kind == OrbitKind.PERIODIC and o.nu_min is not None and o.nu_max is not None
                and o.nu_min > lo and o.nu_max < hi)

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
        x = brentq(lambda x, s=s: at(x, s).amplitude - amplitude, small, good, xtol=1e-300,
                   rtol=max(AMPLITUDE_RTOL * amplitude / reach, 4 * np.finfo(float).eps), maxiter=200)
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
    a = None
    if model_file.initial is None:
        out.append(_none("start", f"{model_file.source} has no [initial] start", line))
    else:
        nu, rate = model_file.start(model)
        a = orbit(model, nu, rate)
        if a.kind != OrbitKind.PERIODIC:
            out.append(_none("start", f"the orbit from nu = {nu:.6g} is {a.kind}", line))
            a_range = None
        else:
            out.append(_predicted("start", a.frequency_hz, hz_per_unit, line, amplitude=a.amplitude, start=nu,
                                  nu_min=a.nu_min, nu_max=a.nu_max))
            a_range = (a.nu_min, a.nu_max)
    inside = [e for e in centres if a is not None and a.kind == OrbitKind.PERIODIC
              and a.nu_min <= float(e.nu) <= a.nu_max]
    if inside:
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
            out.append(_none("amplitude", f"no orbit about the centre nu = {centre:.6g} has the DEM's amplitude "
                             f"{line.amplitude:.3g}: the largest in its well has {largest:.3g}", line))
        else:
            out.append(_predicted("amplitude", o.frequency_hz, hz_per_unit, line, amplitude=o.amplitude,
                                  start=start, nu_min=o.nu_min, nu_max=o.nu_max))
    out.append(_predicted("linear", float(centre_eq.frequency_hz), hz_per_unit, line,
                          note=f"linear frequency at the centre nu = {centre:.6g}"))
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
        return {"source": self.source, "name": self.name,
                "changes": {k: [a, b] for k, (a, b) in self.changes.items()}, "centre": self.centre,
                "predictions": [p.to_dict() for p in self.predictions], "verdict": str(self.verdict),
                "basis": self.basis, "error": self.error}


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
        return (f"|f_model - f_DEM| <= {FREQUENCY_SIGMAS:g} sigma_DEM + {MODEL_TOLERANCE:g} f_model "
                f"({FREQUENCY_SIGMAS:g} sigma: the spectrum's 95 % interval; {100 * MODEL_TOLERANCE:g} %: a stated "
                "tolerance of the model); a reading's verdict is that of its amplitude-matched orbit (b), else of "
                "its start (a)")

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
        return {"conditions": self.conditions.to_dict(), "dem": self.line.to_dict(), "criterion": self.criterion,
                "frequency_sigmas": FREQUENCY_SIGMAS, "model_tolerance": MODEL_TOLERANCE,
                "readings": [r.to_dict() for r in self.readings]}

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
        out = [(f"deck: {c.directory} (from {c.source}): {c.angle:g} deg, K = {c.K / u.stiffness:.6g} m g/d (kn = "
               f"{c.kn:.6g}, K = 2 kn), H0 = {c.H0 / c.d:g} d, d = {c.d:g} m, rho_s = {c.rho_s:g} kg/m^3, e = "
               f"{c.restitution:g}; sqrt(g/d) = {hz:.4g} Hz")]
        band = f"nu({ln.band[0]:g}-{ln.band[1]:g} d)"
        state = f"flow {ln.flow}{'' if ln.finished else ', run not finished'}, {ln.time_analysed:.5g} sqrt(d/g) analysed"
        if ln.significant:
            out.append(f"DEM: {band}: line at {ln.frequency:.4g} +- {ln.uncertainty:.2g} sqrt(g/d) = "
                       f"{ln.frequency_hz:.4g} +- {ln.uncertainty_hz:.2g} Hz, amplitude {ln.amplitude:.3g} "
                       f"(+- {ln.amplitude_uncertainty:.2g}, estimated), mean nu {ln.mean:.4f}; {state}")
        else:
            cand = (f"; its candidate at {ln.frequency:.4g} sqrt(g/d) = {ln.frequency_hz:.4g} Hz is not significant"
                    if ln.frequency is not None else "")
            out.append(f"DEM: {band}: no significant line{cand}: nothing to compare the model with; {state}")
        out.append(f"agreement: {self.criterion}")
        labels = {"start": "(a) from the model's start", "amplitude": "(b) at the DEM's amplitude",
                  "linear": "(c) linear at the centre"}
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


def compare_run(directory, model_files=None, *, registry=None, false_alarm: float = FALSE_ALARM,
                analysis: DemAnalysis | None = None) -> DemComparison:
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
    return DemComparison(conditions=conditions, line=line,
                         readings=[_compare_reading(mf, conditions, line) for mf in models])


# -- the fit ---------------------------------------------------------------------------------------------------


#: The prefix naming a contraction rule's input as a free quantity (``contraction.beta``).
CONTRACTION_PREFIX = "contraction."


@dataclass(frozen=True)
class _Free:
    """A free quantity: its full name, bounds (open ends moved in), unit, the model's value."""

    name: str
    lower: float
    upper: float
    unit: str
    initial: float
    contraction: bool = False


def _inside(bound: float | None, open_: bool, upward: bool) -> float:
    if bound is None:
        return math.inf if upward else -math.inf
    if not open_:
        return float(bound)
    step = 1e-9 * max(1.0, abs(float(bound)))
    return float(bound) - step if upward else float(bound) + step


def _free_quantity(model, name: str) -> _Free:
    c = model.contraction
    rule = getattr(c, "rule", None) if c is not None else None
    inputs = dict(getattr(rule, "inputs", ()) or ())
    numeric = [k for k, v in inputs.items() if not isinstance(v, str)]
    bare = name.removeprefix(CONTRACTION_PREFIX)
    if bare in numeric and (name.startswith(CONTRACTION_PREFIX) or not _resolves(model, name)):
        rel = model.registry.relation(rule.relation)
        p = next(p for p in rel.parameters if p.name == bare)
        return _Free(CONTRACTION_PREFIX + bare, _inside(p.lower, p.lower_open, False),
                     _inside(p.upper, p.upper_open, True), p.unit, float(inputs[bare]), contraction=True)
    try:
        q = model.quantity(name, role="quantity to fit")
    except GranoscError as exc:
        for law in model.laws:
            derived = getattr(law, "derived", None) or {}
            if bare.split(".")[-1] in derived and (bare == bare.split(".")[-1] or bare.startswith(law.label + ".")):
                given = ", ".join(p.name for p in law.construction.parameters)
                raise ParameterError(f"--free {name}: {law.label}.{bare.split('.')[-1]} is derived by the "
                                     f"{law.spec.name} law's {law.construction.name!r} construction from {given}, "
                                     "not a parameter; free one of those (the cubic's nu_rcp sets the kinetic slope "
                                     "its C1 is calibrated from), or state the law by a construction that has it"
                                     ) from None
        if not isinstance(exc, UnknownNameError):
            raise
        raise unknown_name("quantity to fit", name, [*_known(model), *(CONTRACTION_PREFIX + k for k in numeric)]) \
            from None
    value = q.value(model)
    try:
        value = float(value)
    except TypeError:
        raise ParameterError(f"--free {name}: {q.name} is left symbolic in the model; give it a value") from None
    p = q.parameter
    return _Free(q.name, _inside(p.lower, p.lower_open, False), _inside(p.upper, p.upper_open, True), p.unit, value)


def _resolves(model, name: str) -> bool:
    try:
        model.quantity(name)
    except GranoscError:
        return False
    return True


def _known(model) -> list[str]:
    from ..laws import LAYER_PARAMETERS

    names = [f"{law.label}.{p.name}" for law in model.laws for p in law.construction.parameters]
    return names + [k for k in LAYER_PARAMETERS if model.number(k) is not None]


def _with_free(model, free: list[_Free], values) -> Any:
    """``model`` with the free quantities at ``values`` (law and layer ones first, then the contraction's)."""
    from ..model.contraction import ContractionRule, contract

    rule_values = {}
    for f, v in zip(free, values):
        if f.contraction:
            rule_values[f.name[len(CONTRACTION_PREFIX):]] = float(v)
        else:
            model = model.with_parameter(f.name, float(v))
    if rule_values:
        c = model.contraction
        rule = ContractionRule(c.rule.relation, tuple((k, rule_values.get(k, v)) for k, v in c.rule.inputs))
        model = contract(c.base, rule=rule, about=c.about, roles=c.roles, description=c.description)
    return model


@dataclass(frozen=True)
class FitParameter:
    """A fitted quantity.

    Attributes
    ----------
    name : str
        Its full name (``cubic.nu_rcp``, ``contraction.beta``).
    value : float
        The fitted value, SI.
    uncertainty : float or None
        Its standard error, ``(J^T J)^-1`` scaled by the residual variance (None for an exactly
        determined fit; ``inf`` where the data do not constrain it).
    initial : float
        The model's own value (where the fit started).
    lower, upper : float
        The range it was kept in (the parameter's own).
    unit : str
        SI unit.
    measurement_uncertainty : float or None
        The same from ``(J^T J)^-1`` alone: what the data's stated uncertainties give, whatever the
        residuals (the scaled one is smaller where the residuals happen to be smaller than their sigmas).
    at_bound : bool
        The solution lies on a bound of the range (its uncertainties then say little).

    Examples
    --------
    >>> FitParameter("cubic.nu_rcp", 0.62, 0.001, 0.636, 0.55, 0.66, "1").to_dict()["value"]
    0.62
    """

    name: str
    value: float
    uncertainty: float | None
    initial: float
    lower: float
    upper: float
    unit: str
    measurement_uncertainty: float | None = None
    at_bound: bool = False

    def to_dict(self) -> dict[str, Any]:
        """The fields, for JSON (infinite bounds as None).

        Examples
        --------
        >>> FitParameter("K", 1.0, None, 1.0, 0.0, math.inf, "N/m").to_dict()["upper"] is None
        True
        """
        def finite(x):
            return x if x is None or math.isfinite(x) else "inf"

        return {"name": self.name, "value": self.value, "uncertainty": finite(self.uncertainty),
                "measurement_uncertainty": finite(self.measurement_uncertainty), "initial": self.initial,
                "lower": self.lower if math.isfinite(self.lower) else None,
                "upper": self.upper if math.isfinite(self.upper) else None, "unit": self.unit,
                "at_bound": self.at_bound}


@dataclass(frozen=True)
class FitResidual:
    """One datum of the fit at the solution.

    Attributes
    ----------
    directory : str
        The run.
    quantity : str
        ``frequency`` (``sqrt(g/d)``) or ``amplitude`` (of ``nu``).
    measured, sigma : float
        The DEM's value and its uncertainty.
    model : float
        The fitted model's.
    residual : float
        ``(model - measured) / sigma``.

    Examples
    --------
    >>> FitResidual("r", "frequency", 0.38, 0.01, 0.39, 1.0).to_dict()["residual"]
    1.0
    """

    directory: str
    quantity: str
    measured: float
    sigma: float
    model: float
    residual: float

    def to_dict(self) -> dict[str, Any]:
        """The fields, for JSON.

        Examples
        --------
        >>> FitResidual("r", "amplitude", 1.0, 0.1, 1.0, 0.0).to_dict()["quantity"]
        'amplitude'
        """
        return {"directory": self.directory, "quantity": self.quantity, "measured": self.measured,
                "sigma": self.sigma, "model": self.model, "residual": self.residual}


@dataclass(frozen=True)
class FitResult:
    """What :func:`fit_runs` found.

    Attributes
    ----------
    source : str
        The model fitted.
    parameters : list of FitParameter
        The fitted quantities.
    residuals : list of FitResidual
        Each datum at the solution.
    chi_squared : float
        ``sum r^2`` of the weighted residuals.
    data, dof : int
        Data, and data less parameters.
    converged : bool
        ``least_squares`` stopped by one of its tolerances (not by the evaluation limit).
    status : int
        ``least_squares``'s status.
    message : str
        Its message.
    evaluations : int
        Evaluations of the residuals.
    match : str
        ``start`` (prediction (a)) or ``amplitude`` (prediction (b)).
    sensitivities : str
        How the Jacobian was made.

    Examples
    --------
    >>> FitResult("m", [], [], 0.0, 1, 1, True, 1, "ok", 3, "start", "x").exactly_determined
    False
    """

    source: str
    parameters: list[FitParameter]
    residuals: list[FitResidual]
    chi_squared: float
    data: int
    dof: int
    converged: bool
    status: int
    message: str
    evaluations: int
    match: str
    sensitivities: str

    @property
    def exactly_determined(self) -> bool:
        """As many data as parameters: no uncertainty.

        Examples
        --------
        >>> FitResult("m", [], [], 0.0, 1, 0, True, 1, "ok", 3, "start", "x").exactly_determined
        True
        """
        return self.dof == 0

    def to_dict(self) -> dict[str, Any]:
        """For JSON (``granosc fit --json``).

        Examples
        --------
        >>> FitResult("m", [], [], 0.0, 1, 1, True, 1, "ok", 3, "start", "x").to_dict()["converged"]
        True
        """
        return {"source": self.source, "parameters": [p.to_dict() for p in self.parameters],
                "residuals": [r.to_dict() for r in self.residuals], "chi_squared": self.chi_squared,
                "data": self.data, "dof": self.dof, "exactly_determined": self.exactly_determined,
                "converged": self.converged, "status": self.status, "message": self.message,
                "evaluations": self.evaluations, "match": self.match, "sensitivities": self.sensitivities}

    def report(self) -> list[str]:
        """The lines ``granosc fit`` prints.

        Examples
        --------
        >>> FitResult("m", [], [], 0.0, 1, 1, True, 1, "ok", 3, "start", "x").report()[0]
        'fit of m to 1 datum (prediction start), 0 parameters: converged after 3 evaluations (ok)'
        """
        out = [(f"fit of {self.source} to {self.data} {'datum' if self.data == 1 else 'data'} (prediction "
               f"{self.match}), {len(self.parameters)} parameter{'' if len(self.parameters) == 1 else 's'}: "
               f"{'converged' if self.converged else 'did not converge'} after {self.evaluations} evaluations "
               f"({self.message})")]
        for p in self.parameters:
            unc = ("exactly determined: no uncertainty" if p.uncertainty is None
                   else f"+- {p.uncertainty:.3g} (+- {p.measurement_uncertainty:.3g} from the data's sigmas alone)")
            if p.at_bound:
                unc += ", at a bound of its range"
            out.append(f"  {p.name} = {p.value:.6g} {unc} {p.unit if p.unit != '1' else ''}".rstrip()
                       + f" (model's {p.initial:.6g}; range {p.lower:.6g} to {p.upper:.6g})")
        out.append(f"residuals ((model - DEM) / sigma), chi^2 = {self.chi_squared:.4g} over {self.dof} degrees of "
                   "freedom:")
        for r in self.residuals:
            out.append(f"  {r.directory}: {r.quantity}: DEM {r.measured:.5g} +- {r.sigma:.2g}, model {r.model:.5g}, "
                       f"residual {r.residual:+.3g}")
        out.append(f"sensitivities: {self.sensitivities}")
        return out


def fit_runs(directories, model_file, free, *, amplitudes: bool = True, match: str = "start",
             max_evaluations: int = MAX_EVALUATIONS, false_alarm: float = FALSE_ALARM) -> FitResult:
    """Least-squares calibration of the quantities ``free`` of ``model_file``'s
    model to the DEM runs in ``directories`` (module notes).

    Parameters
    ----------
    directories : sequence of str or path-like
        Deck directories with their runs' outputs.
    model_file : granosc.io.modelfile.ModelFile
        The model.
    free : sequence of str
        Quantities to fit (``cubic.nu_rcp``, ``nu_star``, ``contraction.beta``).
    amplitudes : bool
        Fit the amplitudes too (``match="start"`` only).
    match : str
        ``start``: prediction (a); ``amplitude``: prediction (b), frequencies only.
    max_evaluations : int
        Evaluations of the residuals before the fit is said not to converge.
    false_alarm : float
        The false-alarm level of the runs' line verdicts.

    Raises
    ------
    AnalysisError
        A run has no significant line, or the model gives no prediction at some values.
    ParameterError, UnknownNameError
        An unknown or derived quantity, none given, fewer data than parameters.

    Examples
    --------
    >>> fit_runs.__name__
    'fit_runs'
    """
    from scipy.optimize import least_squares

    from ..analysis.orbits import OrbitKind, orbit

    if match not in ("start", "amplitude"):
        raise ParameterError(f"match = {clip(repr(match))}: expected 'start' or 'amplitude'")
    if not free:
        raise ParameterError("fit: name at least one quantity to fit (--free NAME)")
    if len(set(free)) != len(free):
        raise ParameterError(f"--free {' '.join(free)}: a quantity named twice")
    if max_evaluations < 1:
        raise ParameterError(f"max_evaluations = {max_evaluations}: expected at least 1")
    for name in free:  # an unknown or derived name is refused before any run is read
        _free_quantity(model_file.model, name)
    runs = []
    for directory in directories:
        conditions = deck_conditions(directory)
        line = dem_line(analyse_run(directory, false_alarm=false_alarm))
        if not line.significant:
            raise AnalysisError(f"{directory}: the DEM run has no significant line in nu({line.band[0]:g}-"
                                f"{line.band[1]:g} d); a fit needs one in every run (let the run go on, or leave it out)")
        model, _ = model_at_deck(model_file, conditions)
        runs.append((str(directory), conditions, line, model))
    if not runs:
        raise ParameterError("fit: give at least one DEM run directory")
    frees = [_free_quantity(runs[0][3], name) for name in free]
    use_amplitude = amplitudes and match == "start"
    data = len(runs) * (2 if use_amplitude else 1)
    if data < len(frees):
        raise ParameterError(f"fit: {data} data for {len(frees)} free quantities; give more runs (or fewer --free)")
    if match == "start" and model_file.initial is None:
        raise ParameterError(f"{model_file.source}: no [initial] start; fit with match 'amplitude'")
    x0 = np.array([min(max(f.initial, f.lower), f.upper) for f in frees])
    cache: dict[tuple, list[tuple[float, float]]] = {}

    def model_side(values) -> list[tuple[float, float]]:
        key = tuple(float(v) for v in values)
        if key in cache:
            return cache[key]
        text = ", ".join(f"{f.name} = {v:.9g}" for f, v in zip(frees, key))
        out = []
        for directory, _, line, model in runs:
            try:
                m = _with_free(model, frees, key)
                if match == "start":
                    o = orbit(m, *model_file.start(m))
                else:
                    _, preds = predictions(model_file, m, line, line.hz_per_unit)
                    o = None
                    p = preds[1]
                    if p.frequency is None:
                        raise AnalysisError(p.note)
                    out.append((p.frequency, p.amplitude))
                    continue
            except GranoscError as exc:
                raise AnalysisError(f"fit: at {text}, {directory}: {exc}") from None
            if o.kind != OrbitKind.PERIODIC:
                raise AnalysisError(f"fit: at {text}, {directory}: the model's orbit is {o.kind}")
            out.append((o.frequency_hz / line.hz_per_unit, o.amplitude))
        cache[key] = out
        return out

    def residuals(values) -> np.ndarray:
        r = []
        for (f, a), (_, _, line, _) in zip(model_side(values), runs):
            r.append((f - line.frequency) / line.uncertainty)
            if use_amplitude:
                r.append((a - line.amplitude) / line.amplitude_uncertainty)
        return np.array(r)

    solution = least_squares(residuals, x0, bounds=([f.lower for f in frees], [f.upper for f in frees]),
                             jac="2-point", diff_step=FD_STEP, x_scale="jac", max_nfev=max_evaluations)
    r = solution.fun
    chi2 = float(r @ r)
    dof = data - len(frees)
    uncertainties: list[float | None] = [None] * len(frees)
    unscaled: list[float | None] = [None] * len(frees)
    if dof > 0:
        J = solution.jac
        try:
            inverse = np.diag(np.linalg.inv(J.T @ J))
            unscaled = [float(math.sqrt(v)) if v >= 0 else math.inf for v in inverse]
            uncertainties = [float(math.sqrt(v * chi2 / dof)) if v >= 0 else math.inf for v in inverse]
        except np.linalg.LinAlgError:
            uncertainties = unscaled = [math.inf] * len(frees)  # a quantity the data do not constrain
    params = [FitParameter(f.name, float(v), u, f.initial, f.lower, f.upper, f.unit, m, bool(active))
              for f, v, u, m, active in zip(frees, solution.x, uncertainties, unscaled, solution.active_mask)]
    side = model_side(solution.x)
    out_r = []
    for (f, a), (directory, _, line, _) in zip(side, runs):
        out_r.append(FitResidual(directory, "frequency", line.frequency, line.uncertainty, f,
                                 (f - line.frequency) / line.uncertainty))
        if use_amplitude:
            out_r.append(FitResidual(directory, "amplitude", line.amplitude, line.amplitude_uncertainty, a,
                                     (a - line.amplitude) / line.amplitude_uncertainty))
    return FitResult(source=model_file.source, parameters=params, residuals=out_r, chi_squared=chi2, data=data,
                     dof=dof, converged=bool(solution.status > 0), status=int(solution.status),
                     message=str(solution.message), evaluations=int(solution.nfev), match=match,
                     sensitivities=f"finite differences of the model's exact orbit (2-point, relative step "
                                   f"{FD_STEP:g}); the compiled model's own derivatives are not available for "
                                   "law parameters")
