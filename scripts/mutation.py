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
as such); ``--resume`` goes on from an earlier run of the target in ``<out>``
(its mutants and results kept; only the mutants not run yet, and those whose
tests changed since, are run), so a long target can be run in parts;
``--rerun-survivors`` runs only an earlier run's survivors again on a fresh copy
with the tests as they are now (new tests kill survivors; they cannot revive a
killed mutant, so the other verdicts stand) and merges the verdicts. Writes
``<out>/<target>.md``: the score and every survivor's diff.
"""

from __future__ import annotations

import argparse
import ast
import difflib
import json
import os
import re
import shutil
import signal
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
                "tests/test_results_stats.py", "tests/test_results_logrank.py",
                "tests/test_results_mutants.py"]),
    # the rest of learners/ (pgpe.py has its own target)
    "learners-rest": (["infomotiv/learners/random_search.py", "infomotiv/learners/base.py",
                      "infomotiv/learners/cma.py", "infomotiv/learners/_kernels.py"],
                      ["tests/test_learners.py", "tests/test_cma.py",
                       "tests/test_learners_mutants.py",
                       "tests/test_learners_rest_mutants.py"]),
    "estimators": (["infomotiv/estimators/"], ["tests/test_binned.py",
                   "tests/test_binned_depth.py", "tests/test_binned_edges.py", "tests/test_ksg.py",
                   "tests/test_ksg_depth.py", "tests/test_ksg_standardise.py",
                   "tests/test_pairwise.py"]),
    # estimators/ Python API files one at a time, each with the tests that exercise it
    # (the numba kernels are not mutated: mutmut skips decorated functions, and every
    # kernel is an @njit function)
    "est-base": (["infomotiv/estimators/base.py"], ["tests/test_binned.py", "tests/test_ksg.py",
                 "tests/test_gaussian.py", "tests/test_online.py", "tests/test_pairwise.py",
                 "tests/test_information_dynamics.py", "tests/test_estimators_mutants.py"]),
    "est-binned": (["infomotiv/estimators/binned.py"], ["tests/test_binned.py",
                   "tests/test_binned_depth.py", "tests/test_binned_edges.py",
                   "tests/test_estimators_mutants.py"]),
    "est-selection": (["infomotiv/estimators/selection.py"],
                      ["tests/test_information_dynamics.py", "tests/test_estimators_mutants.py"]),
    "est-gaussian": (["infomotiv/estimators/gaussian.py"], ["tests/test_gaussian.py",
                     "tests/test_estimators_mutants.py", "tests/test_ksg_gaussian_mutants.py"]),
    "est-pairwise": (["infomotiv/estimators/pairwise.py"], ["tests/test_pairwise.py",
                     "tests/test_estimators_mutants.py", "tests/test_pairwise_mutants.py"]),
    "est-ksg": (["infomotiv/estimators/ksg.py"], ["tests/test_ksg.py", "tests/test_ksg_depth.py",
                "tests/test_ksg_standardise.py", "tests/test_ksg_theiler.py",
                "tests/test_estimators_mutants.py", "tests/test_ksg_gaussian_mutants.py"]),
    "est-online": (["infomotiv/estimators/online.py"], ["tests/test_online.py",
                   "tests/test_estimators_mutants.py", "tests/test_online_mutants.py"]),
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


def _mutant_diffs(tree: Path, names: list[str]) -> dict[str, list[str]]:
    """Each mutant's changed lines, diffed from the mutated sources mutmut wrote under
    ``tree/mutants`` (its trampolined copy holds every mutant as a function next to the
    original, ``<f>__mutmut_orig``); much faster than one ``mutmut show`` per mutant."""
    funcs_by_file: dict[Path, dict[str, str]] = {}
    out: dict[str, list[str]] = {}
    for name in names:
        module, func = name.rsplit(".", 1)
        src = tree / "mutants" / Path(*module.split("."))
        src = src.with_suffix(".py") if src.with_suffix(".py").exists() else src / "__init__.py"
        if src not in funcs_by_file:
            text = src.read_text()
            lines = text.splitlines()
            funcs_by_file[src] = {
                n.name: "\n".join(lines[n.lineno - 1 : n.end_lineno])
                for n in ast.walk(ast.parse(text))
                if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))
            }
        funcs = funcs_by_file[src]
        base = func.rsplit("__mutmut_", 1)[0]
        mutant, orig = funcs.get(func), funcs.get(base + "__mutmut_orig")
        if mutant is None or orig is None:
            out[name] = ["(source not found)"]
            continue
        diff = difflib.unified_diff(
            orig.replace(base + "__mutmut_orig", base).splitlines(),
            mutant.replace(func, base).splitlines(),
            lineterm="",
            n=0,
        )
        out[name] = [ln for ln in diff if re.match(r"^[-+](?![-+])", ln)]
    return out


def run_target(
    target: str, minutes: float, out: Path, jobs: int, resume: bool = False,
    rerun_survivors: bool = False, report_only: bool = False,
) -> Path:  # fmt: skip
    paths, tests = TARGETS[target]
    tests = [t for t in tests if (ROOT / t).exists()]
    tree = out / target
    env = {**os.environ, "CI": "1", "NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
    earlier: dict[str, str] = {}
    names: list[str] = []
    if rerun_survivors:
        # a fresh tree with the tests as they are now, running only the earlier run's
        # survivors (and its timeouts, which a loaded machine can cause): new tests can
        # kill a survivor but not revive a killed mutant, so the earlier verdicts stand
        # for the others
        if not (tree / "mutants").is_dir():
            raise SystemExit(f"--rerun-survivors: no earlier run of {target} in {tree}")
        # a chain of reruns: the verdicts the last report gave (a rerun's mutmut knows
        # only the mutants it ran)
        saved = tree / "verdicts.json"
        earlier = json.loads(saved.read_text()) if saved.exists() else _results(tree, env)
        names = sorted(n for n, s in earlier.items() if s in ("survived", "timeout"))
        prev = tree.with_name(tree.name + ".prev")
        shutil.rmtree(prev, ignore_errors=True)
        tree.rename(prev)
    elif report_only:
        if not (tree / "mutants").is_dir():
            raise SystemExit(f"--report-only: no earlier run of {target} in {tree}")
    elif not (resume and (tree / "mutants").is_dir()):
        shutil.rmtree(tree, ignore_errors=True)
    tree.mkdir(parents=True, exist_ok=True)
    if report_only:
        saved = tree / "verdicts.json"  # the last report's (a rerun's mutmut knows fewer)
        known = json.loads(saved.read_text()) if saved.exists() else {}
        return _report(target, tree, out, env, known, [], False, 0.0, minutes, jobs)
    # with --resume the mutants and mutmut's results stay; the sources and tests are
    # copied afresh, and mutmut re-tests the mutants whose tests or functions changed
    _copy_tree(tree)
    with open(tree / "pyproject.toml", "a") as f:
        f.write(
            "\n[tool.mutmut]\n"
            f"paths_to_mutate = {_toml_list(paths)}\n"
            f"tests_dir = {_toml_list(tests)}\n"
            'pytest_add_cli_args = ["-p", "no:cacheprovider", "-m", "not slow"]\n'
            'also_copy = ["infomotiv/", "tests/", "examples/"]\n'
        )
    t0 = time.monotonic()
    rerun = f", rerunning {len(names)} survivors" if rerun_survivors else ""
    print(f"[{target}] mutmut on {paths}, tests {tests}{rerun}", flush=True)
    if not report_only and (not rerun_survivors or names):
        # its own process group, so that the time bound stops the forked mutant
        # workers too (killing mutmut alone leaves a running mutant behind)
        with open(tree / "mutmut.log", "w") as log:
            proc = subprocess.Popen(
                ["mutmut", "run", "--max-children", str(jobs), *names],
                cwd=tree, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True,
            )  # fmt: skip
            try:
                code = proc.wait(timeout=minutes * 60)
                if code:
                    # most often the unmutated tests fail under mutmut (its stats run)
                    print(f"[{target}] mutmut exited with {code}: see {tree / 'mutmut.log'}",
                          flush=True)  # fmt: skip
            except subprocess.TimeoutExpired:
                print(f"[{target}] time bound reached", flush=True)
                os.killpg(proc.pid, signal.SIGTERM)
                try:
                    proc.wait(timeout=30)
                except subprocess.TimeoutExpired:
                    os.killpg(proc.pid, signal.SIGKILL)
                    proc.wait()
    seconds = time.monotonic() - t0
    return _report(target, tree, out, env, earlier, names, rerun_survivors, seconds, minutes, jobs)


def _report(
    target: str, tree: Path, out: Path, env: dict, earlier: dict[str, str], names: list[str],
    rerun_survivors: bool, seconds: float, minutes: float, jobs: int,
) -> Path:  # fmt: skip
    paths, tests = TARGETS[target]
    tests = [t for t in tests if (ROOT / t).exists()]
    status = _results(tree, env)
    if rerun_survivors:
        status = {**earlier, **{n: status.get(n, "not checked") for n in names}}
    elif earlier:  # --report-only
        status = earlier
    (tree / "verdicts.json").write_text(json.dumps(status, indent=0, sort_keys=True))
    counts: dict[str, int] = {}
    for s in status.values():
        counts[s] = counts.get(s, 0) + 1
    killed, survived = counts.get("killed", 0), counts.get("survived", 0)
    score = 100.0 * killed / (killed + survived) if killed + survived else float("nan")
    what = f"{len(names)} earlier survivors rerun" if rerun_survivors else "run"
    lines = [
        f"# Mutation run: {target} ({', '.join(paths)})",
        "",
        f"- tests: {', '.join(tests)}",
        "- " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())),
        f"- score {score:.1f} % (killed / (killed + survived))",
        f"- {seconds / 60:.1f} min (bound {minutes:g} min), {jobs} workers, {what}",
        "",
        "## Survivors",
        "",
    ]
    survivors = sorted(n for n, s in status.items() if s == "survived")
    for name, body in _mutant_diffs(tree, survivors).items():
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
    p.add_argument(
        "--resume",
        action="store_true",
        help="keep an earlier run's mutants and results: run only the mutants "
        "not run yet and those whose tests changed",
    )
    p.add_argument(
        "--rerun-survivors",
        action="store_true",
        help="run an earlier run's survivors again, in a fresh copy with the tests as they "
        "are now (the earlier verdicts stand for the other mutants)",
    )
    p.add_argument(
        "--report-only", action="store_true", help="write the report of an earlier run only"
    )
    a = p.parse_args(argv)
    if a.list:
        for name, (paths, tests) in TARGETS.items():
            print(f"{name}: {' '.join(paths)}\n    tests: {' '.join(tests)}")
        return 0
    unknown = set(a.targets) - set(TARGETS)
    if unknown:
        p.error(f"unknown targets {sorted(unknown)}; choose from {sorted(TARGETS)}")
    for target in a.targets or list(TARGETS):
        run_target(
            target, a.minutes, a.out.resolve(), a.jobs, a.resume, a.rerun_survivors,
            a.report_only,
        )  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
