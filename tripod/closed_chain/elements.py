"""The closure elements of a URDF: :class:`Loop` and :class:`AzimuthCoupling` (validated, frozen).

The XML format is described in :mod:`tripod.closed_chain.urdf`; these classes hold one parsed
element each and refuse an inconsistent one with a :class:`~tripod.exceptions.LoopSpecificationError`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from tripod.exceptions import LoopSpecificationError

__all__ = ["Loop", "AzimuthCoupling", "LOOP_TYPES", "COUPLING_TYPES", "PERPENDICULAR_TOL"]

#: Number of constraint rows of each loop type.
LOOP_TYPES = {"spherical": 3, "fixed": 6}
#: Number of constraint rows of each coupling type.
COUPLING_TYPES = {"azimuth": 1}
#: Coupling: |a . r| of the unit axis and reference must not exceed this.
PERPENDICULAR_TOL = 1e-6


def _frozen_vector(value: Any, what: str) -> np.ndarray:
    """Return a read-only float64 unit copy of a (3,) vector, refusing zero and non-finite ones."""
    arr = np.array(value, dtype=float).reshape(-1)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise LoopSpecificationError(f"{what} must be 3 finite floats, got {value!r}")
    norm = float(np.linalg.norm(arr))
    if norm == 0.0:
        raise LoopSpecificationError(f"{what} is the zero vector; give a non-zero direction")
    arr = arr / norm
    arr.setflags(write=False)
    return arr


def _se3_equal(a: pin.SE3, b: pin.SE3) -> bool:
    return bool(np.array_equal(a.homogeneous, b.homogeneous))


@dataclass(frozen=True)
class Loop:
    """One ``<loop>`` element: a closure between two links.

    Attributes:
        name: Unique name of the loop (also the name of its Pinocchio constraint model).
        type: ``"spherical"`` (the two origins coincide, 3 rows) or ``"fixed"`` (the two frames
            coincide, 6 rows); see :data:`LOOP_TYPES`.
        predecessor_link: URDF link of the predecessor side (Pinocchio's ``joint1`` side).
        predecessor_origin: Pose of the predecessor's loop frame in that link's frame (m, rad).
        successor_link: URDF link of the successor side (``joint2``).
        successor_origin: Pose of the successor's loop frame in that link's frame (m, rad).
        axis: Unit (3,) axis of the loop in the predecessor's loop frame, as given in the file
            but normalised. Unused by ``spherical`` and ``fixed`` loops, validated all the same.
    """

    name: str
    type: str
    predecessor_link: str
    predecessor_origin: pin.SE3
    successor_link: str
    successor_origin: pin.SE3
    axis: np.ndarray

    def __post_init__(self) -> None:
        if self.type not in LOOP_TYPES:
            raise LoopSpecificationError(
                f"loop {self.name!r}: type {self.type!r} is not valid; valid types: "
                + ", ".join(f"{t!r} ({n} rows)" for t, n in sorted(LOOP_TYPES.items()))
            )
        if self.predecessor_link == self.successor_link:
            raise LoopSpecificationError(
                f"loop {self.name!r}: <predecessor> and <successor> are the same link "
                f"{self.predecessor_link!r}; a loop must join two different links"
            )
        object.__setattr__(self, "predecessor_origin", pin.SE3(self.predecessor_origin))
        object.__setattr__(self, "successor_origin", pin.SE3(self.successor_origin))
        object.__setattr__(self, "axis", _frozen_vector(self.axis, f"loop {self.name!r}: <axis>"))

    @property
    def rows(self) -> int:
        """Number of constraint rows of this loop (3 or 6)."""
        return LOOP_TYPES[self.type]

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Loop):
            return NotImplemented
        return (
            (self.name, self.type, self.predecessor_link, self.successor_link)
            == (other.name, other.type, other.predecessor_link, other.successor_link)
            and _se3_equal(self.predecessor_origin, other.predecessor_origin)
            and _se3_equal(self.successor_origin, other.successor_origin)
            and bool(np.array_equal(self.axis, other.axis))
        )

    def __hash__(self) -> int:
        return hash((Loop, self.name, self.type, self.predecessor_link, self.successor_link))


@dataclass(frozen=True)
class AzimuthCoupling:
    """One ``<coupling type="azimuth">`` element: ``q[joint] = atan2(p . (a x r), p . r)``.

    Attributes:
        name: Unique name of the coupling.
        joint: Name of the 1-DoF revolute joint whose value (rad) is constrained.
        link: URDF link that carries the point.
        point: (3,) position of the point in the link's frame (m).
        axis: Unit (3,) world axis ``a``.
        reference: Unit (3,) world reference direction ``r``, perpendicular to ``a``; the angle
            is zero when ``p`` points along ``r`` and grows positively about ``a``.
    """

    name: str
    joint: str
    link: str
    point: np.ndarray
    axis: np.ndarray
    reference: np.ndarray

    def __post_init__(self) -> None:
        point = np.array(self.point, dtype=float).reshape(-1)
        if point.shape != (3,) or not np.all(np.isfinite(point)):
            raise LoopSpecificationError(
                f"coupling {self.name!r}: <point xyz> must be 3 finite floats, got {self.point!r}"
            )
        point.setflags(write=False)
        object.__setattr__(self, "point", point)
        axis = _frozen_vector(self.axis, f"coupling {self.name!r}: <axis>")
        ref = _frozen_vector(self.reference, f"coupling {self.name!r}: <reference>")
        dot = float(axis @ ref)
        if abs(dot) > PERPENDICULAR_TOL:
            raise LoopSpecificationError(
                f"coupling {self.name!r}: <reference> must be perpendicular to <axis> "
                f"(|a . r| = {abs(dot):.3g} for the unit vectors, at most {PERPENDICULAR_TOL:g})"
            )
        object.__setattr__(self, "axis", axis)
        object.__setattr__(self, "reference", ref)

    @property
    def rows(self) -> int:
        """Number of constraint rows of this coupling (1)."""
        return COUPLING_TYPES["azimuth"]

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, AzimuthCoupling):
            return NotImplemented
        return (self.name, self.joint, self.link) == (other.name, other.joint, other.link) and all(
            np.array_equal(x, y)
            for x, y in zip(
                (self.point, self.axis, self.reference),
                (other.point, other.axis, other.reference),
                strict=True,
            )
        )

    def __hash__(self) -> int:
        return hash((AzimuthCoupling, self.name, self.joint, self.link))
