"""Tests of :mod:`tripod.closed_chain.urdf`, the URDF + loop-closure reader.

1. An ordinary URDF from example-robot-data loads exactly as ``pin.buildModelFromUrdf`` loads it.
2. Each malformed loop/coupling raises ``LoopSpecificationError`` naming the element and problem.
3. ``parse_loops`` on a tiny string.
"""

from __future__ import annotations

import importlib.metadata
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from tripod.closed_chain import (
    LOOP_TYPES,
    AzimuthCoupling,
    Loop,
    load_urdf,
    parse_loops,
)
from tripod.exceptions import LoopSpecificationError, NonFiniteInputError, ParameterError

DATA = Path(__file__).resolve().parents[1] / "data"


FOURBAR = DATA / "fourbar.urdf"


FOURBAR_TEXT = FOURBAR.read_text(encoding="utf-8")


def _erd_urdf(relative: str) -> Path:
    """Path of a URDF shipped by example-robot-data (6.x has no Python module, only files)."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        pytest.skip("example-robot-data is not installed (dev extra)")
    path = Path(str(dist.locate_file(f"cmeel.prefix/share/example-robot-data/robots/{relative}")))
    if not path.is_file():
        try:  # example-robot-data <= 4 shipped a Python module with getModelPath
            import example_robot_data as erd  # noqa: PLC0415 -- optional, old releases only

            path = Path(erd.getModelPath(relative)) / relative.lstrip("/")
        except ImportError:
            pass
    if not path.is_file():
        pytest.skip(f"example-robot-data has no {relative}")
    return path


def _with(text: str, old: str, new: str) -> str:
    """Replace the single occurrence of ``old`` (a test that replaced nothing would be vacuous)."""
    assert text.count(old) == 1, f"test set-up: {old!r} occurs {text.count(old)} times"
    return text.replace(old, new)


ERD_ROBOTS = ["ur_description/urdf/ur5_robot.urdf", "panda_description/urdf/panda.urdf"]


@pytest.mark.parametrize("relative", ERD_ROBOTS)
def test_ordinary_urdf_loads_exactly_like_pinocchio(relative):
    """A URDF without loops gives the very model of pin.buildModelFromUrdf, field by field."""
    path = _erd_urdf(relative)
    ref = pin.buildModelFromUrdf(str(path))
    ccm = load_urdf(path)
    m = ccm.model
    assert (m.name, m.nq, m.nv, m.njoints, m.nframes) == (
        ref.name, ref.nq, ref.nv, ref.njoints, ref.nframes
    )
    assert list(m.names) == list(ref.names)
    assert [j.shortname() for j in m.joints] == [j.shortname() for j in ref.joints]
    assert list(m.parents) == list(ref.parents)
    for a, b in zip(m.jointPlacements, ref.jointPlacements, strict=True):
        assert np.array_equal(a.homogeneous, b.homogeneous)
    for a, b in zip(m.inertias, ref.inertias, strict=True):
        assert np.array_equal(a.toDynamicParameters(), b.toDynamicParameters())
    for attr in ("lowerPositionLimit", "upperPositionLimit", "velocityLimit", "effortLimit",
                 "damping", "friction", "armature"):
        assert np.array_equal(getattr(m, attr), getattr(ref, attr)), attr
    assert [(f.name, f.type, f.parentJoint, f.parentFrame) for f in m.frames] == [
        (f.name, f.type, f.parentJoint, f.parentFrame) for f in ref.frames
    ]
    for a, b in zip(m.frames, ref.frames, strict=True):
        assert np.array_equal(a.placement.homogeneous, b.placement.homogeneous), a.name
    assert np.array_equal(m.gravity.vector, ref.gravity.vector)
    assert m == ref  # Pinocchio's own operator== over every remaining field
    assert ccm.loops == () and ccm.couplings == () and ccm.constraint_dim() == 0
    assert len(ccm.constraint_models()) == 0


def test_ordinary_urdf_from_string_equals_from_path():
    """Loading the text with from_string=True gives the same model as loading the file."""
    path = _erd_urdf(ERD_ROBOTS[0])
    assert load_urdf(path.read_text(), from_string=True).model == load_urdf(path).model


def test_gravity_override_and_validation():
    """gravity replaces model.gravity.linear; a wrong shape or NaN is refused by name."""
    ccm = load_urdf(FOURBAR, gravity=(0.0, 0.0, 9.81))
    assert np.array_equal(ccm.model.gravity.linear, [0.0, 0.0, 9.81])
    with pytest.raises(ParameterError, match="gravity"):
        load_urdf(FOURBAR, gravity=(0.0, 9.81))
    with pytest.raises(NonFiniteInputError, match="gravity"):
        load_urdf(FOURBAR, gravity=(0.0, float("nan"), 9.81))


CRANK_AZIMUTH = """
  <coupling name="crank_azimuth" type="azimuth">
    <joint name="crank_joint"/>
    <point link="crank" xyz="0 0 -0.3"/>
    <axis xyz="0 1 0"/>
    <reference xyz="0 0 -1"/>
  </coupling>
