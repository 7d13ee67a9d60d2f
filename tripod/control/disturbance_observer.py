"""The compensating law with a leg-space disturbance observer: :class:`DisturbanceObserverController`.

Model. Per leg the law (19)-(21) asks for the acceleration l''_cmd of (20); the plant gets
l'' = l''_cmd + delta, delta the acceleration that the controller's model does not explain (a
payload other than the assumed 2 kg, a friction mismatch, the reduced model's missing gripper
dynamics). A linear extended-state observer (ESO, Gao, "Scaling and bandwidth-parameterization
based controller tuning", ACC 2003) of x = (l, l', delta) per leg, with delta' = 0 as its model,
is driven by the **length** measurement only, and the law (Chen, Yang, Guo and Li,
"Disturbance-observer-based control and related methods -- an overview", IEEE TIE 63(2), 2016)
subtracts the estimate from (20),

    l''_cmd = l''_pr + b1 (l'_pr - l'^) + b2 (l_pr - l) - delta^,

and (``rate_from_observer``, the default) feeds back the observer's rate l'^ instead of the
measured one, in (20) and in the back-EMF term s l'/r of (21): the rate reading (with the noise
of a difference over 10 ms, 14 mm/s in the benchmark's ``noise`` condition) enters (21)
multiplied by s = 3125 N s/m, 44 N of force noise; the observer's rate has 1 mm/s (3 N) at
w_o = 20 rad/s. The measured rate is not used at all then (the observer starts from the
programmed rate).

The back-EMF and the observer's model (``back_emf_model``). The law compensates the back-EMF
and friction (s + xi) l' with the rate it feeds back, v = l'^ (predicted to mid-period,
:func:`~tripod.control.compensating.held_law`), not the true l': the plant gets
M_l l'' = M_l l''_cmd + (s + xi) (v - l') + M_l delta, M_l the leg-space inertia (3, 3) of the
model, so that the rate error is an acceleration K (v - l'), K = (s + xi) M_l^-1, whose
eigenvalues are 16, 44 and 407 1/s at the packaging start: faster than the observer and than
the control period.

* The plain ESO (the default, ``back_emf_model=False``): the double-integrator model
  l'' = l''_cmd + delta, gains (3 w_o, 3 w_o^2, w_o^3) (:func:`eso_gains`). The acceleration
  K (v - l') is part of its delta and depends on its own rate error: the plant's fast back-EMF
  mode slaves the rod speeds to the observer's rate, which integrates the commanded
  accelerations. At 10 ms this makes the motors velocity servos of the commanded motion and
  gives back the law's 1 ms accuracy (nominal move: 0.034 mm, against 0.25 mm for the paper's
  law with the exact rate, measured on the compiled plant). But it damps the innovation that
  drives delta^ too: on a constant disturbance delta^ converges with a time constant of about
  3 k / w_o^2 (k the largest eigenvalue of K): 2.7 s for a one-leg model of 9 kg at
  w_o = 20 rad/s; on a hold of the tripod against a 3 kg payload mismatch 0.27 mm is left after
  2 s (3.3 mm for the paper's law).
* ``back_emf_model=True`` models the known part, coupling the legs through K,

      x^' = A x^ + B (l''_cmd + K v) + L (l - C x^),   A = [[0, I, 0], [0, -K, I], [0, 0, 0]],
      L = (3 w_o I, 3 w_o^2 I - w_o K, w_o^2 (K + w_o I)),

  whose error dynamics have the poles -w_o (twice) and -(k_j + w_o) for each eigenvalue k_j of
  K (the plain ESO is K = 0). K is evaluated along the programme (the model's M_l at the
  mid-period poses, every 0.1 s at most and interpolated linearly) at :meth:`reset` and frozen
  over each period. The static error goes in well under a second (0.001 mm left on the hold
  above), but the velocity-servo effect is lost: 0.25 mm on the nominal move at 10 ms, as the
  paper's law. For regulation (holds, slow moves), not for the benchmark's tracking.

Saturation. When a voltage saturates the commanded acceleration is not applied. With the plain
ESO nothing is done: the deficit is an acceleration the model does not explain, which delta^
absorbs and the law then asks for; it recovers once the voltage leaves the limit (the observer
is linear and stable whatever its input), and ``delta_limit`` bounds the compensation. With the
back-EMF model the deficit is known from the model, M_l^-1 r (sat(u) - u), and is added to the
observer's input (back-calculation), so that the estimate stays consistent.

The observer is fed with the acceleration **actually commanded**, the compensation -delta^
included: otherwise its estimate would converge to delta + delta^, not delta.

Discretisation. The observer is discretised **exactly** over the control period T: its input
l''_cmd (+ K v) is held (zero-order hold: the plant holds the voltage, and the law's hold
compensation makes l''_cmd and v the values at mid-period), and the length measurement is either
interpolated linearly between the period's two samples (``measurement_hold="linear"``, the
default: a first-order hold, causal because at t_k the observer is advanced from t_{k-1} to t_k
once l(t_k) is read, so that the law at t_k uses the newest reading) or held at the previous
sample (``"zero"``: the textbook zero-order hold, which delays the measurement by a period). The
transition and input matrices are blocks of the exponential of the augmented system (x, input,
l, l') over T (:func:`expm`, scaling and squaring with a diagonal Pade approximant). For a
frozen K the estimates at the sample times do not depend on the control period when the
measurement is piecewise linear (or constant, ``"zero"``) between samples.

Units SI: m, m/s, m/s^2, N, kg, rad/s, s.
"""

