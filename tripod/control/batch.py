"""Leg-space extensions of the compensating law for N plants at once, on the compiled law
(:class:`~tripod.control.compensating_batch.BatchCompensatingController`): the base controllers
of the vector env's residual mode.

Each is the batch twin of a Python controller and equal to it (``tests/control/test_batch.py``):

* :class:`BatchPaperController` -- :class:`~tripod.control.CompensatingController` (reduced
  model, no servo-torque feed-forward), the paper's gains;
* :class:`BatchIntegralController` -- :class:`~tripod.control.IntegralCompensatingController`;
* :class:`PythonBatchController` -- any Python controller, one instance per plant (for the
  adaptive and disturbance-observer laws, whose observers have no compiled twin yet: about
  0.4-0.6 ms per plant and period instead of ~10 us).

Protocol: ``reset(idx)`` clears the state of the plants ``idx`` for a new episode; ``__call__(k,
l_meas, dl_meas)`` returns ``(u, targets, ok)`` for every plant and advances the state of the
plants marked in ``active`` (all by default). Units SI.
"""

from __future__ import annotations

import numpy as np

from tripod.control.compensating_batch import BatchCompensatingController
from tripod.control.integral import IntegralCompensatingController
from tripod.exceptions import TripodError
from tripod.parameters import Parameters
from tripod.trajectories import Trajectory

__all__ = ["BatchPaperController", "BatchIntegralController", "PythonBatchController"]


class BatchPaperController:
    """The paper's law (19)-(21) for N plants (reduced model, programmed hold compensation).

    Args:
        num_envs: N.
        trajectory: The programmed motion.
        params: The parameters the controller assumes (nominal when ``None``).
        control_dt: Control period, s.
        hold_compensation: As for :class:`~tripod.control.CompensatingController`.
        servo: The servo model of the targets (the full model's when ``None``).
        threads: Threads of the compiled call.
        b1, b2: Gains of (20) (the paper's when ``None``).
    """

    def __init__(self, num_envs: int, trajectory: Trajectory, params: Parameters | None = None,
                 *, control_dt: float = 0.01, hold_compensation: bool | str = True, servo=None,
                 threads: int = 1, b1: float | None = None, b2: float | None = None):
        self.num_envs = int(num_envs)
        self.law = BatchCompensatingController(trajectory, params, control_dt=control_dt,
                                               hold_compensation=hold_compensation, servo=servo,
                                               threads=threads, b1=b1, b2=b2)
        self.params = self.law.params
        self.control_dt = self.law.control_dt
        self.n_steps = self.law.n_steps

    def reset(self, idx: np.ndarray) -> None:
        """Nothing to clear: the paper's law has no state."""

    def __call__(self, k, l_meas, dl_meas, active: np.ndarray | None = None):
        """``(u (N, 3) V, servo targets (N, 3) rad, ok (N,))`` (see the module docstring)."""
        return self.law(k, l_meas, dl_meas)


class BatchIntegralController(BatchPaperController):
    """:class:`~tripod.control.IntegralCompensatingController` for N plants: (20) with b0 z,
    z the integral of the length error with conditional-integration anti-windup.

    Args:
        num_envs, trajectory, params, control_dt, hold_compensation, servo, threads: As for
            :class:`BatchPaperController`.
        **gains: ``omega``, ``b1``, ``b2``, ``b0``, ``integral_limit`` as for
            :class:`~tripod.control.IntegralCompensatingController` (validated by it).

    Attributes:
        z: The integrals of the length errors, (N, 3) m s.
    """

    def __init__(self, num_envs: int, trajectory: Trajectory, params: Parameters | None = None,
                 *, control_dt: float = 0.01, hold_compensation: bool | str = True, servo=None,
                 threads: int = 1, **gains):
        ref = IntegralCompensatingController("reduced", params, control_dt=control_dt,
                                             hold_compensation=hold_compensation, **gains)
        super().__init__(num_envs, trajectory, params, control_dt=control_dt,
                         hold_compensation=hold_compensation, servo=servo, threads=threads,
                         b1=ref.b1, b2=ref.b2)
        self.b0, self.integral_limit = ref.b0, ref.integral_limit
        self.z = np.zeros((self.num_envs, 3))

    def reset(self, idx: np.ndarray) -> None:
        """The integrals of the plants ``idx`` start at zero."""
        self.z[idx] = 0.0

    def __call__(self, k, l_meas, dl_meas, active: np.ndarray | None = None):
        """``(u, targets, ok)``; the integrals of the ``active`` plants advance by T e."""
        u, targets, ok = self.law(k, l_meas, dl_meas, ddl_offset=self.b0 * self.z)
        kk = np.clip(np.asarray(k, dtype=np.intp), 0, self.n_steps)
        e = self.law.programme(kk)[0] - np.asarray(l_meas, dtype=float)
        u_max = self.params.u_max
        winding = ((u > u_max) & (e > 0.0)) | ((u < -u_max) & (e < 0.0))
        step = np.where(winding, 0.0, self.control_dt * e)
        if active is not None:
            step[~np.asarray(active, dtype=bool)] = 0.0
        self.z = np.clip(self.z + step, -self.integral_limit, self.integral_limit)
        return u, targets, ok


class PythonBatchController:
    """N instances of a Python controller behind the batch protocol.

    Args:
        num_envs: N.
        trajectory: The programmed motion every instance is reset to.
        factory: Makes one controller (``reset(trajectory)``, ``__call__(t, l, dl)``) with its
            ``control_dt``.

    A plant whose readings make its controller raise (a :class:`~tripod.exceptions.TripodError`,
    e.g. no pose) gets ``ok = False`` and zero voltages, as the compiled law flags it.
    """

    def __init__(self, num_envs: int, trajectory: Trajectory, factory):
        self.num_envs = int(num_envs)
        self.trajectory = trajectory
        self.controllers = [factory() for _ in range(self.num_envs)]
        self.control_dt = float(self.controllers[0].control_dt)
        self.params = self.controllers[0].params
        for c in self.controllers:
            c.reset(trajectory)
        self.n_steps = round(trajectory.duration / self.control_dt)

    def reset(self, idx: np.ndarray) -> None:
        """Reset the controllers of the plants ``idx``."""
        for i in np.asarray(idx, dtype=np.intp).reshape(-1):
            self.controllers[i].reset(self.trajectory)

    def __call__(self, k, l_meas, dl_meas, active: np.ndarray | None = None):
        """``(u, targets, ok)``; only the ``active`` plants' controllers are called (the others
        get zeros and ``ok = True``)."""
        n = self.num_envs
        u, targets = np.zeros((n, 3)), np.zeros((n, 3))
        ok = np.ones(n, dtype=bool)
        run = np.ones(n, dtype=bool) if active is None else np.asarray(active, dtype=bool)
        k = np.asarray(k)
        for i in np.flatnonzero(run):
            try:
                cmd = self.controllers[i](float(k[i]) * self.control_dt, l_meas[i], dl_meas[i])
            except TripodError:
                ok[i] = False
                continue
            u[i] = cmd.voltages
            targets[i] = cmd.servo_targets
        return u, targets, ok
