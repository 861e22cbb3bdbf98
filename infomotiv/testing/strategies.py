"""Hypothesis strategies for sensor streams, for property tests of estimators.

A sensor stream is a float64 array of shape (T, d), time in rows, as a task
records it. The strategies cover what an estimator must get right:

* :func:`continuous_streams`: any finite values over a wide range;
* :func:`discrete_streams`: symbols 0..k-1 (as float64, or as integers with
  ``dtype=np.int64``), like binned or quantised sensors;
* :func:`tied_streams`: values from a coarse grid, so ties and repeated rows
  are the rule (the k-NN estimators' hard case);
* :func:`constant_column_streams`: at least one column never changes;
* :func:`short_series`: 2 to 5 rows, the shortest inputs estimators accept;
* :func:`sensor_streams`: any of the above.

This module needs ``hypothesis`` (``pip install "infomotiv[test]"``); the rest
of :mod:`infomotiv.testing` does not.

>>> from hypothesis import given
>>> from infomotiv.testing import strategies as sst
>>> @given(sst.sensor_streams(max_cols=2))
... def test_entropy_is_finite(s): ...
"""

from __future__ import annotations

from typing import Any

import numpy as np

try:
    from hypothesis import strategies as st
    from hypothesis.extra import numpy as hnp
except ImportError as exc:  # pragma: no cover - exercised without hypothesis only
    raise ImportError(
        "infomotiv.testing.strategies needs hypothesis: pip install 'infomotiv[test]'"
    ) from exc

__all__ = [
    "FINITE",
    "continuous_streams",
    "discrete_streams",
    "tied_streams",
    "constant_column_streams",
    "short_series",
    "sensor_streams",
]

#: finite floats over a wide range (no subnormals: they only test the FPU)
FINITE = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False, allow_subnormal=False)
#: a coarse grid, so that ties and repeated rows are common
GRID = st.one_of(st.integers(-4, 4).map(float), st.sampled_from([0.5, 1e-3, -2.25]))


def _shape(min_rows: int, max_rows: int, min_cols: int, max_cols: int) -> Any:
    if not 1 <= min_rows <= max_rows or not 1 <= min_cols <= max_cols:
        raise ValueError(
            f"need 1 <= min_rows <= max_rows and 1 <= min_cols <= max_cols, got rows "
            f"[{min_rows}, {max_rows}], cols [{min_cols}, {max_cols}]"
        )
    return st.tuples(st.integers(min_rows, max_rows), st.integers(min_cols, max_cols))


def _arrays(
    elements: Any,
    min_rows: int,
    max_rows: int,
    min_cols: int,
    max_cols: int,
    dtype: Any = np.float64,
) -> Any:
    shape = _shape(min_rows, max_rows, min_cols, max_cols)
    return shape.flatmap(lambda s: hnp.arrays(dtype, s, elements=elements))


def continuous_streams(
    min_rows: int = 2,
    max_rows: int = 60,
    min_cols: int = 1,
    max_cols: int = 3,
    elements: Any = FINITE,
) -> Any:
    """(T, d) float64 streams of finite values (``elements``: any float strategy)."""
    return _arrays(elements, min_rows, max_rows, min_cols, max_cols)


def discrete_streams(
    min_rows: int = 2,
    max_rows: int = 60,
    min_cols: int = 1,
    max_cols: int = 3,
    alphabet: int = 5,
    dtype: Any = np.float64,
) -> Any:
    """(T, d) streams of the symbols 0..``alphabet``-1 (float64 or an integer dtype)."""
    if alphabet < 1:
        raise ValueError(f"alphabet must be >= 1, got {alphabet}")
    elements = st.integers(0, alphabet - 1)
    if np.dtype(dtype).kind == "f":
        elements = elements.map(float)
    return _arrays(elements, min_rows, max_rows, min_cols, max_cols, dtype)


def tied_streams(
    min_rows: int = 2, max_rows: int = 60, min_cols: int = 1, max_cols: int = 3
) -> Any:
    """(T, d) float64 streams on a coarse grid: ties and repeated rows are common."""
    return _arrays(GRID, min_rows, max_rows, min_cols, max_cols)


def constant_column_streams(
    min_rows: int = 2, max_rows: int = 60, min_cols: int = 1, max_cols: int = 3
) -> Any:
    """(T, d) float64 streams in which at least one column is constant."""

    @st.composite
    def build(draw: Any) -> np.ndarray:
        s = draw(
            continuous_streams(
                min_rows, max_rows, min_cols, max_cols, elements=st.one_of(FINITE, GRID)
            )
        )
        cols = draw(st.sets(st.integers(0, s.shape[1] - 1), min_size=1))
        for c in cols:
            s[:, c] = draw(st.one_of(FINITE, GRID))
        return s

    return build()


def short_series(min_cols: int = 1, max_cols: int = 3, min_rows: int = 2) -> Any:
    """(T, d) float64 streams with ``min_rows`` <= T <= 5 (default 2..5)."""
    return _arrays(st.one_of(FINITE, GRID), min_rows, max(min_rows, 5), min_cols, max_cols)


def sensor_streams(
    min_rows: int = 2, max_rows: int = 60, min_cols: int = 1, max_cols: int = 3
) -> Any:
    """Any float64 (T, d) stream: continuous, discrete, tied, with constant columns,
    or a mixture of wide-range and grid values."""
    args = (min_rows, max_rows, min_cols, max_cols)
    return st.one_of(
        continuous_streams(*args, elements=st.one_of(FINITE, GRID)),
        continuous_streams(*args),
        discrete_streams(*args),
        tied_streams(*args),
        constant_column_streams(*args),
    )
