r"""Cart-pole swing-up (Zahedi, Martius & Ay 2013, sec. "Cart-Pole Swing-Up").

>>> from infomotiv import tasks
>>> task = tasks.get("cartpole-swingup", controller="B")
>>> task.n_params, task.horizon, task.reward_scale
(29, 2000, 4000.0)

Dynamics: Barto, Sutton & Anderson (1983) with Coulomb cart friction and
viscous pole friction (:mod:`._cartpole_kernels` has the equations), RK4 with
dt = 0.01 s, T = 2000 steps (20 s), start hanging down at rest
(x, x_dot, theta, theta_dot) = (0, 0, pi, 0), theta = 0 upright.

Track end (the paper does not say): an **inelastic stop** at |x| = 2.4 m. A
step that ends past the end puts the cart on it with zero velocity; the impulse
that stops the cart reaches the pole through the hinge, which keeps the pole's
angular momentum about the hinge: theta_dot += 3 cos(theta) x_dot / (4 l). The
episode goes on (no termination, no penalty beyond the reward 2 - |x| there).

Extrinsic reward, from the state after each step t = 1..T::

    R_ex(t) = 2 - |x(t)|  if |theta(t)| < 5 deg (theta wrapped to (-pi, pi]),  else 0

R_ex = sum_t R_ex(t); ``reward_scale`` = T * max R_ex(t) = 2 T (paper, Eq. beta).
With the inelastic stop |x| <= 2.4, so R_ex(t) >= -0.4.

Sensors (what the intrinsic reward sees): the pole angle after each step,
**wrapped to (-pi, pi]**, shape (T, 1), ``sensor_ranges`` = [[-pi, pi]] (the
paper bins "the pole angles"; a wrapped angle is what a fixed binning range
can hold for a pole that may turn over). The hanging pole sits at the wrap
point: small oscillations about theta = pi alternate between the first and
the last bin of a [-pi, pi] binning, so a pole wobbling while hanging has a
binned entropy of up to 1 bit. ``angle_input`` does not change the sensors.

Controllers (paper, Fig. "Controller architectures"): input neurons are
identity buffers of (x, x_dot, angle, theta_dot), hidden and output neurons
tanh, force F = 10 * o(t) with o the output neuron; per step
h(t) = tanh(W_ih u(t) + R h(t-1) + b_h), o(t) = tanh(w_ho . h(t) + w_io . u(t)
+ w_oo o(t-1) + b_o), h(0) = o(0) = 0. Flat parameter layouts (n = number of
inputs: 4, or 5 with ``angle_input="sincos"``):

* ``"B"`` (the paper's main controller): 4 hidden, fully connected
  feed-forward with input->output connections: [W_ih (4 x n, hidden-major,
  w[j, i] at n j + i); b_h (4); w_ho (4); w_io (n); b_o]: 5n + 9 = 29 parameters.
* ``"C"``: B plus self-connections of the hidden neurons (R diagonal, no
  lateral connections): [B; R_jj (4)]: 33.
* ``"D"``: B plus the full hidden recurrent matrix, self and lateral
  connections: [B; R (4 x 4, R[j, k] from h_k(t-1) to h_j at 4 j + k)]: 45.
* ``"A"``: the paper's figure (from Pasemann 1999) is not in the source; our
  choice, in the spirit of Pasemann's small evolved recurrent nets: one
  hidden neuron with a self-loop fed by all inputs, the output neuron fed by
  all inputs and the hidden neuron, with a self-loop: [w_ih (n); b_h; w_ho;
  w_io (n); b_o; w_hh; w_oo]: 2n + 5 = 13.

``angle_input`` says what the controller's angle neuron sees: ``"wrapped"``
(default, theta in (-pi, pi]), ``"unwrapped"`` (the integrator's continuous
angle, starting at pi) or ``"sincos"`` (inputs (x, x_dot, sin theta, cos theta,
theta_dot)). The paper does not say; results depend on it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from .._validation import check_choice, check_int, check_real
from . import _cartpole_kernels as K
from .base import Episode, Task

__all__ = ["CartPoleSwingUp", "controller_layout"]

CONTROLLERS = ("A", "B", "C", "D")
ANGLE_INPUTS = ("wrapped", "unwrapped", "sincos")
_ANGLE_MODE = {
    "wrapped": K.ANGLE_WRAPPED,
    "unwrapped": K.ANGLE_UNWRAPPED,
    "sincos": K.ANGLE_SINCOS,
}
#: episodes per lockstep block when a population is split over threads
_BLOCK = 16
#: the paper's start state (x, x_dot, theta, theta_dot): hanging at rest
_START = np.array([0.0, 0.0, math.pi, 0.0])


def controller_layout(controller: str, n_inputs: int = 4) -> list[tuple[str, tuple[int, ...]]]:
    """The blocks of a controller's flat parameter vector, in order.

    Returns ``[(name, shape), ...]``; the vector is the concatenation of the
    blocks, each flattened row-major (``W_ih`` of shape (H, n) has w[j, i] at
    ``n * j + i``).
    """
    check_choice(controller, "controller", CONTROLLERS)
    n = check_int(n_inputs, "n_inputs", minimum=1)
    if controller == "A":
        return [("w_ih", (1, n)), ("b_h", (1,)), ("w_ho", (1,)), ("w_io", (n,)),
                ("b_o", (1,)), ("w_hh", (1, 1)), ("w_oo", (1,))]  # fmt: skip
    blocks = [("W_ih", (4, n)), ("b_h", (4,)), ("w_ho", (4,)), ("w_io", (n,)), ("b_o", (1,))]
    if controller == "C":
        blocks.append(("R_diag", (4,)))
    elif controller == "D":
        blocks.append(("R", (4, 4)))
    return blocks


def _dense_index(controller: str, n: int) -> np.ndarray:
    """Row of the kernel's padded parameter layout for each flat parameter."""
    idx: list[int] = []
    for name, shape in controller_layout(controller, n):
        if name in ("W_ih", "w_ih"):
            idx += [j * K.N_IN + i for j in range(shape[0]) for i in range(n)]
        elif name == "b_h":
            idx += [K._O_BH + j for j in range(shape[0])]
        elif name == "w_ho":
            idx += [K._O_WHO + j for j in range(shape[0])]
        elif name == "w_io":
            idx += [K._O_WIO + i for i in range(n)]
        elif name == "b_o":
            idx.append(K._O_BO)
        elif name == "R_diag":
            idx += [K._O_REC + j * K.N_HID + j for j in range(4)]
        elif name == "R":
            idx += [K._O_REC + j * K.N_HID + k for j in range(4) for k in range(4)]
        elif name == "w_hh":
            idx.append(K._O_REC)
        elif name == "w_oo":
            idx.append(K._O_WOO)
    return np.array(idx, dtype=np.intp)


