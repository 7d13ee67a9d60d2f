"""The paper's geometry, equations (1)-(5): direction cosines, leg lengths, the constructive
angle, the constraints f_1..f_10 with their Jacobian and drift, the programmed angles and the
paper's kinematic state.

Everything here is the paper's own route, independent of the Pinocchio model (except
:func:`random_points`, which samples the workspace for the evidence through
:func:`tripod.model.kinematics.check_point`). Coordinates are the paper's 16 in its order
(:data:`COORDINATES`), under the conventions of ``docs/conventions.md`` section 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from tripod.exceptions import SingularPoseError, TripodError
from tripod.model.coordinates import PAPER_COORDINATES
from tripod.model.kinematics import as_finite_vector, base_points, check_point
from tripod.paper._index import DEL, PHI, PSI, G, L, X, Z
from tripod.parameters import Parameters

__all__ = [
    "COORDINATES",
    "PaperState",
    "direction_cosines",
    "leg_lengths",
    "constructive_angle",
    "constraints",
    "constraint_jacobian",
    "constraint_drift",
    "programmed_angles",
    "programmed_angle_arguments",
    "printed_phi_bound",
    "kinematic_state",
    "random_points",
]

#: The paper's 16 coordinates in its order (q_1..q_16): :data:`tripod.PAPER_COORDINATES`.
COORDINATES: tuple[str, ...] = PAPER_COORDINATES


# ----------------------------------------------------------------------------------------------
# (1)-(4): geometry and constraints
# ----------------------------------------------------------------------------------------------
def direction_cosines(delta: float, phi: float) -> np.ndarray:
    """The direction cosines (1) of a housing frame, as printed.

    Args:
        delta: Cardan angle delta_i, rad (about the moved y axis).
        phi: Cardan angle phi_i, rad (about the fixed x axis).

    Returns:
        (3, 3) array ``a`` with ``a[j-1, k-1]`` = alpha_jk of (1) (dimensionless). Under the convention
        R_i = Rx(phi) Ry(delta) (``docs/conventions.md`` section 1) this is R_i^T: row j is the
        body axis j in world coordinates, row 3 the leg axis u_i.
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
    d, ph, (x, y, z), g, ll = q[DEL], q[PHI], q[6:9], q[G], q[L]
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
    d, ph, (x, y, z), ll = q[DEL], q[PHI], q[6:9], q[L]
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
    J[9, G] = 1.0
    J[9, X] = -z / r2
    J[9, Z] = x / r2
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
    d, ph, (x, y, z), ll = q[DEL], q[PHI], q[6:9], q[L]
    dd, dph, (dx, dy, dz), dl = v[DEL], v[PHI], v[6:9], v[L]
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
def programmed_angle_arguments(params: Parameters, lengths: Any, *,
                               printed: bool) -> np.ndarray:
    """The arcsin arguments of the programmed angles delta_1..3, phi_1, phi_2 (5,).

    The argument of phi_i depends on delta_i (its cos delta_i); a NaN delta_i gives a NaN
    argument. See :func:`programmed_angles` for the formulas.
    """
    l1, l2, l3 = as_finite_vector(lengths, "lengths", 3)
    OA, OB = params.OA, params.OB
    sign = 1.0 if printed else -1.0
    d_args = np.array([sign * (l2**2 - l3**2) / (4 * OB * l1),
                       sign * (l2**2 - l3**2 + 4 * OB**2) / (4 * OB * l2),
                       sign * (l2**2 - l3**2 - 4 * OB**2) / (4 * OB * l3)])
    if printed:
        n1 = OA**2 + OB**2 - (l2**2 + l3**2)
        n2 = -(OA**2) + OB**2 - (l2**2 + l3**2)
    else:
        n1 = OA**2 + OB**2 + l1**2 - 0.5 * (l2**2 + l3**2)
        n2 = -(OA**2) + OB**2 + l1**2 - 0.5 * (l2**2 + l3**2)
    cos_d = np.sqrt(1.0 - np.minimum(d_args[:2] ** 2, 1.0))
    cos_d[np.abs(d_args[:2]) > 1.0 + (0.0 if printed else 1e-12)] = math.nan
    with np.errstate(divide="ignore", invalid="ignore"):   # cos delta = 0: an infinite argument
        p_args = np.array([n1, n2]) / (2 * OA * np.array([l1, l2]) * cos_d)
    return np.concatenate([d_args, p_args])


