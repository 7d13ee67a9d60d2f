"""Constrained forward and inverse dynamics of a tree model closed by loops and couplings.

Equations (SI; q, v, a in the model's order):

    M(q) a + b(q, v) = S^T u - D v + J(q)^T lambda        (motion, friction D = diag(xi on rods))
    J(q) a + gamma(q, v) = 0                               (second derivative of phi(q) = 0)

``phi`` are the closure rows of :mod:`tripod.closed_chain.rows` (for each spherical loop
p_predecessor - p_successor in the world frame, 3 rows, m; for each azimuth coupling
q_joint - atan2(p.(a x r), p.r), 1 row, rad). ``u`` are the actuator efforts (N on the rods, N m
on the servos) on the actuated coordinates ``S``.

* Forward dynamics, KKT route (:meth:`ConstrainedDynamics.forward`): Pinocchio's KKT solver
  ``pin.forwardDynamics(model, data, q, v, tau, J, gamma)`` (C++) on our J and gamma, which
  carries the custom coupling row; for models with loops only,
  :meth:`ConstrainedDynamics.forward_pinocchio` calls ``pin.constraintDynamics`` on the same
  constraints. :meth:`tripod.Tripod.forward_dynamics` uses ``pin.constraintDynamics`` by default
  (for the full tripod on the polar tree of :mod:`tripod.model.polar`) and this KKT route with
  Baumgarte gains; the tests check the routes against each other.
* Inverse dynamics: Pinocchio has none for closed chains; with ``tau_id = rnea(q, v, a) + D v`` the
  square linear system ``[S^T  J^T] [u; lambda] = tau_id`` gives the efforts and the multipliers
  (``nu + nc = nv`` for the tripod: 6 + 10 = 16 full, 3 + 9 = 12 reduced).

Baumgarte stabilisation (for simulation) replaces gamma by gamma + 2 zeta w J v + w^2 phi(q),
i.e. Kd = 2 zeta w and Kp = w^2, so that the constraint error obeys e'' + Kd e' + Kp e = 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import eigenpy
import numpy as np
import pinocchio as pin

from tripod.closed_chain.chain import ClosedChainModel
from tripod.closed_chain.rows import ConstraintRows, ConstraintRowSpec
from tripod.exceptions import (
    InconsistentMotionError,
    ParameterError,
    SingularPoseError,
    TripodError,
)

__all__ = [
    "ConstrainedDynamics",
    "ForwardDynamicsResult",
    "InverseDynamicsResult",
]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
#: Reciprocal condition number below which [S^T J^T] is treated as singular.
RCOND_MIN = 1e-12


@dataclass(frozen=True)
class ForwardDynamicsResult:
    """Result of :meth:`ConstrainedDynamics.forward` and :meth:`tripod.Tripod.forward_dynamics`
    (in the latter, on the ``pin.constraintDynamics`` route, f10's multiplier is the generalized
    force on gamma, J^T lambda = rnea(q, v, a) - tau, since no loop row involves gamma).

    Attributes:
        a: Accelerations (nv,), m/s^2 or rad/s^2.
        lambda_: Multipliers (nc,): N for loop rows (world frame, force on the predecessor side),
            N m for coupling rows.
        generalized_constraint_force: J^T lambda (nv,), N or N m.
    """

    a: np.ndarray
    lambda_: np.ndarray
    generalized_constraint_force: np.ndarray


@dataclass(frozen=True)
class InverseDynamicsResult:
    """Result of :meth:`ConstrainedDynamics.inverse`.

    Attributes:
        u: Actuator efforts (nu,) on the actuated coordinates (friction included), N or N m.
        lambda_: Multipliers (nc,), as in :class:`ForwardDynamicsResult`.
        generalized_constraint_force: J^T lambda (nv,).
        consistency: |J a + gamma|_inf of the given motion (m/s^2 or rad/s^2).
    """

    u: np.ndarray
    lambda_: np.ndarray
    generalized_constraint_force: np.ndarray
    consistency: float


class ConstrainedDynamics:
    """Forward and inverse dynamics of ``model`` under the constraint rows ``rows``.

    Args:
        model: Pinocchio model.
        rows: The closures, a :class:`~tripod.closed_chain.rows.ConstraintRows` on ``model``
            (a deprecated :class:`~tripod.closed_chain.rows.ConstraintRowSpec` is converted).
        actuated: v-indices of the actuated coordinates, in the order of ``u``.
        friction: Viscous coefficient per v-index (nv,), N s/m or N m s/rad.
    """

    def __init__(self, model: pin.Model, rows: ConstraintRows | ConstraintRowSpec, actuated,
                 friction):
        if isinstance(rows, ConstraintRowSpec):
            rows = ConstraintRows.from_spec(model, rows)
        if rows.model is not model:
            raise ParameterError("rows must be built on the same model "
                                 "(ClosedChainModel.rows_on(model))")
        self.model = model
        self.data = model.createData()
        self.rows = rows
        self.actuated = np.asarray(actuated, dtype=int)
        self.friction = np.asarray(friction, dtype=float).copy()
        nv, nu, nc = model.nv, len(self.actuated), rows.dim
        self.nv, self.nu, self.nc = nv, nu, nc
        self.S = np.zeros((nu, nv))
        self.S[np.arange(nu), self.actuated] = 1.0
        self._A = np.zeros((nv, nu + nc))
        self._A[:, :nu] = self.S.T
        # Pinocchio-native constraint models for the loops (used by forward_pinocchio).
        self._cms = rows.constraint_models(_LWA)
        self._cds = pin.StdVec_RigidConstraintData()
        for cm in self._cms:
            self._cds.append(cm.createData())
        self._cdata = model.createData()  # separate data: forwardDynamics resizes lambda_c
        pin.initConstraintDynamics(model, self._cdata, self._cms, self._cds)
        self._prox = pin.ProximalSettings(1e-14, 1e-12, 10)

    @classmethod
    def from_chain(cls, chain: ClosedChainModel, actuated, friction=None, *,
                   model: pin.Model | None = None, couplings: bool = True) -> ConstrainedDynamics:
        """The dynamics of a loaded closed chain (or of a model derived from its tree).

        Args:
            chain: The :class:`~tripod.closed_chain.chain.ClosedChainModel`.
            actuated: v-indices of the actuated coordinates.
            friction: Viscous coefficient per v-index (nv,); zero when ``None``.
            model: A model with the loader's frames (e.g. reduced); ``chain.model`` when ``None``.
            couplings: Include the coupling rows.
        """
        model = chain.model if model is None else model
        rows = chain.rows_on(model, couplings=couplings)
        return cls(model, rows, actuated, np.zeros(model.nv) if friction is None else friction)

    # --- constraint kinematics ---------------------------------------------------------------
    def residual(self, q) -> np.ndarray:
        """phi(q) (nc,): m for loop rows, rad for coupling rows; 0 on the constraint manifold."""
        return self.rows.residual(q, self.data)

    def _jacobian(self, q, v=None, drift: bool = False):
        """J (nc, nv) and, with ``drift``, gamma (nc,) (internal buffers)."""
        return self.rows.jacobian(q, self.data, v, drift=drift)

    def jacobian_drift(self, q, v) -> tuple[np.ndarray, np.ndarray]:
        """The constraint Jacobian J (nc, nv) and drift gamma = dJ/dt v (nc,) at (q, v) (copies).

        Leaves ``self.data`` with the forward kinematics of (q, v, 0) and the joint Jacobians.
        """
        J, gamma = self._jacobian(q, v, drift=True)
        return J.copy(), gamma.copy()

    # --- forward dynamics --------------------------------------------------------------------
    def forward(self, q, v, u, *, baumgarte: tuple[float, float] | None = None,
                residual: np.ndarray | None = None) -> ForwardDynamicsResult:
        """Accelerations and multipliers for efforts ``u`` (nu,) by Pinocchio's KKT solver.

        Args:
            baumgarte: ``(Kp, Kd)`` in 1/s^2 and 1/s to stabilise drift (simulation); ``None``
                for the exact index-1 dynamics.
            residual: phi(q) (nc,) for the Baumgarte position term when the caller has it (for
                example in closed form); computed from the model otherwise.
        """
        J, gamma = self._jacobian(q, v, drift=True)
        if baumgarte is not None:
            kp, kd = baumgarte
            if residual is None:
                # the kinematics of q are in self.data already (from _jacobian)
                residual = self.rows.residual(q, self.data, kinematics=False)
            gamma = gamma + kd * (J @ v) + kp * residual
        tau = self.S.T @ u - self.friction * v
        a = pin.forwardDynamics(self.model, self.data, q, v, tau, J, gamma, 0.0)
        lam = self.data.lambda_c.copy()
        if not math.isfinite(a.sum()):
            raise SingularPoseError("forward dynamics gave a non-finite acceleration: the "
                                    "constraint Jacobian is rank-deficient at this pose",
                                    measure=0.0, threshold=0.0)
        return ForwardDynamicsResult(a.copy(), lam, J.T @ lam)

    def forward_pinocchio(self, q, v, u) -> np.ndarray:
        """Accelerations by ``pin.constraintDynamics`` (loops only; couplings are ignored).

        The fast route for models without couplings (the reduced tripod); the loop forces of the
        call are then :attr:`loop_forces`.
        """
        if self.rows.couplings:
            raise TripodError("forward_pinocchio handles loops only; this model has couplings")
        tau = self.S.T @ u - self.friction * v
        a = pin.constraintDynamics(self.model, self._cdata, q, v, tau, self._cms, self._cds,
                                   self._prox)
        if not math.isfinite(a.sum()):
            raise SingularPoseError("forward dynamics gave a non-finite acceleration",
                                    measure=0.0, threshold=0.0)
        return a.copy()

    @property
    def loop_forces(self) -> np.ndarray:
        """Loop multipliers (world-aligned, N) of the last :meth:`forward_pinocchio` call."""
        return np.array(self._cdata.lambda_c)

    # --- inverse dynamics --------------------------------------------------------------------
    def inverse(self, q, v, a, *, check: bool = True, tol: float = 1e-6) -> InverseDynamicsResult:
        """Efforts and multipliers that produce the consistent motion (q, v, a).

        Solves [S^T J^T] [u; lambda] = rnea(q, v, a) + D v (LU with partial pivoting).

        Args:
            check: Verify J a + gamma = 0 first (costs the drift terms).
            tol: Largest accepted |J a + gamma|_inf relative to 1 + |J a|_inf + |gamma|_inf.

        Raises:
            InconsistentMotionError: ``a`` violates the constraints by more than ``tol``.
            SingularPoseError: the system is singular (the actuated coordinates do not determine
                the pose).
        """
        J, gamma = self._jacobian(q, v, drift=check)
        err = float("nan")
        if check:
            Ja = J @ a
            err = float(np.abs(Ja + gamma).max())
            scale = 1.0 + float(np.abs(Ja).max()) + float(np.abs(gamma).max())
            if err > tol * scale:
                raise InconsistentMotionError(
                    f"the motion violates the constraints: |J a + gamma|_inf = {err:.3e} exceeds "
                    f"{tol:.1e} x {scale:.3g}; derive (q, v, a) from a point trajectory "
                    "(Tripod.state_from_point)")
        tau = pin.rnea(self.model, self.data, q, v, a) + self.friction * v
        A = self._A
        A[:, self.nu:] = J.T
        lu = eigenpy.PartialPivLU(A)
        rcond = lu.rcond()
        if not rcond > RCOND_MIN:
            raise SingularPoseError(
                f"inverse dynamics is singular at this pose: rcond([S^T J^T]) = {rcond:.2e} < "
                f"{RCOND_MIN:.0e}", measure=float(rcond), threshold=RCOND_MIN)
        x = lu.solve(tau)
        lam = x[self.nu:]
        return InverseDynamicsResult(x[:self.nu], lam, J.T @ lam, err)
