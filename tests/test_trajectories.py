"""Tests of :mod:`tripod.trajectories`: the ten programmed motions and the feasibility check.

Finite-difference error bound used throughout. With step h and a C4 position p(t), the central
differences v_fd = (p(t+h) - p(t-h)) / 2h and a_fd = (p(t+h) - 2 p(t) + p(t-h)) / h^2 differ from
the true velocity and acceleration by at most

    |v_fd - dp| <= h^2/6  max|p'''|  + 2 e_p / (2h)    (truncation + round-off)
    |a_fd - ddp| <= h^2/12 max|p''''| + 4 e_p / h^2

where e_p = 4 eps max|p| bounds the rounding error of one evaluated position (a handful of
floating-point operations on O(|p|) numbers). For the straight lines max|p'''| and max|p''''| are
known in closed form (L |s'''|max / T^3, L |s''''|max / T^4 with |s'''| <= 4 pi^2, |s''''| <=
8 pi^3 for the cycloidal law and 60, 360 for the quintic). For the curved paths they are
estimated from the *analytic* acceleration on a grid of step h/4 (first and second differences of
ddp); that estimate is independent of the quantity under test (dp against p, ddp against p), and
the step h/4 also covers the C2 knots of a cubic spline, where p'''' is a jump (a step-J jump of
p''' gives an a_fd error J h / 6, the h/4-grid estimate gives a bound >= J h / 3). Each bound is
taken with a safety factor 2, and every test also asserts that the bound is small compared with
the quantity (so the check is not vacuous). h = 1e-3 T.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import tripod
from tripod.exceptions import (
    NonFiniteInputError,
    ParameterError,
    StrokeError,
    WorkspaceError,
)
from tripod.parameters import Parameters
from tripod.trajectories import (
    TIME_LAWS,
    FeasibilityReport,
    GripperReorientation,
    HorizontalInclinedLine,
    HorizontalLine,
    HorizontalPlaneCurve,
    InclinedLine,
    PackagingParabola,
    PointToPoint,
    SpatialCurve,
    Trajectory,
    TrajectorySample,
    VerticalLine,
    VerticalPlaneCurve,
    check_feasibility,
)

EPS = float(np.finfo(float).eps)
P_START = (0.0347, 0.0696, 0.868)  # SPEC section 2, m
P_END = (0.250, 0.0696, 1.010)
S3_MAX = {"cycloidal": 4 * math.pi**2, "quintic": 60.0}  # max |s'''(u)|
S4_MAX = {"cycloidal": 8 * math.pi**3, "quintic": 360.0}  # max |s''''(u)|


# ------------------------------------------------------------------------------------------------
# catalogue: one or more instances of every class, all inside the default workspace
# ------------------------------------------------------------------------------------------------
def _helix(lam):
    return np.array([0.05 * math.cos(lam), 0.03 + 0.05 * math.sin(lam), 0.9 + 0.02 * lam])


def _dhelix(lam):
    return np.array([-0.05 * math.sin(lam), 0.05 * math.cos(lam), 0.02])


def _ddhelix(lam):
    return np.array([-0.05 * math.cos(lam), -0.05 * math.sin(lam), 0.0])


WAYPOINTS = np.array([P_START, (0.10, 0.05, 0.95), (0.15, -0.02, 1.00), (0.05, -0.05, 1.05),
                      (-0.05, 0.0, 0.95)])

CATALOGUE = {
    "packaging": (lambda: PackagingParabola.from_params(Parameters()), P_START, P_END),
    "packaging_lift": (lambda: PackagingParabola.from_params(lift=0.02), P_START, P_END),
    "packaging_quintic": (lambda: PackagingParabola.from_params(time_law="quintic"), P_START,
                          P_END),
    "point_to_point": (lambda: PointToPoint(start=P_START, end=(-0.05, 0.0, 1.0), duration=2.0,
                                            gripper=(0.1, -0.2, 0.3)),
                       P_START, (-0.05, 0.0, 1.0)),
    "point_to_point_quintic": (lambda: PointToPoint(start=P_START, end=(-0.05, 0.0, 1.0),
                                                    duration=2.0, time_law="quintic"),
                               P_START, (-0.05, 0.0, 1.0)),
    "vertical": (lambda: VerticalLine(start=(0.0, 0.05, 0.90), dz=0.15, duration=2.0),
                 (0.0, 0.05, 0.90), (0.0, 0.05, 1.05)),
    "inclined": (lambda: InclinedLine(start=(-0.05, 0.0, 1.05), length=0.15, elevation=0.5,
                                      azimuth=0.7, duration=2.0),
                 (-0.05, 0.0, 1.05),
                 (-0.05 + 0.15 * math.cos(0.5) * math.cos(0.7),
                  0.15 * math.cos(0.5) * math.sin(0.7), 1.05 - 0.15 * math.sin(0.5))),
    "vplane_poly": (lambda: VerticalPlaneCurve(z_of=[0.95, 0.2, -1.0], h_start=-0.1, h_end=0.1,
                                               origin=(0.0, 0.05), duration=2.0),
                    (-0.1, 0.05, 0.92), (0.1, 0.05, 0.96)),
    "vplane_callable": (
        lambda: VerticalPlaneCurve(
            z_of=lambda h: 0.95 + 0.03 * np.sin(h / 0.05),
            dz_of=lambda h: 0.6 * np.cos(h / 0.05),
            ddz_of=lambda h: -12.0 * np.sin(h / 0.05),
            h_start=-0.1, h_end=0.1, origin=(0.02, 0.04), azimuth=0.4, duration=2.5),
        (0.02 - 0.1 * math.cos(0.4), 0.04 - 0.1 * math.sin(0.4), 0.95 + 0.03 * math.sin(-2.0)),
        (0.02 + 0.1 * math.cos(0.4), 0.04 + 0.1 * math.sin(0.4), 0.95 + 0.03 * math.sin(2.0))),
    "horizontal": (lambda: HorizontalLine(start=(-0.1, 0.05, 0.95), distance=0.2, duration=2.0),
                   (-0.1, 0.05, 0.95), (0.1, 0.05, 0.95)),
    "horizontal_y": (lambda: HorizontalLine(start=(0.0, -0.05, 0.95), distance=0.15, axis="y",
                                            duration=2.0),
                     (0.0, -0.05, 0.95), (0.0, 0.10, 0.95)),
    "horizontal_inclined": (lambda: HorizontalInclinedLine(start=(-0.05, -0.05, 1.0), length=0.15,
                                                           heading=0.8, duration=2.0),
                            (-0.05, -0.05, 1.0),
                            (-0.05 + 0.15 * math.cos(0.8), -0.05 + 0.15 * math.sin(0.8), 1.0)),
    "hplane_poly": (lambda: HorizontalPlaneCurve(y_of=np.polynomial.Polynomial([0.05, 0.1, -2.0]),
                                                 x_start=-0.1, x_end=0.1, z=0.95, duration=2.0),
                    (-0.1, 0.05 - 0.01 - 0.02, 0.95), (0.1, 0.05 + 0.01 - 0.02, 0.95)),
    "hplane_callable": (
        lambda: HorizontalPlaneCurve(
            y_of=lambda x: 0.03 * math.cos(x / 0.05),  # not vectorised: evaluated elementwise
            dy_of=lambda x: -0.6 * math.sin(x / 0.05),
            ddy_of=lambda x: -12.0 * math.cos(x / 0.05),
            x_start=-0.08, x_end=0.1, z=1.0, duration=2.5),
        (-0.08, 0.03 * math.cos(-1.6), 1.0), (0.1, 0.03 * math.cos(2.0), 1.0)),
    "helix": (lambda: SpatialCurve(r=_helix, dr=_dhelix, ddr=_ddhelix, lam_start=0.0,
                                   lam_end=2 * math.pi, duration=4.0),
              tuple(_helix(0.0)), tuple(_helix(2 * math.pi))),
    "spline_cubic": (lambda: SpatialCurve.through_waypoints(WAYPOINTS, duration=6.0, degree=3),
                     tuple(WAYPOINTS[0]), tuple(WAYPOINTS[-1])),
    "spline_quintic": (lambda: SpatialCurve.through_waypoints(WAYPOINTS, duration=6.0, degree=5,
                                                              gripper=(0.0, 0.2, -0.5)),
                       tuple(WAYPOINTS[0]), tuple(WAYPOINTS[-1])),
    "gripper_reorientation": (lambda: GripperReorientation(point=(0.0347, 0.0696, 0.95),
                                                           gripper_start=(0.0, 0.0, 0.0),
                                                           gripper_end=(0.4, -0.3, 0.8),
                                                           duration=1.5),
                              (0.0347, 0.0696, 0.95), (0.0347, 0.0696, 0.95)),
}
NAMES = sorted(CATALOGUE)


@pytest.fixture(params=NAMES)
def entry(request):
    """(name, trajectory, expected start, expected end) for every catalogue motion."""
    make, start, end = CATALOGUE[request.param]
    return request.param, make(), np.array(start), np.array(end)


def fd_check(t_eval, f, df, ddf, T, bounds=None):
    """Central-difference check of df, ddf against f at the interior times; returns the errors.

    ``f``, ``df``, ``ddf`` map times (N,) to (N, 3). ``bounds`` = (M3, M4) bounds on the third and
    fourth derivatives; when None they are estimated from ``ddf`` on an h/4 grid (module docstring).
    """
    h = 1e-3 * T
    t = t_eval
    p, dp, ddp = f(t), df(t), ddf(t)
    pp, pm = f(t + h), f(t - h)
    v_fd = (pp - pm) / (2 * h)
    a_fd = (pp - 2 * p + pm) / h**2
    if bounds is None:
        tg = np.linspace(0.0, T, int(math.ceil(4 * T / h)) + 1)
        dg = tg[1] - tg[0]
        A = ddf(tg)
        M3 = float(np.max(np.abs(np.diff(A, axis=0)))) / dg
        M4 = float(np.max(np.abs(np.diff(A, 2, axis=0)))) / dg**2
    else:
        M3, M4 = bounds
    e_p = 4 * EPS * float(max(np.max(np.abs(pp)), np.max(np.abs(pm)), np.max(np.abs(p))))
    bound_v = 2 * (h**2 / 6 * M3 + e_p / h)
    bound_a = 2 * (h**2 / 12 * M4 + 4 * e_p / h**2)
    err_v = np.max(np.abs(v_fd - dp))
    err_a = np.max(np.abs(a_fd - ddp))
    assert err_v <= bound_v, (err_v, bound_v)
    assert err_a <= bound_a, (err_a, bound_a)
    return bound_v, bound_a, float(np.max(np.abs(dp))), float(np.max(np.abs(ddp)))


def _times_inside(T, n=37):
    h = 1e-3 * T
    return np.linspace(h, T - h, n)


# ------------------------------------------------------------------------------------------------
# all motions
# ------------------------------------------------------------------------------------------------
def test_velocity_and_acceleration_match_finite_differences(entry):
    """dp and ddp of every motion equal central differences of p within the stated bound."""
    name, traj, _, _ = entry
    T = traj.duration
    t = _times_inside(T)
    bv, ba, vmax, amax = fd_check(t, lambda x: traj.sample_many(x)[0],
                                  lambda x: traj.sample_many(x)[1],
                                  lambda x: traj.sample_many(x)[2], T)
    if name != "gripper_reorientation":  # M moves: the bound must be far below the signal
        # the cubic spline's knots (p'''' a jump) give the loosest bound: 1.1 % of max|ddp|
        assert bv < 1e-4 * vmax and ba < 2e-2 * amax, (bv, vmax, ba, amax)


def test_gripper_rates_match_finite_differences(entry):
    """The gripper rates and accelerations equal central differences of the angles."""
    name, traj, _, _ = entry
    t = _times_inside(traj.duration)
    if traj.gripper_many(t) is None:
        assert traj.sample(0.5 * traj.duration).gripper is None
        return
    bv, ba, wmax, _ = fd_check(t, lambda x: traj.gripper_many(x)[0],
                               lambda x: traj.gripper_many(x)[1],
                               lambda x: traj.gripper_many(x)[2], traj.duration)
    if name == "gripper_reorientation":
        assert bv < 1e-4 * wmax


def test_rest_at_both_ends(entry):
    """dp, ddp (and the gripper rates) are zero at t = 0 and t = duration to 1e-12."""
    _, traj, _, _ = entry
    for t in (0.0, traj.duration):
        s = traj.sample(t)
        assert np.max(np.abs(s.dp)) <= 1e-12
        assert np.max(np.abs(s.ddp)) <= 1e-12
        if s.gripper is not None:
            assert np.max(np.abs(s.dgripper)) <= 1e-12
            assert np.max(np.abs(s.ddgripper)) <= 1e-12


def test_start_and_end_points(entry):
    """The motion starts and ends at the points its constructor describes."""
    _, traj, start, end = entry
    np.testing.assert_allclose(traj.sample(0.0).p, start, rtol=0, atol=1e-12)
    np.testing.assert_allclose(traj.sample(traj.duration).p, end, rtol=0, atol=1e-12)
    np.testing.assert_allclose(traj.start, start, rtol=0, atol=1e-12)
    np.testing.assert_allclose(traj.end, end, rtol=0, atol=1e-12)


def test_sample_equals_sample_many(entry):
    """sample(t) and sample_many(t) return the same numbers (to 1e-15 relative)."""
    _, traj, _, _ = entry
    t = np.random.default_rng(7).uniform(0.0, traj.duration, 9)
    P, V, A = traj.sample_many(t)
    for k, tk in enumerate(t):
        s = traj.sample(float(tk))
        assert isinstance(s, TrajectorySample) and s.t == tk
        for got, ref in ((s.p, P[k]), (s.dp, V[k]), (s.ddp, A[k])):
            assert got.shape == (3,)
            np.testing.assert_allclose(got, ref, rtol=1e-15, atol=1e-15)


def test_times_and_time_validation(entry):
    """times(n) spans [0, duration] evenly; times outside it and NaN are refused."""
    _, traj, _, _ = entry
    T = traj.duration
    t = traj.times(11)
    assert t.shape == (11,) and t[0] == 0.0 and t[-1] == T
    np.testing.assert_allclose(np.diff(t), T / 10, rtol=1e-12)
    for bad_n in (1, 0, 2.5, True):
        with pytest.raises(ParameterError, match="'n'"):
            traj.times(bad_n)
    for bad_t in (-1e-6, T + 1e-6, -1.0, 2 * T):
        with pytest.raises(ParameterError, match="'t'"):
            traj.sample(bad_t)
        with pytest.raises(ParameterError, match="'t'"):
            traj.sample_many(np.array([0.0, bad_t]))
    with pytest.raises(NonFiniteInputError, match="'t'"):
        traj.sample(float("nan"))
    with pytest.raises(NonFiniteInputError, match="'t'"):
        traj.sample_many([0.0, float("inf")])
    with pytest.raises(ParameterError, match="'t'"):
        traj.sample(np.array([0.0, 1.0]))


def test_samples_are_read_only(entry):
    """A sample's arrays cannot be modified in place (the sample is immutable)."""
    _, traj, _, _ = entry
    s = traj.sample(0.3 * traj.duration)
    with pytest.raises(ValueError):
        s.p[0] = 1.0
    with pytest.raises(AttributeError):
        s.t = 1.0  # type: ignore[misc]


