"""Result objects: frozen dataclasses with JSON, text, LaTeX and HTML faces."""

from __future__ import annotations

import html
import math
import re
import textwrap
from dataclasses import dataclass, field
from typing import Any

import sympy as sp

from ..display import (
    WRAP_WIDTH,
    Form,
    as_form,
    as_width,
    elided_text,
    html_math,
    number_latex,
    quantity_latex,
    rewrite,
    too_large,
    unit_latex,
    value_latex,
)
from ..kinds import Kind

__all__ = [
    "Equilibrium",
    "EquilibriumKind",
    "DomainEdge",
    "EquilibriumAnalysis",
    "EquilibriumDisplay",
    "UNITS",
    "DISPLAY_STYLE",
    "TEXT_WIDTH",
    "jsonable",
]


class EquilibriumKind(Kind):
    """The linear stability of an equilibrium.

    Examples
    --------
    >>> EquilibriumKind("centre") is EquilibriumKind.CENTRE, str(EquilibriumKind.SADDLE)
    (True, 'saddle')
    """

    #: ``dp1/dnu > 0``: oscillations about it (Lyapunov stable).
    CENTRE = "centre"
    #: ``dp1/dnu < 0``: unstable.
    SADDLE = "saddle"
    #: ``dp1/dnu = 0``: a fold (double root).
    DEGENERATE = "degenerate"
    #: On a law's domain edge, where ``p1`` has a kink or a jump.
    BOUNDARY = "boundary"
    #: Symbolic mode: the sign of ``dp1/dnu`` is not decided.
    UNDETERMINED = "undetermined"


def jsonable(x: Any) -> Any:
    """``x`` as plain JSON data (sympy numbers to floats, symbols to strings).

    NaN becomes ``None`` (no value), infinities ``"inf"``/``"-inf"``, complex
    numbers ``{"re", "im"}``; containers are converted throughout.

    Parameters
    ----------
    x : object
        A number, sympy expression, string, list, tuple or dict of those.

    Examples
    --------
    >>> import sympy as sp
    >>> jsonable({"T": float("nan"), "lambda": 1j, "K": sp.Symbol("K"), "nu": sp.Rational(3, 5)})
    {'T': None, 'lambda': {'re': 0.0, 'im': 1.0}, 'K': 'K', 'nu': 0.6}
    """
    if x is None or isinstance(x, (bool, str, int)):
        return x
    if isinstance(x, float):
        if math.isnan(x):
            return None  # JSON has no NaN: "no value"
        return x if math.isfinite(x) else ("inf" if x > 0 else "-inf")
    if isinstance(x, complex):
        return {"re": x.real, "im": x.imag}
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, sp.Basic):
        if not x.free_symbols:
            try:
                c = complex(x)
            except TypeError:
                return str(x)
            return jsonable(c.real if c.imag == 0 else c)
        return str(x)
    return str(x)


def _num(x: Any, fmt: str = ".6g") -> str:
    if x is None:
        return "-"
    if isinstance(x, complex):
        if x.imag == 0:
            return format(x.real, fmt)
        if x.real == 0:
            return f"{x.imag:+{fmt}}i"
        return f"{x.real:{fmt}}{x.imag:+{fmt}}i"
    if isinstance(x, (int, float)):
        return format(x, fmt)
    return str(x)


#: The SI unit of each quantity of an :class:`Equilibrium`, for every face
#: that shows one with its unit.
UNITS: dict[str, str] = {
    "nu": "1",
    "nu1": "1",
    "slope": "Pa",
    "omega_squared": "1/s^2",
    "eigenvalues": "1/s",
    "omega": "rad/s",
    "frequency_hz": "Hz",
    "growth_rate": "1/s",
}
"""The SI unit of each quantity of an :class:`Equilibrium` (``"1"``: dimensionless).

Examples
--------
>>> UNITS["omega_squared"], UNITS["frequency_hz"]
('1/s^2', 'Hz')
"""

