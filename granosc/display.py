"""LaTeX for notebooks: expressions in the form a reader chooses, wrapped; numbers with units.

The faces that Jupyter shows (``_repr_latex_`` and ``_repr_html_`` of laws,
models and equilibrium analyses) write their mathematics through this module,
so that a symbolic result reads as mathematics and not as Python:

* :func:`latex` writes a sympy expression in a chosen :class:`Form`
  (``factor``, ``expand`` or ``simplify``) and, past :data:`WRAP_WIDTH`
  symbols shown, breaks it over the lines of an ``aligned`` block at
  its top-level sums (a long factor or power is opened up with ``\\Bigl(``
  ... ``\\Bigr)``, which, unlike ``\\left(``, may span lines);
* :func:`number_latex`, :func:`unit_latex` and :func:`quantity_latex` write a
  number with its SI unit (``\\omega^2 = 260127\\ \\mathrm{s^{-2}}``);
* :func:`condition_latex` and :func:`conditional_latex` write where a law
  acts (``p = ... \\quad \\text{for } \\nu \\ge 0.65``);
* :func:`html_math` puts LaTeX between MathJax's ``$`` delimiters, escaped
  for an HTML page; :func:`html_quantities` is a table of named quantities
  with their units (an orbit's period, frequency, ...).

Floating-point numbers inside expressions are shown to :data:`DIGITS`
significant digits: the analysis keeps its own precision, only the display
is rounded.
"""

from __future__ import annotations

import functools
import html
import math
import re
from collections.abc import Iterable
from typing import Any

import sympy as sp
from sympy.printing.latex import LatexPrinter
from sympy.printing.precedence import PRECEDENCE

from .errors import ParameterError
from .kinds import Kind

__all__ = [
    "Form",
    "WRAP_WIDTH",
    "DIGITS",
    "MIN_WIDTH",
    "as_form",
    "as_width",
    "rewrite",
    "latex",
    "number_latex",
    "value_latex",
    "unit_latex",
    "quantity_latex",
    "condition_latex",
    "conditional_latex",
    "with_unit",
    "html_math",
    "html_quantities",
    "shown_width",
    "affordable",
    "SIMPLIFY_MAX_OPS",
    "DISPLAY_MAX_OPS",
    "too_large",
    "elided_text",
]

#: Symbols shown on one line before an expression is broken over several
#: (estimated from its LaTeX: ``\\nu_{a}`` is two, ``\\left(`` one).  40 is
#: a line of one table cell that leaves room for its neighbours on a laptop
#: screen; its LaTeX source is some 80 to 150 characters.
WRAP_WIDTH = 40
"""Symbols shown on one line before an expression is broken (the default ``width``).

Examples
--------
>>> WRAP_WIDTH >= MIN_WIDTH
True
"""

#: Significant digits of a floating-point number on display (the ``.6g`` of
#: the text reports).
DIGITS = 6
"""Significant digits of a float on display.

Examples
--------
>>> number_latex(0.123456789)
'0.123457'
"""

#: The narrowest wrap width accepted: below it every symbol gets a line.
MIN_WIDTH = 10
"""The narrowest ``width`` accepted (:func:`as_width`).

Examples
--------
>>> as_width(MIN_WIDTH)
10
"""


class Form(Kind):
    """How a symbolic expression is written for the reader.

    Examples
    --------
    >>> Form("expand") is Form.EXPAND, [str(f) for f in Form]
    (True, ['factor', 'expand', 'simplify'])
    """

    #: ``sympy.factor``: products of factors, as the analyses state their
    #: results (``C1 T0 (nu_a - nu_b)(nu_a - nu_c)/H0^2``).  The default.
    FACTOR = "factor"
    #: ``sympy.expand``: a sum of monomials.
    EXPAND = "expand"
    #: ``sympy.simplify``: sympy's shortest form.
    SIMPLIFY = "simplify"


