"""The gripper re-orientation (motion 10): M held fixed, the gripper angles move rest to rest."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from tripod.exceptions import ParameterError
from tripod.trajectories.base import _MIN_LENGTH, ArrayTriple, Trajectory, _vector3

__all__ = ["GripperReorientation"]


class GripperReorientation(Trajectory):
    """M held at ``point``; the gripper angles move rest-to-rest from one set to another.

    gripper(t) = g0 + (g1 - g0) s(t / duration), (psi, alpha, beta) in rad.
    """

    def __init__(
        self,
        *,
        point: Sequence[float],
        gripper_start: Sequence[float],
        gripper_end: Sequence[float],
        duration: float,
        time_law: str = "cycloidal",
    ) -> None:
        """Build the move.

        Args:
            point: Fixed position of M, (3,) m.
            gripper_start: Initial (psi, alpha, beta), rad.
            gripper_end: Final (psi, alpha, beta), rad (distinct from ``gripper_start``).
            duration: Duration, s (> 0).
            time_law: Rest-to-rest law.

        Raises:
            ParameterError: gripper_end == gripper_start (nothing moves), duration <= 0.
            NonFiniteInputError: NaN or infinite input.
        """
        super().__init__(duration=duration, time_law=time_law)
        self.point = _vector3(point, "point", "m")
        self.gripper_start = _vector3(gripper_start, "gripper_start", "rad")
        self.gripper_end = _vector3(gripper_end, "gripper_end", "rad")
        if not float(np.max(np.abs(self.gripper_end - self.gripper_start))) > _MIN_LENGTH:
            raise ParameterError(
                "parameter 'gripper_end' equals 'gripper_start': zero-length re-orientation"
            )

    def _evaluate(self, t: np.ndarray) -> ArrayTriple:
        p = np.tile(self.point, (t.size, 1))
        return p, np.zeros_like(p), np.zeros_like(p)

    def _evaluate_gripper(self, t: np.ndarray) -> ArrayTriple:
        s, ds, dds = self._law(t)
        g0, g1 = self.gripper_start, self.gripper_end
        g = (1.0 - s)[:, None] * g0 + s[:, None] * g1
        return g, ds[:, None] * (g1 - g0), dds[:, None] * (g1 - g0)

    def _repr_fields(self) -> list[tuple[str, Any]]:
        return [("point", tuple(self.point.tolist())),
                ("gripper_start", tuple(self.gripper_start.tolist())),
                ("gripper_end", tuple(self.gripper_end.tolist()))] + super()._repr_fields()
