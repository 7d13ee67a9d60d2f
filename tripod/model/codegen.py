"""Generate the C code of the tripod's compiled plant from its Pinocchio models (CasADi ``SX``).

    python -m tripod.model.codegen            # rewrites tripod/model/_csrc/tripod_gen.c, .h
    python -m tripod.model.codegen --check    # exits 1 if the committed file is stale

The generated functions (plain C, no dependency) are the physics of :class:`tripod.sim.Plant` on
the full model, written from the same Pinocchio models the Python plant uses:

* ``tripod_plant_accel(q, v, u, targets, p_tree, p_loops, p_plant) -> (a, efforts, pivot)``: the
  accelerations (16) of the project's full model for voltages ``u`` (3, V) held and servo targets
  (3, rad) -- the LA36 characteristic F = r sat(u) - s dl/dt, the servo loops of
  :class:`tripod.model.servo.ServoModel`, rod friction, and the constrained dynamics solved on the
  polar node tree (:mod:`tripod.model.polar`) exactly as ``pin.constraintDynamics`` solves it: the
  recursive Newton-Euler algorithm of :class:`tripod.closed_chain.symbolic.SymbolicTree`, the
  loop Jacobians and drifts by automatic differentiation, Pinocchio's Baumgarte corrector
  (e'' + Kd e' + Kp e = 0 on each loop, and on the gamma row), and the KKT system reduced by the
  block-diagonal mass matrix (one Cholesky factor per branch of the tree) and the 9 x 9 Schur
  complement of the loops. ``efforts`` are the rod forces and servo torques (N, N m); ``pivot``
  the smallest Cholesky pivot (<= 0 or NaN: singular).
* ``tripod_residual(q, p_tree_full, p_loops_full) -> phi``: the closure rows of
  :class:`tripod.closed_chain.ConstraintRows` on the full model (m for the loops, rad for f10).

Every physical number is an input (:func:`plant_inputs` fills them from a :class:`tripod.Tripod`
and its :class:`~tripod.model.servo.ServoModel`), so one generated file serves every payload,
friction and geometry; the topology is fixed and checked (:func:`check_topology`). A test
regenerates the file and compares it with the committed one, like ``urdf/tripod.urdf``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import casadi as ca
import pinocchio as pin

from tripod.closed_chain.symbolic import SymbolicTree
from tripod.model.compiled import (
    LIMITS,
    PLANT_CONSTANTS,
    PlantLayout,
    ReducedLayout,
    layout,
    nonzero_masks,
    reduced_layout,
    reduced_model,
    reference_chains,
)

__all__ = ["GENERATED_C", "GENERATED_H", "plant_accel_function", "residual_function",
           "generate", "main"]

#: The committed generated source.
GENERATED_C = Path(__file__).resolve().parent / "_csrc" / "tripod_gen.c"
#: The committed layout header.
GENERATED_H = Path(__file__).resolve().parent / "_csrc" / "tripod_layout.h"


# ------------------------------------------------------------------------------------------------
# symbolic linear algebra
# ------------------------------------------------------------------------------------------------
def _cholesky_solve(A: ca.SX, B: ca.SX) -> tuple[ca.SX, ca.SX]:
    """X = A^-1 B for a symmetric positive definite A (n x n), by an explicit Cholesky factor;
    also the smallest pivot (a symbolic min)."""
    n = A.shape[0]
    L = [[None] * n for _ in range(n)]
    pivot = None
    for j in range(n):
        d = A[j, j] - sum((L[j][k] * L[j][k] for k in range(j)), ca.SX(0))
        pivot = d if pivot is None else ca.fmin(pivot, d)
        L[j][j] = ca.sqrt(d)
        for i in range(j + 1, n):
            L[i][j] = (A[i, j] - sum((L[i][k] * L[j][k] for k in range(j)), ca.SX(0))) / L[j][j]
    cols = []
    for c in range(B.shape[1]):
        y = [None] * n
        for i in range(n):
            y[i] = (B[i, c] - sum((L[i][k] * y[k] for k in range(i)), ca.SX(0))) / L[i][i]
        x = [None] * n
        for i in reversed(range(n)):
            x[i] = (y[i] - sum((L[k][i] * x[k] for k in range(i + 1, n)), ca.SX(0))) / L[i][i]
        cols.append(ca.vertcat(*x))
    return ca.horzcat(*cols), pivot


def _inv3(A: ca.SX) -> tuple[ca.SX, ca.SX]:
    """The inverse of a 3x3 matrix by the adjugate, and its determinant."""
    c0, c1, c2 = ca.cross(A[:, 1], A[:, 2]), ca.cross(A[:, 2], A[:, 0]), ca.cross(A[:, 0], A[:, 1])
    det = ca.dot(A[:, 0], c0)
    return ca.vertcat(c0.T, c1.T, c2.T) / det, det


def _leg_eliminated_solve(M: ca.SX, f: ca.SX, J: ca.SX, rhs: ca.SX,
                          branches: list[list[int]]) -> tuple[ca.SX, ca.SX]:
    """The accelerations of M a = f + J^T lambda, J a = rhs, for the tripod's structure: each
    loop i (rows 3i..3i+2) ties leg branch i (three joints, block J_i) to the last branch, the
    node (block N_i); the mass matrix is block-diagonal over the branches.

    The leg's constraint gives a_i = J_i^-1 (rhs_i - N_i a_n) and its equations lambda_i; the
    node's equations are then the 6x6 symmetric positive definite system
    (M_n + sum G_i^T M_i G_i) a_n = f_n + sum G_i^T (M_i J_i^-1 rhs_i - f_i), G_i = J_i^-1 N_i,
    solved by Cholesky. Returns the accelerations and the smallest pivot (its Cholesky pivots and
    |det J_i|: a leg at its singularity or a degenerate mass matrix give <= 0).
    """
    *legs, node = branches
    if len(legs) * 3 != J.shape[0] or any(len(b) != 3 for b in legs):
        raise ValueError("the leg elimination needs one 3-joint leg branch per 3-row loop")
    S, c = M[node, node], f[node]
    pivot, parts = None, []
    for i, leg in enumerate(legs):
        rows = list(range(3 * i, 3 * i + 3))
        Ji_inv, det = _inv3(J[rows, leg])
        G = Ji_inv @ J[rows, node]
        Mi = M[leg, leg]
        w = Ji_inv @ rhs[rows]
        S += G.T @ Mi @ G
        c += G.T @ (Mi @ w - f[leg])
        parts.append((leg, w, G))
        pivot = ca.fabs(det) if pivot is None else ca.fmin(pivot, ca.fabs(det))
    an, p_node = _cholesky_solve(S, c)
    a = ca.SX.zeros(M.shape[0])
    a[node] = an
    for leg, w, G in parts:
        a[leg] = w - G @ an
    return a, ca.fmin(pivot, p_node)


# ------------------------------------------------------------------------------------------------
# the functions
# ------------------------------------------------------------------------------------------------
def _polar_state(q: ca.SX, v: ca.SX, lay: PlantLayout) -> tuple[ca.SX, ca.SX, tuple]:
    """(qp, vp) of the polar tree from the full model's (q, v): theta = atan2(x, z),
    rho = sqrt(x^2 + z^2) and their rates."""
    x, z, dx, dz = q[lay.x], q[lay.z], v[lay.x], v[lay.z]
    rho2 = x * x + z * z
    rho = ca.sqrt(rho2)
    n = len(lay.shared_polar) + 2
    qp, vp = ca.SX.zeros(n), ca.SX.zeros(n)
    for i_f, i_p in zip(lay.shared_full, lay.shared_polar, strict=True):
        qp[i_p], vp[i_p] = q[i_f], v[i_f]
    qp[lay.theta], qp[lay.rho] = ca.atan2(x, z), rho
    vp[lay.theta], vp[lay.rho] = (z * dx - x * dz) / rho2, (x * dx + z * dz) / rho
    return qp, vp, (rho2,)


def _efforts(q, v, u, targets, pl, lay: PlantLayout) -> ca.SX:
    """Rod forces F = r sat(u) - s dl/dt and servo torques of :class:`ServoModel` (6,)."""
    r, s, u_max = pl[0], pl[1], pl[2]
    stall, no_load, band = pl[6], pl[7], pl[8]
    out = []
    for k, i in enumerate(lay.rods_full):
        out.append(r * ca.fmin(ca.fmax(u[k], -u_max), u_max) - s * v[i])
    for k, i in enumerate(lay.servos_full):
        duty = ca.fmin(ca.fmax((targets[k] - q[i]) / band - pl[9 + k] * v[i], -1.0), 1.0)
        T = stall * (duty - v[i] / no_load)
        out.append(ca.fmin(ca.fmax(T, -stall), stall))
    return ca.vertcat(*out)


def _loop_rows(tree: SymbolicTree, q, v, p_tree, p_loops, loops) -> tuple[ca.SX, ca.SX, ca.SX]:
    """e (world p_pred - p_succ), J = de/dq and the drift d(J v)/dt at a = 0, stacked."""
    e = []
    for k, (j1, j2) in enumerate(loops):
        o1, o2 = p_loops[6 * k:6 * k + 3], p_loops[6 * k + 3:6 * k + 6]
        e.append(tree.frame_position(q, p_tree, j1, o1) - tree.frame_position(q, p_tree, j2, o2))
    e = ca.vertcat(*e)
    J = ca.jacobian(e, q)
    drift = ca.jacobian(J @ v, q) @ v
    return e, J, drift


def plant_accel_function(polar: pin.Model, lay: PlantLayout) -> ca.Function:
    """The CasADi function ``tripod_plant_accel`` (see the module docstring)."""
    tree = SymbolicTree(polar, nonzero_masks()["polar"])
    q, v = ca.SX.sym("q", lay.nq), ca.SX.sym("v", lay.nq)
    u, targets = ca.SX.sym("u", 3), ca.SX.sym("targets", 3)
    p_tree, p_loops = ca.SX.sym("p_tree", lay.n_tree), ca.SX.sym("p_loops", lay.n_loops)
    pl = ca.SX.sym("p_plant", lay.n_plant)
    eff = _efforts(q, v, u, targets, pl, lay)
    qp, vp, _ = _polar_state(q, v, lay)
    n = qp.shape[0]
    tau = ca.SX.zeros(n)
    for k, i in enumerate(lay.rods_polar):
        tau[i] = eff[k] - pl[3 + k] * vp[i]
    for k, i in enumerate(lay.servos_polar):
        tau[i] = eff[3 + k]
    # the tree's terms as functions of a symbolic polar state, called on the mapped state
    qs, vs, acc = ca.SX.sym("qp", n), ca.SX.sym("vp", n), ca.SX.sym("ap", n)
    M = ca.jacobian(tree.rnea(qs, ca.SX.zeros(n), acc, p_tree), acc)
    es, Js, drifts = _loop_rows(tree, qs, vs, p_tree, p_loops, lay.loops_polar)
    terms = ca.Function("terms", [qs, vs, p_tree, p_loops],
                        [M, tree.rnea(qs, vs, ca.SX.zeros(n), p_tree), es, Js, drifts])
    M, b, e, J, drift = terms(qp, vp, p_tree, p_loops)
    kp, kd = pl[12], pl[13]
    rhs = -drift - kd * (J @ vp) - kp * e
    ap, pivot = _leg_eliminated_solve(M, tau - b, J, rhs, tree.topology.branches())
    a = ca.SX.zeros(lay.nq)
    for i_f, i_p in zip(lay.shared_full, lay.shared_polar, strict=True):
        a[i_f] = ap[i_p]
    th, rho = qp[lay.theta], qp[lay.rho]
    dth, drho, ddth, ddrho = vp[lay.theta], vp[lay.rho], ap[lay.theta], ap[lay.rho]
    s, c = ca.sin(th), ca.cos(th)
    a[lay.x] = ddrho * s + 2.0 * drho * dth * c + rho * ddth * c - rho * dth * dth * s
    a[lay.z] = ddrho * c - 2.0 * drho * dth * s - rho * ddth * s - rho * dth * dth * c
    a[lay.gamma] = ddth - kd * (v[lay.gamma] - dth) - kp * (q[lay.gamma] - th)
    return ca.Function("tripod_plant_accel", [q, v, u, targets, p_tree, p_loops, pl],
                       [a, eff, pivot],
                       ["q", "v", "u", "targets", "p_tree", "p_loops", "p_plant"],
                       ["a", "efforts", "pivot"])


def residual_function(full: pin.Model, lay: PlantLayout) -> ca.Function:
    """The CasADi function ``tripod_residual``: the 9 loop rows and f10 on the full model."""
    tree = SymbolicTree(full, nonzero_masks()["full"])
    q = ca.SX.sym("q", lay.nq)
    p_tree, p_loops = ca.SX.sym("p_tree", lay.n_tree_full), ca.SX.sym("p_loops", lay.n_loops)
    e = []
    for k, (j1, j2) in enumerate(lay.loops_full):
        o1, o2 = p_loops[6 * k:6 * k + 3], p_loops[6 * k + 3:6 * k + 6]
        e.append(tree.frame_position(q, p_tree, j1, o1) - tree.frame_position(q, p_tree, j2, o2))
    jq, joint = lay.coupling
    pM = tree.frame_position(q, p_tree, joint, ca.DM.zeros(3))
    phi = ca.vertcat(*e, q[jq] - ca.atan2(pM[0], pM[2]))
    return ca.Function("tripod_residual", [q, p_tree, p_loops], [phi],
                       ["q", "p_tree", "p_loops"], ["phi"])


def _solve3(A: ca.SX, b: ca.SX) -> ca.SX:
    """x = A^-1 b for a 3x3 A, by the adjugate (Cramer's rule)."""
    c0 = ca.cross(A[:, 1], A[:, 2])
    c1 = ca.cross(A[:, 2], A[:, 0])
    c2 = ca.cross(A[:, 0], A[:, 1])
    det = ca.dot(A[:, 0], c0)
    return ca.vertcat(ca.dot(c0, b), ca.dot(c1, b), ca.dot(c2, b)) / det


def reduced_id_function(reduced: pin.Model, lay: ReducedLayout) -> ca.Function:
    """The CasADi function ``tripod_reduced_id``: the rod forces (3, N) of the reduced model's
    inverse dynamics, [S^T J^T] [F; lambda] = rnea(q, v, a) + D v, for a consistent (q, v, a).

    Each loop i ties leg i's branch (its three joints, Jacobian block J_i, 3x3, invertible off
    the leg's singularity) to the node's branch (block N_i). Leg i's rows give
    lambda_i = J_i^-T (tau_i - e F_i) (e: the rod's row), and the node's rows
    sum_i N_i^T lambda_i = tau_node leave the 3x3 system W F = c with W_:i = N_i^T J_i^-T e.
    """
    tree = SymbolicTree(reduced, nonzero_masks()["reduced"])
    branches = tree.topology.branches()
    n = reduced.nq
    q, v, a = ca.SX.sym("q", n), ca.SX.sym("v", n), ca.SX.sym("a", n)
    p_tree, p_loops = ca.SX.sym("p_tree", tree.n_params), ca.SX.sym("p_loops", lay.n_loops)
    xi = ca.SX.sym("xi", 3)
    tau = tree.rnea(q, v, a, p_tree)
    for k, i in enumerate(lay.rods):
        tau[i] += xi[k] * v[i]
    node = branches[-1]
    W, c = [], ca.SX.zeros(len(node))
    for k, (j1, j2) in enumerate(lay.loops):
        o1, o2 = p_loops[6 * k:6 * k + 3], p_loops[6 * k + 3:6 * k + 6]
        e = tree.frame_position(q, p_tree, j1, o1) - tree.frame_position(q, p_tree, j2, o2)
        leg = branches[k]
        Jl, Jn = ca.jacobian(e, q[leg]), ca.jacobian(e, q[node])
        row = ca.DM.zeros(3)
        row[leg.index(lay.rods[k])] = 1.0
        W.append(Jn.T @ _solve3(Jl.T, row))
        c += Jn.T @ _solve3(Jl.T, tau[leg])
    F = _solve3(ca.horzcat(*W), c - tau[node])
    return ca.Function("tripod_reduced_id", [q, v, a, p_tree, p_loops, xi], [F],
                       ["q", "v", "a", "p_tree", "p_loops", "xi"], ["F"])


#: Names of the controller constants, in the order of the ``p_ctrl`` input.
CONTROLLER_CONSTANTS = ("OA", "OB", "b1", "b2", "h", "r", "s", "c")


def _leg_state(p: ca.SX, dp: ca.SX, ddp: ca.SX, base: list[ca.SX]) -> list[tuple]:
    """Per leg (l, dl, ddl, delta, ddelta, dddelta, phi, dphi, ddphi) of a motion of M: the
    formulas of :func:`tripod.model.kinematics.leg_state`."""
    out = []
    for P in base:
        d = p - P
        l = ca.norm_2(d)
        u = d / l
        dl = ca.dot(u, dp)
        ddl = ca.dot(u, ddp) + (ca.dot(dp, dp) - dl * dl) / l
        du = (dp - dl * u) / l
        ddu = (ddp - ddl * u - 2.0 * dl * du) / l
        delta, phi = ca.asin(u[0]), ca.atan2(-u[1], u[2])
        cd = ca.cos(delta)
        dd = du[0] / cd
        ddd = (ddu[0] + ca.sin(delta) * dd * dd) / cd
        nn = u[1] ** 2 + u[2] ** 2
        num = u[1] * du[2] - du[1] * u[2]
        dnum = u[1] * ddu[2] - ddu[1] * u[2]
        dn = 2.0 * (u[1] * du[1] + u[2] * du[2])
        out.append((l, dl, ddl, delta, dd, ddd, phi, num / nn, dnum / nn - num * dn / nn**2))
    return out


def compensating_function(reduced: pin.Model, lay: ReducedLayout) -> ca.Function:
    """The CasADi function ``tripod_compensating``: the voltages (21) of the compensating law
    (19)-(20) with the reduced model, as :class:`tripod.control.CompensatingController` computes
    them (``servo_feedforward="none"``), from the measured lengths and rates and the programmed
    rows of the period (grid and mid-period: l, dl, ddl of each leg).

    Steps: (20) at the period's start; with the hold compensation (``h`` = T/2 > 0) the
    measurement predicted at mid-period with the acceleration c ddl_cmd + (1 - c) ddl_pr
    (``c`` = 1: ``"commanded"``, 0: ``"programmed"``, :func:`tripod.control.compensating.held_law`)
    and (20) again on the mid-period programme; M by the
    three spheres, dM/dt and d2M/dt2 by the inverse maps; the legs' angles and rates; the reduced
    inverse dynamics (``tripod_reduced_id``); u = (F + s dl) / r. ``ok`` is 0 where the
    predicted lengths have no pose below the base or dl/dp is singular (|det| <= 1e-9).
    """
    l, dl = ca.SX.sym("l", 3), ca.SX.sym("dl", 3)
    grid, mid = ca.SX.sym("grid", 9), ca.SX.sym("mid", 9)
    pc = ca.SX.sym("p_ctrl", len(CONTROLLER_CONSTANTS))
    OA, OB, b1, b2, h, r, s, c = (pc[k] for k in range(len(CONTROLLER_CONSTANTS)))
    tree = SymbolicTree(reduced, nonzero_masks()["reduced"])
    p_tree, p_loops = ca.SX.sym("p_tree", tree.n_params), ca.SX.sym("p_loops", lay.n_loops)
    xi = ca.SX.sym("xi", 3)
    ddl0 = grid[6:9] + b1 * (grid[3:6] - dl) + b2 * (grid[0:3] - l)
    acc = c * ddl0 + (1.0 - c) * grid[6:9]
    lh = l + h * dl + 0.5 * h * h * acc
    dlh = dl + h * acc
    ddl = mid[6:9] + b1 * (mid[3:6] - dlh) + b2 * (mid[0:3] - lh)
    x = (lh[2] ** 2 - lh[1] ** 2) / (4.0 * OB)
    y = (OA**2 - OB**2 + 2.0 * OB * x - lh[0] ** 2 + lh[1] ** 2) / (2.0 * OA)
    rad = lh[1] ** 2 - (x - OB) ** 2 - y**2
    p = ca.vertcat(x, y, ca.sqrt(ca.fmax(rad, 1e-12)))
    base = [ca.vertcat(0, OA, 0), ca.vertcat(OB, 0, 0), ca.vertcat(-OB, 0, 0)]
    U = ca.vertcat(*[((p - P) / ca.norm_2(p - P)).T for P in base])
    dp = _solve3(U, dlh)
    hv = ca.vertcat(*[(ca.dot(dp, dp) - ca.dot(U[i, :].T, dp) ** 2) / ca.norm_2(p - base[i])
                      for i in range(3)])
    ddp = _solve3(U, ddl - hv)
    legs = _leg_state(p, dp, ddp, base)
    names = [reduced.names[j] for j in range(1, reduced.njoints)]
    q, v, a = ca.SX.zeros(lay.nq), ca.SX.zeros(lay.nq), ca.SX.zeros(lay.nq)
    for i, (li, dli, ddli, de, dde, ddde, ph, dph, ddph) in enumerate(legs, start=1):
        for name, (x0, x1, x2) in ((f"leg{i}_delta", (de, dde, ddde)),
                                   (f"leg{i}_phi", (ph, dph, ddph)),
                                   (f"leg{i}_prismatic", (li, dli, ddli))):
            j = names.index(name)
            q[j], v[j], a[j] = x0, x1, x2
    for k, name in enumerate(("node_x", "node_y", "node_z")):
        j = names.index(name)
        q[j], v[j], a[j] = p[k], dp[k], ddp[k]
    F = reduced_id_function(reduced, lay)(q, v, a, p_tree, p_loops, xi)
    u = (F + s * dlh) / r
    ok = ca.logic_and(rad > 0.0, ca.fabs(ca.det(U)) > 1e-9)
    return ca.Function("tripod_compensating", [l, dl, grid, mid, pc, p_tree, p_loops, xi],
                       [u, ok], ["l", "dl", "grid", "mid", "p_ctrl", "p_tree", "p_loops", "xi"],
                       ["u", "ok"])


def _header(lay: PlantLayout) -> str:
    """``tripod_layout.h``: the index maps and input sizes the hand-written C reads."""
    lines = [f"/* {_GENERATED_BY} */", "#ifndef TRIPOD_LAYOUT_H", "#define TRIPOD_LAYOUT_H",
             f"#define TRIPOD_NQ {lay.nq}", f"#define TRIPOD_N_TREE {lay.n_tree}",
             f"#define TRIPOD_N_TREE_FULL {lay.n_tree_full}",
             f"#define TRIPOD_N_LOOPS {lay.n_loops}", f"#define TRIPOD_N_PLANT {lay.n_plant}",
             f"#define TRIPOD_N_LIMITS {len(LIMITS)}", "#define TRIPOD_N_RESIDUAL 10"]
    red = reduced_layout()
    lines += [f"#define TRIPOD_NQ_REDUCED {red.nq}", f"#define TRIPOD_N_TREE_REDUCED {red.n_tree}"]
    lines += [f"#define TRIPOD_N_CTRL {len(CONTROLLER_CONSTANTS)}"]
    lines += [f"#define TRIPOD_X {lay.x}", f"#define TRIPOD_Z {lay.z}"]
    lines += [f"#define TRIPOD_ROD{k} {i}" for k, i in enumerate(lay.rods_full)]
    lines += [f"#define TRIPOD_SERVO{k} {i}" for k, i in enumerate(lay.servos_full)]
    lines += [f"#define TRIPOD_P_{name.upper()} {k}" for k, name in enumerate(PLANT_CONSTANTS)]
    lines += [f"#define TRIPOD_LIM_{name.upper()} {k}" for k, name in enumerate(LIMITS)]
    lines += ["#endif", ""]
    return "\n".join(lines)


_GENERATED_BY = ("Generated by `python -m tripod.model.codegen` from the tripod's Pinocchio "
                 "models; do not edit by hand.")


def generate(write: bool = False) -> dict[Path, str]:
    """The generated sources, ``{path: text}`` (written to ``tripod/model/_csrc`` with
    ``write``). The C file records the CasADi version that wrote it."""
    polar_c, full_c = reference_chains()
    lay = layout()
    cg = ca.CodeGenerator("tripod_gen.c", {"with_header": False, "casadi_real": "double",
                                           "casadi_int": "long long", "verbose": False})
    cg.add(plant_accel_function(polar_c.model, lay))
    cg.add(residual_function(full_c.model, lay))
    cg.add(reduced_id_function(reduced_model(), reduced_layout()))
    cg.add(compensating_function(reduced_model(), reduced_layout()))
    out = {GENERATED_C: f"/* {_GENERATED_BY} CasADi {ca.__version__}. */\n" + cg.dump(),
           GENERATED_H: _header(lay)}
    if write:
        for path, text in out.items():
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true",
                        help="exit 1 if the committed file differs from a fresh generation")
    parser.add_argument("--stats", action="store_true",
                        help="print the instruction count of each generated function")
    args = parser.parse_args(argv)
    if args.stats:
        polar_c, full_c = reference_chains()
        for f in (plant_accel_function(polar_c.model, layout()),
                  residual_function(full_c.model, layout()),
                  reduced_id_function(reduced_model(), reduced_layout()),
                  compensating_function(reduced_model(), reduced_layout())):
            print(f"{f.name()}: {f.n_instructions()} instructions, {f.sz_w()} work doubles")
        return 0
    if args.check:
        stale = [p for p, text in generate().items() if not p.is_file() or p.read_text() != text]
        for p in stale:
            print(f"{p}: STALE (rerun python -m tripod.model.codegen)")
        if not stale:
            print("tripod/model/_csrc: up to date")
        return 1 if stale else 0
    for p in generate(write=True):
        print(f"wrote {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
