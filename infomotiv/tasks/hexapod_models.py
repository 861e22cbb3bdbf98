"""MJCF models of the paper's two hexapods, generated from documented constants.

Two robots (Zahedi, Martius & Ay 2013, sections "Hexapod locomotion" and
"Hexapod self-rescue"):

* :func:`locomotion_xml` -- the YARS hexapod of the locomotion experiment:
  12 position-controlled joints (thorax-coxa ThC swinging the leg forward /
  backward about the vertical, femur-tibia FTi lifting it), 6 foot-contact
  sensors. Numbers from YARS ``xml/hexapod_low.xml`` (github:kzahedi/YARS,
  stored commit 382f417; its ply meshes are replaced by capsules through the
  joint positions of that file).
* :func:`rescue_xml` -- the LpzRobots ``Hexapod`` of the self-rescue
  experiment: 12 active hip DoF (universal joint: up/down and front/back) and
  16 passive spring DoF (knee and ankle per leg, two joints per whisker), in a
  square trap whose walls are ``wall_height`` high. Numbers from
  ``ode_robots/robots/hexapod.{h,cpp}`` (github:georgmartius/lpzrobots @7e1ef15e,
  ``getDefaultConf`` and ``create``), collected in
  ``shared/reference/tasks.md`` section 2a.

Every number is a module constant below with its source; a constant marked
"chosen" is not in the sources (the paper and the simulators' files do not say)
and is this package's decision. The models are pure functions of their
arguments, so the generated XML is the documentation and the test fixture at
once. Conventions common to both: x is forward, z up, SI units; the robot
never collides with itself (both simulators ignore internal collisions), which
MuJoCo expresses by contype 2 / conaffinity 1 on robot geoms and the opposite
on the world's.

Leg order everywhere is (L1, R1, L2, R2, L3, R3): L/R = left/right, 1 = front,
2 = middle, 3 = hind. Joint angles are signed so that the same command means the
same motion on both sides: ThC (locomotion) / ``fb`` (rescue) positive swings the
foot forward (protraction); FTi (locomotion) / ``ud`` (rescue) positive lifts it.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "LEGS",
    "LOCOMOTION",
    "RESCUE",
    "locomotion_xml",
    "rescue_xml",
]

#: Leg names in the order of actuators and sensors.
LEGS = ("L1", "R1", "L2", "R2", "L3", "R3")
_SIDE = {"L": 1.0, "R": -1.0}  # sign of y
_PAIR_X = {"1": 1, "2": 0, "3": -1}  # front, middle, hind


# ----------------------------------------------------------------------------
# YARS hexapod (locomotion). YARS is y-forward; here x is forward, so YARS
# (x, y, z) = (lateral, forward, up) -> ours (forward, lateral, up).
LOCOMOTION = {
    # hexapod_low.xml <simulator frequency="100">: physics at 100 Hz.
    "timestep": 0.01,
    # <controller module="Python" frequency="10">: control at 10 Hz, i.e. every
    # 10th physics step (Robot.cpp: controller updated when step % 10 == 0).
    "control_dt": 0.1,
    # main body: <mass kg="2"/>, pose z = 0.449429.
    "body_mass": 2.0,
    "body_z": 0.449429,
    # body box half-sizes (chosen: the ply mesh spans the three leg pairs at
    # forward 0, +-2.0 and the hips at lateral 0.425).
    "body_half": (2.3, 0.4, 0.15),
    # legs at YARS y = -2, 0, 2 (rear, centre, front).
    "leg_spacing": 2.0,
    # ThC ("z-axis") joint = femur pose (0.700179, z 0.851405) + joint pose
    # (-0.275206, z -0.398469) -> lateral 0.424973, z 0.452936.
    "hip": (0.424973, 0.452936),
    # FTi ("y-axis") joint = femur pose + (0.353679, z 0.464797)
    # -> lateral 1.053858, z 1.316202 (the femur rises to the knee).
    "knee": (1.053858, 1.316202),
    # tibia pose (1.080657, z 0.851405) is its centre: tibia end at twice the
    # knee-to-centre offset (1.107456, z 0.386608); tibia-tarsus joint FIXED.
    "ankle": (1.107456, 0.386608),
    # tarsus pose (1.613118, z 0.208994); the foot tip (chosen) continues the
    # ankle-to-centre line to the ground plane: lateral ~ 2.03.
    "tarsus_center": (1.613118, 0.208994),
    # <mass kg=".2"/> femur, ".15" tibia, ".1" tarsus.
    "femur_mass": 0.2,
    "tibia_mass": 0.15,
    "tarsus_mass": 0.1,
    # capsule radii (chosen; meshes in YARS).
    "femur_radius": 0.06,
    "tibia_radius": 0.05,
    "foot_radius": 0.05,
    # <deflection min="-35" max="35"/> ThC and min="-15" max="25" FTi, degrees.
    "thc_range_deg": (-35.0, 35.0),
    "fti_range_deg": (-15.0, 25.0),
    # servo: hexapod_low.xml <force max="20.0"/>, <velocity max="0.75"/>,
    # <pid p="0.9"> (unused: the PID call is commented out). YARS's
    # HingeActuator::__processAngularHinge (src/yars/physics/bullet/
    # HingeActuator.cpp, unchanged since the 2016 initial commit) runs before
    # every physics step and drives the joint *velocity*:
    #     v = velocity_max * sign(e) * min(|e|, 3 deg) / 3 deg,  e = q* - q,
    # through Bullet's angular motor. Here: a MuJoCo ``velocity`` actuator
    # (force kv (ctrl - qdot), clipped to +-force_max) whose ctrl the task sets
    # to that law at every physics step.
    # force_max: the file's 20 N m. YARS's loader multiplies it by the
    # simulator frequency (DataRobotSimulationDescription::__convertForces) and
    # Bullet divides the motor bound by the frame rate again, so YARS's torque
    # bound is 2000 N m; in MuJoCo that bound lets random CPGs throw the robot
    # into the air (docs/hexapod.md), so the file's 20 N m is used (chosen).
    "force_max": 20.0,
    "velocity_max": 0.75,
    "servo_band_deg": 3.0,
    # kv = force_max / velocity_max (chosen): a joint commanded at full speed
    # but held still gets exactly force_max; the implicit integrator then
    # tracks the commanded speed without overshoot (a stiffer kv with the
    # torque clipped alternates +-20 N m from step to step at 0.01 s).
    "kv": 20.0 / 0.75,
    # tarsus <friction value="1.0"/>.
    "friction": 1.0,
    "gravity": 9.81,
}


def _fmt(v) -> str:
    return " ".join(f"{float(x):.12g}" for x in np.ravel(v))


def _rotz(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _header(name: str, timestep: float, gravity: float) -> str:
    return f"""<mujoco model="{name}">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{timestep:.12g}" gravity="0 0 {-gravity:.12g}" integrator="implicitfast"/>
  <visual><global offwidth="1280" offheight="960"/></visual>
  <default>
    <geom contype="2" conaffinity="1" condim="3" friction="1 0.005 0.0001"/>
  </default>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1=".35 .4 .45" rgb2=".25 .3 .35"
             width="256" height="256"/>
    <material name="grid" texture="grid" texrepeat="4 4" texuniform="true"/>
    <material name="body" rgba=".75 .55 .25 1"/>
    <material name="leg" rgba=".3 .5 .8 1"/>
    <material name="foot" rgba=".2 .2 .2 1"/>
    <material name="wall" rgba=".7 .3 .3 1"/>
  </asset>
