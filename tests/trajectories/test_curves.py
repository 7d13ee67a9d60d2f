"""Tests of :mod:`tripod.trajectories.curves`: plane graphs, spatial curves and splines."""

from __future__ import annotations

import math

import numpy as np
import pytest
from trajectory_support import CATALOGUE, P_END, P_START, WAYPOINTS, ddhelix, dhelix, helix

from tripod.exceptions import NonFiniteInputError, ParameterError
from tripod.trajectories import HorizontalPlaneCurve, Line, SpatialCurve, VerticalPlaneCurve
from tripod.trajectories.base import _law


def test_vertical_plane_curve_lies_on_its_graph():
    """VerticalPlaneCurve: M = origin + h (cos az, sin az) horizontally and z = f(h) at all times."""
    traj = CATALOGUE["vplane_callable"][0]()
    p = traj.sample_many(traj.times(101))[0]
    ca, sa = math.cos(0.4), math.sin(0.4)
    rel = p[:, :2] - np.array([0.02, 0.04])
    h = rel @ np.array([ca, sa])
    np.testing.assert_allclose(rel @ np.array([-sa, ca]), 0.0, atol=1e-15)  # in the plane
    np.testing.assert_allclose(p[:, 2], 0.95 + 0.03 * np.sin(h / 0.05), atol=1e-14)
    poly = CATALOGUE["vplane_poly"][0]()
    p = poly.sample_many(poly.times(101))[0]
    np.testing.assert_allclose(p[:, 2], 0.95 + 0.2 * p[:, 0] - p[:, 0] ** 2, atol=1e-14)
    assert np.all(p[:, 1] == 0.05)


def test_horizontal_plane_curve_lies_on_its_graph():
    """HorizontalPlaneCurve: z constant and y = f(x) at all times (polynomial and callable)."""
    for name, f in (("hplane_poly", lambda x: 0.05 + 0.1 * x - 2 * x**2),
                    ("hplane_callable", lambda x: 0.03 * np.cos(x / 0.05))):
        traj = CATALOGUE[name][0]()
        p = traj.sample_many(traj.times(101))[0]
        np.testing.assert_allclose(p[:, 1], f(p[:, 0]), atol=1e-14)
        assert np.all(p[:, 2] == traj.z)


def test_spatial_curve_follows_the_callable():
    """SpatialCurve(r, dr, ddr): p(t) = r(lambda(t)) on the helix, lambda moving monotonically."""
    traj = CATALOGUE["helix"][0]()
    p = traj.sample_many(traj.times(101))[0]
    lam = (p[:, 2] - 0.9) / 0.02
    assert np.all(np.diff(lam) >= -1e-12)
    np.testing.assert_allclose(p, np.array([helix(v) for v in lam]), atol=1e-13)


def _time_of_sigma(traj, sigma):
    """Invert the (monotone) time law numerically: the t with s(t / T) = sigma."""
    lo, hi = 0.0, 1.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if _law(traj.time_law, np.array([mid]))[0][0] < sigma:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi) * traj.duration


@pytest.mark.parametrize("degree", [3, 5])
def test_spline_interpolates_the_waypoints_and_is_c2(degree):
    """The spline passes through every waypoint; p, dp, ddp are continuous across the knots."""
    traj = SpatialCurve.through_waypoints(WAYPOINTS, duration=6.0, degree=degree)
    assert traj.degree == degree
    L = traj.knots[-1]
    np.testing.assert_allclose(traj.knots[1:] - traj.knots[:-1],
                               np.linalg.norm(np.diff(WAYPOINTS, axis=0), axis=1), rtol=1e-14)
    for k, w in enumerate(WAYPOINTS):
        t = _time_of_sigma(traj, traj.knots[k] / L)
        np.testing.assert_allclose(traj.sample(t).p, w, atol=1e-12)
        if 0 < k < len(WAYPOINTS) - 1:
            # across the knot in 2 eps: a smooth quantity changes by <= 2 eps max|derivative|
            # (|dp| < 0.3 m/s, |ddp| < 1.2 m/s^2, |p'''| < 20 m/s^3 here); a kink or jump of
            # the spline would be O(0.1) in dp or ddp.
            eps = 1e-7
            lo, hi = traj.sample(t - eps), traj.sample(t + eps)
            np.testing.assert_allclose(lo.p, hi.p, rtol=0, atol=2 * eps * 0.3)
            np.testing.assert_allclose(lo.dp, hi.dp, rtol=0, atol=2 * eps * 1.2)
            np.testing.assert_allclose(lo.ddp, hi.ddp, rtol=0, atol=2 * eps * 20)


def test_two_point_spline_is_the_straight_line():
    """A natural cubic through two points is the segment (= Line.point_to_point); a quintic is refused."""
    a, b = (0.0, 0.05, 0.9), (0.1, -0.05, 1.0)
    spl = SpatialCurve.through_waypoints([a, b], duration=1.5, degree=3)
    ptp = Line.point_to_point(start=a, end=b, duration=1.5)
    t = spl.times(33)
    for x, y in zip(spl.sample_many(t), ptp.sample_many(t), strict=True):
        np.testing.assert_allclose(x, y, atol=1e-12)
    with pytest.raises(ParameterError, match="at least 3"):
        SpatialCurve.through_waypoints([a, b], duration=1.5, degree=5)


