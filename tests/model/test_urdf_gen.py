"""Tests of :mod:`tripod.model.urdf_gen` and ``urdf/tripod.urdf``: the file and the parameters agree."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from tripod import load_urdf
from tripod.model.urdf_gen import DEFAULT_URDF_PATH, generate_urdf
from tripod.parameters import Parameters


def test_committed_urdf_is_regenerated_exactly():
    """Regenerating the URDF from the default parameters reproduces the committed file
    (rerun ``python -m tripod.model.urdf_gen`` after changing the parameters)."""
    assert DEFAULT_URDF_PATH.read_text() == generate_urdf(Parameters())


@pytest.fixture(scope="module")
def chain():
    return load_urdf(DEFAULT_URDF_PATH)


def test_urdf_structure(chain):
    """16 one-DoF joints, 3 spherical loops at M and the f10 coupling on node_gamma."""
    m = chain.model
    assert (m.nq, m.nv) == (16, 16)
    assert [lp.type for lp in chain.loops] == ["spherical"] * 3
    assert {lp.predecessor_link for lp in chain.loops} == {"leg1_rod", "leg2_rod", "leg3_rod"}
    assert {lp.successor_link for lp in chain.loops} == {"node"}
    (c,) = chain.couplings
    assert c.joint == "node_gamma"
    np.testing.assert_array_equal(c.axis, [0, 1, 0])
    np.testing.assert_array_equal(c.reference, [0, 0, 1])


def test_urdf_inertias_match_parameters(chain):
    """Masses, centres of mass and inertias of the URDF are the parameter set's."""
    p, m = Parameters(), chain.model
    for i in (1, 2, 3):
        housing = m.inertias[m.getJointId(f"leg{i}_delta")]
        assert housing.mass == pytest.approx(p.m_housing)
        np.testing.assert_allclose(housing.lever, [0, 0, p.l0 / 2])
        # inertia about the pivot = I_k transversally, 0 axially (docs/conventions.md section 2)
        about_pivot = housing.inertia + p.m_housing * (p.l0 / 2) ** 2 * np.diag([1, 1, 0])
        np.testing.assert_allclose(about_pivot, np.diag([p.I_k, p.I_k, 0.0]), atol=1e-15)
        rod = m.inertias[m.getJointId(f"leg{i}_prismatic")]
        assert rod.mass == pytest.approx(p.m_rod)
        np.testing.assert_allclose(rod.lever, [0, 0, -p.l0 / 2])
        np.testing.assert_allclose(rod.inertia, np.diag([p.I_r, p.I_r, 0.0]))
    node = m.inertias[m.getJointId("node_gamma")]
    assert node.mass == pytest.approx(p.m4)
    # link 7 carries the payload (fixed joint, merged by Pinocchio)
    tip = m.inertias[m.getJointId("gripper_beta")]
    assert tip.mass == pytest.approx(p.m7 + p.m_w)
    assert tip.lever[2] == pytest.approx((p.m7 * p.l_c7 + p.m_w * p.l_cw) / (p.m7 + p.m_w))
    total = sum(m.inertias[j].mass for j in range(1, m.njoints))
    assert total == pytest.approx(3 * (p.m_housing + p.m_rod) + p.total_node_mass)


def test_urdf_limits_match_parameters(chain):
    """Stroke, LA36 load and speed, servo torque/speed/range and Cardan range are the
    parameters'; rod friction xi is the rods' damping."""
    p, m = Parameters(), chain.model
    for i in (1, 2, 3):
        j = m.idx_qs[m.getJointId(f"leg{i}_prismatic")]
        assert (m.lowerPositionLimit[j], m.upperPositionLimit[j]) == (p.l_min,
                                                                     pytest.approx(p.l_max))
        assert (m.effortLimit[j], m.velocityLimit[j], m.damping[j]) == (p.F_max, p.v_max, p.xi)
        for ang in ("phi", "delta"):
            k = m.idx_qs[m.getJointId(f"leg{i}_{ang}")]
            assert m.upperPositionLimit[k] == pytest.approx(p.cardan_limit)
    for name in ("gripper_psi", "gripper_alpha", "gripper_beta"):
        k = m.idx_qs[m.getJointId(name)]
        assert m.upperPositionLimit[k] == pytest.approx(p.servo_range / 2)
        assert (m.effortLimit[k], m.velocityLimit[k]) == (p.servo_torque, p.servo_speed)


def test_urdf_geometry_places_pivots_and_E(chain):
    """The Cardan pivots are at A, B, C and E is l_E below M at zero angles."""
    p, m = Parameters(), chain.model
    for i, base in enumerate(p.base_points, start=1):
        np.testing.assert_allclose(m.jointPlacements[m.getJointId(f"leg{i}_phi")].translation,
                                   base)
    d = m.createData()
    q = pin.neutral(m)
    q[m.idx_qs[m.getJointId("node_z")]] = 0.9
    pin.framesForwardKinematics(m, d, q)
    np.testing.assert_allclose(d.oMf[m.getFrameId("E")].translation, [0, 0, 0.9 + p.l_E])


def test_overridden_parameters_reach_the_urdf():
    """A changed parameter changes the generated URDF (the model is built from it)."""
    text = generate_urdf(Parameters(m_w=4.5))
    chain = load_urdf(text, from_string=True)
    tip = chain.model.inertias[chain.model.getJointId("gripper_beta")]
    assert tip.mass == pytest.approx(0.2 + 4.5)


def test_urdf_geometry_is_drawable_and_placed():
    """Every moving body carries visual geometry of the real sizes, built by Pinocchio: the base
    triangle's bars join A, B, C, the housings and rods are l0 long, E carries a marker."""
    p = Parameters()
    text = generate_urdf(p)
    chain = load_urdf(text, from_string=True)
    m = chain.model
    visual = pin.buildGeomFromUrdfString(m, text, pin.VISUAL)
    collision = pin.buildGeomFromUrdfString(m, text, pin.COLLISION)
    parents = {m.frames[g.parentFrame].name for g in visual.geometryObjects}
    expected = {"base", "node", "gripper_link5", "gripper_link6", "gripper_link7", "payload", "E"}
    expected |= {f"leg{i}_{part}" for i in (1, 2, 3) for part in ("cardan", "housing", "rod")}
    assert parents == expected
    assert 0 < collision.ngeoms < visual.ngeoms  # the Cardan crosses and E: visual only
    d, gd = m.createData(), visual.createData()
    pin.forwardKinematics(m, d, pin.neutral(m))
    pin.updateGeometryPlacements(m, d, visual, gd)
    base = np.array(p.base_points)
    bars = [k for k, g in enumerate(visual.geometryObjects)
            if m.frames[g.parentFrame].name == "base" and type(g.geometry).__name__ == "Cylinder"]
    assert len(bars) == 3
    for n, k in enumerate(bars):  # a bar's end points (its axis is its local z)
        g, M = visual.geometryObjects[k].geometry, gd.oMg[k]
        ends = {tuple(np.round(M.act(np.array([0, 0, s * g.halfLength])), 12)) for s in (-1, 1)}
        assert ends == {tuple(np.round(base[n], 12)), tuple(np.round(base[(n + 1) % 3], 12))}
    for g in visual.geometryObjects:
        if m.frames[g.parentFrame].name.endswith(("_housing", "_rod")):
            assert 2 * g.geometry.halfLength == pytest.approx(p.l0)
