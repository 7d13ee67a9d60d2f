"""The time-optimal law (:func:`tripod.trajectories.optimize_time`): the independent route,
grid convergence, active limits, no violation on a fine resampling, the paper's law, the
trajectory interface and the refusals. Numbers are those of ``docs/time_optimal.md``."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tripod.benchmarking import motions
from tripod.exceptions import NonFiniteInputError, ParameterError, StrokeError
from tripod.parameters import Parameters
from tripod.trajectories import (
    PackagingParabola,
    TimeOptimalTrajectory,
    check_feasibility,
    inverse_dynamics_along,
    optimal_profile,
    optimize_time,
    reference_samples,
    transcription_profile,
)

P = Parameters()
MOVE = PackagingParabola.from_params(P)


@pytest.fixture(scope="module")
def result(full):
    """The packaging move on the full model at margin 1 (grid 1000, window 20 ms)."""
    return optimize_time(full, MOVE, 1.0)


def _utilisation(robot, traj, t, limits):
    """|dl/dt|, |F|, |u| of the worst leg over the scaled limits, from the model's inverse
    dynamics along the trajectory (independent of the path coefficients), (N, 3)."""
    md = inverse_dynamics_along(robot, traj, t)
    u = (md.F + P.s * md.ldot) / P.r
    return np.column_stack([np.abs(md.ldot).max(1) / limits.v_max,
                            np.abs(md.F).max(1) / limits.F_max, np.abs(u).max(1) / limits.u_max])


# ------------------------------------------------------------------------------------------------
# two routes, one optimum
# ------------------------------------------------------------------------------------------------
def test_transcription_agrees_with_reachability(result, full):
    """Route 2 (IPOPT on a midpoint transcription, its own coefficients at the midpoints, started
    from a cycloidal law) against route 1 on the same grid: measured -3.9e-5 relative. The
    issue asks for 1 %; 1e-3 is 25x the measured difference and is still crossed by any change
    of the problem in one route (without the back-EMF term s_emf l' s' the move is 0.44 % shorter,
    without the friction xi l' s' 0.20 %, at 1000 intervals: ``python benchmarks/time_optimal.py
    --study terms``)."""
    two = transcription_profile(full, MOVE, result.limits, 1000)
    assert two.route == "transcription"
    assert abs(two.duration / result.optimal_duration - 1.0) < 1e-3
    # the two profiles are the same curve s'(s): compare on the cruise (away from the bang-bang
    # ends, where 1000 intervals resolve the jumps differently)
    mid = (result.profile.s > 0.1) & (result.profile.s < 0.9)
    np.testing.assert_allclose(np.interp(result.profile.s[mid], two.s, two.sdot),
                               result.profile.sdot[mid], rtol=2e-3)


def test_both_routes_converge_with_the_grid(reduced):
    """Grid refinement: route 1's optimal duration changes by -0.0037 % from 500 to 1000
    intervals and by -0.0019 % from 1000 to 2000 (``tripod optimize-time --report
    convergence``; the test takes the cheaper pair); the issue's bound is 0.1 %. It decreases:
    the end limits make the grid problem slightly stricter than the continuous one. Route 2
    converges faster (midpoint rule: +0.0007 % from 250 to 500) and lies below route 1 by their
    remaining gap (7.7e-5 at 500)."""
    d1 = optimal_profile(reduced, MOVE, 1.0, grid=500).duration
    d2 = optimal_profile(reduced, MOVE, 1.0, grid=1000).duration
    assert abs(d2 / d1 - 1.0) < 1e-3
    assert d2 <= d1 * (1 + 1e-9)
    t1 = optimal_profile(reduced, MOVE, 1.0, route="transcription", grid=250).duration
    t2 = optimal_profile(reduced, MOVE, 1.0, route="transcription", grid=500).duration
    assert abs(t2 / t1 - 1.0) < 1e-4
    assert 0.0 <= d1 / t2 - 1.0 < 2e-4


@pytest.mark.parametrize("name", [n for n in motions() if n != "gripper_reorientation"])
def test_every_geometric_motion_has_a_time_optimal_law(name, reduced):
    """The other motions of the paper, on a coarser grid (300): the routes agree within 3e-3
    (measured at most 8.7e-4, route 1's first-order error at 300 intervals; 2.9e-4 at 1000; the
    issue's bound is 1 %), and the smoothed move beats the paper's law."""
    move = motions()[name]
    res = optimize_time(reduced, move, 1.0, grid=300)
    two = transcription_profile(reduced, move, res.limits, 300)
    assert abs(two.duration / res.optimal_duration - 1.0) < 3e-3
    assert res.duration < res.paper_law_min_tau


# ------------------------------------------------------------------------------------------------
# limits: active almost everywhere, never exceeded
# ------------------------------------------------------------------------------------------------
def test_a_limit_is_active_on_every_interval_of_the_optimal_law(result):
    """At the start or at the end of each interval of the grid's law (x = s'^2 linear), some
    limit is within 1 % of its bound on 999 of the 1000 intervals (the exception: the interval
    at the switch to the final braking, 98.1 %), as bang-bang / limit-riding demands."""
    p, d, lim = result.profile, result.dynamics, result.limits
    u = p.sddot
    start = d.at(p.s[:-1]).utilisation(lim, p.sdot[:-1], u).max(axis=1)
    end = d.at(p.s[1:]).utilisation(lim, p.sdot[1:], u).max(axis=1)
    active = np.maximum(start, end) >= 0.99
    assert active.mean() >= 0.995
    assert np.maximum(start, end).min() > 0.97
    assert start.max() <= 1.0 + 1e-9  # the node limits hold exactly (round-off)


def test_a_limit_is_active_at_almost_every_instant_of_the_smoothed_move(result, full):
    """Of the 1 ms instants of the smoothed move, 95.1 % have a limit within 1 % of its bound
    (model inverse dynamics, not the coefficients). The others are the filter's ramps at the
    ends, where s'' rises from 0 over the 20 ms window and the optimal law itself accelerates or
    brakes for 37 ms and 6 ms: all lie within 3 windows of an end."""
    traj = result.trajectory
    t = traj.times(round(traj.duration / 1e-3) + 1)
    worst = _utilisation(full, traj, t, result.limits).max(axis=1)
    idle = t[worst < 0.99]
    assert idle.size <= 0.06 * t.size
    w = traj.law.window
    assert np.all((idle <= 3 * w) | (idle >= traj.duration - 3 * w))


@pytest.mark.parametrize("variant,margin,samples", [("full", 1.0, 4001), ("reduced", 0.8, 2001)])
def test_no_limit_is_exceeded_on_a_fine_resampling(variant, margin, samples, full, reduced,
                                                   result):
    """check_feasibility (the model's inverse dynamics, independent of the coefficients and of
    the samples the stretch was computed on) at 4001 (2001) times: every peak is within margin x
    rating, with no tolerance. The stretch keeps 1e-4 in reserve; the measured peaks are
    0.99957 (rod speed) and 0.99913 (voltage) of the limits at margin 1."""
    robot = full if variant == "full" else reduced
    res = result if margin == 1.0 else optimize_time(robot, MOVE, margin)
    rep = check_feasibility(robot, res.trajectory, samples=samples)
    assert rep.rod_speed.peak <= margin * P.v_max
    assert rep.force.peak <= margin * P.F_max
    assert rep.voltage.peak <= margin * P.u_max
    assert rep.rod_speed.peak > 0.995 * margin * P.v_max  # and it rides the limit


# ------------------------------------------------------------------------------------------------
# the paper's law (7) within the same limits
# ------------------------------------------------------------------------------------------------
def test_paper_law_min_tau_is_the_smallest_feasible_duration(result, reduced):
    """tau_min = 3.0242 s (the issue's "about 3.0 s", computed with the full model's
    coefficients; the binding limit, the rod speed, is the same for both models): at tau_min the
    cycloidal law touches it (checked with the reduced model's inverse dynamics on 4001
    samples, which need not contain the law's peak sample), 0.1 % faster it exceeds it; the
    time-optimal move is 2.14x faster."""
    tau = result.paper_law_min_tau
    assert tau == pytest.approx(3.0242, abs=1e-4)
    at = check_feasibility(reduced, PackagingParabola.from_params(P.replace(tau=tau)), 4001)
    use = max(c.utilisation for c in (at.rod_speed, at.force, at.voltage))
    assert 1.0 - 1e-4 <= use <= 1.0 + 1e-6
    faster = check_feasibility(reduced,
                               PackagingParabola.from_params(P.replace(tau=0.999 * tau)), 801)
    assert not (faster.rod_speed.ok and faster.force.ok and faster.voltage.ok)
    assert result.duration < tau / 2.1


# ------------------------------------------------------------------------------------------------
# the Trajectory
# ------------------------------------------------------------------------------------------------
def test_the_move_is_a_trajectory_like_the_others(result):
    traj = result.trajectory
    assert isinstance(traj, TimeOptimalTrajectory) and traj.time_law == "time-optimal"
    # the duration: the optimum + the window + the stretch, on the 1 ms grid of the benchmark
    assert round(traj.duration / 1e-3) * 1e-3 == pytest.approx(traj.duration, abs=1e-12)
    assert result.smoothing_cost == pytest.approx(
        traj.law.stretch * (result.optimal_duration + traj.law.window) - result.optimal_duration)
    assert 1.0 <= traj.law.stretch < 1.002
    a, b = traj.sample(0.0), traj.sample(traj.duration)
    np.testing.assert_array_equal(a.p, MOVE.start)
    np.testing.assert_array_equal(b.p, MOVE.end)
    for x in (a.dp, a.ddp, b.dp, b.ddp):
        assert np.all(x == 0.0)
    # p(t) = P(sigma(t)) on the packaging parabola
    t = traj.times(501)
    p, dp, ddp = traj.sample_many(t)
    np.testing.assert_allclose(p[:, 2], MOVE.z_of_x(p[:, 0]), rtol=0, atol=1e-14)
    assert np.all(p[:, 1] == P.y0)
    # twice differentiable: central differences of p and dp against dp and ddp, h = 1e-5 s;
    # truncation h^2/6 max|p'''| with |p'''| <= 0.3 m x |s'''| <= 0.3 x 6e3 m/s^3: 1e-7 m/s^2
    # for dp, 1e-7 m/s^3 x ... for ddp the jerk's own jumps (at the filter's breakpoints) bound
    # the error by h |jerk jump| / 2 <= 3e-2 m/s^2
    h = 1e-5
    ti = t[1:-1]
    pp, dpp, _ = traj.sample_many(ti + h)
    pm, dpm, _ = traj.sample_many(ti - h)
    _, dpi, ddpi = traj.sample_many(ti)
    np.testing.assert_allclose((pp - pm) / (2 * h), dpi, rtol=0, atol=2e-7)
    np.testing.assert_allclose((dpp - dpm) / (2 * h), ddpi, rtol=0, atol=3e-2)
    assert "PackagingParabola" in repr(traj)
    # the controllers' programme
    ref = reference_samples(P, traj, t)
    assert np.abs(ref.dl).max() <= P.v_max


def test_bad_inputs_are_refused_by_name(full, reduced):
    with pytest.raises(ParameterError, match="'margin'"):
        optimize_time(reduced, MOVE, 0.0)
    with pytest.raises(ParameterError, match="'margin'"):
        optimize_time(reduced, MOVE, 1.2)
    with pytest.raises(NonFiniteInputError, match="'margin'"):
        optimize_time(reduced, MOVE, math.nan)
    with pytest.raises(ParameterError, match=r"\[0\.3122, 1\]"):
        optimize_time(reduced, MOVE, 0.3)
    with pytest.raises(StrokeError, match="at s = "):
        optimize_time(reduced, PackagingParabola.from_params(P, lift=0.5), 1.0)
    with pytest.raises(ParameterError, match="'route'"):
        optimize_time(reduced, MOVE, 1.0, route="bisection")
    with pytest.raises(ParameterError, match="'grid'"):
        optimize_time(reduced, MOVE, 1.0, grid=1)
    with pytest.raises(NonFiniteInputError, match="'window'"):
        optimize_time(reduced, MOVE, 1.0, window=math.inf)
    with pytest.raises(ParameterError, match="'robot'"):
        optimize_time("full", MOVE, 1.0)
