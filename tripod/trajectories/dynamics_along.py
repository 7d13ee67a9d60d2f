"""Inverse dynamics along a programmed motion: the state of every coordinate, forces and torques.

:func:`inverse_dynamics_along` is the one loop "state from the point, then inverse dynamics" that
the feed-forward tables, the feasibility check, the figures and the paper's evidence share.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tripod.exceptions import WorkspaceError
from tripod.model.robot import Tripod
from tripod.trajectories.base import Trajectory

__all__ = ["MotionDynamics", "inverse_dynamics_along"]


@dataclass(frozen=True)
class MotionDynamics:
    """The model's state and inverse dynamics at N sample times of a motion (SI units).

    Attributes:
        t: Times, (N,) s.
        q, v, a: Consistent states of every coordinate, (N, nq) in the model's order.
        efforts: Actuator efforts, (N, 3) rods (N) then, for the full model, (N, 3) servos (N m).
        lambda_: Constraint multipliers, (N, nc) (see :class:`tripod.TripodInverseDynamics`).
        l, ldot: Leg lengths and rod speeds, (N, 3) m and m/s.
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    efforts: np.ndarray
    lambda_: np.ndarray
    l: np.ndarray
    ldot: np.ndarray

    @property
    def F(self) -> np.ndarray:
        """Actuator forces F_1..3, (N, 3) N (rod friction included)."""
        return self.efforts[:, :3]

    @property
    def servo_torques(self) -> np.ndarray | None:
        """Servo torques (T_psi, T_alpha, T_beta), (N, 3) N m, or ``None`` for the reduced model."""
        return self.efforts[:, 3:6] if self.efforts.shape[1] == 6 else None


def inverse_dynamics_along(robot: Tripod, trajectory: Trajectory, t, *,
                           check: bool = True) -> MotionDynamics:
    """``robot``'s inverse dynamics along ``trajectory`` at the times ``t``.

    At each time the motion of M (and the trajectory's gripper angles, or the world orientation
    when it gives none) is expanded into a consistent (q, v, a) by
    :meth:`tripod.Tripod.state_from_point`, then :meth:`tripod.Tripod.inverse_dynamics` gives
    the efforts and multipliers.

    Args:
        robot: The model (``full`` or ``reduced``).
        trajectory: The programmed motion.
        t: Times, (N,) s, within ``[0, trajectory.duration]``.
        check: Validate each pose (workspace, stroke, Cardan and servo ranges) and each motion
            (J a + gamma = 0); ``False`` for a motion already validated, in a hot loop.

    Returns:
        The :class:`MotionDynamics`.

    Raises:
        WorkspaceError, StrokeError, JointLimitError: (with ``check``) at the first time outside
            the workspace; the message adds the time and M.
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))
    p, dp, ddp = trajectory.sample_many(t)
    g = trajectory.gripper_many(t)
    n, nv = t.size, robot.model.nv
    q, v, a = np.empty((n, nv)), np.empty((n, nv)), np.empty((n, nv))
    efforts = np.empty((n, robot.dynamics.nu))
    lam = np.empty((n, robot.dynamics.nc))
    for k in range(n):
        grip = () if g is None else (g[0][k], g[1][k], g[2][k])
        try:
            q[k], v[k], a[k] = robot.state_from_point(p[k], dp[k], ddp[k], *grip, check=check)
        except WorkspaceError as exc:
            msg = (f"{exc} (trajectory {trajectory!r} at t = {t[k]:.6g} s, "
                   f"M = {np.array2string(p[k], precision=4)} m)")
            raise type(exc)(msg, leg=exc.leg, margin=exc.margin) from exc
        res = robot.dynamics.inverse(q[k], v[k], a[k], check=check)
        efforts[k], lam[k] = res.u, res.lambda_
    rods = robot.rod_index
    return MotionDynamics(t, q, v, a, efforts, lam, q[:, rods], v[:, rods])
