"""Controllers of the tripod behind one interface: ``reset(trajectory)``, then
``controller(t, l_meas, dl_meas) -> Command`` (:class:`tripod.simulation.Controller`).

* :class:`CompensatingController` -- the paper's compensating (computed-torque) algorithm
  (19)-(21). From the *measured* lengths and rates only, its own model gives M by forward
  kinematics and dM/dt by the inverse velocity map; the commanded length accelerations (20)

      l''_i = l''_i^pr + b_i1 (l'_i^pr - l'_i) + b_i2 (l_i^pr - l_i)

  become the acceleration of M by the inverse acceleration map
  (:func:`tripod.kinematics.point_acceleration`), and that motion of M (with the gripper angles
  of the programme, or the world orientation) is expanded into a consistent (q, v, a) of the
  model (:meth:`tripod.Tripod.state_from_point`). Its inverse dynamics (reduced or full model)
  gives the forces F^pr (19), friction included, and (21) the voltages
  u_i = (F_i^pr + s l'_i) / r. The servo targets invert the servo model
  (:meth:`tripod.simulation.ServoModel.target_for`) for the programmed angles, rates and (full
  model) the model's servo torques.
* :class:`PDController` -- an independent-joint PD baseline in volts:
  u_i = k_p (l_i^pr - l_i) + k_d (l'_i^pr - l'_i); servo targets = programmed angles.
* :class:`FeedforwardController` -- open loop: (21) with the model's inverse dynamics along the
  programmed motion, u_i = (F_i^ff(t) + s l'^pr_i) / r; it ignores the measurements.

The controllers assume the nominal parameters (``Parameters()``: m_w = 2 kg, xi = 100 N s/m)
unless given others; the plant may differ (SPEC section 6). Units SI: m, m/s, N, V, rad.
"""

from __future__ import annotations

import math

import numpy as np

from . import kinematics as kin
from .exceptions import ParameterError
from .parameters import Parameters
from .robot import VARIANTS, Tripod
from .simulation import Command, ReferenceSamples, ServoModel, reference_samples
from .trajectories import Trajectory

__all__ = [
    "Command",
    "CompensatingController",
    "PDController",
    "FeedforwardController",
    "SERVO_FEEDFORWARD",
    "PD_DEFAULT_KP",
    "PD_DEFAULT_KD",
]

#: Servo-target policies of :class:`CompensatingController`.
SERVO_FEEDFORWARD = ("reference", "model", "none")
#: Default proportional gain of :class:`PDController`, V/m: 24 V at 6 mm of error.
PD_DEFAULT_KP = 4000.0
#: Default derivative gain of :class:`PDController`, V s/m.
PD_DEFAULT_KD = 20.0


#: Trajectories whose reference tables a controller keeps (the benchmark reuses one).
_CACHE_SIZE = 4


