"""``infomotiv estimate FILE --method binned``: information measures of a trace.

Prints the entropy and the one-step predictive information of a trace (or the
measures named by ``--measure``). Errors print one line to stderr and exit with
status 1 (2 for usage errors).
"""

from __future__ import annotations

import json
import math
import re
import warnings
from pathlib import Path
from typing import Any

import click
import numpy as np

from .._io import save_npy, save_npz, write_text
from ._options import parse_param

__all__ = ["estimate_command", "load_trace", "load_trials", "EXAMPLE_TRACE"]

#: The bundled example: a pole-angle trace of a swinging, driven pendulum.
EXAMPLE_TRACE = "example_pole_angle.npy"

_MEASURES = {
    "entropy": "entropy",
    "pi": "predictive_information",
    "mi": "mutual_information",
    "cmi": "conditional_mutual_information",
    "te": "transfer_entropy",
    "ais": "active_information_storage",
}


def _parse_cols(text: str | None, option: str) -> list[int] | None:
    if text is None:
        return None
    try:
        cols = [int(c) for c in text.replace(" ", "").split(",") if c != ""]
    except ValueError:
        raise click.BadParameter(
            f"expected comma-separated column indices, got {text!r}", param_hint=option
        ) from None
    if not cols:
        raise click.BadParameter("no columns given", param_hint=option)
    return cols


def load_trace(path: str | Path, key: str | None = None) -> np.ndarray:
    """Read a trace from ``.npy``, ``.npz`` (``key``) or ``.csv``/``.txt``.

    Returns the array as stored; shape checks are the estimators'. Raises
    ``ValueError`` with a one-line message naming the file for unreadable files.
    """
    path = Path(path)
    if not path.exists():
        raise ValueError(f"file not found: {path}")
    if path.is_dir():
        raise ValueError(f"{path} is a directory, not a trace file")
    suffix = path.suffix.lower()
    if key is not None and suffix != ".npz":
        raise ValueError(
            f"--key {key!r} names an array inside an .npz file; {path.name} is not one "
            "(it holds one array): drop --key"
        )
    try:
        if suffix == ".npy":
            _check_npy_magic(path)
            data = np.load(path, allow_pickle=False)
        elif suffix == ".npz":
            with np.load(path, allow_pickle=False) as archive:
                keys = list(archive.keys())
                if key is None:
                    if len(keys) != 1:
                        raise ValueError(f"{path.name} holds arrays {keys}: choose one with --key")
                    key = keys[0]
                if key not in keys:
                    raise ValueError(f"{path.name} has no array {key!r}; it holds {keys}")
                data = archive[key]
        elif suffix in (".csv", ".txt", ".tsv"):
            data = _load_text(path, "," if suffix == ".csv" else None)
        else:
            raise ValueError(f"unsupported file type {suffix!r}: use .npy, .npz or .csv")
    except ValueError as exc:
        msg = str(exc)
        if "allow_pickle" in msg:  # numpy's advice does not fit a command line
            raise ValueError(
                f"{path} holds Python objects (pickled data), which are not loaded for "
                "safety: save a numeric array with numpy.save"
            ) from None
        if str(path.name) not in msg and str(path) not in msg:
            raise ValueError(f"cannot read {path}: {msg.splitlines()[0]}") from None
        raise
    except Exception as exc:  # corrupt files surface as one clear line
        raise ValueError(f"cannot read {path}: {exc}") from exc
    if data.dtype.kind not in "biuf":
        raise ValueError(f"{path.name} does not hold real numbers (dtype {data.dtype})")
    return data


def load_trials(path: str | Path, key: str | None = None) -> list[np.ndarray]:
    """Trials of a file: every array of an ``.npz`` (in the archive's order), or
    the first axis of a 3-D array (or of the ``key`` array); a 1-D or 2-D array
    is one trial."""
    path = Path(path)
    if path.suffix.lower() == ".npz" and key is None and path.exists():
        try:
            with np.load(path, allow_pickle=False) as archive:
                keys = list(archive.keys())
        except Exception:  # unreadable: let load_trace word the error
            keys = []
        if len(keys) > 1:
            return [load_trace(path, k) for k in keys]
    data = load_trace(path, key)
    if data.ndim == 3:
        return [data[i] for i in range(data.shape[0])]
    return [data]


