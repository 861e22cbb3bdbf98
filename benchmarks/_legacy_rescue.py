"""The self-rescue model as it was before issue 11, kept only for the side-by-side benchmark.

A frozen copy of ``infomotiv.tasks.hexapod_models.rescue_xml`` at commit
9c0f22e (mixed LpzRobots configuration, PD hip servos, timestep 0.005 s,
MuJoCo's default contacts). ``LegacyRescue`` runs it with the shared episode
loop of the hexapod tasks, as ``HexapodRescue`` did then. Not part of the
library: ``benchmarks/bench_hexapod.py`` compares it with the current model.
"""

from __future__ import annotations

import math

import numpy as np

from infomotiv.tasks.hexapod import HexapodRescue, _HexapodTask
from infomotiv.tasks.hexapod_models import (
    _PAIR_X,
    _SIDE,
    LEGS,
    _floor,
    _fmt,
    _header,
    _jointpos_sensors,
)

_L = 0.6  # legLength
_H = 1.0 / 8.0  # height (times size)
_W = 1.0 / 3.0  # width
_LEGMASS = (1 - 0.7) * 1.0 / (6 * 2)  # (1 - percentageBodyMass) mass / (legNumber 2)
RESCUE = {
    # odeconfig.cpp simstepsize 0.01; here 0.005 (chosen: two MuJoCo steps per
    # ODE step keep the 2.5 g tarsi stable under the stiff hip servos).
    "timestep": 0.005,
    # simulations/hexapod/main.cpp controlinterval 2 x 0.01 s = 0.02 s per
    # control step, so T = 1250 steps = 25 s as in the paper.
    "control_dt": 0.02,
    # simulations/hexapod/main.cpp sets gravity -6 (odeconfig.cpp default
    # -9.81; the paper is silent): with 9.81 the 1 N m hip servos cannot carry
    # the trunk on a tripod (3.3 N per leg x 0.3 m coxa = their full torque).
    "gravity": 6.0,
    # trunk Box(size, width, height) = 1 x 1/3 x 1/8 m, mass = mass * pBM = 0.7 kg,
    # at z = legLength.
    "trunk": (1.0, _W, _H),
    "trunk_mass": 1.0 * 0.7,
    "trunk_z": _L,
    "leg_length": _L,
    # paper: "the hind legs are 10 % larger" -> backLegFactor = 1.1 (n < 2 in
    # LpzRobots are the hind pair).
    "back_leg_factor": 1.1,
    "leg_mass": _LEGMASS,  # 0.025 kg per coxa and per tibia
    # legdist = size 0.9 / (legNumber/2 - 1); x = -size/2.2 + k legdist;
    # y = -+width/2; z = legLength - height/3.
    "leg_x": tuple(-1.0 / 2.2 + k * 0.9 / 2 for k in range(3)),  # hind, middle, front
    "hip_z": _L - _H / 3,
    # legSpreading pi/12: hind legs turned back, front legs forward.
    "leg_spreading": math.pi / 12,
    # coxa Capsule(len/15, len/2); tibia Capsule(len/16, len/2) bent by 1.5 rad.
    "tibia_bend": 1.5,
    # tarsus: Capsule(rad2/2, len2/2), mass legmass/10, angled back by pi/12;
    # numTarsusSections = 1 as in simulations/hexapod/main.cpp, so that the
    # lower leg (tibia + tarsus) is 0.30 + 0.15 = 0.45 m as the paper says.
    "tarsus_angle": math.pi / 12,
    # hip: coxaJointLimitV = pi/8 (up/down), coxaJointLimitH = pi/4 (front/back).
    "hip_ud_limit": math.pi / 8,
    "hip_fb_limit": math.pi / 4,
    # TwoAxisServoVel: v_des = (maxVel/2) (q_target - q) with coxaSpeed 30 ->
    # 15 1/s, torque bounded by coxaPower = 1 N m. Position actuator with
    # kp / kv = 15 1/s and forcerange +-1 (kv chosen).
    "hip_power": 1.0,
    "hip_gain": 15.0,
    "hip_kv": 0.5,
    # knee: HingeServo held at 0 by a ConstantMotor: spring tebiaPower = 1.2 N m
    # per rad, damping tebiaPower * tebiaDamping(0.01); range +-tebiaJointLimit
    # = +-pi/4, ODE stops at 1.3 x range.
    "knee_stiffness": 1.2,
    "knee_damping": 1.2 * 0.01,
    "knee_limit": 1.3 * math.pi / 4,
    # ankle: OneAxisServoVel held at 0, v_des = 10 (0 - q), torque <= 1.2 N m:
    # a spring 1.2 N m/rad with damping 1.2 / 10 (time constant 0.1 s).
    "ankle_stiffness": 1.2,
    "ankle_damping": 0.12,
    "ankle_limit": 1.3 * math.pi / 4,
    # whiskers: at (size/2 + L/30, +-width/4, L + height/5), seg1 Capsule(L/30,
    # L/2), hinge about x, spring 0.1, damping 0.1*0.01, range +-pi/6; seg2
    # Capsule(L/60, L/2), bent pi/10, hinge about y, spring 0.05; masses
    # legmass/10. Pointing forward, pi/10 up, spread pi/10 sideways.
    "whisker_spread": math.pi / 10,
    "whisker_stiffness": (0.1, 0.05),
    "whisker_damping": (0.1 * 0.01, 0.05 * 0.01),
    "whisker_limit": 1.3 * math.pi / 6,
    # useBigBox: geom-only box 2 x 1 x 1 (size 2, width*3, size) 1.2 height +
    # 0.5 above the trunk centre: keeps the robot from ending on its back.
    "big_box": (2.0, 3 * _W, 1.0),
    # Playground wall thickness 0.2 m (simulations/hexapod/main.cpp,
    # Playground(8, 0.2, 1)).
    "wall_thickness": 0.2,
    # trap radius r: half the inner side of the square trap (chosen; the paper
    # shows the trap only in its figure 7B, about twice the robot's length).
    "trap_radius": 1.5,
}


