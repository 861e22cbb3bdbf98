"""Independent numpy references the jitted estimators are tested against."""

import numpy as np


def bin_columns(X, bins, lo=None, hi=None):
    """Documented binning rule, in plain numpy: floor((v-lo)*(b/(hi-lo))) clipped."""
    X = np.asarray(X, dtype=float)
    if X.ndim == 1:
        X = X[:, None]
    d = X.shape[1]
    bins = np.broadcast_to(np.asarray(bins), (d,))
    lo = X.min(axis=0) if lo is None else np.broadcast_to(np.asarray(lo, float), (d,))
    hi = X.max(axis=0) if hi is None else np.broadcast_to(np.asarray(hi, float), (d,))
    out = np.empty(X.shape, dtype=np.int64)
    for j in range(d):
        span = hi[j] - lo[j]
        if span > 0:
            t = (X[:, j] - lo[j]) * (bins[j] / span)
            out[:, j] = np.clip(np.floor(t), 0, bins[j] - 1)
        else:
            out[:, j] = 0
    return out


def plugin_entropy(codes):
    """-sum p log p (nats) of the rows of an integer array, via np.unique."""
    codes = np.asarray(codes)
    if codes.ndim == 1:
        codes = codes[:, None]
    _, counts = np.unique(codes, axis=0, return_counts=True)
    p = counts / counts.sum()
    return float(-(p * np.log(p)).sum())


def plugin_mi(cx, cy):
    cx = np.asarray(cx).reshape(len(cx), -1)
    cy = np.asarray(cy).reshape(len(cy), -1)
    return plugin_entropy(cx) + plugin_entropy(cy) - plugin_entropy(np.hstack([cx, cy]))
