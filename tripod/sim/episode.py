"""The episode runner: a controller against a plant along a trajectory, and its log.

:func:`run_episode` runs a :class:`tripod.control.Controller` (``reset(trajectory)``, then
``controller(t, l_meas, dl_meas) -> Command``) against a :class:`tripod.sim.Plant` along a
trajectory and returns a :class:`SimulationLog`. Everything is SI (m, s, N, V, rad) unless a
name says otherwise.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field

import numpy as np

from tripod.control.base import Controller
from tripod.exceptions import ParameterError, TripodError
from tripod.model import kinematics as kin
from tripod.sim.events import PlantEvent
from tripod.sim.log_io import read_log_fields, save_log
from tripod.sim.plant import Plant
from tripod.trajectories import Trajectory
from tripod.trajectories.reference import reference_samples

__all__ = ["SimulationLog", "run_episode", "load_log"]


@dataclass(eq=False)
class SimulationLog:
    """Everything logged by :func:`run_episode`, one row per control period (N samples).

    Row k is the state at t[k] and the command computed from it (the last command is logged
    but not applied). Arrays are (N,) or (N, 3), SI.

    Attributes:
        t: Times, s.
        p_E, p_E_ref: True and programmed position of E, m.
        p_M, p_M_ref: True and programmed position of M, m.
        l, l_ref, l_meas: True, programmed and measured lengths, m.
        dl, dl_ref, dl_meas: True, programmed and measured rod speeds, m/s.
        F: Rod forces applied at t[k], r sat(u) - s dl, N.
        u: Commanded voltages, V.  u_applied: After saturation, V.
        servo: Servo targets, rad (NaN without servos).  servo_angle: True angles, rad.
        servo_ref: Programmed angles, rad.
        constraint_violation: |residual|_inf (:meth:`Plant.residual`), m.
        events: The :class:`PlantEvent` that ended the run early, if any (a list of 0 or 1).
        saturation_count: Plant steps with some |u| > u_max.
        controller: ``repr`` of the controller.  trajectory: ``repr`` of the trajectory.
        plant: ``repr`` of the plant.  wall_time: Seconds of computing.
        duration: Programmed duration, s.
        meta: Free-form labels (JSON-serialisable), kept by :meth:`save`: the benchmark and
            ``agents.evaluate`` record the controller, condition, episode and seed there.
    """

    t: np.ndarray
    p_E: np.ndarray
    p_E_ref: np.ndarray
    p_M: np.ndarray
    p_M_ref: np.ndarray
    l: np.ndarray
    l_ref: np.ndarray
    l_meas: np.ndarray
    dl: np.ndarray
    dl_ref: np.ndarray
    dl_meas: np.ndarray
    F: np.ndarray
    u: np.ndarray
    u_applied: np.ndarray
    servo: np.ndarray
    servo_angle: np.ndarray
    servo_ref: np.ndarray
    constraint_violation: np.ndarray
    events: list[PlantEvent] = field(default_factory=list)
    saturation_count: int = 0
    controller: str = ""
    trajectory: str = ""
    plant: str = ""
    wall_time: float = 0.0
    duration: float = 0.0
    meta: dict = field(default_factory=dict)

    def save(self, path, **meta):
        """Write the log to ``path`` (``.npz``; :func:`tripod.sim.save_log`), with ``meta``
        entries merged over :attr:`meta`; the path written. ``tripod view --log PATH`` replays
        it and :func:`load_log` reads it back."""
        return save_log(self, path, meta=meta)

    @property
    def failed(self) -> bool:
        """``True`` when an event ended the run before the end of the move."""
        return bool(self.events)

    @property
    def error_E(self) -> np.ndarray:
        """|p_E - p_E_ref| per sample, m."""
        return np.linalg.norm(self.p_E - self.p_E_ref, axis=1)

    @property
    def rms_error_mm(self) -> float:
        """RMS of |p_E - p_E_ref| over the logged samples, mm."""
        return float(1e3 * np.sqrt(np.mean(self.error_E**2)))

    @property
    def max_error_mm(self) -> float:
        """Largest |p_E - p_E_ref|, mm."""
        return float(1e3 * self.error_E.max())


def load_log(path) -> SimulationLog:
    """Read a log written by :meth:`SimulationLog.save` (:func:`tripod.sim.log_io.
    read_log_fields`).

    Raises:
        FileNotFoundError: no such file.
        LogFormatError: the file is not a tripod simulation log, or of a newer format version.
    """
    return SimulationLog(**read_log_fields(path))


def run_episode(plant: Plant, controller: Controller, trajectory: Trajectory, *,
                control_dt: float = 1e-3, initial_state: tuple[np.ndarray, np.ndarray] | None = None,
                catch_errors: bool = False) -> SimulationLog:
    """Run ``controller`` on ``plant`` along ``trajectory`` from t = 0 to its duration.

    The trajectory is validated against the workspace first (:func:`check_trajectory` at every
    control time); the plant is reset to the programmed start state at rest (or
    ``initial_state``); the controller is reset; then at each control time t_k = k control_dt,
    k = 0..N: measure, command, log, and (for k < N) step the plant control_dt / dt times with
    that command held.

    Args:
        plant: The plant (its ``dt`` must divide ``control_dt``).
        controller: Any :class:`Controller`.
        trajectory: The programmed motion; its duration must be a multiple of ``control_dt``
            (to 1e-9 s).
        control_dt: Control period, s.
        initial_state: ``(q, v)`` to start from instead of the programmed start at rest.
        catch_errors: Record an exception of the controller (a :class:`TripodError`, e.g. a
            forward kinematics failure on a noisy reading) as a ``"controller_error"`` event and
            return the log so far, instead of raising.

    Returns:
        The :class:`SimulationLog` (ended early, with ``events``, if the plant stopped).

    Raises:
        WorkspaceError, StrokeError, JointLimitError, SingularPoseError: the trajectory leaves
            the workspace (nothing is run).
        ParameterError: incompatible control_dt, dt and duration.
        NonFiniteInputError, JointLimitError: the controller issued a NaN voltage or an
            out-of-range servo target (refused by :meth:`Plant.step`).
    """
    wall0 = time.perf_counter()
    sub, times = _control_grid(plant, controller, trajectory, control_dt)
    ref = reference_samples(plant.params, trajectory, times)  # raises beyond the workspace
    q0, v0 = _start_state(plant, trajectory, ref) if initial_state is None else initial_state
    plant.reset(q0, v0)
    controller.reset(trajectory)
    rec = _Recorder(times.size)
    events: list[PlantEvent] = []
    last = times.size - 1
    for k in range(times.size):
        l_m, dl_m = rec.state(k, plant)
        try:
            cmd = controller(float(times[k]), l_m, dl_m)
        except TripodError as exc:
            if not catch_errors:
                raise
            events.append(PlantEvent("controller_error", float(times[k]), None, float("nan"),
                                     float("nan"), f"the controller failed at t = {times[k]:.4f} "
                                     f"s: {type(exc).__name__}: {exc}"))
            last = k
            break
        u = rec.command(k, plant, cmd)
        if k == times.size - 1:
            break
        ev = plant.step_period(u, cmd.servo_targets, sub)
        if ev is not None:
            events.append(ev)
            last = k + 1
            rec.final_state(last, plant)
            break
    m = last + 1
    r = {key: arr[:m] for key, arr in rec.arrays.items()}
    return SimulationLog(
        t=times[:m], p_E=r["p_E"], p_E_ref=ref.p_E[:m], p_M=r["p_M"], p_M_ref=ref.p[:m],
        l=r["l"], l_ref=ref.l[:m], l_meas=r["l_meas"], dl=r["dl"], dl_ref=ref.dl[:m],
        dl_meas=r["dl_meas"], F=r["F"], u=r["u"], u_applied=r["u_applied"], servo=r["servo"],
        servo_angle=r["servo_angle"], servo_ref=ref.gripper[:m],
        constraint_violation=r["constraint_violation"], events=events,
        saturation_count=plant.saturation_count, controller=repr(controller),
        trajectory=repr(trajectory), plant=repr(plant), wall_time=time.perf_counter() - wall0,
        duration=trajectory.duration)


def _control_grid(plant: Plant, controller: Controller, trajectory: Trajectory,
                  control_dt: float) -> tuple[int, np.ndarray]:
    """Plant steps per control period and the control times 0, T, ..., duration (validated)."""
    if not (math.isfinite(control_dt) and control_dt > 0):
        raise ParameterError(f"control_dt must be > 0 s, got {control_dt!r}")
    sub = round(control_dt / plant.dt)
    if sub < 1 or abs(sub * plant.dt - control_dt) > 1e-9:
        raise ParameterError(f"control_dt = {control_dt!r} s must be a multiple of the plant's "
                             f"dt = {plant.dt!r} s")
    n = round(trajectory.duration / control_dt)
    if abs(n * control_dt - trajectory.duration) > 1e-9:
        raise ParameterError(f"the duration {trajectory.duration!r} s is not a multiple of "
                             f"control_dt = {control_dt!r} s")
    own = getattr(controller, "control_dt", None)
    if isinstance(own, float) and abs(own - control_dt) > 1e-12:
        warnings.warn(f"{type(controller).__name__} was built for control_dt = {own} s but runs "
                      f"at {control_dt} s: its hold compensation assumes the wrong period "
                      f"(pass control_dt={control_dt} to it)", RuntimeWarning, stacklevel=3)
    times = np.arange(n + 1) * control_dt
    times[-1] = trajectory.duration
    return sub, times


def _start_state(plant: Plant, trajectory: Trajectory, ref) -> tuple[np.ndarray, np.ndarray]:
    """The programmed start at rest (with the trajectory's gripper angles, if it gives any)."""
    robot = plant.robot
    grip = None if trajectory.gripper_many(np.zeros(1)) is None else ref.gripper[0]
    if robot.variant == "full":
        q0, v0, _ = robot.state_from_point(ref.p[0], np.zeros(3), np.zeros(3), grip)
    else:
        q0, v0, _ = robot.state_from_point(ref.p[0], np.zeros(3), np.zeros(3))
    return q0, np.zeros_like(v0)


class _Recorder:
    """The log's arrays (one row per control time), filled as the episode runs."""

    _VECTORS = ("p_E", "p_M", "l", "l_meas", "dl", "dl_meas", "F", "u", "u_applied", "servo",
                "servo_angle")

    def __init__(self, n: int):
        self.arrays = {k: np.full((n, 3), np.nan) for k in self._VECTORS}
        self.arrays["constraint_violation"] = np.full(n, np.nan)

    def final_state(self, k: int, plant: Plant) -> None:
        """The true state at row ``k`` (also the row after an event)."""
        a = self.arrays
        a["p_E"][k] = plant.point_E()
        a["p_M"][k] = plant.point_M()
        a["l"][k] = plant.lengths()
        a["dl"][k] = plant.length_rates()
        a["constraint_violation"][k] = plant.constraint_violation()

    def state(self, k: int, plant: Plant) -> tuple[np.ndarray, np.ndarray]:
        """Measure and record the state at row ``k``; the measurement (l_meas, dl_meas)."""
        l_m, dl_m = plant.measure()
        self.final_state(k, plant)
        self.arrays["l_meas"][k] = l_m
        self.arrays["dl_meas"][k] = dl_m
        if plant.has_servos:
            self.arrays["servo_angle"][k] = plant.servo_angles()
        return l_m, dl_m

    def command(self, k: int, plant: Plant, cmd) -> np.ndarray:
        """Record the command of row ``k``; its (checked) voltages, V."""
        a = self.arrays
        u = kin.as_finite_vector(cmd.voltages, "voltages", 3)
        a["u"][k] = u
        a["u_applied"][k] = plant.saturate(u)
        a["F"][k] = plant.rod_forces(u)
        if cmd.servo_targets is not None:
            a["servo"][k] = cmd.servo_targets
        elif plant.has_servos:
            a["servo"][k] = plant.servo_targets
        return u
