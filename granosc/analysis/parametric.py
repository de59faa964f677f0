"""A model with some quantities left free, compiled once for many values.

Sweeps and bifurcation diagrams evaluate one model at thousands of parameter
values.  Rebuilding the model symbolically for each would cost tenths of a
second a point; instead the chosen quantities (``nu0``, ``phi``,
``linear_contact.K``, ...) are made sympy symbols, the model's branches,
derivatives and potential are compiled once to numpy functions of
``(nu, *values)``, and each point only evaluates them.  Relations follow the
symbols (``T0`` as a function of ``phi``), so a quantity upstream of a
relation can be varied too.

Law edges may move with the varied quantities (the chain onset
``nu_star``, an excluded-volume edge ``1/b``).  The edges are then compiled
too, evaluated from the values at each point, and the branches between them
are laid out once for each order of the edges met (a *layout*: which laws act
between which edges); the branch formulas of a layout are compiled once and
shared by every point with that order.  A point costs a few edge evaluations
more than with fixed edges.
"""

from __future__ import annotations

import itertools
import math
import re
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np
import sympy as sp

from .. import symbols
from ..errors import AnalysisError, GranoscError, ParameterError, clip, expect_real
from ..model.domains import law_edges, physical_range, smooth_branches
from ..numeric.batch_compile import compile_batch
from ..numeric.compile import CompiledBranch, CompiledModel, compile_expression, compile_layer, compile_model
from ..numeric.roots import model_roots, newton_polish
from .orbits import OrbitProblem
from .results import EquilibriumKind

if TYPE_CHECKING:  # annotations only
    from ..model.model import Model

__all__ = ["EquilibriumPoint", "FoldPoint", "ParametricModel"]

#: Newton steps at most when refining a fold; it converges quadratically from
#: a grid value, in five or six.
FOLD_STEPS = 60
#: A fold's Newton iteration has converged when its relative step is below this
#: (a few ulps), or stalls (stops shrinking) below FOLD_STALL_RTOL.
FOLD_STEP_RTOL = 1e-15
FOLD_STALL_RTOL = 1e-12
#: A refined fold is accepted when ``|dp1/dnu|`` there is below this fraction of
#: the slope FOLD_PROBE (in nu) away from it.  Loose on purpose: a converged
#: iteration leaves ~3e-12 (fig. 4's folds); this only rejects one that wandered off.
FOLD_RESIDUAL_RTOL = 1e-6
FOLD_PROBE = 1e-3
#: Floors that keep a relative size finite where the size is zero.
TINY = 1e-300
#: Newton steps at most for :meth:`ParametricModel.root_near`.
ROOT_NEAR_STEPS = 30


@dataclass(frozen=True)
class EquilibriumPoint:
    """One equilibrium at one set of values: ``nu``, its ``kind`` and ``slope = dp1/dnu`` (Pa).

    ``kind`` is ``centre``, ``saddle``, ``degenerate`` (a double root) or
    ``boundary`` (on a law edge where ``p1`` vanishes or changes sign; the slope
    is the one above the edge).  Unpacks as ``nu, kind, slope``.

    Parameters
    ----------
    nu : float
        The volume fraction.
    kind : EquilibriumKind
        As above.
    slope : float
        ``dp1/dnu``, Pa.

    Examples
    --------
    >>> nu, kind, slope = EquilibriumPoint(0.566, "centre", 1920.5)
    >>> nu, kind, slope
    (0.566, 'centre', 1920.5)
    """

    nu: float
    kind: EquilibriumKind
    slope: float

    def __iter__(self) -> Iterator:
        return iter((self.nu, self.kind, self.slope))

    def to_dict(self) -> dict:
        """The point as plain data for JSON.

        Examples
        --------
        >>> EquilibriumPoint(0.566, "centre", 1920.5).to_dict()
        {'nu': 0.566, 'kind': 'centre', 'slope': 1920.5}
        """
        return {"nu": self.nu, "kind": self.kind, "slope": self.slope}


