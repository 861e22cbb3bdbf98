"""The paper report (``infomotiv report``, infomotiv.experiments.report) and the
repository's docs page written with it (benchmarks/reproduction_page.py).

The verdicts are checked on folders built so that the answer is known: every
gamma > 0 run far above every gamma = 0 run (complete separation: the exact
Mann-Whitney p for 8 vs 8 is 2 / C(16, 8) = 1.6e-4, Holm x 4 < 0.05), or far
below.
"""

from __future__ import annotations

import base64
import importlib
import math
import re
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from infomotiv.cli import main as cli
from infomotiv.experiments import report as R
from infomotiv.experiments import statements as S
from infomotiv.experiments.alignment import alignment, table
from infomotiv.experiments.results import load_records

from .test_results import BATCHES, write_record

BENCH = Path(__file__).parents[1] / "benchmarks"
READINGS = BENCH / "reproduction_readings.toml"
GAMMAS = (0.0125, 0.025, 0.0375, 0.05)


@pytest.fixture(scope="module")
def page_mod():
    sys.path.insert(0, str(BENCH))
    try:
        yield importlib.import_module("reproduction_page")
    finally:
        sys.path.remove(str(BENCH))


def _sweep(out: Path, seeds: int, sign: float, controller: str = "B") -> None:
    """A cart-pole folder: gamma = 0 shared runs near 0, gamma > 0 runs near 100 sign."""
    rng = np.random.default_rng(3)
    out.mkdir(parents=True)
    for seed in range(seeds):
        write_record(out, ["entropy", "pi"], 0.0, seed, rng.normal(0, 1, BATCHES),
                     r_in_by={"entropy": 0.4, "pi": 0.2}, controller=controller)  # fmt: skip
        for irf in ("pi", "entropy"):
            for g in GAMMAS:
                write_record(out, irf, g, seed, rng.normal(100 * sign, 1, BATCHES),
                             controller=controller)  # fmt: skip


def _run(page_mod, monkeypatch, runs: Path, tmp_path: Path) -> str:
    out = tmp_path / "page.md"
    monkeypatch.setattr(sys, "argv", ["reproduction_page.py", "--runs", str(runs), "--out",
                                      str(out), "--img", str(tmp_path / "img")])  # fmt: skip
    page_mod.main()
    return out.read_text()


def _verdict_rows(text: str, prefixes: tuple[str, ...]) -> list[list[str]]:
    rows = [line for line in text.splitlines() if line.startswith(prefixes)]
    return [[c.strip() for c in v.split("|")[2:4]] for v in rows]


@pytest.mark.parametrize("sign", [+1.0, -1.0])
def test_verdicts_and_status_from_the_records(page_mod, monkeypatch, tmp_path, sign):
    runs = tmp_path / "runs"
    _sweep(runs / "cartpole-B-wrapped", 8, sign)
    text = _run(page_mod, monkeypatch, runs, tmp_path)
    assert "72 of 900 runs, 8 whole seeds (0-7)" in text
    readings = R.load_readings(READINGS)
    # every other folder the readings name is a "not run yet" row
    assert text.count("| not run yet |") == len(readings.folders) - 1
    cols = _verdict_rows(text, ("| PI-", "| H-1"))
    assert len(cols) == 5
    # both verdicts: on ranks (Mann-Whitney) and on means (permutation test)
    for ranks, means in cols:
        for v in (ranks, means):
            if sign > 0:
                assert v == "supported", cols
            else:
                assert v.startswith("not supported; significantly lower than gamma = 0 in")
    # the hand-written reading says at how many seeds it was written
    at = readings.folders["cartpole-B-wrapped"].written_at
    assert f"(written at {at} whole seeds; the tables below now hold 8:" in text
    assert (tmp_path / "img" / "cartpole_B_wrapped_full.png").stat().st_size > 0
    assert "![learning curves](img/cartpole_B_wrapped_full.png)" in text


