"""Results tests that kill the mutants the other tests/test_results*.py let survive.

From a mutmut run over infomotiv/experiments/results.py (scripts/mutation.py
results; survivors and what became of each in docs/testing.md). Each expected
value is stated here: a hand table, the module docstring's definition, or an
independent computation (scipy, enumeration), never the code under test.
"""

from __future__ import annotations

import importlib
import math

import numpy as np
import pytest

from .caller import points_at_caller

R = importlib.import_module("infomotiv.experiments.results")  # the module, not the function

INF = math.inf


# -- number formatting of the text table ------------------------------------------


@pytest.mark.parametrize(
    ("p", "text"),
    [(None, "-"), (math.nan, "-"), (INF, "-"), (1.0, "1"), (0.04567, "0.046"),
     (0.001, "0.001"), (0.000999, "1.0e-03"), (3.2e-7, "3.2e-07"), (0.0, "0.0e+00")],
)  # fmt: skip
def test_fmt_p_hand_table(p, text):
    """Two significant digits from 1e-3 up, one-decimal scientific notation below."""
    assert R._fmt_p(p) == text


@pytest.mark.parametrize(
    ("v", "digits", "text"),
    [(None, 0, "-"), (math.nan, 0, "-"), (INF, 0, "-"), (-INF, 2, "-"), (1234.5678, 0, "1235"),
     (-0.126, 2, "-0.13"), (7.0, 1, "7.0")],
)  # fmt: skip
def test_fmt_hand_table(v, digits, text):
    assert R._fmt(v, digits) == text


def test_fmt_default_is_whole_numbers():
    assert R._fmt(1234.5678) == "1235"
    assert R._fmt(-0.4) == "-0"


# -- the text table, its notes and the small-cells line, against hand tables -----------

THRESHOLD = 1000.0
COLUMNS = ["irf", "gamma", "horizon", "n_runs", "r_ex_final_mean", "r_ex_final_median", "ci95",
           "batches_to", "batches_to_ci95", "n_reached", "p_logrank", "p_logrank_holm",
           "p_value", "p_holm", "effect_size", "n_reference"]  # fmt: skip


def _cell(irf, gamma, horizon, n_runs, mean=0.0, median=0.0, ci95=(0.0, 0.0), batches=INF,
          reached=0, p_lr=math.nan, p=math.nan, p_holm=math.nan, delta=math.nan):  # fmt: skip
    t = THRESHOLD
    return dict(irf=irf, gamma=gamma, horizon=horizon, n_runs=n_runs, r_ex_final_mean=mean,
                r_ex_final_median=median, ci95=list(ci95), batches_to={t: batches},
                batches_to_ci95={t: [batches, batches]}, n_reached={t: reached},
                p_logrank={t: p_lr}, p_logrank_holm={t: p_lr}, p_value=p, p_holm=p_holm,
                effect_size=delta, n_reference=3 if p == p else 0)  # fmt: skip


def _frame(cells, **attrs):
    import pandas as pd

    df = pd.DataFrame(cells, columns=COLUMNS)
    df.attrs.update(attrs)
    return df


def _three_cells():
    """A gamma = 0 cell with irf None, a tested cell, a shared-IRF cell with a numeric
    non-gamma axis ("horizon"), NaN / inf values and p-values on both sides of 1e-3."""
    return _frame(
        [_cell(None, 0.0, 500, 3, 1234.5678, 1200.0, (1000.4, 1500.6), 250.0, 2),
         _cell("pi", 0.05, 500, 6, 1500.2, 1499.4, (1400.0, 1600.0), INF, 2, 0.0004567,
               0.04567, 0.09134, 0.3333),
         _cell(["pi", "entropy"], 0.0125, 1000, 4, -12.7, 3.0, (math.nan, INF), 40.0, 4, 1.0,
               1.0, 1.0, -1.0)],
        thresholds=(THRESHOLD,), smooth=50, final_window=0.1,
    )  # fmt: skip


#: the three cells as the table's entries, written by hand from cell_table's docstring:
#: gamma in %, '-' for None / NaN / inf, R_ex to whole numbers, "reached/runs", the
#: p-values to two significant digits (scientific below 1e-3), Cliff's delta to 2 decimals
HEAD = ["irf", "gamma", "horizon", "runs", "R_ex final mean [95% CI]", "median",
        "reached 1000", "batches to 1000", "p log-rank 1000", "p vs gamma=0", "p Holm",
        "Cliff's delta"]  # fmt: skip
ROWS = [
    ["-", "0 %", "500", "3", "1235 [1000, 1501]", "1200", "2/3", "250", "-", "-", "-", "-"],
    ["pi", "5 %", "500", "6", "1500 [1400, 1600]", "1499", "2/6", "-", "4.6e-04", "0.046",
     "0.091", "0.33"],
    ["pi,entropy", "1.25 %", "1000", "4", "-13 [-, -]", "3", "4/4", "40", "1", "1", "1",
     "-1.00"],
]  # fmt: skip
#: each column right-aligned to its widest entry (counted by hand), two spaces between
WIDTHS = [10, 6, 7, 4, 24, 6, 12, 15, 15, 12, 6, 13]


