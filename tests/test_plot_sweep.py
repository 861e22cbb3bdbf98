"""Figures of a results folder (experiments.plot.plot_sweep and `infomotiv plot`):
what each panel holds, what the figure states, and the errors."""

import numpy as np
import pytest
from click.testing import CliRunner

from infomotiv.cli import main
from infomotiv.experiments.plot import moving_mean, plot_sweep

from .test_results import BATCHES, curve, write_record

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture
def folder(tmp_path):
    rng = np.random.default_rng(11)
    for seed in range(6):
        write_record(tmp_path, ["entropy", "pi"], 0.0, seed, curve(rng, 0, None),
                     r_in_by={"pi": 0.3, "entropy": 0.9})  # fmt: skip
        for irf in ("pi", "entropy"):
            for g in (0.0125, 0.05):
                write_record(tmp_path, irf, g, seed, curve(rng, 2000, 10 + seed))
    return tmp_path


def texts(fig):
    return [t.get_text() for ax in fig.axes for t in ax.texts] + [t.get_text() for t in fig.texts]


def test_curves_layout_per_irf_an_r_ex_and_an_r_in_panel_one_curve_per_gamma(folder):
    out = folder / "fig.png"
    fig = plot_sweep(folder, out=out, smooth=5)
    assert out.read_bytes()[:8] == PNG
    pi_ex, pi_in, h_ex, h_in = fig.axes  # the paper's row: PI R_ex, R_in, entropy R_ex, R_in
    assert [a.get_title() for a in fig.axes] == ["IRF = PI"] * 2 + ["IRF = entropy"] * 2
    for ax in fig.axes:
        labels = [ln.get_label() for ln in ax.lines]
        assert len(ax.lines) == 3 and "gamma = 0 % (n=6)" in labels[0]
    # PI and entropy never share an R_in axis; the shared gamma = 0 run logs both
    assert not pi_in.get_shared_y_axes().joined(pi_in, h_in)
    assert "PI" in pi_in.get_ylabel() and "entropy" in h_in.get_ylabel()
    assert pi_ex.get_ylim() == h_ex.get_ylim()  # one R_ex scale
    np.testing.assert_allclose(pi_in.lines[0].get_ydata(), 0.3)
    np.testing.assert_allclose(h_in.lines[0].get_ydata(), 0.9)
    # the R_ex line is the mean over seeds of each run's smoothed curve
    from infomotiv.experiments.results import load_records

    recs = [r for r in load_records(folder) if r.config["gamma"] == 0.05
            and r.config["irf"] == "pi"]  # fmt: skip
    ref = moving_mean(np.stack([r.r_ex for r in recs]), 5).mean(axis=0)
    np.testing.assert_allclose(pi_ex.lines[2].get_ydata(), ref)
    assert "6 seeds" in fig._suptitle.get_text() and "cartpole-swingup" in fig._suptitle.get_text()
    note = " ".join(texts(fig))
    assert "inter-quartile range over seeds" in note and "moving mean over 5 batches" in note
    # colours follow a sequential map: gamma = 0 darkest
    lum = [np.dot(ln.get_color()[:3], [0.3, 0.6, 0.1]) for ln in pi_ex.lines]
    assert lum == sorted(lum)


def test_another_grid_axis_gives_one_row_per_value(tmp_path):
    rng = np.random.default_rng(12)
    for angle in ("wrapped", "unwrapped"):
        for g in (0.0, 0.05):
            for seed in range(2):
                write_record(tmp_path, "pi", g, seed, curve(rng, 10, 5), angle_input=angle)
    fig = plot_sweep(tmp_path, smooth=3)
    assert np.array(fig.axes).size == 4
    assert fig.axes[0].get_title() == "IRF = PI, angle_input = unwrapped"
    assert fig.axes[2].get_title() == "IRF = PI, angle_input = wrapped"
    fig = plot_sweep(tmp_path, smooth=3, by="angle_input", metrics=("r_ex",))
    assert [ln.get_label() for ln in fig.axes[0].lines] == [
        "angle_input = unwrapped (n=2)", "angle_input = wrapped (n=2)"
    ]  # fmt: skip


