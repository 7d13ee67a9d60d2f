"""The building blocks of the time-optimal law: the path coefficients
(:mod:`tripod.trajectories.path_coefficients`), the set algebra (:mod:`~tripod.trajectories.
intervals`), the phase-plane law and its smoothing (:mod:`~tripod.trajectories.phase_profile`)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tripod.exceptions import NonFiniteInputError, ParameterError, StrokeError
from tripod.parameters import Parameters
from tripod.trajectories import (
    GripperReorientation,
    Line,
    PackagingParabola,
    PathLimits,
    PhaseProfile,
    SmoothedTimeLaw,
    path_dynamics,
    path_grid,
)
from tripod.trajectories.intervals import intersect, quadratic_set, union

P = Parameters()
MOVE = PackagingParabola.from_params(P)


# ------------------------------------------------------------------------------------------------
# the coefficients of F = a s'' + b s'^2 + c s' + d
# ------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("variant", ["full", "reduced"])
def test_forces_are_affine_in_sddot_sdot2_sdot(variant, full, reduced):
    """(1) is exact: the coefficients from four inverse dynamics reproduce the forces of other
    motions, computed by the public ``Tripod.inverse_dynamics`` (with its consistency check), to
    round-off. The forces are O(100 N) and each term a few hundred N at most, so 1e-9 N is
    ~1e3 eps of them; a dropped or mis-signed term (friction xi l' s' is ~30 N at s' = 1) fails
    by orders of magnitude."""
    robot = full if variant == "full" else reduced
    s = np.array([0.0, 0.13, 0.5, 0.87, 1.0])
    dyn = path_dynamics(robot, MOVE, s)
    Pt, P1, P2 = MOVE._geometry(s)
    for sd, sdd in ((0.7, -1.3), (1.9, 42.0), (0.05, -80.0)):
        direct = np.array([robot.inverse_dynamics(*robot.state_from_point(
            Pt[k], P1[k] * sd, P2[k] * sd * sd + P1[k] * sdd)).F for k in range(s.size)])
        np.testing.assert_allclose(dyn.forces(np.full(s.size, sd), np.full(s.size, sdd)), direct,
                                   rtol=0, atol=1e-9)


def test_the_linear_term_is_the_rod_friction(reduced):
    """c = xi l': the only term linear in s' of the inverse dynamics is the rods' friction (rnea
    is quadratic in v; the friction enters the square KKT system on the actuated rods only), and
    dl/ds is the kinematic rate at s' = 1 (leg_state)."""
    s = path_grid(20)
    dyn = path_dynamics(reduced, MOVE, s)
    np.testing.assert_allclose(dyn.c, P.xi * dyn.dl_ds, rtol=1e-12, atol=1e-12)
    Pt, P1, _ = MOVE._geometry(s)
    from tripod.model import kinematics as kin  # noqa: PLC0415 -- the reference, only here

    np.testing.assert_allclose(dyn.dl_ds, kin.leg_state(P, Pt, P1, np.zeros_like(P1)).dl,
                               rtol=0, atol=1e-14)


def test_interpolated_coefficients_match_direct_evaluations(reduced):
    """``PathDynamics.at`` (cubic Hermite, three-point slopes) against the coefficients computed at
    the midpoints of a 300-interval grid: measured 9e-11 of each coefficient's largest value
    (b); 1e-9 leaves a factor 11 and still catches a lower-order interpolation (a linear one
    errs by ~1e-6 here)."""
    s = path_grid(300)
    dyn = path_dynamics(reduced, MOVE, s)
    mid = 0.5 * (s[1:] + s[:-1])
    direct = path_dynamics(reduced, MOVE, mid)
    interp = dyn.at(mid)
    for name in ("l", "dl_ds", "a", "b", "c", "d"):
        ref = getattr(direct, name)
        err = np.abs(getattr(interp, name) - ref).max() / np.abs(ref).max()
        assert err < 1e-9, (name, err)
    with pytest.raises(ParameterError, match="'s' must lie in"):
        dyn.at([1.5])


@pytest.mark.parametrize("margin,error", [(0.0, ParameterError), (-0.5, ParameterError),
                                          (1.0000001, ParameterError), (math.nan, NonFiniteInputError),
                                          (math.inf, NonFiniteInputError), (True, ParameterError),
                                          ("0.9", ParameterError)])
def test_margin_outside_0_1_is_refused_by_name(margin, error):
    with pytest.raises(error, match="'margin'.*\\(0, 1\\]"):
        PathLimits.from_params(P, margin)


def test_limits_scale_the_three_ratings():
    lim = PathLimits.from_params(P, 0.8)
    assert (lim.v_max, lim.F_max, lim.u_max) == (0.8 * P.v_max, 0.8 * P.F_max, 0.8 * P.u_max)
    assert lim.voltage_force == pytest.approx(P.r * 0.8 * P.u_max)


def test_a_path_leaving_the_workspace_is_refused_with_s_and_m(reduced):
    """A lifted parabola that leaves the stroke: StrokeError naming the leg, s and M."""
    with pytest.raises(StrokeError, match=r"leg 1.*at s = .*M = "):
        path_dynamics(reduced, PackagingParabola.from_params(P, lift=0.5), path_grid(50))


def test_motions_without_a_geometric_path_or_with_gripper_angles_on_reduced(reduced):
    turn = GripperReorientation(point=(0.0347, 0.0696, 0.95), gripper_start=(0, 0, 0),
                                gripper_end=(0.4, -0.3, 0.8), duration=1.5)
    with pytest.raises(ParameterError, match="geometric path of M"):
        path_dynamics(reduced, turn, path_grid(10))
    tilted = Line.vertical(start=(0.0, 0.05, 0.90), dz=0.1, duration=2.0, gripper=(0.1, 0, 0))
    with pytest.raises(ParameterError, match="'reduced' model"):
        path_dynamics(reduced, tilted, path_grid(10))
    with pytest.raises(NonFiniteInputError):
        path_dynamics(reduced, MOVE, [0.0, math.nan, 1.0])
    with pytest.raises(ParameterError, match="increase strictly"):
        path_dynamics(reduced, MOVE, [0.0, 0.5, 0.5, 1.0])


