"""Learning curves of a sweep: mean over seeds per batch, with the spread.

The paper plots only the mean over its 100 runs (the extrinsic reward is
all-or-nothing, so the standard deviation is huge); here the inter-quartile
range is shaded as well, and the number of seeds is in the legend.
"""

from __future__ import annotations

import io
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._io import atomic_write
from .run import RunResult

__all__ = ["group_results", "curves", "plot_results", "METRICS"]

METRICS = {"r_ex": "R_ex (extrinsic)", "r_in": "R_in (intrinsic, normalised)",
           "reward": "combined reward", "beta": "beta"}  # fmt: skip


def _key(res: RunResult, by: Sequence[str]) -> tuple:
    cfg = res.config
    out = []
    for name in by:
        if name in cfg:
            out.append(cfg[name])
        else:  # look inside the *_params dicts (e.g. "controller", "angle_input")
            out.append(next((p[name] for k, p in cfg.items()
                             if k.endswith("_params") and isinstance(p, dict) and name in p),
                            None))  # fmt: skip
    return tuple(out)


def group_results(
    results: Sequence[RunResult], by: Sequence[str] = ("irf", "gamma")
) -> dict[tuple, list[RunResult]]:
    """Runs grouped by the values of config entries ``by`` (seeds pooled)."""
    groups: dict[tuple, list[RunResult]] = {}
    for res in results:
        groups.setdefault(_key(res, by), []).append(res)
    return dict(sorted(groups.items(), key=lambda kv: tuple(map(str, kv[0]))))


def _smooth(y: np.ndarray, window: int) -> np.ndarray:
    if window <= 1 or y.shape[-1] < window:
        return y
    k = np.ones(window) / window
    pad = (window // 2, window - 1 - window // 2)
    return np.apply_along_axis(
        lambda r: np.convolve(np.pad(r, pad, mode="edge"), k, mode="valid"), -1, y
    )


def curves(
    runs: Sequence[RunResult], metric: str = "r_ex", smooth: int = 1
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(mean, 25th percentile, 75th percentile) per batch over ``runs``.

    Runs of different lengths are cut to the shortest.
    """
    if metric not in METRICS:
        raise ValueError(f"metric must be one of {sorted(METRICS)}, got {metric!r}")
    if not runs:
        raise ValueError("no runs to plot")
    n = min(len(getattr(r, metric)) for r in runs)
    Y = _smooth(np.stack([np.asarray(getattr(r, metric))[:n] for r in runs]), smooth)
    return Y.mean(axis=0), np.percentile(Y, 25, axis=0), np.percentile(Y, 75, axis=0)


def plot_results(
    results: Sequence[RunResult],
    out: str | Path | None = None,
    metrics: Sequence[str] = ("r_ex", "r_in"),
    by: Sequence[str] = ("irf", "gamma"),
    smooth: int = 50,
    title: str | None = None,
) -> Any:
    """One panel per metric, one curve per group; returns the matplotlib Figure.

    With ``out`` the figure is written there (PNG/PDF/SVG by suffix), atomically.
    """
    import matplotlib

    if out is not None:
        matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    groups = group_results(results, by)
    if not groups:
        raise ValueError("no complete runs to plot")
    fig, axes = plt.subplots(1, len(metrics), figsize=(5.5 * len(metrics), 4), squeeze=False)
    for ax, metric in zip(axes[0], metrics, strict=True):
        for key, runs in groups.items():
            mean, q25, q75 = curves(runs, metric, smooth)
            x = np.arange(1, len(mean) + 1)
            label = ", ".join(f"{b}={v}" for b, v in zip(by, key, strict=True))
            (line,) = ax.plot(x, mean, label=f"{label} (n={len(runs)})", lw=1.2)
            ax.fill_between(x, q25, q75, color=line.get_color(), alpha=0.15, lw=0)
        ax.set_xlabel("batch")
        ax.set_ylabel(METRICS[metric])
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    if out is not None:
        out = Path(out)
        buf = io.BytesIO()
        fig.savefig(buf, format=out.suffix.lstrip(".") or "png", dpi=120)
        atomic_write(out, lambda f: f.write(buf.getvalue()))
        plt.close(fig)
    return fig
