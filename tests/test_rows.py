"""The engine's reductions along short rows (granosc.numeric.rows) equal numpy's, bit for bit."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from granosc.numeric.rows import row_any, row_count, row_first, row_max, row_min

shapes = st.tuples(st.integers(0, 40), st.integers(0, 4), st.integers(0, 9)).map(
    lambda s: s[::2] if s[1] == 0 else s  # 2-D (points, m) and 3-D (points, k, m)
)
floats = st.floats(allow_nan=True, allow_infinity=True, width=64)


def same(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and a.dtype.kind == b.dtype.kind and np.array_equal(a, b, equal_nan=True)


@settings(max_examples=200, deadline=None)
@given(hnp.arrays(np.float64, shapes, elements=floats), st.sampled_from([None, 0.0, -np.inf, np.inf, 3.5]))
def test_row_max_and_min_are_numpy_s(a, initial):
    if a.shape[-1] == 0 and initial is None:
        with pytest.raises(ValueError, match="zero-size"):
            row_max(a)
        return
    kw = {} if initial is None else {"initial": initial}
    assert same(row_max(a, initial), np.max(a, axis=-1, **kw))
    assert same(row_min(a, initial), np.min(a, axis=-1, **kw))


@settings(max_examples=200, deadline=None)
@given(hnp.arrays(np.bool_, shapes))
def test_boolean_reductions_are_numpy_s(a):
    assert same(row_any(a), np.any(a, axis=-1))
    assert same(row_count(a), np.sum(a, axis=-1))
    if a.shape[-1]:
        assert same(row_first(a), np.argmax(a, axis=-1))
    else:
        assert same(row_first(a), np.zeros(a.shape[:-1], dtype=np.int64))


def test_a_nan_in_a_row_is_that_row_s_maximum_and_minimum():
    a = np.array([[1.0, np.nan, 3.0], [1.0, 2.0, 3.0]])
    assert np.isnan(row_max(a)[0]) and row_max(a)[1] == 3.0
    assert np.isnan(row_min(a, initial=0.0)[0]) and row_min(a, initial=0.0)[1] == 0.0
