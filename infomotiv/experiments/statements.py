r"""The paper's statements as data, and their tests on a results folder.

The statements of Zahedi, Martius & Ay (2013) are package data, one TOML file
per task in ``infomotiv/experiments/paper/statements/`` (:func:`load_statements`);
a folder whose runs are of a file's ``task`` gets its statements
(:func:`analyse`). Three kinds of statement:

* ``"difference"`` (the cart-pole's "gamma > 0 speeds up the learning"): a
  run's score is its mean R_ex over a window; each named gamma > 0 cell of the
  statement's IRF against gamma = 0, for the typical run (two-sided
  Mann-Whitney U, Cliff's delta) and for the mean the paper plotted (two-sided
  permutation test of the difference of means, 9999 resamples, seeded), each
  Holm-adjusted over the file's ``family`` of gamma > 0 cells of that IRF and
  window. Verdict: "supported" where every named cell differs in the stated
  direction with p_Holm < 0.05, "not supported" where none does, "partly
  supported" otherwise (and in how many the opposite holds).
* ``"equivalence"`` (hexapod locomotion's "neither PI nor entropy changes the
  outcome"): per cell the difference of mean final R_ex to gamma = 0 with its
  95 % Welch interval,

  .. math:: \bar x - \bar y \pm t_{0.975, \nu}\sqrt{s_x^2/n_x + s_y^2/n_y},
     \quad \nu = \frac{(s_x^2/n_x + s_y^2/n_y)^2}{\frac{(s_x^2/n_x)^2}{n_x-1}
     + \frac{(s_y^2/n_y)^2}{n_y-1}}

  (Welch 1947), also as a share of the gamma = 0 mean. Verdict: "supported"
  (equivalent within the margin) where every interval lies within
  ``margin * |mean_0|``, "not supported" where an interval excludes 0,
  "undecided" otherwise; next to it the Mann-Whitney verdict (Holm).
* ``"batches_to"`` (self-rescue's "gamma = 1 % reaches R_ex = 5 in fewer
  batches"): a run's first batch whose trailing moving mean of R_ex reaches the
  threshold (:func:`~.results.first_reach`), censored at its last batch where it
  never does; the log-rank p-value of the cell tables (``p_logrank``, where
  :func:`~.results.cells` provides it) and the two-sided Mann-Whitney U with a
  censored run ranked after every one that reached it, Holm-adjusted over the
  statement's cells.
"""

from __future__ import annotations

import math
import sys
from collections import Counter, defaultdict
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

from .results import (
    Record,
    bootstrap_ci,
    cliffs_delta,
    final_mean,
    first_reach,
    holm,
    median_inf,
)

__all__ = [
    "Statement", "StatementSet", "StatementError", "load_statements", "read_statements",
    "statement_sets", "applies", "analyse", "Analysis", "mwu", "mean_permutation_p",
    "welch_ci", "verdict_table", "KINDS",
]  # fmt: skip

KINDS = ("difference", "equivalence", "batches_to")
_DIRECTIONS = {"difference": ("higher", "lower"), "equivalence": (None,),
               "batches_to": ("fewer", "more")}  # fmt: skip
ALPHA = 0.05


class StatementError(ValueError):
    """A statements file that cannot be used; the message names the file and the key."""


@dataclass(frozen=True)
class Statement:
    """One of the paper's statements (see the module docstring for ``kind``)."""

    id: str
    text: str
    kind: str
    irfs: tuple[str, ...]
    gammas: tuple[float, ...]
    window: str = "final"
    direction: str | None = None
    quote: str = ""
    when: Mapping[str, Any] = field(default_factory=dict)
    margin: float | None = None
    threshold: float | None = None
    paper: Mapping[float, float] = field(default_factory=dict)


@dataclass(frozen=True)
class StatementSet:
    """The statements of one task, with the windows and texts they share."""

    source: str
    task: str
    said_of: str
    statements: tuple[Statement, ...]
    windows: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    family: tuple[float, ...] = ()
    said_of_params: Mapping[str, Any] = field(default_factory=dict)
    intro: str = ""
    applied: str = ""
    alignment: Mapping[str, Any] | None = None


