"""The fastest run of a geometric path within the rod-speed, force and voltage limits.

Given a geometric path of M, P(s), s in [0, 1] (the packaging parabola by default; any motion
of :mod:`tripod.trajectories` with a geometric path), with the gripper held as the path says
(the world orientation, psi = -gamma, alpha = beta = 0, for the packaging move), find the time
law s(t), at rest at both ends, of minimum duration such that for every leg i and at every
instant

    |dl_i/dt| <= m v_max,   |F_i| <= m F_max,   |u_i| <= m u_max,  u_i = (F_i + s dl_i/dt) / r,

m the ``margin`` in (0, 1] that leaves headroom for feedback, F_i from the full model's inverse
dynamics (or the reduced model's). The forces are affine in (s'', s'^2, s')
(:mod:`~tripod.trajectories.path_coefficients`), with the s'-linear terms of the rod friction and the
back-EMF kept exactly.

:func:`optimize_time` solves it by one of two independent routes,

* ``"reachability"`` (default): controllable sets on (s, s'^2) and a greedy forward pass
  (:mod:`~tripod.trajectories.reachability`), the s'-terms solved in closed form;
* ``"transcription"``: a direct transcription solved by IPOPT through CasADi
  (:mod:`~tripod.trajectories.transcription`),

and returns a :class:`TimeOptimalResult` whose ``trajectory`` is a :class:`TimeOptimalTrajectory`,
a :class:`~tripod.trajectories.Trajectory` like the others (controllers, plant, benchmark). The
optimal law is bang-bang in places (its s'' jumps), so the trajectory runs it through a box filter
of ``window`` s (:class:`~tripod.trajectories.phase_profile.SmoothedTimeLaw`): twice continuously
differentiable, at rest with zero acceleration at both ends, ``window`` s longer. The filter can
cross a limit by a little where the optimal law rides one; a uniform stretch, the smallest that
keeps every limit at every sample of a dense resampling (:func:`~tripod.trajectories.
time_scaling.max_rate`), puts it back inside, and the duration is rounded up to a multiple of
``quantum`` (the control period, so that :func:`tripod.sim.run_episode` accepts it). The result
reports the optimal duration, the delivered one and the difference.

Example:
    >>> import tripod
    >>> res = optimize_time(tripod.Tripod("reduced"), margin=0.9)      # doctest: +SKIP
    >>> res.optimal_duration, res.duration, res.paper_law_min_tau     # doctest: +SKIP
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Any

import numpy as np

from tripod.exceptions import ParameterError
from tripod.model.robot import Tripod
from tripod.trajectories.base import ArrayTriple, Trajectory, _PathTrajectory, _positive
from tripod.trajectories.parabola import PackagingParabola
from tripod.trajectories.path_coefficients import (
    PathDynamics,
    PathLimits,
    geometric_path,
    path_dynamics,
    path_grid,
)
from tripod.trajectories.phase_profile import PhaseProfile, SmoothedTimeLaw
from tripod.trajectories.reachability import ReachabilityResult, reachability_profile
from tripod.trajectories.time_scaling import law_min_duration, max_rate
from tripod.trajectories.transcription import transcription_profile

__all__ = ["ROUTES", "TimeOptimalTrajectory", "TimeOptimalResult", "optimize_time",
           "optimal_profile", "resample_times", "DEFAULT_GRID", "DEFAULT_WINDOW",
           "DEFAULT_QUANTUM", "STRETCH_SAFETY"]

#: The two routes of :func:`optimize_time`.
ROUTES = ("reachability", "transcription")
#: Default number of grid intervals: the duration of route 1 changes by -0.0038 % from 500 to
#: 1000 intervals and by -0.0019 % from 1000 to 2000 on the packaging move
#: (``tripod optimize-time --report convergence``, ``docs/time_optimal.md``).
DEFAULT_GRID = 1000
#: Default width of the box filter, s: in closed loop at margin 1 the compensating controller
#: misses the 0.05 mm RMS requirement with 10 ms and meets it with 20 ms
#: (``python benchmarks/time_optimal.py --study smoothing``, ``docs/time_optimal.md``).
DEFAULT_WINDOW = 0.02
#: Default duration quantum, s: the control period of the benchmark.
DEFAULT_QUANTUM = 1e-3
#: Relative reserve of the stretch against the limits: the smoothed law is made to keep
#: (1 - 1e-4) times each limit at the samples of the resampling, so that the peaks between
#: samples (which are spaced so that a limit changes by well under 1e-4 between them) stay
#: inside the limit itself.
STRETCH_SAFETY = 1e-4
#: Uniformly spaced samples of the resampling (the breakpoints of the filtered law are added).
_RESAMPLES = 20001


class TimeOptimalTrajectory(_PathTrajectory):
    """A geometric path run by a smoothed time-optimal law (a :class:`Trajectory`).

    p(t) = P(sigma(t)), with sigma the :class:`~tripod.trajectories.phase_profile.
    SmoothedTimeLaw` ``law``; the gripper angles are the path's (constant, or the world
    orientation). ``time_law`` is ``"time-optimal"``.

    Args:
        path: The motion whose geometric path is run (its own duration and law are ignored).
        law: The time law.

    Attributes:
        path: The path's motion.
        law: The :class:`~tripod.trajectories.phase_profile.SmoothedTimeLaw`.
    """

    def __init__(self, path: _PathTrajectory, law: SmoothedTimeLaw) -> None:
        if not isinstance(path, _PathTrajectory):
            raise ParameterError(f"parameter 'path' must be a motion with a geometric path, got "
                                 f"{type(path).__name__}")
        if not isinstance(law, SmoothedTimeLaw):
            raise ParameterError(f"parameter 'law' must be a SmoothedTimeLaw, got "
                                 f"{type(law).__name__}")
        super().__init__(duration=law.duration, gripper=path.gripper, time_law="cycloidal")
        self.time_law = "time-optimal"
        self.path = path
        self.law = law

    def _law(self, t: np.ndarray) -> ArrayTriple:
        return self.law.evaluate(t)

    def _geometry(self, sigma: np.ndarray) -> ArrayTriple:
        return self.path._geometry(sigma)

    def path_coordinate(self, t: Any) -> ArrayTriple:
        """sigma, d sigma/dt, d2 sigma/dt2 (1, 1/s, 1/s^2) at the times ``t`` (N,), s."""
        return self.law.evaluate(self._check_times(t))

    def _repr_fields(self) -> list[tuple[str, Any]]:
        return [("path", self.path), ("duration", self.duration),
                ("window", self.law.window), ("stretch", round(self.law.stretch, 9))]


@dataclass(frozen=True, eq=False)
class TimeOptimalResult:
    """The result of :func:`optimize_time`. SI units.

    Attributes:
        trajectory: The smoothed move, a :class:`TimeOptimalTrajectory`.
        profile: The optimal law of the grid (bang-bang in places), a
            :class:`~tripod.trajectories.phase_profile.PhaseProfile`.
        route: ``"reachability"`` or ``"transcription"``.
        variant: The model (``"full"`` or ``"reduced"``).
        limits: The scaled limits (:class:`~tripod.trajectories.path_coefficients.PathLimits`).
        dynamics: The path's coefficients on the grid of route 1 (also computed for route 2,
            for the resampling and the paper's law).
        paper_law_min_tau: The smallest duration of the paper's cycloidal law (7) along the path
            that keeps the same limits, s.
        reachability: Route 1's sets (admissible and controllable), or ``None`` for route 2.
    """

    trajectory: TimeOptimalTrajectory
    profile: PhaseProfile
    route: str
    variant: str
    limits: PathLimits
    dynamics: PathDynamics
    paper_law_min_tau: float
    reachability: ReachabilityResult | None

    @property
    def optimal_duration(self) -> float:
        """The duration of the optimal law of the grid, s."""
        return self.profile.duration

    @property
    def duration(self) -> float:
        """The duration of the smoothed move, s."""
        return self.trajectory.duration

    @property
    def smoothing_cost(self) -> float:
        """duration - optimal_duration, s: the filter window, the stretch and the rounding."""
        return self.duration - self.optimal_duration

    @property
    def margin(self) -> float:
        """The margin on the three ratings."""
        return self.limits.margin


def _count(value: Any, name: str, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < low:
        raise ParameterError(f"parameter {name!r} must be an integer >= {low}, got {value!r}")
    return int(value)


def _duration(value: Any, name: str) -> float:
    """A duration > 0 s, else ParameterError (type, sign) / NonFiniteInputError (NaN, inf)."""
    return _positive(value, name, "s")


def resample_times(law: SmoothedTimeLaw, samples: int = _RESAMPLES) -> np.ndarray:
    """The times (before the stretch) at which the smoothed law is checked: ``samples`` equally
    spaced ones and every breakpoint of its s'' (the profile's nodes and the nodes + window),
    sorted, in [0, T + w]."""
    T = law.profile.duration
    knots = law.profile.times
    t = np.concatenate([np.linspace(0.0, T + law.window, samples), knots, knots + law.window])
    return np.unique(np.clip(t, 0.0, T + law.window))


def _inputs(robot: Tripod, path: Trajectory | None, margin: float, route: str, grid: int
            ) -> tuple[PathLimits, _PathTrajectory, int]:
    if route not in ROUTES:
        raise ParameterError(f"parameter 'route' must be one of {ROUTES}, got {route!r}")
    if not isinstance(robot, Tripod):
        raise ParameterError(f"parameter 'robot' must be a tripod.Tripod, got {type(robot).__name__}")
    limits = PathLimits.from_params(robot.params, margin)
    grid = _count(grid, "grid", 2)
    path = geometric_path(robot, PackagingParabola.from_params(robot.params)
                          if path is None else path)
    return limits, path, grid


def _grid_dynamics(robot: Tripod, path: _PathTrajectory, limits: PathLimits, grid: int
                   ) -> PathDynamics:
    dyn = path_dynamics(robot, path, path_grid(grid))
    need = dyn.static_margin(robot.params)
    if need > limits.margin:
        raise ParameterError(f"parameter 'margin' = {limits.margin:g} must lie in "
                             f"[{need:.4g}, 1] for this path: below {need:.4g} the limits cannot "
                             "hold its load at rest")
    return dyn


def optimal_profile(robot: Tripod, path: Trajectory | None = None, margin: float = 1.0, *,
                    route: str = "reachability", grid: int = DEFAULT_GRID) -> PhaseProfile:
    """The time-optimal law of the grid by one route, before any smoothing.

    Args:
        robot, path, margin, route, grid: As :func:`optimize_time`.

    Returns:
        The :class:`~tripod.trajectories.phase_profile.PhaseProfile`; its ``duration`` is the
        optimal duration of the grid.

    Raises:
        As :func:`optimize_time`.
    """
    limits, path, grid = _inputs(robot, path, margin, route, grid)
    if route == "reachability":
        return reachability_profile(_grid_dynamics(robot, path, limits, grid), limits).profile
    _grid_dynamics(robot, path, limits, 2)  # the static check (and the workspace, coarsely)
    return transcription_profile(robot, path, limits, grid)


def optimize_time(robot: Tripod, path: Trajectory | None = None, margin: float = 1.0, *,
                 route: str = "reachability", grid: int = DEFAULT_GRID,
                 window: float = DEFAULT_WINDOW, quantum: float | None = DEFAULT_QUANTUM
                 ) -> TimeOptimalResult:
    """The time-optimal run of ``path`` within the limits scaled by ``margin``.

    Args:
        robot: ``Tripod("full")`` (the plant's model) or ``Tripod("reduced")``; its parameters
            give the ratings.
        path: A motion with a geometric path (its duration and time law are ignored); the
            packaging move of ``robot.params`` when ``None``.
        margin: Factor on the three ratings, in (0, 1].
        route: ``"reachability"`` (default) or ``"transcription"`` (needs CasADi).
        grid: Number of grid intervals (:func:`~tripod.trajectories.path_coefficients.path_grid`).
        window: Width of the box filter, s (> 0).
        quantum: The duration is rounded up to a multiple of it, s (``None``: not rounded).

    Returns:
        The :class:`TimeOptimalResult`.

    Raises:
        ParameterError: margin outside (0, 1], or too small to hold the path's load at rest
            (the message gives the smallest admissible margin); a bad route, grid, window or
            quantum; a motion without a geometric path.
        NonFiniteInputError: a NaN or infinite margin, window or quantum.
        WorkspaceError, StrokeError, JointLimitError, SingularPoseError: the path leaves the
            workspace (the message names s and M).
    """
    limits, path, grid = _inputs(robot, path, margin, route, grid)
    window = _duration(window, "window")
    quantum = None if quantum is None else _duration(quantum, "quantum")
    dyn = _grid_dynamics(robot, path, limits, grid)
    sets = None
    if route == "reachability":
        sets = reachability_profile(dyn, limits)
        profile = sets.profile
    else:
        profile = transcription_profile(robot, path, limits, grid)
    law = SmoothedTimeLaw(profile, window)
    t = resample_times(law)
    s, sd, sdd = law.filtered(t)
    rate = max_rate(dyn.at(s), limits, sd, sdd, safety=STRETCH_SAFETY)
    stretch = 1.0 / rate
    if quantum is not None:
        steps = math.ceil(stretch * law.filtered_duration / quantum - 1e-9)
        stretch = steps * quantum / law.filtered_duration
    law = law.with_stretch(stretch)
    tau = law_min_duration(dyn.at, limits)
    return TimeOptimalResult(TimeOptimalTrajectory(path, law), profile, route, robot.variant,
                             limits, dyn, tau, sets)
