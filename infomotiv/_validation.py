"""Input and parameter validation shared by every public entry point.

Everything a user passes is checked here, once, before it reaches a jitted
kernel, so a bad input gets a message naming the argument instead of a numba
traceback.
"""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np

__all__ = [
    "check_samples",
    "raise_not_finite",
    "check_same_length",
    "check_int",
    "check_real",
    "check_base",
    "check_choice",
    "check_vector",
    "log_base",
]

_NUMERIC_KINDS = "biuf"


def check_samples(x: Any, name: str, *, min_samples: int = 2, finite: bool = True) -> np.ndarray:
    """Return ``x`` as a C-contiguous float64 array of shape (n, d).

    Accepts (n,) (one column) or (n, d). Raises ``TypeError`` for non-numeric
    data and ``ValueError`` for a wrong ndim, too few samples, no columns or
    NaN/inf, each message naming ``name``. ``finite=False`` skips the NaN/inf
    scan for callers whose kernel flags non-finite values itself (it must then
    call :func:`raise_not_finite`).
    """
    arr = x if type(x) is np.ndarray else np.asarray(x)
    kind = arr.dtype.kind
    if kind not in _NUMERIC_KINDS:
        raise TypeError(
            f"{name} must hold real numbers, got dtype {arr.dtype} "
            f"(convert it with np.asarray({name}, dtype=float))"
        )
    if arr.ndim == 1:
        arr = arr.reshape(-1, 1)
    elif arr.ndim != 2:
        raise ValueError(
            f"{name} must be 1-D (n,) or 2-D (n, d) with samples in rows, got shape {arr.shape}"
        )
    n, d = arr.shape
    if n < min_samples:
        raise ValueError(f"{name} needs at least {min_samples} samples (rows), got {n}")
    if d < 1:
        raise ValueError(f"{name} must have at least one column, got shape {arr.shape}")
    if finite and kind == "f":
        # A sum is a cheap screen: it is finite whenever every entry is, unless it
        # overflows, in which case the exact check decides.
        with np.errstate(over="ignore", invalid="ignore"):  # huge finite data overflow it
            total = arr.sum()
        if not math.isfinite(total) and not np.isfinite(arr).all():
            raise_not_finite((arr, name))
    if arr.dtype != np.float64 or not arr.flags.c_contiguous:
        arr = np.ascontiguousarray(arr, dtype=np.float64)
    return arr


def raise_not_finite(*named: tuple[np.ndarray, str]) -> None:
    """Raise the ValueError for the first (array, name) with NaN or inf."""
    for arr, name in named:
        bad = int(np.count_nonzero(~np.isfinite(arr)))
        if bad:
            raise ValueError(f"{name} contains {bad} NaN or infinite value(s)")
    raise ValueError("non-finite intermediate result")  # pragma: no cover


def check_same_length(a: np.ndarray, b: np.ndarray, name_a: str, name_b: str) -> None:
    if a.shape[0] != b.shape[0]:
        raise ValueError(
            f"{name_a} and {name_b} must have the same number of samples (rows), "
            f"got {a.shape[0]} and {b.shape[0]}"
        )


def check_int(value: Any, name: str, *, minimum: int | None = None) -> int:
    """An integer (bools refused) not below ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be an integer, got {value!r}")
    value = int(value)
    if minimum is not None and value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value}")
    return value


def check_real(
    value: Any,
    name: str,
    *,
    minimum: float | None = None,
    maximum: float | None = None,
    strict_min: bool = False,
    allow_inf: bool = False,
) -> float:
    """A real number within the given bounds."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number, got {value!r}")
    value = float(value)
    if math.isnan(value) or (math.isinf(value) and not allow_inf):
        raise ValueError(f"{name} must be finite, got {value}")
    if minimum is not None:
        if strict_min and not value > minimum:
            raise ValueError(f"{name} must be > {minimum}, got {value}")
        if not strict_min and value < minimum:
            raise ValueError(f"{name} must be >= {minimum}, got {value}")
    if maximum is not None and value > maximum:
        raise ValueError(f"{name} must be <= {maximum}, got {value}")
    return value


def check_choice(value: Any, name: str, choices: tuple) -> Any:
    if value not in choices:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, choices))}; got {value!r}")
    return value


def check_base(base: Any) -> float:
    """The logarithm base: 2 (bits), "e" (nats) or any positive number != 1."""
    if isinstance(base, str):
        if base in ("e", "nat", "nats"):
            return math.e
        if base in ("bits", "bit"):
            return 2.0
        raise ValueError(f"base must be a positive number or 'e', got {base!r}")
    b = check_real(base, "base", minimum=0.0, strict_min=True)
    if b == 1.0:
        raise ValueError("base must not be 1 (log base 1 is undefined)")
    return b


def log_base(base: Any) -> float:
    """Natural log of the validated base: divide nats by it to get the unit."""
    return math.log(check_base(base))


def unit_name(base: Any) -> str:
    b = check_base(base)
    if b == 2.0:
        return "bits"
    if b == math.e:
        return "nats"
    if b == 10.0:
        return "hartleys"
    return f"log{b:g} units"


def check_vector(x: Any, name: str, length: int, *, what: str = "") -> np.ndarray:
    """``x`` as a finite float64 vector of shape (length,).

    ``TypeError`` for non-numeric data, ``ValueError`` for another shape or
    NaN/inf, each naming ``name``; ``what`` is appended to the shape message
    (e.g. ", one per row of the last ask()").
    """
    arr = np.asarray(x)
    if arr.dtype.kind not in _NUMERIC_KINDS:
        raise TypeError(f"{name} must hold real numbers, got dtype {arr.dtype}")
    if arr.shape != (length,):
        raise ValueError(f"{name} must have shape ({length},){what}; got shape {arr.shape}")
    arr = np.ascontiguousarray(arr, dtype=np.float64)
    if not np.isfinite(arr).all():
        raise_not_finite((arr, name))
    return arr