def as_form(form: Form | str) -> Form:
    """``form`` as a :class:`Form`; :class:`ParameterError` naming the choices otherwise.

    Parameters
    ----------
    form : Form or str
        ``"factor"``, ``"expand"`` or ``"simplify"``.

    Examples
    --------
    >>> as_form("expand")
    'expand'
    >>> as_form("pretty")
    Traceback (most recent call last):
    ...
    granosc.errors.ParameterError: display form 'pretty': expected one of factor, expand, simplify
    """
    try:
        return Form(form)
    except ValueError:
        choices = ", ".join(f.value for f in Form)
        raise ParameterError(f"display form {form!r}: expected one of {choices}") from None


def as_width(width: int) -> int:
    """``width`` checked: a whole number of symbols per line, at least :data:`MIN_WIDTH`.

    Parameters
    ----------
    width : int
        Symbols per line.

    Examples
    --------
    >>> as_width(40)
    40
    >>> as_width(5)
    Traceback (most recent call last):
    ...
    granosc.errors.ParameterError: display width = 5: expected a whole number of symbols per line >= 10
    """
    if isinstance(width, bool) or not isinstance(width, int) or width < MIN_WIDTH:
        raise ParameterError(f"display width = {width!r}: expected a whole number of symbols per line >= {MIN_WIDTH}")
    return width


_REWRITE = {Form.FACTOR: sp.factor, Form.EXPAND: sp.expand, Form.SIMPLIFY: sp.simplify}


# a notebook asks for every face of a result at once (HTML, LaTeX, text), and
# each face rewrites the same expressions: do each rewriting once
@functools.lru_cache(maxsize=1024)
def _rewritten(expr: sp.Basic, form: Form) -> sp.Basic:
    return _REWRITE[form](expr)


#: Symbolic expressions with more operations than this (sympy's ``count_ops``)
#: are left as derived, not passed to ``simplify``/``factor``: the closed
#: forms that grow that large (Cardano roots of a cubic in half a dozen
#: symbols, a few thousand operations) take ``simplify`` minutes without
#: getting shorter, while every smaller one (a double root, a quadratic
#: branch: at most a few hundred) is simplified as before.
SIMPLIFY_MAX_OPS = 500
"""Operations above which an expression is not simplified or factored (:func:`affordable`).

Examples
--------
>>> import sympy as sp
>>> a, b = sp.symbols("a b")
>>> sp.count_ops(sp.expand((a + b) ** 12)) > SIMPLIFY_MAX_OPS
False
"""


def affordable(expr: sp.Expr) -> bool:
    """Whether ``simplify`` of ``expr`` is worth its time: at most
    :data:`SIMPLIFY_MAX_OPS` operations, and no cube (or higher) root of an
    expression in the parameters.  Cardano's formula with one symbol in it
    is short (a hundred operations) but the slope there made ``simplify``
    run ``cancel`` over the radicals for minutes; square roots (a quadratic
    branch) are simplified as before.

    Parameters
    ----------
    expr : sympy expression
        A closed form to rewrite.

    Examples
    --------
    >>> a, b = sp.symbols("a b")
    >>> affordable(a * b), affordable(sp.sqrt(a + b)), affordable(sp.cbrt(a + b))
    (True, True, False)
    """
    if sp.count_ops(expr) > SIMPLIFY_MAX_OPS:
        return False
    return not any(p.exp.is_Rational and p.exp.q > 2 and p.base.free_symbols for p in expr.atoms(sp.Pow))


#: Closed forms with more operations than this (sympy's ``count_ops``) are
#: shown as a placeholder naming their size, in a table and in text: written
#: out they run to hundreds of kilobytes (a Cardano root of the item-4 vdW +
#: chain composition in half a dozen symbols has 4,000 operations and its
#: omega^2 10,000) and laying them out takes minutes, while nobody reads them
#: there; the expression itself is the result's attribute, to ``subs``,
#: ``lambdify`` or print in full.
DISPLAY_MAX_OPS = 1000
"""Operations above which a closed form is shown by its size (:func:`too_large`).

Examples
--------
>>> DISPLAY_MAX_OPS > SIMPLIFY_MAX_OPS
True
"""


def too_large(expr: Any) -> bool:
    """Whether ``expr`` is too large to be shown written out (:data:`DISPLAY_MAX_OPS`).

    Parameters
    ----------
    expr : object
        A value; only a sympy expression with symbols can be too large.

    Examples
    --------
    >>> a, b, x = sp.symbols("a b x")
    >>> too_large(sp.expand((a + b + x + 1) ** 12)), too_large(a * b), too_large(3.0)
    (True, False, False)
    """
    return isinstance(expr, sp.Basic) and bool(expr.free_symbols) and sp.count_ops(expr) > DISPLAY_MAX_OPS