#: What each mathematical cell of the HTML table starts with: MathJax sets
#: inline mathematics in text style, where a fraction is too small to read.
DISPLAY_STYLE = "\\displaystyle "
"""The prefix of every mathematical cell of the HTML table (display style).

Examples
--------
>>> DISPLAY_STYLE
'\\\\displaystyle '
"""

#: Characters per line of the plain-text face of a symbolic analysis (a
#: terminal's width, with room for the indent).
TEXT_WIDTH = 100
"""Characters per line of a symbolic analysis as text.

Examples
--------
>>> TEXT_WIDTH
100
"""


def _pm(values: tuple | list) -> Any | None:
    """The ``a`` of a pair ``(a, -a)`` of eigenvalues (written ``±a``), else None."""
    if len(values) == 2 and values[1] == -values[0] and values[0] != 0:
        return values[0]
    return None


def _eigen_latex(values: tuple | list, form: Form, width: int) -> str:
    if not values:
        return value_latex(None)
    a = _pm(values)
    if a is not None:
        return "\\pm " + value_latex(a, form, width=width)
    return ",\\ ".join(value_latex(v, form, width=width) for v in values)


def _eigen_text(values: tuple | list, form: Form) -> str:
    a = _pm(values)
    if a is not None:
        return "±" + _expr_text(a, form)
    return ", ".join(_expr_text(v, form) for v in values)


def _expr_text(x: Any, form: Form) -> str:
    """A value as plain text: a number to 6 digits, an expression in ``form``
    as sympy writes it (Python syntax, to paste back into sympy)."""
    if too_large(x):
        return elided_text(x)
    if isinstance(x, sp.Basic) and x.free_symbols:
        return sp.sstr(rewrite(x, form))
    if isinstance(x, sp.Basic):
        c = complex(x)
        x = c.real if c.imag == 0 else c
    return _num(x)


def _branch_condition_latex(e: Equilibrium) -> str:
    """Where a symbolic root holds, ``lo \\le \\nu < hi``: the analysis states
    it as text about the root (``"0 < nu_a < 1"``); in the table's row the
    root is that row's ``\\nu``.  Other conditions (a case of the steady
    state, a symbolic edge) are written from :attr:`Equilibrium.holds`, in
    ``\\nu`` and the parameters."""
    if e.condition is None:
        return value_latex(None)
    m = re.fullmatch(r"(\S+) (<=|<) (.+) < (\S+)", e.condition)
    if m is not None and m.group(3) == str(e.nu):
        try:
            lo, hi = float(m.group(1)), float(m.group(4))
        except ValueError:
            pass
        else:
            op = "\\le" if m.group(2) == "<=" else "<"
            return f"{number_latex(lo)} {op} \\nu < {number_latex(hi)}"
    if e.holds is not None:
        if too_large(e.holds):
            return "\\text{" + elided_text(e.holds).replace("_", "\\_") + "}"
        return sp.latex(e.holds)
    return value_latex(e.condition)