def test_cell_table_text_against_a_hand_table():
    want = "\n".join("  ".join(c.rjust(w) for c, w in zip(r, WIDTHS, strict=True))
                     for r in [HEAD, *ROWS])  # fmt: skip
    assert R.cell_table(_three_cells()) == want


def test_cell_table_markdown_against_a_hand_table():
    want = "\n".join(
        ["| irf | gamma | horizon | runs | R_ex final mean [95% CI] | median | reached 1000 "
         "| batches to 1000 | p log-rank 1000 | p vs gamma=0 | p Holm | Cliff's delta |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|",
         "| - | 0 % | 500 | 3 | 1235 [1000, 1501] | 1200 | 2/3 | 250 | - | - | - | - |",
         "| pi | 5 % | 500 | 6 | 1500 [1400, 1600] | 1499 | 2/6 | - | 4.6e-04 | 0.046 | 0.091 "
         "| 0.33 |",
         "| pi,entropy | 1.25 % | 1000 | 4 | -13 [-, -] | 3 | 4/4 | 40 | 1 | 1 | 1 | -1.00 |"]
    )  # fmt: skip
    assert R.cell_table(_three_cells(), markdown=True) == want


def test_cell_table_without_thresholds_and_without_cells():
    """No ``thresholds`` attribute: no per-threshold columns; no cells: the header alone,
    each column as wide as its name."""
    df = _three_cells().iloc[:1].copy()
    df.attrs = {}
    head = ["irf", "gamma", "horizon", "runs", "R_ex final mean [95% CI]", "median",
            "p vs gamma=0", "p Holm", "Cliff's delta"]  # fmt: skip
    row = ["-", "0 %", "500", "3", "1235 [1000, 1501]", "1200", "-", "-", "-"]
    widths = [3, 5, 7, 4, 24, 6, 12, 6, 13]
    want = "\n".join("  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True))
                     for r in (head, row))  # fmt: skip
    assert R.cell_table(df) == want
    empty = _frame([], thresholds=(THRESHOLD,))
    assert R.cell_table(empty) == "  ".join(HEAD)
    assert R.cell_table(empty, markdown=True) == "| " + " | ".join(HEAD) + " |\n|" + "---|" * 12


NOTES_RUNS = "4 complete runs of 5 in the folder (incomplete ones not counted)."
NOTES_COLUMNS = (
    "R_ex final: mean R_ex over the last {fw} % of a run's batches; CI: percentile bootstrap "
    "of the mean over runs. reached t: runs whose {smooth}-batch moving mean of R_ex reaches "
    "t; batches to t: the median first batch ('-': not reached by more than half of the "
    "runs); p log-rank t: two-sided log-rank test of the batches to t against the gamma = 0 "
    "cell, a run that never reaches t censored at its last batch."
)
NOTES_TESTS = (
    "p: two-sided Mann-Whitney U of final R_ex against the gamma = 0 cell with the same other "
    "grid values; p Holm: Holm-adjusted over the {m} tested gamma > 0 cells; Cliff's delta: "
    "P(X > Y) - P(X < Y), X a run of the cell, Y one at gamma = 0."
)
NOTES_UNTESTED = "p, p Holm, Cliff's delta: no gamma = 0 cell to compare with (yet)."


def test_table_notes_against_the_stated_text():
    import pandas as pd

    df = _three_cells()
    df.attrs.update(smooth=30, final_window=0.25)
    runs = pd.DataFrame({"complete": [True, True, False, True, True]})
    assert R.table_notes(df, runs) == "\n".join(
        [NOTES_RUNS, NOTES_COLUMNS.format(fw="25", smooth=30), NOTES_TESTS.format(m=2)]
    )
    # without the attributes: final_window's default 10 %, smooth unknown ("?")
    df.attrs = {}
    assert R.table_notes(df) == "\n".join(
        [NOTES_COLUMNS.format(fw="10", smooth="?"), NOTES_TESTS.format(m=2)]
    )
    # no tested cell (only gamma = 0), and no cell at all
    zero = _frame([_cell(None, 0.0, 500, 3)], smooth=50, final_window=0.1)
    want = "\n".join([NOTES_COLUMNS.format(fw="10", smooth=50), NOTES_UNTESTED])
    assert R.table_notes(zero) == want
    assert R.table_notes(_frame([], smooth=50, final_window=0.1)) == want
    assert R.table_notes(pd.DataFrame()) == "\n".join(
        [NOTES_COLUMNS.format(fw="10", smooth="?"), NOTES_UNTESTED]
    )


