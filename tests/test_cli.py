"""The CLI through click's runner, including every bad-input case."""

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

from infomotiv import estimators
from infomotiv.cli import main, parse_param


@pytest.fixture
def runner():
    return CliRunner()


@pytest.fixture
def trace(tmp_path):
    s = np.cumsum(np.random.default_rng(0).normal(size=1000)) / 10
    p = tmp_path / "trace.npy"
    np.save(p, s)
    return p, s


def run_json(runner, args):
    res = runner.invoke(main, [*args, "--json"])
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout)


def test_estimate_default_prints_entropy_and_pi_in_bits(runner, trace):
    path, s = trace
    res = runner.invoke(main, ["estimate", str(path), "--method", "binned"])
    assert res.exit_code == 0, res.output
    est = estimators.get("binned")
    assert f"entropy: {est.entropy(s):.6g} bits" in res.stdout
    assert f"predictive_information: {est.predictive_information(s):.6g} bits" in res.stdout


def test_estimate_json_matches_api(runner, trace):
    path, s = trace
    out = run_json(
        runner, ["estimate", str(path), "--bins", "12", "--range", "-5", "5", "--lag", "2"]
    )
    est = estimators.get("binned", bins=12, range=(-5, 5))
    assert out["method"] == "binned" and out["unit"] == "bits"
    assert out["n_samples"] == 1000 and out["n_dims"] == 1
    assert out["entropy"] == pytest.approx(est.entropy(s), abs=1e-12)
    assert out["predictive_information"] == pytest.approx(
        est.predictive_information(s, lag=2), abs=1e-12
    )
    assert "mutual_information" not in out


def test_estimate_normalise_base_and_params(runner, trace):
    path, s = trace
    out = run_json(runner, ["estimate", str(path), "--normalise", "--measure", "pi"])
    assert out["unit"] == "normalised"
    assert out["predictive_information"] == pytest.approx(
        estimators.get("binned", normalise=True).predictive_information(s), abs=1e-12
    )
    out = run_json(runner, ["estimate", str(path), "--base", "e", "--param", "bins=7"])
    assert out["unit"] == "nats"
    assert out["entropy"] == pytest.approx(
        estimators.get("binned", bins=7).entropy(s) * math.log(2), abs=1e-12
    )


def test_estimate_mi_with_columns_npz_and_csv(runner, tmp_path):
    rng = np.random.default_rng(1)
    X = rng.normal(size=(500, 3))
    X[:, 2] += X[:, 0]
    np.savez(tmp_path / "t.npz", sensors=X, other=X[:, 0])
    np.savetxt(tmp_path / "t.csv", X, delimiter=",", header="a,b,c", comments="")
    est = estimators.get("binned")
    ref = est.mutual_information(X[:, [0, 1]], X[:, [2]])
    for f, extra in (("t.npz", ["--key", "sensors"]), ("t.csv", [])):
        out = run_json(
            runner,
            [
                "estimate",
                str(tmp_path / f),
                *extra,
                "--measure",
                "mi",
                "--x-cols",
                "0,1",
                "--y-cols",
                "2",
            ],
        )
        assert out["mutual_information"] == pytest.approx(ref, abs=1e-9)
        assert out["n_dims"] == 3


def test_estimate_without_file_uses_bundled_example(runner):
    out = run_json(runner, ["estimate"])
    assert out["n_samples"] == 2000 and out["n_dims"] == 1
    assert 0 < out["predictive_information"] <= out["entropy"] <= math.log2(30)


def _fails(runner, args, match):
    res = runner.invoke(main, args)
    assert res.exit_code != 0
    err = res.stderr
    assert match in err, err
    assert "Traceback" not in res.output
    assert len(err.strip().splitlines()) == 1, err


