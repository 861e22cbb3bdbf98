"""Jitted kernel of the self-rescue hexapod: controller, sensors and LpzRobots' velocity servos.

Plain ``@njit(cache=True)`` functions on contiguous float64 / int64 arrays;
validation happens in :mod:`infomotiv.tasks.hexapod` before they are called.
One call per physics step keeps the Python work of an episode to two calls
(this kernel, ``mj_step``) per physics step.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["rescue_substep"]

#: rows of the ``servo`` parameter array of :func:`rescue_substep`
HALF, GAIN, POWER, DAMP, TARGET, PRE = range(6)


@njit(cache=True)
def rescue_substep(
    first: bool,
    t: int,
    horizon: int,
    qpos: np.ndarray,
    qadr: np.ndarray,
    M: np.ndarray,
    b: np.ndarray,
    z: np.ndarray,
    noise: np.ndarray,
    rec: np.ndarray,
    servo: np.ndarray,
    dt: float,
    ctrl: np.ndarray,
    forcerange: np.ndarray,
) -> bool:
    """Prepare one physics step; returns False once the episode is over.

    With ``first`` (the first physics step of control step ``t``): observe
    s_t = q_t + n_t (``qpos[qadr[:12]]`` plus ``noise[t]``, radians) into
    ``z[12:]`` and ``rec[t - 1]``; at t = ``horizon`` stop there. Then the
    controller a_{t+1} = tanh(M [a_t; s_t] + b) into ``z[:12]`` and the set
    points ``servo[TARGET, :12]`` = ``servo[HALF, :12]`` a_{t+1} (the 6 ankle
    set points stay 0).

    Every call: LpzRobots' ``TwoAxisServoVel`` / ``OneAxisServoVel`` for each
    servo i (joint ``qadr[i]``), error e = target - q
    (``twoaxisservo.cpp`` ``TwoAxisServoVel::set``, ``pid.cpp`` ``stepVelocity``)::

        v     = gain e,  |v| <= |e| / dt     (no overshoot within one step)
        bound = power tanh(|e| / half + damp)

    ``ctrl[i]`` <- v (a MuJoCo velocity actuator), ``forcerange[i]`` <-
    (-bound, bound) (the ODE angular motor's FMax).
    """
    n = M.shape[0]
    if first:
        for i in range(n):
            z[n + i] = qpos[qadr[i]] + noise[t, i]
        if t > 0:
            for i in range(n):
                rec[t - 1, i] = z[n + i]
        if t == horizon:
            return False
        for i in range(n):
            s = b[i]
            for j in range(z.shape[0]):
                s += M[i, j] * z[j]
            servo[PRE, i] = s
        for i in range(n):
            z[i] = math.tanh(servo[PRE, i])
            servo[TARGET, i] = servo[HALF, i] * z[i]
    for i in range(qadr.shape[0]):
        e = servo[TARGET, i] - qpos[qadr[i]]
        v = servo[GAIN, i] * e
        if abs(v) * dt > abs(e):
            v = e / dt
        ctrl[i] = v
        bound = servo[POWER, i] * math.tanh(abs(e) / servo[HALF, i] + servo[DAMP, i])
        forcerange[i, 0] = -bound
        forcerange[i, 1] = bound
    return True
