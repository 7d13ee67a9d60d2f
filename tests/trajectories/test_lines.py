"""Tests of :mod:`tripod.trajectories.lines`: the straight lines, their constructors, the aliases.

Random segments (hypothesis) are straight, monotone, rest-to-rest and consistent with central
differences (the bound of :mod:`trajectory_support`, with the closed-form derivative bounds of a
line); the deprecated tripod 0.1 names return the same lines, bit for bit.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from trajectory_support import EPS, P_END, P_START, S3_MAX, S4_MAX, fd_check, times_inside

import tripod.trajectories as trajectories
from tripod.exceptions import NonFiniteInputError, ParameterError
from tripod.trajectories import LINE_KINDS, TIME_LAWS, Line, Trajectory
from tripod.trajectories.base import _law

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
    fd_check(times_inside(T, 7), lambda x: traj.sample_many(x)[0],
             lambda x: traj.sample_many(x)[1], lambda x: traj.sample_many(x)[2], T,
             bounds=(L * S3_MAX[law] / T**3, L * S4_MAX[law] / T**4))


@settings(max_examples=60, deadline=None)
@given(start=points, end=points, duration=durations, law=laws)
def test_point_to_point_random_segments(start, end, duration, law):
    """PointToPoint: random segments are straight, monotone, rest-to-rest, FD-consistent."""
    if np.linalg.norm(np.subtract(end, start)) < 1e-6:
        return
    traj = Line.point_to_point(start=start, end=end, duration=duration, time_law=law)
    _check_line(traj, start, end, law)


@settings(max_examples=40, deadline=None)
@given(start=points, dz=st.floats(-0.6, 0.6).filter(lambda v: abs(v) > 1e-4), duration=durations,
       law=laws)
def test_vertical_line_random(start, dz, duration, law):
    """VerticalLine: x and y stay fixed, z goes to z0 + dz (down for dz > 0)."""
    traj = Line.vertical(start=start, dz=dz, duration=duration, time_law=law)
    end = np.add(start, [0, 0, dz])
    _check_line(traj, start, end, law)
    p = traj.sample_many(traj.times(21))[0]
    assert np.all(p[:, :2] == np.asarray(start)[:2])


@settings(max_examples=60, deadline=None)
@given(start=points, length=lengths, elevation=st.floats(-math.pi / 2, math.pi / 2),
       azimuth=angles, duration=durations, law=laws)
def test_inclined_line_random(start, length, elevation, azimuth, duration, law):
    """InclinedLine: stays in the vertical plane of heading azimuth, at the given elevation."""
    traj = Line.inclined(start=start, length=length, elevation=elevation, azimuth=azimuth,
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
    traj = Line.horizontal(start=start, distance=distance, axis=axis, duration=duration,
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
    traj = Line.horizontal_inclined(start=start, length=length, heading=heading,
                                  duration=duration, time_law=law)
    e = np.array([math.cos(heading), math.sin(heading), 0.0])
    _check_line(traj, start, np.add(start, length * e), law)
    assert np.all(traj.sample_many(traj.times(21))[0][:, 2] == start[2])


# ------------------------------------------------------------------------------------------------
# bad inputs
# ------------------------------------------------------------------------------------------------
NAN = float("nan")
BAD = [
    # (constructor, exception, parameter named in the message)
    (lambda: Line.point_to_point(start=P_START, end=P_START, duration=1.0), ParameterError, "end"),
    (lambda: Line.point_to_point(start=P_START, end=P_END, duration=0.0), ParameterError, "duration"),
    (lambda: Line.point_to_point(start=P_START, end=P_END, duration=NAN), NonFiniteInputError,
     "duration"),
    (lambda: Line.point_to_point(start=P_START, end=(0.1, NAN, 0.9), duration=1.0),
     NonFiniteInputError, "end"),
    (lambda: Line.point_to_point(start=(0.0, 0.0), end=P_END, duration=1.0), ParameterError, "start"),
    (lambda: Line.point_to_point(start=P_START, end=P_END, duration=1.0, gripper=(0.0, NAN, 0.0)),
     NonFiniteInputError, "gripper"),
    (lambda: Line.point_to_point(start=P_START, end=P_END, duration=True), ParameterError, "duration"),
    (lambda: Line.vertical(start=P_START, dz=0.0, duration=1.0), ParameterError, "dz"),
    (lambda: Line.vertical(start=P_START, dz=0.1, duration=-2.0), ParameterError, "duration"),
    (lambda: Line.inclined(start=P_START, length=0.0, elevation=0.3, duration=1.0),
     ParameterError, "length"),
    (lambda: Line.inclined(start=P_START, length=0.1, elevation=NAN, duration=1.0),
     NonFiniteInputError, "elevation"),
    (lambda: Line.horizontal(start=P_START, distance=0.0, duration=1.0), ParameterError,
     "distance"),
    (lambda: Line.horizontal(start=P_START, distance=0.1, axis="z", duration=1.0),
     ParameterError, "axis"),
    (lambda: Line.horizontal_inclined(start=P_START, length=-0.1, heading=0.0, duration=1.0),
     ParameterError, "length"),
]


@pytest.mark.parametrize("make, exc, name", BAD, ids=[f"{i}-{b[2]}" for i, b in enumerate(BAD)])
def test_bad_inputs_raise_errors_naming_the_parameter(make, exc, name):
    """NaN, non-positive durations, zero-length paths, wrong derivatives: errors name the input."""
    with pytest.raises(exc, match=name):
        make()


# ------------------------------------------------------------------------------------------------
# one Line, five constructors; the deprecated 0.1 names
# ------------------------------------------------------------------------------------------------
CONSTRUCTORS = {
    "point_to_point": dict(start=P_START, end=(-0.05, 0.0, 1.0), duration=2.0,
                           gripper=(0.1, -0.2, 0.3)),
    "vertical": dict(start=(0.0, 0.05, 0.90), dz=0.15, duration=2.0, time_law="quintic"),
    "inclined": dict(start=(-0.05, 0.0, 1.05), length=0.15, elevation=0.5, azimuth=0.7,
                     duration=2.0),
    "horizontal": dict(start=(0.0, -0.05, 0.95), distance=0.15, axis="y", duration=2.0),
    "horizontal_inclined": dict(start=(-0.05, -0.05, 1.0), length=0.15, heading=0.8,
                                duration=2.0),
}
OLD_NAMES = {"point_to_point": "PointToPoint", "vertical": "VerticalLine",
             "inclined": "InclinedLine", "horizontal": "HorizontalLine",
             "horizontal_inclined": "HorizontalInclinedLine"}


def _assert_same_motion(a, b):
    """Two trajectories with bitwise equal positions, rates and gripper angles."""
    t = a.times(57)
    assert a.duration == b.duration and a.time_law == b.time_law
    for x, y in zip(a.sample_many(t), b.sample_many(t), strict=True):
        np.testing.assert_array_equal(x, y)
    ga, gb = a.gripper_many(t), b.gripper_many(t)
    assert (ga is None) == (gb is None)
    if ga is not None:
        for x, y in zip(ga, gb, strict=True):
            np.testing.assert_array_equal(x, y)


@pytest.mark.parametrize("kind", LINE_KINDS)
def test_every_constructor_builds_a_line_of_its_kind(kind):
    """Each named constructor returns a Line whose kind names it; the displacement arguments are
    attributes; repr names the constructor and evaluates back to the same motion."""
    line = getattr(Line, kind)(**CONSTRUCTORS[kind])
    assert type(line) is Line and isinstance(line, Trajectory)
    assert line.kind == kind
    r = repr(line)
    assert r.startswith(f"Line.{kind}(") and repr(line.duration) in r
    for name, value in CONSTRUCTORS[kind].items():
        if name not in ("start", "end", "duration", "gripper", "time_law"):
            assert getattr(line, name) == value, name
            assert f"{name}={value!r}" in r
    again = eval(r, {"Line": Line})  # noqa: S307 -- the repr is a constructor call
    assert repr(again) == r
    _assert_same_motion(line, again)


def test_line_init_is_point_to_point():
    """Line(start=, end=, ...) is Line.point_to_point(...)."""
    kw = CONSTRUCTORS["point_to_point"]
    a, b = Line(**kw), Line.point_to_point(**kw)
    assert repr(a) == repr(b) and a.kind == "point_to_point"
    _assert_same_motion(a, b)


def test_line_end_points_follow_the_constructors():
    """The end point of each constructor: start + the displacement it describes."""
    s = np.array(P_START)
    cases = [
        (Line.vertical(start=s, dz=-0.1, duration=1.0), s + [0.0, 0.0, -0.1]),
        (Line.horizontal(start=s, distance=0.2, duration=1.0), s + [0.2, 0.0, 0.0]),
        (Line.horizontal(start=s, distance=0.2, axis="y", duration=1.0), s + [0.0, 0.2, 0.0]),
        (Line.horizontal_inclined(start=s, length=0.1, heading=math.pi / 2, duration=1.0),
         s + [0.1 * math.cos(math.pi / 2), 0.1, 0.0]),
        (Line.inclined(start=s, length=0.1, elevation=math.pi / 2, duration=1.0),
         s + [0.1 * math.cos(math.pi / 2), 0.0, -0.1]),
    ]
    for line, end in cases:
        np.testing.assert_array_equal(line.end, end)
        assert line.length == pytest.approx(0.1 if "length" in repr(line) else
                                            float(np.linalg.norm(end - s)), rel=1e-15)


@pytest.mark.parametrize("kind", LINE_KINDS)
def test_deprecated_names_warn_and_return_the_same_line(kind):
    """The 0.1 class names still build the move: a DeprecationWarning naming the constructor,
    and a Line with bitwise the same samples (not an instance of the old name)."""
    old = getattr(trajectories, OLD_NAMES[kind])
    with pytest.warns(DeprecationWarning, match=rf"{OLD_NAMES[kind]} is deprecated.*Line\.{kind}"):
        line = old(**CONSTRUCTORS[kind])
    new = getattr(Line, kind)(**CONSTRUCTORS[kind])
    assert type(line) is Line and line.kind == kind and repr(line) == repr(new)
    assert not isinstance(line, old)
    _assert_same_motion(line, new)


def test_deprecated_names_keep_their_errors():
    """A bad argument through an old name raises the constructor's error (after the warning)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        with pytest.raises(ParameterError, match="'dz'"):
            trajectories.Line.vertical(start=P_START, dz=0.0, duration=1.0)
        with pytest.raises(ParameterError, match="'axis'"):
            trajectories.Line.horizontal(start=P_START, distance=0.1, axis="z", duration=1.0)
        with pytest.raises(TypeError):
            trajectories.Line.point_to_point(P_START, P_END, 1.0)  # keyword-only, as before