def test_bad_inputs_print_one_line_and_fail(runner, tmp_path):
    np.save(tmp_path / "nan.npy", np.array([1.0, np.nan, 3.0, 4.0]))
    np.save(tmp_path / "cube.npy", np.zeros((3, 3, 3)))
    np.save(tmp_path / "short.npy", np.zeros(2))
    np.save(tmp_path / "str.npy", np.array(["a", "b"]))
    np.savez(tmp_path / "two.npz", a=np.zeros(5), b=np.zeros(5))
    (tmp_path / "x.json").write_text("{}")
    np.save(tmp_path / "ok.npy", np.zeros((10, 2)))
    _fails(runner, ["estimate", str(tmp_path / "missing.npy")], "file not found")
    _fails(runner, ["estimate", str(tmp_path / "nan.npy")], "NaN")
    _fails(runner, ["estimate", str(tmp_path / "cube.npy")], "shape")
    _fails(runner, ["estimate", str(tmp_path / "short.npy"), "--measure", "pi"], "at least 3")
    _fails(runner, ["estimate", str(tmp_path / "str.npy")], "real numbers")
    _fails(runner, ["estimate", str(tmp_path / "two.npz")], "--key")
    _fails(runner, ["estimate", str(tmp_path / "two.npz"), "--key", "c"], "no array 'c'")
    _fails(runner, ["estimate", str(tmp_path / "x.json")], "unsupported file type")
    _fails(runner, ["estimate", str(tmp_path / "ok.npy"), "--method", "nope"], "binned")
    _fails(runner, ["estimate", str(tmp_path / "ok.npy"), "--bins", "0"], "bins must be >= 1")
    _fails(runner, ["estimate", str(tmp_path / "ok.npy"), "--range", "1", "0"], "lo < hi")
    _fails(runner, ["estimate", str(tmp_path / "ok.npy"), "--lag", "0"], "lag must be >= 1")
    _fails(runner, ["estimate", str(tmp_path / "ok.npy"), "--base", "x"], "--base")
    _fails(runner, ["estimate", str(tmp_path / "ok.npy"), "--param", "bogus=1"], "bogus")
    _fails(runner, ["estimate", str(tmp_path / "ok.npy"), "--param", "nonsense"], "name=value")
    ok = str(tmp_path / "ok.npy")
    _fails(runner, ["estimate", ok, "--measure", "mi", "--x-cols", "0"], "--y-cols")
    mi = ["estimate", ok, "--measure", "mi"]
    _fails(runner, [*mi, "--x-cols", "0", "--y-cols", "5"], "column 5")
    _fails(runner, [*mi, "--x-cols", "a", "--y-cols", "1"], "column")


def test_parse_param_literals():
    assert parse_param("k=4") == ("k", 4)
    assert parse_param("noise=1e-3") == ("noise", 1e-3)
    assert parse_param("range=(-1, 1)") == ("range", (-1, 1))
    assert parse_param("pairs=[(0, 1), (2, 3)]") == ("pairs", [(0, 1), (2, 3)])
    assert parse_param("normalise=true") == ("normalise", True)
    assert parse_param("estimator=binned") == ("estimator", "binned")
    assert parse_param("seed=None") == ("seed", None)


def test_local_values_written_atomically(runner, trace, tmp_path):
    path, s = trace
    est = estimators.get("binned")
    out = tmp_path / "local.npy"
    res = runner.invoke(main, ["estimate", str(path), "--local", str(out)])
    assert res.exit_code == 0, res.output
    local = np.load(out)
    assert local.shape == (len(s) - 1,)
    assert local.mean() == pytest.approx(est.predictive_information(s), abs=1e-12)
    outz = tmp_path / "local.npz"
    res = runner.invoke(main, ["estimate", str(path), "--local", str(outz)])
    assert res.exit_code == 0, res.output
    with np.load(outz) as z:
        assert z["entropy"].mean() == pytest.approx(est.entropy(s), abs=1e-12)
        assert z["predictive_information"].shape == (len(s) - 1,)
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".")) == []


def test_significance_option(runner, trace, tmp_path):
    path, s = trace
    out = run_json(runner, ["estimate", str(path), "--significance", "99"])
    assert out["n_surrogates"] == 99
    assert out["p_values"]["predictive_information"] == pytest.approx(1 / 100)
    assert "entropy" not in out["p_values"]
    noise = tmp_path / "noise.npy"
    np.save(noise, np.random.default_rng(0).normal(size=500))
    res = runner.invoke(main, ["estimate", str(noise), "--measure", "pi", "--significance", "50"])
    assert res.exit_code == 0 and "50 surrogates" in res.stdout
    _fails(runner, ["estimate", str(path), "--significance", "0"], "--significance")


def test_cmi_and_te_measures(runner, tmp_path):
    rng = np.random.default_rng(2)
    src = rng.normal(size=800)
    tgt = np.r_[0.0, src[:-1]] + 0.5 * rng.normal(size=800)
    z = rng.normal(size=800)
    w = src + z + 0.5 * rng.normal(size=800)  # depends on src given z
    X = np.column_stack([src, tgt, z, w])
    np.save(tmp_path / "x.npy", X)
    est = estimators.get("binned", bins=6)
    out = run_json(runner, ["estimate", str(tmp_path / "x.npy"), "--bins", "6",
                            "--measure", "te", "--x-cols", "0", "--y-cols", "1",
                            "--history", "2", "--lag", "1"])  # fmt: skip
    assert out["transfer_entropy"] == pytest.approx(est.transfer_entropy(src, tgt, k=2), abs=1e-12)
    out = run_json(runner, ["estimate", str(tmp_path / "x.npy"), "--bins", "6",
                            "--measure", "cmi", "--x-cols", "0", "--y-cols", "3",
                            "--z-cols", "2", "--significance", "20"])  # fmt: skip
    assert out["conditional_mutual_information"] == pytest.approx(
        est.conditional_mutual_information(src, w, z), abs=1e-12
    )
    assert out["p_values"]["conditional_mutual_information"] == pytest.approx(1 / 21)
    _fails(runner, ["estimate", str(tmp_path / "x.npy"), "--measure", "cmi", "--x-cols", "0",
                    "--y-cols", "1"], "--z-cols")  # fmt: skip
