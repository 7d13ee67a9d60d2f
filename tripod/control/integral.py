"""The compensating law with integral action: :class:`IntegralCompensatingController`.

(20) gains an integral of the length error, l''_cmd = l''_pr + b1 e' + b2 e + b0 z with
e = l_pr - l and z = integral of e, so that a constant force the model does not know (a payload
other than the assumed 2 kg, a friction mismatch) leaves no static error: the error dynamics
e''' + b1 e'' + b2 e' + b0 e = d'/m are of third order (computed-torque PID, Spong, Hutchinson
and Vidyasagar, *Robot Modeling and Control*, Wiley 2006, section 8.4; Khalil, *Nonlinear
Systems*, 3rd ed., section 12.3 on integral action). The gains are set by a triple pole at
-omega: b1 = 3 omega, b2 = 3 omega^2, b0 = omega^3.

Anti-windup by conditional integration (Astrom and Hagglund, *Advanced PID Control*, ISA 2006,
section 3.5): a leg's integrator holds while its commanded voltage is beyond +-u_max and its
error would drive it further. The integral is updated once per control period with the error
measured at the period's start (z_k = z_{k-1} + T e_k); the hold discretisation of (20) is the
compensating controller's (``hold_compensation``): the integral term is a programmed-like
offset, not predicted over the period, so the gains do not depend on ``control_dt`` (to O(T)).
Units SI.
"""

from __future__ import annotations

import math

import numpy as np

from tripod.control.compensating import CompensatingController
from tripod.exceptions import ParameterError
from tripod.parameters import Parameters
from tripod.trajectories import Trajectory
from tripod.trajectories.reference import ReferenceSamples

__all__ = ["IntegralCompensatingController", "triple_pole_gains"]


def triple_pole_gains(omega: float) -> tuple[float, float, float]:
    """(b1, b2, b0) = (3 omega, 3 omega^2, omega^3) of a triple pole at -omega (rad/s).

    Raises:
        ParameterError: omega not finite and > 0.
    """
    if not (isinstance(omega, (int, float)) and math.isfinite(omega) and omega > 0.0):
        raise ParameterError(f"omega must be a finite pole frequency > 0 rad/s, got {omega!r}")
    w = float(omega)
    return 3.0 * w, 3.0 * w * w, w ** 3


class IntegralCompensatingController(CompensatingController):
    """(19)-(21) with integral action in (20) and conditional-integration anti-windup.

    Args:
        model_variant: ``"reduced"`` (default) or ``"full"``, as for
            :class:`~tripod.control.CompensatingController`.
        params: The parameters the controller assumes (nominal when ``None``).
        omega: Triple-pole frequency, rad/s, giving b1, b2, b0 (:func:`triple_pole_gains`);
            ignored for the gains given explicitly.
        b1, b2, b0: Explicit gains, 1/s, 1/s^2, 1/s^3 (each >= 0).
        integral_limit: Bound on |z| per leg, m s (the integrator's state; ``inf``: none). A
            bound, not a clamp of an input: z stops growing there.
        control_dt, hold_compensation, servo, servo_feedforward, name: As for
            :class:`~tripod.control.CompensatingController`.

    Attributes:
        z: The integral of the length error per leg, (3,) m s (zero after :meth:`reset`).
    """

    def __init__(self, model_variant: str = "reduced", params: Parameters | None = None, *,
                 omega: float = 20.0, b1: float | None = None, b2: float | None = None,
                 b0: float | None = None, integral_limit: float = math.inf,
                 control_dt: float = 1e-3, hold_compensation: bool | str = True,
                 servo=None, servo_feedforward: str | None = None, name: str | None = None):
        g1, g2, g0 = triple_pole_gains(omega)
        b1 = g1 if b1 is None else b1
        b2 = g2 if b2 is None else b2
        b0 = g0 if b0 is None else b0
        super().__init__(model_variant, params, b1, b2, control_dt=control_dt,
                         hold_compensation=hold_compensation, servo=servo,
                         servo_feedforward=servo_feedforward,
                         name=name or "integral")
        for nm, val in (("b0", b0), ("integral_limit", integral_limit)):
            if not (isinstance(val, (int, float)) and not math.isnan(val) and val >= 0.0):
                raise ParameterError(f"{nm} must be >= 0, got {val!r}")
        if not math.isfinite(b0):
            raise ParameterError(f"b0 must be finite, got {b0!r}")
        self.omega = float(omega)
        self.b0 = float(b0)
        self.integral_limit = float(integral_limit)
        self.z = np.zeros(3)

    def reset(self, trajectory: Trajectory) -> None:
        """Prepare for an episode along ``trajectory``; the integral starts at zero."""
        super().reset(trajectory)
        self.z = np.zeros(3)

    def _acceleration_offset(self, ref: ReferenceSamples) -> np.ndarray:
        return self.b0 * self.z

    def _update(self, u: np.ndarray) -> None:
        ref, l, _ = self._last
        e = ref.l[0] - l
        u_max = self.params.u_max
        winding = ((u > u_max) & (e > 0.0)) | ((u < -u_max) & (e < 0.0))
        z = np.where(winding, self.z, self.z + self.control_dt * e)
        self.z = np.clip(z, -self.integral_limit, self.integral_limit)

    def __repr__(self) -> str:
        return (f"IntegralCompensatingController(model_variant={self.variant!r}, b1={self.b1}, "
                f"b2={self.b2}, b0={self.b0}, hold_compensation={self.hold_compensation})")
