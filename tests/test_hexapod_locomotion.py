"""hexapod-locomotion in the paper's regime: YARS's servo, T in iterations, the
central-rhythm CPG and its convergence under PGPE, the IRF."""

from __future__ import annotations

import math

import numpy as np
import pytest

from infomotiv import estimators, experiments, tasks
from infomotiv.experiments.run import _make_irf
from infomotiv.tasks import hexapod_models as hm
from infomotiv.tasks.hexapod import (
    CENTRAL_LAYOUT,
    RHYTHM_A0,
    RHYTHM_DRIVE,
    RHYTHM_GAIN,
    RHYTHM_PERIOD,
    central_cpg_matrices,
    cpg_matrices,
    handset_cpg_theta,
)

V_MAX = 0.75  # YARS <velocity max="0.75"/>, rad/s
BAND = math.radians(3.0)  # YARS HingeActuator SCALE(): proportional within 3 deg


def _hold(targets_unit: np.ndarray) -> np.ndarray:
    """A CPG whose motor neurons settle at tanh(b): constant set points."""
    theta = np.zeros(32)
    b = np.zeros(4)
    b[2:] = np.arctanh(targets_unit)
    theta[CENTRAL_LAYOUT["b"][0]] = b
    return theta


def test_time_is_counted_in_yars_iterations():
    task = tasks.get("hexapod-locomotion")
    assert task.timestep == hm.LOCOMOTION["timestep"] == 0.01  # <simulator frequency="100">
    assert task.control_dt == task.timestep  # one recorded row per iteration
    assert task.controller_every == 10  # <controller frequency="10">
    ep = tasks.get("hexapod-locomotion", horizon=35).evaluate(handset_cpg_theta())
    assert ep.sensors.shape == (35, 18)
    assert ep.info["time"] == pytest.approx(0.35)


def _reference_central_step(theta, a, q, mid, half):
    """One update of the central CPG written neuron by neuron from the docstring."""
    W = theta[0:16].reshape(4, 4)
    D = theta[16:24].reshape(4, 2)
    b = theta[24:28]
    S = theta[28:32].reshape(2, 2)
    o = a[:2]
    phi = 2 * math.pi / RHYTHM_PERIOD
    R = np.array([[math.cos(phi), math.sin(phi)], [-math.sin(phi), math.cos(phi)]])
    new = np.empty(26)
    new[:2] = np.tanh(RHYTHM_GAIN * R @ o)
    sign = {"L1": 1, "R2": 1, "L3": 1, "R1": -1, "L2": -1, "R3": -1}
    for i, leg in enumerate(hm.LEGS):
        n = np.array([a[2 + 2 * i], a[3 + 2 * i], a[14 + 2 * i], a[15 + 2 * i]])
        s = (q[2 * i : 2 * i + 2] - mid[2 * i : 2 * i + 2]) / half[2 * i : 2 * i + 2]
        pre = np.empty(4)
        for k in range(4):
            pre[k] = sum(W[k, j] * n[j] for j in range(4)) + b[k]
            pre[k] += RHYTHM_DRIVE * sign[leg] * (D[k, 0] * o[0] + D[k, 1] * o[1])
            if k >= 2:
                pre[k] += S[k - 2, 0] * s[0] + S[k - 2, 1] * s[1]
        new[2 + 2 * i : 4 + 2 * i] = np.tanh(pre[:2])
        new[14 + 2 * i : 16 + 2 * i] = np.tanh(pre[2:])
    return new


@pytest.mark.parametrize("seed", range(5))
def test_central_cpg_matrices_match_brute_force(seed):
    rng = np.random.default_rng(seed)
    theta = rng.normal(0, 2, 32)
    a = rng.uniform(-1, 1, 26)
    q = rng.uniform(-0.5, 0.5, 12)
    mid = rng.uniform(-0.2, 0.2, 12)
    half = rng.uniform(0.2, 1.0, 12)
    M, b, a0 = central_cpg_matrices(theta, mid, half)
    assert M.shape == (26, 38) and b.shape == a0.shape == (26,)
    got = np.tanh(M @ np.concatenate([a, q]) + b)
    np.testing.assert_allclose(got, _reference_central_step(theta, a, q, mid, half), atol=1e-12)
    np.testing.assert_array_equal(a0, np.r_[RHYTHM_A0, np.zeros(24)])