def _floats(value: Any, where: str) -> tuple[float, ...]:
    values = value if isinstance(value, list) else [value]
    if not values or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                             for v in values):  # fmt: skip
        raise StatementError(f"{where}: expected a number or a list of numbers, got {value!r}")
    return tuple(float(v) for v in values)


def _statement(doc: Mapping[str, Any], where: str, windows: Mapping[str, Any]) -> Statement:
    known = {"id", "text", "kind", "irf", "gammas", "window", "direction", "quote", "when",
             "margin", "threshold", "paper"}  # fmt: skip
    unknown = sorted(set(doc) - known)
    if unknown:
        raise StatementError(f"{where}: unknown key(s) {unknown}; known: {sorted(known)}")
    for key in ("id", "text", "kind", "irf", "gammas"):
        if key not in doc:
            raise StatementError(f"{where}: missing key {key!r}")
    kind = doc["kind"]
    if kind not in KINDS:
        raise StatementError(f"{where}: kind must be one of {list(KINDS)}, got {kind!r}")
    irfs = doc["irf"] if isinstance(doc["irf"], list) else [doc["irf"]]
    if not irfs or not all(isinstance(i, str) for i in irfs):
        raise StatementError(f"{where}: irf must be a name or a list of names, got {doc['irf']!r}")
    gammas = _floats(doc["gammas"], f"{where}: gammas")
    if any(g <= 0 for g in gammas):
        raise StatementError(f"{where}: gammas are the gamma > 0 cells tested, got {gammas}")
    direction = doc.get("direction")
    if direction not in _DIRECTIONS[kind]:
        raise StatementError(f"{where}: direction of a {kind!r} statement must be one of "
                             f"{list(_DIRECTIONS[kind])}, got {direction!r}")  # fmt: skip
    window = doc.get("window", "final")
    if kind != "batches_to" and window not in windows:
        raise StatementError(f"{where}: window {window!r} is not in [windows] "
                             f"({sorted(windows)})")  # fmt: skip
    margin = doc.get("margin")
    if kind == "equivalence":
        if not isinstance(margin, (int, float)) or isinstance(margin, bool) or margin <= 0:
            raise StatementError(f"{where}: an equivalence statement needs margin > 0 "
                                 f"(a share of the gamma = 0 mean), got {margin!r}")  # fmt: skip
        margin = float(margin)
    threshold = doc.get("threshold")
    if kind == "batches_to":
        threshold = _floats(threshold, f"{where}: threshold")[0] if threshold is not None else None
        if threshold is None or not math.isfinite(threshold):
            raise StatementError(f"{where}: a batches_to statement needs a finite threshold")
    paper = doc.get("paper", {})
    if not isinstance(paper, dict):
        raise StatementError(f"{where}: paper must be a table gamma -> number, got {paper!r}")
    try:
        paper_f = {float(k): float(v) for k, v in paper.items()}
    except (TypeError, ValueError):
        raise StatementError(f"{where}: paper must map gamma to a number, got {paper!r}") from None
    when = doc.get("when", {})
    if not isinstance(when, dict):
        raise StatementError(f"{where}: when must be a table of task parameters, got {when!r}")
    return Statement(id=str(doc["id"]), text=str(doc["text"]), kind=kind, irfs=tuple(irfs),
                     gammas=gammas, window=window, direction=direction,
                     quote=str(doc.get("quote", "")), when=dict(when), margin=margin,
                     threshold=threshold, paper=paper_f)  # fmt: skip


