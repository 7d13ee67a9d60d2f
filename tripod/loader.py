"""Generic loader of URDF files with loop closures and azimuth couplings.

Pinocchio 4.1's URDF parser builds the kinematic *tree* of a robot and silently ignores any element
it does not know. Closed chains (parallel mechanisms such as the tripod or a four-bar) are therefore
described by two extra kinds of elements placed **directly under** ``<robot>``; the format is
fixed by `docs/architecture.md <../docs/architecture.md>`_ ("Loops and couplings") and follows URDF+
(Chignoli et al., 2024) with a ``spherical`` extension::

    <loop name="leg1_at_M" type="spherical">          <!-- type: spherical (3 rows) | fixed (6) -->
      <predecessor link="leg1_rod"><origin xyz="0 0 0" rpy="0 0 0"/></predecessor>
      <successor link="node"><origin xyz="0 0 0" rpy="0 0 0"/></successor>
      <axis xyz="0 0 1"/>                             <!-- validated, unused by spherical/fixed -->
    </loop>
    <coupling name="f10_constructive_angle" type="azimuth">
      <joint name="node_gamma"/>                      <!-- a 1-DoF revolute joint -->
      <point link="node" xyz="0 0 0"/>                <!-- m, in the link's frame -->
      <axis xyz="0 1 0"/>                             <!-- world frame -->
      <reference xyz="0 0 1"/>                        <!-- world frame, perpendicular to axis -->
    </coupling>

Semantics:

* ``type="spherical"``: the origins of the two frames coincide (3 rows, Pinocchio ``CONTACT_3D``).
* ``type="fixed"``: the two frames coincide (6 rows, ``CONTACT_6D``).
* ``<coupling type="azimuth">``: ``q[joint] = atan2(p . (a x r), p . r)`` (rad), where ``p`` is the
  world position of the point (m, measured from the world origin), ``a`` the unit world axis and
  ``r`` the unit world reference direction (1 row). For the tripod (``a = y``, ``r = z``) this is
  the constraint f10 of the paper, ``gamma = atan(x_M / z_M)``.

Conventions of this parser (all documented, all checked):

* ``<origin>`` follows URDF: ``xyz`` in m, ``rpy`` in rad (fixed-axis roll-pitch-yaw,
  ``R = Rz(yaw) Ry(pitch) Rx(roll)``), each attribute defaulting to ``"0 0 0"`` and a missing
  ``<origin>`` meaning the identity. A missing ``<axis>`` of a loop defaults to ``"1 0 0"`` as
  for a URDF joint; a coupling needs both ``<axis>`` and ``<reference>``. A missing ``xyz`` of a
  coupling's ``<point>`` means the link frame's origin.
* Axes are stored normalised to unit length; a zero axis is refused.
* Only ``<loop>``/``<coupling>`` elements that are direct children of ``<robot>`` are read. One
  nested elsewhere (inside a ``<link>``, ``<gazebo>``...) is **ignored**, with a
  :class:`UserWarning`, because URDF tools ignore unknown nested elements too.
* Names are unique across loops and couplings.
* A link that Pinocchio merges into its parent through a fixed joint is located by its ``BODY``
  frame: the loop frame is then placed at ``frame.placement * origin`` on ``frame.parentJoint``.

Signs used with Pinocchio (checked by ``tests/test_loader.py``): the
:meth:`ClosedChainModel.loop_residual` of a spherical loop is ``p_successor - p_predecessor`` in the
predecessor's frame (Pinocchio's ``c1Mc2.translation``), while Pinocchio's constraint Jacobian
gives ``v_predecessor - v_successor``, so on the closed manifold ``d(residual)/dt = -J v``.
``data.lambda_c`` is the force on the predecessor (``joint1``) side in its constraint frame.
Couplings are not Pinocchio constraint models; their rows are
:meth:`ClosedChainModel.coupling_residual`, :meth:`coupling_jacobian` and :meth:`coupling_drift`,
for a KKT system of one's own.

Every malformed element raises :class:`tripod.exceptions.LoopSpecificationError` with a message
that names the loop or coupling, the element or attribute, and what would be valid.

Example:
    >>> from tripod.loader import load_urdf
    >>> ccm = load_urdf("tests/data/fourbar.urdf")                  # doctest: +SKIP
    >>> cms = ccm.constraint_models()                               # doctest: +SKIP
"""