def test_rhythm_runs_whatever_theta():
    """The central oscillator is not learned: its trajectory is the same for
    every theta, periodic with about RHYTHM_PERIOD controller updates."""
    task = tasks.get("hexapod-locomotion")
    rng = np.random.default_rng(0)
    trajectories = []
    for theta in rng.normal(0, 2, (3, 32)):
        M, b, a = central_cpg_matrices(theta, task._mid, task._half)
        o = []
        for _ in range(200):
            a = np.tanh(M @ np.concatenate([a, np.zeros(12)]) + b)
            o.append(a[:2])
        trajectories.append(np.array(o))
    np.testing.assert_array_equal(trajectories[0], trajectories[1])
    o1 = trajectories[0][100:, 0]
    ups = np.flatnonzero((o1[:-1] < 0) & (o1[1:] >= 0))  # upward zero crossings
    # measured 2026-12-19, mujoco 4.1.0 (3 thetas ~ N(0, 2^2), rng seed 0, updates 100-200):
    # period 20.3 updates against RHYTHM_PERIOD = 20, amplitude 0.734; the bounds allow -20 % /
    # +50 % of the period and an amplitude in (0.3, 1) (tanh's range)
    assert 0.8 * RHYTHM_PERIOD < np.diff(ups).mean() < 1.5 * RHYTHM_PERIOD
    assert 0.3 < np.abs(o1).max() < 1.0


def test_most_random_cpgs_walk():
    """Issue 11: PGPE's first samples, theta ~ N(0, 2^2), should mostly walk
    (measured over 100: median 4.6 m in 10 s, 93 % over 1 m, docs/hexapod.md)."""
    task = tasks.get("hexapod-locomotion")
    thetas = np.random.default_rng(7).normal(0, 2, (10, 32))
    r = np.array([e.r_ex for e in task.evaluate_batch(thetas, n_jobs=2)])
    # measured 2026-12-19 (mujoco 4.1.0) on these 10 (rng seed 7): 9 of 10 over 1 m, median
    # 5.19 m = 0.446 of the hand-set gait's 11.65 m. Slack: 2 of the 10 may fall to <= 1 m, and
    # the median may drop to 0.25 x 11.65 = 2.9 m (the 100-theta figures above, docs, are the
    # same kind of measurement; there is no independent reference)
    assert np.mean(r > 1.0) >= 0.7
    assert np.median(r) > 0.25 * task.evaluate(handset_cpg_theta()).r_ex


def test_layout_is_a_task_parameter():
    assert tasks.get("hexapod-locomotion").layout == "central"
    old = tasks.get("hexapod-locomotion", layout="modular")
    theta = np.random.default_rng(0).normal(0, 2, 32)
    want = cpg_matrices(theta, old._mid, old._half)
    for got, ref in zip(old._controller(theta), want, strict=True):
        np.testing.assert_array_equal(got, ref)
    with pytest.raises(ValueError, match="layout must be one of"):
        tasks.get("hexapod-locomotion", layout="so2")
    with pytest.raises(ValueError, match="layout must be one of"):
        handset_cpg_theta("so2")


