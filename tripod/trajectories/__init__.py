"""Programmed motions of the tripod: the paper's packaging parabola (7) and its particular motions.

Every trajectory gives, at time ``t`` in ``[0, duration]`` s, the position ``p`` (m), velocity
``dp`` (m/s) and acceleration ``ddp`` (m/s^2) of the hinge node M in the absolute frame Oxyz
(**z points down**, ``docs/conventions.md`` section 1), and the gripper angles (psi, alpha, beta)
in rad with their rates, or ``None`` meaning "keep the gripper's world orientation"
(psi = -gamma, alpha = beta = 0, resolved by the kinematics). Every motion is twice continuously
differentiable and starts and ends at rest: it is a fixed geometric path P(sigma), sigma in
[0, 1], run by a rest-to-rest time law sigma = s(t / duration) with s(0) = 0, s(1) = 1 and
s'(0) = s'(1) = s''(0) = s''(1) = 0, so that dp = ddp = 0 at both ends (exactly, in floating
point, for both laws).

Time laws (``time_law=``):

* ``"cycloidal"`` (default, the law of (7)): s(u) = u - sin(2 pi u) / (2 pi); peak speed 2x mean.
* ``"quintic"``: s(u) = 10 u^3 - 15 u^4 + 6 u^5; peak speed 1.875x the mean.

The ten motions (``docs/conventions.md`` section 4, the paper's list of particular motions):

====  ====================================  ======================================================
 No.  Class / constructor                   Motion of M (gripper)
====  ====================================  ======================================================
  1   :class:`PackagingParabola`            Paper (7): parabola z = a x^2 + c x + z0 in the plane
                                            y = y0, c = -a x0, a from z(xk) = zk; optional
                                            ``lift`` (chord clearance). Gripper keeps its world
                                            orientation.
  2   :meth:`Line.point_to_point`           Straight line between two points ("repositioning").
  3   :meth:`Line.vertical`                 Vertical straight line (along z, + is down).
  4   :meth:`Line.inclined`                 Straight line at any elevation in a vertical plane of
                                            any heading.
  5   :class:`VerticalPlaneCurve`           Graph z = f(h) in a vertical plane (callable with its
                                            two derivatives, or polynomial); h the abscissa.
  6   :meth:`Line.horizontal`               Horizontal straight line along the world x (or y) axis.
  7   :meth:`Line.horizontal_inclined`      Horizontal straight line at any heading.
  8   :class:`HorizontalPlaneCurve`         Graph y = f(x) in the horizontal plane z = const.
  9   :class:`SpatialCurve`                 Arbitrary curve r(lambda) with its two derivatives, or
                                            a natural cubic / quintic spline through waypoints.
 10   :class:`GripperReorientation`         M fixed; the gripper angles move rest-to-rest between
                                            two sets.
====  ====================================  ======================================================

Motions 1-9 hold the gripper angles constant (``gripper=(psi, alpha, beta)``) or, by default
(``gripper=None``), keep the gripper's world orientation.

The five straight lines are one class, :class:`Line`. Its tripod 0.1 names ``PointToPoint``,
``VerticalLine``, ``InclinedLine``, ``HorizontalLine`` and ``HorizontalInclinedLine`` still work
for one release: calling one issues a :class:`DeprecationWarning` and returns the equivalent
:class:`Line`, so ``isinstance(x, VerticalLine)`` no longer holds (use ``isinstance(x, Line)``
and ``x.kind``).

Modules: :mod:`~tripod.trajectories.base` (the :class:`Trajectory` interface, samples, time laws),
:mod:`~tripod.trajectories.lines`, :mod:`~tripod.trajectories.parabola`,
:mod:`~tripod.trajectories.curves`, :mod:`~tripod.trajectories.reorientation` (the motions),
:mod:`~tripod.trajectories.reference` (:func:`reference_samples`: the programmed lengths, rates
and E of a motion, and :func:`check_trajectory`), :mod:`~tripod.trajectories.dynamics_along`
(:func:`inverse_dynamics_along`) and :mod:`~tripod.trajectories.feasibility`
(:func:`check_feasibility`: the peak rod speed, actuator force, feed-forward voltage (21) and
servo torque and speed of a motion on a ``tripod.Tripod``, against the LA36 / servo ratings).

The time-optimal law (``docs/time_optimal.md``): :func:`optimize_time` runs a motion's geometric
path as fast as the rod-speed, force and voltage limits (times a margin) allow and returns a
:class:`TimeOptimalTrajectory`; :mod:`~tripod.trajectories.path_coefficients` (the forces affine in
s'', s'^2 and s', from the model's inverse dynamics), :mod:`~tripod.trajectories.reachability`
and :mod:`~tripod.trajectories.transcription` (the two routes),
:mod:`~tripod.trajectories.phase_profile` (the law in the phase plane, its smoothing),
:mod:`~tripod.trajectories.time_scaling` (uniform time scaling; the smallest duration of the
paper's law) and :mod:`~tripod.trajectories.intervals` (their set algebra).

Example:
    >>> from tripod.parameters import Parameters
    >>> move = PackagingParabola.from_params(Parameters())
    >>> s = move.sample(move.duration)
    >>> [round(float(v), 4) for v in s.p]
    [0.25, 0.0696, 1.01]
    >>> float(abs(s.dp).max()), float(abs(s.ddp).max())
    (0.0, 0.0)
"""

