"""The results store: records, checkpoints, locks and the manifest of a results folder.

A results folder holds, per run, ``<run_id>.npz`` (the per-batch arrays) and
``<run_id>.json`` (the rest), written atomically (:mod:`infomotiv._io`); while a
run is computed also ``<run_id>.ckpt.npz`` + ``<run_id>.ckpt.json`` (its
checkpoint) and ``<run_id>.lock`` (who computes it). ``sweep.json`` is the
manifest of the sweeps written into the folder. Nothing here is read with
pickle: every file opens with ``np.load(..., allow_pickle=False)`` or ``json``,
so opening someone else's results never runs code.

A damaged file (a truncated npz, bad JSON, arrays that do not match their
metadata) raises :class:`DamagedRecord`, whose message names the file; the
callers report it as one warning line (:func:`warn_damaged`) and redo or skip
the run.
"""

from __future__ import annotations

import hashlib
import json
import logging
import math
import os
import socket
import time
import zipfile
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import numpy as np

from .._io import save_npz, temp_target, write_json
from . import provenance

__all__ = [
    "RunResult", "DamagedRecord", "RunLocked", "RunLock", "RunSlot", "run_id", "jsonable",
    "canonical_config",
    "save_result", "load_result", "load_complete", "load_records", "save_checkpoint",
    "load_checkpoint", "remove_checkpoint", "clean_temp", "write_manifest", "read_manifest",
    "warn_damaged", "tidy_complete", "run_files", "ARRAYS",
]  # fmt: skip

logger = logging.getLogger("infomotiv.experiments")

#: the per-batch / per-parameter arrays of a record's npz
ARRAYS = ("r_ex", "r_in", "reward", "beta", "best_theta", "mu", "sigma")
MANIFEST = "sweep.json"


class DamagedRecord(ValueError):
    """A record or checkpoint file that cannot be read; the message names the file."""


class RunLocked(RuntimeError):
    """The run is being computed by another process (see :class:`RunLock`)."""


@dataclass
class RunResult:
    """Record of one run.

    Attributes
    ----------
    r_ex, r_in, reward, beta : ndarray, shape (batches_done,)
        Per batch: means over the batch's rollouts of the extrinsic reward,
        the (normalised) intrinsic reward and the combined reward, and the
        combiner's weight (beta for the linear combiner). A run that logs
        several IRFs (``config["irf"]`` a list) has the first one's R_in here.
    best_theta : ndarray, shape (n_params,)
        The evaluated policy with the highest R_ex (first one on ties).
    best_r_ex : float
        Its R_ex.
    mu, sigma : ndarray
        The learner's search distribution after the last batch.
    wall_time : float
        Seconds spent in the run.
    cpu_time : float or None
        CPU seconds of the run's process over the run (all its threads), the
        cost on an idle core; None in records written before it was kept.
    config : dict
        The run's canonical configuration (JSON-able), see :func:`run_id`.
    batches_done : int
        Completed batches (less than ``config["batches"]`` for a checkpoint).
    r_in_by_irf : dict of str to ndarray
        For a run that logs several IRFs: the R_in of each (``r_in_<irf>`` in
        the npz); empty otherwise.
    unstable_episodes : list of [batch, episode]
        Episodes whose simulation failed (0-based batch and position in the
        batch), counted as failed ones (``Task.failure_r_ex``); in the JSON.
    loaded : bool
        True when the result was read from an earlier record, not computed now.
    provenance : dict
        What wrote the record (:mod:`.provenance`: versions, git commit,
        platform, command line, start and end times); in the JSON, not in the
        config. Empty for records written before it was kept.
    """

    r_ex: np.ndarray
    r_in: np.ndarray
    reward: np.ndarray
    beta: np.ndarray
    best_theta: np.ndarray
    best_r_ex: float
    mu: np.ndarray
    sigma: np.ndarray
    wall_time: float
    config: dict[str, Any] = field(default_factory=dict)
    batches_done: int = 0
    r_in_by_irf: dict[str, np.ndarray] = field(default_factory=dict)
    unstable_episodes: list[list[int]] = field(default_factory=list)
    cpu_time: float | None = None
    loaded: bool = False
    provenance: dict[str, Any] = field(default_factory=dict)

    @property
    def complete(self) -> bool:
        return self.batches_done >= int(self.config.get("batches", self.batches_done))

    def r_in_of(self, irf: str) -> np.ndarray:
        """R_in of IRF ``irf`` (a one-IRF run has only its own)."""
        if irf in self.r_in_by_irf:
            return self.r_in_by_irf[irf]
        if self.config.get("irf") == irf:
            return self.r_in
        raise KeyError(f"this run logged no R_in of {irf!r} (irf={self.config.get('irf')!r})")