class CartPoleSwingUp(Task):
    """The paper's cart-pole swing-up with controllers A-D (see module docstring).

    Parameters
    ----------
    controller : {"A", "B", "C", "D"}, default "B"
        Network structure; B is the paper's main one (29 parameters).
    horizon : int, default 2000
        Steps T per episode (20 s at dt = 0.01).
    angle_input : {"wrapped", "unwrapped", "sincos"}, default "wrapped"
        What the controller sees of the pole angle.
    start_noise : float, default 0.0
        Std of a Gaussian perturbation of the start state (x, x_dot, theta,
        theta_dot) drawn from ``np.random.default_rng(seed)``; 0 gives the
        paper's deterministic start, and ``seed`` is then ignored.
    dt : float, default 0.01
        RK4 step, s.
    track_limit : float, default 2.4
        Half track length, m (inelastic stop there; ``math.inf``: no end).
    cart_friction, pole_friction : float, default 0.0005, 0.000002
        Barto's mu_c (Coulomb, cart on track) and mu_p (viscous, hinge).
    """

    name = "cartpole-swingup"
    #: "swung up and balanced": R_ex >= 1000 needs the pole within 5 deg of
    #: upright for at least 500 of the 2000 steps (docs/cartpole.md)
    thresholds = (1000.0,)

    def __init__(
        self,
        controller: str = "B",
        horizon: int = 2000,
        angle_input: str = "wrapped",
        start_noise: float = 0.0,
        dt: float = 0.01,
        track_limit: float = 2.4,
        cart_friction: float = 0.0005,
        pole_friction: float = 0.000002,
    ) -> None:
        self.controller = check_choice(controller, "controller", CONTROLLERS)
        self.horizon = check_int(horizon, "horizon", minimum=1)
        self.angle_input = check_choice(angle_input, "angle_input", ANGLE_INPUTS)
        self.start_noise = check_real(start_noise, "start_noise", minimum=0.0)
        self.dt = check_real(dt, "dt", minimum=0.0, strict_min=True)
        self.track_limit = check_real(
            track_limit, "track_limit", minimum=0.0, strict_min=True, allow_inf=True
        )
        self.cart_friction = check_real(cart_friction, "cart_friction", minimum=0.0)
        self.pole_friction = check_real(pole_friction, "pole_friction", minimum=0.0)
        self.n_inputs = 5 if angle_input == "sincos" else 4
        self.param_layout = controller_layout(controller, self.n_inputs)
        self._dense_idx = _dense_index(controller, self.n_inputs)
        self.n_params = int(self._dense_idx.size)
        self.reward_scale = 2.0 * self.horizon
        self.sensor_names = ("theta",)
        self.sensor_ranges = np.array([[-math.pi, math.pi]])
        self._mode = _ANGLE_MODE[angle_input]

    # -- helpers ------------------------------------------------------------------
    def _seeds(self, seeds: Any, n: int) -> list[int]:
        if seeds is None:
            return [0] * n
        if isinstance(seeds, (str, bytes)) or not hasattr(seeds, "__len__"):
            raise TypeError(f"seeds must be a sequence of integers, got {seeds!r}")
        if len(seeds) != n:
            raise ValueError(f"seeds must have one entry per row of thetas ({n}), got {len(seeds)}")
        return [check_int(s, f"seeds[{i}]", minimum=0) for i, s in enumerate(seeds)]

    def start_state(self, seed: int = 0) -> np.ndarray:
        """Start state (x, x_dot, theta, theta_dot): hanging at rest, plus noise."""
        seed = check_int(seed, "seed", minimum=0)
        s = np.array([0.0, 0.0, math.pi, 0.0])
        if self.start_noise > 0.0:
            s += self.start_noise * np.random.default_rng(seed).standard_normal(4)
        return s

    def _run(
        self, arr: np.ndarray, seeds: list[int] | None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        P = arr.shape[0]
        dense = np.zeros((K.N_DENSE, P))
        dense[self._dense_idx] = arr.T
        state0 = np.empty((4, P))
        if seeds is None:  # the deterministic start (start_noise == 0)
            state0[:] = _START[:, None]
        else:
            for p, s in enumerate(seeds):
                state0[:, p] = self.start_state(s)
        sensors = np.empty((self.horizon, P))
        r_ex = np.empty(P)
        final = np.empty((4, P))
        args = (self._mode, state0, self.horizon, self.dt, self.cart_friction,
                self.pole_friction, self.track_limit, sensors, r_ex, final)  # fmt: skip
        if P <= _BLOCK:
            K.episodes_lockstep(dense, *args)
        else:
            K.episodes_blocks(dense, *args, _BLOCK)
        return sensors, r_ex, final

    @property
    def _uses_seeds(self) -> bool:
        """Whether episodes depend on their seeds (only through ``start_noise``)."""
        return self.start_noise > 0.0

    def _episode_arrays(
        self, thetas: np.ndarray, seeds: list[int] | None
    ) -> tuple[np.ndarray, np.ndarray] | None:
        """(R_ex (P,), sensors (T, P, 1)) of a population: :meth:`evaluate_batch`'s
        numbers without its Episode objects, for the run loop's fast path.

        ``thetas`` is a float64 C-contiguous (P, n_params) array from a learner
        and ``seeds`` validated ints (None: the deterministic start, only where
        ``start_noise`` is 0). Returns None (the caller then uses
        :meth:`evaluate_batch`, which reports the problem) unless the rows look
        finite.
        """
        if not math.isfinite(thetas.sum()):
            return None
        sensors, r_ex, _ = self._run(thetas, seeds)
        return r_ex, sensors.reshape(self.horizon, thetas.shape[0], 1)

    # -- Task API -------------------------------------------------------------------
    def evaluate(self, theta: Any, seed: int = 0) -> Episode:
        """One episode; ``Episode.sensors`` is the wrapped pole angle, shape (T, 1)."""
        arr = self.check_theta(theta)
        return self.evaluate_batch(arr[None, :], [seed])[0]

    def evaluate_batch(self, thetas: Any, seeds: Sequence[int] | None = None) -> list[Episode]:
        """All episodes of a population in one jitted call (lockstep lanes).

        Up to 16 episodes run in one lockstep block; larger populations are
        split into blocks run in parallel threads. Gives exactly the numbers of
        :meth:`evaluate` row by row.
        """
        arr = self.check_thetas(thetas)
        sd = self._seeds(seeds, arr.shape[0])
        sensors, r_ex, final = self._run(arr, sd)
        return [
            Episode(
                r_ex=float(r_ex[p]),
                sensors=np.ascontiguousarray(sensors[:, p : p + 1]),
                info={"final_state": final[:, p].copy()},
            )
            for p in range(arr.shape[0])
        ]

    def simulate(self, forces: Any, seed: int = 0) -> np.ndarray:
        """Open-loop run of the same dynamics from the start state.

        ``forces`` (N,) are applied as given (no clipping), one per step.
        Returns the states after each step, shape (N, 4), as (x, x_dot,
        theta, theta_dot) with theta unwrapped; the track end acts as in
        episodes.
        """
        f = np.asarray(forces)
        if f.dtype.kind not in "biuf":
            raise TypeError(f"forces must hold real numbers, got dtype {f.dtype}")
        if f.ndim != 1 or f.shape[0] < 1:
            raise ValueError(f"forces must have shape (T,) with T >= 1, got {f.shape}")
        f = np.ascontiguousarray(f, dtype=np.float64)
        if not np.isfinite(f).all():
            raise ValueError("forces contains NaN or infinite values")
        out = np.empty((f.shape[0], 4))
        K.simulate_kernel(
            f, self.start_state(seed), self.dt, self.cart_friction, self.pole_friction,
            self.track_limit, out,
        )  # fmt: skip
        return out