from __future__ import annotations

import math
from types import SimpleNamespace
from typing import NamedTuple

import numpy as np

from tripod.control.compensating import CompensatingController, held_law
from tripod.exceptions import ParameterError
from tripod.model import kinematics as kin
from tripod.parameters import Parameters
from tripod.trajectories import Trajectory
from tripod.trajectories.reference import ReferenceSamples

__all__ = ["DisturbanceObserverController", "ExtendedStateObserver", "ObserverMatrices",
           "ObservedLegsMixin",
           "expm", "eso_gains", "leg_inertia", "MEASUREMENT_HOLDS"]

#: Interpolations of the length measurement over a control period (``measurement_hold=``).
MEASUREMENT_HOLDS = ("linear", "zero")

# Diagonal Pade approximant of degree 6 of exp: p(x) = sum c_j x^j, exp(x) ~ p(x) / p(-x).
_PADE6 = tuple(math.factorial(12 - j) * math.factorial(6)
               / (math.factorial(12) * math.factorial(j) * math.factorial(6 - j))
               for j in range(7))
#: Scaling-and-squaring threshold of :func:`expm` (1-norm): the [6/6] approximant's relative
#: error at 0.5 is below 1e-16 (Moler and Van Loan, SIAM Review 45(1), 2003, method 3).
_EXPM_THETA = 0.5
#: Spacing of the poses at which the leg-space inertia is evaluated along a programme, s.
_INERTIA_SPACING = 0.1


def expm(a: np.ndarray) -> np.ndarray:
    """The matrix exponential of a square matrix, or of a stack (..., n, n) of them.

    exp(A) = (exp(A / 2^k))^(2^k) with k the smallest integer >= 0 for which
    ||A / 2^k||_1 <= 0.5 (the largest over a stack), and exp(A / 2^k) by the diagonal [6/6] Pade
    approximant (Moler and Van Loan, "Nineteen dubious ways to compute the exponential of a
    matrix, twenty-five years later", SIAM Review 45(1), 2003). Accurate to round-off for
    matrices whose norm is not far above their spectral radius (balance badly scaled ones
    first, as :class:`ExtendedStateObserver` does).

    Raises:
        ParameterError: not a finite (stack of) square matrix.
    """
    a = np.asarray(a, dtype=float)
    if a.ndim < 2 or a.shape[-1] != a.shape[-2] or not np.all(np.isfinite(a)):
        raise ParameterError(f"expm needs finite square matrices, got shape {a.shape}")
    norm = float(np.abs(a).sum(axis=-2).max()) if a.size else 0.0
    k = max(0, math.ceil(math.log2(norm / _EXPM_THETA))) if norm > _EXPM_THETA else 0
    x = a / 2.0 ** k
    eye = np.broadcast_to(np.eye(a.shape[-1]), a.shape)
    num = _PADE6[0] * eye
    den = _PADE6[0] * eye
    power = eye
    for j in range(1, 7):
        power = power @ x
        num = num + _PADE6[j] * power
        den = den + (-1) ** j * _PADE6[j] * power
    e = np.linalg.solve(den, num)
    for _ in range(k):
        e = e @ e
    return e