def test_repr_names_the_class(entry):
    """repr() is informative: the class name and the duration."""
    _, traj, _, _ = entry
    r = repr(traj)
    assert r.startswith(type(traj).__name__ + "(")
    assert repr(traj.duration) in r


def test_every_motion_is_feasible_on_the_full_model(entry):
    """Each catalogue motion (one of each kind) stays in the workspace and within the ratings."""
    name, traj, _, _ = entry
    rep = check_feasibility(FULL, traj, samples=60)
    assert rep.ok, f"{name}\n{rep}"
    assert rep.stroke_margin > 0


# ------------------------------------------------------------------------------------------------
# 1. the packaging parabola
# ------------------------------------------------------------------------------------------------
def test_packaging_literal_reading_of_7():
    """Defaults: through (x0,y0,z0) and (xk,y0,zk), z = a x^2 + c x + z0 with c = -a x0, x(t) of (7)."""
    prm = Parameters()
    m = PackagingParabola.from_params(prm)
    a = (prm.zk - prm.z0) / (prm.xk * (prm.xk - prm.x0))
    assert m.a == pytest.approx(a, rel=1e-15) and m.c == pytest.approx(-a * prm.x0, rel=1e-15)
    assert m.d == prm.z0 and m.lift is None and m.gripper is None
    assert m.duration == m.tau == prm.tau == 3.2
    assert m.a == pytest.approx(2.63818, abs=1e-5)  # 1/m, SPEC numbers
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
# 2-4, 6-7. lines, with hypothesis over random segments
# ------------------------------------------------------------------------------------------------
coord = st.floats(-0.5, 0.5, allow_nan=False)
points = st.tuples(coord, coord, st.floats(0.5, 1.3))
lengths = st.floats(1e-3, 0.6)
angles = st.floats(-math.pi, math.pi)
durations = st.floats(0.05, 20.0)
laws = st.sampled_from(TIME_LAWS)