class _ReferenceController:
    """Shared plumbing: the programmed motion tabulated at the control times.

    At :meth:`reset` the reference is tabulated at t_k = k control_dt ("grid") and at the middle
    of each hold interval, t_k + control_dt / 2 ("mid", clipped to the duration), with any
    per-controller feed-forward table; the tables are cached per trajectory object. A call at
    a time off the grid evaluates the trajectory directly.
    """

    def __init__(self, params: Parameters | None, control_dt: float):
        if params is not None and not isinstance(params, Parameters):
            raise ParameterError(f"params must be a Parameters, got {type(params).__name__}")
        if not (isinstance(control_dt, (int, float)) and math.isfinite(control_dt)
                and control_dt > 0.0):
            raise ParameterError(f"control_dt must be a period > 0 s, got {control_dt!r}")
        self.params = params if params is not None else Parameters()
        self.control_dt = float(control_dt)
        self.trajectory: Trajectory | None = None
        self._keeps_orientation = True
        self._tab_mid = True  # tabulate the feed-forward at mid-period (else on the grid)
        self._cache: dict[Trajectory, tuple] = {}

    def reset(self, trajectory: Trajectory) -> None:
        """Prepare for an episode along ``trajectory``.

        Raises:
            ParameterError: not a :class:`~tripod.trajectories.Trajectory`.
            WorkspaceError, StrokeError, JointLimitError, SingularPoseError: the programmed
                motion leaves the workspace (checked at every control time).
        """
        if not isinstance(trajectory, Trajectory):
            raise ParameterError(
                f"trajectory must be a tripod Trajectory, got {type(trajectory).__name__}")
        if trajectory not in self._cache:
            T = self.control_dt
            n = math.ceil(trajectory.duration / T - 1e-9)
            times = np.minimum(np.arange(n + 1) * T, trajectory.duration)
            grid = reference_samples(self.params, trajectory, times)  # validates
            mid = reference_samples(self.params, trajectory,
                                    np.minimum(times + T / 2, trajectory.duration), check=False)
            self._keeps_orientation = trajectory.gripper_many(np.zeros(1)) is None
            if len(self._cache) >= _CACHE_SIZE:
                self._cache.pop(next(iter(self._cache)))
            self._cache[trajectory] = (grid, mid, self._tabulate(mid if self._tab_mid else grid))
        self.trajectory = trajectory
        self._keeps_orientation = trajectory.gripper_many(np.zeros(1)) is None
        self._grid, self._mid, self._table = self._cache[trajectory]

    def _tabulate(self, ref: ReferenceSamples) -> np.ndarray | None:
        """Per-controller feed-forward table along ``ref`` (None: nothing)."""
        return None

    def _ref(self, t: float) -> tuple[ReferenceSamples, ReferenceSamples, np.ndarray | None]:
        """(reference at t, reference at t + control_dt / 2, table row) for a control time."""
        if self.trajectory is None:
            raise ParameterError("call reset(trajectory) before the controller")
        t = min(max(float(t), 0.0), self.trajectory.duration)  # hold the end after the move
        k = round(t / self.control_dt)
        if k < self._grid.t.size and abs(self._grid.t[k] - t) < 1e-9:
            row = None if self._table is None else self._table[k]
            return self._grid.at(k), self._mid.at(k), row
        ref = reference_samples(self.params, self.trajectory, np.array([t]), check=False)
        t_mid = min(t + self.control_dt / 2, self.trajectory.duration)
        mid = reference_samples(self.params, self.trajectory, np.array([t_mid]), check=False)
        table = self._tabulate(mid if self._tab_mid else ref)
        return ref, mid, None if table is None else table[0]

    @staticmethod
    def _measurements(l_meas, dl_meas) -> tuple[np.ndarray, np.ndarray]:
        return (kin.as_finite_vector(l_meas, "l_meas", 3),
                kin.as_finite_vector(dl_meas, "dl_meas", 3))


def _inverse_dynamics_table(robot: Tripod, ref: ReferenceSamples, keep: bool) -> np.ndarray:
    """Efforts (N, 3 or 6) of ``robot``'s inverse dynamics along the reference, N and N m."""
    out = np.empty((ref.t.size, robot.dynamics.nu))
    for k in range(ref.t.size):
        if robot.variant == "full" and not keep:
            q, v, a = robot.state_from_point(ref.p[k], ref.dp[k], ref.ddp[k], ref.gripper[k],
                                             ref.dgripper[k], ref.ddgripper[k], check=False)
        else:
            q, v, a = robot.state_from_point(ref.p[k], ref.dp[k], ref.ddp[k], check=False)
        out[k] = robot.dynamics.inverse(q, v, a, check=False).u
    return out


class CompensatingController(_ReferenceController):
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

    def _tabulate(self, ref: ReferenceSamples) -> np.ndarray | None:
        if self.servo_feedforward != "reference":
            return None
        return _inverse_dynamics_table(self._full, ref, self._keeps_orientation)[:, 3:6]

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


