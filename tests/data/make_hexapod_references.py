"""Reference episodes of hexapod-locomotion and hexapod-rescue from main's code (a5df18c),
before issue 20 (locomotion's servo kernel, rescue's physics option).

Made with main's checkout at a5df18c and its interpreter, from outside any
checkout so that main's package is the one imported (it prints its path)::

    cd /tmp/hexref && /work/main/.venv/bin/python make_hexapod_references.py

It writes locomotion_reference.npz and rescue_source_reference.npz into the
current directory (mujoco 4.1.0, numpy 2.4.6); both were copied here. Not a
test: tests/test_hexapod_locomotion.py and tests/test_hexapod_rescue.py
compare today's episodes with them bit for bit.
"""

# ruff: noqa
import numpy as np
import infomotiv, mujoco
from infomotiv import tasks
from infomotiv.tasks.hexapod import handset_cpg_theta, central_handset_theta

print(infomotiv.__file__, mujoco.__version__, np.__version__)
out = {}
rng = np.random.default_rng(2020)
cases = {
    "central": [central_handset_theta(), rng.normal(0, 2, 32)],
    "modular": [handset_cpg_theta()],
}
for layout, th in cases.items():
    task = tasks.get("hexapod-locomotion", horizon=250, layout=layout, start_noise=0.05)
    eps = [task.evaluate(t, seed=3 + i) for i, t in enumerate(th)]
    out[f"{layout}_theta"] = np.array(th)
    out[f"{layout}_r_ex"] = np.array([e.r_ex for e in eps])
    out[f"{layout}_sensors"] = np.array([e.sensors for e in eps])
    out[f"{layout}_xy"] = np.array([e.info["xy"] for e in eps])
    print(layout, out[f"{layout}_r_ex"])
np.savez_compressed("locomotion_reference.npz", **out)
out = {}
th = np.random.default_rng(2021).normal(0, 2, (2, 156))
for h in (0.0, 0.2):
    task = tasks.get("hexapod-rescue", wall_height=h, horizon=200)
    eps = [task.evaluate(t, seed=5 + i) for i, t in enumerate(th)]
    k = f"h{int(h * 10)}"
    out[f"{k}_theta"] = th
    out[f"{k}_r_ex"] = np.array([e.r_ex for e in eps])
    out[f"{k}_sensors"] = np.array([e.sensors for e in eps])
    out[f"{k}_xy"] = np.array([e.info["xy"] for e in eps])
    print(k, out[f"{k}_r_ex"], out[f"{k}_xy"])
np.savez_compressed("rescue_source_reference.npz", **out)