def read_statements(text: str, source: str = "<string>") -> StatementSet:
    """Parse a statements file's TOML text (the format of the shipped files)."""
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise StatementError(f"{source}: not valid TOML: {exc}") from None
    known = {"task", "said_of", "said_of_params", "applied", "intro", "family", "windows",
             "statement", "alignment"}  # fmt: skip
    unknown = sorted(set(doc) - known)
    if unknown:
        raise StatementError(f"{source}: unknown key(s) {unknown}; known: {sorted(known)}")
    if not isinstance(doc.get("task"), str):
        raise StatementError(f"{source}: missing key 'task' (the task the statements are of)")
    windows = doc.get("windows", {})
    for name, w in windows.items():
        if w.get("final") is True:
            continue
        start, stop = w.get("start"), w.get("stop")
        if not (isinstance(start, (int, float)) and isinstance(stop, (int, float))
                and 0.0 <= start < stop <= 1.0):  # fmt: skip
            raise StatementError(
                f"{source}: windows.{name} needs 0 <= start < stop <= 1 "
                f"(fractions of the batches) or final = true, got {w}"
            )
    raw = doc.get("statement", [])
    if not raw:
        raise StatementError(f"{source}: no [[statement]]")
    statements = tuple(_statement(s, f"{source}: statement {i}", windows)
                       for i, s in enumerate(raw))  # fmt: skip
    ids = [s.id for s in statements]
    if len(set(ids)) != len(ids):
        raise StatementError(f"{source}: statement ids repeat: {ids}")
    family = _floats(doc["family"], f"{source}: family") if "family" in doc else ()
    return StatementSet(source=source, task=doc["task"], said_of=str(doc.get("said_of", "")),
                        statements=statements, windows=windows, family=family,
                        said_of_params=dict(doc.get("said_of_params", {})),
                        intro=str(doc.get("intro", "")), applied=str(doc.get("applied", "")),
                        alignment=doc.get("alignment"))  # fmt: skip


def load_statements(source: str | Path) -> StatementSet:
    """A statements file: a path, or ``"paper:NAME"`` for a shipped one."""
    if isinstance(source, str) and source.startswith("paper:"):
        name = source[len("paper:") :]
        root = resources.files(__package__).joinpath("paper", "statements")
        path = root.joinpath(f"{name}.toml")
        if not path.is_file():
            known = sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".toml"))
            raise StatementError(f"no shipped statements {source!r}; known: {known}")
        return read_statements(path.read_text(encoding="utf-8"), source)
    path = Path(source)
    if not path.is_file():
        raise StatementError(f"no statements file {path}")
    return read_statements(path.read_text(encoding="utf-8"), str(path))


def statement_sets() -> list[StatementSet]:
    """Every shipped statements file (``paper/statements/*.toml``), by name."""
    root = resources.files(__package__).joinpath("paper", "statements")
    names = sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".toml"))
    return [load_statements(f"paper:{n}") for n in names]


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return math.isclose(float(a), float(b), rel_tol=1e-12, abs_tol=1e-12)
    return a == b


def applies(sset: StatementSet, records: Sequence[Record]) -> bool:
    """Whether the runs are of the statements' task (all of them)."""
    tasks = {r.config.get("task") for r in records}
    return tasks == {sset.task}


def _params(records: Sequence[Record]) -> dict[str, Any]:
    """The task parameters every run shares."""
    dicts = [r.config.get("task_params") or {} for r in records]
    if not dicts:
        return {}
    return {k: v for k, v in dicts[0].items() if all(k in d and _same(d[k], v) for d in dicts)}


def _matches(when: Mapping[str, Any], params: Mapping[str, Any]) -> bool:
    return all(k in params and _same(params[k], v) for k, v in when.items())


# -- the tests --------------------------------------------------------------------


def mwu(x: Sequence[float], y: Sequence[float]) -> float:
    """Two-sided Mann-Whitney U p-value (1.0 where every value is tied); inf allowed."""
    from scipy.stats import mannwhitneyu

    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if x.size == 0 or y.size == 0:
        return math.nan
    if np.unique(np.concatenate([x, y])).size == 1:
        return 1.0
    if not (np.isfinite(x).all() and np.isfinite(y).all()):
        # ranks only: +inf (never reached) ranks after every finite value
        both = np.concatenate([x, y])
        finite = both[np.isfinite(both)]
        top = (finite.max() if finite.size else 0.0) + 1.0
        x, y = np.where(np.isinf(x), top, x), np.where(np.isinf(y), top, y)
    return float(mannwhitneyu(x, y, alternative="two-sided").pvalue)