def test_small_cells_against_the_stated_text():
    # one cell, under the minimum: named with its grid values (gamma in %, lists joined)
    one = _frame([_cell(["pi", "entropy"], 0.05, 500, 2)])
    assert R.small_cells(one) == (
        "1 of 1 cells have fewer than 5 runs, so their CIs and p-values are unreliable: "
        "irf=pi,entropy gamma=5 % horizon=500 (2)"
    )
    assert R.small_cells(one, min_runs=2) is None
    assert R.small_cells(_frame([])) is None
    # eight small cells of nine: six named, then how many more
    cells = [_cell("pi", g / 100, 100 * k, k) for k, g in zip(range(1, 9), [0, 1, 2, 3, 4, 5,
             6, 7], strict=True)] + [_cell("pi", 0.5, 900, 9)]  # fmt: skip
    named = "; ".join(f"irf=pi gamma={g:g} % horizon={100 * k} ({k})"
                      for k, g in zip(range(1, 7), range(6), strict=True))  # fmt: skip
    assert R.small_cells(_frame(cells), min_runs=9) == (
        f"8 of 9 cells have fewer than 9 runs, so their CIs and p-values are unreliable: "
        f"{named}; and 2 more"
    )
    # exactly six: all named, no "and ... more"
    six = _frame(cells[:6])
    assert R.small_cells(six, min_runs=9).endswith("horizon=600 (6)")


# -- float32 input is read as float64 (the documented ``dtype=float64`` reading) -------------

# float32 (1, 2^-24, 2^-24): summed in float32, 1 + 2^-24 rounds back to 1 (ties to even), so
# a float32 mean is 1/3; in float64 the mean is (1 + 2^-23) / 3
TINY = np.array([1.0, 2.0**-24, 2.0**-24], dtype=np.float32)
MEAN64 = (1 + 2.0**-23) / 3


def test_final_mean_of_float32_is_the_float64_mean():
    assert R.final_mean(TINY, 1.0) == MEAN64
    assert R.final_mean(TINY, 1.0) != float(np.float32(1) / 3)


def test_first_reach_of_float32_sums_in_float64():
    # the 3-batch mean reaches (1 + 2^-23) / 3 at batch 3 in float64 (never in float32)
    assert R.first_reach(TINY, MEAN64, 3) == 3.0


def test_median_inf_of_float32_averages_in_float64():
    # the two middle values 1 and 1 + 2^-23: their float64 mean 1 + 2^-24 (float32: 1)
    v = np.array([0.0, 1.0, 1.0 + 2.0**-23, 5.0], dtype=np.float32)
    got = R.median_inf(v)
    assert got.dtype == np.float64 and float(got) == 1.0 + 2.0**-24
    assert float(R.median_inf(np.array([1, 2, 4, 8]))) == 3.0  # integers: a float mean


# -- the documented defaults, against computations written here ---------------------------


def _moving_first(y, t, w):
    """First 1-based batch n with mean(y[n - w: n]) >= t, by a plain loop (inf if none)."""
    for n in range(w, len(y) + 1):
        if sum(y[n - w : n]) / w >= t:
            return float(n)
    return INF


def _bootstrap_mean(x, n_boot, seed, level=0.95):
    """bootstrap_ci's documented procedure: n_boot resamples with replacement from
    default_rng(seed) (one (n_boot, n) draw of indices), their means, and the
    (1 - level) / 2 and (1 + level) / 2 quantiles."""
    idx = np.random.default_rng(seed).integers(0, len(x), size=(n_boot, len(x)))
    return list(np.quantile(x[idx].mean(axis=1), [(1 - level) / 2, (1 + level) / 2]))


@pytest.fixture
def steps_folder(tmp_path):
    """Six gamma = 0 runs of 60 batches: 0 before batch b, 1 + sqrt(seed + 2) / 10 from b
    on (final values far from a lattice, so that other resamples move the interval)."""
    from .test_results import write_record

    curves = {}
    for seed, b in enumerate([11, 16, 21, 26, 31, 36]):
        y = np.zeros(60)
        y[b - 1 :] = 1.0 + math.sqrt(seed + 2) / 10
        write_record(tmp_path, "pi", 0.0, seed, y)
        curves[seed] = y
    return tmp_path, curves


def test_cells_and_results_defaults_smooth_50_n_boot_2000_seed_0(steps_folder):
    """results() and cells(): smooth 50, n_boot 2000, seed 0, final_window 0.1 (the
    docstrings), against a plain-loop moving mean and the bootstrap written above."""
    out, curves = steps_folder
    t = 0.55
    want = {s: _moving_first(list(y), t, 50) for s, y in curves.items()}
    # the threshold tells the windows apart: 50 and 51 batches give other first reaches
    assert any(_moving_first(list(y), t, 51) != want[s] for s, y in curves.items())
    got = {int(r["seed"]): r["batches_to"][t] for r in R.results(out, thresholds=[t])
           .to_dict("records")}  # fmt: skip
    assert got == pytest.approx({s: math.nan if v == INF else v for s, v in want.items()},
                                nan_ok=True)  # fmt: skip
    (row,) = R.cells(out, thresholds=[t]).to_dict("records")
    reach = sorted(want.values())  # six runs: the median is the mean of the 3rd and 4th
    median = (reach[2] + reach[3]) / 2
    assert row["batches_to"][t] == pytest.approx(math.nan if median == INF else median,
                                                 nan_ok=True)  # fmt: skip
    finals = np.array([y[-6:].mean() for y in curves.values()])  # the last 10 % = 6 batches
    assert row["ci95"] == pytest.approx(_bootstrap_mean(finals, 2000, 0), abs=1e-12)
    assert row["ci95"] != pytest.approx(_bootstrap_mean(finals, 2001, 0), abs=1e-12)
    assert row["ci95"] != pytest.approx(_bootstrap_mean(finals, 2000, 1), abs=1e-12)


