"""The gripper servo model: an internal PD position loop driving a torque- and speed-limited motor.

The plant integrates it (:class:`tripod.sim.Plant`) and the controllers invert it for their servo
targets (:meth:`ServoModel.target_for`), so it lives with the mechanism, below both. SI units:
rad, rad/s, N m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from tripod.model.robot import Tripod

__all__ = ["ServoModel"]


@dataclass(frozen=True)
class ServoModel:
    """Gripper servo: an internal PD position loop driving a torque- and speed-limited motor.

    duty d = clip((target - angle) / band - kd * rate, -1, 1) (the loop), then the motor's
    torque-speed line, as for the rods (21): T = stall (d - rate / no_load_speed), limited to
    |T| <= stall (current limit). So |T| <= 3.5 N m always, and the servo cannot drive its joint
    faster than 2.8 rad/s. Inverting it gives the target that produces a torque T at a rate w:
    target = angle + band (T / stall + w / no_load_speed + kd w) (:meth:`target_for`).

    Attributes:
        stall_torque: Stall (and current-limit) torque, N m (``Parameters.servo_torque``).
        no_load_speed: No-load speed, rad/s (``Parameters.servo_speed``).
        band: Proportional band, rad: the position error that saturates the duty (1 deg).
        kd: Rate gain of each servo (psi, alpha, beta), s, tuned by :meth:`for_robot` for
            critical damping at the nominal gripper inertia.
        half_range: Half the servo range, rad (the angle limit, +-90 deg).
    """

    stall_torque: float = 3.5
    no_load_speed: float = 2.8
    band: float = math.radians(1.0)
    kd: tuple[float, float, float] = (0.0, 0.0, 0.0)
    half_range: float = math.pi / 2

    @classmethod
    def for_robot(cls, robot: Tripod, *, band: float = math.radians(1.0)) -> ServoModel:
        """Servos rated as ``robot.params`` and tuned to the nominal gripper inertia.

        The rate gain kd_j gives a critically damped loop for the inertia M_jj of the servo's
        joint at the start of the packaging move: stall (kd_j + 1/no_load) = 2 sqrt(K M_jj),
        K = stall / band (kd_j = 0 when the motor's own back-EMF already damps critically).
        """
        p = robot.params
        kd = (0.0, 0.0, 0.0)
        if robot.variant == "full":
            q = robot.inverse_kinematics((p.x0, p.y0, p.z0))
            Mq = pin.crba(robot.model, robot.model.createData(), q)
            stiffness = p.servo_torque / band
            kd = tuple(max(0.0, 2.0 * math.sqrt(stiffness * Mq[j, j]) / p.servo_torque
                           - 1.0 / p.servo_speed) for j in robot.servo_index)
        return cls(p.servo_torque, p.servo_speed, band, kd, p.servo_range / 2)

    def torque(self, target: np.ndarray, angle: np.ndarray, rate: np.ndarray) -> np.ndarray:
        """Servo torques (3,), N m, for targets, angles (rad) and rates (rad/s)."""
        duty = np.minimum(np.maximum((target - angle) / self.band - self._kd * rate, -1.0), 1.0)
        T = self.stall_torque * (duty - rate / self.no_load_speed)
        return np.minimum(np.maximum(T, -self.stall_torque), self.stall_torque)

    @property
    def _kd(self) -> np.ndarray:
        return np.asarray(self.kd)

    def target_for(self, angle, rate, torque=None) -> np.ndarray:
        """The target (rad) at which the servo gives ``torque`` (N m, 0 if None) at ``angle``
        (rad) and ``rate`` (rad/s), when that lies inside the duty and current limits."""
        angle = np.asarray(angle, dtype=float)
        rate = np.asarray(rate, dtype=float)
        duty = rate / self.no_load_speed + np.asarray(self.kd) * rate
        if torque is not None:
            duty = duty + np.asarray(torque, dtype=float) / self.stall_torque
        return angle + self.band * duty