@dataclass(frozen=True)
class Equilibrium:
    """An equilibrium of the oscillator, ``p1(nu) = 0``, and its linear stability.

    Parameters
    ----------
    nu : float or sympy expression
        Volume fraction.
    nu1 : float or sympy expression
        ``nu - nu0``.
    kind : str
        ``centre`` (``p1' > 0``), ``saddle`` (``p1' < 0``), ``degenerate``
        (``p1' = 0``, a fold), ``boundary`` (on a law's domain edge, where
        ``p1`` has a kink or jump) or ``undetermined`` (symbolic, sign unknown).
    branch : str
        The laws active there, joined by ``+``.
    slope : float or expression
        ``dp1/dnu`` in Pa (below/above for a boundary: see ``one_sided``).
    omega_squared : float or expression
        ``p1'/(rho_s H0^2)`` in 1/s^2; the Jacobian's eigenvalues are
        ``±sqrt(-omega_squared)``.
    eigenvalues : tuple
        Of the Jacobian of ``(nu1, w)``, in 1/s.
    omega : float or expression or None
        Linear angular frequency of a centre, rad/s.
    frequency_hz : float or None
        ``omega/(2 pi)``, Hz.
    frequency_reduced : float or None
        The frequency in units of ``sqrt(g/d)``.
    growth_rate : float or None
        e-folding rate of a saddle, 1/s.
    multiplicity : int
        Root multiplicity (2 at a fold).
    edge : str or None
        ``"<law> lower edge"`` for a boundary equilibrium.
    one_sided : dict or None
        For a boundary: slope and eigenvalues below and above the edge.
    condition : str or None
        Symbolic mode: what must hold for the root to lie on its branch.
    holds : sympy boolean or None
        Symbolic mode: the same as a sympy condition in ``nu`` (this
        equilibrium's) and the parameters, for the display and for ``subs``.

    Examples
    --------
    >>> import granosc
    >>> centre = granosc.scenario_model("fig6").model.equilibria().equilibria[0]
    >>> centre.nu, str(centre.kind), centre.branch, round(centre.frequency_hz, 4)  # Hz
    (0.566, 'centre', 'cubic', 8.7184)
    """

    nu: Any
    nu1: Any
    kind: EquilibriumKind
    branch: str
    slope: Any
    omega_squared: Any
    eigenvalues: tuple
    omega: Any = None
    frequency_hz: Any = None
    frequency_reduced: Any = None
    growth_rate: Any = None
    multiplicity: int = 1
    edge: str | None = None
    one_sided: dict | None = None
    condition: str | None = None
    holds: Any = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "kind", EquilibriumKind(self.kind))

    @property
    def stable(self) -> bool | None:
        """Linear (Lyapunov) stability: centres yes, saddles no.

        A boundary equilibrium is stable when ``p1`` rises on both sides;
        ``None`` where it cannot be decided (degenerate, symbolic).

        Examples
        --------
        >>> import granosc
        >>> [e.stable for e in granosc.scenario_model("fig6").model.equilibria().equilibria]
        [True, False, True]
        """
        if self.kind == "centre":
            return True
        if self.kind == "saddle":
            return False
        if self.kind == "boundary" and self.one_sided:
            below, above = self.one_sided["below"]["slope"], self.one_sided["above"]["slope"]
            if isinstance(below, float) and isinstance(above, float):
                return below > 0 and above > 0
        return None

    def to_dict(self) -> dict[str, Any]:
        """The equilibrium as plain data for JSON (SI, symbolic values as
        text), with ``stable``.

        Examples
        --------
        >>> import granosc
        >>> saddle = granosc.scenario_model("fig6").model.equilibria().saddles[0]
        >>> d = saddle.to_dict()
        >>> d["kind"], d["stable"], round(d["growth_rate"], 2)  # 1/s
        ('saddle', False, 44.62)
        """
        return jsonable(
            {
                "nu": self.nu,
                "nu1": self.nu1,
                "kind": self.kind,
                "branch": self.branch,
                "slope": self.slope,
                "omega_squared": self.omega_squared,
                "eigenvalues": list(self.eigenvalues),
                "omega": self.omega,
                "frequency_hz": self.frequency_hz,
                "frequency_reduced": self.frequency_reduced,
                "growth_rate": self.growth_rate,
                "multiplicity": self.multiplicity,
                "stable": self.stable,
                "edge": self.edge,
                "one_sided": self.one_sided,
                "condition": self.condition,
            }
        )

    def latex(self, form: Form | str = Form.FACTOR, width: int = WRAP_WIDTH) -> str:
        """``\\nu = 0.6\\ (\\text{saddle}),\\quad \\omega^2 = -1990.62\\ \\mathrm{s^{-2}}``:
        LaTeX (no ``$``) with symbolic values in ``form`` (``"factor"``,
        ``"expand"``, ``"simplify"``), wrapped past ``width`` symbols a line.

        Parameters
        ----------
        form : Form or str
            How symbolic values are written.
        width : int
            Symbols shown per line (:data:`granosc.display.WRAP_WIDTH` by default).

        Raises
        ------
        granosc.ParameterError
            An unknown form or a width too small.

        Examples
        --------
        >>> import granosc
        >>> print(granosc.scenario_model("fig6").model.equilibria().equilibria[0].latex())
        \\nu = 0.566\\ (\\text{centre}),\\quad \\omega^2 = 3000.79\\ \\mathrm{s^{-2}}
        """
        form, width = as_form(form), as_width(width)
        nu = quantity_latex("\\nu", self.nu, UNITS["nu"], form, width=width)
        w2 = quantity_latex("\\omega^2", self.omega_squared, UNITS["omega_squared"], form, width=width)
        return f"{nu}\\ (\\text{{{self.kind}}}),\\quad {w2}"

    def _repr_latex_(self) -> str:
        return "$" + self.latex() + "$"


