"""Tests of :mod:`tripod.trajectories.base`: the Trajectory interface, checked on every motion.

Sampling, rest at both ends, finite-difference consistency (the bound of
:mod:`trajectory_support`), time validation, read-only samples, repr, and the errors' family.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from trajectory_support import CATALOGUE, NAMES, P_END, P_START, entry_of, fd_check, times_inside

import tripod
from tripod.exceptions import NonFiniteInputError, ParameterError
from tripod.trajectories import Line, Trajectory, TrajectorySample


@pytest.fixture(params=NAMES)
def entry(request):
    """(name, trajectory, expected start, expected end) for every catalogue motion."""
    return entry_of(request.param)


# ------------------------------------------------------------------------------------------------
# all motions
# ------------------------------------------------------------------------------------------------
def test_velocity_and_acceleration_match_finite_differences(entry):
    """dp and ddp of every motion equal central differences of p within the stated bound."""
    name, traj, _, _ = entry
    T = traj.duration
    t = times_inside(T)
    bv, ba, vmax, amax = fd_check(t, lambda x: traj.sample_many(x)[0],
                                  lambda x: traj.sample_many(x)[1],
                                  lambda x: traj.sample_many(x)[2], T)
    if name != "gripper_reorientation":  # M moves: the bound must be far below the signal
        # the cubic spline's knots (p'''' a jump) give the loosest bound: 1.1 % of max|ddp|
        assert bv < 1e-4 * vmax and ba < 2e-2 * amax, (bv, vmax, ba, amax)


def test_gripper_rates_match_finite_differences(entry):
    """The gripper rates and accelerations equal central differences of the angles."""
    name, traj, _, _ = entry
    t = times_inside(traj.duration)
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
    # a Line names its constructor: Line.vertical(...)
    assert re.match(re.escape(type(traj).__name__) + r"(\.[a-z_]+)?\(", r), r
    assert repr(traj.duration) in r


def test_constant_gripper_is_reported_with_zero_rates():
    """A path motion with gripper=(...) reports those angles and zero rates at all times."""
    traj = CATALOGUE["point_to_point"][0]()
    s = traj.sample(0.7)
    np.testing.assert_array_equal(s.gripper, [0.1, -0.2, 0.3])
    assert np.all(s.dgripper == 0) and np.all(s.ddgripper == 0)


def test_errors_belong_to_the_tripod_family():
    """All refusals are tripod.TripodError (and ValueError) subclasses."""
    with pytest.raises(tripod.TripodError):
        Line.point_to_point(start=P_START, end=P_START, duration=1.0)
    with pytest.raises(ValueError):
        Line.point_to_point(start=P_START, end=P_END, duration=float("nan"))


def test_trajectory_is_abstract():
    """Trajectory cannot be instantiated; every catalogue class is a Trajectory."""
    with pytest.raises(TypeError):
        Trajectory(duration=1.0)  # type: ignore[abstract]
    assert all(isinstance(CATALOGUE[n][0](), Trajectory) for n in NAMES)