def test_a_partial_seed_is_not_a_whole_seed(page_mod, monkeypatch, tmp_path):
    runs = tmp_path / "runs"
    _sweep(runs / "cartpole-A", 3, 1.0, controller="A")
    # seed 3: only its gamma = 0 run so far
    write_record(runs / "cartpole-A", ["entropy", "pi"], 0.0, 3, np.zeros(BATCHES),
                 r_in_by={"entropy": 0.4, "pi": 0.2}, controller="A")  # fmt: skip
    text = _run(page_mod, monkeypatch, runs, tmp_path)
    assert "28 of 180 runs, 3 whole seeds (0-2)" in text
    # controller A gets controller B's statements, said to be applied to it
    assert "### The paper's controller-B statements, tested on controller A" in text


def test_mean_permutation_p_is_the_exact_one_for_small_samples():
    from itertools import combinations

    x, y = np.array([1.0, 2.5, 3.0]), np.array([2.0, 4.0, 6.0, 7.0])
    pooled, obs = np.concatenate([x, y]), abs(x.mean() - y.mean())
    splits = list(combinations(range(7), 3))  # 35 < 9999: scipy enumerates them all
    hits = sum(
        abs(pooled[list(c)].mean() - np.delete(pooled, list(c)).mean()) >= obs - 1e-12
        for c in splits
    )
    assert S.mean_permutation_p(x, y, seed=0) == pytest.approx(hits / len(splits))


def test_welch_interval_is_scipys():
    from scipy.stats import ttest_ind

    rng = np.random.default_rng(0)
    x, y = rng.normal(3, 1, 7), rng.normal(2, 3, 11)
    ref = ttest_ind(x, y, equal_var=False).confidence_interval(0.95)
    assert S.welch_ci(x, y) == pytest.approx((ref.low, ref.high), rel=1e-12)
    assert all(math.isnan(v) for v in S.welch_ci([1.0], y))


def test_irf_alignment_ranks_and_group_means(tmp_path):
    """R_in strictly decreasing in R_ex: rho = -1 (closed form); the group means are
    those of the values written; gamma > 0 runs do not count."""
    out = tmp_path / "runs"
    out.mkdir()
    levels = np.array([0.0, 300.0, 600.0, 1100.0, 1500.0])
    pi = 0.9 - levels / 2000  # decreasing in R_ex
    entropy = 0.2 + levels / 5000  # increasing in R_ex
    for seed, level in enumerate(levels):
        write_record(out, ["entropy", "pi"], 0.0, seed, np.full(BATCHES, level),
                     r_in_by={"entropy": entropy[seed], "pi": pi[seed]})  # fmt: skip
        write_record(out, "pi", 0.025, seed, np.full(BATCHES, 5000.0 - level))
    records = load_records(out, complete_only=True)
    rows = {r["irf"]: r for r in alignment(records, threshold=1000.0)}
    assert rows["pi"]["runs"] == 5 and rows["pi"]["n_reached"] == 2
    assert rows["pi"]["rho"] == pytest.approx(-1.0) and rows["entropy"]["rho"] == pytest.approx(1.0)
    assert rows["pi"]["r_in_reached"] == pytest.approx(pi[3:].mean())
    assert rows["pi"]["r_in_others"] == pytest.approx(pi[:3].mean())
    assert rows["pi"]["n_below"] == 1 and rows["pi"]["r_in_below"] == pytest.approx(pi[0])
    assert rows["pi"]["n_between"] == 2 and rows["pi"]["r_in_between"] == pytest.approx(
        pi[1:3].mean()
    )
    text = table(list(rows.values()))
    assert "| pi | 5 | -1.00 |" in text
    assert f"| 2: {pi[1:3].mean():.3f} | 1 (l = 10): 0.900 |" in text
    # no threshold: rho alone
    only = table(alignment(records, threshold=None, low=None))
    assert "| pi | 5 | -1.00 |" in only and "t =" not in only


# -- hexapod: equivalence and batches to threshold ----------------------------------

LOCO = {"task": "hexapod-locomotion", "task_params": {}}


