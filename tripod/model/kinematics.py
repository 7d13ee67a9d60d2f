"""Closed-form kinematics of the tripod (no Pinocchio): lengths, angles, their rates, Jacobians.

Conventions (``docs/conventions.md`` section 1): z points down; leg i has its pivot at
P_i (A, B, C) and axis u_i = Rx(phi_i) Ry(delta_i) e_z = (sin d, -cos d sin p, cos d cos p);
M = P_i + l_i u_i. Gripper world orientation R_g = Ry(gamma) Ry(psi) Rx(alpha) Rz(beta), with
gamma = atan(x_M / z_M) (f10 of (4)).

Everything is SI: m, m/s, m/s^2, rad, rad/s, rad/s^2.

Vectorised: :func:`leg_lengths`, :func:`leg_axes`, :func:`singularity_measure`, :func:`leg_state`,
:func:`inverse_kinematics_point` and :func:`constructive_angle` take one point (3,) or N points
(N, 3); :func:`check_points` is :func:`check_point` for N points. For one point the results are
those of the one-point formulas (fast, for control loops); for N points they equal a loop over the
points to round-off. The reference tables of :mod:`tripod.trajectories` are built on them.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from tripod.exceptions import (
    JointLimitError,
    NearSingularWarning,
    NonFiniteInputError,
    SingularPoseError,
    StrokeError,
    WorkspaceError,
)
from tripod.parameters import Parameters

__all__ = [
    "LegState",
    "rot_x",
    "rot_y",
    "rot_z",
    "as_finite_vector",
    "base_points",
    "leg_lengths",
    "leg_axes",
    "length_jacobian",
    "singularity_measure",
    "check_lengths",
    "check_point",
    "check_points",
    "check_gripper_angles",
    "inverse_kinematics_point",
    "forward_kinematics_lengths",
    "leg_state",
    "length_rates",
    "point_velocity",
    "point_acceleration",
    "constructive_angle",
    "gripper_rotation",
    "gripper_axis",
    "gripper_axis_scalar",
    "SINGULARITY_THRESHOLD",
    "NEAR_SINGULARITY_THRESHOLD",
]

#: Below this inverse condition number of dl/dp a pose is refused as singular.
SINGULARITY_THRESHOLD = 1e-6
#: Below this inverse condition number a pose is reported as near-singular (a warning).
NEAR_SINGULARITY_THRESHOLD = 1e-2
# Vectors up to this size are checked for NaN/inf with a Python sum (as_finite_vector).
_SHORT = 32


def as_finite_vector(x, name: str, size: int | None = None) -> np.ndarray:
    """``x`` as a float64 1-D array, refusing NaN/inf and a wrong size.

    Raises:
        NonFiniteInputError: ``x`` holds NaN or infinity (the message names ``name``).
        ValueError: wrong shape.
    """
    a = np.asarray(x, dtype=float)
    if a.ndim != 1 or (size is not None and a.shape[0] != size):
        if a.ndim == 0 and size in (None, 1):
            a = a.reshape(1)
        else:
            raise ValueError(f"{name} must be a vector of {size} numbers, got shape {a.shape}")
    # Fast path: a finite sum implies finite entries; otherwise look at each entry (a sum can
    # also overflow on huge finite entries, which are accepted). A short vector is summed in
    # Python: numpy's reduction costs more than the sum for a few entries.
    total = sum(a.tolist()) if a.shape[0] <= _SHORT else a.sum()
    if not math.isfinite(total) and not np.isfinite(a).all():
        raise NonFiniteInputError(f"{name} contains NaN or infinity: {a.tolist()}")
    return a


def _as_finite_points(x, name: str, n: int | None = None) -> np.ndarray:
    """``x`` as a float64 (N, 3) array (``n`` rows if given); NonFiniteInputError naming the first
    row with NaN or infinity, ValueError for another shape."""
    a = np.asarray(x, dtype=float)
    if a.ndim != 2 or a.shape[1] != 3 or (n is not None and a.shape[0] != n):
        rows = "N" if n is None else str(n)
        raise ValueError(f"{name} must be a ({rows}, 3) array, got shape {a.shape}")
    finite = np.isfinite(a).all(axis=1)
    if not finite.all():
        k = int(np.argmin(finite))
        raise NonFiniteInputError(f"{name} contains NaN or infinity in row {k}: {a[k].tolist()}")
    return a


def _offsets(params: Parameters, p: np.ndarray) -> np.ndarray:
    """M - P_i for the three legs: (3, 3) for a point (3,), (N, 3, 3) for N points (N, 3)."""
    return p[..., None, :] - base_points(params)


def _rowdot(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """u_i . v per leg: (3,) for u (3, 3) and v (3,), (N, 3) for u (N, 3, 3) and v (N, 3)."""
    return u @ v if u.ndim == 2 else np.einsum("nij,nj->ni", u, v)


def _square(v: np.ndarray) -> float | np.ndarray:
    """|v|^2: a scalar for v (3,), an (N, 1) column for v (N, 3) (broadcasts against (N, 3))."""
    return v @ v if v.ndim == 1 else np.einsum("nj,nj->n", v, v)[:, None]


def base_points(params: Parameters) -> np.ndarray:
    """Pivots A, B, C of legs 1, 2, 3 as a (3, 3) array (rows), m."""
    return np.array(params.base_points, dtype=float)


def leg_lengths(params: Parameters, p) -> np.ndarray:
    """Leg lengths l_i = |M - P_i| (m) for a point M (m); no range check.

    ``p`` (3,) gives (3,); N points (N, 3) give (N, 3).
    """
    d = _offsets(params, np.asarray(p, dtype=float))
    if d.ndim == 2:
        return np.sqrt(np.einsum("ij,ij->i", d, d))
    return np.sqrt(np.einsum("nij,nij->ni", d, d))


def leg_axes(params: Parameters, p) -> np.ndarray:
    """Unit leg axes u_i pointing from each pivot to M: the rows of a (3, 3) array.

    ``p`` (3,) gives (3, 3); N points (N, 3) give (N, 3, 3) (``[n, i]`` is u_i at point n).
    """
    d = _offsets(params, np.asarray(p, dtype=float))
    return d / np.linalg.norm(d, axis=-1)[..., None]


def length_jacobian(params: Parameters, p) -> np.ndarray:
    """The Jacobian dl/dp (3x3, dimensionless): row i is u_i^T; (N, 3, 3) for N points."""
    return leg_axes(params, p)


def singularity_measure(jacobian: np.ndarray) -> float | np.ndarray:
    """Inverse condition number sigma_min / sigma_max of dl/dp: 1 is isotropic, 0 singular.

    A float for one Jacobian (3, 3); an (N,) array for N Jacobians (N, 3, 3).
    """
    s = np.linalg.svd(jacobian, compute_uv=False)
    if s.ndim == 1:
        return float(s[-1] / s[0])
    return s[:, -1] / s[:, 0]


def check_lengths(params: Parameters, lengths, name: str = "lengths") -> np.ndarray:
    """Validate leg lengths against the stroke [l_min, l_max].

    Raises:
        NonFiniteInputError: NaN or infinity.
        StrokeError: a length is outside the stroke; names the leg and the margin (m).
    """
    lengths = as_finite_vector(lengths, name, 3)
    for i, li in enumerate(lengths, start=1):
        if li < params.l_min or li > params.l_max:
            margin = params.l_min - li if li < params.l_min else li - params.l_max
            raise StrokeError(
                f"leg {i}: length {li:.6f} m is outside the stroke [{params.l_min:.3f}, "
                f"{params.l_max:.3f}] m by {margin * 1e3:.3f} mm",
                leg=i, margin=float(margin),
            )
    return lengths


def check_point(params: Parameters, p, *, singular_threshold: float = SINGULARITY_THRESHOLD
                ) -> np.ndarray:
    """Validate a point M against the workspace: below the base, within the stroke and the Cardan
    limits, and not singular.

    Returns:
        The point as a float array (3,).

    Raises:
        NonFiniteInputError, WorkspaceError (z_M <= 0), StrokeError, JointLimitError,
        SingularPoseError (measure below ``singular_threshold``). A measure below
        :data:`NEAR_SINGULARITY_THRESHOLD` issues a :class:`~tripod.exceptions.NearSingularWarning`.
    """
    p = as_finite_vector(p, "p_M", 3)
    if p[2] <= 0.0:
        raise WorkspaceError(
            f"point M = {p.tolist()} m is not below the base plane: z_M = {p[2]:.6f} m must be > 0 "
            "(z points down)", leg=None, margin=float(-p[2]))
    check_lengths(params, leg_lengths(params, p), name="leg lengths of p_M")
    u = leg_axes(params, p)
    delta, phi = _cardan_angles(u, clip=True)
    lim = params.cardan_limit
    for i in range(3):
        for nm, ang in (("delta", delta[i]), ("phi", phi[i])):
            if abs(ang) > lim:
                raise JointLimitError(
                    f"leg {i + 1}: Cardan angle {nm}_{i + 1} = {math.degrees(ang):.3f} deg is "
                    f"outside [-{math.degrees(lim):.1f}, {math.degrees(lim):.1f}] deg by "
                    f"{math.degrees(abs(ang) - lim):.3f} deg", leg=i + 1,
                    margin=float(abs(ang) - lim))
    measure = singularity_measure(u)
    if measure < singular_threshold:
        raise SingularPoseError(
            f"point M = {p.tolist()} m is singular: inverse condition number of dl/dp "
            f"{measure:.3e} < {singular_threshold:.1e}", measure=measure,
            threshold=singular_threshold)
    if measure < NEAR_SINGULARITY_THRESHOLD:
        warnings.warn(f"point M = {p.tolist()} m is near a singularity: inverse condition number "
                      f"of dl/dp {measure:.3e} < {NEAR_SINGULARITY_THRESHOLD:.0e}",
                      NearSingularWarning, stacklevel=3)
    return p


def _cardan_angles(u: np.ndarray, *, clip: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Cardan angles (delta, phi) of the leg axes u (..., 3, 3): u = (sin d, -cos d sin p,
    cos d cos p); ``clip`` guards asin against a round-off |u_x| > 1."""
    ux = np.clip(u[..., 0], -1.0, 1.0) if clip else u[..., 0]
    return np.arcsin(ux), np.arctan2(-u[..., 1], u[..., 2])


