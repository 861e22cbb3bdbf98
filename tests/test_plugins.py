"""Third-party plugins for real: the example package under examples/, installed
by the README's test command, used by name from Python and the CLI; a broken
entry point reported with its name and distribution; ``infomotiv plugins``."""

import json
import math
import os
import sys
from importlib import metadata

import numpy as np
import pytest
from click.testing import CliRunner

from infomotiv import combiners, estimators, learners, tasks
from infomotiv.cli import main
from infomotiv.experiments import engines, load_result
from infomotiv.registry import PluginLoadError

EXAMPLE = "infomotiv-example-plugin"
REGISTRIES = (estimators.registry, learners.registry, tasks.registry,
              combiners.registry, engines.registry)  # fmt: skip


def _require_example():
    try:
        metadata.distribution(EXAMPLE)
    except metadata.PackageNotFoundError:
        msg = f"{EXAMPLE} is not installed: pip install -e examples/{EXAMPLE}"
        if os.environ.get("CI"):  # the README's test command installs it: never skip in CI
            pytest.fail(msg)
        pytest.skip(msg)


@pytest.fixture
def example():
    _require_example()


def _invoke(*args):
    res = CliRunner().invoke(main, list(args), catch_exceptions=False)
    return res.exit_code, res.output


def test_the_example_registers_one_plugin_of_each_kind(example):
    assert "example-gaussian" in estimators.available()
    assert "one-plus-one-es" in learners.available()
    assert "pendulum-swingup" in tasks.available()
    for reg, name in ((estimators.registry, "example-gaussian"),
                      (learners.registry, "one-plus-one-es"),
                      (tasks.registry, "pendulum-swingup")):  # fmt: skip
        spec = reg.spec(name)
        assert spec.distribution == EXAMPLE and spec.version == metadata.version(EXAMPLE)


def test_estimate_with_the_plugin_estimator(example, tmp_path):
    # an AR(1) series: its Gaussian PI is -1/2 log2(1 - a^2) bits
    a, n = 0.9, 20_000
    rng = np.random.default_rng(0)
    s = np.zeros(n)
    for t in range(1, n):
        s[t] = a * s[t - 1] + rng.standard_normal()
    path = tmp_path / "traces.npy"
    np.save(path, s)
    code, out = _invoke("estimate", str(path), "--method", "example-gaussian", "--json")
    assert code == 0, out
    got = json.loads(out)
    assert got["method"] == "example-gaussian" and got["unit"] == "bits"
    # exactly the Gaussian MI of the sample correlation, and near the population value
    r = np.corrcoef(s[:-1], s[1:])[0, 1]
    assert got["predictive_information"] == pytest.approx(-0.5 * math.log2(1 - r * r), rel=1e-9)
    assert got["predictive_information"] == pytest.approx(-0.5 * math.log2(1 - a * a), abs=0.1)


def test_run_the_plugin_task_with_the_plugin_learner(example, tmp_path):
    code, out = _invoke("run", "pendulum-swingup", "--learner", "one-plus-one-es",
                        "--batches", "40", "--quiet", "--out", str(tmp_path))  # fmt: skip
    assert code == 0, out
    (npz,) = tmp_path.glob("*.npz")
    res = load_result(npz)
    assert res.config["task"] == "pendulum-swingup"
    assert res.config["learner"] == "one-plus-one-es"
    assert len(res.r_ex) == 40 and res.complete
    # an elitist ES never loses its best: the record's best is at least the first batch
    assert res.best_r_ex >= res.r_ex[0] and np.isfinite(res.r_in).all()


