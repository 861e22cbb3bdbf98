"""Sweep files (TOML), the paper's shipped experiments, --scale and the sweep CLI."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from click.testing import CliRunner

from infomotiv import experiments
from infomotiv.cli import main
from infomotiv.experiments import store, sweepfile
from infomotiv.experiments.sweep import share_gamma0

ISSUE_FORM = """
[run]
task = "cartpole-swingup"
learner = "pgpe"
estimator = "binned"
combiner = "linear"
batches = 10000
[task_params]
controller = "B"
[grid]
irf = ["pi", "entropy"]
gamma = [0.0, 0.0125, 0.025, 0.0375, 0.05]
seed = "0..99"
"""

PAPER_GAMMAS = [0.0, 0.0125, 0.025, 0.0375, 0.05]


def _write(tmp_path, text, name="s.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_the_issue_form_parses_to_the_full_grid(tmp_path):
    spec = sweepfile.load(_write(tmp_path, ISSUE_FORM))
    assert spec.fixed == {"task": "cartpole-swingup", "learner": "pgpe", "estimator": "binned",
                          "combiner": "linear", "batches": 10000,
                          "task_params": {"controller": "B"}}  # fmt: skip
    assert spec.axes == {"irf": ["pi", "entropy"], "gamma": PAPER_GAMMAS,
                         "seed": list(range(100))}  # fmt: skip
    cfgs = spec.configs()
    assert len(cfgs) == 2 * 5 * 100
    assert cfgs[1] == {**spec.fixed, "irf": "pi", "gamma": 0.0, "seed": 1}  # last axis fastest
    # gamma = 0 is one run per seed for both IRFs
    assert len(share_gamma0(cfgs)) == 100 * (1 + 2 * 4)


def test_dotted_axes_lists_of_seeds_and_params_tables(tmp_path):
    spec = sweepfile.load(_write(tmp_path, """
