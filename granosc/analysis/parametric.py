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
from collections.abc import Sequence

import numpy as np
import sympy as sp
from scipy import optimize

from .. import symbols
from ..errors import AnalysisError, ParameterError
from .orbits import OrbitProblem

__all__ = ["ParametricModel"]

#: Grid points per branch when bracketing roots.
GRID = 600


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
            branches = free.branches
        except AnalysisError as exc:
            raise ParameterError(f"cannot vary {', '.join(self.names)}: {exc}") from None
        self.lower, self.upper = free.physical_range.lower, free.physical_range.upper
        args = (symbols.nu, *self.symbols)
        lam = lambda e: sp.lambdify(args, sp.sympify(e).xreplace({sp.zoo: sp.oo}), modules="numpy", cse=True)
        self.cuts = np.array([b.upper for b in branches[:-1]])
        self.branch_bounds = [(b.lower, b.upper) for b in branches]
        self._f = [lam(b.p1_extended) for b in branches]
        self._fx = [lam(sp.diff(b.p1_extended, symbols.nu)) for b in branches]
        self._fxx = [lam(sp.diff(b.p1_extended, symbols.nu, 2)) for b in branches]
        self._fl = [lam(sp.diff(b.p1_extended, self.symbols[0])) for b in branches]
        self._fxl = [lam(sp.diff(b.p1_extended, symbols.nu, self.symbols[0])) for b in branches]
        self.edges = tuple(sorted({b.lower for b in branches[1:]}))
        scalar = lambda e: sp.lambdify(self.symbols, sp.sympify(e), modules="numpy")
        self._inertia = scalar(free.inertia)
        self._nu0 = scalar(free.nu0)
        self._potential = None
        self.d, self.g = model.number("d"), model.number("g")

    # -- evaluation -------------------------------------------------------------------

    def _eval(self, funcs, nu, values):
        if np.ndim(nu) == 0:  # the scalar calls of root finders: no masks
            i = int(np.searchsorted(self.cuts, nu, side="right"))
            return float(funcs[i](float(nu), *values))
        nu = np.asarray(nu, dtype=float)
        out = np.empty_like(nu)
        index = np.searchsorted(self.cuts, nu, side="right")
        for i, f in enumerate(funcs):
            mask = index == i
            if np.any(mask):
                out[mask] = f(nu[mask], *values)
        return out

    def p1(self, nu, values) -> np.ndarray:
        """``p1`` (Pa) at volume fractions ``nu`` for one set of ``values``."""
        return self._eval(self._f, nu, values)

    def dp1(self, nu, values) -> np.ndarray:
        return self._eval(self._fx, nu, values)

    def inertia(self, values) -> float:
        return float(self._inertia(*values))

    def nu0(self, values) -> float:
        return float(self._nu0(*values))

    def potential(self, nu, values) -> np.ndarray:
        if self._potential is None:
            self._potential = sp.lambdify((symbols.nu, *self.symbols), self.model.potential, modules="numpy", cse=True)
        if np.ndim(nu) == 0:
            return float(self._potential(float(nu), *values))
        return np.asarray(self._potential(np.asarray(nu, dtype=float), *values), dtype=float) * np.ones_like(nu)

    # -- equilibria -------------------------------------------------------------------------

    def equilibria(self, values) -> list[tuple[float, str, float]]:
        """``(nu, kind, dp1/dnu)`` of every equilibrium, by bracketing on a grid
        per branch and polishing; edges where ``p1`` changes sign are ``boundary``."""
        out = []
        for i, (lo, hi) in enumerate(self.branch_bounds):
            f, fx = self._f[i], self._fx[i]
            width = hi - lo
            x = lo + width * 0.5 * (1 - np.cos(np.linspace(0.0, math.pi, GRID)))  # denser near the ends
            x = np.clip(x, lo + 1e-12 * width, hi - 1e-12 * width)
            with np.errstate(all="ignore"):
                y = np.asarray(f(x, *values), dtype=float) * np.ones_like(x)
            with np.errstate(all="ignore"):
                dy = np.asarray(fx(x, *values), dtype=float) * np.ones_like(x)
            good = np.isfinite(y) & np.isfinite(dy)
            fz = lambda z: float(f(z, *values))
            brackets = [(x[k], x[k + 1]) for k in
                        np.nonzero(good[:-1] & good[1:] & (np.sign(y[:-1]) * np.sign(y[1:]) < 0))[0]]
            # two roots in one cell (near a fold): f keeps its sign at the cell
            # ends but its slope changes sign inside, at an extremum past zero
            for k in np.nonzero(good[:-1] & good[1:] & (np.sign(y[:-1]) * np.sign(y[1:]) > 0)
                                & (np.sign(dy[:-1]) * np.sign(dy[1:]) < 0))[0]:
                xe = optimize.brentq(lambda z: float(fx(z, *values)), x[k], x[k + 1], xtol=1e-15)
                if fz(xe) * y[k] < 0:
                    brackets += [(x[k], xe), (xe, x[k + 1])]
            for a_, b_ in brackets:
                r = optimize.brentq(fz, a_, b_, xtol=1e-15, rtol=4 * np.finfo(float).eps)
                slope = float(fx(r, *values))
                out.append((r, "centre" if slope > 0 else "saddle", slope))
            for k in np.nonzero(good & (y == 0.0))[0]:
                slope = float(fx(x[k], *values))
                out.append((float(x[k]), "centre" if slope > 0 else "saddle", slope))
        for e in self.edges:
            below, above = float(self.p1(np.array([e - 1e-13]), values)[0]), float(self.p1(np.array([e]), values)[0])
            if below * above < 0:
                out.append((e, "boundary", float(self.dp1(np.array([e]), values)[0])))
        out.sort()
        # a double root (fold) shows up as two roots a rounding apart
        merged: list[tuple[float, str, float]] = []
        for r in out:
            if merged and abs(r[0] - merged[-1][0]) < 1e-8 and "boundary" not in (r[1], merged[-1][1]):
                merged[-1] = (0.5 * (r[0] + merged[-1][0]), "degenerate", 0.0)
            else:
                merged.append(r)
        return merged

    def root_near(self, nu_guess: float, values) -> float:
        """The root of ``p1`` nearest ``nu_guess`` (Newton, then bracketing)."""
        i = int(np.searchsorted(self.cuts, nu_guess, side="right"))
        f, fx = self._f[i], self._fx[i]
        x = nu_guess
        for _ in range(30):
            d = float(fx(x, *values))
            if d == 0 or not math.isfinite(d):
                break
            step = float(f(x, *values)) / d
            x -= step
            if abs(step) < 1e-16:
                break
        return x

    def fold(self, nu_guess: float, value_guess: float, others=()) -> tuple[float, float]:
        """Refine a fold: ``p1 = 0`` and ``dp1/dnu = 0`` in ``(nu, first value)``."""
        def branch_of(nu):
            return int(np.searchsorted(self.cuts, nu, side="right"))

        def system(z):
            nu, lam = z
            i = branch_of(nu)
            v = (lam, *others)
            return [float(self._f[i](nu, *v)), float(self._fx[i](nu, *v))]

        def jac(z):
            nu, lam = z
            i = branch_of(nu)
            v = (lam, *others)
            return [[float(self._fx[i](nu, *v)), float(self._fl[i](nu, *v))],
                    [float(self._fxx[i](nu, *v)), float(self._fxl[i](nu, *v))]]

        # Newton on both equations; stop when the step stops shrinking
        z = np.array([nu_guess, value_guess], dtype=float)
        last = math.inf
        for _ in range(60):
            F = np.array(system(z))
            try:
                step = np.linalg.solve(np.array(jac(z)), -F)
            except np.linalg.LinAlgError:
                break
            size = float(np.max(np.abs(step) / np.maximum(np.abs(z), 1e-300)))
            z = z + step
            if size < 1e-15 or size >= last and size < 1e-12:
                break
            last = size
        F = np.array(system(z))
        scale = max(abs(float(self._fx[int(np.searchsorted(self.cuts, z[0], side="right"))](z[0] + 1e-3, z[1], *others))), 1e-300)
        if not np.all(np.isfinite(z)) or abs(F[1]) > 1e-6 * scale:
            raise AnalysisError(f"fold refinement did not converge near nu = {nu_guess:g}")
        return float(z[0]), float(z[1])

    # -- orbits ------------------------------------------------------------------------------

    def orbit_problem(self, values) -> OrbitProblem:
        """The numeric orbit problem at ``values``."""
        eqs = self.equilibria(values)
        crit = sorted({nu for nu, _, _ in eqs} | set(self.edges))
        saddles = [nu for nu, kind, slope in eqs if kind == "saddle" or (kind == "boundary" and slope < 0)]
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
