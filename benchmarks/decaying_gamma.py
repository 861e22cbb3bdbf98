"""Beyond the paper: does a decaying combination factor remove the IRF's cost?

Zahedi, Martius & Ay (2013), Discussion: "the results of our present paper
reveal a disadvantage of this approach in the asymptotic limit, and therefore,
suggest [...] to pursue a strategy with a decaying combination factor". Tested
on controller B with the ``decaying`` combiner,

    R = R_ex + gamma_n * T * max R_ex * R_in,   gamma_n = gamma * max(0, 1 - n / N),

N = ``zero_at`` = 5000 (the IRF for the first half of a 10000-batch run, R_ex
alone after it; ``benchmarks/sweeps/cartpole-B-decaying.toml``), against the
paper's constant factor (the full-scale folders, the same seeds) and against
gamma = 0, for both angle inputs.

Per angle input, IRF and gamma: each run's mean R_ex over batches 1-N (the
IRF phase), over N+1 to the end (R_ex alone) and over the last 10 % (the final
R_ex of the cell tables); the mean over runs, how many runs reach 1000 (the
50-batch moving mean of R_ex: swung up and balanced), and the two-sided
Mann-Whitney U p-value with Cliff's delta (the typical run) of decaying against
constant and against gamma = 0, Holm-adjusted over the cells of one angle input,
comparison and window. The figure shows the mean R_ex over runs (100-batch
moving mean) of gamma = 0, the constant and the decaying factor.

The analysis is library code (:mod:`infomotiv.experiments.decaying`); this
script adds the page text and the hand-written reading.

Run:  python benchmarks/decaying_gamma.py --runs /work/runs --out docs/decaying.md
      (folders RUNS/cartpole-B-decaying-<angle> and RUNS/cartpole-B-<angle>)
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from infomotiv._io import write_text
from infomotiv.experiments.decaying import (  # noqa: F401 (the names the tests use)
    ANGLES,
    IRFS,
    SWEEP,
    _seed_range,
    by_cell,
    compare,
    figure,
    table,
    windows,
    zero_at,
)
from infomotiv.experiments.decaying import analyse as _analyse


def analyse(runs: Path, angle: str) -> dict | None:
    """Every statistic of one angle input: RUNS/cartpole-B-decaying-<angle> against
    RUNS/cartpole-B-<angle>; None if the decaying folder is absent or empty."""
    return _analyse(runs / f"cartpole-B-decaying-{angle}", runs / f"cartpole-B-{angle}", angle)


def page(analyses: list[dict], png_rel: str, reading: str) -> str:
    a0 = analyses[0]
    head = [
        "# Beyond the paper: a decaying combination factor",
        "",
        "The paper's Discussion proposes, against its own first choice, \"a strategy with a",
        'decaying combination factor", since its constant factor shows "a disadvantage',
        '[...] in the asymptotic limit". This page tests it on controller B: the',
        f"`decaying` combiner with gamma_n = gamma max(0, 1 - n / {a0['n']}) (the IRF",
        f"for the first {a0['n']} batches, R_ex alone after it), PI and entropy,",
        f"gamma {', '.join(f'{100 * g:g} %' for g in a0['gammas'])}, against the",
        "paper's constant factor on the same seeds (the full-scale folders of",
        "[reproduction.md](reproduction.md)) and against gamma = 0.",
        "",
        "```text",
        f"infomotiv sweep {SWEEP} --out results/cartpole-B-decaying-wrapped",
        f"infomotiv sweep {SWEEP} --task-param angle_input=unwrapped \\",
        "    --out results/cartpole-B-decaying-unwrapped",
        "python benchmarks/decaying_gamma.py --runs results --out docs/decaying.md",
        "```",
        "",
        "Each cell: a run's mean R_ex over the window, the two-sided Mann-Whitney U",
        "p-value and Cliff's delta (positive: the typical run of the first-named is",
        "higher), Holm-adjusted over the cells of one angle input, comparison and",
        "window. gamma = 0 is the decaying folder's own (a decaying factor from 0 is",
        "the constant 0; the sections say how many equal the full-scale folder's bit",
        "for bit). The constant-factor runs are the full-scale folders' runs of the",
        "same seeds.",
        "",
        f"**Reading.**{_stale(analyses)} {reading}" if reading else "",
        "",
        f"![mean R_ex, constant and decaying factor]({png_rel})",
        "",
    ]
    body = []
    for a in analyses:
        body += [f"## Controller B, {a['angle']} angle input", "",
                 f"Folder `{a['folder']}`: {sum(len(c) for k, c in a['dec'].items() if k[1] > 0)}"
                 f" decaying runs and {len(a['zero']['pi'])} gamma = 0 runs, seeds "
                 f"{_seed_range(a['seeds'])}, {a['batches']} batches each; "
                 "{} of its {} gamma = 0 runs equal the constant-factor folder's of the same "
                 "seed bit for bit. Comparisons: Cliff's delta (p_Holm).".format(*a["same_gamma0"]),
                 "",
                 table(a), ""]  # fmt: skip
    return "\n".join(head + body)


#: written by hand from the tables below, at READING_SEEDS seeds per cell and angle input
READING_SEEDS = 20


def _stale(analyses: list[dict]) -> str:
    """Says when the folders hold other seeds than the reading was written at."""
    held = sorted({len(a["seeds"]) for a in analyses})
    if held == [READING_SEEDS]:
        return f" *(written at {READING_SEEDS} seeds)*"
    return (f" *(written at {READING_SEEDS} seeds; the tables below now hold "
            f"{' / '.join(map(str, held))}: check it against them)*")  # fmt: skip


READING = """\
Not supported on the cart-pole, in either regime (20 seeds per cell, so
only large effects show). With the wrapped angle input, where the constant
factor holds the typical run back, decaying it does not undo the cost:
after the factor has reached 0 (batches 5001-10000, R_ex alone) the typical
decaying run is still significantly worse than gamma = 0 in all 4 cells
(Cliff's delta -0.40 to -0.62, p_Holm <= 0.032), and so at the end (-0.40
to -0.64), while no cell differs from the constant factor (|delta| <= 0.28,
p_Holm >= 0.53). What the IRF did in the first 5000 batches stays; our
reading: the search distribution has settled where the IRF paid (a turning
pole, see the alignment tables of [reproduction.md](reproduction.md)), and
R_ex alone does not move it out within the next 5000. With the unwrapped
input, where PI at a constant 2.5 % helps (final R_ex 867 against 276 at
gamma = 0 on these seeds, 7 of 20 runs balancing against 2), decaying it
keeps part of the benefit (final 440, 4 of 20; delta +0.48 against gamma =
0, p_Holm 0.039) and gives up the rest (delta -0.43 against the constant
factor, p_Holm 0.077); entropy decays to the same as its constant factor
(|delta| <= 0.09). So the decaying factor helps in neither regime: where
the constant IRF harms, the harm outlasts it; where it helps, part of the
help goes with it. This is against the Discussion's expectation that a
decaying factor would avoid the constant factor's "disadvantage [...] in
the asymptotic limit"."""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=Path, required=True)
    ap.add_argument("--out", type=Path, required=True, help="the markdown page")
    ap.add_argument("--img", type=Path, default=None, help="folder of the PNG (default OUT/../img)")
    args = ap.parse_args()
    analyses = [a for a in (analyse(args.runs, angle) for angle in ANGLES) if a is not None]
    if not analyses:
        raise SystemExit(f"no cartpole-B-decaying-<angle> folder with complete runs in {args.runs}")
    img = args.img if args.img is not None else args.out.parent / "img"
    png = img / "cartpole_B_decaying.png"
    figure(analyses, png)
    rel = os.path.relpath(png, args.out.parent)
    write_text(args.out, page(analyses, Path(rel).as_posix(), READING))
    print(f"wrote {args.out} and {png}")


if __name__ == "__main__":
    main()