def _check_npy_magic(path: Path) -> None:
    """A clear message for a file named .npy that is not one (text, a pickle)."""
    with open(path, "rb") as f:
        head = f.read(512)
    if head.startswith(b"\x93NUMPY"):
        return
    if not head:
        raise ValueError(f"{path} is empty")
    if head[:1] == b"\x80":  # pickle protocol 2+
        raise ValueError(
            f"{path} is a Python pickle, not a NumPy .npy file; pickles are not loaded for "
            "safety: save a numeric array with numpy.save"
        )
    try:
        head.decode("utf-8")
    except UnicodeDecodeError:
        raise ValueError(f"{path} is not a NumPy .npy file (no .npy header)") from None
    raise ValueError(f"{path} is a text file, not a binary .npy file: rename it .csv or .txt")


def _load_text(path: Path, delimiter: str | None) -> np.ndarray:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # "input contained no data"
        try:
            try:
                data = np.loadtxt(path, delimiter=delimiter, ndmin=1)
            except ValueError as exc:  # a header row
                if "number of columns changed" in str(exc):
                    raise
                data = np.loadtxt(path, delimiter=delimiter, ndmin=1, skiprows=1)
        except ValueError as exc:
            bad = _first_bad_line(path, delimiter)
            if bad:
                raise ValueError(f"{path}: {bad}") from None
            m = re.search(r"changed from (\d+) to (\d+) at row (\d+)", str(exc))
            if m:
                raise ValueError(
                    f"{path}: row {m.group(3)} has {m.group(2)} column(s) where the rows before "
                    f"have {m.group(1)}; every row needs the same number of columns"
                ) from None
            raise ValueError(f"cannot read {path}: {str(exc).splitlines()[0]}") from None
    if data.size == 0:
        raise ValueError(f"{path} is empty: it holds no numbers")
    return data


def _first_bad_line(path: Path, delimiter: str | None) -> str | None:
    """Where a text table goes wrong, counted in the file's own lines (numpy counts
    rows after a skipped header): the first field that is no number, or the first
    line whose column count differs. The first line may be a header."""
    width, data_row, first = None, 0, True
    for number, line in enumerate(path.read_text(errors="replace").splitlines(), start=1):
        text = line.split("#", 1)[0].strip()
        if not text:
            continue
        fields = [f.strip() for f in (text.split(delimiter) if delimiter else text.split())]
        try:
            [float(f) for f in fields]
        except ValueError:
            if first:  # a header
                first = False
                continue
            col, field = next((i, f) for i, f in enumerate(fields, 1) if not _is_number(f))
            row = data_row + 1
            return f"line {number} (data row {row}): {field!r} in column {col} is no number"
        first = False
        data_row += 1
        if width is None:
            width = len(fields)
        elif len(fields) != width:
            return (f"line {number} (data row {data_row}) has {len(fields)} column(s) where "
                    f"the rows before have {width}; every row needs the same number of "
                    "columns")  # fmt: skip
    return None


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _columns(arr: np.ndarray, measure: str, x_cols, y_cols, z_cols):
    """The column blocks named by --x-cols/--y-cols(/--z-cols) for mi, cmi, te
    (for te, --z-cols is the optional condition)."""
    xc, yc = _parse_cols(x_cols, "--x-cols"), _parse_cols(y_cols, "--y-cols")
    zc = _parse_cols(z_cols, "--z-cols")
    if xc is None or yc is None:
        if measure == "cmi" or arr.shape[1] != 2 or (xc or yc):
            need = (
                "--x-cols, --y-cols and --z-cols" if measure == "cmi" else "--x-cols and --y-cols"
            )
            raise ValueError(f"--measure {measure} needs {need}")
        xc, yc = [0], [1]
        what = "the source is column 0, the target column 1" if measure == "te" else (
            "X is column 0, Y column 1")  # fmt: skip
        warnings.warn(f"--measure {measure} without --x-cols/--y-cols on a two-column trace: "
                      f"{what}", stacklevel=2)  # fmt: skip
    if measure == "cmi" and zc is None:
        raise ValueError("--measure cmi needs --x-cols, --y-cols and --z-cols")
    for c in xc + yc + (zc or []):
        if not -arr.shape[1] <= c < arr.shape[1]:
            raise ValueError(f"column {c} is out of range for a trace with {arr.shape[1]} columns")
    return arr[:, xc], arr[:, yc], (arr[:, zc] if zc else None)


_LOCAL_SUFFIXES = (".npy", ".npz", ".txt", ".csv")


