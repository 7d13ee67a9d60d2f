"""The paper's formulas against the Pinocchio model and the rigid body of either joint order
(:mod:`tripod.paper.rigid_body`): the evidence of ``docs/errata.md`` as a table of small checks.

Each check of :data:`CHECKS` takes the shared samples (an
:class:`~tripod.paper.evidence_context.EvidenceContext`) and returns its measured numbers: a dict
``"<quantity>|<where>"`` -> the largest absolute error (SI units), ``where`` being ``"move"``
(the packaging move) or ``"rand"`` (the random states). :func:`run_checks` runs some or all of
them, :func:`tripod.paper.errata_table.rows` turns their errors into the rows of the errata
table, and :func:`evidence` assembles everything that ``python -m tripod.paper --report`` prints.
The tests (``tests/paper/``) run the checks they assert on one shared context instead of the
whole evidence.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from typing import Any

import numpy as np
import pinocchio as pin

from tripod.paper import rigid_body
from tripod.paper._index import AL, BE, DEL, PHI, PSI, G, L, X, Y, Z
from tripod.paper.control import commanded_accelerations, packaging_path, voltages
from tripod.paper.cramer import cramer_study
from tripod.paper.dynamics import actuator_forces, equation_lhs, held_gripper_equations, multiplier_matrix
from tripod.paper.energy import kinetic_energy, mass_matrix, potential_energy, reduced_inertias
from tripod.paper.errata_table import rows
from tripod.paper.evidence_context import (
    ACCELERATION_RANGE,
    GRIPPER_ANGLE_RANGE,
    GRIPPER_RATE_RANGE,
    VELOCITY_RANGE,
    EvidenceContext,
    MaxErrors,
)
from tripod.paper.geometry import (
    constraint_jacobian,
    constraints,
    constructive_angle,
    direction_cosines,
    leg_lengths,
    printed_phi_bound,
    programmed_angle_arguments,
    programmed_angles,
)
from tripod.paper.verdicts import verdict_rows
from tripod.parameters import Parameters

__all__ = [
    "BETA_TERMS",
    "CHECKS",
    "FD_STEP",
    "TIME_STEP",
    "check_kinematic_state",
    "check_direction_cosines",
    "check_leg_lengths",
    "check_constructive_angle",
    "check_constraints",
    "check_constraint_jacobian",
    "check_multiplier_matrix",
    "check_programmed_angles",
    "check_phi_arguments",
    "check_equation_lhs",
    "check_forces_reduced",
    "check_force_formulas",
    "check_forces_full",
    "check_constraint_forces",
    "check_servo_torques",
    "check_gripper_equations",
    "check_cramer",
    "check_peaks",
    "check_energies",
    "check_mass_matrix",
    "check_joint_order",
    "check_beta_dependence",
    "check_packaging_path",
    "check_time_law",
    "check_compensating_law",
    "check_voltages",
    "evidence",
    "move_numerics",
    "quoted_numbers",
    "peaks",
    "phi_finite",
    "run_checks",
    "voltage_checks",
]

#: Step of the central differences of the Jacobian check (4) J, in the paper's coordinates.
FD_STEP = 1e-6


def _tag(printed: bool) -> str:
    return "printed" if printed else "corrected"


# ----------------------------------------------------------------------------------------------
# (1)-(5) and the programmed angles
# ----------------------------------------------------------------------------------------------
def check_kinematic_state(ctx: EvidenceContext) -> dict[str, float]:
    """The paper's kinematic chain against Pinocchio's ``state_from_point`` (q, v and a)."""
    err = MaxErrors()
    for s in ctx.samples:
        err.add("kinematic state", s.where,
                np.concatenate([s.paper.q - s.x, s.paper.v - s.w, s.paper.a - s.acc]))
    return err


def check_direction_cosines(ctx: EvidenceContext) -> dict[str, float]:
    """(1) against the transposed rotation of Pinocchio's leg joints."""
    model = ctx.full.model
    data = model.createData()
    joints = [model.getJointId(f"leg{i + 1}_delta") for i in range(3)]
    err = MaxErrors()
    for s in ctx.samples:
        pin.forwardKinematics(model, data, s.qf)
        for i in range(3):
            err.add("(1)", s.where,
                    direction_cosines(s.x[i], s.x[3 + i]) - data.oMi[joints[i]].rotation.T)
    return err


