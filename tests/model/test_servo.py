"""Tests of :mod:`tripod.model.servo`: the servo's torque and speed limits and its inverse."""

from __future__ import annotations

import numpy as np

import tripod
from tripod.model.servo import ServoModel


def test_servo_model_limits_and_inverse():
    """|T| <= stall torque; no drive beyond the no-load speed; target_for inverts torque()."""
    servo = ServoModel.for_robot(tripod.Tripod("full"))
    assert servo.stall_torque == 3.5 and servo.no_load_speed == 2.8
    assert all(k > 0 for k in servo.kd)
    rng = np.random.default_rng(4)
    ang, rate = rng.uniform(-1, 1, 3), rng.uniform(-2, 2, 3)
    T = servo.torque(ang + rng.uniform(-1, 1, 3), ang, rate)
    assert np.all(np.abs(T) <= servo.stall_torque)
    # full positive duty at the no-load speed gives no torque: it cannot go faster
    w = np.full(3, servo.no_load_speed)
    assert np.all(servo.torque(np.full(3, 1.0), np.zeros(3), w) <= 1e-12)
    # inverse: the target for a torque inside the limits gives that torque
    T_want = np.array([0.5, -1.0, 0.2])
    rate = np.array([0.1, -0.2, 0.05])
    np.testing.assert_allclose(servo.torque(servo.target_for(ang, rate, T_want), ang, rate),
                               T_want, atol=1e-12)
