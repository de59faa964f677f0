"""Where an orbit leaves the range in which the model describes a granular layer.

The oscillator never integrates past the physical range (``0 < nu < 1``, or
the domain of a law undefined outside it), but inside it the laws may still
give a total pressure ``p0 + p1 < 0``: a tension, which a cohesionless
granular layer cannot bear, so the laws are used there beyond the states they
describe (the literal reading of the paper's fig. 6 swings down to
``nu = 0.196``, where the cubic gives ``p0 + p1 = -39 kPa``).  This module
finds those stretches of an orbit; the figures draw them and the
reproduction summary lists them.  Volume fractions are dimensionless,
pressures in Pa.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from ..errors import GranoscError
from ..kinds import Kind
from ..numeric.compile import compiled
from ..numeric.roots import bracket_roots
from .results import jsonable

__all__ = ["RangeIssue", "RangeWarning", "TENSION_SAMPLES", "experiment_warnings", "range_warnings"]

#: Points of ``nu`` per orbit on which the lowest pressure ``p0 + p1`` is
#: searched (its sign changes are then located by the root finder).
TENSION_SAMPLES = 1001


class RangeIssue(Kind):
    """Why a curve's orbit is not one of a granular layer described by its laws."""

    #: No orbit: the run stopped (it left the physical range ``0 < nu < 1``, or
    #: the domain of a law undefined outside it, or could not be integrated).
    NO_ORBIT = "no orbit"
    #: The orbit reaches volume fractions where the laws give a tensile
    #: pressure, ``p0 + p1 < 0``, which a cohesionless granular layer cannot bear.
    TENSION = "tension"


@dataclass(frozen=True)
class RangeWarning:
    """A curve whose orbit leaves the range where the model describes a granular layer.

    Attributes
    ----------
    label : str
        The curve (or ``""`` for a single orbit).
    issue : RangeIssue
        ``no orbit`` or ``tension``.
    lower, upper : float or None
        The volume fractions of the orbit where it happens (tension).
    pressure : float or None
        The lowest ``p0 + p1`` there, Pa (tension).
    steady_pressure : float or None
        ``p0``, the layer's steady pressure at the height the model takes it (Pa).
    lowest_at : float or None
        Where on the orbit ``p0 + p1`` is lowest (tension).
    error : str
        Why the run stopped (no orbit).
    """

    label: str
    issue: RangeIssue
    lower: float | None = None
    upper: float | None = None
    pressure: float | None = None
    steady_pressure: float | None = None
    lowest_at: float | None = None
    error: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "issue", RangeIssue(self.issue))

    @property
    def brief(self) -> str:
        """The message shortened for a figure (the reason is in its heading)."""
        who = f"{self.label}: " if self.label else ""
        if self.issue == RangeIssue.NO_ORBIT:
            return self.message
        return (
            f"{who}p0 + p1 < 0 for nu from {self.lower:.4f} to {self.upper:.4f} "
            f"(down to {self.pressure:.4g} Pa at nu = {self.lowest_at:.4f}; p0 = {self.steady_pressure:.4g} Pa)"
        )

    @property
    def message(self) -> str:
        """One sentence: the curve, where, and why it is outside the model's range."""
        who = f"{self.label}: " if self.label else ""
        if self.issue == RangeIssue.NO_ORBIT:
            return f"{who}no orbit: {self.error}"
        return (
            f"{who}from nu = {self.lower:.4f} to {self.upper:.4f} the orbit is where the laws give a "
            f"tensile pressure, p0 + p1 < 0 (down to {self.pressure:.4g} Pa at nu = {self.lowest_at:.4f}; "
            f"p0 = {self.steady_pressure:.4g} Pa), which a cohesionless granular layer cannot bear: "
            f"there the laws are used outside the range where they describe one"
        )

    def to_dict(self) -> dict:
        return jsonable(
            {
                "label": self.label,
                "issue": self.issue,
                "lower": self.lower,
                "upper": self.upper,
                "pressure": self.pressure,
                "steady_pressure": self.steady_pressure,
                "lowest_at": self.lowest_at,
                "error": self.error,
                "message": self.message,
            }
        )


