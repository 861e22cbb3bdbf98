"""Tests of the MuJoCo hexapod tasks (paper sections "Hexapod locomotion/self-rescue")."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from infomotiv import tasks
from infomotiv.tasks import hexapod_models as hm
from infomotiv.tasks.hexapod import (
    _CONTRA,
    _IPSI,
    CPG_A0,
    CPG_LAYOUT,
    SimulationUnstableError,
    cpg_matrices,
    handset_cpg_theta,
)


@pytest.fixture(scope="module")
def loco():
    return tasks.get("hexapod-locomotion")


@pytest.fixture(scope="module")
def rescue0():
    return tasks.get("hexapod-rescue", wall_height=0.0)


@pytest.fixture(scope="module")
def rescue2():
    return tasks.get("hexapod-rescue", wall_height=0.2)


def _hinges(model):
    return [j for j in range(model.njnt) if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]


def test_registry_and_interface(loco, rescue0):
    assert {"hexapod-locomotion", "hexapod-rescue"} <= set(tasks.available())
    assert isinstance(loco.model, mujoco.MjModel)
    assert loco.n_params == 32 and loco.horizon == 1000
    assert rescue0.n_params == 156 and rescue0.horizon == 1250
    # 1250 control steps are 25 s; 1000 locomotion iterations (YARS physics
    # steps of 0.01 s, controller every 10th) are 10 s
    assert rescue0.horizon * rescue0.control_dt == pytest.approx(25.0)
    assert loco.horizon * loco.control_dt == pytest.approx(10.0)
    assert loco.controller_every == 10
    assert loco.get_params() == {"horizon": 1000, "start_noise": 0.0, "layout": "central"}
    # reward_scale = v_max T dt: 0.75 rad/s x 1.6 m (locomotion), 3 m/s (rescue)
    assert loco.reward_scale == pytest.approx(0.75 * 1.6 * 1000 * 0.01)
    assert rescue0.reward_scale == pytest.approx(3.0 * 1250 * 0.02)
    # the paper's PGPE settings travel with the tasks
    assert loco.paper_pgpe == {"sigma_init": 2.0, "alpha": 0.1, "rollouts": 2}
    assert loco.paper_batches == 250
    assert rescue0.paper_pgpe["alpha"] == 0.5 and rescue0.paper_pgpe["rollouts"] == 1
    assert rescue0.paper_batches == 5000
    assert tasks.get("hexapod-rescue", wall_height=0.2, horizon=5).paper_batches == 35000


def test_locomotion_counts(loco):
    m = loco.model
    assert m.nu == 12
    hinges = _hinges(m)
    assert len(hinges) == 12  # every hinge is actuated
    assert sorted(m.actuator_trnid[:, 0]) == sorted(hinges)
    assert len(loco.sensor_names) == 18 and m.nsensor == 18
    assert loco.intrinsic_columns == tuple(range(12))
    # joint limits (YARS deflections) are the sensor ranges of the angle columns
    thc = np.deg2rad([-35, 35])
    fti = np.deg2rad([-15, 25])
    expect = np.array([thc, fti] * 6)
    np.testing.assert_allclose(loco.sensor_ranges[:12], expect)
    np.testing.assert_allclose(loco.sensor_ranges[12:], np.tile([0.0, 1.0], (6, 1)))
    # YARS masses: body 2 kg, per leg 0.2 + 0.15 + 0.1 kg
    assert mujoco.mj_getTotalmass(m) == pytest.approx(2.0 + 6 * 0.45)


def test_rescue_counts_and_geometry(rescue0):
    m = rescue0.model
    assert m.nsensor == 12 and len(rescue0.sensor_names) == 12
    hinges = set(_hinges(m))
    # actuators 0..11: the controlled hip servos; the rest drive the passive
    # joints as LpzRobots' springs and ankle servos do (no control input)
    active = set(m.actuator_trnid[:12, 0])
    passive = hinges - active
    assert len(active) == 12 and len(passive) == 16
    assert set(m.actuator_trnid[12:, 0]) == passive
    names = sorted(m.joint(j).name for j in passive)
    assert sum(n.endswith("_knee") for n in names) == 6
    assert sum(n.endswith("_ankle") for n in names) == 6
    assert sum(n.startswith("w") for n in names) == 4

    def seg_len(name):  # capsule: fromto length = 2 * half-length
        return 2 * m.geom_size[m.geom(name).id, 1]

    for leg in hm.LEGS:
        factor = 1.1 if leg.endswith("3") else 1.0  # hind legs 10 % longer
        lower = seg_len(f"{leg}_tibia") + seg_len(f"{leg}_tarsus")
        assert lower == pytest.approx(0.45 * factor)  # paper: lower leg 0.45 m
        assert seg_len(f"{leg}_coxa") == pytest.approx(0.30 * factor)
    # LpzRobots total mass 1 kg = trunk 0.5 + 12 x 0.5 / 12 (legs,
    # simulations/hexapod/main.cpp percentageBodyMass 0.5); tarsi and whisker
    # segments add legmass / 10 each
    assert mujoco.mj_getTotalmass(m) == pytest.approx(1.0 + 10 * 0.5 / 12 / 10)


def _foot(model, data, leg):
    name = f"{leg}_tarsus"
    gid = model.geom(name).id
    axis = data.geom_xmat[gid].reshape(3, 3)[:, 2] * model.geom_size[gid, 1]
    ends = data.geom_xpos[gid] + np.array([axis, -axis])
    return ends[np.argmin(ends[:, 2])].copy()  # the lower end of the tarsus


@pytest.mark.parametrize("task_name", ["hexapod-locomotion", "hexapod-rescue"])
def test_joint_sign_convention(task_name):
    """Positive swing angle moves every foot forward, positive lift raises it."""
    task = tasks.get(task_name)
    m = task.model
    d = mujoco.MjData(m)
    for k, leg in enumerate(hm.LEGS):
        # (lift joint index, swing joint index) in actuator order
        swing, lift = (
            (2 * k, 2 * k + 1)
            if task_name.endswith("locomotion")
            else (
                2 * k + 1,
                2 * k,
            )
        )
        for j, axis, sign in ((swing, 0, 1.0), (lift, 2, 1.0)):
            mujoco.mj_resetData(m, d)
            mujoco.mj_kinematics(m, d)
            p0 = _foot(m, d, leg)
            d.qpos[task._qadr[j]] = 0.1
            mujoco.mj_kinematics(m, d)
            p1 = _foot(m, d, leg)
            assert sign * (p1[axis] - p0[axis]) > 0.01, (leg, j)


def test_zero_controller_stands(loco, rescue2):
    # Thresholds with slack around the zero controller's measured output (theta = 0, 200
    # iterations; measured 2026-12-19, mujoco 4.1.0): torso_z 0.337 m (locomotion) and 0.474 m
    # (rescue, h = 0.2) against the minima 0.25 and 0.2; drift |xy| 2e-10 and 0.085 m against
    # 0.3; torso up_z 1.000 and 0.990 against 0.99 and 0.8. The independent part is the
    # geometry: both minima are above the torso's half-height (0.15 / 0.0625 m), i.e. the body
    # is off the floor.
    for task, z_min in ((loco, 0.25), (rescue2, 0.2)):
        task_short = type(task)(**{**task.get_params(), "horizon": 200})
        ep = task_short.evaluate(np.zeros(task.n_params))
        # standing: the torso stays well above the floor (its half-height is
        # 0.15 / 0.0625 m), hardly moves, and the feet carry it
        assert ep.info["torso_z"] > z_min
        assert np.hypot(*ep.info["xy"]) < 0.3
        sim = getattr(task_short._local, "sim", None)  # rescue: (model copy, data)
        d = task_short._local.data if sim is None else sim[1]
        up = d.xmat[task_short._torso].reshape(3, 3)[:, 2]
        # the rescue robot's velocity servos have no torque at their set
        # point (LpzRobots' TwoAxisServoVel), so its legs may sag: an earlier
        # session measured a 30 deg nose-down pitch (up_z 0.87); on 2026-12-19
        # (mujoco 4.1.0) up_z was 0.990 at 200 iterations. The bound 0.8 is a
        # pitch under 37 deg: tilted, not tipped over
        assert up[2] > (0.99 if task is loco else 0.8)
    ep = type(loco)(horizon=50).evaluate(np.zeros(32))
    assert (ep.sensors[-1, 12:] == 1.0).all()  # all six feet on the ground


def test_central_handset_gait_is_a_tripod():
    task = tasks.get("hexapod-locomotion")  # T = 1000 iterations = 10 s
    ep = task.evaluate(handset_cpg_theta())
    # measured 2026-12-19 (mujoco 4.1.0; handset_cpg_theta(), central layout, T = 1000):
    # R_ex 11.65 m = 97.1 % of reward_scale (12 m); the bound 90 % is that output less 7 points
    # of slack
    assert ep.r_ex > 0.9 * task.reward_scale
    s = ep.sensors[500:]
    # a tripod by definition (independent of the measurement): L1/R1 in anti-phase and
    # L1/R2 in phase; measured correlations -0.997 and +0.995 against the bounds -/+0.8
    assert np.corrcoef(s[:, 0], s[:, 2])[0, 1] < -0.8  # L1 and R1 in anti-phase
    assert np.corrcoef(s[:, 0], s[:, 6])[0, 1] > 0.8  # L1 and R2 in phase
    c = ep.sensors[:, 12:]
    assert 0.1 < c.mean() < 0.95  # measured 0.443: feet neither always up nor always down


def test_handset_cpg_walks_forward():
    task = tasks.get("hexapod-locomotion", layout="modular")  # T = 1000 iterations = 10 s
    ep = task.evaluate(handset_cpg_theta("modular"))
    x, y = ep.info["xy"]
    # measured 2026-12-19 (mujoco 4.1.0; handset_cpg_theta("modular"), T = 1000): x = 5.48 m,
    # y = -0.078 m (|y| / x = 0.014); the bounds x > 4 m and |y| < 0.2 x are that output with
    # 1.5 m and a factor 14 of slack
    assert x > 4.0 and abs(y) < 0.2 * x  # forward, roughly straight
    assert ep.r_ex == pytest.approx(math.hypot(x, y))
    assert ep.r_ex <= task.reward_scale
    # a tripod: L1 and R1 swing in anti-phase, L1 and R2 in phase
    s = ep.sensors[500:]
    assert np.corrcoef(s[:, 0], s[:, 2])[0, 1] < -0.8
    assert np.corrcoef(s[:, 0], s[:, 6])[0, 1] > 0.8
    # contacts are binary and alternate between tripods (mean measured 0.429)
    c = ep.sensors[:, 12:]
    assert set(np.unique(c)) <= {0.0, 1.0}
    assert 0.1 < c.mean() < 0.95
    # the time-reversed gait (period -40) walks backward: measured x = -5.48 m, the
    # forward gait mirrored (the bound -4 m as for the forward one)
    ep_back = task.evaluate(handset_cpg_theta("modular", period_steps=-40.0))
    assert ep_back.info["xy"][0] < -4.0


def _reference_cpg_step(theta, a, q, mid, half):
    """One CPG update written leg by leg from the docstring's equations."""
    p = {k: theta[s].reshape(shape) for k, (s, shape) in CPG_LAYOUT.items()}
    osc = a[:12].reshape(6, 2)
    mot = a[12:].reshape(6, 2)
    s = ((q - mid) / half).reshape(6, 2)
    new_o = np.empty((6, 2))
    new_m = np.empty((6, 2))
    for i in range(6):
        x = np.concatenate([osc[i], mot[i]])
        pre = p["W"] @ x + p["b"]
        for pairs, C in ((_IPSI, p["C_ipsi"]), (_CONTRA, p["C_contra"])):
            for u, v in pairs:
                if i == u:
                    pre[:2] += C @ osc[v]
                elif i == v:
                    pre[:2] += C @ osc[u]
        pre[2:] += p["S"] @ s[i]
        new_o[i], new_m[i] = np.tanh(pre[:2]), np.tanh(pre[2:])
    return np.concatenate([new_o.ravel(), new_m.ravel()])


