"""Tests of :mod:`tripod.closed_chain.azimuth`: the coupling row's angle, gradient and drift."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tripod.closed_chain.azimuth import AZIMUTH_MIN_RADIUS, azimuth, azimuth_derivatives
from tripod.exceptions import SingularPoseError

B, R = np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0])  # the tripod's f10: b = y x z = x


def test_angle_is_atan2_of_the_projections():
    """theta = atan2(p . b, p . r): for the tripod, gamma = atan2(x_M, z_M)."""
    p = np.array([0.25, 0.07, 1.01])
    assert azimuth_derivatives(p, None, None, B, R)[0] == math.atan2(0.25, 1.01)


def test_gradient_and_drift_match_finite_differences():
    """d theta/dp by central differences (h = 1e-6, error ~1e-11), and the second time derivative
    along p(t) = p + dp t + ddp t^2 / 2 (h = 1e-4, error ~1e-7 of values ~1)."""
    rng = np.random.default_rng(3)
    for _ in range(20):
        p = rng.normal(size=3) + np.array([0.0, 0.0, 2.0])
        dp, ddp = rng.normal(size=3), rng.normal(size=3)
        _, grad, dd = azimuth_derivatives(p, dp, ddp, B, R)
        h = 1e-6
        fd = [(azimuth_derivatives(p + h * e, None, None, B, R)[0]
               - azimuth_derivatives(p - h * e, None, None, B, R)[0]) / (2 * h) for e in np.eye(3)]
        np.testing.assert_allclose(grad, fd, atol=1e-9)
        h = 1e-4
        th = [azimuth_derivatives(p + dp * t + 0.5 * ddp * t * t, None, None, B, R)[0]
              for t in (-h, 0.0, h)]
        assert dd == pytest.approx((th[0] - 2 * th[1] + th[2]) / h**2, abs=1e-5)


def test_without_rates_the_drift_is_nan():
    """The second derivative needs dp and ddp; without them it is NaN, not a number."""
    assert math.isnan(azimuth_derivatives(np.array([0.1, 0.0, 1.0]), None, None, B, R)[2])


def test_a_point_on_the_axis_is_refused():
    """On the axis line the azimuth is undefined: SingularPoseError naming the coupling."""
    with pytest.raises(SingularPoseError, match="f10") as info:
        azimuth_derivatives(np.array([0.0, 0.5, 0.1 * AZIMUTH_MIN_RADIUS]), None, None, B, R,
                            "f10")
    assert info.value.threshold == AZIMUTH_MIN_RADIUS


def test_value_only_azimuth_equals_the_full_row():
    """azimuth() is the angle of azimuth_derivatives() exactly, and refuses the axis alike."""
    rng = np.random.default_rng(5)
    for _ in range(10):
        p = rng.normal(size=3)
        assert azimuth(p, B, R) == azimuth_derivatives(p, None, None, B, R)[0]
    with pytest.raises(SingularPoseError, match="f10"):
        azimuth(np.array([0.0, 0.5, 0.0]), B, R, "f10")