def check_leg_lengths(ctx: EvidenceContext) -> dict[str, float]:
    """(2) against the reduced model's leg lengths."""
    err = MaxErrors()
    for s in ctx.samples:
        err.add("(2)", s.where, leg_lengths(ctx.params, s.p) - ctx.reduced.lengths(s.qr))
    return err


def check_constructive_angle(ctx: EvidenceContext) -> dict[str, float]:
    """(3) against the full model's gamma."""
    err = MaxErrors()
    for s in ctx.samples:
        err.add("(3)", s.where, constructive_angle(s.p) - ctx.full.to_paper(s.qf)[G])
    return err


def check_constraints(ctx: EvidenceContext) -> dict[str, float]:
    """f_1..f_10 of (4) at the full model's poses."""
    err = MaxErrors()
    for s in ctx.samples:
        err.add("(4) f", s.where, constraints(ctx.params, ctx.full.to_paper(s.qf)))
    return err


def check_constraint_jacobian(ctx: EvidenceContext) -> dict[str, float]:
    """The analytic Jacobian of (4) against central differences (step :data:`FD_STEP`)."""
    h = FD_STEP
    err = MaxErrors()
    for s in ctx.samples:
        fd = np.column_stack([(constraints(ctx.params, s.x + h * e)
                               - constraints(ctx.params, s.x - h * e)) / (2 * h)
                              for e in np.eye(16)])
        err.add("(4) J", s.where, constraint_jacobian(ctx.params, s.x) - fd)
    return err


def check_multiplier_matrix(ctx: EvidenceContext) -> dict[str, float]:
    """(5): the printed b_1..b_16 coefficients against the transposed Jacobian of (4)."""
    err = MaxErrors()
    for s in ctx.samples:
        err.add("(5)", s.where, multiplier_matrix(ctx.params, s.x)
                - constraint_jacobian(ctx.params, s.x).T)
    return err


def check_programmed_angles(ctx: EvidenceContext) -> dict[str, float]:
    """The programmed delta_i, phi_i against Pinocchio's IK; the printed delta_i's sign and their
    effect on (4)."""
    err = MaxErrors()
    for s in ctx.samples:
        for pr in (True, False):
            ang = programmed_angles(ctx.params, s.x[L], printed=pr)
            err.add(f"delta {_tag(pr)}", s.where, ang[:3] - s.x[:3])
            if not pr:
                err.add("phi corrected", s.where, ang[3:] - s.x[3:6])
        printed_delta = programmed_angles(ctx.params, s.x[L], printed=True)[:3]
        err.add("delta sign", s.where, printed_delta + s.x[:3])
        xd = s.x.copy()
        xd[:3] = printed_delta
        err.add("delta in (4)", s.where, constraints(ctx.params, xd))
    return err


def check_phi_arguments(ctx: EvidenceContext) -> dict[str, float]:
    """The printed phi_1, phi_2: by how much the arcsin argument exceeds 1 in magnitude, the
    smallest excess over the samples (> 0: undefined at every sample)."""
    out: dict[str, float] = {}
    for s in ctx.samples:
        args = programmed_angle_arguments(ctx.params, s.x[L], printed=True)[3:5]
        excess = float(np.min(np.abs(args))) - 1.0
        k = f"phi printed excess|{s.where}"
        out[k] = min(out.get(k, math.inf), excess)
    return out


# ----------------------------------------------------------------------------------------------
# (8)-(18): left-hand sides, forces, torques, constraint forces
# ----------------------------------------------------------------------------------------------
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


# ----------------------------------------------------------------------------------------------
# (6), the reduced inertias, the potential energy
# ----------------------------------------------------------------------------------------------
def check_energies(ctx: EvidenceContext) -> dict[str, float]:
    """(6) and P against the full model's energies (absolute and relative)."""
    err = MaxErrors()
    for q, v, x, w in ctx.energy_states:
        T, V = ctx.full.energy(q, v)
        for pr in (True, False):
            Tp = kinetic_energy(ctx.params, x, w, printed=pr)
            err.add(f"(6) {_tag(pr)}", "rand", Tp - T)
            err.add(f"(6) rel {_tag(pr)}", "rand", (Tp - T) / T)
            err.add(f"P {_tag(pr)}", "rand", potential_energy(ctx.params, x, printed=pr) - V)
    return err


