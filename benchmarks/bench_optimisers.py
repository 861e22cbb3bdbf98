"""Benchmark: how well the learners optimise, side by side with EvoTorch and pycma.

Test functions (minimised; the learners maximise -f), from a fixed start x0
with a fixed initial sigma, up to a fixed budget of evaluations, 3 seeds each:

* sphere, n = 10, x0 = (3, ..., 3), sigma 1, 20000 evaluations;
* Rosenbrock, n = 2, x0 = (-1.2, 1), sigma 0.5, 20000 evaluations;
* Rosenbrock, n = 10, x0 = 0, sigma 0.5, 30000 evaluations;
* Rastrigin, n = 10, x0 = (3, ..., 3), sigma 2, 30000 evaluations
  (multimodal: solved only if the global basin is found).

"Solved" means an evaluated point with f < 1e-6; the table gives how many
seeds solved, the median evaluations to get there (over the solved seeds),
the median best f at the budget and the median seconds per 1000 evaluations
(the learner's own cost: f is trivial). Cart-pole swing-up (controller B, no
intrinsic reward): mean R_ex over the last 10 % of a budget of 12000 episodes
(3000 PGPE batches of 4), 3 seeds.

Learners (each peer runs the same algorithm with the same settings):

* infomotiv ``pgpe`` as in the paper (2 pairs, alpha 0.1, max-reward
  normalisation, plain steps);
* infomotiv ``pgpe`` with centred ranks, ClipUp and sigma_max_change 0.2
  (``pgpe-clipup``) and its peer, EvoTorch's functional PGPE with
  ``ranking_method="centered"``, ``optimizer="clipup"``,
  ``stdev_max_change=0.2``, symmetric sampling: both with 10 pairs
  (population 20; cart-pole 2 pairs), center learning rate 0.05 (cart-pole
  0.1), max_speed twice that, stdev learning rate 0.1;
* infomotiv ``cma`` (and ``diagonal=True``) and its peer, pycma's
  ``CMAEvolutionStrategy`` used directly with the same x0, sigma0 and default
  population.

Run:  python benchmarks/bench_optimisers.py [--seeds 3] [--no-cartpole] [--out results.json]
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import platform
import statistics
import sys
import time
from collections.abc import Callable

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from infomotiv import learners  # noqa: E402

TARGET = 1e-6


def sphere(x: np.ndarray) -> np.ndarray:
    return np.sum(x**2, axis=1)


def rosenbrock(x: np.ndarray) -> np.ndarray:
    return np.sum(100.0 * (x[:, 1:] - x[:, :-1] ** 2) ** 2 + (1.0 - x[:, :-1]) ** 2, axis=1)


def rastrigin(x: np.ndarray) -> np.ndarray:
    return 10.0 * x.shape[1] + np.sum(x**2 - 10.0 * np.cos(2 * np.pi * x), axis=1)


PROBLEMS = {
    "sphere-10": (sphere, np.full(10, 3.0), 1.0, 20000),
    "rosenbrock-2": (rosenbrock, np.array([-1.2, 1.0]), 0.5, 20000),
    "rosenbrock-10": (rosenbrock, np.zeros(10), 0.5, 30000),
    "rastrigin-10": (rastrigin, np.full(10, 3.0), 2.0, 30000),
}

# an ask/tell pair: ask() -> (pop, n) array; tell(rewards), higher is better
AskTell = tuple[Callable[[], np.ndarray], Callable[[np.ndarray], None]]


def infomotiv_learner(name: str, **params: object) -> Callable[..., AskTell]:
    def make(x0: np.ndarray, sigma0: float, seed: int) -> AskTell:
        opt = learners.get(name, mu_init=x0, sigma_init=sigma0, seed=seed, **params)
        return opt.ask, opt.tell

    return make


def pycma_direct(x0: np.ndarray, sigma0: float, seed: int) -> AskTell:
    import cma

    es = cma.CMAEvolutionStrategy(x0, sigma0, {"seed": seed + 1, "verbose": -9, "verb_log": 0})
    pending: list = []

    def ask() -> np.ndarray:
        pending[:] = es.ask()
        return np.array(pending)

    def tell(r: np.ndarray) -> None:
        es.tell(pending, (-r).tolist())

    return ask, tell


def evotorch_pgpe(pairs: int, lr: float) -> Callable[..., AskTell]:
    def make(x0: np.ndarray, sigma0: float, seed: int) -> AskTell:
        import torch
        from evotorch.algorithms.functional import pgpe, pgpe_ask, pgpe_tell

        torch.set_num_threads(1)
        torch.manual_seed(seed)
        st = [
            pgpe(
                center_init=torch.as_tensor(x0, dtype=torch.float64),
                center_learning_rate=lr,
                stdev_learning_rate=0.1,
                objective_sense="max",
                ranking_method="centered",
                optimizer="clipup",
                optimizer_config={"max_speed": 2 * lr},
                stdev_init=float(sigma0),
                stdev_max_change=0.2,
                symmetric=True,
            )
        ]
        pending: list = []

        def ask() -> np.ndarray:
            pending[:] = [pgpe_ask(st[0], popsize=2 * pairs)]
            return pending[0].numpy()

        def tell(r: np.ndarray) -> None:
            st[0] = pgpe_tell(st[0], pending[0], torch.as_tensor(r))

        return ask, tell

    return make


def pgpe_clipup(pairs: int, lr: float) -> Callable[..., AskTell]:
    return infomotiv_learner(
        "pgpe",
        rollouts=pairs,
        alpha=lr,
        alpha_sigma=0.1,
        optimizer="clipup",
        fitness_shaping="centered-ranks",
        sigma_max_change=0.2,
    )


def learners_for(pairs: int, lr: float) -> dict[str, Callable[..., AskTell]]:
    """The compared learners; the ClipUp PGPEs with ``pairs`` pairs and step ``lr``
    (10 / 0.05 on the test functions, 2 / 0.1 on the cart-pole)."""
    out = {
        "infomotiv pgpe (paper)": infomotiv_learner("pgpe"),
        "infomotiv pgpe-clipup": pgpe_clipup(pairs, lr),
        "evotorch PGPE (clipup, centered)": evotorch_pgpe(pairs, lr),
        "infomotiv cma": infomotiv_learner("cma"),
        "infomotiv cma (diagonal)": infomotiv_learner("cma", diagonal=True),
        "pycma direct": pycma_direct,
    }
    for peer, modules, install in PEERS:  # a missing optional peer is skipped, as elsewhere
        missing = [m for m in modules if importlib.util.find_spec(m) is None]
        if missing:
            print(f"{', '.join(missing)} not installed: skipping {peer} (pip install {install})",
                  file=sys.stderr)  # fmt: skip
            out.pop(peer)
    return out


#: optional peers: (learner name, modules it needs, what to install)
PEERS = [("evotorch PGPE (clipup, centered)", ("torch", "evotorch"), "evotorch")]


def minimise(make: Callable[..., AskTell], f, x0, sigma0, budget: int, seed: int) -> dict:
    ask, tell = make(x0, sigma0, seed)
    evals, best, hit = 0, np.inf, None
    t0 = time.perf_counter()
    while evals < budget:
        x = ask()
        fx = f(x)
        tell(-fx)
        evals += len(x)
        best = min(best, float(fx.min()))
        if best < TARGET:
            hit = evals
            break
    return {"hit": hit, "best": best, "s_per_1000": (time.perf_counter() - t0) / evals * 1e3}


def cartpole(make: Callable[..., AskTell], seed: int, episodes: int = 12000) -> dict:
    from infomotiv import tasks

    task = tasks.get("cartpole-swingup", controller="B")
    ask, tell = make(np.zeros(task.n_params), 5.0, seed)
    done, means = 0, []
    t0 = time.perf_counter()
    while done < episodes:
        x = ask()
        r = np.array([e.r_ex for e in task.evaluate_batch(x)])
        tell(r)
        means.append((len(x), r.mean()))
        done += len(x)
    # the last 10 % of the episodes, weighted by batch size
    tail, n = 0.0, 0
    for k, m in reversed(means):
        if n >= episodes // 10:
            break
        tail += k * m
        n += k
    return {"r_ex_last10": tail / n, "s": time.perf_counter() - t0}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--no-cartpole", action="store_true")
    ap.add_argument("--no-functions", action="store_true")
    ap.add_argument("--episodes", type=int, default=12000,
                    help="cart-pole budget per run (40000 = 10000 PGPE batches of 4)")  # fmt: skip
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    seeds = range(args.seeds)
    results: dict = {"functions": {}, "cartpole": {}}
    for pname, (f, x0, sigma0, budget) in ({} if args.no_functions else PROBLEMS).items():
        print(f"\n{pname} (budget {budget} evaluations, target f < {TARGET:g}, {args.seeds} seeds)")
        print("| learner | solved | median evals to target | median best f | ms per 1000 evals |")
        print("| --- | ---: | ---: | ---: | ---: |")
        for lname, make in learners_for(10, 0.05).items():
            runs = [minimise(make, f, x0, sigma0, budget, s) for s in seeds]
            hits = [r["hit"] for r in runs if r["hit"] is not None]
            row = {
                "solved": len(hits),
                "median_evals": statistics.median(hits) if hits else None,
                "median_best": statistics.median(r["best"] for r in runs),
                "ms_per_1000": 1e3 * statistics.median(r["s_per_1000"] for r in runs),
            }
            results["functions"].setdefault(pname, {})[lname] = row
            evals = "-" if row["median_evals"] is None else f"{row['median_evals']:.0f}"
            print(
                f"| {lname} | {row['solved']}/{args.seeds} | {evals} | "
                f"{row['median_best']:.2g} | {row['ms_per_1000']:.0f} |"
            )
    if not args.no_cartpole:
        print(f"\ncart-pole swing-up B, {args.episodes} episodes: mean R_ex over the last 10 %")
        print("| learner | R_ex per seed | mean | s per run |")
        print("| --- | --- | ---: | ---: |")
        for lname, make in learners_for(2, 0.1).items():
            runs = [cartpole(make, s, args.episodes) for s in seeds]
            vals = [r["r_ex_last10"] for r in runs]
            results["cartpole"][lname] = {"r_ex": vals, "s": [r["s"] for r in runs]}
            print(
                f"| {lname} | {', '.join(f'{v:.0f}' for v in vals)} | {np.mean(vals):.0f} | "
                f"{statistics.median(r['s'] for r in runs):.1f} |"
            )
    print(f"\n{platform.machine()}, Python {platform.python_version()}, numpy {np.__version__}")
    if args.out:
        with open(args.out, "w") as fh:
            json.dump(results, fh, indent=1)


if __name__ == "__main__":
    main()
