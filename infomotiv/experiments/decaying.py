r"""Beyond the paper: does a decaying combination factor remove the IRF's cost?

Zahedi, Martius & Ay (2013), Discussion: "the results of our present paper
reveal a disadvantage of this approach in the asymptotic limit, and therefore,
suggest [...] to pursue a strategy with a decaying combination factor". Tested
on controller B with the ``decaying`` combiner,

.. math:: R = R_{ex} + \gamma_n T \max R_{ex} R_{in},
   \quad \gamma_n = \gamma \max(0, 1 - n / N),

N = ``zero_at`` (``benchmarks/sweeps/cartpole-B-decaying.toml``: 5000, the IRF
for the first half of a 10000-batch run, R_ex alone after it), against the
paper's constant factor (a folder of the same seeds) and against gamma = 0.

Per IRF and gamma (:func:`analyse`): each run's mean R_ex over batches 1-N
(the IRF phase), over N+1 to the end (R_ex alone) and over the last 10 % (the
final R_ex of the cell tables); the mean over runs, how many runs reach 1000
(the 50-batch moving mean of R_ex: swung up and balanced), and the two-sided
Mann-Whitney U p-value with Cliff's delta (the typical run) of decaying
against constant and against gamma = 0, Holm-adjusted over the cells of one
folder, comparison and window. :func:`table` and :func:`figure` draw them;
``benchmarks/decaying_gamma.py`` writes docs/decaying.md with them.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Callable
from pathlib import Path

import numpy as np

from .._io import atomic_write
from .plot import moving_mean
from .results import Record, cliffs_delta, final_mean, first_reach, holm, load_records
from .statements import mwu

__all__ = ["analyse", "by_cell", "zero_at", "windows", "compare", "table", "figure",
           "mean_curve", "THRESHOLD", "IRFS"]  # fmt: skip

ANGLES = ("wrapped", "unwrapped")
IRFS = ("pi", "entropy")
THRESHOLD = 1000.0  # the cart-pole's "swung up and balanced" (docs/cartpole.md)
REACH_WINDOW = 50
SMOOTH = 100
SWEEP = "benchmarks/sweeps/cartpole-B-decaying.toml"


def by_cell(records: list[Record], seeds: set[int] | None = None) -> dict:
    """(irf, gamma) -> {seed: R_ex} of complete runs; a shared gamma = 0 run under each IRF."""
    cells: dict[tuple[str, float], dict[int, np.ndarray]] = defaultdict(dict)
    for rec in records:
        seed = int(rec.config["seed"])
        if rec.complete and (seeds is None or seed in seeds):
            for irf in rec.irfs:
                cells[(irf, float(rec.config["gamma"]))][seed] = rec.r_ex
    return cells


def zero_at(records: list[Record]) -> int:
    """The decaying combiner's N, the same for every run of the folder."""
    ns = {(r.config.get("combiner_params") or {}).get("zero_at") for r in records}
    if len(ns) != 1 or None in ns:
        raise ValueError(
            f"expected one linear decay (zero_at) in the folder, got {sorted(ns, key=str)}"
        )
    return int(ns.pop())


def windows(n: int, batches: int) -> dict[str, Callable[[np.ndarray], float]]:
    """Window name -> a run's score: its mean R_ex over batches 1-n, over n+1 to the
    end, and the cell tables' final R_ex (:func:`final_mean`)."""
    if not 0 < n < batches:
        raise ValueError(f"the factor must reach 0 inside the run: zero_at {n}, {batches} batches")
    return {f"batches 1-{n} (IRF on)": lambda y: float(y[:n].mean()),
            f"batches {n + 1}-{batches} (R_ex alone)": lambda y: float(y[n:].mean()),
            "final (last 10 %)": final_mean}  # fmt: skip


def compare(dec: dict, const: dict, zero: dict, window: Callable[[np.ndarray], float]) -> dict:
    """The window's statistics of one cell: decaying vs constant and vs gamma = 0, and
    constant vs gamma = 0 (on these seeds)."""

    def score(runs: dict) -> np.ndarray:
        return np.array([window(runs[s]) for s in sorted(runs)])

    d, c, z = score(dec), score(const), score(zero)
    row = {"n": (d.size, c.size), "mean": (d.mean(), c.mean(), z.mean())}
    for key, x, y in (("const", d, c), ("zero", d, z), ("czero", c, z)):
        if x.size and y.size:
            row.update({f"p_{key}": mwu(x, y), f"delta_{key}": cliffs_delta(x, y)})
    return row


