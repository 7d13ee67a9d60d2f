"""The paper's analytic route, executable: equations (1)-(21), as printed and as corrected.

This module implements the formulas of the source paper (Zhoga et al., 2022, see
``../shared/SPEC.md``) one by one, in the paper's 16 coordinates and order

    q = (delta_1..3, phi_1..3, x_M, y_M, z_M, gamma, psi, alpha, beta, l_1..3)

(indices 0..15 here; the paper's q_1..q_16), under SPEC section 1's conventions: z down, gravity
+g along +z, A = (0, OA, 0), B = (OB, 0, 0), C = (-OB, 0, 0), leg axis
u_i = (sin d, -cos d sin p, cos d cos p), M = base_i + l_i u_i, F_i > 0 lengthens leg i.

Every formula that fails its check exists twice, selected by an explicit keyword ``printed``:
``printed=True`` is the formula exactly as printed (typos included), ``printed=False`` the
corrected one. The two are never mixed silently: a function that takes ``printed`` uses it for
every formula it evaluates, and the one documented exception (the route's kinematic state, see
:func:`kinematic_state`) is stated where it applies. ``docs/errata.md`` lists every equation
with the test that checks it; ``python -m tripod.paper --report`` prints every number quoted there.

The route of the paper for the packaging task (SPEC section 3, ``reduced``): lengths from (2),
the constructive angle from (3), the Cardan angles from the programmed-angle formulas; the
multipliers lambda_1..10 from the first ten equations (8)-(13), a 10x10 linear system whose
matrix is the transpose of the Jacobian of (4) with respect to (delta, phi, x_M, y_M, z_M, gamma),
solved by Cramer's rule (15) or by LU; the forces from (16)-(18) and the voltages from (21).

Example:
    >>> import numpy as np
    >>> from tripod.parameters import Parameters
    >>> from tripod import paper
    >>> p = Parameters()
    >>> s = paper.kinematic_state(p, np.array([0.1, 0.0696, 0.9]), np.zeros(3), np.zeros(3))
    >>> res = paper.route(p, s.q, s.v, s.a, printed=False)     # holding forces, N
    >>> bool(np.all(res.F < 0))                                 # the legs hold M up: pull
    True
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from typing import Any

import numpy as np

from .coordinates import PAPER_COORDINATES
from .exceptions import SingularPoseError
from .kinematics import as_finite_vector, base_points
from .parameters import Parameters

__all__ = [
    "COORDINATES",
    "DEPENDENT",
    "PaperState",
    "RouteResult",
    "direction_cosines",
    "leg_lengths",
    "constructive_angle",
    "constraints",
    "constraint_jacobian",
    "constraint_drift",
    "programmed_angles",
    "kinematic_state",
    "multiplier_matrix",
    "generalized_constraint_forces",
    "equation_lhs",
    "system_matrix",
    "solve_multipliers",
    "actuator_forces",
    "servo_torques",
    "route",
    "along_move",
    "packaging_path",
    "commanded_accelerations",
    "voltages",
    "gripper_inertias",
    "reduced_inertias",
    "kinetic_energy",
    "kinetic_energy_paper_order",
    "potential_energy",
    "mass_matrix",
    "exact_solve",
    "cramer_study",
    "random_points",
    "evidence",
    "report",
    "main",
]

#: The paper's 16 coordinates in its order (q_1..q_16): :data:`tripod.PAPER_COORDINATES`.
COORDINATES: tuple[str, ...] = PAPER_COORDINATES
#: Indices of the coordinates whose equations (8)-(13) determine lambda (the paper's first ten).
DEPENDENT = np.arange(10)

_DEL = slice(0, 3)
_PHI = slice(3, 6)
_X, _Y, _Z, _G, _PSI, _AL, _BE = 6, 7, 8, 9, 10, 11, 12
_L = slice(13, 16)


# ----------------------------------------------------------------------------------------------
# (1)-(4): geometry and constraints
# ----------------------------------------------------------------------------------------------
def direction_cosines(delta: float, phi: float) -> np.ndarray:
    """The direction cosines (1) of a housing frame, as printed.

    Args:
        delta: Cardan angle delta_i, rad (about the moved y axis).
        phi: Cardan angle phi_i, rad (about the fixed x axis).

    Returns:
        (3, 3) array ``a`` with ``a[j-1, k-1]`` = alpha_jk of (1) (dimensionless). Under the SPEC
        convention R_i = Rx(phi) Ry(delta) this is R_i^T: row j is the body axis j in world
        coordinates, row 3 the leg axis u_i.
    """
    cd, sd, cp, sp = math.cos(delta), math.sin(delta), math.cos(phi), math.sin(phi)
    return np.array([
        [cd, sp * sd, -sd * cp],
        [0.0, cp, sp],
        [sd, -cd * sp, cd * cp],
    ])


def leg_lengths(params: Parameters, p: Any) -> np.ndarray:
    """Leg lengths by (2): l_1 = |M - A|, l_2 = |M - B|, l_3 = |M - C|.

    Args:
        params: Parameter set (OA, OB).
        p: Point M (3,), m.

    Returns:
        (3,) lengths, m.
    """
    x, y, z = as_finite_vector(p, "p", 3)
    OA, OB = params.OA, params.OB
    return np.array([
        math.sqrt(x**2 + (y - OA) ** 2 + z**2),
        math.sqrt((x - OB) ** 2 + y**2 + z**2),
        math.sqrt((x + OB) ** 2 + y**2 + z**2),
    ])


def constructive_angle(p: Any) -> float:
    """The constructive angle (3): gamma = arctg(x_M / z_M), rad (z_M > 0 below the base)."""
    x, _, z = as_finite_vector(p, "p", 3)
    return math.atan(x / z)


def constraints(params: Parameters, q: Any) -> np.ndarray:
    """The ten holonomic constraints f_1..f_10 of (4), as printed (they check out).

    Args:
        params: Parameter set (OA, OB).
        q: Paper coordinates (16,) (rad, m).

    Returns:
        (10,) residuals: f_1, f_10 in rad, f_2..f_9 in m; all zero on the mechanism.
    """
    q = as_finite_vector(q, "q", 16)
    d, ph, (x, y, z), g, ll = q[_DEL], q[_PHI], q[6:9], q[_G], q[_L]
    cd, sd, cp, sp = np.cos(d), np.sin(d), np.cos(ph), np.sin(ph)
    OA, OB = params.OA, params.OB
    return np.array([
        ph[1] - ph[2],
        ll[2] * cd[2] - ll[1] * cd[1],
        ll[0] * cd[0] * cp[0] - ll[1] * cd[1] * cp[1],
        ll[2] * sd[2] - ll[1] * sd[1] - 2.0 * OB,
        ll[0] * sd[0] - ll[1] * sd[1] - OB,
        ll[0] * cd[0] * sp[0] - ll[1] * cd[1] * sp[1] - OA,
        math.sqrt(x**2 + (y - OA) ** 2 + z**2) - ll[0],
        math.sqrt((x - OB) ** 2 + y**2 + z**2) - ll[1],
        math.sqrt((x + OB) ** 2 + y**2 + z**2) - ll[2],
        g - math.atan(x / z),
    ])


def constraint_jacobian(params: Parameters, q: Any) -> np.ndarray:
    """The analytic Jacobian df/dq (10x16) of the constraints (4).

    Rows f_1..f_10, columns the 16 paper coordinates. Rows f_7..f_9 use the exact distance
    rho_i = |M - base_i| (equal to l_i on the mechanism).

    Args:
        params: Parameter set (OA, OB).
        q: Paper coordinates (16,).

    Returns:
        (10, 16) array (units: row unit / column unit).
    """
    q = as_finite_vector(q, "q", 16)
    d, ph, (x, y, z), ll = q[_DEL], q[_PHI], q[6:9], q[_L]
    cd, sd, cp, sp = np.cos(d), np.sin(d), np.cos(ph), np.sin(ph)
    OA, OB = params.OA, params.OB
    J = np.zeros((10, 16))
    d1, d2, d3, p1, p2, p3, l1, l2, l3 = 0, 1, 2, 3, 4, 5, 13, 14, 15
    J[0, p2], J[0, p3] = 1.0, -1.0
    J[1, d3], J[1, d2], J[1, l3], J[1, l2] = -ll[2] * sd[2], ll[1] * sd[1], cd[2], -cd[1]
    J[2, d1] = -ll[0] * sd[0] * cp[0]
    J[2, p1] = -ll[0] * cd[0] * sp[0]
    J[2, l1] = cd[0] * cp[0]
    J[2, d2] = ll[1] * sd[1] * cp[1]
    J[2, p2] = ll[1] * cd[1] * sp[1]
    J[2, l2] = -cd[1] * cp[1]
    J[3, d3], J[3, d2], J[3, l3], J[3, l2] = ll[2] * cd[2], -ll[1] * cd[1], sd[2], -sd[1]
    J[4, d1], J[4, d2], J[4, l1], J[4, l2] = ll[0] * cd[0], -ll[1] * cd[1], sd[0], -sd[1]
    J[5, d1] = -ll[0] * sd[0] * sp[0]
    J[5, p1] = ll[0] * cd[0] * cp[0]
    J[5, l1] = cd[0] * sp[0]
    J[5, d2] = ll[1] * sd[1] * sp[1]
    J[5, p2] = -ll[1] * cd[1] * cp[1]
    J[5, l2] = -cd[1] * sp[1]
    rel = np.array([[x, y - OA, z], [x - OB, y, z], [x + OB, y, z]])
    rho = np.linalg.norm(rel, axis=1)
    for i in range(3):
        J[6 + i, 6:9] = rel[i] / rho[i]
        J[6 + i, 13 + i] = -1.0
    r2 = x * x + z * z
    J[9, _G] = 1.0
    J[9, _X] = -z / r2
    J[9, _Z] = x / r2
    return J


def constraint_drift(params: Parameters, q: Any, v: Any) -> np.ndarray:
    """The drift (dJ/dt) v of the constraints (4): d^2 f/dt^2 = J a + drift.

    Args:
        params: Parameter set.
        q: Paper coordinates (16,).
        v: Their rates (16,).

    Returns:
        (10,) drift, units of f per s^2.
    """
    q, v = as_finite_vector(q, "q", 16), as_finite_vector(v, "v", 16)
    d, ph, (x, y, z), ll = q[_DEL], q[_PHI], q[6:9], q[_L]
    dd, dph, (dx, dy, dz), dl = v[_DEL], v[_PHI], v[6:9], v[_L]
    cd, sd, cp, sp = np.cos(d), np.sin(d), np.cos(ph), np.sin(ph)
    OA, OB = params.OA, params.OB

    # For g = l h(delta, phi): g'' = l'' h + (2 l' h' + l (v^T H_h v)) + l (grad h . a); the
    # bracket is the drift.
    def cc(i):  # h = cos d cos p
        hd = -sd[i] * cp[i] * dd[i] - cd[i] * sp[i] * dph[i]
        hh = (-cd[i] * cp[i] * dd[i] ** 2 + 2.0 * sd[i] * sp[i] * dd[i] * dph[i]
              - cd[i] * cp[i] * dph[i] ** 2)
        return 2.0 * dl[i] * hd + ll[i] * hh

    def cs(i):  # h = cos d sin p
        hd = -sd[i] * sp[i] * dd[i] + cd[i] * cp[i] * dph[i]
        hh = (-cd[i] * sp[i] * dd[i] ** 2 - 2.0 * sd[i] * cp[i] * dd[i] * dph[i]
              - cd[i] * sp[i] * dph[i] ** 2)
        return 2.0 * dl[i] * hd + ll[i] * hh

    def c(i):  # h = cos d
        return 2.0 * dl[i] * (-sd[i] * dd[i]) + ll[i] * (-cd[i] * dd[i] ** 2)

    def s(i):  # h = sin d
        return 2.0 * dl[i] * (cd[i] * dd[i]) + ll[i] * (-sd[i] * dd[i] ** 2)

    out = np.zeros(10)
    out[1] = c(2) - c(1)
    out[2] = cc(0) - cc(1)
    out[3] = s(2) - s(1)
    out[4] = s(0) - s(1)
    out[5] = cs(0) - cs(1)
    pdot = np.array([dx, dy, dz])
    for i, rel in enumerate((np.array([x, y - OA, z]), np.array([x - OB, y, z]),
                             np.array([x + OB, y, z]))):
        rho = float(np.linalg.norm(rel))
        rdot = float(rel @ pdot) / rho
        out[6 + i] = (float(pdot @ pdot) - rdot**2) / rho
    r2 = x * x + z * z
    num = z * dx - x * dz
    out[9] = 2.0 * num * (x * dx + z * dz) / r2**2
    return out


# ----------------------------------------------------------------------------------------------
# programmed angles (unnumbered, after (18)) and the kinematic state
# ----------------------------------------------------------------------------------------------
def programmed_angles(params: Parameters, lengths: Any, *, printed: bool) -> np.ndarray:
    """The programmed Cardan angles delta_i, phi_i in terms of the leg lengths.

    As printed (``printed=True``)::

        delta_1 = arcsin((l2^2 - l3^2) / (4 OB l1))
        delta_2 = arcsin((l2^2 - l3^2 + 4 OB^2) / (4 OB l2))
        delta_3 = arcsin((l2^2 - l3^2 - 4 OB^2) / (4 OB l3))
        phi_1   = arcsin[(OA^2 + OB^2 - (l2^2 + l3^2)) / (2 OA l1 cos delta_1)]
        phi_2   = arcsin[(-OA^2 + OB^2 - (l2^2 + l3^2)) / (2 OA l2 cos delta_2)]

    (phi_3 is not printed; f_1 of (4) gives phi_3 = phi_2, used in both forms.) Corrected
    (``printed=False``), from (2) solved for M, x_M = (l3^2 - l2^2)/(4 OB):
    the delta numerators change sign, and the phi numerators become
    OA^2 + OB^2 + l1^2 - (l2^2 + l3^2)/2 and -OA^2 + OB^2 + l1^2 - (l2^2 + l3^2)/2.

    Args:
        params: Parameter set (OA, OB).
        lengths: (l1, l2, l3), m.
        printed: Select the printed or the corrected formulas.

    Returns:
        (6,) array (delta_1..3, phi_1..3), rad. An arcsin argument outside [-1, 1] gives NaN
        (the printed phi formulas do so everywhere in the workspace).
    """
    l1, l2, l3 = as_finite_vector(lengths, "lengths", 3)
    OA, OB = params.OA, params.OB
    sign = 1.0 if printed else -1.0

    def asin(x):
        # corrected: an argument beyond +-1 by round-off only (1e-12) is clipped
        if not printed and 1.0 < abs(x) <= 1.0 + 1e-12:
            x = math.copysign(1.0, x)
        return math.asin(x) if abs(x) <= 1.0 else math.nan

    d1 = asin(sign * (l2**2 - l3**2) / (4 * OB * l1))
    d2 = asin(sign * (l2**2 - l3**2 + 4 * OB**2) / (4 * OB * l2))
    d3 = asin(sign * (l2**2 - l3**2 - 4 * OB**2) / (4 * OB * l3))
    if printed:
        n1 = OA**2 + OB**2 - (l2**2 + l3**2)
        n2 = -(OA**2) + OB**2 - (l2**2 + l3**2)
    else:
        n1 = OA**2 + OB**2 + l1**2 - 0.5 * (l2**2 + l3**2)
        n2 = -(OA**2) + OB**2 + l1**2 - 0.5 * (l2**2 + l3**2)
    p1 = asin(n1 / (2 * OA * l1 * math.cos(d1)))
    p2 = asin(n2 / (2 * OA * l2 * math.cos(d2)))
    return np.array([d1, d2, d3, p1, p2, p2])


@dataclass(frozen=True)
class PaperState:
    """A consistent motion in the paper's coordinates.

    Attributes:
        q: Coordinates (16,), rad and m.
        v: Rates (16,), rad/s and m/s.
        a: Accelerations (16,), rad/s^2 and m/s^2.
    """

    q: np.ndarray
    v: np.ndarray
    a: np.ndarray


def kinematic_state(params: Parameters, p: Any, dp: Any, ddp: Any,
                    gripper: Any = None) -> PaperState:
    """The paper's kinematic chain: (2), (3), the programmed angles and the rates from (4).

    Lengths from (2) and gamma from (3) with their time derivatives in closed form; delta_i,
    phi_i from the *corrected* programmed-angle formulas (the printed phi formulas are undefined,
    NaN, in the whole workspace, so a printed kinematic state does not exist; this is the
    documented exception to "never mixed" and is used by both routes of :func:`route`); the angle
    rates and accelerations from f_1..f_6 and f_10 of (4): J_U v_U = -J_K v_K and
    J_U a_U = -J_K a_K - ((dJ/dt) v)_U, with the unknowns U = (delta, phi, gamma) and the known
    K = (x, y, z, psi, alpha, beta, l) (f_7..f_9 hold by (2)).

    Args:
        params: Parameter set.
        p, dp, ddp: Position (m), velocity (m/s), acceleration (m/s^2) of M, each (3,).
        gripper: (psi, alpha, beta) rad held constant, or ``None`` for the packaging task's
            fixed gripper orientation psi = -gamma, alpha = beta = 0 (with its rates).

    Returns:
        :class:`PaperState`.

    Raises:
        SingularPoseError: The angle block of the constraint Jacobian is singular.
    """
    p, dp, ddp = (as_finite_vector(x, n, 3) for x, n in ((p, "p"), (dp, "dp"), (ddp, "ddp")))
    q = np.zeros(16)
    v = np.zeros(16)
    a = np.zeros(16)
    rel = p[None, :] - base_points(params)
    ll = leg_lengths(params, p)
    u = rel / ll[:, None]
    dl = u @ dp
    ddl = u @ ddp + (dp @ dp - dl**2) / ll
    q[6:9], v[6:9], a[6:9] = p, dp, ddp
    q[_L], v[_L], a[_L] = ll, dl, ddl
    q[0:6] = programmed_angles(params, ll, printed=False)
    if not np.all(np.isfinite(q[0:6])):
        raise SingularPoseError(f"the programmed angles are undefined at p = {p.tolist()} "
                                "(a leg lies in a coordinate plane of its Cardan joint)",
                                measure=0.0, threshold=0.0)
    q[_G] = constructive_angle(p)
    fixed = gripper is None
    if not fixed:
        q[10:13] = as_finite_vector(gripper, "gripper", 3)
    unknown = np.array([0, 1, 2, 3, 4, 5, 9])  # delta, phi, gamma (l are known from (2))
    known = np.setdiff1d(np.arange(16), unknown)
    rows = np.array([0, 1, 2, 3, 4, 5, 9])     # f1..f6, f10 (f7..f9 hold by (2))
    J = constraint_jacobian(params, q)
    Ju = J[np.ix_(rows, unknown)]
    if not np.all(np.isfinite(Ju)) or abs(np.linalg.det(Ju)) < 1e-300:
        raise SingularPoseError(f"the constraint Jacobian is singular at p = {p.tolist()}",
                                measure=0.0, threshold=0.0)
    Jk = J[np.ix_(rows, known)]
    v[unknown] = np.linalg.solve(Ju, -Jk @ v[known])
    if fixed:
        v[_PSI] = -v[_G]
    a[unknown] = np.linalg.solve(Ju, -Jk @ a[known] - constraint_drift(params, q, v)[rows])
    if fixed:
        q[_PSI], a[_PSI] = -q[_G], -a[_G]
    return PaperState(q, v, a)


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
    d, ph, (x, y, z), ll = q[_DEL], q[_PHI], q[6:9], q[_L]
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


def gripper_inertias(params: Parameters) -> dict[str, float]:
    """The paper's named inertias for the SPEC's isotropic bodies, kg m^2 (I_l in kg m).

    I_4z = I_node; I_5x = I_5y = I_5z = I_5; I_6x = I_6y = I_6z = I_6; I_7* = I_7; I_w* = I_w;
    I_betax = I_7x + I_wx, I_betay = I_7y + I_wy, I_betaz = I_7z + I_wz; I_l of (6); ``S2`` =
    m6 l_c6^2 + m7 l_c7^2 + m_w l_cw^2 (kg m^2).
    """
    I7, Iw = params.I_7, params.I_w
    out = {"I4z": params.I_node}
    for ax in "xyz":
        out[f"I5{ax}"] = params.I_5
        out[f"I6{ax}"] = params.I_6
        out[f"I7{ax}"] = I7
        out[f"Iw{ax}"] = Iw
        out[f"Ib{ax}"] = I7 + Iw
    out["Il"] = params.gripper_moment
    out["S2"] = (params.m6 * params.l_c6**2 + params.m7 * params.l_c7**2
                 + params.m_w * params.l_cw**2)
    return out


def _leg_terms(params: Parameters, q: np.ndarray, v: np.ndarray):
    d, ph, ll = q[_DEL], q[_PHI], q[_L]
    m1, m2, l0, g = params.m_housing, params.m_rod, params.l0, params.g
    Ipr = params.I_k + params.I_r + m2 * (ll - 0.5 * l0) ** 2      # I_ipr below (8)
    grav = (0.5 * m1 * l0 + m2 * (ll - 0.5 * l0)) * g             # (0.5 m_i1 l_i0 + m_i2 z_ci) g
    w2 = v[_PHI] ** 2 * np.cos(d) ** 2 + v[_DEL] ** 2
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
    dd, dph, dl = v[_DEL], v[_PHI], v[_L]
    rate = np.ones(3) if printed else dl       # the missing factor l_i' of (8), (9)
    M = params.total_node_mass
    out = np.zeros(16)
    out[_DEL] = (a[_DEL] + dph**2 * cd * sd) * Ipr + 2 * m2 * rate * dd * (ll - 0.5 * l0) \
        + grav * sd * cp                                                             # (8)
    out[_PHI] = (a[_PHI] * cd**2 - 2 * dph * dd * cd * sd) * Ipr \
        + 2 * m2 * rate * dph * cd**2 * (ll - 0.5 * l0) + grav * cd * sp               # (9)
    out[_X] = M * a[_X]                                                                # (10)
    out[_Y] = 0.0 if printed else M * a[_Y]                                            # (11)
    out[_Z] = M * a[_Z] - M * g                                                        # (12)
    out[_L] = m2 * a[_L] + 0.5 * m2 * w2 * (l0 - 2 * ll) - m2 * g * cd * cp \
        + params.xi * dl                                                               # (14)
    T = servo_torques(params, q, v, a, printed=printed, variant=variant)
    if T is not None:
        out[10:13] = T
        if variant == "full" and not printed:
            out[_G] = params.I_node * a[_G] + T[0]
    return out


def servo_torques(params: Parameters, q: Any, v: Any, a: Any, *, printed: bool,
                  variant: str = "full") -> np.ndarray | None:
    """The gripper servo torques (T_psi, T_alpha, T_beta) of (13), N m.

    As printed: (I_4z + I_5x + I_6z) psi'' = T_psi, T_alpha = T_beta = 0. Corrected, for the
    gripper held at its world orientation (gamma + psi = 0, alpha = beta = 0, all their rates
    zero: the packaging task): T_psi = I_l x_M'', T_alpha = -I_l y_M'', T_beta = 0, from
    Lagrange's equations of the full model under SPEC section 1 (the printed form has no term in
    the acceleration of M, and the node inertia I_4z does not belong to the psi equation).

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
    q, v, a = (as_finite_vector(x, n, 16) for x, n in ((q, "q"), (v, "v"), (a, "a")))
    ig = gripper_inertias(params)
    if printed:
        return np.array([(ig["I4z"] + ig["I5x"] + ig["I6z"]) * a[_PSI], 0.0, 0.0])
    if variant == "reduced":
        return None
    off = max(abs(q[_G] + q[_PSI]), abs(v[_G] + v[_PSI]), abs(a[_G] + a[_PSI]),
              *np.abs(q[11:13]), *np.abs(v[11:13]), *np.abs(a[11:13]))
    if off > 1e-9:
        raise ValueError("the corrected full-model servo torques are derived for the gripper held "
                         "at its world orientation (psi = -gamma, alpha = beta = 0 with their "
                         f"rates); this state is {off:.3g} rad (or /s, /s^2) away from it")
    return np.array([ig["Il"] * a[_X], -ig["Il"] * a[_Y], 0.0])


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
    base = m2 * a[_L] + 0.5 * m2 * w2 * (l0 - 2 * ll) - m2 * g * cd * cp
    fr = params.xi * v[_L]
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


