"""Reading a URDF with loop closures and azimuth couplings: :func:`parse_loops`, :func:`load_urdf`.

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

The signs of the residuals and multipliers with Pinocchio are in :mod:`tripod.closed_chain.chain`.

Every malformed element raises :class:`tripod.exceptions.LoopSpecificationError` with a message
that names the loop or coupling, the element or attribute, and what would be valid.

Example:
    >>> from tripod.closed_chain import load_urdf
    >>> ccm = load_urdf("tests/data/fourbar.urdf")                  # doctest: +SKIP
    >>> cms = ccm.constraint_models()                               # doctest: +SKIP
"""

from __future__ import annotations

import difflib
import math
import os
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from tripod.closed_chain.chain import ClosedChainModel
from tripod.closed_chain.elements import (
    COUPLING_TYPES,
    LOOP_TYPES,
    PERPENDICULAR_TOL,
    AzimuthCoupling,
    Loop,
)
from tripod.exceptions import LoopSpecificationError, NonFiniteInputError, ParameterError

__all__ = ["load_urdf", "parse_loops"]

# URDF+ loop-joint types we deliberately do not support, to give a precise message.
_URDF_PLUS_TYPES = ("revolute", "continuous", "prismatic", "planar", "floating")
# Pinocchio joint models with one configuration variable that is an angle (rad).
_REVOLUTE_1DOF = ("JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned")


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
    if np.linalg.norm(np.cross(a, r / np.linalg.norm(r))) < PERPENDICULAR_TOL:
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


def _read_source(source: str | os.PathLike, from_string: bool) -> tuple[str, str]:
    """The URDF text and a name of where it came from (for messages)."""
    if from_string:
        return source, "the URDF string"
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
    return path.read_text(encoding="utf-8"), str(path)


def _gravity_vector(gravity: Any) -> np.ndarray | None:
    """``gravity`` as a finite (3,) vector, m/s^2, or ``None``."""
    if gravity is None:
        return None
    grav = np.asarray(gravity, dtype=float).reshape(-1)
    if grav.shape != (3,):
        raise ParameterError(
            f"gravity must have 3 entries (m/s^2), got shape {np.shape(gravity)}"
        )
    if not np.all(np.isfinite(grav)):
        raise NonFiniteInputError(f"gravity contains NaN or infinity: {grav}")
    return grav


def _build_tree(text: str, root_joint: pin.JointModel | None, where: str) -> pin.Model:
    """The tree by Pinocchio's own URDF parser."""
    try:
        if root_joint is None:
            return pin.buildModelFromXML(text)
        return pin.buildModelFromXML(text, root_joint)
    except (RuntimeError, ValueError) as exc:
        raise LoopSpecificationError(
            f"Pinocchio could not build a model from {where}: {exc}"
        ) from exc


def _add_loop_frames(model: pin.Model, loop: Loop, body_names: list[str]) -> tuple[int, int]:
    """Add the two loop frames of ``loop`` to ``model``; their ids (predecessor, successor)."""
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
    return f1, f2


def _add_coupling_frame(model: pin.Model, c: AzimuthCoupling, body_names: list[str],
                        xml_joints: dict[str, str]) -> int:
    """Check the coupled joint and add the frame of the coupling's point; its id."""
    _check_coupling_joint(model, c, xml_joints)
    b = _body_frame(model, c.link, f"coupling {c.name!r}: <point link>", body_names)
    offset = pin.SE3(np.eye(3), np.array(c.point))
    return _add_frame(model, f"{c.name}__point", b, offset, f"coupling {c.name!r}")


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
    text, where = _read_source(source, from_string)
    root = _parse_root(text)
    loops, couplings = _parse_elements(root, stacklevel=3)
    grav = _gravity_vector(gravity)
    model = _build_tree(text, root_joint, where)
    if grav is not None:
        model.gravity.linear = grav
    body_names = [f.name for f in model.frames if f.type == pin.BODY]
    xml_joints = {j.get("name"): j.get("type") for j in root.findall("joint")}
    loop_frames = [_add_loop_frames(model, loop, body_names) for loop in loops]
    coupling_frames = [_add_coupling_frame(model, c, body_names, xml_joints) for c in couplings]
    return ClosedChainModel(
        model=model,
        loops=loops,
        couplings=couplings,
        loop_frames=tuple(loop_frames),
        coupling_frames=tuple(coupling_frames),
    )
