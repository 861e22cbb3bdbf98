"""The run loop's fast path (issue 24) gives the Python path's numbers.

The Python path (public ask/tell, evaluate_batch, the estimator's public
methods per episode, the combiner's __call__) is forced with a task subclass
that overrides evaluate_batch (a plugin's override must never be bypassed);
both must give bit-identical records and checkpoints.
"""

from __future__ import annotations

import json
import math
import sys

import numpy as np
import pytest

from infomotiv import estimators, experiments, tasks
from infomotiv.tasks.cartpole import CartPoleSwingUp

RUN = sys.modules["infomotiv.experiments.run"]
KEYS = ("r_ex", "r_in", "reward", "beta", "best_theta", "mu", "sigma")


class SlowCartPole(CartPoleSwingUp):
    """The same task, but evaluate_batch is overridden: the run takes the Python path."""

    calls = 0

    def evaluate_batch(self, thetas, seeds=None):
        SlowCartPole.calls += 1
        return super().evaluate_batch(thetas, seeds)


def _same(a, b):
    for k in KEYS:
        np.testing.assert_array_equal(getattr(a, k), getattr(b, k), err_msg=k)
    assert a.best_r_ex == b.best_r_ex
    assert a.r_in_by_irf.keys() == b.r_in_by_irf.keys()
    for k in a.r_in_by_irf:
        np.testing.assert_array_equal(a.r_in_by_irf[k], b.r_in_by_irf[k])


@pytest.mark.parametrize(
    "kw",
    [
        dict(irf="pi", gamma=0.0125),
        dict(irf=["entropy", "pi"], gamma=0.0),
        dict(irf="entropy", gamma=0.3, combiner="exponential"),
        # start noise: the episodes use their seeds, which the fast path then draws
        dict(irf="pi", gamma=0.0125, task_params={"start_noise": 0.1}),
        # a non-default binning
        dict(irf="pi", gamma=0.0125, estimator_params={"bins": 7}),
        # no fast IRF (a bias correction): the public method per episode
        dict(irf="pi", gamma=0.0125, estimator_params={"correction": "miller-madow"}),
    ],
)
def test_fast_path_matches_python_path(kw):
    kw = {**kw, "batches": 40, "seed": 3}
    params = kw.pop("task_params", {})
    fast = experiments.run(task=CartPoleSwingUp(**params), **kw)
    before = SlowCartPole.calls
    slow = experiments.run(task=SlowCartPole(**params), **kw)
    assert SlowCartPole.calls - before == 40  # the Python path, every batch
    _same(fast, slow)


def test_checkpoints_match_python_path(tmp_path):
    """A checkpoint of the fast path holds the Python path's state (seed generator too)."""
    kw = dict(irf="pi", gamma=0.0125, batches=30, seed=5, save_every=10)

    def stop(done, total):
        if done == 25:
            raise KeyboardInterrupt

    states = []
    for task, folder in ((CartPoleSwingUp(), "fast"), (SlowCartPole(), "slow")):
        with pytest.raises(KeyboardInterrupt):
            experiments.run(task=task, **kw, out=tmp_path / folder, progress=stop)
        (ckpt,) = (tmp_path / folder).glob("*.ckpt.json")
        state = json.loads(ckpt.read_text())["state"]
        for k in ("wall_time", "cpu_time"):
            state.pop(k)
        states.append(state)
        with np.load(str(ckpt)[: -len(".json")] + ".npz") as z:
            states[-1]["arrays"] = {k: z[k] for k in z.files if k != "__token__"}
    fast, slow = states
    assert fast["seed_rng"] == slow["seed_rng"]
    assert fast.keys() == slow.keys()
    assert fast["arrays"].keys() == slow["arrays"].keys()
    for k in fast["arrays"]:
        np.testing.assert_array_equal(fast["arrays"][k], slow["arrays"][k], err_msg=k)
    # and both resume to the uninterrupted run's numbers
    full = experiments.run(**kw)
    for folder in ("fast", "slow"):
        task = CartPoleSwingUp() if folder == "fast" else SlowCartPole()
        _same(experiments.run(task=task, **kw, out=tmp_path / folder), full)


