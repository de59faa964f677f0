"""The model calibrated to DEM runs by least squares: ``granosc fit DIR ...`` (issue 11, item 4).

The predictions it fits are :mod:`granosc.dem.compare`'s, at each run's conditions.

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

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..analysis.spectrum import FALSE_ALARM
from ..errors import (
    AnalysisError,
    GranoscError,
    ParameterError,
    UnknownNameError,
    clip,
    unknown_name,
)
from .analyse import analyse_run
from .compare import DemLine, deck_conditions, dem_line, model_at_deck, predictions

__all__ = ["CONTRACTION_PREFIX", "FD_STEP", "MAX_EVALUATIONS", "FitParameter", "FitResidual", "FitResult", "fit_runs"]

#: Relative step of the fit's finite differences (the exact orbit's period is good to about 1e-12).
FD_STEP = 1e-6
#: Evaluations of the residuals the fit may take before it is said not to converge.
MAX_EVALUATIONS = 200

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


def _measured(value: float | None, uncertainty: float | None, line: DemLine) -> tuple[float, float]:
    """A number of a run's significant line and its uncertainty (``sqrt(g/d)`` or volume fraction)."""
    if value is None or uncertainty is None:
        raise AnalysisError(f"{line.directory}: the DEM line has no measured value with its uncertainty to fit")
    return value, uncertainty


def _model_amplitude(a: float | None) -> float:
    """The model orbit's amplitude, which a periodic orbit from the start (match "start") always has."""
    assert a is not None, "a periodic orbit has an amplitude"
    return a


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
    if rule is not None and bare in numeric and (name.startswith(CONTRACTION_PREFIX) or not _resolves(model, name)):
        rel = model.registry.relation(rule.relation)
        p = next(p for p in rel.parameters if p.name == bare)
        return _Free(
            CONTRACTION_PREFIX + bare,
            _inside(p.lower, p.lower_open, False),
            _inside(p.upper, p.upper_open, True),
            p.unit,
            float(inputs[bare]),
            contraction=True,
        )
    try:
        q = model.quantity(name, role="quantity to fit")
    except GranoscError as exc:
        for law in model.laws:
            derived = getattr(law, "derived", None) or {}
            if bare.split(".")[-1] in derived and (bare == bare.split(".")[-1] or bare.startswith(law.label + ".")):
                given = ", ".join(p.name for p in law.construction.parameters)
                raise ParameterError(
                    f"--free {name}: {law.label}.{bare.split('.')[-1]} is derived by the "
                    f"{law.spec.name} law's {law.construction.name!r} construction from {given}, "
                    "not a parameter; free one of those (the cubic's nu_rcp sets the kinetic slope "
                    "its C1 is calibrated from), or state the law by a construction that has it"
                ) from None
        if not isinstance(exc, UnknownNameError):
            raise
        raise unknown_name(
            "quantity to fit", name, [*_known(model), *(CONTRACTION_PREFIX + k for k in numeric)]
        ) from None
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
    for f, v in zip(free, values, strict=True):
        if f.contraction:
            rule_values[f.name[len(CONTRACTION_PREFIX) :]] = float(v)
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

        return {
            "name": self.name,
            "value": self.value,
            "uncertainty": finite(self.uncertainty),
            "measurement_uncertainty": finite(self.measurement_uncertainty),
            "initial": self.initial,
            "lower": self.lower if math.isfinite(self.lower) else None,
            "upper": self.upper if math.isfinite(self.upper) else None,
            "unit": self.unit,
            "at_bound": self.at_bound,
        }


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
        return {
            "directory": self.directory,
            "quantity": self.quantity,
            "measured": self.measured,
            "sigma": self.sigma,
            "model": self.model,
            "residual": self.residual,
        }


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
        return {
            "source": self.source,
            "parameters": [p.to_dict() for p in self.parameters],
            "residuals": [r.to_dict() for r in self.residuals],
            "chi_squared": self.chi_squared,
            "data": self.data,
            "dof": self.dof,
            "exactly_determined": self.exactly_determined,
            "converged": self.converged,
            "status": self.status,
            "message": self.message,
            "evaluations": self.evaluations,
            "match": self.match,
            "sensitivities": self.sensitivities,
        }

    def report(self) -> list[str]:
        """The lines ``granosc fit`` prints.

        Examples
        --------
        >>> FitResult("m", [], [], 0.0, 1, 1, True, 1, "ok", 3, "start", "x").report()[0]
        'fit of m to 1 datum (prediction start), 0 parameters: converged after 3 evaluations (ok)'
        """
        out = [
            (
                f"fit of {self.source} to {self.data} {'datum' if self.data == 1 else 'data'} (prediction "
                f"{self.match}), {len(self.parameters)} parameter{'' if len(self.parameters) == 1 else 's'}: "
                f"{'converged' if self.converged else 'did not converge'} after {self.evaluations} evaluations "
                f"({self.message})"
            )
        ]
        for p in self.parameters:
            unc = (
                "exactly determined: no uncertainty"
                if p.uncertainty is None
                else f"+- {p.uncertainty:.3g} (+- {p.measurement_uncertainty:.3g} from the data's sigmas alone)"
            )
            if p.at_bound:
                unc += ", at a bound of its range"
            out.append(
                f"  {p.name} = {p.value:.6g} {unc} {p.unit if p.unit != '1' else ''}".rstrip()
                + f" (model's {p.initial:.6g}; range {p.lower:.6g} to {p.upper:.6g})"
            )
        out.append(
            f"residuals ((model - DEM) / sigma), chi^2 = {self.chi_squared:.4g} over {self.dof} degrees of freedom:"
        )
        for r in self.residuals:
            out.append(
                f"  {r.directory}: {r.quantity}: DEM {r.measured:.5g} +- {r.sigma:.2g}, model {r.model:.5g}, "
                f"residual {r.residual:+.3g}"
            )
        out.append(f"sensitivities: {self.sensitivities}")
        return out


