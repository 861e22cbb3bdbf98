"""Benchmark: the first run after a fresh install (issue 24), numba compilation included.

A 1-batch cart-pole PI run (``experiments.run(irf="pi", gamma=0.0125,
batches=1)``) in a new Python process on a fresh copy of the package (no
numba cache: what ``pip install .`` gives), CPU seconds of that process
(user + sys: import, compilation and the batch). With ``--baseline REV`` the
same is measured for the package at git revision REV, alternately with this
checkout's, so the load of a shared machine hits both alike. Numba's compile
events give the kernels that took longest (``--detail``).

With ``--pip`` the package is instead installed by ``pip install .`` into a
new venv (its dependencies taken from this interpreter's site-packages through
a ``.pth`` file, so nothing is downloaded), with an empty numba cache folder
(``INFOMOTIV_CACHE_DIR``); only the child's CPU is counted, not pip's.

Run:  python benchmarks/bench_first_run.py [--baseline a5df18c] [--rounds 2] [--detail] [--pip]
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import site
import statistics
import subprocess
import sys
import sysconfig
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

CHILD = r"""
import time, sys
rec = []
if DETAIL:
    from numba.core import event

    class Listener(event.Listener):
        def __init__(self):
            self.start = {}

        def on_start(self, ev):
            self.start[id(ev.data["dispatcher"]), str(ev.data["args"])] = time.process_time()

        def on_end(self, ev):
            key = id(ev.data["dispatcher"]), str(ev.data["args"])
            took = time.process_time() - self.start.pop(key)
            rec.append((took, ev.data["dispatcher"].py_func.__qualname__))

    event.register("numba:compile", Listener())
from infomotiv import experiments
import infomotiv
assert infomotiv.__file__.startswith(sys.argv[1]), infomotiv.__file__
experiments.run(irf="pi", gamma=0.0125, batches=1, seed=0)
for took, name in sorted(rec, reverse=True)[:8]:
    print(f"    {took:5.2f} s  {name} (with what it calls)")
"""


def fresh_copy(rev: str | None, into: Path) -> None:
    """The package of this checkout (rev None) or of git revision ``rev``, no numba cache."""
    if rev is None:
        shutil.copytree(ROOT / "infomotiv", into / "infomotiv",
                        ignore=shutil.ignore_patterns("__pycache__"))  # fmt: skip
    else:
        tar = subprocess.run(["git", "-C", str(ROOT), "archive", rev, "infomotiv"],
                             check=True, capture_output=True).stdout  # fmt: skip
        subprocess.run(["tar", "-x", "-C", str(into)], input=tar, check=True)


def pip_install(rev: str | None, into: Path) -> tuple[str, str]:
    """A new venv in ``into`` with the package ``pip install``-ed (not editable) from
    this checkout or ``rev``; returns (its python, the installed package's folder)."""
    src = into / "src"
    if rev is None:
        shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns(
            "__pycache__", ".venv", ".git", "site", "benchmarks", "docs", "tests"))  # fmt: skip
    else:
        src.mkdir()
        tar = subprocess.run(["git", "-C", str(ROOT), "archive", rev], check=True,
                             capture_output=True).stdout  # fmt: skip
        subprocess.run(["tar", "-x", "-C", str(src)], input=tar, check=True)
    venv = into / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    py = str(venv / "bin" / "python")
    purelib = subprocess.run([py, "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                             check=True, capture_output=True, text=True).stdout.strip()  # fmt: skip
    deps = [p for p in site.getsitepackages() if p != sysconfig.get_path("stdlib")]
    (Path(purelib) / "_deps.pth").write_text("\n".join(deps) + "\n")
    subprocess.run([py, "-m", "pip", "install", "-q", "--no-deps",
                    str(src)], check=True, capture_output=True)  # fmt: skip
    return py, str(Path(purelib) / "infomotiv")


def first_run(rev: str | None, detail: bool, pip: bool = False) -> float:
    """CPU seconds of the child process making the first run on a fresh copy."""
    with tempfile.TemporaryDirectory(prefix="first_run_") as d:
        env = dict(os.environ)
        env.pop("NUMBA_CACHE_DIR", None)
        if pip:
            py, pkg = pip_install(rev, Path(d))
            env["INFOMOTIV_CACHE_DIR"] = str(Path(d) / "numba-cache")
        else:
            fresh_copy(rev, Path(d))
            py, pkg = sys.executable, d
            env["PYTHONPATH"] = d
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        out = subprocess.run(
            [py, "-c", f"DETAIL = {detail}\n" + CHILD, pkg],
            env=env, cwd=d, check=True, capture_output=True, text=True,
        )  # fmt: skip
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        if detail:
            print(out.stdout, end="")
        return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--baseline", help="git revision to compare with (e.g. a5df18c)")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--detail", action="store_true", help="the longest compilations")
    ap.add_argument("--pip", action="store_true", help="pip install . into a new venv")
    args = ap.parse_args()
    times: dict[str, list[float]] = {"this checkout": [], f"at {args.baseline}": []}
    for _ in range(args.rounds):
        print("this checkout:", flush=True)
        times["this checkout"].append(first_run(None, args.detail, args.pip))
        print(f"  {times['this checkout'][-1]:.1f} CPU s", flush=True)
        if args.baseline:
            print(f"at {args.baseline}:", flush=True)
            times[f"at {args.baseline}"].append(first_run(args.baseline, args.detail, args.pip))
            print(f"  {times[f'at {args.baseline}'][-1]:.1f} CPU s", flush=True)
    mine = statistics.median(times["this checkout"])
    how = "pip install . in a new venv" if args.pip else "fresh copy"
    print(f"first 1-batch run, {how}: {mine:.1f} CPU s (median of {args.rounds}; "
          "target < 10)")  # fmt: skip
    if args.baseline:
        base = statistics.median(times[f"at {args.baseline}"])
        print(f"at {args.baseline}: {base:.1f} CPU s; ratio {mine / base:.2f}")


if __name__ == "__main__":
    main()
