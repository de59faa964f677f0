"""The columns of granosc's tabular results: each one's name, SI unit and description, in one place.

A sweep's CSV header (:data:`granosc.analysis.sweep.RESULT_COLUMNS`), a
bifurcation diagram's and a trajectory's CSV headers, and the attributes of
their pandas and xarray faces (:mod:`granosc.analysis.frames`) all read their
columns from these tables, so that a column's name, unit and meaning are
written once.  The swept quantities' own units and descriptions are the
model's (:class:`granosc.model.Quantity`), not listed here.

A unit is SI as :mod:`granosc.units` writes it (``"Hz"``, ``"1/s"``), ``"1"``
for a dimensionless number, and ``""`` for a text or a flag, which has none.

Examples
--------
>>> [c.name for c in SWEEP_COLUMNS][:3]
['kind', 'orbit', 'frequency_hz']
>>> column("frequency_hz").unit, column("t_s", TRAJECTORY_COLUMNS).unit
('Hz', 's')
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import unknown_name

__all__ = [
    "Column",
    "SWEEP_COLUMNS",
    "BIFURCATION_COLUMNS",
    "FOLD_COLUMNS",
    "TRAJECTORY_COLUMNS",
    "TRAJECTORY_BRANCH",
    "DTYPES",
    "column",
]

#: The kinds of values a column holds.
DTYPES = ("float64", "int64", "bool", "category", "str")
"""What a :class:`Column` holds: ``float64`` numbers (NaN where there is no
value), ``int64`` counts, ``bool`` flags, ``category`` texts from a fixed set
(an orbit's or an equilibrium's kind), ``str`` free texts (a failure's reason).

Examples
--------
>>> "category" in DTYPES
True
"""


@dataclass(frozen=True)
class Column:
    """One column of a tabular result.

    Parameters
    ----------
    name : str
        As in the CSV header (``"frequency_hz"``), and the variable's name in a
        DataFrame or Dataset.
    unit : str
        Its SI unit (``"Hz"``; ``"1"`` dimensionless; ``""`` for a text or a flag).
    description : str
        What it is, in a phrase (``long_name`` in a Dataset's attributes).
    dtype : str
        One of :data:`DTYPES`.

    Examples
    --------
    >>> Column("period_s", "s", "period of the orbit", "float64").unit
    's'
    """

    name: str
    unit: str
    description: str
    dtype: str = "float64"


#: The result columns of a sweep, after the swept values, in the CSV header's order.
SWEEP_COLUMNS: tuple[Column, ...] = (
    Column(
        "kind",
        "",
        "what the orbit does: periodic, separatrix (reaches a saddle), unbounded (leaves the "
        "physical range), equilibrium (starts at rest on one), or failed (not computed: see error)",
        "category",
    ),
    Column(
        "orbit",
        "",
        "the orbit's regime: centre orbit (about one centre), over the saddle (about both wells), "
        "near separatrix, separatrix, equilibrium, unbounded, or failed",
        "category",
    ),
    Column("frequency_hz", "Hz", "frequency of the orbit, 1/period (NaN where it has none)"),
    Column("period_s", "s", "period of the orbit (NaN where it has none)"),
    Column("amplitude", "1", "half the range of the volume fraction nu over the orbit"),
    Column("nu_min", "1", "lowest volume fraction of the orbit (a turning point)"),
    Column("nu_max", "1", "highest volume fraction of the orbit (a turning point)"),
    Column("near_separatrix", "", "a turning point close to a saddle: the period is sensitive to the start", "bool"),
    Column("equilibria", "1", "number of equilibria of the model at the point (-1 where unknown)", "int64"),
    Column("error", "", "why the point failed (empty where it did not)", "str"),
)
"""The result columns of a sweep (:class:`granosc.analysis.sweep.SweepResult`),
after the swept values: name, SI unit, description, dtype.

Examples
--------
>>> [(c.name, c.unit) for c in SWEEP_COLUMNS if c.unit not in ("", "1")]
[('frequency_hz', 'Hz'), ('period_s', 's')]
"""

#: One row per equilibrium and value of a bifurcation diagram, after the value varied.
BIFURCATION_COLUMNS: tuple[Column, ...] = (
    Column("nu", "1", "volume fraction of the equilibrium"),
    Column(
        "kind",
        "",
        "linear stability of the equilibrium: centre (dp1/dnu > 0), saddle (dp1/dnu < 0), "
        "degenerate (a double root: a fold) or boundary (on a law's domain edge)",
        "category",
    ),
    Column("dp1_dnu_Pa", "Pa", "slope dp1/dnu of the pressure perturbation p1 at the equilibrium"),
)
"""The columns of a bifurcation diagram's rows (:meth:`granosc.analysis.bifurcation.Bifurcation.write_csv`),
after the value of the quantity varied.

Examples
--------
>>> [c.name for c in BIFURCATION_COLUMNS]
['nu', 'kind', 'dp1_dnu_Pa']
"""

#: The folds of a bifurcation diagram (:class:`granosc.analysis.bifurcation.Fold`).
FOLD_COLUMNS: tuple[Column, ...] = (
    Column("fold_value", "", "value of the quantity varied at the fold (in its SI unit)"),
    Column("fold_nu", "1", "volume fraction of the fold"),
    Column(
        "fold_kind",
        "",
        "fold (a centre and a saddle meet and vanish) or exchange (two equilibria cross and swap stability)",
        "category",
    ),
)
"""The folds of a bifurcation diagram as columns (``fold_value`` takes the unit of the quantity varied).

Examples
--------
>>> [c.name for c in FOLD_COLUMNS]
['fold_value', 'fold_nu', 'fold_kind']
"""

#: The rows of an integrated orbit (:meth:`granosc.analysis.trajectory.Trajectory.write_csv`).
TRAJECTORY_COLUMNS: tuple[Column, ...] = (
    Column("t_s", "s", "time"),
    Column("nu", "1", "volume fraction"),
    Column("nu1", "1", "departure nu - nu0 of the volume fraction from the steady state"),
    Column("rate_per_s", "1/s", "rate of change d nu/dt of the volume fraction"),
)
"""The columns of an integrated orbit's rows (its CSV header).

Examples
--------
>>> [c.name for c in TRAJECTORY_COLUMNS]
['t_s', 'nu', 'nu1', 'rate_per_s']
"""

#: The branch each step of an integrated orbit was integrated on (steps only, not samples).
TRAJECTORY_BRANCH = Column("branch", "1", "index of the branch the step was integrated on (-1 at the start)", "int64")
"""The column of a trajectory's steps that its samples do not have.

Examples
--------
>>> TRAJECTORY_BRANCH.dtype
'int64'
"""


def column(name: str, table: tuple[Column, ...] = SWEEP_COLUMNS) -> Column:
    """The column called ``name`` in ``table``.

    Parameters
    ----------
    name : str
        A column's name (``"frequency_hz"``).
    table : tuple of Column
        :data:`SWEEP_COLUMNS` (default), :data:`BIFURCATION_COLUMNS`,
        :data:`FOLD_COLUMNS` or :data:`TRAJECTORY_COLUMNS`.

    Raises
    ------
    granosc.UnknownNameError
        No such column in the table.

    Examples
    --------
    >>> column("period_s").description
    'period of the orbit (NaN where it has none)'
    >>> column("frequency")
    Traceback (most recent call last):
    ...
    granosc.errors.UnknownNameError: unknown column 'frequency' (did you mean 'frequency_hz'?); known: ...
    """
    for c in table:
        if c.name == name:
            return c
    raise unknown_name("column", name, [c.name for c in table])
