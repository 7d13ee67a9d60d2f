"""Programmed motions of the tripod: the paper's packaging parabola (7) and its particular motions.

Every trajectory gives, at time ``t`` in ``[0, duration]`` s, the position ``p`` (m), velocity
``dp`` (m/s) and acceleration ``ddp`` (m/s^2) of the hinge node M in the absolute frame Oxyz
(**z points down**, ``../shared/SPEC.md`` section 1), and the gripper angles (psi, alpha, beta) in
rad with their rates, or ``None`` meaning "keep the gripper's world orientation" (psi = -gamma,
alpha = beta = 0, resolved by the kinematics). Every motion is twice continuously differentiable
and starts and ends at rest: it is a fixed geometric path P(sigma), sigma in [0, 1], run by a
rest-to-rest time law sigma = s(t / duration) with s(0) = 0, s(1) = 1 and
s'(0) = s'(1) = s''(0) = s''(1) = 0, so that dp = ddp = 0 at both ends (exactly, in floating
point, for both laws).

Time laws (``time_law=``):

* ``"cycloidal"`` (default, the law of (7)): s(u) = u - sin(2 pi u) / (2 pi); peak speed 2x mean.
* ``"quintic"``: s(u) = 10 u^3 - 15 u^4 + 6 u^5; peak speed 1.875x the mean.

The ten motions (SPEC section 4, the paper's list of particular motions):

====  ===============================  ===========================================================
 No.  Class                            Motion of M (gripper)
====  ===============================  ===========================================================
  1   :class:`PackagingParabola`       Paper (7): parabola z = a x^2 + c x + z0 in the plane
                                       y = y0, c = -a x0, a from z(xk) = zk; optional ``lift``
                                       (chord clearance). Gripper keeps its world orientation.
  2   :class:`PointToPoint`            Straight line between two points ("repositioning").
  3   :class:`VerticalLine`            Vertical straight line (along z, + is down).
  4   :class:`InclinedLine`            Straight line at any elevation in a vertical plane of any
                                       heading.
  5   :class:`VerticalPlaneCurve`      Graph z = f(h) in a vertical plane (callable with its two
                                       derivatives, or polynomial); h the plane's abscissa.
  6   :class:`HorizontalLine`          Horizontal straight line along the world x (or y) axis.
  7   :class:`HorizontalInclinedLine`  Horizontal straight line at any heading.
  8   :class:`HorizontalPlaneCurve`    Graph y = f(x) in the horizontal plane z = const.
  9   :class:`SpatialCurve`            Arbitrary curve r(lambda) with its two derivatives, or a
                                       natural cubic / quintic spline through waypoints.
 10   :class:`GripperReorientation`    M fixed; the gripper angles move rest-to-rest between two
                                       sets.
====  ===============================  ===========================================================

Motions 1-9 hold the gripper angles constant (``gripper=(psi, alpha, beta)``) or, by default
(``gripper=None``), keep the gripper's world orientation.

:func:`check_feasibility` runs a trajectory through a ``tripod.Tripod``'s inverse kinematics and
inverse dynamics and compares the peak rod speed, actuator force, feed-forward voltage (21) and
servo torque and speed with the LA36 / servo ratings.

Example:
    >>> from tripod.parameters import Parameters
    >>> move = PackagingParabola.from_params(Parameters())
    >>> s = move.sample(move.duration)
    >>> [round(float(v), 4) for v in s.p]
    [0.25, 0.0696, 1.01]
    >>> float(abs(s.dp).max()), float(abs(s.ddp).max())
    (0.0, 0.0)
"""

from __future__ import annotations

import abc
import math
import numbers
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .exceptions import NonFiniteInputError, ParameterError, WorkspaceError
from .parameters import Parameters

__all__ = [
    "TrajectorySample",
    "Trajectory",
    "TIME_LAWS",
    "PackagingParabola",
    "PointToPoint",
    "VerticalLine",
    "InclinedLine",
    "VerticalPlaneCurve",
    "HorizontalLine",
    "HorizontalInclinedLine",
    "HorizontalPlaneCurve",
    "SpatialCurve",
    "GripperReorientation",
    "LimitCheck",
    "FeasibilityReport",
    "check_feasibility",
]

TIME_LAWS = ("cycloidal", "quintic")
"""Names of the rest-to-rest time laws accepted by ``time_law=``."""

_MIN_LENGTH = 1e-12
"""Paths shorter than this (m, or rad for a re-orientation) are refused as zero-length."""

_EPS = float(np.finfo(float).eps)

ArrayTriple = tuple[np.ndarray, np.ndarray, np.ndarray]
ScalarFn = Callable[[Any], Any]


