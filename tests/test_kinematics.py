"""Tests of :mod:`tripod.kinematics`: closed-form IK/FK, rates, Jacobians, workspace checks."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from conftest import accels, points, rates, workspace_point
from hypothesis import given, settings

from tripod import kinematics as kin
from tripod.exceptions import (
    JointLimitError,
    NonFiniteInputError,
    SingularPoseError,
    StrokeError,
    WorkspaceError,
)
from tripod.parameters import Parameters

P = Parameters()


def test_sampling_box_inside_workspace():
    """Every corner and the centre of the test sampling box pass the workspace check."""
    for c in itertools.product((0.0, 1.0), repeat=3):
        kin.check_point(P, workspace_point(*c))
    kin.check_point(P, workspace_point(0.5, 0.5, 0.5))


@settings(max_examples=200, deadline=None)
@given(points)
def test_ik_fk_round_trip(p):
    """FK of the IK lengths returns the point to round-off (|dp| < 1e-12 m)."""
    _, _, l = kin.inverse_kinematics_point(P, p)
    p2 = kin.forward_kinematics_lengths(P, l)
    assert np.max(np.abs(p2 - p)) < 1e-12


@settings(max_examples=100, deadline=None)
@given(points)
def test_ik_angles_place_rod_ends_at_M(p):
    """P_i + l_i R_i e_z = M with R_i = Rx(phi) Ry(delta): the angles are the SPEC's."""
    delta, phi, l = kin.inverse_kinematics_point(P, p)
    for i in range(3):
        R = kin._rx(phi[i]) @ kin._ry(delta[i])
        end = kin.base_points(P)[i] + l[i] * R[:, 2]
        assert np.max(np.abs(end - p)) < 1e-12


def test_fk_of_known_lengths():
    """Three equal lengths put M on the perpendicular bisector planes, below the base."""
    p = kin.forward_kinematics_lengths(P, [1.0, 1.0, 1.0])
    assert p[0] == pytest.approx(0.0, abs=1e-15)
    # |M - A| = |M - B| with x = 0: (y - OA)^2 = OB^2 + y^2 -> y = (OA^2 - OB^2)/(2 OA) = 0
    assert p[1] == pytest.approx(0.0, abs=1e-15)
    assert p[2] == pytest.approx(np.sqrt(1.0 - 0.3**2), rel=1e-14)


def central_difference(f, t, h):
    return (f(t + h) - f(t - h)) / (2 * h)


@settings(max_examples=60, deadline=None)
@given(points, rates, accels)
def test_leg_state_rates_match_finite_differences(p, dp, ddp):
    """dl, ddl, d(delta), dd(delta), d(phi), dd(phi) match central differences along
    p(t) = p + dp t + ddp t^2/2 (h = 1e-5 s: truncation ~ h^2 * third derivative < 1e-8)."""
    def path(t):
        return p + dp * t + 0.5 * ddp * t * t

    def state(t):
        return kin.leg_state(P, path(t), dp + ddp * t, ddp, check=False)

    s0 = state(0.0)
    h = 1e-5
    for pos, vel, acc in (("l", "dl", "ddl"), ("delta", "ddelta", "dddelta"),
                          ("phi", "dphi", "ddphi")):
        fd_vel = central_difference(lambda t, pos=pos: getattr(state(t), pos), 0.0, h)
        fd_acc = central_difference(lambda t, vel=vel: getattr(state(t), vel), 0.0, h)
        np.testing.assert_allclose(getattr(s0, vel), fd_vel, atol=1e-8)
        np.testing.assert_allclose(getattr(s0, acc), fd_acc, atol=1e-7)


