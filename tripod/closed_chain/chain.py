"""A Pinocchio tree model plus the loops and couplings that close it: :class:`ClosedChainModel`.

Built by :func:`tripod.closed_chain.load_urdf`. Its residual, Jacobian and drift methods and its
Pinocchio constraint models all come from the one row implementation,
:class:`~tripod.closed_chain.rows.ConstraintRows` (:attr:`ClosedChainModel.rows`).

Signs used with Pinocchio (checked by ``tests/closed_chain/test_urdf.py``): the
:meth:`ClosedChainModel.loop_residual` of a spherical loop is ``p_successor - p_predecessor`` in the
predecessor's frame (Pinocchio's ``c1Mc2.translation``), while Pinocchio's constraint Jacobian
gives ``v_predecessor - v_successor``, so on the closed manifold ``d(residual)/dt = -J v``.
``data.lambda_c`` is the force on the predecessor (``joint1``) side in its constraint frame.
Couplings are not Pinocchio constraint models; their rows are
:meth:`ClosedChainModel.coupling_residual`, :meth:`coupling_jacobian` and :meth:`coupling_drift`,
for a KKT system of one's own (:class:`~tripod.closed_chain.dynamics.ConstrainedDynamics`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin

from tripod.closed_chain.elements import AzimuthCoupling, Loop
from tripod.closed_chain.rows import ConstraintRows, CouplingRow, LoopRow
from tripod.exceptions import LoopSpecificationError, NonFiniteInputError, ParameterError

__all__ = ["ClosedChainModel"]


@dataclass
class ClosedChainModel:
    """A Pinocchio tree model plus the loops and couplings that close it.

    Attributes:
        model: The tree model, with two ``OP_FRAME`` frames added per loop
            (``f"{loop.name}__predecessor"``, ``f"{loop.name}__successor"``) and one per coupling
            (``f"{coupling.name}__point"``).
        loops: The loops, in file order.
        couplings: The azimuth couplings, in file order.
        loop_frames: Frame ids ``(predecessor, successor)`` of each loop in ``model``.
        coupling_frames: Frame id of each coupling's point in ``model``.
        rows: The :class:`~tripod.closed_chain.rows.ConstraintRows` of the closures on ``model``.
    """

    model: pin.Model
    loops: tuple[Loop, ...]
    couplings: tuple[AzimuthCoupling, ...]
    loop_frames: tuple[tuple[int, int], ...]
    coupling_frames: tuple[int, ...]
    rows: ConstraintRows = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        self.rows = self.rows_on()

    def rows_on(self, model: pin.Model | None = None, *, couplings: bool = True
                ) -> ConstraintRows:
        """The closure rows on :attr:`model` or on a model derived from it.

        Args:
            model: A model with the loader's frames (for example one reduced by
                ``pin.buildReducedModel``); :attr:`model` when ``None``.
            couplings: Include the coupling rows (``False`` when the coupled joint was removed).

        Raises:
            LoopSpecificationError: ``model`` lacks a loop frame or a coupled joint.
        """
        model = self.model if model is None else model

        def frame(name: str) -> int:
            if not model.existFrame(name):
                raise LoopSpecificationError(
                    f"the model has no frame {name!r}: build the rows on a model derived from "
                    "the chain's (the loader adds one frame per loop end and coupling point)")
            return model.getFrameId(name)

        loops = [LoopRow(lp.name, lp.type, frame(f"{lp.name}__predecessor"),
                         frame(f"{lp.name}__successor")) for lp in self.loops]
        rows = []
        for c in self.couplings if couplings else ():
            if not model.existJointName(c.joint):
                raise LoopSpecificationError(
                    f"coupling {c.name!r}: the model has no joint {c.joint!r}; pass "
                    "couplings=False for a model without it")
            jid = model.getJointId(c.joint)
            rows.append(CouplingRow(c.name, int(model.idx_qs[jid]), int(model.idx_vs[jid]),
                                    frame(f"{c.name}__point"), np.asarray(c.axis, float),
                                    np.asarray(c.reference, float)))
        return ConstraintRows(model, loops, rows)

    def __repr__(self) -> str:
        return (
            f"ClosedChainModel(model={self.model.name!r}, nq={self.model.nq}, nv={self.model.nv}, "
            f"loops={[lp.name for lp in self.loops]}, "
            f"couplings={[c.name for c in self.couplings]})"
        )

    # ---- constraint models -----------------------------------------------------------------
    def constraint_models(self, reference_frame=pin.LOCAL) -> pin.StdVec_RigidConstraintModel:
        """One Pinocchio rigid constraint model per loop (couplings are not included); see
        :meth:`tripod.closed_chain.rows.ConstraintRows.constraint_models`.

        Raises:
            ParameterError: ``reference_frame`` is not ``LOCAL`` or ``LOCAL_WORLD_ALIGNED``.
        """
        return self.rows.constraint_models(reference_frame)

    @staticmethod
    def constraint_datas(
        constraint_models: pin.StdVec_RigidConstraintModel,
    ) -> pin.StdVec_RigidConstraintData:
        """Return a ``pin.StdVec_RigidConstraintData`` with one data per constraint model."""
        cds = pin.StdVec_RigidConstraintData()
        for cm in constraint_models:
            cds.append(cm.createData())
        return cds

    def constraint_dim(self) -> int:
        """Total number of constraint rows: 3 or 6 per loop, 1 per coupling."""
        return self.rows.dim

    # ---- residuals ---------------------------------------------------------------------------
    def _check_q(self, q: Any, name: str = "q", size: int | None = None) -> np.ndarray:
        size = self.model.nq if size is None else size
        arr = np.asarray(q, dtype=float).reshape(-1)
        if arr.shape != (size,):
            raise ParameterError(f"{name} must have {size} entries, got shape {np.shape(q)}")
        if not np.all(np.isfinite(arr)):
            raise NonFiniteInputError(f"{name} contains NaN or infinity: {arr}")
        return arr

    def loop_residual(self, q: Any, data: pin.Data | None = None) -> np.ndarray:
        """Closure error of every loop, stacked in the order of :attr:`loops`.

        A ``spherical`` loop gives the position of the successor's loop frame origin minus the
        predecessor's, expressed in the predecessor's loop frame (m, 3 rows). A ``fixed`` loop gives
        ``log6(oMpred^-1 oMsucc)`` (linear part m, angular part rad, 6 rows).

        Args:
            q: Configuration, shape (nq,).
            data: Optional ``pin.Data`` to use (its kinematics are overwritten).

        Returns:
            Array of shape (sum of loop rows,); zero when every loop is closed.
        """
        q = self._check_q(q)
        data = self.model.createData() if data is None else data
        pin.forwardKinematics(self.model, data, q)
        out = [rel.translation.copy() if loop.type == "spherical" else pin.log6(rel).vector
               for loop, rel in zip(self.loops, self.rows.relative_placements(data), strict=True)]
        return np.concatenate(out) if out else np.zeros(0)

    def coupling_residual(self, q: Any, data: pin.Data | None = None) -> np.ndarray:
        """Residual ``q[joint] - atan2(p . (a x r), p . r)`` of each coupling, wrapped to (-pi, pi].

        Args:
            q: Configuration, shape (nq,).
            data: Optional ``pin.Data`` to use (its kinematics are overwritten).

        Returns:
            Array of shape (len(couplings),), rad.

        Raises:
            SingularPoseError: A coupling's point lies on its axis line (azimuth undefined).
        """
        q = self._check_q(q)
        data = self.model.createData() if data is None else data
        return self.rows.residual(q, data)[self.rows.n_loop_rows:]

    def coupling_jacobian(self, q: Any, data: pin.Data | None = None) -> np.ndarray:
        """Jacobian of :meth:`coupling_residual` with respect to the velocity ``v``.

        Args:
            q: Configuration, shape (nq,).
            data: Optional ``pin.Data`` to use (its kinematics are overwritten).

        Returns:
            Array of shape (len(couplings), nv), rad per unit of ``v``.
        """
        q = self._check_q(q)
        data = self.model.createData() if data is None else data
        J, _ = self.rows.jacobian(q, data)
        return J[self.rows.n_loop_rows:].copy()

    def coupling_drift(self, q: Any, v: Any, data: pin.Data | None = None) -> np.ndarray:
        """Second time derivative of :meth:`coupling_residual` at zero acceleration.

        The coupling rows at acceleration level read ``G a + drift = 0`` with
        ``G = coupling_jacobian(q)``.

        Args:
            q: Configuration, shape (nq,).
            v: Velocity, shape (nv,).
            data: Optional ``pin.Data`` to use (its kinematics are overwritten).

        Returns:
            Array of shape (len(couplings),), rad/s^2.
        """
        q = self._check_q(q)
        v = self._check_q(v, "v", self.model.nv)
        data = self.model.createData() if data is None else data
        _, gamma = self.rows.jacobian(q, data, v, drift=True)
        return gamma[self.rows.n_loop_rows:].copy()

    def residual(self, q: Any) -> np.ndarray:
        """All constraint residuals: :meth:`loop_residual` then :meth:`coupling_residual`."""
        data = self.model.createData()
        return np.concatenate([self.loop_residual(q, data), self.coupling_residual(q, data)])