def test_line_samples_equal_the_0_1_formulas():
    """The samples of every constructor are, bit for bit, those of the 0.1 classes: the end point
    computed as then, the segment start + s(t) (end - start) with the exact end."""
    for kind, kw in CONSTRUCTORS.items():
        line = getattr(Line, kind)(**kw)
        a = np.array(kw["start"], dtype=float)
        if kind == "point_to_point":
            b = np.array(kw["end"], dtype=float)
        elif kind == "vertical":
            b = a + np.array([0.0, 0.0, kw["dz"]])
        elif kind == "inclined":
            ce, se = math.cos(kw["elevation"]), math.sin(kw["elevation"])
            b = a + kw["length"] * np.array([ce * math.cos(kw["azimuth"]),
                                             ce * math.sin(kw["azimuth"]), -se])
        elif kind == "horizontal":
            b = a + kw["distance"] * np.array([0.0, 1.0, 0.0])
        else:
            b = a + kw["length"] * np.array([math.cos(kw["heading"]), math.sin(kw["heading"]),
                                             0.0])
        np.testing.assert_array_equal(line.end, b)
        t = line.times(33)
        s = _law(line.time_law, t / line.duration)[0]
        p = a + s[:, None] * (b - a)
        p[s == 1.0] = b
        np.testing.assert_array_equal(line.sample_many(t)[0], p)
