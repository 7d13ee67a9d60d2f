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

from .exceptions import NonFiniteInputError, SingularPoseError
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
    "report",
    "main",
]

#: The paper's 16 coordinates in its order (q_1..q_16).
COORDINATES: tuple[str, ...] = (
    "delta1", "delta2", "delta3", "phi1", "phi2", "phi3", "x_M", "y_M", "z_M",
    "gamma", "psi", "alpha", "beta", "l1", "l2", "l3",
)
#: Indices of the coordinates whose equations (8)-(13) determine lambda (the paper's first ten).
DEPENDENT = np.arange(10)

_DEL = slice(0, 3)
_PHI = slice(3, 6)
_X, _Y, _Z, _G, _PSI, _AL, _BE = 6, 7, 8, 9, 10, 11, 12
_L = slice(13, 16)


# ----------------------------------------------------------------------------------------------
# small helpers
# ----------------------------------------------------------------------------------------------
def _vec(x: Any, name: str, size: int) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.shape != (size,):
        raise ValueError(f"{name} must have shape ({size},), got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise NonFiniteInputError(f"{name} contains NaN or infinity: {a.tolist()}")
    return a


def _rx(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _ry(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _rz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _bases(params: Parameters) -> np.ndarray:
    return np.array(params.base_points, dtype=float)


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
    x, y, z = _vec(p, "p", 3)
    OA, OB = params.OA, params.OB
    return np.array([
        math.sqrt(x**2 + (y - OA) ** 2 + z**2),
        math.sqrt((x - OB) ** 2 + y**2 + z**2),
        math.sqrt((x + OB) ** 2 + y**2 + z**2),
    ])


def constructive_angle(p: Any) -> float:
    """The constructive angle (3): gamma = arctg(x_M / z_M), rad (z_M > 0 below the base)."""
    x, _, z = _vec(p, "p", 3)
    return math.atan(x / z)


def constraints(params: Parameters, q: Any) -> np.ndarray:
    """The ten holonomic constraints f_1..f_10 of (4), as printed (they check out).

    Args:
        params: Parameter set (OA, OB).
        q: Paper coordinates (16,) (rad, m).

    Returns:
        (10,) residuals: f_1, f_10 in rad, f_2..f_9 in m; all zero on the mechanism.
    """
    q = _vec(q, "q", 16)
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
    q = _vec(q, "q", 16)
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
    q, v = _vec(q, "q", 16), _vec(v, "v", 16)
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
    l1, l2, l3 = _vec(lengths, "lengths", 3)
    OA, OB = params.OA, params.OB
    sign = 1.0 if printed else -1.0
    with np.errstate(invalid="ignore"):
        d1 = np.arcsin(sign * (l2**2 - l3**2) / (4 * OB * l1))
        d2 = np.arcsin(sign * (l2**2 - l3**2 + 4 * OB**2) / (4 * OB * l2))
        d3 = np.arcsin(sign * (l2**2 - l3**2 - 4 * OB**2) / (4 * OB * l3))
        if printed:
            n1 = OA**2 + OB**2 - (l2**2 + l3**2)
            n2 = -(OA**2) + OB**2 - (l2**2 + l3**2)
        else:
            n1 = OA**2 + OB**2 + l1**2 - 0.5 * (l2**2 + l3**2)
            n2 = -(OA**2) + OB**2 + l1**2 - 0.5 * (l2**2 + l3**2)
        p1 = np.arcsin(n1 / (2 * OA * l1 * np.cos(d1)))
        p2 = np.arcsin(n2 / (2 * OA * l2 * np.cos(d2)))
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
    rates and accelerations from the constraints: J_U v_U = -J_K v_K and
    J_U a_U = -J_K a_K - (dJ/dt) v, with U = (delta, phi, gamma, l) and K = (x, y, z, psi,
    alpha, beta).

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
    p, dp, ddp = _vec(p, "p", 3), _vec(dp, "dp", 3), _vec(ddp, "ddp", 3)
    q = np.zeros(16)
    v = np.zeros(16)
    a = np.zeros(16)
    rel = p[None, :] - _bases(params)
    ll = leg_lengths(params, p)
    u = rel / ll[:, None]
    dl = u @ dp
    ddl = u @ ddp + (dp @ dp - dl**2) / ll
    q[6:9], v[6:9], a[6:9] = p, dp, ddp
    q[_L], v[_L], a[_L] = ll, dl, ddl
    q[0:6] = programmed_angles(params, ll, printed=False)
    q[_G] = constructive_angle(p)
    fixed = gripper is None
    if not fixed:
        q[10:13] = _vec(gripper, "gripper", 3)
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
    q = _vec(q, "q", 16)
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
    return multiplier_matrix(params, q) @ _vec(lam, "lambda", 10)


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
    out["S2"] = params.m6 * params.l_c6**2 + params.m7 * params.l_c7**2 + params.m_w * params.l_cw**2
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
    q, v, a = _vec(q, "q", 16), _vec(v, "v", 16), _vec(a, "a", 16)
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
    q, v, a = _vec(q, "q", 16), _vec(v, "v", 16), _vec(a, "a", 16)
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
    q, v, a = _vec(q, "q", 16), _vec(v, "v", 16), _vec(a, "a", 16)
    lam = _vec(lam, "lambda", 10)
    d, ph, ll, m2, l0, g, _, _, w2 = _leg_terms(params, q, v)
    cd, sd, cp, sp = np.cos(d), np.sin(d), np.cos(ph), np.sin(ph)
    l1, l2, l3, l4, l5, l6, l7, l8, l9 = lam[:9]
    base = m2 * a[_L] + 0.5 * m2 * w2 * (l0 - 2 * ll) - m2 * g * cd * cp
    fr = params.xi * v[_L]
    friction = np.array([-fr[0], fr[1], 0.0]) if printed else fr
    F1 = base[0] + friction[0] - l3 * cp[0] * cd[0] - l5 * sd[0] - l6 * cd[0] * sp[0] + l7
    F2 = (base[1] + friction[1] + l2 * cd[1] + l3 * cp[1] * cd[1] + l4 * sd[1] + l5 * sd[1]
          + l6 * cd[1] * sp[1] + l8)
    F3 = base[2] + friction[2] - l2 * cd[2] - l4 * sd[2] + l9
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
    if variant == "reduced" and not printed:
        T = None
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
def reduced_inertias(params: Parameters, q: Any, *, printed: bool = True,
                     inertias: dict[str, float] | None = None) -> dict[str, float]:
    """The reduced inertias below (6): I_gamma, I_alpha, I_psi, I_beta (kg m^2), I_l (kg m).

    ``printed=True``: the printed formulas with the principal inertias ``inertias`` (keys of
    :func:`gripper_inertias`; default the SPEC's isotropic ones); I_beta is not printed and is
    taken as I_betaz. ``printed=False``: the diagonal entries of the mass matrix under SPEC
    section 1 (what the printed ones must equal; SPEC inertias, ``inertias`` must be ``None``).
    """
    q = _vec(q, "q", 16)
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
    q, v = _vec(q, "q", 16), _vec(v, "v", 16)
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
    q, v = _vec(q, "q", 16), _vec(v, "v", 16)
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
    q = _vec(q, "q", 16)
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
    q = _vec(q, "q", 16)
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
# the report
# ----------------------------------------------------------------------------------------------
def report(params: Parameters | None = None, samples: int = 161) -> dict[str, Any]:
    """Every number quoted in ``docs/errata.md`` that the paper module alone can produce.

    The comparisons against Pinocchio live in ``tests/test_paper.py`` (they print their numbers
    with ``pytest -s -k report``); this function covers what needs no Pinocchio model.

    Args:
        params: Parameter set (v1 when ``None``).
        samples: Number of times along the move.

    Returns:
        dict of named numbers (SI units, see the keys).
    """
    params = params or Parameters()
    t = np.linspace(0.0, params.tau, samples)
    cor = along_move(params, t, printed=False)
    prt = along_move(params, t, printed=True)
    cra = along_move(params, t, printed=False, method="cramer")
    ang_printed = np.array([programmed_angles(params, lq, printed=True) for lq in cor["l"]])
    ang_true = cor["q"][:, 0:6]
    out: dict[str, Any] = {
        "max |f| along the move": float(np.max([np.abs(constraints(params, q)).max()
                                                for q in cor["q"]])),
        "max |F printed - F corrected| (N)": np.abs(prt["F"] - cor["F"]).max(axis=0),
        "max |F corrected| (N)": np.abs(cor["F"]).max(axis=0),
        "max |delta printed + delta true| (rad)": float(np.abs(ang_printed[:, :3]
                                                               + ang_true[:, :3]).max()),
        "max |delta printed - delta true| (rad)": float(np.abs(ang_printed[:, :3]
                                                               - ang_true[:, :3]).max()),
        "printed phi finite samples": int(np.isfinite(ang_printed[:, 3:]).sum()),
        "det D range": (float(cor["det"].min()), float(cor["det"].max())),
        "cond range": (float(cor["cond"].min()), float(cor["cond"].max())),
        "max |lambda Cramer - lambda LU| / |lambda|": float(
            np.max(np.abs(cra["lambda_"] - cor["lambda_"]).max(axis=1)
                   / np.abs(cor["lambda_"]).max(axis=1))),
        "max |u| corrected (V)": float(np.abs(cor["u"]).max()),
        "max |ldot| (m/s)": float(np.abs(cor["ldot"]).max()),
    }
    return out


def main(argv: list[str] | None = None) -> int:
    """``python -m tripod.paper --report``: print :func:`report`."""
    parser = argparse.ArgumentParser(prog="python -m tripod.paper", description=__doc__.split(
        "\n")[0])
    parser.add_argument("--report", action="store_true", help="print the errata numbers")
    parser.add_argument("--samples", type=int, default=161, help="samples along the move")
    args = parser.parse_args(argv)
    if not args.report:
        parser.print_help()
        return 0
    np.set_printoptions(precision=4, suppress=False)
    for key, value in report(samples=args.samples).items():
        print(f"{key}: {value}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
