"""The checks of (8)-(18) against Pinocchio: left-hand sides, forces, torques, constraint
forces, the gripper equations and Cramer's rule (a part of :data:`tripod.paper.checks.CHECKS`;
see :mod:`tripod.paper.checks` for what a check measures).

Re-exported by :mod:`tripod.paper.checks`, whose table runs them; tested through it
(``tests/paper/test_paper_dynamics.py``, ``tests/paper/test_checks.py``).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from tripod.paper import rigid_body
from tripod.paper._index import DEL, PHI, G, L, X, Y, Z
from tripod.paper.checks_geometry import _tag
from tripod.paper.dynamics import actuator_forces, equation_lhs, held_gripper_equations
from tripod.paper.evidence_context import EvidenceContext, MaxErrors


def check_equation_lhs(ctx: EvidenceContext) -> dict[str, float]:
    """The rows (8)-(12), (14) against Pinocchio's rnea plus the rod friction on l_i."""
    red = ctx.reduced
    data = red.model.createData()
    err = MaxErrors()
    for s in ctx.samples:
        tau = red.to_paper(pin.rnea(red.model, data, s.qr, s.vr, s.ar))
        tau[L] += ctx.params.xi * s.w[L]
        for pr in (True, False):
            lhs = equation_lhs(ctx.params, s.x, s.w, s.acc, printed=pr)
            for eq, sl in (("(8)", DEL), ("(9)", PHI), ("(10)", X), ("(11)", Y), ("(12)", Z),
                           ("(14)", L)):
                err.add(f"{eq} {_tag(pr)}", s.where, lhs[sl] - tau[sl])
    return err


def check_forces_reduced(ctx: EvidenceContext) -> dict[str, float]:
    """F_1..3 of (16)-(18) against the reduced model, and the printed error without its
    friction-term part."""
    err = MaxErrors()
    for pr in (True, False):
        for s, r, idr in zip(ctx.samples, ctx.routes[(pr, "reduced")], ctx.reduced_dynamics,
                             strict=True):
            for i in range(3):
                err.add(f"F{i + 1} {_tag(pr)}", s.where, r.F[i] - idr.F[i])
            if not pr:
                err.add("F corrected", s.where, r.F - idr.F)
            if pr:
                # the part of the printed error that is not the friction terms of (16)-(18):
                # the missing l_i' of (8), (9) (and (11)) acting through lambda
                fric = ctx.params.xi * s.w[L] * np.array([-2.0, 0.0, -1.0])
                err.add("F printed non-friction", s.where, r.F - idr.F - fric)
    return err


def check_force_formulas(ctx: EvidenceContext) -> dict[str, float]:
    """Each of (16)-(18) on its own: the printed formula with the exact state and the multipliers
    of the corrected route (which reproduce Pinocchio's J^T lambda) against the reduced model."""
    err = MaxErrors()
    for s, r, idr in zip(ctx.samples, ctx.routes[(False, "reduced")], ctx.reduced_dynamics,
                         strict=True):
        F = actuator_forces(ctx.params, s.x, s.w, s.acc, r.lambda_, printed=True)
        for i in range(3):
            err.add(f"F{i + 1} formula printed", s.where, F[i] - idr.F[i])
    return err


def check_forces_full(ctx: EvidenceContext) -> dict[str, float]:
    """F of the full route against the full model; the reduced corrected route against the full
    model (the paper's simplification lambda_10 = 0)."""
    err = MaxErrors()
    for pr in (True, False):
        for s, rf, idf in zip(ctx.samples, ctx.routes[(pr, "full")], ctx.full_dynamics,
                              strict=True):
            err.add(f"F full {_tag(pr)}", s.where, rf.F - idf.F)
    for s, r, idf in zip(ctx.samples, ctx.routes[(False, "reduced")], ctx.full_dynamics,
                         strict=True):
        err.add("simplification", s.where, r.F - idf.F)
    return err


