"""The constraint rows of a closed chain on one Pinocchio model: phi(q), its Jacobian and drift.

This is the one implementation of the closure rows. The loader's :class:`ClosedChainModel`, the
KKT dynamics (:class:`~tripod.closed_chain.dynamics.ConstrainedDynamics`), the tripod
(:class:`tripod.Tripod`, on the full or the reduced model) and the plant all evaluate them here,
and :meth:`ConstraintRows.constraint_models` is the one builder of Pinocchio's rigid constraint
models.

Rows, in order (SI: m, rad):

* each loop: ``spherical`` -- p_predecessor - p_successor in the world frame (3 rows, m);
  ``fixed`` -- those 3 rows, then the orientation error -R_pred log3(R_pred^T R_succ) in the
  world frame (3 rows, rad), whose rate is w_predecessor - w_successor;
* each azimuth coupling: q_joint - atan2(p . (a x r), p . r), wrapped to (-pi, pi] (1 row, rad).

With J = d phi / d v, the acceleration-level rows read J a + gamma = 0, gamma = dJ/dt v
(:meth:`ConstraintRows.jacobian`). Pinocchio's constraint Jacobian of a loop has the same sign,
v_predecessor - v_successor (``docs/architecture.md``).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from tripod.closed_chain.azimuth import azimuth, azimuth_derivatives
from tripod.closed_chain.elements import LOOP_TYPES
from tripod.exceptions import ParameterError

__all__ = ["LoopRow", "CouplingRow", "ConstraintRows", "ConstraintRowSpec", "CONTACT_TYPES"]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
#: Pinocchio contact type of each loop type.
CONTACT_TYPES = {"spherical": pin.ContactType.CONTACT_3D, "fixed": pin.ContactType.CONTACT_6D}


@dataclass(frozen=True)
class LoopRow:
    """One loop on a model: its type and the frame ids of its two loop frames.

    Attributes:
        name: The loop's name (also the name of its Pinocchio constraint model).
        type: ``"spherical"`` (3 rows) or ``"fixed"`` (6 rows).
        predecessor_frame: Frame id of the predecessor's loop frame (Pinocchio's ``joint1`` side).
        successor_frame: Frame id of the successor's loop frame (``joint2`` side).
    """

    name: str
    type: str
    predecessor_frame: int
    successor_frame: int

    @property
    def rows(self) -> int:
        """Number of rows (3 or 6)."""
        return LOOP_TYPES[self.type]


@dataclass(frozen=True)
class CouplingRow:
    """One azimuth coupling on a model: q[q_index] = atan2(p . (a x r), p . r).

    Attributes:
        name: The coupling's name.
        q_index, v_index: Index of the coupled revolute joint in q and in v.
        point_frame: Frame id of the point p.
        axis: Unit world axis a (3,).
        reference: Unit world reference direction r (3,), perpendicular to a.
    """

    name: str
    q_index: int
    v_index: int
    point_frame: int
    axis: np.ndarray
    reference: np.ndarray


@dataclass(frozen=True)
class ConstraintRowSpec:
    """Deprecated (tripod 0.1): spherical loops and couplings by frame ids; use
    :meth:`tripod.closed_chain.ClosedChainModel.rows_on`. Removed in tripod 0.3.

    Attributes:
        loops: ((predecessor_frame_id, successor_frame_id), ...) of spherical loops.
        couplings: ((joint_q_index, point_frame_id, axis(3,), reference(3,)), ...).
    """

    loops: tuple[tuple[int, int], ...]
    couplings: tuple[tuple[int, int, np.ndarray, np.ndarray], ...] = ()

    def __post_init__(self) -> None:
        warnings.warn("ConstraintRowSpec is deprecated since tripod 0.2; build the rows with "
                      "ClosedChainModel.rows_on", DeprecationWarning,
                      stacklevel=3)

    @property
    def dim(self) -> int:
        """Number of constraint rows."""
        return 3 * len(self.loops) + len(self.couplings)


class ConstraintRows:
    """The closure rows phi(q) = 0 of a closed chain, evaluated on one Pinocchio model.

    Built by :meth:`tripod.closed_chain.ClosedChainModel.rows_on` from a loaded chain.

    Args:
        model: The Pinocchio model whose frames the rows use.
        loops: The loops (:class:`LoopRow`), in order.
        couplings: The azimuth couplings (:class:`CouplingRow`), in order.

    Attributes:
        model, loops, couplings: As given.
        dim: Number of rows; n_loop_rows: rows of the loops (the first ones).
    """

    def __init__(self, model: pin.Model, loops: Sequence[LoopRow],
                 couplings: Sequence[CouplingRow] = ()):
        self.model = model
        self.loops = tuple(loops)
        self.couplings = tuple(couplings)
        self.n_loop_rows = sum(lp.rows for lp in self.loops)
        self.dim = self.n_loop_rows + len(self.couplings)
        self._setup_frames()
        self._J = np.zeros((self.dim, model.nv))
        self._gamma = np.zeros(self.dim)
        self._zero = np.zeros(model.nv)

    # ---- construction ------------------------------------------------------------------------
    @classmethod
    def from_spec(cls, model: pin.Model, spec: ConstraintRowSpec) -> ConstraintRows:
        """The rows of a (deprecated) :class:`ConstraintRowSpec` (1-DoF joints: v index = q index)."""
        loops = [LoopRow(f"loop{k}", "spherical", fp, fs) for k, (fp, fs) in enumerate(spec.loops)]
        rows = [CouplingRow(f"coupling{k}", int(jq), int(jq), int(fid), np.asarray(a, float),
                            np.asarray(r, float))
                for k, (jq, fid, a, r) in enumerate(spec.couplings)]
        return cls(model, loops, rows)

    def _setup_frames(self) -> None:
        """Deduplicate the frames the rows use (the three successor frames of the tripod are one
        point, M) so that each placement, Jacobian and drift is computed once per call."""
        frames: list[int] = []
        key_of: dict[tuple, int] = {}

        def slot(fid: int) -> int:
            f = self.model.frames[fid]
            key = (f.parentJoint, tuple(np.round(f.placement.homogeneous.ravel(), 15)))
            if key not in key_of:
                key_of[key] = len(frames)
                frames.append(fid)
            return key_of[key]

        self._loop_slots = [(slot(lp.predecessor_frame), slot(lp.successor_frame), lp.rows)
                            for lp in self.loops]
        self._coupling_slots = [(c.q_index, c.v_index, slot(c.point_frame), c.reference,
                                 np.cross(c.axis, c.reference)) for c in self.couplings]
        self._frames = frames
        self._six_d = any(lp.type == "fixed" for lp in self.loops)

    # ---- Pinocchio constraint models ---------------------------------------------------------
    def constraint_models(self, reference_frame=pin.LOCAL) -> pin.StdVec_RigidConstraintModel:
        """One Pinocchio rigid constraint model per loop (couplings are not included).

        ``joint1`` is the predecessor side, ``joint2`` the successor side; each placement is the
        loop frame's placement in its parent joint; each model is named after its loop. The
        Baumgarte gains are Pinocchio's defaults (zero); set ``cm.m_baumgarte_parameters.Kp/Kd``.

        Args:
            reference_frame: ``pin.LOCAL`` (rows in the predecessor's loop frame) or
                ``pin.LOCAL_WORLD_ALIGNED``.

        Returns:
            A fresh ``pin.StdVec_RigidConstraintModel``: ``CONTACT_3D`` for ``spherical`` loops,
            ``CONTACT_6D`` for ``fixed`` loops, in the order of :attr:`loops`.

        Raises:
            ParameterError: ``reference_frame`` is not ``LOCAL`` or ``LOCAL_WORLD_ALIGNED``.
        """
        if reference_frame not in (pin.LOCAL, pin.LOCAL_WORLD_ALIGNED):
            raise ParameterError(
                "reference_frame must be pin.LOCAL or pin.LOCAL_WORLD_ALIGNED, "
                f"got {reference_frame}"
            )
        cms = pin.StdVec_RigidConstraintModel()
        for lp in self.loops:
            fr1 = self.model.frames[lp.predecessor_frame]
            fr2 = self.model.frames[lp.successor_frame]
            cm = pin.RigidConstraintModel(CONTACT_TYPES[lp.type], self.model, fr1.parentJoint,
                                          fr1.placement, fr2.parentJoint, fr2.placement,
                                          reference_frame)
            cm.name = lp.name
            cms.append(cm)
        return cms

    # ---- residuals ---------------------------------------------------------------------------
    def _placements(self, data: pin.Data) -> list[pin.SE3]:
        """World placements of the rows' frames (joint placements in ``data`` must be current)."""
        return [pin.updateFramePlacement(self.model, data, fid) for fid in self._frames]

    def relative_placements(self, data: pin.Data) -> list[pin.SE3]:
        """oMpredecessor^-1 oMsuccessor of each loop (joint placements in ``data`` current)."""
        oM = self._placements(data)
        return [oM[sp].actInv(oM[ss]) for sp, ss, _ in self._loop_slots]

    def coupling_angles(self, data: pin.Data) -> np.ndarray:
        """atan2(p . (a x r), p . r) of each coupling, rad (joint placements in ``data`` current).

        Raises:
            SingularPoseError: a coupling's point is on its axis line.
        """
        oM = self._placements(data)
        return np.array([azimuth(oM[sl].translation, b, ref, c.name)
                         for (_, _, sl, ref, b), c in zip(self._coupling_slots, self.couplings,
                                                          strict=True)])

    def residual(self, q: np.ndarray, data: pin.Data, *, kinematics: bool = True) -> np.ndarray:
        """phi(q) (dim,), m for loop rows and rad for coupling rows; 0 on the closed manifold.

        Args:
            q: Configuration (nq,), finite (not re-checked).
            data: Data of :attr:`model`.
            kinematics: Run the forward kinematics of ``q`` first (``False`` when ``data``
                already holds the joint placements of ``q``).
        """
        if kinematics:
            pin.forwardKinematics(self.model, data, q)
        oM = self._placements(data)
        out = np.empty(self.dim)
        k = 0
        for sp, ss, n in self._loop_slots:
            out[k:k + 3] = oM[sp].translation - oM[ss].translation
            if n == 6:
                rel = oM[sp].actInv(oM[ss])
                out[k + 3:k + 6] = -(oM[sp].rotation @ pin.log3(rel.rotation))
            k += n
        for (jq, _, sl, ref, b), c in zip(self._coupling_slots, self.couplings, strict=True):
            theta = azimuth(oM[sl].translation, b, ref, c.name)
            out[k] = -math.remainder(-(q[jq] - theta), 2.0 * math.pi)  # wrap to (-pi, pi]
            k += 1
        return out

    # ---- Jacobian and drift ------------------------------------------------------------------
    def jacobian(self, q: np.ndarray, data: pin.Data, v: np.ndarray | None = None, *,
                 drift: bool = False) -> tuple[np.ndarray, np.ndarray | None]:
        """J (dim, nv) and, with ``drift``, gamma = dJ/dt v (dim,).

        Leaves the joint Jacobians and, with ``drift``, the kinematics of (q, v, 0) in ``data``.
        The arrays are internal buffers, overwritten by the next call: copy them to keep them.
        """
        model = self.model
        if drift:
            pin.forwardKinematics(model, data, q, v, self._zero)
            pin.computeJointJacobians(model, data)
        else:
            pin.computeJointJacobians(model, data, q)
        rows = 6 if self._six_d else 3
        Jf = [pin.getFrameJacobian(model, data, fid, _LWA)[:rows] for fid in self._frames]
        af = None
        if drift:
            af = [self._frame_drift(data, fid) for fid in self._frames]
        J, gamma = self._J, self._gamma
        k = 0
        for sp, ss, n in self._loop_slots:
            np.subtract(Jf[sp][:n], Jf[ss][:n], out=J[k:k + n])
            if drift:
                gamma[k:k + n] = af[sp][:n] - af[ss][:n]
            k += n
        for _, jv, sl, ref, b in self._coupling_slots:
            Jp = Jf[sl][:3]
            f = model.frames[self._frames[sl]]
            p = data.oMi[f.parentJoint].act(f.placement).translation
            _, dtheta_dp, ddtheta0 = azimuth_derivatives(
                p, Jp @ v if drift else None, af[sl][:3] if drift else None, b, ref)
            J[k] = -(dtheta_dp @ Jp)
            J[k, jv] += 1.0
            if drift:
                gamma[k] = -ddtheta0
            k += 1
        return J, (gamma if drift else None)

    def _frame_drift(self, data: pin.Data, fid: int) -> np.ndarray:
        """Classical linear acceleration (and, for 6-D loops, angular acceleration) of a frame at
        zero joint acceleration, world-aligned."""
        lin = pin.getFrameClassicalAcceleration(self.model, data, fid, _LWA).linear
        if not self._six_d:
            return lin
        ang = pin.getFrameAcceleration(self.model, data, fid, _LWA).angular
        return np.concatenate([lin, ang])
