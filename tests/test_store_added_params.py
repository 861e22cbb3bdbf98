"""Parameters a component gains later keep the run ids of earlier configurations
(issue 20): ``added_params`` and :func:`infomotiv.experiments.store.canonical_config`."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from infomotiv import experiments, tasks
from infomotiv.experiments import store

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="module")
def old_record():
    """The config of a record written by main at a5df18c, before ``physics=``
    existed (tests/data/rescue_record_config.json: copied from a record of the
    h = 0 background sweep, with the id it was written under)."""
    return json.loads((DATA / "rescue_record_config.json").read_text())


def test_id_of_a_config_written_before_the_change_is_unchanged(old_record):
    cfg = old_record["config"]
    assert "physics" not in cfg["task_params"]  # written before the parameter existed
    assert store.run_id(cfg) == old_record["run_id"]
    # written out with the default explicitly: the same run
    explicit = {**cfg, "task_params": {**cfg["task_params"], "physics": "source"}}
    assert store.run_id(explicit) == old_record["run_id"]
    assert store.canonical_config(explicit) == cfg
    # the other physics is another run
    fine = {**cfg, "task_params": {**cfg["task_params"], "physics": "fine"}}
    assert store.run_id(fine) != old_record["run_id"]
    assert store.canonical_config(fine) == fine


def test_todays_code_builds_the_old_config(old_record):
    """The sweep that wrote the record finds it again: today's run_config of the
    same arguments is the stored config, with or without physics="source"."""
    kw = dict(task="hexapod-rescue", irf="pi", gamma=0.0, batches=1000, seed=0)
    for tp in ({"wall_height": 0.0}, {"wall_height": 0.0, "physics": "source"}):
        cfg = experiments.run_config(**kw, task_params=tp)
        assert cfg == old_record["config"]
        assert experiments.run_id(cfg) == old_record["run_id"]
    fine = experiments.run_config(**kw, task_params={"wall_height": 0.0, "physics": "fine"})
    assert fine["task_params"]["physics"] == "fine"
    assert experiments.run_id(fine) != old_record["run_id"]


def test_record_without_the_parameter_is_resumed(tmp_path):
    """A record whose config lacks the parameter (as every earlier one) is
    found by a run that names its default, and not by one that names another."""
    kw = dict(task="hexapod-rescue", irf=None, gamma=0.0, batches=2, seed=3, out=tmp_path)
    first = experiments.run(**kw, task_params={"horizon": 5})
    (meta,) = tmp_path.glob("*.json")
    assert "physics" not in json.loads(meta.read_text())["config"]["task_params"]
    again = experiments.run(**kw, task_params={"horizon": 5, "physics": "source"})
    assert again.loaded and np.array_equal(again.r_ex, first.r_ex)
    other = experiments.run(**kw, task_params={"horizon": 5, "physics": "fine"})
    assert not other.loaded
    assert len(list(tmp_path.glob("*.json"))) == 2


class _Toy(tasks.Task):
    """A task that gained ``extra`` (default 1.5) after its first records."""

    name = "toy-added"
    n_params = 2
    horizon = 3
    reward_scale = 1.0
    sensor_names = ("x",)
    sensor_ranges = np.array([[0.0, 1.0]])
    added_params = {"extra": 1.5}

    def __init__(self, size: int = 2, extra: float = 1.5) -> None:
        self.size, self.extra = size, extra

    def evaluate(self, theta, seed=0):  # pragma: no cover - not run here
        raise NotImplementedError


def test_canonical_config_is_general():
    tasks.register("toy-added", _Toy)
    try:
        old = {"task": "toy-added", "task_params": {"size": 2}, "gamma": 0.0, "seed": 0}
        new = {**old, "task_params": {"size": 2, "extra": 1.5}}
        assert store.run_id(new) == store.run_id(old)
        assert store.run_id({**old, "task_params": {"size": 2, "extra": 2.0}}) != store.run_id(old)
        # an unregistered task (a plugin not installed) keeps every parameter
        gone = {**new, "task": "not-installed"}
        assert store.canonical_config(gone) == gone
        # the input is not modified
        assert new["task_params"] == {"size": 2, "extra": 1.5}
    finally:
        tasks.registry.unregister("toy-added")
