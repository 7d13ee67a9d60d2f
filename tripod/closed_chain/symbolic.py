"""Symbolic (CasADi ``SX``) kinematics and dynamics of a Pinocchio tree, for code generation.

:class:`SymbolicTree` re-expresses a fixed-base Pinocchio model of 1-DoF joints (revolute or
prismatic about a joint axis) as CasADi expressions: the placements of joints and frames and the
recursive Newton-Euler algorithm (RNEA, in Featherstone's form and Pinocchio's conventions);
Jacobians and drifts follow by CasADi's automatic differentiation. Every physical number of the
model (joint translations, masses, centres of mass, central inertias, gravity) is a symbolic
**input**, laid out by :meth:`~tripod.closed_chain.topology.TreeTopology.parameter_vector`, so
that one generated function serves every parameter set of the same topology
(:class:`~tripod.closed_chain.topology.TreeTopology`, fixed at construction).

Pinocchio stays the oracle: ``tests/closed_chain/test_symbolic.py`` compares these expressions
with ``pin.rnea`` and ``pin.crba`` at random states.

CasADi is needed to *generate* code only (the ``codegen`` extra); nothing imports this module at
run time.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pinocchio as pin

from tripod.closed_chain.topology import PARAMS_PER_JOINT, TreeTopology

__all__ = ["SymbolicTree"]


def _rot(axis: int, angle) -> ca.SX:
    c, s = ca.cos(angle), ca.sin(angle)
    if axis == 0:
        return ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, c, -s), ca.horzcat(0, s, c))
    if axis == 1:
        return ca.vertcat(ca.horzcat(c, 0, s), ca.horzcat(0, 1, 0), ca.horzcat(-s, 0, c))
    return ca.vertcat(ca.horzcat(c, -s, 0), ca.horzcat(s, c, 0), ca.horzcat(0, 0, 1))


def _unit(axis: int) -> ca.DM:
    e = np.zeros(3)
    e[axis] = 1.0
    return ca.DM(e)


class SymbolicTree:
    """Symbolic algorithms over a :class:`~tripod.closed_chain.topology.TreeTopology`.

    Args:
        model: The Pinocchio model whose topology the expressions follow (its numbers are the
            symbolic input ``p``, laid out by :meth:`TreeTopology.parameter_vector`).
        nonzero: Optional mask (n_params,) of the inputs that may be non-zero; the others are
            structural zeros, baked into the expressions (a massless slider, a centre of mass on
            an axis, a product of inertia), which the generated code then cannot take. The
            run-time side checks them (:meth:`TreeTopology.check_zeros`).

    Raises:
        ParameterError: a joint type the topology does not handle.
    """

    def __init__(self, model: pin.Model, nonzero: np.ndarray | None = None):
        self.topology = TreeTopology(model)
        self.joints = self.topology.joints
        self.nq = self.topology.nq
        self.n_params = self.topology.n_params
        self.nonzero = (np.ones(self.n_params, dtype=bool) if nonzero is None
                        else np.asarray(nonzero, dtype=bool))
        if self.nonzero.shape != (self.n_params,):
            raise ValueError(f"nonzero must have {self.n_params} entries")

    def _unpack(self, p: ca.SX):
        p = ca.vertcat(*[p[i] if self.nonzero[i] else ca.SX(0.0) for i in range(self.n_params)])
        k = PARAMS_PER_JOINT
        rows = []
        for j in range(len(self.joints)):
            b = j * k
            t, m, c = p[b:b + 3], p[b + 3], p[b + 4:b + 7]
            i = p[b + 7:b + 13]
            Ic = ca.vertcat(ca.horzcat(i[0], i[1], i[3]), ca.horzcat(i[1], i[2], i[4]),
                            ca.horzcat(i[3], i[4], i[5]))
            rows.append((t, m, c, Ic))
        return rows, p[k * len(self.joints):k * len(self.joints) + 3]

    # ---- kinematics --------------------------------------------------------------------------
    def local_placements(self, q: ca.SX, p: ca.SX) -> list[tuple[ca.SX, ca.SX]]:
        """(R, t) of each joint frame in its parent's frame, liMi = jointPlacement * motion(q)."""
        rows, _ = self._unpack(p)
        out = []
        for j, js in enumerate(self.joints):
            R0 = ca.DM(np.array(js.rotation))
            t = rows[j][0]
            if js.kind == "R":
                out.append((R0 @ _rot(js.axis, q[j]), t))
            else:
                out.append((R0, t + R0 @ (_unit(js.axis) * q[j])))
        return out

    def placements(self, q: ca.SX, p: ca.SX) -> list[tuple[ca.SX, ca.SX]]:
        """(R, t) of each joint frame in the world, oMi."""
        local = self.local_placements(q, p)
        out: list[tuple[ca.SX, ca.SX]] = []
        for j, js in enumerate(self.joints):
            R, t = local[j]
            if js.parent == 0:
                out.append((R, t))
            else:
                Rp, tp = out[js.parent - 1]
                out.append((Rp @ R, tp + Rp @ t))
        return out

    def frame_position(self, q: ca.SX, p: ca.SX, joint: int, offset: ca.SX) -> ca.SX:
        """World position of a point fixed at ``offset`` (m) in the frame of joint ``joint``
        (1-based, as in Pinocchio)."""
        R, t = self.placements(q, p)[joint - 1]
        return t + R @ offset

    # ---- dynamics ----------------------------------------------------------------------------
    def rnea(self, q: ca.SX, v: ca.SX, a: ca.SX, p: ca.SX) -> ca.SX:
        """tau = M(q) a + b(q, v) (gravity included), Pinocchio's ``rnea`` (N, N m)."""
        rows, gravity = self._unpack(p)
        local = self.local_placements(q, p)
        n = len(self.joints)
        vel, acc, force = [None] * n, [None] * n, [None] * n
        for j, js in enumerate(self.joints):
            R, t = local[j]
            S = _unit(js.axis)
            if js.parent == 0:
                w_p, v_p = ca.DM.zeros(3), ca.DM.zeros(3)
                dw_p, dv_p = ca.DM.zeros(3), -gravity  # a_0 = -g (Featherstone's trick)
            else:
                w_p, v_p = vel[js.parent - 1]
                dw_p, dv_p = acc[js.parent - 1]
            # parent motion expressed in this frame: w = R^T w_p, v = R^T (v_p - t x w_p)
            w = R.T @ w_p
            vv = R.T @ (v_p - ca.cross(t, w_p))
            dw = R.T @ dw_p
            dv = R.T @ (dv_p - ca.cross(t, dw_p))
            sw = S * v[j] if js.kind == "R" else ca.DM.zeros(3)
            sv = S * v[j] if js.kind == "P" else ca.DM.zeros(3)
            aw = S * a[j] if js.kind == "R" else ca.DM.zeros(3)
            av = S * a[j] if js.kind == "P" else ca.DM.zeros(3)
            # a = X a_p + S qdd + v x (S qd), with v the joint's own velocity
            w_j, v_j = w + sw, vv + sv
            dw_j = dw + aw + ca.cross(w_j, sw)
            dv_j = dv + av + ca.cross(w_j, sv) + ca.cross(v_j, sw)
            vel[j], acc[j] = (w_j, v_j), (dw_j, dv_j)
            _, m, c, Ic = rows[j]
            # momentum about the frame origin: h = m (v + w x c), L = Ic w + c x h + ... (Steiner)
            h = m * (v_j + ca.cross(w_j, c))
            L = Ic @ w_j + ca.cross(c, h)
            f = m * (dv_j + ca.cross(dw_j, c))
            nmt = Ic @ dw_j + ca.cross(c, f)
            # + v x* (h, L): (w x h, w x L + v x h)
            force[j] = [f + ca.cross(w_j, h), nmt + ca.cross(w_j, L) + ca.cross(v_j, h)]
        tau = [None] * n
        for j in reversed(range(n)):
            js = self.joints[j]
            f, nmt = force[j]
            S = _unit(js.axis)
            tau[j] = ca.dot(S, nmt) if js.kind == "R" else ca.dot(S, f)
            if js.parent > 0:
                R, t = local[j]
                fp = R @ f
                force[js.parent - 1][0] += fp
                force[js.parent - 1][1] += R @ nmt + ca.cross(t, fp)
        return ca.vertcat(*tau)
