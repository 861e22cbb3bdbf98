"""Results tables and their statistics, against independent references
(scipy, brute force, hand-computed tables), on records written by hand."""

import importlib
import itertools
import json
import math
import warnings

import numpy as np
import pytest
from scipy import stats
from statsmodels.stats.multitest import multipletests

from infomotiv import experiments

R = importlib.import_module("infomotiv.experiments.results")  # the module, not the function

BATCHES = 60


def write_record(out, irf, gamma, seed, r_ex, *, complete=True, extra=None, r_in_by=None, **tp):
    """A record as experiments.run writes it (save_result), with chosen arrays;
    ``extra`` replaces or adds config keys."""
    config = {"task": "cartpole-swingup", "task_params": {"controller": "B", **tp},
              "learner": "pgpe", "irf": irf, "estimator": "binned",
              "combiner": "linear", "combiner_params": {"gamma": gamma, "scale": 4000.0},
              "gamma": gamma, "batches": BATCHES, "seed": seed, **(extra or {})}  # fmt: skip
    n = len(r_ex) if complete else len(r_ex) // 2
    r_ex = np.asarray(r_ex, dtype=float)[:n]
    res = experiments.RunResult(
        r_ex=r_ex, r_in=np.full(n, 0.5), reward=r_ex, beta=np.zeros(n), best_theta=np.zeros(3),
        best_r_ex=float(r_ex.max()), mu=np.zeros(3), sigma=np.ones(3), wall_time=1.5 + seed,
        config=config, batches_done=n,
    )  # fmt: skip
    name = experiments.run_id({**config, "irf": "+".join(irf) if isinstance(irf, list) else irf})
    base = out / name
    experiments.save_result(res, base)
    if r_in_by is not None:  # a shared gamma = 0 run: r_in_<irf> per IRF (RECORDS.md)
        npz = base.with_name(base.name + ".npz")
        with np.load(npz) as z:
            arrays = dict(z)
        arrays.update({f"r_in_{k}": np.full(n, v) for k, v in r_in_by.items()})
        np.savez_compressed(npz, **arrays)
    return base


def curve(rng, level, jump_at):
    """Noise around 0, then around ``level`` from batch ``jump_at`` on."""
    y = rng.normal(0, 5, BATCHES)
    if jump_at is not None:
        y[jump_at:] += level
    return y


@pytest.fixture
def folder(tmp_path):
    rng = np.random.default_rng(7)
    arrays = {}
    for irf, gamma, seed in itertools.product(["pi", "entropy"], [0.0, 0.0125, 0.05], range(6)):
        jump = [None, 10, 20, 30, 40, 50][(seed + int(100 * gamma)) % 6]
        y = curve(rng, 1500 if gamma else 1200, jump)
        arrays[(irf, gamma, seed)] = y
        write_record(tmp_path, irf, gamma, seed, y)
    write_record(tmp_path, "pi", 0.05, 9, curve(rng, 0, None), complete=False)
    return tmp_path, arrays


def final(y, fw=0.1):
    return y[-max(1, math.ceil(fw * len(y))) :].mean()


def test_results_has_one_row_per_run_with_its_grid_values(folder):
    out, arrays = folder
    df = experiments.results(out, thresholds=[1000, 5000], smooth=5)
    assert list(df.columns) == ["run_id", "irf", "gamma", "seed", "complete", "batches_done",
                                "r_ex_final", "batches_to", "wall_time"]  # fmt: skip
    assert len(df) == len(arrays) + 1 and (~df.complete).sum() == 1
    for row in df[df.complete].itertuples():
        y = arrays[(row.irf, row.gamma, row.seed)]
        assert row.r_ex_final == pytest.approx(y[-6:].mean(), rel=1e-12)
        assert row.batches_done == BATCHES and row.wall_time == 1.5 + row.seed
        # batches_to: brute force over every 5-batch window (1-based batch), NaN if none
        hits = [n for n in range(5, BATCHES + 1) if y[n - 5 : n].mean() >= 1000]
        got = row.batches_to[1000.0]
        assert (hits and got == hits[0]) or (not hits and math.isnan(got))
        assert math.isnan(row.batches_to[5000.0])
    reached = [r[1000.0] for r in df[df.complete].batches_to]
    assert sum(map(math.isfinite, reached)) == 30  # 5 of 6 seeds jump (at 10..50) per cell
    # the default thresholds are the task's (cart-pole: 1000), the default window 50
    assert list(experiments.results(out).batches_to.iloc[0]) == [1000.0]
    df2 = experiments.results(out, final_window=0.5)
    row = df2[df2.complete].iloc[0]
    assert row.r_ex_final == pytest.approx(arrays[(row.irf, row.gamma, row.seed)][-30:].mean())
    with pytest.raises(ValueError, match="final_window"):
        experiments.results(out, final_window=0)


