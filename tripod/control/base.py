"""The controller interface and the plumbing shared by the tripod's controllers.

A controller is anything with ``reset(trajectory)`` and ``controller(t, l_meas, dl_meas) ->
Command`` (:class:`Controller`): it sees the measured leg lengths (m) and rod speeds (m/s) only,
and returns the voltages and servo targets that the plant holds for one control period.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from tripod.exceptions import ParameterError
from tripod.model import kinematics as kin
from tripod.parameters import Parameters
from tripod.trajectories import Trajectory
from tripod.trajectories.reference import ReferenceSamples, reference_samples

__all__ = ["Command", "Controller", "ReferenceController"]


#: Trajectories whose reference tables a controller keeps (the benchmark reuses one).
_CACHE_SIZE = 4

@dataclass(frozen=True)
class Command:
    """One control command.

    Attributes:
        voltages: Actuator voltages u_1..3, (3,) V (may exceed u_max: the plant saturates).
        servo_targets: Servo position targets (psi, alpha, beta), (3,) rad, or ``None`` to keep
            the previous targets.
    """

    voltages: np.ndarray
    servo_targets: np.ndarray | None = None


@runtime_checkable
class Controller(Protocol):
    """What :func:`run_episode` drives: ``reset`` once per episode, then one call per period."""

    def reset(self, trajectory: Trajectory) -> None:
        """Prepare for a new episode along ``trajectory``."""

    def __call__(self, t: float, l_meas: np.ndarray, dl_meas: np.ndarray) -> Command:
        """The command at time ``t`` (s) from the measured lengths (m) and rates (m/s)."""



class ReferenceController:
    """Base of the tripod's controllers: the programmed motion tabulated at the control times.

    At :meth:`reset` the reference is tabulated at t_k = k control_dt ("grid") and at the middle
    of each hold interval, t_k + control_dt / 2 ("mid", clipped to the duration), with any
    per-controller feed-forward table; the tables are cached per trajectory object. A call at
    a time off the grid evaluates the trajectory directly.
    """

    def __init__(self, params: Parameters | None, control_dt: float):
        if params is not None and not isinstance(params, Parameters):
            raise ParameterError(f"params must be a Parameters, got {type(params).__name__}")
        if not (isinstance(control_dt, (int, float)) and math.isfinite(control_dt)
                and control_dt > 0.0):
            raise ParameterError(f"control_dt must be a period > 0 s, got {control_dt!r}")
        self.params = params if params is not None else Parameters()
        self.control_dt = float(control_dt)
        self.trajectory: Trajectory | None = None
        self._keeps_orientation = True
        self._tab_mid = True  # tabulate the feed-forward at mid-period (else on the grid)
        self._cache: dict[Trajectory, tuple] = {}

    def reset(self, trajectory: Trajectory) -> None:
        """Prepare for an episode along ``trajectory``.

        Raises:
            ParameterError: not a :class:`~tripod.trajectories.Trajectory`.
            WorkspaceError, StrokeError, JointLimitError, SingularPoseError: the programmed
                motion leaves the workspace (checked at every control time).
        """
        if not isinstance(trajectory, Trajectory):
            raise ParameterError(
                f"trajectory must be a tripod Trajectory, got {type(trajectory).__name__}")
        if trajectory not in self._cache:
            T = self.control_dt
            n = math.ceil(trajectory.duration / T - 1e-9)
            times = np.minimum(np.arange(n + 1) * T, trajectory.duration)
            grid = reference_samples(self.params, trajectory, times)  # validates
            mid = reference_samples(self.params, trajectory,
                                    np.minimum(times + T / 2, trajectory.duration), check=False)
            self._keeps_orientation = trajectory.gripper_many(np.zeros(1)) is None
            if len(self._cache) >= _CACHE_SIZE:
                self._cache.pop(next(iter(self._cache)))
            self._cache[trajectory] = (grid, mid, self._tabulate(trajectory,
                                                                   mid if self._tab_mid else grid))
        self.trajectory = trajectory
        self._keeps_orientation = trajectory.gripper_many(np.zeros(1)) is None
        self._grid, self._mid, self._table = self._cache[trajectory]

    def _tabulate(self, trajectory: Trajectory, ref: ReferenceSamples) -> np.ndarray | None:
        """Per-controller feed-forward table of ``trajectory`` at the samples ``ref`` (None:
        nothing)."""
        return None

    def _ref(self, t: float) -> tuple[ReferenceSamples, ReferenceSamples, np.ndarray | None]:
        """(reference at t, reference at t + control_dt / 2, table row) for a control time."""
        if self.trajectory is None:
            raise ParameterError("call reset(trajectory) before the controller")
        t = min(max(float(t), 0.0), self.trajectory.duration)  # hold the end after the move
        k = round(t / self.control_dt)
        if k < self._grid.t.size and abs(self._grid.t[k] - t) < 1e-9:
            row = None if self._table is None else self._table[k]
            return self._grid.at(k), self._mid.at(k), row
        ref = reference_samples(self.params, self.trajectory, np.array([t]), check=False)
        t_mid = min(t + self.control_dt / 2, self.trajectory.duration)
        mid = reference_samples(self.params, self.trajectory, np.array([t_mid]), check=False)
        table = self._tabulate(self.trajectory, mid if self._tab_mid else ref)
        return ref, mid, None if table is None else table[0]

    @staticmethod
    def _measurements(l_meas, dl_meas) -> tuple[np.ndarray, np.ndarray]:
        return (kin.as_finite_vector(l_meas, "l_meas", 3),
                kin.as_finite_vector(dl_meas, "dl_meas", 3))
