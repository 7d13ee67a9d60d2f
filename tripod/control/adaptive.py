"""The compensating law with an online payload estimate: :class:`AdaptiveCompensatingController`.

For a given motion (q, v, a) the constrained inverse dynamics of the model is affine in the
payload mass m_w, the payload's central inertia scaling with its mass as in the benchmark's
plant (:func:`tripod.sim.plant_parameters`; the reduced model lumps the payload at M):

    F(m) = F(0) + m Y,   Y = F(1) - F(0)   (N and N/kg per rod),

Y the regressor of the rod forces on the payload mass (two inverse dynamics per period, of the
model built with m_w = 0 and with m_w = 1). The law (19) uses F(m^) with the estimate m^; with
a true mass m the error dynamics of (20) are, per leg, e'' + b1 e' + b2 e ~ (M_l^-1 Y)(m - m^),
e = l_pr - l, M_l the leg-space inertia. The estimate follows the gradient update of Slotine
and Li ("On the adaptive control of robot manipulators", IJRR 6(3), 1987) on the composite
leg error s_e = e' + lambda e,

    m^' = gamma Y^T s_e - sigma (m^ - m_0),

(with the regressor of the commanded motion, as in the adaptive computed-torque law of Craig,
Hsu and Sastry, "Adaptive control of mechanical manipulators", IJRR 6(2), 1987), projected onto
[m_min, m_max] (the gradient projection of Ioannou and Sun, *Robust Adaptive Control*,
Prentice Hall 1996): the estimate never leaves the bounds. Sign: a payload heavier than assumed
lengthens the hanging legs (e < 0) while each kilogram needs more retracting force (Y < 0):
Y^T s_e > 0 raises m^.

It is discretised once per control period with the error at the period's start and the
regressor of that period's command, m^_{k+1} = proj(m^_k + T gamma Y_k^T s_e,k - T sigma
(m^_k - m_0)). Robustness to the sensor noise (Ioannou and Sun's robust adaptive laws): ``leakage`` sigma
(1/s) pulls the estimate back to the assumed payload m_0 (sigma-modification), ``deadzone``
(m/s) ignores composite errors below it (per leg, |s_e| reduced by the deadzone), and the update
holds while any voltage is beyond +-u_max (the applied force is then not F(m^)).

The noisy rate reading (14 mm/s in the benchmark's ``noise`` condition) enters both s_e and the
back-EMF term s l'/r of (21), where s = 3125 N s/m makes it 44 N of force noise. With
``rate_observer_omega`` (default 10 rad/s: 0.4 mm/s, 1.2 N of noise) the law feeds back the rate
l'^ of the plain extended-state observer driven by the lengths only
(:class:`~tripod.control.DisturbanceObserverController`'s, fed with the commanded
accelerations; its disturbance estimate is not compensated here), in (20), (21) and s_e;
``None`` uses the measured rate as the paper does. The observer also makes the 10 ms law as
accurate as at 1 ms on the nominal move (0.036 mm against 0.25 mm, see
:mod:`tripod.control.disturbance_observer`); with the measured rate the default gains raise the
nominal error to 0.53 mm and the ``noise`` condition's to 2.4 mm (paper's law: 0.25, 1.9 mm).
``back_emf_model=True`` (the observer that models the back-EMF coupling) is available but is
not for this law: the adaptation then oscillates between the bounds (measured on a hold with
gamma = 30 to 300). Units SI: m, m/s, N, kg, s.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from tripod.control.compensating import CompensatingController
from tripod.control.disturbance_observer import ObservedLegsMixin
from tripod.exceptions import ParameterError
from tripod.model.robot import Tripod
from tripod.parameters import Parameters
from tripod.trajectories import Trajectory
from tripod.trajectories.reference import ReferenceSamples

__all__ = ["AdaptiveCompensatingController", "with_payload", "DEFAULT_MASS_BOUNDS"]

#: Projection bounds of the payload estimate, kg.
DEFAULT_MASS_BOUNDS = (0.0, 10.0)


def with_payload(params: Parameters, mass: float) -> Parameters:
    """``params`` with the payload mass ``mass`` (kg), its central inertia scaled with the mass
    (I_w m / m_w, unchanged when params.m_w = 0), as :func:`tripod.sim.plant_parameters` builds
    the plant's (not imported: :mod:`tripod.sim` imports :mod:`tripod.control`)."""
    over = {"m_w": float(mass)}
    if params.m_w > 0.0:
        over["I_w"] = params.I_w * float(mass) / params.m_w
    return params.replace(**over)


