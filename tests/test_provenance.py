"""Every record states what produced it (issue 23, point 4), and a sweep says
what it will do when it starts and how to resume when interrupted (point 5)."""

from __future__ import annotations

import json
import os
import platform
import shlex
import socket
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import infomotiv
from infomotiv import experiments
from infomotiv.cli import main
from infomotiv.experiments import provenance, store
from infomotiv.experiments.sweep import plan_line, release_locks

from ._interrupt import run_interrupted

ROOT = Path(__file__).resolve().parents[1]
# three short runs (cart-pole, 12 batches, checkpoints every 4)
RUN = dict(task="cartpole-swingup", irf="pi", gamma=0.0125, batches=12, save_every=4)


def _configs(seeds):
    return [{**RUN, "seed": s} for s in seeds]


def _meta(path: Path) -> dict:
    return json.loads(path.read_text())


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    out = tmp_path_factory.mktemp("prov")
    experiments.sweep(out, configs=_configs([0, 1]), engine="serial", progress=False)
    return out


def test_every_record_states_what_produced_it(folder):
    metas = [m for m in store.run_files(folder)]
    assert len(metas) == 2
    for meta_path in metas:
        meta = _meta(meta_path)
        prov = meta["provenance"]
        assert "provenance" not in meta["config"]  # the run id hashes the config alone
        assert store.run_id(meta["config"]) == meta_path.stem
        assert prov["infomotiv"] == infomotiv.__version__
        assert prov["python"] == platform.python_version()
        for dist in ("numpy", "scipy", "numba", "mujoco"):
            assert prov["packages"][dist] == metadata.version(dist)
        assert prov["packages"]["numpy"] == np.__version__
        assert prov["platform"] == platform.platform()
        assert prov["cpu"] and prov["cpu_count"] == os.cpu_count()
        assert prov["entry"] == "infomotiv.experiments.sweep"
        assert prov["command"] == shlex.join(["python", *sys.argv])  # pytest's own
        assert prov["started"] <= prov["ended"]  # ISO 8601 UTC strings sort as times
        assert prov["ended"].endswith("Z") and len(prov["ended"]) == 20
        assert store.load_result(meta_path).provenance == prov


def test_the_git_commit_of_a_checkout():
    state = provenance.git_state()
    if not (ROOT / ".git").exists():
        pytest.skip("not imported from a git checkout")
    head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True,
                          text=True, check=True).stdout.strip()  # fmt: skip
    dirty = subprocess.run(["git", "-C", str(ROOT), "diff", "HEAD", "--quiet"]).returncode != 0
    assert state == {"commit": head, "dirty": dirty, "from": "checkout"}


def test_an_installed_package_reads_its_build_stamp(tmp_path):
    package = tmp_path / "site-packages" / "infomotiv"
    package.mkdir(parents=True)
    assert provenance.git_state(package) is None  # built outside git: no stamp
    other = tmp_path / "b" / "infomotiv"
    other.mkdir(parents=True)
    (other / "_build.json").write_text('{"commit": "abc123", "dirty": true}')
    assert provenance.git_state(other) == {"commit": "abc123", "dirty": True, "from": "build"}


