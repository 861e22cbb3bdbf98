"""The paper's cart-pole statements, tested on a results folder (read-only).

Zahedi, Martius & Ay (2013), section "Cart-Pole Swing-Up", controller B:

* PI-1: "a significant speed-up in learning during the first 4000 batches for
  all gamma > 0 %" -- mean R_ex over batches 1-4000, each gamma > 0 against
  gamma = 0;
* PI-2: "after approximately 5000 batches the ERF for gamma = 2.5 % and 3.75 %
  are very close to or slightly succeeded by the ERF for gamma = 0 %, whereas
  the ERF for gamma = 1.25 % remains higher" -- mean R_ex over batches
  5001-10000;
* PI-3: "the results, however, are not significant" -- final R_ex (mean over
  the last 10 % of the batches);
* H-1: entropy: "any parameter gamma > 0 % speeds up the learning and improves
  the overall performance" -- the early window and the final R_ex.

Per window and IRF: the mean over runs with a percentile-bootstrap 95 % CI, the
two-sided Mann-Whitney U p-value against gamma = 0 (the shared gamma = 0 runs)
and Cliff's delta (the typical run), and the two-sided permutation p-value of
the difference of means (the quantity the paper plotted; 9999 resamples,
seeded), each Holm-adjusted over the four gamma > 0 cells of that IRF and
window. Each statement gets a verdict on ranks and one on means. A statement
counts as "supported" only where every cell it names differs in the stated
direction with p_Holm < 0.05; "not supported" where no cell does; "partly"
otherwise. The verdicts are computed, not written by hand.
The windows are the paper's for its 10000-batch runs; a run of B batches gets
the same fractions (batches 1-0.4 B and 0.5 B + 1 - B).

Run:  python benchmarks/paper_statements.py /work/runs/cartpole-B-wrapped --out docs/x.md
"""

from __future__ import annotations

import argparse
import math
import warnings
from collections import defaultdict
from pathlib import Path

import numpy as np

from infomotiv._io import write_text
from infomotiv.experiments.results import bootstrap_ci, cliffs_delta, holm, load_records

GAMMAS = (0.0125, 0.025, 0.0375, 0.05)


def mwu(x: np.ndarray, y: np.ndarray) -> float:
    from scipy.stats import mannwhitneyu

    if np.unique(np.concatenate([x, y])).size == 1:
        return 1.0
    return float(mannwhitneyu(x, y, alternative="two-sided").pvalue)


def _groups(directory: Path) -> tuple[dict, int]:
    """(irf, gamma) -> list of R_ex arrays of complete runs; and the batch count."""
    groups: dict[tuple[str, float], list[np.ndarray]] = defaultdict(list)
    batches = set()
    for rec in load_records(directory, complete_only=True):
        batches.add(len(rec.r_ex))
        for irf in rec.irfs:
            groups[(irf, float(rec.config["gamma"]))].append(rec.r_ex)
    if len(batches) != 1:
        raise SystemExit(f"runs of different lengths in {directory}: {sorted(batches)}")
    return groups, batches.pop()


def _mean_perm(x: np.ndarray, y: np.ndarray, seed: int) -> float:
    """Two-sided permutation p-value of mean(x) - mean(y) (9999 resamples, seeded)."""
    from scipy.stats import permutation_test

    def diff(a, b, axis):
        return np.mean(a, axis=axis) - np.mean(b, axis=axis)

    res = permutation_test((x, y), diff, vectorized=True, n_resamples=9999,
                           alternative="two-sided", random_state=seed)  # fmt: skip
    return float(res.pvalue)


def _window_stats(groups, irf: str, lo: int, hi: int) -> list[dict]:
    """Cells of one IRF, R_ex averaged over batches lo+1..hi (1-based, inclusive)."""
    ref = np.array([r[lo:hi].mean() for r in groups[(irf, 0.0)]])
    rows = [{"gamma": 0.0, "n": ref.size, "mean": ref.mean(), "ci": bootstrap_ci(ref)}]
    for k, g in enumerate(GAMMAS):
        x = np.array([r[lo:hi].mean() for r in groups.get((irf, g), [])])
        if x.size == 0:
            continue
        rows.append({"gamma": g, "n": x.size, "mean": x.mean(), "ci": bootstrap_ci(x),
                     "p": mwu(x, ref), "delta": cliffs_delta(x, ref),
                     "p_mean": _mean_perm(x, ref, seed=k),
                     "d_mean": x.mean() - ref.mean()})  # fmt: skip
    tested = [r for r in rows if "p" in r]
    for key in ("p", "p_mean"):
        for r, ph in zip(tested, holm([r[key] for r in tested]), strict=True):
            r[key + "_holm"] = float(ph)
    return rows


