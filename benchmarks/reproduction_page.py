"""docs/reproduction.md from the full-scale results folders (read-only on them).

For each of the paper's cart-pole sweeps whose folder exists under ``--runs``
(``cartpole-B-wrapped``, ``cartpole-B-unwrapped``, ``cartpole-A``, ``-C``,
``-D``) the page gets: its status (complete runs, whole seeds, batches, the
summed wall time of its runs), the paper's statements tested
(:mod:`paper_statements`), the cell table and the figure
(:mod:`figure_paper`, PNGs into ``docs/img/``). The status table also covers
the hexapod sweeps and the learner benchmark. Every number comes from the
records; the hand-written reading of each experiment states the number of
seeds it was written at, and the page says so when the folder has grown since.

Run:  python benchmarks/reproduction_page.py --runs /work/runs --out docs/reproduction.md
"""

from __future__ import annotations

import argparse
import math
import sys
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

import figure_paper  # noqa: E402
import irf_alignment  # noqa: E402
import paper_statements  # noqa: E402

from infomotiv import experiments  # noqa: E402
from infomotiv._io import write_text  # noqa: E402
from infomotiv.experiments.results import load_records  # noqa: E402


@dataclass(frozen=True)
class Experiment:
    folder: str
    title: str
    command: str
    runs: int  # runs of the full sweep
    seeds: int  # seeds of the full sweep


EXPERIMENTS = (
    Experiment("cartpole-B-wrapped",
               "Cart-pole swing-up, controller B, wrapped angle input (the paper's Fig. 3, row B)",
               "infomotiv sweep paper:cartpole-B --out results/cartpole-B-wrapped", 900, 100),
    Experiment("cartpole-B-unwrapped", "Cart-pole swing-up, controller B, unwrapped angle input",
               "infomotiv sweep paper:cartpole-B --task-param angle_input=unwrapped "
               "--out results/cartpole-B-unwrapped", 900, 100),
    Experiment("cartpole-A", "Cart-pole swing-up, controller A (20 of the paper's 100 seeds)",
               "infomotiv sweep paper:cartpole-A --seeds 20 --out results/cartpole-A", 180, 20),
    Experiment("cartpole-C", "Cart-pole swing-up, controller C (20 of the paper's 100 seeds)",
               "infomotiv sweep paper:cartpole-C --seeds 20 --out results/cartpole-C", 180, 20),
    Experiment("cartpole-D", "Cart-pole swing-up, controller D (20 of the paper's 100 seeds)",
               "infomotiv sweep paper:cartpole-D --seeds 20 --out results/cartpole-D", 180, 20),
)  # fmt: skip