def _outside_workspace(params: Parameters, p: np.ndarray, singular_threshold: float
                       ) -> np.ndarray:
    """(N,) mask of the points (N, 3) that :func:`check_point` refuses (to round-off)."""
    d = _offsets(params, p)
    l = np.linalg.norm(d, axis=2)
    u = d / l[:, :, None]
    delta, phi = _cardan_angles(u, clip=True)
    lim = params.cardan_limit
    return ((p[:, 2] <= 0.0) | np.any(l < params.l_min, axis=1) | np.any(l > params.l_max, axis=1)
            | np.any(np.abs(delta) > lim, axis=1) | np.any(np.abs(phi) > lim, axis=1)
            | (singularity_measure(u) < singular_threshold))


def check_points(params: Parameters, p, *, singular_threshold: float = SINGULARITY_THRESHOLD,
                 context: Callable[[int], str] | None = None) -> np.ndarray:
    """Validate N points M (N, 3) at once: :func:`check_point` for each, the first refusal raised.

    One vectorised pass flags the points outside the workspace; :func:`check_point` then decides
    on the flagged ones, in order, so the error is its precise one (leg, margin, measure) for the
    first point it refuses, with ``context(k)`` (default ``"point k"``; e.g. the time of sample k)
    added in parentheses. No :class:`~tripod.exceptions.NearSingularWarning` is issued.

    Returns:
        The points as a float array (N, 3).

    Raises:
        NonFiniteInputError, WorkspaceError, StrokeError, JointLimitError, SingularPoseError: as
        :func:`check_point`, for the first refused point.
    """
    p = _as_finite_points(p, "p_M")
    for k in np.flatnonzero(_outside_workspace(params, p, singular_threshold)):
        k = int(k)
        try:
            check_point(params, p[k], singular_threshold=singular_threshold)
        except SingularPoseError as exc:
            where = f"point {k}" if context is None else context(k)
            raise SingularPoseError(f"{exc} ({where})", measure=exc.measure,
                                    threshold=exc.threshold) from exc
        except WorkspaceError as exc:
            where = f"point {k}" if context is None else context(k)
            raise type(exc)(f"{exc} ({where})", leg=exc.leg, margin=exc.margin) from exc
    return p


