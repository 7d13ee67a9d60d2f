"""The paper's compensating (computed-torque) controller (19)-(21).

From the *measured* lengths and rates only, its own model gives M by forward kinematics and dM/dt
by the inverse velocity map; the commanded length accelerations (20)

    l''_i = l''_i^pr + b_i1 (l'_i^pr - l'_i) + b_i2 (l_i^pr - l_i)

become the acceleration of M by the inverse acceleration map
(:func:`tripod.model.kinematics.point_acceleration`), and that motion of M (with the gripper angles
of the programme, or the world orientation) is expanded into a consistent (q, v, a) of the model
(:meth:`tripod.Tripod.state_from_point`). Its inverse dynamics (reduced or full model) gives the
forces F^pr, friction included -- the paper's (16)-(18) with (20) substituted, which that inverse
dynamics equals once the paper's typos are corrected (``docs/errata.md``) -- and (21) the
voltages u_i = (F_i^pr + s l'_i) / r. The servo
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

__all__ = ["CompensatingController", "SERVO_FEEDFORWARD", "HOLD_MODES", "hold_mode",
           "held_law"]

#: Servo-target policies of :class:`CompensatingController`.
SERVO_FEEDFORWARD = ("reference", "model", "none")


#: Discretisations of the law over a hold period (``hold_compensation=``).
HOLD_MODES = ("programmed", "commanded", "none")


def hold_mode(value: bool | str) -> str:
    """The :data:`HOLD_MODES` entry of a ``hold_compensation`` argument (``True`` is
    ``"programmed"``, ``False`` is ``"none"``).

    Raises:
        ParameterError: not a bool nor a mode.
    """
    if value is True:
        return "programmed"
    if value is False:
        return "none"
    if value not in HOLD_MODES:
        raise ParameterError(f"hold_compensation must be True, False or one of {HOLD_MODES}, "
                             f"got {value!r}")
    return str(value)


def held_law(grid, mid, l: np.ndarray, dl: np.ndarray, b1: float, b2: float, h: float,
             mode: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(20) over a hold period of 2h: the commanded accelerations and the measurement the law
    is evaluated at, ``(ddl, l_h, dl_h)`` (m/s^2, m, m/s), for one leg or three.

    The plant holds the voltage for the period while the back-EMF s l' of (21) changes, so the
    law is evaluated at mid-period, on the programme there (``mid``) and the measurement
    predicted there. How it is predicted is the discretisation:

    * ``"programmed"`` (default): with the programmed acceleration, l + l' h + l''_pr h^2/2 and
      l' + l''_pr h. The feedback gains stay b1 and b2 (to O(h)), whatever the period.
    * ``"commanded"`` (tripod 0.1, ``tripod/Packaging-v0``): with the acceleration (20)
      commanded at the period's start. Its feedback term enters the back-EMF compensation
      s l'_h / r of (21): an extra stiffness s h b2 in force per metre (at 10 ms, 6.3 kN/m
      against the designed m b2 of about 3.6 kN/m), so the law's gains grow with the period.
    * ``"none"``: at the period's start, from the measurement itself.

    Args:
        grid, mid: The programme at the period's start and middle (``l``, ``dl``, ``ddl``
            attributes, m, m/s, m/s^2, each of the shape of ``l``).
        l, dl: Measured lengths (m) and rates (m/s).
        b1, b2: Gains of (20), 1/s and 1/s^2.
        h: Half the control period, s.
        mode: One of :data:`HOLD_MODES`.
    """
    ddl0 = grid.ddl + b1 * (grid.dl - dl) + b2 * (grid.l - l)
    if mode == "none":
        return ddl0, l, dl
    a = ddl0 if mode == "commanded" else grid.ddl
    l_h = l + h * dl + 0.5 * h * h * a
    dl_h = dl + h * a
    return mid.ddl + b1 * (mid.dl - dl_h) + b2 * (mid.l - l_h), l_h, dl_h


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
        hold_compensation: The discretisation over the hold period (:func:`held_law`):
            ``"programmed"`` (or ``True``, the default) evaluates (19)-(21) at mid-period from
            the measurement predicted with the programmed acceleration, so that the gains do
            not depend on ``control_dt``; ``"commanded"`` predicts with the commanded one
            (tripod 0.1's law, whose gains grow with the period); ``"none"`` (or ``False``)
            evaluates at the period's start. The plant holds u for a period while the
            back-EMF s l' changes by s l'' T; evaluated at the start, (21) is biased by about
            s l'' T / 2 (0.3 N), worth 0.05 mm of tracking error at 1 kHz
            (``docs/tracking.md``).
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
                 control_dt: float = 1e-3, hold_compensation: bool | str = True,
                 servo: ServoModel | None = None, servo_feedforward: str | None = None,
                 name: str | None = None):
        super().__init__(params, control_dt)
        if model_variant not in VARIANTS:
            raise ParameterError(f"model_variant must be one of {VARIANTS}, got {model_variant!r}")
        self.variant = model_variant
        self.b1 = float(self.params.b1 if b1 is None else b1)
        self.b2 = float(self.params.b2 if b2 is None else b2)
        for nm, val in (("b1", self.b1), ("b2", self.b2)):
            if not (math.isfinite(val) and val > 0.0):
                raise ParameterError(f"{nm} must be finite and > 0, got {val!r}")
        self.hold_compensation = hold_mode(hold_compensation)
        self._tab_mid = self.hold_compensation != "none"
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
        world orientation) into all its coordinates. With a hold compensation all this is done
        at the middle of the hold period, t + T/2, from the measurement predicted there
        (:func:`held_law`).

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
        self._last = (ref, l, dl)  # the period's programme and measurement, for _update
        l, dl = self._feedback_state(l, dl)
        ddl, l, dl = held_law(_Rows(ref), _Rows(mid), l, dl, self.b1, self.b2,
                              0.5 * self.control_dt, self.hold_compensation)
        ddl = ddl + self._acceleration_offset(ref)
        if self.hold_compensation != "none":
            ref = mid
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
        res = self._inverse(q, v, a)
        F = res.u[:3]
        self.last_forces = F
        u = (F + self.params.s * dl) / self.params.r
        self._update(u)
        torque = res.u[3:6] if self.servo_feedforward == "model" else row
        return Command(u, self.servo.target_for(ref.gripper[0], ref.dgripper[0], torque))

    # ---- hooks of the leg-space extensions (tripod.control.integral, ...) ----------------------
    def _feedback_state(self, l: np.ndarray, dl: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The lengths (m) and rates (m/s) the law feeds back (the measurement itself here)."""
        return l, dl

    def _acceleration_offset(self, ref: ReferenceSamples) -> np.ndarray | float:
        """An acceleration (3,) m/s^2 added to the commanded (20) (0 here)."""
        return 0.0

    def _inverse(self, q: np.ndarray, v: np.ndarray, a: np.ndarray):
        """The model's inverse dynamics of the commanded motion (``res.u[:3]``: rod forces, N)."""
        return self.model.dynamics.inverse(q, v, a, check=False)  # consistent by construction

    def _update(self, u: np.ndarray) -> None:
        """After each command u (3,) V: update the extension's state from the period's
        programme and measurement ``self._last = (ref, l, dl)`` (nothing here)."""

    def __repr__(self) -> str:
        return (f"CompensatingController(model_variant={self.variant!r}, b1={self.b1}, "
                f"b2={self.b2}, m_w={self.params.m_w}, servo_feedforward={self.servo_feedforward!r}, "
                f"hold_compensation={self.hold_compensation})")


class _Rows:
    """The first row of a :class:`ReferenceSamples` as ``l``, ``dl``, ``ddl`` (3,) arrays."""

    __slots__ = ("l", "dl", "ddl")

    def __init__(self, ref: ReferenceSamples):
        self.l, self.dl, self.ddl = ref.l[0], ref.dl[0], ref.ddl[0]