# ------------------------------------------------------------------------------------------------
# validation helpers
# ------------------------------------------------------------------------------------------------
def _real(value: Any, name: str, unit: str = "") -> float:
    """A finite real number, else ParameterError (type) / NonFiniteInputError (NaN, inf)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(f"parameter {name!r} must be a real number{_in(unit)}, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise NonFiniteInputError(f"parameter {name!r} must be finite{_in(unit)}, got {value!r}")
    return value


def _in(unit: str) -> str:
    return f" (in {unit})" if unit else ""


def _positive(value: Any, name: str, unit: str) -> float:
    value = _real(value, name, unit)
    if value <= 0.0:
        raise ParameterError(f"parameter {name!r} must be > 0 {unit}, got {value!r}")
    return value


def _vector3(value: Any, name: str, unit: str) -> np.ndarray:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(
            f"parameter {name!r} must be a sequence of 3 real numbers ({unit}), got {value!r}"
        ) from None
    if arr.shape != (3,):
        raise ParameterError(
            f"parameter {name!r} must have shape (3,) ({unit}), got shape {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        raise NonFiniteInputError(f"parameter {name!r} must be finite ({unit}), got {arr!r}")
    arr.setflags(write=False)
    return arr


def _time_law(name: Any) -> str:
    if name not in TIME_LAWS:
        raise ParameterError(
            f"parameter 'time_law' must be one of {', '.join(map(repr, TIME_LAWS))}, got {name!r}"
        )
    return str(name)


def _law(name: str, u: np.ndarray) -> ArrayTriple:
    """Time law s(u) and its first two derivatives with respect to u, for u in [0, 1].

    The cycloidal law evaluates sin/cos at 2 pi w with w = u or u - 1 (whichever is nearer 0; the
    subtraction is exact), so that s'(1) = s''(1) = 0 and s(1) = 1 hold exactly in floating point.
    """
    if name == "cycloidal":
        w = np.where(u > 0.5, u - 1.0, u)
        ang = 2.0 * math.pi * w
        sin = np.sin(ang)
        s = u - sin / (2.0 * math.pi)
        s1 = 1.0 - np.cos(ang)
        s2 = 2.0 * math.pi * sin
        return s, s1, s2
    v = 1.0 - u
    s = u**3 * (10.0 - 15.0 * u + 6.0 * u * u)
    s1 = 30.0 * u * u * v * v
    s2 = 60.0 * u * v * (v - u)
    return s, s1, s2


def _eval_scalar_fn(f: ScalarFn, x: np.ndarray, name: str) -> np.ndarray:
    """Evaluate a user function of one real variable on an array, vectorised if it allows."""
    try:
        y = np.asarray(f(x), dtype=float)
        if y.shape != x.shape:
            y = np.array(np.broadcast_to(y, x.shape), dtype=float)
    except (TypeError, ValueError):
        y = np.array([float(f(float(xi))) for xi in x], dtype=float)
    if not np.all(np.isfinite(y)):
        bad = x[~np.isfinite(y)][0]
        raise NonFiniteInputError(f"{name} returned a non-finite value at {bad!r}")
    return y


def _eval_vector_fn(f: ScalarFn, x: np.ndarray, name: str) -> np.ndarray:
    """Evaluate a user function R -> R^3 elementwise; returns (N, 3)."""
    out = np.empty((x.size, 3))
    for k, xk in enumerate(x):
        try:
            val = np.asarray(f(float(xk)), dtype=float)
        except (TypeError, ValueError) as exc:
            raise ParameterError(f"{name} failed at {float(xk)!r}: {exc}") from exc
        if val.shape != (3,):
            raise ParameterError(
                f"{name} must return a 3-vector for a scalar argument, got shape {val.shape}"
            )
        out[k] = val
    if not np.all(np.isfinite(out)):
        bad = x[~np.all(np.isfinite(out), axis=1)][0]
        raise NonFiniteInputError(f"{name} returned a non-finite value at {float(bad)!r}")
    return out


def _check_derivative(
    f: Callable[[np.ndarray], np.ndarray],
    df: Callable[[np.ndarray], np.ndarray],
    lo: float,
    hi: float,
    f_name: str,
    df_name: str,
) -> None:
    """Refuse a user-given derivative that disagrees with a central difference of its function.

    Compares ``df`` with (f(x + d) - f(x - d)) / (2 d), d = 1e-5 (hi - lo), at 7 interior points.
    The tolerance, 1e-3 of the largest slope plus 1e3 times the round-off eps |f| / d, only catches
    gross mistakes (wrong sign, factor, missing chain-rule term), never the O(d^2) truncation.
    """
    x = lo + (hi - lo) * np.linspace(0.1, 0.9, 7)
    d = 1e-5 * (hi - lo)
    fd = (f(x + d) - f(x - d)) / (2.0 * d)
    given = df(x)
    scale = max(float(np.max(np.abs(fd))), float(np.max(np.abs(given))))
    fmax = max(float(np.max(np.abs(f(x)))), 1e-300)
    tol = 1e-3 * scale + 1e3 * _EPS * fmax / abs(d)
    err = float(np.max(np.abs(given - fd)))
    if not err <= tol:
        raise ParameterError(
            f"parameter {df_name!r} is not the derivative of {f_name!r}: it differs from a central "
            f"difference by {err:.3g} (tolerance {tol:.3g})"
        )


def _gripper(value: Any) -> np.ndarray | None:
    return None if value is None else _vector3(value, "gripper", "rad")


# ------------------------------------------------------------------------------------------------
# base classes
# ------------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class TrajectorySample:
    """State of the programmed motion at one instant. The arrays are read-only.

    Attributes:
        t: Time, s.
        p: Position of M, (3,) m.
        dp: Velocity of M, (3,) m/s.
        ddp: Acceleration of M, (3,) m/s^2.
        gripper: Gripper angles (psi, alpha, beta), (3,) rad, or ``None`` = keep the world
            orientation (psi = -gamma, alpha = beta = 0).
        dgripper: Their rates, (3,) rad/s, or ``None``.
        ddgripper: Their accelerations, (3,) rad/s^2, or ``None``.
    """

    t: float
    p: np.ndarray
    dp: np.ndarray
    ddp: np.ndarray
    gripper: np.ndarray | None
    dgripper: np.ndarray | None
    ddgripper: np.ndarray | None


class Trajectory(abc.ABC):
    """A rest-to-rest, twice differentiable programmed motion of M and the gripper.

    Attributes:
        duration: Duration of the motion, s (> 0).
        time_law: Name of the rest-to-rest time law (:data:`TIME_LAWS`).
    """

    duration: float
    time_law: str

    def __init__(self, *, duration: float, time_law: str = "cycloidal") -> None:
        self.duration = _positive(duration, "duration", "s")
        self.time_law = _time_law(time_law)

    # --- to implement -----------------------------------------------------------------------
    @abc.abstractmethod
    def _evaluate(self, t: np.ndarray) -> ArrayTriple:
        """p, dp, ddp as (N, 3) arrays at the validated times ``t`` (N,)."""

    def _evaluate_gripper(self, t: np.ndarray) -> ArrayTriple | None:
        """Gripper angles, rates, accelerations as (N, 3) arrays, or None (world orientation)."""
        return None

    # --- public API -----------------------------------------------------------------------
    def _law(self, t: np.ndarray) -> ArrayTriple:
        """s, ds/dt (1/s), d2s/dt2 (1/s^2) at the times ``t``."""
        T = self.duration
        s, s1, s2 = _law(self.time_law, t / T)
        return s, s1 / T, s2 / (T * T)

    def _check_times(self, t: Any) -> np.ndarray:
        try:
            arr = np.array(t, dtype=float)
        except (TypeError, ValueError):
            raise ParameterError(f"parameter 't' must be real time(s) in s, got {t!r}") from None
        if arr.ndim > 1:
            raise ParameterError(
                f"parameter 't' must be a scalar or 1-D array, got shape {arr.shape}"
            )
        arr = np.atleast_1d(arr)
        if not np.all(np.isfinite(arr)):
            raise NonFiniteInputError(f"parameter 't' must be finite (s), got {t!r}")
        tol = 1e-12 * max(1.0, self.duration)
        bad = (arr < -tol) | (arr > self.duration + tol)
        if np.any(bad):
            raise ParameterError(
                f"parameter 't' = {float(arr[bad][0])!r} s is outside [0, {self.duration!r}] s"
            )
        return np.clip(arr, 0.0, self.duration)

    def sample(self, t: float) -> TrajectorySample:
        """The programmed state at time ``t``.

        Args:
            t: Time in s, within [0, duration] (a round-off excess of 1e-12 max(1, duration) s is
                clamped).

        Returns:
            The :class:`TrajectorySample` (same numbers as :meth:`sample_many`).

        Raises:
            ParameterError: ``t`` is outside [0, duration] or not a scalar.
            NonFiniteInputError: ``t`` is NaN or infinite.
        """
        if isinstance(t, bool) or np.ndim(t) != 0:
            raise ParameterError(f"parameter 't' must be a scalar time in s, got {t!r}")
        arr = self._check_times(t)
        p, dp, ddp = self._evaluate(arr)
        g = self._evaluate_gripper(arr)
        parts = [p[0], dp[0], ddp[0]] + ([None] * 3 if g is None else [x[0] for x in g])
        for a in parts:
            if a is not None:
                a.setflags(write=False)
        return TrajectorySample(float(arr[0]), *parts)

    def sample_many(self, t: Any) -> ArrayTriple:
        """Vectorised positions, velocities and accelerations of M.

        Args:
            t: Times in s, (N,), each within [0, duration].

        Returns:
            ``(p, dp, ddp)``, each (N, 3), in m, m/s, m/s^2.

        Raises:
            ParameterError: A time is outside [0, duration].
            NonFiniteInputError: A time is NaN or infinite.
        """
        return self._evaluate(self._check_times(t))

    def gripper_many(self, t: Any) -> ArrayTriple | None:
        """Vectorised gripper angles, rates and accelerations, each (N, 3) in rad, rad/s, rad/s^2.

        Returns ``None`` when the motion keeps the gripper's world orientation.
        """
        return self._evaluate_gripper(self._check_times(t))

    def times(self, n: int) -> np.ndarray:
        """``n`` equally spaced times from 0 to ``duration`` inclusive, s.

        Raises:
            ParameterError: ``n`` is not an integer >= 2.
        """
        if isinstance(n, bool) or not isinstance(n, numbers.Integral) or n < 2:
            raise ParameterError(f"parameter 'n' must be an integer >= 2, got {n!r}")
        return np.linspace(0.0, self.duration, int(n))

    @property
    def start(self) -> np.ndarray:
        """Position of M at t = 0, (3,) m."""
        return self._evaluate(np.zeros(1))[0][0]

    @property
    def end(self) -> np.ndarray:
        """Position of M at t = duration, (3,) m."""
        return self._evaluate(np.array([self.duration]))[0][0]

    def __repr__(self) -> str:
        fields = ", ".join(f"{k}={v!r}" for k, v in self._repr_fields())
        return f"{type(self).__name__}({fields})"

    def _repr_fields(self) -> list[tuple[str, Any]]:
        return [("duration", self.duration), ("time_law", self.time_law)]


class _PathTrajectory(Trajectory):
    """A geometric path P(sigma), sigma in [0, 1], run by the time law; gripper constant or None."""

    def __init__(
        self, *, duration: float, gripper: Sequence[float] | None, time_law: str
    ) -> None:
        super().__init__(duration=duration, time_law=time_law)
        self.gripper = _gripper(gripper)

    @abc.abstractmethod
    def _geometry(self, sigma: np.ndarray) -> ArrayTriple:
        """P, dP/dsigma, d2P/dsigma2 as (N, 3) arrays in m."""

    def _evaluate(self, t: np.ndarray) -> ArrayTriple:
        s, ds, dds = self._law(t)
        P, P1, P2 = self._geometry(s)
        dp = P1 * ds[:, None]
        ddp = P2 * (ds * ds)[:, None] + P1 * dds[:, None]
        return P, dp, ddp

    def _evaluate_gripper(self, t: np.ndarray) -> ArrayTriple | None:
        if self.gripper is None:
            return None
        g = np.tile(self.gripper, (t.size, 1))
        return g, np.zeros_like(g), np.zeros_like(g)

    def _repr_fields(self) -> list[tuple[str, Any]]:
        extra = [] if self.gripper is None else [("gripper", tuple(self.gripper.tolist()))]
        return super()._repr_fields() + extra


class _Line(_PathTrajectory):
    """Straight segment from ``start`` to ``end_point``."""

    def __init__(
        self,
        *,
        start: np.ndarray,
        end: np.ndarray,
        duration: float,
        gripper: Sequence[float] | None,
        time_law: str,
        length_name: str,
    ) -> None:
        super().__init__(duration=duration, gripper=gripper, time_law=time_law)
        self._a = np.array(start, dtype=float)
        self._b = np.array(end, dtype=float)
        self._a.setflags(write=False)
        self._b.setflags(write=False)
        length = float(np.linalg.norm(self._b - self._a))
        if not length > _MIN_LENGTH:
            raise ParameterError(
                f"parameter {length_name!r} gives a zero-length path ({length!r} m): start and end "
                "coincide"
            )
        self.length = length

    @property
    def direction(self) -> np.ndarray:
        """Unit vector from the start to the end point."""
        return (self._b - self._a) / self.length

    def _geometry(self, sigma: np.ndarray) -> ArrayTriple:
        d = self._b - self._a
        P = self._a + sigma[:, None] * d  # a coordinate that does not change stays exact
        P[sigma == 1.0] = self._b  # and the end point is exact
        P1 = np.tile(d, (sigma.size, 1))
        return P, P1, np.zeros_like(P)

    def _repr_fields(self) -> list[tuple[str, Any]]:
        return [("start", tuple(self._a.tolist())), ("end", tuple(self._b.tolist()))] + (
            super()._repr_fields()
        )


# ------------------------------------------------------------------------------------------------
# 1. the packaging parabola (7)
# ------------------------------------------------------------------------------------------------
class PackagingParabola(_PathTrajectory):
    """The paper's packaging move (7): M on a parabola in the vertical plane y = y0.

    x(t) = x0 + (xk - x0) s(t / tau), s(u) = u - sin(2 pi u) / (2 pi); y = y0;
    z = a x^2 + c x + d.

    *Default (the literal reading of (7))*: d = z0 and z(x0) = z0 force c = -a x0; z(xk) = zk then
    gives a = (zk - z0) / (xk (xk - x0)). For the SPEC defaults a = 2.638 1/m, c = -0.09154, and the
    path rises (z points down) up to 30.57 mm above the straight chord.

    *Lifted (option)*: ``lift = h`` replaces it by the parabola through the same two end points
    whose largest height above the chord is ``h`` m (upwards, i.e. towards -z; negative sags below
    it), reached at x = (x0 + xk) / 2: z = chord(x) - 4 h (x - x0)(xk - x) / (xk - x0)^2. Then
    d != z0 in general. ``lift = a (xk - x0)^2 / 4`` reproduces the literal parabola.

    The gripper keeps its world orientation (``gripper`` is always ``None``).

    Attributes:
        x0, y0, z0: Start point of M, m.
        xk, zk: End point of M (y = y0), m.
        a: Quadratic coefficient, 1/m.
        c: Linear coefficient (dimensionless).
        d: Constant term, m (= z0 for the literal parabola).
        lift: The requested chord clearance, m, or ``None`` for the literal parabola.
    """

    def __init__(
        self,
        *,
        x0: float,
        y0: float,
        z0: float,
        xk: float,
        zk: float,
        tau: float,
        lift: float | None = None,
        time_law: str = "cycloidal",
    ) -> None:
        """Build the move.

        Args:
            x0: Start x of M, m.
            y0: y of M (constant), m.
            z0: Start z of M, m (z points down).
            xk: End x of M, m (must differ from x0; non-zero for the literal parabola).
            zk: End z of M, m.
            tau: Duration, s (> 0).
            lift: ``None`` (default) for the literal (7); else the chord clearance, m.
            time_law: Rest-to-rest law; (7) uses ``"cycloidal"``.

        Raises:
            ParameterError: tau <= 0, xk == x0 (zero-length / vertical move), or xk == 0 with the
                literal parabola (then a is undetermined).
            NonFiniteInputError: Any input is NaN or infinite.
        """
        super().__init__(duration=_positive(tau, "tau", "s"), gripper=None, time_law=time_law)
        self.x0 = _real(x0, "x0", "m")
        self.y0 = _real(y0, "y0", "m")
        self.z0 = _real(z0, "z0", "m")
        self.xk = _real(xk, "xk", "m")
        self.zk = _real(zk, "zk", "m")
        self.lift = None if lift is None else _real(lift, "lift", "m")
        D = self.xk - self.x0
        if not abs(D) > _MIN_LENGTH:
            raise ParameterError(
                f"parameters 'x0' = {self.x0!r} m and 'xk' = {self.xk!r} m coincide: the parabola "
                "z(x) needs a horizontal move (use VerticalLine for a vertical one)"
            )
        if self.lift is None:
            if self.xk == 0.0:
                raise ParameterError(
                    "parameter 'xk' = 0 m: the literal parabola (7) z = a x^2 - a x0 x + z0 has "
                    "z(0) = z0, so a cannot fit zk; use the lift option"
                )
            self.a = (self.zk - self.z0) / (self.xk * D)
            self.c = -self.a * self.x0
            self.d = self.z0
        else:
            m = (self.zk - self.z0) / D
            k = 4.0 * self.lift / (D * D)
            self.a = k
            self.c = m - k * (self.x0 + self.xk)
            self.d = self.z0 - m * self.x0 + k * self.x0 * self.xk

    @classmethod
    def from_params(
        cls, params: Parameters | None = None, *, lift: float | None = None,
        time_law: str = "cycloidal",
    ) -> PackagingParabola:
        """The move of the parameter set: ``params.x0, y0, z0, xk, zk, tau``.

        Args:
            params: Parameter set; ``None`` means the SPEC v1 defaults.
            lift: See the class docstring; ``None`` for the literal (7).
            time_law: Rest-to-rest law.
        """
        p = Parameters() if params is None else params
        if not isinstance(p, Parameters):
            raise ParameterError(f"parameter 'params' must be a Parameters, got {type(p).__name__}")
        return cls(x0=p.x0, y0=p.y0, z0=p.z0, xk=p.xk, zk=p.zk, tau=p.tau, lift=lift,
                   time_law=time_law)

    @property
    def tau(self) -> float:
        """Duration, s (the paper's tau)."""
        return self.duration

    def z_of_x(self, x: Any) -> np.ndarray:
        """z = a x^2 + c x + d of the path, m, for x in m."""
        x = np.asarray(x, dtype=float)
        return (self.a * x + self.c) * x + self.d

    def chord_clearance(self, x: Any) -> np.ndarray:
        """Height of the path above the straight chord at abscissa x, m (positive = above, -z)."""
        x = np.asarray(x, dtype=float)
        chord = self.z0 + (self.zk - self.z0) * (x - self.x0) / (self.xk - self.x0)
        return chord - self.z_of_x(x)

    @property
    def apex_clearance(self) -> float:
        """Largest height above the chord, m, reached at x = (x0 + xk) / 2 (= a (xk - x0)^2 / 4)."""
        return float(self.chord_clearance(0.5 * (self.x0 + self.xk)))

    def _geometry(self, sigma: np.ndarray) -> ArrayTriple:
        D = self.xk - self.x0
        x = np.where(sigma == 1.0, self.xk, self.x0 + sigma * D)
        z = (self.a * x + self.c) * x + self.d
        # the end points exactly: z(x0) = z0, z(xk) = zk (the formula agrees to round-off)
        z = np.where(sigma == 0.0, self.z0, np.where(sigma == 1.0, self.zk, z))
        n = sigma.size
        P = np.column_stack([x, np.full(n, self.y0), z])
        P1 = np.column_stack([np.full(n, D), np.zeros(n), (2.0 * self.a * x + self.c) * D])
        P2 = np.column_stack([np.zeros(n), np.zeros(n), np.full(n, 2.0 * self.a * D * D)])
        return P, P1, P2

    def _repr_fields(self) -> list[tuple[str, Any]]:
        f = [("x0", self.x0), ("y0", self.y0), ("z0", self.z0), ("xk", self.xk),
             ("zk", self.zk), ("tau", self.duration)]
        if self.lift is not None:
            f.append(("lift", self.lift))
        return f + [("time_law", self.time_law)]


# ------------------------------------------------------------------------------------------------
# 2-4, 6-7. straight lines
# ------------------------------------------------------------------------------------------------
class PointToPoint(_Line):
    """Repositioning: M on the straight segment from ``start`` to ``end``, rest to rest.

    Attributes:
        length: Path length, m.
        direction: Unit vector start -> end.
    """

    def __init__(
        self,
        *,
        start: Sequence[float],
        end: Sequence[float],
        duration: float,
        gripper: Sequence[float] | None = None,
        time_law: str = "cycloidal",
    ) -> None:
        """Build the move.

        Args:
            start: Start point of M, (3,) m.
            end: End point of M, (3,) m (distinct from ``start``).
            duration: Duration, s (> 0).
            gripper: Constant gripper angles (psi, alpha, beta), rad; ``None`` keeps the world
                orientation.
            time_law: Rest-to-rest law (:data:`TIME_LAWS`).

        Raises:
            ParameterError: duration <= 0, ``end`` equal to ``start``, wrong shapes.
            NonFiniteInputError: NaN or infinite input.
        """
        a = _vector3(start, "start", "m")
        b = _vector3(end, "end", "m")
        super().__init__(start=a, end=b, duration=duration, gripper=gripper, time_law=time_law,
                         length_name="end")


class VerticalLine(_Line):
    """M moves vertically by ``dz`` from ``start`` (z points down: ``dz > 0`` lowers M)."""

    def __init__(
        self,
        *,
        start: Sequence[float],
        dz: float,
        duration: float,
        gripper: Sequence[float] | None = None,
        time_law: str = "cycloidal",
    ) -> None:
        """Build the move.

        Args:
            start: Start point of M, (3,) m.
            dz: Signed vertical displacement, m (non-zero; positive = down, away from the base).
            duration: Duration, s (> 0).
            gripper: Constant gripper angles, rad, or ``None`` (world orientation).
            time_law: Rest-to-rest law.

        Raises:
            ParameterError: dz == 0, duration <= 0.
            NonFiniteInputError: NaN or infinite input.
        """
        a = _vector3(start, "start", "m")
        self.dz = _real(dz, "dz", "m")
        super().__init__(start=a, end=a + np.array([0.0, 0.0, self.dz]), duration=duration,
                         gripper=gripper, time_law=time_law, length_name="dz")


class InclinedLine(_Line):
    """Straight line at any angle in a vertical plane.

    Direction (z down): e = (cos(elevation) cos(azimuth), cos(elevation) sin(azimuth),
    -sin(elevation)); the vertical plane contains e and the z axis.
    """

    def __init__(
        self,
        *,
        start: Sequence[float],
        length: float,
        elevation: float,
        duration: float,
        azimuth: float = 0.0,
        gripper: Sequence[float] | None = None,
        time_law: str = "cycloidal",
    ) -> None:
        """Build the move.

        Args:
            start: Start point of M, (3,) m.
            length: Path length, m (> 0).
            elevation: Angle above the horizontal, rad (positive = upwards, towards -z;
                +-pi/2 is vertical).
            duration: Duration, s (> 0).
            azimuth: Heading of the vertical plane, rad, from +x towards +y (0: the plane
                y = const).
            gripper: Constant gripper angles, rad, or ``None`` (world orientation).
            time_law: Rest-to-rest law.

        Raises:
            ParameterError: length <= 0, duration <= 0.
            NonFiniteInputError: NaN or infinite input.
        """
        a = _vector3(start, "start", "m")
        L = _positive(length, "length", "m")
        self.elevation = _real(elevation, "elevation", "rad")
        self.azimuth = _real(azimuth, "azimuth", "rad")
        ce, se = math.cos(self.elevation), math.sin(self.elevation)
        e = np.array([ce * math.cos(self.azimuth), ce * math.sin(self.azimuth), -se])
        super().__init__(start=a, end=a + L * e, duration=duration, gripper=gripper,
                         time_law=time_law, length_name="length")


class HorizontalLine(_Line):
    """Horizontal translation of M along a world axis (``axis="x"`` or ``"y"``) by ``distance``."""

    def __init__(
        self,
        *,
        start: Sequence[float],
        distance: float,
        duration: float,
        axis: str = "x",
        gripper: Sequence[float] | None = None,
        time_law: str = "cycloidal",
    ) -> None:
        """Build the move.

        Args:
            start: Start point of M, (3,) m.
            distance: Signed displacement along ``axis``, m (non-zero).
            duration: Duration, s (> 0).
            axis: ``"x"`` (default) or ``"y"``.
            gripper: Constant gripper angles, rad, or ``None`` (world orientation).
            time_law: Rest-to-rest law.

        Raises:
            ParameterError: distance == 0, duration <= 0, unknown axis.
            NonFiniteInputError: NaN or infinite input.
        """
        a = _vector3(start, "start", "m")
        if axis not in ("x", "y"):
            raise ParameterError(f"parameter 'axis' must be 'x' or 'y', got {axis!r}")
        self.axis = axis
        self.distance = _real(distance, "distance", "m")
        e = np.array([1.0, 0.0, 0.0]) if axis == "x" else np.array([0.0, 1.0, 0.0])
        super().__init__(start=a, end=a + self.distance * e, duration=duration, gripper=gripper,
                         time_law=time_law, length_name="distance")


class HorizontalInclinedLine(_Line):
    """Straight line at any heading in the horizontal plane z = start z.

    Direction e = (cos(heading), sin(heading), 0).
    """

    def __init__(
        self,
        *,
        start: Sequence[float],
        length: float,
        heading: float,
        duration: float,
        gripper: Sequence[float] | None = None,
        time_law: str = "cycloidal",
    ) -> None:
        """Build the move.

        Args:
            start: Start point of M, (3,) m.
            length: Path length, m (> 0).
            heading: Angle from +x towards +y, rad.
            duration: Duration, s (> 0).
            gripper: Constant gripper angles, rad, or ``None`` (world orientation).
            time_law: Rest-to-rest law.

        Raises:
            ParameterError: length <= 0, duration <= 0.
            NonFiniteInputError: NaN or infinite input.
        """
        a = _vector3(start, "start", "m")
        L = _positive(length, "length", "m")
        self.heading = _real(heading, "heading", "rad")
        e = np.array([math.cos(self.heading), math.sin(self.heading), 0.0])
        super().__init__(start=a, end=a + L * e, duration=duration, gripper=gripper,
                         time_law=time_law, length_name="length")


# ------------------------------------------------------------------------------------------------
# 5, 8. plane curves given as graphs
# ------------------------------------------------------------------------------------------------
def _graph_function(
    f: Any, df: Any, ddf: Any, names: tuple[str, str, str], lo: float, hi: float
) -> tuple[Callable[[np.ndarray], np.ndarray], ...]:
    """The three vectorised functions of a graph given as a polynomial or a callable triple."""
    fn, dn, ddn = names
    if isinstance(f, np.polynomial.Polynomial) or (
        not callable(f) and isinstance(f, (Sequence, np.ndarray))
    ):
        if df is not None or ddf is not None:
            raise ParameterError(
                f"parameters {dn!r} and {ddn!r} must be None when {fn!r} is a polynomial"
            )
        if isinstance(f, np.polynomial.Polynomial):
            poly = f
        else:
            coef = np.array(f, dtype=float)
            if coef.ndim != 1 or coef.size == 0:
                raise ParameterError(
                    f"parameter {fn!r} as coefficients must be a non-empty 1-D sequence "
                    "(lowest degree first)"
                )
            if not np.all(np.isfinite(coef)):
                raise NonFiniteInputError(f"parameter {fn!r} has non-finite coefficients")
            poly = np.polynomial.Polynomial(coef)
        d1, d2 = poly.deriv(1), poly.deriv(2)
        return (lambda x: np.asarray(poly(x), float), lambda x: np.asarray(d1(x), float),
                lambda x: np.asarray(d2(x), float))
    if not callable(f):
        raise ParameterError(
            f"parameter {fn!r} must be a callable, a numpy Polynomial or a coefficient sequence"
        )
    if not (callable(df) and callable(ddf)):
        raise ParameterError(
            f"parameters {dn!r} and {ddn!r} (the first and second derivatives) are required "
            f"callables when {fn!r} is a callable"
        )
    F = lambda x: _eval_scalar_fn(f, x, fn)  # noqa: E731
    DF = lambda x: _eval_scalar_fn(df, x, dn)  # noqa: E731
    DDF = lambda x: _eval_scalar_fn(ddf, x, ddn)  # noqa: E731
    F(np.linspace(lo, hi, 17))  # finiteness over the range
    _check_derivative(F, DF, lo, hi, fn, dn)
    _check_derivative(DF, DDF, lo, hi, dn, ddn)
    return F, DF, DDF


class VerticalPlaneCurve(_PathTrajectory):
    """M on a given curve z = f(h) in a vertical plane.

    The plane passes through the horizontal point ``origin`` = (x_o, y_o) with heading ``azimuth``;
    h is the horizontal abscissa along it: M = (x_o + h cos(azimuth), y_o + h sin(azimuth), f(h)).
    With ``origin = (0, y0)`` and ``azimuth = 0`` this is z = f(x) in the plane y = y0. h runs from
    ``h_start`` to ``h_end`` by the time law.
    """

    def __init__(
        self,
        *,
        z_of: Callable[[Any], Any] | np.polynomial.Polynomial | Sequence[float],
        h_start: float,
        h_end: float,
        duration: float,
        dz_of: Callable[[Any], Any] | None = None,
        ddz_of: Callable[[Any], Any] | None = None,
        origin: Sequence[float] = (0.0, 0.0),
        azimuth: float = 0.0,
        gripper: Sequence[float] | None = None,
        time_law: str = "cycloidal",
    ) -> None:
        """Build the move.

        Args:
            z_of: The curve z = f(h) in m for h in m: a callable (then ``dz_of`` and ``ddz_of`` are
                required; vectorised callables are used as such, others elementwise), a
                ``numpy.polynomial.Polynomial``, or polynomial coefficients, lowest degree first.
            h_start: Start abscissa, m.
            h_end: End abscissa, m (distinct from ``h_start``).
            duration: Duration, s (> 0).
            dz_of: df/dh (dimensionless), callable; only with a callable ``z_of``.
            ddz_of: d2f/dh2, 1/m, callable; only with a callable ``z_of``.
            origin: Horizontal point (x, y) of the plane at h = 0, m.
            azimuth: Heading of the plane, rad, from +x towards +y.
            gripper: Constant gripper angles, rad, or ``None`` (world orientation).
            time_law: Rest-to-rest law.

        Raises:
            ParameterError: h_end == h_start, duration <= 0, missing derivatives, derivatives that
                contradict ``z_of`` (checked against central differences).
            NonFiniteInputError: NaN or infinite input, or a curve value that is not finite.
        """
        super().__init__(duration=duration, gripper=gripper, time_law=time_law)
        self.h_start = _real(h_start, "h_start", "m")
        self.h_end = _real(h_end, "h_end", "m")
        if not abs(self.h_end - self.h_start) > _MIN_LENGTH:
            raise ParameterError(
                f"parameter 'h_end' = {self.h_end!r} m equals 'h_start': zero-length path"
            )
        o = np.array(origin, dtype=float) if not isinstance(origin, str) else None
        if o is None or o.shape != (2,):
            raise ParameterError(f"parameter 'origin' must be a horizontal point (x, y) in m, "
                                 f"got {origin!r}")
        if not np.all(np.isfinite(o)):
            raise NonFiniteInputError(f"parameter 'origin' must be finite (m), got {origin!r}")
        self.origin = o
        self.azimuth = _real(azimuth, "azimuth", "rad")
        self._f, self._df, self._ddf = _graph_function(
            z_of, dz_of, ddz_of, ("z_of", "dz_of", "ddz_of"), self.h_start, self.h_end
        )

    def _geometry(self, sigma: np.ndarray) -> ArrayTriple:
        D = self.h_end - self.h_start
        h = (1.0 - sigma) * self.h_start + sigma * self.h_end
        ca, sa = math.cos(self.azimuth), math.sin(self.azimuth)
        n = sigma.size
        P = np.column_stack([self.origin[0] + h * ca, self.origin[1] + h * sa, self._f(h)])
        P1 = np.column_stack([np.full(n, D * ca), np.full(n, D * sa), self._df(h) * D])
        P2 = np.column_stack([np.zeros(n), np.zeros(n), self._ddf(h) * D * D])
        return P, P1, P2

    def _repr_fields(self) -> list[tuple[str, Any]]:
        return [("h_start", self.h_start), ("h_end", self.h_end),
                ("origin", tuple(self.origin.tolist())), ("azimuth", self.azimuth)] + (
            super()._repr_fields()
        )


class HorizontalPlaneCurve(_PathTrajectory):
    """M on a given curve y = f(x) in the horizontal plane z = ``z``; x runs from x_start to x_end.

    For closed or multi-valued horizontal curves (a circle) use :class:`SpatialCurve` with a
    constant z component.
    """

    def __init__(
        self,
        *,
        y_of: Callable[[Any], Any] | np.polynomial.Polynomial | Sequence[float],
        x_start: float,
        x_end: float,
        z: float,
        duration: float,
        dy_of: Callable[[Any], Any] | None = None,
        ddy_of: Callable[[Any], Any] | None = None,
        gripper: Sequence[float] | None = None,
        time_law: str = "cycloidal",
    ) -> None:
        """Build the move.

        Args:
            y_of: The curve y = f(x) in m for x in m: a callable (then ``dy_of`` and ``ddy_of`` are
                required), a ``numpy.polynomial.Polynomial``, or coefficients, lowest degree first.
            x_start: Start x, m.
            x_end: End x, m (distinct from ``x_start``).
            z: Height of the plane, m (z points down).
            duration: Duration, s (> 0).
            dy_of: df/dx, callable; only with a callable ``y_of``.
            ddy_of: d2f/dx2, 1/m, callable; only with a callable ``y_of``.
            gripper: Constant gripper angles, rad, or ``None`` (world orientation).
            time_law: Rest-to-rest law.

        Raises:
            ParameterError: x_end == x_start, duration <= 0, missing or wrong derivatives.
            NonFiniteInputError: NaN or infinite input or curve value.
        """
        super().__init__(duration=duration, gripper=gripper, time_law=time_law)
        self.x_start = _real(x_start, "x_start", "m")
        self.x_end = _real(x_end, "x_end", "m")
        self.z = _real(z, "z", "m")
        if not abs(self.x_end - self.x_start) > _MIN_LENGTH:
            raise ParameterError(
                f"parameter 'x_end' = {self.x_end!r} m equals 'x_start': zero-length path"
            )
        self._f, self._df, self._ddf = _graph_function(
            y_of, dy_of, ddy_of, ("y_of", "dy_of", "ddy_of"), self.x_start, self.x_end
        )

    def _geometry(self, sigma: np.ndarray) -> ArrayTriple:
        D = self.x_end - self.x_start
        x = (1.0 - sigma) * self.x_start + sigma * self.x_end
        n = sigma.size
        P = np.column_stack([x, self._f(x), np.full(n, self.z)])
        P1 = np.column_stack([np.full(n, D), self._df(x) * D, np.zeros(n)])
        P2 = np.column_stack([np.zeros(n), self._ddf(x) * D * D, np.zeros(n)])
        return P, P1, P2

    def _repr_fields(self) -> list[tuple[str, Any]]:
        return [("x_start", self.x_start), ("x_end", self.x_end), ("z", self.z)] + (
            super()._repr_fields()
        )


# ------------------------------------------------------------------------------------------------
# 9. spatial curves and splines
# ------------------------------------------------------------------------------------------------
class _PolynomialSpline:
    """Natural interpolating spline of odd degree k (3 or 5) through (knots, values), C^(k-1).

    Segment j is sum_m c[j, m] u^m with u = (lam - knots[j]) / h[j]. Conditions: interpolation at
    both ends of every segment, continuity of derivatives 1..k-1 at interior knots, and derivatives
    (k+1)/2..k-1 zero at both ends (natural). Solved as one dense linear system (small K).
    """

    def __init__(self, knots: np.ndarray, values: np.ndarray, degree: int) -> None:
        self.knots = knots
        self.h = np.diff(knots)
        n, k = self.h.size, degree
        nc = k + 1
        self.degree = k
        fact = [math.factorial(m) for m in range(nc)]

        def D(r: int, u: float) -> np.ndarray:
            return np.array([fact[m] / fact[m - r] * u ** (m - r) if m >= r else 0.0
                             for m in range(nc)])

        A = np.zeros((nc * n, nc * n))
        B = np.zeros((nc * n, 3))
        row = 0
        for j in range(n):
            A[row, j * nc:(j + 1) * nc] = D(0, 0.0)
            B[row] = values[j]
            A[row + 1, j * nc:(j + 1) * nc] = D(0, 1.0)
            B[row + 1] = values[j + 1]
            row += 2
        hm = float(np.mean(self.h))
        for j in range(1, n):
            for r in range(1, k):
                A[row, (j - 1) * nc:j * nc] = D(r, 1.0) * (hm / self.h[j - 1]) ** r
                A[row, j * nc:(j + 1) * nc] = -D(r, 0.0) * (hm / self.h[j]) ** r
                row += 1
        for r in range((k + 1) // 2, k):
            A[row, 0:nc] = D(r, 0.0)
            A[row + 1, (n - 1) * nc:] = D(r, 1.0)
            row += 2
        assert row == nc * n
        self.coef = np.linalg.solve(A, B).reshape(n, nc, 3)

    def __call__(self, lam: np.ndarray) -> ArrayTriple:
        n, k = self.h.size, self.degree
        j = np.clip(np.searchsorted(self.knots, lam, side="right") - 1, 0, n - 1)
        h = self.h[j]
        u = (lam - self.knots[j]) / h
        m = np.arange(k + 1)
        pw = u[:, None] ** m  # (N, k+1)
        pw1 = np.zeros_like(pw)
        pw1[:, 1:] = m[1:] * pw[:, :-1]
        pw2 = np.zeros_like(pw)
        pw2[:, 2:] = (m[2:] * (m[2:] - 1)) * pw[:, :-2]
        c = self.coef[j]  # (N, k+1, 3)
        P = np.einsum("nm,nmd->nd", pw, c)
        P1 = np.einsum("nm,nmd->nd", pw1, c) / h[:, None]
        P2 = np.einsum("nm,nmd->nd", pw2, c) / (h * h)[:, None]
        return P, P1, P2


class SpatialCurve(_PathTrajectory):
    """M on an arbitrary spatial curve.

    Either a curve r(lambda) with its first and second derivatives for lambda from ``lam_start`` to
    ``lam_end`` (the time law drives lambda), or, with :meth:`through_waypoints`, a natural cubic
    (C2) or quintic (C4) interpolating spline through waypoints, parametrised by chord length.
    """

    def __init__(
        self,
        *,
        r: Callable[[float], Sequence[float]],
        dr: Callable[[float], Sequence[float]],
        ddr: Callable[[float], Sequence[float]],
        duration: float,
        lam_start: float = 0.0,
        lam_end: float = 1.0,
        gripper: Sequence[float] | None = None,
        time_law: str = "cycloidal",
    ) -> None:
        """Build the move.

        Args:
            r: Curve, scalar lambda -> position (3,) m (called elementwise).
            dr: dr/dlambda, scalar -> (3,) m per unit of lambda.
            ddr: d2r/dlambda2, scalar -> (3,).
            duration: Duration, s (> 0).
            lam_start: Start value of the curve parameter.
            lam_end: End value (distinct from ``lam_start``).
            gripper: Constant gripper angles, rad, or ``None`` (world orientation).
            time_law: Rest-to-rest law.

        Raises:
            ParameterError: lam_end == lam_start, a closed-up curve of zero length, duration <= 0,
                callables of the wrong shape, derivatives that contradict ``r``.
            NonFiniteInputError: NaN or infinite input or curve value.
        """
        super().__init__(duration=duration, gripper=gripper, time_law=time_law)
        self.lam_start = _real(lam_start, "lam_start", "")
        self.lam_end = _real(lam_end, "lam_end", "")
        if not abs(self.lam_end - self.lam_start) > 0.0:
            raise ParameterError(
                f"parameter 'lam_end' = {self.lam_end!r} equals 'lam_start': zero-length path"
            )
        for f, name in ((r, "r"), (dr, "dr"), (ddr, "ddr")):
            if not callable(f):
                raise ParameterError(f"parameter {name!r} must be a callable lambda -> (3,)")
        R = lambda x: _eval_vector_fn(r, x, "r")  # noqa: E731
        DR = lambda x: _eval_vector_fn(dr, x, "dr")  # noqa: E731
        DDR = lambda x: _eval_vector_fn(ddr, x, "ddr")  # noqa: E731
        lam = np.linspace(self.lam_start, self.lam_end, 65)
        pts = R(lam)
        length = float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)))
        if not length > _MIN_LENGTH:
            raise ParameterError(
                f"parameter 'r' describes a zero-length path (polyline length {length!r} m)"
            )
        _check_derivative(R, DR, self.lam_start, self.lam_end, "r", "dr")
        _check_derivative(DR, DDR, self.lam_start, self.lam_end, "dr", "ddr")
        self._fns = (R, DR, DDR)
        self._spline: _PolynomialSpline | None = None
        self.waypoints: np.ndarray | None = None

    @classmethod
    def through_waypoints(
        cls,
        waypoints: Any,
        *,
        duration: float,
        degree: int = 3,
        gripper: Sequence[float] | None = None,
        time_law: str = "cycloidal",
    ) -> SpatialCurve:
        """An interpolating spline through waypoints, run rest to rest.

        Args:
            waypoints: (K, 3) points of M in m, K >= 2 (K >= 3 for degree 5), consecutive
                points distinct. The curve passes through all of them in order (chord-length
                parametrisation).
            duration: Duration, s (> 0).
            degree: 3 (natural cubic, C2: zero curvature at the ends) or 5 (natural quintic, C4:
                third and fourth derivatives zero at the ends).
            gripper: Constant gripper angles, rad, or ``None`` (world orientation).
            time_law: Rest-to-rest law.

        Raises:
            ParameterError: Wrong shape, fewer than 2 points, repeated consecutive points, bad
                degree, duration <= 0.
            NonFiniteInputError: NaN or infinite waypoint.
        """
        try:
            W = np.array(waypoints, dtype=float)
        except (TypeError, ValueError):
            raise ParameterError(
                "parameter 'waypoints' must be a (K, 3) array of points in m"
            ) from None
        if W.ndim != 2 or W.shape[1] != 3 or W.shape[0] < 2:
            raise ParameterError(
                f"parameter 'waypoints' must have shape (K, 3) with K >= 2, got {W.shape}"
            )
        if not np.all(np.isfinite(W)):
            raise NonFiniteInputError("parameter 'waypoints' must be finite (m)")
        if degree not in (3, 5) or isinstance(degree, bool):
            raise ParameterError(f"parameter 'degree' must be 3 or 5, got {degree!r}")
        if degree == 5 and W.shape[0] < 3:
            raise ParameterError(
                "parameter 'waypoints': a natural quintic spline needs at least 3 points "
                "(through 2 it is not unique); use degree=3 or PointToPoint"
            )
        seg = np.linalg.norm(np.diff(W, axis=0), axis=1)
        if not np.all(seg > _MIN_LENGTH):
            j = int(np.argmin(seg))
            raise ParameterError(
                f"parameter 'waypoints': points {j} and {j + 1} coincide (zero-length segment)"
            )
        self = cls.__new__(cls)
        _PathTrajectory.__init__(self, duration=duration, gripper=gripper, time_law=time_law)
        knots = np.concatenate([[0.0], np.cumsum(seg)])
        self._spline = _PolynomialSpline(knots, W, int(degree))
        self.lam_start, self.lam_end = 0.0, float(knots[-1])
        W.setflags(write=False)
        self.waypoints = W
        self._fns = None
        return self

    @property
    def degree(self) -> int | None:
        """Spline degree (3 or 5), or ``None`` for a callable curve."""
        return None if self._spline is None else self._spline.degree

    @property
    def knots(self) -> np.ndarray | None:
        """Chord-length parameter of the waypoints, m (spline only)."""
        return None if self._spline is None else self._spline.knots

    def _geometry(self, sigma: np.ndarray) -> ArrayTriple:
        D = self.lam_end - self.lam_start
        lam = (1.0 - sigma) * self.lam_start + sigma * self.lam_end
        if self._spline is not None:
            P, P1, P2 = self._spline(lam)
            if self.waypoints is not None:  # exact end points
                P[sigma == 0.0] = self.waypoints[0]
                P[sigma == 1.0] = self.waypoints[-1]
        else:
            R, DR, DDR = self._fns
            P, P1, P2 = R(lam), DR(lam), DDR(lam)
        return P, P1 * D, P2 * (D * D)

    def _repr_fields(self) -> list[tuple[str, Any]]:
        if self._spline is not None:
            f = [("waypoints", len(self.waypoints)), ("degree", self.degree)]
        else:
            f = [("lam_start", self.lam_start), ("lam_end", self.lam_end)]
        return f + super()._repr_fields()


