"""What produced a run record: its ``provenance`` (in the record's JSON, beside
the config, never in it: run ids hash the config alone).

``collect()`` gives infomotiv's version, the git commit and a dirty flag when
infomotiv is imported from a git checkout (an editable install) or was built
from one (``pip install .`` of a checkout stamps ``infomotiv/_build.json``),
the versions of Python, numpy, scipy, numba and mujoco (and of pycma and dask
where the run's process imported them), the platform and CPU model, the
command line (or the API entry point and the script that called it):

.. code-block:: json

    {"infomotiv": "0.1.0", "git": {"commit": "a5df18c...", "dirty": false},
     "python": "3.11.7", "packages": {"numpy": "2.1.3", "...": "..."},
     "platform": "Linux-6.1.0-x86_64-with-glibc2.36", "cpu": "AMD EPYC 7B13",
     "cpu_count": 2, "command": "infomotiv sweep paper:cartpole-B --scale 0.1",
     "entry": "infomotiv.experiments.sweep",
     "started": "2026-12-18T22:41:50Z", "ended": "2026-12-18T22:44:03Z"}

A run resumed from a checkpoint also has ``resumed_at_batch`` and
``earlier``, the provenance of each earlier session (oldest first).
Records written before provenance was kept have none; they load all the same.
:func:`folder_warnings` reads a results folder's provenance and says, one line
each, when it mixes infomotiv versions or configurations that differ beyond
the grid axes.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import functools
import json
import os
import platform
import shlex
import subprocess
import sys
import threading
from collections.abc import Iterator, Mapping, Sequence
from importlib import metadata
from pathlib import Path
from typing import Any

__all__ = [
    "collect", "utc_now", "command_line", "calling", "read_provenance", "folder_warnings",
    "describe", "same_build",
]  # fmt: skip

#: the packages whose versions every record states
PACKAGES = ("numpy", "scipy", "numba", "mujoco")
#: imported module -> distribution, stated where the run's process used them
OPTIONAL = {"cma": "cma", "distributed": "dask"}

# set by the sweep that dispatched this run; per thread, since a threaded engine
# (or two sweeps in one process) runs several at once
_CALL = threading.local()


def utc_now() -> str:
    """The current time, UTC, ISO 8601 to the second (``2026-12-18T22:41:50Z``)."""
    return _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")


def command_line(argv: Sequence[str] | None = None) -> str:
    """The process's command line, shell-quoted; ``infomotiv ...`` for the CLI,
    ``python ARGS`` otherwise."""
    argv = list(sys.argv if argv is None else argv)
    if not argv:
        return "python"
    head = Path(argv[0])
    if head.name in ("infomotiv", "infomotiv.exe") or head.parts[-2:] == ("cli", "__init__.py"):
        return shlex.join(["infomotiv", *argv[1:]])
    return shlex.join(["python", *argv])


@contextlib.contextmanager
def calling(call: Mapping[str, str] | None) -> Iterator[None]:
    """Within the block, records state ``call`` (``command``, ``entry``): a sweep's
    worker writes the command line of the process that started the sweep."""
    before = getattr(_CALL, "call", None)
    _CALL.call = dict(call) if call else None
    try:
        yield
    finally:
        _CALL.call = before


def this_call(entry: str) -> dict[str, str]:
    """``{"command": command_line(), "entry": entry}``, or the dispatching sweep's."""
    call = getattr(_CALL, "call", None)
    return dict(call) if call else {"command": command_line(), "entry": entry}


def _version(dist: str) -> str | None:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return None


@functools.lru_cache(maxsize=1)
def cpu_model() -> str:
    """The CPU's model name (``platform.processor()`` where it is not found)."""
    try:
        if sys.platform.startswith("linux"):
            for line in Path("/proc/cpuinfo").read_text().splitlines():
                key, _, value = line.partition(":")
                if key.strip() in ("model name", "Model", "cpu model", "Hardware"):
                    return value.strip()
        elif sys.platform == "darwin":
            out = subprocess.run(["sysctl", "-n", "machdep.cpu.brand_string"],
                                 capture_output=True, text=True, timeout=5)  # fmt: skip
            if out.returncode == 0 and out.stdout.strip():
                return out.stdout.strip()
    except (OSError, subprocess.SubprocessError):
        pass
    return platform.processor() or platform.machine() or "unknown"


def _git(root: Path, *args: str) -> str | None:
    try:
        out = subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True,
                             timeout=10)  # fmt: skip
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout if out.returncode == 0 else None


