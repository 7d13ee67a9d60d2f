"""Why a plant stopped: :class:`PlantEvent`, and the one constructor of each kind.

Both plant backends (the Python reference and the compiled one) build their events here, so that
an event has the same kind, time, numbers and message whichever backend detected it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["PlantEvent", "EVENT_KINDS", "SERVO_NAMES", "end_stop", "servo_range", "constraint",
           "non_finite", "singular", "from_code"]

#: The kinds of :class:`PlantEvent`; the compiled plant reports kind k as the code k + 1.
EVENT_KINDS = ("end_stop", "servo_range", "constraint", "non_finite", "singular", "controller_error")
#: Names of the servos 1..3.
SERVO_NAMES = ("psi", "alpha", "beta")


@dataclass(frozen=True)
class PlantEvent:
    """Why the plant stopped.

    Attributes:
        kind: ``"end_stop"`` (a rod reached its stroke end), ``"servo_range"`` (a gripper angle
            left the servo range), ``"constraint"`` (the loop residual exceeded
            :data:`tripod.sim.plant.CONSTRAINT_EVENT_TOLERANCE`), ``"non_finite"`` (the state
            became NaN/inf), ``"singular"`` (the dynamics became singular) or
            ``"controller_error"`` (the controller raised, recorded by
            :func:`tripod.sim.run_episode` with ``catch_errors=True``).
        t: Time of the event, s (for an end-stop: the crossing time, interpolated in the step).
        index: Leg (1..3) or servo (1..3 = psi, alpha, beta) number, or ``None``.
        value: The offending value (m or rad), or NaN.
        margin: How far beyond the limit, m or rad (NaN when not applicable).
        message: A sentence for humans.
    """

    kind: str
    t: float
    index: int | None
    value: float
    margin: float
    message: str

    def __str__(self) -> str:
        return self.message


def end_stop(t: float, leg: int, length: float, margin: float, l_min: float,
             l_max: float) -> PlantEvent:
    """Leg ``leg`` (1..3) crossed an end of the stroke [l_min, l_max] (m) at time ``t`` (s)."""
    name, bound = ("retracted", l_min) if length < l_min else ("extended", l_max)
    return PlantEvent("end_stop", float(t), leg, float(length), float(margin),
                      f"leg {leg} hit its {name} end-stop ({bound:.3f} m) at t = {t:.4f} s: "
                      f"l = {length:.6f} m, {margin * 1e3:.3f} mm beyond the stroke "
                      f"[{l_min:.3f}, {l_max:.3f}] m")


def servo_range(t: float, servo: int, angle: float, half_range: float) -> PlantEvent:
    """Servo ``servo`` (1..3) left +-half_range (rad) at time ``t``."""
    return PlantEvent("servo_range", float(t), servo, float(angle),
                      float(abs(angle) - half_range),
                      f"servo {SERVO_NAMES[servo - 1]} left its range at t = {t:.4f} s: "
                      f"{math.degrees(angle):.3f} deg")


def constraint(t: float, violation: float, tolerance: float) -> PlantEvent:
    """The loop residual ``violation`` (m) exceeded ``tolerance`` at time ``t``."""
    return PlantEvent("constraint", float(t), None, float(violation),
                      float(violation - tolerance),
                      f"the loop residual {violation:.3e} m exceeds {tolerance:.0e} m at "
                      f"t = {t:.4f} s")


def non_finite(t: float) -> PlantEvent:
    """The state became NaN or infinite in the step that ended at ``t``."""
    nan = float("nan")
    return PlantEvent("non_finite", float(t), None, nan, nan,
                      f"the state became non-finite at t = {t:.4f} s")


def singular(t: float, reason: str) -> PlantEvent:
    """The constrained dynamics had no unique solution in the step from ``t``."""
    nan = float("nan")
    return PlantEvent("singular", float(t), None, nan, nan,
                      f"the dynamics became singular at t = {t:.4f} s: {reason}")


def from_code(code: int, t: float, index: int, value: float, margin: float, *, l_min: float,
              l_max: float, half_range: float, tolerance: float) -> PlantEvent:
    """The event of a compiled plant's code (1..5: ``EVENT_KINDS[code - 1]``) and numbers."""
    kind = EVENT_KINDS[code - 1]
    if kind == "end_stop":
        return end_stop(t, index, value, margin, l_min, l_max)
    if kind == "servo_range":
        return servo_range(t, index, value, half_range)
    if kind == "constraint":
        return constraint(t, value, tolerance)
    if kind == "non_finite":
        return non_finite(t)
    return singular(t, "the constrained dynamics have no unique solution (a Cholesky pivot of "
                       "the mass matrix or of the loops' Schur complement is not positive)")
