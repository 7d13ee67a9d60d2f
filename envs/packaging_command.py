"""How :class:`envs.packaging.PackagingEnv` turns an action into voltages and servo targets.

:class:`PackagingCommand` is the part of the env that checks an action and commands it: in
voltage mode u = u_max a, in residual mode the compensating controller (19)-(21) plus
``residual_scale`` a (the compiled controller when the plant is compiled, else the Python one),
clipped to +-u_max in scalar arithmetic as ``np.clip`` does it. The env inherits it (its
attributes are the env's, set by ``PackagingEnv.__init__``); the action modes and spaces are
documented in the env's docstring.

Re-exported by :mod:`envs.packaging` and tested through it (``tests/envs/test_packaging.py``).
"""

from __future__ import annotations

import math

import numpy as np

from tripod.control import CompensatingController
from tripod.control.compensating_batch import BatchCompensatingController
from tripod.exceptions import NonFiniteInputError, WorkspaceError
from tripod.model import compiled
from tripod.model import kinematics as kin

__all__ = ["PackagingCommand", "V0_HOLD"]

#: The discretisation of the residual mode's compensating controller in v0: tripod 0.1's
#: (``tripod.control.compensating.held_law``), kept so that v0's dynamics do not change.
V0_HOLD = "commanded"
# Tolerance on the action bounds for float32 rounding of an action at +-1.
_ACTION_TOL = 1e-6


class PackagingCommand:
    """The action -> (voltages, servo targets) methods of :class:`envs.packaging.PackagingEnv`
    (a base class of it; it reads the env's ``action_mode``, ``control_dt``, ``u_max``,
    ``residual_scale``, ``plant_backend``, ``trajectory``, programme and readings)."""

    def compensating_controller(self):
        """The compensating controller of the residual mode (created on first use)."""
        if self.controller is None:
            self.controller = CompensatingController(model_variant="reduced",
                                                     control_dt=self.control_dt,
                                                     hold_compensation=V0_HOLD)
            self.controller.reset(self.trajectory)
        return self.controller

    def voltages(self, action: np.ndarray) -> np.ndarray:
        """The actuator voltages (3,), V, that ``action`` commands now (current measurement)."""
        return self.command(action, self._k, *self._meas)[0]

    @staticmethod
    def _check_action(action) -> np.ndarray:
        """``action`` as a float (3,) array in [-1, 1]; NaN or out of range is refused."""
        a = np.asarray(action, dtype=float)
        if a.ndim != 1:
            a = a.reshape(-1)
        if a.shape != (3,):
            raise ValueError(f"action must have 3 entries, got shape {np.shape(action)}")
        a0, a1, a2 = a.tolist()
        if not (math.isfinite(a0) and math.isfinite(a1) and math.isfinite(a2)):
            raise NonFiniteInputError(f"action contains NaN or infinity: {a.tolist()}")
        if max(abs(a0), abs(a1), abs(a2)) > 1.0 + _ACTION_TOL:
            raise ValueError(f"action {a.tolist()} is outside the action space [-1, 1]")
        return a

    def command(self, action: np.ndarray, k: int, l_meas: np.ndarray,
                dl_meas: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The voltages (3,), V, and servo targets (3,), rad, of ``action`` at control step ``k``.

        In residual mode this evaluates the compensating controller on the readings ``l_meas``
        (m) and ``dl_meas`` (m/s) and uses its servo targets, so that a zero action is exactly
        that controller; in voltage mode the targets are :meth:`servo_targets`. The voltages
        are clipped to +-u_max.
        """
        a = self._check_action(action)
        if self.action_mode == "residual" and self._batch_controller() is not None:
            l_meas = kin.as_finite_vector(l_meas, "l_meas", 3)
            dl_meas = kin.as_finite_vector(dl_meas, "dl_meas", 3)
        return self._command(a, k, l_meas, dl_meas)

    def _command(self, a: np.ndarray, k: int, l_meas: np.ndarray, dl_meas: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`command` of a checked action on readings known to be finite (the step's own),
        in scalar arithmetic: u = u_max a, or base + residual_scale a, clipped to +-u_max."""
        a0, a1, a2 = a.tolist()
        u_max = self.u_max
        if self.action_mode == "voltage":
            u = (u_max * a0, u_max * a1, u_max * a2)
            servo = self.servo_targets(k)
        else:
            base, servo = self._base_command(k, l_meas, dl_meas)
            b0, b1, b2 = base.tolist()
            rs = self.residual_scale
            u = (b0 + rs * a0, b1 + rs * a1, b2 + rs * a2)
        # each entry clipped to +-u_max as np.clip does it (NaN stays NaN)
        return np.array([u_max if x > u_max else (-u_max if x < -u_max else x) for x in u]), servo

    def _batch_controller(self) -> BatchCompensatingController | None:
        """The compiled compensating controller (created on first use), or ``None`` when the
        env runs the Python one (the Python plant, or no compiled extension)."""
        if self._compiled_controller is None and self.plant_backend != "python" and (
                compiled.extension() is not None):
            self._compiled_controller = BatchCompensatingController(
                self.trajectory, control_dt=self.control_dt, hold_compensation=V0_HOLD)
        return self._compiled_controller

    def _base_command(self, k: int, l_meas: np.ndarray, dl_meas: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray]:
        """The compensating controller's voltages and servo targets on finite readings: compiled
        (:class:`tripod.control.compensating_batch.BatchCompensatingController`, equal to the Python one to
        ~1e-14 V) when the plant is, else :meth:`compensating_controller`."""
        ctrl = self._batch_controller()
        if ctrl is not None:
            u, targets, ok = ctrl(k, l_meas, dl_meas)   # an integer k: the one-plant path
            if not ok[0]:
                raise WorkspaceError(f"the readings l = {np.asarray(l_meas).tolist()} m have no "
                                     "regular pose of the tripod")
            return u[0], targets
        cmd = self.compensating_controller()(k * self.control_dt, l_meas, dl_meas)
        return np.asarray(cmd.voltages, float)[:3], np.asarray(cmd.servo_targets, float)

    def servo_targets(self, k: int) -> np.ndarray:
        """Servo targets (psi, alpha, beta) at control step ``k``, rad: the programmed angles
        (psi = -gamma_pr, alpha = beta = 0) with the servo's rate lead (voltage mode)."""
        return self._servo_rows[min(k, self._n_steps)]

