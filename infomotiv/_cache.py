"""Where numba caches infomotiv's compiled kernels.

numba's default (``cache=True``) writes ``*.nbi``/``*.nbc`` files into a
``__pycache__`` folder beside each source file. Inside ``site-packages`` that
has two faults: ``pip uninstall`` leaves those files behind (they are not in
the wheel's RECORD), and the left-over ``infomotiv/`` folder then shadows an
editable install of the same package as a namespace package; and numba
checks only the source file of the function it loads, so a kernel whose
callee in another file changed (``_pairwise_kernels`` calls
``_binned_kernels``) is loaded stale.

So :func:`configure` (run by ``import infomotiv``) points numba at a cache
folder outside the package, keyed by infomotiv's version and a hash of the
source of every module that uses numba::

    <user cache>/infomotiv/numba/<version>-<hash of the numba modules>

A changed kernel, a changed callee or a reinstall of changed source gets a new
folder (and one recompilation); an unchanged one finds its kernels compiled.
(Kernels take everything else as arguments or from other numba modules: a
constant a kernel read from a module without numba would escape the hash.)
``NUMBA_CACHE_DIR`` set by the user is left as it is; ``INFOMOTIV_CACHE_DIR``
moves the root (default: ``$XDG_CACHE_HOME`` or ``~/.cache`` on Linux,
``~/Library/Caches`` on macOS, ``%LOCALAPPDATA%`` on Windows). numba's
setting is process-wide, so numba functions of other packages with
``cache=True`` imported in the same process cache there too.
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

__all__ = ["cache_root", "numba_cache_dir", "numba_source_hash", "configure"]

#: text that marks a module whose source the compiled kernels depend on
_NUMBA_MARKERS = (b"import numba", b"from numba", b"njit")


def cache_root() -> Path:
    """The user's cache folder for infomotiv (``INFOMOTIV_CACHE_DIR`` if set)."""
    given = os.environ.get("INFOMOTIV_CACHE_DIR")
    if given:
        return Path(given).expanduser()
    if sys.platform == "win32":
        base = Path(os.environ.get("LOCALAPPDATA") or Path.home() / "AppData" / "Local")
    elif sys.platform == "darwin":
        base = Path.home() / "Library" / "Caches"
    else:
        base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "infomotiv"


def numba_source_hash(package_dir: str | os.PathLike[str]) -> str:
    """SHA-256 (first 16 hex digits) of the relative paths and contents of the
    ``.py`` files under ``package_dir`` that use numba, in sorted order (not
    of ``package_dir/_cache.py``, this module)."""
    root = Path(package_dir)
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        if path.parent == root and path.name == "_cache.py":
            continue  # this module names numba but compiles nothing
        data = path.read_bytes()
        if any(m in data for m in _NUMBA_MARKERS):
            h.update(path.relative_to(root).as_posix().encode() + b"\0")
            h.update(hashlib.sha256(data).digest())
    return h.hexdigest()[:16]


def numba_cache_dir(
    package_dir: str | os.PathLike[str], version: str, root: str | os.PathLike[str] | None = None
) -> Path:
    """``root/numba/<version>-<numba_source_hash(package_dir)>``."""
    base = Path(root) if root is not None else cache_root()
    return base / "numba" / f"{version}-{numba_source_hash(package_dir)}"


def configure(package_dir: str | os.PathLike[str], version: str) -> Path | None:
    """Point numba's cache at :func:`numba_cache_dir` unless the user set
    ``NUMBA_CACHE_DIR`` (or the folder cannot be created: numba's default then).
    Returns the folder used, or None. Sets the environment variable, so worker
    processes inherit it, and numba's config if numba is already imported."""
    current = os.environ.get("NUMBA_CACHE_DIR")
    root = cache_root()
    if current and not _inside(Path(current), root / "numba"):
        return None  # the user's choice
    try:
        target = numba_cache_dir(package_dir, version, root)
        target.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    os.environ["NUMBA_CACHE_DIR"] = str(target)
    numba = sys.modules.get("numba")
    if numba is not None:  # imported before infomotiv: its config was read already
        numba.config.CACHE_DIR = str(target)
    return target


def _inside(path: Path, root: Path) -> bool:
    try:
        path.resolve().relative_to(root.resolve())
    except ValueError:
        return False
    return True
