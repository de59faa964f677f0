"""Reductions along the last, short axis of an array: one result per row.

The array engine (:mod:`granosc.numeric.batch`) keeps a few values per point
(its equilibria, critical points, cuts) as arrays of shape ``(points, m)``
with ``m`` of 2 to 10.  numpy reduces along such a short, contiguous axis
slowly: ``np.max(a, axis=1)`` on ``(16384, 5)`` doubles takes 650 us, where
the same maximum taken column by column (``np.maximum`` of ``m`` strided
columns) takes 33 us; ``np.any`` 340 us against some 20.  These functions
are those reductions, column by column, with numpy's results exactly
(maxima and minima propagate NaN as ``np.max`` does; counts are integers).
"""

from __future__ import annotations

import numpy as np

__all__ = ["row_any", "row_max", "row_min", "row_count", "row_first"]


def _columns(a: np.ndarray):
    return (a[..., j] for j in range(a.shape[-1]))


def row_any(a: np.ndarray) -> np.ndarray:
    """``np.any(a, axis=-1)``."""
    a = np.asarray(a)
    out = np.zeros(a.shape[:-1], dtype=bool)
    for column in _columns(a):
        np.logical_or(out, column, out=out)
    return out


def _extreme(ufunc, a: np.ndarray, initial: float | None) -> np.ndarray:
    a = np.asarray(a)
    if initial is None:
        if a.shape[-1] == 0:
            raise ValueError("zero-size rows and no initial value")
        out = np.array(a[..., 0], dtype=np.result_type(a, float), copy=True)
        rest = range(1, a.shape[-1])
    else:
        out = np.full(a.shape[:-1], initial, dtype=np.result_type(a, float))
        rest = range(a.shape[-1])
    for j in rest:
        ufunc(out, a[..., j], out=out)
    return out


def row_max(a: np.ndarray, initial: float | None = None) -> np.ndarray:
    """``np.max(a, axis=-1, initial=initial)`` (NaN where a row holds one)."""
    return _extreme(np.maximum, a, initial)


def row_min(a: np.ndarray, initial: float | None = None) -> np.ndarray:
    """``np.min(a, axis=-1, initial=initial)`` (NaN where a row holds one)."""
    return _extreme(np.minimum, a, initial)


def row_count(a: np.ndarray) -> np.ndarray:
    """``np.sum(a, axis=-1)`` of a boolean array: how many are true in each row (int64)."""
    a = np.asarray(a)
    out = np.zeros(a.shape[:-1], dtype=np.int64)
    for column in _columns(a):
        out += column
    return out


def row_first(a: np.ndarray) -> np.ndarray:
    """``np.argmax(a, axis=-1)`` of a boolean array: the index of each row's first
    true value, 0 where there is none (int64)."""
    a = np.asarray(a)
    out = np.zeros(a.shape[:-1], dtype=np.int64)
    for j in range(a.shape[-1] - 1, -1, -1):
        out[a[..., j]] = j
    return out
