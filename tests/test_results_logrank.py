"""Batches-to-threshold as censored data: each run's first batch to a threshold, and the
log-rank test of a cell against gamma = 0 with the runs that never reach it censored at
their last batch; against hand computations, a formula written out here and scipy on
records with known event times."""

import importlib
import json
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import stats
from statsmodels.stats.multitest import multipletests

from infomotiv import experiments

from .test_results import write_record

R = importlib.import_module("infomotiv.experiments.results")

BATCHES = 60


def step(at, batches=BATCHES, level=2000.0):
    """R_ex 0 up to batch ``at`` - 1, ``level`` from batch ``at`` on (1-based; None: never):
    with smooth = 1 its first batch to any threshold in (0, level] is ``at``."""
    y = np.zeros(batches)
    if at is not None:
        y[at - 1 :] = level
    return y


def by_hand(x, x_last, y, y_last):
    """The log-rank Z written out (Mantel 1966; Kalbfleisch & Prentice 2002, eq. 1.13):
    at each distinct event time t, the runs at risk are those whose event or censoring
    time is >= t (censored at t: still at risk at t)."""
    tx = np.where(np.isfinite(x), x, x_last)
    ty = np.where(np.isfinite(y), y, y_last)
    ex, ey = np.isfinite(x), np.isfinite(y)
    o_minus_e = var = 0.0
    for t in np.unique(np.concatenate([tx[ex], ty[ey]])):
        nx, ny = (tx >= t).sum(), (ty >= t).sum()
        dx, dy = ((tx == t) & ex).sum(), ((ty == t) & ey).sum()
        n, d = nx + ny, dx + dy
        o_minus_e += dx - d * nx / n
        if n > 1:
            var += d * (nx / n) * (1 - nx / n) * (n - d) / (n - 1)
    if var == 0:
        return 1.0
    return float(2 * stats.norm.sf(abs(o_minus_e) / math.sqrt(var)))


INF = math.inf


def test_logrank_against_a_hand_computed_table():
    # x: events at 2 and 4, one run censored at 6; y: event at 3, two runs censored at 6.
    # t = 2: at risk 3 + 3, 1 event (x): E_x = 3/6 = 0.5, V = 1 (1/2)(1/2) 5/5 = 0.25
    # t = 3: at risk 2 + 3, 1 event (y): E_x = 2/5 = 0.4, V = (2/5)(3/5) 4/4 = 0.24
    # t = 4: at risk 2 + 2, 1 event (x): E_x = 2/4 = 0.5, V = (1/2)(1/2) 3/3 = 0.25
    # O_x - E_x = 2 - 1.4 = 0.6, V = 0.74: Z = 0.6 / sqrt(0.74) = 0.6975, p = 0.4855
    x, y = [2, 4, INF], [3, INF, INF]
    p = R.logrank_p(x, [6, 6, 6], y, [6, 6, 6])
    assert p == pytest.approx(2 * stats.norm.sf(0.6 / math.sqrt(0.74)), rel=1e-12)
    assert p == pytest.approx(0.4855, abs=1e-4)
    # an event at the other sample's censoring time: the censored run is at risk then.
    # t = 6: at risk 1 + 1, 1 event (x): O - E = 1/2, V = (1/2)(1/2) 1/1: Z = 1, p = 0.3173
    assert R.logrank_p([6], [6], [INF], [6]) == pytest.approx(2 * stats.norm.sf(1.0), rel=1e-12)
    # two-sided: the samples' order does not matter
    assert R.logrank_p(y, [6, 6, 6], x, [6, 6, 6]) == pytest.approx(p, rel=1e-12)


def test_no_event_and_zero_variance_give_one():
    # nobody reaches the threshold: the Kaplan-Meier curves are both 1, no evidence (scipy: nan)
    assert R.logrank_p([INF, INF], [60, 60], [INF, INF, INF], [60, 60, 40]) == 1.0
    # everyone at risk has the event at once: O - E = 0 and V = 0
    assert R.logrank_p([5, 5], [9, 9], [5], [9]) == 1.0
    # identical samples: O - E = 0 at every event time
    a = [3, 7, INF, 12]
    assert R.logrank_p(a, [20] * 4, a, [20] * 4) == pytest.approx(1.0, abs=1e-12)


@given(
    st.lists(st.one_of(st.integers(1, 12), st.just(INF)), min_size=1, max_size=12),
    st.lists(st.one_of(st.integers(1, 12), st.just(INF)), min_size=1, max_size=12),
    st.integers(12, 15),
    st.integers(12, 15),
)
def test_logrank_equals_the_formula_and_is_symmetric(x, y, end_x, end_y):
    x, y = np.array(x, dtype=float), np.array(y, dtype=float)
    lx, ly = np.full(x.size, float(end_x)), np.full(y.size, float(end_y))
    p = R.logrank_p(x, lx, y, ly)
    assert 0.0 <= p <= 1.0
    assert p == pytest.approx(by_hand(x, lx, y, ly), rel=1e-9, abs=1e-12)
    assert R.logrank_p(y, ly, x, lx) == pytest.approx(p, rel=1e-9, abs=1e-12)


def test_logrank_rejects_bad_input():
    with pytest.raises(ValueError, match="non-empty"):
        R.logrank_p([], [], [1.0], [5.0])
    with pytest.raises(ValueError, match="one length"):
        R.logrank_p([1.0, 2.0], [5.0], [1.0], [5.0])
    with pytest.raises(ValueError, match="NaN"):
        R.logrank_p([math.nan], [5.0], [1.0], [5.0])
    with pytest.raises(ValueError, match="after its last batch"):
        R.logrank_p([7.0], [5.0], [1.0], [5.0])