def _real(name: str, value, *, low: float = 0.0, strict: bool = False,
          finite: bool = True) -> float:
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and not math.isnan(value)
    ok = ok and (value > low if strict else value >= low) and (math.isfinite(value) or not finite)
    if not ok:
        rng = f"{'>' if strict else '>='} {low}" + (" and finite" if finite else "")
        raise ParameterError(f"{name} must be {rng}, got {value!r}")
    return float(value)


class AdaptiveCompensatingController(ObservedLegsMixin, CompensatingController):
    """(19)-(21) with the payload mass estimated online (gradient law with projection).

    Args:
        model_variant: ``"reduced"`` (default) or ``"full"``, as for
            :class:`~tripod.control.CompensatingController`.
        params: The parameters the controller assumes (nominal when ``None``); its m_w
            (2 kg) is the initial estimate m_0.
        gamma: Adaptation gain, kg s^2/m^2 (>= 0; 0: no adaptation).
        lam: lambda of the composite error s_e = e' + lambda e, 1/s (>= 0).
        m_bounds: Projection bounds (m_min, m_max) of the estimate, kg, 0 <= m_min <= m_0 <=
            m_max (``(0, 10)``).
        leakage: sigma, 1/s (>= 0): the pull of the estimate toward m_0.
        deadzone: Per-leg dead zone on |s_e|, m/s (>= 0).
        rate_observer_omega: Bandwidth w_o (rad/s) of the length-driven observer whose rate
            the law feeds back, or ``None`` for the measured rate.
        back_emf_model, measurement_hold: That observer's model and interpolation of the
            length, as for :class:`~tripod.control.DisturbanceObserverController`.
        omega: If given, b1 = 2 omega, b2 = omega^2 (rad/s); else the paper's gains.
        b1, b2: Explicit gains of (20), 1/s and 1/s^2 (over ``omega``).
        control_dt, hold_compensation, servo, servo_feedforward, name: As for
            :class:`~tripod.control.CompensatingController`. The controller must be called
            once per control period.

    Attributes:
        regressor: Y of the last command, (3,) N/kg.
        observer: The rate observer
            (:class:`~tripod.control.disturbance_observer.ExtendedStateObserver`), or ``None``.
    """

    def __init__(self, model_variant: str = "reduced", params: Parameters | None = None, *,
                 gamma: float = 300.0, lam: float = 20.0,
                 m_bounds: tuple[float, float] = DEFAULT_MASS_BOUNDS, leakage: float = 0.0,
                 deadzone: float = 0.0, rate_observer_omega: float | None = 10.0,
                 back_emf_model: bool = False, measurement_hold: str = "linear",
                 omega: float | None = None, b1: float | None = None, b2: float | None = None,
                 control_dt: float = 1e-3, hold_compensation: bool | str = True, servo=None,
                 servo_feedforward: str | None = None, name: str | None = None):
        if omega is not None:
            w = _real("omega", omega, strict=True)
            b1 = 2.0 * w if b1 is None else b1
            b2 = w * w if b2 is None else b2
        super().__init__(model_variant, params, b1, b2, control_dt=control_dt,
                         hold_compensation=hold_compensation, servo=servo,
                         servo_feedforward=servo_feedforward, name=name or "adaptive")
        self.gamma = _real("gamma", gamma)
        self.lam = _real("lam", lam)
        self.leakage = _real("leakage", leakage)
        self.deadzone = _real("deadzone", deadzone)
        self.omega = None if omega is None else float(omega)
        try:
            lo, hi = (float(b) for b in m_bounds)
        except (TypeError, ValueError):
            raise ParameterError(f"m_bounds must be a pair (m_min, m_max) of kg, "
                                 f"got {m_bounds!r}") from None
        m0 = self.params.m_w
        if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 <= lo <= m0 <= hi):
            raise ParameterError(f"m_bounds must be finite with 0 <= m_min <= m_w = {m0} <= "
                                 f"m_max kg, got {m_bounds!r}")
        self.m_bounds = (lo, hi)
        self.m0 = m0
        self.measurement_hold = measurement_hold
        self._observer_setup(10.0 if rate_observer_omega is None else rate_observer_omega,
                             measurement_hold, back_emf_model)
        if rate_observer_omega is None:
            self.observer = None
        self.rate_observer_omega = None if self.observer is None else self.observer.omega_o
        self._model0 = Tripod(model_variant, params=with_payload(self.params, 0.0))
        self._model1 = Tripod(model_variant, params=with_payload(self.params, 1.0))
        self._m_hat = self.m0
        self.regressor = np.zeros(3)

    @property
    def payload_estimate(self) -> float:
        """The current estimate m^ of the payload mass, kg (m_0 after :meth:`reset`)."""
        return self._m_hat

    def reset(self, trajectory: Trajectory) -> None:
        """Prepare for an episode along ``trajectory``; the estimate restarts at m_0 = params.m_w
        and the rate observer at the first reading (l^ = l, l'^ = the programmed rate)."""
        super().reset(trajectory)
        self._m_hat = self.m0
        self.regressor = np.zeros(3)
        if self.observer is not None:
            self._observer_reset(trajectory)

    def _feedback_state(self, l: np.ndarray, dl: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if self.observer is None:
            self._fb = (l, dl)
            return self._fb
        return self._observe(l, dl, True)

    def _acceleration_offset(self, ref: ReferenceSamples) -> float:
        if self.observer is not None:
            self._commanded(ref, 0.0)
        return 0.0

    def _inverse(self, q: np.ndarray, v: np.ndarray, a: np.ndarray):
        r0 = self._model0.dynamics.inverse(q, v, a, check=False)
        r1 = self._model1.dynamics.inverse(q, v, a, check=False)
        m = self._m_hat
        self.regressor = r1.u[:3] - r0.u[:3]
        return dataclasses.replace(
            r0, u=r0.u + m * (r1.u - r0.u), lambda_=r0.lambda_ + m * (r1.lambda_ - r0.lambda_),
            generalized_constraint_force=(r0.generalized_constraint_force
                                          + m * (r1.generalized_constraint_force
                                                 - r0.generalized_constraint_force)))

    def _update(self, u: np.ndarray) -> None:
        if self.observer is not None:
            self._applied(u)
        if np.any(np.abs(u) > self.params.u_max):
            return   # the applied force is not F(m^): no information on m
        ref, l, _ = self._last
        s_e = (ref.dl[0] - self._fb[1]) + self.lam * (ref.l[0] - l)
        if self.deadzone > 0.0:
            s_e = np.sign(s_e) * np.maximum(np.abs(s_e) - self.deadzone, 0.0)
        rate = self.gamma * float(self.regressor @ s_e) - self.leakage * (self._m_hat - self.m0)
        lo, hi = self.m_bounds
        self._m_hat = float(min(max(self._m_hat + self.control_dt * rate, lo), hi))

    def __repr__(self) -> str:
        return (f"AdaptiveCompensatingController(model_variant={self.variant!r}, "
                f"gamma={self.gamma}, lam={self.lam}, m_bounds={self.m_bounds}, "
                f"leakage={self.leakage}, deadzone={self.deadzone}, "
                f"rate_observer_omega={self.rate_observer_omega}, "
                f"back_emf_model={self.back_emf_model}, b1={self.b1}, b2={self.b2}, "
                f"hold_compensation={self.hold_compensation})")
