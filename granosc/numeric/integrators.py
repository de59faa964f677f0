"""The time integrators the oscillator can use: scipy's ``solve_ivp`` methods by name.

The names are the one list that ``[solve] method`` in a model file and
:func:`granosc.solve` accept; the classes are imported on first use, so that
reading a model file does not import ``scipy.integrate``.
"""

from __future__ import annotations

from typing import Any

from ..errors import ParameterError

__all__ = ["SOLVER_METHODS", "IMPLICIT_METHODS", "check_method", "integrator"]

#: Integration methods of scipy's ``solve_ivp`` (explicit Runge-Kutta first).
SOLVER_METHODS: tuple[str, ...] = ("DOP853", "RK45", "RK23", "Radau", "BDF", "LSODA")
#: The implicit ones: they are given the model's exact Jacobian.
IMPLICIT_METHODS: frozenset[str] = frozenset({"Radau", "BDF", "LSODA"})


def check_method(method: object) -> str:
    """``method`` if it names an integrator; else :class:`ParameterError` naming the choices."""
    if method not in SOLVER_METHODS:
        raise ParameterError(f"method = {method!r}: expected one of {', '.join(SOLVER_METHODS)}")
    return method  # type: ignore[return-value]


def integrator(method: str) -> Any:
    """The scipy ``OdeSolver`` class called ``method``."""
    from scipy import integrate

    return getattr(integrate, check_method(method))
