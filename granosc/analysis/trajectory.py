"""An integrated orbit of the oscillator: what :func:`granosc.solve` returns.

The arrays of the run (every step end, edge crossing and turning point),
evenly spaced samples for figures, the period, frequency and amplitude from
the turning points, the edge crossings, the energy drift, and the same orbit
by quadrature for comparison; JSON with :meth:`Trajectory.to_dict`, CSV with
:meth:`Trajectory.write_csv`.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field

import numpy as np

from ..display import html_quantities
from ..io.atomic import atomic_open
from .columns import TRAJECTORY_COLUMNS
from .orbits import Orbit
from .results import jsonable

__all__ = ["Trajectory"]


@dataclass(frozen=True)
class Trajectory:
    """An integrated orbit, made by :func:`granosc.solve`.

    Parameters
    ----------
    t, nu, rate : ndarray
        Time (s), volume fraction and ``d nu/dt`` (1/s) at every accepted
        step end, edge crossing and turning point, in time order.
    branch : ndarray of int
        Index of the branch each step was integrated on (``-1`` for the start).
    sample_t, sample_nu, sample_rate : ndarray
        Evenly spaced samples from the steps' dense output (empty unless
        asked for with ``samples``).
    turning_t, turning_nu, turning_kind : ndarray
        Located turning points (s, volume fraction); ``turning_kind`` is
        ``+1`` at maxima of ``nu``, ``-1`` at minima.
    period, frequency_hz, frequency_reduced, amplitude : float
        From the turning points (``nan`` if fewer than two of a kind): s,
        Hz, units of ``sqrt(g/d)`` (``None`` without ``g`` and ``d``), and
        half the range of ``nu``.
    nu_min, nu_max : float
        Range of ``nu`` over the run.
    crossings : dict
        ``"<law> lower edge"`` -> number of crossings.
    energy_drift : float
        ``max |E - E0|`` over the run divided by the largest kinetic energy
        ``w^2/2`` reached (dimensionless).
    method, rtol, atol : str, float, tuple
        The integrator and its tolerances (``atol`` on ``nu1`` and on ``w``, 1/s).
    steps, rhs_evaluations : int
        Accepted steps and right-hand-side evaluations.
    duration : float
        Time integrated, s.
    exact : Orbit
        The same orbit by quadrature.
    nu0 : float
        The model's steady state (``nu1 = nu - nu0``).

    Examples
    --------
    >>> import granosc
    >>> run = granosc.solve(granosc.scenario_model("fig6").model, nu=0.6007, duration=0.1)
    >>> round(float(run.period), 6), round(run.exact.period, 6), run.crossings  # s, s
    (0.038343, 0.038343, {'linear_contact lower edge': 6})
    """

    t: np.ndarray
    nu: np.ndarray
    rate: np.ndarray
    branch: np.ndarray
    turning_t: np.ndarray
    turning_nu: np.ndarray
    turning_kind: np.ndarray
    period: float
    frequency_hz: float
    frequency_reduced: float | None
    amplitude: float
    nu_min: float
    nu_max: float
    crossings: dict
    energy_drift: float
    method: str
    rtol: float
    atol: tuple
    steps: int
    rhs_evaluations: int
    duration: float
    exact: Orbit | None = None
    nu0: float = 0.0
    sample_t: np.ndarray = field(default_factory=lambda: np.empty(0))
    sample_nu: np.ndarray = field(default_factory=lambda: np.empty(0))
    sample_rate: np.ndarray = field(default_factory=lambda: np.empty(0))

    @property
    def period_relative_difference(self) -> float:
        """``(T_integrated - T_exact)/T_exact`` (dimensionless; ``nan`` without both).

        Examples
        --------
        >>> import granosc
        >>> run = granosc.solve(granosc.scenario_model("fig6").model, nu=0.6007, duration=0.1)
        >>> print(f"{run.period_relative_difference:.0e}")
        -2e-10
        """
        if self.exact is None or not math.isfinite(self.exact.period) or not math.isfinite(self.period):
            return math.nan
        return (self.period - self.exact.period) / self.exact.period

    def to_dict(self, arrays: bool = False) -> dict:
        """JSON-ready summary (with the arrays if ``arrays``).

        Parameters
        ----------
        arrays : bool
            Add ``t`` (s), ``nu`` and ``rate`` (1/s) at every step.

        Examples
        --------
        >>> import granosc
        >>> run = granosc.solve(granosc.scenario_model("fig6").model, nu=0.6007, duration=0.1)
        >>> summary = run.to_dict()
        >>> summary["method"], summary["turning_points"] > 4, "t" in summary, "t" in run.to_dict(arrays=True)
        ('DOP853', True, False, True)
        """
        out = {
            "period": self.period,
            "frequency_hz": self.frequency_hz,
            "frequency_reduced": self.frequency_reduced,
            "amplitude": self.amplitude,
            "nu_min": self.nu_min,
            "nu_max": self.nu_max,
            "crossings": self.crossings,
            "energy_drift": self.energy_drift,
            "method": self.method,
            "rtol": self.rtol,
            "atol": list(self.atol),
            "steps": self.steps,
            "rhs_evaluations": self.rhs_evaluations,
            "duration": self.duration,
            "turning_points": len(self.turning_t),
            "exact": self.exact.to_dict() if self.exact is not None else None,
            "period_relative_difference": self.period_relative_difference,
        }
        if arrays:
            out.update(t=self.t.tolist(), nu=self.nu.tolist(), rate=self.rate.tolist())
        return jsonable(out)

    def _repr_html_(self) -> str:
        """The summary a notebook shows (not every array): period, frequency
        and amplitude against the exact orbit, with units."""
        rows = [
            ("T", self.period, "s"),
            ("T_{\\mathrm{exact}}", self.exact.period if self.exact is not None else None, "s"),
            ("(T - T_{\\mathrm{exact}})/T_{\\mathrm{exact}}", self.period_relative_difference, "1"),
            ("f", self.frequency_hz, "Hz"),
            ("f/\\sqrt{g/d}", self.frequency_reduced, "1"),
            ("\\text{amplitude of } \\nu", self.amplitude, "1"),
            ("\\nu_{\\min},\\ \\nu_{\\max}", f"{self.nu_min:.6g}, {self.nu_max:.6g}", "1"),
            ("\\text{energy drift}", self.energy_drift, "1"),
        ]
        # the edge's name is text (law labels hold underscores), beside a LaTeX label
        rows += [("\\text{edge crossings}", f"{name}: {n}", "1") for name, n in self.crossings.items()]
        return html_quantities(f"orbit by {self.method}, rtol {self.rtol:g}, {self.steps} steps", rows)

    def _repr_pretty_(self, p, cycle: bool) -> None:
        # IPython's text/plain: one line, not the repr of every array
        p.text(
            f"Trajectory({self.method}, {self.steps} steps: period {self.period:.10g} s, "
            f"frequency {self.frequency_hz:.6g} Hz, amplitude {self.amplitude:.6g})"
        )

    def write_csv(self, path) -> None:
        """Write ``t, nu, nu1, rate`` rows (the samples if any, else the steps).

        Columns ``t_s`` (s), ``nu``, ``nu1`` and ``rate_per_s`` (1/s), 17
        significant digits; missing parent folders are made.

        Parameters
        ----------
        path : str or path-like
            The CSV file to write (replaced if it exists).

        Examples
        --------
        >>> import granosc, pathlib, tempfile
        >>> run = granosc.solve(granosc.scenario_model("fig6").model, nu=0.6007, duration=0.05, samples=50)
        >>> path = pathlib.Path(tempfile.mkdtemp()) / "run.csv"
        >>> run.write_csv(path)
        >>> lines = path.read_text().splitlines()
        >>> lines[0], len(lines)
        ('t_s,nu,nu1,rate_per_s', 51)
        """
        if len(self.sample_t):
            t, nu, rate = self.sample_t, self.sample_nu, self.sample_rate
        else:
            t, nu, rate = self.t, self.nu, self.rate
        nu0 = self.nu0
        with atomic_open(path, newline="") as fh:  # complete or not at all
            w = csv.writer(fh, lineterminator="\n")
            w.writerow([c.name for c in TRAJECTORY_COLUMNS])
            for row in zip(t, nu, nu - nu0, rate, strict=False):
                w.writerow([f"{x:.17g}" for x in row])

    def to_pandas(self, samples: bool | None = None):
        """The run as a :class:`pandas.DataFrame` indexed by time ``t_s`` (s), with
        ``nu``, ``nu1`` and ``rate_per_s`` (1/s) as :meth:`write_csv` writes them,
        and for the steps the ``branch`` each was integrated on; units and
        descriptions in ``attrs``.  See :mod:`granosc.analysis.frames`.

        Parameters
        ----------
        samples : bool, optional
            The evenly spaced samples (True), every step (False), or by default
            what :meth:`write_csv` writes: the samples if any were taken, else the steps.

        Raises
        ------
        GranoscError
            pandas is not installed (``pip install 'granosc[pandas]'``).
        ParameterError
            ``samples=True`` for a run that took none.

        Examples
        --------
        >>> import granosc
        >>> run = granosc.solve(granosc.scenario_model("fig6").model, nu=0.6007, duration=0.05, samples=50)
        >>> frame = run.to_pandas()
        >>> len(frame), frame.index.name, frame.attrs["units"]["rate_per_s"]
        (50, 't_s', '1/s')
        """
        from .frames import trajectory_frame

        return trajectory_frame(self, samples)
