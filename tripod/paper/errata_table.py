"""The rows of the errata evidence table (``docs/errata.md``): which measured errors each row
shows, its unit and the test that asserts it.

A row's printed cells are the errors of its printed key along the move and at the random states;
its corrected cell is the larger of its corrected key's two (keys as measured by the checks of
:mod:`tripod.paper.checks`, ``"<key>|move"`` and ``"<key>|rand"``).
"""

from __future__ import annotations

from typing import Any, NamedTuple

__all__ = ["ROWS", "Row", "rows"]

_GEOMETRY = "tests/paper/test_geometry.py::"
_ENERGY = "tests/paper/test_energy.py::"
_DYNAMICS = "tests/paper/test_paper_dynamics.py::"
_CONTROL = "tests/paper/test_paper_control.py::"


class Row(NamedTuple):
    """One row of the table.

    Attributes:
        eq: The equation, e.g. ``"(16)"``.
        quantity: What is compared.
        printed: Error key of the printed formula.
        corrected: Error key of the corrected one.
        unit: Unit of the errors.
        test: The test that asserts the row (``path::name``).
        move_only: Only evaluated along the move (no random-state cell).
        rand_only: Only evaluated at the random states (no move cell).
    """

    eq: str
    quantity: str
    printed: str
    corrected: str
    unit: str
    test: str
    move_only: bool = False
    rand_only: bool = False


_ORDER_TEST = _ENERGY + "test_printed_6_fits_joint_order_gamma_alpha_psi_beta"
_INERTIA_TEST = _ENERGY + "test_reduced_inertias_vs_pinocchio"
_ANGLES_TEST = _GEOMETRY + "test_programmed_angles_vs_pinocchio"
_LHS_TEST = _DYNAMICS + "test_eq8_14_left_hand_sides_vs_pinocchio"
_ORDERS_TEST = _DYNAMICS + "test_eq13_in_both_joint_orders"
_FORCES_TEST = _DYNAMICS + "test_eq16_18_forces_vs_pinocchio_reduced"
_RB = "the rigid body in the paper's order"