def eso_gains(omega_o: float) -> tuple[float, float, float]:
    """The gains (3 w_o, 3 w_o^2, w_o^3) of the plain ESO, a triple pole at -w_o (rad/s).

    Raises:
        ParameterError: omega_o not finite and > 0.
    """
    if (isinstance(omega_o, bool) or not isinstance(omega_o, (int, float))
            or not math.isfinite(omega_o) or omega_o <= 0.0):
        raise ParameterError(
            f"omega_o must be a finite observer bandwidth > 0 rad/s, got {omega_o!r}")
    w = float(omega_o)
    return 3.0 * w, 3.0 * w * w, w ** 3


def leg_inertia(model, p) -> np.ndarray:
    """The leg-space inertia M_l (3, 3) of a :class:`~tripod.Tripod` model at the pose of M
    ``p`` (m): the rod forces (N) per unit leg acceleration (m/s^2) at rest, column i
    F(l'' = e_i) - F(0) (gripper at its world orientation)."""
    params = model.params
    p = np.asarray(p, dtype=float)
    zero = np.zeros(3)

    def forces(ddl):
        ddp = kin.point_acceleration(params, p, zero, ddl)
        q, v, a = model.state_from_point(p, zero, ddp, check=False)
        return model.dynamics.inverse(q, v, a, check=False).u[:3]

    f0 = forces(zero)
    return np.stack([forces(e) - f0 for e in np.eye(3)], axis=1)


class ObserverMatrices(NamedTuple):
    """The exact discretisation of the observer over one period (stackable: a leading batch
    shape is allowed). With n legs and the state (l^, l'^, delta^) flattened to 3n:

    Attributes:
        phi: Transition matrix, (3n, 3n).
        g_a: Map of the held input (l''_cmd + K v), (3n, n).
        g_y0, g_y1: Maps of the lengths measured at the period's start and end, (3n, n).
    """

    phi: np.ndarray
    g_a: np.ndarray
    g_y0: np.ndarray
    g_y1: np.ndarray


