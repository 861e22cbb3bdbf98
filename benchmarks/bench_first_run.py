"""Benchmark: the first run after a fresh install (issue 24), numba compilation included.

A 1-batch cart-pole PI run (``experiments.run(irf="pi", gamma=0.0125,
batches=1)``) in a new Python process on a fresh copy of the package (no
numba cache: what ``pip install .`` gives), CPU seconds of that process
(user + sys: import, compilation and the batch). With ``--baseline REV`` the
same is measured for the package at git revision REV, alternately with this
checkout's, so the load of a shared machine hits both alike. Numba's compile
events give the kernels that took longest (``--detail``).

Run:  python benchmarks/bench_first_run.py [--baseline a5df18c] [--rounds 2] [--detail]
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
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


def first_run(rev: str | None, detail: bool) -> float:
    """CPU seconds of the child process making the first run on a fresh copy."""
    with tempfile.TemporaryDirectory(prefix="first_run_") as d:
        fresh_copy(rev, Path(d))
        env = {**os.environ, "PYTHONPATH": d}
        env.pop("NUMBA_CACHE_DIR", None)
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        out = subprocess.run(
            [sys.executable, "-c", f"DETAIL = {detail}\n" + CHILD, d],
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
    args = ap.parse_args()
    times: dict[str, list[float]] = {"this checkout": [], f"at {args.baseline}": []}
    for _ in range(args.rounds):
        print("this checkout:", flush=True)
        times["this checkout"].append(first_run(None, args.detail))
        print(f"  {times['this checkout'][-1]:.1f} CPU s", flush=True)
        if args.baseline:
            print(f"at {args.baseline}:", flush=True)
            times[f"at {args.baseline}"].append(first_run(args.baseline, args.detail))
            print(f"  {times[f'at {args.baseline}'][-1]:.1f} CPU s", flush=True)
    mine = statistics.median(times["this checkout"])
    print(f"first 1-batch run, fresh copy: {mine:.1f} CPU s (median of {args.rounds}; "
          "target < 10)")  # fmt: skip
    if args.baseline:
        base = statistics.median(times[f"at {args.baseline}"])
        print(f"at {args.baseline}: {base:.1f} CPU s; ratio {mine / base:.2f}")


if __name__ == "__main__":
    main()
