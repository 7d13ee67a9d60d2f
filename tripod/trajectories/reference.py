"""The programmed motion sampled at given times, with everything derived from it, and checked.

:func:`reference_samples` tabulates a trajectory (M, the gripper angles, the programmed leg
lengths and rates, the point E) in one vectorised pass; the controllers, the episode runner and
the env all read their programme from it. SI units.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tripod.model import kinematics as kin
from tripod.parameters import Parameters
from tripod.trajectories.base import Trajectory

__all__ = ["ReferenceSamples", "reference_samples", "check_trajectory"]


@dataclass(frozen=True)
class ReferenceSamples:
    """The programmed motion sampled at times ``t``, with everything derived from it.

    Attributes:
        t: Times, (N,) s.
        p, dp, ddp: Point M, (N, 3) m, m/s, m/s^2.
        gripper, dgripper, ddgripper: Relative gripper angles (psi, alpha, beta) and rates,
            (N, 3) rad, rad/s, rad/s^2 (world orientation resolved: psi = -gamma).
        l, dl, ddl: Programmed leg lengths l_pr and rates, (N, 3) m, m/s, m/s^2.
        p_E: Programmed position of E, (N, 3) m.
    """

    t: np.ndarray
    p: np.ndarray
    dp: np.ndarray
    ddp: np.ndarray
    gripper: np.ndarray
    dgripper: np.ndarray
    ddgripper: np.ndarray
    l: np.ndarray
    dl: np.ndarray
    ddl: np.ndarray
    p_E: np.ndarray

    def at(self, k: int) -> ReferenceSamples:
        """Sample ``k`` as a one-row :class:`ReferenceSamples`."""
        return ReferenceSamples(*(getattr(self, f)[k:k + 1] for f in self.__dataclass_fields__))


def reference_samples(params: Parameters, trajectory: Trajectory, t, *, check: bool = True
                      ) -> ReferenceSamples:
    """Programmed lengths (inverse kinematics) and E of ``trajectory`` at times ``t`` (vectorised).

    The lengths and rates are :func:`tripod.model.kinematics.leg_state`'s, gamma and its rates
    :func:`~tripod.model.kinematics.constructive_angle`'s (both over the N samples at once);
    E = M + l_E Ry(gamma + psi) Rx(alpha) e_z.

    Args:
        params: Geometry (OA, OB, l_E, stroke, Cardan limit).
        trajectory: The programmed motion.
        t: Times, (N,) s, within [0, duration].
        check: Validate with :func:`check_trajectory` first.

    Raises:
        WorkspaceError, StrokeError, JointLimitError, SingularPoseError: (with ``check``) the
            motion leaves the workspace; the message names the time, the leg and the margin.
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))
    p, dp, ddp = trajectory.sample_many(t)
    legs = kin.leg_state(params, p, dp, ddp, check=False)
    gam, dgam, ddgam = kin.constructive_angle(p, dp, ddp)
    g = trajectory.gripper_many(t)
    if g is None:
        zero = np.zeros_like(gam)
        grip = np.stack([-gam, zero, zero], axis=1)
        dgrip = np.stack([-dgam, zero, zero], axis=1)
        ddgrip = np.stack([-ddgam, zero, zero], axis=1)
    else:
        grip, dgrip, ddgrip = (np.array(a, dtype=float) for a in g)
    p_E = p + params.l_E * kin.gripper_axis(gam + grip[:, 0], grip[:, 1])
    ref = ReferenceSamples(t, p, dp, ddp, grip, dgrip, ddgrip, legs.l, legs.dl, legs.ddl, p_E)
    if check:
        check_trajectory(params, trajectory, ref)
    return ref


def check_trajectory(params: Parameters, trajectory: Trajectory, ref: ReferenceSamples | None = None,
                     *, samples: int = 1001) -> None:
    """Refuse a trajectory that leaves the workspace, the stroke, the Cardan or servo range.

    Checks every sample of ``ref`` (or ``samples`` equally spaced times) at once with
    :func:`tripod.model.kinematics.check_points`, which raises
    :func:`~tripod.model.kinematics.check_point`'s precise error for the first bad sample; the
    time and the trajectory are added to the message.

    Raises:
        WorkspaceError (z_M <= 0), StrokeError, JointLimitError (Cardan or servo angle),
        SingularPoseError.
    """
    if ref is None:
        ref = reference_samples(params, trajectory, trajectory.times(samples), check=False)
    p = ref.p
    where = f"trajectory {trajectory!r} at t = {{t:.6g}} s, M = {{p}} m"

    def context(k: int) -> str:
        return where.format(t=ref.t[k], p=np.array2string(p[k], precision=4))

    kin.check_points(params, p, context=context)
    over = np.abs(ref.gripper) > params.servo_range / 2
    if np.any(over):
        k = int(np.argwhere(over)[0][0])
        kin.check_gripper_angles(params, ref.gripper[k], context(k))