class ExtendedStateObserver:
    """The leg-space ESO of (l, l', delta) with the back-EMF coupling K, exactly discretised.

    The estimate is a flat vector (l^, l'^, delta^) of 3n entries (n legs), or a stack
    (..., 3n) of them (a batch of plants): :meth:`step` is a (batched) matrix product.

    Args:
        omega_o: Observer bandwidth w_o, rad/s.
        dt: The sampling period T, s.
        measurement_hold: ``"linear"`` (the measurement interpolated between the period's
            samples) or ``"zero"`` (held at the period's first sample), :data:`MEASUREMENT_HOLDS`.
        legs: n.

    Attributes:
        plain: :class:`ObserverMatrices` of the plain ESO (K = 0).
    """

    def __init__(self, omega_o: float, dt: float, *, measurement_hold: str = "linear",
                 legs: int = 3):
        eso_gains(omega_o)
        if (isinstance(dt, bool) or not isinstance(dt, (int, float)) or not math.isfinite(dt)
                or dt <= 0.0):
            raise ParameterError(f"dt must be a period > 0 s, got {dt!r}")
        if measurement_hold not in MEASUREMENT_HOLDS:
            raise ParameterError(f"measurement_hold must be one of {MEASUREMENT_HOLDS}, "
                                 f"got {measurement_hold!r}")
        if isinstance(legs, bool) or not isinstance(legs, (int, np.integer)) or legs < 1:
            raise ParameterError(f"legs must be an integer >= 1, got {legs!r}")
        self.omega_o, self.dt, self.measurement_hold = float(omega_o), float(dt), measurement_hold
        self.legs = int(legs)
        self.plain = self.discretise(None)

    def gains(self, K=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(L1, L2, L3) = (3 w I, 3 w^2 I - w K, w^2 (K + w I)), each (..., n, n)."""
        w, n = self.omega_o, self.legs
        K = np.zeros((n, n)) if K is None else np.asarray(K, dtype=float)
        eye = np.broadcast_to(np.eye(n), K.shape)
        return 3 * w * eye, 3 * w * w * eye - w * K, w * w * (K + w * eye)

    def continuous(self, K=None) -> np.ndarray:
        """The augmented matrix M (..., 6n, 6n) of z = (l^, l'^, delta^, input, l, l'):
        z' = M z, the input and l' constant over a period."""
        n = self.legs
        K = np.zeros((n, n)) if K is None else np.asarray(K, dtype=float)
        if K.shape[-2:] != (n, n) or not np.all(np.isfinite(K)):
            raise ParameterError(f"K must be finite ({n}, {n}) matrices, got shape {K.shape}")
        L1, L2, L3 = self.gains(K)
        eye = np.broadcast_to(np.eye(n), K.shape)
        m = np.zeros(K.shape[:-2] + (6 * n, 6 * n))

        def put(i, j, block):
            m[..., i * n:(i + 1) * n, j * n:(j + 1) * n] = block

        put(0, 0, -L1)
        put(0, 1, eye)
        put(0, 4, L1)
        put(1, 0, -L2)
        put(1, 1, -K)
        put(1, 2, eye)
        put(1, 3, eye)
        put(1, 4, L2)
        put(2, 0, -L3)
        put(2, 4, L3)
        put(4, 5, eye)
        return m

    def discretise(self, K=None) -> ObserverMatrices:
        """The exact discretisation over ``dt`` with the coupling K (..., n, n), 1/s (``None``:
        the plain ESO). Balanced by S = diag(1, 1/w, 1/w^2, 1/w^2, 1, 1/w) per leg, so that
        the entries of S M T S^-1 are O(w T) and O(K T); exp(M T) = S^-1 exp(S M T S^-1) S."""
        n, w, T = self.legs, self.omega_o, self.dt
        m = self.continuous(K)
        s = np.repeat([1.0, 1 / w, 1 / w ** 2, 1 / w ** 2, 1.0, 1 / w], n)
        e = expm(s[:, None] * m * T / s[None, :]) * (s[None, :] / s[:, None])
        x, a, y, dy = (slice(0, 3 * n), slice(3 * n, 4 * n), slice(4 * n, 5 * n),
                       slice(5 * n, 6 * n))
        g_y, g_slope = e[..., x, y], e[..., x, dy]
        if self.measurement_hold == "linear":   # y(tau) = y0 + (y1 - y0) tau / T
            g_y0, g_y1 = g_y - g_slope / T, g_slope / T
        else:
            g_y0, g_y1 = g_y, np.zeros_like(g_y)
        return ObserverMatrices(e[..., x, x].copy(), e[..., x, a].copy(), g_y0.copy(),
                                g_y1.copy())

    @staticmethod
    def initial(l, dl=None) -> np.ndarray:
        """The estimate (..., 3n) at a first reading: l^ = l, l'^ = dl (0 when ``None``),
        delta^ = 0."""
        l = np.asarray(l, dtype=float)
        dl = np.zeros_like(l) if dl is None else np.broadcast_to(np.asarray(dl, float), l.shape)
        return np.concatenate([l, dl, np.zeros_like(l)], axis=-1)

    def step(self, x: np.ndarray, a, y0, y1, mats: ObserverMatrices | None = None) -> np.ndarray:
        """The estimate at the end of a period from the estimate ``x`` (..., 3n) at its start,
        the input ``a`` (..., n) held over it (m/s^2: l''_cmd + K v) and the lengths ``y0``,
        ``y1`` (..., n) measured at its start and end (m), with ``mats`` (:attr:`plain` when
        ``None``)."""
        mt = self.plain if mats is None else mats

        def mv(g, u):
            return np.einsum("...ij,...j->...i", g, np.asarray(u, dtype=float))

        return mv(mt.phi, x) + mv(mt.g_a, a) + mv(mt.g_y0, y0) + mv(mt.g_y1, y1)

    def __repr__(self) -> str:
        return (f"ExtendedStateObserver(omega_o={self.omega_o}, dt={self.dt}, "
                f"measurement_hold={self.measurement_hold!r}, legs={self.legs})")


def _rows(ref: ReferenceSamples) -> SimpleNamespace:
    return SimpleNamespace(l=ref.l[0], dl=ref.dl[0], ddl=ref.ddl[0])


def _positive(name: str, value, *, allow_inf: bool = False) -> float:
    ok = (isinstance(value, (int, float)) and not isinstance(value, bool)
          and not math.isnan(value) and value > 0.0 and (allow_inf or math.isfinite(value)))
    if not ok:
        extra = " (inf: none)" if allow_inf else " and finite"
        raise ParameterError(f"{name} must be > 0{extra}, got {value!r}")
    return float(value)


class ObservedLegsMixin:
    """The observer loop shared by :class:`DisturbanceObserverController` and
    :class:`~tripod.control.adaptive.AdaptiveCompensatingController` (a mixin of
    :class:`~tripod.control.CompensatingController`'s hooks).

    Per call at t_k: :meth:`_observe` advances the estimate from t_{k-1} to t_k with the input
    held over that period and the readings l(t_{k-1}), l(t_k) (at the first call it starts at
    l^ = l, l'^ = the programmed rate, delta^ = 0: the measured rate is never used);
    :meth:`_commanded` records the acceleration the law commands over [t_k, t_{k+1}] and the
    rate it compensates; :meth:`_applied` adds the saturation deficit after the voltages.
    """

    def _observer_setup(self, omega_o: float, measurement_hold: str,
                        back_emf_model: bool) -> None:
        if not isinstance(back_emf_model, bool):
            raise ParameterError(f"back_emf_model must be a bool, got {back_emf_model!r}")
        self.observer = ExtendedStateObserver(omega_o, self.control_dt,
                                              measurement_hold=measurement_hold)
        self.back_emf_model = back_emf_model
        self._tables: dict[Trajectory, tuple[np.ndarray, ObserverMatrices, np.ndarray]] = {}
        self._observer_clear()

    def _observer_clear(self) -> None:
        self._x: np.ndarray | None = None
        self._y_prev = np.zeros(3)
        self._input = np.zeros(3)       # l''_cmd + K v of the period just commanded
        self._mats: ObserverMatrices | None = None
        self._minv: np.ndarray | None = None
        self._fb = (np.zeros(3), np.zeros(3))
        self._k: int | None = None
        self._mid_sample: ReferenceSamples | None = None

    @property
    def state_estimate(self) -> np.ndarray | None:
        """(l^, l'^, delta^) per leg as rows of a (3, 3) array (m, m/s, m/s^2), or ``None``
        before the first call after :meth:`reset`."""
        return None if self._x is None else self._x.reshape(3, 3).copy()

    @property
    def disturbance_estimate(self) -> np.ndarray:
        """delta^ per leg, (3,) m/s^2 (zeros before the first call)."""
        return np.zeros(3) if self._x is None else self._x[6:9].copy()

    def _coupling(self, p) -> tuple[np.ndarray, np.ndarray]:
        """(K, M_l^-1) of the controller's model at the pose of M ``p``."""
        minv = np.linalg.inv(leg_inertia(self.model, p))
        return (self.params.s + self.params.xi) * minv, minv

    def _observer_tables(self, trajectory: Trajectory):
        """K, the observer matrices and M_l^-1 at the mid-period poses of the grid."""
        if trajectory not in self._tables:
            p = self._mid.p
            n = p.shape[0]
            nodes = np.unique(np.linspace(0, n - 1, max(2, math.ceil(
                n * self.control_dt / _INERTIA_SPACING) + 1)).round().astype(int))
            minv_nodes = np.array([self._coupling(p[i])[1] for i in nodes])
            idx = np.arange(n)
            minv = np.stack([np.interp(idx, nodes, minv_nodes[:, i, j])
                             for i in range(3) for j in range(3)], axis=-1).reshape(n, 3, 3)
            K = (self.params.s + self.params.xi) * minv
            if len(self._tables) >= 4:
                self._tables.pop(next(iter(self._tables)))
            self._tables[trajectory] = (K, self.observer.discretise(K), minv)
        return self._tables[trajectory]

    def _observer_reset(self, trajectory: Trajectory) -> None:
        self._observer_clear()
        if self.back_emf_model:
            self._observer_tables(trajectory)

    def _ref(self, t: float):
        out = super()._ref(t)
        self._mid_sample = out[1]
        tt = min(max(float(t), 0.0), self.trajectory.duration)
        k = round(tt / self.control_dt)
        self._k = k if (k < self._grid.t.size and abs(self._grid.t[k] - tt) < 1e-9) else None
        return out

    def _observe(self, l: np.ndarray, dl: np.ndarray, use_estimate: bool):
        if self._x is None:
            self._x = self.observer.initial(l, self._last[0].dl[0])
        else:
            self._x = self.observer.step(self._x, self._input, self._y_prev, l, self._mats)
        self._y_prev = l.copy()
        self._fb = (l, self._x[3:6].copy() if use_estimate else dl)
        return self._fb

    def _compensation(self) -> np.ndarray:
        return -np.clip(self._x[6:9], -self.delta_limit, self.delta_limit)

    def _commanded(self, ref: ReferenceSamples, offset) -> None:
        mid = self._mid_sample if self._mid_sample is not None else ref
        ddl, _, v = held_law(_rows(ref), _rows(mid), *self._fb, self.b1, self.b2,
                             0.5 * self.control_dt, self.hold_compensation)
        ddl = ddl + offset
        if not self.back_emf_model:
            self._input, self._mats, self._minv = ddl, None, None
            return
        if self._k is not None:
            K, mats, minv = self._observer_tables(self.trajectory)
            k = self._k
            self._mats = ObserverMatrices(*(m[k] for m in mats))
            K, self._minv = K[k], minv[k]
        else:   # off the grid: at this period's mid-point pose
            K, self._minv = self._coupling(mid.p[0])
            self._mats = self.observer.discretise(K)
        self._input = ddl + K @ v

    def _applied(self, u: np.ndarray) -> None:
        if self._minv is None:
            return
        u_max = self.params.u_max
        deficit = np.clip(u, -u_max, u_max) - u
        if np.any(deficit):
            self._input = self._input + self._minv @ (self.params.r * deficit)


class DisturbanceObserverController(ObservedLegsMixin, CompensatingController):
    """(19)-(21) with a leg-space extended-state disturbance observer.

    Args:
        model_variant: ``"reduced"`` (default) or ``"full"``, as for
            :class:`~tripod.control.CompensatingController`.
        params: The parameters the controller assumes (nominal when ``None``).
        omega_o: Observer bandwidth w_o, rad/s.
        omega: If given, the law's gains are a double pole at -omega rad/s, b1 = 2 omega,
            b2 = omega^2 (else the paper's b1 = 40, b2 = 400 of ``params``); explicit ``b1``,
            ``b2`` take precedence.
        b1, b2: Explicit gains of (20), 1/s and 1/s^2.
        rate_from_observer: Feed back the observer's rate l'^ (default) instead of the measured
            one, in (20) and in the back-EMF compensation of (21).
        back_emf_model: Model the back-EMF coupling K in the observer (``False``, the
            default: the plain double-integrator ESO; see the module's notes).
        measurement_hold: How the observer interpolates the length over a period,
            ``"linear"`` (default) or ``"zero"`` (:data:`MEASUREMENT_HOLDS`).
        delta_limit: Bound on the compensated |delta^| per leg, m/s^2 (``inf``: none).
        control_dt, hold_compensation, servo, servo_feedforward, name: As for
            :class:`~tripod.control.CompensatingController`. The controller must be called
            once per control period (its observer advances by ``control_dt`` per call).

    Attributes:
        observer: The :class:`ExtendedStateObserver`.
    """

    def __init__(self, model_variant: str = "reduced", params: Parameters | None = None, *,
                 omega_o: float = 20.0, omega: float | None = None, b1: float | None = None,
                 b2: float | None = None, rate_from_observer: bool = True,
                 back_emf_model: bool = False, measurement_hold: str = "linear",
                 delta_limit: float = math.inf, control_dt: float = 1e-3,
                 hold_compensation: bool | str = True, servo=None,
                 servo_feedforward: str | None = None, name: str | None = None):
        if omega is not None:
            w = _positive("omega", omega)
            b1 = 2.0 * w if b1 is None else b1
            b2 = w * w if b2 is None else b2
        super().__init__(model_variant, params, b1, b2, control_dt=control_dt,
                         hold_compensation=hold_compensation, servo=servo,
                         servo_feedforward=servo_feedforward, name=name or "dob")
        if not isinstance(rate_from_observer, bool):
            raise ParameterError(f"rate_from_observer must be a bool, got {rate_from_observer!r}")
        self.delta_limit = _positive("delta_limit", delta_limit, allow_inf=True)
        self.omega = None if omega is None else float(omega)
        self.rate_from_observer = rate_from_observer
        self.measurement_hold = measurement_hold
        self._observer_setup(omega_o, measurement_hold, back_emf_model)
        self.omega_o = self.observer.omega_o

    def reset(self, trajectory: Trajectory) -> None:
        """Prepare for an episode along ``trajectory``; the observer restarts at the first
        reading (l^ = l, l'^ = the programmed rate, delta^ = 0)."""
        super().reset(trajectory)
        self._observer_reset(trajectory)

    def _feedback_state(self, l: np.ndarray, dl: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self._observe(l, dl, self.rate_from_observer)

    def _acceleration_offset(self, ref: ReferenceSamples) -> np.ndarray:
        offset = self._compensation()
        self._commanded(ref, offset)
        return offset

    def _update(self, u: np.ndarray) -> None:
        self._applied(u)

    def __repr__(self) -> str:
        return (f"DisturbanceObserverController(model_variant={self.variant!r}, "
                f"omega_o={self.omega_o}, b1={self.b1}, b2={self.b2}, "
                f"rate_from_observer={self.rate_from_observer}, "
                f"back_emf_model={self.back_emf_model}, "
                f"measurement_hold={self.measurement_hold!r}, delta_limit={self.delta_limit}, "
                f"hold_compensation={self.hold_compensation})")