#: hand-written readings: folder -> (whole seeds when written, text)
READINGS = {
    "cartpole-B-wrapped": (
        100,
        """\
At the paper's full scale (100 seeds x 10000 batches, every gamma, both
IRFs) none of the paper's cart-pole statements is supported, by either test.
On the means the paper plotted, no gamma > 0 cell differs from gamma = 0
after Holm in any window: the mean curves cross one another within wide,
overlapping intervals (at the end PI with gamma = 2.5 % is highest, 721
against 640, and entropy with 1.25 % at 672; 3.75 % and 5 % are lowest in
both). The typical run tells another story: in 22 of the 24 tested
(window, IRF, gamma) cells it is significantly *worse* with the IRF than
without it (Cliff's delta -0.15 to -0.53, larger for larger gamma), early
(batches 1-4000) as well as late. Means and medians part because a few runs
swing up and balance (50-batch mean of R_ex above 1000: 7 of 100 at gamma =
0; 9 and 11 with PI, 12 and 6 with entropy at 1.25 and 2.5 %; 3-7 at
3.75-5 %) and carry the means, which is why the paper's mean curves, without
dispersion, could not show it. The paper's speed-up in the first 4000
batches is not seen in either test. What the data do agree with is the
paper's own caveat for PI, that the final differences "are not significant"
(on means). The IRF curves agree with the paper qualitatively: R_in rises
within ~1000 batches and then falls slowly (its exploration, then
exploitation). Why the IRF holds the typical run back is measured below
("Does the IRF reward what the task rewards?"): over the 100 gamma = 0
runs, which only log R_in, the final R_ex and the final R_in are strongly
anti-correlated (Spearman rho -0.81 for PI, -0.97 for entropy), and the 7
runs that end balancing end at R_in 0.39 (PI) and 0.47 (entropy) against
0.79 and 0.94 for the others: both IRFs of the pole angle pay most for a
pole that keeps turning over, the behaviour the task has to leave.""",
    ),
    "cartpole-B-unwrapped": (
        100,
        """\
At the paper's full scale (100 seeds x 10000 batches, every gamma, both
IRFs), and another regime than the wrapped input: with the continuous
(unwrapped) angle as input, learning from R_ex alone mostly fails. The
gamma = 0 runs' median final R_ex is 0 (the pole is never brought up); their
mean, 226, comes from the 8 of 100 runs that balance. Here PI helps, at
gamma = 2.5-5 %: final R_ex 817, 780 and 381, with 34, 28 and 18 of 100 runs
reaching the 1000 line, the typical run better in every window (Cliff's
delta +0.48 to +0.68, p_Holm <= 1e-8), and at 2.5 and 3.75 % the means too
from batch 5001 on (p_Holm 0.0016; at the end 0.0008), at 2.5 % already in
batches 1-4000 (0.028). So the final differences are significant, against
the paper's "not significant", and PI's asymptotic effect is positive,
against its "negative results for its asymptotic behaviour". gamma = 1.25 %,
the paper's best cell, is the exception: equal on means (final 225 against
226) and slightly worse for the typical run (delta -0.22 to -0.26, p_Holm
<= 0.008); PI-2 is not supported, PI-1 and PI-3 only partly (at 2.5-5 %).
Entropy at 2.5-5 % lifts the typical run off the zero plateau (delta +0.54
to +0.58 in every window) but not into balancing: final means 116, 66 and
52, with 2, 0 and 0 of 100 runs reaching 1000, so on the means it is
*worse* at 3.75 and 5 % (p_Holm 0.033, 0.026): their median final R_ex,
39-75, is at least 20-40 of an episode's 2000 steps in the upright window
(each earns at most 2): a pole moved about but seldom brought up. At
1.25 % entropy does not differ from gamma = 0 (final mean 333, 14 of 100
balance; p = 0.44). That is the paper's own explanation of when an IRF
helps, "an exploration until the ERF is triggered" (Discussion), but here
it holds for PI and not for entropy, the opposite of the paper's "the
performance of the PI was either equal or worse compared to the entropy in
all cases". Over the gamma = 0 runs the rank correlation of final R_ex and
R_in is about zero (+0.03 PI, +0.04 entropy) because R_in is not monotone in
R_ex here: the 78 runs that leave the pole hanging (final R_ex < 10) end at
R_in 0.62 (PI) and 0.76 (entropy), the 14 that turn it over at 0.80 and
0.98, the 8 that balance at 0.52 and 0.58. From the hanging pole both IRFs
point towards turning it over, which is the way up; once up, balancing
costs R_in, as with the wrapped input. The wrapped input (the section above) shows none of the
benefit: which angle input the controller sees decides whether PI helps or
holds the typical run back, and the paper does not say which it used
([cartpole.md](cartpole.md)).""",
    ),
    "cartpole-A": (
        20,
        """\
Controller A (one hidden neuron, 13 parameters; our reading of Pasemann's
evolved structure, as the paper's figure is not in its source) never learns
to balance in 10000 batches: no run of any cell has a 50-batch mean of R_ex
reaching 1000, and the final R_ex of every cell is 250-262 (medians
249-253), what a pole turning over earns by passing the upright window
(see [cartpole.md](cartpole.md), the threshold). So the IRF has nothing to
speed up here. Early (batches 1-4000) the IRF cells sit a few units above
gamma = 0 for the typical run (Cliff's delta +0.00 to +0.34, none
significant); late (batches 5001-10000) they sit below it (delta -0.23 to
-0.54), significantly after Holm for entropy at every gamma and for PI at
5 %; on the means no cell differs after Holm. None of the paper's
controller-B statements carries over to A. Of A, C and D the paper says
only, in its Discussion, that three of the four controllers "were less
successful" and that "for all controllers a minor and not significant
improvement is observable": A is the one clearly less successful than B
(gamma = 0 final R_ex against B's seeds 0-19 at 587, median 448:
Mann-Whitney p = 1.6e-6), and here the IRF brings no improvement, minor
or other.""",
    ),
    "cartpole-C": (
        20,
        """\
With controller C (B plus hidden self-connections) the IRF clearly hurts.
Final R_ex: 719 at gamma = 0 (median 461; 2 of 20 runs reach the 1000 line)
against 341-545 with PI and 291-328 with entropy. The typical run is
significantly worse with the IRF in every late cell (PI: Cliff's delta
-0.46 to -0.72; entropy: -0.72 to -0.92, p_Holm <= 1e-4), and with entropy
already in batches 1-4000 (delta -0.42 to -0.56); for entropy the means
differ too, in every window and at every gamma, against the paper's "any
gamma > 0 speeds up the learning and improves the overall performance".
The R_in panels suggest why: balancing concentrates the pole angle near
upright, which lowers its entropy (and its one-step PI), so an IRF of the
pole angle pays for the spinning the ERF has to leave. Most visibly for
entropy: the gamma = 0 curve drops from 0.97 to 0.90 near batch 3500, when
its best runs start to balance, while the IRF runs stay at 0.96-0.98 and
their R_ex near what spinning earns (measured in the section "Does the
IRF reward what the task rewards?" below). This contradicts the paper's
Discussion, "for all controllers a minor and not significant improvement
is observable"; and C at gamma = 0 is not "less successful" than B (B's
seeds 0-19: mean 587, median 448; Mann-Whitney p = 0.99).""",
    ),
    "cartpole-D": (
        20,
        """\
Controller D (B plus full hidden recurrence, 45 parameters) repeats C's
picture, a little milder. Final R_ex is 458 at gamma = 0 (median 441; 1 of
20 runs reaches the 1000 line) against 302-494 with PI and 332-481 with
entropy, and the typical run is significantly worse with the IRF in all 8
gamma > 0 cells at the end (Cliff's delta -0.43 to -0.68) and in batches
5001-10000, but not yet in batches 1-4000 (delta -0.14 to -0.38, none
significant after Holm): the IRF does not speed up the early learning, it
holds the later learning back. On the means, 2 of the 4 PI cells
(3.75 and 5 %) and 3 of the 4 entropy cells (1.25-3.75 %) are
significantly lower at the end; the highest means with an IRF (PI 2.5 %,
494; entropy 5 %, 481) are carried by the two and one runs of those cells
that balance (medians 313 and 334). None of the paper's controller-B statements
carries over to D, nor does the Discussion's "for all controllers a minor
and not significant improvement"; D at gamma = 0 is not clearly "less
successful" than B either (B's seeds 0-19: mean 587, median 448;
Mann-Whitney p = 0.36).""",
    ),
}