def check_gripper_angles(params: Parameters, angles, context: str = "") -> None:
    """Validate the gripper angles (psi, alpha, beta), rad, against the servo range.

    Args:
        context: Appended to the message in parentheses (for example the time of a sample).

    Raises:
        JointLimitError: an angle is outside [-servo_range/2, servo_range/2]; names the angle and
            the margin.
    """
    half = params.servo_range / 2
    for name, ang in zip(("psi", "alpha", "beta"), angles, strict=True):
        if abs(ang) > half:
            where = f" ({context})" if context else ""
            raise JointLimitError(
                f"gripper angle {name} = {math.degrees(ang):.3f} deg is outside the servo range "
                f"[-{math.degrees(half):.1f}, {math.degrees(half):.1f}] deg by "
                f"{math.degrees(abs(ang) - half):.3f} deg{where}", leg=None,
                margin=float(abs(ang) - half))


def inverse_kinematics_point(params: Parameters, p, *, check: bool = True):
    """Closed-form inverse kinematics of the legs.

    Args:
        params: Parameter set.
        p: Point M (3,), m, or N points (N, 3).
        check: Validate against the workspace (see :func:`check_point`, :func:`check_points`).

    Returns:
        ``(delta, phi, l)``: three (3,) arrays, rad, rad, m ((N, 3) each for N points).
    """
    if check:
        p = check_points(params, p) if np.ndim(p) == 2 else check_point(params, p)
    d = _offsets(params, np.asarray(p, dtype=float))
    l = np.linalg.norm(d, axis=-1)
    delta, phi = _cardan_angles(d / l[..., None])
    return delta, phi, l


