"""The paper's packaging move (7): M on a parabola in a vertical plane (motion 1).

:class:`PackagingParabola` is the literal reading of (7) (``docs/conventions.md`` section 4) or,
with ``lift``, the parabola through the same end points with a given clearance above the chord.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from tripod.exceptions import ParameterError
from tripod.parameters import Parameters
from tripod.trajectories.base import _MIN_LENGTH, ArrayTriple, _PathTrajectory, _positive, _real

__all__ = ["PackagingParabola"]


class PackagingParabola(_PathTrajectory):
    """The paper's packaging move (7): M on a parabola in the vertical plane y = y0.

    x(t) = x0 + (xk - x0) s(t / tau), s(u) = u - sin(2 pi u) / (2 pi); y = y0;
    z = a x^2 + c x + d.

    *Default (the literal reading of (7))*: d = z0 and z(x0) = z0 force c = -a x0; z(xk) = zk then
    gives a = (zk - z0) / (xk (xk - x0)). For the v1 defaults (``docs/conventions.md`` section 4)
    a = 2.638 1/m, c = -0.09154, and the path rises (z points down) up to 30.57 mm above the
    straight chord.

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
                "z(x) needs a horizontal move (use Line.vertical for a vertical one)"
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
            params: Parameter set; ``None`` means the v1 defaults (``docs/conventions.md`` section 2).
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
