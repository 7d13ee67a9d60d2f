"""The base of every programmed motion: samples, the :class:`Trajectory` interface, time laws.

A trajectory gives, at time ``t`` in ``[0, duration]`` s, the position ``p`` (m), velocity ``dp``
(m/s) and acceleration ``ddp`` (m/s^2) of the hinge node M in the absolute frame Oxyz (z points
down, ``docs/conventions.md`` section 1), and the gripper angles (psi, alpha, beta) with their
rates, or ``None`` = keep the gripper's world orientation. A path motion (:class:`_PathTrajectory`)
is a fixed geometric path P(sigma), sigma in [0, 1], run by a rest-to-rest time law
sigma = s(t / duration) (:data:`TIME_LAWS`, :func:`_law`). The argument validators shared by the
motion classes (``_real``, ``_positive``, ``_vector3``, ...) live here too.
"""

from __future__ import annotations

import abc
import math
import numbers
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from tripod.exceptions import NonFiniteInputError, ParameterError

__all__ = ["TrajectorySample", "Trajectory", "TIME_LAWS"]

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