@dataclass(frozen=True)
class FoldPoint:
    """Where ``p1 = 0`` and ``dp1/dnu = 0``: the volume fraction ``nu`` and the
    ``value`` (SI) of the first quantity varied.  Unpacks as ``nu, value``.

    Parameters
    ----------
    nu : float
        The volume fraction of the fold.
    value : float
        The first varied quantity's value there, SI.

    Examples
    --------
    >>> nu, value = FoldPoint(0.6407, 0.5517)
    >>> nu, value
    (0.6407, 0.5517)
    """

    nu: float
    value: float

    def __iter__(self) -> Iterator[float]:
        return iter((self.nu, self.value))


class ParametricModel:
    """``model`` with the quantities ``names`` free.

    Parameters
    ----------
    model : Model
        A numeric model.
    names : sequence of str
        Layer quantities (``"nu0"``, ``"phi"``) or law parameters as
        ``"<law label>.<parameter>"``.

    Raises
    ------
    ParameterError
        For an unknown name, a contracted model, or a quantity the model
        cannot follow symbolically (the pole of a law that declares no
        domain, moving with it: declare the domain).

    Examples
    --------
    >>> import granosc
    >>> pm = ParametricModel(granosc.scenario_model("fig6").model, ["linear_contact.K"])
    >>> [(round(e.nu, 6), str(e.kind)) for e in pm.equilibria((410.92,))]  # K in N/m
    [(0.566, 'centre'), (0.6, 'saddle'), (0.600935, 'centre')]
    """

    def __init__(self, model, names: Sequence[str]) -> None:
        if getattr(model, "contraction", None) is not None:
            raise ParameterError(
                "sweeps and bifurcation diagrams of a contracted model are not supported: the "
                "contraction's origin is an equilibrium that moves with the swept values; "
                "run an [experiment] instead"
            )
        self.base = model
        self.names = tuple(names)
        self.symbols = tuple(sp.Symbol(f"_lambda{i}", real=True) for i in range(len(self.names)))
        free = model
        for name, sym in zip(self.names, self.symbols, strict=True):
            free = free.with_parameter(name, sym)
        self.model = free
        self.d, self.g = model.number("d"), model.number("g")
        try:
            terms = free.terms
            moving = any(set(self.symbols) & sp.sympify(e).free_symbols for t in terms for _, e in t.domain.edges)
            if moving:
                self._layouts: _Layouts | None = _Layouts(free, terms, self.symbols, self.names)
                return
            _ = free.branches  # made now, so that a law the values break is refused here, named
        except AnalysisError as exc:
            raise ParameterError(f"cannot vary {', '.join(self.names)}: {self._named(str(exc))}") from None
        self._layouts = None
        rng = free.physical_range
        #: the one compiled form: branch functions of (nu, *values)
        self._fixed = _Point(lambda: compile_model(free, free=self.symbols, defer_potential=True), rng.lower, rng.upper)

    def _named(self, text: str) -> str:
        """``text`` with the internal symbols of the varied quantities replaced by their names."""
        return re.sub(r"_lambda(\d+)", lambda m: self.names[int(m.group(1))], text)

    def at(self, values) -> _Point:
        """The compiled model, physical range and edges at ``values``: the same
        for every point where no edge moves, else those of the point's layout.

        Parameters
        ----------
        values : sequence of float
            One value per varied quantity, SI, in the order of ``names``.

        Raises
        ------
        AnalysisError
            Where the laws leave no physical range at these values.

        Examples
        --------
        >>> import granosc
        >>> pm = ParametricModel(granosc.scenario_model("fig6").model, ["linear_contact.nu_star"])
        >>> pm.at((0.605,)).edges
        (0.605,)
        """
        if self._layouts is None:
            return self._fixed
        return self._layouts.at(tuple(float(v) for v in values))

    @cached_property
    def batch(self):
        """The model compiled for the array engine
        (:class:`granosc.numeric.batch.BatchModel`), or ``None`` where it cannot
        take it (an edge that moves with the values, a branch that is not a
        polynomial in ``nu``): then every point goes through the scalar path.

        Examples
        --------
        >>> import granosc
        >>> fig6 = granosc.scenario_model("fig6").model
        >>> [b.degree for b in ParametricModel(fig6, ["linear_contact.K"]).batch.branches]
        [3, 3]
        >>> ParametricModel(fig6, ["linear_contact.nu_star"]).batch is None
        True
        """
        if self._layouts is not None:
            return None
        try:
            around = [float(self.base.quantity(name).value(self.base)) for name in self.names]
        except TypeError:  # a quantity the model leaves symbolic: no typical value
            around = None
        return compile_batch(self.model, self.symbols, centre=float(self.base.nu0), around=around)

    @property
    def moving_edges(self) -> bool:
        """Whether some law edge moves with the varied quantities.

        Examples
        --------
        >>> import granosc
        >>> fig6 = granosc.scenario_model("fig6").model
        >>> ParametricModel(fig6, ["linear_contact.K"]).moving_edges
        False
        >>> ParametricModel(fig6, ["linear_contact.nu_star"]).moving_edges
        True
        """
        return self._layouts is not None

    # -- evaluation -------------------------------------------------------------------

    def p1(self, nu, values) -> np.ndarray | float:
        """``p1`` (Pa) at volume fractions ``nu`` (an array or a number) for one set of ``values``.

        Parameters
        ----------
        nu : float or ndarray
            Volume fractions.
        values : sequence of float
            One value per varied quantity, SI.

        Examples
        --------
        >>> import granosc
        >>> pm = ParametricModel(granosc.scenario_model("fig6").model, ["linear_contact.K"])
        >>> pm.p1([0.59, 0.61], (410.92,)).round(2)  # Pa
        array([  10.34, 7532.96])
        """
        cm = self.at(values).compiled
        if np.ndim(nu) == 0:
            return cm.p1(float(nu), *values)
        return cm.p1_array(nu, *values)

    def dp1(self, nu, values) -> np.ndarray | float:
        """``dp1/dnu`` (Pa) at volume fractions ``nu`` (from the branch above at an edge).

        Parameters
        ----------
        nu : float or ndarray
            Volume fractions.
        values : sequence of float
            One value per varied quantity, SI.

        Examples
        --------
        >>> import granosc
        >>> pm = ParametricModel(granosc.scenario_model("fig6").model, ["linear_contact.K"])
        >>> float(pm.dp1(0.566, (410.92,)))  # Pa
        1920.5025795849351
        """
        cm = self.at(values).compiled
        if np.ndim(nu) == 0:
            return cm.dp1(float(nu), *values)
        return cm.dp1_array(nu, *values)

    def inertia(self, values) -> float:
        """``rho_s H0^2`` at ``values``, kg/m.

        Parameters
        ----------
        values : sequence of float
            One value per varied quantity, SI.

        Examples
        --------
        >>> import granosc
        >>> pm = ParametricModel(granosc.scenario_model("fig6").model, ["H0"])
        >>> pm.inertia((0.032,))  # 2500 kg/m^3 * (0.032 m)^2
        2.56
        """
        return self.at(values).compiled.inertia_of(*values)

    def nu0(self, values) -> float:
        """The steady state ``nu0`` at ``values``.

        Parameters
        ----------
        values : sequence of float
            One value per varied quantity, SI.

        Examples
        --------
        >>> import granosc
        >>> ParametricModel(granosc.scenario_model("fig6").model, ["nu0"]).nu0((0.59,))
        0.59
        """
        return self.at(values).compiled.nu0_of(*values)

    def potential(self, nu, values) -> np.ndarray | float:
        """``U(nu)`` at ``values``, 1/s^2 (compiled on first use).

        Parameters
        ----------
        nu : float or ndarray
            Volume fractions.
        values : sequence of float
            One value per varied quantity, SI.

        Examples
        --------
        >>> import granosc
        >>> pm = ParametricModel(granosc.scenario_model("fig6").model, ["linear_contact.K"])
        >>> pm.potential([0.59], (410.92,)).round(5)  # 1/s^2
        array([-0.08773])
        """
        U = self.at(values).compiled.potential
        if np.ndim(nu) == 0:
            return float(U(float(nu), *values))
        return np.asarray(U(np.asarray(nu, dtype=float), *values), dtype=float) * np.ones_like(nu)

    # -- equilibria -------------------------------------------------------------------------

    def equilibria(self, values) -> list[EquilibriumPoint]:
        """Every equilibrium at ``values``, in order of ``nu``, from the shared root
        finder (:func:`granosc.numeric.roots.model_roots`); edges where ``p1``
        vanishes or changes sign are ``boundary``.

        Parameters
        ----------
        values : sequence of float
            One value per varied quantity, SI.

        Examples
        --------
        >>> import granosc
        >>> pm = ParametricModel(granosc.scenario_model("fig6").model, ["linear_contact.K"])
        >>> [str(e.kind) for e in pm.equilibria((4109.2,))]
        ['centre', 'saddle', 'centre']
        """
        point = self.at(values)
        found = model_roots(point.compiled, values, physical=(point.lower, point.upper))
        out = [
            EquilibriumPoint(
                nu=r.nu,
                slope=r.slope,
                kind=EquilibriumKind.DEGENERATE
                if r.fold
                else EquilibriumKind.CENTRE
                if r.slope > 0
                else EquilibriumKind.SADDLE,
            )
            for r in found.roots
        ]
        out += [
            EquilibriumPoint(nu=e.nu, kind=EquilibriumKind.BOUNDARY, slope=e.slope_above)
            for e in found.edges
            if e.is_root
        ]
        out.sort(key=lambda e: e.nu)
        return out

    def root_near(self, nu_guess: float, values) -> float:
        """The root of ``p1`` that Newton's method reaches from ``nu_guess``.

        Parameters
        ----------
        nu_guess : float
            Where to start, a volume fraction.
        values : sequence of float
            One value per varied quantity, SI.

        Examples
        --------
        >>> import granosc
        >>> pm = ParametricModel(granosc.scenario_model("fig6").model, ["linear_contact.K"])
        >>> round(pm.root_near(0.57, (410.92,)), 9)
        0.566
        """
        cm = self.at(values).compiled
        b = cm.branches[cm.index.of(nu_guess)]
        return newton_polish(b.p1, b.dp1, nu_guess, tuple(values), steps=ROOT_NEAR_STEPS)

    def fold(self, nu_guess: float, value_guess: float, others=()) -> FoldPoint:
        """Refine a fold: ``p1 = 0`` and ``dp1/dnu = 0`` in ``(nu, first value)``,
        the other values fixed at ``others``.

        Parameters
        ----------
        nu_guess : float
            A volume fraction near the fold.
        value_guess : float
            A value of the first varied quantity near the fold, SI.
        others : sequence of float
            The values of the other varied quantities, SI.

        Returns
        -------
        FoldPoint

        Examples
        --------
        >>> import granosc
        >>> fig6 = granosc.scenario_model("fig6").model
        >>> nu, value = ParametricModel(fig6.with_laws(fig6.laws[:1]), ["nu0"]).fold(0.64, 0.55)
        >>> round(nu, 6), round(value, 6)  # the cubic's upper spinodal, reached at nu0 = 0.551659
        (0.64067, 0.551659)
        """

        def branch(nu, lam):
            cm = self.at((lam, *others)).compiled  # an edge may move with lam
            return cm.branches[cm.index.of(nu)]

        def system(nu, lam):
            b, v = branch(nu, lam), (lam, *others)
            return np.array([float(b.p1(nu, *v)), float(b.dp1(nu, *v))])

        def jac(nu, lam):
            b, v = branch(nu, lam), (lam, *others)
            return np.array(
                [
                    [float(b.dp1(nu, *v)), float(b.derivative(0, 1)(nu, *v))],
                    [float(b.derivative(2)(nu, *v)), float(b.derivative(1, 1)(nu, *v))],
                ]
            )

        # Newton on both equations; stop when the step stops shrinking
        z = np.array([nu_guess, value_guess], dtype=float)
        last = math.inf
        for _ in range(FOLD_STEPS):
            F = system(*z)
            try:
                step = np.linalg.solve(jac(*z), -F)
            except np.linalg.LinAlgError:
                break
            size = float(np.max(np.abs(step) / np.maximum(np.abs(z), TINY)))
            z = z + step
            if size < FOLD_STEP_RTOL or (size >= last and size < FOLD_STALL_RTOL):
                break
            last = size
        F = system(*z)
        scale = max(abs(float(branch(z[0], z[1]).dp1(z[0] + FOLD_PROBE, z[1], *others))), TINY)
        if not np.all(np.isfinite(z)) or abs(F[1]) > FOLD_RESIDUAL_RTOL * scale:
            raise AnalysisError(f"fold refinement did not converge near nu = {nu_guess:g}")
        return FoldPoint(nu=float(z[0]), value=float(z[1]))

    # -- orbits ------------------------------------------------------------------------------

    def orbit(self, values, nu: float, rate: float = 0.0):
        """The exact orbit through ``(nu, rate)`` at ``values``: the array engine
        with one point where it takes the point, else the scalar path.

        Parameters
        ----------
        values : sequence of float
            One value per varied quantity, SI.
        nu, rate : float
            The start: volume fraction, and ``d nu/dt`` in 1/s.

        Examples
        --------
        >>> import granosc
        >>> pm = ParametricModel(granosc.scenario_model("fig6").model, ["linear_contact.K"])
        >>> round(pm.orbit((410.92,), 0.6007).frequency_hz, 4)  # Hz
        26.0802
        """
        from .orbits import engine_orbit, orbit_of

        problem = self.orbit_problem(values)
        return engine_orbit(self.batch, values, problem, nu, rate) or orbit_of(problem, nu, rate)

    def orbit_problem(self, values) -> OrbitProblem:
        """The numeric orbit problem at ``values``.

        Parameters
        ----------
        values : sequence of float
            One value per varied quantity, SI.

        Returns
        -------
        granosc.analysis.orbits.OrbitProblem
            What :func:`granosc.analysis.orbits.orbit_of` needs.

        Examples
        --------
        >>> import granosc
        >>> pm = ParametricModel(granosc.scenario_model("fig6").model, ["linear_contact.K"])
        >>> problem = pm.orbit_problem((410.92,))
        >>> problem.inertia, problem.saddles, problem.edges
        (0.64, (0.6,), (0.600933520587,))
        """
        eqs = self.equilibria(values)
        point = self.at(values)
        crit = sorted({e.nu for e in eqs} | set(point.edges))
        saddles = [
            e.nu
            for e in eqs
            if e.kind == EquilibriumKind.SADDLE or (e.kind == EquilibriumKind.BOUNDARY and e.slope < 0)
        ]
        v = tuple(values)
        return OrbitProblem(
            p1=lambda x, v=v: self.p1(x, v),
            potential=lambda x, v=v: self.potential(x, v),
            inertia=self.inertia(v),
            lower=point.lower,
            upper=point.upper,
            critical=tuple(crit),
            saddles=tuple(saddles),
            edges=point.edges,
            d=self.d,
            g=self.g,
        )