def jsonable(value: Any) -> Any:
    """``value`` as plain JSON types (non-finite floats as their repr, e.g. "-inf")."""
    if isinstance(value, float) and not math.isfinite(value):
        return repr(value)  # JSON has no inf; "-inf" reads back with float()
    if isinstance(value, np.generic):
        return jsonable(value.item())
    if isinstance(value, np.ndarray):
        return [jsonable(v) for v in value.tolist()]
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return repr(value)


#: (name key, parameters key) of the config's components, and the registry of each
_COMPONENTS = (
    ("task", "task_params", "tasks"),
    ("learner", "learner_params", "learners"),
    ("estimator", "estimator_params", "estimators"),
    ("combiner", "combiner_params", "combiners"),
)


def _added_params(kind: str, name: Any) -> dict[str, Any]:
    """``added_params`` of the registered component ``name`` ({} if none or unknown)."""
    if not isinstance(name, str):
        return {}
    import importlib

    registry = importlib.import_module(f"infomotiv.{kind}").registry
    if name not in registry:
        return {}  # a plugin that is not installed: nothing to leave out
    try:
        factory = registry.factory(name)
    except ImportError:  # PluginLoadError: reported where the component is made
        return {}
    added = getattr(factory, "added_params", None)
    return dict(added) if isinstance(added, Mapping) else {}


def canonical_config(config: dict[str, Any]) -> dict[str, Any]:
    """``config`` less the parameters its components added later, where at their default.

    A component (a task, learner, estimator or combiner class) may declare
    ``added_params`` = {name: default}: parameters it gained after records were
    written, whose default reproduces the earlier behaviour bit for bit (e.g.
    ``HexapodRescue.added_params = {"physics": "source"}``). At that default
    such a parameter is left out of the recorded config, of the comparison with
    a stored record and of :func:`run_id`'s hash, so every configuration that
    existed before keeps its run id and finds its records; at any other value
    it is kept (a different run). Returns a new dict; ``config`` is unchanged.
    """
    out = dict(config)
    for name_key, params_key, kind in _COMPONENTS:
        params = out.get(params_key)
        if not isinstance(params, Mapping) or not params:
            continue
        added = _added_params(kind, out.get(name_key))
        drop = [k for k, v in added.items() if k in params and jsonable(params[k]) == jsonable(v)]
        if drop:
            out[params_key] = {k: v for k, v in params.items() if k not in drop}
    return out


def run_id(config: dict[str, Any]) -> str:
    """A readable, content-addressed name of a run configuration.

    ``<task>-<irf>-gamma<g>-seed<s>-<sha256 of the canonical config, 10 hex>``;
    a run logging several IRFs has them joined by "+" (``entropy+pi``). The
    hash is of :func:`canonical_config` (parameters added to a component later
    count only away from their default), so ids of earlier configurations
    never change.
    """
    canon = json.dumps(jsonable(canonical_config(config)), sort_keys=True, separators=(",", ":"))
    digest = hashlib.sha256(canon.encode()).hexdigest()[:10]
    irf = config.get("irf") or "none"
    if isinstance(irf, (list, tuple)):
        irf = "+".join(irf)
    return (
        f"{config.get('task')}-{irf}-gamma{config.get('gamma'):g}-seed{config.get('seed')}-{digest}"
    )


def _base(path: str | Path) -> Path:
    path = Path(path)
    return path.with_suffix("") if path.suffix in (".npz", ".json") else path


def _with(base: Path, suffix: str) -> Path:
    return base.with_name(base.name + suffix)


