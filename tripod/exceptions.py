"""Exceptions raised by :mod:`tripod`.

Every error that bad input can provoke is a subclass of :class:`TripodError`, so that a caller can
catch the whole family, and each names the offending parameter and its valid range.
"""

from __future__ import annotations

__all__ = [
    "TripodError",
    "ParameterError",
    "NonFiniteInputError",
    "WorkspaceError",
    "StrokeError",
    "JointLimitError",
    "SingularPoseError",
    "LoopSpecificationError",
    "InconsistentMotionError",
    "PlantStoppedError",
    "LogFormatError",
    "ActuatorLimitWarning",
    "NearSingularWarning",
]


class TripodError(Exception):
    """Base class of every error raised by the package."""


class ParameterError(TripodError, ValueError):
    """A parameter name is unknown or its value lies outside its valid range."""


class NonFiniteInputError(TripodError, ValueError):
    """An input contains NaN or infinity."""


class WorkspaceError(TripodError, ValueError):
    """A point of M is outside the reachable workspace.

    Attributes:
        leg: Leg number 1..3 concerned, or ``None`` when the point is outside for another reason
            (for example above the base plane).
        margin: Signed distance to the violated bound in SI units (m or rad); positive means
            "outside by this much".
    """

    def __init__(self, message: str, *, leg: int | None = None, margin: float = float("nan")):
        super().__init__(message)
        self.leg = leg
        self.margin = margin


class StrokeError(WorkspaceError):
    """A leg length lies outside the actuator stroke [l_min, l_max]."""


class JointLimitError(WorkspaceError):
    """A Cardan or gripper angle lies outside its joint limits."""


class SingularPoseError(TripodError, ValueError):
    """A pose is singular (or too close to singular) for the requested computation.

    Attributes:
        measure: The singularity measure at the pose (inverse condition number, 0 = singular).
        threshold: The threshold it fell below.
    """

    def __init__(self, message: str, *, measure: float, threshold: float):
        super().__init__(message)
        self.measure = measure
        self.threshold = threshold


class LoopSpecificationError(TripodError, ValueError):
    """A ``<loop>`` or ``<coupling>`` element of a URDF is malformed or names a missing link/joint."""


class InconsistentMotionError(TripodError, ValueError):
    """A motion (q, v, a) passed to inverse dynamics violates J a + gamma = 0."""


class PlantStoppedError(TripodError, RuntimeError):
    """:meth:`tripod.sim.Plant.step` was called after an event stopped the plant (call ``reset``
    first)."""


class LogFormatError(TripodError, ValueError):
    """A file given as a simulation log (:func:`tripod.sim.load_log`) is not one, or is of a
    format version this release cannot read."""


class ActuatorLimitWarning(UserWarning):
    """A commanded rod speed, force or voltage exceeds the actuator's rating."""


class NearSingularWarning(UserWarning):
    """A pose is close to a singularity; results are valid but ill-conditioned."""
