"""Tests of :mod:`tripod.control.compensating`: the compensating law (19)-(21) and the closed-loop
acceptance criteria (the packaging move tracked below the paper's 0.05 mm).

The acceptance runs (the packaging move, 3.2 s at 1 kHz on the full plant) are deterministic:
no random input enters a nominal episode, so their bounds are the requirement itself (RMS error
of E < 0.05 mm) or a measured value with a stated margin.
"""

from __future__ import annotations

import numpy as np
import pytest

import tripod
from tripod.control import (
    CompensatingController,
)
from tripod.model import kinematics as kin
from tripod.model.servo import ServoModel
from tripod.parameters import Parameters
from tripod.sim import Plant, run_episode
from tripod.trajectories import GripperReorientation, PackagingParabola
from tripod.trajectories.reference import reference_samples

PARAMS = Parameters()


MOVE = PackagingParabola.from_params(PARAMS)


def test_compensating_full_tracks_packaging_below_0_05_mm(packaging_logs):
    """With the exact (full) model at 1 kHz the RMS error of E is below 0.05 mm (the issue's
    requirement; measured 0.0025 mm) and no limit is touched."""
    log = packaging_logs["comp_full"]
    assert not log.failed
    assert log.rms_error_mm < 0.05
    assert log.max_error_mm < 0.05
    assert log.saturation_count == 0
    assert np.abs(log.u).max() < PARAMS.u_max


def test_loop_constraint_drift_stays_below_the_stated_bound(packaging_logs):
    """The loop residual stays below 1e-11 m over the move (measured 9.2e-13 m; the bound stated
    in docs/tracking.md leaves a factor 10 for other platforms' round-off)."""
    for name, log in packaging_logs.items():
        assert np.nanmax(log.constraint_violation) < 1e-11, name


def test_hold_compensation_is_what_meets_the_requirement(packaging_logs):
    """Evaluating (19)-(21) at the start of the held period instead of its middle leaves an
    error 20x larger (0.052 mm measured), i.e. the requirement would fail: the design choice
    of docs/tracking.md is needed."""
    with_hold = packaging_logs["comp_full"].rms_error_mm
    without = packaging_logs["comp_full_no_hold"].rms_error_mm
    assert without > 10 * with_hold
    assert without > 0.04


def test_reduced_model_controller_tracks_within_0_05_mm(packaging_logs):
    """The paper's reduced model (gripper lumped at M) also tracks below 0.05 mm nominally
    (measured 0.038 mm: the unmodelled gripper dynamics cost 15x the full model's error)."""
    log = packaging_logs["comp_reduced"]
    assert log.rms_error_mm < 0.05
    assert log.rms_error_mm > 5 * packaging_logs["comp_full"].rms_error_mm


def test_gripper_reorientation_is_tracked_with_servo_feedforward():
    """With M fixed and the gripper turning, the full-model controller's servo targets (the
    inverted servo model with the model's torques) keep E within 0.01 mm (measured 0.0004 mm);
    the reduced model has no servo torques, so gravity bends its servos (> 0.1 mm)."""
    move = GripperReorientation(point=(0.0347, 0.0696, 0.95), gripper_start=(0.0, 0.0, 0.0),
                                gripper_end=(0.4, -0.3, 0.8), duration=1.5)
    full = run_episode(Plant(), CompensatingController("full"), move)
    reduced = run_episode(Plant(), CompensatingController("reduced"), move)
    assert full.rms_error_mm < 0.01
    assert reduced.rms_error_mm > 0.1


@pytest.mark.parametrize("variant", ["full", "reduced"])
def test_on_the_programme_the_law_is_the_inverse_dynamics(variant):
    """At the programmed state (l = l_pr, l' = l'_pr) (20) gives l'' = l''_pr, so (19) is the
    model's inverse dynamics along the path and (21) u = (F + s l') / r."""
    ctrl = CompensatingController(variant, hold_compensation=False)
    ctrl.reset(MOVE)
    robot = tripod.Tripod(variant)
    t = 1.234
    ref = reference_samples(PARAMS, MOVE, np.array([t]))
    cmd = ctrl(t, ref.l[0], ref.dl[0])
    s = MOVE.sample(t)
    F = robot.inverse_dynamics(*robot.state_from_point(s.p, s.dp, s.ddp)).F
    np.testing.assert_allclose(ctrl.last_forces, F, rtol=1e-9)
    np.testing.assert_allclose(cmd.voltages, (F + PARAMS.s * ref.dl[0]) / PARAMS.r, rtol=1e-9)


def test_model_state_is_consistent_and_uses_forward_kinematics():
    """Off the programme, the model state has M = FK(l_meas), the measured rates, the
    accelerations (20) and satisfies the constraints' second derivative (J a + gamma = 0)."""
    ctrl = CompensatingController("full", hold_compensation=False)
    ctrl.reset(MOVE)
    t = 2.0
    ref = reference_samples(PARAMS, MOVE, np.array([t]))
    l = ref.l[0] + np.array([1e-3, -2e-3, 0.5e-3])
    dl = ref.dl[0] + np.array([-0.01, 0.02, 0.0])
    q, v, a, dl_used, _, _ = ctrl.model_state(t, l, dl)
    m = ctrl.model
    np.testing.assert_allclose(m.point_M(q), kin.forward_kinematics_lengths(PARAMS, l), atol=1e-14)
    np.testing.assert_allclose(m.lengths(q), l, atol=1e-12)
    np.testing.assert_allclose(m.length_rates(q, v), dl, atol=1e-12)
    np.testing.assert_allclose(dl_used, dl, atol=0)
    ddl_cmd = ref.ddl[0] + PARAMS.b1 * (ref.dl[0] - dl) + PARAMS.b2 * (ref.l[0] - l)
    np.testing.assert_allclose(a[m.rod_index], ddl_cmd, atol=1e-10)
    J, gamma = m.dynamics.jacobian_drift(q, v)
    assert np.abs(J @ a + gamma).max() < 1e-10


def test_servo_targets_deliver_the_reference_torques():
    """The targets invert the servo model: at the programmed angle and rate, the servo's
    torque is the model's servo torque along the programme."""
    ctrl = CompensatingController("full", hold_compensation=False)
    ctrl.reset(MOVE)
    t = 1.0
    ref = reference_samples(PARAMS, MOVE, np.array([t]))
    cmd = ctrl(t, ref.l[0], ref.dl[0])
    robot = tripod.Tripod("full")
    s = MOVE.sample(t)
    T = robot.inverse_dynamics(*robot.state_from_point(s.p, s.dp, s.ddp)).servo_torques
    servo = ServoModel.for_robot(robot)
    np.testing.assert_allclose(servo.torque(cmd.servo_targets, ref.gripper[0], ref.dgripper[0]),
                               T, atol=1e-9)
