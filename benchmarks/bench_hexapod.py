"""Control-loop overhead of the hexapod tasks over bare MuJoCo, in one run.

For each task, physics steps per second of a full episode:

* ``bare mj_step``      -- ``for _ in range(T * nsub): mj_step(m, d)``, constant ctrl
* ``bare mj_step(nsub)`` -- ``for t in range(T): d.ctrl[:] = U[t]; mj_step(m, d, nsub)``
  replaying the controls the task produced (same motion, no controller, no recording)
* ``task.evaluate``     -- the task's episode: controller, servos, recording, checks
* ``evaluate_batch``    -- a population of 8 on 1 and on 2 threads (episodes/s x steps)

The replay loop is the reference: it runs exactly the task's physics (checked:
same final torso position) with nothing but the ctrl assignment in Python.
Each timing is the best of ``--repeat`` interleaved rounds, in wall time and
in CPU time of this process (the machine is shared: CPU time is what the
single-threaded comparisons use, wall time what the 2-thread speed-up uses).
The last row per task times the episode with ``mj_step`` replaced by a no-op,
i.e. the pure cost of controller, servo mapping, recording and checks (in % of
the replay loop's time).

Self-rescue, old model vs new (issue 11), side by side in one run, rounds
interleaved: the model before issue 11 (``benchmarks/_legacy_rescue.py``: PD
hip servos, 0.005 s steps, 4 per control step) against the current one
(LpzRobots ``simulations/hexapod/main.cpp``: velocity servos updated every
0.01 s step by a jitted kernel, 2 steps per control step), episodes per CPU
second for the same 8 random controllers (N(0, 2^2)) at h = 0 and 0.2, and
the ratio.

Locomotion at its floor (issue 20): the line ``locomotion: task.evaluate /
replay = R x (CPU time)`` is the episode's CPU time over the replay loop's,
measured in the same run (target: R <= 1.15).

Self-rescue, physics="source" vs physics="fine" (issue 20): CPU seconds per
episode of the same 8 random controllers with each physics, rounds
interleaved, and their ratio.

Run: ``python benchmarks/bench_hexapod.py [--repeat 3] [--only locomotion
physics] [--out FILE.md]`` (``--only``: any of locomotion, rescue (old model
vs new), physics; default all).
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import mujoco
import numpy as np

from infomotiv import tasks
from infomotiv._io import write_text
from infomotiv.tasks.hexapod import handset_cpg_theta


def best(fn, repeat: int) -> float:
    """Best wall time of ``repeat`` calls."""
    return min(timed(fn)[0] for _ in range(repeat))


def timed(fn) -> tuple[float, float]:
    """(wall seconds, CPU seconds of this process) of one call."""
    w0, c0 = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - w0, time.process_time() - c0


def recorded_controls(task, theta) -> np.ndarray:
    """The ctrl sequence of the task's episode (for the replay baseline)."""
    if getattr(task, "controller_every", None):
        # locomotion sets its servos' ctrl before every physics step (n_substeps = 1)
        return np.array([d.ctrl.copy() for d in task.rollout(theta)])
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
    """Seconds per episode of everything but the physics (mj_step made a no-op;
    locomotion on its per-step Python loop, ``c_loop = False``, whose C-side
    mj_step cannot be replaced)."""
    orig, c_loop = mujoco.mj_step, getattr(task, "c_loop", None)
    mujoco.mj_step = lambda m, d, nstep=1: None
    if c_loop is not None:
        task.c_loop = False
    try:
        return best(lambda: task.evaluate(theta), repeat)
    finally:
        mujoco.mj_step = orig
        if c_loop is not None:
            task.c_loop = c_loop


