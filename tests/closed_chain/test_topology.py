"""Tests of :mod:`tripod.closed_chain.topology`: the split of a tree into topology and numbers."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from tripod.closed_chain import load_urdf
from tripod.closed_chain.topology import PARAMS_PER_JOINT, TreeTopology
from tripod.exceptions import ParameterError
from tripod.model.urdf_gen import generate_urdf
from tripod.parameters import Parameters


def _model(**over) -> pin.Model:
    p = Parameters().replace(**over)
    return load_urdf(generate_urdf(p, node_chain="polar"), from_string=True).model


def test_other_numbers_same_topology():
    """A heavier payload or a wider base changes the numbers, not the topology."""
    a, b = _model(), _model(m_w=4.0, OB=0.35)
    assert TreeTopology(a) == TreeTopology(b)
    TreeTopology(a).check_model(b)  # no error
    pa, pb = TreeTopology(a).parameter_vector(a), TreeTopology(b).parameter_vector(b)
    assert pa.shape == (PARAMS_PER_JOINT * 15 + 3,) and not np.array_equal(pa, pb)


def test_parameter_vector_layout():
    """Per joint: translation, mass, com, central inertia (Ixx Ixy Iyy Ixz Iyz Izz); gravity."""
    m = _model()
    pv = TreeTopology(m).parameter_vector(m)
    j = m.getJointId("gripper_beta")
    b = pv[PARAMS_PER_JOINT * (j - 1):PARAMS_PER_JOINT * j]
    Y = m.inertias[j]
    np.testing.assert_array_equal(b[:3], m.jointPlacements[j].translation)
    assert b[3] == Y.mass
    np.testing.assert_array_equal(b[4:7], Y.lever)
    I = Y.inertia
    np.testing.assert_array_equal(b[7:], [I[0, 0], I[0, 1], I[1, 1], I[0, 2], I[1, 2], I[2, 2]])
    np.testing.assert_array_equal(pv[-3:], m.gravity.linear)


def test_a_different_topology_is_refused():
    """The cartesian node chain (x, y, z sliders and gamma) is not the polar one."""
    polar = _model()
    cart = load_urdf(generate_urdf(Parameters()), from_string=True).model
    with pytest.raises(ParameterError, match="regenerate"):
        TreeTopology(polar).check_model(cart)


def test_branches_of_the_tripod():
    """Three legs of three joints hang from the base, and the node chain of six."""
    assert TreeTopology(_model()).branches() == [[0, 1, 2], [3, 4, 5], [6, 7, 8],
                                                 [9, 10, 11, 12, 13, 14]]
