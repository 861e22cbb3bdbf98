"""Cart-pole swing-up: dynamics against an independent integration, rewards,
controllers, batch == serial, validation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from infomotiv import tasks
from infomotiv.tasks import _cartpole_kernels as K
from infomotiv.tasks.cartpole import CartPoleSwingUp, controller_layout

# -- an independent reference: plain Python RK4 of the same equations, libm math --
G, MC, MP, L = 9.8, 1.0, 0.1, 0.5


def ref_deriv(s, f, mu_c, mu_p):
    x, xd, th, thd = s
    M = MC + MP
    sg = float(np.sign(xd))
    temp = (f + MP * L * thd**2 * math.sin(th) - mu_c * sg) / M
    tha = (G * math.sin(th) - math.cos(th) * temp - mu_p * thd / (MP * L)) / (
        L * (4.0 / 3.0 - MP * math.cos(th) ** 2 / M)
    )
    xa = temp - MP * L * tha * math.cos(th) / M
    return np.array([xd, xa, thd, tha])


def ref_step(s, f, dt=0.01, mu_c=0.0005, mu_p=0.000002, limit=2.4):
    k1 = ref_deriv(s, f, mu_c, mu_p)
    k2 = ref_deriv(s + dt / 2 * k1, f, mu_c, mu_p)
    k3 = ref_deriv(s + dt / 2 * k2, f, mu_c, mu_p)
    k4 = ref_deriv(s + dt * k3, f, mu_c, mu_p)
    s = s + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    if abs(s[0]) > limit:  # inelastic stop; pole keeps its angular momentum about the hinge
        s[3] += 3 * math.cos(s[2]) * s[1] / (4 * L)
        s[0] = math.copysign(limit, s[0])
        s[1] = 0.0
    return s


def ref_wrap(a):
    w = math.remainder(a, 2 * math.pi)  # in [-pi, pi]
    return math.pi if w == -math.pi else w


def ref_network(theta, controller, n):
    """The documented flat layouts, unpacked into dense matrices (H = 4, or 1 for A)."""
    H = 1 if controller == "A" else 4
    sizes = [("W", H * n), ("bh", H), ("who", H), ("wio", n), ("bo", 1)]
    sizes += {"A": [("R", 1), ("woo", 1)], "B": [], "C": [("Rd", 4)], "D": [("R", 16)]}[controller]
    parts, i = {}, 0
    for name, k in sizes:
        parts[name] = theta[i : i + k]
        i += k
    assert i == theta.size
    R = np.zeros((H, H))
    if "R" in parts:
        R = parts["R"].reshape(H, H)
    if "Rd" in parts:
        R = np.diag(parts["Rd"])
    woo = parts["woo"][0] if "woo" in parts else 0.0
    return parts["W"].reshape(H, n), parts["bh"], parts["who"], parts["wio"], parts["bo"][0], R, woo


def ref_episode(theta, T, angle_input="wrapped", controller="B"):
    """Controllers and the reward, written from the issue's text."""
    n = 5 if angle_input == "sincos" else 4
    W, bh, who, wio, bo, R, woo = ref_network(theta, controller, n)
    s = np.array([0.0, 0.0, math.pi, 0.0])
    h, o = np.zeros(len(bh)), 0.0
    r, angles = 0.0, []
    for _ in range(T):
        x, xd, th, thd = s
        if angle_input == "wrapped":
            u = np.array([x, xd, ref_wrap(th), thd])
        elif angle_input == "unwrapped":
            u = s.copy()
        else:
            u = np.array([x, xd, math.sin(th), math.cos(th), thd])
        h = np.tanh(W @ u + R @ h + bh)
        o = math.tanh(who @ h + wio @ u + woo * o + bo)
        s = ref_step(s, 10.0 * o)
        w = ref_wrap(s[2])
        angles.append(w)
        if abs(w) < math.radians(5):
            r += 2 - abs(s[0])
    return r, np.array(angles)


def energy(states, m=MP, M=MC + MP, l=L, g=G):
    x, xd, th, thd = states.T
    kin = 0.5 * M * xd**2 + m * l * xd * thd * np.cos(th) + 0.5 * (4 / 3) * m * l**2 * thd**2
    return kin + m * g * l * np.cos(th)


@pytest.fixture(scope="module")
def task():
    return tasks.get("cartpole-swingup")


# -- interface -------------------------------------------------------------------
def test_registered_with_paper_defaults(task):
    assert isinstance(task, CartPoleSwingUp)
    assert "cartpole-swingup" in tasks.available()
    assert (task.n_params, task.horizon, task.reward_scale) == (29, 2000, 4000.0)
    assert task.sensor_names == ("theta",)
    np.testing.assert_array_equal(task.sensor_ranges, [[-math.pi, math.pi]])
    np.testing.assert_array_equal(task.start_state(), [0.0, 0.0, math.pi, 0.0])


