"""Tests of :mod:`tripod.trajectories.parabola`: the packaging move (7), literal and lifted."""

from __future__ import annotations

import numpy as np
import pytest
from trajectory_support import P_END, P_START

from tripod.exceptions import NonFiniteInputError, ParameterError
from tripod.parameters import Parameters
from tripod.trajectories import PackagingParabola


def test_packaging_literal_reading_of_7():
    """Defaults: through (x0,y0,z0) and (xk,y0,zk), z = a x^2 + c x + z0 with c = -a x0, x(t) of (7)."""
    prm = Parameters()
    m = PackagingParabola.from_params(prm)
    a = (prm.zk - prm.z0) / (prm.xk * (prm.xk - prm.x0))
    assert m.a == pytest.approx(a, rel=1e-15) and m.c == pytest.approx(-a * prm.x0, rel=1e-15)
    assert m.d == prm.z0 and m.lift is None and m.gripper is None
    assert m.duration == m.tau == prm.tau == 3.2
    assert m.a == pytest.approx(2.63818, abs=1e-5)  # 1/m, docs/conventions.md section 4
    np.testing.assert_array_equal(m.sample(0.0).p, [prm.x0, prm.y0, prm.z0])
    np.testing.assert_allclose(m.sample(prm.tau).p, [prm.xk, prm.y0, prm.zk], rtol=0, atol=1e-15)
    t = m.times(401)
    p, dp, _ = m.sample_many(t)
    x_paper = prm.x0 + (prm.xk - prm.x0) * (t / prm.tau - np.sin(2 * np.pi * t / prm.tau)
                                            / (2 * np.pi))
    np.testing.assert_allclose(p[:, 0], x_paper, rtol=0, atol=1e-15)
    np.testing.assert_allclose(p[:, 1], prm.y0, rtol=0, atol=0)
    np.testing.assert_allclose(p[:, 2], a * p[:, 0] ** 2 - a * prm.x0 * p[:, 0] + prm.z0,
                               rtol=0, atol=1e-14)
    assert np.all(dp[:, 1] == 0.0)
    assert np.all(np.diff(p[:, 0]) > 0) and np.all(np.diff(p[:, 2]) > 0)  # monotone, downwards
    assert m.sample(prm.tau / 2).dp[0] == pytest.approx(2 * (prm.xk - prm.x0) / prm.tau,
                                                        rel=1e-14)  # cycloid: 2x mean speed


def test_packaging_literal_parabola_clears_the_chord_by_30_6_mm():
    """The literal (7) already bows 30.57 mm above the chord (z down), at the mid abscissa."""
    m = PackagingParabola.from_params()
    expected = m.a * (m.xk - m.x0) ** 2 / 4
    assert m.apex_clearance == pytest.approx(expected, rel=1e-12)
    assert m.apex_clearance == pytest.approx(0.030573, abs=1e-6)
    x = m.sample_many(m.times(20001))[0][:, 0]
    clr = m.chord_clearance(x)
    assert np.all(clr >= -1e-15)
    assert clr.max() == pytest.approx(expected, rel=1e-6)  # sampling: dx <= 2.2e-5 m


@pytest.mark.parametrize("lift", [0.05, 0.01, -0.02, 0.0])
def test_packaging_lift_option(lift):
    """lift = h: same end points, largest height above the chord h at x = (x0 + xk)/2, a parabola."""
    m = PackagingParabola.from_params(lift=lift)
    np.testing.assert_allclose(m.sample(0.0).p, P_START, atol=1e-15, rtol=0)
    np.testing.assert_allclose(m.sample(m.duration).p, P_END, atol=1e-15, rtol=0)
    assert m.apex_clearance == pytest.approx(lift, abs=1e-15)
    p = m.sample_many(m.times(20001))[0]
    clr = m.chord_clearance(p[:, 0])
    extreme = clr.max() if lift >= 0 else clr.min()
    assert extreme == pytest.approx(lift, abs=1e-9 + 1e-6 * abs(lift))
    k = np.argmax(np.abs(clr))
    if lift != 0:
        assert p[k, 0] == pytest.approx((m.x0 + m.xk) / 2, abs=2e-4)
    np.testing.assert_allclose(p[:, 2], m.a * p[:, 0] ** 2 + m.c * p[:, 0] + m.d, atol=1e-14,
                               rtol=0)
    assert m.a == pytest.approx(4 * lift / (m.xk - m.x0) ** 2, abs=1e-12)