#: The mass-matrix entries of the three link-7/payload coefficients of (6) that are wrong in
#: every joint order: (gamma, gamma), (gamma, psi), (gamma, alpha) and their transposes.
BETA_TERMS = np.zeros((16, 16), dtype=bool)
BETA_TERMS[G, [G, PSI, AL]] = BETA_TERMS[[G, PSI, AL], G] = True


def check_mass_matrix(ctx: EvidenceContext) -> dict[str, float]:
    """The mass matrix of (6) and the reduced inertias against Pinocchio's mass matrix (the
    project's order); the printed entries split into the three link-7/payload coefficients
    (:data:`BETA_TERMS`) and the rest."""
    err = MaxErrors()
    for (_, _, x, _), Mpin in zip(ctx.energy_states, ctx.pinocchio_mass_matrices, strict=True):
        for pr in (True, False):
            dM = mass_matrix(ctx.params, x, printed=pr) - Mpin
            err.add(f"M {_tag(pr)}", "rand", dM)
            if pr:
                err.add("(6) project other", "rand", dM[~BETA_TERMS])
                err.add("(6) project beta", "rand", dM[BETA_TERMS])
            ri = reduced_inertias(ctx.params, x, printed=pr)
            for name, i in (("I_gamma", G), ("I_alpha", AL), ("I_psi", PSI), ("I_beta", BE)):
                err.add(f"{name} {_tag(pr)}", "rand", ri[name] - Mpin[i, i])
    return err


def check_joint_order(ctx: EvidenceContext) -> dict[str, float]:
    """The printed (6), its reduced inertias and P against the rigid-body model in the paper's
    joint order (:mod:`tripod.paper.rigid_body`, anisotropic inertias, random gripper angles):
    the three link-7/payload coefficients, all other entries, and beta = 0; and
    :func:`tripod.paper.energy.kinetic_energy_paper_order` (corrected) against the same."""
    err = MaxErrors()
    for ig, x, _ in ctx.anisotropic_states:
        Mref = rigid_body.mass_matrix(ctx.params, x, order="paper", inertias=ig)
        dM = mass_matrix(ctx.params, x, printed=True, inertias=ig) - Mref
        err.add("(6) order other", "rand", dM[~BETA_TERMS])
        err.add("(6) order beta", "rand", dM[BETA_TERMS])
        err.add("(6) order corrected", "rand", mass_matrix(
            ctx.params, x, printed=False, convention="paper-order", inertias=ig) - Mref)
        ri = reduced_inertias(ctx.params, x, printed=True, inertias=ig)
        for name, i in (("I_gamma", G), ("I_alpha", AL), ("I_psi", PSI), ("I_beta", BE)):
            err.add(f"{name} order", "rand", ri[name] - Mref[i, i])
        x0 = x.copy()
        x0[BE] = 0.0
        err.add("(6) order beta=0", "rand", mass_matrix(ctx.params, x0, printed=True, inertias=ig)
                - rigid_body.mass_matrix(ctx.params, x0, order="paper", inertias=ig))
        err.add("P order", "rand", potential_energy(ctx.params, x, printed=True)
                - rigid_body.potential_energy(ctx.params, x, order="paper"))
    return err


def check_beta_dependence(ctx: EvidenceContext) -> dict[str, float]:
    """dT/dbeta of (6), printed and corrected, by central differences (step 1e-6): it must be 0
    with the isotropic link 7 and payload."""
    hb = 1e-6
    e = np.zeros(16)
    e[BE] = hb
    err = MaxErrors()
    for _, x, v in ctx.anisotropic_states:
        for pr in (True, False):
            err.add(f"(6) dT/dbeta {_tag(pr)}", "rand",
                    (kinetic_energy(ctx.params, x + e, v, printed=pr)
                     - kinetic_energy(ctx.params, x - e, v, printed=pr)) / (2 * hb))
    return err