# ----------------------------------------------------------------------------------------------
# (7), (19)-(21): the move and the controller
# ----------------------------------------------------------------------------------------------
def packaging_path(params: Parameters, t: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The packaging parabola (7) for M (SPEC section 4: c = -a x0, a from z(tau) = zk).

    x(t) = x0 + (xk - x0)(t/tau - sin(2 pi t/tau)/(2 pi)), y = y0, z = a x^2 + c x + z0.

    Args:
        params: Parameter set (x0, y0, z0, xk, zk, tau).
        t: Times (N,) or scalar, s.

    Returns:
        (p, dp, ddp), each (N, 3): m, m/s, m/s^2.
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))
    tau, x0, xk = params.tau, params.x0, params.xk
    w = 2 * math.pi / tau
    A = (params.zk - params.z0) / (xk * (xk - x0))
    C = -A * x0
    x = x0 + (xk - x0) * (t / tau - np.sin(w * t) / (2 * math.pi))
    dx = (xk - x0) * (1 - np.cos(w * t)) / tau
    ddx = (xk - x0) * w * np.sin(w * t) / tau
    z = A * x**2 + C * x + params.z0
    dz = (2 * A * x + C) * dx
    ddz = 2 * A * dx**2 + (2 * A * x + C) * ddx
    zero = np.zeros_like(t)
    return (np.column_stack([x, np.full_like(t, params.y0), z]),
            np.column_stack([dx, zero, dz]), np.column_stack([ddx, zero, ddz]))


