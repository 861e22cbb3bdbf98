"""Benchmark: a learner's own overhead per batch (ask + tell), infomotiv vs peers.

n_params = 156, population 4 (2 symmetric pairs, the paper's setting), rewards
drawn at random so only the learner is timed. Side by side in one run:

* infomotiv ``pgpe``, ``random-search``, ``random-sampling`` (validated ask/tell);
* a plain numpy loop doing the same PGPE arithmetic with no checks (the floor);
* evotorch's functional PGPE (``pgpe_ask`` / ``pgpe_tell``, symmetric sampling,
  plain SGD on raw rewards, the closest to the paper's rule), if installed
  (``pip install torch evotorch``); torch is held to one thread, as small
  tensors only pay for more;
* for scale, the batch of 4 episodes the learner waits for: the jitted
  cart-pole swing-up (controller B, 29 parameters, T = 2000) and the MuJoCo
  self-rescue hexapod (156 parameters, T = 1250; skipped with --quick), without
  the intrinsic-reward estimate (which only adds to an episode's cost).

The learners' repeats are interleaved (one round of every learner per repeat),
so a load change on the machine hits all of them alike; medians are reported.

pgpelib (NNAISENSE's numpy PGPE) is not on PyPI and is not benchmarked.

Run:  python benchmarks/bench_learners.py [--quick] [--out results.json]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import tempfile
import time
from collections.abc import Callable

import numpy as np

from infomotiv import learners

N_PARAMS = 156
ROLLOUTS = 2
POP = 2 * ROLLOUTS


def interleaved(steps: dict[str, Callable[[], None]], batches: dict[str, int], repeats: int):
    """Median over ``repeats`` rounds of the mean seconds per call of each step."""
    for step in steps.values():  # warm-up (and JIT compilation)
        for _ in range(50):
            step()
    times: dict[str, list[float]] = {name: [] for name in steps}
    for _ in range(repeats):
        for name, step in steps.items():
            t0 = time.perf_counter()
            for _ in range(batches[name]):
                step()
            times[name].append((time.perf_counter() - t0) / batches[name])
    return {name: statistics.median(t) for name, t in times.items()}


def infomotiv_step(name: str, n_params: int) -> Callable[[], None]:
    opt = learners.get(name, n_params=n_params, seed=0)
    rewards = np.random.default_rng(1).normal(size=(1000, POP))
    i = [0]

    def step() -> None:
        opt.ask()
        opt.tell(rewards[i[0] % 1000])
        i[0] += 1

    return step


def numpy_pgpe_step(n_params: int) -> Callable[[], None]:
    """The same PGPE arithmetic as infomotiv's, with no validation or bookkeeping."""
    rng = np.random.default_rng(0)
    rewards = np.random.default_rng(1).normal(size=(1000, POP))
    st = {"mu": np.zeros(n_params), "sigma": np.full(n_params, 2.0), "m": -np.inf, "b": 0.0}
    i = [0]
    alpha = 0.1

    def step() -> None:
        mu, sigma = st["mu"], st["sigma"]
        eps = rng.standard_normal((ROLLOUTS, n_params)) * sigma
        thetas = np.empty((POP, n_params))
        thetas[0::2] = mu + eps
        thetas[1::2] = mu - eps
        r = rewards[i[0] % 1000]
        rp, rm = r[0::2], r[1::2]
        pm = 0.5 * (rp + rm)
        m = max(st["m"], r.max())
        b = pm.mean() if i[0] == 0 else st["b"]
        den = (m - rp) + (m - rm)
        c_mu = np.divide(rp - rm, den, out=np.zeros_like(den), where=den != 0)
        c_sig = (pm - b) / (m - b) if m != b else np.zeros_like(pm)
        st["mu"] = mu + alpha * (c_mu @ eps) / ROLLOUTS
        st["sigma"] = np.maximum(
            sigma + alpha * (c_sig @ (eps**2 - sigma**2)) / sigma / ROLLOUTS, 1e-8
        )
        st["m"], st["b"] = m, 0.9 * b + 0.1 * pm.mean()
        i[0] += 1

    return step