# ----------------------------------------------------------------------------------------------
# (7), (19)-(21)
# ----------------------------------------------------------------------------------------------
def check_packaging_path(ctx: EvidenceContext) -> dict[str, float]:
    """(7) against the project's :class:`tripod.trajectories.PackagingParabola`."""
    P7, dP7, ddP7 = packaging_path(ctx.params, ctx.t)
    err = MaxErrors()
    for k, s in enumerate(ctx.move_samples):
        err.add("(7)", "move", np.concatenate([P7[k] - s.p, dP7[k] - s.dp, ddP7[k] - s.ddp]))
    return err


#: Time step of the central differences of the time-law check (7), s: the second difference's
#: cancellation eps |p| / h^2 ~ 2e-8 m/s^2 dominates its truncation h^2 |d^4 p/dt^4| / 12 ~ 1e-9.
TIME_STEP = 1e-4


def check_time_law(ctx: EvidenceContext) -> dict[str, float]:
    """(7) against what defines it, independently of any other reading of it: the paper's end
    points of M at t = 0 and t = tau (``Parameters`` x0, y0, z0, xk, zk, source ``paper``), rest
    and zero acceleration at both ends, and its stated derivatives against central differences
    of its positions (step :data:`TIME_STEP`)."""
    p = ctx.params
    P, dP, ddP = packaging_path(p, [0.0, p.tau])
    err = MaxErrors()
    err.add("(7) boundary", "move", np.concatenate([P[0] - [p.x0, p.y0, p.z0],
                                                    P[1] - [p.xk, p.y0, p.zk]]))
    err.add("(7) end rates", "move", np.concatenate([dP.ravel(), ddP.ravel()]))
    h = TIME_STEP
    t = ctx.t[1:-1]
    Pt, dPt, ddPt = packaging_path(p, t)
    Pp, Pm = packaging_path(p, t + h)[0], packaging_path(p, t - h)[0]
    err.add("(7) derivatives", "move", np.concatenate([((Pp - Pm) / (2 * h) - dPt).ravel(),
                                                       ((Pp - 2 * Pt + Pm) / h**2 - ddPt).ravel()]))
    return err


def check_compensating_law(ctx: EvidenceContext) -> dict[str, float]:
    """(19)-(20): a 1 mm deviation under (20) on a perfect plant (RK4, 0.1 ms, 0.5 s) against the
    solution (1 + w t) e^(-w t) of (19)."""
    params = ctx.params
    dt = 1e-4
    tt = np.arange(0.0, 0.5 + dt / 2, dt)

    def rhs(yy):  # perfect plant l'' = (20) with l_pr = 0, deviation = -l
        return np.array([yy[1], commanded_accelerations(params, 0.0, 0.0, 0.0, yy[0], yy[1])])

    y = np.array([-1e-3, 0.0])
    dev = []
    for _ in tt:
        dev.append(-y[0])
        k1 = rhs(y)
        k2 = rhs(y + dt / 2 * k1)
        k3 = rhs(y + dt / 2 * k2)
        k4 = rhs(y + dt * k3)
        y = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    w0 = math.sqrt(params.b2)
    err = MaxErrors()
    err.add("(19)-(20)", "move", np.array(dev) - 1e-3 * (1 + w0 * tt) * np.exp(-w0 * tt))
    return err


def _pinocchio_voltages(ctx: EvidenceContext) -> np.ndarray:
    """(21) with the reduced model's forces and rod speeds along the move, (N, 3) V."""
    md = ctx.move_dynamics
    return voltages(ctx.params, md.F, md.ldot)


def check_voltages(ctx: EvidenceContext) -> dict[str, float]:
    """(21) of the paper's route along the move against (21) with Pinocchio's forces."""
    u_pin = _pinocchio_voltages(ctx)
    err = MaxErrors()
    for pr in (True, False):
        err.add(f"(21) {_tag(pr)}", "move", ctx.paper_moves[pr]["u"] - u_pin)
    return err


