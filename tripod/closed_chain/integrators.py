"""Fixed-step integrators for the constrained dynamics (one concept: a step of x' = f(x)).

The state is (q, v). Every tripod joint is 1-DoF (revolute or prismatic), so ``pin.integrate`` is
the vector sum, but the integrators go through it so that models with other joint types remain
correct.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pinocchio as pin

__all__ = ["Acceleration", "rk4_step", "semi_implicit_euler_step"]

#: ``a = f(q, v)``: the acceleration of a state (nv,).
Acceleration = Callable[[np.ndarray, np.ndarray], np.ndarray]


def rk4_step(model: pin.Model, accel: Acceleration, q: np.ndarray, v: np.ndarray, dt: float
             ) -> tuple[np.ndarray, np.ndarray]:
    """One classical Runge-Kutta 4 step of (q' = v, v' = accel(q, v)) with step ``dt`` (s)."""
    a1 = accel(q, v)
    q2 = pin.integrate(model, q, 0.5 * dt * v)
    v2 = v + 0.5 * dt * a1
    a2 = accel(q2, v2)
    q3 = pin.integrate(model, q, 0.5 * dt * v2)
    v3 = v + 0.5 * dt * a2
    a3 = accel(q3, v3)
    q4 = pin.integrate(model, q, dt * v3)
    v4 = v + dt * a3
    a4 = accel(q4, v4)
    q_next = pin.integrate(model, q, dt / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4))
    v_next = v + dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
    return q_next, v_next


def semi_implicit_euler_step(model: pin.Model, accel: Acceleration, q: np.ndarray,
                             v: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """One symplectic (semi-implicit) Euler step: v += dt a(q, v), then q += dt v."""
    v_next = v + dt * accel(q, v)
    return pin.integrate(model, q, dt * v_next), v_next
