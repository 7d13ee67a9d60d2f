"""The paper's compensating (computed-torque) controller (19)-(21).

From the *measured* lengths and rates only, its own model gives M by forward kinematics and dM/dt
by the inverse velocity map; the commanded length accelerations (20)

    l''_i = l''_i^pr + b_i1 (l'_i^pr - l'_i) + b_i2 (l_i^pr - l_i)

become the acceleration of M by the inverse acceleration map
(:func:`tripod.model.kinematics.point_acceleration`), and that motion of M (with the gripper angles
of the programme, or the world orientation) is expanded into a consistent (q, v, a) of the model
(:meth:`tripod.Tripod.state_from_point`). Its inverse dynamics (reduced or full model) gives the
forces F^pr (19), friction included, and (21) the voltages u_i = (F_i^pr + s l'_i) / r. The servo
targets invert the servo model (:meth:`tripod.model.servo.ServoModel.target_for`) for the
programmed angles, rates and (full model) the model's servo torques. Units SI: m, m/s, N, V, rad.
"""

from __future__ import annotations

import math

import numpy as np

from tripod.control.base import Command, ReferenceController
from tripod.exceptions import ParameterError
from tripod.model import kinematics as kin
from tripod.model.robot import VARIANTS, Tripod
from tripod.model.servo import ServoModel
from tripod.parameters import Parameters
from tripod.trajectories import Trajectory
from tripod.trajectories.dynamics_along import inverse_dynamics_along
from tripod.trajectories.reference import ReferenceSamples

__all__ = ["CompensatingController", "SERVO_FEEDFORWARD"]

#: Servo-target policies of :class:`CompensatingController`.
SERVO_FEEDFORWARD = ("reference", "model", "none")


