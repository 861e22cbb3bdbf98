"""The dry run's cost estimate (issue 20): runs, episodes and CPU-hours of a sweep."""

from __future__ import annotations

import pytest
from click.testing import CliRunner

from infomotiv import experiments
from infomotiv.cli import main
from infomotiv.experiments import cost
from infomotiv.experiments.sweep import share_gamma0


def _configs(batches: int = 40):
    base = {"task": "cartpole-swingup", "batches": batches, "task_params": {"controller": "B"}}
    return [
        {**base, "irf": irf, "gamma": g, "seed": s}
        for irf in ("pi", "entropy")
        for g in (0.0, 0.05)
        for s in range(3)
    ]


def test_groups_and_counts():
    """gamma = 0 runs are shared across IRFs (as the sweep runs them): 3 shared
    runs + 3 PI + 3 entropy, each of 40 batches of PGPE's 4 episodes (2
    rollouts, symmetric sampling) for the cart-pole."""
    est = cost.sweep_cost(_configs(), batches=1)
    assert sorted(g.runs for g in est.groups) == [3, 3, 3]
    assert est.runs == 9 == len(share_gamma0(_configs()))
    assert {g.episodes_per_batch for g in est.groups} == {4}
    assert est.episodes == 9 * 40 * 4
    for g in est.groups:
        assert g.cpu_per_batch > 0
        assert g.cpu_hours == pytest.approx(g.runs * 40 * g.cpu_per_batch / 3600)
        assert g.cpu_per_episode == pytest.approx(g.cpu_per_batch / 4)
    assert est.cpu_hours == pytest.approx(sum(g.cpu_hours for g in est.groups))
    labels = sorted(g.label for g in est.groups)
    assert labels[0].startswith("cartpole-swingup(controller='B') irf=entropy")


def test_estimate_against_a_real_run():
    """The measured cost per batch is that of a real run: within a factor 2 of
    the CPU time per batch the run's own record reports (same machine, one
    thread)."""
    cfg = {"task": "cartpole-swingup", "irf": "pi", "gamma": 0.05, "seed": 0, "batches": 30}
    est = cost.sweep_cost([cfg], batches=4)
    res = experiments.run(**cfg, threads=1)
    per_batch = res.cpu_time / res.batches_done
    assert 0.5 < est.groups[0].cpu_per_batch / per_batch < 2.0


def test_rescue_label_names_the_physics():
    cfg = {"task": "hexapod-rescue", "irf": "pi", "gamma": 0.01, "seed": 0, "batches": 7,
           "task_params": {"horizon": 10}}  # fmt: skip
    (g,) = cost.sweep_cost([cfg], batches=1).groups
    assert "physics='source'" in g.label and g.episodes == 7 * 2
    cfg["task_params"] = {"horizon": 10, "physics": "fine"}
    (g,) = cost.sweep_cost([cfg], batches=1).groups
    assert "physics='fine'" in g.label


def test_cli_dry_run_prints_episodes_and_cpu_hours():
    runner = CliRunner()
    args = ["sweep", "cartpole-swingup", "--gamma", "0", "--gamma", "0.05", "--seeds", "2",
            "--batches", "50", "--dry-run"]  # fmt: skip
    res = runner.invoke(main, args)
    assert res.exit_code == 0, res.output
    assert "6 runs" in res.stdout
    # 6 runs x 50 batches x 4 episodes
    assert "total: 6 runs, 1,200 episodes" in res.stdout and "CPU-hours" in res.stdout
    res = runner.invoke(main, [*args, "--cost-batches", "0"])
    assert res.exit_code == 0 and "CPU-hours" not in res.stdout
    res = runner.invoke(main, [*args, "--cost-batches", "-1"])
    assert res.exit_code != 0 and "cost-batches" in res.output