def _locomotion(out: Path, shift: dict, sd: float = 0.1, seeds: int = 10) -> np.ndarray:
    """Final distances: every cell the same values as gamma = 0 (permuted), so its
    difference is exactly 0, plus ``shift[(irf, gamma)]`` metres."""
    rng = np.random.default_rng(1)
    base = 10.0 + sd * rng.standard_normal(seeds)
    out.mkdir(parents=True)
    for seed in range(seeds):
        write_record(out, ["entropy", "pi"], 0.0, seed, np.full(BATCHES, base[seed]),
                     r_in_by={"entropy": 0.4, "pi": 0.2}, extra=LOCO)  # fmt: skip
        for irf in ("pi", "entropy"):
            for k, g in enumerate(GAMMAS):
                v = base[(seed + k + 1) % seeds] + shift.get((irf, g), 0.0)
                write_record(out, irf, g, seed, np.full(BATCHES, v), extra=LOCO)
    return base


def _analysis(folder: Path, name: str, cells_df=None):
    records = load_records(folder)
    return S.analyse(S.load_statements(f"paper:{name}"), records, cells_df=cells_df)


def test_locomotion_equivalence_is_supported_where_every_interval_is_inside_the_margin(tmp_path):
    base = _locomotion(tmp_path / "loco", {})
    a = _analysis(tmp_path / "loco", "hexapod-locomotion")
    (v,) = a.verdicts
    assert v["columns"][1][1].startswith("supported: every interval within +-10 %")
    assert v["columns"][0][1].startswith("no cell differs")
    rows = a.rows["L-1"]
    assert len(rows) == 8
    # the same values: difference 0, the interval Welch's (two equal samples)
    from scipy.stats import ttest_ind

    ref = ttest_ind(base, base, equal_var=False).confidence_interval(0.95)
    for r in rows:
        assert r["d"] == pytest.approx(0.0, abs=1e-12) and r["p"] == 1.0
        assert r["ci"] == pytest.approx((ref.low, ref.high), rel=1e-9)
        assert r["share_ci"][1] == pytest.approx(ref.high / base.mean(), rel=1e-9)
    table_text = dict(a.tables)["L-1: final R_ex against gamma = 0"]
    assert "| pi | 1.25 % | 10 |" in table_text and "| yes |" in table_text
    # 10 seeds in each of the 5 PI cells (gamma = 0 shared with entropy)
    assert a.scale.startswith("50 PI-cell runs, 10 runs per cell, 60 batches per run")


def test_locomotion_a_shifted_cell_is_not_equivalent_and_a_noisy_one_undecided(tmp_path):
    _locomotion(tmp_path / "shift", {("pi", 0.05): 3.0})
    (v,) = _analysis(tmp_path / "shift", "hexapod-locomotion").verdicts
    assert v["columns"][1][1] == "not supported: the interval excludes 0 in 1 of 8"
    # complete separation, 10 vs 10: exact p = 2 / C(20, 10), Holm x 8 < 0.05
    assert v["columns"][0][1] == ("not supported: differs from gamma = 0 in 1 of 8 "
                                  "(lower in 0, higher in 1)")  # fmt: skip
    # wide intervals (sd 3 m at a 10 m mean, 4 runs): no difference, no equivalence
    _locomotion(tmp_path / "noisy", {}, sd=3.0, seeds=4)
    (v,) = _analysis(tmp_path / "noisy", "hexapod-locomotion").verdicts
    assert v["columns"][1][1].startswith("undecided: no cell differs, but 8 of 8 intervals")


RESCUE_N = 150


