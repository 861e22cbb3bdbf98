r"""A torque-limited pendulum swing-up.

A point mass :math:`m` on a massless rod of length :math:`l`, the angle
:math:`\theta` measured from upright (:math:`\theta = \pi` hangs down), viscous
damping :math:`b` at the hinge and a motor torque :math:`u`:

.. math:: m l^2 \ddot\theta = m g l \sin\theta - b\dot\theta + u .

The motor is too weak to lift the mass directly (:math:`u_\max < m g l`), so
the controller must pump energy in, then catch and balance the pendulum at
the top, as in the cart-pole swing-up. The controller is one tanh neuron on
the angle, the scaled velocity :math:`v = \dot\theta/\omega_0`
(:math:`\omega_0 = \sqrt{g/l}`) and an energy-pumping feature, with the
scaled energy :math:`E = v^2/2 + \cos\theta` (1 at rest upright, -1 hanging):

.. math:: u = u_\max \tanh\big(w_1 \sin\theta + w_2 v + w_3 v (1 - E) + w_4\big),

4 parameters (the pumping term fades out near the top, where the first two
can balance). Integration is semi-implicit (symplectic) Euler with step
``dt``, whose energy error stays bounded. The extrinsic reward is the height
summed over the episode, :math:`R_\mathrm{ex} = \sum_t \cos\theta_t`, so
:math:`T \max_t R_\mathrm{ex}(t) = T`; the sensor is the wrapped angle in
:math:`[-\pi, \pi)`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from infomotiv.tasks import Episode, Task

__all__ = ["PendulumSwingUp"]


def _positive(value: Any, name: str, *, zero: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name} must be a real number, got {value!r}")
    v = float(value)
    if not math.isfinite(v) or v < 0 or (v == 0 and not zero):
        raise ValueError(f"{name} must be finite and {'>= 0' if zero else '> 0'}, got {value!r}")
    return v


class PendulumSwingUp(Task):
    """Swing a torque-limited pendulum up from hanging (see the module docstring).

    Parameters
    ----------
    horizon : int, default 400
        Control steps T per episode (8 s at dt = 0.02).
    dt : float, default 0.02
        Integration and control step, s.
    max_torque : float, default 4.0
        :math:`u_\\max`, N m (below m g l = 9.81 N m: needs a swing-up).
    damping : float, default 0.05
        :math:`b`, N m s.
    start_angle : float, default pi
        :math:`\\theta_0`, rad (pi: hanging at rest).
    start_noise : float, default 0.0
        Std of a Gaussian perturbation of the start angle, drawn from
        ``np.random.default_rng(seed)``; 0 makes ``seed`` irrelevant.
    """

    name = "pendulum-swingup"
    n_params = 4
    paper_batches = 300  # default of ``infomotiv run`` (the ES swings it up in ~300)
    mass, length, gravity = 1.0, 1.0, 9.81

    def __init__(
        self,
        horizon: int = 400,
        dt: float = 0.02,
        max_torque: float = 4.0,
        damping: float = 0.05,
        start_angle: float = math.pi,
        start_noise: float = 0.0,
    ) -> None:
        if isinstance(horizon, bool) or not isinstance(horizon, (int, np.integer)) or horizon < 1:
            raise ValueError(f"horizon must be an integer >= 1, got {horizon!r}")
        self.horizon = int(horizon)
        self.dt = _positive(dt, "dt")
        self.max_torque = _positive(max_torque, "max_torque", zero=True)
        self.damping = _positive(damping, "damping", zero=True)
        if not isinstance(start_angle, (int, float, np.integer, np.floating)) or not math.isfinite(
            start_angle
        ):
            raise ValueError(f"start_angle must be a finite real number, got {start_angle!r}")
        self.start_angle = float(start_angle)
        self.start_noise = _positive(start_noise, "start_noise", zero=True)
        self.reward_scale = float(self.horizon)  # T * max_t cos(theta_t)
        self.sensor_names = ("theta",)
        self.sensor_ranges = np.array([[-math.pi, math.pi]])

    def evaluate(self, theta: Any, seed: int = 0) -> Episode:
        """One episode; ``info`` holds the torques applied."""
        arr = self.check_theta(theta)
        return self.evaluate_batch(arr[None, :], [seed])[0]

    def evaluate_batch(self, thetas: Any, seeds: Sequence[int] | None = None) -> list[Episode]:
        """The episodes of a population, row by row (the same numbers as :meth:`evaluate`)."""
        W = self.check_thetas(thetas)
        seeds = [0] * W.shape[0] if seeds is None else list(seeds)
        if len(seeds) != W.shape[0]:
            raise ValueError(
                f"seeds must have one entry per row of thetas ({W.shape[0]}), got {len(seeds)}"
            )
        return [self._episode(row, int(s)) for row, s in zip(W, seeds, strict=True)]

    def _episode(self, theta: np.ndarray, seed: int) -> Episode:
        # scalar math: a numpy vector op may round differently from the same op
        # on one element, and a population must give the numbers of single rows
        w1, w2, w3, w4 = (float(v) for v in theta)
        q = self.start_angle
        if self.start_noise > 0:
            q += self.start_noise * float(np.random.default_rng(seed).standard_normal())
        w = 0.0
        m, l, g, b, dt, u_max = (
            self.mass, self.length, self.gravity, self.damping, self.dt, self.max_torque
        )  # fmt: skip
        inertia, omega0 = m * l * l, math.sqrt(g / l)
        angles = np.empty(self.horizon)
        torques = np.empty(self.horizon)
        sin, cos, tanh = math.sin, math.cos, math.tanh
        for t in range(self.horizon):
            v = w / omega0
            energy = 0.5 * v * v + cos(q)  # 1 at rest upright, -1 at rest hanging
            u = u_max * tanh(w1 * sin(q) + w2 * v + w3 * v * (1.0 - energy) + w4)
            w += dt * (m * g * l * sin(q) - b * w + u) / inertia
            q += dt * w  # semi-implicit: the new velocity moves the angle
            angles[t] = q
            torques[t] = u
        wrapped = (angles + math.pi) % (2 * math.pi) - math.pi
        return Episode(
            r_ex=float(np.cos(angles).sum()),
            sensors=wrapped.reshape(-1, 1),
            info={"torque": torques, "angle": angles},
        )
