"""Tests of :class:`tripod.Tripod` (:mod:`tripod.model.robot`): variants, overrides, kinematics
wrappers, energies and input validation."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import tripod
from tripod.model import kinematics as kin


def test_variants_have_documented_sizes(full, reduced):
    """full: 16 coordinates and 10 constraint rows; reduced: 12 and 9."""
    assert (full.nq, full.rows.dim) == (16, 10)
    assert (reduced.nq, reduced.rows.dim) == (12, 9)


def test_unknown_variant_and_parameter_refused():
    """A bad variant or parameter name raises ParameterError naming the valid choices."""
    with pytest.raises(tripod.ParameterError, match="variant must be one of"):
        tripod.Tripod("half")
    with pytest.raises(tripod.ParameterError, match="unknown parameter"):
        tripod.Tripod("full", payload=3.0)


def test_override_changes_dynamics():
    """A heavier payload needs larger holding forces (|F| grows with m_w)."""
    light, heavy = tripod.Tripod("reduced", m_w=0.0), tripod.Tripod("reduced", m_w=5.0)
    p, z = [0.05, 0.07, 0.9], np.zeros(3)
    F_light = light.inverse_dynamics(*light.state_from_point(p, z, z)).F
    F_heavy = heavy.inverse_dynamics(*heavy.state_from_point(p, z, z)).F
    assert np.all(np.abs(F_heavy) > np.abs(F_light))


def test_forward_kinematics_inverts_lengths(full):
    """forward_kinematics(lengths(IK(p))) = p."""
    p = np.array([0.2, 0.1, 0.95])
    q = full.inverse_kinematics(p)
    np.testing.assert_allclose(full.forward_kinematics(full.lengths(q)), p, atol=1e-13)


def test_point_E_below_M_with_default_gripper(full, reduced):
    """E is l_E straight below M when the gripper keeps its world orientation."""
    p = np.array([0.2, 0.1, 0.95])
    for robot in (full, reduced):
        q = robot.inverse_kinematics(p)
        np.testing.assert_allclose(robot.point_E(q), p + [0, 0, robot.params.l_E], atol=1e-14)


def test_point_E_follows_gripper_rotation(full):
    """With alpha tilted, E = M + l_E R_g e_z, R_g = Ry(gamma) Ry(psi) Rx(alpha) Rz(beta)."""
    p = np.array([0.1, 0.05, 0.95])
    g = np.array([0.2, 0.4, -0.3])
    q = full.inverse_kinematics(p, g)
    gamma = np.arctan2(p[0], p[2])
    R = kin.gripper_rotation(gamma, *g)
    np.testing.assert_allclose(full.point_E(q), p + full.params.l_E * R[:, 2], atol=1e-14)


def test_gripper_angle_beyond_servo_range_refused(full):
    """A gripper angle beyond +-90 deg raises JointLimitError naming it."""
    with pytest.raises(tripod.JointLimitError, match="alpha"):
        full.inverse_kinematics([0.1, 0.05, 0.95], [0.0, 1.7, 0.0])


def test_unreachable_point_names_leg(full):
    """A point beyond the stroke raises StrokeError naming the leg and the margin in mm."""
    with pytest.raises(tripod.StrokeError, match=r"leg 3: .* by \d+\.\d+ mm"):
        full.inverse_kinematics([0.3, 0.0, 1.1])


def test_near_singular_pose_is_reported(full):
    """singularity_measure warns (NearSingularWarning) close to the base plane, not in the
    working region."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        full.singularity_measure([0.0347, 0.0696, 0.868])
    with pytest.warns(tripod.NearSingularWarning):
        full.singularity_measure([0.0, 0.1, 0.001])


def test_energy_of_rest_is_potential_only(full):
    """At rest T = 0 and V = -sum m g z_c < 0 with z down."""
    q = full.inverse_kinematics([0.05, 0.07, 0.9])
    T, V = full.energy(q, np.zeros(full.nq))
    assert T == 0.0
    assert V < 0.0


def test_reduced_refuses_servo_torques(reduced):
    """The reduced model has no servos."""
    q = reduced.inverse_kinematics([0.05, 0.07, 0.9])
    with pytest.raises(tripod.ParameterError, match="no servos"):
        reduced.forward_dynamics(q, np.zeros(12), np.zeros(3), np.zeros(3))


def test_wrong_vector_size_refused(full):
    """A q of the wrong size is refused with a message naming it."""
    with pytest.raises(ValueError, match="q must be a vector of 16"):
        full.lengths(np.zeros(12))
