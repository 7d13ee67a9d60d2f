"""Curved paths of M: graphs in a vertical or horizontal plane, spatial curves and splines.

Motions 5 (:class:`VerticalPlaneCurve`, z = f(h) in a vertical plane), 8
(:class:`HorizontalPlaneCurve`, y = f(x) at constant z) and 9 (:class:`SpatialCurve`, a curve
r(lambda) or a natural cubic / quintic spline through waypoints). A user-given curve comes with
its two derivatives, checked against central differences of it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from tripod.exceptions import NonFiniteInputError, ParameterError
from tripod.trajectories.base import (
    _MIN_LENGTH,
    ArrayTriple,
    _check_derivative,
    _eval_scalar_fn,
    _eval_vector_fn,
    _PathTrajectory,
    _real,
)

__all__ = ["VerticalPlaneCurve", "HorizontalPlaneCurve", "SpatialCurve"]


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
                "(through 2 it is not unique); use degree=3 or Line.point_to_point"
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