@pytest.fixture
def broken_plugin(tmp_path, monkeypatch):
    """An installed distribution (dist-info on sys.path) with one good and one
    broken entry point, as in tests/test_registry.py."""
    (tmp_path / "brokenish_plugin.py").write_text(
        "from infomotiv.combiners import LinearCombiner\nclass Half(LinearCombiner):\n    pass\n"
    )
    dist = tmp_path / "brokenish_plugin-0.3.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: brokenish-plugin\nVersion: 0.3\n")
    (dist / "entry_points.txt").write_text(
        "[infomotiv.estimators]\nshattered = brokenish_plugin_missing.module:Estimator\n"
        "[infomotiv.combiners]\nhalf = brokenish_plugin:Half\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    for reg in REGISTRIES:
        reg.refresh()
    yield
    sys.modules.pop("brokenish_plugin", None)
    monkeypatch.undo()
    for reg in REGISTRIES:
        reg.refresh()


def test_a_broken_entry_point_names_itself_and_spares_the_rest(broken_plugin, tmp_path):
    with pytest.raises(PluginLoadError, match=r"'shattered'.*brokenish-plugin.*ModuleNotFound"):
        estimators.get("shattered")
    # everything else keeps working: the built-ins, the good entry point beside it
    assert estimators.get("binned", bins=2).entropy(np.r_[0.0, 1.0]) == pytest.approx(1.0)
    assert combiners.get("half", gamma=0.5, scale=2.0)(1.0, 1.0, batch=0) == 2.0
    path = tmp_path / "x.npy"
    np.save(path, np.random.default_rng(0).normal(size=300))
    code, out = _invoke("estimate", str(path), "--method", "binned")
    assert code == 0, out
    # and the CLI reports the broken one in one line, with its name and distribution
    res = CliRunner().invoke(main, ["estimate", str(path), "--method", "shattered"])
    assert res.exit_code == 1
    assert "'shattered'" in res.output and "brokenish-plugin" in res.output
    assert "Traceback" not in res.output and len(res.output.strip().splitlines()) == 1


def test_plugins_json_lists_every_name_of_every_kind(broken_plugin):
    code, out = _invoke("plugins", "--json")
    assert code == 0, out
    rows = json.loads(out)
    assert all(list(r) == ["kind", "name", "distribution", "version", "status"] for r in rows)
    by_kind = {}
    for r in rows:
        by_kind.setdefault(r["kind"], set()).add(r["name"])
    for reg in REGISTRIES:
        assert by_kind[reg.kind] == set(reg.available())
    got = {(r["kind"], r["name"]): r for r in rows}
    broken = got[("estimator", "shattered")]
    assert broken["distribution"] == "brokenish-plugin" and broken["version"] == "0.3"
    assert broken["status"].startswith("failed: ModuleNotFoundError")
    assert "brokenish_plugin_missing" in broken["status"]
    assert got[("combiner", "half")]["status"] == "ok"
    builtin = got[("task", "cartpole-swingup")]
    assert builtin == {"kind": "task", "name": "cartpole-swingup", "distribution": "infomotiv",
                       "version": metadata.version("infomotiv"), "status": "ok"}  # fmt: skip
    assert all(r["status"] == "ok" for r in rows if r["name"] != "shattered")


def test_plugins_table(broken_plugin):
    code, out = _invoke("plugins")
    assert code == 0, out
    lines = out.splitlines()
    assert lines[0].split() == ["kind", "name", "distribution", "version", "status"]
    (line,) = [x for x in lines if " shattered " in x]
    assert line.split()[:5] == ["estimator", "shattered", "brokenish-plugin", "0.3", "failed:"]
    assert any(x.split()[:2] == ["engine", "serial"] and x.endswith("ok") for x in lines)


def test_plugins_lists_the_example(example):
    code, out = _invoke("plugins", "--json")
    rows = {(r["kind"], r["name"]): r for r in json.loads(out)}
    for key in (("estimator", "example-gaussian"), ("learner", "one-plus-one-es"),
                ("task", "pendulum-swingup")):  # fmt: skip
        assert rows[key]["distribution"] == EXAMPLE and rows[key]["status"] == "ok"


def test_describe_reports_runtime_registrations_with_their_owner():
    from infomotiv.combiners import LinearCombiner

    combiners.register("linear-again", LinearCombiner)
    try:
        (info,) = [i for i in combiners.registry.describe() if i.name == "linear-again"]
        assert (info.distribution, info.status) == ("infomotiv", "ok")
        combiners.register("lambda-made", lambda: LinearCombiner(), override=True)
        (info,) = [i for i in combiners.registry.describe() if i.name == "lambda-made"]
        assert info.status == "ok"  # a lambda defined here: owned by the tests, no dist
    finally:
        combiners.registry.unregister("linear-again")
        combiners.registry.unregister("lambda-made")
