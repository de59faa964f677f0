"""The layer: the steady state and the constants of the oscillator.

A :class:`Layer` holds what the paper's homogeneous oscillator needs besides
the pressure laws: the grains (``d``, ``rho_s``, ``g``), the steady flow
(``phi``, ``H0``, ``nu0``) and, optionally, the steady temperature ``T0`` and
pressure ``p0``.  Quantities not given are computed, when a law needs them, by
the relation that provides them (``T0`` by Jenkins-Berzi, ``p0`` hydrostatic);
parameters of those relations (``e``, ``c_hat``, ...) can be given here too.

Values are SI numbers, strings with a fixed unit, or sympy expressions (left
symbolic in the analysis).
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

import sympy as sp

from .. import symbols
from ..errors import ParameterError, clip
from ..laws import LAYER_PARAMETERS, Value, as_value

__all__ = ["Layer", "LAYER_PARAMETERS"]


class Layer:
    """Steady state and constants of the layer.

    Each value is an SI number, a string with a fixed unit (``"17.5 deg"``,
    ``"0.4 mm"``) or a sympy expression.

    Parameters
    ----------
    *positional
        Refused: the quantities are given by name (``Layer(0.4e-3)`` is a
        ParameterError saying so).
    d : grain diameter, m
    rho_s : grain material density, kg/m^3
    g : gravitational acceleration, m/s^2
    phi : inclination, rad
    H0 : steady depth, m
    nu0 : steady-state volume fraction
    T0 : steady granular temperature, m^2/s^2 (default: from its relation)
    p0 : steady pressure, Pa (default: from its relation)
    **relation_parameters
        Parameters of the relations that compute missing quantities
        (``e``, ``c_hat``, ``y_over_H``).

    Raises
    ------
    granosc.ParameterError
        A value out of its range (``0 < phi < pi/2``, ``0 < nu0 < 1``, ...) or
        in a unit of the wrong dimension; a value given by position.

    Examples
    --------
    >>> layer = Layer(d=0.4e-3, rho_s=2500, g=9.81, phi="17.5 deg", H0=0.016, nu0=0.600)
    >>> layer.number("phi")  # rad
    0.30543261909900765
    >>> Layer(nu0=1.2)
    Traceback (most recent call last):
    ...
    granosc.errors.ParameterError: layer: nu0 = 1.2 is out of range; expected 0 < nu0 < 1
    """

    def __init__(
        self,
        *positional: Any,
        d: Any = None,
        rho_s: Any = None,
        g: Any = None,
        phi: Any = None,
        H0: Any = None,
        nu0: Any = None,
        T0: Any = None,
        p0: Any = None,
        **relation_parameters: Any,
    ) -> None:
        if positional:  # Layer(0.4e-3, ...) would otherwise be Python's TypeError, naming no quantity
            raise ParameterError(
                f"Layer takes its quantities by name (Layer(d=..., rho_s=..., nu0=...)), got "
                f"{len(positional)} positional value{'s' if len(positional) > 1 else ''}: "
                f"{clip(repr(positional))}"
            )
        for key in relation_parameters:
            if not isinstance(key, str) or not key.isidentifier():
                raise ParameterError(f"Layer: {clip(repr(key))} is not a quantity name")
        given = {"d": d, "rho_s": rho_s, "g": g, "phi": phi, "H0": H0, "nu0": nu0, "T0": T0, "p0": p0}
        values: dict[str, Value] = {}
        for name, value in given.items():
            if value is not None:
                values[name] = LAYER_PARAMETERS[name].validate(value, "layer")
        self._values = MappingProxyType(values)
        self._options = MappingProxyType(dict(relation_parameters))

    @classmethod
    def symbolic(cls, **overrides: Any) -> Layer:
        """A layer whose every quantity is its symbol, except ``overrides``.

        Parameters
        ----------
        **overrides : float, str or sympy expression
            Quantities given a value (SI), as in :class:`Layer`.

        Examples
        --------
        >>> Layer.symbolic(nu0=0.6)
        Layer(d=d, rho_s=rho_s, g=g, phi=phi, H0=H0, nu0=0.600000000000000, T0=T0, p0=p0)
        """
        values: dict[str, Any] = dict(symbols.LAYER_SYMBOLS)
        values.update(overrides)
        return cls(**values)

    @property
    def values(self) -> Mapping[str, Value]:
        """The quantities given (sympy numbers or expressions, SI), by name.

        Examples
        --------
        >>> dict(Layer(d="0.4 mm", nu0=0.6).values)
        {'d': 0.000400000000000000, 'nu0': 0.600000000000000}
        """
        return self._values

    @property
    def relation_parameters(self) -> Mapping[str, Any]:
        """Parameters for the relations (``e``, ``c_hat``, ...), as given.

        Examples
        --------
        >>> dict(Layer(nu0=0.6, e=0.6, c_hat=0.5).relation_parameters)
        {'e': 0.6, 'c_hat': 0.5}
        """
        return self._options

    def get(self, name: str) -> Value | None:
        """The quantity ``name`` as given (sympy, SI), or ``None``.

        Parameters
        ----------
        name : str
            A layer quantity (``"H0"``, ``"nu0"``, ...).

        Examples
        --------
        >>> Layer(H0=0.016).get("H0"), Layer(H0=0.016).get("T0")
        (0.0160000000000000, None)
        """
        return self._values.get(name)

    def number(self, name: str) -> float | None:
        """The quantity ``name`` as a float, if given as a number.

        Parameters
        ----------
        name : str
            A layer quantity; the float is in its SI unit.

        Examples
        --------
        >>> Layer(phi="17.5 deg").number("phi"), Layer.symbolic().number("phi")
        (0.30543261909900765, None)
        """
        v = self._values.get(name)
        return None if v is None else as_value(v)

    def replace(self, **changes: Any) -> Layer:
        """A copy with some quantities changed (``None`` removes one).

        Parameters
        ----------
        **changes : float, str, sympy expression or None
            Layer quantities or relation parameters by name, SI.

        Examples
        --------
        >>> Layer(nu0=0.6, H0=0.016).replace(nu0=0.61, H0=None, e=0.7)
        Layer(nu0=0.610000000000000, e=0.7)
        """
        values: dict[str, Any] = dict(self._values)
        values.update({k: v for k, v in changes.items() if k in LAYER_PARAMETERS})
        options = dict(self._options)
        options.update({k: v for k, v in changes.items() if k not in LAYER_PARAMETERS})
        values = {k: v for k, v in values.items() if v is not None}
        return Layer(**values, **options)

    def key(self) -> tuple:
        """A hashable key of the values and relation parameters (equal layers
        have equal keys; exact and float values differ).

        Examples
        --------
        >>> Layer(nu0=0.6).key() == Layer(nu0="0.6").key(), Layer(nu0=0.6).key() == Layer(nu0="3/5").key()
        (True, False)
        """
        return (
            tuple(sorted((k, sp.srepr(v)) for k, v in self._values.items())),
            tuple(sorted((k, repr(v)) for k, v in self._options.items())),
        )

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Layer) and self.key() == other.key()

    def __hash__(self) -> int:
        return hash(self.key())

    def __repr__(self) -> str:
        parts = [f"{k}={v}" for k, v in self._values.items()] + [f"{k}={v!r}" for k, v in self._options.items()]
        return f"Layer({', '.join(parts)})"