def check_constraint_forces(ctx: EvidenceContext) -> dict[str, float]:
    """J_f^T lambda of the route against Pinocchio's J^T lambda (reduced: its 12 coordinates;
    full: all 16)."""
    red, full = ctx.reduced, ctx.full
    present = red.coords.present
    err = MaxErrors()
    for pr in (True, False):
        for k, s in enumerate(ctx.samples):
            gcf = red.to_paper(ctx.reduced_dynamics[k].generalized_constraint_force)
            gcf_f = full.to_paper(ctx.full_dynamics[k].generalized_constraint_force)
            r, rf = ctx.routes[(pr, "reduced")][k], ctx.routes[(pr, "full")][k]
            err.add(f"gcf reduced {_tag(pr)}", s.where,
                    (r.generalized_constraint_force - gcf)[present])
            err.add(f"gcf full {_tag(pr)}", s.where, rf.generalized_constraint_force - gcf_f)
    return err


def check_servo_torques(ctx: EvidenceContext) -> dict[str, float]:
    """(13): T_psi, T_alpha, T_beta of the full route against the full model."""
    err = MaxErrors()
    for pr in (True, False):
        for s, rf, idf in zip(ctx.samples, ctx.routes[(pr, "full")], ctx.full_dynamics,
                              strict=True):
            for j, name in enumerate(("T_psi", "T_alpha", "T_beta")):
                err.add(f"{name} {_tag(pr)}", s.where, rf.servo_torques[j] - idf.servo_torques[j])
    return err


_GRIPPER_NAMES = ("lambda_10", "T_psi", "T_alpha", "T_beta")


def check_gripper_equations(ctx: EvidenceContext) -> dict[str, float]:
    """(13) in both joint orders, gripper held (:attr:`EvidenceContext.gripper_samples`):
    lambda_10 and the servo torques as printed and corrected against the rigid-body Lagrange
    equations of the paper's order (:func:`tripod.paper.rigid_body.gripper_generalized_forces`)
    and against Pinocchio's full model (the project's order); the rigid body of the project's
    order against Pinocchio validates the rigid body."""
    err = MaxErrors()
    idx = {id(s): k for k, s in enumerate(ctx.samples)}
    for s in ctx.gripper_samples:
        idf = ctx.full_dynamics[idx[id(s)]]
        pin_q = np.concatenate([[ctx.full.to_paper(idf.generalized_constraint_force)[G]],
                                idf.servo_torques])
        ref = {order: rigid_body.gripper_generalized_forces(ctx.params, s.x, s.w, s.acc,
                                                            order=order)
               for order in rigid_body.ORDERS}
        printed = held_gripper_equations(ctx.params, s.x, s.w, s.acc, printed=True)
        err.add("rigid body, project order", s.where, ref["project"] - pin_q)
        err.add("lambda_10 printed, project order", s.where, printed[0] - pin_q[0])
        err.add("lambda_10 corrected, project order", s.where,
                held_gripper_equations(ctx.params, s.x, s.w, s.acc, printed=False)[0] - pin_q[0])
        corrected = held_gripper_equations(ctx.params, s.x, s.w, s.acc, printed=False,
                                           order="paper")
        for j, name in enumerate(_GRIPPER_NAMES):
            err.add(f"{name} printed, paper order", s.where, printed[j] - ref["paper"][j])
            err.add(f"{name} corrected, paper order", s.where, corrected[j] - ref["paper"][j])
    return err


def check_cramer(ctx: EvidenceContext) -> dict[str, float]:
    """(15): Cramer's rule and LU against the exact rational solution, normwise relative."""
    err = MaxErrors()
    for s, (lu, cr) in zip(ctx.samples, ctx.solver_errors, strict=True):
        err.add("(15) LU", s.where, lu)
        err.add("(15) Cramer", s.where, cr)
    return err


def check_peaks(ctx: EvidenceContext) -> dict[str, float]:
    """The peak |F| of the reduced model and |T_psi| of the full model (not errors)."""
    err = MaxErrors()
    for s, idr, idf in zip(ctx.samples, ctx.reduced_dynamics, ctx.full_dynamics, strict=True):
        err.add("peak F", s.where, idr.F)
        err.add("peak T_psi", s.where, idf.servo_torques[0])
    return err