def _verdict(rows: list[dict], gammas: tuple[float, ...], sign: int, on: str = "ranks") -> str:
    """Supported if every named cell differs in direction ``sign`` with p_Holm < 0.05;
    also says in how many named cells the opposite holds at that level. ``on``:
    "ranks" (Mann-Whitney, the direction of Cliff's delta) or "means" (the
    permutation test of the difference of means, its sign)."""
    named = [r for r in rows if r["gamma"] in gammas]
    if len(named) < len(gammas):
        return "not yet testable (cells missing)"
    d, p = ("delta", "p_holm") if on == "ranks" else ("d_mean", "p_mean_holm")
    hits = [np.sign(r[d]) == sign and r[p] < 0.05 for r in named]
    opposite = sum(np.sign(r[d]) == -sign and r[p] < 0.05 for r in named)
    verdict = "supported" if all(hits) else "partly supported" if any(hits) else "not supported"
    if opposite:
        side = "lower" if sign > 0 else "higher"
        verdict += f"; significantly {side} than gamma = 0 in {opposite} of {len(named)}"
    return verdict


def _both(rows: list[dict], gammas: tuple[float, ...]) -> tuple[str, str]:
    """The verdicts on ranks and on means of "gamma > 0 above gamma = 0"."""
    return _verdict(rows, gammas, +1, "ranks"), _verdict(rows, gammas, +1, "means")


def _table(rows: list[dict]) -> str:
    out = ["| gamma | runs | mean R_ex [95% CI] | p vs 0 | p Holm | Cliff's delta "
           "| means: p vs 0 | p Holm |",
           "|---:|---:|---|---:|---:|---:|---:|---:|"]  # fmt: skip

    def fmt(r: dict, key: str, spec: str) -> str:
        return format(r[key], spec) if key in r else "-"

    for r in rows:
        lo, hi = r["ci"]
        out.append(f"| {100 * r['gamma']:g} % | {r['n']} | {r['mean']:.0f} [{lo:.0f}, {hi:.0f}] "
                   f"| {fmt(r, 'p', '.2g')} | {fmt(r, 'p_holm', '.2g')} "
                   f"| {fmt(r, 'delta', '+.2f')} | {fmt(r, 'p_mean', '.2g')} "
                   f"| {fmt(r, 'p_mean_holm', '.2g')} |")  # fmt: skip
    return "\n".join(out)


def verdict_table(verdicts: list[tuple[str, str, str]]) -> str:
    """The markdown table of the statements and both verdicts."""
    head = ("| the paper's statement (controller B) | typical run (Mann-Whitney) "
            "| mean (permutation test) |\n|---|---|---|\n")  # fmt: skip
    return head + "\n".join(f"| {s} | {r} | {m} |" for s, r, m in verdicts)


def report(directory: Path) -> str:
    """The markdown section: scale, per-window tables and the verdict table."""
    parts, verdicts = analyse(directory)
    parts.append(verdict_table(verdicts))
    return "\n\n".join(parts) + "\n"


def analyse(directory: Path) -> tuple[list[str], list[tuple[str, str, str]]]:
    """(markdown parts: the scale line and the per-window tables;
    [(statement, verdict on ranks, verdict on means)])."""
    groups, batches = _groups(directory)
    final_lo = batches - max(1, math.ceil(0.1 * batches))
    # the paper's windows are of its 10000-batch runs: 1-4000 and 5001-10000; shorter
    # (reduced) runs get the same fractions
    early, late = round(0.4 * batches), round(0.5 * batches)
    seeds = sorted({len(v) for v in groups.values()})
    parts = [f"{sum(len(v) for k, v in groups.items() if k[0] == 'pi')} PI-cell runs, "
             f"{seeds[0]}-{seeds[-1]} runs per cell, {batches} batches per run, from "
             f"`{directory}` (the gamma = 0 runs are shared by both IRFs)."]  # fmt: skip
    windows = {
        "early": (0, early, f"batches 1-{early}"),
        "late": (late, batches, f"batches {late + 1}-{batches}"),
        "final": (final_lo, batches, f"final: batches {final_lo + 1}-{batches}"),
    }
    verdicts = []
    for irf, label in (("pi", "PI"), ("entropy", "entropy")):
        if (irf, 0.0) not in groups:
            continue
        stats = {w: _window_stats(groups, irf, lo, hi) for w, (lo, hi, _) in windows.items()}
        for w, (_, _, text) in windows.items():
            parts.append(f"**{label}, mean R_ex over {text}**\n\n{_table(stats[w])}")
        if irf == "pi":
            verdicts += [
                ("PI-1: significant speed-up in the first 4000 batches for all gamma > 0",
                 *_both(stats["early"], GAMMAS)),
                ("PI-2: after ~5000 batches gamma = 1.25 % stays above gamma = 0",
                 *_both(stats["late"], (0.0125,))),
                ("PI-3: final R_ex of gamma > 0 above gamma = 0 (the paper: not significantly)",
                 *_both(stats["final"], GAMMAS)),
            ]  # fmt: skip
        else:
            verdicts += [
                ("H-1a: entropy, every gamma > 0 speeds up learning (first 4000 batches)",
                 *_both(stats["early"], GAMMAS)),
                ("H-1b: entropy, every gamma > 0 improves the overall (final) performance",
                 *_both(stats["final"], GAMMAS)),
            ]  # fmt: skip
    return parts, verdicts


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("directory", type=Path)
    ap.add_argument("--out", type=Path, default=None, help="markdown file (default: stdout)")
    args = ap.parse_args()
    with warnings.catch_warnings():
        warnings.simplefilter("default")
        text = report(args.directory)
    if args.out is None:
        print(text)
    else:
        write_text(args.out, text)
        print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
