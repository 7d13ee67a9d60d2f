"""Tests of :mod:`tripod.trajectories.dynamics_along`: the model's state and inverse dynamics
along a programmed motion, against the one-sample calls of :class:`tripod.Tripod`."""

from __future__ import annotations

import numpy as np
import pytest

from tripod.exceptions import StrokeError
from tripod.trajectories import GripperReorientation, Line, MotionDynamics, PackagingParabola
from tripod.trajectories.dynamics_along import inverse_dynamics_along


@pytest.mark.parametrize("variant", ["full", "reduced"])
def test_inverse_dynamics_along_is_the_per_sample_loop(variant, full, reduced):
    """At each time: (q, v, a) of state_from_point and the efforts and multipliers of
    inverse_dynamics, bit for bit (the same calls); l, ldot are the rod coordinates."""
    robot = full if variant == "full" else reduced
    moves = [PackagingParabola.from_params(robot.params)]
    if variant == "full":
        moves.append(GripperReorientation(point=(0.0347, 0.0696, 0.95), gripper_start=(0, 0, 0),
                                          gripper_end=(0.4, -0.3, 0.8), duration=1.5))
    for move in moves:
        t = move.times(9)
        md = inverse_dynamics_along(robot, move, t)
        assert isinstance(md, MotionDynamics)
        g = move.gripper_many(t)
        for k, tk in enumerate(t):
            s = move.sample(float(tk))
            kw = {} if g is None else {"gripper": s.gripper, "dgripper": s.dgripper,
                                       "ddgripper": s.ddgripper}
            q, v, a = robot.state_from_point(s.p, s.dp, s.ddp, **kw)
            res = robot.inverse_dynamics(q, v, a)
            for got, want in ((md.q[k], q), (md.v[k], v), (md.a[k], a), (md.F[k], res.F),
                              (md.lambda_[k], res.lambda_), (md.l[k], robot.lengths(q)),
                              (md.ldot[k], robot.length_rates(q, v))):
                np.testing.assert_array_equal(got, want)
            if variant == "full":
                np.testing.assert_array_equal(md.servo_torques[k], res.servo_torques)
        if variant == "reduced":
            assert md.servo_torques is None


def test_inverse_dynamics_along_names_the_time_of_a_bad_sample(full):
    """A motion beyond the stroke: the error of state_from_point, with the time, M and the
    trajectory added."""
    move = Line.vertical(start=(0.0347, 0.0696, 0.868), dz=0.4, duration=2.0)
    with pytest.raises(StrokeError) as info:
        inverse_dynamics_along(full, move, move.times(200))
    err = info.value
    assert err.leg == 3 and err.margin > 0
    assert f"(trajectory {move!r} at t = 1.21608 s, M = [0.0347 0.0696 1.1512] m)" in str(err)
    inverse_dynamics_along(full, move, move.times(200)[:100], check=True)  # before it: fine