</robot>"""


def _fourbar_with(snippet: str) -> str:
    return _with(FOURBAR_TEXT, "</robot>", snippet)


PRED = '<predecessor link="coupler"><origin xyz="0.5 0 0" rpy="0 0 0"/></predecessor>'


SUCC = '<successor link="rocker_tip"><origin xyz="0 0 0" rpy="0 0 0"/></successor>'


LOOP_OPEN = '<loop name="fourbar_closure" type="spherical">'


LOOP_CASES = {
    # id: (old, new, fragments the message must contain)
    "missing_link": ('predecessor link="coupler"', 'predecessor link="couplr"',
                     ["'fourbar_closure'", "<predecessor link>", "'couplr'", "'coupler'"]),
    "missing_successor_link": ('successor link="rocker_tip"', 'successor link="no_such"',
                               ["'fourbar_closure'", "<successor link>", "'no_such'", "'rocker'"]),
    "bad_type": ('type="spherical"', 'type="ball"',
                 ["'fourbar_closure'", "'ball'", "'fixed'", "'spherical'"]),
    "close_type": ('type="spherical"', 'type="Spherical"', ["did you mean 'spherical'"]),
    "urdf_plus_type": ('type="spherical"', 'type="revolute"',
                       ["'fourbar_closure'", "not supported", "'spherical'"]),
    "missing_type": (LOOP_OPEN, '<loop name="fourbar_closure">',
                     ["'fourbar_closure'", "'type'", "'spherical'"]),
    "missing_name": (LOOP_OPEN, '<loop type="spherical">', ["1st <loop>", "'name'"]),
    "short_xyz": (PRED, PRED.replace('xyz="0.5 0 0"', 'xyz="0.5 0"'),
                  ["'fourbar_closure'", "<predecessor>: <origin xyz>", "'0.5 0'", "3 finite"]),
    "text_xyz": (PRED, PRED.replace('xyz="0.5 0 0"', 'xyz="0.5 0 zero"'),
                 ["'fourbar_closure'", "<origin xyz>", "3 finite"]),
    "inf_xyz": (PRED, PRED.replace('xyz="0.5 0 0"', 'xyz="0.5 inf 0"'),
                ["'fourbar_closure'", "<origin xyz>", "finite"]),
    "nan_rpy": ('<origin xyz="0 0 0" rpy="0 0 0"/></successor>',
                '<origin xyz="0 0 0" rpy="0 nan 0"/></successor>',
                ["'fourbar_closure'", "<successor>: <origin rpy>", "'0 nan 0'", "finite"]),
    "missing_predecessor": (PRED, "", ["'fourbar_closure'", "missing <predecessor>"]),
    "missing_successor": (SUCC, "", ["'fourbar_closure'", "missing <successor>"]),
    "two_predecessors": (PRED, PRED + PRED, ["'fourbar_closure'", "2 <predecessor>"]),
    "predecessor_without_link": (PRED, "<predecessor/>",
                                 ["'fourbar_closure'", "<predecessor>", "'link'"]),
    "two_origins": (PRED, PRED.replace("</predecessor>", '<origin xyz="0 0 0"/></predecessor>'),
                    ["'fourbar_closure'", "<predecessor>", "2 <origin>"]),
    "zero_axis": ('<axis xyz="0 1 0"/>\n  </loop>', '<axis xyz="0 0 0"/>\n  </loop>',
                  ["'fourbar_closure'", "<axis xyz>", "zero"]),
    "same_link": ('successor link="rocker_tip"', 'successor link="coupler"',
                  ["'fourbar_closure'", "same link", "'coupler'"]),
    "same_joint": ('predecessor link="coupler"', 'predecessor link="rocker"',
                   ["'fourbar_closure'", "'rocker'", "'rocker_tip'", "same joint"]),
    "duplicate_name": ("</robot>", f"  {LOOP_OPEN}{PRED}{SUCC}</loop>\n</robot>",
                       ["'fourbar_closure'", "duplicate"]),
    "duplicate_with_coupling": ("</robot>", CRANK_AZIMUTH.replace("crank_azimuth",
                                                                  "fourbar_closure"),
                                ["coupling 'fourbar_closure'", "duplicate", "<loop>"]),
    "frame_name_clash": ('<link name="ground"/>',
                         '<link name="ground"/><link name="fourbar_closure__successor"/>'
                         '<joint name="clash" type="fixed"><parent link="ground"/>'
                         '<child link="fourbar_closure__successor"/></joint>',
                         ["'fourbar_closure'", "'fourbar_closure__successor'", "already exists"]),
}


@pytest.mark.parametrize("case", sorted(LOOP_CASES))
def test_malformed_loop_is_refused_with_a_clear_message(case):
    """Each malformed <loop> variant raises LoopSpecificationError naming loop and problem."""
    old, new, fragments = LOOP_CASES[case]
    text = _with(FOURBAR_TEXT, old, new)
    with pytest.raises(LoopSpecificationError) as info:
        load_urdf(text, from_string=True)
    message = str(info.value)
    missing = [f for f in fragments if f not in message]
    assert not missing, f"message {message!r} lacks {missing}"


COUPLING_CASES = {
    "missing_joint": ('<joint name="crank_joint"/>', '<joint name="crank_jont"/>',
                      ["'crank_azimuth'", "<joint name>", "'crank_jont'", "'crank_joint'"]),
    "fixed_joint": ('<joint name="crank_joint"/>', '<joint name="rocker_tip_joint"/>',
                    ["'crank_azimuth'", "'rocker_tip_joint'", "'fixed'", "1-DoF revolute"]),
    "no_joint_element": ('<joint name="crank_joint"/>', "", ["'crank_azimuth'", "missing <joint>"]),
    "joint_without_name": ('<joint name="crank_joint"/>', "<joint/>",
                           ["'crank_azimuth'", "<joint>", "'name'"]),
    "missing_point_link": ('<point link="crank"', '<point link="cranc"',
                           ["'crank_azimuth'", "<point link>", "'cranc'", "'crank'"]),
    "no_point": ('<point link="crank" xyz="0 0 -0.3"/>', "",
                 ["'crank_azimuth'", "missing <point>"]),
    "bad_point_xyz": ('<point link="crank" xyz="0 0 -0.3"/>',
                      '<point link="crank" xyz="0 0 -0.3 1"/>',
                      ["'crank_azimuth'", "<point xyz>", "3 finite"]),
    "bad_type": ('type="azimuth"', 'type="gear"', ["'crank_azimuth'", "'gear'", "'azimuth'"]),
    "zero_axis": ('<axis xyz="0 1 0"/>\n    <reference', '<axis xyz="0 0 0"/>\n    <reference',
                  ["'crank_azimuth'", "<axis xyz>", "zero"]),
    "no_reference": ('<reference xyz="0 0 -1"/>', "", ["'crank_azimuth'", "missing <reference>"]),
    "reference_without_xyz": ('<reference xyz="0 0 -1"/>', "<reference/>",
                              ["'crank_azimuth'", "<reference xyz>", "missing"]),
    "parallel_reference": ('<reference xyz="0 0 -1"/>', '<reference xyz="0 -2 0"/>',
                           ["'crank_azimuth'", "parallel"]),
    "oblique_reference": ('<reference xyz="0 0 -1"/>', '<reference xyz="0 0.1 -1"/>',
                          ["'crank_azimuth'", "perpendicular"]),
}


@pytest.mark.parametrize("case", sorted(COUPLING_CASES))
def test_malformed_coupling_is_refused_with_a_clear_message(case):
    """Each malformed <coupling> variant raises LoopSpecificationError naming it and the problem."""
    old, new, fragments = COUPLING_CASES[case]
    text = _with(_fourbar_with(CRANK_AZIMUTH), old, new)
    with pytest.raises(LoopSpecificationError) as info:
        load_urdf(text, from_string=True)
    message = str(info.value)
    missing = [f for f in fragments if f not in message]
    assert not missing, f"message {message!r} lacks {missing}"


def test_coupling_on_a_continuous_joint_is_refused():
    """A continuous joint (nq = 2) cannot carry an azimuth coupling: the message says why."""
    text = _with(_fourbar_with(CRANK_AZIMUTH), 'name="crank_joint" type="revolute"',
                 'name="crank_joint" type="continuous"')
    with pytest.raises(LoopSpecificationError, match=r"'crank_azimuth'.*'continuous'.*nq=2"):
        load_urdf(text, from_string=True)


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ('<sdf version="1.6"><model name="m"/></sdf>', "root element is <sdf>, expected <robot>"),
        ("<robot name='x'><link name='a'></robot>", "not well-formed XML"),
        (_with(FOURBAR_TEXT, '<parent link="crank"/>', '<parent link="nolink"/>'),
         "Pinocchio could not build"),
    ],
    ids=["not_a_robot", "not_xml", "broken_tree"],
)
def test_non_urdf_documents_are_refused(text, fragment):
    """An XML that is not a URDF robot, or that Pinocchio cannot build, is refused clearly."""
    with pytest.raises(LoopSpecificationError, match=fragment):
        load_urdf(text, from_string=True)


def test_missing_file_hints_at_from_string():
    """Passing XML text without from_string=True raises FileNotFoundError with a hint."""
    with pytest.raises(FileNotFoundError, match="from_string=True"):
        load_urdf(FOURBAR_TEXT)


def test_nested_loop_is_ignored_with_a_warning():
    """A <loop> that is not a direct child of <robot> is ignored, with a UserWarning."""
    nested = f"<gazebo>{LOOP_OPEN.replace('fourbar_closure', 'stray')}{PRED}{SUCC}</loop></gazebo>"
    text = _with(FOURBAR_TEXT, "</robot>", nested + "\n</robot>")
    with pytest.warns(UserWarning, match="'stray'.*not a direct child of <robot>"):
        loops, _ = parse_loops(text)
    assert [lp.name for lp in loops] == ["fourbar_closure"]


TINY = """<robot name="tiny">
  <loop name="ball" type="spherical">
    <predecessor link="a"><origin xyz="1 2 3" rpy="0.1 0.2 0.3"/></predecessor>
    <successor link="b"/>
  </loop>
  <loop name="weld" type="fixed">
    <predecessor link="b"><origin xyz="0 0 1"/></predecessor>
    <successor link="c"><origin rpy="0 0 1.5707963267948966"/></successor>
    <axis xyz="0 0 2"/>
  </loop>
  <coupling name="az" type="azimuth">
    <joint name="j"/><point link="c" xyz="0.1 0 0"/><axis xyz="0 1 0"/><reference xyz="0 0 1"/>
  </coupling>