# -- the JSON ----------------------------------------------------------------------


def test_clean_makes_plain_json_values():
    """numpy scalars become Python numbers, NaN / inf None, inside lists and dicts too;
    float keys as %g text."""
    got = R._clean({1000.0: [np.float64(2.5), np.int64(3), math.nan, INF],
                    "x": (np.float32(0.5), None), 5: np.array([1.0, -INF])})  # fmt: skip
    assert got == {"1000": [2.5, 3, None, None], "x": [0.5, None], "5": [1.0, None]}
    assert type(got["1000"][0]) is float and type(got["1000"][1]) is int
    assert R._clean(np.float64(7.25)) == 7.25 and R._clean(np.bool_(True)) is True


def test_to_json_run_keys_in_order(steps_folder):
    """Each run object: run_id, its grid values, then complete, batches_done, r_ex_final,
    batches_to (RUN_KEYS' order, the grid values after run_id)."""
    out, _ = steps_folder
    runs, cells_df, _ = R.tables(out, thresholds=[0.5], n_boot=20)
    doc = R.to_json(runs, cells_df)
    for r in doc["runs"]:
        assert list(r) == ["run_id", "irf", "gamma", "seed", "complete", "batches_done",
                           "r_ex_final", "batches_to"]  # fmt: skip
    assert list(doc["cells"][0])[:2] == ["irf", "gamma"]


def test_task_thresholds_of_a_task_without_the_attribute(monkeypatch):
    """A registered task class without ``thresholds`` has none (not an error)."""
    from infomotiv import tasks

    class Bare:
        pass

    monkeypatch.setattr(tasks.registry, "factory", lambda name: Bare)
    assert R.task_thresholds("bare") == ()


def test_cells_passes_its_seed_and_accepts_one_resample(steps_folder):
    out, curves = steps_folder
    finals = np.array([y[-6:].mean() for y in curves.values()])
    (row,) = R.cells(out, thresholds=[0.5], n_boot=300, seed=5).to_dict("records")
    assert row["ci95"] == pytest.approx(_bootstrap_mean(finals, 300, 5), abs=1e-12)
    # the interval of the median batches to 0.5 uses the same seed: resampled medians of
    # six runs (the mean of the 3rd and 4th), their inverted-CDF 2.5 and 97.5 % quantiles
    reach = np.array([_moving_first(list(y), 0.5, 50) for y in curves.values()])
    idx = np.random.default_rng(5).integers(0, 6, size=(300, 6))
    medians = np.sort(reach[idx], axis=1)[:, 2:4].mean(axis=1)
    want = np.quantile(medians, [0.025, 0.975], method="inverted_cdf")
    assert row["batches_to_ci95"][0.5] == list(want)
    assert list(want) != list(np.quantile(np.sort(reach[np.random.default_rng(0).integers(
        0, 6, size=(300, 6))], axis=1)[:, 2:4].mean(axis=1), [0.025, 0.975],
        method="inverted_cdf"))  # the seed matters here  # fmt: skip
    # n_boot = 1 is allowed (">= 1"): one resample, so both ends are its mean
    (row,) = R.cells(out, thresholds=[0.5], n_boot=1, seed=3).to_dict("records")
    idx = np.random.default_rng(3).integers(0, 6, size=(1, 6))
    assert row["ci95"] == [pytest.approx(finals[idx].mean(), abs=1e-12)] * 2
    with pytest.raises(ValueError, match=r"^n_boot must be >= 1, got 0$"):
        R.cells(out, thresholds=[0.5], n_boot=0)


# -- the log-rank test's messages name the sample ----------------------------------------


@pytest.mark.parametrize(
    ("args", "message"),
    [(([1.0, 2.0], [5.0], [1.0], [5.0]), r"^x and x_last must be non-empty"),
     (([1.0], [5.0], [1.0, 2.0], [5.0]), r"^y and y_last must be non-empty"),
     (([math.nan], [5.0], [1.0], [5.0]), r"^x: times must not be NaN"),
     (([1.0], [5.0], [1.0], [math.inf]), r"^y: times must not be NaN \(inf: never reached\), "
                                         r"last finite"),
     (([7.0], [5.0], [1.0], [5.0]), r"^x: a run reaches the threshold after its last batch"),
     (([1.0], [5.0], [7.0], [5.0]), r"^y: a run reaches the threshold after its last batch")],
)  # fmt: skip
def test_logrank_messages_name_the_sample(args, message):
    with pytest.raises(ValueError, match=message):
        R.logrank_p(*args)


