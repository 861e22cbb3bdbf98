"""benchmarks/reproduction_page.py: the docs page written from results folders.

The verdicts are checked on folders built so that the answer is known: every
gamma > 0 run far above every gamma = 0 run (complete separation: the exact
Mann-Whitney p for 8 vs 8 is 2 / C(16, 8) = 1.6e-4, Holm x 4 < 0.05), or far
below.
"""

from __future__ import annotations

import importlib
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from infomotiv.experiments.results import load_records

from .test_results import BATCHES, write_record

BENCH = Path(__file__).parents[1] / "benchmarks"
GAMMAS = (0.0125, 0.025, 0.0375, 0.05)


@pytest.fixture(scope="module")
def page_mod():
    sys.path.insert(0, str(BENCH))
    try:
        yield importlib.import_module("reproduction_page")
    finally:
        sys.path.remove(str(BENCH))


def _sweep(out: Path, seeds: int, sign: float) -> None:
    """Controller-B folder: gamma = 0 shared runs near 0, gamma > 0 runs near 100 sign."""
    rng = np.random.default_rng(3)
    out.mkdir(parents=True)
    for seed in range(seeds):
        write_record(out, ["entropy", "pi"], 0.0, seed, rng.normal(0, 1, BATCHES),
                     r_in_by={"entropy": 0.4, "pi": 0.2})  # fmt: skip
        for irf in ("pi", "entropy"):
            for g in GAMMAS:
                write_record(out, irf, g, seed, rng.normal(100 * sign, 1, BATCHES))


def _run(page_mod, monkeypatch, runs: Path, tmp_path: Path) -> str:
    out = tmp_path / "page.md"
    monkeypatch.setattr(sys, "argv", ["reproduction_page.py", "--runs", str(runs), "--out",
                                      str(out), "--img", str(tmp_path / "img")])  # fmt: skip
    page_mod.main()
    return out.read_text()


@pytest.mark.parametrize("sign", [+1.0, -1.0])
def test_verdicts_and_status_from_the_records(page_mod, monkeypatch, tmp_path, sign):
    runs = tmp_path / "runs"
    _sweep(runs / "cartpole-B-wrapped", 8, sign)
    text = _run(page_mod, monkeypatch, runs, tmp_path)
    assert "72 of 900 runs, 8 whole seeds (0-7)" in text
    assert text.count("not run yet") == 4  # unwrapped, A, C, D
    verdicts = [line for line in text.splitlines() if line.startswith(("| PI-", "| H-1"))]
    cols = [[c.strip() for c in v.split("|")[2:4]] for v in verdicts]
    assert len(verdicts) == 5
    # both verdicts: on ranks (Mann-Whitney) and on means (permutation test)
    for ranks, means in cols:
        for v in (ranks, means):
            if sign > 0:
                assert v == "supported", verdicts
            else:
                assert v.startswith("not supported; significantly lower than gamma = 0 in")
    # the hand-written reading says at how many seeds it was written
    at = page_mod.READINGS["cartpole-B-wrapped"][0]
    assert f"(written at {at} whole seeds; the tables below now hold 8:" in text
    assert (tmp_path / "img" / "cartpole_B_wrapped_full.png").stat().st_size > 0


def test_a_partial_seed_is_not_a_whole_seed(page_mod, monkeypatch, tmp_path):
    runs = tmp_path / "runs"
    _sweep(runs / "cartpole-A", 3, 1.0)
    # seed 3: only its gamma = 0 run so far
    write_record(runs / "cartpole-A", ["entropy", "pi"], 0.0, 3, np.zeros(BATCHES),
                 r_in_by={"entropy": 0.4, "pi": 0.2})  # fmt: skip
    text = _run(page_mod, monkeypatch, runs, tmp_path)
    assert "28 of 180 runs, 3 whole seeds (0-2)" in text


def test_mean_permutation_p_is_the_exact_one_for_small_samples(page_mod):
    from itertools import combinations

    stats = importlib.import_module("paper_statements")
    x, y = np.array([1.0, 2.5, 3.0]), np.array([2.0, 4.0, 6.0, 7.0])
    pooled, obs = np.concatenate([x, y]), abs(x.mean() - y.mean())
    splits = list(combinations(range(7), 3))  # 35 < 9999: scipy enumerates them all
    hits = sum(
        abs(pooled[list(c)].mean() - np.delete(pooled, list(c)).mean()) >= obs - 1e-12
        for c in splits
    )
    assert stats._mean_perm(x, y, seed=0) == pytest.approx(hits / len(splits))


def test_irf_alignment_ranks_and_group_means(page_mod, tmp_path):
    """R_in strictly decreasing in R_ex: rho = -1 (closed form); the group means are
    those of the values written; gamma > 0 runs do not count."""
    align = importlib.import_module("irf_alignment")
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
    rows = {r["irf"]: r for r in align.alignment(records, threshold=1000.0)}
    assert rows["pi"]["runs"] == 5 and rows["pi"]["n_reached"] == 2
    assert rows["pi"]["rho"] == pytest.approx(-1.0) and rows["entropy"]["rho"] == pytest.approx(1.0)
    assert rows["pi"]["r_in_reached"] == pytest.approx(pi[3:].mean())
    assert rows["pi"]["r_in_others"] == pytest.approx(pi[:3].mean())
    assert rows["pi"]["n_below"] == 1 and rows["pi"]["r_in_below"] == pytest.approx(pi[0])
    assert rows["pi"]["n_between"] == 2 and rows["pi"]["r_in_between"] == pytest.approx(
        pi[1:3].mean()
    )
    text = align.table(list(rows.values()))
    assert "| pi | 5 | -1.00 |" in text
    assert f"| 2: {pi[1:3].mean():.3f} | 1 (l = 10): 0.900 |" in text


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