@pytest.mark.slow
def test_pgpe_converges_within_250_batches(tmp_path):
    """Issue 11's acceptance at reduced seeds (2; the docs: 20): PGPE with the
    paper's settings, gamma = 0, 250 batches; the batch-mean R_ex of batches
    226-250 against 201-225 changes by < 10 % and its median over seeds is
    >= 75 % of the best hand-set gait (found by a grid, docs/hexapod.md).
    About 70 s CPU per run, the two runs in two processes."""
    task = tasks.get("hexapod-locomotion")
    # 11.65 m (measured 2026-12-19, mujoco 4.1.0)
    best_handset = task.evaluate(handset_cpg_theta()).r_ex
    configs = experiments.grid(task="hexapod-locomotion", irf=None, gamma=0.0, seed=[0, 1],
                               batches=250, save_every=250)  # fmt: skip
    first, last = [], []
    for res in experiments.sweep(tmp_path, configs=configs, n_jobs=2):
        first.append(res.r_ex[200:225].mean())
        last.append(res.r_ex[225:].mean())
        assert abs(last[-1] - first[-1]) < 0.1 * first[-1]
    assert np.median(last) >= 0.75 * best_handset


def test_servo_follows_yars_velocity_law():
    """Without gravity (no load, the robot floats) the joints follow YARS's law
    q' = 0.75 clip((q* - q) / 3 deg, -1, 1) (Euler at the physics step, the
    independent reference): speed capped at 0.75 rad/s, set point reached."""
    task = tasks.get("hexapod-locomotion", horizon=200)  # 2 s
    task.model.opt.gravity[:] = 0.0
    unit = np.array([0.8, 0.6])
    ep = task.evaluate(_hold(unit))
    q = ep.sensors[:, :12]
    target = task._mid + task._half * np.tile(unit, 6)
    ref = np.empty_like(q)
    r = np.zeros(12)  # the joints start at 0
    for t in range(len(q)):
        r = r + task.timestep * V_MAX * np.clip((target - r) / BAND, -1, 1)
        ref[t] = r
    # the 20 N m bound limits the acceleration: the leg lags the law by < 1 deg
    np.testing.assert_allclose(q, ref, atol=0.017)  # rad, over the whole episode
    speed = np.abs(np.diff(q, axis=0)) / task.timestep
    # after the first steps (the velocity loop starting from rest) the speed
    # stays at or under the cap
    assert V_MAX * 0.95 <= speed[5:].max() <= V_MAX * 1.02
    assert (np.abs(q[-1] - target) < 0.002).all()


def test_servo_under_load_walks_near_the_cap():
    """With gravity, over each controller period (0.1 s) the hand-set gait's
    joints move no faster than the cap: the servo carries the robot (single
    physics steps show the stance feet chattering on the floor by ~0.005 rad).
    The modular layout's gait: the central layout's near square-wave gait loads
    the FTi servos harder (its 99 % quantile: ThC 1.10, FTi 1.21 x the cap)."""
    task = tasks.get("hexapod-locomotion", layout="modular")
    ep = task.evaluate(handset_cpg_theta("modular"))
    q = ep.sensors[:, :12]
    k = task.controller_every
    speed = np.abs(q[k:] - q[:-k]) / (k * task.timestep)
    # V_MAX is YARS's (independent); the factors are output measured 2026-12-19 (mujoco
    # 4.1.0) plus slack: the 99 % quantile of the speed 1.061 x the cap (bound 1.1), the ThC
    # joints' 90 % quantile 0.989 x the cap (bound 0.9), torso height 0.530 m (bound 0.3 m)
    assert np.quantile(speed, 0.99) <= V_MAX * 1.1
    assert np.quantile(speed[:, 0::2], 0.9) >= V_MAX * 0.9  # ThC swings at its cap
    assert ep.info["torso_z"] > 0.3  # on its legs


def _gait_and_noise(T: int) -> tuple[np.ndarray, np.ndarray]:
    task = tasks.get("hexapod-locomotion", horizon=T)
    gait = task.evaluate(handset_cpg_theta()).sensors
    noise = np.empty_like(gait)
    lo, hi = task.sensor_ranges.T
    noise[:] = np.random.default_rng(0).uniform(lo, hi, gait.shape)
    return gait, noise