#: written by hand from the sections below (their seed counts are in the status table)
SUMMARY = """\
**In short.** On the paper's own figure (controller B, the wrapped angle
input, 100 seeds x 10000 batches) none of its cart-pole statements holds:
on the means it plotted no gamma > 0 cell differs from gamma = 0 after
Holm, and the typical run is significantly *worse* with either IRF in 22 of
24 tested cells. Controllers C and D (20 seeds) show the same, more
strongly (worse at the end in all 8 cells each); A never balances. Why,
measured: over the runs that learn from R_ex alone, the final R_in of both
IRFs is highest where R_ex is lowest (Spearman rho -0.74 to -0.97 for B
wrapped, C, D): an IRF of the pole angle pays for a pole that keeps turning
over, the behaviour the task has to leave. With the unwrapped angle input
(full scale) learning from R_ex alone mostly fails, and there PI at 2.5-5 %
helps the typical run in every window, at 2.5 and 3.75 % the means too,
also at the end (34 and 28 of 100 runs balance, against 8), while entropy
lifts the typical run off zero but not into balancing (worse on the means
at 3.75-5 %): the opposite of the paper's ranking of the two, and the
paper's "exploration until the ERF is triggered" where the task gives no
gradient. The angle input, which the paper does not state, decides which
of the two regimes a reproduction sees. The decaying combination factor
the paper's Discussion proposes helps in neither (20 seeds,
[decaying.md](decaying.md)).

"""