@given(st.integers(0, 2**32 - 1))
def test_cpg_matrices_match_reference(seed):
    rng = np.random.default_rng(seed)
    theta = rng.normal(0, 2, 32)
    a = rng.uniform(-1, 1, 24)
    q = rng.uniform(-0.5, 0.5, 12)
    mid = rng.uniform(-0.2, 0.2, 12)
    half = rng.uniform(0.2, 1.0, 12)
    M, b, a0 = cpg_matrices(theta, mid, half)
    got = np.tanh(M @ np.concatenate([a, q]) + b)
    np.testing.assert_allclose(got, _reference_cpg_step(theta, a, q, mid, half), atol=1e-12)
    assert np.count_nonzero(a0) == 6 and np.allclose(np.abs(a0[0:12:2]), CPG_A0)


def test_rescue_controller_is_tanh_of_normalised_angles(rescue0):
    rng = np.random.default_rng(3)
    theta = rng.normal(0, 2, 156)
    q = rng.uniform(-0.3, 0.3, 12)
    M, b, a0 = rescue0._controller(theta)
    lo, hi = rescue0.joint_ranges.T
    s = 2 * (q - lo) / (hi - lo) - 1
    W, v = theta[:144].reshape(12, 12), theta[144:]
    got = np.tanh(M @ np.concatenate([a0, q]) + b)
    np.testing.assert_allclose(got, np.tanh(W @ s + v), atol=1e-12)