def _check_local_path(path: Path) -> None:
    """Refuse a --local target that cannot be written as asked, before computing."""
    suffix = path.suffix.lower()
    if suffix not in _LOCAL_SUFFIXES:
        raise ValueError(
            f"--local {path}: use a .npy, .npz, .txt or .csv file name, got {suffix or 'none'!r}"
        )
    parent = path.parent
    if not parent.is_dir():
        raise ValueError(f"--local {path}: directory {parent} does not exist")
    if path.is_dir():
        raise ValueError(f"--local {path} is a directory")


def _write_local(path: Path, local: dict[str, Any]) -> None:
    """Local values: .npz one array per measure (``MEASURE_trialI`` per trial for
    trials), .npy/.txt/.csv the chosen measure (trials concatenated in order)."""
    suffix = path.suffix.lower()
    if suffix == ".npz":
        flat: dict[str, np.ndarray] = {}
        for m, v in local.items():
            if isinstance(v, list):
                flat.update({f"{m}_trial{i}": part for i, part in enumerate(v)})
            else:
                flat[m] = v
        save_npz(path, **flat)
        return
    key = "predictive_information" if "predictive_information" in local else next(iter(local))
    values = local[key]
    if isinstance(values, list):
        values = np.concatenate(values)
    if suffix == ".npy":
        save_npy(path, values)
    else:  # one value per line, full precision
        write_text(path, "".join(f"{v!r}\n" for v in values.astype(float).tolist()))


def _resolve_method(method: str) -> str:
    """The registered name, matched case-insensitively (``KSG`` -> ``ksg``)."""
    from .. import estimators

    known = estimators.available()
    if method in known:
        return method
    same = [k for k in known if k.lower() == method.lower()]
    return same[0] if len(same) == 1 else method


def _describe(est: Any) -> str:
    """The estimator and its binning (or neighbour) settings, for the text output."""
    params = est.get_params()
    name = getattr(est, "name", "") or type(est).__name__
    if name == "pairwise":
        inner = est._inner
        pairs = params["pairs"]
        what = (
            "all" if pairs == "all" else (len(pairs) if isinstance(pairs, (list, tuple)) else pairs)
        )
        return f"pairwise over {what} sensor pairs of {_describe(inner)}"
    if name == "binned":
        bins = params["bins"]
        b = f"{bins} bins" if isinstance(bins, int) else f"bins {list(bins)}"
        rng = params["range"]
        r = "range: each column's min..max" if rng is None else f"range {tuple(rng)}"
        parts = [f"{b} per column", r]
        if params.get("circular") not in (False, None):
            parts.append(f"circular {params['circular']}")
        if params.get("correction", "none") != "none":
            parts.append(f"correction {params['correction']}")
        return f"binned ({', '.join(parts)})"
    if name == "ksg":
        std = "standardised" if params.get("standardise", True) else "raw metric"
        return f"ksg (k={params['k']}, algorithm {params['algorithm']}, {std})"
    shown = ", ".join(f"{k}={v!r}" for k, v in params.items() if k not in ("base", "normalise"))
    return f"{name} ({shown})" if shown else name


def _example_path() -> Path:
    from ..data import example_path

    return Path(example_path(EXAMPLE_TRACE))


