"""CLI messages at the edges (issue 12): one line naming the problem (and the
file), non-zero exit, no traceback, nothing written; warnings once, one line."""

import json
import pickle

import numpy as np
import pytest
from click.testing import CliRunner

from infomotiv import estimators
from infomotiv.cli import main


@pytest.fixture
def runner():
    return CliRunner()


def _ar_pair(T=2000, seed=0):
    rng = np.random.default_rng(seed)
    x = np.zeros(T)
    y = np.zeros(T)
    for t in range(1, T):
        x[t] = 0.6 * x[t - 1] + rng.normal()
        y[t] = 0.9 * x[t - 1] + 0.2 * y[t - 1] + 0.3 * rng.normal()
    return np.column_stack([x, y])


def _fails(runner, args, *words, tmp=None):
    before = sorted(p.name for p in tmp.iterdir()) if tmp is not None else None
    res = runner.invoke(main, args)
    assert res.exit_code != 0, res.output
    err = res.stderr
    assert "Traceback" not in res.output and "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    for w in words:
        assert w in lines[0], lines[0]
    if tmp is not None:  # nothing written, not even a temporary file
        assert sorted(p.name for p in tmp.iterdir()) == before
    return lines[0]


@pytest.fixture
def ok(tmp_path):
    p = tmp_path / "ok.npy"
    np.save(p, np.random.default_rng(0).normal(size=(200, 2)))
    return p


def test_huge_bins_is_one_line(runner, ok, tmp_path):
    _fails(runner, ["estimate", str(ok), "--bins", "100000000000000000000"], "bins", "2**62",
           tmp=tmp_path)  # fmt: skip


def test_local_to_a_missing_directory_or_unknown_suffix_is_refused(runner, ok, tmp_path):
    missing = tmp_path / "missing" / "dir" / "x.npy"
    _fails(runner, ["estimate", str(ok), "--local", str(missing)], "does not exist", "missing",
           tmp=tmp_path)  # fmt: skip
    assert not (tmp_path / "missing").exists()
    _fails(runner, ["estimate", str(ok), "--local", str(tmp_path / "out.bin")], ".npy, .npz",
           "out.bin", tmp=tmp_path)  # fmt: skip


def test_local_txt_and_csv_are_text(runner, ok, tmp_path):
    s = np.load(ok)
    for name in ("out.txt", "out.csv"):
        res = runner.invoke(main, ["estimate", str(ok), "--local", str(tmp_path / name)])
        assert res.exit_code == 0, res.output
        text = (tmp_path / name).read_text()
        assert not text.startswith("\x93NUMPY")
        got = np.loadtxt(tmp_path / name)
        want = estimators.get("binned").local_predictive_information(s)
        assert np.array_equal(got, want)  # full precision round trip


def test_significance_with_entropy_is_refused(runner, ok, tmp_path):
    _fails(runner, ["estimate", str(ok), "--measure", "entropy", "--significance", "10"],
           "--significance", "entropy", tmp=tmp_path)  # fmt: skip


def test_method_is_case_insensitive(runner, ok):
    res = runner.invoke(main, ["estimate", str(ok), "--method", "KSG", "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["method"] == "ksg"
    s = np.load(ok)
    assert out["entropy"] == pytest.approx(estimators.get("ksg").entropy(s), abs=1e-12)
    line = _fails(runner, ["estimate", str(ok), "--method", "KSGG"], "Did you mean 'ksg'")
    assert "unknown estimator 'KSGG'" in line


def test_unknown_estimator_parameter_lists_the_valid_ones(runner, ok):
    _fails(runner, ["estimate", str(ok), "--param", "bin=3"], "'bin'", "valid are: bins, range")


def test_bad_files_name_the_file_and_fit_the_cli(runner, tmp_path):
    (tmp_path / "empty.csv").write_text("")
    (tmp_path / "ragged.csv").write_text("1,2,3\n4,5\n6,7,8\n")
    (tmp_path / "text.npy").write_text("1 2 3\n4 5 6\n")
    with open(tmp_path / "raw.npy", "wb") as f:
        pickle.dump({"a": 1}, f)
    np.save(tmp_path / "obj.npy", np.array([{"a": 1}], dtype=object), allow_pickle=True)
    line = _fails(runner, ["estimate", str(tmp_path / "empty.csv")], "empty.csv", "empty")
    assert "UserWarning" not in line
    line = _fails(runner, ["estimate", str(tmp_path / "ragged.csv")], "ragged.csv", "row 2",
                  "same number of columns")  # fmt: skip
    assert "usecols" not in line
    _fails(runner, ["estimate", str(tmp_path / "text.npy")], "text.npy", "text file", ".csv")
    for name in ("raw.npy", "obj.npy"):
        line = _fails(runner, ["estimate", str(tmp_path / name)], name, "numpy.save")
        assert "allow_pickle" not in line


def test_warnings_are_printed_once_as_one_line(runner, tmp_path):
    p = tmp_path / "ar.npy"
    np.save(p, _ar_pair())
    args = ["estimate", str(p), "--measure", "te", "--x-cols", "0", "--y-cols", "1"]
    res = runner.invoke(main, [*args, "--significance", "50"])
    assert res.exit_code == 0, res.output
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1, res.stderr
    assert lines[0].startswith("warning: binned transfer_entropy: 1999 samples for 27,000")
    assert "warnings.warn" not in res.stderr and ".py:" not in res.stderr
    # the text output says which estimator, with which bins and range
    assert "estimator: binned (30 bins per column, range: each column's min..max)" in res.stdout
    # few bins: no warning, and the dependence is found
    res = runner.invoke(main, [*args, "--bins", "4", "--range", "-4", "4", "--significance", "50"])
    assert res.exit_code == 0 and res.stderr == ""
    assert "binned (4 bins per column, range (-4.0, 4.0))" in res.stdout
    assert "p = 0.0196" in res.stdout  # 1 / 51: no surrogate reaches it
    # k-NN duplicates: one line too
    q = tmp_path / "dup.npy"
    np.save(q, np.repeat(np.arange(50.0), 10))
    res = runner.invoke(main, ["estimate", str(q), "--method", "ksg", "--measure", "pi"])
    assert res.exit_code == 0, res.output
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("warning: ksg: ") and "duplicates" in lines[0]


def test_describe_pairwise_and_ksg(runner, tmp_path):
    p = tmp_path / "s.npy"
    np.save(p, np.random.default_rng(1).normal(size=(300, 4)))
    res = runner.invoke(main, ["estimate", str(p), "--method", "pairwise", "--param", "pairs=3",
                               "--bins", "5", "--measure", "pi"])  # fmt: skip
    assert res.exit_code == 0, res.output
    assert "estimator: pairwise over 3 sensor pairs of binned (5 bins per column" in res.stdout
    res = runner.invoke(main, ["estimate", str(p), "--method", "ksg", "--measure", "pi",
                               "--param", "standardise=false"])  # fmt: skip
    assert "estimator: ksg (k=4, algorithm 1, raw metric)" in res.stdout


def test_render_refuses_huge_pictures(runner, tmp_path):
    out = tmp_path / "x.png"
    base = ["render", "hexapod-rescue", "--backend", "schematic", "--out", str(out)]
    _fails(runner, [*base, "--width", "100000", "--height", "100000"], "--width/--height",
           "100000 x 100000", tmp=tmp_path)  # fmt: skip
    gif = ["render", "hexapod-locomotion", "--out", str(tmp_path / "x.gif")]
    _fails(runner, [*gif, "--width", "4000", "--height", "4000"], "GIF", tmp=tmp_path)