def elided_text(expr: sp.Basic) -> str:
    """What stands for an expression :func:`too_large` to show: its size and its symbols.

    Parameters
    ----------
    expr : sympy expression
        The closed form.

    Examples
    --------
    >>> a, b, x = sp.symbols("a b x")
    >>> elided_text(sp.expand((a + b + x + 1) ** 12))
    '[closed form of 2401 operations in a, b, x]'
    """
    names = ", ".join(sorted(str(x) for x in expr.free_symbols))
    return f"[closed form of {sp.count_ops(expr)} operations in {names}]"


def rewrite(expr: Any, form: Form | str | None = Form.FACTOR) -> sp.Basic:
    """``expr`` in ``form``; ``form=None`` keeps it as written.  Expressions
    that sympy cannot rewrite so (a ``Piecewise`` that ``factor`` refuses),
    or not in reasonable time (:func:`affordable`), are returned as they are.

    Parameters
    ----------
    expr : sympy expression (or anything sympify takes)
        What to rewrite.
    form : Form, str or None
        ``"factor"`` (default), ``"expand"``, ``"simplify"``, or ``None``.

    Examples
    --------
    >>> a, b = sp.symbols("a b")
    >>> rewrite((a + b)**2, "expand"), rewrite(a**2 + 2*a*b + b**2), rewrite(a*b + a, None)
    (a**2 + 2*a*b + b**2, (a + b)**2, a*b + a)
    """
    expr = sp.sympify(expr)
    if form is None:
        return expr
    form = as_form(form)
    if not expr.free_symbols or not affordable(expr):
        return expr  # a closed form too large to rewrite in reasonable time is shown as derived
    try:
        return _rewritten(expr, form)
    except (sp.PolynomialError, NotImplementedError, TypeError):
        return expr


def _rounded(expr: sp.Basic) -> sp.Basic:
    floats = expr.atoms(sp.Float)
    return expr.xreplace({f: sp.Float(f, DIGITS) for f in floats}) if floats else expr


_PRINTER = LatexPrinter()

# what takes no room of its own on the page: sizing of brackets, the markup
# of sub- and superscripts, spacing commands, the source's spaces
_MARKUP = re.compile(r"\\(?:left|right|Bigl|Bigr|mathrm|text|frac|begin\{\w+\}|end\{\w+\})(?![A-Za-z])|\\[,;:! ]")
_COMMAND = re.compile(r"\\[A-Za-z]+")
_UNSHOWN = re.compile(r"[{}^_\s&]")


def shown_width(tex: str) -> int:
    """About how many symbols ``tex`` shows on one line: a command such as
    ``\\nu`` or ``\\sqrt`` is one, markup and spaces none.  The numerator and
    denominator of a fraction are both counted (an overestimate).

    Parameters
    ----------
    tex : str
        LaTeX of one line.

    Examples
    --------
    >>> shown_width("\\\\nu_{a} + \\\\left(b\\\\right)"), shown_width("\\\\frac{a}{b}")
    (6, 2)
    """
    return len(_UNSHOWN.sub("", _COMMAND.sub("x", _MARKUP.sub("", tex))))


def _tex(expr: sp.Basic) -> str:
    return _PRINTER.doprint(expr)