# -- _cells_frame: the cells' order, list-valued axes, duplicates, untested cells ---------


def _names_in_order(folder):
    return [p.stem for p in sorted(folder.glob("*.json")) if p.name != "sweep.json"]


def test_cells_order_pi_entropy_other_irfs_then_none_numbers_ascending(tmp_path):
    """Cells sort by their grid values in turn: IRFs in the paper's order (pi, entropy),
    then other names as text, None last; numbers ascending (500 before 1000, which as
    text would sort first)."""
    from .test_results import write_record

    y = np.linspace(0, 1, 60)
    for irf in ["entropy", "pi"]:
        for h in (1000, 500):
            write_record(tmp_path, irf, 0.05, 0, y, horizon=h)
    for h in (1000, 500):
        write_record(tmp_path, None, 0.0, 0, y, horizon=h)
    # "Ais" sorts before "zeta", but its record after it in the folder (run ids begin with
    # the task's name; the task is no grid axis here, sweep.json names the axes)
    a = write_record(tmp_path, "Ais", 0.05, 0, y, horizon=500, extra={"task": "zz-task"})
    z = write_record(tmp_path, "zeta", 0.05, 0, y, horizon=500, extra={"task": "aa-task"})
    assert _names_in_order(tmp_path).index(z.name) < _names_in_order(tmp_path).index(a.name)
    (tmp_path / "sweep.json").write_text('{"axes": ["irf", "gamma", "task_params.horizon"]}')
    df = R.cells(tmp_path, thresholds=[])
    irf = [v if isinstance(v, str) else None for v in df["irf"]]  # pandas may show None as NaN
    got = list(zip(irf, df["gamma"], df["task_params.horizon"], strict=True))
    assert got == [("pi", 0.05, 500), ("pi", 0.05, 1000), ("entropy", 0.05, 500),
                   ("entropy", 0.05, 1000), ("Ais", 0.05, 500), ("zeta", 0.05, 500),
                   (None, 0.0, 500), (None, 0.0, 1000)]  # fmt: skip


def test_list_valued_axis_stays_a_list(tmp_path):
    from .test_results import write_record

    y = np.linspace(0, 1, 60)
    for w in ([1, 2], [3, 4]):
        for gamma in (0.0, 0.05):
            write_record(tmp_path, "pi", gamma, 0, y, weights=w)
    df = R.cells(tmp_path, thresholds=[])
    assert [type(v) for v in df["task_params.weights"]] == [list] * 4
    assert sorted(map(tuple, df["task_params.weights"])) == [(1, 2), (1, 2), (3, 4), (3, 4)]


def test_duplicate_of_the_first_listed_irf_still_joins_the_others(tmp_path):
    """A shared gamma = 0 run (irf [pi, entropy]) read after a one-IRF pi run of the same
    seed and R_ex: it repeats that run in the pi cell (counted once, one warning that
    counts it) and still joins the entropy cell; the warning points at the caller."""
    from .test_results import write_record

    y = np.linspace(0, 1, 60)
    # the one-IRF run first in the folder (run ids begin with the task's name; the task is
    # no grid axis here, sweep.json names the axes)
    old = write_record(tmp_path, "pi", 0.0, 0, y, extra={"task": "aa-task"})
    shared = write_record(tmp_path, ["pi", "entropy"], 0.0, 0, y)
    assert _names_in_order(tmp_path).index(old.name) < _names_in_order(tmp_path).index(shared.name)
    (tmp_path / "sweep.json").write_text('{"axes": ["irf", "gamma", "seed"]}')
    with pytest.warns(UserWarning) as caught:
        _, df, _ = R.tables(tmp_path, thresholds=[], n_boot=10)
    (w,) = [c for c in caught if "repeat" in str(c.message)]
    assert str(w.message) == ("1 run(s) repeat the R_ex of a run of the same seed in their "
                              "cell (the same learning); each is counted once")  # fmt: skip
    assert points_at_caller(w, __file__)
    assert dict(zip(df["irf"], df["n_runs"], strict=True)) == {"pi": 1, "entropy": 1}


def test_untested_cells_have_nan_p_and_delta(tmp_path):
    """With no gamma > 0 cell, p_value and effect_size are NaN (a float column), as for
    any untested cell."""
    from .test_results import write_record

    for seed in range(3):
        write_record(tmp_path, "pi", 0.0, seed, np.linspace(0, seed + 1, 60))
    df = R.cells(tmp_path, thresholds=[])
    for col in ("p_value", "effect_size", "p_holm"):
        assert df[col].dtype == np.float64 and df[col].isna().all(), col