#: The rows, in the order of the table.
ROWS: tuple[Row, ...] = (
    Row("(1)", "direction cosines vs Pinocchio's R_i^T", "(1)", "(1)", "-",
        _GEOMETRY + "test_eq1_direction_cosines"),
    Row("(2)", "leg lengths vs Pinocchio", "(2)", "(2)", "m",
        _GEOMETRY + "test_eq2_eq3_lengths_and_gamma"),
    Row("(3)", "gamma vs Pinocchio", "(3)", "(3)", "rad",
        _GEOMETRY + "test_eq2_eq3_lengths_and_gamma"),
    Row("(4)", "max |f_k| at Pinocchio's IK poses", "(4) f", "(4) f", "m, rad",
        _GEOMETRY + "test_eq4_constraints_vanish_at_pinocchio_poses"),
    Row("(4)", "analytic Jacobian vs central differences, h = 1e-6", "(4) J", "(4) J", "-",
        _GEOMETRY + "test_eq4_jacobian_and_drift_vs_finite_differences"),
    Row("(5)", "b_1..b_16 coefficients vs (df/dq)^T", "(5)", "(5)", "-",
        _GEOMETRY + "test_eq5_b_coefficients_are_jacobian_transpose"),
    Row("(6)", "kinetic energy vs Pinocchio (full, project's order)", "(6) printed",
        "(6) corrected", "J", _ENERGY + "test_eq6_kinetic_energy_vs_pinocchio", rand_only=True),
    Row("(6)", "kinetic energy vs Pinocchio, relative", "(6) rel printed", "(6) rel corrected",
        "-", _ENERGY + "test_eq6_kinetic_energy_vs_pinocchio", rand_only=True),
    Row("(6)", "mass-matrix entries vs Pinocchio", "M printed", "M corrected", "kg m^2 etc.",
        _ENERGY + "test_eq6_kinetic_energy_vs_pinocchio", rand_only=True),
    Row("(6)", "same, all entries but the three link-7 terms", "(6) project other",
        "M corrected", "kg m^2 etc.", _ORDER_TEST, rand_only=True),
    Row("(6)", "same, the three link-7 terms (gamma'^2, alpha' gamma', gamma' psi')",
        "(6) project beta", "M corrected", "kg m^2", _ORDER_TEST, rand_only=True),
    *(Row("below (6)", f"{name} vs Pinocchio's mass matrix", f"{name} printed",
          f"{name} corrected", "kg m^2", _INERTIA_TEST, rand_only=True)
      for name in ("I_gamma", "I_alpha", "I_psi", "I_beta")),
    Row("P", "potential energy vs Pinocchio (full, project's order)", "P printed",
        "P corrected", "J", _ENERGY + "test_potential_energy_vs_pinocchio", rand_only=True),
    Row("(6)", f"mass matrix vs {_RB}, anisotropic, beta = 0 (corrected: "
        "kinetic_energy_paper_order)", "(6) order beta=0", "(6) order corrected",
        "kg m^2 etc.", _ORDER_TEST, rand_only=True),
    Row("(6)", "same, any beta, all entries but the three link-7 terms", "(6) order other",
        "(6) order corrected", "kg m^2 etc.", _ORDER_TEST, rand_only=True),
    Row("(6)", "same, any beta, the three link-7 terms", "(6) order beta",
        "(6) order corrected", "kg m^2", _ORDER_TEST, rand_only=True),
    *(Row("below (6)", f"{name} vs {_RB}, anisotropic", f"{name} order",
          "(6) order corrected", "kg m^2", _INERTIA_TEST, rand_only=True)
      for name in ("I_gamma", "I_alpha", "I_psi", "I_beta")),
    Row("(6)", "dT/dbeta, isotropic link 7 and payload (must be 0 in any joint order)",
        "(6) dT/dbeta printed", "(6) dT/dbeta corrected", "J/rad",
        _ENERGY + "test_printed_6_and_13_cannot_be_reconciled", rand_only=True),
    Row("P", f"potential energy vs {_RB}", "P order", "P order", "J",
        _ENERGY + "test_potential_energy_vs_pinocchio", rand_only=True),
    Row("(7)", "end points vs the paper's start and end points of M", "(7) boundary",
        "(7) boundary", "m", _CONTROL + "test_eq7_against_its_end_conditions", move_only=True),
    Row("(7)", "velocity and acceleration at t = 0 and t = tau", "(7) end rates",
        "(7) end rates", "m/s, m/s^2", _CONTROL + "test_eq7_against_its_end_conditions",
        move_only=True),
    Row("(7)", "p', p'' vs central differences of p, h = 1e-4 s", "(7) derivatives",
        "(7) derivatives", "m/s, m/s^2", _CONTROL + "test_eq7_against_its_end_conditions",
        move_only=True),
    Row("(7)", "consistency: (p, p', p'') vs trajectories.PackagingParabola", "(7)", "(7)",
        "m, m/s, m/s^2", _CONTROL + "test_eq7_packaging_path", move_only=True),
    *(Row(eq, f"left-hand side, {what} rows, vs Pinocchio's rnea", f"{eq} printed",
          f"{eq} corrected", unit, _LHS_TEST)
      for eq, what, unit in (("(8)", "delta_i", "N m"), ("(9)", "phi_i", "N m"),
                             ("(10)", "x_M", "N"), ("(11)", "y_M", "N"), ("(12)", "z_M", "N"),
                             ("(14)", "l_i", "N"))),
    *(Row("(13)", f"{name} vs Pinocchio full, project's order (gripper held)", f"{name} printed",
          f"{name} corrected", "N m", _DYNAMICS + "test_eq13_servo_torques_vs_pinocchio")
      for name in ("T_psi", "T_alpha", "T_beta")),
    Row("(13)", "lambda_10 vs Pinocchio full, project's order (gripper held)",
        "lambda_10 printed, project order", "lambda_10 corrected, project order", "N m",
        _ORDERS_TEST),
    *(Row("(13)", f"{name} vs the rigid-body Lagrange equations, paper's order (gripper held)",
          f"{name} printed, paper order", f"{name} corrected, paper order", "N m", _ORDERS_TEST)
      for name in ("lambda_10", "T_psi", "T_alpha", "T_beta")),
    Row("(13)", "the rigid-body Lagrange equations, project's order, vs Pinocchio full",
        "rigid body, project order", "rigid body, project order", "N m", _ORDERS_TEST),
    Row("(13)", "lambda_10 = 0 (corrected reduced route) vs Pinocchio full; corrected: with the "
        "gamma equation", "simplification", "F full corrected", "N",
        _DYNAMICS + "test_full_model_simplification"),
    Row("(15)", "Cramer's rule vs the exact solution, normwise relative (corrected: LU)",
        "(15) Cramer", "(15) LU", "-", "tests/paper/test_cramer.py::test_eq15_cramer_and_lu_vs_exact"),
    *(Row(f"({16 + i})", f"F_{i + 1} formula alone (exact state and lambda) vs Pinocchio reduced",
          f"F{i + 1} formula printed", f"F{i + 1} corrected", "N", _FORCES_TEST)
      for i in range(3)),
    *(Row(f"({16 + i})", f"F_{i + 1} of the printed route vs Pinocchio reduced",
          f"F{i + 1} printed", f"F{i + 1} corrected", "N", _FORCES_TEST)
      for i in range(3)),
    Row("(16)-(18)", "printed route's F minus its friction-term error (-2 xi l_1', 0, -xi l_3'): "
        "the effect of (8), (9), (11)", "F printed non-friction", "F1 corrected", "N",
        _FORCES_TEST),
    Row("(16)-(18)", "F vs Pinocchio full (corrected: + the gamma equation)", "F full printed",
        "F full corrected", "N", _DYNAMICS + "test_full_model_simplification"),
    Row("(5), (15)", "J_f^T lambda vs Pinocchio reduced (12 coordinates)", "gcf reduced printed",
        "gcf reduced corrected", "N, N m",
        _DYNAMICS + "test_generalized_constraint_forces_vs_pinocchio"),
    Row("(5), (15)", "J_f^T lambda vs Pinocchio full (16 coordinates)", "gcf full printed",
        "gcf full corrected", "N, N m",
        _DYNAMICS + "test_generalized_constraint_forces_vs_pinocchio"),
    Row("angles", "delta_i vs Pinocchio's IK", "delta printed", "delta corrected", "rad",
        _ANGLES_TEST),
    Row("angles", "delta_i printed + delta_i of Pinocchio (sign error only)", "delta sign",
        "delta corrected", "rad", _ANGLES_TEST),
    Row("angles", "max |f_k| of (4) with the printed delta_i (the paper contradicts its (4))",
        "delta in (4)", "(4) f", "m", _ANGLES_TEST),
    Row("angles", "printed phi_i: smallest |arcsin argument| - 1 (corrected: phi_i vs "
        "Pinocchio's IK)", "phi printed excess", "phi corrected", "-, rad",
        _GEOMETRY + "test_printed_phi_undefined_over_the_whole_stroke"),
    Row("(19)-(20)", "consistency: a perfect plant l'' = (20) vs the solution (1 + w t) e^(-w t) "
        "of (19)", "(19)-(20)", "(19)-(20)", "m", _CONTROL + "test_eq19_20_compensating_law",
        move_only=True),
    Row("(21)", "consistency: u_i of the route vs (21) with Pinocchio's F", "(21) printed",
        "(21) corrected", "V", _CONTROL + "test_eq21_voltages", move_only=True),
)


def rows(errors: dict[str, float]) -> list[dict[str, Any]]:
    """The table's rows from measured errors (a cell is ``None`` where its key was not measured).

    Args:
        errors: ``"<key>|<where>"`` -> error, as returned by
            :func:`tripod.paper.checks.run_checks` (all checks or some).

    Returns:
        list of dicts with ``eq``, ``quantity``, ``printed_move``, ``printed_random``,
        ``corrected`` (the larger of move and random), ``unit`` and ``test``, in :data:`ROWS` order.
    """
    out: list[dict[str, Any]] = []
    for r in ROWS:
        pm = None if r.rand_only else errors.get(f"{r.printed}|move")
        prr = None if r.move_only else errors.get(f"{r.printed}|rand")
        vals = [v for v in (errors.get(f"{r.corrected}|move"), errors.get(f"{r.corrected}|rand"))
                if v is not None]
        out.append({"eq": r.eq, "quantity": r.quantity, "printed_move": pm, "printed_random": prr,
                    "corrected": max(vals) if vals else None, "unit": r.unit, "test": r.test})
    return out