from __future__ import annotations

import difflib
import math
import os
import warnings
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from .exceptions import (
    LoopSpecificationError,
    NonFiniteInputError,
    ParameterError,
    SingularPoseError,
)

__all__ = [
    "azimuth_derivatives",
    "Loop",
    "AzimuthCoupling",
    "ClosedChainModel",
    "load_urdf",
    "parse_loops",
    "LOOP_TYPES",
    "COUPLING_TYPES",
]

#: Number of constraint rows of each loop type.
LOOP_TYPES = {"spherical": 3, "fixed": 6}
#: Number of constraint rows of each coupling type.
COUPLING_TYPES = {"azimuth": 1}

_CONTACT_TYPE = {"spherical": pin.ContactType.CONTACT_3D, "fixed": pin.ContactType.CONTACT_6D}
# URDF+ loop-joint types we deliberately do not support, to give a precise message.
_URDF_PLUS_TYPES = ("revolute", "continuous", "prismatic", "planar", "floating")
# Pinocchio joint models with one configuration variable that is an angle (rad).
_REVOLUTE_1DOF = ("JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned")
# Coupling: the point must be farther than this from the axis line through the origin (m).
_AZIMUTH_MIN_RADIUS = 1e-9
# Coupling: |a . r| of the unit axis and reference must not exceed this.
_PERPENDICULAR_TOL = 1e-6


def azimuth_derivatives(p: np.ndarray, dp: np.ndarray | None, ddp0: np.ndarray | None,
                        binormal: np.ndarray, reference: np.ndarray, name: str = "coupling"):
    """The azimuth theta = atan2(p . b, p . r) of a point and its derivatives (one coupling row).

    Args:
        p: World position of the point (3,), m.
        dp: Its velocity (3,), m/s, or ``None``.
        ddp0: Its classical acceleration at zero joint acceleration (3,), m/s^2, or ``None``.
        binormal: b = a x r (3,), unit.
        reference: r (3,), unit.
        name: Coupling name for the error message.

    Returns:
        ``(theta, dtheta_dp, ddtheta0)``: the angle (rad), its gradient with respect to p (3,),
        rad/m, and, when ``dp`` and ``ddp0`` are given, the second time derivative of theta at
        zero joint acceleration (rad/s^2; else ``nan``).

    Raises:
        SingularPoseError: the point lies on the axis line through the origin.
    """
    s, c = float(p @ binormal), float(p @ reference)
    rho2 = s * s + c * c
    if rho2 < _AZIMUTH_MIN_RADIUS**2:
        raise SingularPoseError(
            f"coupling {name!r}: the point is on the axis line through the world origin "
            f"(distance {math.sqrt(rho2):.3g} m); its azimuth is undefined",
            measure=math.sqrt(rho2), threshold=_AZIMUTH_MIN_RADIUS)
    dtheta_dp = (c * binormal - s * reference) / rho2
    ddtheta0 = math.nan
    if dp is not None and ddp0 is not None:
        ds, dc = float(dp @ binormal), float(dp @ reference)
        num = c * ds - s * dc
        ddtheta0 = ((c * float(ddp0 @ binormal) - s * float(ddp0 @ reference)) / rho2
                    - 2.0 * num * (s * ds + c * dc) / rho2**2)
    return math.atan2(s, c), dtheta_dp, ddtheta0