def test_cells_frame_keeps_smooth_and_final_window_for_the_notes(steps_folder):
    out, _ = steps_folder
    df = R.cells(out, thresholds=[0.5], smooth=7, final_window=0.2, n_boot=10)
    assert df.attrs == {"thresholds": (0.5,), "smooth": 7, "final_window": 0.2}
    assert "last 20 % of a run's batches" in R.table_notes(df)
    assert "7-batch moving mean" in R.table_notes(df)


def test_tables_defaults_are_the_documented_ones(steps_folder):
    """tables(): smooth 50, n_boot 2000, seed 0 (as cells())."""
    out, curves = steps_folder
    runs, df, _ = R.tables(out, thresholds=[0.5])
    want = [_moving_first(list(y), 0.5, 50) for y in curves.values()]
    assert list(runs["batches_to"].map(lambda d: d[0.5])) == want
    (row,) = df.to_dict("records")
    finals = np.array([y[-6:].mean() for y in curves.values()])
    assert row["ci95"] == pytest.approx(_bootstrap_mean(finals, 2000, 0), abs=1e-12)


# -- what load_records reads ------------------------------------------------------------


def test_only_run_records_are_read_and_the_others_ignored_silently(steps_folder):
    """Hidden files (a copy of a record under a dot name), checkpoints and sweep.json are
    no run records, even unreadable; JSON objects without both "config" and
    "batches_done", or that are no object, are ignored without a warning."""
    import warnings

    out, curves = steps_folder
    first = sorted(out.glob("*.json"))[0]
    (out / ("." + first.name)).write_text(first.read_text())
    (out / ("." + first.stem + ".npz")).write_bytes(first.with_suffix(".npz").read_bytes())
    (out / "x.ckpt.json").write_text("{truncated")
    (out / "sweep.json").write_text("{truncated")
    (out / "cfg.json").write_text('{"config": {"task": "cartpole-swingup"}}')
    (out / "done.json").write_text('{"batches_done": 3}')
    (out / "list.json").write_text("[1, 2]")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        recs = R.load_records(out)
    assert len(recs) == len(curves) and not any(r.run_id.startswith(".") for r in recs)


# -- statistics -------------------------------------------------------------------------


def test_mann_whitney_of_two_values_is_the_tie_corrected_normal_approximation():
    """Two distinct values in all (not all tied): scipy's p, not the all-tied 1."""
    from .test_results_stats import asymptotic_mwu_p

    x, y = np.array([1.0, 1.0, 1.0, 1.0, 0.0]), np.array([0.0, 0.0, 0.0, 0.0, 1.0])
    p = R._mwu(x, y)
    assert p == pytest.approx(asymptotic_mwu_p(x, y), rel=1e-12)
    assert p < 0.2


def test_bootstrap_ci_defaults_level_and_one_resample():
    """bootstrap_ci against the documented procedure written above: defaults n_boot 2000
    and seed 0, the level's quantiles (1 - level) / 2 and (1 + level) / 2, n_boot = 1."""
    x = np.array([0.3, 1.7, 2.2, 3.9, 4.1, 8.6, 9.0])
    assert list(R.bootstrap_ci(x)) == pytest.approx(_bootstrap_mean(x, 2000, 0), abs=1e-12)
    for level in (0.95, 0.5):
        got = R.bootstrap_ci(x, np.mean, 400, 3, level=level)
        assert list(got) == pytest.approx(_bootstrap_mean(x, 400, 3, level), abs=1e-12)
    one = R.bootstrap_ci(x, np.mean, 1, 4)
    assert one[0] == one[1] == pytest.approx(x[np.random.default_rng(4).integers(0, 7, 7)].mean())


def test_bootstrap_ci_of_float32_resamples_in_float64():
    x32 = np.array([1.0, 2.0**-24, 2.0**-24, 2.0**-24], dtype=np.float32)
    got = R.bootstrap_ci(x32, np.mean, 50, 0)
    assert list(got) == pytest.approx(_bootstrap_mean(x32.astype(np.float64), 50, 0), abs=0)


def test_flatten_only_the_params_dicts_and_hash_nested_values(tmp_path):
    """Only ``*_params`` dicts are flattened ("task_params.horizon"); another dict-valued
    key is one axis, its values told apart however deep they differ."""
    from .test_results import write_record

    y = np.linspace(0, 1, 60)
    for opts in ({"a": 1, "b": [1, 2]}, {"a": 1, "b": [1, 3]}):
        write_record(tmp_path, "pi", 0.0, 0, y, horizon=500, extra={"engine_opts": opts})
    write_record(tmp_path, "pi", 0.0, 1, y, horizon=700, extra={"engine_opts": opts})
    assert R.sweep_axes(tmp_path) == ["irf", "gamma", "engine_opts", "task_params.horizon",
                                      "seed"]  # fmt: skip


