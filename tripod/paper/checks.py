"""The paper's formulas against the Pinocchio model and the rigid body of either joint order
(:mod:`tripod.paper.rigid_body`): the evidence of ``docs/errata.md`` as a table of small checks.

Each check of :data:`CHECKS` takes the shared samples (an
:class:`~tripod.paper.evidence_context.EvidenceContext`) and returns its measured numbers: a dict
``"<quantity>|<where>"`` -> the largest absolute error (SI units), ``where`` being ``"move"``
(the packaging move) or ``"rand"`` (the random states). :func:`run_checks` runs some or all of
them, :func:`tripod.paper.errata_table.rows` turns their errors into the rows of the errata
table, and :func:`evidence` assembles everything that ``python -m tripod.paper --report`` prints.
The checks themselves live by equation group, as the route does: (1)-(5) and the programmed
angles in :mod:`~tripod.paper.checks_geometry`, (6) in :mod:`~tripod.paper.checks_energy`,
(8)-(18) in :mod:`~tripod.paper.checks_dynamics`, (7) and (19)-(21) in
:mod:`~tripod.paper.checks_control`; this module is their table and re-exports each of them.
The tests (``tests/paper/``) run the checks they assert on one shared context instead of the
whole evidence.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from typing import Any

import numpy as np

from tripod.paper._index import L
from tripod.paper.checks_control import (
    TIME_STEP,
    _pinocchio_voltages,
    check_compensating_law,
    check_packaging_path,
    check_time_law,
    check_voltages,
)
from tripod.paper.checks_dynamics import (
    check_constraint_forces,
    check_cramer,
    check_equation_lhs,
    check_force_formulas,
    check_forces_full,
    check_forces_reduced,
    check_gripper_equations,
    check_peaks,
    check_servo_torques,
)
from tripod.paper.checks_energy import (
    BETA_TERMS,
    check_beta_dependence,
    check_energies,
    check_joint_order,
    check_mass_matrix,
)
from tripod.paper.checks_geometry import (
    FD_STEP,
    _tag,
    check_constraint_jacobian,
    check_constraints,
    check_constructive_angle,
    check_direction_cosines,
    check_kinematic_state,
    check_leg_lengths,
    check_multiplier_matrix,
    check_phi_arguments,
    check_programmed_angles,
)
from tripod.paper.control import voltages
from tripod.paper.cramer import cramer_study
from tripod.paper.errata_table import rows
from tripod.paper.evidence_context import (
    ACCELERATION_RANGE,
    GRIPPER_ANGLE_RANGE,
    GRIPPER_RATE_RANGE,
    VELOCITY_RANGE,
    EvidenceContext,
)
from tripod.paper.geometry import (
    printed_phi_bound,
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