@functools.lru_cache(maxsize=4)
def git_state(package: Path | None = None) -> dict[str, Any] | None:
    """``{"commit": sha, "dirty": bool, "from": ...}`` of the git checkout the
    package (default: infomotiv) is imported from (``"checkout"``), else of the
    one it was built from (``"build"``: ``_build.json``), else None."""
    package = Path(__file__).resolve().parents[1] if package is None else Path(package)
    root = package.parent
    if (root / ".git").exists() and (root / "pyproject.toml").exists():
        commit = _git(root, "rev-parse", "HEAD")
        status = _git(root, "status", "--porcelain", "--untracked-files=no")
        if commit and status is not None:
            return {"commit": commit.strip(), "dirty": bool(status.strip()), "from": "checkout"}
    stamp = package / "_build.json"
    try:
        doc = json.loads(stamp.read_text())
    except (OSError, ValueError):
        return None
    if isinstance(doc, dict) and isinstance(doc.get("commit"), str):
        return {"commit": doc["commit"], "dirty": bool(doc.get("dirty")), "from": "build"}
    return None


@functools.lru_cache(maxsize=1)
def _static() -> dict[str, Any]:
    from .. import __version__

    return {
        "infomotiv": __version__,
        "git": git_state(),
        "python": platform.python_version(),
        "packages": {p: _version(p) for p in PACKAGES},
        "platform": platform.platform(),
        "cpu": cpu_model(),
        "cpu_count": os.cpu_count(),
    }


def collect(entry: str = "infomotiv.experiments.run", *, started: str | None = None,
            ended: str | None = None) -> dict[str, Any]:  # fmt: skip
    """The provenance of a record written now by this process (module docstring)."""
    doc = json.loads(json.dumps(_static()))  # a deep copy
    for module, dist in OPTIONAL.items():
        if module in sys.modules:
            doc["packages"][dist] = _version(dist)
    doc.update(this_call(entry))
    doc["started"] = started
    doc["ended"] = ended or utc_now()
    return doc


def describe(prov: Mapping[str, Any] | None) -> str:
    """``infomotiv 0.1.0 (commit a5df18c, dirty)``, or a note that there is none."""
    if not prov:
        return "an infomotiv that kept no provenance"
    text = f"infomotiv {prov.get('infomotiv', '?')}"
    git = prov.get("git")
    if isinstance(git, Mapping) and git.get("commit"):
        text += f" (commit {str(git['commit'])[:7]}{', dirty' if git.get('dirty') else ''})"
    return text


def same_build(a: Mapping[str, Any] | None, b: Mapping[str, Any] | None) -> bool:
    """Whether two provenances name the same infomotiv version and git commit."""
    if not a or not b:
        return False

    def commit(p: Mapping[str, Any]) -> Any:
        git = p.get("git")
        return git.get("commit") if isinstance(git, Mapping) else None

    return a.get("infomotiv") == b.get("infomotiv") and commit(a) == commit(b)


def read_provenance(directory: str | Path) -> dict[str, dict[str, Any] | None]:
    """run_id -> the provenance of each run record in ``directory`` (None where the
    record has none or its JSON cannot be read)."""
    out: dict[str, dict[str, Any] | None] = {}
    for meta in sorted(Path(directory).glob("*.json")):
        if meta.name == "sweep.json" or meta.name.endswith(".ckpt.json"):
            continue
        try:
            doc = json.loads(meta.read_text())
        except (OSError, ValueError):
            continue
        if isinstance(doc, dict) and "config" in doc:
            prov = doc.get("provenance")
            out[meta.stem] = prov if isinstance(prov, dict) else None
    return out


def _flat(config: Mapping[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in config.items():
        if k.endswith("_params") and isinstance(v, Mapping):
            out.update({f"{k}.{kk}": vv for kk, vv in v.items()})
        else:
            out[k] = v
    return out


def folder_warnings(
    directory: str | Path, configs: Mapping[str, Mapping[str, Any]], axes: Sequence[str]
) -> list[str]:
    """One line per problem of a results folder: its records were written by
    several infomotiv versions, or its configurations (run_id -> config)
    differ in more than the grid ``axes`` and the seed."""
    lines = []
    prov = read_provenance(directory)
    versions: dict[str, int] = {}
    for run in configs:
        p = prov.get(run)
        key = str(p.get("infomotiv")) if p else "no provenance (an earlier infomotiv)"
        versions[key] = versions.get(key, 0) + 1
    if len(versions) > 1:
        shown = ", ".join(f"{v} ({n} runs)" for v, n in sorted(versions.items()))
        lines.append(f"{directory} mixes records of several infomotiv versions: {shown}")
    # run() copies gamma into the combiner's parameters: an axis there too
    skip = {*axes, "seed", "irf", "gamma", "combiner_params.gamma"}
    flat = [_flat(c) for c in configs.values()]
    keys = sorted(set().union(*flat) - skip) if flat else []
    differ = [k for k in keys if len({json.dumps(f.get(k), sort_keys=True) for f in flat}) > 1]
    if differ:
        lines.append(
            f"{directory} mixes configurations that differ beyond the grid axes, in "
            f"{', '.join(differ)}: its cells pool unlike runs"
        )
    return lines
