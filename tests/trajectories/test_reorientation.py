"""Tests of :mod:`tripod.trajectories.reorientation`: M fixed, the gripper angles move."""

from __future__ import annotations

import numpy as np
import pytest
from trajectory_support import CATALOGUE, P_START

from tripod.exceptions import NonFiniteInputError, ParameterError
from tripod.trajectories import GripperReorientation


def test_gripper_reorientation_keeps_m_fixed():
    """GripperReorientation: M and its derivatives fixed at the point; angles go g0 -> g1."""
    traj = CATALOGUE["gripper_reorientation"][0]()
    t = traj.times(51)
    p, dp, ddp = traj.sample_many(t)
    assert np.all(p == np.array([0.0347, 0.0696, 0.95])) and np.all(dp == 0) and np.all(ddp == 0)
    g, dg, _ = traj.gripper_many(t)
    np.testing.assert_array_equal(g[0], [0.0, 0.0, 0.0])
    np.testing.assert_allclose(g[-1], [0.4, -0.3, 0.8], atol=1e-15)
    frac = g / np.array([0.4, -0.3, 0.8])
    np.testing.assert_allclose(frac - frac[:, :1], 0.0, atol=1e-14)  # one common law
    assert np.all(np.diff(frac[:, 0]) >= 0)
    assert np.max(np.abs(dg[:, 2])) == pytest.approx(2 * 0.8 / 1.5, rel=1e-3)


# ------------------------------------------------------------------------------------------------
# bad inputs
# ------------------------------------------------------------------------------------------------
NAN = float("nan")
BAD = [
    # (constructor, exception, parameter named in the message)
    (lambda: GripperReorientation(point=P_START, gripper_start=(0.1, 0, 0),
                                  gripper_end=(0.1, 0, 0), duration=1.0),
     ParameterError, "gripper_end"),
    (lambda: GripperReorientation(point=P_START, gripper_start=(0, 0, 0),
                                  gripper_end=(0.1, 0, 0), duration=0.0),
     ParameterError, "duration"),
    (lambda: GripperReorientation(point=(NAN, 0, 1), gripper_start=(0, 0, 0),
                                  gripper_end=(0.1, 0, 0), duration=1.0),
     NonFiniteInputError, "point"),
]


@pytest.mark.parametrize("make, exc, name", BAD, ids=[f"{i}-{b[2]}" for i, b in enumerate(BAD)])
def test_bad_inputs_raise_errors_naming_the_parameter(make, exc, name):
    """NaN, non-positive durations, zero-length paths, wrong derivatives: errors name the input."""
    with pytest.raises(exc, match=name):
        make()