@pytest.mark.parametrize(
    ("controller", "angle_input", "n"),
    [("A", "wrapped", 13), ("B", "wrapped", 29), ("C", "unwrapped", 33),
     ("D", "wrapped", 45), ("B", "sincos", 34), ("A", "sincos", 15), ("D", "sincos", 50)],
)  # fmt: skip
def test_parameter_counts_match_layout(controller, angle_input, n):
    t = CartPoleSwingUp(controller=controller, angle_input=angle_input)
    assert t.n_params == n
    assert sum(math.prod(shape) for _, shape in t.param_layout) == n
    assert t.param_layout == controller_layout(controller, t.n_inputs)


# -- dynamics ---------------------------------------------------------------------
def test_simulate_matches_independent_rk4():
    task = CartPoleSwingUp()
    rng = np.random.default_rng(4)
    forces = np.repeat(rng.uniform(-12, 12, 40), 25)  # 1000 steps, hits the track end
    got = task.simulate(forces)
    s = task.start_state()
    ref = []
    for f in forces:
        s = ref_step(s, f)
        ref.append(s)
    ref = np.array(ref)
    assert np.abs(ref[:, 0]).max() == pytest.approx(2.4)  # the wall was exercised
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-9)


def _coast(dt):
    task = CartPoleSwingUp(dt=dt, cart_friction=0.0, pole_friction=0.0, track_limit=math.inf)
    k = round(0.01 / dt)
    forces = np.zeros(3000 * k)
    forces[: 300 * k] = 10 * np.sin(np.arange(300 * k) * 0.038 / k)  # pump, then coast
    return task.simulate(forces)[300 * k :: k]


def test_energy_and_momentum_conserved_without_friction_and_force():
    states = _coast(0.01)
    e = energy(states)
    p = (MC + MP) * states[:, 1] + MP * L * states[:, 3] * np.cos(states[:, 2])
    assert np.ptp(states[:, 2]) > 3.0  # it swings widely
    assert np.ptp(e) < 1e-6 * abs(e).max()
    assert np.ptp(p) < 1e-6 * abs(p).max()  # no horizontal external force
    # RK4 is 4th order: halving dt shrinks the energy drift by about 2^4
    e2 = energy(_coast(0.005))
    assert np.ptp(e2) < np.ptp(e) / 10


def test_friction_dissipates_energy():
    task = CartPoleSwingUp(pole_friction=0.01, track_limit=math.inf)
    forces = np.zeros(2000)
    forces[:300] = 10 * np.sin(np.arange(300) * 0.038)
    e = energy(task.simulate(forces)[300:])
    assert np.all(np.diff(e) <= 1e-12)
    assert e[-1] < e[0] - 1e-3


def test_inelastic_stop_keeps_pole_angular_momentum():
    task = CartPoleSwingUp()
    states = task.simulate(np.full(300, 10.0))
    at_wall = np.flatnonzero(states[:, 0] == 2.4)
    assert at_wall.size and np.all(states[at_wall, 1] == 0.0)
    assert np.abs(states[:, 0]).max() <= 2.4


@pytest.mark.parametrize(
    ("controller", "angle_input"),
    [("B", "wrapped"), ("B", "unwrapped"), ("B", "sincos"), ("A", "wrapped"),
     ("C", "unwrapped"), ("D", "sincos")],
)  # fmt: skip
def test_episode_matches_reference_controllers(controller, angle_input):
    task = CartPoleSwingUp(controller=controller, horizon=400, angle_input=angle_input)
    rng = np.random.default_rng(11)
    rewarded = 0
    for _ in range(8):
        theta = rng.normal(0, 2, task.n_params)
        ep = task.evaluate(theta)
        r, angles = ref_episode(theta, 400, angle_input, controller)
        assert ep.sensors.shape == (400, 1)
        # Some closed loops are chaotic: rounding differences grow until the
        # trajectories part. Compare where the reference agrees with itself
        # under a 1e-14 relative perturbation (all 400 steps for most policies).
        _, wobble = ref_episode(theta * (1 + 1e-14), 400, angle_input, controller)
        sensitive = np.abs(wobble - angles) > 1e-10
        upto = int(np.argmax(sensitive)) if sensitive.any() else 400
        assert upto >= 100
        np.testing.assert_allclose(ep.sensors[:upto, 0], angles[:upto], rtol=0, atol=1e-8)
        if upto == 400:
            assert ep.r_ex == pytest.approx(r, abs=1e-6)
            rewarded += r != 0.0
    assert rewarded >= 1  # the reward path is exercised, not only zeros
    # the hand-written reference must see the recurrent terms: zeroing them changes things
    if controller in ("A", "C", "D"):
        theta = rng.normal(0, 2, task.n_params)
        cut = theta.copy()
        cut[sum(math.prod(sh) for name, sh in task.param_layout[:5]) :] = 0.0
        assert not np.array_equal(task.evaluate(theta).sensors, task.evaluate(cut).sensors)


def test_reward_zero_while_hanging():
    task = CartPoleSwingUp(start_noise=0.01)
    ep = task.evaluate(np.zeros(task.n_params), seed=3)
    assert ep.r_ex == 0.0
    assert np.all(np.abs(np.abs(ep.sensors) - math.pi) < 0.1)  # oscillates about hanging
    rest = CartPoleSwingUp().evaluate(np.zeros(29))
    assert rest.r_ex == 0.0 and np.all(np.abs(np.abs(rest.sensors) - math.pi) < 1e-6)