class _Point:
    """What the analysis of one point needs: the compiled model and the physical range.

    ``compiled`` may be given as a function that makes it: it is then made on
    first use (a sweep the array engine takes whole never lambdifies the
    scalar path's functions: 0.17 s of a 1,000-point sweep's 0.9 s).
    """

    def __init__(self, compiled: CompiledModel | Callable[[], CompiledModel], lower: float, upper: float) -> None:
        self._compiled = compiled
        self.lower, self.upper = lower, upper

    @cached_property
    def compiled(self) -> CompiledModel:
        return self._compiled if isinstance(self._compiled, CompiledModel) else self._compiled()

    @property
    def edges(self) -> tuple[float, ...]:
        """The interior edges of the branches, increasing."""
        return self.compiled.index.edges


@dataclass
class _Layout:
    """The branches of one order of the edges: formulas compiled once, bounds as functions of the values."""

    labels: tuple[tuple[str, ...], ...]
    functions: tuple[tuple, ...]  # (p1, dp1, expression) per branch
    bounds: tuple  # lower bound of each branch, then the last upper: f(*values)
    range_bounds: tuple  # physical lower, upper: f(*values)


@dataclass
class _Layouts:
    """The layouts of a parametric model whose edges move with the values (see the module)."""

    model: Model
    terms: tuple
    free: tuple[sp.Symbol, ...]
    names: tuple[str, ...]
    _edges: list = field(default_factory=list)
    _cache: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        # every edge as a function of the values, with its identity (law, side);
        # the ends of 0 < nu < 1 too, since an edge may cross them
        self._edges = [(("", "0"), lambda *v: 0.0), (("", "1"), lambda *v: 1.0)]
        for t in self.terms:
            for side, e in t.domain.edges:
                self._edges.append(((t.law.label, str(side)), _function_of(e, self.free)))
        self._potential, self._inertia, self._nu0 = compile_layer(self.model, self.free, defer_potential=True)

    def key(self, values: tuple[float, ...]) -> tuple:
        """The order of the edges at ``values`` (ties kept as ties): points with
        one key have the same laws acting between the same edges."""
        placed = sorted((float(f(*values)), ident) for ident, f in self._edges)
        return tuple((ident, i > 0 and x == placed[i - 1][0]) for i, (x, ident) in enumerate(placed))

    def at(self, values: tuple[float, ...]) -> _Point:
        key = self.key(values)
        layout = self._cache.get(key)
        if layout is None:
            layout = self._cache[key] = self._lay_out(values)
        lo, hi = (float(f(*values)) for f in layout.range_bounds)
        bounds = [float(f(*values)) for f in layout.bounds]
        pieces = zip(itertools.pairwise(bounds), layout.labels, layout.functions, strict=True)
        branches = tuple(
            CompiledBranch(lower=a, upper=b, labels=labels, p1=p, dp1=dp, expression=expr, free=self.free)
            for (a, b), labels, (p, dp, expr) in pieces
        )
        return _Point(
            CompiledModel(
                branches=branches, potential=self._potential, inertia_of=self._inertia, nu0_of=self._nu0, free=self.free
            ),
            lo,
            hi,
        )

    def _lay_out(self, values: tuple[float, ...]) -> _Layout:
        at = {sym: sp.Float(v) for sym, v in zip(self.free, values, strict=True)}
        try:
            rng = physical_range(self.terms, at)
            edges = law_edges(self.terms, at)
            branches = smooth_branches(self.terms, rng, edges, self.model.steady_pressure, self.model.nu0, {}, at)
        except GranoscError as exc:
            raise AnalysisError(f"at {_values_text(self.names, values)}: {exc}") from None
        functions = tuple(
            (
                compile_expression(b.p1_extended, free=self.free),
                compile_expression(sp.diff(b.p1_extended, symbols.nu), free=self.free),
                b.p1_extended,
            )
            for b in branches
        )
        bounds = tuple(_function_of(b.lower_expr, self.free) for b in branches) + (
            _function_of(branches[-1].upper_expr, self.free),
        )
        return _Layout(
            labels=tuple(b.labels for b in branches),
            functions=functions,
            bounds=bounds,
            range_bounds=(_function_of(rng.lower_expr, self.free), _function_of(rng.upper_expr, self.free)),
        )