</robot>"""


def test_parse_loops_on_a_tiny_string():
    """parse_loops reads names, types, links, URDF-convention origins, unit axes and defaults."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        loops, couplings = parse_loops(TINY)
    assert [(lp.name, lp.type, lp.predecessor_link, lp.successor_link) for lp in loops] == [
        ("ball", "spherical", "a", "b"), ("weld", "fixed", "b", "c")
    ]
    ball, weld = loops
    assert np.array_equal(ball.predecessor_origin.translation, [1.0, 2.0, 3.0])
    assert np.allclose(ball.predecessor_origin.rotation, pin.rpy.rpyToMatrix(0.1, 0.2, 0.3),
                       atol=1e-15)
    assert ball.successor_origin.isIdentity()  # no <origin>: identity
    assert np.array_equal(ball.axis, [1.0, 0.0, 0.0])  # no <axis>: URDF default
    assert np.array_equal(weld.axis, [0.0, 0.0, 1.0])  # normalised
    assert np.allclose(weld.successor_origin.rotation @ [1, 0, 0], [0, 1, 0], atol=1e-15)
    assert couplings == (
        AzimuthCoupling("az", "j", "c", np.array([0.1, 0, 0]), np.array([0, 1.0, 0]),
                        np.array([0, 0, 1.0])),
    )
    assert isinstance(ball, Loop) and not ball.axis.flags.writeable