@pytest.fixture
def known(tmp_path):
    """Records with known event times (smooth = 1, threshold 1000): per IRF, gamma = 0
    reaches at the batches listed or never (None); the gamma = 0 runs of seed 5 end early
    (40 batches), so they are censored at 40, not at 60."""
    times = {
        ("pi", 0.0): [30, 45, None, None, 52, None],
        ("pi", 0.05): [8, 12, 15, 20, 22, 40],
        ("pi", 0.1): [25, 40, None, 50, None, 33],
        ("entropy", 0.05): [None, None, None, None, 58, None],
        ("entropy", 0.1): [None] * 6,
    }
    for (irf, gamma), ts in times.items():
        for seed, at in enumerate(ts):
            n = 40 if (gamma == 0.0 and seed == 5) else BATCHES
            write_record(tmp_path, irf, gamma, seed, step(at, n), extra={"batches": n})
    # the batch count is no grid axis (a sweep's manifest says which are)
    (tmp_path / "sweep.json").write_text(json.dumps({"axes": ["irf", "gamma", "seed"]}))
    return tmp_path, times


def _censored(ts, last):
    return stats.CensoredData(
        uncensored=[t for t in ts if t is not None],
        right=[e for t, e in zip(ts, last, strict=True) if t is None],
    )


def test_cells_p_logrank_against_scipy_on_known_event_times(known):
    out, times = known
    df = experiments.cells(out, thresholds=[1000, 3000], smooth=1, n_boot=200)
    ref_ts = times[("pi", 0.0)]
    ref = _censored(ref_ts, [60, 60, 60, 60, 60, 40])
    for (irf, gamma), ts in times.items():
        row = df[(df.irf == irf) & (df.gamma == gamma)].iloc[0]
        assert row.n_reached[1000.0] == sum(t is not None for t in ts)
        assert row.n_reached[3000.0] == 0
        if gamma == 0.0:
            assert math.isnan(row.p_logrank[1000.0]) and math.isnan(row.p_logrank_holm[1000.0])
            continue
        # entropy has no gamma = 0 cell here (and there is no irf = None one): untested
        if irf == "entropy":
            assert math.isnan(row.p_logrank[1000.0]) and row.n_reference == 0
            continue
        expected = stats.logrank(_censored(ts, [60] * 6), ref).pvalue
        assert row.p_logrank[1000.0] == pytest.approx(expected, rel=1e-12)
        assert row.p_logrank[3000.0] == 1.0  # nobody reaches 3000 in either cell
        # censoring matters: counting a never-reached run as reached at its last batch
        # (uncensored) gives another p, so the test above tells the two apart
        ref_ends = [t or e for t, e in zip(ref_ts, [60] * 5 + [40], strict=True)]
        wrong = stats.logrank([t or 60 for t in ts], ref_ends).pvalue
        assert abs(wrong - expected) > 1e-3
    fast = df[(df.irf == "pi") & (df.gamma == 0.05)].iloc[0]
    assert fast.p_logrank[1000.0] < 0.01  # all six reach by batch 40, half the references never


def test_p_logrank_holm_per_threshold_against_statsmodels(known, tmp_path_factory):
    out, _ = known
    # give entropy a gamma = 0 cell, so four cells are tested
    for seed, at in enumerate([None, 50, None, None, None, None]):
        write_record(out, "entropy", 0.0, seed, step(at))
    df = experiments.cells(out, thresholds=[1000], smooth=1, n_boot=50)
    tested = df[df.gamma > 0]
    assert len(tested) == 4 and tested.p_value.notna().all()
    p = np.array([r[1000.0] for r in tested.p_logrank])
    expected = multipletests(p, method="holm")[1]
    np.testing.assert_allclose([r[1000.0] for r in tested.p_logrank_holm], expected, rtol=1e-12)


def test_run_rows_carry_batches_to_in_the_table_and_the_json(known):
    from click.testing import CliRunner

    from infomotiv.cli import main

    out, times = known
    runs = experiments.results(out, thresholds=[1000], smooth=1)
    for row in runs.to_dict("records"):
        at = times[(row["irf"], row["gamma"])][row["seed"]]
        got = row["batches_to"][1000.0]
        assert (at is None and math.isnan(got)) or got == at
    res = CliRunner().invoke(
        main, ["results", str(out), "--json", "--threshold", "1000", "--smooth", "1"]
    )
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    for r in doc["runs"]:
        assert r["batches_to"] == {"1000": times[(r["irf"], r["gamma"])][r["seed"]]}
    for c in doc["cells"]:
        assert set(c["p_logrank"]) == set(c["n_reached"]) == {"1000"}
    # the text table: a p log-rank column per threshold, the run table one batches_to column
    res = CliRunner().invoke(main, ["results", str(out), "--threshold", "1000", "--smooth", "1"])
    head = res.stdout.splitlines()[0]
    assert "reached 1000" in head and "p log-rank 1000" in head
    pi5 = [ln for ln in res.stdout.splitlines() if ln.split()[:3] == ["pi", "5", "%"]]
    p = experiments.cells(out, thresholds=[1000], smooth=1).query("irf == 'pi' and gamma == 0.05")
    assert len(pi5) == 1 and R._fmt_p(p.p_logrank.iloc[0][1000.0]) in pi5[0]
    res = CliRunner().invoke(
        main, ["results", str(out), "--runs", "--threshold", "1000", "--smooth", "1"]
    )
    assert "batches_to_1000" in res.stdout.splitlines()[0]
