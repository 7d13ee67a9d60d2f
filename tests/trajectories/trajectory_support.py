"""Shared by the tests of :mod:`tripod.trajectories`: a catalogue of every motion, the FD check.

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

from tripod.parameters import Parameters
from tripod.trajectories import (
    GripperReorientation,
    HorizontalPlaneCurve,
    Line,
    PackagingParabola,
    SpatialCurve,
    VerticalPlaneCurve,
)

EPS = float(np.finfo(float).eps)
P_START = (0.0347, 0.0696, 0.868)  # docs/conventions.md section 2, m
P_END = (0.250, 0.0696, 1.010)
S3_MAX = {"cycloidal": 4 * math.pi**2, "quintic": 60.0}  # max |s'''(u)|
S4_MAX = {"cycloidal": 8 * math.pi**3, "quintic": 360.0}  # max |s''''(u)|


# ------------------------------------------------------------------------------------------------
# catalogue: one or more instances of every class, all inside the default workspace
# ------------------------------------------------------------------------------------------------
def helix(lam):
    return np.array([0.05 * math.cos(lam), 0.03 + 0.05 * math.sin(lam), 0.9 + 0.02 * lam])


def dhelix(lam):
    return np.array([-0.05 * math.sin(lam), 0.05 * math.cos(lam), 0.02])


def ddhelix(lam):
    return np.array([-0.05 * math.cos(lam), -0.05 * math.sin(lam), 0.0])


WAYPOINTS = np.array([P_START, (0.10, 0.05, 0.95), (0.15, -0.02, 1.00), (0.05, -0.05, 1.05),
                      (-0.05, 0.0, 0.95)])

CATALOGUE = {
    "packaging": (lambda: PackagingParabola.from_params(Parameters()), P_START, P_END),
    "packaging_lift": (lambda: PackagingParabola.from_params(lift=0.02), P_START, P_END),
    "packaging_quintic": (lambda: PackagingParabola.from_params(time_law="quintic"), P_START,
                          P_END),
    "point_to_point": (lambda: Line.point_to_point(start=P_START, end=(-0.05, 0.0, 1.0),
                                                   duration=2.0, gripper=(0.1, -0.2, 0.3)),
                       P_START, (-0.05, 0.0, 1.0)),
    "point_to_point_quintic": (lambda: Line.point_to_point(start=P_START, end=(-0.05, 0.0, 1.0),
                                                           duration=2.0, time_law="quintic"),
                               P_START, (-0.05, 0.0, 1.0)),
    "vertical": (lambda: Line.vertical(start=(0.0, 0.05, 0.90), dz=0.15, duration=2.0),
                 (0.0, 0.05, 0.90), (0.0, 0.05, 1.05)),
    "inclined": (lambda: Line.inclined(start=(-0.05, 0.0, 1.05), length=0.15, elevation=0.5,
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
    "horizontal": (lambda: Line.horizontal(start=(-0.1, 0.05, 0.95), distance=0.2, duration=2.0),
                   (-0.1, 0.05, 0.95), (0.1, 0.05, 0.95)),
    "horizontal_y": (lambda: Line.horizontal(start=(0.0, -0.05, 0.95), distance=0.15, axis="y",
                                             duration=2.0),
                     (0.0, -0.05, 0.95), (0.0, 0.10, 0.95)),
    "horizontal_inclined": (lambda: Line.horizontal_inclined(start=(-0.05, -0.05, 1.0),
                                                             length=0.15, heading=0.8,
                                                             duration=2.0),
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
    "helix": (lambda: SpatialCurve(r=helix, dr=dhelix, ddr=ddhelix, lam_start=0.0,
                                   lam_end=2 * math.pi, duration=4.0),
              tuple(helix(0.0)), tuple(helix(2 * math.pi))),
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


def entry_of(name):
    """(name, trajectory, expected start, expected end) of the catalogue motion ``name``."""
    make, start, end = CATALOGUE[name]
    return name, make(), np.array(start), np.array(end)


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


def times_inside(T, n=37):
    """``n`` times inside (0, T), 1e-3 T from either end (room for the central differences)."""
    h = 1e-3 * T
    return np.linspace(h, T - h, n)