@dataclass(frozen=True)
class DomainEdge:
    """An edge of a law's domain inside the physical range.

    ``p1_below`` and ``p1_above`` are the limits of ``p1`` (Pa) from either
    side; they differ where a law switches on with a jump.

    Parameters
    ----------
    nu : float
        Where the edge is, a volume fraction.
    law : str
        The label of the law whose edge it is.
    side : str
        ``"lower"`` or ``"upper"``: which edge of that law's domain.
    p1_below, p1_above : float
        The limits of ``p1`` from below and above, Pa.

    Examples
    --------
    >>> import granosc
    >>> edge = granosc.scenario_model("fig6").model.equilibria().edges[0]
    >>> edge.nu, edge.law, edge.side, round(edge.p1_below, 3)  # Pa
    (0.600933520587, 'linear_contact', 'lower', -1.205)
    """

    nu: float
    law: str
    side: str
    p1_below: float
    p1_above: float

    @property
    def continuous(self) -> bool:
        """Whether ``p1`` has no jump at the edge (the limits agree to 1e-9 relative).

        Examples
        --------
        >>> DomainEdge(0.6, "chains", "lower", -1.2, -1.2).continuous, DomainEdge(0.6, "wall", "lower", 0.0, 5.0).continuous
        (True, False)
        """  # noqa: E501 (doctest output is one line, as printed)
        scale = max(abs(self.p1_below), abs(self.p1_above), 1e-300)
        return abs(self.p1_below - self.p1_above) <= 1e-9 * scale

    def to_dict(self) -> dict[str, Any]:
        """The edge as plain data for JSON, with ``continuous``.

        Examples
        --------
        >>> DomainEdge(0.6, "chains", "lower", -1.2, -1.2).to_dict()
        {'nu': 0.6, 'law': 'chains', 'side': 'lower', 'p1_below': -1.2, 'p1_above': -1.2, 'continuous': True}
        """
        return jsonable(
            {
                "nu": self.nu,
                "law": self.law,
                "side": self.side,
                "p1_below": self.p1_below,
                "p1_above": self.p1_above,
                "continuous": self.continuous,
            }
        )