def test_checkpoints_by_elapsed_time(tmp_path, monkeypatch):
    """save_every=None: a checkpoint whenever SAVE_INTERVAL seconds have passed."""
    monkeypatch.setattr(RUN, "SAVE_INTERVAL", 0.0)  # every batch is due

    def stop(done, total):
        if done == 12:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        experiments.run(irf="pi", batches=30, seed=0, out=tmp_path, progress=stop)
    (rec,) = [p for p in tmp_path.glob("*.json") if not p.name.endswith(".ckpt.json")]
    # the callback stops the run after batch 12, before its checkpoint: 11 are saved
    assert experiments.load_result(rec).batches_done == 11
    monkeypatch.setattr(RUN, "SAVE_INTERVAL", math.inf)  # never due: only the final record
    other = tmp_path / "b"
    res = experiments.run(irf="pi", batches=30, seed=0, out=other)
    assert res.complete and not list(other.glob("*.ckpt.*"))


@pytest.mark.parametrize("measure", ["pi", "entropy"])
@pytest.mark.parametrize("d", [1, 2])
@pytest.mark.parametrize("bins", [30, 200])
def test_batch_irf_equals_public_methods(measure, d, bins):
    """Estimator._batch_irf gives the public method's value for each episode, bit for bit."""
    rng = np.random.default_rng(d * bins)
    T, P, D = 500, 5, 3
    S = np.cumsum(rng.normal(0, 0.3, (T, P, D)), axis=0)
    cols = np.array([2, 0][:d], dtype=np.int64)
    scale = np.array([0.4, 0.25][:d])
    shift = np.array([0.1, -0.2][:d])
    est = estimators.get("binned", bins=bins, range=(-1.0, 1.0), normalise=True)
    got = est._batch_irf(measure, S, cols, scale, shift)
    for p in range(P):
        x = S[:, p, cols] * scale + shift
        want = est.predictive_information(x, lag=1) if measure == "pi" else est.entropy(x)
        assert got[p] == want
    nats = estimators.get("binned", bins=bins, range=(-1.0, 1.0), base="e")
    x = S[:, 1, cols] * scale + shift
    want = nats.predictive_information(x) if measure == "pi" else nats.entropy(x)
    assert nats._batch_irf(measure, S, cols, scale, shift)[1] == want


def test_batch_irf_declines_what_it_does_not_cover():
    S = np.zeros((100, 2, 1))
    one = (np.array([0]), np.array([1.0]), np.array([0.0]))
    assert estimators.get("binned", bins=5)._batch_irf("pi", S, *one) is None  # adaptive
    for kw in ({"correction": "grassberger"}, {"circular": True}):
        est = estimators.get("binned", bins=5, range=(-1.0, 1.0), **kw)
        assert est._batch_irf("pi", S, *one) is None
    bad = S.copy()
    bad[3, 1, 0] = np.nan
    assert estimators.get("binned", range=(-1, 1))._batch_irf("entropy", bad, *one) is None
    assert estimators.get("ksg")._batch_irf("pi", S, *one) is None


def test_non_finite_sensors_still_reported():
    """A NaN in the sensors reaches the public method, which names the problem."""

    class Broken(CartPoleSwingUp):
        def _episode_arrays(self, thetas, seeds):
            ex, S = super()._episode_arrays(thetas, seeds)
            S = S.copy()
            S[5, 0, 0] = np.nan
            return ex, S

        evaluate_batch = CartPoleSwingUp.evaluate_batch
        evaluate = CartPoleSwingUp.evaluate

    with pytest.raises(ValueError, match="s contains 1 NaN"):
        experiments.run(task=Broken(), irf="pi", gamma=0.01, batches=2)


def test_fast_path_is_taken_for_the_shipped_components():
    task = tasks.get("cartpole-swingup")
    seen = []
    inner = task._episode_arrays
    task._episode_arrays = lambda th, sd: seen.append(1) or inner(th, sd)
    experiments.run(task=task, irf="pi", gamma=0.01, combiner="decaying",
                    combiner_params={"half_life": 5.0}, batches=6)  # fmt: skip
    assert len(seen) == 6
    assert RUN._FastPath.make(SlowCartPole(), *([None] * 3), 1) is None