def _rescue(out: Path, h: float, jump0: int | None, jump1: int | None, seeds: int = 8,
            physics: str | None = None, n: int = RESCUE_N, pairs: bool = False,
            ) -> None:  # fmt: skip
    """R_ex 0, then 10 from batch ``jump`` + seed + 1 on (None: never): the trailing
    50-batch moving mean reaches 5 at batch jump + seed + 25 (25 of its 50 batches
    at 10; from batch 50 on, the first with a full window)."""
    tp = {"wall_height": h, **({"physics": physics} if physics else {})}
    extra = {"task": "hexapod-rescue", "task_params": tp, "batches": n}
    if pairs:  # the pairwise estimator's draw: a list-valued parameter that follows the seed
        extra["estimator"] = "pairwise"
    out.mkdir(parents=True)
    for seed in range(seeds):
        for gamma, jump, irf in ((0.0, jump0, ["entropy", "pi"]), (0.01, jump1, "pi")):
            y = np.zeros(n)
            if jump is not None:
                y[jump + seed :] = 10.0
            kw = {"r_in_by": {"entropy": 0.4, "pi": 0.2}} if gamma == 0 else {}
            ep = {"estimator_params": {"seed": seed, "pairs": [[0, seed + 1], [1, 2]]}}
            write_record(out, irf, gamma, seed, y, extra={**extra, "gamma": gamma,
                         "combiner_params": {"gamma": gamma, "scale": 1.0},
                         **(ep if pairs else {})}, **kw)  # fmt: skip


def test_rescue_fewer_batches_with_the_irf_is_supported_with_known_medians(tmp_path):
    _rescue(tmp_path / "h0", 0.0, jump0=80, jump1=40)
    a = _analysis(tmp_path / "h0", "hexapod-rescue")
    (v,) = a.verdicts  # only the h = 0 statement applies
    assert v["id"] == "R-0" and v["columns"][0][1] == "supported"
    assert v["columns"][1][1] == "- (no log-rank p in the cell tables)"
    zero, one = a.rows["R-0"]
    # first batch of seed s: jump + s + 25; medians over s = 0..7: jump + 3.5 + 25
    assert zero["median"] == 80 + 3.5 + 25 and one["median"] == 40 + 3.5 + 25
    assert one["p"] == pytest.approx(2 / math.comb(16, 8)) and one["delta"] == -1.0
    assert zero["paper"] == 500 and one["paper"] == 250
    # a log-rank p in the cell tables (experiments.cells' p_logrank, when present) is used
    import pandas as pd

    cells = pd.DataFrame([{"irf": "pi", "gamma": 0.0, "p_logrank": {5.0: math.nan}},
                          {"irf": "pi", "gamma": 0.01, "p_logrank": {5.0: 0.003}}])  # fmt: skip
    a = _analysis(tmp_path / "h0", "hexapod-rescue", cells_df=cells)
    assert a.verdicts[0]["columns"][1][1] == "supported"
    assert "| 0.003 | 0.003 |" in dict(a.tables)["R-0: batches to R_ex = 5 (50-batch moving mean)"]


def test_rescue_censored_runs_rank_last_and_the_opposite_is_said(tmp_path):
    # h = 0.1: gamma = 0 reaches 5 early, gamma = 1 % never (censored at its last batch)
    _rescue(tmp_path / "h01", 0.1, jump0=10, jump1=None)
    a = _analysis(tmp_path / "h01", "hexapod-rescue")
    (v,) = a.verdicts
    assert v["id"] == "R-0.1"
    assert v["columns"][0][1] == ("not supported; significantly more batches than gamma = 0 "
                                  "in 1 of 1")  # fmt: skip
    zero, one = a.rows["R-0.1"]
    assert one["n_reached"] == 0 and math.isinf(one["median"]) and one["delta"] == 1.0
    text = dict(a.tables)["R-0.1: batches to R_ex = 5 (50-batch moving mean)"]
    assert f"| 1 % | 8 | 0 | > {RESCUE_N} | 350 |" in text


