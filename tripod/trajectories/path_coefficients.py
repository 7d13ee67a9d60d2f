"""The dynamics of the tripod along a geometric path, as functions of the path coordinate s.

A geometric path P(s), s in [0, 1], run by any time law s(t) gives the leg lengths l_i(s), the
rod speeds dl_i/dt = l_i'(s) s' and, since the inverse dynamics is affine in the accelerations
and quadratic in the velocities, the actuator forces

    F_i = a_i(s) s'' + b_i(s) s'^2 + c_i(s) s' + d_i(s)                                 (1)

(s' = ds/dt, s'' = d2s/dt2; ' on l_i is d/ds). c_i is the rod friction xi l_i'; the driver
voltage of (21), u_i = (F_i + s_emf dl_i/dt) / r, is then

    r u_i = a_i s'' + b_i s'^2 + (c_i + s_emf l_i') s' + d_i,                         (2)

so that both the force and the voltage have a term linear in s' (friction; friction and back-EMF).

:func:`path_dynamics` derives a, b, c, d from the model's own inverse dynamics
(:class:`tripod.Tripod`, the same :class:`~tripod.closed_chain.ConstrainedDynamics` engine as
:meth:`tripod.Tripod.inverse_dynamics`), with no second hand-written dynamics: at each s it
evaluates the inverse dynamics of the motions (s', s'') = (0, 0), (0, 1), (1, 0) and (-1, 0),
whose forces are d, a + d, b + c + d and b - c + d. Since (1) is exact (the state of every
coordinate from :meth:`tripod.Tripod.state_from_point` is linear in dp and affine in ddp with a
term quadratic in dp, and the inverse dynamics solves a linear system whose right-hand side is
rnea(q, v, a) + D v), the four evaluations give the coefficients to round-off
(``tests/trajectories/test_time_optimal_path.py`` checks a fifth motion against (1)).

:class:`PathLimits` holds the three per-leg limits scaled by a margin. Units SI: s is
dimensionless, s' in 1/s, s'' in 1/s^2, a and b in N s^2, c in N s, d in N, l' in m.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Any

import numpy as np

from tripod.exceptions import NonFiniteInputError, ParameterError
from tripod.model import kinematics as kin
from tripod.model.robot import Tripod
from tripod.parameters import Parameters
from tripod.trajectories.base import Trajectory, _PathTrajectory

__all__ = ["PathLimits", "PathDynamics", "path_dynamics", "path_grid", "geometric_path",
           "GRID_CLUSTERING"]

#: Default clustering of :func:`path_grid`: the spacing at the ends of the path is
#: 1 - 0.99 = 0.01 times the mean and grows as the square of the distance from the end, where
#: the time-optimal profile accelerates and brakes hardest (over the first few hundredths and
#: the last few thousandths of the packaging path, ``docs/time_optimal.md``).
GRID_CLUSTERING = 0.99


def _margin(value: Any) -> float:
    """``margin`` as a float in (0, 1], else ParameterError / NonFiniteInputError."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(f"parameter 'margin' must be a real number in (0, 1], got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise NonFiniteInputError(f"parameter 'margin' must be a finite number in (0, 1], "
                                  f"got {value!r}")
    if not 0.0 < value <= 1.0:
        raise ParameterError(f"parameter 'margin' must lie in (0, 1], got {value!r}")
    return value


@dataclass(frozen=True)
class PathLimits:
    """The per-leg limits of the time-optimal problem, each scaled by one margin.

    |dl_i/dt| <= margin v_max, |F_i| <= margin F_max and |u_i| <= margin u_max with
    u_i = (F_i + s_emf dl_i/dt) / r (21).

    Attributes:
        margin: The factor on the three ratings, in (0, 1].
        v_max: Rod speed limit, m/s (already scaled).
        F_max: Force limit, N (already scaled).
        u_max: Voltage limit, V (already scaled).
        r: Actuator gain of (21), N/V.
        s_emf: Back-EMF coefficient s of (21), N s/m.
    """

    margin: float
    v_max: float
    F_max: float
    u_max: float
    r: float
    s_emf: float

    @classmethod
    def from_params(cls, params: Parameters, margin: float = 1.0) -> PathLimits:
        """The limits of a parameter set (``v_max``, ``F_max``, ``u_max``, ``r``, ``s``).

        Args:
            params: The parameter set.
            margin: Factor on the three ratings, in (0, 1].

        Raises:
            ParameterError: ``margin`` outside (0, 1] or not a number.
            NonFiniteInputError: ``margin`` is NaN or infinite.
        """
        if not isinstance(params, Parameters):
            raise ParameterError(f"parameter 'params' must be a Parameters, got "
                                 f"{type(params).__name__}")
        m = _margin(margin)
        return cls(m, m * params.v_max, m * params.F_max, m * params.u_max, params.r, params.s)

    @property
    def voltage_force(self) -> float:
        """r u_max, N: the voltage limit as a bound on the right-hand side of (2)."""
        return self.r * self.u_max