"""


def _floor(size: float) -> str:
    return (
        f'    <geom name="floor" type="plane" size="{size:g} {size:g} 0.1" material="grid" '
        f'contype="1" conaffinity="2"/>\n'
        '    <light pos="0 0 8" dir="0 0 -1" directional="true" castshadow="false"/>\n'
        '    <light pos="2 -2 6" dir="-0.3 0.3 -1" cutoff="60" exponent="2"/>\n'
    )


def _jointpos_sensors(joints: tuple[str, str]) -> str:
    """One ``jointpos`` sensor per actuated joint, in actuator order."""
    return "".join(
        f'    <jointpos name="{leg}_{j}" joint="{leg}_{j}"/>\n' for leg in LEGS for j in joints
    )


def locomotion_xml() -> str:
    """MJCF of the YARS hexapod of the locomotion experiment (see :data:`LOCOMOTION`).

    Bodies per leg: femur (ThC hinge about the vertical at the hip), tibia
    with the tarsus fixed to it (FTi hinge about the leg's forward axis at the
    knee). Actuators: 12 servos in leg order, ThC then FTi per
    leg: ``velocity`` actuators (joint speed servos, torque <= ``force_max``);
    the task sets their ctrl to YARS's servo law at every physics step
    (:class:`infomotiv.tasks.hexapod.HexapodLocomotion`). Sensors: 12
    ``jointpos`` then 6 ``touch`` sites on the feet.
    """
    c = LOCOMOTION
    hx, hz = c["hip"]
    kx, kz = c["knee"]
    ax, az = c["ankle"]
    tcx, tcz = c["tarsus_center"]
    # foot tip: extend ankle -> tarsus centre until the capsule touches ground
    d = np.array([tcx - ax, tcz - az])
    s = (c["foot_radius"] - az) / d[1]
    fx, fz = ax + s * d[0], c["foot_radius"]
    # the robot stands on its feet: shift it so the foot spheres touch z = 0
    z0 = 0.005  # start 5 mm above the floor, then settle
    thc = np.deg2rad(c["thc_range_deg"])
    fti = np.deg2rad(c["fti_range_deg"])
    parts = [_header("hexapod-locomotion", c["timestep"], c["gravity"])]
    parts.append("  <worldbody>\n" + _floor(200.0))
    parts.append(
        f'    <body name="torso" pos="0 0 {c["body_z"] + z0:.12g}">\n'
        '      <freejoint name="root"/>\n'
        f'      <geom name="torso" type="box" size="{_fmt(c["body_half"])}" '
        f'mass="{c["body_mass"]:g}" material="body"/>\n'
        '      <site name="torso" pos="0 0 0" size="0.05"/>\n'
    )
    body_z = c["body_z"]
    for leg in LEGS:
        side = _SIDE[leg[0]]
        x = _PAIR_X[leg[1]] * c["leg_spacing"]
        # hip in the torso frame; the leg's own frame has y' lateral outward.
        hip = np.array([x, side * hx, hz - body_z])
        # the right leg's frame is rotated by 180 deg about z, so "outward" is
        # +y' on both sides.
        knee = np.array([0.0, kx - hx, kz - hz])
        ankle = np.array([0.0, ax - kx, az - kz])
        foot = np.array([0.0, fx - ax, fz - az])
        rot = "0 0 0" if side > 0 else f"0 0 {math.pi:.9g}"
        # ThC: protraction (foot forward, +x world) is a rotation about +z on
        # the right side and about -z on the left side (outward = +y world).
        thc_axis = "0 0 -1" if side > 0 else "0 0 1"
        # FTi: lifting the foot (tibia + tarsus swing outward-up) is a rotation
        # about the leg frame's +x' axis; the leg frame is rotated for R, so
        # the same local axis works for both sides.
        fti_axis = "1 0 0"
        parts.append(
            f'      <body name="{leg}_femur" pos="{_fmt(hip)}" euler="{rot}">\n'
            f'        <joint name="{leg}_thc" type="hinge" axis="{thc_axis}" '
            f'range="{_fmt(thc)}" armature="0.01" damping="0.1"/>\n'
            f'        <geom name="{leg}_femur" type="capsule" fromto="0 0 0 {_fmt(knee)}" '
            f'size="{c["femur_radius"]:g}" mass="{c["femur_mass"]:g}" material="leg"/>\n'
            f'        <body name="{leg}_tibia" pos="{_fmt(knee)}">\n'
            f'          <joint name="{leg}_fti" type="hinge" axis="{fti_axis}" '
            f'range="{_fmt(fti)}" armature="0.01" damping="0.1"/>\n'
            f'          <geom name="{leg}_tibia" type="capsule" fromto="0 0 0 {_fmt(ankle)}" '
            f'size="{c["tibia_radius"]:g}" mass="{c["tibia_mass"]:g}" material="leg"/>\n'
            f'          <geom name="{leg}_tarsus" type="capsule" '
            f'fromto="{_fmt(ankle)} {_fmt(ankle + foot)}" size="{c["foot_radius"]:g}" '
            f'mass="{c["tarsus_mass"]:g}" friction="{c["friction"]:g} 0.005 0.0001" '
            'material="foot"/>\n'
            f'          <site name="{leg}_foot" pos="{_fmt(ankle + foot)}" '
            f'size="{1.5 * c["foot_radius"]:g}"/>\n'
            "        </body>\n"
            "      </body>\n"
        )
    parts.append("    </body>\n  </worldbody>\n  <actuator>\n")
    vm, fm = c["velocity_max"], c["force_max"]
    for leg in LEGS:
        for j in ("thc", "fti"):
            parts.append(
                f'    <velocity name="{leg}_{j}" joint="{leg}_{j}" kv="{c["kv"]:.12g}" '
                f'ctrlrange="{-vm:g} {vm:g}" forcerange="{-fm:g} {fm:g}"/>\n'
            )
    parts.append("  </actuator>\n  <sensor>\n" + _jointpos_sensors(("thc", "fti")))
    for leg in LEGS:
        parts.append(f'    <touch name="{leg}_contact" site="{leg}_foot"/>\n')
    parts.append("  </sensor>\n</mujoco>\n")
    return "".join(parts)


# ----------------------------------------------------------------------------
# LpzRobots hexapod (self-rescue), getDefaultConf() with size = 1 unless noted.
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
