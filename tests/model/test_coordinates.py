"""Tests of :mod:`tripod.model.coordinates`: the one-to-one map between the paper's 16
coordinates and the model's ``q``, and the reduced model's implied angles."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from sampling import points

from tripod.model import kinematics as kin
from tripod.model.coordinates import JOINT_OF, PAPER_COORDINATES, CoordinateMap


def test_paper_map_is_one_to_one(full):
    """Each paper coordinate is one joint of the full model, and the map is a permutation."""
    assert sorted(full.coords.index.tolist()) == list(range(16))
    for k, name in enumerate(PAPER_COORDINATES):
        jid = full.model.getJointId(JOINT_OF[name])
        assert full.model.idx_qs[jid] == full.coords.index[k]
    x = np.arange(16.0)
    np.testing.assert_array_equal(full.to_paper(full.from_paper(x)), x)


@settings(max_examples=50, deadline=None)
@given(points)
def test_paper_vector_holds_the_paper_quantities(full, reduced, p):
    """In the paper order, entries 7-9 are M, 10 is gamma = atan(x/z), 11 is psi = -gamma for the
    default gripper, 14-16 the leg lengths; the reduced model implies the same gamma and psi."""
    q = full.inverse_kinematics(p)
    x = full.to_paper(q)
    np.testing.assert_allclose(x[6:9], p)
    assert x[9] == pytest.approx(np.arctan(p[0] / p[2]), abs=1e-15)
    assert x[10] == pytest.approx(-x[9], abs=1e-15)
    np.testing.assert_allclose(x[13:16], kin.leg_lengths(full.params, p))
    xr = reduced.paper_state(reduced.inverse_kinematics(p))
    np.testing.assert_allclose(xr, x, atol=1e-15)


def test_from_paper_inverts_to_paper(full, reduced):
    """from_paper(to_paper(x)) = x for both variants; the reduced map drops the four gripper
    coordinates it lacks (index -1) and to_paper fills them with 0."""
    rng = np.random.default_rng(4)
    for robot in (full, reduced):
        x = rng.normal(size=robot.nq)
        np.testing.assert_array_equal(robot.coords.from_paper(robot.coords.to_paper(x)), x)
    missing = [PAPER_COORDINATES[k] for k in np.flatnonzero(~reduced.coords.present)]
    assert missing == ["gamma", "psi", "alpha", "beta"]
    assert np.all(reduced.coords.to_paper(np.ones(reduced.nq))[9:13] == 0.0)


def test_reduced_paper_state_implies_gamma_and_its_rates(reduced):
    """to_paper_state fills gamma = atan2(x, z) and psi = -gamma, with their rates, from M's."""
    q, v, a = reduced.state_from_point([0.1, 0.05, 0.95], [0.05, 0.0, -0.03], [0.2, 0.0, 0.1])
    x, xd, xdd = reduced.paper_state(q, v, a)
    g, dg, ddg = kin.constructive_angle(x[6:9], xd[6:9], xdd[6:9])
    np.testing.assert_array_equal([x[9], xd[9], xdd[9]], [g, dg, ddg])
    np.testing.assert_array_equal([x[10], xd[10], xdd[10]], [-g, -dg, -ddg])
    assert x[9] == pytest.approx(math.atan2(0.1, 0.95), abs=1e-15)


def test_bad_sizes_are_refused(full):
    """A paper vector must have 16 entries; a model with multi-DoF joints is refused."""
    with pytest.raises(ValueError, match="16 entries"):
        full.coords.from_paper(np.zeros(15))
    free = pin.buildModelFromXML('<robot name="b"><link name="base"/></robot>',
                                 pin.JointModelFreeFlyer())
    with pytest.raises(ValueError, match="1-DoF"):
        CoordinateMap(free)