@dataclass(frozen=True)
class EquilibriumAnalysis:
    """All equilibria of a model in its physical range, with their stability.

    Made by :meth:`granosc.Model.equilibria`; ``str()`` is the text table,
    a notebook shows an HTML table.

    Parameters
    ----------
    equilibria : tuple of Equilibrium
        In order of volume fraction (numeric mode).
    edges : tuple of DomainEdge
        The laws' domain edges inside the range.
    branches : tuple of dict
        ``{"lower", "upper", "laws"}`` of each smooth branch.
    mode : str
        ``numeric`` or ``symbolic``.
    model : dict
        The model's description (laws, constants).
    incomplete : tuple of str
        What a symbolic analysis cut short by its time budget did not solve
        (a branch, a case of it); empty when the analysis is complete.

    Examples
    --------
    >>> import granosc
    >>> print(granosc.scenario_model("fig6").model.equilibria())  # doctest: +NORMALIZE_WHITESPACE
    nu        nu1         kind    branch                eigenvalues (1/s)  omega (rad/s)  f (Hz)  f (sqrt(g/d))
    --------  ----------  ------  --------------------  -----------------  -------------  ------  -------------
    0.566000  -3.400e-02  centre  cubic                 +54.78i, -54.78i   54.779         8.7184  0.05567
    0.600000  +0.000e+00  saddle  cubic                 44.62, -44.62      -              -       -
    0.600935  +9.350e-04  centre  cubic+linear_contact  +1140i, -1140i     1139.6         181.37  1.158
    """

    equilibria: tuple[Equilibrium, ...]
    edges: tuple[DomainEdge, ...] = ()
    branches: tuple[dict, ...] = ()
    mode: str = "numeric"
    model: dict = field(default_factory=dict)
    incomplete: tuple[str, ...] = ()

    def of_kind(self, kind: str) -> tuple[Equilibrium, ...]:
        """The equilibria of one kind, in order of ``nu``.

        Parameters
        ----------
        kind : EquilibriumKind or str
            ``"centre"``, ``"saddle"``, ``"degenerate"``, ``"boundary"`` or
            ``"undetermined"``.

        Examples
        --------
        >>> import granosc
        >>> [e.nu for e in granosc.scenario_model("fig6").model.equilibria().of_kind("saddle")]
        [0.6]
        """
        return tuple(e for e in self.equilibria if e.kind == kind)

    @property
    def centres(self) -> tuple[Equilibrium, ...]:
        """The centres (``dp1/dnu > 0``), in order of ``nu``.

        Examples
        --------
        >>> import granosc
        >>> [round(e.nu, 6) for e in granosc.scenario_model("fig6").model.equilibria().centres]
        [0.566, 0.600935]
        """
        return self.of_kind("centre")

    @property
    def saddles(self) -> tuple[Equilibrium, ...]:
        """The saddles (``dp1/dnu < 0``), in order of ``nu``.

        Examples
        --------
        >>> import granosc
        >>> [e.nu for e in granosc.scenario_model("fig6").model.equilibria().saddles]
        [0.6]
        """
        return self.of_kind("saddle")

    def nearest(self, nu: float) -> Equilibrium:
        """The equilibrium closest to ``nu`` (numeric mode).

        Parameters
        ----------
        nu : float
            A volume fraction.

        Examples
        --------
        >>> import granosc
        >>> str(granosc.scenario_model("fig6").model.equilibria().nearest(0.59).kind)
        'saddle'

        Raises
        ------
        AnalysisError
            The analysis has no equilibria, or its volume fractions are not
            numbers (a symbolic analysis: give the symbols values first,
            ``model.with_parameter(name, value).equilibria()``).
        """
        from ..errors import AnalysisError

        if not self.equilibria:
            raise AnalysisError(f"nearest({nu!r}): this analysis has no equilibria in the physical range")
        symbolic = [e for e in self.equilibria if getattr(sp.sympify(e.nu), "free_symbols", set())]
        if symbolic:
            names = sorted({str(s) for e in symbolic for s in sp.sympify(e.nu).free_symbols})
            raise AnalysisError(
                f"nearest({nu!r}) needs numeric equilibria: this analysis is {self.mode}, its "
                f"equilibria depend on {', '.join(names)}; give them values first "
                "(model.with_parameter(name, value).equilibria())"
            )
        return min(self.equilibria, key=lambda e: abs(float(e.nu) - nu))

    def to_dict(self) -> dict[str, Any]:
        """The analysis as plain data for JSON (``granosc analyze --json``).

        Examples
        --------
        >>> import granosc
        >>> d = granosc.scenario_model("fig6").model.equilibria().to_dict()
        >>> list(d), d["mode"], len(d["equilibria"])
        (['mode', 'model', 'equilibria', 'edges', 'branches'], 'numeric', 3)
        """
        return {
            "mode": self.mode,
            "model": jsonable(self.model),
            "equilibria": [e.to_dict() for e in self.equilibria],
            "edges": [e.to_dict() for e in self.edges],
            "branches": jsonable(list(self.branches)),
            **({"incomplete": list(self.incomplete)} if self.incomplete else {}),
        }

    def display(self, form: Form | str = Form.FACTOR, width: int = WRAP_WIDTH) -> EquilibriumDisplay:
        """The analysis as a notebook shows it, with its symbolic values
        written in ``form``: ``"factor"`` (the default, products of factors),
        ``"expand"`` (sums of monomials) or ``"simplify"`` (sympy's shortest);
        an expression that shows more than ``width`` symbols is broken
        over lines.  The notebook shows the result; ``str()`` of it is the
        plain-text table in the same form.

        Parameters
        ----------
        form : Form or str
            ``"factor"``, ``"expand"`` or ``"simplify"``.
        width : int
            Symbols shown per line before an expression is broken.

        Raises
        ------
        ParameterError
            For an unknown form or a width below the narrowest accepted.

        Examples
        --------
        >>> import granosc
        >>> fig6 = granosc.scenario_model("fig6").model
        >>> c1 = fig6.with_laws(granosc.law("cubic", nu_a=0.566, nu_b=0.6, nu_c=0.667, symbolic=True))  # C1 left symbolic
        >>> shown = c1.equilibria().display("expand")
        >>> shown.form, shown.symbolic
        ('expand', True)
        """  # noqa: E501 (doctest output is one line, as printed)
        return EquilibriumDisplay(self, as_form(form), as_width(width))

    def table(self, form: Form | str = Form.FACTOR) -> str:
        """The equilibria as plain text: in numeric mode a table, one row each;
        in symbolic mode one block each, its values in ``form`` and wrapped at
        :data:`TEXT_WIDTH` characters.

        Parameters
        ----------
        form : Form or str
            ``"factor"``, ``"expand"`` or ``"simplify"`` (symbolic mode).

        Examples
        --------
        >>> import granosc
        >>> print(granosc.scenario_model("fig6").model.equilibria().table().splitlines()[2])
        0.566000  -3.400e-02  centre  cubic                 +54.78i, -54.78i   54.779         8.7184  0.05567
        """
        return self.display(form).text()

    def __str__(self) -> str:
        return self.table()

    def _repr_pretty_(self, p: Any, cycle: bool) -> None:
        # IPython's text/plain (a front end without HTML, a terminal): the
        # table, not the dataclass's repr of every field
        p.text(self.table())

    def _repr_html_(self) -> str:
        return self.display()._repr_html_()

    def _repr_latex_(self) -> str:
        return self.display()._repr_latex_()


