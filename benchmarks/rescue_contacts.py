"""Contact depths of the self-rescue robot: feet, trunk, every robot geom.

For each controller the episode is replayed with :meth:`HexapodRescue.rollout`
(the trajectory of ``evaluate``); after each control step the contacts of the
last physics step (``d.contact``, computed at the state before it) and of the
state after it (``mj_fwdPosition``, which changes nothing in the trajectory)
are read, so with 2 physics steps per control step every physics state is
seen. Penetration = -``d.contact.dist``. Reported per set of controllers:
the deepest foot (tarsus) and trunk contact, the share of control steps with
a foot deeper than 1 cm, the fastest foot (tarsus centre, m/s) and R_ex.

Run: ``nice -n 5 python benchmarks/rescue_contacts.py --random 8 --theta
tests/data/rescue_pgpe_theta.npy`` (contact models: :func:`make_task`).
"""

from __future__ import annotations

import argparse

import mujoco
import numpy as np

from infomotiv import tasks


def contact_stats(task, theta: np.ndarray, seed: int = 0) -> dict[str, float]:
    """Deepest contacts (m) and fastest foot (m/s) of one episode."""
    m = task.model
    names = [m.geom(g).name for g in range(m.ngeom)]
    feet = {g for g, n in enumerate(names) if n.endswith("_tarsus")}
    trunk = m.geom("torso").id
    tarsi = [m.body(f"{leg}_tarsus").id for leg in ("L1", "R1", "L2", "R2", "L3", "R3")]
    foot = trunk_d = every = speed = 0.0
    deep_steps = steps = 0
    vel = np.zeros(6)

    def read(d) -> float:
        nonlocal foot, trunk_d, every
        deepest_foot = 0.0
        for c in d.contact[: d.ncon]:
            depth = -float(c.dist)
            g = set(c.geom)
            every = max(every, depth)
            if g & feet:
                deepest_foot = max(deepest_foot, depth)
            if trunk in g:
                trunk_d = max(trunk_d, depth)
        foot = max(foot, deepest_foot)
        return deepest_foot

    for d in task.rollout(theta, seed):
        a = read(d)
        # the rollout's model is a copy of task.model (same geometry)
        mujoco.mj_fwdPosition(m, d)
        b = read(d)
        steps += 1
        deep_steps += max(a, b) > 0.01
        for bid in tarsi:
            mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, bid, vel, 0)
            speed = max(speed, float(np.linalg.norm(vel[3:])))
    ep = task.evaluate(theta, seed)
    return {
        "foot": foot,
        "trunk": trunk_d,
        "any": every,
        "deep_share": deep_steps / steps,
        "foot_speed": speed,
        "r_ex": ep.r_ex,
    }


def make_task(contacts: str, wall_height: float):
    """The rescue task with contact model ``contacts``: "leg-mass", "ode" or
    "stiff" (MuJoCo's stiffest stable contact at the 0.01 s step, solref
    (2 dt, 1) with impedance 0.99: not a LpzRobots value, for comparison)."""
    if contacts != "stiff":
        return tasks.get("hexapod-rescue", wall_height=wall_height, contacts=contacts)
    task = tasks.get("hexapod-rescue", wall_height=wall_height)
    m = task.model  # edited before the first episode: reaches every copy
    m.geom_solref[:] = (2 * m.opt.timestep, 1.0)
    m.geom_solimp[:] = (0.99, 0.99, 0.001, 0.5, 2.0)
    return task


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--random", type=int, default=8)
    ap.add_argument("--theta", nargs="*", default=[])
    ap.add_argument("--wall-height", type=float, default=0.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--contacts", nargs="+", default=["leg-mass", "ode", "stiff"])
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    sets = {f"{args.random} random N(0, 2^2)": [rng.normal(0, 2, 156) for _ in range(args.random)]}
    for p in args.theta:
        sets[p] = [np.load(p)]
    print(f"h = {args.wall_height:g}, noise seed {args.seed}, whole episodes (T = 1250)\n")
    print(
        "| contacts | controllers | deepest foot (cm) | deepest trunk (cm) | deepest geom (cm) "
        "| control steps with a foot > 1 cm | fastest foot (m/s) | mean R_ex (m) |"
    )
    print("|---|---|---:|---:|---:|---:|---:|---:|")
    for contacts in args.contacts:
        task = make_task(contacts, args.wall_height)
        for name, thetas in sets.items():
            s = [contact_stats(task, th, args.seed) for th in thetas]
            f = lambda k: np.array([x[k] for x in s])  # noqa: E731, B023
            print(
                f"| {contacts} | {name} | {100 * f('foot').max():.1f} "
                f"| {100 * f('trunk').max():.1f} | {100 * f('any').max():.1f} "
                f"| {100 * f('deep_share').mean():.1f} % | {f('foot_speed').max():.1f} "
                f"| {f('r_ex').mean():.1f} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