def _steady_level(model) -> float | None:
    """``p0`` in Pa: the model's constant, else the relation that provides it
    evaluated on the model's layer; ``None`` if neither can say.

    A contracted model's laws keep the steady state of the uncontracted one
    (``Law.frozen``: the contraction only changes the volume-fraction
    variable, not the pressures), so ``p0`` is taken there too."""
    frozen = {k: v for law in model.laws for k, v in law.frozen}
    if "p0" in frozen:
        return float(frozen["p0"])
    p0 = model.number("p0")
    if p0 is not None and not frozen:
        return p0
    rel = model.registry.provider("p0")
    if rel is None:
        return p0
    options = model.layer.relation_parameters
    inputs = {}
    for q in rel.parameters:
        v = frozen.get(q.name, model.number(q.name))
        if v is None:
            v = options.get(q.name)
        if v is not None:
            inputs[q.name] = v
    try:
        value = rel.evaluate(**inputs)
    except GranoscError:  # the relation needs what the layer does not give: no level to compare with
        return p0
    try:
        return float(value)
    except TypeError:  # symbolic
        return None


def range_warnings(model, trajectory, label: str = "") -> tuple[RangeWarning, ...]:
    """Where the orbit of ``trajectory`` (of ``model``) leaves the range where
    the model describes a granular layer.

    The oscillator never integrates past the physical range (``0 < nu < 1``,
    or the domains of laws undefined outside them): a run that would is an
    error, reported as :data:`RangeIssue.NO_ORBIT` by
    :func:`experiment_warnings`.  Inside it, the laws may still give a
    total pressure ``p0 + p1`` below zero (``p0`` the steady pressure, from
    the model or the relation that provides it): a tension, where the laws
    are extrapolated beyond the granular states they describe (fig. 6's
    literal reading swings down to ``nu = 0.196``, where the cubic gives
    p0 + p1 = -39 kPa).  Each such stretch of the orbit is one warning.
    """
    p0 = _steady_level(model)
    lo, hi = trajectory.nu_min, trajectory.nu_max
    if p0 is None or not (math.isfinite(lo) and math.isfinite(hi)) or not hi > lo:
        return ()
    cm = compiled(model)
    cuts = [lo, hi]
    for branch in cm.branches:
        a, c = max(branch.lower, lo), min(branch.upper, hi)
        if c > a:
            cuts += [a, c] + [r.nu for r in bracket_roots(lambda x, f=branch.p1: f(x) + p0, branch.dp1, a, c)]
    cuts = sorted(set(cuts))
    # the pieces between the cuts keep the sign of p0 + p1; tense neighbours make one stretch
    stretches: list[list[float]] = []
    for a, b in itertools.pairwise(cuts):
        if cm.p1(0.5 * (a + b)) + p0 < 0:
            if stretches and stretches[-1][1] == a:
                stretches[-1][1] = b
            else:
                stretches.append([a, b])
    out = []
    for a, b in stretches:
        grid = np.linspace(a, b, TENSION_SAMPLES)
        pressure = p0 + cm.p1_array(grid)
        k = int(np.argmin(pressure))
        out.append(
            RangeWarning(
                label=label,
                issue=RangeIssue.TENSION,
                lower=float(a),
                upper=float(b),
                pressure=float(pressure[k]),
                steady_pressure=p0,
                lowest_at=float(grid[k]),
            )
        )
    return tuple(out)


def experiment_warnings(result) -> tuple[RangeWarning, ...]:
    """:func:`range_warnings` of every curve of an experiment, and a
    :data:`RangeIssue.NO_ORBIT` warning for each curve whose run failed."""
    out: list[RangeWarning] = []
    for c in result.curves:
        if c.trajectory is None:
            out.append(RangeWarning(label=c.label, issue=RangeIssue.NO_ORBIT, error=c.error))
        else:
            out.extend(range_warnings(c.model, c.trajectory, c.label))
    return tuple(out)
