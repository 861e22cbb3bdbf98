"""Contact depths of the self-rescue robot: feet, trunk, every robot geom.

For each controller the episode of ``evaluate`` is replayed with
:func:`infomotiv.tasks.hexapod.rescue_penetration`, which reads the contacts of
the state after every physics step (so every physics state is seen, whatever
the step). Penetration = -``d.contact.dist``. Reported per set of controllers:
the deepest foot (tarsus) and trunk contact, the deepest of any robot geom,
the share of control steps with a foot deeper than 1 cm (mean over the set)
and the mean R_ex.

Run: ``nice -n 5 python benchmarks/rescue_contacts.py --random 8 --theta
tests/data/rescue_pgpe_theta.npy [--physics source fine] [--wall-height 0.2]``
(contact models: :func:`make_task`; every physics of ``--physics`` with the
default contacts, "ode").
"""

from __future__ import annotations

import argparse

import numpy as np

from infomotiv import tasks
from infomotiv.tasks.hexapod import rescue_penetration


def make_task(contacts: str, wall_height: float, physics: str = "source"):
    """The rescue task with contact model ``contacts``: "leg-mass", "ode" or
    "stiff" (MuJoCo's stiffest stable contact at the physics step, solref
    (2 dt, 1) with impedance 0.99: not a LpzRobots value, for comparison)."""
    if contacts != "stiff":
        return tasks.get(
            "hexapod-rescue", wall_height=wall_height, contacts=contacts, physics=physics
        )
    task = tasks.get("hexapod-rescue", wall_height=wall_height, physics=physics)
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
    ap.add_argument("--contacts", nargs="+", default=["ode"])
    ap.add_argument("--physics", nargs="+", default=["source", "fine"])
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    sets = {f"{args.random} random N(0, 2^2)": [rng.normal(0, 2, 156) for _ in range(args.random)]}
    for p in args.theta:
        sets[p] = [np.load(p)]
    print(f"h = {args.wall_height:g}, noise seed {args.seed}, whole episodes (T = 1250)\n")
    print(
        "| physics | contacts | controllers | deepest foot (cm) | deepest trunk (cm) "
        "| deepest geom (cm) | control steps with a foot > 1 cm | mean R_ex (m) |"
    )
    print("|---|---|---|---:|---:|---:|---:|---:|")
    for physics in args.physics:
        for contacts in args.contacts:
            task = make_task(contacts, args.wall_height, physics)
            for name, thetas in sets.items():
                s = [rescue_penetration(task, th, args.seed) for th in thetas]
                f = lambda k: np.array([x[k] for x in s])  # noqa: E731, B023
                print(
                    f"| {physics} | {contacts} | {name} | {100 * f('foot').max():.1f} "
                    f"| {100 * f('trunk').max():.1f} | {100 * f('any').max():.1f} "
                    f"| {100 * f('deep_share').mean():.1f} % | {f('r_ex').mean():.1f} |",
                    flush=True,
                )


if __name__ == "__main__":
    main()