def mean_permutation_p(x: Sequence[float], y: Sequence[float], seed: int = 0,
                       n_resamples: int = 9999) -> float:  # fmt: skip
    """Two-sided permutation p-value of mean(x) - mean(y) (scipy's permutation_test,
    ``n_resamples`` seeded resamples; exact where fewer splits exist)."""
    from scipy.stats import permutation_test

    def diff(a: np.ndarray, b: np.ndarray, axis: int) -> np.ndarray:
        return np.mean(a, axis=axis) - np.mean(b, axis=axis)

    res = permutation_test((np.asarray(x, float), np.asarray(y, float)), diff, vectorized=True,
                           n_resamples=n_resamples, alternative="two-sided",
                           random_state=seed)  # fmt: skip
    return float(res.pvalue)


def welch_ci(x: Sequence[float], y: Sequence[float], level: float = 0.95) -> tuple[float, float]:
    """Welch's interval of mean(x) - mean(y) (module docstring); NaN for n < 2."""
    from scipy.stats import t as student_t

    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if x.size < 2 or y.size < 2:
        return (math.nan, math.nan)
    vx, vy = x.var(ddof=1) / x.size, y.var(ddof=1) / y.size
    d = float(x.mean() - y.mean())
    se = math.sqrt(vx + vy)
    if se == 0:
        return (d, d)
    nu = (vx + vy) ** 2 / (vx**2 / (x.size - 1) + vy**2 / (y.size - 1))
    h = float(student_t.ppf(0.5 + level / 2, nu)) * se
    return (d - h, d + h)


# -- grouping and windows ---------------------------------------------------------


def _groups(records: Sequence[Record]) -> dict[tuple[str, float], list[Record]]:
    """(irf, gamma) -> complete runs; a shared gamma = 0 run under each IRF it logs;
    a run with the same seed and bit-identical R_ex as one in the cell counts once."""
    groups: dict[tuple[str, float], list[Record]] = defaultdict(list)
    for rec in records:
        if not rec.complete:
            continue
        for irf in rec.irfs:
            cell = groups[(irf, float(rec.config["gamma"]))]
            if not any(r.config.get("seed") == rec.config.get("seed")
                       and np.array_equal(r.r_ex, rec.r_ex) for r in cell):  # fmt: skip
                cell.append(rec)
    return dict(groups)


def _window(spec: Mapping[str, Any], final_window: float) -> Callable[[np.ndarray], float]:
    """A run's score over the window: its mean R_ex there."""
    if spec.get("final") is True:
        return lambda y: final_mean(y, final_window)
    start, stop = float(spec["start"]), float(spec["stop"])

    def score(y: np.ndarray) -> float:
        n = len(y)
        return float(np.mean(y[round(start * n) : round(stop * n)]))

    return score


def _window_label(spec: Mapping[str, Any], batches: int, final_window: float) -> str:
    if spec.get("final") is True:
        n = max(1, int(math.ceil(final_window * batches - 1e-9)))
        return f"final: batches {batches - n + 1}-{batches}"
    lo, hi = round(float(spec["start"]) * batches), round(float(spec["stop"]) * batches)
    return f"batches {lo + 1}-{hi}"


# -- analysis ---------------------------------------------------------------------


@dataclass
class Analysis:
    """The statements tested on one folder.

    ``verdicts``: per statement, a dict with id, text, kind and two verdicts
    (``verdicts[i]["columns"]``: (column title, verdict) pairs); ``tables``:
    (title, markdown table) per window / statement; ``scale``: one line.
    """

    sset: StatementSet
    applied_to: str | None
    scale: str
    verdicts: list[dict[str, Any]]
    tables: list[tuple[str, str]]
    rows: dict[str, Any]


def _p(v: float) -> str:
    return "-" if v is None or not math.isfinite(v) else f"{v:.2g}"


