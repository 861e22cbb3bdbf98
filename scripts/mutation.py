"""Mutation testing of infomotiv's core modules with mutmut (not in CI: slow).

Each mutant is one small change to the source (``<`` -> ``<=``, a constant or
a default changed, an argument dropped, a string altered, ...); the module's
tests must fail on it ("killed"). A *surviving* mutant is either a gap in the
tests or a change that changes no result (an equivalent mutant);
docs/testing.md lists the survivors of the last run and what became of each.

The run works on a copy of the working tree (its tracked files, as they are
now) in ``<out>/<target>/``, so the checkout is never mutated; mutmut's config
is appended to the copy's pyproject.toml. Hypothesis runs under the ``ci``
profile (the day's fixed seed, tests/conftest.py), so a rerun on the same day
sees the same examples. mutmut runs the tests once, then forks one worker per
mutant (``--jobs`` at a time) and runs only the tests that reach the mutated
function.

Usage::

    pip install -e ".[mutation]"
    python scripts/mutation.py --list
    python scripts/mutation.py combiners pgpe --minutes 15 --jobs 2

``--minutes`` bounds each target's run (mutants not run by then are reported
as such). Writes ``<out>/<target>.md``: the score and every survivor's diff.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: target -> (paths to mutate, test files run on the mutants)
TARGETS = {
    "combiners": (["infomotiv/combiners.py"], ["tests/test_combiners.py",
                  "tests/test_combiners_mutants.py"]),
    "pgpe": (["infomotiv/learners/pgpe.py"], ["tests/test_learners.py",
             "tests/test_pgpe_variants.py", "tests/test_learners_mutants.py"]),
    "learners": (["infomotiv/learners/"], ["tests/test_learners.py",
                 "tests/test_pgpe_variants.py", "tests/test_cma.py",
                 "tests/test_learners_mutants.py"]),
    "results": (["infomotiv/experiments/results.py"], ["tests/test_results.py",
                "tests/test_results_stats.py", "tests/test_results_logrank.py"]),
    "estimators": (["infomotiv/estimators/"], ["tests/test_binned.py",
                   "tests/test_binned_depth.py", "tests/test_binned_edges.py", "tests/test_ksg.py",
                   "tests/test_ksg_depth.py", "tests/test_ksg_standardise.py",
                   "tests/test_pairwise.py"]),
}  # fmt: skip


def _copy_tree(dest: Path) -> None:
    """The tracked files of the working tree (as they are now) under ``dest``."""
    files = subprocess.run(
        ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
        cwd=ROOT,
        check=True,
        capture_output=True,
    ).stdout.split(b"\0")
    for f in filter(None, files):
        src = ROOT / f.decode()
        if src.is_file():
            out = dest / f.decode()
            out.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, out)


def _toml_list(items: list[str]) -> str:
    return "[" + ", ".join(f'"{i}"' for i in items) + "]"


def _results(tree: Path, env: dict) -> dict[str, str]:
    out = subprocess.run(
        ["mutmut", "results", "--all", "true"], cwd=tree, env=env, capture_output=True, text=True
    ).stdout
    return dict(re.findall(r"^\s*(\S+): (.+?)\s*$", out, flags=re.M))


def run_target(target: str, minutes: float, out: Path, jobs: int) -> Path:
    paths, tests = TARGETS[target]
    tests = [t for t in tests if (ROOT / t).exists()]
    tree = out / target
    shutil.rmtree(tree, ignore_errors=True)
    tree.mkdir(parents=True)
    _copy_tree(tree)
    with open(tree / "pyproject.toml", "a") as f:
        f.write(
            "\n[tool.mutmut]\n"
            f"paths_to_mutate = {_toml_list(paths)}\n"
            f"tests_dir = {_toml_list(tests)}\n"
            'pytest_add_cli_args = ["-p", "no:cacheprovider", "-m", "not slow"]\n'
            'also_copy = ["infomotiv/", "tests/", "examples/"]\n'
        )
    env = {**os.environ, "CI": "1", "NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
    t0 = time.monotonic()
    print(f"[{target}] mutmut on {paths}, tests {tests}", flush=True)
    try:
        subprocess.run(
            ["mutmut", "run", "--max-children", str(jobs)],
            cwd=tree, env=env, timeout=minutes * 60,
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )  # fmt: skip
    except subprocess.TimeoutExpired:
        print(f"[{target}] time bound reached", flush=True)
    seconds = time.monotonic() - t0
    status = _results(tree, env)
    counts: dict[str, int] = {}
    for s in status.values():
        counts[s] = counts.get(s, 0) + 1
    killed, survived = counts.get("killed", 0), counts.get("survived", 0)
    score = 100.0 * killed / (killed + survived) if killed + survived else float("nan")
    lines = [
        f"# Mutation run: {target} ({', '.join(paths)})",
        "",
        f"- tests: {', '.join(tests)}",
        "- " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())),
        f"- score {score:.1f} % (killed / (killed + survived))",
        f"- {seconds / 60:.1f} min (bound {minutes:g} min), {jobs} workers",
        "",
        "## Survivors",
        "",
    ]
    for name in sorted(n for n, s in status.items() if s == "survived"):
        diff = subprocess.run(
            ["mutmut", "show", name], cwd=tree, env=env, capture_output=True, text=True
        ).stdout
        body = [ln for ln in diff.splitlines() if re.match(r"^[-+](?![-+])", ln)]
        lines.append(f"### {name}\n\n```diff\n" + "\n".join(body) + "\n```\n")
    report = out / f"{target}.md"
    report.write_text("\n".join(lines) + "\n")
    print("\n".join(lines[:6]), flush=True)
    return report


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("targets", nargs="*", help=f"of {', '.join(TARGETS)} (default: all)")
    p.add_argument("--minutes", type=float, default=30.0, help="bound per target")
    p.add_argument("--jobs", type=int, default=2, help="mutants run at once")
    p.add_argument("--out", type=Path, default=Path("mutation-report"))
    p.add_argument("--list", action="store_true", help="list the targets and exit")
    a = p.parse_args(argv)
    if a.list:
        for name, (paths, tests) in TARGETS.items():
            print(f"{name}: {' '.join(paths)}\n    tests: {' '.join(tests)}")
        return 0
    unknown = set(a.targets) - set(TARGETS)
    if unknown:
        p.error(f"unknown targets {sorted(unknown)}; choose from {sorted(TARGETS)}")
    for target in a.targets or list(TARGETS):
        run_target(target, a.minutes, a.out.resolve(), a.jobs)
    return 0


if __name__ == "__main__":
    sys.exit(main())
