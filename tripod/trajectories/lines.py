"""Straight-line motions of M (motions 2, 3, 4, 6 and 7): one :class:`Line`, five constructors.

A line runs M rest-to-rest along the segment from ``start`` to an end point, by the time law; the
gripper angles are constant or, by default, the gripper keeps its world orientation. The five
ways of giving the end point are the named constructors of :class:`Line`:

* ``Line.point_to_point(start=, end=, ...)`` (also ``Line(start=, end=, ...)``): to ``end``
  ("repositioning", motion 2);
* ``Line.vertical(start=, dz=, ...)``: to ``start + (0, 0, dz)``, z down (motion 3);
* ``Line.inclined(start=, length=, elevation=, azimuth=0, ...)``: ``length`` along the direction
  at ``elevation`` in the vertical plane of heading ``azimuth`` (motion 4);
* ``Line.horizontal(start=, distance=, axis="x", ...)``: ``distance`` along the world x or y
  axis (motion 6);
* ``Line.horizontal_inclined(start=, length=, heading=, ...)``: ``length`` along
  (cos heading, sin heading, 0) (motion 7).

The 0.1 classes :class:`PointToPoint`, :class:`VerticalLine`, :class:`InclinedLine`,
:class:`HorizontalLine` and :class:`HorizontalInclinedLine` are deprecated aliases: calling one
issues a :class:`DeprecationWarning` and returns the equivalent :class:`Line` (the same samples,
bit for bit). What they return is a :class:`Line`, not an instance of the old name, so
``isinstance(x, VerticalLine)`` is always ``False``: test ``isinstance(x, Line)`` and
``x.kind == "vertical"`` instead. The aliases are removed in tripod 0.3.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np

from tripod.exceptions import ParameterError
from tripod.trajectories.base import (
    _MIN_LENGTH,
    ArrayTriple,
    _PathTrajectory,
    _positive,
    _real,
    _vector3,
)

__all__ = [
    "Line",
    "LINE_KINDS",
    # deprecated aliases (tripod 0.1 names), removed in 0.3
    "PointToPoint",
    "VerticalLine",
    "InclinedLine",
    "HorizontalLine",
    "HorizontalInclinedLine",
]

#: Names of :class:`Line`'s constructors, the values of :attr:`Line.kind`.
LINE_KINDS = ("point_to_point", "vertical", "inclined", "horizontal", "horizontal_inclined")


class Line(_PathTrajectory):
    """M on a straight segment, rest to rest; build it with a named constructor.

    ``Line(start=, end=, duration=, gripper=None, time_law="cycloidal")`` is
    :meth:`point_to_point`; :meth:`vertical`, :meth:`inclined`, :meth:`horizontal` and
    :meth:`horizontal_inclined` give the end point by a displacement. ``repr`` names the
    constructor and its arguments (``Line.vertical(start=(...), dz=0.15, duration=2.0, ...)``),
    and evaluates back to an equal line.

    Attributes:
        kind: The constructor that built the line (one of :data:`LINE_KINDS`).
        length: Path length, m.
        direction: Unit vector start -> end.
        dz, elevation, azimuth, distance, axis, heading: The displacement arguments, set by the
            constructor that takes them (``dz`` by :meth:`vertical`, ...).
    """

    kind: str
    length: float

    def __init__(
        self,
        *,
        start: Sequence[float],
        end: Sequence[float],
        duration: float,
        gripper: Sequence[float] | None = None,
        time_law: str = "cycloidal",
    ) -> None:
        """The segment from ``start`` to ``end``: see :meth:`point_to_point`."""
        a = _vector3(start, "start", "m")
        b = _vector3(end, "end", "m")
        self._segment(a, b, duration=duration, gripper=gripper, time_law=time_law,
                      length_name="end", kind="point_to_point",
                      args=[("end", tuple(b.tolist()))])

    def _segment(self, a: np.ndarray, b: np.ndarray, *, duration: float,
                 gripper: Sequence[float] | None, time_law: str, length_name: str, kind: str,
                 args: list[tuple[str, Any]]) -> None:
        """Set the segment a -> b up (duration, law, gripper, then the zero-length check)."""
        _PathTrajectory.__init__(self, duration=duration, gripper=gripper, time_law=time_law)
        self._a = np.array(a, dtype=float)
        self._b = np.array(b, dtype=float)
        self._a.setflags(write=False)
        self._b.setflags(write=False)
        length = float(np.linalg.norm(self._b - self._a))
        if not length > _MIN_LENGTH:
            raise ParameterError(
                f"parameter {length_name!r} gives a zero-length path ({length!r} m): start and end "
                "coincide"
            )
        self.length = length
        self.kind = kind
        self._args = args

    @classmethod
    def _build(cls, a: np.ndarray, b: np.ndarray, **kwargs: Any) -> Line:
        line = cls.__new__(cls)
        line._segment(a, b, **kwargs)
        return line

    # --- the named constructors -----------------------------------------------------------
    @classmethod
    def point_to_point(
        cls,
        *,
        start: Sequence[float],
        end: Sequence[float],
        duration: float,
        gripper: Sequence[float] | None = None,
        time_law: str = "cycloidal",
    ) -> Line:
        """Repositioning: M on the straight segment from ``start`` to ``end``.

        Args:
            start: Start point of M, (3,) m.
            end: End point of M, (3,) m (distinct from ``start``).
            duration: Duration, s (> 0).
            gripper: Constant gripper angles (psi, alpha, beta), rad; ``None`` keeps the world
                orientation.
            time_law: Rest-to-rest law (:data:`~tripod.trajectories.TIME_LAWS`).

        Raises:
            ParameterError: duration <= 0, ``end`` equal to ``start``, wrong shapes.
            NonFiniteInputError: NaN or infinite input.
        """
        return cls(start=start, end=end, duration=duration, gripper=gripper, time_law=time_law)

    @classmethod
    def vertical(
        cls,
        *,
        start: Sequence[float],
        dz: float,
        duration: float,
        gripper: Sequence[float] | None = None,
        time_law: str = "cycloidal",
    ) -> Line:
        """M moves vertically by ``dz`` from ``start`` (z points down: ``dz > 0`` lowers M).

        Args:
            start: Start point of M, (3,) m.
            dz: Signed vertical displacement, m (non-zero; positive = down, away from the base).
            duration: Duration, s (> 0).
            gripper: Constant gripper angles, rad, or ``None`` (world orientation).
            time_law: Rest-to-rest law.

        Raises:
            ParameterError: dz == 0, duration <= 0.
            NonFiniteInputError: NaN or infinite input.
        """
        a = _vector3(start, "start", "m")
        dz = _real(dz, "dz", "m")
        line = cls._build(a, a + np.array([0.0, 0.0, dz]), duration=duration, gripper=gripper,
                          time_law=time_law, length_name="dz", kind="vertical",
                          args=[("dz", dz)])
        line.dz = dz
        return line

    @classmethod
    def inclined(
        cls,
        *,
        start: Sequence[float],
        length: float,
        elevation: float,
        duration: float,
        azimuth: float = 0.0,
        gripper: Sequence[float] | None = None,
        time_law: str = "cycloidal",
    ) -> Line:
        """Straight line at any angle in a vertical plane.

        Direction (z down): e = (cos(elevation) cos(azimuth), cos(elevation) sin(azimuth),
        -sin(elevation)); the vertical plane contains e and the z axis.

        Args:
            start: Start point of M, (3,) m.
            length: Path length, m (> 0).
            elevation: Angle above the horizontal, rad (positive = upwards, towards -z;
                +-pi/2 is vertical).
            duration: Duration, s (> 0).
            azimuth: Heading of the vertical plane, rad, from +x towards +y (0: the plane
                y = const).
            gripper: Constant gripper angles, rad, or ``None`` (world orientation).
            time_law: Rest-to-rest law.

        Raises:
            ParameterError: length <= 0, duration <= 0.
            NonFiniteInputError: NaN or infinite input.
        """
        a = _vector3(start, "start", "m")
        L = _positive(length, "length", "m")
        elevation = _real(elevation, "elevation", "rad")
        azimuth = _real(azimuth, "azimuth", "rad")
        ce, se = math.cos(elevation), math.sin(elevation)
        e = np.array([ce * math.cos(azimuth), ce * math.sin(azimuth), -se])
        line = cls._build(a, a + L * e, duration=duration, gripper=gripper, time_law=time_law,
                          length_name="length", kind="inclined",
                          args=[("length", L), ("elevation", elevation), ("azimuth", azimuth)])
        line.elevation, line.azimuth = elevation, azimuth
        return line

    @classmethod
    def horizontal(
        cls,
        *,
        start: Sequence[float],
        distance: float,
        duration: float,
        axis: str = "x",
        gripper: Sequence[float] | None = None,
        time_law: str = "cycloidal",
    ) -> Line:
        """Horizontal translation of M along a world axis (``axis="x"`` or ``"y"``).

        Args:
            start: Start point of M, (3,) m.
            distance: Signed displacement along ``axis``, m (non-zero).
            duration: Duration, s (> 0).
            axis: ``"x"`` (default) or ``"y"``.
            gripper: Constant gripper angles, rad, or ``None`` (world orientation).
            time_law: Rest-to-rest law.

        Raises:
            ParameterError: distance == 0, duration <= 0, unknown axis.
            NonFiniteInputError: NaN or infinite input.
        """
        a = _vector3(start, "start", "m")
        if axis not in ("x", "y"):
            raise ParameterError(f"parameter 'axis' must be 'x' or 'y', got {axis!r}")
        distance = _real(distance, "distance", "m")
        e = np.array([1.0, 0.0, 0.0]) if axis == "x" else np.array([0.0, 1.0, 0.0])
        line = cls._build(a, a + distance * e, duration=duration, gripper=gripper,
                          time_law=time_law, length_name="distance", kind="horizontal",
                          args=[("distance", distance), ("axis", axis)])
        line.axis, line.distance = axis, distance
        return line

    @classmethod
    def horizontal_inclined(
        cls,
        *,
        start: Sequence[float],
        length: float,
        heading: float,
        duration: float,
        gripper: Sequence[float] | None = None,
        time_law: str = "cycloidal",
    ) -> Line:
        """Straight line at any heading in the horizontal plane z = start z.

        Direction e = (cos(heading), sin(heading), 0).

        Args:
            start: Start point of M, (3,) m.
            length: Path length, m (> 0).
            heading: Angle from +x towards +y, rad.
            duration: Duration, s (> 0).
            gripper: Constant gripper angles, rad, or ``None`` (world orientation).
            time_law: Rest-to-rest law.

        Raises:
            ParameterError: length <= 0, duration <= 0.
            NonFiniteInputError: NaN or infinite input.
        """
        a = _vector3(start, "start", "m")
        L = _positive(length, "length", "m")
        heading = _real(heading, "heading", "rad")
        e = np.array([math.cos(heading), math.sin(heading), 0.0])
        line = cls._build(a, a + L * e, duration=duration, gripper=gripper, time_law=time_law,
                          length_name="length", kind="horizontal_inclined",
                          args=[("length", L), ("heading", heading)])
        line.heading = heading
        return line

    # --- the path ---------------------------------------------------------------------------
    @property
    def direction(self) -> np.ndarray:
        """Unit vector from the start to the end point."""
        return (self._b - self._a) / self.length

    def _geometry(self, sigma: np.ndarray) -> ArrayTriple:
        d = self._b - self._a
        P = self._a + sigma[:, None] * d  # a coordinate that does not change stays exact
        P[sigma == 1.0] = self._b  # and the end point is exact
        P1 = np.tile(d, (sigma.size, 1))
        return P, P1, np.zeros_like(P)

    def __repr__(self) -> str:
        fields = ", ".join(f"{k}={v!r}" for k, v in self._repr_fields())
        return f"Line.{self.kind}({fields})"

    def _repr_fields(self) -> list[tuple[str, Any]]:
        return [("start", tuple(self._a.tolist())), *self._args] + super()._repr_fields()


# ------------------------------------------------------------------------------------------------
# the tripod 0.1 names, deprecated
# ------------------------------------------------------------------------------------------------
class _DeprecatedLineName:
    """A tripod 0.1 line class: calling it warns and returns the :class:`Line` of ``_kind``."""

    _kind = ""

    def __new__(cls, *args: Any, **kwargs: Any) -> Line:  # type: ignore[misc]
        warnings.warn(
            f"{cls.__name__} is deprecated since tripod 0.2 and will be removed in 0.3; use "
            f"Line.{cls._kind}(...), which it now returns (so isinstance(x, {cls.__name__}) is "
            "False)", DeprecationWarning, stacklevel=2)
        return getattr(Line, cls._kind)(*args, **kwargs)


class PointToPoint(_DeprecatedLineName):
    """Deprecated alias of :meth:`Line.point_to_point` (returns a :class:`Line`)."""

    _kind = "point_to_point"


class VerticalLine(_DeprecatedLineName):
    """Deprecated alias of :meth:`Line.vertical` (returns a :class:`Line`)."""

    _kind = "vertical"


class InclinedLine(_DeprecatedLineName):
    """Deprecated alias of :meth:`Line.inclined` (returns a :class:`Line`)."""

    _kind = "inclined"


class HorizontalLine(_DeprecatedLineName):
    """Deprecated alias of :meth:`Line.horizontal` (returns a :class:`Line`)."""

    _kind = "horizontal"


class HorizontalInclinedLine(_DeprecatedLineName):
    """Deprecated alias of :meth:`Line.horizontal_inclined` (returns a :class:`Line`)."""

    _kind = "horizontal_inclined"