# -- records -------------------------------------------------------------------------
def save_result(res: RunResult, path: str | Path) -> Path:
    """Write ``res`` atomically as ``path.npz`` (arrays) and ``path.json`` (the rest).

    The .npz is written first, then the .json; each appears complete or not
    at all, and an interrupted write leaves the previous files intact (a
    .json that does not match its .npz is reported as damaged on loading).
    The JSON carries ``res.provenance``, or (where that is empty) the
    provenance of this process now (:func:`.provenance.collect`).
    Returns the .npz path.
    """
    base = _base(path)
    npz = _with(base, ".npz")
    arrays = {k: np.asarray(getattr(res, k), dtype=np.float64) for k in ARRAYS}
    for irf, values in res.r_in_by_irf.items():
        arrays[f"r_in_{irf}"] = np.asarray(values, dtype=np.float64)
    save_npz(npz, **arrays)
    tail = res.r_ex[-max(1, len(res.r_ex) // 10) :]
    meta = {
        "best_r_ex": jsonable(float(res.best_r_ex)),
        "wall_time": float(res.wall_time),
        "cpu_time": None if res.cpu_time is None else float(res.cpu_time),
        "batches_done": int(res.batches_done),
        "complete": bool(res.complete),
        "config": res.config,
        "unstable_episodes": [[int(b), int(e)] for b, e in res.unstable_episodes],
        "summary": {
            "final_r_ex": float(res.r_ex[-1]) if len(res.r_ex) else None,
            "mean_r_ex_last_10pc": float(tail.mean()) if len(res.r_ex) else None,
        },
        "provenance": jsonable(res.provenance or provenance.collect()),
    }
    write_json(_with(base, ".json"), meta)
    return npz


def _read_json(path: Path) -> Any:
    try:
        return json.loads(path.read_text())
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise DamagedRecord(f"damaged record {path.name}: not valid JSON ({exc})") from None


def _read_npz(path: Path) -> dict[str, np.ndarray]:
    try:
        # our own handle: np.load leaves its file open when the zip is truncated
        with open(path, "rb") as fh, np.load(fh, allow_pickle=False) as z:
            return {k: z[k] for k in z.files}
    except (zipfile.BadZipFile, EOFError, ValueError, OSError, KeyError) as exc:
        if isinstance(exc, FileNotFoundError):
            raise
        why = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise DamagedRecord(f"damaged record {path.name}: unreadable npz ({why})") from None


def load_result(path: str | Path) -> RunResult:
    """Read a result written by :func:`save_result` (``path`` with or without suffix).

    Raises ``FileNotFoundError`` if either file is missing and
    :class:`DamagedRecord` (naming the file) if one cannot be read or the two
    do not match.
    """
    base = _base(path)
    npz, meta_path = _with(base, ".npz"), _with(base, ".json")
    if not npz.exists() or not meta_path.exists():
        raise FileNotFoundError(
            f"no saved run at {base} (expected {npz.name} and {meta_path.name})"
        )
    meta = _read_json(meta_path)
    try:
        config, done = meta["config"], int(meta["batches_done"])
        best_r_ex, wall = float(meta["best_r_ex"]), float(meta["wall_time"])
        unstable = [[int(b), int(e)] for b, e in meta.get("unstable_episodes", [])]
        cpu = None if meta.get("cpu_time") is None else float(meta["cpu_time"])
        prov = meta.get("provenance") or {}
        if not isinstance(prov, dict):
            raise TypeError("provenance")
    except (TypeError, KeyError, ValueError) as exc:
        raise DamagedRecord(f"damaged record {meta_path.name}: missing or bad {exc}") from None
    if not isinstance(config, dict):
        raise DamagedRecord(f"damaged record {meta_path.name}: config is not an object")
    z = _read_npz(npz)
    missing = [k for k in ARRAYS if k not in z]
    if missing:
        raise DamagedRecord(f"damaged record {npz.name}: no array {', '.join(missing)}")
    if any(len(z[k]) != done for k in ("r_ex", "r_in", "reward", "beta")):
        raise DamagedRecord(
            f"damaged record {npz.name}: {len(z['r_ex'])} batches but {meta_path.name} "
            f"says {done} (an interrupted write?)"
        )
    extra = {k[len("r_in_") :]: z[k] for k in sorted(z) if k.startswith("r_in_")}
    return RunResult(
        **{k: z[k] for k in ARRAYS}, best_r_ex=best_r_ex, wall_time=wall, config=config,
        batches_done=done, r_in_by_irf=extra, unstable_episodes=unstable, cpu_time=cpu,
        loaded=True, provenance=prov,
    )  # fmt: skip


def warn_damaged(exc: DamagedRecord, action: str) -> None:
    """Report a damaged file as one warning line: ``<message>; <action>``."""
    logger.warning("warning: %s; %s", exc, action)


def load_complete(base: str | Path, config: dict[str, Any]) -> RunResult | None:
    """The complete record of ``config`` at ``base``, or None (a damaged one is reported)."""
    try:
        res = load_result(base)
    except FileNotFoundError:
        return None
    except DamagedRecord as exc:
        warn_damaged(exc, "the run is redone")
        return None
    same = canonical_config(res.config) == canonical_config(config)
    return res if res.complete and same else None


def load_records(out: str | Path, *, complete_only: bool = True) -> list[RunResult]:
    """Every run record in ``out``, sorted by name; damaged ones are skipped with a warning."""
    found = []
    for meta in run_files(out):
        try:
            res = load_result(meta)
        except FileNotFoundError:
            continue  # not a run record
        except DamagedRecord as exc:
            warn_damaged(exc, "skipped")
            continue
        if res.complete or not complete_only:
            found.append(res)
    return found


# -- checkpoints: a tree of plain values and arrays as JSON + npz ------------------------
_MARKERS = ("__array__", "__scalar__", "__float__", "__tuple__", "__dict__")


def _encode(value: Any, arrays: dict[str, np.ndarray]) -> Any:
    if isinstance(value, np.ndarray):
        if value.dtype.hasobject:
            raise TypeError("a checkpoint cannot hold object arrays")
        key = f"a{len(arrays)}"
        arrays[key] = value
        return {"__array__": key}
    if isinstance(value, np.generic):  # before float: np.float64 is a float
        key = f"a{len(arrays)}"
        arrays[key] = np.asarray(value)
        return {"__scalar__": key}
    if isinstance(value, float) and not math.isfinite(value):
        return {"__float__": repr(value)}
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, tuple):
        return {"__tuple__": [_encode(v, arrays) for v in value]}
    if isinstance(value, list):
        return [_encode(v, arrays) for v in value]
    if isinstance(value, dict):
        if not all(isinstance(k, str) for k in value):
            raise TypeError(f"a checkpoint's dict keys must be str, got {list(value)!r}")
        enc = {k: _encode(v, arrays) for k, v in value.items()}
        return {"__dict__": enc} if len(enc) == 1 and next(iter(enc)) in _MARKERS else enc
    raise TypeError(f"a checkpoint cannot hold a {type(value).__name__}")


def _decode(value: Any, arrays: Mapping[str, np.ndarray]) -> Any:
    if isinstance(value, list):
        return [_decode(v, arrays) for v in value]
    if not isinstance(value, dict):
        return value
    if len(value) == 1:
        (key, inner), = value.items()  # fmt: skip
        if key == "__array__":
            return arrays[inner]
        if key == "__scalar__":
            return arrays[inner][()]
        if key == "__float__":
            return float(inner)
        if key == "__tuple__":
            return tuple(_decode(v, arrays) for v in inner)
        if key == "__dict__":
            return {k: _decode(v, arrays) for k, v in inner.items()}
    return {k: _decode(v, arrays) for k, v in value.items()}


def _ckpt(base: Path) -> tuple[Path, Path]:
    return _with(base, ".ckpt.npz"), _with(base, ".ckpt.json")


def save_checkpoint(base: str | Path, state: dict[str, Any]) -> None:
    """Write ``state`` (plain values, numpy arrays and scalars) as ``base.ckpt.npz/.json``.

    The npz is written first; both carry the same token, so a checkpoint
    interrupted between the two writes is recognised (and ignored) on loading.
    """
    npz, meta = _ckpt(_base(base))
    arrays: dict[str, np.ndarray] = {}
    tree = _encode(state, arrays)
    token = f"{os.getpid()}-{time.time_ns()}"
    save_npz(npz, __token__=np.array(token), **arrays)
    write_json(meta, {"token": token, "state": tree})


def load_checkpoint(base: str | Path, config: dict[str, Any]) -> dict[str, Any] | None:
    """The checkpoint state of ``config`` at ``base``, or None (a damaged one is reported)."""
    npz, meta = _ckpt(_base(base))
    if not npz.exists() or not meta.exists():
        return None
    try:
        doc = _read_json(meta)
        arrays = _read_npz(npz)
        if not isinstance(doc, dict) or "state" not in doc:
            raise DamagedRecord(f"damaged record {meta.name}: not a checkpoint")
        if str(arrays.get("__token__")) != doc.get("token"):
            raise DamagedRecord(f"damaged record {npz.name}: does not match {meta.name}")
        state = _decode(doc["state"], arrays)
    except DamagedRecord as exc:
        warn_damaged(exc, "the run starts afresh")
        return None
    except KeyError as exc:
        warn_damaged(DamagedRecord(f"damaged record {npz.name}: no array {exc}"), "starts afresh")
        return None
    if not isinstance(state, dict) or not isinstance(state.get("config"), dict):
        return None
    return state if canonical_config(state["config"]) == canonical_config(config) else None


def remove_checkpoint(base: str | Path) -> None:
    for p in _ckpt(_base(base)):
        p.unlink(missing_ok=True)
    # a checkpoint of the earlier pickle layout is ours too, and now useless
    _with(_base(base), ".ckpt").unlink(missing_ok=True)


def tidy_complete(base: str | Path) -> None:
    """Remove the checkpoint and stale lock a process killed after completing a run left."""
    base = _base(base)
    leftovers = [*_ckpt(base), _with(base, ".lock"), _with(base, ".ckpt")]
    if any(p.exists() for p in leftovers):
        lock = RunLock(base)
        if lock.try_acquire():  # not if someone recomputes it right now
            try:
                remove_checkpoint(base)
                clean_temp(base.parent, only=base.name)
            finally:
                lock.release()


# -- locks -----------------------------------------------------------------------------
def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    except (OSError, OverflowError):
        return False
    return True


class RunLock:
    """``<run_id>.lock``: only its holder computes the run.

    Created atomically (``O_CREAT | O_EXCL``) and holding ``{"pid", "host",
    "time"}``. A lock is stale, and is broken by the next process that wants
    it, when its process is gone (same host) or when its holder has not
    refreshed it for ``stale_after`` seconds (another host; the holder touches
    the file at least every ``stale_after / 10`` seconds while it computes).

    Parameters
    ----------
    base : path of the run without suffix (``DIR/<run_id>``).
    stale_after : seconds without a refresh after which another host's lock is stale.
    """

    def __init__(self, base: str | Path, stale_after: float = 600.0) -> None:
        self.path = _with(_base(base), ".lock")
        self.stale_after = float(stale_after)
        self._held = False
        self._touched = 0.0

    @property
    def held(self) -> bool:
        return self._held

    def holder(self) -> dict[str, Any] | None:
        """The lock's content, or None if it is absent or unreadable."""
        try:
            info = json.loads(self.path.read_text())
        except (OSError, ValueError):
            return None
        return info if isinstance(info, dict) else None

    def is_stale(self) -> bool:
        """True if the lock exists but its holder is gone (see the class docstring)."""
        try:
            age = time.time() - self.path.stat().st_mtime
        except FileNotFoundError:
            return False
        info = self.holder()
        if info is None:  # being written right now, or garbage left by a crash
            return age > 60.0
        if info.get("host") == socket.gethostname() and isinstance(info.get("pid"), int):
            return not _pid_alive(info["pid"])
        return age > self.stale_after

    def _break_stale(self) -> bool:
        """Remove a stale lock; a ``.break`` file keeps two breakers from racing."""
        breaker = _with(self.path, ".break")
        try:
            fd = os.open(breaker, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            try:
                if time.time() - breaker.stat().st_mtime > 60.0:  # its breaker died
                    breaker.unlink(missing_ok=True)
            except FileNotFoundError:
                pass
            return False
        try:
            os.close(fd)
            if self.is_stale():  # again, now that no one else can break it
                self.path.unlink(missing_ok=True)
                return True
            return False
        finally:
            breaker.unlink(missing_ok=True)

    def try_acquire(self) -> bool:
        """Take the lock if it is free (or stale); True on success."""
        if self._held:
            return True
        for _ in range(3):
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                if self.is_stale() and self._break_stale():
                    continue
                return False
            info = {
                "pid": os.getpid(), "host": socket.gethostname(),
                "time": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            }  # fmt: skip
            with os.fdopen(fd, "w") as f:
                json.dump(info, f)
            self._held = True
            self._touched = time.monotonic()
            return True
        return False

    def acquire(self, *, wait: bool = True, poll: float = 0.5) -> bool:
        """Take the lock; with ``wait`` block until it is free, else raise :class:`RunLocked`.

        Returns True if it had to wait (another process held it).
        """
        if self.try_acquire():
            return False
        if not wait:
            info = self.holder() or {}
            raise RunLocked(
                f"{self.path.name} is held by pid {info.get('pid')} on {info.get('host')} "
                f"since {info.get('time')}"
            )
        while not self.try_acquire():
            time.sleep(poll)
        return True

    def refresh(self) -> None:
        """Touch the lock (at most every ``stale_after / 10`` s) to show its holder lives."""
        now = time.monotonic()
        if self._held and now - self._touched > self.stale_after / 10:
            try:
                os.utime(self.path)
            except FileNotFoundError:
                pass
            self._touched = now

    def release(self) -> None:
        if self._held:
            self.path.unlink(missing_ok=True)
            self._held = False

    def __enter__(self) -> RunLock:
        self.acquire()
        return self

    def __exit__(self, *exc: Any) -> None:
        self.release()


class RunSlot:
    """A run's place in a results folder, used as ``with RunSlot(...) as slot:``.

    On entering: :attr:`record` is the complete record of ``config`` if there
    is one (and ``resume``); otherwise the run's lock is taken (waiting for
    another holder if ``wait``, else :class:`RunLocked`), a killed writer's
    temporary files are removed and :attr:`checkpoint` is the run's checkpoint
    state, if any. On leaving the lock is released. ``base=None`` (no folder)
    gives an empty slot whose writes do nothing.
    """

    def __init__(
        self, base: str | Path | None, config: dict[str, Any], *, resume: bool = True,
        wait: bool = True,
    ) -> None:  # fmt: skip
        self.base = None if base is None else _base(base)
        self.config = config
        self.resume = resume
        self.wait = wait
        self.record: RunResult | None = None
        self.checkpoint: dict[str, Any] | None = None
        self._lock: RunLock | None = None
        self._keep_complete = False  # never overwrite a complete record with a partial one
        self._started = provenance.utc_now()
        self._earlier: list[dict[str, Any]] = []
        self._resumed_at: int | None = None

    def __enter__(self) -> RunSlot:
        if self.base is None:
            return self
        done = load_complete(self.base, self.config)
        if done is not None and self.resume:
            tidy_complete(self.base)
            self.record = done
            return self
        self.base.parent.mkdir(parents=True, exist_ok=True)
        self._lock = RunLock(self.base)
        if self._lock.acquire(wait=self.wait):  # another process computed it meanwhile
            done = load_complete(self.base, self.config)
            if done is not None and self.resume:
                self._lock.release()
                self.record = done
                return self
        self._keep_complete = done is not None
        clean_temp(self.base.parent, only=self.base.name)
        if self.resume:
            self.checkpoint = load_checkpoint(self.base, self.config)
        if self.checkpoint is not None:
            self._resumed_from(self.checkpoint)
        return self

    def _resumed_from(self, state: dict[str, Any]) -> None:
        """Keep the earlier sessions' provenance; one line if another build wrote it."""
        try:
            meta = json.loads(_with(self.base, ".json").read_text())
            prev = meta.get("provenance") if isinstance(meta, dict) else None
        except (OSError, ValueError):
            prev = None
        prev = prev if isinstance(prev, dict) else None
        done = state.get("done")
        self._resumed_at = int(done) if isinstance(done, (int, float)) else None
        if prev:
            self._earlier = [*prev.get("earlier", []), {k: v for k, v in prev.items()
                                                        if k != "earlier"}]  # fmt: skip
        now = provenance.collect()
        if not provenance.same_build(prev, now):
            at = f" at batch {self._resumed_at}" if self._resumed_at is not None else ""
            logger.warning("note: resuming %s%s, written by %s, with %s", self.base.name, at,
                           provenance.describe(prev), provenance.describe(now))  # fmt: skip

    def _stamp(self, res: RunResult) -> None:
        prov = provenance.collect(started=self._started)
        if self._resumed_at is not None:
            prov["resumed_at_batch"] = self._resumed_at
        if self._earlier:
            prov["earlier"] = self._earlier
        res.provenance = prov

    def save_checkpoint(self, res: RunResult, state: dict[str, Any]) -> None:
        """Write the partial record ``res`` and the checkpoint ``state``."""
        if self.base is None:
            return
        self._stamp(res)
        if not self._keep_complete:
            save_result(res, self.base)
        save_checkpoint(self.base, state)

    def save_final(self, res: RunResult) -> None:
        """Write the complete record and drop the checkpoint."""
        if self.base is None:
            return
        self._stamp(res)
        save_result(res, self.base)
        remove_checkpoint(self.base)

    def refresh(self) -> None:
        """Show that the lock's holder still lives (see :meth:`RunLock.refresh`)."""
        if self._lock is not None:
            self._lock.refresh()

    def __exit__(self, *exc: Any) -> None:
        if self._lock is not None:
            self._lock.release()


# -- temporary files of killed writers -----------------------------------------------
def _run_base_of(name: str) -> str:
    for suffix in (".ckpt.npz", ".ckpt.json", ".npz", ".json", ".ckpt"):
        if name.endswith(suffix):
            return name[: -len(suffix)]
    return name


def clean_temp(out: str | Path, *, only: str | None = None, min_age: float = 60.0) -> list[Path]:
    """Remove temporary files that a killed writer left in ``out``; returns them.

    A temporary file (``.<name>.<random>.tmp``, named by
    :func:`infomotiv._io.atomic_write`) is removed when it is older than
    ``min_age`` seconds (a write takes milliseconds; a younger one may belong
    to a live writer that holds no lock, e.g. an earlier version's sweep) and,
    for a run's file, its run's lock is not held by a live process. ``only``
    removes every temporary file of that one run_id, whatever its age (the
    caller holds the run's lock, so no one else writes them).
    """
    removed = []
    for p in Path(out).iterdir() if Path(out).is_dir() else ():
        target = temp_target(p.name)
        if target is None:
            continue
        run = _run_base_of(target)
        if only is not None:
            if run != only:
                continue
        else:
            try:
                if time.time() - p.stat().st_mtime < min_age:
                    continue
            except FileNotFoundError:
                continue
            lock = RunLock(Path(out) / run)
            if target != MANIFEST and lock.path.exists() and not lock.is_stale():
                continue
        try:
            p.unlink()
            removed.append(p)
        except FileNotFoundError:
            pass
    return removed


# -- the manifest ----------------------------------------------------------------------
def read_manifest(out: str | Path) -> dict[str, Any] | None:
    """``DIR/sweep.json``, or None if absent or unreadable."""
    try:
        doc = json.loads((Path(out) / MANIFEST).read_text())
    except (OSError, ValueError):
        return None
    return doc if isinstance(doc, dict) else None


def write_manifest(
    out: str | Path, axes: list[str], fixed: dict[str, Any], source: str | None
) -> dict[str, Any]:
    """Write ``DIR/sweep.json`` atomically, merged with the one already there.

    ``{"axes": [...], "fixed": {...}, "source": ..., "updated": ISO time}``: the
    axes of both sweeps (in order of appearance); a fixed value the two sweeps
    disagree on becomes an axis.
    """
    old = read_manifest(out) or {}
    all_axes = list(old.get("axes", []))
    all_axes += [a for a in axes if a not in all_axes]
    merged = dict(fixed)
    old_fixed = old.get("fixed", {}) if isinstance(old.get("fixed"), dict) else {}
    for key in set(old_fixed) | set(merged):
        if key in old_fixed and key in merged and old_fixed[key] == merged[key]:
            continue
        if key in old_fixed or (old and key in merged):
            merged.pop(key, None)
            if key not in all_axes:
                all_axes.append(key)
    doc = {
        "axes": all_axes,
        "fixed": jsonable(merged),
        "source": source if source is not None or not old else old.get("source"),
        "updated": datetime.now(timezone.utc).isoformat(timespec="seconds"),
    }
    write_json(Path(out) / MANIFEST, doc)
    return doc


def run_files(out: str | Path) -> Iterator[Path]:
    """The record json files of ``out`` (not checkpoints, not the manifest)."""
    for meta in sorted(Path(out).glob("*.json")):
        if meta.name != MANIFEST and not meta.name.endswith(".ckpt.json"):
            yield meta