STATIC_ROWS = """\
| hexapod locomotion | `infomotiv sweep paper:hexapod-locomotion --out results/locomotion` | 100 seeds x 250 batches, 900 runs | gamma 0: 20 seeds, central CPG layout ([hexapod_converge.md](hexapod_converge.md)); gamma 1 %: 6 seeds, the modular layout before ([hexapod.md](hexapod.md)); T = 1000 iterations | ~70 s CPU per run: 18 CPU-h |
| hexapod self-rescue, h = 0 / 0.1 / 0.2 | `infomotiv sweep paper:hexapod-rescue-h0 --out results/rescue-h0` (`-h0.1`, `-h0.2`) | 30 seeds x 5000 / 7000 / 35000 batches | h = 0: 10 seeds x 600 batches, gamma 0 and 1 %, PI (current model); h = 0.1: 2 seeds x 150 batches, an earlier contact model ([hexapod.md](hexapod.md)) | 0.78 h summed run time for the 20 runs at h = 0; full scale ~350 CPU-h (PI panels), ~630 CPU-h with entropy: a cluster job ([hexapod.md](hexapod.md)) |
"""  # noqa: E501

HEAD = """\
# The paper's experiments: commands, status and results

Each of the paper's experiments is a sweep file shipped in the package
(`infomotiv sweep --list`; `infomotiv/experiments/paper/*.toml`) and runs with
one command. The sweeps are resumable: rerunning a command loads the complete
runs, continues the interrupted ones from their checkpoints and computes the
rest, on local processes or a Dask cluster (`--scheduler ADDRESS`,
[experiments.md](experiments.md)). This page says what has been run, at which
scale, and what it shows. It is written by

```text
python benchmarks/reproduction_page.py --runs RUNS --out docs/reproduction.md
```

from the folders under RUNS (named as in the commands below); every number on
it comes from their records, through `benchmarks/figure_paper.py` (figure and
cell table) and `benchmarks/paper_statements.py` (the paper's statements,
tested).

## Status

| experiment | command | paper's scale | run so far | time |
|---|---|---|---|---|
"""

STATEMENTS_INTRO = """\
The paper (section "Cart-Pole Swing-Up") reports means of 100 runs without
statistics, and discusses controller B in detail (its figure shows A-D). Each
statement is tested on the runs here: a run's mean R_ex over the window it
names, each gamma > 0 cell against gamma = 0, twice: for the typical run
(two-sided Mann-Whitney U, Cliff's delta as effect size) and for the mean the
paper plotted (two-sided permutation test of the difference of means, 9999
resamples), each Holm-adjusted over the four gamma > 0 cells of the IRF and
window. The verdicts are computed ("supported" only where every named cell
differs in the stated direction with p_Holm < 0.05)."""


ALIGNMENT_INTRO = """\
The gamma = 0 runs learn from R_ex alone and only log R_in, so their final
R_in describes the behaviour they learned without pulling on it. Over them:
Spearman's rho between a run's final R_ex and its final R_in (means over the
last 10 % of the batches), and the mean final R_in of the runs whose final
R_ex reaches 1000 (swung up and balanced) against the others, split into
those that earn at least 10 (a pole turning over earns 200-600) and those
below 10 (the pole left hanging) (`benchmarks/irf_alignment.py`). A negative
rho means the IRF pays most for what the task has to leave behind; the paper
says the task "contradicted the maximisation of the entropy and PI"
(Discussion), without measuring it."""


