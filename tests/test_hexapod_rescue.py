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
from infomotiv.tasks.hexapod import rescue_penetration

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


def test_penetration_read_out_matches_the_per_control_step_one():
    """rescue_penetration (contacts after every physics step) sees, at the
    source's 2 steps per control step, the states _depths above reads."""
    task = tasks.get("hexapod-rescue", horizon=300)
    theta = np.random.default_rng(0).normal(0, 2, (7, 156))[6]
    a, b = rescue_penetration(task, theta, seed=1), _depths(task, theta)
    for k in ("foot", "trunk", "any"):
        assert a[k] == b[k]
    assert a["r_ex"] == task.evaluate(theta, seed=1).r_ex


def _controllers():
    """The learned controller of docs/hexapod.md (tests/data/rescue_pgpe_theta.npy,
    PGPE at the source physics) and random ones 4 and 6 of the 8 N(0, 2^2) ones
    of benchmarks/rescue_contacts.py (numpy default_rng(0)): the two of those 8
    that go deepest at the source physics."""
    from pathlib import Path

    rand = np.random.default_rng(0).normal(0, 2, (8, 156))
    learned = np.load(Path(__file__).parent / "data" / "rescue_pgpe_theta.npy")
    return {"learned": learned, "random4": rand[4], "random6": rand[6]}


#: the source physics' penetration (issue 20: the paper's physics, kept as is),
#: h = 0, T = 1250, noise seed 1: (deepest foot, deepest trunk in m, share of
#: control steps with a foot deeper than 1 cm), measured with rescue_penetration
#: when this test was written (issue 20; docs/hexapod.md, "Contacts") as 0.1058 / 0.0354 /
#: 0.1184 (learned), 0.0578 / 0.0328 / 0.0296 (random4), 0.1035 / 0.0357 /
#: 0.0920 (random6); the bounds are about 5 % above
SOURCE_BOUNDS = {
    "learned": (0.111, 0.0372, 0.125),
    "random4": (0.061, 0.0345, 0.032),
    "random6": (0.109, 0.0375, 0.097),
}


def test_source_physics_penetration_does_not_get_worse():
    """Regression on the source physics' known penetration (LpzRobots' 0.01 s
    step, 1333 N/m contacts, uncapped hip servos: docs/hexapod.md): feet go
    6-11 cm, the trunk 3-4 cm into the floor. A change that makes it deeper
    fails; bit-identity with the code before is test_source_physics_bit_identical_to_before."""
    task = tasks.get("hexapod-rescue", wall_height=0.0)
    assert task.physics == "source"
    for name, theta in _controllers().items():
        d = rescue_penetration(task, theta, seed=1)
        foot, trunk, share = SOURCE_BOUNDS[name]
        assert d["foot"] <= foot, name
        assert d["trunk"] <= trunk, name
        assert d["deep_share"] <= share, name


@pytest.mark.slow
@pytest.mark.parametrize("wall_height", [0.0, 0.2])
def test_fine_physics_keeps_feet_and_trunk_near_the_surface(wall_height):
    """physics="fine" (0.001 s, metal on metal: 10000 N/m): random and learned
    controllers keep every foot above -3 cm and the trunk above -1.5 cm
    (issue 20), a learned one at each physics included."""
    from pathlib import Path

    task = tasks.get("hexapod-rescue", wall_height=wall_height, physics="fine")
    ctrl = _controllers()
    ctrl["learned_fine"] = np.load(Path(__file__).parent / "data" / "rescue_pgpe_theta_fine.npy")
    for name, theta in ctrl.items():
        d = rescue_penetration(task, theta, seed=1)
        assert d["foot"] < 0.03, name
        assert d["trunk"] < 0.015, name


def test_source_physics_bit_identical_to_before():
    """physics="source" (the default) is the model before issue 20, bit for bit.

    tests/data/rescue_source_reference.npz: R_ex, final xy and sensor traces
    (h = 0 and 0.2, T = 200, two N(0, 2^2) controllers, noise seeds 5, 6) by
    main's code at a5df18c (tests/data/make_hexapod_references.py, run with
    that checkout's interpreter)."""
    from pathlib import Path

    ref = np.load(Path(__file__).parent / "data" / "rescue_source_reference.npz")
    for h, key in ((0.0, "h0"), (0.2, "h2")):
        for physics in ({}, {"physics": "source"}):
            task = tasks.get("hexapod-rescue", wall_height=h, horizon=200, **physics)
            for i, theta in enumerate(ref[f"{key}_theta"]):
                ep = task.evaluate(theta, seed=5 + i)
                assert ep.r_ex == ref[f"{key}_r_ex"][i]
                np.testing.assert_array_equal(ep.sensors, ref[f"{key}_sensors"][i])
                np.testing.assert_array_equal(ep.info["xy"], ref[f"{key}_xy"][i])


def test_fine_physics_configuration():
    """physics="fine": 0.001 s steps (20 per control step), LpzRobots' toMetal on
    toMetal (kp = 100 h1 h2 / (h1 + h2) = 10000 N/m, kd = 50 ((1 - e1) h2 +
    (1 - e2) h1) / (h1 + h2) = 10 N s/m with h = 200, e = 0.8); control period,
    T in seconds, friction, servos and reward the source's."""
    src = tasks.get("hexapod-rescue", horizon=50)
    fine = tasks.get("hexapod-rescue", horizon=50, physics="fine")
    assert src.physics == "source" and fine.physics == "fine"
    assert fine.timestep == pytest.approx(0.001) and fine.n_substeps == 20
    assert fine.control_dt == src.control_dt == 0.02
    assert fine.reward_scale == src.reward_scale
    c = hm.rescue_physics("fine")
    assert c["contact_kp"] == pytest.approx(10000.0) and c["contact_kd"] == pytest.approx(10.0)
    assert hm.lpz_surface(20, 0.95, 40, 0.5) == pytest.approx(
        (hm.RESCUE["contact_kp"], hm.RESCUE["contact_kd"])
    )
    g = fine.model.geom("L1_tarsus").id
    assert fine.model.geom_friction[g, 0] == pytest.approx(2.4)
    K, B, d = hm.ode_contact(
        10000.0, 10.0, 0.001, 1 / fine.model.body_invweight0[fine.model.geom_bodyid[g], 0], 2.4
    )
    np.testing.assert_allclose(fine.model.geom_solref[g], [-K, -B], rtol=1e-5)
    theta = np.random.default_rng(3).normal(0, 2, 156)
    a, b = src.evaluate(theta, seed=2), fine.evaluate(theta, seed=2)
    assert a.info["time"] == pytest.approx(1.0) and b.info["time"] == pytest.approx(1.0)
    assert a.sensors.shape == b.sensors.shape == (50, 12)
    assert fine.get_params()["physics"] == "fine"
    assert tasks.get("hexapod-rescue", **fine.get_params()).physics == "fine"


def test_unknown_physics_lists_both():
    with pytest.raises(ValueError, match="physics must be one of 'source', 'fine'; got 'coarse'"):
        tasks.get("hexapod-rescue", physics="coarse")
    with pytest.raises(ValueError, match="physics must be one of"):
        hm.rescue_xml(physics="coarse")