def _check_line(traj, start, end, law):
    """Common checks of a straight segment start -> end run rest-to-rest by ``law``."""
    start, end = np.asarray(start, float), np.asarray(end, float)
    T = traj.duration
    d = end - start
    L = float(np.linalg.norm(d))
    e = d / L
    assert traj.length == pytest.approx(L, rel=1e-12)
    np.testing.assert_allclose(traj.direction, e, atol=1e-12)
    np.testing.assert_array_equal(traj.sample(0.0).p, start)
    np.testing.assert_allclose(traj.sample(T).p, end, rtol=0, atol=4 * EPS * np.abs(end).max())
    for tt in (0.0, T):
        s = traj.sample(tt)
        assert np.all(s.dp == 0.0) and np.all(s.ddp == 0.0)  # exactly
    t = traj.times(41)
    p, dp, ddp = traj.sample_many(t)
    rel = p - start
    along = rel @ e
    assert np.all(along >= -1e-12) and np.all(along <= L + 1e-12)
    assert np.all(np.diff(along) >= -1e-12)  # monotone progress
    np.testing.assert_allclose(rel - np.outer(along, e), 0.0, atol=1e-12)  # on the line
    np.testing.assert_allclose(dp - np.outer(dp @ e, e), 0.0, atol=1e-12 * (1 + L / T))
    assert np.all(dp @ e >= -1e-12)
    peak = traj.sample(T / 2).dp @ e  # peak speed at mid-time: 2 L/T (cycloid), 15/8 L/T (quintic)
    assert peak == pytest.approx((2.0 if law == "cycloidal" else 1.875) * L / T, rel=1e-12)
    fd_check(_times_inside(T, 7), lambda x: traj.sample_many(x)[0],
             lambda x: traj.sample_many(x)[1], lambda x: traj.sample_many(x)[2], T,
             bounds=(L * S3_MAX[law] / T**3, L * S4_MAX[law] / T**4))