def test_thresholds_figure_marks_the_significant_cells(folder):
    out = folder / "thr.svg"
    fig = plot_sweep(folder, out=out, kind="thresholds", thresholds=[1000, 9999], smooth=5,
                     n_boot=200)  # fmt: skip
    assert out.read_text().lstrip().startswith("<?xml")
    axes = np.array(fig.axes).reshape(2, 2)
    assert axes[0, 0].get_title() == "IRF = PI: R_ex reaches 1000"
    # gamma > 0 reaches 1000 in every run, gamma = 0 in none, 6 vs 6 seeds: the log-rank
    # p_Holm of the batches to 1000 is < 0.05 (0.002: 6 events against 6 censored runs)
    assert sum(t.get_text() == "*" for t in axes[0, 0].texts) == 2
    assert "6/6" in [t.get_text() for t in axes[0, 0].texts]
    assert "0/6" in [t.get_text() for t in axes[1, 0].texts]  # 9999 is never reached
    # no run reaches 9999: no difference in batches to it, whatever the final R_ex says
    assert not any(t.get_text() == "*" for t in axes[1, 0].texts)
    assert "bootstrap" in " ".join(texts(fig))


def test_plot_errors(folder, tmp_path_factory):
    with pytest.raises(ValueError, match="'nope' is not a grid axis"):
        plot_sweep(folder, by="nope")
    with pytest.raises(ValueError, match="smooth"):
        plot_sweep(folder, smooth=0)
    with pytest.raises(ValueError, match="one R_in axis"):
        plot_sweep(folder, by="irf")
    with pytest.raises(ValueError, match="seeds are pooled"):
        plot_sweep(folder, by="seed")
    with pytest.raises(ValueError, match="kind"):
        plot_sweep(folder, kind="bars")
    with pytest.raises(ValueError, match="no complete run records"):
        plot_sweep(tmp_path_factory.mktemp("empty"))
    plot_sweep(folder, by="irf", metrics=("r_ex",))  # allowed without R_in


def test_plot_cli(folder, tmp_path_factory):
    runner = CliRunner()
    res = runner.invoke(main, ["plot", str(folder), "--kind", "thresholds", "--smooth", "5",
                               "--n-boot", "100"])  # fmt: skip
    assert res.exit_code == 0, res.output
    assert (folder / "thresholds.png").read_bytes()[:8] == PNG  # the task's threshold, 1000
    for args, msg in [(["--by", "nope"], "not a grid axis"), (["--smooth", "0"], "--smooth"),
                      (["--kind", "bars"], "--kind")]:  # fmt: skip
        bad = runner.invoke(main, ["plot", str(folder), *args])
        assert bad.exit_code != 0 and msg in bad.stderr, bad.output
    lone = tmp_path_factory.mktemp("lone")
    write_record(lone, "pi", 0.0, 0, np.zeros(BATCHES))
    res = runner.invoke(main, ["plot", str(lone), "--by", "task_params.controller"])
    assert res.exit_code != 0 and "not a grid axis" in res.stderr


def test_plot_skips_a_damaged_record_with_one_warning_line(folder):
    npz = sorted(folder.glob("*.npz"))[3]
    npz.write_bytes(npz.read_bytes()[:50])
    res = CliRunner().invoke(main, ["plot", str(folder), "--smooth", "5", "--metric", "r_ex"])
    assert res.exit_code == 0, res.output
    assert res.stderr.count("\n") == 1 and npz.stem in res.stderr and "damaged" in res.stderr


def test_moving_mean_against_a_loop_with_shrinking_ends():
    y = np.random.default_rng(0).normal(size=(2, 17))
    for w in (1, 2, 5, 6, 40):
        ref = [[row[max(0, i - w // 2) : min(17, i + w - w // 2)].mean() for i in range(17)]
               for row in y]  # fmt: skip
        np.testing.assert_allclose(moving_mean(y, w), ref, rtol=1e-12, atol=1e-12)
