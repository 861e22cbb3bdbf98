"""The paper's hexapod tasks on MuJoCo: locomotion and self-rescue.

Zahedi, Martius & Ay 2013, sections "Hexapod locomotion" (YARS robot, modular
CPG controller, 32 parameters; two reconstructed layouts, a central rhythm by
default) and "Hexapod self-rescue" (LpzRobots robot in a
trap, one-layer tanh controller, 156 parameters). Models: :mod:`.hexapod_models`.

>>> from infomotiv import tasks
>>> task = tasks.get("hexapod-locomotion")                     # doctest: +SKIP
>>> ep = task.evaluate(theta, seed=0)    # ep.r_ex, ep.sensors (1000, 18)
>>> task.model                           # the mujoco.MjModel

Both tasks share one episode loop (:class:`_HexapodTask`): every control step
reads the joint angles ``q``, updates the controller's neurons
``a <- tanh(M [a; q] + b)``, maps the last 12 neurons (motor outputs in
[-1, 1]) affinely onto the joint ranges as the servos' targets, advances the
physics by ``mj_step(model, data, nstep)`` and records the sensors. Only the
matrix ``M`` and vector ``b`` differ between the controllers, so the Python
work per control step is a handful of numpy calls on preallocated buffers.
"""

from __future__ import annotations

import copy
import math
import os
import threading
from collections.abc import Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import mujoco
import numpy as np

from .._validation import check_choice, check_int, check_real
from . import _hexapod_kernels as hk
from . import hexapod_models as hm
from .base import Episode, SimulationUnstableError, Task

__all__ = [
    "HexapodLocomotion",
    "HexapodRescue",
    "SimulationUnstableError",
    "central_cpg_matrices",
    "central_handset_theta",
    "cpg_matrices",
    "handset_cpg_theta",
    "modular_handset_theta",
    "rescue_penetration",
]


def _find_c_mj_step() -> Any:
    """The address of MuJoCo's C ``mj_step``, from the library the Python
    bindings load (``libmujoco`` in the ``mujoco`` package), or None where it
    cannot be found or is not the bindings' version (then the episode loops
    call ``mujoco.mj_step`` from Python)."""
    import ctypes
    import glob

    here = os.path.dirname(mujoco.__file__)
    found = sorted(glob.glob(os.path.join(here, "libmujoco.so*")))
    found += sorted(glob.glob(os.path.join(here, "libmujoco*.dylib")))
    found += sorted(glob.glob(os.path.join(here, "mujoco.dll")))
    for path in found:
        try:
            lib = ctypes.CDLL(path)
            version = lib.mj_versionString
            version.restype = ctypes.c_char_p
            if version().decode() != mujoco.mj_versionString():
                continue
            step = lib.mj_step
        except (OSError, AttributeError):  # pragma: no cover - platform dependent
            continue
        return ctypes.cast(step, ctypes.c_void_p).value  # its address
    return None  # pragma: no cover - platform dependent


_C_MJ_STEP: list[Any] = []  # [the ctypes mj_step or None], found on first use


def _c_mj_step() -> Any:
    if not _C_MJ_STEP:
        _C_MJ_STEP.append(_find_c_mj_step())
    return _C_MJ_STEP[0]


def _default_jobs() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not on Linux
        return os.cpu_count() or 1