def test_cells_statistics_against_independent_references(folder):
    out, arrays = folder
    df = experiments.cells(out, thresholds=[1000, 5000], smooth=5, n_boot=500, seed=3)
    assert len(df) == 6 and set(df.n_runs) == {6}  # the incomplete run is left out
    assert df.attrs["thresholds"] == (1000.0, 5000.0)
    for row in df.to_dict("records"):
        ys = [arrays[(row["irf"], row["gamma"], s)] for s in range(6)]
        x = np.array([final(y) for y in ys])
        assert row["r_ex_final_mean"] == pytest.approx(x.mean())
        assert row["r_ex_final_median"] == pytest.approx(np.median(x))
        # batches_to: brute force over every window, median with never = inf
        firsts = []
        for y in ys:
            hits = [n for n in range(5, BATCHES + 1) if y[n - 5 : n].mean() >= 1000]
            firsts.append(hits[0] if hits else math.inf)
        med = float(np.median(firsts))
        got = row["batches_to"][1000.0]
        assert (math.isnan(got) and math.isinf(med)) or got == med
        assert row["n_reached"][1000.0] == sum(map(math.isfinite, firsts))
        assert math.isnan(row["batches_to"][5000.0]) and row["n_reached"][5000.0] == 0
        # the seeded percentile bootstrap of the mean agrees with scipy's
        lo, hi = row["ci95"]
        ref = stats.bootstrap((x,), np.mean, n_resamples=20000, method="percentile",
                              rng=np.random.default_rng(0)).confidence_interval  # fmt: skip
        spread = x.std() + 1.0
        assert abs(lo - ref.low) < 0.15 * spread and abs(hi - ref.high) < 0.15 * spread
        assert lo <= x.mean() <= hi
        if row["gamma"] == 0.0:
            assert math.isnan(row["p_value"]) and math.isnan(row["effect_size"])
            continue
        y0 = np.array([final(arrays[(row["irf"], 0.0, s)]) for s in range(6)])
        assert row["p_value"] == pytest.approx(
            stats.mannwhitneyu(x, y0, alternative="two-sided").pvalue, rel=1e-12
        )
        brute = sum(np.sign(a - b) for a in x for b in y0) / (len(x) * len(y0))
        assert row["effect_size"] == pytest.approx(brute, abs=1e-15)
    tested = df[df.gamma > 0]
    holm_ref = multipletests(tested.p_value.to_numpy(), method="holm")[1]
    np.testing.assert_allclose(tested.p_holm, holm_ref, rtol=1e-12)
    again = experiments.cells(out, thresholds=[1000, 5000], smooth=5, n_boot=500, seed=3)
    assert list(again.ci95) == list(df.ci95)  # seeded


def test_holm_against_a_hand_computed_table():
    # sorted: 0.005 x 4 = 0.02; 0.01 x 3 = 0.03; 0.03 x 2 = 0.06; 0.04 x 1 = 0.04 -> 0.06
    np.testing.assert_allclose(R.holm([0.01, 0.04, 0.03, 0.005]), [0.03, 0.06, 0.06, 0.02])
    np.testing.assert_allclose(R.holm([0.5, 0.6]), [1.0, 1.0])  # capped at 1, monotone
    np.testing.assert_allclose(R.holm([0.02]), [0.02])
    np.testing.assert_allclose(R.holm([0.01, 0.01, 0.2]), [0.03, 0.03, 0.2])
    with pytest.raises(ValueError, match="p-values"):
        R.holm([0.1, float("nan")])


