"""Tests of :mod:`tripod.control.baselines`: the PD law and the open-loop feed-forward (21)."""

from __future__ import annotations

import numpy as np

import tripod
from tripod.control import (
    FeedforwardController,
    PDController,
)
from tripod.parameters import Parameters
from tripod.trajectories import PackagingParabola
from tripod.trajectories.reference import reference_samples

PARAMS = Parameters()


MOVE = PackagingParabola.from_params(PARAMS)


def test_feedforward_with_the_exact_model_reproduces_the_plant(packaging_logs):
    """Open loop with the plant's own model tracks to < 1e-4 mm (measured 5e-6 mm): the plant's
    physics (21), friction and servo model are exactly what the model inverts."""
    assert packaging_logs["feedforward"].rms_error_mm < 1e-4


def test_pd_is_the_stated_law():
    """PD: u = kp (l_pr - l) + kd (l'_pr - l'); targets = programmed angles."""
    pd = PDController(kp=1000.0, kd=5.0)
    pd.reset(MOVE)
    ref = reference_samples(PARAMS, MOVE, np.array([0.5]))
    e, de = np.array([1e-3, 0.0, -2e-3]), np.array([0.0, 0.01, 0.0])
    cmd = pd(0.5, ref.l[0] - e, ref.dl[0] - de)
    np.testing.assert_allclose(cmd.voltages, 1000.0 * e + 5.0 * de, atol=1e-12)
    np.testing.assert_allclose(cmd.servo_targets, ref.gripper[0], atol=0)


def test_feedforward_ignores_the_measurements():
    """The open-loop command depends on t only, and is (21) at mid-period."""
    ff = FeedforwardController()
    ff.reset(MOVE)
    a = ff(0.7, np.full(3, 0.9), np.zeros(3))
    b = ff(0.7, np.full(3, 1.0), np.ones(3))
    np.testing.assert_array_equal(a.voltages, b.voltages)
    s = MOVE.sample(0.7005)
    robot = tripod.Tripod("full")
    F = robot.inverse_dynamics(*robot.state_from_point(s.p, s.dp, s.ddp)).F
    dl = robot.length_rates(*robot.state_from_point(s.p, s.dp, s.ddp)[:2])
    np.testing.assert_allclose(a.voltages, (F + PARAMS.s * dl) / PARAMS.r, rtol=1e-9)