def _difference_rows(groups, irf: str, family: Sequence[float], score) -> list[dict]:
    """Cells of one IRF and window: mean with bootstrap CI; against gamma = 0 the
    Mann-Whitney p, Cliff's delta and the permutation p of the means, Holm over the
    family's cells present."""
    ref = np.array([score(r.r_ex) for r in groups[(irf, 0.0)]])
    rows = [{"gamma": 0.0, "n": ref.size, "mean": float(ref.mean()), "ci": bootstrap_ci(ref)}]
    for k, g in enumerate(family):
        x = np.array([score(r.r_ex) for r in groups.get((irf, g), [])])
        if x.size == 0:
            continue
        rows.append({"gamma": g, "n": x.size, "mean": float(x.mean()), "ci": bootstrap_ci(x),
                     "p": mwu(x, ref), "delta": cliffs_delta(x, ref),
                     "p_mean": mean_permutation_p(x, ref, seed=k),
                     "d_mean": float(x.mean() - ref.mean())})  # fmt: skip
    tested = [r for r in rows if "p" in r]
    for key in ("p", "p_mean"):
        if tested:
            for r, ph in zip(tested, holm([r[key] for r in tested]), strict=True):
                r[key + "_holm"] = float(ph)
    return rows


def _verdict(rows: list[dict], gammas: Sequence[float], sign: int, on: str) -> str:
    """Supported if every named cell differs in direction ``sign`` with p_Holm < 0.05;
    also says in how many named cells the opposite holds at that level."""
    named = [r for r in rows if any(_same(r["gamma"], g) for g in gammas)]
    if len(named) < len(gammas):
        return "not yet testable (cells missing)"
    d, p = {"ranks": ("delta", "p_holm"), "means": ("d_mean", "p_mean_holm")}[on]
    hits = [np.sign(r[d]) == sign and r[p] < ALPHA for r in named]
    opposite = sum(np.sign(r[d]) == -sign and r[p] < ALPHA for r in named)
    verdict = "supported" if all(hits) else "partly supported" if any(hits) else "not supported"
    if opposite:
        side = "lower" if sign > 0 else "higher"
        verdict += f"; significantly {side} than gamma = 0 in {opposite} of {len(named)}"
    return verdict


def _difference_table(rows: list[dict]) -> str:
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


def _equivalence(st: Statement, groups, score) -> tuple[list[dict], dict]:
    rows = []
    for irf in st.irfs:
        if (irf, 0.0) not in groups:
            continue
        ref = np.array([score(r.r_ex) for r in groups[(irf, 0.0)]])
        for g in st.gammas:
            x = np.array([score(r.r_ex) for r in groups.get((irf, g), [])])
            if x.size == 0:
                continue
            lo, hi = welch_ci(x, ref)
            m0 = float(ref.mean())

            def share(v: float, m0: float = m0) -> float:
                return v / abs(m0) if m0 != 0 else math.nan

            rows.append({"irf": irf, "gamma": g, "n": x.size, "n0": ref.size, "mean0": m0,
                         "mean": float(x.mean()), "d": float(x.mean() - m0), "ci": (lo, hi),
                         "share": share(float(x.mean() - m0)), "share_ci": (share(lo), share(hi)),
                         "p": mwu(x, ref), "delta": cliffs_delta(x, ref)})  # fmt: skip
    if rows:
        for r, ph in zip(rows, holm([r["p"] for r in rows]), strict=True):
            r["p_holm"] = float(ph)
    expected = len(st.irfs) * len(st.gammas)
    if len(rows) < expected:
        v = "not yet testable (cells missing)"
        return rows, {"ranks": v, "means": v}
    m = st.margin
    outside = sum(not (-m <= r["share_ci"][0] and r["share_ci"][1] <= m) for r in rows)
    excludes0 = sum(r["ci"][0] > 0 or r["ci"][1] < 0 for r in rows)
    nan = any(not math.isfinite(r["share_ci"][0]) for r in rows)
    if nan:
        means = "not testable (gamma = 0 mean is 0, or a cell has < 2 runs)"
    elif excludes0:
        means = f"not supported: the interval excludes 0 in {excludes0} of {len(rows)}"
    elif outside:
        means = (f"undecided: no cell differs, but {outside} of {len(rows)} intervals reach "
                 f"beyond +-{100 * m:g} %")  # fmt: skip
    else:
        means = f"supported: every interval within +-{100 * m:g} % of the gamma = 0 mean"
    lower = sum(r["p_holm"] < ALPHA and r["delta"] < 0 for r in rows)
    higher = sum(r["p_holm"] < ALPHA and r["delta"] > 0 for r in rows)
    if lower or higher:
        ranks = (f"not supported: differs from gamma = 0 in {lower + higher} of {len(rows)} "
                 f"(lower in {lower}, higher in {higher})")  # fmt: skip
    else:
        ranks = f"no cell differs from gamma = 0 (of {len(rows)}; no evidence of equivalence)"
    return rows, {"ranks": ranks, "means": means}