#: task -> (best episode / best replay CPU time, median per-pair ratio, pairs)
RATIOS: dict[str, tuple[float, float, int]] = {}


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
    assert np.allclose(d.qpos[task._root : task._root + 2], ep.info["xy"]), "replay diverged"

    # interleave the loops round by round so a busy neighbour slows all alike
    pop = np.tile(theta, (8, 1))
    fns = {
        "bare": bare,
        "replay": replay,
        "task": lambda: task.evaluate(theta),
        "b1": lambda: task.evaluate_batch(pop, n_jobs=1),
        "b2": lambda: task.evaluate_batch(pop, n_jobs=2),
    }
    wall = {k: np.inf for k in fns}
    wall_b2 = cpu_b2 = np.nan
    cpu = {k: np.inf for k in fns}
    for _ in range(repeat):
        for k, fn in fns.items():
            w, c = timed(fn)
            if k == "b2" and w < wall[k]:
                wall_b2, cpu_b2 = w, c  # CPU / wall > 1: both threads ran at once
            wall[k], cpu[k] = min(wall[k], w), min(cpu[k], c)
    overhead = python_overhead(task, theta, repeat)
    # the episode / replay ratio on its own: many short interleaved pairs (the
    # order alternating), so a busy neighbour hits both sides alike; the best
    # CPU time of each side and the median of the per-pair ratios
    pairs = []
    for i in range(max(30, 6 * repeat)):
        order = ("replay", "task") if i % 2 else ("task", "replay")
        got = {k: timed(fns[k])[1] for k in order}
        pairs.append((got["task"], got["replay"]))
    t_task, t_replay = np.array(pairs).T
    RATIOS[name] = (t_task.min() / t_replay.min(), float(np.median(t_task / t_replay)), len(pairs))
    n = {"bare": steps, "replay": steps, "task": steps, "b1": 8 * steps, "b2": 8 * steps}
    label = {
        "bare": "bare mj_step (standing, constant ctrl)",
        "replay": "bare mj_step(nsub), replayed ctrl",
        "task": "task.evaluate",
        "b1": "evaluate_batch(8), 1 thread",
        "b2": "evaluate_batch(8), 2 threads",
    }
    rows = []
    for k in fns:
        ratio = (n[k] / cpu[k]) / (steps / cpu["replay"])  # CPU-time throughput ratio
        speedup = (n[k] / wall[k]) / (8 * steps / wall["b1"]) if k in ("b1", "b2") else np.nan
        util = cpu_b2 / wall_b2 if k == "b2" else np.nan
        rows.append((name, label[k], n[k] / wall[k], n[k] / cpu[k], ratio, speedup, util))
    pct = 100 * overhead / wall["replay"]
    rows.append(
        (
            name,
            "controller + recording alone, per-step loop (% of replay)",
            *[np.nan] * 2,
            pct,
            *[np.nan] * 2,
        )
    )
    return rows