def forward_kinematics_lengths(params: Parameters, lengths, *, check: bool = True) -> np.ndarray:
    """Closed-form forward kinematics: M from the three leg lengths.

    The intersection of three spheres centred at A, B, C: |M-B|^2 - |M-C|^2 gives
    x = (l3^2 - l2^2) / (4 OB); |M-A|^2 - |M-B|^2 gives y; z is the root below the base (z > 0).

    Args:
        params: Parameter set.
        lengths: (l1, l2, l3), m.
        check: Validate the lengths against the stroke first.

    Raises:
        StrokeError: a length is outside the stroke (with ``check``).
        WorkspaceError: the spheres do not meet below the base (margin = the missing
            z^2 in m^2 converted to m as sqrt(-radicand)).
    """
    l = check_lengths(params, lengths) if check else as_finite_vector(lengths, "lengths", 3)
    OA, OB = params.OA, params.OB
    x = (l[2] ** 2 - l[1] ** 2) / (4.0 * OB)
    y = (OA**2 - OB**2 + 2.0 * OB * x - l[0] ** 2 + l[1] ** 2) / (2.0 * OA)
    rad = l[1] ** 2 - (x - OB) ** 2 - y**2
    if rad <= 0.0:
        raise WorkspaceError(
            f"leg lengths {l.tolist()} m do not meet below the base: the three spheres "
            f"intersect {'only in the base plane' if rad == 0 else 'nowhere'} "
            f"(z^2 = {rad:.3e} m^2)", leg=None, margin=float(math.sqrt(-rad) if rad < 0 else 0.0))
    return np.array([x, y, math.sqrt(rad)])


@dataclass(frozen=True)
class LegState:
    """Positions, rates and accelerations of the leg coordinates for a motion of M.

    Every attribute has one entry per leg, a (3,) array for one point and (N, 3) for N points:
    ``l`` (m), ``dl`` (m/s), ``ddl`` (m/s^2), ``delta``, ``phi`` (rad), ``ddelta``, ``dphi``
    (rad/s), ``dddelta``, ``ddphi`` (rad/s^2).
    """

    l: np.ndarray
    dl: np.ndarray
    ddl: np.ndarray
    delta: np.ndarray
    ddelta: np.ndarray
    dddelta: np.ndarray
    phi: np.ndarray
    dphi: np.ndarray
    ddphi: np.ndarray