def printed_phi_bound(params: Parameters) -> tuple[float, float]:
    """The smallest |arcsin argument| of the printed phi_1, phi_2 over the whole stroke.

    For every l_i in [l_min, l_max] and any delta_i (|cos delta_i| <= 1), the printed numerators
    have |n_1| >= 2 l_min^2 - OA^2 - OB^2 and |n_2| >= 2 l_min^2 + OA^2 - OB^2 and the
    denominators |2 OA l_i cos delta_i| <= 2 OA l_max, so

        |arg phi_1| >= (2 l_min^2 - OA^2 - OB^2) / (2 OA l_max),
        |arg phi_2| >= (2 l_min^2 + OA^2 - OB^2) / (2 OA l_max).

    Above 1, the printed phi_i are undefined at every length of the stroke. (The phi_1 bound is
    attained at l_1 = l_max, l_2 = l_3 = l_min, where the printed delta_1 = 0.)

    Returns:
        (bound for phi_1, bound for phi_2); ``nan`` where a numerator may vanish (the bound
        does not apply).
    """
    OA, OB, lo, hi = params.OA, params.OB, params.l_min, params.l_max
    n1, n2 = 2 * lo**2 - OA**2 - OB**2, 2 * lo**2 + OA**2 - OB**2
    return tuple(n / (2 * OA * hi) if n > 0 else math.nan for n in (n1, n2))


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
        (the printed phi formulas do so over the whole stroke: :func:`printed_phi_bound`).
    """
    args = programmed_angle_arguments(params, lengths, printed=printed)

    def asin(x):
        # corrected: an argument beyond +-1 by round-off only (1e-12) is clipped
        if not printed and 1.0 < abs(x) <= 1.0 + 1e-12:
            x = math.copysign(1.0, x)
        return math.asin(x) if abs(x) <= 1.0 else math.nan

    d1, d2, d3, p1, p2 = (asin(x) for x in args)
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
    documented exception to "never mixed" and is used by both routes of
    :func:`tripod.paper.dynamics.route`); the angle rates and accelerations from f_1..f_6 and
    f_10 of (4): J_U v_U = -J_K v_K and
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
    q[L], v[L], a[L] = ll, dl, ddl
    q[0:6] = programmed_angles(params, ll, printed=False)
    if not np.all(np.isfinite(q[0:6])):
        raise SingularPoseError(f"the programmed angles are undefined at p = {p.tolist()} "
                                "(a leg lies in a coordinate plane of its Cardan joint)",
                                measure=0.0, threshold=0.0)
    q[G] = constructive_angle(p)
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
        v[PSI] = -v[G]
    a[unknown] = np.linalg.solve(Ju, -Jk @ a[known] - constraint_drift(params, q, v)[rows])
    if fixed:
        q[PSI], a[PSI] = -q[G], -a[G]
    return PaperState(q, v, a)


# ----------------------------------------------------------------------------------------------
# random points of the workspace (the evidence's random states)
# ----------------------------------------------------------------------------------------------
def random_points(params: Parameters, n: int, seed: int = 0) -> np.ndarray:
    """``n`` random points M (n, 3), m, inside the workspace with a 10 mm stroke margin.

    Drawn uniformly in x in [-0.2, 0.35], y in [-0.15, 0.25], z in [0.8, 1.15] m and kept when
    every leg length lies within [l_min + 0.01, l_max - 0.01] and the pose passes
    :func:`tripod.model.kinematics.check_point`.
    """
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
