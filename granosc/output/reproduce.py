"""``granosc reproduce``: the paper's numerical experiments, end to end.

Runs every registered scenario that has an ``[experiment]`` (or the ones
named), and writes into one directory:

* ``<figure>.png``: volume fraction against time, like the paper's figures;
* ``eos_<figure>.png``: the pressure law with its equilibria by stability and
  its law edges, a zoom on the edge the orbits cross (the chain onset), and
  the orbits in the phase plane;
* ``summary.json`` and ``summary.md``: per curve the frequency, amplitude and
  range; every claim with its verdict and the numbers that decide it; the
  assumptions each scenario makes where the paper is silent; and, for an
  experiment with an orbit outside the range where the model describes a
  granular layer (:func:`granosc.analysis.validity.range_warnings`), a warning per
  such curve (in ``summary.json`` a ``warnings`` list, present only then, so
  that the summary of an experiment without one is as before).

The paper's DEM claims
----------------------
A scenario's claim checker cannot decide the paper's claims about its DEM
simulations: the paper gives no DEM numbers.  ``reproduce`` takes, from its
caller, a ``revise_claims`` callable that may settle them against measured
data: given each experiment's result (with the scenario's claims), it returns
the experiment's claims as revised, or None to leave them.  ``granosc
reproduce`` passes :class:`granosc.dem.claims.ReferenceClaims`, which checks
them against the DEM reference data set granosc ships; this layer, below
:mod:`granosc.dem`, never imports it and takes the claims as data.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

from ..analysis.experiment import Claim, ExperimentResult, run_experiment
from ..analysis.validity import experiment_warnings
from ..io.modelfile import load_scenario
from ..plugin import default_registry
from .files import OutputDir, slug, write_text
from .plot import plot_eos, plot_experiment

__all__ = ["reproduce", "Reproduction", "figure_order", "experiment_summary", "summary_markdown"]


@dataclass(frozen=True)
class Reproduction:
    """What ``reproduce`` made: the experiments and the files written.

    Parameters
    ----------
    experiments : tuple of ExperimentResult
        In the paper's order of figures (:func:`figure_order`).
    files : tuple of Path
        Every file written.

    Examples
    --------
    >>> Reproduction(experiments=(), files=()).to_dict()
    {'experiments': [], 'files': []}
    """

    experiments: tuple[ExperimentResult, ...]
    files: tuple[Path, ...]

    def to_dict(self) -> dict:
        """Each experiment's summary (:func:`experiment_summary`) and the
        files' paths, as plain data for JSON.

        Examples
        --------
        >>> from pathlib import Path
        >>> Reproduction(experiments=(), files=(Path("out/summary.md"),)).to_dict()
        {'experiments': [], 'files': ['out/summary.md']}
        """
        return {"experiments": [experiment_summary(e) for e in self.experiments], "files": [str(f) for f in self.files]}


def experiment_summary(result: ExperimentResult) -> dict:
    """``result.to_dict()``, with its ``warnings`` (:class:`~granosc.output.plot.RangeWarning`
    as dicts) when an orbit leaves the range where the model describes a granular layer.

    Parameters
    ----------
    result : granosc.ExperimentResult
        What :func:`granosc.run_experiment` gave.

    Examples
    --------
    >>> import granosc
    >>> from granosc.io.modelfile import loads
    >>> short = loads('[model]\\nextends = "fig6"\\n[experiment]\\nfigure = "k"\\nvary = "linear_contact.K"\\n'
    ...               'values = ["2e4 mg/d"]\\n[solve]\\nduration = "0.05 s"\\n')
    >>> summary = experiment_summary(granosc.run_experiment(short, samples=100))
    >>> summary["vary"], round(float(summary["curves"][0]["frequency_hz"]), 2), "warnings" in summary  # Hz
    ('linear_contact.K', 22.08, False)
    """
    out = result.to_dict()
    warnings = experiment_warnings(result)
    if warnings:
        out["warnings"] = [w.to_dict() for w in warnings]
    return out


def figure_order(figure: str) -> list:
    """Sort key of a figure name, its digits compared as numbers: fig4, fig6,
    fig6_contracted, ..., fig10 (the paper's order, with no list of names).

    Parameters
    ----------
    figure : str
        A figure's name (``[experiment] figure``).

    Examples
    --------
    >>> sorted(["fig10", "fig6_contracted", "fig4", "fig6"], key=figure_order)
    ['fig4', 'fig6', 'fig6_contracted', 'fig10']
    """
    # re.split with a group alternates text and digits, text first, so keys compare part by part
    return [int(part) if i % 2 else part for i, part in enumerate(re.split(r"(\d+)", figure))]


def _verdict(passed) -> str:
    return {True: "PASS", False: "FAIL", None: "not checkable"}[passed]


def summary_markdown(experiments) -> str:
    """The summary as Markdown (``summary.md``): per experiment its
    assumptions, a table of the curves (frequency in Hz, integrated and
    exact, amplitude, range of ``nu``, chain crossings), warnings and claims.

    Parameters
    ----------
    experiments : iterable of ExperimentResult
        In the order to write them.

    Examples
    --------
    >>> import granosc
    >>> from granosc.io.modelfile import loads
    >>> short = loads('[model]\\nextends = "fig6"\\n[experiment]\\nfigure = "k"\\nvary = "linear_contact.K"\\n'
    ...               'values = ["2e4 mg/d"]\\n[solve]\\nduration = "0.05 s"\\n')
    >>> print(summary_markdown([granosc.run_experiment(short, samples=100)]))  # doctest: +ELLIPSIS
    # granosc reproduce: the paper's numerical experiments
    ...
    | curve | f (Hz), integrated | f (Hz), exact | amplitude | ν range | chain crossings |
    |---|---|---|---|---|---|
    | K = 2e4 mg/d | 22.076 | 22.076 | 0.0001635 | 0.60070 to 0.60103 | 2 |
    ...
    """
    lines = ["# granosc reproduce: the paper's numerical experiments", ""]
    for exp in experiments:
        lines += [f"## {exp.figure}: {exp.title}", "", f"Scenario `{exp.scenario}`. {exp.description}", ""]
        if exp.assumptions:
            lines += ["Assumptions where the paper is silent:", ""] + [f"- {a}" for a in exp.assumptions] + [""]
        lines += [
            "| curve | f (Hz), integrated | f (Hz), exact | amplitude | ν range | chain crossings |",
            "|---|---|---|---|---|---|",
        ]
        for c in exp.curves:
            if c.trajectory is None:
                lines.append(f"| {c.label} | failed: {c.error} | | | | |")
                continue
            tr = c.trajectory
            crossings = ", ".join(f"{v}" for v in tr.crossings.values()) or "-"
            lines.append(
                f"| {c.label} | {tr.frequency_hz:.5g} | {c.orbit.frequency_hz:.5g} | {tr.amplitude:.4g} | "
                f"{tr.nu_min:.5f} to {tr.nu_max:.5f} | {crossings} |"
            )
        warnings = experiment_warnings(exp)
        if warnings:
            lines += [
                "",
                "Warnings: orbits outside the range where the model describes a granular layer (the figures shade it):",
                "",
            ]
            lines += [f"- **WARNING**: {w.message}." for w in warnings]
        lines += ["", "Claims:", ""]
        for cl in exp.claims:
            lines.append(f"- **{_verdict(cl.passed)}**: {cl.statement} ({cl.source}). {cl.evidence}")
        lines.append("")
    return "\n".join(lines)


def reproduce(
    out_dir,
    scenarios: list[str] | None = None,
    registry=None,
    samples: int = 1500,
    force: bool = False,
    revise_claims: Callable[[ExperimentResult], Sequence[Claim] | None] | None = None,
) -> Reproduction:
    """Run the experiments and write figures and summaries into ``out_dir``.

    ``out_dir`` is a :class:`~granosc.output.files.OutputDir`: one holding files
    granosc did not write there is refused unless ``force``, and the files an
    earlier run wrote there that this one does not (fewer scenarios) are removed.

    Parameters
    ----------
    out_dir : str or path-like
        The directory to write (made if missing).
    scenarios : list of str, optional
        The scenarios to run (default: every registered one with an
        ``[experiment]``).
    registry : Registry, optional
        Where the scenarios are found (default: the process-wide one).
    samples : int
        Samples per curve for the figures.
    force : bool
        Write into a directory that holds files granosc did not write.
    revise_claims : callable, optional
        Given each experiment's result, its claims as revised (the paper's DEM
        claims settled against measured data: the module's notes), or None to
        keep the scenario's.

    Returns
    -------
    Reproduction

    Raises
    ------
    granosc.ParameterError
        A scenario named has no ``[experiment]``.
    granosc.UnknownNameError
        No scenario has a name given.
    granosc.ParameterError
        ``out_dir`` holds files granosc did not write and ``force`` is not
        given, or is not a directory.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> made = reproduce(pathlib.Path(tempfile.mkdtemp()) / "out", ["fig4"], samples=100)
    >>> [f.name for f in made.files]
    ['fig4.png', 'eos_fig4.png', 'summary.json', 'summary.md']
    """
    registry = default_registry(registry)
    out = OutputDir(out_dir, force=force)
    out.check()  # before the experiments run: a refusal should not cost their time
    names = scenarios or [sc.name for sc in registry.scenarios()]
    results, files = [], []
    for name in names:
        sc = registry.scenario(name)
        mf = load_scenario(name, registry=registry)
        if mf.experiment is None:
            if scenarios:
                from ..errors import ParameterError

                raise ParameterError(f"scenario {name!r} has no [experiment] table")
            continue
        result = run_experiment(mf, sc.claims, samples=samples)
        revised = revise_claims(result) if revise_claims is not None else None
        if revised is not None:
            result = replace(result, claims=tuple(revised))
        results.append(result)
    for result in results:  # after every experiment ran: an interrupt before leaves the directory as it was
        figure = slug(result.figure, "figure")
        files.append(plot_experiment(result, out.file(f"{figure}.png")))
        files.append(plot_eos(result, out.file(f"eos_{figure}.png")))
    results.sort(key=lambda r: figure_order(r.figure))
    summary = {"experiments": [experiment_summary(r) for r in results]}
    files.append(write_text(out.file("summary.json"), json.dumps(summary, indent=2, allow_nan=False)))
    files.append(write_text(out.file("summary.md"), summary_markdown(results)))
    out.finish(prune=True)
    return Reproduction(experiments=tuple(results), files=tuple(files))