# ------------------------------------------------------------------------------------------------
# 10. gripper re-orientation
# ------------------------------------------------------------------------------------------------
class GripperReorientation(Trajectory):
    """M held at ``point``; the gripper angles move rest-to-rest from one set to another.

    gripper(t) = g0 + (g1 - g0) s(t / duration), (psi, alpha, beta) in rad.
    """

    def __init__(
        self,
        *,
        point: Sequence[float],
        gripper_start: Sequence[float],
        gripper_end: Sequence[float],
        duration: float,
        time_law: str = "cycloidal",
    ) -> None:
        """Build the move.

        Args:
            point: Fixed position of M, (3,) m.
            gripper_start: Initial (psi, alpha, beta), rad.
            gripper_end: Final (psi, alpha, beta), rad (distinct from ``gripper_start``).
            duration: Duration, s (> 0).
            time_law: Rest-to-rest law.

        Raises:
            ParameterError: gripper_end == gripper_start (nothing moves), duration <= 0.
            NonFiniteInputError: NaN or infinite input.
        """
        super().__init__(duration=duration, time_law=time_law)
        self.point = _vector3(point, "point", "m")
        self.gripper_start = _vector3(gripper_start, "gripper_start", "rad")
        self.gripper_end = _vector3(gripper_end, "gripper_end", "rad")
        if not float(np.max(np.abs(self.gripper_end - self.gripper_start))) > _MIN_LENGTH:
            raise ParameterError(
                "parameter 'gripper_end' equals 'gripper_start': zero-length re-orientation"
            )

    def _evaluate(self, t: np.ndarray) -> ArrayTriple:
        p = np.tile(self.point, (t.size, 1))
        return p, np.zeros_like(p), np.zeros_like(p)

    def _evaluate_gripper(self, t: np.ndarray) -> ArrayTriple:
        s, ds, dds = self._law(t)
        g0, g1 = self.gripper_start, self.gripper_end
        g = (1.0 - s)[:, None] * g0 + s[:, None] * g1
        return g, ds[:, None] * (g1 - g0), dds[:, None] * (g1 - g0)

    def _repr_fields(self) -> list[tuple[str, Any]]:
        return [("point", tuple(self.point.tolist())),
                ("gripper_start", tuple(self.gripper_start.tolist())),
                ("gripper_end", tuple(self.gripper_end.tolist()))] + super()._repr_fields()