def test_cliffs_delta_against_brute_force():
    rng = np.random.default_rng(1)
    for _ in range(20):
        x = rng.integers(0, 5, rng.integers(1, 9)).astype(float)  # ties included
        y = rng.integers(0, 5, rng.integers(1, 9)).astype(float)
        brute = np.mean([np.sign(a - b) for a in x for b in y])
        assert R.cliffs_delta(x, y) == pytest.approx(brute, abs=1e-15)
    assert R.cliffs_delta([3, 4], [1, 2]) == 1.0 and R.cliffs_delta([1], [2]) == -1.0
    with pytest.raises(ValueError, match="non-empty"):
        R.cliffs_delta([], [1])


def test_final_mean_is_the_mean_of_the_last_fraction_of_batches():
    y = np.arange(1.0, 11.0)  # 1..10
    assert R.final_mean(y) == 10.0  # last 10 % of 10 batches: one batch
    assert R.final_mean(y, 0.3) == 9.0  # mean of 8, 9, 10
    assert R.final_mean(y, 0.25) == 9.0  # ceil(2.5) = 3 batches
    assert R.final_mean(y, 1.0) == 5.5
    assert R.final_mean(y[:3], 0.1) == 3.0  # at least one batch
    assert math.isnan(R.final_mean(np.array([])))
    for bad in (0.0, -0.1, 1.5):
        with pytest.raises(ValueError, match="final_window"):
            R.final_mean(y, bad)


def test_first_reach_is_the_first_window_whose_mean_reaches_the_threshold():
    y = np.array([0, 0, 10, 0, 10, 10, 10, 0])
    assert R.first_reach(y, 10, 1) == 3  # batch 3 (1-based)
    assert R.first_reach(y, 20 / 3, 3) == 5  # mean of batches 3..5 = 20/3
    assert R.first_reach(y, 10, 3) == 7
    assert math.isinf(R.first_reach(y, 11, 1))
    assert R.first_reach(y[:2], 0, 50) == 2  # window cut to the run


def test_shared_gamma0_run_belongs_to_every_listed_irf(tmp_path):
    rng = np.random.default_rng(2)
    finals = {}
    for seed in range(4):
        y = curve(rng, 100 * seed, 5)
        write_record(
            tmp_path, ["entropy", "pi"], 0.0, seed, y, r_in_by={"pi": 0.25, "entropy": 0.75}
        )
        finals[(0.0, seed)] = final(y)
        for irf in ("pi", "entropy"):
            y = curve(rng, 200 + 100 * seed, 5)
            write_record(tmp_path, irf, 0.025, seed, y)
            finals[(irf, seed)] = final(y)
    recs = R.load_records(tmp_path)
    shared = [r for r in recs if r.config["gamma"] == 0.0]
    assert len(shared) == 4
    assert {k: float(v[0]) for k, v in shared[0].r_in.items()} == {"pi": 0.25, "entropy": 0.75}
    runs = experiments.results(tmp_path)
    assert len(runs) == 12 and all(v == ["entropy", "pi"] for v in runs[runs.gamma == 0].irf)
    df = experiments.cells(tmp_path, thresholds=[])
    assert sorted(zip(df.irf, df.gamma, df.n_runs, strict=True)) == [
        ("entropy", 0.0, 4), ("entropy", 0.025, 4), ("pi", 0.0, 4), ("pi", 0.025, 4)
    ]  # fmt: skip
    y0 = [finals[(0.0, s)] for s in range(4)]
    for irf in ("pi", "entropy"):
        row = df[(df.irf == irf) & (df.gamma == 0.025)].iloc[0]
        x = [finals[(irf, s)] for s in range(4)]
        assert row.p_value == pytest.approx(stats.mannwhitneyu(x, y0).pvalue)


def test_gamma0_reference_falls_back_to_the_irf_none_runs(tmp_path):
    rng = np.random.default_rng(3)
    for seed in range(3):
        write_record(tmp_path, None, 0.0, seed, curve(rng, 0, None))
        write_record(tmp_path, "pi", 0.05, seed, curve(rng, 500, 3))
    df = experiments.cells(tmp_path, thresholds=[])
    row = df[df.gamma == 0.05].iloc[0]
    assert row.n_reference == 3 and row.p_value == pytest.approx(0.1)  # exact MWU, 3 vs 3
    assert row.effect_size == 1.0