@dataclass(frozen=True)
class EquilibriumDisplay:
    """An :class:`EquilibriumAnalysis` as a notebook shows it: an HTML table
    whose mathematics MathJax typesets (``$...$``), LaTeX, or plain text
    (``str()``); made by :meth:`EquilibriumAnalysis.display`.

    Parameters
    ----------
    analysis : EquilibriumAnalysis
        What is shown.
    form : Form
        How symbolic values are written (``factor``, ``expand``, ``simplify``).
    width : int
        Symbols shown per line before an expression is broken.

    Examples
    --------
    >>> import granosc
    >>> shown = granosc.scenario_model("fig6").model.equilibria().display()
    >>> shown._repr_html_().splitlines()[:2]
    ['<table>', '<caption>3 equilibria, numeric</caption>']
    """

    analysis: EquilibriumAnalysis
    form: Form = Form.FACTOR
    width: int = WRAP_WIDTH

    def __post_init__(self) -> None:
        object.__setattr__(self, "form", as_form(self.form))
        object.__setattr__(self, "width", as_width(self.width))

    @property
    def symbolic(self) -> bool:
        """Whether the analysis shown is symbolic.

        Examples
        --------
        >>> import granosc
        >>> granosc.scenario_model("fig6").model.equilibria().display().symbolic
        False
        """
        return self.analysis.mode == "symbolic"

    def _value(self, x: Any) -> str:
        return value_latex(x, self.form, width=self.width)

    def _eigenvalues(self, e: Equilibrium) -> str:
        if e.kind == "boundary" and e.one_sided:
            below, above = (
                _eigen_latex(e.one_sided[side]["eigenvalues"], self.form, self.width) for side in ("below", "above")
            )
            return f"\\text{{below }} {below};\\ \\text{{above }} {above}"
        return _eigen_latex(e.eigenvalues, self.form, self.width)

    def columns(self) -> list[tuple[str, str, str]]:
        """``(html header, LaTeX header, field)`` of each column; ``field`` is
        an :class:`Equilibrium` attribute, or ``"eigenvalues"``/``"condition"``.

        Examples
        --------
        >>> import granosc
        >>> [field for _, _, field in granosc.scenario_model("fig6").model.equilibria().display().columns()]
        ['nu', 'nu1', 'kind', 'branch', 'omega_squared', 'eigenvalues', 'frequency_hz']
        """
        s2, s1, hz = (unit_latex(UNITS[k]) for k in ("omega_squared", "eigenvalues", "frequency_hz"))
        cols = [
            (html_math("\\nu"), "\\nu", "nu"),
            (html_math("\\nu_1"), "\\nu_1", "nu1"),
            ("kind", "\\text{kind}", "kind"),
            ("branch", "\\text{branch}", "branch"),
            (html_math("\\omega^2") + " (" + html_math(s2) + ")", "\\omega^2\\ [" + s2 + "]", "omega_squared"),
            ("eigenvalues (" + html_math(s1) + ")", "\\lambda\\ [" + s1 + "]", "eigenvalues"),
            (html_math("f") + " (" + html_math(hz) + ")", "f\\ [" + hz + "]", "frequency_hz"),
        ]
        if any(e.condition for e in self.analysis.equilibria):
            cols.append(("holds for", "\\text{holds for}", "condition"))
        return cols

    def _cell(self, e: Equilibrium, name: str) -> tuple[bool, str]:
        """``(is_math, content)`` of one cell: LaTeX, or text for kind and branch."""
        if name == "kind":
            return False, e.kind + (f" ({e.edge})" if e.edge else "")
        if name == "branch":
            return False, e.branch
        if name == "eigenvalues":
            return True, self._eigenvalues(e)
        if name == "condition":
            return True, _branch_condition_latex(e)
        return True, self._value(getattr(e, name))

    def _caption(self) -> str:
        n = len(self.analysis.equilibria)
        what = f"{n} equilibri{'um' if n == 1 else 'a'}"
        return (f"{what}, symbolic, in {self.form} form" if self.symbolic else f"{what}, numeric") + self._unsolved()

    def _unsolved(self) -> str:
        """What a symbolic analysis cut short did not solve, said wherever it is shown."""
        done = self.analysis.incomplete
        return f" (incomplete: not solved within the time budget: {'; '.join(done)})" if done else ""

    def _repr_html_(self) -> str:
        eqs = self.analysis.equilibria
        if not eqs:
            return f"<p>{html.escape('no equilibrium in the physical range' + self._unsolved())}</p>"
        cols = self.columns()
        # one cell to a line of the source, one line of an expression to a
        # line of the source: nothing is wider than the wrap width by much
        lines = [
            "<table>",
            f"<caption>{html.escape(self._caption())}</caption>",
            "<thead><tr>",
            *(f"<th>{h}</th>" for h, _, _ in cols),
            "</tr></thead>",
            "<tbody>",
        ]
        for e in eqs:
            lines.append("<tr>")
            for _, _, name in cols:
                is_math, content = self._cell(e, name)
                # display style: a fraction in a cell as large as in a formula of its own
                lines.append(
                    '<td style="text-align:left">'
                    + (html_math(DISPLAY_STYLE + content) if is_math else html.escape(content))
                    + "</td>"
                )
            lines.append("</tr>")
        lines += ["</tbody>", "</table>"]
        return "\n".join(lines)

    def _repr_latex_(self) -> str:
        eqs = self.analysis.equilibria
        if not eqs:
            return "$\\text{no equilibrium in the physical range" + self._unsolved().replace("_", "\\_") + "}$"
        cols = self.columns()
        rows = [" & ".join(tex for _, tex, _ in cols) + " \\\\ \\hline"]
        for e in eqs:
            cells = []
            for _, _, name in cols:
                is_math, content = self._cell(e, name)
                cells.append(content if is_math else "\\text{" + content.replace("_", "\\_") + "}")
            rows.append(" &\n".join(cells) + " \\\\")
        return "$$\n\\begin{array}{" + "l" * len(cols) + "}\n" + "\n".join(rows) + "\n\\end{array}\n$$"

    def text(self) -> str:
        """The plain-text face: ``EquilibriumAnalysis.table()``.

        Examples
        --------
        >>> import granosc
        >>> fig6 = granosc.scenario_model("fig6").model
        >>> model = fig6.with_laws(granosc.law("cubic", nu_a=0.566, nu_b=0.6, nu_c=0.667, symbolic=True))
        >>> print(model.equilibria().display().text().splitlines()[0])
        3 equilibria, symbolic, in factor form
        """
        if not self.analysis.equilibria:
            return "no equilibrium in the physical range" + self._unsolved()
        if self.symbolic:
            return _symbolic_text(self.analysis, self.form, self._unsolved())
        return _numeric_table(self.analysis) + ("\n" + self._unsolved().strip() if self.analysis.incomplete else "")

    def __str__(self) -> str:
        return self.text()

    def _repr_pretty_(self, p: Any, cycle: bool) -> None:
        p.text(self.text())