# ------------------------------------------------------------------------------------------------
# feasibility
# ------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class LimitCheck:
    """Peak of one quantity over a trajectory against its rating.

    Attributes:
        quantity: What is checked (e.g. ``"rod speed"``).
        unit: SI unit of ``peak`` and ``rating``.
        peak: Largest absolute value over the samples, or ``None`` when the model has no such
            quantity (servo torques of the reduced model).
        rating: The limit (LA36 / servo rating, voltage limit).
        time: Time of the peak, s, or ``None``.
        index: Leg or servo number (1..3) of the peak, or ``None``.
    """

    quantity: str
    unit: str
    peak: float | None
    rating: float
    time: float | None = None
    index: int | None = None

    @property
    def ok(self) -> bool:
        """``True`` when the peak does not exceed the rating (or is not applicable)."""
        return self.peak is None or self.peak <= self.rating

    @property
    def utilisation(self) -> float | None:
        """peak / rating, or ``None``."""
        return None if self.peak is None else self.peak / self.rating


@dataclass(frozen=True, eq=False)
class FeasibilityReport:
    """Result of :func:`check_feasibility`. All values SI.

    Attributes:
        trajectory: ``repr`` of the trajectory.
        variant: Model variant used (``"full"`` / ``"reduced"``).
        rod_speed: Peak |dl_i/dt| vs ``params.v_max`` (m/s).
        force: Peak |F_i| (actuator force, friction included) vs ``params.F_max`` (N).
        voltage: Peak |u_i| of (21), u = (F + s dl/dt) / r, vs ``params.u_max`` (V).
        servo_torque: Peak gripper servo torque vs ``params.servo_torque`` (N m); ``peak`` is
            ``None`` for the reduced model.
        servo_speed: Peak gripper joint rate vs ``params.servo_speed`` (rad/s); for a trajectory
            that keeps the world orientation this is |d psi/dt| = |d gamma/dt|.
        stroke_margin: Smallest distance of a leg length to the stroke ends at the samples, m.
        times: Sample times, (N,) s.
        lengths: Leg lengths, (N, 3) m.
        length_rates: dl_i/dt, (N, 3) m/s.
        forces: F_i, (N, 3) N.
        voltages: u_i, (N, 3) V.
        servo_torques: (N, 3) N m, or ``None``.
        servo_rates: (N, 3) rad/s.
    """

    trajectory: str
    variant: str
    rod_speed: LimitCheck
    force: LimitCheck
    voltage: LimitCheck
    servo_torque: LimitCheck
    servo_speed: LimitCheck
    stroke_margin: float
    times: np.ndarray
    lengths: np.ndarray
    length_rates: np.ndarray
    forces: np.ndarray
    voltages: np.ndarray
    servo_torques: np.ndarray | None
    servo_rates: np.ndarray

    @property
    def checks(self) -> tuple[LimitCheck, ...]:
        """The five limit checks, in table order."""
        return (self.rod_speed, self.force, self.voltage, self.servo_torque, self.servo_speed)

    @property
    def ok(self) -> bool:
        """``True`` when every peak is within its rating."""
        return all(c.ok for c in self.checks)

    def __str__(self) -> str:
        head = (f"Feasibility of {self.trajectory} on the {self.variant!r} model "
                f"({self.times.size} samples over {self.times[-1]:.4g} s)")
        rows = [f"{'quantity':<14} {'peak':>10} {'rating':>10} {'unit':<6} {'use':>7} "
                f"{'at t [s]':>9} {'where':<8} ok"]
        for c in self.checks:
            if c.peak is None:
                rows.append(f"{c.quantity:<14} {'n/a':>10} {c.rating:>10.4g} {c.unit:<6} "
                            f"{'':>7} {'':>9} {'':<8} -")
                continue
            where = "" if c.index is None else (
                f"leg {c.index}" if c.quantity in ("rod speed", "force", "voltage")
                else f"servo {c.index}")
            rows.append(f"{c.quantity:<14} {c.peak:>10.4g} {c.rating:>10.4g} {c.unit:<6} "
                        f"{100 * c.utilisation:>6.1f}% {c.time:>9.4g} {where:<8} "
                        f"{'yes' if c.ok else 'NO'}")
        rows.append(f"stroke margin: {1e3 * self.stroke_margin:.2f} mm")
        rows.append("overall: " + ("feasible" if self.ok else "NOT feasible"))
        return "\n".join([head, *rows])