def _status(exp: Experiment, records: list) -> tuple[str, int]:
    """The status cell of the table, and the number of whole seeds."""
    per_seed = Counter(r.config["seed"] for r in records)
    per_cell = exp.runs // exp.seeds
    whole = sorted(s for s, n in per_seed.items() if n == per_cell)
    batches = sorted({r.batches_done for r in records})
    hours = sum(r.wall_time for r in records) / 3600
    cpu = [r.cpu_time for r in records if r.cpu_time is not None]
    text = f"{len(records)} of {exp.runs} runs, {len(whole)} whole seeds"
    if whole and whole == list(range(len(whole))):
        text += f" (0-{whole[-1]})"
    text += f", {'/'.join(map(str, batches))} batches"
    if len(records) == exp.runs:
        text = "**complete**: " + text
    time_text = f"{hours:.1f} h summed run wall time"
    if cpu:
        time_text += f"; {sum(cpu) / 3600:.1f} CPU-h ({len(cpu)} of {len(records)} runs kept it)"
    return text + f" | {time_text}", len(whole)


GLANCE_HEAD = """\
## At a glance

Final R_ex (mean over the last 1000 batches of a run) per cell; "typical
run" counts the gamma > 0 cells whose final R_ex differs from gamma = 0 by
the two-sided Mann-Whitney U with p_Holm < 0.05 (Holm over the folder's 8
gamma > 0 cells; the statement tests below use their own windows and
families). Runs reaching 1000: the 50-batch moving mean of R_ex (swung up
and balanced). Spearman rho: over the gamma = 0 runs, which learn from R_ex
alone and only log R_in (see "Does the IRF reward what the task rewards?").

| experiment | runs per cell | gamma = 0: final R_ex mean (median), runs reaching 1000 | gamma = 0: Spearman rho of final R_ex and R_in, PI / entropy | gamma > 0 cells: final R_ex means, PI / entropy | typical run with the IRF: lower / higher / no difference (of 8) |
|---|---|---|---|---|---|
"""  # noqa: E501