def _tokens(expr: sp.Basic, width: int) -> list[str]:
    """LaTeX pieces of ``expr`` that read as it when joined by spaces, each
    showing at most ``width`` symbols where the expression allows; a line may be
    broken between any two."""
    tex = _tex(expr)
    if shown_width(tex) <= width:
        return [tex]
    if expr.is_Add:
        out: list[str] = []
        for i, term in enumerate(expr.as_ordered_terms()):
            negative = term.could_extract_minus_sign()
            sub = _tokens(-term if negative else term, width)
            sign = "- " if negative else ("+ " if i else "")
            out += [sign + sub[0]] + sub[1:]
        return out
    if expr.is_Mul:
        # the longest factor is opened up; the rest stays one LaTeX product in front
        big = max(expr.args, key=lambda f: shown_width(_tex(f)))
        inner = _opened(big, width)
        if inner is not None:
            rest = expr / big
            prefix = "" if rest == 1 else "-" if rest == -1 else _tex(rest)
            if rest.is_Add:  # a sum in front of the opened factor multiplies all of it: keep its brackets
                prefix = "\\left(" + prefix + "\\right)"
            return [(prefix + " " + inner[0]).strip()] + inner[1:]
        # a long product of short factors, with no fraction bar to keep whole:
        # a line may end between two factors
        if sp.fraction(expr)[1] == 1:
            coeff, factors = expr.as_coeff_mul()
            head = [] if coeff == 1 else ["-"] if coeff == -1 else [_tex(coeff)]
            return head + [_PRINTER.parenthesize(f, PRECEDENCE["Mul"]) for f in factors]
        return [tex]
    opened = _opened(expr, width) if expr.is_Pow else None
    return opened if opened is not None else [tex]


def _opened(expr: sp.Basic, width: int) -> list[str] | None:
    """``expr`` as pieces between ``\\Bigl(`` and ``\\Bigr)``, or None when it
    has no sum to break (a symbol, a function, a ``Piecewise``)."""
    if expr.is_Add:
        sub = _tokens(expr, width)
        return None if len(sub) == 1 else _parenthesised(sub, "")
    if expr.is_Pow:
        base, exp = expr.as_base_exp()
        sub = _tokens(base, width)
        return None if len(sub) == 1 else _parenthesised(sub, "^{" + sp.latex(exp, fold_short_frac=True) + "}")
    if expr.is_Mul:
        sub = _tokens(expr, width)
        return sub if len(sub) > 1 else None
    return None


def _parenthesised(tokens: list[str], power: str) -> list[str]:
    out = list(tokens)
    out[0] = "\\Bigl(" + out[0]
    out[-1] = out[-1] + "\\Bigr)" + power
    return out


def _greedy(tokens: list[str], width: int) -> list[str]:
    lines: list[str] = []
    for tok in tokens:
        if lines and shown_width(lines[-1]) + 1 + shown_width(tok) <= width:
            lines[-1] += " " + tok
        else:
            lines.append(tok)
    return lines


def _lines(tokens: list[str], width: int) -> list[str]:
    """The tokens on as few lines of at most ``width`` as greedy filling
    needs, made as even as that number of lines allows (no short last line
    left hanging)."""
    lines = _greedy(tokens, width)
    lo, hi = min(max(shown_width(t) for t in tokens), width), width
    while lo < hi:  # the narrowest width that keeps the same number of lines
        mid = (lo + hi) // 2
        if len(_greedy(tokens, mid)) <= len(lines):
            hi = mid
        else:
            lo = mid + 1
    return _greedy(tokens, hi) if hi < width else lines


def latex(
    expr: Any,
    form: Form | str | None = Form.FACTOR,
    *,
    lhs: str | None = None,
    width: int | None = WRAP_WIDTH,
    suffix: str = "",
) -> str:
    """LaTeX of ``expr`` in ``form`` (no ``$`` delimiters).

    Parameters
    ----------
    expr : sympy expression or number
    form : Form or str or None
        ``"factor"`` (default), ``"expand"`` or ``"simplify"``; ``None``
        writes the expression as it is (a law as its plugin states it).
    lhs : str, optional
        LaTeX of a left-hand side: ``lhs = expr``.
    width : int or None
        Symbols shown per line; a longer expression becomes an
        ``aligned`` block with one line of the source per line shown.
        ``None``: one line, however long (for JSON).
    suffix : str
        LaTeX after the expression, on its last line (a unit).

    An expression :func:`too_large` to show is written as a placeholder
    naming its size (:func:`elided_text`), unless ``width`` is ``None``.

    Raises
    ------
    ParameterError
        For an unknown form or a width below :data:`MIN_WIDTH`.

    Examples
    --------
    >>> a, b = sp.symbols("a b")
    >>> print(latex((a + b)**2, "expand", suffix="\\\\ \\\\mathrm{Pa}"))
    a^{2} + 2 a b + b^{2}\\ \\mathrm{Pa}
    >>> print(latex(sp.Float(0.123456789) * a, lhs="p"))
    p = 0.123457 a
    >>> print(latex(sp.expand((a + b)**4), "expand", width=10))  # doctest: +NORMALIZE_WHITESPACE
    \\begin{aligned}
    ...
    \\end{aligned}
    """
    if width is not None and too_large(expr):
        tex = "\\text{" + elided_text(sp.sympify(expr)).replace("_", "\\_") + "}" + suffix
        return tex if lhs is None else f"{lhs} = {tex}"
    expr = _rounded(rewrite(expr, form))
    if width is None:
        lines = [_tex(expr)]
    else:
        width = as_width(width)
        lines = _lines(_tokens(expr, width), width)
    lines[-1] += suffix
    if len(lines) == 1:
        return lines[0] if lhs is None else f"{lhs} = {lines[0]}"
    # {} before a leading + or -: a binary operator, spaced as one, after the break
    cont = ["{}" + ln if ln[:2] in ("+ ", "- ") else ln for ln in lines[1:]]
    first = f"{lhs} &= {lines[0]}" if lhs is not None else f"& {lines[0]}"
    body = " \\\\\n".join([first] + [f"&\\quad {ln}" for ln in cont])
    return "\\begin{aligned}\n" + body + "\n\\end{aligned}"