@settings(max_examples=60, deadline=None)
@given(points)
def test_length_jacobian_matches_finite_differences(p):
    """dl/dp against central differences (h = 1e-6 m, error ~ h^2/l < 1e-11)."""
    J = kin.length_jacobian(P, p)
    h = 1e-6
    for k in range(3):
        e = np.zeros(3)
        e[k] = h
        fd = (kin.leg_lengths(P, p + e) - kin.leg_lengths(P, p - e)) / (2 * h)
        np.testing.assert_allclose(J[:, k], fd, atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(points, rates, accels)
def test_velocity_and_acceleration_maps_invert(p, dp, ddp):
    """point_velocity and point_acceleration invert the forward rate maps."""
    s = kin.leg_state(P, p, dp, ddp)
    np.testing.assert_allclose(kin.point_velocity(P, p, s.dl), dp, atol=1e-12)
    np.testing.assert_allclose(kin.point_acceleration(P, p, dp, s.ddl), ddp, atol=1e-11)


@settings(max_examples=60, deadline=None)
@given(points, rates, accels)
def test_constructive_angle_rates(p, dp, ddp):
    """gamma = atan(x/z) and its rates against central differences (h = 1e-5 s)."""
    def path(t):
        return p + dp * t + 0.5 * ddp * t * t

    g, dg, ddg = kin.constructive_angle(p, dp, ddp)
    assert g == pytest.approx(np.arctan(p[0] / p[2]), abs=1e-15)
    h = 1e-5
    assert dg == pytest.approx(central_difference(
        lambda t: kin.constructive_angle(path(t))[0], 0.0, h), abs=1e-8)
    assert ddg == pytest.approx(central_difference(
        lambda t: kin.constructive_angle(path(t), dp + ddp * t)[1], 0.0, h), abs=1e-7)


def test_stroke_error_names_leg_and_margin():
    """A point that needs leg 3 longer than 1.20 m raises StrokeError for leg 3 with its margin."""
    p = np.array([0.30, 0.0, 1.10])  # l3 = |(0.6, 0, 1.1)| = 1.2530 m
    with pytest.raises(StrokeError, match="leg 3") as e:
        kin.check_point(P, p)
    assert e.value.leg == 3
    assert e.value.margin == pytest.approx(np.hypot(0.6, 1.1) - P.l_max, rel=1e-12)


def test_too_short_leg_is_refused():
    """A point closer than l0 to a pivot raises StrokeError naming that leg."""
    with pytest.raises(StrokeError, match="leg 1") as e:
        kin.check_point(P, [0.0, 0.3, 0.80])
    assert e.value.leg == 1
    assert e.value.margin == pytest.approx(0.05, abs=1e-12)


def test_point_above_base_is_refused():
    """z_M <= 0 (above the base; z points down) is outside the workspace."""
    with pytest.raises(WorkspaceError, match="below the base"):
        kin.check_point(P, [0.0, 0.0, -0.9])


def test_cardan_limit_is_enforced():
    """With a 10 deg Cardan limit the packaging end point (phi_1 ~ 13 deg) is refused."""
    tight = P.replace(cardan_limit=np.radians(10.0))
    with pytest.raises(JointLimitError, match="Cardan angle"):
        kin.check_point(tight, [0.25, 0.0696, 1.01])


def test_fk_lengths_beyond_stroke_refused():
    """FK refuses a length beyond the stroke, naming the leg."""
    with pytest.raises(StrokeError, match="leg 2"):
        kin.forward_kinematics_lengths(P, [1.0, 1.3, 1.0])


def test_fk_lengths_that_do_not_meet_refused():
    """Lengths within the stroke but whose spheres do not meet raise WorkspaceError."""
    p = Parameters(OA=1.5, OB=1.5)
    with pytest.raises(WorkspaceError, match="do not meet"):
        kin.forward_kinematics_lengths(p, [0.9, 0.9, 0.9])


@pytest.mark.parametrize("bad", [[np.nan, 0.0, 0.9], [0.0, np.inf, 0.9]])
def test_nan_refused(bad):
    """NaN or infinity in a point is refused with NonFiniteInputError."""
    with pytest.raises(NonFiniteInputError):
        kin.check_point(P, bad)
    with pytest.raises(NonFiniteInputError):
        kin.forward_kinematics_lengths(P, bad)


def test_singularity_measure_and_singular_pose():
    """The measure is 1 for orthonormal rows and ~0 for coplanar legs; a pose whose measure is
    below the threshold is refused as singular, with the measure in the error. (Coplanar legs
    need M in the base plane, which the stroke and Cardan limits already exclude for v1.)"""
    assert kin.singularity_measure(np.eye(3)) == pytest.approx(1.0)
    u = kin.leg_axes(P, [0.0, 0.0, 1e-7])
    assert kin.singularity_measure(u) < 1e-6
    p = [0.0347, 0.0696, 0.868]
    measure = kin.singularity_measure(kin.length_jacobian(P, p))
    with pytest.raises(SingularPoseError) as e:
        kin.check_point(P, p, singular_threshold=measure * 1.01)
    assert e.value.measure == pytest.approx(measure)
    kin.check_point(P, p, singular_threshold=measure * 0.99)


def test_singularity_measure_at_packaging_start_is_well_conditioned():
    """The packaging start pose is far from singular (measure > 0.05; measured 0.164)."""
    assert kin.singularity_measure(kin.length_jacobian(P, [0.0347, 0.0696, 0.868])) > 0.05


def test_near_singular_point_warns():
    """check_point warns (NearSingularWarning) between the singular and near-singular
    thresholds: with a long-legged variant M can sit close to the base plane."""
    import warnings

    from tripod.exceptions import NearSingularWarning

    low = Parameters(l0=0.30, stroke=0.2, cardan_limit=1.5697)
    p = [0.0, 0.0, 0.002]  # measure 6.7e-3, legs 89.6 deg from vertical
    m = kin.singularity_measure(kin.length_jacobian(low, p))
    assert kin.SINGULARITY_THRESHOLD < m < kin.NEAR_SINGULARITY_THRESHOLD
    with pytest.warns(NearSingularWarning, match="near a singularity"):
        kin.check_point(low, p)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        kin.check_point(P, [0.0347, 0.0696, 0.868])
