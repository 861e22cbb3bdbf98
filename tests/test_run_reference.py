"""experiments.run reproduces records written before the run loop's fast path (issue 24).

tests/data/run_reference.npz/.json were written by tests/data/make_run_reference.py
with the run loop of a5df18c (the Python loop: ask, evaluate_batch, estimator
API, combiner __call__, tell). Every shipped combiner, PI and entropy, gamma 0
and > 0, the shared gamma = 0 run, controllers B and D, three rollouts and a
hexapod-rescue run: each array must be bit-identical (np.array_equal) and
the run id unchanged.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pytest

from infomotiv import experiments

DATA = Path(__file__).parent / "data"
META = json.loads((DATA / "run_reference.json").read_text())
KEYS = ("r_ex", "r_in", "reward", "beta", "best_theta", "mu", "sigma")


def _kwargs(label: str) -> dict:
    kw = dict(META[label]["kwargs"])
    if isinstance(kw.get("irf"), list):
        kw["irf"] = list(kw["irf"])
    return kw


def _check(label: str, res: experiments.RunResult) -> None:
    with np.load(DATA / "run_reference.npz") as z:
        for k in KEYS:
            ref = z[f"{label}/{k}"]
            assert np.array_equal(np.asarray(getattr(res, k)), ref), (label, k)
        extra = sorted(k.split("/", 1)[1][5:] for k in z.files
                       if k.startswith(f"{label}/r_in_"))  # fmt: skip
        assert sorted(res.r_in_by_irf) == extra
        for irf in extra:
            assert np.array_equal(res.r_in_by_irf[irf], z[f"{label}/r_in_{irf}"]), (label, irf)
    assert experiments.run_id(res.config) == META[label]["run_id"]
    assert repr(float(res.best_r_ex)) == META[label]["best_r_ex"]
    assert res.unstable_episodes == META[label]["unstable_episodes"]


CARTPOLE = [k for k in META if not k.startswith("rescue")]


@pytest.mark.parametrize("label", CARTPOLE)
def test_cartpole_runs_match_reference(label):
    _check(label, experiments.run(**_kwargs(label)))


def test_run_with_out_and_checkpoints_matches_reference(tmp_path):
    """Written records, through checkpoints and a resume, hold the same numbers."""
    label = "pi-linear"
    kw = _kwargs(label)
    res = experiments.run(**kw, out=tmp_path, save_every=7)
    _check(label, res)
    _check(label, experiments.load_result(tmp_path / META[label]["run_id"]))
    # interrupted after the checkpoint at batch 50, then resumed from it: the same record

    class Stop(Exception):
        pass

    def stop_at_60(done, total):
        if done == 60:
            raise Stop

    with pytest.raises(Stop):
        experiments.run(**kw, out=tmp_path / "b", save_every=25, progress=stop_at_60)
    _check(label, experiments.run(**kw, out=tmp_path / "b", save_every=25))


@pytest.mark.slow
def test_rescue_run_matches_reference():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = experiments.run(**_kwargs("rescue-pi"))
    _check("rescue-pi", res)