def _numeric_table(analysis: EquilibriumAnalysis) -> str:
    """One row to an equilibrium: what ``granosc analyze`` prints."""
    head = ["nu", "nu1", "kind", "branch", "eigenvalues (1/s)", "omega (rad/s)", "f (Hz)", "f (sqrt(g/d))"]
    rows = []
    for e in analysis.equilibria:
        if e.kind == "boundary" and e.one_sided:
            eig = (
                "below "
                + ", ".join(_num(x, ".4g") for x in e.one_sided["below"]["eigenvalues"])
                + "; above "
                + ", ".join(_num(x, ".4g") for x in e.one_sided["above"]["eigenvalues"])
            )
        else:
            eig = ", ".join(_num(x, ".4g") for x in e.eigenvalues)
        rows.append(
            [
                _num(e.nu, ".6f"),
                _num(e.nu1, "+.3e"),
                e.kind + (f" ({e.edge})" if e.edge else ""),
                e.branch,
                eig,
                _num(e.omega, ".5g"),
                _num(e.frequency_hz, ".5g"),
                _num(e.frequency_reduced, ".4g"),
            ]
        )
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(head)]

    def line(cells):
        return "  ".join(c.ljust(w) for c, w in zip(cells, widths, strict=True)).rstrip()

    return "\n".join([line(head), line(["-" * w for w in widths])] + [line(r) for r in rows])


