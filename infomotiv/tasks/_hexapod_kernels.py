"""Jitted kernels of the hexapods: the rescue task's controller, sensors and
LpzRobots' velocity servos; the locomotion task's YARS servo law and recording.

Plain ``@njit(cache=True)`` functions on contiguous float64 / int64 arrays;
validation happens in :mod:`infomotiv.tasks.hexapod` before they are called.
One call per physics step keeps the Python work of an episode to two calls
(the kernel, ``mj_step``) per physics step.
"""

from __future__ import annotations

import math

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

__all__ = ["locomotion_block", "locomotion_substep", "rescue_substep"]

#: rows of the ``servo`` parameter array of :func:`rescue_substep`
HALF, GAIN, POWER, DAMP, TARGET, PRE = range(6)


@njit(cache=True)
def locomotion_substep(
    row: int,
    qpos: np.ndarray,
    sensordata: np.ndarray,
    ctrl: np.ndarray,
    rec: np.ndarray,
    qadr: np.ndarray,
    servo: np.ndarray,
) -> None:
    """Record the last physics step into ``rec[row]`` (unless ``row`` < 0), then
    set the servos' velocities for the next.

    ``rec[row, :n]`` <- the n = ``len(qadr)`` joint angles ``qpos[qadr]``,
    ``rec[row, n:]`` <- ``sensordata[n:]`` (the touch sensors). ``servo`` packs
    the set points q* (``servo[:n]``), the speed caps v_max (``servo[n:2n]``)
    and the gain k = v_max / band (``servo[2n]``); YARS' servo law
    (``HingeActuator``, docs/hexapod.md) before every physics step::

        ctrl_i = clip(k (q*_i - q_i), -v_max_i, v_max_i)

    evaluated as numpy does it in the plain loop (difference, product, clip),
    so the episode is bit for bit the same.
    """
    n = qadr.shape[0]
    if row >= 0:
        for i in range(n):
            rec[row, i] = qpos[qadr[i]]
        for j in range(n, rec.shape[1]):
            rec[row, j] = sensordata[j]
    k = servo[2 * n]
    for i in range(n):
        v = (servo[i] - qpos[qadr[i]]) * k
        cap = servo[n + i]
        if v < -cap:
            v = -cap
        elif v > cap:
            v = cap
        ctrl[i] = v


@intrinsic
def _call_void2(typingctx, fn, a, b):  # type: ignore[no-untyped-def]
    """Call the C function ``void f(void*, void*)`` at address ``fn`` with the
    addresses ``a``, ``b`` (all plain integers, so a kernel using it caches)."""
    sig = types.void(types.intp, types.intp, types.intp)

    def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
        ptr = ir.IntType(8).as_pointer()
        fnty = ir.FunctionType(ir.VoidType(), [ptr, ptr])
        f = builder.inttoptr(args[0], fnty.as_pointer())
        builder.call(f, [builder.inttoptr(args[1], ptr), builder.inttoptr(args[2], ptr)])
        return context.get_dummy_value()

    return sig, codegen


@njit(cache=True, nogil=True)
def locomotion_block(
    mj_step: int,
    model_ptr: int,
    data_ptr: int,
    t0: int,
    n: int,
    qpos: np.ndarray,
    sensordata: np.ndarray,
    ctrl: np.ndarray,
    rec: np.ndarray,
    qadr: np.ndarray,
    servo: np.ndarray,
) -> None:
    """Physics steps t0 .. t0 + n - 1 of a locomotion episode in one call.

    Each step: :func:`locomotion_substep` (``rec[t - 1]``, the servo law),
    then ``mj_step(model_ptr, data_ptr)``, MuJoCo's C ``mj_step`` (the
    address of ``void mj_step(const mjModel*, mjData*)``) on the raw ``mjModel*`` / ``mjData*``
    whose arrays ``qpos``, ``sensordata`` and ``ctrl`` are. The same
    operations in the same order as one kernel call and one ``mujoco.mj_step``
    per step, without a return to Python in between (and without the GIL).
    """
    for t in range(t0, t0 + n):
        locomotion_substep(t - 1, qpos, sensordata, ctrl, rec, qadr, servo)
        _call_void2(mj_step, model_ptr, data_ptr)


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