@pytest.mark.parametrize("T", [300, 1000])
def test_default_irf_scores_a_gait_above_noise(T):
    """The run's default IRF (task.irf_estimator through run's _make_irf): a
    periodic tripod gait has more predictive information than i.i.d. noise over
    the same joint ranges, for every pair seed tried."""
    task = tasks.get("hexapod-locomotion", horizon=T)
    gait, noise = _gait_and_noise(T)
    for seed in range(3):
        irf, name, params = _make_irf("pi", task, None, {}, seed)
        assert name == "pairwise" and params["normalise"] is False
        assert irf(gait) > irf(noise) + 10.0  # bits


def test_pairs_come_from_the_run_seed_and_are_stored():
    task = tasks.get("hexapod-locomotion", horizon=30)
    _, _, p0 = _make_irf("pi", task, None, {}, 0)
    _, _, p5 = _make_irf("pi", task, None, {}, 5)
    assert p0["seed"] == 0 and p5["seed"] == 5
    assert p0["pairs"] != p5["pairs"]
    ref = estimators.get("pairwise", pairs=20, seed=5).draw_pairs(12)
    assert p5["pairs"] == [list(p) for p in ref]
    assert len({frozenset(p) for p in p5["pairs"]}) == 20  # each pair once
    # an explicit seed in estimator_params wins over the run's
    _, _, pe = _make_irf("pi", task, None, {"seed": 5}, 0)
    assert pe["pairs"] == p5["pairs"]
    # the run's config records them, and the IRF uses them
    res = experiments.run(task="hexapod-locomotion", irf="pi", batches=1, seed=5,
                          task_params={"horizon": 30})  # fmt: skip
    assert res.config["estimator_params"]["pairs"] == p5["pairs"]


def test_normalised_irf_is_the_plain_sum_over_the_bound():
    task = tasks.get("hexapod-locomotion", horizon=300)
    gait, _ = _gait_and_noise(300)
    plain, _, _ = _make_irf("pi", task, None, {}, 1)
    norm, _, params = _make_irf("pi", task, None, {"normalise": True}, 1)
    bound = 20 * math.log2(params["bins"] ** 2)  # n log|S_k, S_l|, in bits
    assert norm(gait) == pytest.approx(plain(gait) / bound, rel=1e-12)


@pytest.mark.parametrize("c_loop", [True, False])
def test_episode_bit_identical_to_the_loop_before_the_kernel(c_loop):
    """The jitted servo kernel (issue 20) changes no bit of an episode.

    tests/data/locomotion_reference.npz holds R_ex, final torso xy and the
    sensor trace of episodes (T = 250, start_noise 0.05, seeds 3, 4) computed
    by main's code at a5df18c, whose servo law ran in numpy before every
    physics step: written by tests/data/make_hexapod_references.py, run with
    that checkout's interpreter from outside the repository. Both episode
    loops: the jitted block calling MuJoCo's C mj_step (``c_loop``, the
    default) and one kernel call and ``mujoco.mj_step`` per step.
    """
    from infomotiv.tasks.hexapod import _c_mj_step

    assert _c_mj_step() is not None  # the fast loop is available here
    from pathlib import Path

    ref = np.load(Path(__file__).parent / "data" / "locomotion_reference.npz")
    for layout in ("central", "modular"):
        task = tasks.get("hexapod-locomotion", horizon=250, layout=layout, start_noise=0.05)
        task.c_loop = c_loop
        thetas = ref[f"{layout}_theta"]
        seeds = [3 + i for i in range(len(thetas))]
        eps = [task.evaluate(th, seed=s) for th, s in zip(thetas, seeds, strict=True)]
        eps_batch = task.evaluate_batch(thetas, seeds, n_jobs=2)
        for i, (ep, eb) in enumerate(zip(eps, eps_batch, strict=True)):
            assert ep.r_ex == ref[f"{layout}_r_ex"][i]
            np.testing.assert_array_equal(ep.sensors, ref[f"{layout}_sensors"][i])
            np.testing.assert_array_equal(ep.info["xy"], ref[f"{layout}_xy"][i])
            np.testing.assert_array_equal(eb.sensors, ep.sensors)