def _function_of(expr: sp.Expr, free: tuple[sp.Symbol, ...]):
    """``expr`` (in the free quantities only) as a function of the values."""
    return compile_expression(sp.sympify(expr), variable=None, free=free)


def _values_text(names, values) -> str:
    return ", ".join(f"{name} = {v:.6g}" for name, v in zip(names, values, strict=True))


def values_of(name: str, values) -> np.ndarray:
    """The values a quantity ``name`` is to take, as a 1-D float array (SI).

    Raises
    ------
    ParameterError
        Naming the quantity, for anything but a non-empty list of finite numbers.
    """
    if isinstance(values, np.ndarray) and values.dtype.kind in "fiu":  # an array of numbers: checked as a whole
        arr = values.astype(float, copy=False)
        if arr.ndim == 1 and len(arr) and np.all(np.isfinite(arr)):
            return arr
    try:
        arr = np.asarray([expect_real(f"values of {name}", v) for v in values], dtype=float)
    except TypeError:  # not iterable
        raise ParameterError(f"values of {name} = {clip(repr(values))}: expected a list of numbers") from None
    if arr.ndim != 1 or not len(arr) or not np.all(np.isfinite(arr)):
        raise ParameterError(f"values of {name}: expected a non-empty list of finite numbers")
    return arr


def concrete(model, names, values):
    """``model`` with the quantities ``names`` set to ``values`` (numbers)."""
    for name, value in zip(names, values, strict=True):
        model = model.with_parameter(name, float(value))
    return model