def _glance(exp: Experiment, folder: Path, aligned: list[dict]) -> str:
    """One row of the at-a-glance table, from the folder's cell table and its
    :func:`irf_alignment.alignment` rows."""
    c = experiments.cells(folder)
    ref = c[c["gamma"] == 0].iloc[0]
    reached = next(iter(ref["n_reached"].values()), None)
    on = c[c["gamma"] > 0]
    means = []
    for irf in ("pi", "entropy"):
        m = on[on["irf"] == irf]["r_ex_final_mean"]
        means.append(f"{m.min():.0f}-{m.max():.0f}" if len(m) else "-")
    rho = {r["irf"]: r["rho"] for r in aligned}
    rhos = " / ".join(f"{rho[i]:+.2f}" if i in rho and not math.isnan(rho[i]) else "-"
                      for i in ("pi", "entropy"))  # fmt: skip
    sig = on["p_holm"] < 0.05
    lower = int((sig & (on["effect_size"] < 0)).sum())
    higher = int((sig & (on["effect_size"] > 0)).sum())
    n = sorted(set(c["n_runs"]))
    per_cell = f"{n[0]}" if len(n) == 1 else f"{n[0]}-{n[-1]}"
    return (
        f"| {exp.title} | {per_cell} | {round(ref['r_ex_final_mean'])} "
        f"({round(ref['r_ex_final_median'])}), {reached} of {ref['n_runs']} | {rhos} | "
        f"{means[0]} / {means[1]} | {lower} / {higher} / {len(on) - lower - higher} |"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=Path, required=True, help="folder holding the sweep folders")
    ap.add_argument("--out", type=Path, default=Path("docs/reproduction.md"))
    ap.add_argument("--img", type=Path, default=Path("docs/img"), help="where the PNGs go")
    args = ap.parse_args()

    rows, sections, glance = [], [], []
    for exp in EXPERIMENTS:
        folder = args.runs / exp.folder
        records = load_records(folder, complete_only=True) if folder.is_dir() else []
        scale = f"{exp.seeds} seeds x 10000 batches, {exp.runs} runs"
        if not records:
            rows.append(f"| {exp.title} | `{exp.command}` | {scale} | not run yet | - |")
            continue
        status, whole = _status(exp, records)
        rows.append(f"| {exp.title} | `{exp.command}` | {scale} | {status} |")
        if whole == 0:  # no cell comparison yet: the status row only
            continue
        aligned = irf_alignment.alignment(records)
        glance.append(_glance(exp, folder, aligned))
        png = args.img / f"{exp.folder.replace('-', '_')}_full.png"
        table = figure_paper.section(folder, png, table=args.out)
        parts, verdicts = paper_statements.analyse(folder)
        verdict_table = paper_statements.verdict_table(verdicts)
        reading = ""
        if exp.folder in READINGS:
            at, text = READINGS[exp.folder]
            stale = (
                f" *(written at {at} whole seeds; the tables below now hold {whole}: "
                "check it against them)*"
                if at != whole
                else f" *(written at {whole} whole seeds)*"
            )
            reading = f"**Reading.**{stale} {text}\n\n"
        controller = exp.folder.split("-")[1]
        heading, applied = "The paper's statements, tested", ""
        if controller != "B":
            heading = f"The paper's controller-B statements, tested on controller {controller}"
            applied = (
                f" Here they are applied to controller {controller}: whether the finding "
                "carries over. Of controllers A, C and D the paper says only, in its "
                'Discussion, that three of the four "were less successful" and that "for all '
                'controllers a minor and not significant improvement is observable".'
            )
        sections.append(
            f"## {exp.title}\n\nFolder `{folder}`; command `{exp.command}` (a folder "
            "written seed-major holds whole seeds while it grows).\n\n"
            f"{reading}### {heading}\n\n{STATEMENTS_INTRO}{applied}\n\n"
            f"{verdict_table}\n\n"
            + "\n\n".join(parts)
            + f"\n\n### Does the IRF reward what the task rewards?\n\n{ALIGNMENT_INTRO}\n\n"
            + irf_alignment.table(aligned)
            + f"\n\n### Cell table and figure\n\n{table}"
        )
    learners = args.runs / "learners-10000"
    n_learn = len(load_records(learners, complete_only=True)) if learners.is_dir() else 0
    rows.append(
        "| learner sensitivity (PGPE, PGPE + ClipUp, CMA-ES) | "
        "`python benchmarks/sweep_learners.py --seeds 20 --batches 10000 --out DIR` | "
        "(not in the paper) | "
        f"{n_learn} of 180 runs at 10000 batches ([learners.md](learners.md)) | ~13 s CPU per run |"
    )
    dec_runs = []
    for angle in ("wrapped", "unwrapped"):
        folder = args.runs / f"cartpole-B-decaying-{angle}"
        dec_runs += load_records(folder, complete_only=True) if folder.is_dir() else []
    cpu = [r.cpu_time for r in dec_runs if r.cpu_time is not None]
    rows.append(
        "| decaying combination factor, controller B, both angle inputs (the paper's "
        "Discussion's proposal) | `infomotiv sweep benchmarks/sweeps/cartpole-B-decaying.toml "
        "[--task-param angle_input=unwrapped] --out DIR` | (not in the paper) | "
        f"{len(dec_runs)} runs, {len({r.config['seed'] for r in dec_runs})} seeds x 10000 "
        "batches, 5 per seed and angle input ([decaying.md](decaying.md)) | "
        + (f"{sum(cpu) / 3600:.1f} CPU-h |" if cpu else "- |")
    )
    notes = (
        "\nThe full-scale folders live outside the repository (several hundred MB); the "
        "sections below state how many seeds and batches they held when this page was "
        "written. The time column sums the runs' wall times as recorded, on a 2-core "
        "machine shared by several jobs (a 10000-batch cart-pole run takes 13-15 s on an "
        "idle core, up to ~100 s under load), so it overstates the CPU time.\n\n"
    )
    at_a_glance = GLANCE_HEAD + "\n".join(glance) + "\n\n" + SUMMARY if glance else ""
    page = HEAD + "\n".join(rows) + "\n" + STATIC_ROWS + notes + at_a_glance + "\n\n".join(sections)
    write_text(args.out, page)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
