"""The hexapods' physical constants, written by hand from the simulators' sources.

Independent of :mod:`infomotiv.tasks.hexapod_models`: every number here was
read off the cited file and line (not copied from the package), so a wrong
constant in the package differs from this table. Sources:

* YARS: github:kzahedi/YARS at commit 382f417 ("Y" below): ``xml/hexapod_low.xml``
  (the locomotion robot), ``src/yars/physics/bullet/HingeActuator.cpp``,
  ``src/yars/configuration/data/DataEnvironment.cpp``.
* LpzRobots: github:georgmartius/lpzrobots at commit 7e1ef15e ("L" below),
  under ``ode_robots/``: ``simulations/hexapod/main.cpp`` (the self-rescue
  configuration), ``robots/hexapod.h`` (getDefaultConf), ``robots/hexapod.cpp``,
  ``motors/twoaxisservo.{h,cpp}``, ``motors/oneaxisservo.{h,cpp}``,
  ``osg/substance.cpp``, ``odeconfig.cpp``; ``selforg/utils/noisegenerator.h``.
"""

from __future__ import annotations

import math

# --------------------------------------------------------------------------
# YARS hexapod (locomotion task)
YARS = {
    # xml/hexapod_low.xml:3 <simulator frequency="100">
    "physics_hz": 100.0,
    # xml/hexapod_low.xml:561 <controller module="Python" frequency="10">
    "controller_hz": 10.0,
    # xml/hexapod_low.xml:35-43 <environment> sets no <gravitation>, so the
    # default of DataEnvironment.cpp:45 _gravitation[2] = -9.81 holds
    "gravity": 9.81,
    # xml/hexapod_low.xml:57 main body <mass kg="2"/>
    "body_mass": 2.0,
    # xml/hexapod_low.xml:70 femur <mass kg=".2"/>
    "femur_mass": 0.2,
    # xml/hexapod_low.xml:82 tibia <mass kg=".15"/>
    "tibia_mass": 0.15,
    # xml/hexapod_low.xml:94 tarsus <mass kg=".1"/>, :95 <friction value="1.0"/>
    "tarsus_mass": 0.1,
    "tarsus_friction": 1.0,
    # xml/hexapod_low.xml:50 main body pose z
    "body_z": 0.449429,
    # xml/hexapod_low.xml:63 femur pose (x lateral 0.700179, y forward -2, z
    # 0.851405) + :293 ThC joint pose (-0.275206, 0, -0.398469): the hip
    # (ThC axis) at lateral 0.424973, z 0.452936; legs at forward -2, 0, 2
    "femur_pose": (0.700179, 0.851405),
    "thc_offset": (-0.275206, -0.398469),
    "leg_forward": (-2.0, 0.0, 2.0),
    # + :306 FTi joint pose (0.353679, 0, 0.464797): the knee
    "fti_offset": (0.353679, 0.464797),
    # xml/hexapod_low.xml:294 ThC <deflection min="-35" max="35"/> (degrees),
    # :307 FTi <deflection min="-15" max="25"/>
    "thc_deg": (-35.0, 35.0),
    "fti_deg": (-15.0, 25.0),
    # xml/hexapod_low.xml:291 <force max="20.0"/>, :292 <velocity max="0.75"/>
    "force_max": 20.0,
    "velocity_max": 0.75,
    # HingeActuator.cpp:16 SCALE(a) = min(3 deg, |a|) / 3 deg and :169
    # velocity = SCALE(diff) * SIGN(diff) * velocity_max: full speed beyond 3 deg
    "servo_band_deg": 3.0,
}
#: tibia and tarsus are one rigid body in the model (tibia-tarsus joint FIXED)
YARS_TOTAL_MASS = YARS["body_mass"] + 6 * (
    YARS["femur_mass"] + YARS["tibia_mass"] + YARS["tarsus_mass"]
)  # 4.7 kg