class CompensatingController(ReferenceController):
    """The compensating algorithm (19)-(21) of the paper.

    Args:
        model_variant: ``"reduced"`` (the paper's model (8)-(14)) or ``"full"`` for the inverse
            dynamics.
        params: The parameters the controller *assumes* (``Parameters()``, m_w = 2 kg, when
            ``None``).
        b1: Rate gain b_i1 of (20), 1/s (``params.b1`` = 40 when ``None``).
        b2: Position gain b_i2 of (20), 1/s^2 (``params.b2`` = 400 when ``None``).
        control_dt: The control period, s, over which the plant holds the command.
        hold_compensation: Evaluate (19)-(21) at the middle of each hold period from the
            measurement predicted there (:meth:`model_state`) instead of at its start. The
            plant holds u for a period while the back-EMF s l' changes by s l'' T; evaluated
            at the start, (21) is biased by about s l'' T / 2 (0.3 N), worth 0.05 mm of
            tracking error at 1 kHz (``docs/tracking.md``).
        servo: The servo model the targets invert (``ServoModel.for_robot`` of the full model
            with ``params`` when ``None`` -- the same as the plant's default).
        servo_feedforward: Torque feed-forward in the servo targets: ``"reference"`` (default
            for the full model; its inverse dynamics along the programme, free of sensor
            noise), ``"model"`` (the servo torques of this period's inverse dynamics at the
            measured state) -- both need the full model -- or ``"none"`` (rate lead only:
            what the reduced model, which has no gripper, can do; its default).
        name: Label for tables (default ``"compensating-<variant>"``).

    Attributes:
        last_forces: F^pr of the last call, (3,) N.
    """

    def __init__(self, model_variant: str = "reduced", params: Parameters | None = None,
                 b1: float | None = None, b2: float | None = None, *,
                 control_dt: float = 1e-3, hold_compensation: bool = True,
                 servo: ServoModel | None = None, servo_feedforward: str | None = None,
                 name: str | None = None):
        super().__init__(params, control_dt)
        if model_variant not in VARIANTS:
            raise ParameterError(f"model_variant must be one of {VARIANTS}, got {model_variant!r}")
        self.variant = model_variant
        self.b1 = float(self.params.b1 if b1 is None else b1)
        self.b2 = float(self.params.b2 if b2 is None else b2)
        for nm, val in (("b1", self.b1), ("b2", self.b2)):
            if not (math.isfinite(val) and val >= 0.0):
                raise ParameterError(f"{nm} must be finite and >= 0, got {val!r}")
        self.hold_compensation = bool(hold_compensation)
        self._tab_mid = self.hold_compensation
        self.model = Tripod(model_variant, params=self.params)
        if servo_feedforward is None:
            servo_feedforward = "reference" if model_variant == "full" else "none"
        if servo_feedforward not in SERVO_FEEDFORWARD:
            raise ParameterError(
                f"servo_feedforward must be one of {SERVO_FEEDFORWARD}, got {servo_feedforward!r}")
        if servo_feedforward != "none" and model_variant != "full":
            raise ParameterError(f"servo_feedforward={servo_feedforward!r} needs the full model "
                                 "(the reduced model has no gripper, hence no servo torques)")
        self.servo_feedforward = servo_feedforward
        self._full = self.model if model_variant == "full" else Tripod("full", params=self.params)
        self.servo = servo if servo is not None else ServoModel.for_robot(self._full)
        self.name = name or f"compensating-{model_variant}"
        self.last_forces = np.zeros(3)

    def _tabulate(self, trajectory: Trajectory, ref: ReferenceSamples) -> np.ndarray | None:
        if self.servo_feedforward != "reference":
            return None
        return inverse_dynamics_along(self._full, trajectory, ref.t, check=False).servo_torques

    def commanded_accelerations(self, ref: ReferenceSamples, l, dl) -> np.ndarray:
        """(20): l''_pr + b1 (l'_pr - l') + b2 (l_pr - l), (3,) m/s^2."""
        return ref.ddl[0] + self.b1 * (ref.dl[0] - dl) + self.b2 * (ref.l[0] - l)

    def model_state(self, t: float, l_meas, dl_meas):
        """The controller's consistent (q, v, a) of its model from the measurements and (20).

        Forward kinematics gives M from the lengths, the inverse velocity map dM/dt from the
        rates, the inverse acceleration map d2M/dt2 from the commanded length accelerations
        (20); the model expands that motion of M (with the programmed gripper angles, or the
        world orientation) into all its coordinates. With ``hold_compensation`` all this is
        done at the middle of the hold period, t + T/2, from the measurement predicted there
        with the acceleration (20) commanded at t: l + l' T/2 + l''_cmd T^2/8, l' + l''_cmd T/2.

        Returns:
            ``(q, v, a, dl, ref, row)``: the model state, the (predicted) rod speeds used in
            (21), m/s, the programmed sample the servo targets use, the feed-forward row.

        Raises:
            NonFiniteInputError: NaN in a measurement.
            WorkspaceError: the lengths have no tripod pose.
            SingularPoseError: the pose is singular.
        """
        l, dl = self._measurements(l_meas, dl_meas)
        ref, mid, row = self._ref(t)
        ddl = self.commanded_accelerations(ref, l, dl)
        if self.hold_compensation:
            h = 0.5 * self.control_dt
            l = l + h * dl + 0.5 * h * h * ddl
            dl = dl + h * ddl
            ref = mid
            ddl = self.commanded_accelerations(ref, l, dl)
        p = kin.forward_kinematics_lengths(self.params, l, check=False)
        dp = kin.point_velocity(self.params, p, dl)
        ddp = kin.point_acceleration(self.params, p, dp, ddl)
        if self.variant == "full" and not self._keeps_orientation:
            q, v, a = self.model.state_from_point(p, dp, ddp, ref.gripper[0], ref.dgripper[0],
                                                  ref.ddgripper[0], check=False)
        else:
            q, v, a = self.model.state_from_point(p, dp, ddp, check=False)
        return q, v, a, dl, ref, row

    def __call__(self, t: float, l_meas, dl_meas) -> Command:
        """Voltages (21) and servo targets at time ``t`` from the measured l (m), dl (m/s).

        Raises:
            NonFiniteInputError: NaN in a measurement.
            WorkspaceError, SingularPoseError: no (regular) pose for the readings.
        """
        q, v, a, dl, ref, row = self.model_state(t, l_meas, dl_meas)
        res = self.model.dynamics.inverse(q, v, a, check=False)  # consistent by construction
        F = res.u[:3]
        self.last_forces = F
        u = (F + self.params.s * dl) / self.params.r
        torque = res.u[3:6] if self.servo_feedforward == "model" else row
        return Command(u, self.servo.target_for(ref.gripper[0], ref.dgripper[0], torque))

    def __repr__(self) -> str:
        return (f"CompensatingController(model_variant={self.variant!r}, b1={self.b1}, "
                f"b2={self.b2}, m_w={self.params.m_w}, servo_feedforward={self.servo_feedforward!r}, "
                f"hold_compensation={self.hold_compensation})")
