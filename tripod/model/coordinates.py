"""The one-to-one map between the paper's 16 generalized coordinates and Pinocchio's ``q``.

The paper's order (docs/conventions.md section 1) is delta_1..3, phi_1..3, x_M, y_M, z_M, gamma, psi, alpha,
beta, l_1..3. Each is one 1-DoF joint of the URDF (``JOINT_OF``), so the map is a permutation for
the ``full`` model; it is resolved by joint name, never by position in ``q``. The ``reduced`` model
lacks the gamma, psi, alpha, beta joints; its paper vector fills them from the reduced model's
assumptions (gamma = atan(x/z), psi = -gamma, alpha = beta = 0).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from tripod.model.kinematics import constructive_angle

__all__ = ["PAPER_COORDINATES", "JOINT_OF", "CoordinateMap"]

#: The paper's 16 coordinates, in its order (q_1..q_16 of the paper).
PAPER_COORDINATES: tuple[str, ...] = (
    "delta1", "delta2", "delta3", "phi1", "phi2", "phi3", "x_M", "y_M", "z_M",
    "gamma", "psi", "alpha", "beta", "l1", "l2", "l3",
)

#: URDF joint carrying each paper coordinate.
JOINT_OF: dict[str, str] = {
    **{f"delta{i}": f"leg{i}_delta" for i in (1, 2, 3)},
    **{f"phi{i}": f"leg{i}_phi" for i in (1, 2, 3)},
    "x_M": "node_x", "y_M": "node_y", "z_M": "node_z", "gamma": "node_gamma",
    "psi": "gripper_psi", "alpha": "gripper_alpha", "beta": "gripper_beta",
    **{f"l{i}": f"leg{i}_prismatic" for i in (1, 2, 3)},
}


class CoordinateMap:
    """Index map between a Pinocchio model's ``q`` (= ``v`` index, every joint is 1-DoF) and the
    paper's 16-vector.

    Attributes:
        index: (16,) int array, the ``q`` index of each paper coordinate, -1 where the model lacks
            the joint (reduced model).
        present: (16,) bool mask of the coordinates the model has.
    """

    def __init__(self, model: pin.Model):
        if model.nq != model.nv:
            raise ValueError("the tripod model must have 1-DoF joints only (nq == nv)")
        idx = []
        for name in PAPER_COORDINATES:
            jname = JOINT_OF[name]
            if model.existJointName(jname):
                idx.append(model.idx_qs[model.getJointId(jname)])
            else:
                idx.append(-1)
        self.index = np.array(idx, dtype=int)
        self.present = self.index >= 0
        self.nq = model.nq
        if sorted(self.index[self.present].tolist()) != list(range(model.nq)):
            raise ValueError("the model's joints are not exactly a subset of the paper coordinates")

    def to_paper(self, x) -> np.ndarray:
        """A ``q``-, ``v``- or ``a``-sized vector in the paper's order (16,); missing coordinates
        are 0 (use :meth:`to_paper_state` for the reduced model's implied angles)."""
        x = np.asarray(x, dtype=float)
        out = np.zeros(16)
        out[self.present] = x[self.index[self.present]]
        return out

    def from_paper(self, x16) -> np.ndarray:
        """A paper-order 16-vector as a model-order vector (coordinates the model lacks dropped)."""
        x16 = np.asarray(x16, dtype=float)
        if x16.shape != (16,):
            raise ValueError(f"a paper-coordinate vector has 16 entries, got shape {x16.shape}")
        out = np.empty(self.nq)
        out[self.index[self.present]] = x16[self.present]
        return out

    def to_paper_state(self, q, v=None, a=None):
        """Paper-order (q, v, a) with the reduced model's implied gamma, psi, alpha, beta filled in.

        For the full model this equals :meth:`to_paper` applied to each vector.
        """
        out = [self.to_paper(q)]
        if v is not None:
            out.append(self.to_paper(v))
        if a is not None:
            out.append(self.to_paper(a))
        if not self.present[9]:
            p = out[0][6:9]
            dp = out[1][6:9] if v is not None else None
            ddp = out[2][6:9] if a is not None else None
            g = constructive_angle(p, dp, ddp)
            for k, vec in enumerate(out):
                vec[9] = g[k]
                vec[10] = -g[k]
        return tuple(out) if len(out) > 1 else out[0]
