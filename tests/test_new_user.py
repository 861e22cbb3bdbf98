"""The smaller things a new user hit (issue 23, point 7): each refused or said in
one clear line."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import infomotiv.data
from infomotiv.cli import main
from infomotiv.estimators.binned import BinnedEstimator
from infomotiv.testing import check_estimator

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def runner():
    return CliRunner()


def _one_error(result) -> str:
    assert result.exit_code != 0
    lines = [x for x in result.output.splitlines() if x.startswith("Error")]
    assert len(lines) == 1, result.output
    return lines[0]


def test_the_bundled_trace():
    theta = infomotiv.data.example_pole_angle()
    assert theta.shape == (2000,) and theta.dtype == np.float64
    assert np.all(np.abs(theta) <= np.pi)
    theta[0] = 99.0  # a fresh array each call
    assert infomotiv.data.example_pole_angle()[0] != 99.0
    assert np.array_equal(
        np.load(infomotiv.data.example_path()), infomotiv.data.example_pole_angle()
    )
    with pytest.raises(ValueError, match="no bundled data file 'x.npy'"):
        infomotiv.data.example_path("x.npy")


def test_key_on_a_npy_is_refused(runner, tmp_path):
    np.save(tmp_path / "t.npy", np.zeros((50, 2)))
    line = _one_error(runner.invoke(main, ["estimate", str(tmp_path / "t.npy"), "--key", "s"]))
    assert "--key 's'" in line and "t.npy" in line and ".npz" in line


@pytest.mark.parametrize(
    "text, where",
    [
        ("a,b\n1,x\n", "line 2 (data row 1): 'x' in column 2 is no number"),  # after a header
        ("1,2\n3,x\n", "line 2 (data row 2): 'x' in column 2 is no number"),
        ("a,b\n1,2\n3\n", "line 3 (data row 2) has 1 column(s) where the rows before have 2"),
        ("1,2\n\n3,4\n5\n", "line 4 (data row 3) has 1 column(s)"),  # blank lines count
    ],
)
def test_a_text_files_error_names_its_line(runner, tmp_path, text, where):
    (tmp_path / "t.csv").write_text(text)
    line = _one_error(runner.invoke(main, ["estimate", str(tmp_path / "t.csv")]))
    assert where in line and "t.csv" in line


def test_mi_without_columns_says_which_it_used(runner, tmp_path):
    x = np.random.default_rng(0).normal(size=(400, 2))
    np.save(tmp_path / "t.npy", x)
    res = runner.invoke(main, ["estimate", str(tmp_path / "t.npy"), "--measure", "mi", "--json"])
    assert res.exit_code == 0, res.output
    assert "X is column 0, Y column 1" in res.stderr
    res = runner.invoke(main, ["estimate", str(tmp_path / "t.npy"), "--measure", "te"])
    assert "the source is column 0, the target column 1" in res.stderr
    res = runner.invoke(main, ["estimate", str(tmp_path / "t.npy"), "--measure", "mi",
                               "--x-cols", "0", "--y-cols", "1"])  # fmt: skip
    assert "column 0" not in res.stderr


@pytest.mark.parametrize("command", [["run", "cartpole-swingup"],
                                     ["sweep", "cartpole-swingup", "--dry-run"]])  # fmt: skip
def test_a_negative_gamma_is_refused(runner, command):
    line = _one_error(runner.invoke(main, [*command, "--gamma", "-1"]))
    assert "--gamma" in line and "-1" in line


def test_check_estimator_names_a_parameter_stored_under_another_name():
    class Renamed(BinnedEstimator):
        def __init__(self, nbins=10, range=None, base=2.0, normalise=False, correction="none",
                     circular=False):  # fmt: skip
            super().__init__(bins=nbins, range=range, base=base, normalise=normalise,
                             correction=correction, circular=circular)  # fmt: skip

    with pytest.raises(AssertionError, match="parameter\\(s\\) 'nbins' must be stored"):
        check_estimator(lambda: Renamed())


def test_bench_optimisers_skips_a_missing_peer(monkeypatch, capsys):
    spec = importlib.util.spec_from_file_location(
        "bench_optimisers", ROOT / "benchmarks" / "bench_optimisers.py"
    )
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "torch" else real(name, *a))  # fmt: skip
    names = bench.learners_for(2, 0.1)
    assert "evotorch PGPE (clipup, centered)" not in names
    assert "pycma direct" in names and "infomotiv pgpe (paper)" in names
    assert "torch not installed: skipping evotorch PGPE" in capsys.readouterr().err
