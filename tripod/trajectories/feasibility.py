"""Feasibility of a programmed motion against the actuator and servo ratings.

:func:`check_feasibility` runs a trajectory through a :class:`tripod.Tripod`'s inverse kinematics
and inverse dynamics (:func:`~tripod.trajectories.dynamics_along.inverse_dynamics_along`) and
compares the peak rod speed, actuator force, feed-forward voltage (21), servo torque and servo
speed with the LA36 / servo ratings, in a :class:`FeasibilityReport` of :class:`LimitCheck` rows.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tripod.exceptions import ParameterError
from tripod.model import kinematics as kin
from tripod.model.robot import Tripod
from tripod.trajectories.base import Trajectory
from tripod.trajectories.dynamics_along import inverse_dynamics_along

__all__ = ["LimitCheck", "FeasibilityReport", "check_feasibility"]


@dataclass(frozen=True)
class LimitCheck:
    """Peak of one quantity over a trajectory against its rating.

    Attributes:
        quantity: What is checked (e.g. ``"rod speed"``).
        unit: SI unit of ``peak`` and ``rating``.
        peak: Largest absolute value over the samples, or ``None`` when the model has no such
            quantity (servo torques of the reduced model).
        rating: The limit (LA36 / servo rating, voltage limit).
        time: Time of the peak, s, or ``None``.
        index: Leg or servo number (1..3) of the peak, or ``None``.
    """

    quantity: str
    unit: str
    peak: float | None
    rating: float
    time: float | None = None
    index: int | None = None

    @property
    def ok(self) -> bool:
        """``True`` when the peak does not exceed the rating (or is not applicable)."""
        return self.peak is None or self.peak <= self.rating

    @property
    def utilisation(self) -> float | None:
        """peak / rating, or ``None``."""
        return None if self.peak is None else self.peak / self.rating


@dataclass(frozen=True, eq=False)
class FeasibilityReport:
    """Result of :func:`check_feasibility`. All values SI.

    Attributes:
        trajectory: ``repr`` of the trajectory.
        variant: Model variant used (``"full"`` / ``"reduced"``).
        rod_speed: Peak |dl_i/dt| vs ``params.v_max`` (m/s).
        force: Peak |F_i| (actuator force, friction included) vs ``params.F_max`` (N).
        voltage: Peak |u_i| of (21), u = (F + s dl/dt) / r, vs ``params.u_max`` (V).
        servo_torque: Peak gripper servo torque vs ``params.servo_torque`` (N m); ``peak`` is
            ``None`` for the reduced model.
        servo_speed: Peak gripper joint rate vs ``params.servo_speed`` (rad/s); for a trajectory
            that keeps the world orientation this is |d psi/dt| = |d gamma/dt|.
        stroke_margin: Smallest distance of a leg length to the stroke ends at the samples, m.
        times: Sample times, (N,) s.
        lengths: Leg lengths, (N, 3) m.
        length_rates: dl_i/dt, (N, 3) m/s.
        forces: F_i, (N, 3) N.
        voltages: u_i, (N, 3) V.
        servo_torques: (N, 3) N m, or ``None``.
        servo_rates: (N, 3) rad/s.
    """

    trajectory: str
    variant: str
    rod_speed: LimitCheck
    force: LimitCheck
    voltage: LimitCheck
    servo_torque: LimitCheck
    servo_speed: LimitCheck
    stroke_margin: float
    times: np.ndarray
    lengths: np.ndarray
    length_rates: np.ndarray
    forces: np.ndarray
    voltages: np.ndarray
    servo_torques: np.ndarray | None
    servo_rates: np.ndarray

    @property
    def checks(self) -> tuple[LimitCheck, ...]:
        """The five limit checks, in table order."""
        return (self.rod_speed, self.force, self.voltage, self.servo_torque, self.servo_speed)

    @property
    def ok(self) -> bool:
        """``True`` when every peak is within its rating."""
        return all(c.ok for c in self.checks)

    def __str__(self) -> str:
        head = (f"Feasibility of {self.trajectory} on the {self.variant!r} model "
                f"({self.times.size} samples over {self.times[-1]:.4g} s)")
        rows = [f"{'quantity':<14} {'peak':>10} {'rating':>10} {'unit':<6} {'use':>7} "
                f"{'at t [s]':>9} {'where':<8} ok"]
        for c in self.checks:
            if c.peak is None:
                rows.append(f"{c.quantity:<14} {'n/a':>10} {c.rating:>10.4g} {c.unit:<6} "
                            f"{'':>7} {'':>9} {'':<8} -")
                continue
            where = "" if c.index is None else (
                f"leg {c.index}" if c.quantity in ("rod speed", "force", "voltage")
                else f"servo {c.index}")
            rows.append(f"{c.quantity:<14} {c.peak:>10.4g} {c.rating:>10.4g} {c.unit:<6} "
                        f"{100 * c.utilisation:>6.1f}% {c.time:>9.4g} {where:<8} "
                        f"{'yes' if c.ok else 'NO'}")
        rows.append(f"stroke margin: {1e3 * self.stroke_margin:.2f} mm")
        rows.append("overall: " + ("feasible" if self.ok else "NOT feasible"))
        return "\n".join([head, *rows])


def _peak(quantity: str, unit: str, values: np.ndarray | None, rating: float,
          times: np.ndarray) -> LimitCheck:
    if values is None:
        return LimitCheck(quantity, unit, None, rating)
    a = np.abs(values)
    k, i = np.unravel_index(int(np.argmax(a)), a.shape)
    return LimitCheck(quantity, unit, float(a[k, i]), rating, float(times[k]), int(i) + 1)


def check_feasibility(robot: Tripod, trajectory: Trajectory, samples: int = 200
                      ) -> FeasibilityReport:
    """Peak rod speed, force, voltage and servo load of a trajectory against the ratings.

    At ``samples`` equally spaced times :func:`~tripod.trajectories.dynamics_along.
    inverse_dynamics_along` gives the state (q, v, a) (:meth:`tripod.Tripod.state_from_point`),
    the actuator forces and servo torques (the model's inverse dynamics: feed-forward, friction
    included) and the rod speeds; the voltages follow from (21): u = (F + s dl/dt) / r.

    Args:
        robot: The model (``Tripod(variant="full")`` or ``"reduced"``).
        trajectory: Any :class:`~tripod.trajectories.Trajectory`.
        samples: Number of sample times, >= 2 (the peaks between samples are not seen; 200 samples
            resolve the packaging move's peaks to about 1e-4 relative).

    Returns:
        The :class:`FeasibilityReport`.

    Raises:
        WorkspaceError: (or its subclasses StrokeError, JointLimitError) from the inverse
            kinematics at the first sample outside the workspace; the message adds the time.
        ParameterError: Bad ``samples``, a non-trajectory, or a trajectory that moves the
            gripper checked on the reduced model (which cannot represent it).
    """
    if not isinstance(trajectory, Trajectory):
        raise ParameterError(
            f"parameter 'trajectory' must be a Trajectory, got {type(trajectory).__name__}"
        )
    params = robot.params
    t = trajectory.times(samples)
    g = trajectory.gripper_many(t)
    variant = robot.variant
    if variant == "reduced" and g is not None and (np.any(g[1] != 0.0) or np.any(g[2] != 0.0)):
        raise ParameterError(
            f"trajectory {trajectory!r} moves the gripper, but the 'reduced' model holds it fixed "
            "(docs/conventions.md section 3); check it with Tripod(variant='full')"
        )
    motion = inverse_dynamics_along(robot, trajectory, t)
    lengths, rates, forces, torques = motion.l, motion.ldot, motion.F, motion.servo_torques
    voltages = (forces + params.s * rates) / params.r
    if g is not None:
        servo_rates = g[1]
    else:  # psi = -gamma: the servo turns at -d gamma/dt
        p, dp, _ = trajectory.sample_many(t)
        servo_rates = np.zeros((t.size, 3))
        servo_rates[:, 0] = -kin.constructive_angle(p, dp)[1]
    margin = float(np.min(np.minimum(lengths - params.l_min, params.l_max - lengths)))
    return FeasibilityReport(
        trajectory=repr(trajectory),
        variant=variant,
        rod_speed=_peak("rod speed", "m/s", rates, params.v_max, t),
        force=_peak("force", "N", forces, params.F_max, t),
        voltage=_peak("voltage", "V", voltages, params.u_max, t),
        servo_torque=_peak("servo torque", "N m", torques, params.servo_torque, t),
        servo_speed=_peak("servo speed", "rad/s", servo_rates, params.servo_speed, t),
        stroke_margin=margin,
        times=t,
        lengths=lengths,
        length_rates=rates,
        forces=forces,
        voltages=voltages,
        servo_torques=torques,
        servo_rates=servo_rates,
    )