from tripod.trajectories.base import TIME_LAWS, Trajectory, TrajectorySample
from tripod.trajectories.curves import HorizontalPlaneCurve, SpatialCurve, VerticalPlaneCurve
from tripod.trajectories.dynamics_along import MotionDynamics, inverse_dynamics_along
from tripod.trajectories.feasibility import FeasibilityReport, LimitCheck, check_feasibility
from tripod.trajectories.lines import (
    LINE_KINDS,
    HorizontalInclinedLine,
    HorizontalLine,
    InclinedLine,
    Line,
    PointToPoint,
    VerticalLine,
)
from tripod.trajectories.parabola import PackagingParabola
from tripod.trajectories.path_coefficients import PathDynamics, PathLimits, path_dynamics, path_grid
from tripod.trajectories.phase_profile import PhaseProfile, SmoothedTimeLaw
from tripod.trajectories.reachability import ReachabilityResult, reachability_profile
from tripod.trajectories.reference import ReferenceSamples, check_trajectory, reference_samples
from tripod.trajectories.reorientation import GripperReorientation
from tripod.trajectories.time_optimal import (
    TimeOptimalResult,
    TimeOptimalTrajectory,
    optimal_profile,
    optimize_time,
)
from tripod.trajectories.time_scaling import law_min_duration, max_rate
from tripod.trajectories.transcription import transcription_profile

__all__ = [
    "TrajectorySample",
    "Trajectory",
    "TIME_LAWS",
    "PackagingParabola",
    "Line",
    "LINE_KINDS",
    "VerticalPlaneCurve",
    "HorizontalPlaneCurve",
    "SpatialCurve",
    "GripperReorientation",
    "LimitCheck",
    "FeasibilityReport",
    "check_feasibility",
    "ReferenceSamples",
    "reference_samples",
    "check_trajectory",
    "MotionDynamics",
    "inverse_dynamics_along",
    # the time-optimal law (docs/time_optimal.md)
    "optimize_time",
    "optimal_profile",
    "TimeOptimalTrajectory",
    "TimeOptimalResult",
    "PathLimits",
    "PathDynamics",
    "path_dynamics",
    "path_grid",
    "PhaseProfile",
    "SmoothedTimeLaw",
    "reachability_profile",
    "ReachabilityResult",
    "transcription_profile",
    "max_rate",
    "law_min_duration",
    # deprecated since 0.2 (they return a Line), removed in 0.3
    "PointToPoint",
    "VerticalLine",
    "InclinedLine",
    "HorizontalLine",
    "HorizontalInclinedLine",
]
