"""Why a plant stopped: :class:`PlantEvent`."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["PlantEvent", "EVENT_KINDS"]

#: The kinds of :class:`PlantEvent`, in the order of their integer codes.
EVENT_KINDS = ("end_stop", "servo_range", "constraint", "non_finite", "singular", "controller_error")


@dataclass(frozen=True)
class PlantEvent:
    """Why the plant stopped.

    Attributes:
        kind: ``"end_stop"`` (a rod reached its stroke end), ``"servo_range"`` (a gripper angle
            left the servo range), ``"constraint"`` (the loop residual exceeded
            :data:`tripod.sim.plant.CONSTRAINT_EVENT_TOLERANCE`), ``"non_finite"`` (the state became NaN/inf),
            ``"singular"`` (the dynamics became singular) or ``"controller_error"`` (the
            controller raised, recorded by :func:`tripod.sim.run_episode` with ``catch_errors=True``).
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