def _gait_theta(k=2.0, c=0.5, sgn=-1.0):
    """A hand-set reflex gait for the rescue hexapod: per leg, lift <- swing
    and swing <- -lift (a feedback oscillator through the servos), neighbours
    pushed to anti-phase."""
    W = np.zeros((12, 12))
    for i in range(6):
        W[2 * i, 2 * i + 1] = k * sgn
        W[2 * i + 1, 2 * i] = -k * sgn
    for a, b in _IPSI + _CONTRA:
        for o in (0, 1):
            W[2 * a + o, 2 * b + o] = W[2 * b + o, 2 * a + o] = -c
    return np.concatenate([W.ravel(), np.zeros(12)])


def test_trap_walls(rescue0, rescue2):
    """With h = 0 random policies can leave the trap; with h = 0.2 they rarely do."""
    rng = np.random.default_rng(0)
    thetas = rng.normal(0, 2.0, (24, 156))  # PGPE's sigma_init = 2
    eps0 = rescue0.evaluate_batch(thetas)
    eps2 = rescue2.evaluate_batch(thetas)
    r0 = np.array([ep.r_ex for ep in eps0])
    r2 = np.array([ep.r_ex for ep in eps2])
    for ep in eps0 + eps2:  # R_ex = max(0, |xy| - r)
        assert ep.r_ex == pytest.approx(max(0.0, math.hypot(*ep.info["xy"]) - 1.5))
    # measured 2026-12-19 (mujoco 4.1.0; 24 controllers theta ~ N(0, 2^2), rng seed 0, the
    # LpzRobots simulations/hexapod/main.cpp configuration): 13 of 24 escape at h = 0,
    # 8 of 24 at h = 0.2 (an earlier session measured 7); farthest
    # 3.55 m and 3.11 m. The bounds (>= 6 escape without walls, the walls hold back
    # >= 3) leave 7 and 2 escapes of slack; no independent reference exists for an
    # escape count of random controllers
    assert np.count_nonzero(r0 > 0) >= 6  # without walls, escape is easy
    assert np.count_nonzero(r2 > 0) <= np.count_nonzero(r0 > 0) - 3  # walls hold some back
    # the walls stop the robot: nobody gets farther with walls than the
    # farthest episode without (same controllers, same start)
    assert r2.max() <= r0.max() + 1e-9


