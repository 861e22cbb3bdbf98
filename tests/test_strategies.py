"""infomotiv.testing.strategies: each strategy yields the streams it promises."""

import numpy as np
import pytest
from hypothesis import given

from infomotiv.testing import strategies as sst


@given(sst.sensor_streams(min_rows=3, max_rows=9, min_cols=2, max_cols=4))
def test_sensor_streams_are_finite_float_matrices_within_bounds(s):
    assert s.dtype == np.float64 and s.ndim == 2
    assert 3 <= s.shape[0] <= 9 and 2 <= s.shape[1] <= 4
    assert np.isfinite(s).all()


@given(sst.discrete_streams(alphabet=3, dtype=np.int64))
def test_discrete_streams_hold_symbols(s):
    assert s.dtype == np.int64 and set(np.unique(s)) <= {0, 1, 2}


@given(sst.tied_streams(min_rows=30, max_rows=30, max_cols=1))
def test_tied_streams_repeat_values(s):
    # 30 draws from a 12-point grid must repeat (pigeonhole)
    assert len(np.unique(s)) < len(s)


@given(sst.constant_column_streams(min_cols=2, max_cols=3))
def test_constant_column_streams_have_one(s):
    assert any(np.all(s[:, c] == s[0, c]) for c in range(s.shape[1]))


@given(sst.short_series(max_cols=2))
def test_short_series_are_short(s):
    assert 2 <= s.shape[0] <= 5 and 1 <= s.shape[1] <= 2


def test_bad_bounds_are_rejected():
    with pytest.raises(ValueError, match="min_rows <= max_rows"):
        sst.continuous_streams(min_rows=5, max_rows=2)
    with pytest.raises(ValueError, match="alphabet"):
        sst.discrete_streams(alphabet=0)


def test_hypothesis_is_needed_by_the_strategies_only():
    import subprocess
    import sys

    code = (
        "import sys; sys.modules['hypothesis'] = None\n"  # as if it were not installed
        "import infomotiv.testing as t; assert callable(t.check_task)\n"
        "try:\n    import infomotiv.testing.strategies\nexcept ImportError as e:\n"
        "    assert 'pip install' in str(e), e\nelse:\n    raise SystemExit('no ImportError')\n"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