def test_report_of_hexapod_folders_and_the_self_contained_html(tmp_path):
    runs = tmp_path / "runs"
    _locomotion(runs / "hexapod-locomotion", {})
    _rescue(runs / "hexapod-rescue-h0", 0.0, jump0=80, jump1=40)
    md = tmp_path / "out" / "report.md"
    res = CliRunner().invoke(cli, ["report", str(runs / "hexapod-locomotion"),
                                   str(runs / "hexapod-rescue-h0"), "--out", str(md)])  # fmt: skip
    assert res.exit_code == 0, res.output
    text = md.read_text()
    assert "| L-1: neither PI nor entropy changes" in text and "| R-0: h = 0" in text
    # the rescue folder gets the batches-to-threshold figure beside its curves
    assert "![batches to threshold](img/hexapod_rescue_h0_thresholds.png)" in text
    pngs = sorted(p.name for p in (tmp_path / "out" / "img").iterdir())
    assert pngs == ["hexapod_locomotion_full.png", "hexapod_rescue_h0_full.png",
                    "hexapod_rescue_h0_thresholds.png"]  # fmt: skip
    page = tmp_path / "page.html"
    res = CliRunner().invoke(cli, ["report", str(runs / "hexapod-locomotion"),
                                   str(runs / "hexapod-rescue-h0"), "--html", "--out",
                                   str(page)])  # fmt: skip
    assert res.exit_code == 0, res.output
    doc = page.read_text()
    assert not re.search(r"(src|href)=\"(https?:)?//", doc) and "<script" not in doc
    assert "<link" not in doc and not (tmp_path / "img").exists()
    images = re.findall(r'src="data:image/png;base64,([^"]+)"', doc)
    assert len(images) == 3
    # the embedded figures are the Markdown report's PNGs, byte for byte
    embedded = sorted(base64.b64decode(b) for b in images)
    on_disk = sorted((tmp_path / "out" / "img" / p).read_bytes() for p in pngs)
    assert embedded == on_disk
    # every Markdown table is an HTML table with as many rows
    md_tables = len(re.findall(r"^\|[-:|]+\|$", text, flags=re.M))
    assert doc.count("<table>") == md_tables


def test_markdown_to_html_inline_and_tables(tmp_path):
    doc = R.markdown_to_html("# T\n\nA **b** *c* `x < y` [d](d.md).\n\n"
                             "| a | b |\n|---|---:|\n| 1 | 2 |\n", base=tmp_path)  # fmt: skip
    assert "<h1>T</h1>" in doc and "<strong>b</strong>" in doc and "<em>c</em>" in doc
    assert "<code>x &lt; y</code>" in doc and '<a href="d.md">d</a>' in doc
    assert '<td class="r">2</td>' in doc and "<th>a</th>" in doc
    with pytest.raises(R.ReportError, match="figure .*missing.png not found"):
        R.markdown_to_html("![f](missing.png)\n", base=tmp_path)


def test_bad_statements_and_readings_files_name_the_problem(tmp_path):
    base = 'task = "cartpole-swingup"\n[windows.final]\nfinal = true\n'
    with pytest.raises(S.StatementError, match="kind must be one of"):
        S.read_statements(base + '[[statement]]\nid = "x"\ntext = "t"\nkind = "bigger"\n'
                          'irf = "pi"\ngammas = [0.01]\n', "f.toml")  # fmt: skip
    with pytest.raises(S.StatementError, match="f.toml: statement 0: an equivalence statement "
                                               "needs margin"):  # fmt: skip
        S.read_statements(base + '[[statement]]\nid = "x"\ntext = "t"\nkind = "equivalence"\n'
                          'irf = "pi"\ngammas = [0.01]\n', "f.toml")  # fmt: skip
    with pytest.raises(S.StatementError, match="window 'early' is not in"):
        S.read_statements(base + '[[statement]]\nid = "x"\ntext = "t"\nkind = "difference"\n'
                          'irf = "pi"\ngammas = [0.01]\ndirection = "higher"\n'
                          'window = "early"\n', "f.toml")  # fmt: skip
    with pytest.raises(S.StatementError, match="no shipped statements 'paper:nope'"):
        S.load_statements("paper:nope")
    with pytest.raises(R.ReportError, match=r"folders.x.seeds must be int"):
        R.read_readings('[folders.x]\nseeds = "20"\n', "r.toml")
    with pytest.raises(R.ReportError, match="folders.x: unknown key 'seed'"):
        R.read_readings("[folders.x]\nseed = 20\n", "r.toml")
    # every shipped file parses
    assert {s.task for s in S.statement_sets()} == {
        "cartpole-swingup", "hexapod-locomotion", "hexapod-rescue"}  # fmt: skip