def leg_state(params: Parameters, p, dp, ddp, *, check: bool = True) -> LegState:
    """Leg lengths and Cardan angles with their first two time derivatives, in closed form.

    With d_i = M - P_i, l = |d|, u = d/l: dl = u.dp, ddl = u.ddp + (|dp|^2 - dl^2)/l;
    du = (dp - dl u)/l, ddu = (ddp - ddl u - 2 dl du)/l; delta = asin(u_x), phi = atan2(-u_y, u_z).

    Args:
        p, dp, ddp: Position (m), velocity (m/s) and acceleration (m/s^2) of M, each (3,), or of
            N points, each (N, 3) (then every attribute of the result is (N, 3)).
        check: Validate M with :func:`check_point` (:func:`check_points` for N points).
    """
    if np.ndim(p) == 2:
        p = check_points(params, p) if check else _as_finite_points(p, "p")
        dp = _as_finite_points(dp, "dp", p.shape[0])
        ddp = _as_finite_points(ddp, "ddp", p.shape[0])
    else:
        p = check_point(params, p) if check else as_finite_vector(p, "p", 3)
        dp = as_finite_vector(dp, "dp", 3)
        ddp = as_finite_vector(ddp, "ddp", 3)
    d = _offsets(params, p)
    l = np.linalg.norm(d, axis=-1)
    u = d / l[..., None]
    dl = _rowdot(u, dp)
    ddl = _rowdot(u, ddp) + (_square(dp) - dl**2) / l
    du = (dp[..., None, :] - dl[..., None] * u) / l[..., None]
    ddu = (ddp[..., None, :] - ddl[..., None] * u - 2.0 * dl[..., None] * du) / l[..., None]
    delta, phi = _cardan_angles(u)
    cd = np.cos(delta)
    ddelta = du[..., 0] / cd
    dddelta = (ddu[..., 0] + np.sin(delta) * ddelta**2) / cd
    uy, uz, duy, duz = u[..., 1], u[..., 2], du[..., 1], du[..., 2]
    n = uy**2 + uz**2  # = cos^2 delta
    num = uy * duz - duy * uz
    dnum = uy * ddu[..., 2] - ddu[..., 1] * uz
    dn = 2.0 * (uy * duy + uz * duz)
    dphi = num / n
    ddphi = dnum / n - num * dn / n**2
    return LegState(l, dl, ddl, delta, ddelta, dddelta, phi, dphi, ddphi)


def length_rates(params: Parameters, p, dp) -> np.ndarray:
    """Velocity map dl/dt = (dl/dp) dp/dt, m/s."""
    return length_jacobian(params, p) @ as_finite_vector(dp, "dp", 3)


def point_velocity(params: Parameters, p, dl) -> np.ndarray:
    """Inverse velocity map: dp/dt from the length rates (m/s), by a 3x3 solve.

    Raises:
        SingularPoseError: dl/dp is singular at ``p``.
    """
    J = length_jacobian(params, p)
    measure = singularity_measure(J)
    if measure < SINGULARITY_THRESHOLD:
        raise SingularPoseError(f"dl/dp is singular at p = {np.asarray(p).tolist()} "
                                f"(measure {measure:.2e})", measure=measure,
                                threshold=SINGULARITY_THRESHOLD)
    return np.linalg.solve(J, as_finite_vector(dl, "dl", 3))


def point_acceleration(params: Parameters, p, dp, ddl) -> np.ndarray:
    """Inverse acceleration map: ddp from the length accelerations (m/s^2).

    ddl_i = u_i.ddp + (|dp|^2 - dl_i^2)/l_i, so ddp = J^{-1}(ddl - h).
    """
    p = np.asarray(p, dtype=float)
    dp = as_finite_vector(dp, "dp", 3)
    J = length_jacobian(params, p)
    l = leg_lengths(params, p)
    dl = J @ dp
    h = (dp @ dp - dl**2) / l
    return np.linalg.solve(J, as_finite_vector(ddl, "ddl", 3) - h)