@settings(max_examples=60, deadline=None)
@given(start=points, end=points, duration=durations, law=laws)
def test_point_to_point_random_segments(start, end, duration, law):
    """PointToPoint: random segments are straight, monotone, rest-to-rest, FD-consistent."""
    if np.linalg.norm(np.subtract(end, start)) < 1e-6:
        return
    traj = PointToPoint(start=start, end=end, duration=duration, time_law=law)
    _check_line(traj, start, end, law)


@settings(max_examples=40, deadline=None)
@given(start=points, dz=st.floats(-0.6, 0.6).filter(lambda v: abs(v) > 1e-4), duration=durations,
       law=laws)
def test_vertical_line_random(start, dz, duration, law):
    """VerticalLine: x and y stay fixed, z goes to z0 + dz (down for dz > 0)."""
    traj = VerticalLine(start=start, dz=dz, duration=duration, time_law=law)
    end = np.add(start, [0, 0, dz])
    _check_line(traj, start, end, law)
    p = traj.sample_many(traj.times(21))[0]
    assert np.all(p[:, :2] == np.asarray(start)[:2])


@settings(max_examples=60, deadline=None)
@given(start=points, length=lengths, elevation=st.floats(-math.pi / 2, math.pi / 2),
       azimuth=angles, duration=durations, law=laws)