def analyse(folder: str | Path, const_dir: str | Path | None, angle: str = "") -> dict | None:
    """Every statistic of one decaying-factor folder against the constant-factor
    folder ``const_dir`` (its runs of the same seeds; None or absent: none);
    None if ``folder`` holds no complete run. ``angle`` names the angle input."""
    folder = Path(folder)
    if not folder.is_dir():
        return None
    recs = load_records(folder, complete_only=True)
    if not recs:
        return None
    n, batches = zero_at(recs), len(recs[0].r_ex)
    dec = by_cell(recs)
    seeds = {s for cell in dec.values() for s in cell}
    const = {}
    if const_dir is not None and Path(const_dir).is_dir():
        const = by_cell(load_records(const_dir, complete_only=True), seeds)
    lengths = {len(y) for cell in (*dec.values(), *const.values()) for y in cell.values()}
    if lengths != {batches}:
        raise ValueError(
            f"runs of different lengths in {folder} and {const_dir}: {sorted(lengths)}"
        )
    gammas = sorted({g for _, g in dec if g > 0})
    zero = {irf: dec.get((irf, 0.0), {}) for irf in IRFS}
    rows: dict[str, list[dict]] = {}
    for name, window in windows(n, batches).items():
        rows[name] = []
        for irf in IRFS:
            for g in gammas:
                r = compare(dec.get((irf, g), {}), const.get((irf, g), {}), zero[irf], window)
                rows[name].append({"irf": irf, "gamma": g, **r})
        for key in ("p_const", "p_zero", "p_czero"):
            tested = [r for r in rows[name] if key in r]
            for r, ph in zip(tested, holm([r[key] for r in tested]), strict=True):
                r[key + "_holm"] = float(ph)
    reach = {}
    for irf in IRFS:
        reach[(irf, 0.0)] = (_n_reached(zero[irf]), len(zero[irf]))
        for g in gammas:
            reach[(irf, g)] = (_n_reached(dec.get((irf, g), {})),
                               _n_reached(const.get((irf, g), {})))  # fmt: skip
    # a decaying factor from gamma = 0 is the constant 0: the same runs, bit for bit
    const0 = const.get((IRFS[0], 0.0), {})
    same = sum(s in const0 and np.array_equal(y, const0[s]) for s, y in zero[IRFS[0]].items())
    return {"angle": angle, "folder": folder, "n": n, "batches": batches, "seeds": seeds,
            "gammas": gammas, "rows": rows, "reach": reach, "dec": dec, "const": const,
            "zero": zero, "same_gamma0": (same, len(zero[IRFS[0]]))}  # fmt: skip


def _n_reached(runs: dict) -> int:
    return sum(math.isfinite(first_reach(y, THRESHOLD, REACH_WINDOW)) for y in runs.values())


def _p(r: dict, key: str) -> str:
    if "p_" + key not in r:
        return "-"
    return f"{r['delta_' + key]:+.2f} ({r['p_' + key + '_holm']:.2g})"


def table(a: dict) -> str:
    """The markdown tables of one angle input."""
    out = []
    for name, rows in a["rows"].items():
        out += [f"**{name}**", "",
                "| IRF | gamma | runs (decaying / constant) | mean R_ex: decaying | constant "
                "| gamma = 0 | decaying vs constant | decaying vs gamma = 0 "
                "| constant vs gamma = 0 |",
                "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]  # fmt: skip
        for r in rows:
            out.append(f"| {r['irf']} | {100 * r['gamma']:g} % | {r['n'][0]} / {r['n'][1]} | "
                       f"{r['mean'][0]:.0f} | {r['mean'][1]:.0f} | {r['mean'][2]:.0f} | "
                       f"{_p(r, 'const')} | {_p(r, 'zero')} | {_p(r, 'czero')} |")  # fmt: skip
        out.append("")
    out += ["**runs reaching 1000** (the 50-batch moving mean of R_ex)", "",
            "| IRF | gamma = 0 | " + " | ".join(f"{100 * g:g} %: decaying / constant"
                                             for g in a["gammas"]) + " |",
            "|---|---:|" + "---:|" * len(a["gammas"])]  # fmt: skip
    for irf in IRFS:
        k, m = a["reach"][(irf, 0.0)]
        cells = " | ".join("{} / {}".format(*a["reach"][(irf, g)]) for g in a["gammas"])
        out.append(f"| {irf} | {k} of {m} | {cells} |")
    return "\n".join(out)


def figure(analyses: list[dict], png: Path) -> None:
    """Mean R_ex over runs per IRF and angle input: gamma = 0, constant and decaying."""
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(analyses), len(IRFS), figsize=(11, 3.6 * len(analyses)),
                             sharex=True, squeeze=False)  # fmt: skip
    colours = plt.get_cmap("viridis")(np.linspace(0.15, 0.85, max(1, len(analyses[0]["gammas"]))))
    for row, a in zip(axes, analyses, strict=True):
        for ax, irf in zip(row, IRFS, strict=True):
            if a["zero"][irf]:
                ax.plot(mean_curve(a["zero"][irf]), color="black", lw=1.2,
                        label=f"gamma = 0 ({len(a['zero'][irf])} runs)")  # fmt: skip
            for colour, g in zip(colours, a["gammas"], strict=False):
                if a["const"].get((irf, g)):
                    ax.plot(mean_curve(a["const"][(irf, g)]), color=colour, lw=1, ls="--",
                            label=f"{100 * g:g} % constant")  # fmt: skip
                if a["dec"].get((irf, g)):
                    ax.plot(mean_curve(a["dec"][(irf, g)]), color=colour, lw=1.4,
                            label=f"{100 * g:g} % decaying")  # fmt: skip
            ax.axvline(a["n"], color="grey", lw=0.8, ls=":")
            ax.set_title(f"controller B, {a['angle']} angle input, IRF {irf}", fontsize=10)
            ax.set_ylabel("R_ex")
            ax.legend(fontsize=7, loc="upper left")
    for ax in axes[-1]:
        ax.set_xlabel("batch")
    fig.suptitle(f"Mean R_ex over runs (seeds {_seed_range(analyses[0]['seeds'])}), "
                 f"{SMOOTH}-batch moving mean; dotted: the decaying factor reaches 0",
                 fontsize=10)  # fmt: skip
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    plt.close(fig)
    atomic_write(png, lambda f: f.write(buf.getvalue()))


def mean_curve(runs: dict) -> np.ndarray:
    """Mean R_ex over the runs ({seed: R_ex}), as a SMOOTH-batch moving mean."""
    return moving_mean(np.mean([runs[s] for s in sorted(runs)], axis=0), SMOOTH)


def _seed_range(seeds: set[int]) -> str:
    s = sorted(seeds)
    return f"{s[0]}-{s[-1]}" if s == list(range(s[0], s[-1] + 1)) else ", ".join(map(str, s))