@click.command("estimate")
@click.argument("file", required=False, type=click.Path(dir_okay=False, path_type=Path))
@click.option("--method", "-m", default="binned", show_default=True, help="Registered estimator.")
@click.option(
    "--measure",
    type=click.Choice(sorted(_MEASURES)),
    multiple=True,
    help="What to estimate (repeatable); default: entropy and pi.",
)
@click.option("--x-cols", help="Columns of X (mi, cmi) or of the source (te), e.g. 0,1.")
@click.option("--y-cols", help="Columns of Y (mi, cmi) or of the target (te), e.g. 2.")
@click.option("--z-cols", help="Columns of the condition Z (cmi; optional for te: conditional TE).")
@click.option(
    "--history", type=int, default=1, show_default=True, help="Target history k (te); k of ais."
)
@click.option("--tau", type=int, default=1, show_default=True, help="Embedding delay of ais.")
@click.option(
    "--condition-lag", type=int, default=1, show_default=True, help="Delay of te's condition."
)
@click.option(
    "--condition-history",
    type=int,
    default=1,
    show_default=True,
    help="History length of te's condition (per column).",
)
@click.option(
    "--source-history", type=int, default=1, show_default=True, help="Source history l (te)."
)
@click.option("--bins", type=int, help="Bins per column (binned estimators).")
@click.option("--range", "range_", type=(float, float), metavar="LO HI", help="Fixed bin range.")
@click.option(
    "--lag", type=int, default=1, show_default=True, help="Lag of the PI; source delay of te."
)
@click.option("--base", default="2", show_default=True, help="Log base: 2 (bits), e, or a number.")
@click.option("--normalise", is_flag=True, help="Divide by log of the alphabet size.")
@click.option("--key", help="Array name inside an .npz file.")
@click.option(
    "--trials",
    is_flag=True,
    help="Treat every array of an .npz (or the first axis of a 3-D array) as one trial: "
    "samples are pooled, lagged pairs stay inside a trial.",
)
@click.option("--param", "params", multiple=True, metavar="NAME=VALUE", help="Estimator parameter.")
@click.option(
    "--local",
    "local_out",
    type=click.Path(dir_okay=False, path_type=Path),
    help="Write local (per-sample) values: .npz holds every measure, .npy the PI "
    "(or the one --measure given).",
)
@click.option(
    "--significance",
    type=int,
    metavar="N",
    help="Permutation test with N surrogates: print a p-value per measure (not entropy).",
)
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
def estimate_command(
    file: Path | None,
    method: str,
    measure: tuple[str, ...],
    x_cols: str | None,
    y_cols: str | None,
    z_cols: str | None,
    history: int,
    tau: int,
    condition_lag: int,
    condition_history: int,
    source_history: int,
    bins: int | None,
    range_: tuple[float, float] | None,
    lag: int,
    base: str,
    normalise: bool,
    key: str | None,
    trials: bool,
    params: tuple[str, ...],
    local_out: Path | None,
    significance: int | None,
    as_json: bool,
) -> None:
    """Estimate information measures of the trace in FILE (.npy, .npz, .csv).

    FILE holds shape (T,) or (T, d), time in rows. Without FILE the bundled
    example pole-angle trace is used. With --trials an .npz's arrays (or a
    3-D array's first axis) are trials, e.g. the episodes of a run.
    """
    from .. import estimators
    from ..registry import PluginLoadError, UnknownNameError

    method = _resolve_method(method)
    try:
        est_params: dict[str, Any] = dict(parse_param(p) for p in params)
    except click.BadParameter as exc:  # one line, like every other error here
        raise click.ClickException(exc.format_message()) from None
    try:
        est_params.setdefault("base", math.e if base == "e" else float(base))
    except ValueError:
        raise click.ClickException(f"--base: expected 2, e or a number, got {base!r}") from None
    if bins is not None:
        est_params["bins"] = bins
    if range_ is not None:
        est_params["range"] = range_
    if normalise:
        est_params["normalise"] = True
    measures = measure or ("entropy", "pi")
    if significance is not None and "entropy" in measure:
        raise click.ClickException(
            "--significance tests a dependence (pi, mi, cmi, te, ais); entropy has no null to test "
            "against: drop --measure entropy or --significance"
        )

    if significance is not None and significance < 1:
        raise click.ClickException(f"--significance must be >= 1, got {significance}")

    path = file if file is not None else _example_path()
    caught: list[warnings.WarningMessage] = []
    try:
        if local_out is not None:
            _check_local_path(local_out)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            data, est, arr, results, p_values, local = _compute(
                estimators, method, est_params, path, key, measures, x_cols, y_cols, z_cols,
                lag, history, source_history, significance, local_out is not None,
                trials=trials, tau=tau, condition_lag=condition_lag,
                condition_history=condition_history,
            )  # fmt: skip
        if local is not None:
            _write_local(local_out, local)
    except UnknownNameError as exc:
        raise click.ClickException(str(exc)) from None
    except click.BadParameter as exc:
        raise click.ClickException(exc.format_message()) from None
    except (
        ValueError, TypeError, NotImplementedError, PluginLoadError, OSError, OverflowError,
        MemoryError,
    ) as exc:  # fmt: skip
        text = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise click.ClickException(text) from None
    seen: set[str] = set()
    for w in caught:  # once each, one line, no Python source line
        msg = str(w.message).splitlines()[0] if str(w.message) else w.category.__name__
        if msg not in seen:
            seen.add(msg)
            click.echo(f"warning: {msg}", err=True)
    n_trials = len(data) if trials else None
    _report(
        est, method, path, arr, results, p_values, significance, local_out, lag, as_json, n_trials
    )


