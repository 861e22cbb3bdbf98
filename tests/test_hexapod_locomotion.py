"""hexapod-locomotion in the paper's regime: YARS's servo, T in iterations, the IRF."""

from __future__ import annotations

import math

import numpy as np
import pytest

from infomotiv import estimators, experiments, tasks
from infomotiv.experiments.run import _make_irf
from infomotiv.tasks import hexapod_models as hm
from infomotiv.tasks.hexapod import CPG_LAYOUT, handset_cpg_theta

V_MAX = 0.75  # YARS <velocity max="0.75"/>, rad/s
BAND = math.radians(3.0)  # YARS HingeActuator SCALE(): proportional within 3 deg


def _hold(targets_unit: np.ndarray) -> np.ndarray:
    """A CPG whose motor neurons settle at tanh(b): constant set points."""
    theta = np.zeros(32)
    b = np.zeros(4)
    b[2:] = np.arctanh(targets_unit)
    theta[CPG_LAYOUT["b"][0]] = b
    return theta


def test_time_is_counted_in_yars_iterations():
    task = tasks.get("hexapod-locomotion")
    assert task.timestep == hm.LOCOMOTION["timestep"] == 0.01  # <simulator frequency="100">
    assert task.control_dt == task.timestep  # one recorded row per iteration
    assert task.controller_every == 10  # <controller frequency="10">
    ep = tasks.get("hexapod-locomotion", horizon=35).evaluate(handset_cpg_theta())
    assert ep.sensors.shape == (35, 18)
    assert ep.info["time"] == pytest.approx(0.35)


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
    physics steps show the stance feet chattering on the floor by ~0.005 rad)."""
    task = tasks.get("hexapod-locomotion")
    ep = task.evaluate(handset_cpg_theta())
    q = ep.sensors[:, :12]
    k = task.controller_every
    speed = np.abs(q[k:] - q[:-k]) / (k * task.timestep)
    assert np.quantile(speed, 0.99) <= V_MAX * 1.1  # measured: 1.06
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
