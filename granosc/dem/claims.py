"""The paper's DEM claims checked against the DEM reference data set (issue 11, item 5).

The paper (section 3.2) says of the DEM chute flows its fig. 6 is read
against that they oscillate at 19.5 deg and not at 20.5 deg, and that the
model's frequencies are close to theirs.  Its scenarios cannot check that
(the paper gives no DEM numbers): their claim checkers leave the second claim
undecided.  :class:`ReferenceClaims` checks both against a data set of
:mod:`granosc.dem.reference` (by default the one granosc ships), and is what
``granosc reproduce`` hands to :func:`granosc.output.reproduce.reproduce` as
its ``revise_claims``: the output layer, below this one, takes the claims as
data and never imports :mod:`granosc.dem`.

The claims
----------
**Oscillation** (:data:`OSCILLATING_ANGLE`, :data:`STEADY_ANGLE`): for each
stiffness of the data set with a run at both angles, the run at 19.5 deg has
a significant line in the volume fraction of the paper's band (33-35 d,
:func:`granosc.dem.analyse.analyse_run`'s verdict at its false-alarm level)
and the run at 20.5 deg has none.  PASS when that holds at every such
stiffness, FAIL when it fails at one; undecided when no stiffness has both.

**Frequency**: for each run with a significant line, the reading's model at
the deck's conditions beside it by :func:`granosc.dem.compare.compare_run`,
whose criterion decides (``|f_model - f_DEM| <= 2.8 sigma_DEM + 0.2 f_model``
on its amplitude-matched orbit, else its start: one criterion, in
:mod:`granosc.dem.compare`).  PASS when every run with a line agrees, FAIL
when one does not; undecided when no run has a line, or the model gives no
prediction; the evidence says which.

Where the data set is absent, both claims are undecided and say so; a
corrupt one is a :class:`ConfigError` when :class:`ReferenceClaims` is made
(before any experiment runs).

Which claims are replaced
-------------------------
For an experiment, the scenario's claims that its checker left undecided
(``passed is None``) and whose statement names the DEM (:data:`DEM_MARK`)
are those these claims settle: they are replaced, in their place, by the
oscillation claim and the frequency claim (the latter keeping the paper's
words from the scenario's claim).  An experiment without such a claim is left
as it is.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..analysis.experiment import Claim, ExperimentResult
from ..analysis.spectrum import FALSE_ALARM
from .analyse import DemAnalysis
from .reference import (
    INDEX_FILE,
    SHIPPED,
    ReferenceDataSet,
    ReferenceRun,
    analyse_reference,
    read_data_set,
    unpacked,
)

__all__ = ["DEM_MARK", "OSCILLATING_ANGLE", "SOURCE", "STEADY_ANGLE", "ReferenceClaims"]

#: The paper: the DEM flow oscillates at this inclination (deg) ...
OSCILLATING_ANGLE = 19.5
#: ... and not at this one.
STEADY_ANGLE = 20.5
#: A scenario's undecided claim naming this is one the data set settles.
DEM_MARK = "DEM"
#: Where the DEM numbers come from.
SOURCE = "granosc's DEM reference data set"
#: Two angles are the same to this, deg.
ANGLE_TOLERANCE = 1e-9


def _line_text(run: ReferenceRun, a: DemAnalysis) -> str:
    s = a.signals["nu_band"]
    band = f"nu({a.band[0]:g}-{a.band[1]:g} d)"
    z = a.signals["z_com"]
    # the claim is the band's (the paper's measure); the centre-of-mass height is said beside, as it may differ
    z_text = (
        f"z_com line at {z.line.frequency:.4g} +- {z.line.uncertainty:.2g} sqrt(g/d), amplitude "
        f"{z.line.amplitude:.3g} d"
        if z.significant and z.line
        else "z_com no significant line"
    )
    flow = f"flow {a.flow.state} (mean velocity {a.flow.mean:.3g} sqrt(g d)); {z_text}"
    if s.line is None:
        return f"{run.label}: {band} constant, no line; {flow}"
    ln = s.line
    hz = a.units.hz
    if s.significant:
        return (
            f"{run.label}: {band} line at {ln.frequency:.4g} +- {ln.uncertainty:.2g} sqrt(g/d) = "
            f"{hz(ln.frequency):.4g} +- {hz(ln.uncertainty):.2g} Hz, {ln.ratio:.3g} x background (threshold "
            f"{ln.threshold:.3g} at false alarm {a.false_alarm:g}), amplitude {ln.amplitude:.3g}; {flow}"
        )
    return (
        f"{run.label}: {band} no significant line (its highest peak, at {ln.frequency:.4g} sqrt(g/d) = "
        f"{hz(ln.frequency):.4g} Hz, is {ln.ratio:.3g} x background, below the threshold {ln.threshold:.3g} at "
        f"false alarm {a.false_alarm:g}); {flow}"
    )


@dataclass
class ReferenceClaims:
    """The paper's DEM claims against a data set (module notes); call it with an
    :class:`~granosc.analysis.experiment.ExperimentResult` for its revised claims.

    Parameters
    ----------
    path : str or path-like, optional
        The data set (default :data:`granosc.dem.reference.SHIPPED`).
    registry : Registry, optional
        Where the scenarios are found.
    false_alarm : float
        The false-alarm level of the line verdicts.

    Raises
    ------
    ConfigError
        A data set there that is corrupt (an absent one is said so in the claims).

    Examples
    --------
    >>> check = ReferenceClaims("/nonexistent")
    >>> check.oscillation().passed, check.oscillation().evidence.split(";")[0]
    (None, 'not checkable: /nonexistent: no DEM reference data set (no dataset.json)')
    """

    path: Any = None
    registry: Any = None
    false_alarm: float = FALSE_ALARM

    def __post_init__(self) -> None:
        self.path = Path(SHIPPED if self.path is None else self.path)
        self.data_set: ReferenceDataSet | None = None
        self.absent = ""
        if not (self.path / INDEX_FILE).is_file():
            self.absent = f"{self.path}: no DEM reference data set (no {INDEX_FILE})"
        else:
            self.data_set = read_data_set(self.path)
            if not self.data_set.runs:
                self.absent = f"{self.path}: the DEM reference data set has no runs"
        self._analyses: dict[str, DemAnalysis] = {}

    def analysis(self, run: ReferenceRun) -> DemAnalysis:
        """The run's analysis (made once).

        Examples
        --------
        >>> ReferenceClaims.analysis.__name__
        'analysis'
        """
        if run.name not in self._analyses:
            self._analyses[run.name] = analyse_reference(run, false_alarm=self.false_alarm)
        return self._analyses[run.name]

    def _absent(self, statement: str, source: str) -> Claim:
        return Claim(
            statement,
            source,
            None,
            f"not checkable: {self.absent}; regenerate it as docs/user-guide.md "
            "section 6 says (granosc dem reference RUN --out DATASET)",
        )

    def oscillation(self) -> Claim:
        """The oscillation claim (module notes).

        Examples
        --------
        >>> ReferenceClaims("/nonexistent").oscillation().statement.startswith("The DEM chute flow")
        True
        """
        statement = (
            f"The DEM chute flow of fig. 6's grains and depth oscillates at {OSCILLATING_ANGLE:g} deg and "
            f"not at {STEADY_ANGLE:g} deg."
        )
        source = f"paper, section 3.2 (the simulations of Richard et al.); DEM: {SOURCE}"
        if self.data_set is None or not self.data_set.runs:
            return self._absent(statement, source)
        runs = self.data_set.runs
        stiffnesses = sorted({r.kn for r in runs})
        parts, verdicts = [], []
        for kn in stiffnesses:
            at = {
                angle: next((r for r in runs if r.kn == kn and abs(r.angle - angle) <= ANGLE_TOLERANCE), None)
                for angle in (OSCILLATING_ANGLE, STEADY_ANGLE)
            }
            low, high = at[OSCILLATING_ANGLE], at[STEADY_ANGLE]
            if low is None or high is None:
                missing = OSCILLATING_ANGLE if low is None else STEADY_ANGLE
                parts.append(f"kn = {kn:g} m g/d: no run at {missing:g} deg in the data set")
                continue
            a, b = self.analysis(low), self.analysis(high)
            ok = a.signals["nu_band"].significant and not b.signals["nu_band"].significant
            verdicts.append(ok)
            parts.append(f"{_line_text(low, a)}; {_line_text(high, b)}")
        passed = None if not verdicts else all(verdicts)
        where = "shipped with granosc" if self.path == SHIPPED else str(self.path)
        head = (
            "not checkable: no stiffness of the data set has runs at both angles"
            if passed is None
            else f"{SOURCE} ({where})"
        )
        return Claim(statement, source, passed, f"{head}: " + " | ".join(parts))

    def frequency(self, model_file, statement: str, source: str) -> Claim:
        """The frequency claim for one reading (``model_file``), in the paper's words ``statement``.

        Examples
        --------
        >>> ReferenceClaims("/nonexistent").frequency(None, "f close", "paper").passed is None
        True
        """
        from .compare import Agreement, compare_run

        statement = f"{statement} Here checked against the runs of {SOURCE}, which stand in for them."
        source = f"{source}; DEM: {SOURCE}"
        if self.data_set is None or not self.data_set.runs:
            return self._absent(statement, source)
        name = model_file.name or model_file.source
        parts, verdicts = [], []
        criterion = ""
        for run in self.data_set.runs:
            a = self.analysis(run)
            if not a.signals["nu_band"].significant:
                parts.append(f"{_line_text(run, a)}: nothing to compare")
                continue
            with unpacked(run) as where:
                comparison = compare_run(where, [model_file], registry=self.registry, analysis=a)
            criterion = comparison.criterion
            reading = comparison.readings[0]
            line = comparison.line
            dem = (
                f"DEM {run.label}: {line.frequency:.4g} +- {line.uncertainty:.2g} sqrt(g/d) = "
                f"{line.frequency_hz:.4g} +- {line.uncertainty_hz:.2g} Hz (amplitude {line.amplitude:.3g}, flow "
                f"{line.flow})"
            )
            if reading.error or reading.verdict == Agreement.NO_PREDICTION:
                parts.append(f"{dem}; model {name}: no prediction: {reading.error or 'none of (a), (b)'}")
                continue
            p = reading.prediction(reading.basis)
            assert p is not None  # a reading with a verdict has the prediction it was judged on
            kind = {"amplitude": "(b) the orbit of the DEM's amplitude", "start": "(a) the orbit from its start"}
            others = "; ".join(
                f"{q.kind} {q.frequency:.4g} sqrt(g/d): {q.agreement}"
                for q in reading.predictions
                if q.frequency is not None and q.kind != reading.basis
            )
            verdicts.append(reading.verdict == Agreement.AGREES)
            parts.append(
                f"{dem}; model {name} at the deck's conditions, {kind[reading.basis]}: {p.frequency:.4g} "
                f"sqrt(g/d) = {p.frequency_hz:.4g} Hz (the others: {others or 'none'}); "
                f"f_model/f_DEM = {p.ratio:.3g}: {reading.verdict}"
            )
        if not verdicts:
            why = (
                "no run of the data set has a significant line"
                if not criterion and all("nothing to compare" in p for p in parts)
                else "the model gives no prediction to compare"
            )
            return Claim(statement, source, None, f"not checkable: {why}: " + " | ".join(parts))
        return Claim(statement, source, all(verdicts), " | ".join(parts) + f"; criterion: {criterion}")

    def __call__(self, result: ExperimentResult) -> tuple[Claim, ...] | None:
        """The experiment's claims with its undecided DEM claim replaced (module notes), or None
        when it has none.

        Examples
        --------
        >>> from granosc.analysis.experiment import ExperimentResult
        >>> ReferenceClaims("/nonexistent")(ExperimentResult("x", "x", "t", "K", "", ())) is None
        True
        """
        from ..io.modelfile import load_scenario

        undecided = [c for c in result.claims if c.passed is None and DEM_MARK in c.statement]
        if not undecided:
            return None
        model_file = load_scenario(result.scenario, registry=self.registry) if self.data_set is not None else None
        out: list[Claim] = []
        for c in result.claims:
            if c is undecided[0]:
                out += [self.oscillation(), self.frequency(model_file, c.statement, c.source)]
            elif not any(c is u for u in undecided):
                out.append(c)
        return tuple(out)