def test_a_cli_run_states_its_command_line(tmp_path):
    res = subprocess.run(
        [str(Path(sys.executable).parent / "infomotiv"), "run", "cartpole-swingup",
         "--batches", "3", "--quiet", "--out", str(tmp_path)],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert res.returncode == 0, res.stderr
    (meta,) = store.run_files(tmp_path)
    prov = _meta(meta)["provenance"]
    assert prov["entry"] == "infomotiv.experiments.run"
    assert prov["command"] == f"infomotiv run cartpole-swingup --batches 3 --quiet --out {tmp_path}"


def test_records_without_provenance_still_load(folder, tmp_path):
    for name in os.listdir(folder):
        (tmp_path / name).write_bytes((folder / name).read_bytes())
    for meta_path in store.run_files(tmp_path):
        meta = _meta(meta_path)
        del meta["provenance"]  # as written before it was kept
        meta_path.write_text(json.dumps(meta))
    assert all(r.provenance == {} for r in experiments.load_sweep(tmp_path))
    out = CliRunner().invoke(main, ["results", str(tmp_path), "--json"])
    assert out.exit_code == 0, out.output
    doc = json.loads(out.stdout)
    assert [r["provenance"] for r in doc["runs"]] == [None, None]


def _mixing_warnings(stderr: str) -> list[str]:
    """The warning lines about mixed versions or configurations (not the small-cell one)."""
    return [w for w in stderr.splitlines() if "warning" in w and "fewer than 5 runs" not in w]


def test_results_warns_of_mixed_versions_and_configurations(folder, tmp_path):
    for name in os.listdir(folder):
        (tmp_path / name).write_bytes((folder / name).read_bytes())
    runner = CliRunner()
    clean = runner.invoke(main, ["results", str(tmp_path)])
    assert clean.exit_code == 0 and not _mixing_warnings(clean.stderr), clean.stderr
    doc = json.loads(runner.invoke(main, ["results", str(tmp_path), "--json"]).stdout)
    by_id = {m.stem: _meta(m)["provenance"] for m in store.run_files(tmp_path)}
    assert {r["run_id"]: r["provenance"] for r in doc["runs"]} == by_id
    first = next(store.run_files(tmp_path))
    meta = _meta(first)
    meta["provenance"]["infomotiv"] = "0.0.1"
    first.write_text(json.dumps(meta))
    out = runner.invoke(main, ["results", str(tmp_path)])
    (line,) = _mixing_warnings(out.stderr)
    assert f"0.0.1 (1 runs), {infomotiv.__version__} (1 runs)" in line
    # a single run of another batch count written into the sweep's folder: batches is
    # no axis of the sweep (its manifest), so the cells would pool it with the others
    experiments.run(**{**RUN, "batches": 8}, seed=0, out=tmp_path)
    lines = _mixing_warnings(runner.invoke(main, ["results", str(tmp_path)]).stderr)
    assert len(lines) == 2 and "differ beyond the grid axes, in batches:" in lines[1]


def test_the_plan_line():
    assert plan_line(["complete", 400, "new", 1200, "new"]) == (
        "5 runs: 1 complete (loaded), 2 resumed from checkpoints at batches 400, 1200, 2 to compute"
    )
    assert plan_line(["new"]) == "1 run: 0 complete (loaded), 1 to compute"


def test_a_sweep_says_what_it_does_and_resumes_with_provenance(folder, tmp_path, capsys, caplog):
    for name in os.listdir(folder):
        (tmp_path / name).write_bytes((folder / name).read_bytes())
    run_interrupted(8, **RUN, seed=2, out=tmp_path)
    (ckpt,) = tmp_path.glob("*.ckpt.json")
    at = _meta(ckpt)["state"]["done"]  # the last checkpoint before batch 8
    assert at in (4, 8)
    partial = tmp_path / ckpt.name.replace(".ckpt.json", ".json")
    meta = _meta(partial)
    assert meta["provenance"]["entry"] == "infomotiv.experiments.run"
    meta["provenance"]["infomotiv"] = "0.0.1"  # as if an older version wrote it
    partial.write_text(json.dumps(meta))
    capsys.readouterr()
    with caplog.at_level("WARNING", logger="infomotiv.experiments"):
        experiments.sweep(tmp_path, configs=_configs([0, 1, 2, 3]), engine="serial")
    err = capsys.readouterr().err
    assert f"4 runs: 2 complete (loaded), 1 resumed from checkpoint at batch {at}, 1 to " in err
    assert "2/4" in err.split("\r")[1]  # the bar starts at the loaded count
    notes = [r.getMessage() for r in caplog.records if "resuming" in r.getMessage()]
    now = provenance.describe(provenance.collect())
    assert notes == [f"note: resuming {partial.stem} at batch {at}, written by "
                     f"{now.replace(infomotiv.__version__, '0.0.1')}, with {now}"]  # fmt: skip
    prov = _meta(partial)["provenance"]
    assert prov["resumed_at_batch"] == at and prov["entry"] == "infomotiv.experiments.sweep"
    (earlier,) = prov["earlier"]
    assert earlier["infomotiv"] == "0.0.1" and earlier["entry"] == "infomotiv.experiments.run"
    assert earlier["ended"] <= prov["started"]


def _dead_pid() -> int:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def _lock(base: Path, pid: int) -> Path:
    path = base.with_name(base.name + ".lock")
    path.write_text(json.dumps({"pid": pid, "host": socket.gethostname(), "time": "t"}))
    return path


def test_ctrl_c_removes_the_sweeps_locks_and_says_how_to_resume(tmp_path, capsys):
    configs = _configs([0, 1, 2])

    def stop(done, total):
        if done == 6:  # after the checkpoint at batch 4
            raise KeyboardInterrupt

    configs[0]["progress"] = stop
    ids = [store.run_id(experiments.run_config(**c)) for c in configs]
    dead = _lock(tmp_path / ids[1], _dead_pid())  # a killed worker's
    foreign = _lock(tmp_path / ids[2], 1)  # a live process that is not this sweep's
    with pytest.raises(KeyboardInterrupt):
        experiments.sweep(tmp_path, configs=configs, engine="serial")
    err = capsys.readouterr().err
    assert "3 runs: 0 complete (loaded), 3 to compute" in err
    assert not (tmp_path / f"{ids[0]}.lock").exists()  # released by the run itself
    assert not dead.exists() and foreign.exists()
    (line,) = [x for x in err.splitlines() if x.startswith("interrupted:")]
    assert "0 of 3 runs complete" in line and "1 locks of this sweep removed" in line
    assert "to resume, run the same command again" in line
    assert store.load_checkpoint(tmp_path / ids[0], experiments.run_config(**configs[0]))


def test_release_locks_leaves_another_process_alone(tmp_path):
    if not Path("/proc/1/stat").exists():
        pytest.skip("needs /proc")
    mine = _lock(tmp_path / "a", os.getpid())
    foreign = _lock(tmp_path / "b", 1)  # alive, not a child of this process
    gone = _lock(tmp_path / "c", _dead_pid())
    assert release_locks([tmp_path / n for n in "abc"], wait=0.1) == 2
    assert not mine.exists() and foreign.exists() and not gone.exists()


@pytest.mark.slow
def test_a_wheel_built_from_a_checkout_carries_its_commit(tmp_path):
    """``pip install .`` of a checkout: the installed package has no .git, so the
    build stamps the commit (setup.py) for the records' provenance."""
    import zipfile

    if not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    res = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w",
                          str(tmp_path), str(ROOT)], capture_output=True, text=True,
                         timeout=600)  # fmt: skip
    assert res.returncode == 0, res.stderr[-2000:]
    (wheel,) = tmp_path.glob("infomotiv-*.whl")
    with zipfile.ZipFile(wheel) as z:
        stamp = json.loads(z.read("infomotiv/_build.json"))
    head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True,
                          text=True, check=True).stdout.strip()  # fmt: skip
    assert stamp["commit"] == head and isinstance(stamp["dirty"], bool)


def test_a_gamma_axis_is_no_mixed_configuration(tmp_path):
    # run() copies gamma into combiner_params: a grid over gamma must not warn
    from infomotiv.experiments import provenance

    configs = [{**RUN, "gamma": g, "seed": 0} for g in (0.0, 0.0125)]
    experiments.sweep(tmp_path, configs=configs, engine="serial", progress=False)
    recs = experiments.load_sweep(tmp_path)
    assert len({r.config["combiner_params"]["gamma"] for r in recs}) == 2
    configs = {store.run_id(r.config): r.config for r in recs}
    assert provenance.folder_warnings(tmp_path, configs, ["gamma"]) == []
    # another batch count is a real difference
    bad = {**configs, "x": {**next(iter(configs.values())), "batches": 99}}
    lines = provenance.folder_warnings(tmp_path, bad, ["gamma"])
    (line,) = [w for w in lines if "differ beyond the grid axes" in w]
    assert line.endswith("in batches: its cells pool unlike runs")