#: The checks, by name: each takes an :class:`EvidenceContext` and returns
#: ``{"<quantity>|<where>": largest absolute error}`` (SI units).
CHECKS: dict[str, Callable[[EvidenceContext], dict[str, float]]] = {
    "kinematic_state": check_kinematic_state,
    "direction_cosines": check_direction_cosines,
    "leg_lengths": check_leg_lengths,
    "constructive_angle": check_constructive_angle,
    "constraints": check_constraints,
    "constraint_jacobian": check_constraint_jacobian,
    "multiplier_matrix": check_multiplier_matrix,
    "programmed_angles": check_programmed_angles,
    "phi_arguments": check_phi_arguments,
    "equation_lhs": check_equation_lhs,
    "forces_reduced": check_forces_reduced,
    "force_formulas": check_force_formulas,
    "forces_full": check_forces_full,
    "constraint_forces": check_constraint_forces,
    "servo_torques": check_servo_torques,
    "gripper_equations": check_gripper_equations,
    "cramer": check_cramer,
    "peaks": check_peaks,
    "energies": check_energies,
    "mass_matrix": check_mass_matrix,
    "joint_order": check_joint_order,
    "beta_dependence": check_beta_dependence,
    "packaging_path": check_packaging_path,
    "time_law": check_time_law,
    "compensating_law": check_compensating_law,
    "voltages": check_voltages,
}


def run_checks(ctx: EvidenceContext, names: Iterable[str] | None = None) -> dict[str, float]:
    """The merged errors of the checks ``names`` (all of :data:`CHECKS` when ``None``).

    Raises:
        KeyError: An unknown check name.
    """
    out: dict[str, float] = {}
    for name in CHECKS if names is None else names:
        out.update(CHECKS[name](ctx))
    return out


# ----------------------------------------------------------------------------------------------
# numbers of the report besides the errors
# ----------------------------------------------------------------------------------------------
def phi_finite(ctx: EvidenceContext) -> dict[str, int]:
    """How many programmed phi_1, phi_2 are finite (printed, corrected) out of ``total``."""
    out = {"printed": 0, "corrected": 0}
    for s in ctx.samples:
        for pr in (True, False):
            ang = programmed_angles(ctx.params, s.x[L], printed=pr)
            out[_tag(pr)] += int(np.isfinite(ang[3:5]).sum())
    return {**out, "total": 2 * len(ctx.samples)}


def voltage_checks(params: Parameters) -> dict[str, float]:
    """(21) at stall (F_max, l' = 0) and at no load (F = 0, l' = v_max), V."""
    return {"stall (V)": float(voltages(params, params.F_max, 0.0)),
            "no-load (V)": float(voltages(params, 0.0, params.v_max))}


def move_numerics(ctx: EvidenceContext) -> dict[str, np.ndarray]:
    """(15) along the move: ``t``, ``cond`` and ``det`` of the lambda-system and the normwise
    relative errors of ``lu`` and ``cramer`` against :func:`tripod.paper.cramer.exact_solve`."""
    errors = np.array([e for s, e in zip(ctx.samples, ctx.solver_errors, strict=True)
                       if s.where == "move"])
    cor = ctx.paper_moves[False]
    return {"t": ctx.t, "cond": cor["cond"], "det": cor["det"], "lu": errors[:, 0],
            "cramer": errors[:, 1]}