class PDController(_ReferenceController):
    """Independent-joint PD in volts on each leg; the servos get the programmed angles.

    u_i = kp (l_i^pr - l_i) + kd (l'_i^pr - l'_i). With the voltage-driven LA36 (F = r u - s l')
    each leg is m l'' + (s + xi + r kd) l' + r kp l = ..., an overdamped loop whose slow pole is
    r kp / (s + xi + r kd) ~ 23 rad/s at the defaults; with no gravity or speed feed-forward it
    lags the programme by about (s l'^pr + F_hold) / (r kp), several mm.

    Args:
        kp: Proportional gain, V/m (default :data:`PD_DEFAULT_KP`).
        kd: Derivative gain, V s/m (default :data:`PD_DEFAULT_KD`).
        params: Geometry for the programmed lengths (``Parameters()`` when ``None``).
        control_dt: Control period, s (for the reference tables).
        name: Label for tables.
    """

    def __init__(self, kp: float = PD_DEFAULT_KP, kd: float = PD_DEFAULT_KD,
                 params: Parameters | None = None, *, control_dt: float = 1e-3,
                 name: str = "pd"):
        super().__init__(params, control_dt)
        self.kp, self.kd = float(kp), float(kd)
        for nm, val in (("kp", self.kp), ("kd", self.kd)):
            if not (math.isfinite(val) and val >= 0.0):
                raise ParameterError(f"{nm} must be finite and >= 0, got {val!r}")
        self.name = name

    def __call__(self, t: float, l_meas, dl_meas) -> Command:
        """Voltages from the length and rate errors; servo targets = programmed angles."""
        l, dl = self._measurements(l_meas, dl_meas)
        ref, _, _ = self._ref(t)
        u = self.kp * (ref.l[0] - l) + self.kd * (ref.dl[0] - dl)
        return Command(u, ref.gripper[0].copy())

    def __repr__(self) -> str:
        return f"PDController(kp={self.kp}, kd={self.kd})"


class FeedforwardController(_ReferenceController):
    """Open-loop (21) along the programme: u = (F^ff + s l'^pr) / r; measurements ignored.

    F^ff and l'^pr are taken at the middle of each hold period (``hold_compensation``), the
    servo targets invert the servo model with the model's servo torques there.

    Args:
        model_variant: Model of the inverse dynamics (``"full"`` default, or ``"reduced"``;
            the servo torques always come from the full model).
        params: Assumed parameters (``Parameters()`` when ``None``).
        control_dt: Control period, s.
        hold_compensation: Evaluate the programme at mid-period (else at the period's start).
        servo: Servo model inverted for the targets (as :class:`CompensatingController`).
        name: Label for tables (``"feedforward"`` for the full model, else
            ``"feedforward-reduced"``).
    """

    def __init__(self, model_variant: str = "full", params: Parameters | None = None, *,
                 control_dt: float = 1e-3, hold_compensation: bool = True,
                 servo: ServoModel | None = None, name: str | None = None):
        super().__init__(params, control_dt)
        if model_variant not in VARIANTS:
            raise ParameterError(f"model_variant must be one of {VARIANTS}, got {model_variant!r}")
        self.variant = model_variant
        self.hold_compensation = bool(hold_compensation)
        self._tab_mid = self.hold_compensation
        self.model = Tripod(model_variant, params=self.params)
        self._full = self.model if model_variant == "full" else Tripod("full", params=self.params)
        self.servo = servo if servo is not None else ServoModel.for_robot(self._full)
        self.name = name or ("feedforward" if model_variant == "full"
                             else f"feedforward-{model_variant}")

    def _tabulate(self, ref: ReferenceSamples) -> np.ndarray:
        u = _inverse_dynamics_table(self.model, ref, self._keeps_orientation)
        volts = (u[:, :3] + self.params.s * ref.dl) / self.params.r
        torques = (u[:, 3:6] if self.variant == "full"
                   else _inverse_dynamics_table(self._full, ref, self._keeps_orientation)[:, 3:6])
        targets = self.servo.target_for(ref.gripper, ref.dgripper, torques)
        return np.concatenate([volts, targets], axis=1)

    def __call__(self, t: float, l_meas, dl_meas) -> Command:
        """(21) with the model's forces along the programme; NaN readings are still refused."""
        self._measurements(l_meas, dl_meas)
        _, _, row = self._ref(t)
        return Command(row[:3].copy(), row[3:6].copy())

    def __repr__(self) -> str:
        return (f"FeedforwardController(model_variant={self.variant!r}, m_w={self.params.m_w}, "
                f"hold_compensation={self.hold_compensation})")