# --------------------------------------------------------------------------
# LpzRobots hexapod (self-rescue task), size 1
_LEG_LENGTH = 0.6  # robots/hexapod.h:128 c.legLength = 0.6
_PBM = 0.5  # simulations/hexapod/main.cpp:130 percentageBodyMass = .5 (default .7, hexapod.h:129)
_MASS = 1.0  # robots/hexapod.h:130 c.mass = 1.0
_LEGMASS = (1.0 - _PBM) * _MASS / (6 * 2.0)  # robots/hexapod.cpp:84 legmass formula
LPZ = {
    # odeconfig.cpp:40 simstepsize default 0.01 (main.cpp leaves it)
    "timestep": 0.01,
    # main.cpp:81 controlinterval 2
    "control_interval": 2,
    # main.cpp:83 gravity -6 (odeconfig.cpp:42 default -9.81)
    "gravity": 6.0,
    # main.cpp:80 noise 0.05; main.cpp:215 ColorUniformNoise(0.1): tau 0.1,
    # noisegenerator.h:181 mean += sqrt(tau) U(-1, 1) - tau mean
    "noise": 0.05,
    "noise_tau": 0.1,
    # robots/hexapod.h:124-126 size 1, width 1/3, height 1/8; hexapod.cpp:272
    # trunk = Box(size, width, height); :275 mass = mass * percentageBodyMass
    "trunk": (1.0, 1.0 / 3.0, 1.0 / 8.0),
    "trunk_mass": _MASS * _PBM,
    # hexapod.cpp:417 coxa, :455 tibia: legmass; :502 tarsus legmass / 10;
    # :620, :639 whisker segments legmass / 10
    "leg_mass": _LEGMASS,
    "tarsus_mass": _LEGMASS / 10,
    "whisker_mass": _LEGMASS / 10,
    # hexapod.cpp:402-405 len1 = len/2, rad1 = len/15, len2 = len/2, rad2 = len/16;
    # :500-501 tarsus radius rad2/2, length len2/2 (main.cpp:133 one section)
    "leg_length": _LEG_LENGTH,
    # hexapod.cpp:399-400 n < 2 (hind pair): len = legLength * backLegFactor;
    # the paper: the hind legs are 10 % longer (hexapod.h:140 default 1.0)
    "back_leg_factor": 1.1,
    # main.cpp:125 coxaPower 1.5; hexapod.h:135 coxaDamping 0; hexapod.h:136
    # coxaSpeed 30 -> hexapod.cpp:698 setMaxVel(30) -> twoaxisservo.h:324
    # pid KP = maxVel / 2 = 15 1/s; twoaxisservo.cpp:161 torque bound
    # power tanh(e + damp), e = 2 |error| / (max - min) (:148)
    "hip_power": 1.5,
    "hip_damp": 0.0,
    "hip_gain": 30.0 / 2,
    # main.cpp:127 coxaJointLimitV .9, :128 coxaJointLimitH 1.3 (set-point
    # ranges); twoaxisservo.h:45 jointLimit 1.3, :186-187 stops at 1.3 x range
    "hip_ud_limit": 0.9,
    "hip_fb_limit": 1.3,
    "stop_factor": 1.3,
    # main.cpp:126 tebiaPower 0.8 (knee spring KP and ankle power);
    # hexapod.h:146 tebiaDamping 0.01; main.cpp:129 tebiaJointLimit 1.8
    "tebia_power": 0.8,
    "tebia_damping": 0.01,
    "tebia_limit": 1.8,
    # ankle OneAxisServoVel (hexapod.cpp:533): oneaxisservo.h:209 maxVel 20,
    # :240 KP = maxVel / 2 = 10
    "ankle_gain": 20.0 / 2,
    # contacts, osg/substance.cpp: robot toRubber(20) (main.cpp:138):
    # :132 roughness 3, :133 hardness 20, :134 elasticity 0.95; world the
    # default toPlastic(0.8) (:102, :150-152): roughness 0.8, hardness 40,
    # elasticity 0.5. Combined :55 mu = r1 r2, :59 kp = 100 h1 h2 / (h1 + h2),
    # :60-62 kd = 50 ((1 - e1) h2 + (1 - e2) h1) / (h1 + h2)
    "friction": 3 * 0.8,
    "contact_kp": 100 * 20 * 40 / (20 + 40),
    "contact_kd": 50 * ((1 - 0.95) * 40 + (1 - 0.5) * 20) / (20 + 40),
}
#: trunk + per leg (coxa, tibia, tarsus) + 4 whisker segments: 1.0417 kg
LPZ_TOTAL_MASS = (
    LPZ["trunk_mass"] + 6 * (2 * LPZ["leg_mass"] + LPZ["tarsus_mass"]) + 4 * LPZ["whisker_mass"]
)
assert math.isclose(LPZ["contact_kp"], 4000 / 3) and math.isclose(LPZ["contact_kd"], 10.0)