def test_packaging_lift_equal_to_the_literal_clearance_reproduces_7():
    """lift = a (xk - x0)^2 / 4 gives back the literal coefficients (a, c = -a x0, d = z0)."""
    lit = PackagingParabola.from_params()
    lifted = PackagingParabola.from_params(lift=lit.apex_clearance)
    assert lifted.a == pytest.approx(lit.a, rel=1e-12)
    assert lifted.c == pytest.approx(lit.c, rel=1e-10)
    assert lifted.d == pytest.approx(lit.z0, rel=1e-13)
    t = lit.times(50)
    np.testing.assert_allclose(lifted.sample_many(t)[2], lit.sample_many(t)[2], atol=1e-12)


def test_packaging_from_params_uses_the_parameter_set():
    """from_params reads x0, y0, z0, xk, zk, tau of the given Parameters."""
    prm = Parameters().replace(x0=-0.05, y0=0.0, z0=0.9, xk=0.1, zk=1.0, tau=2.0)
    m = PackagingParabola.from_params(prm)
    assert (m.x0, m.y0, m.z0, m.xk, m.zk, m.duration) == (-0.05, 0.0, 0.9, 0.1, 1.0, 2.0)
    np.testing.assert_allclose(m.end, [0.1, 0.0, 1.0], atol=1e-15)
    with pytest.raises(ParameterError, match="params"):
        PackagingParabola.from_params({"x0": 0.0})  # type: ignore[arg-type]


# ------------------------------------------------------------------------------------------------
# bad inputs
# ------------------------------------------------------------------------------------------------
NAN = float("nan")
BAD = [
    # (constructor, exception, parameter named in the message)
    (lambda: PackagingParabola(x0=0.0, y0=0.0, z0=0.9, xk=0.1, zk=1.0, tau=0.0),
     ParameterError, "tau"),
    (lambda: PackagingParabola(x0=0.0, y0=0.0, z0=0.9, xk=0.1, zk=1.0, tau=-1.0),
     ParameterError, "tau"),
    (lambda: PackagingParabola(x0=NAN, y0=0.0, z0=0.9, xk=0.1, zk=1.0, tau=1.0),
     NonFiniteInputError, "x0"),
    (lambda: PackagingParabola(x0=0.1, y0=0.0, z0=0.9, xk=0.1, zk=1.0, tau=1.0),
     ParameterError, "xk"),
    (lambda: PackagingParabola(x0=0.1, y0=0.0, z0=0.9, xk=0.0, zk=1.0, tau=1.0),
     ParameterError, "xk"),
    (lambda: PackagingParabola(x0=0.0, y0=0.0, z0=0.9, xk=0.1, zk=1.0, tau=1.0, lift=NAN),
     NonFiniteInputError, "lift"),
    (lambda: PackagingParabola(x0=0.0, y0=0.0, z0=0.9, xk=0.1, zk=1.0, tau=1.0, time_law="sine"),
     ParameterError, "time_law"),
]


@pytest.mark.parametrize("make, exc, name", BAD, ids=[f"{i}-{b[2]}" for i, b in enumerate(BAD)])
def test_bad_inputs_raise_errors_naming_the_parameter(make, exc, name):
    """NaN, non-positive durations, zero-length paths, wrong derivatives: errors name the input."""
    with pytest.raises(exc, match=name):
        make()