def test_grid_is_clustered_at_the_ends():
    s = path_grid(1000)
    h = np.diff(s)
    assert s[0] == 0.0 and s[-1] == 1.0 and np.all(h > 0)
    # ds/dxi = (1 - 0.99) + 0.99 (1 - cos 2 pi xi): the first step is 0.01 / n + 0.99 (2 pi^2 / 3) / n^3
    assert h[0] == pytest.approx(0.01e-3 + 0.99 * 2 * math.pi**2 / 3 * 1e-9, rel=1e-3)
    assert h.max() == pytest.approx(1.99e-3, rel=1e-3)
    with pytest.raises(ParameterError):
        path_grid(1)
    with pytest.raises(ParameterError):
        path_grid(10, clustering=1.0)


# ------------------------------------------------------------------------------------------------
# the set algebra
# ------------------------------------------------------------------------------------------------
def test_quadratic_sets_against_a_dense_scan():
    """quadratic_set against the sign of the quadratic on a dense grid, for random coefficients
    (points within 1e-9 of an interval end are not judged: round-off of the roots)."""
    rng = np.random.default_rng(11)
    y = np.linspace(0.0, 3.0, 3001)
    for _ in range(300):
        c = rng.normal(size=3) * rng.choice([1e-3, 1.0, 1e3], size=3)
        if rng.random() < 0.2:
            c[2] = 0.0
        S = quadratic_set(*c, 3.0)
        inside = np.zeros(y.size, dtype=bool)
        near = np.zeros(y.size, dtype=bool)
        for lo, hi in S:
            inside |= (y >= lo) & (y <= hi)
            near |= (np.abs(y - lo) < 1e-9) | (np.abs(y - hi) < 1e-9)
        truth = c[0] + c[1] * y + c[2] * y * y >= 0.0
        assert np.all((inside == truth) | near), c
    assert intersect([(0, 1), (2, 3)], [(0.5, 2.5)]) == [(0.5, 1), (2, 2.5)]
    assert union([[(0, 1)], [(0.5, 2)], [(3, 4)]]) == [(0, 2), (3, 4)]


# ------------------------------------------------------------------------------------------------
# the law in the phase plane and its smoothing
# ------------------------------------------------------------------------------------------------
def _triangle(n: int = 200) -> PhaseProfile:
    """Constant acceleration 2 to s = 1/2, then -2 (s'^2 = 4 s, then 4 (1 - s)): bang-bang,
    duration 2 / sqrt(2) s."""
    s = np.linspace(0.0, 1.0, n + 1)
    return PhaseProfile(s, np.sqrt(4.0 * np.minimum(s, 1.0 - s)), "test")


def test_phase_profile_is_exact_in_time():
    p = _triangle()
    assert p.duration == pytest.approx(math.sqrt(2.0), rel=1e-14)
    np.testing.assert_allclose(p.sddot, np.r_[np.full(100, 2.0), np.full(100, -2.0)], rtol=1e-12)
    s, sd, sdd, S = p.evaluate(p.times)
    np.testing.assert_allclose(s, p.s, atol=1e-14)
    np.testing.assert_allclose(sd, p.sdot, atol=1e-13)
    # the integral of s: s = t^2 up to T/2
    t = np.linspace(0.0, p.duration / 2, 7)
    np.testing.assert_allclose(p.evaluate(t)[3], t**3 / 3.0, atol=1e-14)
    with pytest.raises(ParameterError, match="infinite"):
        PhaseProfile(np.array([0.0, 0.5, 1.0]), np.zeros(3))


def test_smoothed_law_is_twice_differentiable_and_at_rest_at_both_ends():
    """The box filter of width w: s'' continuous (no jump above its slope times the step), zero
    velocity and acceleration exactly at both ends, duration k (T + w), and the finite
    differences of s and s' agree with s' and s'' to the truncation of the step."""
    law = SmoothedTimeLaw(_triangle(), window=0.05, stretch=1.01)
    D = law.duration
    assert D == pytest.approx(1.01 * (math.sqrt(2.0) + 0.05), rel=1e-14)
    s, sd, sdd = law.evaluate(np.array([0.0, D]))
    assert s.tolist() == [0.0, 1.0] and sd.tolist() == [0.0, 0.0] and sdd.tolist() == [0.0, 0.0]
    h = 1e-5
    t = np.linspace(h, D - h, 20001)
    s, sd, sdd = law.evaluate(t)
    sp, sdp, _ = law.evaluate(t + h)
    sm, sdm, _ = law.evaluate(t - h)
    # s''' <= 2 * 2 / w / k^3 = 80 / 1.03, so |s''(t + dt) - s''(t)| <= 80 dt
    dt = t[1] - t[0]
    assert np.abs(np.diff(sdd)).max() <= 80.0 * dt * 1.001
    # central differences: truncation <= h^2 / 6 max|s'''| (~1.3e-8) plus round-off 2 eps / h
    np.testing.assert_allclose((sp - sm) / (2 * h), sd, rtol=0, atol=1e-7)
    np.testing.assert_allclose((sdp - sdm) / (2 * h), sdd, rtol=0, atol=1e-5)
    assert np.all(np.diff(s) >= 0.0) and s.min() >= 0.0 and s.max() <= 1.0
