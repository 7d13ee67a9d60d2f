"""Tests of :mod:`tripod.model.kinematics`: closed-form IK/FK, rates, Jacobians, workspace checks,
and their vectorised forms over N points (equal to a loop over the points)."""

from __future__ import annotations

import itertools
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from sampling import accels, points, rates, workspace_point

from tripod.exceptions import (
    JointLimitError,
    NearSingularWarning,
    NonFiniteInputError,
    SingularPoseError,
    StrokeError,
    WorkspaceError,
)
from tripod.model import kinematics as kin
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
    """P_i + l_i R_i e_z = M with R_i = Rx(phi) Ry(delta): the angles of ``docs/conventions.md``
    section 1."""
    delta, phi, l = kin.inverse_kinematics_point(P, p)
    for i in range(3):
        R = kin.rot_x(phi[i]) @ kin.rot_y(delta[i])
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
    low = Parameters(l0=0.30, stroke=0.2, cardan_limit=1.5697)
    p = [0.0, 0.0, 0.002]  # measure 6.7e-3, legs 89.6 deg from vertical
    m = kin.singularity_measure(kin.length_jacobian(low, p))
    assert kin.SINGULARITY_THRESHOLD < m < kin.NEAR_SINGULARITY_THRESHOLD
    with pytest.warns(NearSingularWarning, match="near a singularity"):
        kin.check_point(low, p)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        kin.check_point(P, [0.0347, 0.0696, 0.868])


# ------------------------------------------------------------------------------------------------
# vectorised over N points: equal to the loop over the points
# ------------------------------------------------------------------------------------------------
EPS = float(np.finfo(float).eps)
N_POINTS = 64


def _random_motion(n: int = N_POINTS, seed: int = 11):
    """n points of the sampling box with random velocities and accelerations, (n, 3) each."""
    rng = np.random.default_rng(seed)
    p = np.array([workspace_point(*rng.uniform(0.0, 1.0, 3)) for _ in range(n)])
    return p, rng.uniform(-0.3, 0.3, (n, 3)), rng.uniform(-2.0, 2.0, (n, 3))


def _close(batch, loop):
    """Equal to round-off: a 3-term dot product may round differently in the batched kernel
    (summation order, fused multiply-add), <= 3 eps of its terms; the rates built on it carry
    that through a few divisions by l (~1 m) and cos(delta) (> 0.9 here). 32 eps of the largest
    magnitude covers it with a margin of ~10."""
    loop = np.asarray(loop)
    np.testing.assert_allclose(batch, loop, rtol=0, atol=32 * EPS * max(1.0, np.abs(loop).max()))


def test_leg_state_of_n_points_equals_the_loop():
    """leg_state on (N, 3) arrays gives (N, 3) attributes equal to N one-point calls."""
    p, dp, ddp = _random_motion()
    batch = kin.leg_state(P, p, dp, ddp)
    for field in kin.LegState.__dataclass_fields__:
        got = getattr(batch, field)
        assert got.shape == (N_POINTS, 3), field
        _close(got, [getattr(kin.leg_state(P, p[k], dp[k], ddp[k]), field)
                     for k in range(N_POINTS)])
    # lengths and angles have no dot product: bitwise the one-point values
    for field in ("l", "delta", "phi"):
        np.testing.assert_array_equal(getattr(batch, field), [
            getattr(kin.leg_state(P, p[k], dp[k], ddp[k]), field) for k in range(N_POINTS)])


def test_lengths_axes_measure_and_ik_of_n_points_equal_the_loop():
    """leg_lengths, leg_axes, length_jacobian, singularity_measure and inverse_kinematics_point
    on N points: the one-point values, bit for bit."""
    p, _, _ = _random_motion()
    np.testing.assert_array_equal(kin.leg_lengths(P, p), [kin.leg_lengths(P, x) for x in p])
    axes = kin.leg_axes(P, p)
    assert axes.shape == (N_POINTS, 3, 3)
    np.testing.assert_array_equal(axes, [kin.leg_axes(P, x) for x in p])
    np.testing.assert_array_equal(kin.length_jacobian(P, p), axes)
    measure = kin.singularity_measure(axes)
    assert measure.shape == (N_POINTS,)
    np.testing.assert_array_equal(measure, [kin.singularity_measure(a) for a in axes])
    ik = kin.inverse_kinematics_point(P, p)
    for i, part in enumerate(ik):
        np.testing.assert_array_equal(part, [kin.inverse_kinematics_point(P, x)[i] for x in p])


def test_constructive_angle_of_n_points_equals_the_loop():
    """constructive_angle on N points: (N,) arrays equal to the one-point floats (numpy's atan2
    may differ from math.atan2 in the last bit), rates zero when not asked for."""
    p, dp, ddp = _random_motion()
    batch = kin.constructive_angle(p, dp, ddp)
    loop = np.array([kin.constructive_angle(p[k], dp[k], ddp[k]) for k in range(N_POINTS)]).T
    for got, want in zip(batch, loop, strict=True):
        assert got.shape == (N_POINTS,)
        _close(got, want)
    g, dg, ddg = kin.constructive_angle(p)
    np.testing.assert_array_equal(g, batch[0])
    assert np.all(dg == 0.0) and np.all(ddg == 0.0)
    g, dg, ddg = kin.constructive_angle(p, dp)
    np.testing.assert_array_equal(dg, batch[1])
    assert np.all(ddg == 0.0)


def test_check_points_accepts_the_workspace_and_returns_the_points():
    """check_points passes points inside the workspace and returns them as a float array."""
    p, _, _ = _random_motion()
    out = kin.check_points(P, p.tolist())
    assert out.dtype == float and out.shape == (N_POINTS, 3)
    np.testing.assert_array_equal(out, p)
    assert kin.check_points(P, np.zeros((0, 3))).shape == (0, 3)