def bench_rescue_old_new(repeat: int) -> list[tuple]:
    """Episode throughput of the pre-issue-11 rescue model and the current one."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).parent))
    from _legacy_rescue import LegacyRescue

    thetas = np.random.default_rng(0).normal(0.0, 2.0, (8, 156))
    rows = []
    for h in (0.0, 0.2):
        old, new = LegacyRescue(h), tasks.get("hexapod-rescue", wall_height=h)
        legmass = tasks.get("hexapod-rescue", wall_height=h, contacts="leg-mass")
        fns = {
            "old": lambda t=old: [t.evaluate(x) for x in thetas],
            "legmass": lambda t=legmass: [t.evaluate(x, seed=i) for i, x in enumerate(thetas)],
            "new": lambda t=new: [t.evaluate(x, seed=i) for i, x in enumerate(thetas)],
        }
        cpu = {k: np.inf for k in fns}
        for _ in range(repeat):
            for k, fn in fns.items():
                cpu[k] = min(cpu[k], timed(fn)[1])
        eps = {k: len(thetas) / cpu[k] for k in fns}
        n_new = new.horizon * new.n_substeps
        steps = {"old": old.horizon * old.n_substeps, "legmass": n_new, "new": n_new}
        for k, label in (
            ("old", "old model (before issue 11)"),
            ("legmass", 'new model, contacts="leg-mass"'),
            ("new", 'new model, contacts="ode" (default)'),
        ):
            rows.append((f"h = {h:g}", label, eps[k], eps[k] * steps[k], eps[k] / eps["old"]))
    # everything but the physics (mj_step a no-op), in % of a new episode (CPU)
    orig = mujoco.mj_step
    mujoco.mj_step = lambda m, d, nstep=1: None
    try:
        rest = min(timed(lambda: new.evaluate(thetas[0]))[1] for _ in range(repeat))
    finally:
        mujoco.mj_step = orig
    pct = 100 * rest * eps["new"]
    label = f"new: controller, servo kernel, noise ({pct:.1f} %)"
    rows.append((f"h = {h:g}", label, *[np.nan] * 3))
    return rows


def bench_rescue_physics(repeat: int) -> list[tuple]:
    """CPU seconds per episode of physics="source" and physics="fine", side by side."""
    thetas = np.random.default_rng(0).normal(0.0, 2.0, (8, 156))
    rows = []
    for h in (0.0, 0.2):
        made = {
            p: tasks.get("hexapod-rescue", wall_height=h, physics=p) for p in ("source", "fine")
        }
        fns = {
            p: lambda t=t: [t.evaluate(x, seed=i) for i, x in enumerate(thetas)]
            for p, t in made.items()
        }
        cpu = {k: np.inf for k in fns}
        for _ in range(repeat):
            for k, fn in fns.items():
                cpu[k] = min(cpu[k], timed(fn)[1])
        for p, t in made.items():
            per = cpu[p] / len(thetas)
            rows.append((f"h = {h:g}", p, t.timestep, t.n_substeps, per, per / (cpu["source"] / 8)))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", help="write the markdown table here too")
    ap.add_argument("--rescue-only", action="store_true", help="= --only rescue")
    ap.add_argument(
        "--only", nargs="+", choices=("locomotion", "rescue", "physics"),
        default=("locomotion", "rescue", "physics"),
    )  # fmt: skip
    args = ap.parse_args()
    only = ("rescue",) if args.rescue_only else tuple(args.only)
    cases = [("hexapod-locomotion", {}, handset_cpg_theta())] if "locomotion" in only else []
    rows = []
    for name, params, theta in cases:
        rows += bench_task(name, params, theta, args.repeat)
    load = os.getloadavg()
    head = (
        f"mujoco {mujoco.__version__}, numpy {np.__version__}, python "
        f"{platform.python_version()}, {os.cpu_count()} cores, best of {args.repeat}, "
        f"load average at the end {load[0]:.1f}\n\n"
        "| task | loop | steps/s (wall) | steps/s (CPU) | CPU-throughput ratio to replay "
        "| wall speed-up vs 1 thread | CPU / wall |\n|---|---|---:|---:|---:|---:|---:|\n"
    )

    def cell(v: float, fmt: str) -> str:
        return "" if np.isnan(v) else format(v, fmt)

    table = head.split("\n\n")[0] + "\n\n"
    if rows:
        table = head + "".join(
            f"| {a} | {b} | {cell(w, ',.0f')} | {cell(c, ',.0f')} | {cell(r, '.2f')} "
            f"| {cell(sp, '.2f')} | {cell(u, '.2f')} |\n"
            for a, b, w, c, r, sp, u in rows
        )
        best_ratio, median_ratio, n_pairs = RATIOS["hexapod-locomotion"]
        table += (
            f"\nlocomotion: task.evaluate / replay = {best_ratio:.3f} x (best CPU times of "
            f"{n_pairs} interleaved pairs; median of the per-pair ratios {median_ratio:.3f}; "
            "target <= 1.15)\n"
        )
    if "rescue" in only:
        table += (
            "\nhexapod-rescue, old model vs new, 8 random controllers, CPU time\n\n"
            "| wall | model | episodes/s (CPU) | physics steps/s (CPU) | speed-up (episodes) |\n"
            "|---|---|---:|---:|---:|\n"
        ) + "".join(
            f"| {a} | {b} | {cell(e, '.2f')} | {cell(st, ',.0f')} | {cell(r, '.2f')} |\n"
            for a, b, e, st, r in bench_rescue_old_new(args.repeat)
        )
    if "physics" in only:
        table += (
            '\nhexapod-rescue, physics="source" vs "fine", 8 random controllers, '
            "T = 1250, CPU time\n\n"
            "| wall | physics | physics step (s) | steps per control step "
            "| CPU s per episode | cost vs source |\n|---|---|---:|---:|---:|---:|\n"
        ) + "".join(
            f"| {a} | {p} | {dt:g} | {n} | {per:.3f} | {r:.2f} |\n"
            for a, p, dt, n, per, r in bench_rescue_physics(args.repeat)
        )
    print(table)
    if args.out:
        write_text(args.out, table)


if __name__ == "__main__":
    main()
