"""Atomic file writes: a result is either complete on disk or absent.

Everything is written to a temporary file in the target's directory, flushed
and fsynced, then moved into place with ``os.replace`` (atomic on POSIX and
Windows), so an interrupted write never leaves a half-written file and never
destroys the previous version.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any

import numpy as np

__all__ = [
    "atomic_write", "file_mode", "save_npy", "save_npz", "temp_target", "write_json", "write_text",
]  # fmt: skip

# atomic_write's temporary files: ".<target name>.<random>.tmp" in the target's directory
_TMP_PREFIX, _TMP_SUFFIX = ".", ".tmp"


def atomic_write(path: str | Path, write: Callable[[IO[bytes]], None]) -> Path:
    """Call ``write(f)`` on a temporary binary file, then move it to ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(
        prefix=f"{_TMP_PREFIX}{path.name}.", suffix=_TMP_SUFFIX, dir=path.parent
    )
    try:
        # mkstemp makes 0600 files; give the result the mode open() would have
        os.chmod(tmp, file_mode())
        with os.fdopen(fd, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return path


def temp_target(name: str) -> str | None:
    """The target file name of a temporary file of :func:`atomic_write`, else None.

    A writer killed mid-write (SIGKILL, power loss) leaves its temporary file
    behind; this recognises them for cleaning.
    """
    if not (name.startswith(_TMP_PREFIX) and name.endswith(_TMP_SUFFIX)):
        return None
    inner = name[len(_TMP_PREFIX) : -len(_TMP_SUFFIX)]
    target, sep, rand = inner.rpartition(".")
    return target if sep and target and rand else None


def file_mode() -> int:
    """0o666 less the process umask: the mode open() would give a new file."""
    try:  # Linux: read it without changing it (os.umask is process-wide)
        with open("/proc/self/status") as f:
            mask = next(int(ln.split()[1], 8) for ln in f if ln.startswith("Umask:"))
    except (OSError, StopIteration, ValueError):
        mask = os.umask(0)
        os.umask(mask)
    return 0o666 & ~mask


def save_npy(path: str | Path, array: Any) -> Path:
    """``np.save`` atomically (the name is kept as given, no .npy appended)."""
    return atomic_write(path, lambda f: np.save(f, np.asarray(array), allow_pickle=False))


def save_npz(path: str | Path, **arrays: Any) -> Path:
    """``np.savez_compressed`` atomically."""
    return atomic_write(path, lambda f: np.savez_compressed(f, **arrays))


def write_text(path: str | Path, text: str) -> Path:
    return atomic_write(path, lambda f: f.write(text.encode("utf-8")))


def write_json(path: str | Path, obj: Any) -> Path:
    return write_text(path, json.dumps(obj, indent=2, sort_keys=True) + "\n")