def _tilt(u: np.ndarray, down_angle: float) -> np.ndarray:
    """Unit vector: horizontal direction u pitched down by down_angle."""
    return np.array(
        [u[0] * math.cos(down_angle), u[1] * math.cos(down_angle), -math.sin(down_angle)]
    )


def rescue_xml(wall_height: float = 0.0, trap_radius: float | None = None) -> str:
    """MJCF of the LpzRobots hexapod in a square trap (see :data:`RESCUE`).

    Per leg: coxa on a two-hinge hip (``ud``: up/down about the horizontal
    axis across the leg, ``fb``: front/back about the vertical), tibia on a
    passive spring knee, tarsus on a passive spring ankle; two whiskers with two
    spring hinges each. Actuators: 12 ``position`` servos (leg order, ``ud``
    then ``fb``). Sensors: the 12 active joint angles (``jointpos``).

    Parameters
    ----------
    wall_height : float
        Height h of the trap's walls in m (paper: 0, 0.1, 0.2); 0 builds none.
    trap_radius : float, optional
        Half the inner side r of the square trap in m (default
        ``RESCUE["trap_radius"]``).
    """
    c = RESCUE
    r = c["trap_radius"] if trap_radius is None else float(trap_radius)
    parts = [_header("hexapod-rescue", c["timestep"], c["gravity"])]
    parts.append("  <worldbody>\n" + _floor(100.0))
    if wall_height > 0:
        t = c["wall_thickness"]
        hh = wall_height / 2
        for i, (px, py, sx, sy) in enumerate(
            (
                (r + t / 2, 0.0, t / 2, r + t),
                (-r - t / 2, 0.0, t / 2, r + t),
                (0.0, r + t / 2, r + t, t / 2),
                (0.0, -r - t / 2, r + t, t / 2),
            )
        ):
            parts.append(
                f'    <geom name="wall{i}" type="box" pos="{px:g} {py:g} {hh:g}" '
                f'size="{sx:g} {sy:g} {hh:g}" material="wall" contype="1" conaffinity="2"/>\n'
            )
    tx, tw, th = c["trunk"]
    # The LpzRobots robot is created with its trunk at z = legLength; the legs
    # reach below the floor line only through their stops, so we drop it from
    # the height where its lowest foot just touches (computed below).
    legs_xml = []
    lowest = 0.0
    for leg in LEGS:
        side = _SIDE[leg[0]]
        k = _PAIR_X[leg[1]] + 1  # 0 hind, 1 middle, 2 front (LpzRobots n // 2)
        length = c["leg_length"] * (c["back_leg_factor"] if k == 0 else 1.0)
        len1, rad1 = length / 2, length / 15
        len2, rad2 = length / 2, length / 16
        tar_len, tar_rad = len2 / 2, rad2 / 2
        m = c["leg_mass"]
        hip = np.array([c["leg_x"][k], side * tw / 2, c["hip_z"] - c["trunk_z"]])
        # outward direction, turned back (hind) or forward (front) by the spread
        yaw = side * (math.pi / 2) + side * (k - 1) * c["leg_spreading"]
        u = np.array([math.cos(yaw), math.sin(yaw), 0.0])
        # hinge axes in world (trunk) frame: fb about z (protraction positive),
        # ud about the horizontal axis across the leg (lift positive)
        fb_axis = np.array([0.0, 0.0, -side])
        ud_axis = np.cross(np.array([0.0, 0.0, 1.0]), u) * -1.0  # lift: foot up
        # the axis a = -(z x u) satisfies a x u = +z-ish: rotating u about a lifts it
        knee = u * len1
        tdir = _tilt(u, c["tibia_bend"])
        ankle = knee + tdir * len2
        adir = _tilt(u, c["tibia_bend"] - c["tarsus_angle"])
        foot = ankle + adir * tar_len
        lowest = min(lowest, hip[2] + foot[2] - tar_rad)
        legs_xml.append(
            f'      <body name="{leg}_coxa" pos="{_fmt(hip)}">\n'
            f'        <joint name="{leg}_ud" type="hinge" axis="{_fmt(ud_axis)}" '
            f'range="{-c["hip_ud_limit"]:.12g} {c["hip_ud_limit"]:.12g}" armature="0.002"/>\n'
            f'        <joint name="{leg}_fb" type="hinge" axis="{_fmt(fb_axis)}" '
            f'range="{-c["hip_fb_limit"]:.12g} {c["hip_fb_limit"]:.12g}" armature="0.002"/>\n'
            f'        <geom name="{leg}_coxa" type="capsule" fromto="0 0 0 {_fmt(knee)}" '
            f'size="{rad1:.12g}" mass="{m:.12g}" material="leg"/>\n'
            f'        <body name="{leg}_tibia" pos="{_fmt(knee)}">\n'
            f'          <joint name="{leg}_knee" type="hinge" axis="{_fmt(ud_axis)}" '
            f'range="{-c["knee_limit"]:.12g} {c["knee_limit"]:.12g}" '
            f'stiffness="{c["knee_stiffness"]:g}" damping="{c["knee_damping"]:g}" '
            'armature="0.001"/>\n'
            f'          <geom name="{leg}_tibia" type="capsule" fromto="0 0 0 '
            f'{_fmt(ankle - knee)}" size="{rad2:.12g}" mass="{m:.12g}" material="leg"/>\n'
            f'          <body name="{leg}_tarsus" pos="{_fmt(ankle - knee)}">\n'
            f'            <joint name="{leg}_ankle" type="hinge" axis="{_fmt(ud_axis)}" '
            f'range="{-c["ankle_limit"]:.12g} {c["ankle_limit"]:.12g}" '
            f'stiffness="{c["ankle_stiffness"]:g}" damping="{c["ankle_damping"]:g}" '
            'armature="0.001"/>\n'
            f'            <geom name="{leg}_tarsus" type="capsule" fromto="0 0 0 '
            f'{_fmt(foot - ankle)}" size="{tar_rad:.12g}" mass="{m / 10:.12g}" '
            'material="foot"/>\n'
            "          </body>\n"
            "        </body>\n"
            "      </body>\n"
        )
    z_start = -lowest + 0.002
    parts.append(
        f'    <body name="torso" pos="0 0 {z_start:.12g}">\n'
        '      <freejoint name="root"/>\n'
        f'      <geom name="torso" type="box" size="{tx / 2:g} {tw / 2:.12g} {th / 2:g}" '
        f'mass="{c["trunk_mass"]:g}" material="body"/>\n'
    )
    bx, by, bz = c["big_box"]
    parts.append(
        f'      <geom name="big_box" type="box" pos="0 0 {1.2 * th + bz / 2:g}" '
        f'size="{bx / 2:g} {by / 2:g} {bz / 2:g}" mass="0" group="3" rgba="1 1 1 0.1"/>\n'
        '      <site name="torso" pos="0 0 0" size="0.03"/>\n'
    )
    parts.extend(legs_xml)
    # whiskers
    L = c["leg_length"]
    l1, t1 = L / 2, L / 30
    legmass = c["leg_mass"]
    for name, n in (("wl", 1.0), ("wr", -1.0)):
        mount = np.array([tx / 2 + t1, n * tw / 4, th / 5 + L - c["trunk_z"]])
        pitch = math.pi / 10  # pointing forward, pi/10 up
        spread = c["whisker_spread"]
        d1 = np.array(
            [
                math.cos(pitch) * math.cos(spread),
                n * math.cos(pitch) * math.sin(spread),
                math.sin(pitch),
            ]
        )
        d2 = np.array(
            [
                math.cos(2 * pitch) * math.cos(2 * spread),
                n * math.cos(2 * pitch) * math.sin(2 * spread),
                math.sin(2 * pitch),
            ]
        )
        ks, kd = c["whisker_stiffness"], c["whisker_damping"]
        lim = c["whisker_limit"]
        parts.append(
            f'      <body name="{name}1" pos="{_fmt(mount)}">\n'
            f'        <joint name="{name}1" type="hinge" axis="1 0 0" range="{-lim:.12g} '
            f'{lim:.12g}" stiffness="{ks[0]:g}" damping="{kd[0]:g}" armature="0.0005"/>\n'
            f'        <geom name="{name}1" type="capsule" fromto="0 0 0 {_fmt(d1 * l1)}" '
            f'size="{t1:.12g}" mass="{legmass / 10:.12g}" material="foot"/>\n'
            f'        <body name="{name}2" pos="{_fmt(d1 * l1)}">\n'
            f'          <joint name="{name}2" type="hinge" axis="0 1 0" range="{-lim:.12g} '
            f'{lim:.12g}" stiffness="{ks[1]:g}" damping="{kd[1]:g}" armature="0.0005"/>\n'
            f'          <geom name="{name}2" type="capsule" fromto="0 0 0 {_fmt(d2 * l1)}" '
            f'size="{t1 / 2:.12g}" mass="{legmass / 10:.12g}" material="foot"/>\n'
            "        </body>\n"
            "      </body>\n"
        )
    parts.append("    </body>\n  </worldbody>\n  <actuator>\n")
    kv = c["hip_kv"]
    kp = kv * c["hip_gain"]
    for leg in LEGS:
        for j, lim in (("ud", c["hip_ud_limit"]), ("fb", c["hip_fb_limit"])):
            parts.append(
                f'    <position name="{leg}_{j}" joint="{leg}_{j}" kp="{kp:.12g}" kv="{kv:.12g}" '
                f'ctrlrange="{-lim:.12g} {lim:.12g}" '
                f'forcerange="{-c["hip_power"]:g} {c["hip_power"]:g}"/>\n'
            )
    parts.append("  </actuator>\n  <sensor>\n" + _jointpos_sensors(("ud", "fb")))
    parts.append("  </sensor>\n</mujoco>\n")
    return "".join(parts)


class LegacyRescue(_HexapodTask):
    """The pre-issue-11 rescue task: old model, shared episode loop, no sensor noise."""

    name = "hexapod-rescue-legacy"
    n_params = 156
    _v_max = 3.0
    _controller = HexapodRescue._controller

    def __init__(self, wall_height: float = 0.0, horizon: int = 1250) -> None:
        self.wall_height = wall_height
        self.trap_radius = RESCUE["trap_radius"]
        self._build(rescue_xml(wall_height), RESCUE["control_dt"], horizon, 0.0)
        self.sensor_names = tuple(f"{leg}_{j}" for leg in LEGS for j in ("ud", "fb"))
        self.sensor_ranges = self.joint_ranges.copy()

    def _r_ex(self, xy: np.ndarray) -> float:
        return max(0.0, float(math.hypot(xy[0], xy[1])) - self.trap_radius)
