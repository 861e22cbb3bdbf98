"""Sweeps that lose a process: a Dask worker killed with SIGKILL mid-sweep, and a
whole sweep killed mid-way and resumed. Both must end with every record complete
exactly once and the numbers of an uninterrupted serial sweep."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from infomotiv import experiments
from infomotiv.experiments import engines, store

# 4 runs of ~0.7 s each (cart-pole, 200 batches, checkpoints every 50)
AXES = dict(task="cartpole-swingup", irf="pi", gamma=[0.0125, 0.025], seed=[0, 1], batches=200,
            save_every=50)  # fmt: skip


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    res = experiments.sweep(out, engine="serial", progress=False, **AXES)
    return {experiments.run_id(r.config): r for r in res}


def _assert_same_complete_records(out, serial):
    names = sorted(p.name for p in out.iterdir())
    expected = sorted([f"{i}.npz" for i in serial] + [f"{i}.json" for i in serial])
    # exactly one complete record per run; no lock, checkpoint or temp file left
    assert names == sorted([*expected, "sweep.json"])
    for run_id, ref in serial.items():
        got = experiments.load_result(out / run_id)
        assert got.complete and got.batches_done == 200
        for k in store.ARRAYS:
            np.testing.assert_array_equal(getattr(got, k), getattr(ref, k), err_msg=k)


def _kill_when_checkpointed(out, killed, *, after_complete=0, timeout=90.0):
    """SIGKILL the holder of the first run lock whose run has a checkpoint."""
    deadline = time.time() + timeout
    while time.time() < deadline:
        n_done = sum(
            1
            for p in out.glob("*.json")
            if not p.name.endswith(".ckpt.json") and p.name != "sweep.json"
            and json.loads(p.read_text() or "{}").get("complete")
        )  # fmt: skip
        for ck in out.glob("*.ckpt.json") if n_done >= after_complete else ():
            lock = out / (ck.name[: -len(".ckpt.json")] + ".lock")
            try:
                pid = json.loads(lock.read_text())["pid"]
            except (OSError, ValueError, KeyError):
                continue
            if pid != os.getpid():
                os.kill(pid, signal.SIGKILL)
                killed.update(pid=pid, lock=lock)
                return
        time.sleep(0.01)


def test_dask_sweep_survives_a_worker_killed_with_sigkill(tmp_path, serial, capsys):
    pytest.importorskip("dask.distributed")
    out = tmp_path / "dask"
    out.mkdir()
    killed: dict = {}
    killer = threading.Thread(target=_kill_when_checkpointed, args=(out, killed), daemon=True)
    killer.start()
    res = experiments.sweep(out, engine=engines.DaskEngine(n_workers=2), progress=False, **AXES)
    killer.join()
    assert killed, "no worker was killed mid-run"
    assert "started a LocalCluster of 2 worker processes" in capsys.readouterr().err
    assert len(res) == 4
    _assert_same_complete_records(out, serial)


def test_a_sweep_killed_midway_and_resumed_equals_an_uninterrupted_one(tmp_path, serial):
    out = tmp_path / "killed"
    out.mkdir()
    code = (
        "from infomotiv import experiments\n"
        f"experiments.sweep({str(out)!r}, engine='serial', progress=False, **{AXES!r})\n"
    )
    proc = subprocess.Popen([sys.executable, "-c", code])
    killed: dict = {}
    try:
        _kill_when_checkpointed(out, killed, after_complete=1)
    finally:
        if not killed:
            proc.kill()
        proc.wait()
    assert killed and killed["pid"] == proc.pid and proc.returncode == -signal.SIGKILL
    assert killed["lock"].exists()  # the dead sweep's lock: stale, recovered below
    res = experiments.sweep(out, engine="serial", progress=False, **AXES)
    assert sum(r.loaded for r in res) >= 1  # the runs it finished are loaded, not redone
    _assert_same_complete_records(out, serial)


def test_cli_sweep_on_a_scheduler_address(tmp_path):
    dd = pytest.importorskip("dask.distributed")
    from click.testing import CliRunner

    from infomotiv.cli import main

    with dd.LocalCluster(n_workers=1, threads_per_worker=2, processes=False) as cluster:
        args = ["sweep", "cartpole-swingup", "--irf", "pi", "--irf", "entropy", "--gamma", "0",
                "--gamma", "0.05", "--seeds", "1", "--batches", "5", "--out", str(tmp_path),
                "--scheduler", cluster.scheduler_address, "--quiet"]  # fmt: skip
        res = CliRunner().invoke(main, args)
    assert res.exit_code == 0, res.output
    assert "3 runs complete" in res.stdout and "LocalCluster" not in res.stderr
    ref = experiments.run(task="cartpole-swingup", irf="pi", gamma=0.05, batches=5, seed=0)
    np.testing.assert_array_equal(
        experiments.load_result(tmp_path / experiments.run_id(ref.config)).r_ex, ref.r_ex
    )