def test_status_rows_of_folders_without_complete_runs_and_status_only_ones(tmp_path):
    """A folder with only incomplete runs is in progress; a status-only folder (the
    readings say so) gets its counted status row and no section."""
    busy, done = tmp_path / "busy", tmp_path / "learners"
    busy.mkdir()
    write_record(busy, "pi", 0.0125, 0, np.zeros(BATCHES), complete=False)
    _sweep(done, 2, 1.0)
    readings = R.Readings(
        folders={"learners": R.FolderReading(title="learners", runs=18, seeds=2, status_only=True)}
    )
    text = R.report([busy, done], out=tmp_path / "r.md", readings=readings)
    assert "| none complete yet (1 in progress) | - |" in text
    assert "| learners | `infomotiv sweep paper:cartpole-B --out " in text
    assert "| **complete**: 18 of 18 runs, 2 whole seeds (0-1), 60 batches |" in text
    assert "## learners" not in text and not (tmp_path / "img").exists()
    with pytest.raises(R.ReportError, match="no results folder"):
        R.report([tmp_path / "nope"])
    one = tmp_path / "one" / "learners"
    _sweep(one, 1, 1.0)
    text = R.report([one], out=tmp_path / "r1.md", readings=readings)
    assert "| 9 of 18 runs, 1 whole seed (0), 60 batches |" in text


def test_cli_report_errors(tmp_path):
    res = CliRunner().invoke(cli, ["report"])
    assert res.exit_code != 0 and "give at least one results folder" in res.output
    res = CliRunner().invoke(cli, ["report", "--under", str(tmp_path)])
    assert res.exit_code != 0 and "needs --readings" in res.output


def test_decaying_factor_page_compares_against_the_constant_factor_on_the_same_seeds(
    page_mod, monkeypatch, tmp_path
):
    """Decaying runs at 0 while the factor is on and at 2000 after it, constant and
    gamma = 0 runs at 0: complete separation after batch N (exact Mann-Whitney p for
    8 vs 8 = 2 / C(16, 8), Holm x 4), none before; constant-factor seeds the decaying
    folder lacks (here at 1e6) are left out; the gamma = 0 runs the folders share are
    counted where bit-identical."""
    dg = importlib.import_module("decaying_gamma")
    runs = tmp_path / "runs"
    dec, const = runs / "cartpole-B-decaying-wrapped", runs / "cartpole-B-wrapped"
    dec.mkdir(parents=True)
    const.mkdir()
    rng = np.random.default_rng(5)
    n = BATCHES // 2
    extra = {"combiner": "decaying"}
    for seed in range(10):
        for irf in ("pi", "entropy"):
            for g in (0.025, 0.05):
                level = 1e6 if seed >= 8 else 0.0
                write_record(const, irf, g, seed, rng.normal(level, 1, BATCHES))
                if seed < 8:
                    y = rng.normal(0, 1, BATCHES)
                    y[n:] += 2000.0
                    cp = {"gamma": g, "scale": 4000.0, "zero_at": n}
                    write_record(dec, irf, g, seed, y, extra={**extra, "combiner_params": cp})
        if seed < 8:
            cp0 = {"gamma": 0.0, "scale": 4000.0, "zero_at": n}
            y0 = rng.normal(0, 1, BATCHES)
            write_record(dec, ["entropy", "pi"], 0.0, seed, y0, r_in_by={"entropy": 0.4, "pi": 0.2},
                         extra={**extra, "combiner_params": cp0})  # fmt: skip
            y0c = y0 if seed < 6 else y0 + 1e-9  # the same run in both folders for 6 seeds
            write_record(const, ["entropy", "pi"], 0.0, seed, y0c,
                         r_in_by={"entropy": 0.4, "pi": 0.2})  # fmt: skip
    a = dg.analyse(runs, "wrapped")
    assert a["n"] == n and a["seeds"] == set(range(8)) and a["gammas"] == [0.025, 0.05]
    p_exact = 2 / math.comb(16, 8)
    on, alone, final = a["rows"].values()
    for row in alone + final:
        assert row["n"] == (8, 8) and row["delta_const"] == 1.0 and row["delta_zero"] == 1.0
        assert row["p_const"] == pytest.approx(p_exact) and row["p_const_holm"] == pytest.approx(
            4 * p_exact
        )
        assert abs(row["mean"][1]) < 1.0  # seeds 8, 9 of the constant folder left out
    assert all(abs(row["delta_const"]) < 1.0 for row in on)
    assert all(abs(row["delta_czero"]) < 1.0 and row["n"] == (8, 8) for row in on + alone + final)
    assert a["same_gamma0"] == (6, 8)
    assert a["reach"][("pi", 0.0)] == (0, 8) and a["reach"][("pi", 0.05)] == (8, 0)
    out = tmp_path / "docs" / "decaying.md"
    monkeypatch.setattr(sys, "argv", ["decaying_gamma.py", "--runs", str(runs), "--out", str(out)])
    dg.main()
    text = out.read_text()
    assert "| pi | 0 of 8 | 8 / 0 | 8 / 0 |" in text
    assert f"*(written at {dg.READING_SEEDS} seeds; the tables below now hold 8: check" in text
    assert "![mean R_ex, constant and decaying factor](img/cartpole_B_decaying.png)" in text
    assert (tmp_path / "docs" / "img" / "cartpole_B_decaying.png").stat().st_size > 10_000