def _equivalence_table(rows: list[dict], margin: float) -> str:
    out = ["| IRF | gamma | runs | final R_ex (gamma = 0) | difference [95% CI] "
           "| as a share of the gamma = 0 mean [95% CI] | within +-" + f"{100 * margin:g} % "
           "| p vs 0 | p Holm | Cliff's delta |",
           "|---|---:|---:|---|---|---|---|---:|---:|---:|"]  # fmt: skip
    for r in rows:
        lo, hi = r["ci"]
        slo, shi = r["share_ci"]
        inside = "yes" if -margin <= slo and shi <= margin else "no"
        out.append(f"| {r['irf']} | {100 * r['gamma']:g} % | {r['n']} | {r['mean']:.3g} "
                   f"({r['mean0']:.3g}) | {r['d']:+.3g} [{lo:+.3g}, {hi:+.3g}] | "
                   f"{100 * r['share']:+.1f} % [{100 * slo:+.1f}, {100 * shi:+.1f}] | {inside} "
                   f"| {_p(r['p'])} | {_p(r['p_holm'])} | {r['delta']:+.2f} |")  # fmt: skip
    return "\n".join(out)


def _logrank_of(cells_df: Any, irf: str, gamma: float, threshold: float) -> float:
    """The cell tables' log-rank p of (irf, gamma) at ``threshold``, NaN if absent."""
    if cells_df is None or "p_logrank" not in getattr(cells_df, "columns", ()):
        return math.nan
    for row in cells_df.to_dict("records"):
        if row.get("irf") == irf and _same(row.get("gamma"), gamma):
            p = row["p_logrank"]
            if isinstance(p, Mapping):
                p = next((v for k, v in p.items() if _same(float(k), threshold)), math.nan)
            try:
                return float(p) if p is not None else math.nan
            except (TypeError, ValueError):
                return math.nan
    return math.nan


def _batches_to(st: Statement, groups, smooth: int, cells_df: Any) -> tuple[list[dict], dict]:
    irf, t = st.irfs[0], float(st.threshold)
    rows = []
    if (irf, 0.0) not in groups:
        v = "not yet testable (no gamma = 0 cell)"
        return rows, {"ranks": v, "means": v}

    def firsts(runs: list[Record]) -> np.ndarray:
        return np.array([first_reach(r.r_ex, t, smooth) for r in runs])

    ref = firsts(groups[(irf, 0.0)])
    last0 = [len(r.r_ex) for r in groups[(irf, 0.0)]]
    rows.append({"gamma": 0.0, "n": ref.size, "n_reached": int(np.isfinite(ref).sum()),
                 "median": float(median_inf(ref)), "paper": st.paper.get(0.0, math.nan),
                 "last": max(last0)})  # fmt: skip
    for g in st.gammas:
        runs = groups.get((irf, g), [])
        if not runs:
            continue
        x = firsts(runs)
        rows.append({"gamma": g, "n": x.size, "n_reached": int(np.isfinite(x).sum()),
                     "median": float(median_inf(x)), "paper": st.paper.get(g, math.nan),
                     "last": max(len(r.r_ex) for r in runs),
                     "p": mwu(x, ref), "delta": _delta_inf(x, ref),
                     "p_logrank": _logrank_of(cells_df, irf, g, t)})  # fmt: skip
    tested = rows[1:]
    if len(tested) < len(st.gammas):
        v = "not yet testable (cells missing)"
        return rows, {"ranks": v, "means": v}
    for key in ("p", "p_logrank"):
        ps = [r[key] for r in tested]
        if all(math.isfinite(p) for p in ps):
            for r, ph in zip(tested, holm(ps), strict=True):
                r[key + "_holm"] = float(ph)
    sign = -1 if st.direction == "fewer" else +1

    def verdict(key: str) -> str:
        if not all(key + "_holm" in r for r in tested):
            return "- (no log-rank p in the cell tables)"
        hits = [np.sign(r["delta"]) == sign and r[key + "_holm"] < ALPHA for r in tested]
        opposite = sum(np.sign(r["delta"]) == -sign and r[key + "_holm"] < ALPHA for r in tested)
        v = "supported" if all(hits) else "partly supported" if any(hits) else "not supported"
        if opposite:
            side = "more" if sign < 0 else "fewer"
            v += f"; significantly {side} batches than gamma = 0 in {opposite} of {len(tested)}"
        return v

    return rows, {"ranks": verdict("p"), "means": verdict("p_logrank")}


