"""experiments.run: rewards against hand computation, determinism, records on
disk (atomic, interrupted runs), validation, learning, and ``infomotiv run``."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

from infomotiv import experiments, learners, tasks
from infomotiv.cli import main

from ._interrupt import run_interrupted


def plain_codes(s, bins=30, lo=-math.pi, hi=math.pi):
    return np.clip(np.floor((s - lo) * (bins / (hi - lo))).astype(int), 0, bins - 1)


def plain_entropy(codes):
    _, counts = np.unique(codes, return_counts=True, axis=0)
    p = counts / counts.sum()
    return -(p * np.log(p)).sum()


def plain_pi(s, bins=30):
    """Normalised one-step PI from plain numpy counting: I(S_t; S_t+1) / log bins."""
    c = plain_codes(s, bins)
    joint = np.stack([c[:-1], c[1:]], axis=1)
    i = plain_entropy(c[:-1]) + plain_entropy(c[1:]) - plain_entropy(joint)
    return i / math.log(bins)


def first_batch_by_hand(seed, gamma, irf, **task_params):
    task = tasks.get("cartpole-swingup", **task_params)
    opt = learners.get("pgpe", n_params=task.n_params, seed=seed, **experiments.PAPER_PGPE)
    eps = task.evaluate_batch(opt.ask())
    ex = np.array([e.r_ex for e in eps])
    if irf == "pi":
        inn = np.array([plain_pi(e.sensors[:, 0]) for e in eps])
    else:
        inn = np.array([plain_entropy(plain_codes(e.sensors[:, 0])) / math.log(30) for e in eps])
    return ex, inn, ex + gamma * 4000.0 * inn


@pytest.mark.parametrize("irf", ["pi", "entropy"])
def test_first_batch_matches_hand_computation(irf):
    res = experiments.run(irf=irf, gamma=0.025, batches=3, seed=5)
    ex, inn, rew = first_batch_by_hand(5, 0.025, irf)
    assert res.r_ex[0] == pytest.approx(ex.mean(), abs=1e-9)
    assert res.r_in[0] == pytest.approx(inn.mean(), abs=1e-12)
    assert res.reward[0] == pytest.approx(rew.mean(), abs=1e-9)
    np.testing.assert_allclose(res.beta, 0.025 * 4000.0)
    assert 0.0 <= res.r_in.min() and res.r_in.max() <= 1.0
    assert res.best_theta.shape == (29,) and res.wall_time > 0


def test_no_irf_means_reward_is_r_ex():
    res = experiments.run(irf=None, batches=20, seed=1)
    np.testing.assert_array_equal(res.r_in, 0.0)
    np.testing.assert_array_equal(res.reward, res.r_ex)
    assert res.best_r_ex >= res.r_ex.max()
    assert tasks.get("cartpole-swingup").evaluate(res.best_theta).r_ex == res.best_r_ex


def test_deterministic_in_seed():
    a = experiments.run(irf="pi", gamma=0.0125, batches=30, seed=2)
    b = experiments.run(irf="pi", gamma=0.0125, batches=30, seed=2)
    c = experiments.run(irf="pi", gamma=0.0125, batches=30, seed=3)
    np.testing.assert_array_equal(a.reward, b.reward)
    np.testing.assert_array_equal(a.mu, b.mu)
    assert not np.array_equal(a.reward, c.reward)


def test_other_combiner_and_task_params():
    res = experiments.run(
        irf="entropy", combiner="multiplicative", gamma=0.5, batches=5, seed=0,
        task_params={"controller": "D", "angle_input": "sincos"},
    )  # fmt: skip
    assert res.best_theta.shape == (50,)
    np.testing.assert_allclose(res.beta, 0.5)  # the multiplicative combiner reports gamma
    ex, inn, _ = first_batch_by_hand(0, 0.5, "entropy", controller="D", angle_input="sincos")
    assert res.reward[0] == pytest.approx((ex * (1 + 0.5 * inn)).mean(), abs=1e-9)


def test_decaying_factor_follows_its_schedule_and_from_zero_is_the_constant_zero():
    """benchmarks/sweeps/cartpole-B-decaying.toml's combiner: beta_n = gamma * 4000 *
    max(0, 1 - n / N) per batch, R_ex alone from batch N on; gamma = 0 is the linear run."""
    kw = dict(irf="pi", batches=12, seed=2, task_params={"controller": "B"})
    res = experiments.run(combiner="decaying", gamma=0.05, combiner_params={"zero_at": 8}, **kw)
    n = np.arange(12)
    np.testing.assert_allclose(res.beta, 0.05 * 4000.0 * np.maximum(0.0, 1 - n / 8), rtol=1e-15)
    np.testing.assert_array_equal(res.reward[8:], res.r_ex[8:])
    assert np.all(res.reward[:8] > res.r_ex[:8])  # R_in > 0 while the factor is on
    dec0 = experiments.run(combiner="decaying", gamma=0.0, combiner_params={"zero_at": 8}, **kw)
    lin0 = experiments.run(combiner="linear", gamma=0.0, **kw)
    np.testing.assert_array_equal(dec0.r_ex, lin0.r_ex)
    np.testing.assert_array_equal(dec0.mu, lin0.mu)


def test_save_load_roundtrip(tmp_path):
    res = experiments.run(irf="pi", gamma=0.0125, batches=7, seed=0)
    npz = experiments.save_result(res, tmp_path / "r")
    assert npz.name == "r.npz" and (tmp_path / "r.json").exists()
    back = experiments.load_result(tmp_path / "r.npz")
    for k in ("r_ex", "r_in", "reward", "beta", "best_theta", "mu", "sigma"):
        np.testing.assert_array_equal(getattr(back, k), getattr(res, k))
    assert back.config == res.config and back.batches_done == 7 and back.complete
    assert json.loads((tmp_path / "r.json").read_text())["config"]["learner_params"]["m_init"]
    with pytest.raises(FileNotFoundError, match="no saved run"):
        experiments.load_result(tmp_path / "missing")


def test_interrupted_run_leaves_last_checkpoint_intact(tmp_path):
    run_interrupted(25, irf="pi", batches=50, seed=0, out=tmp_path, save_every=10)
    files = sorted(p.name for p in tmp_path.iterdir())
    # no .tmp and no lock left; the checkpoint is npz + JSON (no pickle)
    assert [f.split(".", 1)[1] for f in files] == ["ckpt.json", "ckpt.npz", "json", "npz"]
    for f in files:
        if f.endswith(".npz"):
            np.load(tmp_path / f, allow_pickle=False)
    part = experiments.load_result(tmp_path / files[2])
    assert part.batches_done == 20 and not part.complete and len(part.r_ex) == 20
    full = experiments.run(irf="pi", batches=50, seed=0, out=tmp_path, save_every=10)
    np.testing.assert_array_equal(full.r_ex[:20], part.r_ex)
    assert experiments.load_result(tmp_path / files[2]).complete
    assert sorted(p.name for p in tmp_path.iterdir()) == files[2:]  # checkpoint gone


def test_resumed_run_is_bit_identical_to_an_uninterrupted_one(tmp_path):
    kw = dict(irf="entropy", gamma=0.025, batches=60, seed=4, save_every=7)

    def stop(done, total):
        if done == 30:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        experiments.run(**kw, out=tmp_path / "a", progress=stop)
    resumed = experiments.run(**kw, out=tmp_path / "a")
    fresh = experiments.run(**kw, out=tmp_path / "b")
    for name in ("r_ex", "r_in", "reward", "beta", "best_theta", "mu", "sigma"):
        np.testing.assert_array_equal(getattr(resumed, name), getattr(fresh, name), err_msg=name)
    # a complete record is returned as it is, not recomputed
    again = experiments.run(**kw, out=tmp_path / "a", progress=stop)
    np.testing.assert_array_equal(again.r_ex, fresh.r_ex)
    # resume=False starts afresh (and is stopped again by the callback), but its
    # checkpoints never replace the complete record that is there
    with pytest.raises(KeyboardInterrupt):
        experiments.run(**kw, out=tmp_path / "a", progress=stop, resume=False)
    (kept,) = experiments.load_sweep(tmp_path / "a")
    assert kept.complete
    np.testing.assert_array_equal(kept.r_ex, fresh.r_ex)


@pytest.mark.parametrize(
    ("kwargs", "exc", "word"),
    [({"irf": "mi"}, ValueError, "irf"),
     ({"irf": None, "gamma": 0.1}, ValueError, "gamma"),
     ({"batches": 0}, ValueError, "batches"),
     ({"seed": -1}, ValueError, "seed"),
     ({"gamma": float("nan")}, ValueError, "gamma"),
     ({"task_params": [1]}, TypeError, "task_params"),
     ({"learner": 3}, TypeError, "learner"),
     ({"task_params": {"controller": "Q"}}, ValueError, "controller"),
     ({"learner": "pgpee"}, ValueError, "pgpe")],
)  # fmt: skip
def test_validation(kwargs, exc, word):
    with pytest.raises(exc, match=word):
        experiments.run(**{"batches": 2, **kwargs})


def test_pgpe_without_irf_improves_r_ex():
    """Calibrated at reduced scale: in 1000 batches every one of 8 measured seeds
    went from a mean R_ex <= 0.5 over the first 100 batches to >= 100 over the
    last 100 (the paper's curves need thousands of batches to saturate)."""
    improved = 0
    for seed in range(5):
        res = experiments.run(irf=None, batches=1000, seed=seed)
        if res.r_ex[-100:].mean() > res.r_ex[:100].mean() + 50.0:
            improved += 1
    assert improved >= 4


def test_cli_run_writes_record(tmp_path):
    result = CliRunner().invoke(
        main,
        ["run", "cartpole-swingup", "--irf", "entropy", "--gamma", "0.0125", "--batches", "12",
         "--seed", "3", "--out", str(tmp_path), "--quiet", "--task-param", "controller=C"],
    )  # fmt: skip
    assert result.exit_code == 0, result.output
    (npz,) = tmp_path.glob("*.npz")
    res = experiments.load_result(npz)
    assert res.complete and len(res.r_ex) == 12 and res.best_theta.shape == (33,)
    assert res.config["seed"] == 3 and res.config["irf"] == "entropy"
    assert str(npz) in result.output


def test_cli_run_errors(tmp_path):
    r = CliRunner().invoke(main, ["run", "cartpole-swingup", "--irf", "bogus"])
    assert r.exit_code == 2
    r = CliRunner().invoke(main, ["run", "no-such-task", "--batches", "2", "--out", str(tmp_path)])
    assert r.exit_code == 1 and "unknown task" in r.output
    r = CliRunner().invoke(
        main, ["run", "cartpole-swingup", "--batches", "0", "--out", str(tmp_path), "--quiet"]
    )
    assert r.exit_code == 1 and "batches" in r.output


def test_task_defaults_choose_estimator_learner_settings_and_batches():
    """Hexapods: the paper's pairwise IRF and PGPE settings come from the task."""
    from infomotiv import estimators, learners, tasks

    res = experiments.run(task="hexapod-locomotion", irf="pi", gamma=0.01, batches=2, seed=0,
                          task_params={"horizon": 60})  # fmt: skip
    cfg = res.config
    assert cfg["estimator"] == "pairwise"
    # the task's IRF (plain sum of 20 pair terms, 5 bins, Chao-Shen) with the
    # pairs drawn from the run's seed and stored explicitly
    est = estimators.get("pairwise", pairs=20, seed=0, bins=5, range=(-1, 1),
                         correction="chao-shen")  # fmt: skip
    pairs = [list(p) for p in est.draw_pairs(12)]
    assert cfg["estimator_params"] == {"pairs": pairs, "bins": 5, "range": [-1.0, 1.0],
                                       "correction": "chao-shen", "normalise": False,
                                       "seed": 0}  # fmt: skip
    assert cfg["learner_params"] == {"sigma_init": 2.0, "alpha": 0.1, "rollouts": 2}
    # R_in is the pairwise PI of the joint angles mapped to [-1, 1] by the joint limits
    task = tasks.get("hexapod-locomotion", horizon=60)
    opt = learners.get("pgpe", n_params=task.n_params, seed=0, **task.paper_pgpe)
    thetas = opt.ask()
    lo, hi = task.sensor_ranges[:12].T
    inn = []
    for th in thetas:
        S = task.evaluate(th).sensors[:, :12]
        inn.append(est.predictive_information((S - lo) / (hi - lo) * 2 - 1))
    assert res.r_in[0] == pytest.approx(np.mean(inn), abs=1e-9)
    # the cart-pole keeps its binned IRF and the paper's 10000 batches by default
    assert tasks.get("cartpole-swingup").paper_batches == 10000
    assert tasks.get("cartpole-swingup").irf_estimator[0] == "binned"
