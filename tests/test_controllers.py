"""Tests of :mod:`tripod.controllers`: the compensating law (19)-(21), the PD and feed-forward
baselines, and the closed-loop acceptance criteria of issue 4.

The acceptance runs (the packaging move, 3.2 s at 1 kHz on the full plant) are deterministic:
no random input enters a nominal episode, so their bounds are the requirement itself (RMS error
of E < 0.05 mm) or a measured value with a stated margin.
"""

from __future__ import annotations

import numpy as np
import pytest

import tripod
from tripod import kinematics as kin
from tripod.controllers import (
    CompensatingController,
    FeedforwardController,
    PDController,
)
from tripod.exceptions import NonFiniteInputError, ParameterError, StrokeError
from tripod.parameters import Parameters
from tripod.simulation import Controller, Plant, ServoModel, reference_samples, run_episode
from tripod.trajectories import GripperReorientation, PackagingParabola, VerticalLine

PARAMS = Parameters()
MOVE = PackagingParabola.from_params(PARAMS)


@pytest.fixture(scope="module")
def packaging_logs():
    """The four controllers on the packaging move, nominal full plant, 1 kHz (one run each)."""
    out = {}
    for name, ctrl in (("comp_full", CompensatingController("full")),
                       ("comp_reduced", CompensatingController("reduced")),
                       ("feedforward", FeedforwardController()),
                       ("comp_full_no_hold", CompensatingController("full",
                                                                    hold_compensation=False))):
        out[name] = run_episode(Plant(), ctrl, MOVE)
    return out


# ------------------------------------------------------------------------------------------------
# acceptance: the done-when of issue 4
# ------------------------------------------------------------------------------------------------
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


def test_feedforward_with_the_exact_model_reproduces_the_plant(packaging_logs):
    """Open loop with the plant's own model tracks to < 1e-4 mm (measured 5e-6 mm): the plant's
    physics (21), friction and servo model are exactly what the model inverts."""
    assert packaging_logs["feedforward"].rms_error_mm < 1e-4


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


# ------------------------------------------------------------------------------------------------
# the law itself
# ------------------------------------------------------------------------------------------------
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


def test_off_grid_time_is_evaluated_directly():
    """A call between control instants evaluates the trajectory instead of the table."""
    pd = PDController()
    pd.reset(MOVE)
    t = 1.0003
    ref = reference_samples(PARAMS, MOVE, np.array([t]))
    np.testing.assert_allclose(pd(t, ref.l[0], ref.dl[0]).voltages, 0.0, atol=1e-12)


# ------------------------------------------------------------------------------------------------
# refusals
# ------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("make", [lambda: CompensatingController("full"), PDController,
                                  FeedforwardController])
def test_nan_measurement_is_refused(make):
    """A NaN reading raises NonFiniteInputError naming it, for every controller."""
    c = make()
    assert isinstance(c, Controller)
    c.reset(MOVE)
    with pytest.raises(NonFiniteInputError, match="l_meas"):
        c(0.0, [np.nan, 1.0, 1.0], np.zeros(3))
    with pytest.raises(NonFiniteInputError, match="dl_meas"):
        c(0.0, np.full(3, 0.95), [0.0, np.nan, 0.0])


def test_call_before_reset_and_bad_arguments_are_refused():
    """No trajectory yet, unknown variant, negative gain, 'model' servo ff on the reduced model."""
    with pytest.raises(ParameterError, match="reset"):
        PDController()(0.0, np.full(3, 0.95), np.zeros(3))
    with pytest.raises(ParameterError, match="model_variant"):
        CompensatingController("half")
    with pytest.raises(ParameterError, match="b1"):
        CompensatingController("full", b1=-1.0)
    for ff in ("model", "reference"):
        with pytest.raises(ParameterError, match="servo_feedforward"):
            CompensatingController("reduced", servo_feedforward=ff)
    with pytest.raises(ParameterError, match="trajectory"):
        PDController().reset("packaging")


def test_trajectory_beyond_the_stroke_is_refused_at_reset():
    """reset() validates the programme at every control time: StrokeError with the time."""
    with pytest.raises(StrokeError, match=r"stroke.*t = "):
        CompensatingController("full").reset(VerticalLine(start=(0.0, 0.05, 1.0), dz=0.3,
                                                          duration=1.0))