def test_collinear_waypoints_give_the_straight_line():
    """Equally spaced collinear waypoints: both splines reduce to the segment (= Line.point_to_point)."""
    a, b = np.array([0.0, 0.05, 0.9]), np.array([0.1, -0.05, 1.0])
    W = [a + f * (b - a) for f in np.linspace(0.0, 1.0, 5)]
    ptp = Line.point_to_point(start=a, end=b, duration=2.0)
    for degree in (3, 5):
        spl = SpatialCurve.through_waypoints(W, duration=2.0, degree=degree)
        t = spl.times(41)
        for x, y in zip(spl.sample_many(t), ptp.sample_many(t), strict=True):
            np.testing.assert_allclose(x, y, atol=1e-12)


# ------------------------------------------------------------------------------------------------
# bad inputs
# ------------------------------------------------------------------------------------------------
NAN = float("nan")
BAD = [
    # (constructor, exception, parameter named in the message)
    (lambda: VerticalPlaneCurve(z_of=[0.9, 0.1], h_start=0.1, h_end=0.1, duration=1.0),
     ParameterError, "h_end"),
    (lambda: VerticalPlaneCurve(z_of=lambda h: 0.9 + h, h_start=0.0, h_end=0.1, duration=1.0),
     ParameterError, "dz_of"),
    (lambda: VerticalPlaneCurve(z_of=lambda h: 0.9 + h**2, dz_of=lambda h: -2 * h,
                                ddz_of=lambda h: 2.0 + 0 * h, h_start=0.0, h_end=0.1,
                                duration=1.0), ParameterError, "dz_of"),
    (lambda: VerticalPlaneCurve(z_of=lambda h: 0.9 + h**2, dz_of=lambda h: 2 * h,
                                ddz_of=lambda h: 1.0 + 0 * h, h_start=0.0, h_end=0.1,
                                duration=1.0), ParameterError, "ddz_of"),
    (lambda: VerticalPlaneCurve(z_of=[0.9, 0.1], dz_of=lambda h: 0.1, h_start=0.0, h_end=0.1,
                                duration=1.0), ParameterError, "dz_of"),
    (lambda: VerticalPlaneCurve(z_of=lambda h: np.where(h < 0.05, 0.9, np.inf),
                                dz_of=lambda h: 0 * h, ddz_of=lambda h: 0 * h, h_start=0.0,
                                h_end=0.1, duration=1.0), NonFiniteInputError, "z_of"),
    (lambda: VerticalPlaneCurve(z_of=[0.9], h_start=0.0, h_end=0.1, origin=(0.0,), duration=1.0),
     ParameterError, "origin"),
    (lambda: HorizontalPlaneCurve(y_of=[0.0, 1.0], x_start=0.2, x_end=0.2, z=1.0, duration=1.0),
     ParameterError, "x_end"),
    (lambda: HorizontalPlaneCurve(y_of=[0.0, 1.0], x_start=0.0, x_end=0.2, z=NAN, duration=1.0),
     NonFiniteInputError, "'z'"),
    (lambda: SpatialCurve(r=helix, dr=dhelix, ddr=ddhelix, lam_start=1.0, lam_end=1.0,
                          duration=1.0), ParameterError, "lam_end"),
    (lambda: SpatialCurve(r=lambda s: np.array([0.0, 0.0, 1.0]), dr=lambda s: np.zeros(3),
                          ddr=lambda s: np.zeros(3), duration=1.0), ParameterError, "'r'"),
    (lambda: SpatialCurve(r=helix, dr=lambda s: 2 * dhelix(s), ddr=ddhelix, duration=1.0),
     ParameterError, "'dr'"),
    (lambda: SpatialCurve(r=lambda s: np.zeros(2), dr=dhelix, ddr=ddhelix, duration=1.0),
     ParameterError, "r"),
    (lambda: SpatialCurve.through_waypoints([P_START], duration=1.0), ParameterError,
     "waypoints"),
    (lambda: SpatialCurve.through_waypoints([P_START, P_START, P_END], duration=1.0),
     ParameterError, "waypoints"),
    (lambda: SpatialCurve.through_waypoints([P_START, (0.1, NAN, 1.0)], duration=1.0),
     NonFiniteInputError, "waypoints"),
    (lambda: SpatialCurve.through_waypoints([P_START, P_END], duration=1.0, degree=4),
     ParameterError, "degree"),
    (lambda: SpatialCurve.through_waypoints([P_START, P_END], duration=0.0),
     ParameterError, "duration"),
]


@pytest.mark.parametrize("make, exc, name", BAD, ids=[f"{i}-{b[2]}" for i, b in enumerate(BAD)])
def test_bad_inputs_raise_errors_naming_the_parameter(make, exc, name):
    """NaN, non-positive durations, zero-length paths, wrong derivatives: errors name the input."""
    with pytest.raises(exc, match=name):
        make()