def constructive_angle(p, dp=None, ddp=None):
    """gamma = atan(x_M / z_M) (f10 of (4)) and its first two time derivatives.

    Args:
        p, dp, ddp: Position, velocity, acceleration of M: one point (3,) each, or N points
            (N, 3) each.

    Returns:
        ``(gamma, dgamma, ddgamma)`` in rad, rad/s, rad/s^2 (rates are 0 when dp/ddp are None):
        floats for one point, (N,) arrays for N points.
    """
    if (p.ndim if isinstance(p, np.ndarray) else np.ndim(p)) == 2:  # np.ndim is slower
        return _constructive_angles(np.asarray(p, dtype=float), dp, ddp)
    x, z = float(p[0]), float(p[2])
    gamma = math.atan2(x, z)
    if dp is None:
        return gamma, 0.0, 0.0
    dx, dz = float(dp[0]), float(dp[2])
    r2 = x * x + z * z
    num = z * dx - x * dz
    dgamma = num / r2
    if ddp is None:
        return gamma, dgamma, 0.0
    ddx, ddz = float(ddp[0]), float(ddp[2])
    ddgamma = (z * ddx - x * ddz) / r2 - num * 2.0 * (x * dx + z * dz) / r2**2
    return gamma, dgamma, ddgamma


def _constructive_angles(p: np.ndarray, dp, ddp) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`constructive_angle` of N points (N, 3): the same formulas on (N,) arrays."""
    x, z = p[:, 0], p[:, 2]
    gamma = np.arctan2(x, z)
    zero = np.zeros_like(gamma)
    if dp is None:
        return gamma, zero, zero
    dp = np.asarray(dp, dtype=float)
    dx, dz = dp[:, 0], dp[:, 2]
    r2 = x * x + z * z
    num = z * dx - x * dz
    dgamma = num / r2
    if ddp is None:
        return gamma, dgamma, zero
    ddp = np.asarray(ddp, dtype=float)
    ddx, ddz = ddp[:, 0], ddp[:, 2]
    ddgamma = (z * ddx - x * ddz) / r2 - num * 2.0 * (x * dx + z * dz) / r2**2
    return gamma, dgamma, ddgamma


def gripper_axis(theta, alpha) -> np.ndarray:
    """The gripper's long axis in the world, Ry(theta) Rx(alpha) e_z, as (..., 3) (unit).

    ``theta`` = gamma + psi (rad) is the gripper's total turn about y, ``alpha`` (rad) the turn
    about the moved x; Rz(beta) leaves the axis unchanged. Vectorised over equal-shaped arrays.
    """
    ca = np.cos(alpha)
    return np.stack([np.sin(theta) * ca, -np.sin(alpha), np.cos(theta) * ca], axis=-1)


def gripper_axis_scalar(theta: float, alpha: float) -> tuple[float, float, float]:
    """:func:`gripper_axis` of one pose as three floats, equal to it bit for bit (the same
    numpy sine and cosine, the same products), without the array around it.

    ``theta`` = gamma + psi and ``alpha``, rad.
    """
    ca = np.cos(alpha)
    return float(np.sin(theta) * ca), float(-np.sin(alpha)), float(np.cos(theta) * ca)


def rot_x(a: float) -> np.ndarray:
    """Rotation matrix about x by ``a`` rad."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a: float) -> np.ndarray:
    """Rotation matrix about y by ``a`` rad."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a: float) -> np.ndarray:
    """Rotation matrix about z by ``a`` rad."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def gripper_rotation(gamma: float, psi: float, alpha: float, beta: float) -> np.ndarray:
    """World orientation of link 7: Ry(gamma) Ry(psi) Rx(alpha) Rz(beta); column 3 is the
    gripper axis (pointing down, +z, at psi = -gamma, alpha = beta = 0)."""
    return rot_y(gamma) @ rot_y(psi) @ rot_x(alpha) @ rot_z(beta)
