"""Result objects: frozen dataclasses with JSON, text, LaTeX and HTML faces."""

from __future__ import annotations

import html
import math
from dataclasses import dataclass, field
from typing import Any

import sympy as sp

from ..kinds import Kind

__all__ = ["Equilibrium", "EquilibriumKind", "DomainEdge", "EquilibriumAnalysis", "jsonable"]


class EquilibriumKind(Kind):
    """The linear stability of an equilibrium."""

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
    """``x`` as plain JSON data (sympy numbers to floats, symbols to strings)."""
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


def _tex(x: Any) -> str:
    if isinstance(x, sp.Basic):
        return sp.latex(x)
    if isinstance(x, complex):
        return _num(x).replace("i", r"\,i")
    return _num(x)


@dataclass(frozen=True)
class Equilibrium:
    """An equilibrium of the oscillator, ``p1(nu) = 0``, and its linear stability.

    Attributes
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

    def __post_init__(self) -> None:
        object.__setattr__(self, "kind", EquilibriumKind(self.kind))

    @property
    def stable(self) -> bool | None:
        """Linear (Lyapunov) stability: centres yes, saddles no."""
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
        return jsonable({
            "nu": self.nu, "nu1": self.nu1, "kind": self.kind, "branch": self.branch,
            "slope": self.slope, "omega_squared": self.omega_squared,
            "eigenvalues": list(self.eigenvalues), "omega": self.omega,
            "frequency_hz": self.frequency_hz, "frequency_reduced": self.frequency_reduced,
            "growth_rate": self.growth_rate, "multiplicity": self.multiplicity,
            "stable": self.stable, "edge": self.edge, "one_sided": self.one_sided,
            "condition": self.condition,
        })

    def _repr_latex_(self) -> str:
        return (f"$\\nu = {_tex(self.nu)}$ ({self.kind}), "
                f"$\\omega^2 = {_tex(self.omega_squared)}$")


@dataclass(frozen=True)
class DomainEdge:
    """An edge of a law's domain inside the physical range.

    ``p1_below`` and ``p1_above`` are the limits of ``p1`` (Pa) from either
    side; they differ where a law switches on with a jump.
    """

    nu: float
    law: str
    side: str
    p1_below: float
    p1_above: float

    @property
    def continuous(self) -> bool:
        scale = max(abs(self.p1_below), abs(self.p1_above), 1e-300)
        return abs(self.p1_below - self.p1_above) <= 1e-9 * scale

    def to_dict(self) -> dict[str, Any]:
        return jsonable({"nu": self.nu, "law": self.law, "side": self.side, "p1_below": self.p1_below,
                         "p1_above": self.p1_above, "continuous": self.continuous})


@dataclass(frozen=True)
class EquilibriumAnalysis:
    """All equilibria of a model in its physical range, with their stability.

    Attributes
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
    """

    equilibria: tuple[Equilibrium, ...]
    edges: tuple[DomainEdge, ...] = ()
    branches: tuple[dict, ...] = ()
    mode: str = "numeric"
    model: dict = field(default_factory=dict)

    def of_kind(self, kind: str) -> tuple[Equilibrium, ...]:
        return tuple(e for e in self.equilibria if e.kind == kind)

    @property
    def centres(self) -> tuple[Equilibrium, ...]:
        return self.of_kind("centre")

    @property
    def saddles(self) -> tuple[Equilibrium, ...]:
        return self.of_kind("saddle")

    def nearest(self, nu: float) -> Equilibrium:
        """The equilibrium closest to ``nu`` (numeric mode)."""
        return min(self.equilibria, key=lambda e: abs(float(e.nu) - nu))

    def to_dict(self) -> dict[str, Any]:
        return {
            "mode": self.mode,
            "model": jsonable(self.model),
            "equilibria": [e.to_dict() for e in self.equilibria],
            "edges": [e.to_dict() for e in self.edges],
            "branches": jsonable(list(self.branches)),
        }

    def table(self) -> str:
        """A plain-text table of the equilibria."""
        head = ["nu", "nu1", "kind", "branch", "eigenvalues (1/s)", "omega (rad/s)", "f (Hz)", "f (sqrt(g/d))"]
        rows = []
        for e in self.equilibria:
            if e.kind == "boundary" and e.one_sided:
                eig = "below " + ", ".join(_num(x, ".4g") for x in e.one_sided["below"]["eigenvalues"]) \
                      + "; above " + ", ".join(_num(x, ".4g") for x in e.one_sided["above"]["eigenvalues"])
            else:
                eig = ", ".join(_num(x, ".4g") for x in e.eigenvalues)
            rows.append([_num(e.nu, ".6f"), _num(e.nu1, "+.3e"), e.kind + (f" ({e.edge})" if e.edge else ""),
                         e.branch, eig, _num(e.omega, ".5g"), _num(e.frequency_hz, ".5g"),
                         _num(e.frequency_reduced, ".4g")])
        if not rows:
            return "no equilibrium in the physical range"
        widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(head)]
        line = lambda cells: "  ".join(c.ljust(w) for c, w in zip(cells, widths)).rstrip()
        return "\n".join([line(head), line(["-" * w for w in widths])] + [line(r) for r in rows])

    def __str__(self) -> str:
        return self.table()

    def _repr_html_(self) -> str:
        head = "".join(f"<th>{h}</th>" for h in ("&nu;", "kind", "branch", "&omega;<sup>2</sup> (1/s<sup>2</sup>)",
                                                  "eigenvalues (1/s)", "f (Hz)"))
        body = ""
        for e in self.equilibria:
            cells = (_num(e.nu), e.kind, e.branch, _num(e.omega_squared), ", ".join(_num(x, ".4g") for x in e.eigenvalues),
                     _num(e.frequency_hz))
            body += "<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in cells) + "</tr>"
        return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"

    def _repr_latex_(self) -> str:
        rows = " \\\\ ".join(
            f"{_tex(e.nu)} & \\text{{{e.kind}}} & {_tex(e.omega_squared)}" for e in self.equilibria
        )
        return "$\\begin{array}{lll} \\nu & \\text{kind} & \\omega^2 \\\\ \\hline " + rows + " \\end{array}$"