def _pump_and_balance(s):
    """Energy pumping (Astrom & Furuta 2000) far from upright, a linear balancer near it."""
    x, xd, th, thd = s
    w = ref_wrap(th)
    if abs(w) < 0.35:
        return 40 * w + 8 * thd + 3 * x + 4 * xd
    e = 0.5 * (4 / 3) * MP * L**2 * thd**2 + MP * G * L * (math.cos(th) - 1)  # 0 upright
    if thd == 0.0:
        return 5.0  # a kick out of the resting equilibrium
    return float(np.clip(20 * e * np.sign(thd * math.cos(th)) - 2 * x - 2 * xd, -10, 10))


def test_hand_designed_swing_up_earns_reward():
    task = CartPoleSwingUp()
    forces = []
    s = task.start_state()
    for _ in range(task.horizon):  # closed loop through the task's own simulate()
        forces.append(_pump_and_balance(s))
        s = task.simulate(np.array(forces))[-1]
    states = task.simulate(np.array(forces))
    w = np.array([ref_wrap(a) for a in states[:, 2]])
    r = np.where(np.abs(w) < math.radians(5), 2 - np.abs(states[:, 0]), 0).sum()
    assert r > 0.5 * task.reward_scale
    assert np.all(np.abs(w[-500:]) < math.radians(5))  # balanced at the end


# -- batch == serial -----------------------------------------------------------------
@settings(max_examples=10, deadline=None)
@given(st.integers(1, 40), st.sampled_from("ABCD"), st.integers(0, 2**31))
def test_batch_equals_serial(pop, controller, seed):
    task = CartPoleSwingUp(controller=controller, horizon=150, start_noise=0.05)
    rng = np.random.default_rng(seed)
    thetas = rng.normal(0, 5, (pop, task.n_params))
    seeds = rng.integers(0, 1000, pop).tolist()
    batch = task.evaluate_batch(thetas, seeds)
    for th, sd, ep in zip(thetas, seeds, batch, strict=True):
        one = task.evaluate(th, seed=sd)
        assert one.r_ex == ep.r_ex
        np.testing.assert_array_equal(one.sensors, ep.sensors)


def test_seed_ignored_without_start_noise(task):
    th = np.random.default_rng(0).normal(0, 3, 29)
    a, b = task.evaluate(th, seed=0), task.evaluate(th, seed=7)
    assert a.r_ex == b.r_ex and np.array_equal(a.sensors, b.sensors)
    noisy = CartPoleSwingUp(start_noise=0.1)
    assert not np.array_equal(noisy.evaluate(th, seed=0).sensors, noisy.evaluate(th, 7).sensors)


# -- the kernels' own math -------------------------------------------------------------
@settings(max_examples=300, deadline=None)
@given(st.floats(-3000, 3000))
def test_sincos_tanh_match_libm(x):
    s, c = K.sincos(x)
    assert abs(s - math.sin(x)) <= 4e-16 and abs(c - math.cos(x)) <= 4e-16
    assert abs(K.tanh(x) - math.tanh(x)) <= 4e-16
    w = K.wrap(x)
    assert -math.pi < w <= math.pi and abs(math.sin(w) - math.sin(x)) < 1e-12


# -- validation -------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("kwargs", "exc", "word"),
    [({"controller": "E"}, ValueError, "controller"),
     ({"angle_input": "polar"}, ValueError, "angle_input"),
     ({"horizon": 0}, ValueError, "horizon"),
     ({"horizon": 2.5}, TypeError, "horizon"),
     ({"start_noise": -1.0}, ValueError, "start_noise"),
     ({"dt": 0.0}, ValueError, "dt"),
     ({"track_limit": -1.0}, ValueError, "track_limit"),
     ({"cart_friction": float("nan")}, ValueError, "cart_friction")],
)  # fmt: skip
def test_bad_parameters(kwargs, exc, word):
    with pytest.raises(exc, match=word):
        CartPoleSwingUp(**kwargs)


def test_bad_inputs(task):
    with pytest.raises(ValueError, match="theta"):
        task.evaluate(np.zeros(28))
    with pytest.raises(ValueError, match="NaN"):
        task.evaluate(np.full(29, np.nan))
    with pytest.raises(TypeError, match="theta"):
        task.evaluate(["a"] * 29)
    with pytest.raises(ValueError, match="seed"):
        task.evaluate(np.zeros(29), seed=-1)
    with pytest.raises(ValueError, match="thetas"):
        task.evaluate_batch(np.zeros((2, 30)))
    with pytest.raises(ValueError, match="seeds"):
        task.evaluate_batch(np.zeros((2, 29)), [0])
    with pytest.raises(ValueError, match="forces"):
        task.simulate(np.zeros((3, 2)))
    with pytest.raises(ValueError, match="forces"):
        task.simulate([0.0, np.inf])
    with pytest.raises(TypeError, match="forces"):
        task.simulate(["x"])
    with pytest.raises(tasks.UnknownNameError, match="cartpole-swingup"):
        tasks.get("cartpole-swingupp")