def _compute(
    estimators, method, est_params, path, key, measures, x_cols, y_cols, z_cols, lag, history,
    source_history, significance, want_local, trials=False, tau=1, condition_lag=1,
    condition_history=1,
):  # fmt: skip
    """Load the trace and evaluate every measure (and p-values, local values)."""
    if trials:
        data = load_trials(path, key)
        arrs = [t.reshape(-1, 1) if t.ndim == 1 else t for t in data]
        for i, a in enumerate(arrs):
            if a.ndim != 2:
                raise ValueError(f"trial {i} must have shape (T,) or (T, d), got {data[i].shape}")
        if len({a.shape[1] for a in arrs}) > 1:
            raise ValueError(
                f"every trial needs the same columns, got {[a.shape[1] for a in arrs]}"
            )
        arr = np.concatenate(arrs)
    else:
        data = load_trace(path, key)
        arr = data.reshape(-1, 1) if data.ndim == 1 else data
        if arr.ndim != 2:
            raise ValueError(
                f"the trace must have shape (T,) or (T, d), got {data.shape} "
                "(--trials reads a 3-D array as trials)"
            )
        arrs = None
    est = estimators.get(method, **est_params)

    def cols(m):
        if arrs is None:
            return _columns(arr, m, x_cols, y_cols, z_cols)
        parts = [_columns(a, m, x_cols, y_cols, z_cols) for a in arrs]
        return tuple(None if p[0] is None else list(p) for p in zip(*parts, strict=True))

    whole = data if arrs is None else arrs
    calls: dict[str, tuple] = {}  # estimator method -> (args, kwargs)
    for m in measures:
        if m == "entropy":
            calls["entropy"] = ((whole,), {})
        elif m == "pi":
            calls["predictive_information"] = ((whole,), {"lag": lag})
        elif m == "ais":
            calls["active_information_storage"] = ((whole,), {"k": history, "tau": tau})
        else:
            xs, ys, zs = cols(m)
            if m == "mi":
                calls["mutual_information"] = ((xs, ys), {})
            elif m == "cmi":
                calls["conditional_mutual_information"] = ((xs, ys, zs), {})
            else:
                kw = {"k": history, "l": source_history, "lag": lag}
                if zs is not None:
                    kw.update(
                        condition=zs,
                        condition_lag=condition_lag,
                        condition_history=condition_history,
                    )
                calls["transfer_entropy"] = ((xs, ys), kw)
    results = {m: getattr(est, m)(*a, **kw) for m, (a, kw) in calls.items()}
    p_values: dict[str, float] = {}
    if significance is not None:
        if significance < 1:
            raise ValueError(f"--significance must be >= 1, got {significance}")
        for m, (a, kw) in calls.items():
            if m != "entropy":
                res = est.significance(m, *a, n=significance, **kw)
                p_values[m] = res.p_value
    local = None
    if want_local:
        local = {}
        for m, (a, kw) in calls.items():
            local[m] = getattr(est, f"local_{m}")(*a, **kw)  # trials: a list per trial
    return data, est, arr, results, p_values, local


def _report(
    est, method, path, arr, results, p_values, significance, local_out, lag, as_json, n_trials=None
):
    unit = "normalised" if getattr(est, "normalise", False) else est.unit
    if as_json:
        out: dict[str, Any] = {
            "method": method,
            "unit": unit,
            "n_samples": int(arr.shape[0]),
            "n_dims": int(arr.shape[1]),
            "file": str(path),
            "lag": lag,
            "estimator": _describe(est),
            **({"n_trials": n_trials} if n_trials is not None else {}),
            "params": {k: v for k, v in est.get_params().items() if _jsonable(v)},
        }
        out.update(results)
        if p_values:
            out["p_values"] = p_values
            out["n_surrogates"] = significance
        if local_out is not None:
            out["local"] = str(local_out)
        click.echo(json.dumps(out))
        return
    trials = f" in {n_trials} trials" if n_trials is not None else ""
    click.echo(
        f"{path.name}: {arr.shape[0]} samples x {arr.shape[1]} dims{trials}, method {method}"
    )
    click.echo(f"estimator: {_describe(est)}")
    for name, value in results.items():
        p = f" (p = {p_values[name]:.4g}, {significance} surrogates)" if name in p_values else ""
        click.echo(f"{name}: {value:.6g} {unit}{p}")
    if local_out is not None:
        click.echo(f"local values written to {local_out}")


def _jsonable(v: Any) -> bool:
    try:
        json.dumps(v)
    except TypeError:
        return False
    return True