def test_inclined_line_random(start, length, elevation, azimuth, duration, law):
    """InclinedLine: stays in the vertical plane of heading azimuth, at the given elevation."""
    traj = InclinedLine(start=start, length=length, elevation=elevation, azimuth=azimuth,
                        duration=duration, time_law=law)
    e = np.array([math.cos(elevation) * math.cos(azimuth),
                  math.cos(elevation) * math.sin(azimuth), -math.sin(elevation)])
    _check_line(traj, start, np.add(start, length * e), law)
    rel = traj.sample_many(traj.times(21))[0] - np.asarray(start)
    normal = np.array([-math.sin(azimuth), math.cos(azimuth), 0.0])  # of the vertical plane
    np.testing.assert_allclose(rel @ normal, 0.0, atol=1e-12)
    h = rel[:, :2] @ np.array([math.cos(azimuth), math.sin(azimuth)])  # along the plane
    assert np.all(h * math.cos(elevation) >= -1e-12)  # heading +azimuth, not the opposite
    np.testing.assert_allclose(-rel[:, 2] * math.cos(elevation), h * math.sin(elevation),
                               atol=1e-12)  # rise / run = tan(elevation)


@settings(max_examples=40, deadline=None)
@given(start=points, distance=st.floats(-0.6, 0.6).filter(lambda v: abs(v) > 1e-4),
       axis=st.sampled_from(["x", "y"]), duration=durations, law=laws)
def test_horizontal_line_random(start, distance, axis, duration, law):
    """HorizontalLine: z constant, only the chosen axis changes."""
    traj = HorizontalLine(start=start, distance=distance, axis=axis, duration=duration,
                          time_law=law)
    k = 0 if axis == "x" else 1
    end = np.array(start, float)
    end[k] += distance
    _check_line(traj, start, end, law)
    p = traj.sample_many(traj.times(21))[0]
    assert np.all(p[:, 2] == start[2]) and np.all(p[:, 1 - k] == start[1 - k])


@settings(max_examples=40, deadline=None)
@given(start=points, length=lengths, heading=angles, duration=durations, law=laws)
def test_horizontal_inclined_line_random(start, length, heading, duration, law):
    """HorizontalInclinedLine: z constant, direction (cos heading, sin heading, 0)."""
    traj = HorizontalInclinedLine(start=start, length=length, heading=heading,
                                  duration=duration, time_law=law)
    e = np.array([math.cos(heading), math.sin(heading), 0.0])
    _check_line(traj, start, np.add(start, length * e), law)
    assert np.all(traj.sample_many(traj.times(21))[0][:, 2] == start[2])


# ------------------------------------------------------------------------------------------------
# 5, 8, 9, 10. curves and re-orientation
# ------------------------------------------------------------------------------------------------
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
    np.testing.assert_allclose(p, np.array([_helix(v) for v in lam]), atol=1e-13)


def _time_of_sigma(traj, sigma):
    """Invert the (monotone) time law numerically: the t with s(t / T) = sigma."""
    from tripod.trajectories import _law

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
    """A natural cubic through two points is the segment (= PointToPoint); a quintic is refused."""
    a, b = (0.0, 0.05, 0.9), (0.1, -0.05, 1.0)
    spl = SpatialCurve.through_waypoints([a, b], duration=1.5, degree=3)
    ptp = PointToPoint(start=a, end=b, duration=1.5)
    t = spl.times(33)
    for x, y in zip(spl.sample_many(t), ptp.sample_many(t), strict=True):
        np.testing.assert_allclose(x, y, atol=1e-12)
    with pytest.raises(ParameterError, match="at least 3"):
        SpatialCurve.through_waypoints([a, b], duration=1.5, degree=5)