@pytest.mark.parametrize("bad, exc", [
    ([0.30, 0.0, 1.10], StrokeError),  # leg 3 too long
    ([0.0, 0.3, 0.80], StrokeError),  # leg 1 too short
    ([0.0, 0.0, -0.9], WorkspaceError),  # above the base
])
def test_check_points_raises_check_points_error_for_the_first_bad_point(bad, exc):
    """Among good points, the first bad one raises check_point's own error (type, leg, margin,
    message), with the context of its index added; a later bad point is not reached."""
    p, _, _ = _random_motion(8)
    pts = np.vstack([p[:3], bad, p[3:5], [0.0, 0.0, -0.5], p[5:]])
    with pytest.raises(exc) as one:
        kin.check_point(P, bad)
    with pytest.raises(exc) as many:
        kin.check_points(P, pts)
    assert type(many.value) is type(one.value)
    assert str(many.value) == f"{one.value} (point 3)"
    assert (many.value.leg, many.value.margin) == (one.value.leg, one.value.margin)
    with pytest.raises(exc, match=r"\(sample 3 at t = 0\.3\)$"):
        kin.check_points(P, pts, context=lambda k: f"sample {k} at t = {k / 10}")


def test_check_points_raises_the_cardan_and_singular_errors():
    """The Cardan limit and the singular threshold are checked as by check_point."""
    good, bad = [0.0, 0.0, 1.0], [0.25, 0.0696, 1.01]
    worst = [np.abs(kin.inverse_kinematics_point(P, x)[:2]).max() for x in (good, bad)]
    assert worst[0] < worst[1]
    tight = P.replace(cardan_limit=float(np.mean(worst)))
    with pytest.raises(JointLimitError, match=r"Cardan angle.*\(point 1\)"):
        kin.check_points(tight, [good, bad])
    p = [0.0347, 0.0696, 0.868]
    measure = kin.singularity_measure(kin.length_jacobian(P, p))
    with pytest.raises(SingularPoseError) as e:
        kin.check_points(P, [p], singular_threshold=measure * 1.01)
    assert e.value.measure == pytest.approx(measure) and str(e.value).endswith("(point 0)")
    kin.check_points(P, [p], singular_threshold=measure * 0.99)


def test_check_points_refuses_nan_and_bad_shapes_and_does_not_warn():
    """NaN in a row: NonFiniteInputError naming the row; a (3,) point or (N, 2) array: ValueError.
    A near-singular point passes without the NearSingularWarning of check_point."""
    with pytest.raises(NonFiniteInputError, match="row 1"):
        kin.check_points(P, [[0.0, 0.0, 0.9], [0.0, np.nan, 0.9]])
    for bad in ([0.0, 0.0, 0.9], np.zeros((2, 2))):
        with pytest.raises(ValueError):
            kin.check_points(P, bad)
    low = Parameters(l0=0.30, stroke=0.2, cardan_limit=1.5697)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        kin.check_points(low, [[0.0, 0.0, 0.002]])


def test_leg_state_of_n_points_checks_them():
    """leg_state with check=True refuses N points as check_points does; check=False does not."""
    p, dp, ddp = _random_motion(5)
    p[2] = [0.30, 0.0, 1.10]
    with pytest.raises(StrokeError, match=r"leg 3.*\(point 2\)"):
        kin.leg_state(P, p, dp, ddp)
    assert kin.leg_state(P, p, dp, ddp, check=False).l.shape == (5, 3)
    with pytest.raises(ValueError):
        kin.leg_state(P, p, dp[:4], ddp)
    with pytest.raises(NonFiniteInputError, match="ddp"):
        kin.leg_state(P, p, dp, np.full((5, 3), np.inf), check=False)


def _bits(x) -> np.ndarray:
    """The bit patterns of float64 values (so that -0.0 and 0.0, or two NaNs, are told apart)."""
    return np.asarray(x, dtype=np.float64).view(np.int64)


def test_gripper_axis_scalar_equals_gripper_axis_bitwise():
    """The scalar axis (Plant.point_E's) is the vectorised one of the same pose bit for bit,
    over the servo range and beyond, at signed zeros and at the quarter turns."""
    rng = np.random.default_rng(5)
    theta = np.concatenate([rng.uniform(-4.0, 4.0, 3000), [0.0, -0.0, np.pi / 2, -np.pi, 1e-300]])
    alpha = np.concatenate([rng.uniform(-2.0, 2.0, 3000), [-0.0, 0.0, np.pi / 2, 1e-300, -np.pi]])
    for t, a in zip(theta, alpha, strict=True):
        t, a = np.float64(t), np.float64(a)   # as Plant.point_E passes them: entries of q
        np.testing.assert_array_equal(_bits(kin.gripper_axis_scalar(t, a)),
                                      _bits(kin.gripper_axis(t, a)))


@pytest.mark.parametrize("size", [3, 16, 100])
def test_as_finite_vector_refuses_nan_and_inf_at_every_size(size):
    """Short vectors (summed in Python) and long ones (summed by numpy) are refused with a NaN
    or an infinity anywhere, and accepted with huge finite entries whose sum overflows."""
    for bad in (np.nan, np.inf, -np.inf):
        for j in (0, size - 1):
            x = np.zeros(size)
            x[j] = bad
            with pytest.raises(NonFiniteInputError, match="x contains NaN or infinity"):
                kin.as_finite_vector(x, "x", size)
    huge = np.full(size, 1.7e308)
    with np.errstate(over="ignore"):   # numpy's sum of a long vector overflows (accepted)
        assert kin.as_finite_vector(huge, "x", size) is huge
        assert kin.as_finite_vector(list(huge), "x", size).tolist() == huge.tolist()