description = "angle input sensitivity"
[run]
task = "cartpole-swingup"
irf = "none"
batches = 5
[learner_params]
alpha = 0.2
[grid]
"task_params.angle_input" = ["wrapped", "unwrapped"]
"combiner_params.scale" = [1.0, 2.0]
seed = [3, 7]
"""))  # fmt: skip
    assert spec.description == "angle input sensitivity"
    cfgs = spec.configs()
    assert len(cfgs) == 8 and cfgs[0]["irf"] is None
    assert cfgs[0]["task_params"] == {"angle_input": "wrapped"}
    assert cfgs[0]["combiner_params"] == {"scale": 1.0}
    assert cfgs[0]["learner_params"] == {"alpha": 0.2}
    assert {c["seed"] for c in cfgs} == {3, 7}
    assert cfgs[0]["learner_params"] is not cfgs[1]["learner_params"]  # no shared dicts


@pytest.mark.parametrize(
    ("text", "words"),
    [("[run]\ntask = 'x'\n[runs]\n", ["[runs]", "unknown table"]),
     ("[run]\ntask = 'x'\nbatch = 3\n", ["[run] batch", "not a run argument"]),
     ("[run]\ntask = 'x'\n[grid]\nseed = '5..2'\n", ["[grid] seed", "A..B"]),
     ("[run]\ntask = 'x'\n[grid]\nseed = 'a..b'\n", ["[grid] seed"]),
     ("[run]\ntask = 'x'\n[grid]\ngamma = 0.1\n", ["[grid] gamma", "list"]),
     ("[run]\ntask = 'x'\n[grid]\ngamma = []\n", ["[grid] gamma", "non-empty"]),
     ("[run]\ntask = 'x'\n[grid]\ngamma = ['a']\n", ["[grid] gamma", "number"]),
     ("[run]\ntask = 'x'\n[grid]\nirf = ['mi']\n", ["[grid] irf", "entropy"]),
     ("[run]\ntask = 'x'\nseed = -1\n", ["[run] seed", ">= 0"]),
     ("[run]\ntask = 'x'\nbatches = 0\n", ["[run] batches", ">= 1"]),
     ("[run]\ntask = 'x'\ngamma = 0.1\n[grid]\ngamma = [0.0]\n", ["[grid] gamma", "[run]"]),
     ("[run]\ntask = 'x'\n[task_params]\nc = 1\n[grid]\n'task_params.c' = [1]\n",
      ["task_params.c", "[task_params]"]),
     ("[run]\ntask = 'x'\n[grid]\n'foo.c' = [1]\n", ["[grid] foo.c", "dotted"]),
     ("[run]\nlearner = 'pgpe'\n", ["[run] task", "missing"]),
     ("[run\n", ["not valid TOML"]),
     ("task = 'x'\n", ["top-level key 'task'"])],
)  # fmt: skip
def test_bad_sweep_files_name_the_file_and_the_key(tmp_path, text, words):
    p = _write(tmp_path, text, "bad.toml")
    with pytest.raises(sweepfile.SweepFileError) as info:
        sweepfile.load(p)
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith(str(p))
    for w in words:
        assert w in msg
    with pytest.raises(sweepfile.SweepFileError, match="no such sweep file"):
        sweepfile.load(tmp_path / "missing.toml")


def test_the_paper_experiments_have_the_papers_grids():
    names = sweepfile.paper_names()
    assert names == [f"paper:cartpole-{c}" for c in "ABCD"] + [
        "paper:hexapod-locomotion", "paper:hexapod-rescue-h0", "paper:hexapod-rescue-h0.1",
        "paper:hexapod-rescue-h0.2"]  # fmt: skip
    for c in "ABCD":
        spec = sweepfile.load(f"paper:cartpole-{c}")
        assert spec.fixed["task"] == "cartpole-swingup" and spec.fixed["batches"] == 10000
        assert spec.fixed["task_params"] == {"controller": c}
        assert spec.axes == {"irf": ["pi", "entropy"], "gamma": PAPER_GAMMAS,
                             "seed": list(range(100))}  # fmt: skip
    loco = sweepfile.load("paper:hexapod-locomotion")
    assert loco.fixed["task"] == "hexapod-locomotion" and loco.fixed["batches"] == 250
    assert loco.axes["gamma"] == PAPER_GAMMAS and loco.axes["seed"] == list(range(100))
    for h, b in ((0.0, 5000), (0.1, 7000), (0.2, 35000)):
        spec = sweepfile.load(f"paper:hexapod-rescue-h{h:g}")
        assert spec.fixed["task"] == "hexapod-rescue" and spec.fixed["batches"] == b
        assert spec.fixed["task_params"] == {"wall_height": h}
        assert spec.axes == {"irf": ["pi", "entropy"], "gamma": [0.0, 0.0005, 0.01, 0.05, 0.25],
                             "seed": list(range(30))}  # fmt: skip
    with pytest.raises(sweepfile.SweepFileError, match="paper:cartpole-B"):
        sweepfile.load("paper:cartpole-E")


def test_the_decaying_factor_sweep_of_the_benchmarks_parses():
    path = Path(__file__).parents[1] / "benchmarks" / "sweeps" / "cartpole-B-decaying.toml"
    spec = sweepfile.load(str(path))
    assert spec.fixed["combiner"] == "decaying" and spec.fixed["batches"] == 10000
    assert spec.fixed["combiner_params"] == {"zero_at": 5000}
    assert spec.axes == {"irf": ["pi", "entropy"], "gamma": [0.0, 0.025, 0.05],
                         "seed": list(range(20))}  # fmt: skip


def test_scale_shrinks_seeds_and_batches():
    spec = sweepfile.load("paper:hexapod-rescue-h0.2")
    for f in (0.01, 0.1, 0.5, 1.0):
        s = spec.scaled(f)
        assert s.axes["seed"] == list(range(max(1, math.ceil(f * 30))))
        assert s.fixed["batches"] == max(1, math.ceil(f * 35000))
        assert s.axes["gamma"] == spec.axes["gamma"] and s.axes["irf"] == spec.axes["irf"]
    assert spec.scaled(1e-6).axes["seed"] == [0] and spec.scaled(1e-6).fixed["batches"] == 1
    assert spec.fixed["batches"] == 35000  # the original is unchanged
    for bad in (0, -1, 1.5):
        with pytest.raises(ValueError, match="scale"):
            spec.scaled(bad)


def test_a_wall_height_without_paper_batches_needs_batches(tmp_path):
    with pytest.raises(ValueError, match="no paper batch count: give batches"):
        experiments.sweep(tmp_path, task="hexapod-rescue", task_params={"wall_height": 0.15},
                          irf="pi", gamma=0.0, seed=0, progress=False)  # fmt: skip
    with pytest.raises(ValueError, match="wall_height=0.15.*give batches"):
        experiments.run(task="hexapod-rescue", task_params={"wall_height": 0.15})


def test_gamma0_is_one_run_per_seed_for_all_irfs(tmp_path):
    res = experiments.sweep(tmp_path, engine="serial", progress=False, irf=["pi", "entropy"],
                            gamma=[0.0, 0.0125], seed=range(3), batches=5)  # fmt: skip
    assert len(res) == 9 and len(list(tmp_path.glob("*.npz"))) == 9
    shared = [r for r in res if r.config["gamma"] == 0.0]
    assert len(shared) == 3 and all(r.config["irf"] == ["entropy", "pi"] for r in shared)
    for r in shared:
        assert sorted(r.r_in_by_irf) == ["entropy", "pi"]
        assert (r.r_in == r.r_in_by_irf["entropy"]).all()  # the first in sorted order
    back = experiments.load_result(tmp_path / experiments.run_id(shared[0].config))
    assert (back.r_in_of("pi") == shared[0].r_in_by_irf["pi"]).all()
    with pytest.raises(ValueError, match="gamma must be 0"):
        experiments.run(irf=["pi", "entropy"], gamma=0.01, batches=2)


def test_cli_sweep_file_flags_override_the_file(tmp_path):
    runner = CliRunner()
    f = _write(tmp_path, ISSUE_FORM)
    res = runner.invoke(main, ["sweep", str(f), "--dry-run"])
    assert res.exit_code == 0, res.output
    assert "900 runs" in res.stdout and "10000 batches" in res.stdout
    res = runner.invoke(main, ["sweep", str(f), "--dry-run", "--scale", "0.03"])
    assert "27 runs" in res.stdout and "300 batches" in res.stdout
    out = tmp_path / "out"
    args = ["sweep", str(f), "--seeds", "2", "--batches", "6", "--gamma", "0", "--gamma", "0.05",
            "--out", str(out), "--engine", "serial", "--quiet"]  # fmt: skip
    res = runner.invoke(main, args)
    assert res.exit_code == 0, res.output
    assert "6 runs complete (0 loaded" in res.stdout
    runs = experiments.load_sweep(out)
    assert {r.config["batches"] for r in runs} == {6}
    assert {r.config["gamma"] for r in runs} == {0.0, 0.05}
    assert {r.config["estimator"] for r in runs} == {"binned"}
    doc = json.loads((out / "sweep.json").read_text())
    assert doc["source"] == str(f) and doc["axes"] == ["irf", "gamma", "seed"]
    assert doc["fixed"]["task_params.controller"] == "B"
    res = runner.invoke(main, args)
    assert "6 runs complete (6 loaded" in res.stdout
    # a --task-param overrides the file's, and its grid axis
    g = _write(tmp_path, ISSUE_FORM.replace('controller = "B"', "").replace(
        "[grid]", '[grid]\n"task_params.controller" = ["A", "B"]'), "g.toml")  # fmt: skip
    res = runner.invoke(main, ["sweep", str(g), "--dry-run"])
    assert "1800 runs" in res.stdout, res.output
    res = runner.invoke(main, ["sweep", str(g), "--dry-run", "--task-param", "controller=A"])
    assert "900 runs" in res.stdout, res.output


def test_cli_list_paper_names_and_errors(tmp_path):
    runner = CliRunner()
    res = runner.invoke(main, ["sweep", "--list"])
    assert res.exit_code == 0
    for name in sweepfile.paper_names():
        assert name in res.stdout
    assert "900 runs x 10000 batches" in res.stdout  # cartpole: 100 x (1 + 2 x 4)
    res = runner.invoke(main, ["sweep", "paper:hexapod-rescue-h0", "--dry-run"])
    assert "270 runs" in res.stdout and "5000 batches" in res.stdout
    res = runner.invoke(main, ["sweep", "paper:cartpole-B", "--scale", "0.01", "--dry-run"])
    assert "9 runs" in res.stdout and "100 batches" in res.stdout
    res = runner.invoke(main, ["sweep", "paper:nope", "--dry-run"])
    assert res.exit_code != 0 and "paper:cartpole-B" in res.stderr
    res = runner.invoke(main, ["sweep", "paper:cartpole-B", "--scale", "2", "--dry-run"])
    assert res.exit_code != 0 and "scale" in res.stderr
    res = runner.invoke(main, ["sweep"])
    assert res.exit_code != 0 and "paper:NAME" in res.stderr
    res = runner.invoke(main, ["sweep", "cartpole-swingup", "--engine", "joblib",
                               "--scheduler", "tcp://x:1", "--out", str(tmp_path)])  # fmt: skip
    assert res.exit_code != 0 and "dask" in res.stderr
    res = runner.invoke(main, ["sweep", "--help"])
    text = " ".join(res.stdout.split())
    assert "[default: 0.0, 0.0125, 0.025, 0.0375, 0.05; x>=0.0]" in text and "--scheduler" in text
    assert not list(tmp_path.glob("*.npz")) and store.read_manifest(tmp_path) is None