def test_records_carry_their_path_cpu_time_and_r_in_by_irf(tmp_path):
    from infomotiv import experiments

    from .test_results import write_record

    y = np.linspace(0, 1, 60)
    one = write_record(tmp_path / "a", "pi", 0.05, 0, y)
    shared = write_record(tmp_path / "b", ["pi", "entropy"], 0.0, 0, y)  # r_in: entropy's
    (rec,) = R.load_records(tmp_path / "a")
    assert rec.path == one.with_name(one.name + ".json")
    assert list(rec.r_in) == ["pi"] and (rec.r_in["pi"] == 0.5).all()
    (rec,) = R.load_records(tmp_path / "b")
    assert rec.path == shared.with_name(shared.name + ".json")
    assert list(rec.r_in) == ["entropy"] and (rec.r_in["entropy"] == 0.5).all()
    # cpu_time as saved
    res = experiments.load_result(one.with_name(one.name + ".json"))
    res.cpu_time = 12.5
    experiments.save_result(res, tmp_path / "c" / one.name)
    (rec,) = R.load_records(tmp_path / "c")
    assert rec.cpu_time == 12.5


def test_load_records_messages_and_complete_only(tmp_path, monkeypatch):
    import warnings

    from .test_results import write_record

    with pytest.raises(FileNotFoundError, match=r"^no results folder .*nowhere$"):
        R.load_records(tmp_path / "nowhere")
    y = np.linspace(0, 1, 60)
    done = write_record(tmp_path, "pi", 0.0, 0, y)
    write_record(tmp_path, "pi", 0.0, 1, y, complete=False)
    assert [r.run_id for r in R.load_records(tmp_path, complete_only=True)] == [done.name]
    assert len(R.load_records(tmp_path)) == 2
    bad = tmp_path / "broken.json"
    bad.write_text('{"config": ')  # json's own message names the fault
    with pytest.warns(R.DamagedRecordWarning) as caught:
        R.load_records(tmp_path)
    (w,) = [c for c in caught if bad.name in str(c.message)]
    assert str(w.message) == (f"skipping damaged record {bad}: Expecting value: line 1 "
                              "column 12 (char 11)")  # fmt: skip
    assert points_at_caller(w, __file__)
    bad.unlink()

    def fails(path):  # an error without a message: the reason is its type's name
        raise ValueError()

    monkeypatch.setattr(R.store, "load_result", fails)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert R.load_records(tmp_path) == []
    assert sorted(str(c.message) for c in caught)[0].endswith(": ValueError")


def test_unreadable_manifest_warning(tmp_path):
    from .test_results import write_record

    write_record(tmp_path, "pi", 0.0, 0, np.linspace(0, 1, 60))
    (tmp_path / "sweep.json").write_text("{truncated")
    with pytest.warns(R.DamagedRecordWarning) as caught:
        axes = R.sweep_axes(tmp_path)
    assert axes == ["irf", "gamma", "seed"]
    (w,) = caught
    assert str(w.message).startswith(f"ignoring unreadable {tmp_path / 'sweep.json'}: Expecting")
    assert w.category is R.DamagedRecordWarning and points_at_caller(w, __file__)


def test_validation_messages():
    with pytest.raises(ValueError, match=r"^smooth \(the moving-mean window\) must be >= 1, "
                       r"got 0$"):  # fmt: skip
        R._check_smooth(0)
    with pytest.raises(ValueError, match=r"^thresholds must be finite numbers, got \[1\.0, "
                       r"inf\]$"):  # fmt: skip
        R._thresholds([], [1.0, INF])
    with pytest.raises(ValueError, match=r"^Cliff's delta needs two non-empty samples$"):
        R.cliffs_delta([], [1.0])


def test_final_mean_of_one_batch_is_that_batch():
    assert R.final_mean([7.0]) == 7.0 and R.final_mean([7.0], 1.0) == 7.0
    assert math.isnan(R.final_mean([]))


def test_short_axis_names_and_keys_that_follow_from_irf(tmp_path):
    """A manifest may name a ``*_params`` key by its short name ("angle_input"); a short
    name two keys share ("scale": combiner_params.scale and task_params.scale) gives no
    value. A key that follows from the IRF at each gamma ("estimator" here) is no axis."""
    from .test_results import write_record

    y = np.linspace(0, 1, 60)
    for irf, est in (("pi", "binned"), ("entropy", "ksg")):
        for angle in ("x", "y"):
            write_record(tmp_path, irf, 0.05, 0, y, angle_input=angle, scale=2.0,
                         extra={"estimator": est})  # fmt: skip
    assert R.sweep_axes(tmp_path) == ["irf", "gamma", "task_params.angle_input", "seed"]
    (tmp_path / "sweep.json").write_text('{"axes": ["angle_input", "scale"]}')
    df = R.cells(tmp_path, thresholds=[])
    assert sorted(zip(df["irf"], df["angle_input"], strict=True)) == [
        ("entropy", "x"), ("entropy", "y"), ("pi", "x"), ("pi", "y")]  # fmt: skip
    assert df["scale"].isna().all()


