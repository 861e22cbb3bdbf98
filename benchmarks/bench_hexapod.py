"""Control-loop overhead of the hexapod tasks over bare MuJoCo, in one run.

For each task, physics steps per second of a full episode:

* ``bare mj_step``      -- ``for _ in range(T * nsub): mj_step(m, d)``, constant ctrl
* ``bare mj_step(nsub)`` -- ``for t in range(T): d.ctrl[:] = U[t]; mj_step(m, d, nsub)``
  replaying the controls the task produced (same motion, no controller, no recording)
* ``task.evaluate``     -- the task's episode: controller, servos, recording, checks
* ``evaluate_batch``    -- a population of 8 on 1 and on 2 threads (episodes/s x steps)

The replay loop is the reference: it runs exactly the task's physics (checked:
same final torso position) with nothing but the ctrl assignment in Python.
Each timing is the best of ``--repeat`` interleaved rounds (the machine is
shared); the last row per task times the episode with ``mj_step`` replaced by a
no-op, i.e. the pure cost of controller, servo mapping, recording and checks
(in % of the replay loop's time). Run:
``python benchmarks/bench_hexapod.py [--repeat 3] [--out docs/hexapod_bench.md]``.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import mujoco
import numpy as np

from infomotiv import tasks
from infomotiv.tasks.hexapod import handset_cpg_theta


def best(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def recorded_controls(task, theta) -> np.ndarray:
    """The ctrl sequence of the task's episode (for the replay baseline)."""
    m = task.model
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    M, b, a0 = task._controller(theta)
    n_a = M.shape[0]
    z = np.concatenate([a0, d.qpos[task._qadr]])
    U = np.empty((task.horizon, m.nu))
    for t in range(task.horizon):
        z[:n_a] = np.tanh(M @ z + b)
        u = task._mid + task._half * z[n_a - 12 : n_a]
        if task._ramp:
            u = np.clip((u - d.act) / task.control_dt, -task._vmax_servo, task._vmax_servo)
        d.ctrl[:] = u
        U[t] = u
        mujoco.mj_step(m, d, task.n_substeps)
        z[n_a:] = d.qpos[task._qadr]
    return U


def python_overhead(task, theta, repeat: int) -> float:
    """Seconds per episode of everything but the physics (mj_step made a no-op)."""
    orig = mujoco.mj_step
    mujoco.mj_step = lambda m, d, nstep=1: None
    try:
        return best(lambda: task.evaluate(theta), repeat)
    finally:
        mujoco.mj_step = orig


def bench_task(name: str, params: dict, theta: np.ndarray, repeat: int) -> list[tuple]:
    task = tasks.get(name, **params)
    m = task.model
    T, nsub = task.horizon, task.n_substeps
    steps = T * nsub
    d = mujoco.MjData(m)
    const = task._mid if not task._ramp else np.zeros(m.nu)

    def bare():
        mujoco.mj_resetData(m, d)
        d.ctrl[:] = const
        step = mujoco.mj_step
        for _ in range(steps):
            step(m, d)

    U = recorded_controls(task, theta)

    def replay():
        mujoco.mj_resetData(m, d)
        ctrl, step = d.ctrl, mujoco.mj_step
        for t in range(T):
            ctrl[:] = U[t]
            step(m, d, nsub)

    # the replay reproduces the task's episode: same final torso position
    replay()
    ep = task.evaluate(theta)
    assert np.allclose(d.xpos[task._torso, :2], ep.info["xy"]), "replay diverged"

    # interleave the loops round by round so a busy neighbour slows all alike
    pop = np.tile(theta, (8, 1))
    fns = {
        "bare": bare,
        "replay": replay,
        "task": lambda: task.evaluate(theta),
        "b1": lambda: task.evaluate_batch(pop, n_jobs=1),
        "b2": lambda: task.evaluate_batch(pop, n_jobs=2),
    }
    t = {k: np.inf for k in fns}
    for _ in range(repeat):
        for k, fn in fns.items():
            t[k] = min(t[k], best(fn, 1))
    overhead = python_overhead(task, theta, repeat)
    rows = [
        (name, "bare mj_step (standing, constant ctrl)", steps / t["bare"], np.nan),
        (name, "bare mj_step(nsub), replayed ctrl", steps / t["replay"], 1.0),
        (name, "task.evaluate", steps / t["task"], t["replay"] / t["task"]),
        (name, "evaluate_batch(8), 1 thread", 8 * steps / t["b1"], 8 * t["replay"] / t["b1"]),
        (name, "evaluate_batch(8), 2 threads", 8 * steps / t["b2"], 8 * t["replay"] / t["b2"]),
        (name, "controller + recording alone, % of replay", 100 * overhead / t["replay"], np.nan),
    ]
    return rows


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", help="write the markdown table here too")
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    cases = [
        ("hexapod-locomotion", {}, handset_cpg_theta()),
        ("hexapod-rescue", {"wall_height": 0.2}, rng.normal(0, 2, 156)),
    ]
    rows = []
    for name, params, theta in cases:
        rows += bench_task(name, params, theta, args.repeat)
    head = (
        f"mujoco {mujoco.__version__}, numpy {np.__version__}, python "
        f"{platform.python_version()}, {os.cpu_count()} cores, best of {args.repeat}\n\n"
        "| task | loop | physics steps/s | ratio to the replay loop |\n|---|---|---:|---:|\n"
    )
    table = head + "".join(
        f"| {a} | {b} | {c:,.0f} | {'' if np.isnan(r) else f'{r:.2f}'} |\n" for a, b, c, r in rows
    )
    print(table)
    if args.out:
        with open(args.out + ".tmp", "w") as f:
            f.write(table)
        os.replace(args.out + ".tmp", args.out)


if __name__ == "__main__":
    main()
