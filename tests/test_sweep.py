"""Sweeps: grids, engines, resumability, loading, plotting and the CLI."""

import numpy as np
import pytest
from click.testing import CliRunner

from infomotiv import experiments
from infomotiv.cli import main
from infomotiv.experiments import engines

SMALL = {"task": "cartpole-swingup", "batches": 12, "task_params": {"controller": "B"}}


def test_grid_is_the_cartesian_product():
    g = experiments.grid(irf=["pi", "entropy"], gamma=(0.0, 0.01, 0.02), seed=range(2),
                         batches=5, task_params={"controller": "B"})  # fmt: skip
    assert len(g) == 12
    assert g[0] == {"batches": 5, "task_params": {"controller": "B"}, "irf": "pi",
                    "gamma": 0.0, "seed": 0}  # fmt: skip
    assert g[1]["seed"] == 1 and g[2]["gamma"] == 0.01  # last axis fastest
    assert len({(c["irf"], c["gamma"], c["seed"]) for c in g}) == 12
    with pytest.raises(ValueError, match="empty"):
        experiments.grid(seed=[])


@pytest.mark.parametrize("engine", ["serial", "joblib"])
def test_sweep_equals_individual_runs(tmp_path, engine):
    axes = dict(irf=["pi", "entropy"], gamma=[0.0, 0.05], seed=range(2), **SMALL)
    res = experiments.sweep(tmp_path / engine, engine=engine, n_jobs=2, progress=False, **axes)
    # the gamma = 0 runs learn from R_ex alone: one shared run per seed for both IRFs
    assert len(res) == 6
    got = {(str(r.config["irf"]), r.config["gamma"], r.config["seed"]): r for r in res}
    assert sorted(got) == [("['entropy', 'pi']", 0.0, 0), ("['entropy', 'pi']", 0.0, 1),
                           ("entropy", 0.05, 0), ("entropy", 0.05, 1),
                           ("pi", 0.05, 0), ("pi", 0.05, 1)]  # fmt: skip
    for cfg in experiments.grid(**axes):
        alone = experiments.run(**cfg)
        if cfg["gamma"] == 0.0:
            r = got[("['entropy', 'pi']", 0.0, cfg["seed"])]
            np.testing.assert_array_equal(r.r_in_by_irf[cfg["irf"]], alone.r_in)
            np.testing.assert_array_equal(r.reward, alone.reward)
        else:
            r = got[(cfg["irf"], cfg["gamma"], cfg["seed"])]
            np.testing.assert_array_equal(r.r_in, alone.r_in)
        np.testing.assert_array_equal(r.r_ex, alone.r_ex)
        np.testing.assert_array_equal(r.mu, alone.mu)


def test_sweep_is_resumable_and_skips_complete_runs(tmp_path):
    cfgs = experiments.grid(irf="pi", gamma=[0.0, 0.025], seed=range(2), **SMALL)
    first = experiments.sweep(tmp_path, configs=cfgs[:2], engine="serial", progress=False)
    stamps = {p.name: p.stat().st_mtime_ns for p in tmp_path.glob("*.npz")}
    calls = []

    class Counting(engines.SerialEngine):
        def map_unordered(self, fn, items):
            for i, item in enumerate(items):
                calls.append(i)
                yield i, fn(item)

    allres = experiments.sweep(tmp_path, configs=cfgs, engine=Counting(), progress=False)
    assert len(allres) == 4 and calls == [0, 1, 2, 3]
    # the first two were loaded, not rewritten
    for name, t in stamps.items():
        assert (tmp_path / name).stat().st_mtime_ns == t
    np.testing.assert_array_equal(allres[0].r_ex, first[0].r_ex)
    loaded = experiments.load_sweep(tmp_path)
    assert len(loaded) == 4 and all(r.complete for r in loaded)


def test_sweep_errors(tmp_path):
    with pytest.raises(ValueError, match="'out'"):
        experiments.sweep(tmp_path, configs=[{"out": "x", **SMALL}], progress=False)
    with pytest.raises(TypeError, match="not both"):
        experiments.sweep(tmp_path, configs=[SMALL], seed=[1, 2], progress=False)
    with pytest.raises(ValueError, match="unknown engine 'spark'.*joblib"):
        experiments.sweep(tmp_path, engine="spark", progress=False, **SMALL)
    with pytest.raises(ValueError, match="n_jobs must be >= 1"):
        experiments.sweep(tmp_path, engine="joblib", n_jobs=0, progress=False, **SMALL)


def test_engines_are_registered_through_entry_points():
    assert {"serial", "joblib", "dask"} <= set(engines.available())
    assert engines.registry.spec("joblib").entry_point.endswith(":JoblibEngine")