def commanded_accelerations(params: Parameters, l_pr: Any, dl_pr: Any, ddl_pr: Any, l: Any,
                            dl: Any) -> np.ndarray:
    """The compensating law (20): l'' = l_pr'' + b1 (l_pr' - l') + b2 (l_pr - l), m/s^2.

    With it the deviation dl = l_pr - l obeys (19): dl'' + b1 dl' + b2 dl = 0.
    """
    l_pr, dl_pr, ddl_pr = (np.asarray(x, dtype=float) for x in (l_pr, dl_pr, ddl_pr))
    l, dl = np.asarray(l, dtype=float), np.asarray(dl, dtype=float)
    return ddl_pr + params.b1 * (dl_pr - dl) + params.b2 * (l_pr - l)


def voltages(params: Parameters, F: Any, dl: Any) -> np.ndarray:
    """The actuator voltages (21): u_i = (F_i + s l_i') / r, V (SPEC's r, s)."""
    return (np.asarray(F, dtype=float) + params.s * np.asarray(dl, dtype=float)) / params.r


def along_move(params: Parameters, t: Any, *, printed: bool, variant: str = "reduced",
               method: str = "lu") -> dict[str, Any]:
    """The paper's route along the packaging move (7) at times ``t``.

    Args:
        params: Parameter set.
        t: Times (N,), s.
        printed: Printed or corrected formulas.
        variant: ``"reduced"`` or ``"full"`` (see :func:`route`).
        method: ``"lu"`` or ``"cramer"``.

    Returns:
        dict with ``t`` (N,), ``l``, ``ldot``, ``F``, ``u`` (N, 3) (m, m/s, N, V),
        ``servo_torques`` (N, 3) N m or ``None``, ``lambda_`` (N, 10), ``gcf`` (N, 16),
        ``det``, ``cond`` (N,), ``q``, ``v``, ``a`` (N, 16).
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))
    P, dP, ddP = packaging_path(params, t)
    n = t.size
    out: dict[str, Any] = {"t": t}
    keys = {"l": 3, "ldot": 3, "F": 3, "lambda_": 10, "gcf": 16, "q": 16, "v": 16, "a": 16}
    for k, m in keys.items():
        out[k] = np.empty((n, m))
    out["det"], out["cond"] = np.empty(n), np.empty(n)
    torques = None
    for k in range(n):
        s = kinematic_state(params, P[k], dP[k], ddP[k])
        r = route(params, s.q, s.v, s.a, printed=printed, variant=variant, method=method)
        out["q"][k], out["v"][k], out["a"][k] = s.q, s.v, s.a
        out["l"][k], out["ldot"][k], out["F"][k] = s.q[_L], s.v[_L], r.F
        out["lambda_"][k], out["gcf"][k] = r.lambda_, r.generalized_constraint_force
        out["det"][k], out["cond"][k] = r.det, r.cond
        if r.servo_torques is not None and variant == "full":
            if torques is None:
                torques = np.empty((n, 3))
            torques[k] = r.servo_torques
    out["servo_torques"] = torques
    out["u"] = voltages(params, out["F"], out["ldot"])
    return out


# ----------------------------------------------------------------------------------------------
# (6) and the potential energy
# ----------------------------------------------------------------------------------------------
def reduced_inertias(params: Parameters, q: Any, *, printed: bool,
                     inertias: dict[str, float] | None = None) -> dict[str, float]:
    """The reduced inertias below (6): I_gamma, I_alpha, I_psi, I_beta (kg m^2), I_l (kg m).

    ``printed=True``: the printed formulas with the principal inertias ``inertias`` (keys of
    :func:`gripper_inertias`; default the SPEC's isotropic ones); I_beta is not printed and is
    taken as I_betaz. ``printed=False``: the diagonal entries of the mass matrix under SPEC
    section 1 (what the printed ones must equal; SPEC inertias, ``inertias`` must be ``None``).
    """
    q = as_finite_vector(q, "q", 16)
    if not printed:
        if inertias is not None:
            raise ValueError("the corrected reduced inertias use the SPEC's isotropic inertias")
        Mq = mass_matrix(params, q, printed=False)
        return {"I_gamma": Mq[_G, _G], "I_alpha": Mq[_AL, _AL], "I_psi": Mq[_PSI, _PSI],
                "I_beta": Mq[_BE, _BE], "I_l": params.gripper_moment}
    ig = gripper_inertias(params) if inertias is None else inertias
    return _printed_reduced_inertias(ig, q[_PSI], q[_AL], q[_BE])


def _printed_reduced_inertias(ig: dict[str, float], psi: float, al: float,
                              be: float) -> dict[str, float]:
    cps, sps, cal, sal, cbe, sbe = (math.cos(psi), math.sin(psi), math.cos(al), math.sin(al),
                                    math.cos(be), math.sin(be))
    S2 = ig["S2"]
    I_psi = ig["I6z"] + S2 + ig["Ibx"] * sbe**2 + ig["Iby"] * cbe**2
    I_gamma = (ig["I4z"] + S2 * (cps**2 * cal**2 + sps**2)
               + ((ig["I6x"] + ig["I7z"] + ig["Iwz"]) * cps**2 + ig["I6y"] * sps**2
                  + ig["I5y"]) * sal**2
               + (ig["I6z"] + ig["I5x"]) * cal**2
               + (ig["Ibx"] * sal**2 * sps**2 + ig["Iby"] * cal**2) * cbe**2)
    I_alpha = (ig["I5z"] + (ig["I6x"] + ig["I7z"] + ig["Iwz"]) * sps**2
               + (S2 + ig["I6y"] + ig["Iby"] * sbe**2 + ig["Ibx"] * cbe**2) * cps**2)
    return {"I_gamma": I_gamma, "I_alpha": I_alpha, "I_psi": I_psi, "I_beta": ig["Ibz"],
            "I_l": ig["Il"]}


def _legs_kinetic(params: Parameters, q: np.ndarray, v: np.ndarray) -> float:
    d, ll = q[_DEL], q[_L]
    m2 = params.m_rod
    Ipr = params.I_k + params.I_r + m2 * (ll - 0.5 * params.l0) ** 2
    return 0.5 * float(np.sum(m2 * v[_L] ** 2
                              + Ipr * (v[_DEL] ** 2 + v[_PHI] ** 2 * np.cos(d) ** 2)))


def _printed_gripper_kinetic(ig: dict[str, float], q: np.ndarray, v: np.ndarray, *,
                             fix_beta_terms: bool) -> float:
    """The node and gripper terms of (6) (after the legs and 0.5 M |v_M|^2), J.

    ``fix_beta_terms`` replaces the three link-7/payload coefficients that are wrong for every
    joint order (in I_gamma, at alpha' gamma' and at gamma' psi') by their correct forms for the
    order gamma -> alpha -> psi -> beta; every other term is kept as printed.
    """
    g, psi, al, be = q[_G], q[_PSI], q[_AL], q[_BE]
    dg, dps, dal, dbe = v[_G], v[_PSI], v[_AL], v[_BE]
    dx, dy, dz = v[6:9]
    cg, sg, cps, sps = math.cos(g), math.sin(g), math.cos(psi), math.sin(psi)
    cal, sal, cbe, sbe = math.cos(al), math.sin(al), math.cos(be), math.sin(be)
    Il, S2, Ibx, Iby, Ibz = ig["Il"], ig["S2"], ig["Ibx"], ig["Iby"], ig["Ibz"]
    ri = _printed_reduced_inertias(ig, psi, al, be)
    if fix_beta_terms:
        x7 = sps * sal * cbe + cal * sbe        # the gamma axis on link 7's x, y axes
        y7 = cal * cbe - sps * sal * sbe
        I_gamma = ri["I_gamma"] - (Ibx * sal**2 * sps**2 + Iby * cal**2) * cbe**2 \
            + Ibx * x7**2 + Iby * y7**2
        c_ag = ((S2 + ig["I6y"] - ig["I6x"] + Ibx * cbe**2 + Iby * sbe**2 - Ibz) * sal * sps
                + (Ibx - Iby) * cal * cbe * sbe) * cps
        c_gp = ((S2 + ig["I6z"]) * cal + (Ibx - Iby) * sps * sal * sbe * cbe
                + (Ibx * sbe**2 + Iby * cbe**2) * cal)
    else:
        I_gamma = ri["I_gamma"]
        c_ag = ((S2 + ig["I6y"] - ig["I6x"] + Ibx * cbe**2 - Ibz) * sal * sps
                - Iby * cal * cbe * sbe) * cps
        c_gp = (S2 + ig["I6z"]) * cal + (Ibx * sps * sal * sbe + Iby * cal * cbe) * cbe
    T = 0.5 * (I_gamma * dg**2 + ri["I_alpha"] * dal**2 + ri["I_psi"] * dps**2
               + ri["I_beta"] * dbe**2)
    T += ((dx * cg - dz * sg) * cps * cal - (dx * sg + dz * cg) * sps) * Il * dg
    T -= ((dx * sg + dz * cg) * sal + cal * dy) * Il * cps * dal
    T += ((dx * cg - dz * sg) * cps - (dx * sg + dz * cg) * sps * cal + sps * sal * dy) * Il * dps
    T += c_ag * dal * dg
    T += c_gp * dg * dps
    T += (Ibx - Iby) * cps * cbe * sbe * dps * dal
    T -= Ibz * cps * sal * dg * dbe
    T += Ibz * sps * dal * dbe
    return T


def kinetic_energy(params: Parameters, q: Any, v: Any, *, printed: bool,
                   inertias: dict[str, float] | None = None) -> float:
    """The kinetic energy T of the full mechanism, J.

    ``printed=True``: (6) term by term as printed, with the reduced inertias below it and the
    principal inertias ``inertias`` (default the SPEC's isotropic ones, :func:`gripper_inertias`).

    ``printed=False``: T under SPEC section 1 (isotropic node and gripper inertias), in closed
    form, with theta = gamma + psi::

        T = legs of (6) + 0.5 M |v_M|^2
            + I_l [theta' cos a (x' cos theta - z' sin theta)
                   - alpha' (sin a (x' sin theta + z' cos theta) + cos a y')]
            + 0.5 S2 (theta'^2 cos^2 a + alpha'^2) + 0.5 I_node gamma'^2 + 0.5 I_5 theta'^2
            + 0.5 I_6 (theta'^2 + alpha'^2)
            + 0.5 (I_7 + I_w) (theta'^2 + alpha'^2 + beta'^2 - 2 sin a theta' beta')

    (a = alpha, S2 = m6 l_c6^2 + m7 l_c7^2 + m_w l_cw^2).

    Args:
        params: Parameter set.
        q, v: Paper coordinates and rates (16,).
        printed: Printed or corrected.
        inertias: For ``printed=True`` only: principal inertias by the keys of
            :func:`gripper_inertias`.
    """
    q, v = as_finite_vector(q, "q", 16), as_finite_vector(v, "v", 16)
    if inertias is not None and not printed:
        raise ValueError("the corrected kinetic energy uses the SPEC's isotropic inertias")
    pdot = v[6:9]
    T = _legs_kinetic(params, q, v) + 0.5 * params.total_node_mass * float(pdot @ pdot)
    if printed:
        ig = gripper_inertias(params) if inertias is None else inertias
        return T + _printed_gripper_kinetic(ig, q, v, fix_beta_terms=False)
    ig = gripper_inertias(params)
    th, al = q[_G] + q[_PSI], q[_AL]
    dg, dth, dal, dbe = v[_G], v[_G] + v[_PSI], v[_AL], v[_BE]
    dx, dy, dz = pdot
    ct, st, ca, sa = math.cos(th), math.sin(th), math.cos(al), math.sin(al)
    T += ig["Il"] * (dth * ca * (dx * ct - dz * st) - dal * (sa * (dx * st + dz * ct) + ca * dy))
    T += 0.5 * ig["S2"] * (dth**2 * ca**2 + dal**2)
    T += 0.5 * (params.I_node * dg**2 + params.I_5 * dth**2 + params.I_6 * (dth**2 + dal**2)
                + (params.I_7 + params.I_w) * (dth**2 + dal**2 + dbe**2 - 2 * sa * dth * dbe))
    return T


def kinetic_energy_paper_order(params: Parameters, q: Any, v: Any,
                               inertias: dict[str, float] | None = None) -> float:
    """(6) corrected for the joint order it is written in, J.

    The printed (6) and potential energy fit the joint order gamma (about y) -> alpha (about the
    node's x) -> psi (about the moved y) -> beta (about the gripper axis), gripper axis
    Ry(gamma) Rx(alpha) Ry(psi) e_z, with the paper's principal-axis labels (link 5: I_5z on the
    alpha axis; link 6: I_6z on the psi axis, I_6x on the gripper axis; link 7 + payload: I_betaz on
    the gripper axis) -- except for three link-7/payload coefficients, which are wrong under any
    order. This is (6) with those three replaced (``tests/test_paper.py`` checks it against a
    rigid-body computation with anisotropic inertias)::

        I_gamma:  [I_bx s^2a s^2p + I_by c^2a] c^2b
                  -> I_bx (sp sa cb + ca sb)^2 + I_by (ca cb - sp sa sb)^2
        a'g':     [(S2 + I_6y - I_6x + I_bx c^2b - I_bz) sa sp - I_by ca cb sb] cp
                  -> [(S2 + I_6y - I_6x + I_bx c^2b + I_by s^2b - I_bz) sa sp
                      + (I_bx - I_by) ca cb sb] cp
        g'p':     (S2 + I_6z) ca + (I_bx sp sa sb + I_by ca cb) cb
                  -> (S2 + I_6z) ca + (I_bx - I_by) sp sa sb cb + (I_bx s^2b + I_by c^2b) ca

    (a = alpha, b = beta, p = psi; s, c = sin, cos).

    Args:
        params: Parameter set.
        q, v: Paper coordinates and rates (16,).
        inertias: Principal inertias by the keys of :func:`gripper_inertias` (default the SPEC's).
    """
    q, v = as_finite_vector(q, "q", 16), as_finite_vector(v, "v", 16)
    ig = gripper_inertias(params) if inertias is None else inertias
    pdot = v[6:9]
    T = _legs_kinetic(params, q, v) + 0.5 * params.total_node_mass * float(pdot @ pdot)
    return T + _printed_gripper_kinetic(ig, q, v, fix_beta_terms=True)


def potential_energy(params: Parameters, q: Any, *, printed: bool) -> float:
    """The potential energy P of the full mechanism (z down), J.

    As printed: P = I_l (sin psi sin gamma - cos psi cos alpha cos gamma) g - M g z_M
    - sum_n (0.5 m_n1 l_n0 + m_n2 z_cn) g cos delta_n cos phi_n. Corrected under SPEC section 1
    (gripper axis Ry(gamma) Ry(psi) Rx(alpha) e_z): the gripper term is
    -I_l g cos(alpha) cos(gamma + psi), i.e. sin psi sin gamma takes the factor cos alpha.
    """
    q = as_finite_vector(q, "q", 16)
    d, ph, ll = q[_DEL], q[_PHI], q[_L]
    g_, psi, al, z = q[_G], q[_PSI], q[_AL], q[_Z]
    g = params.g
    legs = float(np.sum((0.5 * params.m_housing * params.l0 + params.m_rod * (ll - 0.5 * params.l0))
                        * g * np.cos(d) * np.cos(ph)))
    Il = params.gripper_moment
    if printed:
        grip = Il * (math.sin(psi) * math.sin(g_) - math.cos(psi) * math.cos(al) * math.cos(g_)) * g
    else:
        grip = -Il * g * math.cos(al) * math.cos(g_ + psi)
    return grip - params.total_node_mass * g * z - legs


def mass_matrix(params: Parameters, q: Any, *, printed: bool, convention: str = "spec",
                inertias: dict[str, float] | None = None) -> np.ndarray:
    """The 16x16 mass matrix of a kinetic energy, T = 0.5 v^T M(q) v, by exact polarization.

    Args:
        params: Parameter set.
        q: Paper coordinates (16,).
        printed: ``True``: of the printed (6); ``False``: of the corrected T.
        convention: For ``printed=False``: ``"spec"`` (:func:`kinetic_energy`) or
            ``"paper-order"`` (:func:`kinetic_energy_paper_order`).
        inertias: For ``printed=True`` or ``"paper-order"``: principal inertias (keys of
            :func:`gripper_inertias`; default the SPEC's).

    Returns:
        (16, 16) symmetric array (kg, kg m, kg m^2 by entry).
    """
    q = as_finite_vector(q, "q", 16)
    if printed:
        def T(w):
            return kinetic_energy(params, q, w, printed=True, inertias=inertias)
    elif convention == "spec":
        def T(w):
            return kinetic_energy(params, q, w, printed=False)
    elif convention == "paper-order":
        def T(w):
            return kinetic_energy_paper_order(params, q, w, inertias)
    else:
        raise ValueError(f"convention must be 'spec' or 'paper-order', got {convention!r}")
    E = np.eye(16)
    diag = np.array([2.0 * T(E[i]) for i in range(16)])
    Mq = np.diag(diag)
    for i in range(16):
        for j in range(i + 1, 16):
            Mq[i, j] = Mq[j, i] = T(E[i] + E[j]) - 0.5 * (diag[i] + diag[j])
    return Mq


# ----------------------------------------------------------------------------------------------
# (15) numerics: exact reference and the Cramer study
# ----------------------------------------------------------------------------------------------
def exact_solve(A: Any, c: Any) -> np.ndarray:
    """The exact solution of A x = c for the float64 data, rounded once to float64.

    Gaussian elimination in rational arithmetic (:class:`fractions.Fraction`), so that the only
    error is the final rounding: the reference against which Cramer's rule and LU are measured.
    """
    from fractions import Fraction

    A = np.asarray(A, dtype=float)
    c = np.asarray(c, dtype=float)
    n = A.shape[0]
    M = [[Fraction(float(A[i, j])) for j in range(n)] + [Fraction(float(c[i]))] for i in range(n)]
    for k in range(n):
        piv = next((i for i in range(k, n) if M[i][k] != 0), None)
        if piv is None:
            raise SingularPoseError("the matrix is exactly singular", measure=0.0, threshold=0.0)
        M[k], M[piv] = M[piv], M[k]
        for i in range(k + 1, n):
            if M[i][k] != 0:
                f = M[i][k] / M[k][k]
                M[i] = [a - f * b for a, b in zip(M[i], M[k], strict=True)]
    x = [Fraction(0)] * n
    for i in range(n - 1, -1, -1):
        acc = M[i][n] - sum(M[i][j] * x[j] for j in range(i + 1, n))
        x[i] = acc / M[i][i]
    return np.array([float(xi) for xi in x])


def cramer_study(params: Parameters, heights: Any = (0.9, 1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6,
                                                     1e-7, 1e-8),
                 n_rhs: int = 4, seed: int = 0) -> dict[str, np.ndarray]:
    """Where Cramer's rule (15) loses digits: towards the singularity z_M -> 0 (M in the base
    plane).

    At M = (0.05, 0.0696, z) for each height z (outside the stroke for small z, but the algebra
    is defined), the lambda-system of a motion with random velocity (0.1 m/s) and acceleration
    (1 m/s^2), and ``n_rhs`` random free-term vectors, are solved by Cramer and by LU, and
    compared with :func:`exact_solve`.

    Returns:
        dict of (K,) arrays: ``z`` (m), ``cond``, ``det``, ``lu``, ``cramer`` (largest normwise
        relative error over the right-hand sides, max|x - x_exact| / max|x_exact|).
    """
    rng = np.random.default_rng(seed)
    rows: dict[str, list[float]] = {k: [] for k in ("z", "cond", "det", "lu", "cramer")}
    for z in heights:
        p = np.array([0.05, params.y0, float(z)])
        s = kinematic_state(params, p, 0.1 * rng.standard_normal(3), rng.standard_normal(3))
        A = system_matrix(params, s.q)
        rhs = [equation_lhs(params, s.q, s.v, s.a, printed=False)[DEPENDENT]]
        rhs += [rng.standard_normal(10) for _ in range(n_rhs)]
        err = {"lu": 0.0, "cramer": 0.0}
        for c in rhs:
            x = exact_solve(A, c)
            for m in err:
                e = np.abs(solve_multipliers(A, c, method=m) - x).max() / np.abs(x).max()
                err[m] = max(err[m], float(e))
        rows["z"].append(float(z))
        rows["cond"].append(float(np.linalg.cond(A)))
        rows["det"].append(float(np.linalg.det(A)))
        rows["lu"].append(err["lu"])
        rows["cramer"].append(err["cramer"])
    return {k: np.array(v) for k, v in rows.items()}


# ----------------------------------------------------------------------------------------------
# evidence against Pinocchio, and the report
# ----------------------------------------------------------------------------------------------
def random_points(params: Parameters, n: int, seed: int = 0) -> np.ndarray:
    """``n`` random points M (n, 3), m, inside the workspace with a 10 mm stroke margin.

    Drawn uniformly in x in [-0.2, 0.35], y in [-0.15, 0.25], z in [0.8, 1.15] m and kept when
    every leg length lies within [l_min + 0.01, l_max - 0.01] and the pose passes
    :func:`tripod.kinematics.check_point`.
    """
    from .exceptions import TripodError
    from .kinematics import check_point

    rng = np.random.default_rng(seed)
    out: list[np.ndarray] = []
    while len(out) < n:
        p = rng.uniform([-0.2, -0.15, 0.8], [0.35, 0.25, 1.15])
        ll = leg_lengths(params, p)
        if np.any(ll < params.l_min + 0.01) or np.any(ll > params.l_max - 0.01):
            continue
        try:
            check_point(params, p)
        except TripodError:
            continue
        out.append(p)
    return np.array(out)


def _pin_mass_matrix(robot: Any, q: np.ndarray) -> np.ndarray:
    """Pinocchio's mass matrix in paper order, by polarization of ``robot.energy``."""
    nv = robot.model.nv
    E = np.eye(nv)
    diag = np.array([2.0 * robot.energy(q, E[i])[0] for i in range(nv)])
    M = np.diag(diag)
    for i in range(nv):
        for j in range(i + 1, nv):
            M[i, j] = M[j, i] = robot.energy(q, E[i] + E[j])[0] - 0.5 * (diag[i] + diag[j])
    out = np.zeros((16, 16))
    idx = robot.coords.index
    present = np.flatnonzero(idx >= 0)
    out[np.ix_(present, present)] = M[np.ix_(idx[present], idx[present])]
    return out


def evidence(params: Parameters | None = None, *, samples: int = 161, n_random: int = 24,
             seed: int = 0) -> dict[str, Any]:
    """Every number of ``docs/errata.md``: the paper's formulas against the Pinocchio model.

    Along the packaging move (``samples`` times of the project's
    :class:`tripod.trajectories.PackagingParabola`) and at ``n_random`` random consistent motions
    (:func:`random_points`, velocities within +-0.3 m/s, accelerations within +-3 m/s^2 per axis;
    for the energies random gripper angles within +-1 rad and rates within +-2 rad/s), each
    quantity is the largest absolute error (SI units) of the printed and of the corrected formula.

    Returns:
        dict: ``"rows"``: list of dicts (``eq``, ``quantity``, ``printed_move``,
        ``printed_random``, ``corrected`` (largest over both sets), ``unit``, ``test``; a
        value is ``None`` where not evaluated); ``"errors"``: the raw dict behind them;
        ``"move"``: arrays along the move (``t``, ``cond``, ``det``, and the ``lu`` and
        ``cramer`` errors against :func:`exact_solve`); ``"cramer"``: :func:`cramer_study`;
        ``"peaks"``: peak values along the move (Pinocchio).
    """
    import pinocchio as pin

    from .robot import Tripod
    from .trajectories import PackagingParabola

    params = params or Parameters()
    rng = np.random.default_rng(seed)
    red, full = Tripod("reduced", params=params), Tripod("full", params=params)
    t = np.linspace(0.0, params.tau, samples)
    Pm, dPm, ddPm = PackagingParabola.from_params(params).sample_many(t)
    P7, dP7, ddP7 = packaging_path(params, t)
    pts = random_points(params, n_random, seed)
    motions = [("move", (Pm[k], dPm[k], ddPm[k])) for k in range(samples)]
    motions += [("rand", (p, rng.uniform(-0.3, 0.3, 3), rng.uniform(-3.0, 3.0, 3))) for p in pts]
    err: dict[str, float] = {}

    def upd(key, where, value):
        k = f"{key}|{where}"
        err[k] = max(err.get(k, 0.0), float(np.max(np.abs(value))))

    move_lu, move_cr = [], []
    finite = {"printed": 0, "corrected": 0}
    h = 1e-6
    for where, (p, dp, ddp) in motions:
        s = kinematic_state(params, p, dp, ddp)
        qr, vr, ar = red.state_from_point(p, dp, ddp)
        x, w, acc = red.paper_state(qr, vr, ar)
        upd("kinematic state", where, np.concatenate([s.q - x, s.v - w, s.a - acc]))
        upd("(2)", where, leg_lengths(params, p) - red.lengths(qr))
        qf, vf, af = full.state_from_point(p, dp, ddp)
        upd("(3)", where, constructive_angle(p) - full.to_paper(qf)[_G])
        upd("(4) f", where, constraints(params, full.to_paper(qf)))
        pin.forwardKinematics(full.model, full.data, qf)
        for i in range(3):
            R = full.data.oMi[full.model.getJointId(f"leg{i + 1}_delta")].rotation
            upd("(1)", where, direction_cosines(x[i], x[3 + i]) - R.T)
        J = constraint_jacobian(params, x)
        upd("(5)", where, multiplier_matrix(params, x) - J.T)
        fd = np.column_stack([(constraints(params, x + h * e) - constraints(params, x - h * e))
                              / (2 * h) for e in np.eye(16)])
        upd("(4) J", where, J - fd)
        for pr in (True, False):
            tag = "printed" if pr else "corrected"
            ang = programmed_angles(params, x[_L], printed=pr)
            finite[tag] += int(np.isfinite(ang[3:5]).sum())
            upd(f"delta {tag}", where, ang[:3] - x[:3])
            if not pr:
                upd("phi corrected", where, ang[3:] - x[3:6])
        upd("delta sign", where, programmed_angles(params, x[_L], printed=True)[:3] + x[:3])
        xd = x.copy()
        xd[:3] = programmed_angles(params, x[_L], printed=True)[:3]
        upd("delta in (4)", where, constraints(params, xd))
        # left-hand sides against Pinocchio's rnea, plus the rod friction on l_i
        tau = red.to_paper(pin.rnea(red.model, red.data, qr, vr, ar))
        tau[_L] += params.xi * w[_L]
        idr = red.inverse_dynamics(qr, vr, ar)
        gcf = red.to_paper(idr.generalized_constraint_force)
        idf = full.inverse_dynamics(qf, vf, af)
        gcf_f = full.to_paper(idf.generalized_constraint_force)
        present = red.coords.present
        for pr in (True, False):
            tag = "printed" if pr else "corrected"
            lhs = equation_lhs(params, x, w, acc, printed=pr)
            for eq, sl in (("(8)", _DEL), ("(9)", _PHI), ("(10)", _X), ("(11)", _Y),
                           ("(12)", _Z), ("(14)", _L)):
                upd(f"{eq} {tag}", where, lhs[sl] - tau[sl])
            r = route(params, x, w, acc, printed=pr)
            for i in range(3):
                upd(f"F{i + 1} {tag}", where, r.F[i] - idr.F[i])
            if pr:
                # the part of the printed error that is not the friction terms of (16)-(18):
                # the missing l_i' of (8), (9) (and (11)) acting through lambda
                fric = params.xi * w[_L] * np.array([-2.0, 0.0, -1.0])
                upd("F printed non-friction", where, r.F - idr.F - fric)
            upd(f"gcf reduced {tag}", where, (r.generalized_constraint_force - gcf)[present])
            rf = route(params, x, w, acc, printed=pr, variant="full")
            upd(f"F full {tag}", where, rf.F - idf.F)
            upd(f"gcf full {tag}", where, rf.generalized_constraint_force - gcf_f)
            for j, name in enumerate(("T_psi", "T_alpha", "T_beta")):
                upd(f"{name} {tag}", where, rf.servo_torques[j] - idf.servo_torques[j])
            if not pr:
                upd("simplification", where, r.F - idf.F)
                upd("peak F", where, idr.F)
                upd("peak T_psi", where, idf.servo_torques[0])
        if where == "move":
            A = system_matrix(params, x)
            c = equation_lhs(params, x, w, acc, printed=False)[DEPENDENT]
            xe = exact_solve(A, c)
            n = np.abs(xe).max()
            move_lu.append(np.abs(solve_multipliers(A, c, method="lu") - xe).max() / n)
            move_cr.append(np.abs(solve_multipliers(A, c, method="cramer") - xe).max() / n)
            k = len(move_lu) - 1
            upd("(7)", where, np.concatenate([P7[k] - p, dP7[k] - dp, ddP7[k] - ddp]))
    # --- energies on random full-model states -----------------------------------------------
    for p in pts:
        grip = rng.uniform(-1.0, 1.0, 3)
        q, v, _ = full.state_from_point(p, rng.uniform(-0.3, 0.3, 3), np.zeros(3), gripper=grip,
                                        dgripper=rng.uniform(-2.0, 2.0, 3))
        x, w = full.to_paper(q), full.to_paper(v)
        T, V = full.energy(q, v)
        for pr in (True, False):
            tag = "printed" if pr else "corrected"
            Tp = kinetic_energy(params, x, w, printed=pr)
            upd(f"(6) {tag}", "rand", Tp - T)
            upd(f"(6) rel {tag}", "rand", (Tp - T) / T)
            upd(f"P {tag}", "rand", potential_energy(params, x, printed=pr) - V)
        Mpin = _pin_mass_matrix(full, q)
        for pr in (True, False):
            tag = "printed" if pr else "corrected"
            upd(f"M {tag}", "rand", mass_matrix(params, x, printed=pr) - Mpin)
            ri = reduced_inertias(params, x, printed=pr)
            for name, i in (("I_gamma", _G), ("I_alpha", _AL), ("I_psi", _PSI), ("I_beta", _BE)):
                upd(f"{name} {tag}", "rand", ri[name] - Mpin[i, i])
    # --- (6) and P in the paper's joint order (anisotropic inertias) --------------------------
    iso = gripper_inertias(params)
    hb = 1e-6
    for p in pts[:8]:
        ig = dict(iso)
        for body in "4567w":
            for ax in "xyz":
                ig[f"I{body}{ax}"] = float(rng.uniform(0.0005, 0.01))
        for ax in "xyz":
            ig[f"Ib{ax}"] = ig[f"I7{ax}"] + ig[f"Iw{ax}"]
        x = kinematic_state(params, p, np.zeros(3), np.zeros(3)).q
        x[10:13] = rng.uniform(-1.0, 1.0, 3)
        Mp = mass_matrix(params, x, printed=True, inertias=ig)
        Mo = mass_matrix(params, x, printed=False, convention="paper-order", inertias=ig)
        beta_terms = np.zeros((16, 16), dtype=bool)
        beta_terms[_G, [_G, _PSI, _AL]] = beta_terms[[_G, _PSI, _AL], _G] = True
        upd("(6) order other", "rand", (Mp - Mo)[~beta_terms])
        upd("(6) order beta", "rand", (Mp - Mo)[beta_terms])
        x0 = x.copy()
        x0[_BE] = 0.0
        upd("(6) order beta=0", "rand", mass_matrix(params, x0, printed=True, inertias=ig)
            - mass_matrix(params, x0, printed=False, convention="paper-order", inertias=ig))
        v = np.zeros(16)
        v[6:13] = rng.uniform(-1.0, 1.0, 7)
        e = np.zeros(16)
        e[_BE] = hb
        upd("(6) dT/dbeta printed", "rand", (kinetic_energy(params, x + e, v, printed=True)
                                            - kinetic_energy(params, x - e, v, printed=True))
            / (2 * hb))
        upd("(6) dT/dbeta corrected", "rand", (kinetic_energy(params, x + e, v, printed=False)
                                              - kinetic_energy(params, x - e, v, printed=False))
            / (2 * hb))
        a_ax = np.array([math.cos(x[_G]) * math.sin(x[_PSI])
                         + math.sin(x[_G]) * math.cos(x[_AL]) * math.cos(x[_PSI]),
                         -math.sin(x[_AL]) * math.cos(x[_PSI]),
                         -math.sin(x[_G]) * math.sin(x[_PSI])
                         + math.cos(x[_G]) * math.cos(x[_AL]) * math.cos(x[_PSI])])
        P_order = (potential_energy(params, x, printed=False)
                   - params.gripper_moment * params.g * (a_ax[2] - math.cos(x[_AL])
                                                         * math.cos(x[_G] + x[_PSI])))
        upd("P order", "rand", potential_energy(params, x, printed=True) - P_order)
    # --- (19)-(21) -------------------------------------------------------------------------------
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
    upd("(19)-(20)", "move", np.array(dev) - 1e-3 * (1 + w0 * tt) * np.exp(-w0 * tt))
    cor = along_move(params, t, printed=False)
    prt = along_move(params, t, printed=True)
    u_pin = np.empty((samples, 3))
    for k in range(samples):
        qr, vr, ar = red.state_from_point(*motions[k][1])
        u_pin[k] = voltages(params, red.inverse_dynamics(qr, vr, ar).F, red.length_rates(qr, vr))
    upd("(21) printed", "move", prt["u"] - u_pin)
    upd("(21) corrected", "move", cor["u"] - u_pin)

    rows: list[dict[str, Any]] = []
    T_ = "tests/test_paper.py::"

    def get(key, where):
        return err.get(f"{key}|{where}")

    def row(eq, quantity, kp, kc, unit, test, move_only=False, rand_only=False):
        pm = None if rand_only else get(kp, "move")
        prr = None if move_only else get(kp, "rand")
        vals = [v for v in (get(kc, "move"), get(kc, "rand")) if v is not None]
        rows.append({"eq": eq, "quantity": quantity, "printed_move": pm, "printed_random": prr,
                     "corrected": max(vals) if vals else None, "unit": unit, "test": T_ + test})

    row("(1)", "direction cosines vs Pinocchio's R_i^T", "(1)", "(1)", "-",
        "test_eq1_direction_cosines")
    row("(2)", "leg lengths vs Pinocchio", "(2)", "(2)", "m", "test_eq2_eq3_lengths_and_gamma")
    row("(3)", "gamma vs Pinocchio", "(3)", "(3)", "rad", "test_eq2_eq3_lengths_and_gamma")
    row("(4)", "max |f_k| at Pinocchio's IK poses", "(4) f", "(4) f", "m, rad",
        "test_eq4_constraints_vanish_at_pinocchio_poses")
    row("(4)", "analytic Jacobian vs central differences, h = 1e-6", "(4) J", "(4) J", "-",
        "test_eq4_jacobian_and_drift_vs_finite_differences")
    row("(5)", "b_1..b_16 coefficients vs (df/dq)^T", "(5)", "(5)", "-",
        "test_eq5_b_coefficients_are_jacobian_transpose")
    row("(6)", "kinetic energy vs Pinocchio (full)", "(6) printed", "(6) corrected", "J",
        "test_eq6_kinetic_energy_vs_pinocchio", rand_only=True)
    row("(6)", "kinetic energy vs Pinocchio, relative", "(6) rel printed", "(6) rel corrected",
        "-", "test_eq6_kinetic_energy_vs_pinocchio", rand_only=True)
    row("(6)", "mass-matrix entries vs Pinocchio", "M printed", "M corrected", "kg m^2 etc.",
        "test_eq6_kinetic_energy_vs_pinocchio", rand_only=True)
    for name in ("I_gamma", "I_alpha", "I_psi", "I_beta"):
        row("below (6)", f"{name} vs Pinocchio's mass matrix", f"{name} printed",
            f"{name} corrected", "kg m^2", "test_reduced_inertias_vs_pinocchio", rand_only=True)
    row("P", "potential energy vs Pinocchio (full)", "P printed", "P corrected", "J",
        "test_potential_energy_vs_pinocchio", rand_only=True)
    row("(6)", "printed vs (6) in the order gamma-alpha-psi-beta, anisotropic, beta = 0",
        "(6) order beta=0", "(6) order beta=0", "kg m^2 etc.",
        "test_printed_6_fits_joint_order_gamma_alpha_psi_beta", rand_only=True)
    row("(6)", "same, beta != 0, all entries but I_gamma, (a'g'), (g'p')", "(6) order other",
        "(6) order other", "kg m^2 etc.", "test_printed_6_fits_joint_order_gamma_alpha_psi_beta",
        rand_only=True)
    row("(6)", "same, beta != 0, the entries I_gamma, (a'g'), (g'p')", "(6) order beta",
        "(6) order beta", "kg m^2", "test_printed_6_fits_joint_order_gamma_alpha_psi_beta",
        rand_only=True)
    row("(6)", "dT/dbeta, isotropic link 7 and payload (must be 0 in any joint order)",
        "(6) dT/dbeta printed", "(6) dT/dbeta corrected", "J/rad",
        "test_printed_6_and_13_cannot_be_reconciled", rand_only=True)
    row("P", "printed vs P in the order gamma-alpha-psi-beta", "P order", "P order", "J",
        "test_potential_energy_vs_pinocchio", rand_only=True)
    row("(7)", "(p, p', p'') vs trajectories.PackagingParabola", "(7)", "(7)", "m, m/s, m/s^2",
        "test_eq7_packaging_path", move_only=True)
    for eq, what, unit in (("(8)", "delta_i", "N m"), ("(9)", "phi_i", "N m"),
                           ("(10)", "x_M", "N"), ("(11)", "y_M", "N"), ("(12)", "z_M", "N"),
                           ("(14)", "l_i", "N")):
        row(eq, f"left-hand side, {what} rows, vs Pinocchio's rnea", f"{eq} printed",
            f"{eq} corrected", unit, "test_eq8_14_left_hand_sides_vs_pinocchio")
    for name in ("T_psi", "T_alpha", "T_beta"):
        row("(13)", f"{name} vs Pinocchio full (gripper held)", f"{name} printed",
            f"{name} corrected", "N m", "test_eq13_servo_torques_vs_pinocchio")
    row("(13)", "lambda_10 = 0 (corrected reduced route) vs Pinocchio full; corrected: with the "
        "gamma equation", "simplification",
        "F full corrected", "N", "test_full_model_simplification")
    for i in range(3):
        row(f"({16 + i})", f"F_{i + 1} vs Pinocchio reduced", f"F{i + 1} printed",
            f"F{i + 1} corrected", "N", "test_eq16_18_forces_vs_pinocchio_reduced")
    row("(16)-(18)", "F printed minus its friction-term error (-2 xi l_1', 0, -xi l_3'): the "
        "effect of (8), (9), (11)", "F printed non-friction", "F1 corrected", "N",
        "test_eq16_18_forces_vs_pinocchio_reduced")
    row("(16)-(18)", "F vs Pinocchio full (corrected: + the gamma equation)", "F full printed",
        "F full corrected", "N", "test_full_model_simplification")
    row("(5), (15)", "J_f^T lambda vs Pinocchio reduced (12 coordinates)", "gcf reduced printed",
        "gcf reduced corrected", "N, N m", "test_generalized_constraint_forces_vs_pinocchio")
    row("(5), (15)", "J_f^T lambda vs Pinocchio full (16 coordinates)", "gcf full printed",
        "gcf full corrected", "N, N m", "test_generalized_constraint_forces_vs_pinocchio")
    row("angles", "delta_i vs Pinocchio's IK", "delta printed", "delta corrected", "rad",
        "test_programmed_angles_vs_pinocchio")
    row("angles", "delta_i printed + delta_i of Pinocchio (sign error only)", "delta sign",
        "delta corrected", "rad", "test_programmed_angles_vs_pinocchio")
    row("angles", "max |f_k| of (4) with the printed delta_i (the paper contradicts its (4))",
        "delta in (4)", "(4) f", "m", "test_programmed_angles_vs_pinocchio")
    row("angles", "phi_i (corrected) vs Pinocchio's IK", "phi corrected", "phi corrected", "rad",
        "test_programmed_angles_vs_pinocchio")
    row("(19)-(20)", "deviation under (20) vs the solution (1 + w t) e^(-w t) of (19)",
        "(19)-(20)", "(19)-(20)", "m", "test_eq19_20_compensating_law", move_only=True)
    row("(21)", "u_i along the move vs (21) with Pinocchio's F", "(21) printed",
        "(21) corrected", "V", "test_eq21_voltages", move_only=True)
    n_phi = 2 * len(motions)
    return {
        "rows": rows,
        "errors": err,
        "phi_finite": {"printed": finite["printed"], "corrected": finite["corrected"],
                       "total": n_phi},
        "voltage_checks": {"stall (V)": float(voltages(params, params.F_max, 0.0)),
                           "no-load (V)": float(voltages(params, 0.0, params.v_max))},
        "move": {"t": t, "cond": cor["cond"], "det": cor["det"], "lu": np.array(move_lu),
                 "cramer": np.array(move_cr)},
        "cramer": cramer_study(params),
        "peaks": {"|F| (N)": get("peak F", "move"), "|T_psi| (N m)": get("peak T_psi", "move"),
                  "|u| (V)": float(np.abs(u_pin).max()),
                  "|l'| (m/s)": float(np.abs(cor["ldot"]).max())},
    }


def report(params: Parameters | None = None, *, ev: dict[str, Any] | None = None,
           **kwargs: Any) -> str:
    """The errata evidence as Markdown tables (the numbers of ``docs/errata.md``).

    Args:
        params: Parameter set (v1 when ``None``).
        ev: A result of :func:`evidence` to format instead of computing one.
        **kwargs: Passed to :func:`evidence`.
    """
    if ev is None:
        ev = evidence(params, **kwargs)

    def f(x):
        return "–" if x is None else f"{x:.3g}"

    lines = ["| eq. | quantity | printed, move | printed, random | corrected | unit | test |",
             "|---|---|---|---|---|---|---|"]
    for r in ev["rows"]:
        quantity = r["quantity"].replace("|", "\\|")
        lines.append(f"| {r['eq']} | {quantity} | {f(r['printed_move'])} | "
                     f"{f(r['printed_random'])} | {f(r['corrected'])} | {r['unit']} | "
                     f"`{r['test'].split('::')[1]}` |")
    pf = ev["phi_finite"]
    vc = ev["voltage_checks"]
    mv = ev["move"]
    cs = ev["cramer"]
    lines += [
        "",
        f"Programmed phi_1, phi_2: finite values printed {pf['printed']} / {pf['total']}, "
        f"corrected {pf['corrected']} / {pf['total']}.",
        f"(21) with r, s of the SPEC: stall (F_max, l' = 0) {vc['stall (V)']:.4g} V, no load "
        f"(F = 0, l' = v_max) {vc['no-load (V)']:.4g} V.",
        f"(15) along the move: cond(A) in [{mv['cond'].min():.4g}, {mv['cond'].max():.4g}], "
        f"D in [{mv['det'].min():.4g}, {mv['det'].max():.4g}]; largest normwise relative error "
        f"against the exact solution: Cramer {mv['cramer'].max():.2g}, LU {mv['lu'].max():.2g}.",
        "",
        "(15) towards the singularity z_M -> 0 at x = 0.05 m, y = y0:",
        "",
        "| z_M (m) | cond(A) | D | LU error | Cramer error |",
        "|---|---|---|---|---|",
    ]
    for k in range(cs["z"].size):
        lines.append(f"| {cs['z'][k]:.0e} | {cs['cond'][k]:.3g} | {cs['det'][k]:.3g} | "
                     f"{cs['lu'][k]:.2g} | {cs['cramer'][k]:.2g} |")
    lines += ["", "Peaks along the move (Pinocchio, reduced; T_psi full): " + ", ".join(
        f"{k} {v:.4g}" for k, v in ev["peaks"].items()) + "."]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """``python -m tripod.paper --report``: print :func:`report` (Markdown)."""
    parser = argparse.ArgumentParser(prog="python -m tripod.paper",
                                     description="The paper's route: print the errata evidence.")
    parser.add_argument("--report", action="store_true", help="print the errata numbers")
    parser.add_argument("--samples", type=int, default=161, help="samples along the move")
    parser.add_argument("--random", type=int, default=24, help="random states")
    args = parser.parse_args(argv)
    if not args.report:
        parser.print_help()
        return 0
    print(report(samples=args.samples, n_random=args.random))
    return 0


if __name__ == "__main__":
    sys.exit(main())