def quoted_numbers(ctx: EvidenceContext) -> dict[str, float]:
    """The numbers ``docs/errata.md`` quotes besides the tables' errors (SI units).

    The settings of the samples; the end points and duration of the move and the actuator
    ratings behind (21)'s stall and no-load voltages; the stroke and the bound of the printed phi_i's arcsin
    arguments over it (:func:`tripod.paper.geometry.printed_phi_bound`); the uniform-rod length
    that the paper's rod inertia I_r implies, sqrt(12 I_r / m_i2), against l0, and the central
    inertia of a uniform rod of length l0; the digits Cramer's rule loses in
    :func:`tripod.paper.cramer.cramer_study`.
    """
    p = ctx.params
    b1, b2 = printed_phi_bound(p)
    cs = cramer_study(p)
    return {
        "samples along the move": len(ctx.move_samples),
        "random states": len(ctx.points),
        "random velocities within (m/s)": VELOCITY_RANGE,
        "random accelerations within (m/s^2)": ACCELERATION_RANGE,
        "random gripper angles within (rad)": GRIPPER_ANGLE_RANGE,
        "random gripper rates within (rad/s)": GRIPPER_RATE_RANGE,
        "move samples of the gripper equations": len(ctx.gripper_samples) - len(ctx.points),
        "x0 (mm)": 1e3 * p.x0, "y0 (mm)": 1e3 * p.y0, "z0 (mm)": 1e3 * p.z0,
        "xk (mm)": 1e3 * p.xk, "zk (mm)": 1e3 * p.zk, "tau (s)": p.tau,
        "F_max (N)": p.F_max, "v_max (m/s)": p.v_max,
        "l_min (m)": p.l_min,
        "l_max (m)": p.l_max,
        "printed phi_1 |arcsin argument| at least": b1,
        "printed phi_2 |arcsin argument| at least": b2,
        "I_r (kg m^2)": p.I_r,
        "m_rod (kg)": p.m_rod,
        "uniform-rod length of I_r (m)": math.sqrt(12.0 * p.I_r / p.m_rod),
        "l0 (m)": p.l0,
        "uniform-rod I_r of length l0 (kg m^2)": p.m_rod * p.l0**2 / 12.0,
        "Cramer digits lost towards z_M -> 0": float(np.log10(cs["cramer"].max()
                                                               / cs["lu"].max())),
    }


def peaks(ctx: EvidenceContext) -> dict[str, float | None]:
    """Peak values along the move: |F| (reduced model), |T_psi| (full model), |u| of (21) with
    the reduced model's forces, |l'|."""
    p = check_peaks(ctx)
    return {"|F| (N)": p.get("peak F|move"), "|T_psi| (N m)": p.get("peak T_psi|move"),
            "|u| (V)": float(np.abs(_pinocchio_voltages(ctx)).max()),
            "|l'| (m/s)": float(np.abs(ctx.paper_moves[False]["ldot"]).max())}


def evidence(params: Parameters | None = None, *, samples: int = 161, n_random: int = 24,
             seed: int = 0, context: EvidenceContext | None = None,
             errors: dict[str, float] | None = None) -> dict[str, Any]:
    """Every number of ``docs/errata.md``: the paper's formulas against the Pinocchio model.

    Along the packaging move and at random consistent motions (:class:`EvidenceContext`), each
    quantity is the largest absolute error (SI units) of the printed and of the corrected formula.

    Args:
        params, samples, n_random, seed: The :class:`EvidenceContext` to build.
        context: A context to use instead (its own parameters and samples).
        errors: The errors of every check already measured on ``context``
            (:func:`run_checks`), to format instead of measuring them again.

    Returns:
        dict: ``"rows"``: list of dicts (``eq``, ``quantity``, ``printed_move``,
        ``printed_random``, ``corrected`` (largest over both sets), ``unit``, ``test``; a
        value is ``None`` where not evaluated); ``"verdicts"``: the verdict table
        (:func:`tripod.paper.verdicts.verdict_rows`); ``"errors"``: the raw dict behind them
        (:func:`run_checks`); ``"quoted"``: :func:`quoted_numbers`; ``"phi_finite"``;
        ``"voltage_checks"``; ``"move"``: arrays along the move (``t``, ``cond``, ``det``, and
        the ``lu`` and ``cramer`` errors against :func:`tripod.paper.cramer.exact_solve`);
        ``"cramer"``:
        :func:`tripod.paper.cramer.cramer_study`; ``"peaks"``: peak values along the move.
    """
    ctx = context if context is not None else EvidenceContext(params, samples=samples,
                                                              n_random=n_random, seed=seed)
    err = run_checks(ctx) if errors is None else errors
    return {
        "rows": rows(err),
        "verdicts": verdict_rows(err),
        "errors": err,
        "quoted": quoted_numbers(ctx),
        "phi_finite": phi_finite(ctx),
        "voltage_checks": voltage_checks(ctx.params),
        "move": move_numerics(ctx),
        "cramer": cramer_study(ctx.params),
        "peaks": peaks(ctx),
    }
