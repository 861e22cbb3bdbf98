"""Benchmark: a learner's own overhead per batch (ask + tell), infomotiv vs peers.

n_params = 156, population 4 (2 symmetric pairs, the paper's setting), rewards
drawn at random so only the learner is timed. Side by side in one run:

* infomotiv ``pgpe``, ``random-search``, ``random-sampling`` (validated ask/tell);
* a plain numpy loop doing the same PGPE arithmetic with no checks (the floor);
* evotorch's functional PGPE (``pgpe_ask`` / ``pgpe_tell``, symmetric sampling,
  plain SGD on raw rewards, the closest to the paper's rule), if installed
  (``pip install torch evotorch``); torch is held to one thread, as small
  tensors only pay for more;
* for scale, a lower bound on one episode: T = 2000 steps of a 156-weight tanh
  controller in a bare numpy loop (no physics at all).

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


def per_batch(step: Callable[[], None], batches: int, repeats: int) -> float:
    """Median over ``repeats`` of the mean seconds per call of ``step``."""
    for _ in range(min(batches, 50)):  # warm-up
        step()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(batches):
            step()
        times.append((time.perf_counter() - t0) / batches)
    return statistics.median(times)


def infomotiv_step(name: str) -> Callable[[], None]:
    opt = learners.get(name, n_params=N_PARAMS, seed=0)
    rewards = np.random.default_rng(1).normal(size=(1000, POP))
    i = [0]

    def step() -> None:
        opt.ask()
        opt.tell(rewards[i[0] % 1000])
        i[0] += 1

    return step


def numpy_pgpe_step() -> Callable[[], None]:
    """The same PGPE arithmetic as infomotiv's, with no validation or bookkeeping."""
    rng = np.random.default_rng(0)
    rewards = np.random.default_rng(1).normal(size=(1000, POP))
    st = {"mu": np.zeros(N_PARAMS), "sigma": np.full(N_PARAMS, 2.0), "m": -np.inf, "b": 0.0}
    i = [0]
    alpha = 0.1

    def step() -> None:
        mu, sigma = st["mu"], st["sigma"]
        eps = rng.standard_normal((ROLLOUTS, N_PARAMS)) * sigma
        thetas = np.empty((POP, N_PARAMS))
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


def evotorch_step() -> Callable[[], None] | None:
    try:
        import torch
        from evotorch.algorithms.functional import pgpe, pgpe_ask, pgpe_tell
    except ImportError:
        return None
    torch.set_num_threads(1)
    state = [
        pgpe(
            center_init=torch.zeros(N_PARAMS, dtype=torch.float64),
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


def episode_lower_bound(T: int = 2000) -> float:
    """Seconds for T steps of a 12x13 tanh controller (156 weights), no physics."""
    rng = np.random.default_rng(0)
    W = rng.normal(size=(12, 13))
    x = np.zeros(13)
    x[12] = 1.0
    t0 = time.perf_counter()
    for _ in range(T):
        y = np.tanh(W @ x)
        x[:12] = y
    return time.perf_counter() - t0


def atomic_write(path: str, text: str) -> None:
    d = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=d, prefix=".tmp-", suffix=".json")
    with os.fdopen(fd, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer batches (smoke test)")
    ap.add_argument("--out", help="also write the results as JSON here")
    args = ap.parse_args()
    batches, repeats = (200, 3) if args.quick else (3000, 7)

    rows: list[tuple[str, float]] = []
    for name in ("pgpe", "random-search", "random-sampling"):
        rows.append((f"infomotiv {name}", per_batch(infomotiv_step(name), batches, repeats)))
    rows.append(("plain numpy PGPE loop", per_batch(numpy_pgpe_step(), batches, repeats)))
    evo = evotorch_step()
    if evo is None:
        print("evotorch not installed: skipped")
    else:
        import evotorch
        import torch

        label = f"evotorch {evotorch.__version__} functional PGPE (torch {torch.__version__})"
        rows.append((label, per_batch(evo, max(batches // 3, 50), repeats)))
    episode = statistics.median(episode_lower_bound() for _ in range(5))

    ref = rows[0][1]
    print(f"# n_params={N_PARAMS}, population={POP}; {platform.processor() or platform.machine()}")
    print(f"# python {platform.python_version()}, numpy {np.__version__}")
    print("| learner | us per batch (ask + tell) | vs infomotiv pgpe | share of one episode* |")
    print("| --- | ---: | ---: | ---: |")
    for label, t in rows:
        print(f"| {label} | {t * 1e6:.1f} | {t / ref:.2f}x | {100 * t / episode:.2f} % |")
    print(
        f"\n*episode lower bound (T=2000, 156-weight tanh net, no physics): {episode * 1e3:.1f} ms"
    )
    if args.out:
        payload = {
            "n_params": N_PARAMS,
            "population": POP,
            "seconds_per_batch": dict(rows),
            "episode_lower_bound_s": episode,
        }
        atomic_write(args.out, json.dumps(payload, indent=2))


if __name__ == "__main__":
    main()