@dataclass(frozen=True)
class PathDynamics:
    """The coefficients of (1) and the leg kinematics at N values of the path coordinate.

    Attributes:
        s: Path coordinates, (N,), increasing in [0, 1].
        l: Leg lengths, (N, 3) m.
        dl_ds: l_i'(s) = dl_i/ds, (N, 3) m.
        a, b, c, d: Coefficients of (1), (N, 3): N s^2, N s^2, N s, N.
        variant: The model they come from (``"full"`` or ``"reduced"``).
    """

    s: np.ndarray
    l: np.ndarray
    dl_ds: np.ndarray
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray
    variant: str

    def forces(self, sdot, sddot) -> np.ndarray:
        """F_i of (1), (N, 3) N, for s' (1/s) and s'' (1/s^2) at each of the N points."""
        sdot = np.asarray(sdot, dtype=float)[:, None]
        sddot = np.asarray(sddot, dtype=float)[:, None]
        return self.a * sddot + self.b * sdot * sdot + self.c * sdot + self.d

    def rod_speeds(self, sdot) -> np.ndarray:
        """dl_i/dt = l_i' s', (N, 3) m/s."""
        return self.dl_ds * np.asarray(sdot, dtype=float)[:, None]

    def voltages(self, limits: PathLimits, sdot, sddot) -> np.ndarray:
        """u_i of (2), (N, 3) V."""
        return (self.forces(sdot, sddot) + limits.s_emf * self.rod_speeds(sdot)) / limits.r

    def utilisation(self, limits: PathLimits, sdot, sddot) -> np.ndarray:
        """|dl/dt| / v_max, |F| / F_max and |u| / u_max of the worst leg, (N, 3) (columns in
        that order) against the scaled ``limits``; 1 is on a limit."""
        v = np.abs(self.rod_speeds(sdot)).max(axis=1) / limits.v_max
        f = np.abs(self.forces(sdot, sddot)).max(axis=1) / limits.F_max
        u = np.abs(self.voltages(limits, sdot, sddot)).max(axis=1) / limits.u_max
        return np.column_stack([v, f, u])

    def speed_cap(self, limits: PathLimits) -> np.ndarray:
        """The largest s' (1/s) of the rod-speed limit alone at each point, (N,) (inf where the
        legs do not move along the path)."""
        dl = np.abs(self.dl_ds).max(axis=1)
        with np.errstate(divide="ignore"):
            return np.where(dl > 0.0, limits.v_max / np.maximum(dl, 1e-300), np.inf)

    def static_margin(self, params: Parameters) -> float:
        """The smallest margin at which the path can be held at rest: the largest |d_i| over
        F_max and over r u_max (the force and the voltage at rest are both d_i)."""
        d = float(np.abs(self.d).max())
        return max(d / params.F_max, d / (params.r * params.u_max))

    def limit_rows(self, limits: PathLimits) -> tuple[np.ndarray, ...]:
        """The six two-sided limits lo <= A s'' + B s'^2 + C s' + D <= hi of each point, as
        ``(A, B, C, D, hi)``, each (N, 6) (forces of legs 1-3, then r u of legs 1-3; lo = -hi)."""
        A = np.hstack([self.a, self.a])
        B = np.hstack([self.b, self.b])
        C = np.hstack([self.c, self.c + limits.s_emf * self.dl_ds])
        D = np.hstack([self.d, self.d])
        hi = np.tile(np.r_[[limits.F_max] * 3, [limits.voltage_force] * 3], (self.s.size, 1))
        return A, B, C, D, hi

    def at(self, s) -> PathDynamics:
        """The coefficients at other path coordinates, by piecewise-cubic Hermite interpolation.

        The slopes at the nodes are the three-point (second-order) finite differences on the
        non-uniform grid, so the interpolation error is O(h^3) in the node spacing h; the
        coefficients are smooth functions of s (the path and the model are). With 1000
        intervals of :func:`path_grid`, the largest error at the midpoints, relative to each
        coefficient's largest value, is 7e-13 on the packaging parabola and 1.4e-7 on the
        quintic spline of ``tripod.benchmarking.motions()["spatial_curve"]`` (b, which carries
        P''); ``tests/trajectories/test_time_optimal_path.py`` measures it against direct
        evaluations.

        Args:
            s: Path coordinates, (M,), within [s[0], s[-1]].

        Raises:
            ParameterError: ``s`` outside the tabulated range.
        """
        s = np.asarray(s, dtype=float)
        if s.ndim != 1 or not np.all(np.isfinite(s)):
            raise ParameterError("parameter 's' must be a finite 1-D array")
        lo, hi = float(self.s[0]), float(self.s[-1])
        if s.size and (s.min() < lo - 1e-12 or s.max() > hi + 1e-12):
            raise ParameterError(f"parameter 's' must lie in [{lo}, {hi}], got "
                                 f"[{s.min()}, {s.max()}]")
        s = np.clip(s, lo, hi)
        k = np.clip(np.searchsorted(self.s, s, side="right") - 1, 0, self.s.size - 2)
        h = self.s[k + 1] - self.s[k]
        x = ((s - self.s[k]) / h)[:, None]
        h = h[:, None]
        h00 = (1 + 2 * x) * (1 - x) ** 2
        h10 = x * (1 - x) ** 2
        h01 = x * x * (3 - 2 * x)
        h11 = x * x * (x - 1)

        def interp(f: np.ndarray) -> np.ndarray:
            m = _slopes(self.s, f)
            return h00 * f[k] + h10 * h * m[k] + h01 * f[k + 1] + h11 * h * m[k + 1]

        return PathDynamics(s, interp(self.l), interp(self.dl_ds), interp(self.a),
                            interp(self.b), interp(self.c), interp(self.d), self.variant)