@pytest.mark.slow
def test_report_of_a_tiny_real_sweep(tmp_path):
    """Two seeds x 3 batches of the real cart-pole, gamma 0 and 1.25 % (PI): the
    report runs on real records; PI-2 (it names 1.25 % only) is tested, the
    statements naming cells that were not run say so."""
    from infomotiv import experiments

    out = tmp_path / "cartpole-B-wrapped"
    experiments.sweep(out, task="cartpole-swingup", irf="pi", gamma=[0.0, 0.0125], seed=[0, 1],
                      batches=3, engine="serial", progress=False,
                      task_params={"controller": "B"})  # fmt: skip
    md = tmp_path / "r.md"
    planned = R.Readings(folders={out.name: R.FolderReading(runs=4, seeds=2)})
    R.write_report([out], md, readings=planned)
    text = md.read_text()
    assert "| **complete**: 4 of 4 runs, 2 whole seeds (0-1), 3 batches |" in text
    cols = {line.split("|")[1].split(":")[0].strip(): [c.strip() for c in line.split("|")[2:4]]
            for line in text.splitlines() if line.startswith("| PI-")}  # fmt: skip
    assert cols["PI-1"] == ["not yet testable (cells missing)"] * 2
    assert cols["PI-2"][0] in ("supported", "partly supported", "not supported")
    assert "![learning curves](img/cartpole_B_wrapped_full.png)" in text