def number_latex(x: float | complex | int, digits: int = DIGITS) -> str:
    """A number in LaTeX to ``digits`` significant digits: ``1.29859 \\cdot 10^{6}``,
    ``54.78\\,i``, ``\\infty``.

    Parameters
    ----------
    x : float, complex or int
        The number.
    digits : int
        Significant digits (:data:`DIGITS`).

    Examples
    --------
    >>> print(number_latex(1298590.3), number_latex(54.78j), number_latex(float("inf")), number_latex(0.5, 3))
    1.29859 \\cdot 10^{6} 54.78\\,i \\infty 0.5
    """
    if isinstance(x, complex):
        if x.imag == 0:
            return number_latex(x.real, digits)
        im = number_latex(abs(x.imag), digits) + "\\,i"
        if x.real == 0:
            return ("-" if x.imag < 0 else "") + im
        return number_latex(x.real, digits) + (" - " if x.imag < 0 else " + ") + im
    x = float(x)
    if math.isnan(x):
        return "\\mathrm{NaN}"
    if math.isinf(x):
        return "\\infty" if x > 0 else "-\\infty"
    text = format(x, f".{digits}g")
    mantissa, _, exponent = text.partition("e")
    if not exponent:
        return text
    power = f"10^{{{int(exponent)}}}"
    # sympy's own "\\cdot 10^{n}", so that numbers read alike inside expressions and out
    return power if mantissa == "1" else ("-" + power if mantissa == "-1" else f"{mantissa} \\cdot {power}")


def value_latex(x: Any, form: Form | str | None = Form.FACTOR, *, width: int = WRAP_WIDTH) -> str:
    """A result's value in LaTeX: a number (float, complex, sympy number) by
    :func:`number_latex`, an expression with symbols by :func:`latex`,
    ``None`` as a dash.

    Parameters
    ----------
    x : object
        A number, a sympy expression, ``None``, or text.
    form : Form, str or None
        How an expression is written.
    width : int
        Symbols per line of an expression.

    Examples
    --------
    >>> a, b = sp.symbols("a b")
    >>> print(value_latex(3.5), value_latex(a * b), value_latex(None))
    3.5 a b \\text{–}
    """
    if x is None:
        return "\\text{\u2013}"  # an en dash: MathJax does not join "--" into one
    if isinstance(x, sp.Basic):
        if x.free_symbols:
            return latex(x, form, width=width)
        try:
            c = complex(x)
        except TypeError:  # zoo, nan and such: sympy writes them
            return latex(x, form, width=width)
        return number_latex(c.real if c.imag == 0 else c)
    if isinstance(x, (int, float, complex)) and not isinstance(x, bool):
        return number_latex(x)
    return "\\text{" + _text_escape(str(x)) + "}"


_UNIT_FACTOR = re.compile(r"^([A-Za-z]+)(?:\^(-?\d+))?$")