class _HexapodTask(Task):
    """Shared MuJoCo episode loop; subclasses build the model and the controller.

    Subclasses call ``_build(xml, control_dt, horizon, start_noise)`` in
    ``__init__``, set ``_v_max`` and implement ``_r_ex(xy)`` and
    ``_controller(theta) -> (M, b, a0)`` with ``M`` of shape (n, n + 12)
    acting on ``[a; q]`` (q = the 12 actuated joint angles in radians), ``b``
    (n,) and the initial neuron state ``a0`` (n,). The last 12 neurons are the
    motor outputs, in actuator order.

    An episode MuJoCo flags as unstable raises :class:`SimulationUnstableError`;
    in a learning run it counts as a failed episode with R_ex =
    ``failure_r_ex`` = 0, the ERF's minimum (both ERFs are distances >= 0).
    """

    _v_max: float  # documented upper bound of the torso speed, m/s
    failure_r_ex = 0.0

    def _build(self, xml: str, control_dt: float, horizon: int, start_noise: float) -> None:
        self.horizon = check_int(horizon, "horizon", minimum=1)
        self.start_noise = check_real(start_noise, "start_noise", minimum=0.0)
        self.model = mujoco.MjModel.from_xml_string(xml)
        m = self.model
        self.control_dt = control_dt
        self.timestep = float(m.opt.timestep)
        self.n_substeps = int(round(control_dt / self.timestep))
        if not math.isclose(self.n_substeps * self.timestep, control_dt, rel_tol=1e-9):
            raise ValueError("control_dt must be a multiple of the physics timestep")
        # the 12 controlled servos are actuators 0..11 (further actuators, as
        # the rescue robot's passive springs, need no control input)
        self._act_joints = np.array([m.actuator_trnid[i, 0] for i in range(12)])
        self._qadr = np.ascontiguousarray(m.jnt_qposadr[self._act_joints], dtype=np.int64)
        rng = m.jnt_range[self._act_joints]
        self.joint_ranges = np.ascontiguousarray(rng, dtype=np.float64)
        self._mid = rng.mean(axis=1)
        self._half = 0.5 * (rng[:, 1] - rng[:, 0])
        self._torso = m.body("torso").id
        # the torso's free joint: qpos[root : root + 3] is its position *after*
        # the last step (xpos lags one physics step behind)
        self._root = int(m.jnt_qposadr[m.body_jntadr[self._torso]])
        # intvelocity servos (locomotion) take the set point's velocity as ctrl
        self._ramp = bool(m.na)
        if self._ramp and not np.array_equal(m.actuator_actadr, np.arange(m.nu)):
            raise RuntimeError("intvelocity servos must own act[0:nu] in actuator order")
        self._vmax_servo = m.actuator_ctrlrange[:12, 1].copy()
        self._local = threading.local()
        # R_ex scale: the fastest the torso can move for T control steps.
        self.reward_scale = float(self._v_max * self.horizon * self.control_dt)

    def __getstate__(self) -> dict[str, Any]:
        # the per-thread MjData cache cannot be pickled (process pools); it is
        # rebuilt on demand
        state = self.__dict__.copy()
        del state["_local"]
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._local = threading.local()

    # -- controller interface ---------------------------------------------------
    def _controller(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        raise NotImplementedError

    def _r_ex(self, xy: np.ndarray) -> float:
        raise NotImplementedError

    # -- episodes -------------------------------------------------------------
    def _data(self) -> mujoco.MjData:
        """One MjData per thread, reset before each episode (cheaper than new)."""
        d = getattr(self._local, "data", None)
        if d is None:
            d = self._local.data = mujoco.MjData(self.model)
        else:
            mujoco.mj_resetData(self.model, d)
        return d

    def evaluate(self, theta: Any, seed: int = 0) -> Episode:
        """One episode of ``horizon`` control steps with controller ``theta``.

        Deterministic given ``theta`` and ``seed``; ``seed`` only matters when
        ``start_noise > 0`` (Gaussian perturbation of the initial actuated joint
        angles, std ``start_noise`` rad). Raises :class:`SimulationUnstableError`
        if MuJoCo reports a warning (bad qacc, contact buffer full, ...) or the
        state becomes non-finite.
        """
        theta = self.check_theta(theta)
        seed = check_int(seed, "seed", minimum=0)
        return self._episode(theta, seed)

    def _episode(self, theta: np.ndarray, seed: int) -> Episode:
        m = self.model
        d = self._data()
        M, b, a0 = self._controller(theta)
        n_a = M.shape[0]
        qadr = self._qadr
        if self.start_noise > 0:
            rng = np.random.default_rng(seed)
            q0 = d.qpos[qadr] + rng.normal(0.0, self.start_noise, size=len(qadr))
            d.qpos[qadr] = np.clip(q0, self.joint_ranges[:, 0], self.joint_ranges[:, 1])
        mujoco.mj_forward(m, d)
        T = self.horizon
        n_s = len(self.sensor_names)
        rec = np.empty((T, n_s), dtype=np.float64)
        z = np.empty(n_a + 12, dtype=np.float64)  # [neurons; joint angles]
        z[:n_a] = a0
        np.take(d.qpos, qadr, out=z[n_a:])
        pre = np.empty(n_a, dtype=np.float64)
        u = np.empty(12, dtype=np.float64)
        half, mid = self._half, self._mid
        qpos, ctrl, sdata = d.qpos, d.ctrl, d.sensordata
        nsub = self.n_substeps
        motors = z[n_a - 12 : n_a]
        angles = z[n_a:]
        extra = n_s > 12  # foot contacts (sensordata[12:]) are recorded too
        step = mujoco.mj_step
        ramp = self._ramp
        act = d.act
        inv_dt = 1.0 / self.control_dt
        vmax = self._vmax_servo
        for t in range(T):
            # a_{t+1} = tanh(M [a_t; q_t] + b); targets = mid + half * motors
            np.dot(M, z, out=pre)
            pre += b
            np.tanh(pre, out=z[:n_a])
            np.multiply(motors, half, out=u)
            u += mid
            if ramp:
                # intvelocity servo: the set point (act) heads for the target at
                # a velocity reaching it within one control step, capped by ctrlrange
                u -= act
                u *= inv_dt
                np.clip(u, -vmax, vmax, out=u)
            ctrl[:] = u
            step(m, d, nsub)
            row = rec[t]
            np.take(qpos, qadr, out=angles)
            row[:12] = angles
            if extra:
                # touch sensors are evaluated at the start of the last substep
                row[12:] = sdata[12:]
        self._check_stable(d)
        if extra:
            rec[:, 12:] = rec[:, 12:] > 0.0  # binary foot contact
        return self._finish(d, rec)

    def rollout(self, theta: Any, seed: int = 0) -> Iterator[mujoco.MjData]:
        """The episode of :meth:`evaluate` step by step, for rendering and inspection.

        Yields a fresh MjData (owned by the generator) after each of the
        ``horizon`` control steps. Plain numpy per step, so slower than
        :meth:`evaluate`, but the same trajectory (tested).
        """
        theta = self.check_theta(theta)
        seed = check_int(seed, "seed", minimum=0)
        m = self.model
        d = mujoco.MjData(m)
        if self.start_noise > 0:
            rng = np.random.default_rng(seed)
            q0 = d.qpos[self._qadr] + rng.normal(0.0, self.start_noise, size=12)
            d.qpos[self._qadr] = np.clip(q0, self.joint_ranges[:, 0], self.joint_ranges[:, 1])
        mujoco.mj_forward(m, d)
        M, b, a = self._controller(theta)
        for _ in range(self.horizon):
            a = np.tanh(M @ np.concatenate([a, d.qpos[self._qadr]]) + b)
            target = self._mid + self._half * a[-12:]
            if self._ramp:
                target = np.clip(
                    (target - d.act) / self.control_dt, -self._vmax_servo, self._vmax_servo
                )
            d.ctrl[:] = target
            mujoco.mj_step(m, d, self.n_substeps)
            yield d
        self._check_stable(d)

    def _finish(self, d: mujoco.MjData, rec: np.ndarray) -> Episode:
        """The episode's record: R_ex of the torso's final position, the sensors."""
        pos = d.qpos[self._root : self._root + 3]
        xy = np.array(pos[:2])
        return Episode(
            r_ex=self._r_ex(xy),
            sensors=rec,
            info={"xy": xy, "torso_z": float(pos[2]), "time": float(d.time)},
        )

    def _check_stable(self, d: mujoco.MjData) -> None:
        counts = d.warning.number
        if counts.any():
            names = [mujoco.mjtWarning(i).name for i in np.flatnonzero(counts)]
            raise SimulationUnstableError(
                f"{self.name}: MuJoCo reported {', '.join(names)} during the episode "
                f"(t = {d.time:.3f} s); the result is not a valid reward"
            )
        if not (np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all()):
            raise SimulationUnstableError(
                f"{self.name}: the simulation state became non-finite (t = {d.time:.3f} s)"
            )

    def evaluate_batch(
        self,
        thetas: Any,
        seeds: Sequence[int] | None = None,
        *,
        n_jobs: int | None = None,
    ) -> list[Episode]:
        """Evaluate a population on ``n_jobs`` threads (default: all usable cores).

        MuJoCo releases the GIL in ``mj_step``; each thread owns one MjData, so
        the episodes are the same as :meth:`evaluate` row by row, bit for bit.
        """
        arr = self.check_thetas(thetas)
        n = arr.shape[0]
        if seeds is None:
            seeds = [0] * n
        seeds = [check_int(s, "seeds[i]", minimum=0) for s in seeds]
        if len(seeds) != n:
            raise ValueError(f"seeds must have one entry per row of thetas ({n}), got {len(seeds)}")
        jobs = _default_jobs() if n_jobs is None else check_int(n_jobs, "n_jobs", minimum=1)
        jobs = min(jobs, n)
        if jobs <= 1:
            return [self._episode(row, s) for row, s in zip(arr, seeds, strict=True)]
        with ThreadPoolExecutor(max_workers=jobs) as pool:
            return list(pool.map(self._episode, arr, seeds))


# ----------------------------------------------------------------------------
# Locomotion: modular CPG (layout "modular", the first reconstruction)
#: tripods of the initial oscillator phase: +1 for L1, R2, L3 and -1 for the rest
_TRIPOD = np.array([1.0, -1.0, -1.0, 1.0, 1.0, -1.0])
_IPSI = ((0, 2), (2, 4), (1, 3), (3, 5))  # L1-L2, L2-L3, R1-R2, R2-R3
_CONTRA = ((0, 1), (2, 3), (4, 5))  # L1-R1, L2-R2, L3-R3
#: initial oscillator activation (o1 of the module; o2 and the motors start at 0)
CPG_A0 = 0.5

#: flat layout of the 32 CPG parameters: name -> (slice, shape)
CPG_LAYOUT = {
    "W": (slice(0, 16), (4, 4)),  # within-module weights W[i, j]: neuron j -> i
    "b": (slice(16, 20), (4,)),  # biases of (o1, o2, m_thc, m_fti)
    "C_ipsi": (slice(20, 24), (2, 2)),  # neighbour oscillator j -> own oscillator i
    "C_contra": (slice(24, 28), (2, 2)),  # opposite leg's oscillator j -> oscillator i
    "S": (slice(28, 32), (2, 2)),  # own joint angle j (normalised) -> motor i
}


def cpg_matrices(
    theta: np.ndarray, mid: np.ndarray, half: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The ``"modular"`` six-leg CPG as one recurrent layer ``a <- tanh(M [a; q] + b)``.

    (The task's layout before the central rhythm, :func:`central_cpg_matrices`;
    ``HexapodLocomotion(layout="modular")``.) Each leg module has four tanh
    neurons (o1, o2: oscillator; m_thc, m_fti: motor neurons whose outputs in
    [-1, 1] are the ThC and FTi targets mapped onto the joint ranges). For
    leg i with neighbours N_ipsi(i) (front/back on the same side) and
    contralateral leg c(i)::

        o_i(t+1) = tanh(W_oo o_i + W_om m_i + b_o + C_ipsi sum_{j in N_ipsi(i)} o_j
                        + C_contra o_c(i))
        m_i(t+1) = tanh(W_mo o_i + W_mm m_i + b_m + S s_i)

    with s_i = (q_i - mid) / half the leg's two joint angles normalised to
    [-1, 1]. The same 32 numbers (layout :data:`CPG_LAYOUT`) serve all six
    modules. Global neuron order: the 12 oscillators (leg-major) then the 12
    motors in actuator order (L1 ThC, L1 FTi, R1 ThC, ...), so the motors are
    the last 12 neurons.

    Returns ``M`` (24, 36), ``b`` (24,) and the initial state ``a0`` (24,):
    o1 = +-CPG_A0 for the two tripods (L1, R2, L3 vs R1, L2, R3), 0 elsewhere.
    """
    p = {k: theta[s].reshape(shape) for k, (s, shape) in CPG_LAYOUT.items()}
    W, C_ipsi, C_contra, S = p["W"], p["C_ipsi"], p["C_contra"], p["S"]
    M = np.zeros((24, 36))
    b = np.zeros(24)

    def g(leg: int, n: int) -> int:  # global index of neuron n of a leg module
        return 2 * leg + n if n < 2 else 12 + 2 * leg + (n - 2)

    for i in range(6):
        idx = [g(i, n) for n in range(4)]
        M[np.ix_(idx, idx)] += W
        b[idx] = p["b"]
        osc = idx[:2]
        mot = idx[2:]
        # s = q / half - mid / half: the scale goes into M, the offset into b
        cols = [24 + 2 * i, 24 + 2 * i + 1]
        M[np.ix_(mot, cols)] += S / half[2 * i : 2 * i + 2]
        b[mot] -= S @ (mid[2 * i : 2 * i + 2] / half[2 * i : 2 * i + 2])
        for pairs, C in ((_IPSI, C_ipsi), (_CONTRA, C_contra)):
            for a_, b_ in pairs:
                if i in (a_, b_):
                    j = b_ if i == a_ else a_
                    M[np.ix_(osc, [g(j, 0), g(j, 1)])] += C
    a0 = np.zeros(24)
    a0[0:12:2] = CPG_A0 * _TRIPOD
    return M, b, a0


def _so2(period_steps: float, gain: float) -> np.ndarray:
    """Pasemann's SO(2) oscillator weights gain R(2 pi / period_steps)."""
    phi = 2 * math.pi / period_steps
    return gain * np.array([[math.cos(phi), math.sin(phi)], [-math.sin(phi), math.cos(phi)]])


def modular_handset_theta(
    period_steps: float = 40.0, gain: float = 1.3, motor_gain: float = 2.0
) -> np.ndarray:
    """A hand-set tripod gait of the ``"modular"`` layout (:func:`cpg_matrices`).

    An SO(2) oscillator per leg driving ThC and FTi: W_oo = gain [[cos phi,
    sin phi], [-sin phi, cos phi]] with phi = 2 pi / ``period_steps`` makes
    (o1, o2) rotate (Pasemann's SO(2) network) with dThC/dt proportional to
    o2; the motors copy m_thc = tanh(motor_gain o1), m_fti = tanh(motor_gain
    o2), so a foot is lifted while it swings forward and pushes back on the
    ground. Anti-phase tripods come from :data:`CPG_A0`.
    """
    theta = np.zeros(32)
    W = np.zeros((4, 4))
    W[:2, :2] = _so2(period_steps, gain)
    W[2, 0] = motor_gain
    W[3, 1] = motor_gain
    theta[CPG_LAYOUT["W"][0]] = W.ravel()
    return theta


# ----------------------------------------------------------------------------
# Locomotion: a central SO(2) rhythm driving copied leg modules (the default)
#: the central oscillator: period (controller updates) and gain of its SO(2) weights
RHYTHM_PERIOD = 20.0
RHYTHM_GAIN = 1.2
#: fixed gain of the rhythm's input to the leg modules (the learned D is multiplied by it)
RHYTHM_DRIVE = 8.0
#: initial state of the central oscillator (o1, o2)
RHYTHM_A0 = (0.5, 0.0)

#: flat layout of the 32 parameters of the ``"central"`` layout: name -> (slice, shape)
CENTRAL_LAYOUT = {
    "W": (slice(0, 16), (4, 4)),  # within-module weights W[i, j]: neuron j -> i
    "D": (slice(16, 24), (4, 2)),  # rhythm o_j -> module neuron i (times RHYTHM_DRIVE)
    "b": (slice(24, 28), (4,)),  # biases of (h1, h2, m_thc, m_fti)
    "S": (slice(28, 32), (2, 2)),  # own joint angle j (normalised) -> motor i
}
CPG_LAYOUTS = ("central", "modular")


def central_cpg_matrices(
    theta: np.ndarray, mid: np.ndarray, half: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The ``"central"`` CPG as one recurrent layer ``a <- tanh(M [a; q] + b)``.

    A central SO(2) oscillator o = (o1, o2) with the fixed weights
    ``RHYTHM_GAIN R(2 pi / RHYTHM_PERIOD)`` (the SO(2) network of Pasemann,
    Hild & Zahedi 2003; one such two-neuron CPG drives all legs in Manoonpong,
    Pasemann & Woergoetter 2008) generates the rhythm independently of theta.
    Each leg module has four tanh neurons (h1, h2: premotor; m_thc, m_fti:
    motor neurons whose outputs in [-1, 1] are the ThC and FTi set points
    mapped onto the joint ranges); with n_i = (h1, h2,
    m_thc, m_fti) of leg i, p_i = +1 for the tripod L1, R2, L3 and -1 for R1,
    L2, R3, and s_i the leg's two joint angles scaled to [-1, 1]::

        o(t+1)   = tanh(RHYTHM_GAIN R o(t))
        n_i(t+1) = tanh(W n_i + RHYTHM_DRIVE p_i D o + b + [0; 0; S s_i])

    The same 32 numbers (layout :data:`CENTRAL_LAYOUT`) serve all six modules.
    Global neuron order: o1, o2, the 12 premotor neurons (leg-major), then the
    12 motors in actuator order (L1 ThC, L1 FTi, R1 ThC, ...).

    Returns ``M`` (26, 38), ``b`` (26,) and ``a0`` (26,): o = RHYTHM_A0, the
    modules at 0.
    """
    p = {k: theta[s].reshape(shape) for k, (s, shape) in CENTRAL_LAYOUT.items()}
    W, D, S = p["W"], RHYTHM_DRIVE * p["D"], p["S"]
    n = 26
    M = np.zeros((n, n + 12))
    b = np.zeros(n)
    M[:2, :2] = _so2(RHYTHM_PERIOD, RHYTHM_GAIN)
    for i in range(6):
        idx = [2 + 2 * i, 3 + 2 * i, 14 + 2 * i, 15 + 2 * i]
        M[np.ix_(idx, idx)] += W
        M[np.ix_(idx, [0, 1])] += _TRIPOD[i] * D
        b[idx] = p["b"]
        mot = idx[2:]
        # s = q / half - mid / half: the scale goes into M, the offset into b
        cols = [n + 2 * i, n + 2 * i + 1]
        M[np.ix_(mot, cols)] += S / half[2 * i : 2 * i + 2]
        b[mot] -= S @ (mid[2 * i : 2 * i + 2] / half[2 * i : 2 * i + 2])
    a0 = np.zeros(n)
    a0[:2] = RHYTHM_A0
    return M, b, a0


def central_handset_theta(
    drive: float = 0.2, lag_deg: float = 45.0, fti_bias: float = 0.0
) -> np.ndarray:
    """A hand-set tripod gait of the ``"central"`` layout.

    The motors follow the rhythm directly (premotor neurons, W and S zero):
    m_thc = tanh(RHYTHM_DRIVE drive p_i o1) and m_fti = tanh(RHYTHM_DRIVE drive
    p_i (cos(lag) o1 + sin(lag) o2) + fti_bias), near square waves, so the
    ThC servo sweeps at its speed cap. The defaults are the farthest gait of a
    grid over drive, lag and FTi bias (``benchmarks/converge_locomotion.py``):
    11.65 m in the 10 s episode, 97 % of ``reward_scale``.
    """
    theta = np.zeros(32)
    D = np.zeros((4, 2))
    lag = math.radians(lag_deg)
    D[2] = (drive, 0.0)
    D[3] = (drive * math.cos(lag), drive * math.sin(lag))
    theta[CENTRAL_LAYOUT["D"][0]] = D.ravel()
    theta[CENTRAL_LAYOUT["b"][0].start + 3] = fti_bias
    return theta


def handset_cpg_theta(layout: str = "central", **kwargs: float) -> np.ndarray:
    """A hand-set tripod gait for ``layout``: :func:`central_handset_theta`
    (default) or :func:`modular_handset_theta`, ``kwargs`` passed on."""
    check_choice(layout, "layout", CPG_LAYOUTS)
    if layout == "central":
        return central_handset_theta(**kwargs)
    return modular_handset_theta(**kwargs)


class HexapodLocomotion(_HexapodTask):
    """Task "hexapod-locomotion": the YARS hexapod learns to walk on a plane.

    12 servo joints (ThC and FTi per leg, YARS ranges +-35 deg and -15..25
    deg: it cannot flip over), 18 sensors (12 joint angles in rad, then 6
    binary foot contacts), a CPG controller of 32 parameters: by default
    (``layout="central"``, :func:`central_cpg_matrices`) a fixed central SO(2)
    rhythm drives six copies of one learned leg module; ``layout="modular"``
    (:func:`cpg_matrices`, the layout before) has a learned oscillator in
    every leg module, coupled to its neighbours. Both are reconstructions: the
    paper's figure of the network is not in its source (docs/hexapod.md).

    Time as in YARS (xml/hexapod_low.xml, src/yars/main/RuntimeControl.cpp):
    an *iteration* is one physics step of 0.01 s (``control_dt`` here: the
    time per recorded row), the controller is updated every 10th iteration
    (10 Hz, :attr:`controller_every`), and T = ``horizon`` = 1000 iterations
    is 10 s, as the paper's other tasks count 10-20 ms per iteration. The
    sensors are recorded at every iteration, so ``Episode.sensors`` has T rows.

    Servo (YARS ``HingeActuator::__processAngularHinge``), applied before
    every physics step: the joint is driven at the velocity
    ``v = 0.75 rad/s * clip((q* - q) / 3 deg, -1, 1)`` towards the
    controller's set point q*, by a velocity actuator whose torque is bounded
    by 20 N m. The joint speed is therefore capped at 0.75 rad/s (tested) and
    the set point is tracked (within 3 deg the law is proportional, 14.3 1/s).

    R_ex = sqrt(x_T^2 + y_T^2), the torso's xy distance from the origin (its
    start) at t = T (paper eq. for R_ex of this section). The intrinsic reward
    uses the 12 joint angles (:attr:`intrinsic_columns`); ``sensor_ranges`` are
    the joint limits (and (0, 1) for contacts).

    ``reward_scale`` = v_max T dt with v_max = 0.75 rad/s (servo speed cap) x
    1.6 m (ThC axis to foot): a foot in stance cannot sweep the torso faster
    than that, so R_ex <= reward_scale (12 m at T = 1000).

    Parameters
    ----------
    horizon : int
        Iterations T (physics steps of 0.01 s; paper: 1000).
    start_noise : float
        Std (rad) of a seeded perturbation of the initial joint angles (0: the
        paper's fixed start, ``seed`` ignored).
    layout : {"central", "modular"}
        The CPG's 32-parameter layout (see above).
    """

    name = "hexapod-locomotion"
    n_params = 32
    #: the paper's PGPE settings for this task (section "Hexapod locomotion")
    paper_pgpe = {"sigma_init": 2.0, "alpha": 0.1, "rollouts": 2}
    paper_batches = 250
    #: the paper's IRF: the plain sum of 20 pair terms (Eq. locomotion:pi), in
    #: bits; 5 bins per joint angle and the Chao-Shen bias correction (not
    #: stated in the paper; chosen so that a gait scores above i.i.d. noise at
    #: T = 300 and 1250, docs/hexapod.md). ``normalise=True`` divides by 20 log(25).
    irf_estimator = (
        "pairwise",
        {"pairs": 20, "bins": 5, "correction": "chao-shen", "normalise": False},
    )
    _v_max = hm.LOCOMOTION["velocity_max"] * 1.6
    #: run the physics steps between two controller updates in one jitted call
    #: (:func:`_hexapod_kernels.locomotion_block`, MuJoCo's C ``mj_step``,
    #: without the GIL); False: a kernel call and a ``mujoco.mj_step`` call per
    #: step from Python. The same numbers bit for bit (tested), so not a
    #: parameter of the task; unused where the C library is not found.
    c_loop = True

    def __init__(
        self, horizon: int = 1000, start_noise: float = 0.0, layout: str = "central"
    ) -> None:
        self.layout = check_choice(layout, "layout", CPG_LAYOUTS)
        self._cpg = central_cpg_matrices if layout == "central" else cpg_matrices
        c = hm.LOCOMOTION
        # one recorded row per physics step (YARS iteration)
        self._build(hm.locomotion_xml(), c["timestep"], horizon, start_noise)
        #: physics steps (iterations) per controller update (YARS: 100 Hz / 10 Hz)
        self.controller_every = int(round(c["control_dt"] / c["timestep"]))
        self._servo_gain = c["velocity_max"] / math.radians(c["servo_band_deg"])
        legs = hm.LEGS
        self.sensor_names = tuple(f"{leg}_{j}" for leg in legs for j in ("thc", "fti")) + tuple(
            f"{leg}_contact" for leg in legs
        )
        self.sensor_ranges = np.vstack([self.joint_ranges, np.tile([0.0, 1.0], (6, 1))])

    @property
    def intrinsic_columns(self) -> tuple[int, ...]:
        return tuple(range(12))

    def _controller(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self._cpg(theta, self._mid, self._half)

    def _r_ex(self, xy: np.ndarray) -> float:
        return float(math.hypot(xy[0], xy[1]))

    def _start(self, d: mujoco.MjData, seed: int) -> None:
        if self.start_noise > 0:
            rng = np.random.default_rng(seed)
            q0 = d.qpos[self._qadr] + rng.normal(0.0, self.start_noise, size=12)
            d.qpos[self._qadr] = np.clip(q0, self.joint_ranges[:, 0], self.joint_ranges[:, 1])
        mujoco.mj_forward(self.model, d)

    def _episode(self, theta: np.ndarray, seed: int) -> Episode:
        m = self.model
        d = self._data()
        self._start(d, seed)
        M, b, a0 = self._controller(theta)
        n_a = M.shape[0]
        qadr = self._qadr
        T = self.horizon
        rec = np.empty((T, len(self.sensor_names)), dtype=np.float64)
        z = np.empty(n_a + 12, dtype=np.float64)  # [neurons; joint angles]
        z[:n_a] = a0
        pre = np.empty(n_a, dtype=np.float64)
        # the kernel's servo parameters: set points q*, speed caps, gain
        servo = np.empty(25, dtype=np.float64)
        target = servo[:12]
        servo[12:24] = self._vmax_servo
        servo[24] = self._servo_gain
        half, mid = self._half, self._mid
        qpos, ctrl, sdata = d.qpos, d.ctrl, d.sensordata
        motors = z[n_a - 12 : n_a]
        angles = z[n_a:]
        every = self.controller_every
        c_step = _c_mj_step() if self.c_loop else None
        ptrs = (m._address, d._address)
        step, kernel, block = mujoco.mj_step, hk.locomotion_substep, hk.locomotion_block
        for t0 in range(0, T, every):
            # a <- tanh(M [a; q] + b) on the current angles; q* = mid + half a_motor
            # (numpy, every controller_every physics steps)
            np.take(qpos, qadr, out=angles)
            np.dot(M, z, out=pre)
            pre += b
            np.tanh(pre, out=z[:n_a])
            np.multiply(motors, half, out=target)
            target += mid
            n = min(every, T - t0)
            if c_step is not None:
                # the next n physics steps in one jitted call (MuJoCo's C mj_step)
                block(c_step, *ptrs, t0, n, qpos, sdata, ctrl, rec, qadr, servo)
                continue
            for t in range(t0, t0 + n):
                # rec[t - 1] from the last step's state and touch sensors (evaluated
                # at its start); YARS servo law v = v_max clip(e / band) for this one
                kernel(t - 1, qpos, sdata, ctrl, rec, qadr, servo)
                step(m, d)
        kernel(T - 1, qpos, sdata, ctrl, rec, qadr, servo)  # the last row (ctrl unused)
        self._check_stable(d)
        rec[:, 12:] = rec[:, 12:] > 0.0  # binary foot contact
        return self._finish(d, rec)

    def rollout(self, theta: Any, seed: int = 0) -> Iterator[mujoco.MjData]:
        """The episode of :meth:`evaluate`, yielding a fresh MjData after every iteration."""
        theta = self.check_theta(theta)
        seed = check_int(seed, "seed", minimum=0)
        m = self.model
        d = mujoco.MjData(m)
        self._start(d, seed)
        M, b, a = self._controller(theta)
        target = self._mid.copy()
        for t in range(self.horizon):
            if t % self.controller_every == 0:
                a = np.tanh(M @ np.concatenate([a, d.qpos[self._qadr]]) + b)
                target = self._mid + self._half * a[-12:]
            v = self._servo_gain * (target - d.qpos[self._qadr])
            d.ctrl[:] = np.clip(v, -self._vmax_servo, self._vmax_servo)
            mujoco.mj_step(m, d)
            yield d
        self._check_stable(d)


class HexapodRescue(_HexapodTask):
    """Task "hexapod-rescue": the LpzRobots hexapod escapes from a trap.

    One LpzRobots configuration, the hexapod simulation
    ``ode_robots/simulations/hexapod/main.cpp`` (lpzrobots @7e1ef15e; numbers and
    sources in :data:`hexapod_models.RESCUE`): 12 active hip DoF driven by
    LpzRobots' velocity servos (``TwoAxisServoVel``: each 0.01 s physics step
    the joint is driven at v = 15 e, |v| <= |e| / dt, with a torque bound
    1.5 tanh(|e| / limit), e the set-point error) and 16 passive DoF (knee
    springs, ankle servos held at 0, two spring joints per whisker), hind legs
    10 % longer, lower leg 0.45 m, gravity 6 m/s^2; a square trap of inner
    half-side ``trap_radius`` whose walls are ``wall_height`` high. Control
    every 0.02 s, so T = 1250 steps = 25 s.

    Controller (paper): a_{t+1} = tanh(W s_t + v), s_t the 12 hip angles
    scaled to [-1, 1] by the servos' set-point ranges (+-0.9 rad up/down,
    +-1.3 rad front/back; the joint stops are 1.3 x wider, so s_t can reach
    +-1.3) plus sensor noise, a_{t+1} the servos' next set points.
    ``theta`` = [W row-major (12 x 12, W[i, j]: sensor j -> motor i); v (12)],
    156 parameters. Sensors (recorded, radians): the 12 hip angles as the
    controller sees them (with the noise).

    Sensor noise as in LpzRobots' ``One2OneWiring(new ColorUniformNoise(0.1))``:
    n_t = 0.9 n_{t-1} + sqrt(0.1) ``sensor_noise`` U(-1, 1), per sensor, added
    to s_t; drawn from ``numpy.random.default_rng([1, seed])``, so an episode
    is deterministic given theta and seed. ``sensor_noise=0`` switches it off.

    Physics: the default, ``physics="source"``, is main.cpp's (0.01 s step,
    rubber on plastic contacts of 1333 N/m, LpzRobots' uncapped hip servos),
    the physics the paper ran, and it penetrates: at h = 0, T = 1250, feet go
    up to 10.4 cm (8 random N(0, 2^2) controllers) and 10.6 cm (a PGPE-learned
    one) into the floor and the trunk 3.6 / 3.5 cm; 2.2 % / 11.8 % of the
    control steps have a foot deeper than 1 cm (docs/hexapod.md, "Contacts",
    tested as a regression). ``physics="fine"`` steps the physics at 0.001 s
    (20 steps per control step) with every surface in LpzRobots' stiffest
    substance (``toMetal``: 10000 N/m, 10 N s/m; friction unchanged): feet
    stay within 1.6 cm, the trunk within 1.4 cm (h = 0 and 0.2, random and
    learned controllers), at 8-10x the CPU time per episode. Control period,
    T in seconds and rewards are the same, so R_ex of the two is comparable.

    R_ex = max(0, sqrt(x_T^2 + y_T^2) - r), r = ``trap_radius``.
    ``reward_scale`` = 3 m/s x T x 0.02 s (75 m at T = 1250), a nominal bound
    (the paper's "fast" threshold was R_ex = 20 m).

    Parameters
    ----------
    wall_height : float
        Trap wall height h in m, 0 <= h <= 1 (paper: 0, 0.1, 0.2).
    horizon : int
        Control steps T (paper: 1250).
    trap_radius : float
        r in m (default :data:`hexapod_models.RESCUE` ``["trap_radius"]`` = 1.5).
    start_noise : float
        Std (rad) of a seeded perturbation of the initial hip angles.
    sensor_noise : float
        Strength of the coloured sensor noise, in units of the scaled sensors
        (default 0.05, LpzRobots' ``noise`` in ``main.cpp``).
    big_box : bool
        Add LpzRobots' ``useBigBox`` (off in the source configuration): a
        2 x 1 x 1 m box on the trunk, drawn half-transparent, colliding with
        floor and walls.
    contacts : {"ode", "leg-mass"}
        How LpzRobots' contact spring reaches MuJoCo (:func:`hexapod_models.rescue_xml`):
        "ode" (default) reproduces ODE's contact step per robot geom on its
        body's mass; "leg-mass" (the model before) divides it by the mass per leg.
    physics : {"source", "fine"}
        "source" (default): main.cpp's step and substances; "fine": 0.001 s
        steps, metal on metal (:data:`hexapod_models.RESCUE_PHYSICS`). Added in
        issue 20 (:attr:`added_params`: at "source" it is left out of recorded
        configs and run ids, which stay those of the records before it).
    """

    name = "hexapod-rescue"
    n_params = 156
    #: parameters added after records were written, at the default that
    #: reproduces them: left out of recorded configs and run ids at that value
    #: (:func:`infomotiv.experiments.store.canonical_config`)
    added_params = {"physics": "source"}
    #: the paper's PGPE settings (section "Hexapod self-rescue"); its batch
    #: counts were 5000 / 7000 / 35000 for h = 0 / 0.1 / 0.2 (:attr:`paper_batches`,
    #: None for any other wall height)
    paper_pgpe = {"sigma_init": 2.0, "alpha": 0.5, "alpha_sigma": 0.05, "rollouts": 1}
    thresholds = (5.0, 20.0)  # the paper's: escaped, and escaped fast (m)
    #: the same IRF as the locomotion task's (the paper uses one pairwise method
    #: for both): the plain sum of 20 pair terms in bits, 5 bins per hip angle,
    #: Chao-Shen; i.i.d. noise scores -3.7 bits, random controllers 2-51 bits at
    #: T = 1250 (docs/hexapod.md)
    irf_estimator = (
        "pairwise",
        {"pairs": 20, "bins": 5, "correction": "chao-shen", "normalise": False},
    )
    _v_max = 3.0

    def __init__(
        self,
        wall_height: float = 0.0,
        horizon: int = 1250,
        trap_radius: float = hm.RESCUE["trap_radius"],
        start_noise: float = 0.0,
        sensor_noise: float = hm.RESCUE["sensor_noise"],
        big_box: bool = False,
        contacts: str = "ode",
        physics: str = "source",
    ) -> None:
        if contacts not in hm.RESCUE_CONTACTS:
            raise ValueError(f"contacts must be one of {hm.RESCUE_CONTACTS}, got {contacts!r}")
        self.contacts = contacts
        self.physics = check_choice(physics, "physics", tuple(hm.RESCUE_PHYSICS))
        self.wall_height = check_real(wall_height, "wall_height", minimum=0.0, maximum=1.0)
        self.trap_radius = check_real(trap_radius, "trap_radius", minimum=1.0, maximum=50.0)
        self.sensor_noise = check_real(sensor_noise, "sensor_noise", minimum=0.0, maximum=1.0)
        if not isinstance(big_box, bool | np.bool_):
            raise TypeError(f"big_box must be True or False, got {big_box!r}")
        self.big_box = bool(big_box)
        c = hm.RESCUE
        xml = hm.rescue_xml(self.wall_height, self.trap_radius, self.big_box, contacts, physics)
        self._build(xml, c["control_dt"], horizon, start_noise)
        self.paper_batches = {0.0: 5000, 0.1: 7000, 0.2: 35000}.get(self.wall_height)
        self.sensor_names = tuple(f"{leg}_{j}" for leg in hm.LEGS for j in ("ud", "fb"))
        # set points and scaled sensors span the servo ranges; the joints'
        # stops (MuJoCo's joint range) are stop_factor wider
        lim = np.tile([c["hip_ud_limit"], c["hip_fb_limit"]], 6)
        self.joint_ranges = np.column_stack([-lim, lim])
        self._mid = np.zeros(12)
        self._half = lim.copy()
        self.sensor_ranges = c["stop_factor"] * self.joint_ranges
        m = self.model
        ankles = [m.joint(f"{leg}_ankle").id for leg in hm.LEGS]
        self._servo_qadr = np.concatenate(
            [self._qadr, np.asarray(m.jnt_qposadr[ankles], dtype=np.int64)]
        )
        servo = np.zeros((6, 18))  # rows: hk.HALF, GAIN, POWER, DAMP, TARGET, PRE
        servo[hk.HALF] = np.concatenate([lim, np.full(6, c["ankle_limit"])])
        servo[hk.GAIN] = [c["hip_gain"]] * 12 + [c["ankle_gain"]] * 6
        servo[hk.POWER] = [c["hip_power"]] * 12 + [c["ankle_power"]] * 6
        servo[hk.DAMP] = [c["hip_damp"]] * 12 + [c["ankle_damp"]] * 6
        self._servo = servo

    def _controller(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        W = theta[:144].reshape(12, 12)
        v = theta[144:]
        M = np.zeros((12, 24))
        # s = (q - mid) / half: fold the scale into M, the offset into b
        M[:, 12:] = W / self._half
        b = v - W @ (self._mid / self._half)
        return M, b, np.zeros(12)

    def _r_ex(self, xy: np.ndarray) -> float:
        return max(0.0, float(math.hypot(xy[0], xy[1])) - self.trap_radius)

    # -- episodes -------------------------------------------------------------
    def _sim(self) -> tuple[mujoco.MjModel, mujoco.MjData]:
        """A model copy and MjData per thread: the servos' torque bounds live
        in the model (``actuator_forcerange``) and change every physics step.

        The copy is made at the thread's first episode: edit :attr:`model`
        before evaluating (or make a new task), later edits do not reach it."""
        sim = getattr(self._local, "sim", None)
        if sim is None:
            m = copy.copy(self.model)
            # the episode reads the joint angles from qpos: skip MuJoCo's sensors
            m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_SENSOR
            sim = self._local.sim = (m, mujoco.MjData(m))
        else:
            mujoco.mj_resetData(*sim)
        return sim

    def sensor_noise_sequence(self, seed: int) -> np.ndarray:
        """The episode's coloured noise n_0..n_T (T + 1, 12), in scaled-sensor units."""
        from scipy.signal import lfilter

        T = self.horizon
        if self.sensor_noise == 0:
            return np.zeros((T + 1, 12))
        tau = hm.RESCUE["noise_tau"]
        u = np.random.default_rng([1, seed]).uniform(-1.0, 1.0, size=(T + 1, 12))
        # n_t = (1 - tau) n_{t-1} + sqrt(tau) strength u_t, n_{-1} = 0
        return lfilter([math.sqrt(tau) * self.sensor_noise], [1.0, tau - 1.0], u, axis=0)

    def _trajectory(
        self,
        theta: np.ndarray,
        seed: int,
        m: mujoco.MjModel,
        d: mujoco.MjData,
        rec: np.ndarray,
        every_step: bool = False,
    ) -> Iterator[None]:
        """The episode loop: yields after each control step (``every_step``:
        after each physics step), fills ``rec``."""
        qadr = self._qadr
        if self.start_noise > 0:
            rng = np.random.default_rng(seed)
            q0 = d.qpos[qadr] + rng.normal(0.0, self.start_noise, size=12)
            lo, hi = self.sensor_ranges.T
            d.qpos[qadr] = np.clip(q0, lo, hi)
        mujoco.mj_forward(m, d)
        noise = self.sensor_noise_sequence(seed) * self._half  # radians
        M, b, a0 = self._controller(theta)
        z = np.empty(24)  # [neurons; observed angles]
        z[:12] = a0
        servo = self._servo.copy()  # per episode: the kernel keeps set points in it
        args = (self._servo_qadr, M, b, z, noise, rec, servo, self.timestep, d.ctrl,
                m.actuator_forcerange)  # fmt: skip
        qpos, T, nsub = d.qpos, self.horizon, self.n_substeps
        kernel, step = hk.rescue_substep, mujoco.mj_step
        for t in range(T):
            kernel(True, t, T, qpos, *args)
            step(m, d)
            for _ in range(nsub - 1):
                if every_step:
                    yield
                kernel(False, t, T, qpos, *args)
                step(m, d)
            yield
        kernel(True, T, T, qpos, *args)  # the last observation, rec[T - 1]

    def _episode(self, theta: np.ndarray, seed: int) -> Episode:
        m, d = self._sim()
        rec = np.empty((self.horizon, 12))
        for _ in self._trajectory(theta, seed, m, d, rec):
            pass
        self._check_stable(d)
        return self._finish(d, rec)

    def rollout(
        self, theta: Any, seed: int = 0, *, physics_steps: bool = False
    ) -> Iterator[mujoco.MjData]:
        """The episode of :meth:`evaluate` step by step (same trajectory).

        Yields the generator's own MjData after each of the ``horizon``
        control steps, or with ``physics_steps=True`` after each of the
        ``horizon * n_substeps`` physics steps (its model: a copy of
        :attr:`model` with the servos' current torque bounds).
        """
        theta = self.check_theta(theta)
        seed = check_int(seed, "seed", minimum=0)
        if not isinstance(physics_steps, bool | np.bool_):
            raise TypeError(f"physics_steps must be True or False, got {physics_steps!r}")
        m = copy.copy(self.model)
        d = mujoco.MjData(m)
        rec = np.empty((self.horizon, 12))
        for _ in self._trajectory(theta, seed, m, d, rec, bool(physics_steps)):
            yield d
        self._check_stable(d)


def rescue_penetration(task: HexapodRescue, theta: Any, seed: int = 0) -> dict[str, float]:
    """How deep the rescue robot goes into the floor and walls in one episode.

    The episode of :meth:`HexapodRescue.evaluate` (``rollout(...,
    physics_steps=True)``), with the contacts of the state after every physics
    step (``mj_fwdPosition``, which leaves the trajectory unchanged); the
    penetration of a contact is ``-contact.dist``. Returns, in m, the deepest
    ``"foot"`` (tarsus), ``"trunk"`` and ``"any"`` robot geom contact,
    ``"deep_share"``: the share of control steps with a foot deeper than
    1 cm at one of their physics states, and the episode's ``"r_ex"``.
    """
    if not isinstance(task, HexapodRescue):
        raise TypeError(f"task must be a HexapodRescue, got {type(task).__name__}")
    m = task.model
    feet = {m.geom(f"{leg}_tarsus").id for leg in hm.LEGS}
    trunk = m.geom("torso").id
    out = {"foot": 0.0, "trunk": 0.0, "any": 0.0}
    deep = np.zeros(task.horizon, dtype=bool)
    d = None
    for k, d in enumerate(task.rollout(theta, seed, physics_steps=True)):
        mujoco.mj_fwdPosition(m, d)  # the rollout's model is a copy: same geometry
        for c in d.contact[: d.ncon]:
            depth, g = -float(c.dist), set(c.geom)
            out["any"] = max(out["any"], depth)
            if g & feet:
                out["foot"] = max(out["foot"], depth)
                if depth > 0.01:
                    deep[k // task.n_substeps] = True
            if trunk in g:
                out["trunk"] = max(out["trunk"], depth)
    out["deep_share"] = float(deep.mean())
    out["r_ex"] = task._r_ex(d.qpos[task._root : task._root + 2])
    return out