def _slopes(x: np.ndarray, f: np.ndarray) -> np.ndarray:
    """df/dx at the nodes of a non-uniform grid: three-point central formula inside,
    three-point one-sided at the ends (both second order). ``f`` is (N, m)."""
    h = np.diff(x)[:, None]
    df = np.diff(f, axis=0) / h
    m = np.empty_like(f)
    h0, h1 = h[:-1], h[1:]
    m[1:-1] = (h1 * df[:-1] + h0 * df[1:]) / (h0 + h1)
    m[0] = df[0] + (df[0] - df[1]) * h[0] / (h[0] + h[1])
    m[-1] = df[-1] + (df[-1] - df[-2]) * h[-1] / (h[-1] + h[-2])
    return m


def path_grid(n: int, clustering: float = GRID_CLUSTERING) -> np.ndarray:
    """``n + 1`` path coordinates from 0 to 1, denser at both ends.

    s = xi - clustering sin(2 pi xi) / (2 pi), xi uniform: the spacing is (1 - clustering) / n
    at the ends and (1 + clustering) / n in the middle.

    Args:
        n: Number of intervals, >= 2.
        clustering: In [0, 1) (0: uniform).

    Raises:
        ParameterError: bad ``n`` or ``clustering``.
    """
    if isinstance(n, bool) or not isinstance(n, numbers.Integral) or n < 2:
        raise ParameterError(f"parameter 'n' (grid intervals) must be an integer >= 2, got {n!r}")
    if not (isinstance(clustering, numbers.Real) and 0.0 <= clustering < 1.0):
        raise ParameterError(f"parameter 'clustering' must lie in [0, 1), got {clustering!r}")
    xi = np.linspace(0.0, 1.0, int(n) + 1)
    s = xi - clustering * np.sin(2.0 * math.pi * xi) / (2.0 * math.pi)
    s[0], s[-1] = 0.0, 1.0
    return s


def geometric_path(robot: Tripod, trajectory: Trajectory) -> _PathTrajectory:
    """``trajectory`` as a geometric path P(s), s in [0, 1], that the model can follow.

    Args:
        robot: The model.
        trajectory: A motion of ``tripod.trajectories`` with a geometric path of M
            (:class:`~tripod.trajectories.PackagingParabola`, :class:`~tripod.trajectories.Line`,
            the curves); its duration and time law are ignored.

    Raises:
        ParameterError: not a Tripod; a motion without a geometric path of M
            (:class:`~tripod.trajectories.GripperReorientation`: M is fixed and the rod limits do
            not bound its time law); or gripper angles the reduced model cannot hold.
    """
    if not isinstance(robot, Tripod):
        raise ParameterError(f"parameter 'robot' must be a tripod.Tripod, got {type(robot).__name__}")
    if not isinstance(trajectory, _PathTrajectory):
        raise ParameterError(
            f"parameter 'path' must be a motion with a geometric path of M (PackagingParabola, "
            f"Line, VerticalPlaneCurve, HorizontalPlaneCurve, SpatialCurve), got "
            f"{type(trajectory).__name__}: the time-optimal law bounds the rods, which a motion "
            "with M fixed does not move")
    g = trajectory.gripper
    if robot.variant == "reduced" and g is not None and np.any(g != 0.0):
        raise ParameterError(
            f"the path {trajectory!r} holds the gripper at {g.tolist()} rad, but the 'reduced' "
            "model holds it at the world orientation (docs/conventions.md section 3); use "
            "Tripod(variant='full')")
    return trajectory