def _delta_inf(x: np.ndarray, y: np.ndarray) -> float:
    """Cliff's delta of values that may be +inf (ranks only)."""
    both = np.concatenate([x, y])
    finite = both[np.isfinite(both)]
    top = (finite.max() if finite.size else 0.0) + 1.0
    return cliffs_delta(np.where(np.isinf(x), top, x), np.where(np.isinf(y), top, y))


def _batches_table(rows: list[dict], threshold: float) -> str:
    out = [f"| gamma | runs | runs reaching {threshold:g} | median batches to {threshold:g} "
           "| the paper | Mann-Whitney p | p Holm | Cliff's delta | log-rank p | p Holm |",
           "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]  # fmt: skip

    def g(r: dict, key: str) -> str:
        return _p(r[key]) if key in r else "-"

    for r in rows:
        med = f"{r['median']:.0f}" if math.isfinite(r["median"]) else f"> {r['last']}"
        paper = f"{r['paper']:g}" if math.isfinite(r["paper"]) else "-"
        delta = f"{r['delta']:+.2f}" if "delta" in r else "-"
        out.append(f"| {100 * r['gamma']:g} % | {r['n']} | {r['n_reached']} | {med} | {paper} "
                   f"| {g(r, 'p')} | {g(r, 'p_holm')} | {delta} | {g(r, 'p_logrank')} "
                   f"| {g(r, 'p_logrank_holm')} |")  # fmt: skip
    return "\n".join(out)


COLUMNS = {
    "difference": ("typical run (Mann-Whitney)", "mean (permutation test)"),
    "equivalence": ("typical run (Mann-Whitney)", "mean (95 % CI of the difference)"),
    "batches_to": ("batches (Mann-Whitney, censored last)", "batches (log-rank)"),
}


def analyse(
    sset: StatementSet, records: Sequence[Record], *, cells_df: Any = None,
    final_window: float = 0.1, smooth: int = 50, where: str = "",
) -> Analysis | None:  # fmt: skip
    """The statements of ``sset`` that apply to ``records`` (None if none does).

    ``cells_df``: the folder's :func:`~.results.cells` (for ``p_logrank``);
    ``smooth``: the moving-mean window of batches-to-threshold.
    """
    done = [r for r in records if r.complete]
    if not done or not applies(sset, done):
        return None
    params = _params(done)
    statements = [s for s in sset.statements if _matches(s.when, params)]
    if not statements:
        return None
    applied_to = None
    if sset.said_of_params and not _matches(sset.said_of_params, params):
        applied_to = ", ".join(f"{k} {params.get(k, '?')}" for k in sset.said_of_params)
    groups = _groups(done)
    lengths = Counter(len(r.r_ex) for r in done)
    batches = lengths.most_common(1)[0][0]
    irf_cells = [len(v) for k, v in groups.items()]
    first_irf = statements[0].irfs[0]
    n_irf = sum(len(v) for k, v in groups.items() if k[0] == first_irf)
    irf_label = "PI" if first_irf == "pi" else first_irf
    shared = any(len(r.irfs) > 1 for r in done)
    lo, hi = min(irf_cells), max(irf_cells)
    scale = (f"{n_irf} {irf_label}-cell runs, {lo if lo == hi else f'{lo}-{hi}'} runs per cell, "
             f"{'/'.join(map(str, sorted(lengths)))} batches per run"
             + (f", from `{where}`" if where else "")
             + (" (the gamma = 0 runs are shared by both IRFs)." if shared else "."))  # fmt: skip
    if len(lengths) > 1:
        scale += " Runs of different lengths: each window is the same fraction of each run."
    verdicts: list[dict[str, Any]] = []
    tables: list[tuple[str, str]] = []
    rows: dict[str, Any] = {}
    # "difference": the tables per IRF and window (every window of the file)
    diff = [s for s in statements if s.kind == "difference"]
    stats: dict[tuple[str, str], list[dict]] = {}
    family = sset.family or tuple(sorted({g for s in diff for g in s.gammas}))
    for irf in dict.fromkeys(i for s in diff for i in s.irfs):
        if (irf, 0.0) not in groups:
            continue
        label = "PI" if irf == "pi" else irf
        for w, spec in sset.windows.items():
            score = _window(spec, final_window)
            stats[(irf, w)] = _difference_rows(groups, irf, family, score)
            title = f"{label}, mean R_ex over {_window_label(spec, batches, final_window)}"
            tables.append((title, _difference_table(stats[(irf, w)])))
    for s in statements:
        cols = COLUMNS[s.kind]
        if s.kind == "difference":
            key = (s.irfs[0], s.window)
            if key not in stats:
                v = {"ranks": "not yet testable (no gamma = 0 cell)", "means": "not yet testable"}
            else:
                sign = +1 if s.direction == "higher" else -1
                v = {on: _verdict(stats[key], s.gammas, sign, on) for on in ("ranks", "means")}
        elif s.kind == "equivalence":
            r, v = _equivalence(s, groups, _window(sset.windows.get(s.window, {"final": True}),
                                                   final_window))  # fmt: skip
            rows[s.id] = r
            if r:
                tables.append((f"{s.id}: final R_ex against gamma = 0",
                               _equivalence_table(r, s.margin)))  # fmt: skip
        else:
            r, v = _batches_to(s, groups, smooth, cells_df)
            rows[s.id] = r
            if r:
                tables.append((f"{s.id}: batches to R_ex = {s.threshold:g} "
                               f"({smooth}-batch moving mean)",
                               _batches_table(r, s.threshold)))  # fmt: skip
        verdicts.append({"id": s.id, "text": s.text, "kind": s.kind, "quote": s.quote,
                         "columns": [(cols[0], v["ranks"]), (cols[1], v["means"])]})  # fmt: skip
    rows["difference"] = stats
    return Analysis(sset=sset, applied_to=applied_to, scale=scale, verdicts=verdicts,
                    tables=tables, rows=rows)  # fmt: skip


def verdict_table(analysis: Analysis) -> str:
    """The markdown table(s) of the statements and their two verdicts, one per kind."""
    out = []
    said = analysis.sset.said_of
    for kind in KINDS:
        vs = [v for v in analysis.verdicts if v["kind"] == kind]
        if not vs:
            continue
        cols = COLUMNS[kind]
        head = (
            f"| the paper's statement ({said}) | {cols[0]} | {cols[1]} |\n|---|---|---|\n"
            if said
            else f"| the paper's statement | {cols[0]} | {cols[1]} |\n|---|---|---|\n"
        )
        out.append(head + "\n".join(f"| {v['text']} | {v['columns'][0][1]} | "
                                    f"{v['columns'][1][1]} |" for v in vs))  # fmt: skip
    return "\n\n".join(out)
