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
  experiment: 12 active hip DoF (universal joint: up/down and front/back,
  LpzRobots' velocity servos) and 16 passive DoF (knee springs, ankle servos
  held at 0, two spring joints per whisker), in a square trap whose walls are
  ``wall_height`` high. All physics from ONE LpzRobots configuration, the
  hexapod simulation ``ode_robots/simulations/hexapod/main.cpp``
  (github:georgmartius/lpzrobots @7e1ef15e) on top of
  ``Hexapod::getDefaultConf`` (``ode_robots/robots/hexapod.{h,cpp}``) and
  OdeConfig's defaults; geometry as ``Hexapod::create`` builds it.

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
import re

import numpy as np

__all__ = [
    "LEGS",
    "LOCOMOTION",
    "RESCUE",
    "locomotion_xml",
    "RESCUE_CONTACTS",
    "RESCUE_PHYSICS",
    "lpz_surface",
    "ode_contact",
    "rescue_physics",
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


#: the floor's texture and the materials both hexapod models draw with
_ASSETS = """  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1=".35 .4 .45" rgb2=".25 .3 .35"
             width="256" height="256"/>
    <material name="grid" texture="grid" texrepeat="4 4" texuniform="true"/>
    <material name="body" rgba=".75 .55 .25 1"/>
    <material name="leg" rgba=".3 .5 .8 1"/>
    <material name="foot" rgba=".2 .2 .2 1"/>
    <material name="wall" rgba=".7 .3 .3 1"/>
"""


def _header(name: str, timestep: float, gravity: float) -> str:
    return f"""<mujoco model="{name}">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{timestep:.12g}" gravity="0 0 {-gravity:.12g}" integrator="implicitfast"/>
  <visual><global offwidth="1280" offheight="960"/></visual>
  <default>
    <geom contype="2" conaffinity="1" condim="3" friction="1 0.005 0.0001"/>
  </default>
{_ASSETS}  </asset>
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
# LpzRobots hexapod (self-rescue): ONE configuration, the hexapod simulation
# ode_robots/simulations/hexapod/main.cpp (ThisSim::start) of
# github:georgmartius/lpzrobots @7e1ef15e, on top of Hexapod::getDefaultConf()
# (ode_robots/robots/hexapod.h) and OdeConfig's defaults (ode_robots/odeconfig.cpp).
# "main.cpp:N" below is a line of that file, "hexapod.h:N" / "hexapod.cpp:N"
# of the robot. Geometry (size 1) as built by Hexapod::create().
_MAIN = "simulations/hexapod/main.cpp"
_L = 0.6  # hexapod.h:128 legLength
_H = 1.0 / 8.0  # hexapod.h:126 height (times size 1)
_W = 1.0 / 3.0  # hexapod.h:125 width
_PBM = 0.5  # main.cpp:130 percentageBodyMass (default 0.7)
_MASS = 1.0  # hexapod.h:130 mass
_LEGMASS = (1 - _PBM) * _MASS / (6 * 2)  # hexapod.cpp:84 legmass = 0.0417 kg

RESCUE = {
    "config": f"lpzrobots@7e1ef15e ode_robots/{_MAIN}",
    # odeconfig.cpp:40 simstepsize 0.01 (main.cpp does not change it).
    "timestep": 0.01,
    # main.cpp:81 controlinterval 2: the controller runs every 2 physics steps,
    # 0.02 s, so the paper's T = 1250 steps are 25 s.
    "control_dt": 0.02,
    # main.cpp:83 gravity -6.
    "gravity": 6.0,
    # main.cpp:80 noise 0.05 (global noise strength, odeconfig.cpp:33 default
    # 0.1) with main.cpp:215 One2OneWiring(new ColorUniformNoise(0.1)): every
    # control step n <- n + sqrt(tau) U(-1, 1) strength - tau n, tau = 0.1,
    # added to the [-1, 1]-scaled sensors (selforg/utils/noisegenerator.h
    # ColorUniformNoise::add, selforg/wirings/one2onewiring.cpp).
    "sensor_noise": 0.05,
    "noise_tau": 0.1,
    # trunk Box(size, width, height) = 1 x 1/3 x 1/8 m (hexapod.cpp:272),
    # mass mass * percentageBodyMass = 0.5 kg (hexapod.cpp:275), at z = legLength.
    "trunk": (1.0, _W, _H),
    "trunk_mass": _MASS * _PBM,
    "trunk_z": _L,
    "leg_length": _L,
    # paper: "the hind legs are 10 % larger" -> backLegFactor 1.1 (hexapod.cpp:
    # 399-400, n < 2 are the hind pair); LpzRobots' default and main.cpp keep 1.0.
    "back_leg_factor": 1.1,
    "leg_mass": _LEGMASS,  # per coxa and per tibia (hexapod.cpp:417, 455)
    # hexapod.cpp:395-411: legdist = size 0.9 / (legNumber/2 - 1);
    # x = -size/2.2 + k legdist; y = -+width/2; z = legLength - height/3.
    "leg_x": tuple(-1.0 / 2.2 + k * 0.9 / 2 for k in range(3)),  # hind, middle, front
    "hip_z": _L - _H / 3,
    # hexapod.h:139 legSpreading pi/12: hind legs turned back, front forward.
    "leg_spreading": math.pi / 12,
    # hexapod.cpp:402-405, 456: coxa Capsule(len/15, len/2); tibia
    # Capsule(len/16, len/2) bent by 1.5 rad.
    "tibia_bend": 1.5,
    # hexapod.cpp:498-505 tarsus Capsule(rad2/2, len2/2), mass legmass/10,
    # angled back by pi/12; main.cpp:133 numTarsusSections 1, so the lower leg
    # (tibia + tarsus) is 0.30 + 0.15 = 0.45 m as the paper says.
    "tarsus_angle": math.pi / 12,
    # hip servo limits main.cpp:127 coxaJointLimitV 0.9 (up/down) and
    # main.cpp:128 coxaJointLimitH 1.3 (front/back): the servo's set-point
    # range [-limit, limit]; the joint stops sit at 1.3 x limit
    # (TwoAxisServo::setMinMax1/2 with jointLimit 1.3, twoaxisservo.h).
    "hip_ud_limit": 0.9,
    "hip_fb_limit": 1.3,
    "stop_factor": 1.3,
    # TwoAxisServoVel (twoaxisservo.cpp:111-173, created hexapod.cpp:443, set
    # hexapod.cpp:691-699): each physics step, velocity set point
    # v = KP e (KP = coxaSpeed / 2, hexapod.h:136 coxaSpeed 30, so 15 1/s),
    # |v| <= |e| / dt (pid.cpp:138 stepVelocity), reached by an ODE angular
    # motor with torque bound power tanh(2 |e| / (max - min) + damp),
    # main.cpp:125 coxaPower 1.5, hexapod.h:135 coxaDamping 0.
    "hip_power": 1.5,
    "hip_gain": 15.0,
    "hip_damp": 0.0,
    # knee: HingeServo (OneAxisServo, PID) held at 0 by a ConstantMotor
    # (hexapod.cpp:474-483, 700-704): torque KP (-q - KD qdot) clipped to +-KP
    # (oneaxisservo.cpp:45-61, pid.cpp:67-90) with KP = main.cpp:126
    # tebiaPower 0.8 and KD = hexapod.h:146 tebiaDamping 0.01; set-point range
    # +-main.cpp:129 tebiaJointLimit 1.8, stops at 1.3 x 1.8.
    "knee_power": 0.8,
    "knee_kd": 0.01,
    "knee_limit": 1.8,
    # ankle (tarsus): OneAxisServoVel held at 0 (hexapod.cpp:533-537, 705-709):
    # v = KP (0 - q), KP = maxVel / 2 = 10 (default maxVel 20,
    # oneaxisservo.h:209), torque bound tebiaPower tanh(|q| / tebiaJointLimit
    # + tebiaDamping) (oneaxisservo.cpp:104-123); stops at 1.3 x 1.8.
    "ankle_power": 0.8,
    "ankle_gain": 10.0,
    "ankle_damp": 0.01,
    "ankle_limit": 1.8,
    # gain (chosen) of the MuJoCo velocity actuator standing in for ODE's
    # angular motor, a velocity constraint that applies any torque within its
    # bound: torque = clip(kv (v - qdot), +-bound) with kv large, integrated
    # implicitly (implicitfast; MuJoCo drops a clamped actuator's derivative).
    "motor_kv": 5.0,
    # joint armature (rotor inertia, chosen; none in ODE): keeps the 4 g tarsi
    # and the whiskers from chattering against the floor at the 0.01 s step.
    "armature": {"hip": 0.002, "knee": 0.001, "ankle": 0.001, "whisker": 0.0005},
    # whiskers (hexapod.cpp:608-657): at (size/2 + L/30, +-width/4, L + height/5),
    # seg1 Capsule(L/30, L/2), hinge about x, HingeServo KP 0.1, KD 0.01,
    # range +-pi/6 (stops 1.3 x); seg2 Capsule(L/60, L/2), bent pi/10, hinge
    # about y, KP 0.05; masses legmass/10; hexapod.h:154 whiskerSpread pi/10.
    "whisker_spread": math.pi / 10,
    "whisker_power": (0.1, 0.05),
    "whisker_kd": 0.01,
    "whisker_limit": math.pi / 6,
    # main.cpp:131 useBigBox false (the getDefaultConf() default true would add
    # a geom-only 2 x 1 x 1 m box 1.2 height + 0.5 above the trunk,
    # hexapod.cpp:281-290, colliding with the world but not drawn).
    "big_box_size": (2.0, 3 * _W, 1.0),
    # contacts: robot main.cpp:138 substance.toRubber(20) (roughness 3,
    # hardness 20, elasticity 0.95, slip 0), floor and walls the default
    # substance toPlastic(0.8) (roughness 0.8, hardness 40, elasticity 0.5,
    # slip 0.01); osg/substance.cpp getSurfaceParams combines them to
    # mu = 3 x 0.8 = 2.4, a contact spring kp = 100 h1 h2 / (h1 + h2) = 1333 N/m
    # and damper kd = 50 ((1-e1) h2 + (1-e2) h1) / (h1 + h2) = 10 N s/m
    # (as ODE soft ERP/CFM), a friction pyramid (dContactApprox1).
    "friction": 2.4,
    "contact_kp": 100 * 20 * 40 / (20 + 40),
    "contact_kd": 50 * ((1 - 0.95) * 40 + (1 - 0.5) * 20) / (20 + 40),
    # ODE applies kp, kd per contact point as a force on whatever mass the
    # contact meets; MuJoCo's solref / solimp act on accelerations.
    # contacts="ode" (default): each robot geom gets the exact image of ODE's
    # implicit contact step on its body's mass (see :func:`ode_contact`).
    # contacts="leg-mass" (the model before): kp and kd divided by the robot's
    # mass per leg (chosen) as solref's stiffness and damping, MuJoCo's
    # default solimp.
    "contact_mass": _MASS / 6,
    # Playground wall thickness 0.2 m (main.cpp:88 Playground(8, 0.2, 1)).
    "wall_thickness": 0.2,
    # trap radius r: half the inner side of the square trap (chosen; the paper
    # shows the trap only in its figure 7B, about twice the robot's length).
    "trap_radius": 1.5,
}


def lpz_surface(
    hardness1: float, elasticity1: float, hardness2: float, elasticity2: float
) -> tuple[float, float]:
    """LpzRobots' contact spring kp (N/m) and damper kd (N s/m) of two substances.

    ``osg/substance.cpp`` ``Substance::getSurfaceParams``::

        kp = 100 h1 h2 / (h1 + h2),   kd = 50 ((1 - e1) h2 + (1 - e2) h1) / (h1 + h2)
    """
    h1, e1, h2, e2 = hardness1, elasticity1, hardness2, elasticity2
    return 100 * h1 * h2 / (h1 + h2), 50 * ((1 - e1) * h2 + (1 - e2) * h1) / (h1 + h2)


#: the self-rescue task's physics (``HexapodRescue(physics=...)``): changes to
#: :data:`RESCUE`. "source" is main.cpp's (0.01 s step, robot rubber(20) on
#: plastic floor and walls: 1333 N/m, 10 N s/m). "fine" (issue 20) a 10x finer
#: step, 0.001 s (20 per control step), and every surface in LpzRobots'
#: stiffest substance, ``toMetal`` (hardness 200, elasticity 0.8,
#: osg/substance.cpp): metal on metal, kp = 100 x 200 x 200 / 400 = 10000 N/m,
#: kd = 50 (0.2 x 200 + 0.2 x 200) / 400 = 10 N s/m; the roughnesses are kept
#: (rubber 3 on plastic 0.8), so the friction mu = 2.4 is the source's.
#: The coarsest step of LpzRobots' steps tried at which random and learned
#: controllers keep every foot above -3 cm and the trunk above -1.5 cm
#: (docs/hexapod.md, "Contacts"). Control period, gravity, servos and
#: geometry are the source's.
RESCUE_PHYSICS = {
    "source": {},
    "fine": {
        "timestep": 0.001,
        "contact_kp": lpz_surface(200, 0.8, 200, 0.8)[0],
        "contact_kd": lpz_surface(200, 0.8, 200, 0.8)[1],
    },
}


def rescue_physics(physics: str = "source") -> dict:
    """:data:`RESCUE` with the changes of physics ``physics`` (a new dict)."""
    if physics not in RESCUE_PHYSICS:
        raise ValueError(
            f"physics must be one of {', '.join(map(repr, RESCUE_PHYSICS))}, got {physics!r}"
        )
    return {**RESCUE, **RESCUE_PHYSICS[physics]}


def _tilt(u: np.ndarray, down_angle: float) -> np.ndarray:
    """Unit vector: horizontal direction u pitched down by down_angle."""
    return np.array(
        [u[0] * math.cos(down_angle), u[1] * math.cos(down_angle), -math.sin(down_angle)]
    )


def ode_contact(
    kp: float, kd: float, h: float, mass: float, friction: float | None = None
) -> tuple[float, float, float]:
    """MuJoCo (stiffness, damping, impedance) that reproduce one ODE soft contact.

    ODE (``Substance::getSurfaceParams``) sets ERP = h kp / (h kp + kd) and
    CFM = 1 / (h kp + kd); its step then solves J v' = -ERP r / h - CFM f, i.e.
    f = -kp r - (kd + h kp) v' (r the signed distance, v' the new normal
    velocity): an implicit spring-damper, a force whatever the mass. On a
    contact of mass m, with v' = v + h (a0 + f / m), that is::

        a = (1 - d) a0 - B v - K r,   c = h (kd + h kp) / m,   d = c / (1 + c),
        K = kp / (m (1 + c)),   B = (kd + h kp) / (m (1 + c))

    which is MuJoCo's soft constraint a = (1 - d) a0 + d a_ref with solimp
    dmin = dmax = d and a direct solref (-K, -B): MuJoCo scales a direct
    stiffness by d / dmax^2 and damping by 1 / dmax, so d a_ref = -B v - K r,
    and its regulariser R = (1 - d) / d / m (m = 1 / ``body_invweight0``).

    With a pyramidal friction cone of coefficient ``friction`` = mu, MuJoCo
    splits the contact into 4 edges with R_edge = 2 mu^2 (1 + mu^2) (1 - d')
    / d' / m each, so the normal force sees R_edge / 4: the impedance d' is
    chosen so that R_edge / 4 = (1 - d) / d / m, and K, B scaled by d' / d to
    keep a_ref (the image is then exact for a contact without tangential
    load; for mu = 1 it is the cone-free one).

    Returns
    -------
    K (1/s^2), B (1/s), d (``solimp[0:2]``)
    """
    c = h * (kd + h * kp) / mass
    K, B, d = kp / (mass * (1 + c)), (kd + h * kp) / (mass * (1 + c)), c / (1 + c)
    if friction is None:
        return K, B, d
    rho = 2.0 / (c * friction**2 * (1 + friction**2))  # (1 - d') / d'
    d_edge = 1.0 / (1.0 + rho)
    return K * d_edge / d, B * d_edge / d, d_edge


def _rescue_header(c: dict) -> str:
    # ODE's contacts: friction pyramid (dContactApprox1), soft spring-damper
    # (contacts="ode" overrides solref / solimp per robot geom, priority 1: a
    # contact with a world geom then takes the robot geom's parameters alone)
    k = c["contact_kp"] / c["contact_mass"]
    b = c["contact_kd"] / c["contact_mass"]
    return f"""<mujoco model="hexapod-rescue">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{c["timestep"]:.12g}" gravity="0 0 {-c["gravity"]:.12g}"
          integrator="implicitfast" cone="pyramidal"/>
  <visual><global offwidth="1280" offheight="960"/></visual>
  <default>
    <geom contype="2" conaffinity="1" condim="3" friction="{c["friction"]:g} 0.005 0.0001"
          solref="{-k:.6g} {-b:.6g}"/>
  </default>
{_ASSETS}    <material name="bigbox" rgba=".9 .9 .9 .25"/>
  </asset>
"""


#: contact models of :func:`rescue_xml`
RESCUE_CONTACTS = ("ode", "leg-mass")


def rescue_xml(
    wall_height: float = 0.0,
    trap_radius: float | None = None,
    big_box: bool = False,
    contacts: str = "ode",
    physics: str = "source",
) -> str:
    """MJCF of the LpzRobots hexapod in a square trap (see :data:`RESCUE`).

    Per leg: coxa on a two-hinge hip (``ud``: up/down about the horizontal
    axis across the leg, ``fb``: front/back about the vertical), tibia on a
    passive spring knee, tarsus on a passive servo ankle; two whiskers with two
    spring hinges each. Actuators, in this order: 12 hip velocity servos (leg
    order, ``ud`` then ``fb``; ``ctrl`` = velocity set point, the torque bound
    is set every physics step by the task), 6 ankle velocity servos (likewise),
    6 knee and 4 whisker springs (``general`` actuators: torque
    clip(-KP (q + KD qdot), +-KP), no control input). Sensors: the 12 hip
    joint angles (``jointpos``). Contacts: LpzRobots' spring and damper
    (``contact_kp``, ``contact_kd``), see ``contacts``.

    Parameters
    ----------
    wall_height : float
        Height h of the trap's walls in m (paper: 0, 0.1, 0.2); 0 builds none.
    trap_radius : float, optional
        Half the inner side r of the square trap in m (default
        ``RESCUE["trap_radius"]``).
    big_box : bool
        Add LpzRobots' ``useBigBox`` box on the trunk (off in the source
        configuration). Drawn half-transparent, it collides with the floor and
        walls as in LpzRobots (robot geoms never collide with each other).
    contacts : {"ode", "leg-mass"}
        "ode" (default): per robot geom, :func:`ode_contact` on the mass
        1 / ``body_invweight0`` of its body (MuJoCo's own constraint-mass
        estimate, at the initial pose) and the friction pyramid's mu: ODE's
        contact step reproduced for a contact on that mass. "leg-mass" (the
        model before, for comparison): solref (-kp / m, -kd / m) with m the
        robot's mass per leg (1/6 kg) and MuJoCo's default solimp on every
        geom; with mu = 2.4 its pyramid makes it mu^2 (1 + mu^2) / 2 = 19.5x
        softer at rest than the solref suggests.
    physics : {"source", "fine"}
        Physics step and contact substance (:data:`RESCUE_PHYSICS`): "source"
        (default) main.cpp's, "fine" a finer step with a stiffer substance.
    """
    import mujoco

    if contacts not in RESCUE_CONTACTS:
        raise ValueError(f"contacts must be one of {RESCUE_CONTACTS}, got {contacts!r}")
    c = rescue_physics(physics)
    xml = _rescue_mjcf(wall_height, trap_radius, big_box, c)
    if contacts == "leg-mass":
        return xml
    m = mujoco.MjModel.from_xml_string(xml)
    attrs = {}
    torso = m.body("torso").id
    for g in range(m.ngeom):
        b = m.geom_bodyid[g]
        if m.body_rootid[b] != torso:
            continue
        k, damp, d = ode_contact(
            c["contact_kp"],
            c["contact_kd"],
            c["timestep"],
            1.0 / m.body_invweight0[b, 0],
            c["friction"],
        )
        attrs[m.geom(g).name] = (
            f'solref="{-k:.6g} {-damp:.6g}" solimp="{d:.6g} {d:.6g} 0.001 0.5 2" priority="1"'
        )

    def add(match: re.Match) -> str:
        name = match.group(1)
        return match.group(0) + (" " + attrs[name] if name in attrs else "")

    return re.sub(r'<geom name="(\w+)"', add, xml)


def _rescue_mjcf(
    wall_height: float = 0.0,
    trap_radius: float | None = None,
    big_box: bool = False,
    c: dict | None = None,
) -> str:
    """The MJCF of :func:`rescue_xml` before its per-geom contact parameters
    (``c``: :func:`rescue_physics`, default the source's)."""
    c = RESCUE if c is None else c
    r = c["trap_radius"] if trap_radius is None else float(trap_radius)
    sf = c["stop_factor"]
    arm = c["armature"]
    parts = [_rescue_header(c)]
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
            # one static body per wall: its bounding volume is the wall's, so
            # the collision broad phase skips the robot's bodies far from it
            # (walls in the world body share the infinite floor's bound)
            parts.append(
                f'    <body name="wall{i}" pos="{px:g} {py:g} {hh:g}">\n'
                f'      <geom name="wall{i}" type="box" size="{sx:g} {sy:g} {hh:g}" '
                'material="wall" contype="1" conaffinity="2"/>\n'
                "    </body>\n"
            )
    tx, tw, th = c["trunk"]
    legs_xml = []
    lowest = 0.0
    m = c["leg_mass"]
    for leg in LEGS:
        side = _SIDE[leg[0]]
        k = _PAIR_X[leg[1]] + 1  # 0 hind, 1 middle, 2 front (LpzRobots n // 2)
        length = c["leg_length"] * (c["back_leg_factor"] if k == 0 else 1.0)
        len1, rad1 = length / 2, length / 15
        len2, rad2 = length / 2, length / 16
        tar_len, tar_rad = len2 / 2, rad2 / 2
        hip = np.array([c["leg_x"][k], side * tw / 2, c["hip_z"] - c["trunk_z"]])
        # outward direction, turned back (hind) or forward (front) by the spread
        yaw = side * (math.pi / 2) + side * (k - 1) * c["leg_spreading"]
        u = np.array([math.cos(yaw), math.sin(yaw), 0.0])
        # hinge axes: fb about z (protraction positive), ud about the
        # horizontal axis across the leg (lift positive)
        fb_axis = np.array([0.0, 0.0, -side])
        ud_axis = np.cross(np.array([0.0, 0.0, 1.0]), u) * -1.0
        knee = u * len1
        tdir = _tilt(u, c["tibia_bend"])
        ankle = knee + tdir * len2
        adir = _tilt(u, c["tibia_bend"] - c["tarsus_angle"])
        foot = ankle + adir * tar_len
        lowest = min(lowest, hip[2] + foot[2] - tar_rad)
        ud, fb = sf * c["hip_ud_limit"], sf * c["hip_fb_limit"]
        kl, al = sf * c["knee_limit"], sf * c["ankle_limit"]
        legs_xml.append(
            f'      <body name="{leg}_coxa" pos="{_fmt(hip)}">\n'
            f'        <joint name="{leg}_ud" type="hinge" axis="{_fmt(ud_axis)}" '
            f'range="{-ud:.12g} {ud:.12g}" armature="{arm["hip"]:g}"/>\n'
            f'        <joint name="{leg}_fb" type="hinge" axis="{_fmt(fb_axis)}" '
            f'range="{-fb:.12g} {fb:.12g}" armature="{arm["hip"]:g}"/>\n'
            f'        <geom name="{leg}_coxa" type="capsule" fromto="0 0 0 {_fmt(knee)}" '
            f'size="{rad1:.12g}" mass="{m:.12g}" material="leg"/>\n'
            f'        <body name="{leg}_tibia" pos="{_fmt(knee)}">\n'
            f'          <joint name="{leg}_knee" type="hinge" axis="{_fmt(ud_axis)}" '
            f'range="{-kl:.12g} {kl:.12g}" armature="{arm["knee"]:g}"/>\n'
            f'          <geom name="{leg}_tibia" type="capsule" fromto="0 0 0 '
            f'{_fmt(ankle - knee)}" size="{rad2:.12g}" mass="{m:.12g}" material="leg"/>\n'
            f'          <body name="{leg}_tarsus" pos="{_fmt(ankle - knee)}">\n'
            f'            <joint name="{leg}_ankle" type="hinge" axis="{_fmt(ud_axis)}" '
            f'range="{-al:.12g} {al:.12g}" armature="{arm["ankle"]:g}"/>\n'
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
        '      <site name="torso" pos="0 0 0" size="0.03"/>\n'
    )
    if big_box:
        bx, by, bz = c["big_box_size"]
        parts.append(
            f'      <geom name="big_box" type="box" pos="0 0 {1.2 * th + bz / 2:g}" '
            f'size="{bx / 2:g} {by / 2:g} {bz / 2:g}" mass="0" material="bigbox"/>\n'
        )
    parts.extend(legs_xml)
    L = c["leg_length"]
    l1, t1 = L / 2, L / 30
    wl = sf * c["whisker_limit"]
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
        parts.append(
            f'      <body name="{name}1" pos="{_fmt(mount)}">\n'
            f'        <joint name="{name}1" type="hinge" axis="1 0 0" range="{-wl:.12g} '
            f'{wl:.12g}" armature="{arm["whisker"]:g}"/>\n'
            f'        <geom name="{name}1" type="capsule" fromto="0 0 0 {_fmt(d1 * l1)}" '
            f'size="{t1:.12g}" mass="{m / 10:.12g}" material="foot"/>\n'
            f'        <body name="{name}2" pos="{_fmt(d1 * l1)}">\n'
            f'          <joint name="{name}2" type="hinge" axis="0 1 0" range="{-wl:.12g} '
            f'{wl:.12g}" armature="{arm["whisker"]:g}"/>\n'
            f'          <geom name="{name}2" type="capsule" fromto="0 0 0 {_fmt(d2 * l1)}" '
            f'size="{t1 / 2:.12g}" mass="{m / 10:.12g}" material="foot"/>\n'
            "        </body>\n"
            "      </body>\n"
        )
    parts.append("    </body>\n  </worldbody>\n  <actuator>\n")
    kv = c["motor_kv"]
    hip_bound = c["hip_power"] * math.tanh(1.0 + c["hip_damp"])
    for leg in LEGS:
        for j in ("ud", "fb"):
            parts.append(
                f'    <velocity name="{leg}_{j}" joint="{leg}_{j}" kv="{kv:g}" '
                f'forcerange="{-hip_bound:.12g} {hip_bound:.12g}"/>\n'
            )
    for leg in LEGS:
        parts.append(
            f'    <velocity name="{leg}_ankle" joint="{leg}_ankle" kv="{kv:g}" '
            f'forcerange="{-c["ankle_power"]:g} {c["ankle_power"]:g}"/>\n'
        )
    springs = [(f"{leg}_knee", c["knee_power"], c["knee_kd"]) for leg in LEGS]
    for name in ("wl", "wr"):
        for s in (1, 2):
            springs.append((f"{name}{s}", c["whisker_power"][s - 1], c["whisker_kd"]))
    for joint, kp, kd in springs:
        # OneAxisServo held at 0: KP (0 - q - KD qdot), clipped to +-KP
        parts.append(
            f'    <general name="{joint}" joint="{joint}" gainprm="0" biastype="affine" '
            f'biasprm="0 {-kp:.12g} {-kp * kd:.12g}" forcerange="{-kp:.12g} {kp:.12g}"/>\n'
        )
    parts.append("  </actuator>\n  <sensor>\n" + _jointpos_sensors(("ud", "fb")))
    parts.append("  </sensor>\n</mujoco>\n")
    return "".join(parts)
