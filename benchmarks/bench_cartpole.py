"""Benchmark: simulated cart-pole steps per second per core, infomotiv vs peers.

Side by side in one process (one thread; numba's threads are not used for
populations <= 16), controller B (29 parameters), T = 2000, random policies
theta ~ N(0, 5^2) as PGPE draws them at the start:

* infomotiv ``evaluate_batch`` of 1, 4 and 16 episodes (the lockstep
  vectorised kernel, with its polynomial sin/cos/tanh), including the Python
  wrapper (validation, parameter unpacking, Episode objects);
* a plain jitted loop: the same episode, one at a time, scalar, with libm
  ``math.sin/cos/tanh`` (what a straightforward numba port does); it also
  checks that both agree;
* the same episode in plain Python + numpy (controller as numpy matvecs,
  RK4 on Python floats with ``math``);
* Gymnasium's CartPole-v1 ``env.step`` with random actions (explicit Euler,
  no friction, bang-bang force, no controller): the most used peer;
* a full PGPE batch of the paper: ask + 4 episodes + 4 binned PI estimates +
  linear combiner + tell (``experiments.run`` internals), in steps/s.

Rounds are interleaved (one of each per repeat) and medians reported, so load
changes on the shared machine hit all rows alike.

Run:  python benchmarks/bench_cartpole.py [--quick] [--out results.json]
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import statistics
import time
from collections.abc import Callable

import numpy as np
from numba import njit

from infomotiv import combiners, estimators, learners, tasks
from infomotiv.experiments import PAPER_PGPE
from infomotiv.tasks import _cartpole_kernels as K

T = 2000
FULL_SCALE_STEPS = 9 * 100 * 10000 * 4 * 2000  # the paper's controller-B figure


@njit(cache=True)
def plain_jitted_episode(theta, T, dt, mu_c, mu_p, limit):
    """Controller B + dynamics + reward, scalar, libm transcendental functions."""
    x, xd, th, thd = 0.0, 0.0, math.pi, 0.0
    r = 0.0
    win = math.radians(5.0)
    h = np.empty(4)
    for _ in range(T):
        w = th - 2 * math.pi * math.ceil((th - math.pi) / (2 * math.pi))
        u = (x, xd, w, thd)
        for j in range(4):
            a = theta[16 + j]
            for i in range(4):
                a += theta[4 * j + i] * u[i]
            h[j] = math.tanh(a)
        a = theta[28]
        for j in range(4):
            a += theta[20 + j] * h[j] + theta[24 + j] * u[j]
        f = 10.0 * math.tanh(a)
        s = np.empty(4)
        st = np.array([x, xd, th, thd])
        k = np.zeros((4, 4))
        for stage in range(4):
            c = 0.0 if stage == 0 else (0.5 if stage < 3 else 1.0)
            for q in range(4):
                s[q] = st[q] + c * dt * (k[stage - 1, q] if stage else 0.0)
            sn, cs = math.sin(s[2]), math.cos(s[2])
            sg = 1.0 if s[1] > 0 else (-1.0 if s[1] < 0 else 0.0)
            temp = (f + K.MPL * s[3] * s[3] * sn - mu_c * sg) / K.M_TOTAL
            tha = (K.G * sn - cs * temp - mu_p * s[3] / K.MPL) / (
                K.L_HALF * (4.0 / 3.0 - K.M_POLE * cs * cs / K.M_TOTAL)
            )
            k[stage, 0] = s[1]
            k[stage, 1] = temp - K.MPL * tha * cs / K.M_TOTAL
            k[stage, 2] = s[3]
            k[stage, 3] = tha
        for q in range(4):
            st[q] += dt / 6 * (k[0, q] + 2 * k[1, q] + 2 * k[2, q] + k[3, q])
        x, xd, th, thd = st[0], st[1], st[2], st[3]
        if abs(x) > limit:
            thd += 0.75 * math.cos(th) * xd / K.L_HALF
            x = limit if x > 0 else -limit
            xd = 0.0
        w = th - 2 * math.pi * math.ceil((th - math.pi) / (2 * math.pi))
        if abs(w) < win:
            r += 2.0 - abs(x)
    return r


def numpy_episode(theta, T):
    """The same episode in plain Python + numpy."""
    W = theta[:16].reshape(4, 4)
    bh, who, wio, bo = theta[16:20], theta[20:24], theta[24:28], theta[28]
    M, m, L, g, mu_c, mu_p, dt = 1.1, 0.1, 0.5, 9.8, 0.0005, 0.000002, 0.01

    def deriv(s, f):
        sn, cs = math.sin(s[2]), math.cos(s[2])
        temp = (f + m * L * s[3] ** 2 * sn - mu_c * np.sign(s[1])) / M
        tha = (g * sn - cs * temp - mu_p * s[3] / (m * L)) / (L * (4 / 3 - m * cs * cs / M))
        return np.array([s[1], temp - m * L * tha * cs / M, s[3], tha])

    s = np.array([0.0, 0.0, math.pi, 0.0])
    r = 0.0
    for _ in range(T):
        w = math.remainder(s[2], 2 * math.pi)
        u = np.array([s[0], s[1], w, s[3]])
        f = 10 * math.tanh(who @ np.tanh(W @ u + bh) + wio @ u + bo)
        k1 = deriv(s, f)
        k2 = deriv(s + dt / 2 * k1, f)
        k3 = deriv(s + dt / 2 * k2, f)
        k4 = deriv(s + dt * k3, f)
        s = s + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        if abs(s[0]) > 2.4:
            s[3] += 0.75 * math.cos(s[2]) * s[1] / L
            s[0], s[1] = math.copysign(2.4, s[0]), 0.0
        if abs(math.remainder(s[2], 2 * math.pi)) < math.radians(5):
            r += 2 - abs(s[0])
    return r


def gym_stepper(n_steps: int) -> Callable[[], None] | None:
    try:
        import gymnasium as gym
    except ImportError:
        return None
    env = gym.make("CartPole-v1").unwrapped  # no TimeLimit / checker wrappers
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = rng.integers(0, 2, n_steps).tolist()

    def run() -> None:
        env.reset(seed=0)
        for a in actions:
            _, _, term, _, _ = env.step(a)
            if term:
                env.reset()

    return run


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out")
    args = ap.parse_args()
    repeats = 3 if args.quick else 7
    rng = np.random.default_rng(0)
    task = tasks.get("cartpole-swingup")
    thetas = {p: rng.normal(0, 5, (p, 29)) for p in (1, 4, 16)}
    short = tasks.get("cartpole-swingup", horizon=300)
    theta1 = next(  # a policy that earns (positive or negative) reward in 300 steps
        th for th in rng.normal(0, 5, (1000, 29)) if short.evaluate(th).r_ex != 0.0
    )

    # agreement first: the vectorised kernel vs the libm scalar loop vs numpy
    r_ours = task.evaluate(theta1).r_ex
    r_libm = plain_jitted_episode(theta1, T, 0.01, 0.0005, 0.000002, 2.4)
    r_np = numpy_episode(theta1, 300)
    r_ours300 = short.evaluate(theta1).r_ex

    opt = learners.get("pgpe", n_params=29, seed=0, **PAPER_PGPE)
    est = estimators.get("binned", bins=30, range=[[-math.pi, math.pi]], normalise=True)
    comb = combiners.get("linear", gamma=0.0125, scale=task.reward_scale)
    n_batch = [0]

    def pgpe_batch() -> None:
        th = opt.ask()
        eps = task.evaluate_batch(th)
        ex = np.array([e.r_ex for e in eps])
        inn = np.array([est.predictive_information(e.sensors) for e in eps])
        opt.tell(comb(ex, inn, batch=n_batch[0]))
        n_batch[0] += 1

    np_steps = 200 if args.quick else 400
    gym_steps = 20000
    rows: dict[str, tuple[Callable[[], None], int]] = {
        "infomotiv evaluate_batch, 1 episode": (lambda: task.evaluate_batch(thetas[1]), T),
        "infomotiv evaluate_batch, 4 episodes": (lambda: task.evaluate_batch(thetas[4]), 4 * T),
        "infomotiv evaluate_batch, 16 episodes": (
            lambda: task.evaluate_batch(thetas[16]),
            16 * T,
        ),
        "infomotiv full PGPE batch (4 episodes + 4 PI + update)": (pgpe_batch, 4 * T),
        "plain jitted loop (libm sin/cos/tanh), 1 episode": (
            lambda: plain_jitted_episode(theta1, T, 0.01, 0.0005, 0.000002, 2.4),
            T,
        ),
        "plain Python + numpy, 1 episode": (lambda: numpy_episode(theta1, np_steps), np_steps),
    }
    g = gym_stepper(gym_steps)
    if g is not None:
        import gymnasium

        rows[f"Gymnasium {gymnasium.__version__} CartPole-v1 env.step (no controller)"] = (
            g,
            gym_steps,
        )
    inner = {name: max(1, int(0.2 * 1e7 / (steps * (30 if "numpy" in name or "Gym" in name
             else 1)))) for name, (_, steps) in rows.items()}  # fmt: skip
    for fn, _ in rows.values():  # warm-up, JIT
        fn()
    times: dict[str, list[float]] = {n: [] for n in rows}
    for _ in range(repeats):
        for name, (fn, _) in rows.items():
            t0 = time.perf_counter()
            for _ in range(inner[name]):
                fn()
            times[name].append((time.perf_counter() - t0) / inner[name])
    ref = statistics.median(times["infomotiv evaluate_batch, 4 episodes"]) / (4 * T)
    print(f"machine: {platform.processor() or platform.machine()}, 1 thread, median of {repeats}")
    print(f"R_ex of one policy: vectorised {r_ours:.6f}, libm loop {r_libm:.6f}; "
          f"first 300 steps: vectorised {r_ours300:.6f}, numpy {r_np:.6f}")  # fmt: skip
    print()
    print("| implementation | steps/s/core | time per step | x infomotiv (4 episodes) |")
    print("|---|---|---|---|")
    out = {}
    for name, (_, steps) in rows.items():
        per_step = statistics.median(times[name]) / steps
        out[name] = 1.0 / per_step
        print(f"| {name} | {1 / per_step:.3g} | {per_step * 1e9:.0f} ns | {per_step / ref:.1f} |")
    rate = out["infomotiv full PGPE batch (4 episodes + 4 PI + update)"]
    print()
    print(
        f"paper's controller-B figure ({FULL_SCALE_STEPS:.1e} steps) at the full-PGPE-batch "
        f"rate on 2 cores: {FULL_SCALE_STEPS / rate / 2 / 3600:.2f} h"
    )
    if args.out:
        with open(args.out, "w") as f:
            json.dump(out, f, indent=2)


if __name__ == "__main__":
    main()