def test_collinear_waypoints_give_the_straight_line():
    """Equally spaced collinear waypoints: both splines reduce to the segment (= PointToPoint)."""
    a, b = np.array([0.0, 0.05, 0.9]), np.array([0.1, -0.05, 1.0])
    W = [a + f * (b - a) for f in np.linspace(0.0, 1.0, 5)]
    ptp = PointToPoint(start=a, end=b, duration=2.0)
    for degree in (3, 5):
        spl = SpatialCurve.through_waypoints(W, duration=2.0, degree=degree)
        t = spl.times(41)
        for x, y in zip(spl.sample_many(t), ptp.sample_many(t), strict=True):
            np.testing.assert_allclose(x, y, atol=1e-12)


def test_gripper_reorientation_keeps_m_fixed():
    """GripperReorientation: M and its derivatives fixed at the point; angles go g0 -> g1."""
    traj = CATALOGUE["gripper_reorientation"][0]()
    t = traj.times(51)
    p, dp, ddp = traj.sample_many(t)
    assert np.all(p == np.array([0.0347, 0.0696, 0.95])) and np.all(dp == 0) and np.all(ddp == 0)
    g, dg, _ = traj.gripper_many(t)
    np.testing.assert_array_equal(g[0], [0.0, 0.0, 0.0])
    np.testing.assert_allclose(g[-1], [0.4, -0.3, 0.8], atol=1e-15)
    frac = g / np.array([0.4, -0.3, 0.8])
    np.testing.assert_allclose(frac - frac[:, :1], 0.0, atol=1e-14)  # one common law
    assert np.all(np.diff(frac[:, 0]) >= 0)
    assert np.max(np.abs(dg[:, 2])) == pytest.approx(2 * 0.8 / 1.5, rel=1e-3)


def test_constant_gripper_is_reported_with_zero_rates():
    """A path motion with gripper=(...) reports those angles and zero rates at all times."""
    traj = CATALOGUE["point_to_point"][0]()
    s = traj.sample(0.7)
    np.testing.assert_array_equal(s.gripper, [0.1, -0.2, 0.3])
    assert np.all(s.dgripper == 0) and np.all(s.ddgripper == 0)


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
    (lambda: PointToPoint(start=P_START, end=P_START, duration=1.0), ParameterError, "end"),
    (lambda: PointToPoint(start=P_START, end=P_END, duration=0.0), ParameterError, "duration"),
    (lambda: PointToPoint(start=P_START, end=P_END, duration=NAN), NonFiniteInputError,
     "duration"),
    (lambda: PointToPoint(start=P_START, end=(0.1, NAN, 0.9), duration=1.0),
     NonFiniteInputError, "end"),
    (lambda: PointToPoint(start=(0.0, 0.0), end=P_END, duration=1.0), ParameterError, "start"),
    (lambda: PointToPoint(start=P_START, end=P_END, duration=1.0, gripper=(0.0, NAN, 0.0)),
     NonFiniteInputError, "gripper"),
    (lambda: PointToPoint(start=P_START, end=P_END, duration=True), ParameterError, "duration"),
    (lambda: VerticalLine(start=P_START, dz=0.0, duration=1.0), ParameterError, "dz"),
    (lambda: VerticalLine(start=P_START, dz=0.1, duration=-2.0), ParameterError, "duration"),
    (lambda: InclinedLine(start=P_START, length=0.0, elevation=0.3, duration=1.0),
     ParameterError, "length"),
    (lambda: InclinedLine(start=P_START, length=0.1, elevation=NAN, duration=1.0),
     NonFiniteInputError, "elevation"),
    (lambda: HorizontalLine(start=P_START, distance=0.0, duration=1.0), ParameterError,
     "distance"),
    (lambda: HorizontalLine(start=P_START, distance=0.1, axis="z", duration=1.0),
     ParameterError, "axis"),
    (lambda: HorizontalInclinedLine(start=P_START, length=-0.1, heading=0.0, duration=1.0),
     ParameterError, "length"),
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
    (lambda: SpatialCurve(r=_helix, dr=_dhelix, ddr=_ddhelix, lam_start=1.0, lam_end=1.0,
                          duration=1.0), ParameterError, "lam_end"),
    (lambda: SpatialCurve(r=lambda s: np.array([0.0, 0.0, 1.0]), dr=lambda s: np.zeros(3),
                          ddr=lambda s: np.zeros(3), duration=1.0), ParameterError, "'r'"),
    (lambda: SpatialCurve(r=_helix, dr=lambda s: 2 * _dhelix(s), ddr=_ddhelix, duration=1.0),
     ParameterError, "'dr'"),
    (lambda: SpatialCurve(r=lambda s: np.zeros(2), dr=_dhelix, ddr=_ddhelix, duration=1.0),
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
    (lambda: GripperReorientation(point=P_START, gripper_start=(0.1, 0, 0),
                                  gripper_end=(0.1, 0, 0), duration=1.0),
     ParameterError, "gripper_end"),
    (lambda: GripperReorientation(point=P_START, gripper_start=(0, 0, 0),
                                  gripper_end=(0.1, 0, 0), duration=0.0),
     ParameterError, "duration"),
    (lambda: GripperReorientation(point=(NAN, 0, 1), gripper_start=(0, 0, 0),
                                  gripper_end=(0.1, 0, 0), duration=1.0),
     NonFiniteInputError, "point"),
]


