"""Tests of the self-rescue hexapod as one LpzRobots configuration (issue 11).

Configuration: ``ode_robots/simulations/hexapod/main.cpp`` of lpzrobots
@7e1ef15e (sources in :data:`infomotiv.tasks.hexapod_models.RESCUE`).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from infomotiv import experiments, tasks
from infomotiv.tasks import _hexapod_kernels as hk
from infomotiv.tasks import hexapod_models as hm

from .reference_hexapod import LPZ


@pytest.fixture(scope="module")
def rescue():
    return tasks.get("hexapod-rescue", wall_height=0.1, horizon=60)


def test_configuration_values(rescue):
    """The LpzRobots numbers reach the MuJoCo model."""
    m = rescue.model
    assert m.opt.timestep == 0.01  # odeconfig.cpp simstepsize
    assert rescue.control_dt == 0.02 and rescue.n_substeps == 2  # main.cpp controlinterval 2
    assert m.opt.gravity[2] == -6.0  # main.cpp gravity -6
    assert m.opt.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL  # ODE dContactApprox1
    # servo set-point ranges (coxaJointLimitV 0.9, H 1.3) and stops 1.3 x wider
    lim = np.tile([0.9, 1.3], 6)
    np.testing.assert_allclose(rescue.joint_ranges, np.column_stack([-lim, lim]))
    np.testing.assert_allclose(m.jnt_range[rescue._act_joints], 1.3 * rescue.joint_ranges)
    # knee springs: torque -0.8 (q + 0.01 qdot), clipped at +-0.8 (tebiaPower 0.8)
    a = m.actuator("L1_knee").id
    np.testing.assert_allclose(m.actuator_biasprm[a, :3], [0.0, -0.8, -0.008])
    np.testing.assert_allclose(m.actuator_forcerange[a], [-0.8, 0.8])
    # substances rubber(20) on plastic(0.8): mu 2.4, spring 1333 N/m, damper 10 N s/m
    g = m.geom("L1_tarsus").id
    assert m.geom_friction[g, 0] == pytest.approx(2.4)
    c = hm.RESCUE
    assert c["contact_kp"] == pytest.approx(4000 / 3) and c["contact_kd"] == pytest.approx(10.0)
    assert rescue.contacts == "ode"  # per-geom values: test_ode_contacts_in_the_model
    old = tasks.get("hexapod-rescue", horizon=5, contacts="leg-mass").model
    np.testing.assert_allclose(
        old.geom_solref[g],
        [-c["contact_kp"] / c["contact_mass"], -c["contact_kd"] / c["contact_mass"]],
    )
    # trunk 0.5 kg (percentageBodyMass 0.5), no big box (useBigBox false)
    assert m.body_mass[m.body("torso").id] == pytest.approx(0.5)
    assert "big_box" not in [m.geom(i).name for i in range(m.ngeom)]


def test_servo_kernel_against_formula():
    """TwoAxisServoVel: v = gain e capped at |e| / dt, bound = power tanh(|e| / half + damp)."""
    rng = np.random.default_rng(0)
    n = 18
    qpos = rng.uniform(-1, 1, 40)
    qadr = rng.permutation(40)[:n].astype(np.int64)
    servo = np.zeros((6, n))
    servo[hk.HALF] = rng.uniform(0.5, 2, n)
    servo[hk.GAIN] = rng.uniform(5, 300, n)  # large gains hit the no-overshoot cap
    servo[hk.POWER] = rng.uniform(0.5, 2, n)
    servo[hk.DAMP] = rng.uniform(0, 0.1, n)
    servo[hk.TARGET] = rng.uniform(-1, 1, n)
    ctrl, fr = np.zeros(n), np.zeros((n, 2))
    dt = 0.01
    empty = np.zeros((1, 1))
    ok = hk.rescue_substep(
        False, 0, 1, qpos, qadr, np.zeros((12, 24)), np.zeros(12), np.zeros(24), empty,
        empty, servo, dt, ctrl, fr,
    )  # fmt: skip
    assert ok
    e = servo[hk.TARGET] - qpos[qadr]
    v = servo[hk.GAIN] * e
    v = np.where(np.abs(v) * dt > np.abs(e), e / dt, v)
    assert (np.abs(v) * dt <= np.abs(e) + 1e-15).all()
    np.testing.assert_allclose(ctrl, v, rtol=1e-14)
    bound = servo[hk.POWER] * np.tanh(np.abs(e) / servo[hk.HALF] + servo[hk.DAMP])
    np.testing.assert_allclose(fr, np.column_stack([-bound, bound]), rtol=1e-14)


def _reference_episode(task, theta, seed):
    """The rescue episode written out in plain numpy and MuJoCo calls (no kernel).

    Servo and noise constants from the hand-written LpzRobots table
    (tests/reference_hexapod.py), not from ``hm.RESCUE``: a wrong constant in
    the package then differs from the reference instead of moving both sides.
    """
    c = LPZ
    m = mujoco.MjModel.from_xml_string(hm.rescue_xml(task.wall_height, task.trap_radius))
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    lim = np.tile([c["hip_ud_limit"], c["hip_fb_limit"]], 6)
    hips = [m.joint(f"{leg}_{j}").qposadr[0] for leg in hm.LEGS for j in ("ud", "fb")]
    ankles = [m.joint(f"{leg}_ankle").qposadr[0] for leg in hm.LEGS]
    W, v = theta[:144].reshape(12, 12), theta[144:]
    # coloured noise n_t = 0.9 n_{t-1} + sqrt(0.1) strength u_t, n_{-1} = 0
    u = np.random.default_rng([1, seed]).uniform(-1, 1, (task.horizon + 1, 12))
    n = np.zeros_like(u)
    prev = np.zeros(12)
    for t in range(len(u)):
        prev = (1 - c["noise_tau"]) * prev + math.sqrt(c["noise_tau"]) * task.sensor_noise * u[t]
        n[t] = prev
    s = d.qpos[hips] / lim + n[0]
    rec = []
    for t in range(task.horizon):
        target = np.concatenate([lim * np.tanh(W @ s + v), np.zeros(6)])
        half = np.concatenate([lim, np.full(6, c["tebia_limit"])])
        gain = np.array([c["hip_gain"]] * 12 + [c["ankle_gain"]] * 6)
        power = np.array([c["hip_power"]] * 12 + [c["tebia_power"]] * 6)
        damp = np.array([c["hip_damp"]] * 12 + [c["tebia_damping"]] * 6)
        for _ in range(2):
            e = target - d.qpos[hips + ankles]
            vel = np.clip(gain * e, -np.abs(e) / m.opt.timestep, np.abs(e) / m.opt.timestep)
            bound = power * np.tanh(np.abs(e) / half + damp)
            d.ctrl[:18] = vel
            m.actuator_forcerange[:18] = np.column_stack([-bound, bound])
            mujoco.mj_step(m, d)
        s = d.qpos[hips] / lim + n[t + 1]
        rec.append(s * lim)
    return np.array(rec), d.qpos[:2].copy()


def test_episode_matches_reference(rescue):
    theta = np.random.default_rng(1).normal(0, 2, 156)
    ep = rescue.evaluate(theta, seed=7)
    rec, xy = _reference_episode(rescue, theta, 7)
    np.testing.assert_allclose(ep.sensors, rec, rtol=0, atol=1e-9)
    np.testing.assert_allclose(ep.info["xy"], xy, rtol=0, atol=1e-9)


def test_sensor_noise_statistics_and_seeding():
    task = tasks.get("hexapod-rescue", horizon=20000)
    n = task.sensor_noise_sequence(3)
    np.testing.assert_array_equal(n, task.sensor_noise_sequence(3))
    assert not np.allclose(n, task.sensor_noise_sequence(4))
    # AR(1) with coefficient 0.9 driven by sqrt(0.1) 0.05 U(-1, 1): stationary
    # variance 0.1 0.05^2 / 3 / (1 - 0.81), lag-1 autocorrelation 0.9
    x = n[1000:]
    assert x.std() == pytest.approx(math.sqrt(0.1 * 0.05**2 / 3 / 0.19), rel=0.05)
    r1 = np.mean([np.corrcoef(x[:-1, i], x[1:, i])[0, 1] for i in range(12)])
    assert r1 == pytest.approx(0.9, abs=0.01)
    quiet = tasks.get("hexapod-rescue", horizon=30, sensor_noise=0.0)
    assert not quiet.sensor_noise_sequence(3).any()


def test_noise_changes_episode_but_seed_reproduces(rescue):
    theta = np.random.default_rng(2).normal(0, 2, 156)
    a, b = rescue.evaluate(theta, seed=1), rescue.evaluate(theta, seed=1)
    np.testing.assert_array_equal(a.sensors, b.sensors)
    assert not np.allclose(a.sensors, rescue.evaluate(theta, seed=2).sensors)
    quiet = tasks.get("hexapod-rescue", wall_height=0.1, horizon=60, sensor_noise=0.0)
    q1, q2 = quiet.evaluate(theta, seed=1), quiet.evaluate(theta, seed=2)
    np.testing.assert_array_equal(q1.sensors, q2.sensors)  # without noise seed is irrelevant


def _collides(m, g1, g2):
    return bool(
        (m.geom_contype[g1] & m.geom_conaffinity[g2])
        or (m.geom_contype[g2] & m.geom_conaffinity[g1])
    )


@pytest.mark.parametrize("big_box", [False, True])
def test_collisions_as_in_lpzrobots_and_all_visible(big_box):
    """Robot geoms meet floor and walls, never each other (ignoreInternalCollisions);
    every geom that collides is drawn."""
    task = tasks.get("hexapod-rescue", wall_height=0.2, horizon=5, big_box=big_box)
    m = task.model
    world = [g for g in range(m.ngeom) if m.body_rootid[m.geom_bodyid[g]] != task._torso]
    robot = [g for g in range(m.ngeom) if m.body_rootid[m.geom_bodyid[g]] == task._torso]
    assert len(world) == 5 and len(robot) == 23 + big_box
    assert all(_collides(m, r, w) for r in robot for w in world)
    assert not any(_collides(m, a, b) for a in robot for b in robot)
    assert not any(_collides(m, a, b) for a in world for b in world)
    for g in range(m.ngeom):
        if m.geom_contype[g] or m.geom_conaffinity[g]:
            rgba = m.mat_rgba[m.geom_matid[g]] if m.geom_matid[g] >= 0 else m.geom_rgba[g]
            assert m.geom_group[g] < 3 and rgba[3] > 0, m.geom(g).name
    if big_box:
        g = m.geom("big_box").id
        assert m.geom_size[g] == pytest.approx([1.0, 0.5, 0.5])


def test_no_paper_batches_needs_batches(tmp_path):
    assert tasks.get("hexapod-rescue", wall_height=0.15, horizon=5).paper_batches is None
    with pytest.raises(ValueError, match="batches"):
        experiments.run(task="hexapod-rescue", task_params={"wall_height": 0.15, "horizon": 5})
    res = experiments.run(
        task="hexapod-rescue", task_params={"wall_height": 0.15, "horizon": 5}, batches=1
    )
    assert res.batches_done == 1


def test_validation():
    with pytest.raises(ValueError, match="sensor_noise"):
        tasks.get("hexapod-rescue", sensor_noise=-0.1)
    with pytest.raises(TypeError, match="big_box"):
        tasks.get("hexapod-rescue", big_box="yes")


def test_ode_contact_reproduces_odes_contact_step():
    """A sphere dropped on the floor with :func:`ode_contact` follows ODE's own
    step for the LpzRobots contact: J v' = -ERP r / h - CFM f with
    ERP = h kp / (h kp + kd), CFM = 1 / (h kp + kd) (substance.cpp), f >= 0."""
    c = hm.RESCUE
    kp, kd, h, mass, g, mu = c["contact_kp"], c["contact_kd"], 0.01, 0.05, 6.0, 2.4
    K, B, d = hm.ode_contact(kp, kd, h, mass, mu)
    xml = f"""<mujoco><option timestep="{h}" gravity="0 0 -{g}" cone="pyramidal"/>
      <worldbody><geom type="plane" size="5 5 .1"/>
      <body pos="0 0 0.3"><freejoint/><geom type="sphere" size="0.05" mass="{mass}"
        priority="1" friction="{mu} 0.005 0.0001" solref="{-K!r} {-B!r}"
        solimp="{d!r} {d!r} 0.001 0.5 2"/></body>
      </worldbody></mujoco>"""
    m = mujoco.MjModel.from_xml_string(xml)
    assert 1 / m.body_invweight0[1, 0] == pytest.approx(mass)
    data = mujoco.MjData(m)
    erp, cfm = h * kp / (h * kp + kd), 1 / (h * kp + kd)
    z, v = 0.3, 0.0
    touched = 0
    for _ in range(150):
        mujoco.mj_step(m, data)
        r = z - 0.05  # signed distance at the start of the step
        v_free = v - h * g
        # ODE: f = -(v' + erp r / h) / cfm with v' = v_free + h f / m, f >= 0
        f = max(0.0, -(v_free + erp * r / h) / (cfm + h / mass)) if r < 0 else 0.0
        v = v_free + h * f / mass
        z += h * v
        touched += f > 0
        assert data.qpos[2] == pytest.approx(z, abs=1e-9)
    assert touched > 20  # it landed and came to rest in contact
    # at rest the depth is ODE's static f / kp = m g / kp
    assert 0.05 - z == pytest.approx(mass * g / kp, rel=1e-3)


def test_ode_contacts_in_the_model():
    """contacts="ode": every robot geom carries ode_contact on its body's mass;
    world geoms defer to it (priority), and the standing robot obeys ODE's
    static law depth = normal force / kp at each contact."""
    task = tasks.get("hexapod-rescue", horizon=5, contacts="ode", sensor_noise=0.0)
    m = task.model
    c = hm.RESCUE
    for gid in range(m.ngeom):
        b = m.geom_bodyid[gid]
        if m.body_rootid[b] != task._torso:
            assert m.geom_priority[gid] == 0
            continue
        K, B, d = hm.ode_contact(
            c["contact_kp"],
            c["contact_kd"],
            c["timestep"],
            1 / m.body_invweight0[b, 0],
            c["friction"],
        )
        assert m.geom_priority[gid] == 1
        np.testing.assert_allclose(m.geom_solref[gid], [-K, -B], rtol=1e-5)
        np.testing.assert_allclose(m.geom_solimp[gid, :2], [d, d], rtol=1e-5)
    # stand with theta = 0 for 2 s, then compare each contact's depth with f / kp
    task2 = tasks.get("hexapod-rescue", horizon=100, contacts="ode", sensor_noise=0.0)
    data = None
    for data in task2.rollout(np.zeros(156)):  # noqa: B007 (the last state is used)
        pass
    f = np.zeros(6)
    assert data.ncon >= 3
    for i in range(data.ncon):
        mujoco.mj_contactForce(m, data, i, f)
        assert -data.contact[i].dist == pytest.approx(f[0] / c["contact_kp"], rel=0.05, abs=2e-4)
    with pytest.raises(ValueError, match="contacts"):
        tasks.get("hexapod-rescue", contacts="hard")


def _depths(task, theta, seed=1):
    """Deepest penetration (-d.contact.dist, m) of the feet, the trunk and any
    robot geom over every physics state of an episode (2 per control step: the
    contacts of the last step and, via mj_fwdPosition, of the state after it)."""
    m = task.model
    feet = {m.geom(f"{leg}_tarsus").id for leg in hm.LEGS}
    trunk = m.geom("torso").id
    deepest = {"foot": 0.0, "trunk": 0.0, "any": 0.0}
    for d in task.rollout(theta, seed):
        for _ in range(2):
            for c in d.contact[: d.ncon]:
                depth, g = -float(c.dist), set(c.geom)
                deepest["any"] = max(deepest["any"], depth)
                if g & feet:
                    deepest["foot"] = max(deepest["foot"], depth)
                if trunk in g:
                    deepest["trunk"] = max(deepest["trunk"], depth)
            mujoco.mj_fwdPosition(m, d)  # contacts of the current state; trajectory unchanged
    deepest["xy"] = d.qpos[:2].copy()
    return deepest


def test_standing_robot_contacts_are_plausible():
    """theta = 0: the robot stands on its feet (LpzRobots' contacts through
    ode_contact), feet < 1 cm deep, trunk off the floor."""
    task = tasks.get("hexapod-rescue", horizon=150)
    d = _depths(task, np.zeros(156))
    assert d["foot"] < 0.01 and d["any"] < 0.01
    assert d["trunk"] == 0.0
    # the contact read-out leaves the episode as evaluate has it
    np.testing.assert_array_equal(d["xy"], task.evaluate(np.zeros(156), seed=1).info["xy"])


@pytest.mark.xfail(
    strict=True,
    reason="issue 11 open: LpzRobots' hip servos drive legs into the floor at up to "
    "20 m/s (up to 20 cm per 0.01 s step before a contact acts) and its 1333 N/m "
    "contacts are soft (trunk 2-4 cm deep in falls): docs/hexapod.md, Contacts",
)
def test_learned_and_random_gaits_contacts_are_plausible():
    """The issue's acceptance: foot penetration < 1 cm and the trunk never below
    the floor, on a PGPE-improved controller (tests/data/rescue_pgpe_theta.npy,
    docs/hexapod.md) and on random ones."""
    from pathlib import Path

    task = tasks.get("hexapod-rescue", wall_height=0.0)
    learned = np.load(Path(__file__).parent / "data" / "rescue_pgpe_theta.npy")
    rng = np.random.default_rng(0)
    for theta in [learned, *rng.normal(0, 2, (2, 156))]:
        d = _depths(task, theta)
        assert d["foot"] < 0.01
        assert d["trunk"] < 0.01
