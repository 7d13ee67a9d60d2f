"""The env's 3-D view (:class:`tripod.viz.renderer.TripodRenderer`), off-screen (Agg).

Frames have the requested fixed size and dtype; the robot is drawn (a frame with a state differs
from the empty view, and two poses give different frames); a non-finite state keeps the last pose.
"""

from __future__ import annotations

import numpy as np
import pytest

from tripod.parameters import Parameters
from tripod.trajectories import PackagingParabola
from tripod.viz.renderer import TripodRenderer


@pytest.fixture(scope="module")
def path() -> np.ndarray:
    """Points of M along the packaging move, (N, 3) m."""
    traj = PackagingParabola.from_params(Parameters())
    return traj.sample_many(np.linspace(0.0, traj.duration, 41))[0]


def _q(robot, point) -> np.ndarray:
    q, _, _ = robot.state_from_point(np.asarray(point, float), np.zeros(3), np.zeros(3))
    return q


@pytest.mark.parametrize("size", [(160, 120), (320, 240)])
def test_frame_has_fixed_size_and_dtype(full, path, size):
    """A frame is (height, width, 3) uint8, with and without a state, and not blank."""
    w, h = size
    r = TripodRenderer(Parameters(), path, w, h, human=False)
    for frame in (r.draw(None, None, 0.0), r.draw(full, _q(full, path[0]), 0.0)):
        assert frame.shape == (h, w, 3) and frame.dtype == np.uint8
        assert frame.flags["C_CONTIGUOUS"]
        assert frame.std() > 0
    r.close()


def test_robot_is_drawn(full, path):
    """A state adds the legs, M and the gripper to the empty view, and moving M changes the
    frame; the same state at the same time gives the same frame."""
    empty = TripodRenderer(Parameters(), path, 240, 240, human=False).draw(None, None, 0.0)
    r = TripodRenderer(Parameters(), path, 240, 240, human=False)
    start = r.draw(full, _q(full, path[0]), 0.0)
    middle = r.draw(full, _q(full, path[20]), 0.0)
    assert np.count_nonzero(np.any(start != empty, axis=2)) > 500    # pixels of legs and gripper
    assert np.count_nonzero(np.any(middle != start, axis=2)) > 500
    np.testing.assert_array_equal(r.draw(full, _q(full, path[20]), 0.0), middle)


def test_non_finite_state_keeps_last_pose(full, path):
    """A NaN configuration (or none) redraws the last pose instead of failing."""
    r = TripodRenderer(Parameters(), path, 200, 150, human=False)
    q = _q(full, path[10])
    last = r.draw(full, q, 1.0)
    np.testing.assert_array_equal(r.draw(full, np.full_like(q, np.nan), 1.0), last)
    np.testing.assert_array_equal(r.draw(None, None, 1.0), last)


def test_title_shows_time(path):
    """The title states the time, s (two decimals)."""
    r = TripodRenderer(Parameters(), path, 160, 120, human=False)
    r.draw(None, None, 1.234)
    assert r.title.get_text() == "t = 1.23 s"