def _check_path(robot: Tripod, path: _PathTrajectory, s: np.ndarray, P: np.ndarray) -> None:
    """Refuse a path that leaves the workspace or the servo range (the error names s and M)."""
    params = robot.params

    def context(k: int) -> str:
        return f"path {path!r} at s = {s[k]:.6g}, M = {np.array2string(P[k], precision=4)} m"

    kin.check_points(params, P, context=context)
    if path.gripper is None:
        psi = -kin.constructive_angle(P)[0]
        angles = np.column_stack([psi, np.zeros_like(psi), np.zeros_like(psi)])
    else:
        angles = np.tile(path.gripper, (s.size, 1))
    over = np.abs(angles) > params.servo_range / 2
    if np.any(over):
        k = int(np.argwhere(over)[0][0])
        kin.check_gripper_angles(params, angles[k], context(k))


def path_dynamics(robot: Tripod, trajectory: Trajectory, s) -> PathDynamics:
    """The coefficients of (1) along the geometric path of ``trajectory`` at the coordinates s.

    At each s the model's inverse dynamics (:meth:`tripod.Tripod.state_from_point` and the
    :class:`~tripod.closed_chain.ConstrainedDynamics` solve of
    :meth:`tripod.Tripod.inverse_dynamics`) is evaluated for (s', s'') = (0, 0), (0, 1),
    (1, 0), (-1, 0); the gripper keeps the path's angles (the world orientation, psi = -gamma,
    alpha = beta = 0, when it gives none).

    Args:
        robot: ``Tripod("full")`` or ``Tripod("reduced")``.
        trajectory: A motion with a geometric path (:func:`geometric_path`).
        s: Path coordinates, (N,), increasing, within [0, 1].

    Returns:
        The :class:`PathDynamics`.

    Raises:
        WorkspaceError, StrokeError, JointLimitError, SingularPoseError: the path leaves the
            workspace or the servo range (the message names s and M).
        ParameterError: see :func:`geometric_path`; ``s`` not increasing in [0, 1].
        NonFiniteInputError: ``s`` holds NaN or infinity.
    """
    path = geometric_path(robot, trajectory)
    s = np.asarray(s, dtype=float)
    if s.ndim != 1 or s.size < 2:
        raise ParameterError("parameter 's' must be a 1-D array of at least 2 path coordinates")
    if not np.all(np.isfinite(s)):
        raise NonFiniteInputError("parameter 's' contains NaN or infinity")
    if s[0] < 0.0 or s[-1] > 1.0 or np.any(np.diff(s) <= 0.0):
        raise ParameterError("parameter 's' must increase strictly within [0, 1]")
    P, P1, P2 = path._geometry(s)
    _check_path(robot, path, s, P)
    grip = () if path.gripper is None else (path.gripper, np.zeros(3), np.zeros(3))
    n = s.size
    out = np.empty((4, n, 3))
    rate = np.empty((n, 3))
    dyn, rods = robot.dynamics, robot.rod_index
    for k in range(n):
        for j, (sd, sdd) in enumerate(((0.0, 0.0), (0.0, 1.0), (1.0, 0.0), (-1.0, 0.0))):
            q, v, a = robot.state_from_point(P[k], P1[k] * sd, P2[k] * (sd * sd) + P1[k] * sdd,
                                             *grip, check=False)
            out[j, k] = dyn.inverse(q, v, a, check=False).u[:3]
            if j == 2:
                rate[k] = v[rods]
    F00, F01, F10, Fm10 = out
    return PathDynamics(
        s=s, l=kin.leg_lengths(robot.params, P), dl_ds=rate, a=F01 - F00,
        b=0.5 * (F10 + Fm10) - F00, c=0.5 * (F10 - Fm10), d=F00, variant=robot.variant)
