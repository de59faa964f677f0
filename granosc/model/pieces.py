"""The pieces of :class:`granosc.Model`'s ``p1``: where the laws' formulas change.

The numeric domain edges and formula kinks of the laws (:class:`LawEdge`),
the range of volume fractions where every law is defined
(:class:`PhysicalRange`), the smooth :class:`Branch`es of ``p1`` between the
edges on which equilibria are sought, or, where an edge is symbolic, the
pieces with the condition on ``nu`` under which each holds; and whether
``p1`` is numeric at all.  The work is done in :mod:`.domains`; this part of
:class:`~granosc.Model` keeps each answer once per model.
"""

from __future__ import annotations

import functools

from .. import symbols
from ..laws import as_value
from .domains import ConditionalBranch, conditional_branches, law_edges, physical_range, smooth_branches
from .formulas import Formulas
from .terms import Branch, LawEdge, PhysicalRange, exact_value

__all__ = ["Pieces"]


class Pieces(Formulas):
    """The edges, the physical range and the smooth branches of ``p1`` (a
    part of :class:`granosc.Model`, on its :class:`~granosc.model.formulas.Formulas`).

    Examples
    --------
    >>> import granosc
    >>> len(granosc.scenario_model("fig6").model.branches)
    2
    """

    @functools.cached_property
    def edges(self) -> tuple[LawEdge, ...]:
        """Numeric domain edges and formula kinks of the laws, in order of ``nu``.

        Examples
        --------
        >>> import granosc
        >>> granosc.scenario_model("fig6").model.edges
        (LawEdge(nu=0.600933520587, law='linear_contact', side='lower'),)
        """
        return law_edges(self.terms)

    @functools.cached_property
    def physical_range(self) -> PhysicalRange:
        """The volume fractions where every law is defined: ``(0, 1)`` cut by
        laws that are undefined outside their domain.

        Examples
        --------
        >>> import granosc
        >>> r = granosc.scenario_model("fig6").model.physical_range
        >>> r.lower, r.upper, r.lower_open, r.upper_open
        (0.0, 1.0, True, True)
        """
        return physical_range(self.terms)

    @functools.cached_property
    def branches(self) -> tuple[Branch, ...]:
        """The smooth pieces of ``p1`` between the domain edges.

        Examples
        --------
        >>> import granosc
        >>> [(b.lower, b.upper, b.labels) for b in granosc.scenario_model("fig6").model.branches]
        [(0.0, 0.600933520587, ('cubic',)), (0.600933520587, 1.0, ('cubic', 'linear_contact'))]
        """
        sub = {symbols.LAYER_SYMBOLS[k]: exact_value(v) for k, v in self.constants.items()}
        exact = {t.law.label: t.law.exact_pressure.xreplace(sub) for t in self.terms}
        return smooth_branches(self.terms, self.physical_range, self.edges, self.steady_pressure, self.nu0, exact)

    @property
    def has_symbolic_edges(self) -> bool:
        """Whether a law's domain edge is a symbol or an expression in symbols
        (``nu_star`` left symbolic): then :attr:`branches` cannot order the
        edges and :attr:`conditional_branches` gives the pieces of ``p1``.

        Examples
        --------
        >>> import granosc
        >>> fig6 = granosc.scenario_model("fig6").model
        >>> fig6.has_symbolic_edges
        False
        >>> chains = granosc.law("linear_contact", symbolic=True)
        >>> granosc.Model(fig6.laws[0] + chains, fig6.layer).has_symbolic_edges
        True
        """
        return any(as_value(e) is None for t in self.terms for _, e in t.domain.edges)

    @functools.cached_property
    def conditional_branches(self) -> tuple[ConditionalBranch, ...]:
        """The pieces of ``p1`` with symbolic edges, each with the condition on
        ``nu`` under which it holds (:func:`granosc.model.domains.conditional_branches`).

        Examples
        --------
        >>> import granosc
        >>> fig6 = granosc.scenario_model("fig6").model
        >>> model = granosc.Model(fig6.laws[0] + granosc.law("linear_contact", symbolic=True), fig6.layer)
        >>> [b.condition for b in model.conditional_branches]
        [(nu >= nu_star) & (nu > 0) & (nu < 1), (nu > 0) & (nu < 1) & (nu < nu_star)]
        """
        return conditional_branches(self.terms, self.steady_pressure)

    @property
    def is_numeric(self) -> bool:
        """Whether ``p1`` has no symbol but ``nu`` (numeric analysis possible).

        Examples
        --------
        >>> import granosc
        >>> granosc.scenario_model("fig6").model.is_numeric
        True
        >>> granosc.Model(granosc.law("cubic", symbolic=True), granosc.Layer.symbolic()).is_numeric
        False
        """
        return self.p1.free_symbols <= {symbols.nu}
