"""The formulas of :class:`granosc.Model`: the oscillator of the paper (eq. 1)

    d^2 nu1/dt^2 = -p1(nu1) / (rho_s H0^2),

derived from the laws once and lazily: the laws with the layer put in
(:attr:`~Formulas.terms`), the total pressure ``P(nu)`` and its steady level
``P(nu0)`` (Pa), ``p1 = P(nu) - P(nu0)`` (Pa), the exact potential ``U``
(1/s^2), the energy, the first-order system in ``(nu1, w)`` with
``w = nu1'`` and its Jacobian.  Everything here is symbolic (sympy); the
numbers are made in :mod:`granosc.numeric`.

:class:`Formulas` builds on :class:`~granosc.model.lookup.Lookup` (the layer
quantities it puts in); the pieces of ``p1`` between the laws' edges
(:mod:`.pieces`) build on it.  It is a part of :class:`~granosc.Model`,
never made alone.
"""

from __future__ import annotations

import functools

import sympy as sp

from .. import symbols
from ..laws import Domain, as_value
from .calculus import potential
from .lookup import Lookup
from .terms import Term, with_singular_edges

__all__ = ["Formulas"]


class Formulas(Lookup):
    """The symbolic oscillator of a model: ``p1``, ``U``, the first-order
    system and its Jacobian (a part of :class:`granosc.Model`).

    Examples
    --------
    >>> import granosc
    >>> granosc.scenario_model("fig6").model.steady_pressure  # Pa
    0
    """

    @functools.cached_property
    def terms(self) -> tuple[Term, ...]:
        """The laws with the layer put in; a law singular inside ``0 < nu < 1``
        with no declared domain gets the edges of the regular piece that holds
        ``nu0`` (:func:`~granosc.model.terms.with_singular_edges`).

        Raises :class:`AnalysisError` naming the law and the point where that
        cannot be decided or a singularity lies inside a declared domain.

        Examples
        --------
        >>> import granosc
        >>> [term.law.label for term in granosc.scenario_model("fig6").model.terms]
        ['cubic', 'linear_contact']
        """
        out = []
        for law in self.laws:
            dom = law.domain
            # the singularities are found here, lazily, and not at construction
            # (where the declared edges are checked against nu0): they need
            # sympy's set machinery, worth paying only when the model is
            # analysed, and the piece chosen holds nu0 by construction
            out.append(
                with_singular_edges(
                    Term(
                        law=law,
                        pressure=self.substitute(law.pressure),
                        domain=Domain(
                            lower=None if dom.lower is None else self.substitute(dom.lower),
                            upper=None if dom.upper is None else self.substitute(dom.upper),
                            outside=dom.outside,
                        ),
                    ),
                    self.nu0,
                )
            )
        return tuple(out)

    @functools.cached_property
    def pressure(self) -> sp.Expr:
        """Total pressure of the laws ``P(nu)`` in Pa (piecewise).

        Examples
        --------
        >>> import granosc
        >>> granosc.scenario_model("fig6").model.pressure  # doctest: +NORMALIZE_WHITESPACE
        559261.088988044*(nu - 0.667)*(nu - 0.6)*(nu - 0.566)
        + Piecewise((1849141.43590295*sqrt(2)*(nu - 0.600933520587)/pi, nu >= 0.600933520587), (0, True))
        """
        return sp.Add(*[t.piecewise() for t in self.terms])

    @functools.cached_property
    def steady_pressure(self) -> sp.Expr:
        """``P(nu0)``, Pa: the level subtracted to make ``p1``.

        Examples
        --------
        >>> import granosc
        >>> granosc.scenario_model("fig6").model.steady_pressure  # nu0 = nu_b, a root of the cubic
        0
        """
        n0 = self.nu0
        total = sp.Integer(0)
        for t in self.terms:
            x0 = as_value(n0)
            if not t.law.subtract_steady:
                continue
            if not t.switching:
                total += t.pressure.xreplace({symbols.nu: n0})
            elif x0 is not None and all(as_value(e) is not None for e in (t.lower, t.upper) if e is not None):
                if t.active_at(x0):
                    total += t.pressure.xreplace({symbols.nu: n0})
            else:
                total += t.piecewise(n0)
        return total

    @functools.cached_property
    def p1(self) -> sp.Expr:
        """Pressure perturbation ``p1 = P(nu) - P(nu0)`` in Pa, in terms of ``nu``.

        Examples
        --------
        >>> import granosc
        >>> model = granosc.Model(granosc.law("cubic", symbolic=True), granosc.Layer.symbolic())
        >>> model.p1
        C1*T0*rho_s*(nu - nu_a)*(nu - nu_b)*(nu - nu_c) - C1*T0*rho_s*(nu0 - nu_a)*(nu0 - nu_b)*(nu0 - nu_c)
        """
        return self.pressure - self.steady_pressure

    @property
    def p1_of_nu1(self) -> sp.Expr:
        """``p1`` in terms of the perturbation ``nu1 = nu - nu0`` (the paper's variable), Pa.

        Examples
        --------
        >>> import granosc
        >>> cubic = granosc.law("cubic", nu_a=0.566, nu_b=0.600, nu_c=0.667, C1=1.16326e7)
        >>> layer = granosc.Layer(d=0.4e-3, rho_s=2500, g=9.81, phi="17.5 deg", H0=0.016, nu0=0.600)
        >>> granosc.Model(cubic, layer).p1_of_nu1
        559260.733952213*nu1*(nu1 - 0.0670000000000001)*(nu1 + 0.034)
        """
        return self.p1.xreplace({symbols.nu: self.nu0 + symbols.nu1})

    @functools.cached_property
    def potential(self) -> sp.Expr:
        """``U(nu) = (1/(rho_s H0^2)) int_{nu0}^{nu} p1 ds`` in 1/s^2, exact and
        continuous across the law edges (:func:`granosc.model.calculus.potential`).

        Examples
        --------
        >>> import granosc
        >>> cubic = granosc.law("cubic", nu_a=0.566, nu_b=0.600, nu_c=0.667, C1=1.16326e7)
        >>> layer = granosc.Layer(d=0.4e-3, rho_s=2500, g=9.81, phi="17.5 deg", H0=0.016, nu0=0.600)
        >>> granosc.Model(cubic, layer).potential
        218461.224200083*(nu - 0.6)**4 - 9612.29386480366*(nu - 0.6)**3 - 995.30933745558*(nu - 0.6)**2
        """
        return potential(self.terms, self.nu0, self.steady_pressure, self.inertia)

    def energy(self) -> sp.Expr:
        """``E = w^2/2 + U(nu0 + nu1)`` in 1/s^2, conserved along orbits.

        Examples
        --------
        >>> import granosc
        >>> cubic = granosc.law("cubic", nu_a=0.566, nu_b=0.600, nu_c=0.667, C1=1.16326e7)
        >>> layer = granosc.Layer(d=0.4e-3, rho_s=2500, g=9.81, phi="17.5 deg", H0=0.016, nu0=0.600)
        >>> granosc.Model(cubic, layer).energy()
        218461.224200083*nu1**4 - 9612.29386480366*nu1**3 - 995.30933745558*nu1**2 + w**2/2
        """
        return symbols.w**2 / 2 + self.potential.xreplace({symbols.nu: self.nu0 + symbols.nu1})

    @functools.cached_property
    def rhs(self) -> sp.Matrix:
        """The first-order system ``d/dt (nu1, w) = (w, -p1/(rho_s H0^2))``, in 1/s and 1/s^2.

        Examples
        --------
        >>> import granosc
        >>> cubic = granosc.law("cubic", nu_a=0.566, nu_b=0.600, nu_c=0.667, C1=1.16326e7)
        >>> layer = granosc.Layer(d=0.4e-3, rho_s=2500, g=9.81, phi="17.5 deg", H0=0.016, nu0=0.600)
        >>> granosc.Model(cubic, layer).rhs  # doctest: +NORMALIZE_WHITESPACE
        Matrix([
        [                                                      w],
        [-873844.896800332*nu1*(nu1 - 0.0670000000000001)*(nu1 + 0.034)]])
        """
        return sp.Matrix([symbols.w, -self.p1_of_nu1 / self.inertia])

    @functools.cached_property
    def jacobian(self) -> sp.Matrix:
        """``[[0, 1], [-p1'(nu)/(rho_s H0^2), 0]]`` of the first-order system, 1/s^2.

        Examples
        --------
        >>> import granosc
        >>> model = granosc.Model(granosc.law("cubic", symbolic=True), granosc.Layer.symbolic())
        >>> nu_a = model.symbol("nu_a")
        >>> (-model.jacobian[1, 0]).subs({granosc.symbols.nu1: 0, granosc.symbols.nu0: nu_a}).factor()  # omega^2
        C1*T0*(nu_a - nu_b)*(nu_a - nu_c)/H0**2
        """
        return self.rhs.jacobian(sp.Matrix([symbols.nu1, symbols.w]))
