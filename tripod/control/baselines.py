"""Baseline controllers: independent-joint PD in volts, and the open-loop feed-forward of (21).

* :class:`PDController` -- u_i = k_p (l_i^pr - l_i) + k_d (l'_i^pr - l'_i); servo targets = the
  programmed angles.
* :class:`FeedforwardController` -- open loop: (21) with the model's inverse dynamics along the
  programmed motion, u_i = (F_i^ff(t) + s l'^pr_i) / r; it ignores the measurements.

Units SI: m, m/s, N, V, rad.
"""

from __future__ import annotations

import math

import numpy as np

from tripod.control.base import Command, ReferenceController
from tripod.exceptions import ParameterError
from tripod.model.robot import VARIANTS, Tripod
from tripod.model.servo import ServoModel
from tripod.parameters import Parameters
from tripod.trajectories import Trajectory
from tripod.trajectories.dynamics_along import inverse_dynamics_along
from tripod.trajectories.reference import ReferenceSamples

__all__ = ["PDController", "FeedforwardController", "PD_DEFAULT_KP", "PD_DEFAULT_KD"]

#: Default proportional gain of :class:`PDController`, V/m: 24 V at 6 mm of error.
PD_DEFAULT_KP = 4000.0
#: Default derivative gain of :class:`PDController`, V s/m.
PD_DEFAULT_KD = 20.0


class PDController(ReferenceController):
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


class FeedforwardController(ReferenceController):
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

    def _tabulate(self, trajectory: Trajectory, ref: ReferenceSamples) -> np.ndarray:
        u = inverse_dynamics_along(self.model, trajectory, ref.t, check=False).efforts
        volts = (u[:, :3] + self.params.s * ref.dl) / self.params.r
        torques = (u[:, 3:6] if self.variant == "full" else
                   inverse_dynamics_along(self._full, trajectory, ref.t, check=False).servo_torques)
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
