"""Tests of :mod:`tripod.control.compensating_batch`: the compiled batch of the compensating law equals the
Python controller, plant by plant, each at its own control step."""

from __future__ import annotations

import numpy as np
import pytest

from tripod.control import CompensatingController
from tripod.control.compensating_batch import BatchCompensatingController
from tripod.model import compiled as cm
from tripod.parameters import Parameters
from tripod.trajectories import PackagingParabola

pytestmark = pytest.mark.skipif(cm.extension() is None,
                                reason=f"compiled plant not built: {cm.unavailable_reason()}")
MOVE = PackagingParabola.from_params(Parameters())


@pytest.mark.parametrize("hold", [True, "commanded", False])
@pytest.mark.parametrize("control_dt", [0.01, 0.001])
def test_batch_equals_the_python_controller(hold, control_dt):
    """64 plants at random steps, readings 1 mm / 10 mm/s off the programme: voltages within
    1e-11 V of CompensatingController("reduced") (both compute the same formulas in double
    precision; measured ~1e-14 V on values up to 24 V), servo targets identical."""
    py = CompensatingController("reduced", control_dt=control_dt, hold_compensation=hold)
    py.reset(MOVE)
    bc = BatchCompensatingController(MOVE, control_dt=control_dt, hold_compensation=hold)
    rng = np.random.default_rng(0)
    k = rng.integers(0, bc.n_steps + 1, 64)
    l = py._grid.l[k] + rng.normal(0.0, 1e-3, (64, 3))
    dl = py._grid.dl[k] + rng.normal(0.0, 1e-2, (64, 3))
    u, targets, ok = bc(k, l, dl)
    assert ok.all()
    for i in range(64):
        cmd = py(k[i] * control_dt, l[i], dl[i])
        np.testing.assert_allclose(u[i], cmd.voltages, rtol=0, atol=1e-11)
        np.testing.assert_array_equal(targets[i], cmd.servo_targets)


def test_readings_without_a_pose_are_flagged():
    """Lengths whose spheres do not meet below the base (every leg 0.1 m, shorter than the base's
    half-width 0.3 m: the Python controller raises WorkspaceError there) give ok = False for
    that plant only."""
    bc = BatchCompensatingController(MOVE, control_dt=0.01)
    l = np.vstack([bc._grid[5, :3], [0.1, 0.1, 0.1]])
    _, _, ok = bc(np.array([5, 5]), l, np.zeros((2, 3)))
    assert ok.tolist() == [True, False]


def test_steps_beyond_the_move_hold_its_end():
    """A step past the last one is the last one (the programme holds its end)."""
    bc = BatchCompensatingController(MOVE, control_dt=0.01)
    l = np.tile(bc._grid[-1, :3], (2, 1))
    u, _, _ = bc(np.array([bc.n_steps, bc.n_steps + 40]), l, np.zeros((2, 3)))
    np.testing.assert_array_equal(u[0], u[1])