def test_axes_inferred_or_from_the_manifest(tmp_path):
    rng = np.random.default_rng(4)
    for angle, seed in itertools.product(["wrapped", "unwrapped"], range(2)):
        write_record(tmp_path, "pi", 0.0, seed, curve(rng, 0, None), angle_input=angle)
    # combiner_params.gamma differs with gamma but follows from it: no axis
    write_record(tmp_path, "pi", 0.05, 0, curve(rng, 0, None), angle_input="wrapped")
    assert R.sweep_axes(tmp_path) == ["irf", "gamma", "task_params.angle_input", "seed"]
    df = experiments.cells(tmp_path, thresholds=[])
    assert len(df) == 3 and "task_params.angle_input" in df.columns
    (tmp_path / "sweep.json").write_text(json.dumps({"axes": ["irf", "gamma", "seed"]}))
    assert R.sweep_axes(tmp_path) == ["irf", "gamma", "seed"]
    assert len(experiments.cells(tmp_path, thresholds=[])) == 2


def test_damaged_records_give_one_warning_each_and_are_skipped(tmp_path):
    rng = np.random.default_rng(5)
    good = write_record(tmp_path, "pi", 0.0, 0, curve(rng, 0, None))
    trunc = write_record(tmp_path, "pi", 0.0, 1, curve(rng, 0, None))
    npz = trunc.with_name(trunc.name + ".npz")
    npz.write_bytes(npz.read_bytes()[:100])
    bad = write_record(tmp_path, "pi", 0.0, 2, curve(rng, 0, None))
    bad.with_name(bad.name + ".json").write_text('{"config": {')
    (tmp_path / "sweep.json").write_text("{}")  # no record, no warning
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        df = experiments.results(tmp_path)
    assert list(df.run_id) == [good.name]
    msgs = sorted(str(w.message) for w in caught)
    assert len(msgs) == 2 and all(w.category is R.DamagedRecordWarning for w in caught)
    assert trunc.name + ".json" in msgs[0] + msgs[1] and bad.name + ".json" in msgs[0] + msgs[1]
    assert all("\n" not in m for m in msgs)


def test_thresholds_default_from_the_task():
    from infomotiv import tasks

    assert tasks.Task.thresholds == ()
    assert R.task_thresholds("cartpole-swingup") == (1000.0,)
    assert R.task_thresholds("hexapod-rescue") == (5.0, 20.0)
    assert R.task_thresholds("no-such-task") == ()


def test_json_has_exactly_the_issue_keys(folder):
    out, _ = folder
    runs, cells_df, _ = R.tables(out, thresholds=[1000], smooth=5, n_boot=50)
    doc = json.loads(json.dumps(R.to_json(runs, cells_df)))  # strict JSON: no NaN
    assert set(doc) == {"runs", "cells"}
    assert all(set(r) == {"run_id", "complete", "batches_done", "r_ex_final", "batches_to",
                          "irf", "gamma", "seed"} for r in doc["runs"])  # fmt: skip
    keys = {"irf", "gamma", "n_runs", "r_ex_final_mean", "r_ex_final_median", "ci95",
            "batches_to", "n_reached", "p_logrank", "p_logrank_holm", "p_value", "p_holm",
            "effect_size"}  # fmt: skip
    assert all(set(c) == keys for c in doc["cells"])
    zero = [c for c in doc["cells"] if c["gamma"] == 0.0]
    assert zero and all(c["p_value"] is None and c["p_holm"] is None for c in zero)
    assert all(c["p_logrank"] == {"1000": None} for c in zero)
    per_t = ("batches_to", "n_reached", "p_logrank", "p_logrank_holm")
    assert all(set(c[k]) == {"1000"} for c in doc["cells"] for k in per_t)
    assert all(len(c["ci95"]) == 2 for c in doc["cells"])
    # the JSON's values are the DataFrame's (null for NaN)
    for c, row in zip(doc["cells"], cells_df.to_dict("records"), strict=True):
        assert c["n_reached"]["1000"] == row["n_reached"][1000.0]
        for k in ("p_logrank", "p_logrank_holm"):
            v = row[k][1000.0]
            assert c[k]["1000"] == (None if math.isnan(v) else v)
    # each run: its first batch to each threshold, or null
    for r, row in zip(doc["runs"], runs.to_dict("records"), strict=True):
        v = row["batches_to"][1000.0]
        assert set(r["batches_to"]) == {"1000"}
        assert r["batches_to"]["1000"] == (None if math.isnan(v) else v)


