"""The pendulum task: infomotiv's task conformance suite and its physics."""

import math

import numpy as np
import pytest
from infomotiv import tasks
from infomotiv.testing import check_task, task_checks

from infomotiv_example_plugin.pendulum import PendulumSwingUp


@pytest.mark.parametrize("check", task_checks(), ids=lambda c: c.__name__)
@pytest.mark.parametrize("params", [{"horizon": 50}, {"horizon": 30, "start_noise": 0.2}])
def test_conformance(check, params):
    check(lambda: PendulumSwingUp(**params))


def test_check_task_runs_the_whole_suite():
    check_task(lambda: PendulumSwingUp(horizon=40))


def test_registered_through_its_entry_point():
    assert "pendulum-swingup" in tasks.available()
    assert isinstance(tasks.get("pendulum-swingup", horizon=10), PendulumSwingUp)


def test_small_oscillations_have_the_period_2pi_sqrt_l_over_g():
    task = PendulumSwingUp(horizon=6000, dt=0.001, damping=0.0, start_angle=math.pi - 0.02)
    ep = task.evaluate(np.zeros(4))  # the zero controller applies no torque
    assert np.all(ep.info["torque"] == 0.0)
    x = ep.info["angle"] - math.pi
    up = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0)) * task.dt  # upward zero crossings
    period = np.diff(up).mean()
    assert period == pytest.approx(2 * math.pi * math.sqrt(task.length / task.gravity), rel=2e-3)


def test_energy_is_conserved_without_damping_or_torque():
    task = PendulumSwingUp(horizon=1000, dt=0.005, damping=0.0, start_angle=0.5)
    q = task.evaluate(np.zeros(4)).info["angle"]
    w = np.gradient(q, task.dt)
    m, l, g = task.mass, task.length, task.gravity
    energy = 0.5 * m * l * l * w**2 + m * g * l * np.cos(q)
    assert np.ptp(energy[5:-5]) < 0.01 * m * g * l  # symplectic Euler: bounded error


def test_torque_is_limited_and_a_pumping_controller_swings_up():
    task = PendulumSwingUp(horizon=500)
    # energy pumping: torque along the angular velocity
    ep = task.evaluate([0.0, 0.0, 50.0, 0.1])
    assert np.abs(ep.info["torque"]).max() <= task.max_torque
    hang = task.evaluate(np.zeros(4))  # the zero controller stays down: R_ex = -T
    assert hang.r_ex == pytest.approx(-task.horizon)
    assert np.cos(ep.info["angle"]).max() > 0.99  # the pumping one reaches the top
    assert ep.r_ex > hang.r_ex


def test_bad_parameters():
    with pytest.raises(ValueError, match="horizon"):
        PendulumSwingUp(horizon=0)
    with pytest.raises(ValueError, match="dt"):
        PendulumSwingUp(dt=-1.0)
    with pytest.raises(TypeError, match="max_torque"):
        PendulumSwingUp(max_torque="strong")