def test_render_png_and_cli(tmp_path):
    from click.testing import CliRunner

    from infomotiv.cli import main
    from infomotiv.tasks.render import render_task

    res = render_task("hexapod-rescue", tmp_path / "s.png", backend="schematic", wall_height=0.2)
    assert res["method"] == "schematic"
    assert (tmp_path / "s.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    out = tmp_path / "hexapod.png"
    run = CliRunner().invoke(
        main,
        [
            "render",
            "hexapod-rescue",
            "--wall-height",
            "0.2",
            "--out",
            str(out),
            "--width",
            "160",
            "--height",
            "120",
        ],
    )
    assert run.exit_code == 0, run.output
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "wrote" in run.output
    bad = CliRunner().invoke(
        main, ["render", "hexapod-rescue", "--wall-height", "3", "--out", str(tmp_path / "x.png")]
    )
    assert bad.exit_code == 1 and "wall_height" in bad.output
    assert not (tmp_path / "x.png").exists()


def test_render_episode_gif_and_theta(tmp_path):
    from click.testing import CliRunner

    from infomotiv.cli import main
    from infomotiv.tasks.render import render_task

    theta = handset_cpg_theta()
    with pytest.raises(ValueError, match="GIF needs backend"):
        render_task("hexapod-locomotion", tmp_path / "a.gif", backend="schematic", theta=theta)
    with pytest.raises(ValueError, match="suffix"):
        render_task("hexapod-locomotion", tmp_path / "a.jpg")
    with pytest.raises(ValueError, match="theta must have shape"):
        render_task("hexapod-locomotion", tmp_path / "a.png", theta=np.zeros(3))
    np.save(tmp_path / "theta.npy", theta)
    run = CliRunner().invoke(
        main,
        [
            "render",
            "hexapod-locomotion",
            "--theta",
            str(tmp_path / "theta.npy"),
            "--out",
            str(tmp_path / "walk.gif"),
            "--width",
            "64",
            "--height",
            "48",
            "--param",
            "horizon=20",
        ],
    )
    if run.exit_code != 0 and "no OpenGL backend" in run.output:
        pytest.skip("no OpenGL on this machine: " + run.output)
    assert run.exit_code == 0, run.output
    from PIL import Image

    with Image.open(tmp_path / "walk.gif") as im:
        assert im.format == "GIF" and im.size == (64, 48)
        assert im.n_frames == 20  # every control step of 20


def test_write_png_roundtrip(tmp_path):
    import zlib

    from infomotiv.tasks.render import write_png

    rgb = np.random.default_rng(0).integers(0, 256, (5, 7, 3), dtype=np.uint8)
    write_png(tmp_path / "a.png", rgb)
    data = (tmp_path / "a.png").read_bytes()
    # parse IHDR and IDAT independently of the writer
    w, h = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    assert (w, h) == (7, 5)
    n = int.from_bytes(data[33:37], "big")
    raw = zlib.decompress(data[41 : 41 + n])
    rows = np.frombuffer(raw, np.uint8).reshape(5, 1 + 7 * 3)
    assert (rows[:, 0] == 0).all()
    np.testing.assert_array_equal(rows[:, 1:].reshape(5, 7, 3), rgb)
    with pytest.raises(ValueError, match="rgb must have shape"):
        write_png(tmp_path / "b.png", rgb[..., 0])


def test_batch_equals_serial_and_deterministic():
    task = tasks.get("hexapod-rescue", wall_height=0.1, horizon=150, start_noise=0.05)
    rng = np.random.default_rng(1)
    thetas = rng.normal(0, 2, (4, 156))
    seeds = [0, 1, 2, 3]
    serial = [task.evaluate(t, seed=s) for t, s in zip(thetas, seeds, strict=True)]
    batch = task.evaluate_batch(thetas, seeds, n_jobs=2)
    for a, b in zip(serial, batch, strict=True):
        assert a.r_ex == b.r_ex
        np.testing.assert_array_equal(a.sensors, b.sensors)
        np.testing.assert_array_equal(a.info["xy"], b.info["xy"])
    # start_noise draws from the seed: same seed same episode, other seed differs
    again = task.evaluate(thetas[0], seed=0)
    np.testing.assert_array_equal(again.sensors, serial[0].sensors)
    other = task.evaluate(thetas[0], seed=5)
    assert not np.array_equal(other.sensors, serial[0].sensors)
    loco = tasks.get("hexapod-locomotion", horizon=40)
    lt = rng.normal(0, 2, (3, 32))
    for a, b in zip([loco.evaluate(t) for t in lt], loco.evaluate_batch(lt), strict=True):
        np.testing.assert_array_equal(a.sensors, b.sensors)


def test_pickle_roundtrip_gives_same_episode():
    import pickle

    task = tasks.get("hexapod-rescue", wall_height=0.1, horizon=60)
    theta = np.random.default_rng(4).normal(0, 2, 156)
    ep = task.evaluate(theta)
    clone = pickle.loads(pickle.dumps(task))
    assert clone.get_params() == task.get_params()
    np.testing.assert_array_equal(clone.evaluate(theta).sensors, ep.sensors)


@pytest.mark.parametrize("name", ["hexapod-locomotion", "hexapod-rescue"])
def test_rollout_reference_matches_fast_loop(name):
    """The plain-numpy rollout (independent of the buffered loop) gives the same episode."""
    task = tasks.get(name, horizon=80, start_noise=0.02)
    theta = np.random.default_rng(5).normal(0, 2, task.n_params)
    ep = task.evaluate(theta, seed=3)
    angles = np.array([d.qpos[task._qadr].copy() for d in task.rollout(theta, seed=3)])
    if name == "hexapod-rescue":  # its sensors carry the seeded sensor noise
        angles += task.sensor_noise_sequence(3)[1:] * task._half
    np.testing.assert_allclose(angles, ep.sensors[:, :12], rtol=0, atol=1e-9)
    sim = getattr(task._local, "sim", None)  # rescue: (model copy, data)
    d = task._local.data if sim is None else sim[1]
    np.testing.assert_allclose(d.qpos[:2], ep.info["xy"], rtol=0, atol=0)  # evaluate's own data


def test_sensors_within_ranges(loco):
    task = type(loco)(horizon=100)
    ep = task.evaluate(np.random.default_rng(2).normal(0, 2, 32))
    assert ep.sensors.shape == (100, 18)
    lo, hi = task.sensor_ranges.T
    slack = 0.05  # soft joint limits may be exceeded slightly
    assert (ep.sensors >= lo - slack).all() and (ep.sensors <= hi + slack).all()


def test_validation_errors(loco):
    with pytest.raises(ValueError, match="theta must have shape"):
        loco.evaluate(np.zeros(31))
    with pytest.raises(ValueError, match="NaN"):
        loco.evaluate(np.full(32, np.nan))
    with pytest.raises(TypeError, match="real numbers"):
        loco.evaluate(["a"] * 32)
    with pytest.raises(ValueError, match="thetas must have shape"):
        loco.evaluate_batch(np.zeros((2, 33)))
    with pytest.raises(ValueError, match="seeds"):
        loco.evaluate_batch(np.zeros((2, 32)), seeds=[0])
    with pytest.raises(ValueError, match="n_jobs"):
        loco.evaluate_batch(np.zeros((2, 32)), n_jobs=0)
    with pytest.raises(ValueError, match="seed"):
        loco.evaluate(np.zeros(32), seed=-1)
    for bad in (-0.1, 1.5, float("nan")):
        with pytest.raises(ValueError, match="wall_height"):
            tasks.get("hexapod-rescue", wall_height=bad)
    with pytest.raises(TypeError, match="wall_height"):
        tasks.get("hexapod-rescue", wall_height="high")
    with pytest.raises(ValueError, match="horizon"):
        tasks.get("hexapod-locomotion", horizon=0)
    with pytest.raises(ValueError, match="trap_radius"):
        tasks.get("hexapod-rescue", trap_radius=0.2)
    with pytest.raises(ValueError, match="start_noise"):
        tasks.get("hexapod-rescue", start_noise=-1.0)


def test_unstable_simulation_is_an_error():
    task = tasks.get("hexapod-locomotion", horizon=30)
    task.model.opt.timestep = 0.5  # far beyond the servos' stability limit
    task.model.actuator_gainprm[:, 0] *= 1e4
    task.model.actuator_biasprm[:, 1] *= 1e4
    task.model.actuator_forcerange[:] *= 1e4
    with pytest.raises(SimulationUnstableError, match="MuJoCo|non-finite"):
        task.evaluate(handset_cpg_theta())
