"""A model with some quantities left free, compiled once for many values.

Sweeps and bifurcation diagrams evaluate one model at thousands of parameter
values.  Rebuilding the model symbolically for each would cost tenths of a
second a point; instead the chosen quantities (``nu0``, ``phi``,
``linear_contact.K``, ...) are made sympy symbols, the model's branches,
derivatives and potential are compiled once to numpy functions of
``(nu, *values)``, and each point only evaluates them.  Relations follow the
symbols (``T0`` as a function of ``phi``), so a quantity upstream of a
relation can be varied too.

The law edges must not depend on the varied quantities (they fix the
branches); varying ``nu_star`` is refused with a clear error.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np
import sympy as sp

from ..errors import AnalysisError, ParameterError
from ..numeric.compile import compile_model
from ..numeric.roots import model_roots, newton_polish
from .orbits import OrbitProblem
from .results import EquilibriumKind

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
    """

    nu: float
    kind: EquilibriumKind
    slope: float

    def __iter__(self) -> Iterator:
        return iter((self.nu, self.kind, self.slope))

    def to_dict(self) -> dict:
        return {"nu": self.nu, "kind": self.kind, "slope": self.slope}


@dataclass(frozen=True)
class FoldPoint:
    """Where ``p1 = 0`` and ``dp1/dnu = 0``: the volume fraction ``nu`` and the
    ``value`` (SI) of the first quantity varied.  Unpacks as ``nu, value``."""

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
        For an unknown name, or one that moves a law edge.
    """

    def __init__(self, model, names: Sequence[str]) -> None:
        if getattr(model, "contraction", None) is not None:
            raise ParameterError("sweeps and bifurcation diagrams of a contracted model are not supported: the "
                                 "contraction's origin is an equilibrium that moves with the swept values; "
                                 "run an [experiment] instead")
        self.base = model
        self.names = tuple(names)
        self.symbols = tuple(sp.Symbol(f"_lambda{i}", real=True) for i in range(len(self.names)))
        free = model
        for name, sym in zip(self.names, self.symbols):
            free = free.with_parameter(name, sym)
        self.model = free
        try:
            free.branches
        except AnalysisError as exc:
            raise ParameterError(f"cannot vary {', '.join(self.names)}: {exc}") from None
        self.lower, self.upper = free.physical_range.lower, free.physical_range.upper
        #: the one compiled form: branch functions of (nu, *values)
        self.compiled = compile_model(free, free=self.symbols, defer_potential=True)
        self.edges = self.compiled.index.edges
        self.d, self.g = model.number("d"), model.number("g")

    # -- evaluation -------------------------------------------------------------------

    def p1(self, nu, values) -> np.ndarray:
        """``p1`` (Pa) at volume fractions ``nu`` (an array or a number) for one set of ``values``."""
        if np.ndim(nu) == 0:
            return self.compiled.p1(float(nu), *values)
        return self.compiled.p1_array(nu, *values)

    def dp1(self, nu, values) -> np.ndarray:
        """``dp1/dnu`` (Pa) at volume fractions ``nu`` (from the branch above at an edge)."""
        if np.ndim(nu) == 0:
            return self.compiled.dp1(float(nu), *values)
        return self.compiled.dp1_array(nu, *values)

    def inertia(self, values) -> float:
        """``rho_s H0^2`` at ``values``, kg/m."""
        return self.compiled.inertia_of(*values)

    def nu0(self, values) -> float:
        """The steady state ``nu0`` at ``values``."""
        return self.compiled.nu0_of(*values)

    def potential(self, nu, values) -> np.ndarray:
        """``U(nu)`` at ``values``, 1/s^2 (compiled on first use)."""
        if np.ndim(nu) == 0:
            return float(self.compiled.potential(float(nu), *values))
        return np.asarray(self.compiled.potential(np.asarray(nu, dtype=float), *values), dtype=float) \
            * np.ones_like(nu)

    # -- equilibria -------------------------------------------------------------------------

    def equilibria(self, values) -> list[EquilibriumPoint]:
        """Every equilibrium at ``values``, in order of ``nu``, from the shared root
        finder (:func:`granosc.numeric.roots.model_roots`); edges where ``p1``
        vanishes or changes sign are ``boundary``."""
        found = model_roots(self.compiled, values, physical=(self.lower, self.upper))
        out = [EquilibriumPoint(nu=r.nu, slope=r.slope, kind=EquilibriumKind.DEGENERATE if r.fold
                                else EquilibriumKind.CENTRE if r.slope > 0 else EquilibriumKind.SADDLE)
               for r in found.roots]
        out += [EquilibriumPoint(nu=e.nu, kind=EquilibriumKind.BOUNDARY, slope=e.slope_above)
                for e in found.edges if e.is_root]
        out.sort(key=lambda e: e.nu)
        return out

    def root_near(self, nu_guess: float, values) -> float:
        """The root of ``p1`` that Newton's method reaches from ``nu_guess``."""
        b = self.compiled.branches[self.compiled.index.of(nu_guess)]
        return newton_polish(b.p1, b.dp1, nu_guess, tuple(values), steps=ROOT_NEAR_STEPS)

    def fold(self, nu_guess: float, value_guess: float, others=()) -> FoldPoint:
        """Refine a fold: ``p1 = 0`` and ``dp1/dnu = 0`` in ``(nu, first value)``,
        the other values fixed at ``others``."""
        cm = self.compiled

        def branch(nu):
            return cm.branches[cm.index.of(nu)]

        def system(nu, lam):
            b, v = branch(nu), (lam, *others)
            return np.array([float(b.p1(nu, *v)), float(b.dp1(nu, *v))])

        def jac(nu, lam):
            b, v = branch(nu), (lam, *others)
            return np.array([[float(b.dp1(nu, *v)), float(b.derivative(0, 1)(nu, *v))],
                             [float(b.derivative(2)(nu, *v)), float(b.derivative(1, 1)(nu, *v))]])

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
            if size < FOLD_STEP_RTOL or size >= last and size < FOLD_STALL_RTOL:
                break
            last = size
        F = system(*z)
        scale = max(abs(float(branch(z[0]).dp1(z[0] + FOLD_PROBE, z[1], *others))), TINY)
        if not np.all(np.isfinite(z)) or abs(F[1]) > FOLD_RESIDUAL_RTOL * scale:
            raise AnalysisError(f"fold refinement did not converge near nu = {nu_guess:g}")
        return FoldPoint(nu=float(z[0]), value=float(z[1]))

    # -- orbits ------------------------------------------------------------------------------

    def orbit_problem(self, values) -> OrbitProblem:
        """The numeric orbit problem at ``values``."""
        eqs = self.equilibria(values)
        crit = sorted({e.nu for e in eqs} | set(self.edges))
        saddles = [e.nu for e in eqs if e.kind == EquilibriumKind.SADDLE
                   or (e.kind == EquilibriumKind.BOUNDARY and e.slope < 0)]
        v = tuple(values)
        return OrbitProblem(
            p1=lambda x, v=v: self.p1(x, v), potential=lambda x, v=v: self.potential(x, v),
            inertia=self.inertia(v), lower=self.lower, upper=self.upper, critical=tuple(crit),
            saddles=tuple(saddles), edges=self.edges, d=self.d, g=self.g,
        )


def concrete(model, names, values):
    """``model`` with the quantities ``names`` set to ``values`` (numbers)."""
    for name, value in zip(names, values):
        model = model.with_parameter(name, float(value))
    return model
