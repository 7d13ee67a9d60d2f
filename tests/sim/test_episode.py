"""Tests of :mod:`tripod.sim.episode`: the episode runner and its log, and its refusals."""

from __future__ import annotations

import numpy as np
import pytest

from tripod.control import Command, Controller, PDController
from tripod.exceptions import (
    NonFiniteInputError,
    ParameterError,
    StrokeError,
    WorkspaceError,
)
from tripod.sim import run_episode
from tripod.trajectories import Line
from tripod.trajectories.reference import check_trajectory

P0 = np.array([0.0347, 0.0696, 0.868])  # start of the packaging move, m


def test_run_episode_logs_every_period(plant, short_move):
    """N = duration / control_dt + 1 rows, the right times, finite logs and no event."""
    log = run_episode(plant, PDController(), short_move)
    assert log.t.shape == (501,) and log.t[-1] == pytest.approx(0.5)
    for name in ("p_E", "p_E_ref", "l", "l_ref", "F", "u", "servo"):
        arr = getattr(log, name)
        assert arr.shape == (501, 3) and np.isfinite(arr).all(), name
    assert not log.failed
    assert plant.steps == 500
    np.testing.assert_allclose(log.l[0], log.l_ref[0], atol=1e-14)  # starts on the programme


def test_trajectory_beyond_the_workspace_is_refused_before_running(plant):
    """A move that leaves the stroke raises StrokeError naming the leg and the time; the plant
    is not stepped."""
    deep = Line.vertical(start=(0.0, 0.05, 1.0), dz=0.3, duration=1.0)
    plant.reset(plant.robot.inverse_kinematics(P0), np.zeros(plant.robot.model.nv))
    with pytest.raises(StrokeError, match=r"leg \d.*t = "):
        run_episode(plant, PDController(), deep)
    assert plant.steps == 0
    with pytest.raises(WorkspaceError):
        check_trajectory(plant.params, deep)


def test_control_period_must_fit(plant, short_move):
    """A control period that is not a multiple of dt is refused."""
    with pytest.raises(ParameterError, match="multiple"):
        run_episode(plant, PDController(), short_move, control_dt=1.5e-3)


class _NaNController:
    """A broken controller: NaN voltages after 0.1 s."""

    def reset(self, trajectory):
        """Nothing to prepare."""

    def __call__(self, t, l_meas, dl_meas):
        """Zero volts, then NaN."""
        return Command(np.full(3, np.nan) if t > 0.1 else np.zeros(3))


def test_nan_command_is_refused_by_the_runner(plant, short_move):
    """run_episode propagates the plant's NonFiniteInputError for a NaN voltage."""
    assert isinstance(_NaNController(), Controller)
    with pytest.raises(NonFiniteInputError, match="voltages"):
        run_episode(plant, _NaNController(), short_move)


class _FailingController:
    """A controller whose model gives up after 0.1 s."""

    def reset(self, trajectory):
        """Nothing to prepare."""

    def __call__(self, t, l_meas, dl_meas):
        """Zero volts, then a WorkspaceError."""
        if t > 0.1:
            raise WorkspaceError("no pose for these lengths")
        return Command(np.zeros(3))


def test_controller_error_is_recorded_when_asked(plant, short_move):
    """With catch_errors, a controller's TripodError ends the log with a controller_error
    event at that time; without, it propagates."""
    log = run_episode(plant, _FailingController(), short_move, catch_errors=True)
    assert log.failed and log.events[0].kind == "controller_error"
    assert log.t[-1] == pytest.approx(0.101) and "no pose" in log.events[0].message
    with pytest.raises(WorkspaceError):
        run_episode(plant, _FailingController(), short_move)


def test_mismatched_control_period_warns(plant, short_move):
    """A controller built for 1 ms but run at 10 ms draws a RuntimeWarning naming the fix."""
    move = Line.point_to_point(start=P0, end=P0 + np.array([0.01, 0.0, 0.0]), duration=0.2)
    with pytest.warns(RuntimeWarning, match="control_dt=0.01"):
        run_episode(plant, PDController(), move, control_dt=0.01)