def fit_runs(
    directories,
    model_file,
    free,
    *,
    amplitudes: bool = True,
    match: str = "start",
    max_evaluations: int = MAX_EVALUATIONS,
    false_alarm: float = FALSE_ALARM,
) -> FitResult:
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
            raise AnalysisError(
                f"{directory}: the DEM run has no significant line in nu({line.band[0]:g}-"
                f"{line.band[1]:g} d); a fit needs one in every run (let the run go on, or leave it out)"
            )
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
    # per run: the model's frequency and (with match "start") amplitude, in the run's units
    cache: dict[tuple, list[tuple[float, float | None]]] = {}

    def model_side(values) -> list[tuple[float, float | None]]:
        key = tuple(float(v) for v in values)
        if key in cache:
            return cache[key]
        text = ", ".join(f"{f.name} = {v:.9g}" for f, v in zip(frees, key, strict=True))
        out: list[tuple[float, float | None]] = []
        for directory, _, line, model in runs:
            try:
                m = _with_free(model, frees, key)
                if match == "start":
                    o = orbit(m, *model_file.start(m))
                else:
                    _, preds = predictions(model_file, m, line, line.hz_per_unit)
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
        for (f, a), (_, _, line, _) in zip(model_side(values), runs, strict=True):
            measured, sigma = _measured(line.frequency, line.uncertainty, line)
            r.append((f - measured) / sigma)
            if use_amplitude:
                measured, sigma = _measured(line.amplitude, line.amplitude_uncertainty, line)
                r.append((_model_amplitude(a) - measured) / sigma)
        return np.array(r)

    solution = least_squares(
        residuals,
        x0,
        bounds=([f.lower for f in frees], [f.upper for f in frees]),
        jac="2-point",
        diff_step=FD_STEP,
        x_scale="jac",
        max_nfev=max_evaluations,
    )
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
    params = [
        FitParameter(f.name, float(v), u, f.initial, f.lower, f.upper, f.unit, m, bool(active))
        for f, v, u, m, active in zip(frees, solution.x, uncertainties, unscaled, solution.active_mask, strict=True)
    ]
    side = model_side(solution.x)
    out_r = []
    for (f, a), (directory, _, line, _) in zip(side, runs, strict=True):
        measured, sigma = _measured(line.frequency, line.uncertainty, line)
        out_r.append(FitResidual(directory, "frequency", measured, sigma, f, (f - measured) / sigma))
        if use_amplitude:
            measured, sigma = _measured(line.amplitude, line.amplitude_uncertainty, line)
            a = _model_amplitude(a)
            out_r.append(FitResidual(directory, "amplitude", measured, sigma, a, (a - measured) / sigma))
    return FitResult(
        source=model_file.source,
        parameters=params,
        residuals=out_r,
        chi_squared=chi2,
        data=data,
        dof=dof,
        converged=bool(solution.status > 0),
        status=int(solution.status),
        message=str(solution.message),
        evaluations=int(solution.nfev),
        match=match,
        sensitivities=f"finite differences of the model's exact orbit (2-point, relative step "
        f"{FD_STEP:g}); the compiled model's own derivatives are not available for "
        "law parameters",
    )