def _symbolic_text(analysis: EquilibriumAnalysis, form: Form, unsolved: str = "") -> str:
    """One block to an equilibrium, a quantity to a line, each wrapped at
    :data:`TEXT_WIDTH`: symbolic values are too long for the columns of a table."""
    label = 13  # "eigenvalues" and two spaces
    indent = " " * (2 + label)

    def field_line(name: str, value: str, unit: str = "") -> str:
        text = value + (f"  [{unit}]" if unit and unit != "1" else "")
        return textwrap.fill(
            text,
            width=TEXT_WIDTH,
            initial_indent="  " + name.ljust(label),
            subsequent_indent=indent,
            break_long_words=False,
            break_on_hyphens=False,
        )

    n = len(analysis.equilibria)
    out = [
        textwrap.fill(
            f"{n} equilibri{'um' if n == 1 else 'a'}, symbolic, in {form} form{unsolved}",
            width=TEXT_WIDTH,
            break_long_words=False,
            break_on_hyphens=False,
        )
    ]
    for e in analysis.equilibria:
        out += [
            "",
            textwrap.fill(
                "nu = " + _expr_text(e.nu, form),
                width=TEXT_WIDTH,
                subsequent_indent=indent,
                break_long_words=False,
                break_on_hyphens=False,
            ),
        ]
        where = f"{e.kind}, branch {e.branch}" + (f", holds for {e.condition}" if e.condition else "")
        out.append(field_line("kind", where))
        out.append(field_line("nu1", _expr_text(e.nu1, form)))
        out.append(field_line("omega^2", _expr_text(e.omega_squared, form), UNITS["omega_squared"]))
        out.append(field_line("eigenvalues", _eigen_text(e.eigenvalues, form), UNITS["eigenvalues"]))
        if e.frequency_hz is not None:
            out.append(field_line("f", _expr_text(e.frequency_hz, form), UNITS["frequency_hz"]))
    return "\n".join(out)