@functools.lru_cache(maxsize=128)
def unit_latex(unit: str) -> str:
    """An SI unit as written in granosc (``"1/s^2"``, ``"m^2/s^2"``, ``"N/m"``,
    ``"rad/s"``, ``"Pa"``) in upright LaTeX: ``\\mathrm{s^{-2}}``,
    ``\\mathrm{m^{2}\\,s^{-2}}``; ``""`` for ``"1"`` (dimensionless).

    Parameters
    ----------
    unit : str
        Factors with optional powers, at most one ``/``.

    Raises
    ------
    ParameterError
        A unit not of that form.

    Examples
    --------
    >>> print(unit_latex("1/s^2"), unit_latex("m^2/s^2"), repr(unit_latex("1")))
    \\mathrm{s^{-2}} \\mathrm{m^{2}\\,s^{-2}} ''
    """
    numerator, _slash, denominator = unit.partition("/")
    if "/" in denominator or not unit.strip():
        raise ParameterError(f"unit {unit!r}: expected factors like 'm^2', at most one '/', e.g. 'm^2/s^2'")
    parts = []
    for text, sign in ((numerator, 1), (denominator, -1)):
        for factor in text.replace("*", " ").split():
            if factor == "1":
                continue
            m = _UNIT_FACTOR.match(factor)
            if m is None:
                raise ParameterError(
                    f"unit {unit!r}: {factor!r} is not a unit name with an optional power (e.g. 's^2')"
                )
            power = sign * int(m.group(2) or 1)
            parts.append(m.group(1) + ("" if power == 1 else f"^{{{power}}}"))
    return "\\mathrm{" + "\\,".join(parts) + "}" if parts else ""


def quantity_latex(
    lhs: str, value: Any, unit: str, form: Form | str | None = Form.FACTOR, *, width: int = WRAP_WIDTH
) -> str:
    """``lhs = value unit`` in LaTeX: a number followed by its unit
    (``\\omega^2 = 260127\\ \\mathrm{s^{-2}}``), an expression followed by its
    unit in brackets, so that the unit does not read as a factor.

    Parameters
    ----------
    lhs : str
        LaTeX of the quantity's name.
    value : object
        A number or an expression (as :func:`value_latex`).
    unit : str
        Its SI unit (as :func:`unit_latex`).
    form : Form, str or None
        How an expression is written.
    width : int
        Symbols per line of an expression.

    Examples
    --------
    >>> a, b = sp.symbols("a b")
    >>> print(quantity_latex("\\\\omega^2", 260127.0, "1/s^2"))
    \\omega^2 = 260127\\ \\mathrm{s^{-2}}
    >>> print(quantity_latex("\\\\omega^2", a * b, "1/s^2"))
    \\omega^2 = a b \\quad [\\mathrm{s^{-2}}]
    """
    u = unit_latex(unit)
    if isinstance(value, sp.Basic) and value.free_symbols:
        return latex(value, form, lhs=lhs, width=width, suffix=f" \\quad [{u}]" if u else "")
    return f"{lhs} = {with_unit(value, unit)}"


def with_unit(value: Any, unit: str) -> str:
    """A number and its SI unit in LaTeX: ``260127\\ \\mathrm{s^{-2}}``.

    A missing value (``None``) gets no unit.

    Parameters
    ----------
    value : object
        A number, or ``None``.
    unit : str
        Its SI unit.

    Examples
    --------
    >>> print(with_unit(260127.0, "1/s^2"), with_unit(None, "Hz"))
    260127\\ \\mathrm{s^{-2}} \\text{–}
    """
    u = unit_latex(unit)
    return value_latex(value) + (f"\\ {u}" if u and value is not None else "")