TINY_TREE = """
  <link name="a"/>
  <joint name="ja" type="revolute"><parent link="a"/><child link="b"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <link name="b"><inertial><mass value="1"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="j" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0 0 1"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <link name="c"><inertial><mass value="1"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
</robot>"""


@pytest.mark.parametrize("reference_frame", [pin.LOCAL, pin.LOCAL_WORLD_ALIGNED])
def test_constraint_models_have_loop_types_rows(reference_frame):
    """One constraint per loop: CONTACT_3D/6D with LOOP_TYPES rows, joint1 = predecessor side."""
    ccm = load_urdf(_with(TINY, "</robot>", TINY_TREE), from_string=True)
    m = ccm.model
    cms = ccm.constraint_models(reference_frame)
    assert isinstance(cms, pin.StdVec_RigidConstraintModel) and len(cms) == 2
    data = m.createData()
    pin.computeJointJacobians(m, data, np.zeros(m.nq))
    cds = ccm.constraint_datas(cms)
    for cm, cd, loop, (f1, f2) in zip(cms, cds, ccm.loops, ccm.loop_frames, strict=True):
        assert cm.name == loop.name
        assert cm.residualSize() == LOOP_TYPES[loop.type]
        cm.calc(m, data, cd)
        assert pin.getConstraintJacobian(m, data, cm, cd).shape == (LOOP_TYPES[loop.type], m.nv)
        assert cm.joint1_id == m.frames[f1].parentJoint and cm.joint2_id == m.frames[f2].parentJoint
        assert cm.joint1_placement == m.frames[f1].placement
        assert cm.joint2_placement == m.frames[f2].placement
        assert cm.reference_frame == reference_frame
    assert [cm.type for cm in cms] == [pin.ContactType.CONTACT_3D, pin.ContactType.CONTACT_6D]
    assert ccm.constraint_dim() == 3 + 6 + 1
    # the predecessor frame of "ball" is link a (the world) composed with its origin
    assert np.array_equal(m.frames[ccm.loop_frames[0][0]].placement.translation, [1.0, 2.0, 3.0])
    with pytest.raises(ParameterError, match="reference_frame"):
        ccm.constraint_models(pin.WORLD)