@pytest.mark.parametrize("make, exc, name", BAD, ids=[f"{i}-{b[2]}" for i, b in enumerate(BAD)])
def test_bad_inputs_raise_errors_naming_the_parameter(make, exc, name):
    """NaN, non-positive durations, zero-length paths, wrong derivatives: errors name the input."""
    with pytest.raises(exc, match=name):
        make()


def test_errors_belong_to_the_tripod_family():
    """All refusals are tripod.TripodError (and ValueError) subclasses."""
    with pytest.raises(tripod.TripodError):
        PointToPoint(start=P_START, end=P_START, duration=1.0)
    with pytest.raises(ValueError):
        PointToPoint(start=P_START, end=P_END, duration=float("nan"))


def test_trajectory_is_abstract():
    """Trajectory cannot be instantiated; every catalogue class is a Trajectory."""
    with pytest.raises(TypeError):
        Trajectory(duration=1.0)  # type: ignore[abstract]
    assert all(isinstance(CATALOGUE[n][0](), Trajectory) for n in NAMES)


# ------------------------------------------------------------------------------------------------
# feasibility against the real model (tripod.Tripod)
# ------------------------------------------------------------------------------------------------
FULL = tripod.Tripod(variant="full")
REDUCED = tripod.Tripod(variant="reduced")


def _geometric_rod_speeds(params, p, dp):
    """dl_i/dt = (M - base_i) . dM / |M - base_i|, independent of the Tripod model."""
    out = []
    for b in params.base_points:
        d = p - np.asarray(b)
        out.append(np.einsum("ij,ij->i", d, dp) / np.linalg.norm(d, axis=1))
    return np.column_stack(out)


def test_packaging_peak_rod_speed_is_151_mm_s():
    """Default packaging move: peak rod speed 151 mm/s (SPEC), the geometric value to 0.02 mm/s.

    SPEC rounds to the mm/s: |peak - 151| <= 0.5 mm/s. The 200-sample peak underestimates the
    true one by at most |l'''| (dt/2)^2 / 2 with |l'''| <= 0.6 m/s^3 near the peak and
    dt = 3.2/199 s: 2e-5 m/s; the fine-grid geometric peak is the reference.
    """
    move = PackagingParabola.from_params(FULL.params)
    rep = check_feasibility(FULL, move, samples=200)
    assert isinstance(rep, FeasibilityReport)
    assert abs(rep.rod_speed.peak - 0.151) <= 0.0005
    assert rep.rod_speed.index == 3 and rep.rod_speed.rating == 0.160 and rep.rod_speed.ok
    t = move.times(20001)
    p, dp, _ = move.sample_many(t)
    ref = np.abs(_geometric_rod_speeds(FULL.params, p, dp)).max()
    assert ref == pytest.approx(0.151212, abs=1e-6)
    assert rep.rod_speed.peak <= ref + 1e-12
    assert ref - rep.rod_speed.peak <= 2e-5
    # the model's rod speeds at the samples are the geometric ones
    p, dp, _ = move.sample_many(rep.times)
    np.testing.assert_allclose(rep.length_rates, _geometric_rod_speeds(FULL.params, p, dp),
                               atol=1e-12)