# --------------------------------------------------------------------------------------------
# Data classes
# --------------------------------------------------------------------------------------------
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
        if abs(dot) > _PERPENDICULAR_TOL:
            raise LoopSpecificationError(
                f"coupling {self.name!r}: <reference> must be perpendicular to <axis> "
                f"(|a . r| = {abs(dot):.3g} for the unit vectors, at most {_PERPENDICULAR_TOL:g})"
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


@dataclass
class ClosedChainModel:
    """A Pinocchio tree model plus the loops and couplings that close it.

    Attributes:
        model: The tree model, with two ``OP_FRAME`` frames added per loop
            (``f"{loop.name}__predecessor"``, ``f"{loop.name}__successor"``) and one per coupling
            (``f"{coupling.name}__point"``).
        loops: The loops, in file order.
        couplings: The azimuth couplings, in file order.
        loop_frames: Frame ids ``(predecessor, successor)`` of each loop in ``model``.
        coupling_frames: Frame id of each coupling's point in ``model``.
    """

    model: pin.Model
    loops: tuple[Loop, ...]
    couplings: tuple[AzimuthCoupling, ...]
    loop_frames: tuple[tuple[int, int], ...]
    coupling_frames: tuple[int, ...]

    def __repr__(self) -> str:
        return (
            f"ClosedChainModel(model={self.model.name!r}, nq={self.model.nq}, nv={self.model.nv}, "
            f"loops={[lp.name for lp in self.loops]}, "
            f"couplings={[c.name for c in self.couplings]})"
        )

    # ---- constraint models -----------------------------------------------------------------
    def constraint_models(self, reference_frame=pin.LOCAL) -> pin.StdVec_RigidConstraintModel:
        """Build one Pinocchio rigid constraint model per loop (couplings are not included).

        ``joint1`` is the predecessor side, ``joint2`` the successor side; each placement is the
        loop frame's placement in its parent joint. The constraint is named after the loop. The
        Baumgarte gains are Pinocchio's defaults (zero); set ``cm.m_baumgarte_parameters.Kp/Kd``.

        Args:
            reference_frame: ``pin.LOCAL`` (rows in the predecessor's loop frame, the default) or
                ``pin.LOCAL_WORLD_ALIGNED``.

        Returns:
            A fresh ``pin.StdVec_RigidConstraintModel``: ``CONTACT_3D`` for ``spherical`` loops,
            ``CONTACT_6D`` for ``fixed`` loops, in the order of :attr:`loops`.

        Raises:
            ParameterError: ``reference_frame`` is not ``LOCAL`` or ``LOCAL_WORLD_ALIGNED``.
        """
        if reference_frame not in (pin.LOCAL, pin.LOCAL_WORLD_ALIGNED):
            raise ParameterError(
                "reference_frame must be pin.LOCAL or pin.LOCAL_WORLD_ALIGNED, "
                f"got {reference_frame}"
            )
        cms = pin.StdVec_RigidConstraintModel()
        for loop, (f1, f2) in zip(self.loops, self.loop_frames, strict=True):
            fr1, fr2 = self.model.frames[f1], self.model.frames[f2]
            cm = pin.RigidConstraintModel(
                _CONTACT_TYPE[loop.type],
                self.model,
                fr1.parentJoint,
                fr1.placement,
                fr2.parentJoint,
                fr2.placement,
                reference_frame,
            )
            cm.name = loop.name
            cms.append(cm)
        return cms

    @staticmethod
    def constraint_datas(
        constraint_models: pin.StdVec_RigidConstraintModel,
    ) -> pin.StdVec_RigidConstraintData:
        """Return a ``pin.StdVec_RigidConstraintData`` with one data per constraint model."""
        cds = pin.StdVec_RigidConstraintData()
        for cm in constraint_models:
            cds.append(cm.createData())
        return cds

    def constraint_dim(self) -> int:
        """Total number of constraint rows: :data:`LOOP_TYPES` rows per loop, 1 per coupling."""
        return sum(lp.rows for lp in self.loops) + sum(c.rows for c in self.couplings)

    # ---- residuals ---------------------------------------------------------------------------
    def _check_q(self, q: Any, name: str = "q", size: int | None = None) -> np.ndarray:
        size = self.model.nq if size is None else size
        arr = np.asarray(q, dtype=float).reshape(-1)
        if arr.shape != (size,):
            raise ParameterError(f"{name} must have {size} entries, got shape {np.shape(q)}")
        if not np.all(np.isfinite(arr)):
            raise NonFiniteInputError(f"{name} contains NaN or infinity: {arr}")
        return arr

    def loop_residual(self, q: Any, data: pin.Data | None = None) -> np.ndarray:
        """Closure error of every loop, stacked in the order of :attr:`loops`.

        A ``spherical`` loop gives the position of the successor's loop frame origin minus the
        predecessor's, expressed in the predecessor's loop frame (m, 3 rows). A ``fixed`` loop gives
        ``log6(oMpred^-1 oMsucc)`` (linear part m, angular part rad, 6 rows).

        Args:
            q: Configuration, shape (nq,).
            data: Optional ``pin.Data`` to use (its kinematics are overwritten).

        Returns:
            Array of shape (sum of loop rows,); zero when every loop is closed.
        """
        q = self._check_q(q)
        data = self.model.createData() if data is None else data
        pin.framesForwardKinematics(self.model, data, q)
        out = []
        for loop, (f1, f2) in zip(self.loops, self.loop_frames, strict=True):
            rel = data.oMf[f1].actInv(data.oMf[f2])
            out.append(rel.translation.copy() if loop.type == "spherical" else pin.log6(rel).vector)
        return np.concatenate(out) if out else np.zeros(0)

    def _azimuth(self, data: pin.Data, k: int, dp=None, ddp0=None):
        c = self.couplings[k]
        p = data.oMf[self.coupling_frames[k]].translation
        return c, azimuth_derivatives(p, dp, ddp0, np.cross(c.axis, c.reference), c.reference,
                                      c.name)

    def coupling_residual(self, q: Any, data: pin.Data | None = None) -> np.ndarray:
        """Residual ``q[joint] - atan2(p . (a x r), p . r)`` of each coupling, wrapped to (-pi, pi].

        Args:
            q: Configuration, shape (nq,).
            data: Optional ``pin.Data`` to use (its kinematics are overwritten).

        Returns:
            Array of shape (len(couplings),), rad.

        Raises:
            SingularPoseError: A coupling's point lies on its axis line (azimuth undefined).
        """
        q = self._check_q(q)
        data = self.model.createData() if data is None else data
        pin.framesForwardKinematics(self.model, data, q)
        out = np.zeros(len(self.couplings))
        for k in range(len(self.couplings)):
            c, (theta, _, _) = self._azimuth(data, k)
            jq = self.model.idx_qs[self.model.getJointId(c.joint)]
            err = q[jq] - theta
            out[k] = -math.remainder(-err, 2.0 * math.pi)  # wrap to (-pi, pi]
        return out

    def coupling_jacobian(self, q: Any, data: pin.Data | None = None) -> np.ndarray:
        """Jacobian of :meth:`coupling_residual` with respect to the velocity ``v``.

        Args:
            q: Configuration, shape (nq,).
            data: Optional ``pin.Data`` to use (its kinematics are overwritten).

        Returns:
            Array of shape (len(couplings), nv), rad per unit of ``v``.
        """
        q = self._check_q(q)
        data = self.model.createData() if data is None else data
        pin.computeJointJacobians(self.model, data, q)
        pin.updateFramePlacements(self.model, data)
        out = np.zeros((len(self.couplings), self.model.nv))
        for k in range(len(self.couplings)):
            c, (_, dtheta_dp, _) = self._azimuth(data, k)
            jac = pin.getFrameJacobian(
                self.model, data, self.coupling_frames[k], pin.LOCAL_WORLD_ALIGNED
            )[:3]
            out[k] = -dtheta_dp @ jac
            out[k, self.model.idx_vs[self.model.getJointId(c.joint)]] += 1.0
        return out

    def coupling_drift(self, q: Any, v: Any, data: pin.Data | None = None) -> np.ndarray:
        """Second time derivative of :meth:`coupling_residual` at zero acceleration.

        The coupling rows at acceleration level read ``G a + drift = 0`` with
        ``G = coupling_jacobian(q)``.

        Args:
            q: Configuration, shape (nq,).
            v: Velocity, shape (nv,).
            data: Optional ``pin.Data`` to use (its kinematics are overwritten).

        Returns:
            Array of shape (len(couplings),), rad/s^2.
        """
        q = self._check_q(q)
        v = self._check_q(v, "v", self.model.nv)
        data = self.model.createData() if data is None else data
        pin.forwardKinematics(self.model, data, q, v, np.zeros(self.model.nv))
        pin.updateFramePlacements(self.model, data)
        out = np.zeros(len(self.couplings))
        for k in range(len(self.couplings)):
            fid = self.coupling_frames[k]
            dp = pin.getFrameVelocity(self.model, data, fid, pin.LOCAL_WORLD_ALIGNED).linear
            ddp = pin.getFrameClassicalAcceleration(
                self.model, data, fid, pin.LOCAL_WORLD_ALIGNED
            ).linear
            out[k] = -self._azimuth(data, k, dp, ddp)[1][2]
        return out

    def residual(self, q: Any) -> np.ndarray:
        """All constraint residuals: :meth:`loop_residual` then :meth:`coupling_residual`."""
        data = self.model.createData()
        return np.concatenate([self.loop_residual(q, data), self.coupling_residual(q, data)])


# --------------------------------------------------------------------------------------------
# Parsing
# --------------------------------------------------------------------------------------------
def _ordinal(n: int) -> str:
    suffix = "th" if 10 <= n % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")
    return f"{n}{suffix}"


def _hint(word: str, choices: list[str] | tuple[str, ...], limit: int = 20) -> str:
    """Return ' (did you mean ...?); valid: ...' for an error message."""
    close = difflib.get_close_matches(word, list(choices), n=3, cutoff=0.6)
    parts = []
    if close:
        parts.append("did you mean " + " or ".join(repr(c) for c in close) + "?")
    shown = sorted(choices)
    listing = ", ".join(repr(c) for c in shown[:limit])
    if len(shown) > limit:
        listing += f", ... ({len(shown)} in all)"
    parts.append(f"existing: {listing}" if shown else "none exist")
    return "; ".join(parts)


def _parse_root(xml_text: str) -> ET.Element:
    if not isinstance(xml_text, str):
        raise LoopSpecificationError(f"expected the URDF XML as str, got {type(xml_text).__name__}")
    try:
        root = ET.fromstring(xml_text)
    except ET.ParseError as exc:
        raise LoopSpecificationError(f"the text is not well-formed XML: {exc}") from exc
    if root.tag != "robot":
        raise LoopSpecificationError(
            f"not a URDF robot: the root element is <{root.tag}>, expected <robot>"
        )
    return root


def _parse_vec3(text: str | None, ctx: str, default: str | None = "0 0 0") -> np.ndarray:
    if text is None:
        if default is None:
            raise LoopSpecificationError(f"{ctx} is missing; give 3 finite floats")
        text = default
    parts = text.split()
    try:
        values = [float(x) for x in parts]
    except ValueError:
        values = []
    if len(parts) != 3 or len(values) != 3 or not all(math.isfinite(x) for x in values):
        raise LoopSpecificationError(
            f"{ctx}={text!r} is malformed; expected 3 finite floats separated by spaces"
        )
    return np.array(values)


def _single_child(elem: ET.Element, tag: str, ctx: str, required: bool) -> ET.Element | None:
    found = elem.findall(tag)
    if len(found) > 1:
        raise LoopSpecificationError(f"{ctx}: has {len(found)} <{tag}> elements, expected one")
    if not found:
        if required:
            present = sorted({child.tag for child in elem})
            listing = ", ".join(f"<{t}>" for t in present)
            extra = f" (children present: {listing})" if present else ""
            raise LoopSpecificationError(f"{ctx}: missing <{tag}> element{extra}")
        return None
    return found[0]


def _parse_origin(elem: ET.Element, ctx: str) -> pin.SE3:
    origin = _single_child(elem, "origin", ctx, required=False)
    if origin is None:
        return pin.SE3.Identity()
    xyz = _parse_vec3(origin.get("xyz"), f"{ctx}: <origin xyz>")
    rpy = _parse_vec3(origin.get("rpy"), f"{ctx}: <origin rpy>")
    return pin.SE3(pin.rpy.rpyToMatrix(*rpy), xyz)


def _required_attr(elem: ET.Element, attr: str, ctx: str) -> str:
    value = elem.get(attr)
    if value is None or not value.strip():
        raise LoopSpecificationError(f"{ctx}: missing or empty attribute '{attr}'")
    return value.strip()


def _name_and_type(
    elem: ET.Element, kind: str, index: int, valid: dict[str, int]
) -> tuple[str, str]:
    name = elem.get("name")
    if name is None or not name.strip():
        raise LoopSpecificationError(
            f"the {_ordinal(index)} <{kind}> under <robot> has no (or an empty) 'name' attribute"
        )
    name = name.strip()
    valid_txt = ", ".join(f"{t!r} ({n} row{'s' if n > 1 else ''})"
                          for t, n in sorted(valid.items()))
    typ = elem.get("type")
    if typ is None:
        raise LoopSpecificationError(
            f"{kind} {name!r}: missing attribute 'type'; valid types: {valid_txt}"
        )
    if typ not in valid:
        extra = ""
        close = difflib.get_close_matches(typ.lower(), list(valid), n=1, cutoff=0.6)
        if close:
            extra = f" (did you mean {close[0]!r}?)"
        elif kind == "loop" and typ in _URDF_PLUS_TYPES:
            extra = f" (URDF+ loop joints of type {typ!r} are not supported)"
        raise LoopSpecificationError(
            f"{kind} {name!r}: type {typ!r} is not valid{extra}; valid types: {valid_txt}"
        )
    return name, typ


def _parse_loop(elem: ET.Element, index: int) -> Loop:
    name, typ = _name_and_type(elem, "loop", index, LOOP_TYPES)
    ctx = f"loop {name!r}"
    ends = {}
    for side in ("predecessor", "successor"):
        side_elem = _single_child(elem, side, ctx, required=True)
        link = _required_attr(side_elem, "link", f"{ctx}: <{side}>")
        ends[side] = (link, _parse_origin(side_elem, f"{ctx}: <{side}>"))
    axis_elem = _single_child(elem, "axis", ctx, required=False)
    axis = _parse_vec3(None if axis_elem is None else axis_elem.get("xyz"), f"{ctx}: <axis xyz>",
                       default="1 0 0")
    if not np.any(axis):
        raise LoopSpecificationError(f"{ctx}: <axis xyz> is the zero vector; give a direction")
    return Loop(
        name=name,
        type=typ,
        predecessor_link=ends["predecessor"][0],
        predecessor_origin=ends["predecessor"][1],
        successor_link=ends["successor"][0],
        successor_origin=ends["successor"][1],
        axis=axis,
    )


def _parse_coupling(elem: ET.Element, index: int) -> AzimuthCoupling:
    name, _typ = _name_and_type(elem, "coupling", index, COUPLING_TYPES)
    ctx = f"coupling {name!r}"
    joint_elem = _single_child(elem, "joint", ctx, required=True)
    joint = _required_attr(joint_elem, "name", f"{ctx}: <joint>")
    point_elem = _single_child(elem, "point", ctx, required=True)
    link = _required_attr(point_elem, "link", f"{ctx}: <point>")
    point = _parse_vec3(point_elem.get("xyz"), f"{ctx}: <point xyz>")
    vectors = {}
    for tag in ("axis", "reference"):
        vec_elem = _single_child(elem, tag, ctx, required=True)
        vec = _parse_vec3(vec_elem.get("xyz"), f"{ctx}: <{tag} xyz>", default=None)
        if not np.any(vec):
            raise LoopSpecificationError(f"{ctx}: <{tag} xyz> is the zero vector; give a direction")
        vectors[tag] = vec
    a, r = vectors["axis"] / np.linalg.norm(vectors["axis"]), vectors["reference"]
    if np.linalg.norm(np.cross(a, r / np.linalg.norm(r))) < _PERPENDICULAR_TOL:
        raise LoopSpecificationError(
            f"{ctx}: <reference> is parallel to <axis>; it must be perpendicular to it"
        )
    return AzimuthCoupling(name=name, joint=joint, link=link, point=point, axis=vectors["axis"],
                           reference=vectors["reference"])


def parse_loops(xml_text: str) -> tuple[tuple[Loop, ...], tuple[AzimuthCoupling, ...]]:
    """Parse the ``<loop>`` and ``<coupling>`` elements of a URDF text.

    Only the syntax is checked here (names, types, poses, axes, duplicates, a loop on a single
    link); whether the links and joints exist is checked by :func:`load_urdf`.

    Args:
        xml_text: The URDF document (root element ``<robot>``).

    Returns:
        ``(loops, couplings)`` in file order.

    Raises:
        LoopSpecificationError: The text is not a URDF robot or an element is malformed.
    """
    return _parse_elements(_parse_root(xml_text), stacklevel=3)


def _parse_elements(
    root: ET.Element, stacklevel: int
) -> tuple[tuple[Loop, ...], tuple[AzimuthCoupling, ...]]:
    direct = set()
    loops: list[Loop] = []
    couplings: list[AzimuthCoupling] = []
    seen: dict[str, str] = {}
    counts = {"loop": 0, "coupling": 0}
    for child in root:
        if child.tag not in ("loop", "coupling"):
            continue
        direct.add(id(child))
        counts[child.tag] += 1
        item = (_parse_loop if child.tag == "loop" else _parse_coupling)(child, counts[child.tag])
        if item.name in seen:
            raise LoopSpecificationError(
                f"{child.tag} {item.name!r}: duplicate name, a <{seen[item.name]}> of that name "
                "comes earlier; names must be unique among loops and couplings"
            )
        seen[item.name] = child.tag
        (loops if child.tag == "loop" else couplings).append(item)
    for tag in ("loop", "coupling"):
        for elem in root.iter(tag):
            if id(elem) not in direct:
                warnings.warn(
                    f"<{tag} name={elem.get('name')!r}> is not a direct child of <robot> and is "
                    "ignored; loops and couplings must be placed directly under <robot>",
                    UserWarning,
                    stacklevel=stacklevel,
                )
    return tuple(loops), tuple(couplings)


# --------------------------------------------------------------------------------------------
# Model building
# --------------------------------------------------------------------------------------------
def _body_frame(model: pin.Model, link: str, ctx: str, body_names: list[str]) -> int:
    if not model.existFrame(link, pin.BODY):
        raise LoopSpecificationError(f"{ctx} names link {link!r}, which does not exist; "
                                     + _hint(link, body_names))
    return model.getFrameId(link, pin.BODY)


def _add_frame(model: pin.Model, name: str, body_id: int, offset: pin.SE3, ctx: str) -> int:
    if model.existFrame(name):
        raise LoopSpecificationError(
            f"{ctx}: the frame name {name!r} the loader would add already exists in the model; "
            "rename the loop/coupling or the conflicting link/joint"
        )
    body = model.frames[body_id]
    frame = pin.Frame(name, body.parentJoint, body_id, body.placement * offset, pin.OP_FRAME)
    return model.addFrame(frame, False)


def _check_coupling_joint(model: pin.Model, c: AzimuthCoupling, xml_joints: dict[str, str]) -> None:
    ctx = f"coupling {c.name!r}: <joint name>"
    if not model.existJointName(c.joint):
        if c.joint in xml_joints:
            raise LoopSpecificationError(
                f"{ctx} names joint {c.joint!r} of URDF type {xml_joints[c.joint]!r}, which "
                "Pinocchio does not keep as a joint; an azimuth coupling needs a 1-DoF revolute "
                "joint (URDF type 'revolute')"
            )
        names = [n for n in model.names if n != "universe"]
        raise LoopSpecificationError(
            f"{ctx} names joint {c.joint!r}, which does not exist; " + _hint(c.joint, names)
        )
    jmodel = model.joints[model.getJointId(c.joint)]
    kind = jmodel.shortname()
    if kind not in _REVOLUTE_1DOF or jmodel.nq != 1 or jmodel.nv != 1:
        urdf_type = xml_joints.get(c.joint, "?")
        raise LoopSpecificationError(
            f"{ctx} names joint {c.joint!r} (URDF type {urdf_type!r}, Pinocchio {kind}, "
            f"nq={jmodel.nq}, nv={jmodel.nv}); an azimuth coupling needs a 1-DoF revolute joint "
            f"(URDF type 'revolute', Pinocchio {'/'.join(_REVOLUTE_1DOF)})"
        )


def load_urdf(
    source: str | os.PathLike,
    *,
    from_string: bool = False,
    gravity: Any = None,
    root_joint: pin.JointModel | None = None,
) -> ClosedChainModel:
    """Load a URDF with loop closures into a Pinocchio model plus its loops and couplings.

    The tree is built by Pinocchio's own URDF parser (``pin.buildModelFromXML``), so a URDF
    without loops gives exactly the model of ``pin.buildModelFromUrdf``.

    Args:
        source: Path of the URDF file, or the URDF text itself when ``from_string`` is true.
        from_string: Treat ``source`` as the XML text.
        gravity: Optional (3,) gravity vector in the world frame (m/s^2) that replaces
            ``model.gravity.linear`` (Pinocchio's default is (0, 0, -9.81)).
        root_joint: Optional Pinocchio joint model placed between the world and the root link
            (for example ``pin.JointModelFreeFlyer()``); ``None`` fixes the root link to the world.

    Returns:
        The :class:`ClosedChainModel`.

    Raises:
        FileNotFoundError: ``source`` is a path that does not exist.
        LoopSpecificationError: The document is not a URDF robot, Pinocchio cannot build it, or a
            loop/coupling is malformed or names a missing link or joint.
        ParameterError: ``gravity`` does not have 3 entries.
        NonFiniteInputError: ``gravity`` contains NaN or infinity.
    """
    if from_string:
        text = source
        where = "the URDF string"
    else:
        path = Path(source)
        try:
            is_file = path.is_file()
        except (OSError, ValueError):  # e.g. a name too long for the file system
            is_file = False
        if not is_file:
            hint = ""
            if isinstance(source, str) and source.lstrip().startswith("<"):
                hint = " (it looks like XML: pass from_string=True)"
            raise FileNotFoundError(f"URDF file not found: {str(source)[:200]!r}{hint}")
        text = path.read_text(encoding="utf-8")
        where = str(path)
    root = _parse_root(text)
    loops, couplings = _parse_elements(root, stacklevel=3)

    grav = None
    if gravity is not None:
        grav = np.asarray(gravity, dtype=float).reshape(-1)
        if grav.shape != (3,):
            raise ParameterError(
                f"gravity must have 3 entries (m/s^2), got shape {np.shape(gravity)}"
            )
        if not np.all(np.isfinite(grav)):
            raise NonFiniteInputError(f"gravity contains NaN or infinity: {grav}")

    try:
        if root_joint is None:
            model = pin.buildModelFromXML(text)
        else:
            model = pin.buildModelFromXML(text, root_joint)
    except (RuntimeError, ValueError) as exc:
        raise LoopSpecificationError(
            f"Pinocchio could not build a model from {where}: {exc}"
        ) from exc
    if grav is not None:
        model.gravity.linear = grav

    body_names = [f.name for f in model.frames if f.type == pin.BODY]
    xml_joints = {j.get("name"): j.get("type") for j in root.findall("joint")}

    loop_frames = []
    for loop in loops:
        ctx = f"loop {loop.name!r}"
        b1 = _body_frame(model, loop.predecessor_link, f"{ctx}: <predecessor link>", body_names)
        b2 = _body_frame(model, loop.successor_link, f"{ctx}: <successor link>", body_names)
        j1, j2 = model.frames[b1].parentJoint, model.frames[b2].parentJoint
        if j1 == j2:
            raise LoopSpecificationError(
                f"{ctx}: links {loop.predecessor_link!r} and {loop.successor_link!r} are rigidly "
                f"attached to the same joint {model.names[j1]!r} (merged through fixed joints), so "
                "the loop constrains nothing; a loop must join links on different joints"
            )
        f1 = _add_frame(model, f"{loop.name}__predecessor", b1, loop.predecessor_origin, ctx)
        f2 = _add_frame(model, f"{loop.name}__successor", b2, loop.successor_origin, ctx)
        loop_frames.append((f1, f2))

    coupling_frames = []
    for c in couplings:
        _check_coupling_joint(model, c, xml_joints)
        b = _body_frame(model, c.link, f"coupling {c.name!r}: <point link>", body_names)
        offset = pin.SE3(np.eye(3), np.array(c.point))
        ctx = f"coupling {c.name!r}"
        coupling_frames.append(_add_frame(model, f"{c.name}__point", b, offset, ctx))

    return ClosedChainModel(
        model=model,
        loops=loops,
        couplings=couplings,
        loop_frames=tuple(loop_frames),
        coupling_frames=tuple(coupling_frames),
    )