def evotorch_step(n_params: int) -> Callable[[], None] | None:
    try:
        import torch
        from evotorch.algorithms.functional import pgpe, pgpe_ask, pgpe_tell
    except ImportError:
        return None
    torch.set_num_threads(1)
    state = [
        pgpe(
            center_init=torch.zeros(n_params, dtype=torch.float64),
            center_learning_rate=0.1,
            stdev_learning_rate=0.1,
            objective_sense="max",
            ranking_method="raw",
            optimizer="sgd",
            stdev_init=2.0,
            symmetric=True,
        )
    ]
    rewards = torch.as_tensor(np.random.default_rng(1).normal(size=(1000, POP)))
    i = [0]

    def step() -> None:
        pop = pgpe_ask(state[0], popsize=POP)
        state[0] = pgpe_tell(state[0], pop, rewards[i[0] % 1000])
        i[0] += 1

    return step


def episode_batch(task_name: str, repeats: int, **params: object) -> float:
    """Median seconds of ``evaluate_batch`` on 4 small random policies of a task."""
    from infomotiv import tasks

    task = tasks.get(task_name, **params)
    thetas = 0.1 * np.random.default_rng(0).normal(size=(POP, task.n_params))
    task.evaluate_batch(thetas)  # warm-up (and JIT compilation)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        task.evaluate_batch(thetas)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def atomic_write(path: str, text: str) -> None:
    d = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=d, prefix=".tmp-", suffix=".json")
    with os.fdopen(fd, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def learner_table(n_params: int, batches: int, repeats: int, episode: float) -> list:
    steps = {
        f"infomotiv {name}": infomotiv_step(name, n_params)
        for name in ("pgpe", "random-search", "random-sampling")
    }
    steps["plain numpy PGPE loop (no checks)"] = numpy_pgpe_step(n_params)
    evo = evotorch_step(n_params)
    if evo is None:
        print("evotorch not installed: skipped")
    else:
        import evotorch
        import torch

        label = f"evotorch {evotorch.__version__} functional PGPE (torch {torch.__version__})"
        steps[label] = evo
    n = {name: batches for name in steps}
    n.update({name: max(batches // 5, 50) for name in steps if name.startswith("evotorch")})
    result = interleaved(steps, n, repeats)
    ref = result["infomotiv pgpe"]
    print(f"\nn_params = {n_params}, population = {POP}")
    print("| learner | us per batch (ask + tell) | vs infomotiv pgpe | share of the episodes |")
    print("| --- | ---: | ---: | ---: |")
    for label, t in result.items():
        print(f"| {label} | {t * 1e6:.1f} | {t / ref:.2f}x | {100 * t / episode:.3g} % |")
    return [(label, n_params, t) for label, t in result.items()]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer batches, no hexapod (smoke test)")
    ap.add_argument("--out", help="also write the results as JSON here")
    args = ap.parse_args()
    batches, repeats = (200, 3) if args.quick else (2000, 9)

    print(f"# {platform.machine()}, python {platform.python_version()}, numpy {np.__version__}")
    cart = episode_batch("cartpole-swingup", 5 if args.quick else 21, controller="B")
    print(f"cart-pole swing-up, controller B, 4 episodes of T=2000: {cart * 1e3:.2f} ms")
    rows = learner_table(29, batches, repeats, cart)
    hexa = None
    if not args.quick:
        hexa = episode_batch("hexapod-rescue", 3)
        print(f"\nhexapod-rescue, 4 episodes of T=1250: {hexa:.2f} s")
    rows += learner_table(N_PARAMS, batches, repeats, hexa if hexa else cart)
    if hexa is None:
        print("(--quick: shares for n_params=156 are of the cart-pole batch)")
    if args.out:
        payload = {
            "population": POP,
            "seconds_per_batch": [
                {"learner": label, "n_params": n, "seconds": t} for label, n, t in rows
            ],
            "episodes_seconds": {"cartpole-swingup-B": cart, "hexapod-rescue": hexa},
        }
        atomic_write(args.out, json.dumps(payload, indent=2))


if __name__ == "__main__":
    main()