def _peak(quantity: str, unit: str, values: np.ndarray | None, rating: float,
          times: np.ndarray) -> LimitCheck:
    if values is None:
        return LimitCheck(quantity, unit, None, rating)
    a = np.abs(values)
    k, i = np.unravel_index(int(np.argmax(a)), a.shape)
    return LimitCheck(quantity, unit, float(a[k, i]), rating, float(times[k]), int(i) + 1)


def check_feasibility(robot: Any, trajectory: Trajectory, samples: int = 200) -> FeasibilityReport:
    """Peak rod speed, force, voltage and servo load of a trajectory against the ratings.

    At ``samples`` equally spaced times the state (q, v, a) comes from
    ``robot.state_from_point``, the actuator forces and servo torques from
    ``robot.inverse_dynamics`` (feed-forward, friction included), the rod speeds from
    ``robot.length_rates`` and the voltages from (21): u = (F + s dl/dt) / r.

    Args:
        robot: A ``tripod.Tripod`` (``params``, ``variant``, ``state_from_point``,
            ``inverse_dynamics``, ``lengths``, ``length_rates``).
        trajectory: Any :class:`Trajectory`.
        samples: Number of sample times, >= 2 (the peaks between samples are not seen; 200 samples
            resolve the packaging move's peaks to about 1e-4 relative).

    Returns:
        The :class:`FeasibilityReport`.

    Raises:
        WorkspaceError: (or its subclasses StrokeError, JointLimitError) from the inverse
            kinematics at the first sample outside the workspace; the message adds the time.
        ParameterError: Bad ``samples``, a non-trajectory, or a trajectory that moves the
            gripper checked on the reduced model (which cannot represent it).
    """
    if not isinstance(trajectory, Trajectory):
        raise ParameterError(
            f"parameter 'trajectory' must be a Trajectory, got {type(trajectory).__name__}"
        )
    params = robot.params
    t = trajectory.times(samples)
    p, dp, ddp = trajectory.sample_many(t)
    g = trajectory.gripper_many(t)
    variant = str(getattr(robot, "variant", "?"))
    if variant == "reduced" and g is not None and (np.any(g[1] != 0.0) or np.any(g[2] != 0.0)):
        raise ParameterError(
            f"trajectory {trajectory!r} moves the gripper, but the 'reduced' model holds it fixed "
            "(SPEC section 3); check it with Tripod(variant='full')"
        )
    n = t.size
    lengths = np.empty((n, 3))
    rates = np.empty((n, 3))
    forces = np.empty((n, 3))
    torques: np.ndarray | None = np.empty((n, 3))
    for k in range(n):
        kw: dict[str, Any] = {}
        if g is not None:
            kw = {"gripper": g[0][k], "dgripper": g[1][k], "ddgripper": g[2][k]}
        try:
            q, v, a = robot.state_from_point(p[k], dp[k], ddp[k], **kw)
        except WorkspaceError as exc:
            msg = (f"{exc} (trajectory {trajectory!r} at t = {t[k]:.6g} s, "
                   f"M = {np.array2string(p[k], precision=4)} m)")
            try:
                new = type(exc)(msg, leg=exc.leg, margin=exc.margin)
            except TypeError:  # a subclass with another signature: keep the original
                raise exc from None
            raise new from exc
        res = robot.inverse_dynamics(q, v, a)
        lengths[k] = np.asarray(robot.lengths(q), dtype=float)
        rates[k] = np.asarray(robot.length_rates(q, v), dtype=float)
        forces[k] = np.asarray(res.F, dtype=float)
        st = getattr(res, "servo_torques", None)
        if st is None or torques is None:
            torques = None
        else:
            torques[k] = np.asarray(st, dtype=float)
    voltages = (forces + params.s * rates) / params.r
    if g is not None:
        servo_rates = g[1]
    else:  # psi = -gamma, gamma = atan(x / z): d gamma/dt = (x' z - x z') / (x^2 + z^2)
        x, z, dx, dz = p[:, 0], p[:, 2], dp[:, 0], dp[:, 2]
        servo_rates = np.zeros((n, 3))
        servo_rates[:, 0] = -(dx * z - x * dz) / (x * x + z * z)
    margin = float(np.min(np.minimum(lengths - params.l_min, params.l_max - lengths)))
    return FeasibilityReport(
        trajectory=repr(trajectory),
        variant=variant,
        rod_speed=_peak("rod speed", "m/s", rates, params.v_max, t),
        force=_peak("force", "N", forces, params.F_max, t),
        voltage=_peak("voltage", "V", voltages, params.u_max, t),
        servo_torque=_peak("servo torque", "N m", torques, params.servo_torque, t),
        servo_speed=_peak("servo speed", "rad/s", servo_rates, params.servo_speed, t),
        stroke_margin=margin,
        times=t,
        lengths=lengths,
        length_rates=rates,
        forces=forces,
        voltages=voltages,
        servo_torques=torques,
        servo_rates=servo_rates,
    )
