"""The paper's dynamics, equations (5), (8)-(18): the multiplier matrix b = B lambda, the
left-hand sides of Lagrange's equations, the servo torques (13), the lambda-system (15) and its
solution, the actuator forces (16)-(18), and the whole route at one state (:func:`route`).

Each formula that fails its check is selectable as printed or corrected by the required keyword
``printed`` (see :mod:`tripod.paper`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from tripod.exceptions import SingularPoseError
from tripod.model.kinematics import as_finite_vector
from tripod.paper._index import DEL, PHI, PSI, G, L, X, Y, Z
from tripod.paper.energy import gripper_inertias
from tripod.parameters import Parameters

__all__ = [
    "DEPENDENT",
    "RouteResult",
    "multiplier_matrix",
    "generalized_constraint_forces",
    "equation_lhs",
    "servo_torques",
    "held_gripper_equations",
    "system_matrix",
    "solve_multipliers",
    "actuator_forces",
    "route",
]

#: Indices of the coordinates whose equations (8)-(13) determine lambda (the paper's first ten).
DEPENDENT = np.arange(10)


# ----------------------------------------------------------------------------------------------
# (5), (8)-(14): b_1..b_16 and the left-hand sides
# ----------------------------------------------------------------------------------------------
def multiplier_matrix(params: Parameters, q: Any) -> np.ndarray:
    """The coefficients of lambda_1..10 in b_1..b_16 of (8)-(14), as printed: b = B lambda.

    b_1..b_6 and b_14..b_16 are printed with (8), (9), (14); b_7..b_9 are the lambda terms on the
    right of (10)-(12) (with x_M / l_1 etc., i.e. the Jacobian of f_7..f_9 evaluated on the
    mechanism); b_10 = lambda_10 (the lambda term of the gamma equation, set to 0 by (13));
    b_11..b_13 = 0 (the constraints do not involve psi, alpha, beta). On the mechanism B equals
    the transposed Jacobian of (4), which is what (5) requires; that is checked, not assumed.

    Args:
        params: Parameter set (OA, OB).
        q: Paper coordinates (16,).

    Returns:
        (16, 10) array.
    """
    q = as_finite_vector(q, "q", 16)
    d, ph, (x, y, z), ll = q[DEL], q[PHI], q[6:9], q[L]
    cd, sd, cp, sp = np.cos(d), np.sin(d), np.cos(ph), np.sin(ph)
    OA, OB = params.OA, params.OB
    l1, l2, l3 = ll
    B = np.zeros((16, 10))
    # b_1 = -lam3 l1 cos p1 sin d1 + lam5 l1 cos d1 - lam6 l1 sin p1 sin d1
    B[0, [2, 4, 5]] = [-l1 * cp[0] * sd[0], l1 * cd[0], -l1 * sp[0] * sd[0]]
    # b_2 = lam2 l2 sin d2 + lam3 l2 cos p2 sin d2 - lam4 l2 cos d2 - lam5 l2 cos d2
    #       + lam6 l2 sin p2 sin d2
    B[1, [1, 2, 3, 4, 5]] = [l2 * sd[1], l2 * cp[1] * sd[1], -l2 * cd[1], -l2 * cd[1],
                             l2 * sp[1] * sd[1]]
    # b_3 = -lam2 l3 sin d3 + lam4 l3 cos d3
    B[2, [1, 3]] = [-l3 * sd[2], l3 * cd[2]]
    # b_4 = -lam3 l1 cos d1 sin p1 + lam6 l1 cos p1 cos d1
    B[3, [2, 5]] = [-l1 * cd[0] * sp[0], l1 * cp[0] * cd[0]]
    # b_5 = lam1 + lam3 l2 cos d2 sin p2 - lam6 l2 cos p2 cos d2 ; b_6 = -lam1
    B[4, [0, 2, 5]] = [1.0, l2 * cd[1] * sp[1], -l2 * cp[1] * cd[1]]
    B[5, 0] = -1.0
    # (10), (11), (12): lam7 (.)/l1 + lam8 (.)/l2 + lam9 (.)/l3 -/+ lam10 (.)/(x^2 + z^2)
    r2 = x * x + z * z
    B[6, 6:10] = [x / l1, (x - OB) / l2, (x + OB) / l3, -z / r2]
    B[7, 6:9] = [(y - OA) / l1, y / l2, y / l3]
    B[8, 6:10] = [z / l1, z / l2, z / l3, x / r2]
    B[9, 9] = 1.0
    # b_14 = lam3 cos p1 cos d1 + lam5 sin d1 + lam6 cos d1 sin p1 - lam7
    B[13, [2, 4, 5, 6]] = [cp[0] * cd[0], sd[0], cd[0] * sp[0], -1.0]
    # b_15 = -lam2 cos d2 - lam3 cos p2 cos d2 - lam4 sin d2 - lam5 sin d2 - lam6 cos d2 sin p2
    #        - lam8
    B[14, [1, 2, 3, 4, 5, 7]] = [-cd[1], -cp[1] * cd[1], -sd[1], -sd[1], -cd[1] * sp[1], -1.0]
    # b_16 = lam2 cos d3 + lam4 sin d3 - lam9
    B[15, [1, 3, 8]] = [cd[2], sd[2], -1.0]
    return B


def generalized_constraint_forces(params: Parameters, q: Any, lam: Any) -> np.ndarray:
    """b_1..b_16 = sum_j lambda_j df_j/dq_i of (5), by the printed b-formulas (16,).

    Args:
        params: Parameter set.
        q: Paper coordinates (16,).
        lam: Multipliers lambda_1..10 (10,): N m for lambda_1 and lambda_10, N otherwise.

    Returns:
        (16,) generalized constraint forces, N m on angles, N on lengths and x, y, z.
    """
    return multiplier_matrix(params, q) @ as_finite_vector(lam, "lambda", 10)



def _leg_terms(params: Parameters, q: np.ndarray, v: np.ndarray):
    d, ph, ll = q[DEL], q[PHI], q[L]
    m1, m2, l0, g = params.m_housing, params.m_rod, params.l0, params.g
    Ipr = params.I_k + params.I_r + m2 * (ll - 0.5 * l0) ** 2      # I_ipr below (8)
    grav = (0.5 * m1 * l0 + m2 * (ll - 0.5 * l0)) * g             # (0.5 m_i1 l_i0 + m_i2 z_ci) g
    w2 = v[PHI] ** 2 * np.cos(d) ** 2 + v[DEL] ** 2
    return d, ph, ll, m2, l0, g, Ipr, grav, w2


def equation_lhs(params: Parameters, q: Any, v: Any, a: Any, *, printed: bool,
                 variant: str = "reduced") -> np.ndarray:
    """The left-hand sides of (8)-(14), without the actuator efforts: ``lhs - S^T u = b``.

    Rows (paper order): (8) for delta_i, (9) for phi_i, (10) M x'' for x_M, (11) for y_M,
    (12) M z'' - M g for z_M, (13) for gamma, the servo rows psi, alpha, beta, and (14) without
    -F_i for l_i (friction xi l_i' included). ``printed=True`` evaluates the printed terms:
    2 m_i2 delta_i' (l_i - 0.5 l_i0) in (8) and 2 m_i2 phi_i' cos^2 delta_i (l_i - 0.5 l_i0) in
    (9) (both lack the factor l_i'), and 0 on the left of (11) (no M y''). ``printed=False``
    restores l_i' and M y''.

    The gamma and servo rows: ``variant="reduced"`` is (13) as printed, lambda_10 = 0, i.e. 0 on
    the left of the gamma equation, and (I_4z + I_5x + I_6z) psi'' for psi (0 for alpha,
    beta); ``variant="full"`` with ``printed=False`` is the full model with the gripper held at
    its world orientation (gamma + psi = alpha = beta = 0 and their rates, the packaging task):
    I_node gamma'' + T_psi for gamma and the corrected servo torques of :func:`servo_torques`.

    Args:
        params: Parameter set.
        q, v, a: Paper coordinates, rates, accelerations (16,) each.
        printed: Printed or corrected formulas.
        variant: ``"reduced"`` or ``"full"``.

    Returns:
        (16,) array, N m on angle rows, N on length and x, y, z rows.
    """
    q, v, a = (as_finite_vector(x, n, 16) for x, n in ((q, "q"), (v, "v"), (a, "a")))
    if variant not in ("reduced", "full"):
        raise ValueError(f"variant must be 'reduced' or 'full', got {variant!r}")
    d, ph, ll, m2, l0, g, Ipr, grav, w2 = _leg_terms(params, q, v)
    cd, sd, cp, sp = np.cos(d), np.sin(d), np.cos(ph), np.sin(ph)
    dd, dph, dl = v[DEL], v[PHI], v[L]
    rate = np.ones(3) if printed else dl       # the missing factor l_i' of (8), (9)
    M = params.total_node_mass
    out = np.zeros(16)
    out[DEL] = (a[DEL] + dph**2 * cd * sd) * Ipr + 2 * m2 * rate * dd * (ll - 0.5 * l0) \
        + grav * sd * cp                                                             # (8)
    out[PHI] = (a[PHI] * cd**2 - 2 * dph * dd * cd * sd) * Ipr \
        + 2 * m2 * rate * dph * cd**2 * (ll - 0.5 * l0) + grav * cd * sp               # (9)
    out[X] = M * a[X]                                                                # (10)
    out[Y] = 0.0 if printed else M * a[Y]                                            # (11)
    out[Z] = M * a[Z] - M * g                                                        # (12)
    out[L] = m2 * a[L] + 0.5 * m2 * w2 * (l0 - 2 * ll) - m2 * g * cd * cp \
        + params.xi * dl                                                               # (14)
    T = servo_torques(params, q, v, a, printed=printed, variant=variant)
    if T is not None:
        out[10:13] = T
        if variant == "full" and not printed:
            out[G] = held_gripper_equations(params, q, v, a, printed=False)[0]
    return out


def held_gripper_equations(params: Parameters, q: Any, v: Any, a: Any, *, printed: bool,
                           order: str = "project") -> np.ndarray:
    """The node and gripper equations of (13): (lambda_10, T_psi, T_alpha, T_beta), N m.

    As printed (either joint order): lambda_10 = 0, (I_4z + I_5x + I_6z) psi'' = T_psi,
    T_alpha = 0, T_beta = 0. Corrected, from Lagrange's equations of the full mechanism
    (:func:`tripod.paper.rigid_body.gripper_generalized_forces` checks both) for the gripper held
    at its world orientation, the packaging task (gripper axis along +z with zero rate and
    acceleration), with the isotropic inertias of the parameter set:

    * ``order="project"`` (``docs/conventions.md`` section 1, psi before alpha; link 5 turns by
      gamma + psi = 0): lambda_10 = I_node gamma'' + I_l x_M'', T_psi = I_l x_M'',
      T_alpha = -I_l y_M'', T_beta = 0;
    * ``order="paper"`` (alpha before psi, the order of (6); link 5 turns with gamma):
      lambda_10 = (I_4z + I_5x) gamma'' + I_l x_M'', T_psi = I_l x_M'',
      T_alpha = -I_l y_M'' cos gamma, T_beta = 0.

    The printed T_psi lacks I_l x_M'' in both orders, and its I_4z (and, in the paper's order,
    I_5x) turn with gamma, not with psi; T_alpha = 0 holds in both for y_M'' = 0.

    Args:
        params: Parameter set.
        q, v, a: Paper coordinates, rates, accelerations (16,).
        printed: Printed or corrected.
        order: ``"project"`` or ``"paper"`` (used by the corrected forms only).

    Returns:
        (4,) array: lambda_10, T_psi, T_alpha, T_beta.

    Raises:
        ValueError: Unknown order; or corrected forms requested for a state whose gripper is
            not held at its world orientation.
    """
    q, v, a = (as_finite_vector(x, n, 16) for x, n in ((q, "q"), (v, "v"), (a, "a")))
    if order not in ("project", "paper"):
        raise ValueError(f"order must be 'project' or 'paper', got {order!r}")
    ig = gripper_inertias(params)
    if printed:
        return np.array([0.0, (ig["I4z"] + ig["I5x"] + ig["I6z"]) * a[PSI], 0.0, 0.0])
    # held: gamma + psi (project) or psi alone relative to the node turned by gamma (paper:
    # Ry(gamma) Rx(0) Ry(psi) = Ry(gamma + psi)) vanish with their rates, alpha = beta = 0
    off = max(abs(q[G] + q[PSI]), abs(v[G] + v[PSI]), abs(a[G] + a[PSI]),
              *np.abs(q[11:13]), *np.abs(v[11:13]), *np.abs(a[11:13]))
    if off > 1e-9:
        raise ValueError("the corrected servo torques are derived for the gripper held at its "
                         "world orientation (psi = -gamma, alpha = beta = 0 with their rates); "
                         f"this state is {off:.3g} rad (or /s, /s^2) away from it")
    Il = ig["Il"]
    if order == "project":
        return np.array([ig["I4z"] * a[G] + Il * a[X], Il * a[X], -Il * a[Y], 0.0])
    return np.array([(ig["I4z"] + ig["I5x"]) * a[G] + Il * a[X], Il * a[X],
                     -Il * a[Y] * math.cos(q[G]), 0.0])


def servo_torques(params: Parameters, q: Any, v: Any, a: Any, *, printed: bool,
                  variant: str = "full") -> np.ndarray | None:
    """The gripper servo torques (T_psi, T_alpha, T_beta) of (13), N m, in the project's order.

    As printed: (I_4z + I_5x + I_6z) psi'' = T_psi, T_alpha = T_beta = 0. Corrected, for the
    gripper held at its world orientation (gamma + psi = 0, alpha = beta = 0, all their rates
    zero: the packaging task): T_psi = I_l x_M'', T_alpha = -I_l y_M'', T_beta = 0, from
    Lagrange's equations of the full model under ``docs/conventions.md`` section 1 (the printed
    form has no term in the acceleration of M, and the node inertia I_4z does not belong to the
    psi equation). :func:`held_gripper_equations` gives both joint orders.

    Args:
        params: Parameter set.
        q, v, a: Paper coordinates, rates, accelerations (16,).
        printed: Printed or corrected.
        variant: ``"full"`` returns the torques; ``"reduced"`` returns them for the printed form
            (the paper writes (13) with the reduced model) and ``None`` for the corrected one
            (the reduced model has no servos).

    Returns:
        (3,) array or ``None``.

    Raises:
        ValueError: Corrected ``full`` torques requested for a state whose gripper is not held
            at its world orientation.
    """
    if not printed and variant == "reduced":
        return None
    return held_gripper_equations(params, q, v, a, printed=printed)[1:]


# ----------------------------------------------------------------------------------------------
# (15): the multipliers by Cramer's rule or LU
# ----------------------------------------------------------------------------------------------
def system_matrix(params: Parameters, q: Any) -> np.ndarray:
    """The 10x10 matrix of the lambda-system: rows (8)-(13), B[:10] of :func:`multiplier_matrix`.

    The paper states that it is the transpose of the Jacobian of (4) with respect to the first
    ten coordinates; :func:`constraint_jacobian` checks that.
    """
    return multiplier_matrix(params, q)[DEPENDENT]


def solve_multipliers(A: Any, c: Any, *, method: str = "lu") -> np.ndarray:
    """Solve A lambda = c for the ten multipliers.

    Args:
        A: (10, 10) system matrix (:func:`system_matrix`).
        c: (10,) free terms, the left-hand sides of (8)-(13) (:func:`equation_lhs`).
        method: ``"cramer"``: lambda_i = D_i / D of (15), with D = det A and D_i the determinant
            of A whose column i is replaced by c (each by LU with partial pivoting);
            ``"lu"``: one LU solve with partial pivoting (LAPACK gesv).

    Returns:
        (10,) multipliers.

    Raises:
        SingularPoseError: D = 0 (Cramer) or A singular (LU).
    """
    A = np.asarray(A, dtype=float)
    c = np.asarray(c, dtype=float)
    if method == "lu":
        try:
            return np.linalg.solve(A, c)
        except np.linalg.LinAlgError as exc:
            raise SingularPoseError(f"the lambda system is singular: {exc}", measure=0.0,
                                    threshold=0.0) from None
    if method != "cramer":
        raise ValueError(f"method must be 'cramer' or 'lu', got {method!r}")
    D = np.linalg.det(A)
    if D == 0.0 or not math.isfinite(D):
        raise SingularPoseError("the main determinant D of (15) is zero", measure=0.0,
                                threshold=0.0)
    out = np.empty(A.shape[1])
    for i in range(A.shape[1]):
        Ai = A.copy()
        Ai[:, i] = c
        out[i] = np.linalg.det(Ai) / D
    return out


# ----------------------------------------------------------------------------------------------
# (16)-(18): the forces, and the whole route
# ----------------------------------------------------------------------------------------------
def actuator_forces(params: Parameters, q: Any, v: Any, a: Any, lam: Any, *,
                    printed: bool) -> np.ndarray:
    """The actuator forces F_1..3 of (16)-(18), N (F > 0 lengthens the leg).

    As printed, the friction term is -xi l_1' in (16), +xi l_2' in (17) and absent from (18).
    Corrected (``printed=False``), all three are (14) solved for F_i: + xi l_i'. The lambda terms
    are as printed in both (they agree with (14)).

    Args:
        params: Parameter set.
        q, v, a: Paper coordinates, rates, accelerations (16,).
        lam: lambda_1..10 (10,).
        printed: Printed or corrected.
    """
    q, v, a = (as_finite_vector(x, n, 16) for x, n in ((q, "q"), (v, "v"), (a, "a")))
    lam = as_finite_vector(lam, "lambda", 10)
    d, ph, ll, m2, l0, g, _, _, w2 = _leg_terms(params, q, v)
    cd, sd, cp, sp = np.cos(d), np.sin(d), np.cos(ph), np.sin(ph)
    _, k2, k3, k4, k5, k6, k7, k8, k9 = lam[:9]     # k_j = lambda_j
    base = m2 * a[L] + 0.5 * m2 * w2 * (l0 - 2 * ll) - m2 * g * cd * cp
    fr = params.xi * v[L]
    friction = np.array([-fr[0], fr[1], 0.0]) if printed else fr
    F1 = base[0] + friction[0] - k3 * cp[0] * cd[0] - k5 * sd[0] - k6 * cd[0] * sp[0] + k7
    F2 = (base[1] + friction[1] + k2 * cd[1] + k3 * cp[1] * cd[1] + k4 * sd[1] + k5 * sd[1]
          + k6 * cd[1] * sp[1] + k8)
    F3 = base[2] + friction[2] - k2 * cd[2] - k4 * sd[2] + k9
    return np.array([F1, F2, F3])


@dataclass(frozen=True)
class RouteResult:
    """The paper's route at one state.

    Attributes:
        F: Actuator forces (3,), N.
        servo_torques: (T_psi, T_alpha, T_beta), N m, or ``None`` (corrected reduced route).
        lambda_: lambda_1..10 (10,).
        generalized_constraint_force: b_1..b_16 = J_f^T lambda (16,), paper order.
        lhs: The left-hand sides of (8)-(14) used (16,).
        det: The main determinant D of (15) (units: product of the matrix's).
        cond: 2-norm condition number of the lambda-system matrix.
    """

    F: np.ndarray
    servo_torques: np.ndarray | None
    lambda_: np.ndarray
    generalized_constraint_force: np.ndarray
    lhs: np.ndarray
    det: float
    cond: float


def route(params: Parameters, q: Any, v: Any, a: Any, *, printed: bool,
          variant: str = "reduced", method: str = "lu") -> RouteResult:
    """The paper's inverse dynamics at one state: (8)-(13) -> (15) -> (16)-(18), (13).

    Args:
        params: Parameter set.
        q, v, a: A consistent paper-coordinate motion (16,) each (e.g. :func:`kinematic_state`).
        printed: All formulas as printed, or all corrected.
        variant: ``"reduced"`` (the paper's model, lambda_10 = 0) or ``"full"`` (the corrected
            route adds the node's and gripper's gamma equation for the gripper held at its world
            orientation; the printed route is the paper's, with (13)'s servo torques).
        method: ``"lu"`` or ``"cramer"`` for (15).

    Returns:
        :class:`RouteResult`.
    """
    lhs = equation_lhs(params, q, v, a, printed=printed, variant=variant)
    B = multiplier_matrix(params, q)
    A = B[DEPENDENT]
    lam = solve_multipliers(A, lhs[DEPENDENT], method=method)
    F = actuator_forces(params, q, v, a, lam, printed=printed)
    T = servo_torques(params, q, v, a, printed=printed, variant=variant)
    return RouteResult(F, T, lam, B @ lam, lhs, float(np.linalg.det(A)), float(np.linalg.cond(A)))
