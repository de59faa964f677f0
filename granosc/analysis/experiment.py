"""Experiments: a family of oscillator runs of one model, and the claims they test.

A model file with an ``[experiment]`` table (see :mod:`granosc.config`) names
what varies from curve to curve (``nu0``, or a law parameter such as
``linear_contact.K``), its values, and the starts.  :func:`run_experiment`
integrates every curve, analyses the same orbit exactly, and hands the
results to the scenario's claim checker (a plugin's function), which returns
:class:`Claim` objects: a statement, where it comes from, whether the numbers
meet it, and the numbers that decide.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from ..errors import GranoscError, ParameterError, clip
from .orbits import Orbit
from .oscillator import Trajectory, solve
from .results import jsonable

__all__ = ["Claim", "Curve", "ExperimentResult", "run_experiment"]

DEFAULT_RTOL = 1e-10


@dataclass(frozen=True)
class Claim:
    """One claim and its check.

    ``passed`` is ``True``/``False``, or ``None`` where the numbers cannot
    decide it (say why in ``evidence``).

    Parameters
    ----------
    statement : str
        The claim, in the source's words.
    source : str
        Where it is made (``"paper, section 3.2"``).
    passed : bool or None
        The verdict.
    evidence : str
        The numbers behind it, with units.

    Examples
    --------
    >>> Claim("the frequency rises with K", "paper, section 3.2", True, "22.1 Hz to 27.5 Hz").passed
    True
    """

    statement: str
    source: str
    passed: bool | None
    evidence: str

    def to_dict(self) -> dict[str, Any]:
        """The claim as plain data for JSON.

        Examples
        --------
        >>> Claim("f rises", "paper", None, "one curve only").to_dict()
        {'statement': 'f rises', 'source': 'paper', 'passed': None, 'evidence': 'one curve only'}
        """
        return {"statement": self.statement, "source": self.source, "passed": self.passed, "evidence": self.evidence}


@dataclass(frozen=True)
class Curve:
    """One run of an experiment.

    Parameters
    ----------
    label : str
        For legends (``"K = 2e4 mg/d"``).
    value : float
        The value of the quantity varied, SI.
    start, rate : float
        The start: volume fraction and ``d nu/dt`` (1/s).
    model : granosc.Model
        The model with that value.
    equilibria : tuple of (float, str)
        Its equilibria as ``(nu, kind)``, in order of ``nu``.
    trajectory : Trajectory, optional
        The integrated run (``None`` when it failed).
    orbit : Orbit, optional
        The exact orbit through the start.
    error : str
        Why the run failed, if it did.

    Examples
    --------
    >>> from granosc.io.modelfile import loads
    >>> short = loads('[model]\\nextends = "fig6"\\n[experiment]\\nfigure = "k"\\nvary = "linear_contact.K"\\n'
    ...               'values = ["2e4 mg/d", "2e6 mg/d"]\\n[solve]\\nduration = "0.05 s"\\n')
    >>> curve = run_experiment(short, samples=100).curves[0]
    >>> curve.label, round(float(curve.trajectory.frequency_hz), 1)  # Hz
    ('K = 2e4 mg/d', 22.1)
    """

    label: str
    value: float
    start: float
    rate: float
    model: Any = field(repr=False)
    equilibria: tuple = ()
    trajectory: Trajectory | None = None
    orbit: Orbit | None = None
    error: str = ""

    @property
    def nu1(self) -> float:
        """The start as a perturbation ``nu - nu0`` (dimensionless).

        Examples
        --------
        >>> import granosc
        >>> Curve("a", 1.0, 0.6007, 0.0, granosc.scenario_model("fig6").model).nu1
        0.0007000000000000339
        """
        return self.start - float(self.model.nu0)

    def equilibrium(self, kind: str, index: int = 0) -> float | None:
        """Volume fraction of the ``index``-th equilibrium of ``kind`` (in order of ``nu``).

        Parameters
        ----------
        kind : str
            ``"centre"``, ``"saddle"``, ...
        index : int
            0 for the first of that kind.

        Returns
        -------
        float or None
            ``None`` when there are not that many.

        Examples
        --------
        >>> c = Curve("a", 1.0, 0.6007, 0.0, None, equilibria=((0.566, "centre"), (0.6, "saddle"), (0.6009, "centre")))
        >>> c.equilibrium("centre", 1), c.equilibrium("saddle", 1)
        (0.6009, None)
        """
        found = [nu for nu, k in self.equilibria if k == kind]
        return found[index] if len(found) > index else None

    def summary(self) -> dict[str, Any]:
        """The run as plain data for JSON (``summary.json``): the start, the
        equilibria, the exact orbit's and the integrated run's period (s),
        frequency (Hz), amplitude and range, crossings and drift.

        Examples
        --------
        >>> import granosc
        >>> c = Curve("a", 1.0, 0.6007, 0.0, granosc.scenario_model("fig6").model, error="left the range")
        >>> c.summary()["error"], round(c.summary()["start_nu1"], 6)
        ('left the range', 0.0007)
        """
        tr, ob = self.trajectory, self.orbit
        out: dict[str, Any] = {
            "label": self.label,
            "value": self.value,
            "nu0": float(self.model.nu0),
            "start_nu": self.start,
            "start_nu1": self.nu1,
            "start_rate": self.rate,
            "equilibria": [{"nu": nu, "kind": kind} for nu, kind in self.equilibria],
            "error": self.error,
        }
        if ob is not None:
            out.update(
                orbit_kind=ob.kind,
                frequency_hz_exact=ob.frequency_hz,
                period_exact=ob.period,
                amplitude_exact=ob.amplitude,
                nu_min_exact=ob.nu_min,
                nu_max_exact=ob.nu_max,
            )
        if tr is not None:
            out.update(
                frequency_hz=tr.frequency_hz,
                frequency_reduced=tr.frequency_reduced,
                period=tr.period,
                amplitude=tr.amplitude,
                nu_min=tr.nu_min,
                nu_max=tr.nu_max,
                crossings=tr.crossings,
                energy_drift=tr.energy_drift,
                period_relative_difference=tr.period_relative_difference,
            )
        return jsonable(out)


@dataclass(frozen=True)
class ExperimentResult:
    """All curves of an experiment and its claims.

    Parameters
    ----------
    scenario : str
        The model file's name.
    figure, title : str
        From ``[experiment]``: the figure reproduced and its title.
    vary : str
        The quantity varied (``"linear_contact.K"``).
    description : str
        The model file's description.
    curves : tuple of Curve
        One per value (and per perturbation, if several).
    claims : tuple of Claim
        The claims checked.
    assumptions : tuple of str
        The readings the experiment adopts, from ``[experiment]``.

    Examples
    --------
    >>> from granosc.io.modelfile import loads
    >>> short = loads('[model]\\nextends = "fig6"\\n[experiment]\\nfigure = "k"\\nvary = "linear_contact.K"\\n'
    ...               'values = ["2e4 mg/d", "2e6 mg/d"]\\n[solve]\\nduration = "0.05 s"\\n')
    >>> result = run_experiment(short, samples=100)
    >>> result.vary, [c.label for c in result.curves]
    ('linear_contact.K', ['K = 2e4 mg/d', 'K = 2e6 mg/d'])
    """

    scenario: str
    figure: str
    title: str
    vary: str
    description: str
    curves: tuple[Curve, ...]
    claims: tuple[Claim, ...] = ()
    assumptions: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """The experiment as plain data for JSON (each curve by :meth:`Curve.summary`).

        Examples
        --------
        >>> list(ExperimentResult("fig6", "fig6", "title", "linear_contact.K", "", ()).to_dict())
        ['scenario', 'figure', 'title', 'vary', 'description', 'assumptions', 'curves', 'claims']
        """
        return {
            "scenario": self.scenario,
            "figure": self.figure,
            "title": self.title,
            "vary": self.vary,
            "description": self.description,
            "assumptions": list(self.assumptions),
            "curves": [c.summary() for c in self.curves],
            "claims": [c.to_dict() for c in self.claims],
        }


def _label(vary: str, text: str, perturbation: float | None) -> str:
    name = vary.rsplit(".", 1)[-1]
    label = f"{name} = {text}"
    if perturbation is not None:
        label += f", nu1(0) = {perturbation:+.3g}"
    return label


def run_experiment(
    model_file, claims: Callable[[ExperimentResult], list[Claim]] | None = None, *, samples: int = 1500
) -> ExperimentResult:
    """Run every curve of ``model_file``'s ``[experiment]`` and check ``claims``.

    Parameters
    ----------
    model_file : granosc.io.modelfile.ModelFile
        A model file with ``[experiment]`` and ``[solve]`` tables.
    claims : callable, optional
        ``claims(result) -> list of Claim`` (a scenario's ``claims``).
    samples : int
        Evenly spaced samples kept per run, for figures.

    Returns
    -------
    ExperimentResult
        A run that fails is a curve with its ``error``, not an exception.

    Raises
    ------
    ParameterError
        When the file has no ``[experiment]`` table or no run length.

    Examples
    --------
    >>> from granosc.io.modelfile import loads
    >>> short = loads('[model]\\nextends = "fig6"\\n[experiment]\\nfigure = "k"\\nvary = "linear_contact.K"\\n'
    ...               'values = ["2e4 mg/d", "2e6 mg/d"]\\n[solve]\\nduration = "0.05 s"\\n')
    >>> def rises(result):
    ...     f = [float(c.trajectory.frequency_hz) for c in result.curves]
    ...     return [Claim("the frequency rises with K", "paper, section 3.2", f[1] > f[0], f"{f[0]:.1f} to {f[1]:.1f} Hz")]
    >>> run_experiment(short, rises, samples=100).claims
    (Claim(statement='the frequency rises with K', source='paper, section 3.2', passed=True, evidence='22.1 to 27.5 Hz'),)
    """  # noqa: E501 (doctest output is one line, as printed)
    if not hasattr(model_file, "experiment"):
        raise ParameterError(
            f"run_experiment: model_file = {clip(repr(model_file))}: expected a ModelFile "
            "(granosc.load_model or granosc.scenario_model)"
        )
    exp = model_file.experiment
    if exp is None:
        raise ParameterError(f"{model_file.source}: no [experiment] table")
    settings = model_file.solve
    if settings is None or (settings.duration is None and settings.periods is None):
        raise ParameterError(f"{model_file.source}: [solve] must give duration or periods for the experiment")
    curves = []
    for value, text in zip(exp.values, exp.labels, strict=True):
        model = model_file.model.with_parameter(exp.vary, value)
        eqs = tuple((float(e.nu), e.kind) for e in model.equilibria().equilibria)
        nu0 = float(model.nu0)
        scale = model.contraction.scale if model.contraction is not None else 1.0
        if exp.perturbations:
            # perturbations are on the uncontracted axis: a contraction scales them
            starts = [(nu0 + scale * p, 0.0, p) for p in exp.perturbations]
        else:
            start, rate = model_file.start(model)
            starts = [(start, rate, None)]
        for start, rate, pert in starts:
            label = _label(exp.vary, text, pert)
            try:
                tr = solve(
                    model,
                    nu=start,
                    rate=rate,
                    duration=settings.duration,
                    periods=settings.periods,
                    rtol=settings.rtol or DEFAULT_RTOL,
                    atol=settings.atol,
                    method=settings.method or "DOP853",
                    max_step=settings.max_step or math.inf,
                    samples=samples,
                )
                curves.append(
                    Curve(
                        label=label,
                        value=value,
                        start=start,
                        rate=rate,
                        model=model,
                        equilibria=eqs,
                        trajectory=tr,
                        orbit=tr.exact,
                    )
                )
            except GranoscError as exc:
                curves.append(
                    Curve(
                        label=label,
                        value=value,
                        start=start,
                        rate=rate,
                        model=model,
                        equilibria=eqs,
                        orbit=None,
                        error=str(exc),
                    )
                )
    result = ExperimentResult(
        scenario=model_file.name,
        figure=exp.figure,
        title=exp.title,
        vary=exp.vary,
        description=model_file.description,
        curves=tuple(curves),
        assumptions=exp.assumptions,
    )
    if claims is not None:
        result = dataclasses.replace(result, claims=tuple(claims(result)))
    return result
