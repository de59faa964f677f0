"""The time integrators the oscillator can use: scipy's ``solve_ivp`` methods by name.

The names are the one list that ``[solve] method`` in a model file and
:func:`granosc.solve` accept; the classes are imported on first use, so that
reading a model file does not import ``scipy.integrate``.
"""

from __future__ import annotations

import sys
from typing import Any

from ..errors import ParameterError, clip

__all__ = [
    "SOLVER_METHODS",
    "IMPLICIT_METHODS",
    "check_method",
    "integrator",
    "RTOL_MIN",
    "RTOL_MAX",
    "ATOL_MIN",
    "ATOL_MAX",
    "check_tolerance",
    "METHOD_ORDER",
]

#: The order of accuracy of each method (BDF and LSODA vary theirs, up to
#: 5), for estimates of the steps a run needs: ``rtol ** (-1 / order)`` a
#: period, times a factor that keeps it below what they take.
METHOD_ORDER: dict[str, int] = {"DOP853": 8, "RK45": 5, "RK23": 3, "Radau": 5, "BDF": 5, "LSODA": 5}
#: The smallest relative tolerance the integrators honour: scipy raises a
#: smaller one to 100 machine epsilons, with a UserWarning on stderr.
RTOL_MIN = 100 * sys.float_info.epsilon
#: The largest relative tolerance that still locates turning points and edge
#: crossings on a step's dense output (0.9 gives NaN steps).
RTOL_MAX = 0.1
#: Absolute tolerances (of ``nu1``, a volume fraction; of ``w``, 1/s) outside
#: ``[ATOL_MIN, ATOL_MAX]`` overflow scipy's first-step estimate (1e-300) or
#: let steps jump across edges (1e300).
ATOL_MIN = 1e-30
ATOL_MAX = 0.1

#: Integration methods of scipy's ``solve_ivp`` (explicit Runge-Kutta first).
SOLVER_METHODS: tuple[str, ...] = ("DOP853", "RK45", "RK23", "Radau", "BDF", "LSODA")
#: The implicit ones: they are given the model's exact Jacobian.
IMPLICIT_METHODS: frozenset[str] = frozenset({"Radau", "BDF", "LSODA"})


def check_method(method: object) -> str:
    """``method`` if it names an integrator; else :class:`ParameterError` naming the choices."""
    if method not in SOLVER_METHODS:
        raise ParameterError(f"method = {clip(repr(method))}: expected one of {', '.join(SOLVER_METHODS)}")
    return method


def integrator(method: str) -> Any:
    """The scipy ``OdeSolver`` class called ``method``."""
    from scipy import integrate

    return getattr(integrate, check_method(method))


def check_tolerance(name: str, value: float, lower: float, upper: float) -> float:
    """``value`` of the tolerance ``name`` if ``lower <= value <= upper``;
    else :class:`ParameterError` naming the range (:data:`RTOL_MIN`, ...)."""
    if not lower <= value <= upper:
        raise ParameterError(
            f"{name} = {value!r}: expected {lower:.3g} <= {name} <= {upper:.3g} (the integrators "
            f"fail or override the tolerance outside it)"
        )
    return value