def test_packaging_peak_feed_forward_voltage_is_about_22_v():
    """Default packaging move: peak |u| of (21) about 22 V (SPEC, rounded: 22 +- 0.5 V), < 24 V."""
    rep = check_feasibility(FULL, PackagingParabola.from_params(), samples=200)
    assert abs(rep.voltage.peak - 22.0) <= 0.5
    assert rep.voltage.peak < FULL.params.u_max and rep.voltage.ok
    # against the paper route's (21) on the forces of an independent inverse-dynamics call
    from tripod.paper import voltages

    k = int(np.argmax(np.abs(rep.voltages).max(axis=1)))
    s = PackagingParabola.from_params().sample(float(rep.times[k]))
    q, v, a = FULL.state_from_point(s.p, s.dp, s.ddp)
    u = voltages(FULL.params, FULL.inverse_dynamics(q, v, a).F, FULL.length_rates(q, v))
    np.testing.assert_allclose(rep.voltages[k], u, rtol=1e-12)
    assert rep.voltage.peak == pytest.approx(np.abs(rep.voltages).max(), rel=1e-15)
    k = int(np.argmin(np.abs(rep.times - rep.voltage.time)))
    assert abs(rep.voltages[k, rep.voltage.index - 1]) == rep.voltage.peak
    # the report's forces are the model's inverse dynamics at that sample
    move = PackagingParabola.from_params()
    s = move.sample(float(rep.times[k]))
    q, v, a = FULL.state_from_point(s.p, s.dp, s.ddp)
    np.testing.assert_allclose(rep.forces[k], FULL.inverse_dynamics(q, v, a).F, atol=1e-9)
    assert rep.force.ok and rep.servo_torque.ok and rep.servo_speed.ok and rep.ok
    assert rep.servo_torque.peak is not None and rep.servo_torques.shape == (200, 3)


def test_packaging_servo_speed_is_the_model_psi_rate():
    """For a world-orientation move the servo speed is |d psi / dt| = |d gamma / dt| of the model."""
    move = PackagingParabola.from_params()
    rep = check_feasibility(FULL, move, samples=50)
    P, V, A = move.sample_many(rep.times)
    psi_rate = [FULL.state_from_point(P[k], V[k], A[k])[1][FULL.index("psi")]
                for k in range(rep.times.size)]
    np.testing.assert_allclose(rep.servo_rates[:, 0], psi_rate, atol=1e-12)
    assert np.all(rep.servo_rates[:, 1:] == 0.0)


def test_reduced_model_report_has_no_servo_torque():
    """On the reduced model the servo torque is n/a; the actuator numbers match the full model."""
    move = PackagingParabola.from_params()
    red = check_feasibility(REDUCED, move, samples=100)
    full = check_feasibility(FULL, move, samples=100)
    assert red.variant == "reduced" and red.servo_torque.peak is None and red.servo_torque.ok
    assert red.servo_torques is None
    assert red.rod_speed.peak == pytest.approx(full.rod_speed.peak, rel=1e-12)
    # the models' forces differ by at most 0.08 N on this move (the gripper's pendulum reaction),
    # i.e. 0.08 N / r = 4e-3 V of voltage (measured 2e-3 V)
    assert red.voltage.peak == pytest.approx(full.voltage.peak, abs=0.005)
    assert "n/a" in str(red)


def test_reduced_model_refuses_a_gripper_motion():
    """Checking a moving gripper on the reduced model (which cannot represent it) is refused."""
    with pytest.raises(ParameterError, match="reduced"):
        check_feasibility(REDUCED, CATALOGUE["gripper_reorientation"][0]())


def test_path_leaving_the_stroke_raises_stroke_error():
    """A vertical drop of 0.4 m overextends leg 3: StrokeError with leg, margin and the time."""
    move = VerticalLine(start=P_START, dz=0.4, duration=2.0)
    with pytest.raises(StrokeError) as info:
        check_feasibility(FULL, move)
    err = info.value
    assert isinstance(err, WorkspaceError)
    assert err.leg in (1, 2, 3) and err.margin > 0
    assert "t = " in str(err) and "VerticalLine" in str(err)
    # the same with a retraction below l_min
    with pytest.raises(WorkspaceError):
        check_feasibility(REDUCED, PointToPoint(start=P_START, end=(0.0, 0.0, 0.5), duration=2.0))


def test_too_fast_move_is_reported_infeasible():
    """The packaging move in 1.5 s exceeds the LA36 speed and the 24 V limit: .ok is False."""
    move = PackagingParabola.from_params(Parameters().replace(tau=1.5))
    rep = check_feasibility(FULL, move, samples=100)
    assert not rep.rod_speed.ok and not rep.voltage.ok and not rep.ok
    assert rep.rod_speed.peak == pytest.approx(0.151212 * 3.2 / 1.5, rel=1e-3)  # speed ~ 1/tau
    assert "NOT feasible" in str(rep)


def test_report_table_lists_every_quantity():
    """str(report) is a table with the five quantities, their ratings and a verdict."""
    rep = check_feasibility(FULL, PackagingParabola.from_params(), samples=20)
    text = str(rep)
    for word in ("rod speed", "force", "voltage", "servo torque", "servo speed", "stroke margin",
                 "feasible", "leg 3", "0.16", "500", "24"):
        assert word in text, word
    assert len(rep.checks) == 5


def test_feasibility_argument_validation():
    """Bad sample counts and non-trajectories are refused."""
    with pytest.raises(ParameterError, match="'n'"):
        check_feasibility(FULL, PackagingParabola.from_params(), samples=1)
    with pytest.raises(ParameterError, match="trajectory"):
        check_feasibility(FULL, "packaging")  # type: ignore[arg-type]