def html_quantities(caption: str, rows: Iterable[tuple[str, Any, str]]) -> str:
    """An HTML table of named quantities, one to a row and one row to a line
    of the source: ``(name as LaTeX, value, SI unit)``; a value that is a
    string is shown as text, a number with its unit through MathJax.

    Parameters
    ----------
    caption : str
        The table's caption (text).
    rows : iterable of (str, object, str)
        Name (LaTeX), value and SI unit of each quantity.

    Examples
    --------
    >>> print(html_quantities("orbit", [("T", 0.0383, "s"), ("\\\\text{kind}", "periodic", "1")]))
    <table>
    <caption>orbit</caption>
    <tbody>
    <tr><td style="text-align:left">$T$</td><td style="text-align:left">$0.0383\\ \\mathrm{s}$</td></tr>
    <tr><td style="text-align:left">$\\text{kind}$</td><td style="text-align:left">periodic</td></tr>
    </tbody>
    </table>
    """
    lines = ["<table>", f"<caption>{html.escape(caption)}</caption>", "<tbody>"]
    for name, value, unit in rows:
        shown = html.escape(value) if isinstance(value, str) else html_math(with_unit(value, unit))
        lines.append(
            f'<tr><td style="text-align:left">{html_math(name)}</td><td style="text-align:left">{shown}</td></tr>'
        )
    return "\n".join(lines + ["</tbody>", "</table>"])


def condition_latex(lower: Any = None, upper: Any = None, variable: str = "\\nu") -> str:
    """``lower \\le variable < upper`` in LaTeX (either edge may be None; ``""``
    when both are).

    Parameters
    ----------
    lower, upper : number or sympy expression, optional
        The edges.
    variable : str
        LaTeX of the variable (``\\nu``).

    Examples
    --------
    >>> print(condition_latex(0.65), "|", condition_latex(0.6, 0.7), "|", repr(condition_latex()))
    \\nu \\ge 0.65 | 0.6 \\le \\nu < 0.7 | ''
    """

    def edge(x: Any) -> str:
        return value_latex(x, width=10**6)  # an edge is short: never wrapped

    if lower is not None and upper is not None:
        return f"{edge(lower)} \\le {variable} < {edge(upper)}"
    if lower is not None:
        return f"{variable} \\ge {edge(lower)}"
    if upper is not None:
        return f"{variable} < {edge(upper)}"
    return ""


def conditional_latex(
    lhs: str,
    expr: Any,
    condition: str,
    outside: str = "",
    *,
    form: Form | str | None = None,
    width: int | None = WRAP_WIDTH,
) -> str:
    """``lhs = expr \\quad \\text{for } condition`` and what holds outside,
    as LaTeX: ``p = 1000 (\\nu - 0.65)^{2} \\quad \\text{for } \\nu \\ge 0.65,\\ 0
    \\text{ otherwise}``.  ``condition`` is LaTeX (:func:`condition_latex`;
    ``""``: everywhere, no condition written), ``outside`` LaTeX after it.

    Parameters
    ----------
    lhs : str
        LaTeX of the left-hand side (``p_{\\mathrm{chain}}``).
    expr : sympy expression
        The right-hand side.
    condition : str
        LaTeX of where it holds.
    outside : str
        LaTeX of what holds outside.
    form : Form, str or None
        How ``expr`` is written (``None``: as it is).
    width : int or None
        Symbols per line (``None``: one line).

    Examples
    --------
    >>> from granosc.symbols import nu
    >>> print(conditional_latex("p", 1000 * (nu - sp.Float(0.65))**2, condition_latex(0.65),
    ...                         ",\\\\ 0 \\\\text{ otherwise}"))
    p = 1000 \\left(\\nu - 0.65\\right)^{2} \\quad \\text{for } \\nu \\ge 0.65,\\ 0 \\text{ otherwise}
    """
    if not condition:
        return latex(expr, form, lhs=lhs, width=width)
    return latex(expr, form, lhs=lhs, width=width, suffix=f" \\quad \\text{{for }} {condition}{outside}")


def _text_escape(text: str) -> str:
    """``text`` safe inside ``\\text{...}`` (its braces, dollars and
    alignment marks escaped)."""
    return re.sub(r"([{}$&#%_])", r"\\\1", text)


def html_math(tex: str) -> str:
    """LaTeX between MathJax's inline ``$`` delimiters, escaped for HTML
    (``<`` as ``&lt;``, ``&`` as ``&amp;``: MathJax reads the page's text).

    Parameters
    ----------
    tex : str
        LaTeX, without ``$``.

    Examples
    --------
    >>> html_math("a < b & c")
    '$a &lt; b &amp; c$'
    """
    return html.escape(f"${tex}$", quote=False)