def test_results_cli_table_json_csv_and_errors(folder, tmp_path_factory):
    from click.testing import CliRunner

    from infomotiv.cli import main

    out, arrays = folder
    runner = CliRunner()
    res = runner.invoke(main, ["results", str(out), "--threshold", "1000", "--smooth", "5"])
    assert res.exit_code == 0, res.output
    lines = res.stdout.splitlines()
    assert "batches to 1000" in lines[0] and "p Holm" in lines[0]
    assert "p log-rank 1000" in lines[0] and "warning" not in res.stderr  # 6 runs a cell
    assert sum(" 6 " in ln for ln in lines[1:7]) == 6 and "36 complete runs of 37" in res.stdout
    doc = json.loads(
        runner.invoke(main, ["results", str(out), "--json", "--threshold", "1000"]).stdout
    )
    ref = experiments.cells(out, thresholds=[1000])
    assert [c["p_value"] for c in doc["cells"]] == [
        None if math.isnan(p) else p for p in ref.p_value
    ]
    csv = tmp_path_factory.mktemp("csv") / "cells.csv"
    res = runner.invoke(main, ["results", str(out), "--csv", str(csv), "--threshold", "1000"])
    assert res.exit_code == 0, res.output
    import pandas as pd

    table = pd.read_csv(csv)
    assert {
        "ci95_lo",
        "ci95_hi",
        "batches_to_1000",
        "n_reached_1000",
        "p_logrank_1000",
        "p_logrank_holm_1000",
        "p_holm",
    } <= set(table.columns)
    np.testing.assert_allclose(table.r_ex_final_mean, ref.r_ex_final_mean)
    for args, msg in [
        (["results", str(out), "--smooth", "0"], "--smooth"),
        (["results", str(out), "--final-window", "2"], "final_window"),
        (["results", str(out / "nope")], "does not exist"),
        (["results", str(out), "--threshold", "x"], "--threshold"),
    ]:
        bad = runner.invoke(main, args)
        assert bad.exit_code != 0 and msg in bad.stderr, bad.output
    empty = tmp_path_factory.mktemp("empty")
    bad = runner.invoke(main, ["results", str(empty)])
    assert bad.exit_code != 0 and "no run records" in bad.stderr
    npz = next(out.glob("*.npz"))
    npz.write_bytes(b"junk")
    res = runner.invoke(main, ["results", str(out)])
    assert res.exit_code == 0 and res.stderr.count("\n") == 1 and npz.stem in res.stderr


def test_a_seed_counts_once_per_cell(tmp_path):
    rng = np.random.default_rng(6)
    for seed in range(3):
        y = curve(rng, 0, None)
        write_record(tmp_path, "pi", 0.0, seed, y)  # today's one-IRF gamma = 0 record
        write_record(tmp_path, ["entropy", "pi"], 0.0, seed, y)  # and a shared one
    write_record(tmp_path, "pi", 0.0, 0, curve(rng, 9, 5), angle_input="x")  # another run
    with pytest.warns(UserWarning, match="3 run.*repeat the R_ex"):
        df = experiments.cells(tmp_path, thresholds=[])
    assert R.sweep_axes(tmp_path) == ["irf", "gamma", "task_params.angle_input", "seed"]
    (tmp_path / "sweep.json").write_text(json.dumps({"axes": ["irf", "gamma", "seed"]}))
    with pytest.warns(UserWarning, match="3 run.*repeat the R_ex"):
        df = experiments.cells(tmp_path, thresholds=[])
    assert dict(zip(df.irf, df.n_runs, strict=True)) == {"pi": 4, "entropy": 3}
