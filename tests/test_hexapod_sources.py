"""The hexapods against their sources, not against themselves (issue 25).

Constants the tasks' MuJoCo models and servo loops use are compared with
:mod:`tests.reference_hexapod`, a table written by hand from YARS and
LpzRobots (file and line per number), never with
:mod:`infomotiv.tasks.hexapod_models`. Physical behaviour is checked without a
learned gait: the robot in free fall accelerates at the source's g, a standing
robot's contact forces carry its weight (the table's masses times g), and a
servo driven to a set point moves by the source's speed law.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from infomotiv import tasks

from .reference_hexapod import LPZ, LPZ_TOTAL_MASS, YARS, YARS_TOTAL_MASS

LEGS = ("L1", "R1", "L2", "R2", "L3", "R3")


@pytest.fixture(scope="module")
def loco():
    return tasks.get("hexapod-locomotion", horizon=5)


@pytest.fixture(scope="module")
def rescue():
    return tasks.get("hexapod-rescue", horizon=5)


def _body_mass(m, name):
    return float(m.body_mass[m.body(name).id])


def _capsule(m, name):
    """(radius, length) of a capsule geom."""
    size = m.geom_size[m.geom(name).id]
    return float(size[0]), float(2 * size[1])


# --------------------------------------------------------------------------
# constants
def test_locomotion_constants_match_yars(loco):
    m = loco.model
    assert m.opt.timestep == pytest.approx(1 / YARS["physics_hz"])
    np.testing.assert_allclose(m.opt.gravity, [0, 0, -YARS["gravity"]], rtol=1e-12)
    assert loco.controller_every == round(YARS["physics_hz"] / YARS["controller_hz"])
    assert _body_mass(m, "torso") == pytest.approx(YARS["body_mass"])
    for leg in LEGS:
        assert _body_mass(m, f"{leg}_femur") == pytest.approx(YARS["femur_mass"])
        # tibia and tarsus: one body (the tibia-tarsus joint is FIXED in YARS)
        assert _body_mass(m, f"{leg}_tibia") == pytest.approx(
            YARS["tibia_mass"] + YARS["tarsus_mass"]
        )
        assert m.geom_friction[m.geom(f"{leg}_tarsus").id, 0] == YARS["tarsus_friction"]
        for j, deg in (("thc", YARS["thc_deg"]), ("fti", YARS["fti_deg"])):
            np.testing.assert_allclose(m.jnt_range[m.joint(f"{leg}_{j}").id], np.radians(deg))
            a = m.actuator(f"{leg}_{j}").id
            np.testing.assert_allclose(m.actuator_forcerange[a], [-20.0, 20.0])
            assert YARS["force_max"] == 20.0
            # the servo's commanded speed is capped at velocity max
            np.testing.assert_allclose(m.actuator_ctrlrange[a], [-0.75, 0.75])
            assert YARS["velocity_max"] == 0.75
    assert sum(m.body_mass) == pytest.approx(YARS_TOTAL_MASS)


def test_locomotion_joint_positions_match_the_yars_poses(loco):
    """ThC and FTi axes where the femur pose plus the joint poses put them."""
    m = loco.model
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    lift = d.xpos[m.body("torso").id][2] - YARS["body_z"]  # the model starts 5 mm up
    assert 0 <= lift < 0.01
    fx, fz = YARS["femur_pose"]
    hip = np.array([fx + YARS["thc_offset"][0], fz + YARS["thc_offset"][1] + lift])
    knee = np.array([fx + YARS["fti_offset"][0], fz + YARS["fti_offset"][1] + lift])
    for leg, forward in zip(LEGS, np.repeat(YARS["leg_forward"][::-1], 2), strict=True):
        for j, want in (("thc", hip), ("fti", knee)):
            x, y, z = d.xanchor[m.joint(f"{leg}_{j}").id]
            np.testing.assert_allclose([abs(y), z], want, atol=1e-6, err_msg=f"{leg}_{j}")
            assert x == pytest.approx(forward, abs=1e-6)


def test_rescue_constants_match_lpzrobots(rescue):
    m = rescue.model
    assert m.opt.timestep == LPZ["timestep"]
    assert rescue.n_substeps == LPZ["control_interval"]
    np.testing.assert_allclose(m.opt.gravity, [0, 0, -LPZ["gravity"]], rtol=1e-12)
    assert rescue.sensor_noise == LPZ["noise"]
    # trunk box and mass
    tx, tw, th = LPZ["trunk"]
    np.testing.assert_allclose(m.geom_size[m.geom("torso").id], [tx / 2, tw / 2, th / 2])
    assert _body_mass(m, "torso") == pytest.approx(LPZ["trunk_mass"])
    for leg in LEGS:
        L = LPZ["leg_length"] * (LPZ["back_leg_factor"] if leg[1] == "3" else 1.0)
        np.testing.assert_allclose(_capsule(m, f"{leg}_coxa"), [L / 15, L / 2], rtol=1e-9)
        np.testing.assert_allclose(_capsule(m, f"{leg}_tibia"), [L / 16, L / 2], rtol=1e-9)
        np.testing.assert_allclose(_capsule(m, f"{leg}_tarsus"), [L / 32, L / 4], rtol=1e-9)
        for part in ("coxa", "tibia"):
            assert _body_mass(m, f"{leg}_{part}") == pytest.approx(LPZ["leg_mass"])
        assert _body_mass(m, f"{leg}_tarsus") == pytest.approx(LPZ["tarsus_mass"])
        # stops 1.3 x the servo ranges
        for j, lim in (
            ("ud", LPZ["hip_ud_limit"]),
            ("fb", LPZ["hip_fb_limit"]),
            ("knee", LPZ["tebia_limit"]),
            ("ankle", LPZ["tebia_limit"]),
        ):
            np.testing.assert_allclose(
                m.jnt_range[m.joint(f"{leg}_{j}").id], np.array([-1, 1]) * LPZ["stop_factor"] * lim
            )
        # knee spring: torque -KP (q + KD qdot), clipped at +-KP (KP tebiaPower)
        a = m.actuator(f"{leg}_knee").id
        kp, kd = LPZ["tebia_power"], LPZ["tebia_damping"]
        np.testing.assert_allclose(m.actuator_biasprm[a, :3], [0.0, -kp, -kp * kd])
        np.testing.assert_allclose(m.actuator_forcerange[a], [-kp, kp])
        assert m.geom_friction[m.geom(f"{leg}_tarsus").id, 0] == pytest.approx(LPZ["friction"])
    for w in ("wl1", "wl2", "wr1", "wr2"):
        assert _body_mass(m, w) == pytest.approx(LPZ["whisker_mass"])
    assert sum(m.body_mass) == pytest.approx(LPZ_TOTAL_MASS)


def test_rescue_servo_and_contact_constants_match_lpzrobots():
    """The numbers the servo loop and the contact model read (module constants)."""
    from infomotiv.tasks import hexapod_models as hm

    c = hm.RESCUE
    for key in ("hip_gain", "hip_power", "hip_damp", "ankle_gain", "friction",
                "contact_kp", "contact_kd", "noise_tau", "gravity"):  # fmt: skip
        assert c[key] == pytest.approx(LPZ[key]), key
    assert c["sensor_noise"] == LPZ["noise"]
    assert c["knee_power"] == c["ankle_power"] == LPZ["tebia_power"]
    assert c["knee_kd"] == LPZ["tebia_damping"]
    assert c["timestep"] * LPZ["control_interval"] == pytest.approx(c["control_dt"])
    y = hm.LOCOMOTION
    assert y["servo_band_deg"] == YARS["servo_band_deg"]
    assert y["velocity_max"] == YARS["velocity_max"] and y["gravity"] == YARS["gravity"]


# --------------------------------------------------------------------------
# behaviour
def _free_fall_g(task, steps=60):
    """g measured from the centre of mass of the whole robot, lifted 5 m, contacts off."""
    m = task.model
    d = mujoco.MjData(m)
    root = m.jnt_qposadr[m.body_jntadr[m.body("torso").id]]
    d.qpos[root + 2] += 5.0
    mujoco.mj_forward(m, d)
    torso = m.body("torso").id
    z0 = d.subtree_com[torso][2]
    for _ in range(steps):  # ctrl 0: the servos hold still; internal forces cancel
        mujoco.mj_step(m, d)
    mujoco.mj_forward(m, d)
    dz = d.subtree_com[torso][2] - z0
    # semi-implicit Euler: z_n = z_0 - g h^2 n (n + 1) / 2 exactly
    h = m.opt.timestep
    return -2 * dz / (h * h * steps * (steps + 1))


@pytest.mark.parametrize("name, g", [("hexapod-locomotion", YARS["gravity"]),
                                     ("hexapod-rescue", LPZ["gravity"])])  # fmt: skip
def test_free_fall_follows_the_sources_g(name, g):
    task = tasks.get(name, horizon=5)
    assert _free_fall_g(task) == pytest.approx(g, rel=1e-9)


def _vertical_contact_force(m, d):
    total, f = 0.0, np.zeros(6)
    for i in range(d.ncon):
        mujoco.mj_contactForce(m, d, i, f)
        frame = d.contact[i].frame.reshape(3, 3)
        total += abs((frame.T @ f[:3])[2])
    return total


def test_standing_locomotion_robot_contact_forces_carry_its_weight():
    """Zero controller (set points at the range centres): the YARS robot stands still."""
    task = tasks.get("hexapod-locomotion", horizon=200)  # 2 s
    *_, d = task.rollout(np.zeros(32))  # the MjData after the last step
    speed = np.linalg.norm(d.qvel[:3])
    assert speed < 0.01, f"not standing still: torso speed {speed} m/s"
    weight = YARS_TOTAL_MASS * YARS["gravity"]
    # 1 %: measured within 0.5 % after 2 s (this session)
    assert _vertical_contact_force(task.model, d) == pytest.approx(weight, rel=0.01)


@pytest.mark.slow
def test_standing_rescue_robot_contact_forces_carry_its_weight_on_average():
    """The LpzRobots robot with a zero controller (set points 0, noise off).

    Its servos have no torque at the set point (coxaDamping 0), so it rocks
    gently (torso speed ~0.1 m/s) instead of standing still: the contact
    forces balance its weight on average (momentum balance), not at each
    instant. Averaged over control steps 50-150 (1-3 s): measured 0.1 %
    off; tolerance 2 %.
    """
    task = tasks.get("hexapod-rescue", horizon=150, sensor_noise=0.0)
    forces = [_vertical_contact_force(task.model, d) for d in task.rollout(np.zeros(156))]
    weight = LPZ_TOTAL_MASS * LPZ["gravity"]
    assert np.mean(forces[50:]) == pytest.approx(weight, rel=0.02)


def test_locomotion_servo_moves_at_yars_speed_to_the_set_point():
    """YARS HingeActuator: 0.75 rad/s beyond 3 deg of the set point, then proportional.

    Robot in the air (gravity and contacts off), joints started away from the
    set points (start_noise), zero controller: set points at the centres of the
    YARS ranges (ThC 0, FTi 5 deg).
    """
    task = tasks.get("hexapod-locomotion", horizon=150, start_noise=0.3)
    m = task.model
    m.opt.gravity[:] = 0.0
    m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    adr = [m.joint(f"{leg}_{j}").qposadr[0] for leg in LEGS for j in ("thc", "fti")]
    target = np.tile([np.mean(YARS["thc_deg"]), np.mean(YARS["fti_deg"])], 6)
    target = np.radians(target)
    q = np.array([d.qpos[adr].copy() for d in task.rollout(np.zeros(32), seed=3)])
    speed = np.abs(np.diff(q, axis=0)) / m.opt.timestep
    far = np.abs(target - q[1:]) > math.radians(2 * YARS["servo_band_deg"])
    moved = far.sum(axis=0) >= 5
    assert moved.sum() >= 6, "start_noise did not move enough joints away from the set point"
    med = np.array([np.median(speed[far[:, j], j]) for j in np.flatnonzero(moved)])
    # 3 %: the free torso's reaction sways the joints (measured 0.745-0.767 rad/s)
    np.testing.assert_allclose(med, YARS["velocity_max"], rtol=0.03)
    # then the proportional law (14.3 1/s) settles every joint on its set point
    np.testing.assert_allclose(q[-1], target, atol=math.radians(0.1))


def test_rescue_hip_servo_follows_lpzrobots_gain():
    """TwoAxisServoVel: v = KP e per 0.01 s step, KP = coxaSpeed / 2 = 15 1/s.

    Robot in the air (gravity and contacts off), constant set points
    0.9 tanh(0.3) (up/down) from 0: per control step (2 physics steps) the
    error shrinks by (1 - KP h)^2 = 0.7225 while the torque bound allows it.
    The up/down joints' ratios over control steps 1-4 have median 0.703
    (measured; 0.49 with KP = 25, 0.82 with KP = 10): the tolerance 0.04
    separates them.
    """
    task = tasks.get("hexapod-rescue", horizon=8, sensor_noise=0.0)
    m = task.model
    m.opt.gravity[:] = 0.0
    m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    theta = np.zeros(156)
    theta[144:] = 0.3  # biases: a = tanh(0.3) on every motor
    adr = [m.joint(f"{leg}_ud").qposadr[0] for leg in LEGS]
    target = LPZ["hip_ud_limit"] * math.tanh(0.3)
    e = np.array([target - d.qpos[adr] for d in task.rollout(theta)])
    ratio = e[2:5] / e[1:4]
    want = (1 - LPZ["hip_gain"] * LPZ["timestep"]) ** 2
    assert np.median(ratio) == pytest.approx(want, abs=0.04)


def test_rescue_sensor_noise_is_lpzrobots_coloured_noise(rescue):
    """ColorUniformNoise(0.1) at strength 0.05: AR(1) with coefficient 1 - tau.

    n_t = (1 - tau) n_{t-1} + sqrt(tau) s U(-1, 1): stationary variance
    tau s^2 / 3 / (1 - (1 - tau)^2), lag-1 autocorrelation 1 - tau.
    """
    task = tasks.get("hexapod-rescue", horizon=4000)
    n = task.sensor_noise_sequence(seed=2)[200:]  # past the start transient
    tau, s = LPZ["noise_tau"], LPZ["noise"]
    var = tau * s * s / 3 / (1 - (1 - tau) ** 2)
    assert n.var() == pytest.approx(var, rel=0.1)
    x = n - n.mean(axis=0)
    rho = (x[1:] * x[:-1]).sum() / (x * x).sum()
    assert rho == pytest.approx(1 - tau, abs=0.02)