def test_comparison_cuts_runs_alike_and_tests_each_folder(tmp_path):
    from infomotiv.experiments import compare

    runs = tmp_path / "runs"
    # source physics: 8 seeds x 150 batches, gamma = 1 % reaches 5 40 batches earlier;
    # fine physics: 5 seeds x 120 batches (seed 4 of gamma = 1 % only half-way), no effect
    _rescue(runs / "src", 0.0, jump0=60, jump1=20)
    _rescue(runs / "fine", 0.0, jump0=60, jump1=60, seeds=5, physics="fine", n=120)
    (half,) = [p for p in (runs / "fine").glob("*gamma0.01-seed4-*.json")]
    rec = load_records(runs / "fine")
    assert sum(r.complete for r in rec) == 10
    from .test_results import write_record

    half.unlink()
    half.with_suffix(".npz").unlink()
    write_record(runs / "fine", "pi", 0.01, 4, np.zeros(120), complete=False,
                 extra={"task": "hexapod-rescue", "batches": 120, "gamma": 0.01,
                        "task_params": {"wall_height": 0.0, "physics": "fine"},
                        "combiner_params": {"gamma": 0.01, "scale": 1.0}})  # fmt: skip
    c = compare.comparison({"src": load_records(runs / "src"),
                            "fine": load_records(runs / "fine")})  # fmt: skip
    # the shortest complete run sets the length; seed 4 is not complete in "fine"
    assert c.batches == 120 and c.seeds == (0, 1, 2, 3)
    assert c.differing == {"src": {"task_params.physics": None},
                           "fine": {"task_params.physics": "fine"}}  # fmt: skip
    assert all(len(r.r_ex) == 120 and r.complete for v in c.records.values() for r in v)
    assert {k: len(v) for k, v in c.records.items()} == {"src": 8, "fine": 8}
    assert c.left_out == {"src": 8, "fine": 2}
    assert compare.comparison(
        {"src": load_records(runs / "src"), "fine": load_records(runs / "fine")}, max_seeds=2
    ).seeds == (0, 1)
    readings = R.read_readings(
        '[[compare]]\ntitle = "Physics"\nfolders = ["src", "fine"]\nbatches = 100\n'
        'written_at = 4\nreading = "Hand-written."\n')  # fmt: skip
    text = R.report([runs / "src", runs / "fine"], out=tmp_path / "r.md", readings=readings,
                    img=tmp_path / "img")  # fmt: skip
    sec = text[text.index("## Physics") :]
    assert "first 100 batches" in sec and "**4** (seeds 0-3)" in sec
    assert "| `src` | physics the default | 8 | 8 |" in sec
    assert "| `fine` | physics 'fine' | 8 | 2 |" in sec
    assert "*(written at 4 seeds)* Hand-written." in sec
    # R-0 on the cut runs: medians over seeds 0-3 are jump + 1.5 + 25
    rows = [ln for ln in sec.splitlines() if ln.startswith("| R-0: ")]
    assert len(rows) == 1 and rows[0].endswith("| no |")
    assert rows[0].split(" | ")[1].startswith("supported")
    assert rows[0].split(" | ")[2].startswith("not supported")
    # (gamma = 1 % at "src": 20 + s + 25 < 50, so every seed first reaches it at batch 50,
    # the first full window; 86.5 prints as 86)
    assert "| 0 % | 4 | 4 | 86 | 500 |" in sec and "| 1 % | 4 | 4 | 50 | 250 |" in sec
    assert "| 1 % | 4 | 4 | 86 | 250 | 1 | 1 | +0.00 |" in sec
    # a cut longer than every run of a folder: said, not raised
    readings = R.read_readings('[[compare]]\ntitle = "Long"\nfolders = ["src", "fine"]\n'
                               "batches = 130\n")  # fmt: skip
    text = R.report([runs / "src", runs / "fine"], out=tmp_path / "r.md", readings=readings,
                    img=tmp_path / "img")  # fmt: skip
    assert "Not yet comparable: no seed has a complete run of 130 batches" in text
    for bad, msg in (('[[compare]]\ntitle = "x"\nfolders = ["a"]\n', "at least two"),
                     ('[[compare]]\nfolders = ["a", "b"]\n', "title is required"),
                     ('[[compare]]\ntitle = "x"\nfolders = ["a", "b"]\nbatches = 0\n', ">= 1"),
                     ('[[compare]]\ntitle = "x"\nfolders = ["a", "b"]\nbatch = 3\n',
                      "unknown key 'batch'")):  # fmt: skip
        with pytest.raises(R.ReportError, match=msg):
            R.read_readings(bad)


def test_comparison_of_folders_whose_pair_draws_follow_the_seed(tmp_path):
    """The pairwise estimator's pairs (a list) and seed follow the run seed: folders with
    other seeds differ in them, but over the shared seeds they are one value, so the
    comparison names the physics alone (a list-valued key once raised TypeError)."""
    from infomotiv.experiments import compare

    _rescue(tmp_path / "src", 0.0, jump0=60, jump1=20, seeds=4, pairs=True)
    _rescue(tmp_path / "fine", 0.0, jump0=60, jump1=60, seeds=2, physics="fine", pairs=True)
    folders = {n: load_records(tmp_path / n) for n in ("src", "fine")}
    c = compare.comparison(folders, 100, max_seeds=10)
    assert c.seeds == (0, 1)
    assert c.differing == {"src": {"task_params.physics": None},
                           "fine": {"task_params.physics": "fine"}}  # fmt: skip