def test_plot_writes_an_image_with_one_curve_per_group(tmp_path):
    res = experiments.sweep(
        tmp_path,
        engine="serial",
        progress=False,
        share=False,  # one run per (irf, gamma, seed), the gamma = 0 ones too
        irf=["pi", "entropy"],
        gamma=[0.0, 0.05],
        seed=range(2),
        **SMALL,
    )
    groups = experiments.plot.group_results(res, ("irf", "gamma"))
    assert sorted(groups) == [("entropy", 0.0), ("entropy", 0.05), ("pi", 0.0), ("pi", 0.05)]
    mean, q25, q75 = experiments.plot.curves(groups[("pi", 0.05)], "r_in", smooth=1)
    runs = groups[("pi", 0.05)]
    Y = np.stack([r.r_in for r in runs])
    np.testing.assert_allclose(mean, Y.mean(axis=0))
    np.testing.assert_allclose(q25, np.percentile(Y, 25, axis=0))
    np.testing.assert_allclose(q75, np.percentile(Y, 75, axis=0))
    out = tmp_path / "fig.png"
    fig = experiments.plot_results(res, out=out, smooth=3)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(fig.axes[0].lines) == 4
    # grouping by a task parameter works too
    assert list(experiments.plot.group_results(res, ("controller",))) == [("B",)]
    with pytest.raises(ValueError, match="metric"):
        experiments.plot.curves(runs, "loss")


def test_sweep_and_plot_cli(tmp_path):
    runner = CliRunner()
    out = tmp_path / "res"
    args = ["sweep", "cartpole-swingup", "--irf", "pi", "--irf", "none", "--gamma", "0",
            "--gamma", "0.05", "--seeds", "2", "--batches", "8", "--out", str(out),
            "--engine", "serial", "--quiet", "--task-param", "controller=B"]  # fmt: skip
    res = runner.invoke(main, args)
    assert res.exit_code == 0, res.output
    assert "6 runs complete" in res.stdout  # irf none only with gamma 0
    assert len(experiments.load_sweep(out)) == 6
    res = runner.invoke(main, ["plot", str(out), "--metric", "r_ex", "--smooth", "2"])
    assert res.exit_code == 0, res.output
    assert (out / "curves.png").exists()
    bad = runner.invoke(main, ["sweep", "cartpole-swingup", "--seeds", "0", "--out", str(out)])
    assert bad.exit_code != 0 and "--seeds" in bad.stderr
    bad = runner.invoke(
        main,
        [
            "sweep",
            "no-such-task",
            "--seeds",
            "1",
            "--batches",
            "2",
            "--out",
            str(out),
            "--quiet",
            "--engine",
            "serial",
        ],
    )
    assert bad.exit_code != 0 and "cartpole-swingup" in bad.stderr
    empty = tmp_path / "empty"
    empty.mkdir()
    bad = runner.invoke(main, ["plot", str(empty)])
    assert bad.exit_code != 0 and "no complete run" in bad.stderr


def test_one_irf_gamma0_records_of_an_earlier_sweep_are_kept(tmp_path):
    axes = dict(irf=["pi", "entropy"], gamma=[0.0, 0.05], seed=range(2), **SMALL)
    old = experiments.sweep(tmp_path, engine="serial", progress=False, share=False, **axes)
    assert len(old) == 8
    again = experiments.sweep(tmp_path, engine="serial", progress=False, **axes)
    assert len(again) == 8 and all(r.loaded for r in again)  # nothing computed again
    assert len(list(tmp_path.glob("*.npz"))) == 8
    assert experiments.run_config(**{**SMALL, "irf": "pi", "seed": 1}) == next(
        r.config for r in old if r.config["irf"] == "pi" and r.config["gamma"] == 0.0
        and r.config["seed"] == 1
    )  # fmt: skip


def test_sweep_submits_runs_seed_major_and_returns_them_in_grid_order(tmp_path):
    # a sweep interrupted half-way then holds whole seeds (the reproduction pages count them)
    cfgs = experiments.grid(irf="pi", gamma=[0.0, 0.025], seed=range(3), **SMALL)
    seen = []

    class Recording(engines.SerialEngine):
        def map_unordered(self, fn, items):
            for i, item in enumerate(items):
                seen.append((item["seed"], item["gamma"]))
                yield i, fn(item)

    res = experiments.sweep(tmp_path, configs=cfgs, engine=Recording(), progress=False)
    assert seen == [(0, 0.0), (0, 0.025), (1, 0.0), (1, 0.025), (2, 0.0), (2, 0.025)]
    assert [(r.config["gamma"], r.config["seed"]) for r in res] == [
        (c["gamma"], c["seed"]) for c in cfgs
    ]
    from infomotiv.experiments.sweep import seed_major

    order = seed_major([{"seed": 2}, {"seed": None}, {"seed": 1}, {"seed": 2}, {}])
    assert order == [2, 0, 3, 1, 4]