def test_run_table_columns_and_attrs(tmp_path):
    """results(): the columns in their documented order even for an empty folder, and the
    thresholds and smooth it used as attributes."""
    from .test_results import write_record

    cols = ["run_id", "irf", "gamma", "seed", "complete", "batches_done", "r_ex_final",
            "batches_to", "wall_time"]  # fmt: skip
    assert list(R.results(tmp_path).columns) == cols and len(R.results(tmp_path)) == 0
    write_record(tmp_path, "pi", 0.0, 0, np.linspace(0, 1, 60))
    runs = R.results(tmp_path, thresholds=[0.5], smooth=7)
    assert list(runs.columns) == cols
    assert runs.attrs == {"thresholds": (0.5,), "smooth": 7}


def test_holm_message():
    with pytest.raises(ValueError, match=r"^p-values must lie in \[0, 1\] \(no NaN\)$"):
        R.holm([0.5, math.nan])


# -- survivors of the full run of 2026-12-23 (docs/testing.md) ---------------------------


def test_cells_default_thresholds_are_the_tasks(steps_folder):
    """cells() without thresholds: the cart-pole's (1000, the task's ``thresholds``),
    none of the step curves (at most 1.25) reaching it."""
    out, _ = steps_folder
    (row,) = R.cells(out, n_boot=10).to_dict("records")
    assert list(row["batches_to"]) == [1000.0]
    assert math.isnan(row["batches_to"][1000.0]) and row["n_reached"] == {1000.0: 0}


def test_cells_frame_without_thresholds_takes_the_tasks(steps_folder):
    """plot_sweep(kind="thresholds") passes its thresholds (default None) straight to
    the cell frame, which then reads them off the complete runs' task."""
    out, _ = steps_folder
    records = R.load_records(out)
    df = R._cells_frame(records, R.sweep_axes(out, records), 0.1, None, 50, 10, 0)
    assert df.attrs["thresholds"] == (1000.0,)
    assert list(df.loc[0, "batches_to"]) == [1000.0]


def test_cells_of_a_grid_whose_manifest_omits_irf_and_gamma(tmp_path):
    """A sweep.json naming a task parameter and the seed only: irf and gamma are axes
    still (every cell has them, so cells_frame's branches for a grid without them are
    unreachable through the API: docs/testing.md), one cell per horizon."""
    from .test_results import write_record

    for horizon, level in ((500, 1.0), (700, 3.0)):
        for seed in range(3):
            write_record(tmp_path, "pi", 0.0, seed, np.full(60, level + seed), horizon=horizon)
    (tmp_path / "sweep.json").write_text('{"axes": ["task_params.horizon", "seed"]}')
    assert set(R.sweep_axes(tmp_path)) == {"task_params.horizon", "seed", "irf", "gamma"}
    df = R.cells(tmp_path, thresholds=[2.5], n_boot=10)
    assert list(df["task_params.horizon"]) == [500, 700]
    assert list(df["irf"]) == ["pi", "pi"] and list(df["gamma"]) == [0.0, 0.0]
    assert list(df["n_runs"]) == [3, 3]
    assert list(df["r_ex_final_mean"]) == [2.0, 4.0]
    assert [d[2.5] for d in df["n_reached"]] == [1, 3]  # levels 1, 2, 3 and 3, 4, 5
    assert df["p_value"].isna().all() and (df["n_reference"] == 0).all()


def test_short_axis_name_is_the_last_part_of_a_nested_key():
    """A short name matches the last dotted part of a flattened key (a nested
    parameter), and only where exactly one key ends so."""
    assert R._grid_value({"task_params.a.b": 3, "seed": 0}, "b") == 3
    assert R._grid_value({"task_params.b": 3, "learner_params.x.b": 4}, "b") is None
    assert R._grid_value({"task_params.a.b": 3}, "a.b") is None  # a short name has no dot


def test_small_cells_with_seven_names_six_and_one_more():
    cells = [_cell("pi", g / 100, 100 * k, k) for k, g in zip(range(1, 8), range(7),
             strict=True)]  # fmt: skip
    text = R.small_cells(_frame(cells), min_runs=9)
    assert text.startswith("7 of 7 cells have fewer than 9 runs")
    assert text.endswith("horizon=600 (6); and 1 more")


def test_logrank_of_degenerate_samples_warns_nothing():
    """No event, events where one sample alone is at risk, one run each: p = 1 or a
    valid p, and no floating-point warning on the way."""
    import warnings

    cases = [
        ([INF, INF], [9.0, 9.0], [INF], [9.0]),  # nobody reaches it
        ([1.0], [9.0], [INF], [0.5]),  # y censored before x's event: x alone at risk
        ([2.0], [9.0], [3.0], [9.0]),  # one run each
        ([2.0, 2.0], [9.0, 9.0], [2.0], [9.0]),  # every run at risk has the event
    ]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ps = [R.logrank_p(*c) for c in cases]
    assert ps[0] == 1.0 and ps[1] == 1.0 and ps[3] == 1.0
    assert 0.0 < ps[2] <= 1.0
