"""The compensating law's discretisation over the hold period (:func:`held_law`): with the
programmed prediction its gains do not depend on the control period.

On a one-leg model (a mass on a voltage-driven LA36 rod with friction) under a constant force
the static error of (19)-(20) is F / (m b2), whatever the period: the law must give that within
2 % at 1, 5 and 10 ms. tripod 0.1's prediction with the commanded acceleration feeds its
feedback into the back-EMF compensation of (21) and stiffens the loop by s h b2: the same test
fails for it at 10 ms (checked below, so that the test can fail).
"""

from __future__ import annotations

import numpy as np
import pytest

from tripod import benchmarking as bm
from tripod.control.compensating import held_law
from tripod.parameters import Parameters

P = Parameters()
MASS, FORCE = 9.0, 30.0   # kg (a rod and its share of the node), N (an unmodelled load)


class _Row:
    def __init__(self, l, dl, ddl):
        self.l, self.dl, self.ddl = np.array([l]), np.array([dl]), np.array([ddl])


def _static_error(control_dt: float, mode: str, seconds: float = 3.0) -> float:
    """Hold l_pr = 0 against FORCE: the law computes u from the (exact) readings, the rod
    m l'' = r sat(u) - s l' - xi l' - FORCE is integrated by RK4 at control_dt / 50 with u held."""
    ref = _Row(0.0, 0.0, 0.0)
    h, dt = 0.5 * control_dt, control_dt / 50
    l, dl = 0.0, 0.0
    for _ in range(round(seconds / control_dt)):
        ddl, _, dl_h = held_law(ref, ref, np.array([l]), np.array([dl]), P.b1, P.b2, h, mode)
        F_pr = MASS * ddl[0] + P.xi * dl_h[0]
        u = np.clip((F_pr + P.s * dl_h[0]) / P.r, -P.u_max, P.u_max)

        def f(x, v, u=u):
            return v, (P.r * u - (P.s + P.xi) * v - FORCE) / MASS

        for _ in range(50):
            k1 = f(l, dl)
            k2 = f(l + dt / 2 * k1[0], dl + dt / 2 * k1[1])
            k3 = f(l + dt / 2 * k2[0], dl + dt / 2 * k2[1])
            k4 = f(l + dt * k3[0], dl + dt * k3[1])
            l += dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            dl += dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
    return -l


@pytest.mark.parametrize("control_dt", [1e-3, 5e-3, 1e-2])
def test_static_error_is_force_over_m_b2_at_every_period(control_dt):
    expected = FORCE / (MASS * P.b2)   # 8.3 mm
    assert _static_error(control_dt, "programmed") == pytest.approx(expected, rel=0.02)


def test_the_commanded_prediction_stiffens_the_loop_with_the_period():
    """tripod 0.1's law. At rest under the force the prediction is l_h = l (1 - b2 h^2/2) and
    l'_h = -b2 h l, the mid-period law commands l'' = -b2 l (1 - b1 h - b2 h^2/2), and the rod
    balances r u = m l'' + (s + xi) l'_h = -FORCE: the static error is
    F / (b2 (m (1 - b1 h - b2 h^2/2) + (s + xi) h)), 2.6x too small at 10 ms (the back-EMF
    term (s + xi) h = 16.1 kg against m = 9 kg). Its gains depend on the period."""
    h = 5e-3
    err = _static_error(1e-2, "commanded")
    expected = FORCE / (P.b2 * (MASS * (1 - P.b1 * h - P.b2 * h * h / 2) + (P.s + P.xi) * h))
    assert err == pytest.approx(expected, rel=0.02)
    assert err < 0.5 * FORCE / (MASS * P.b2)


def test_payload_condition_agrees_at_1_and_10_ms():
    """On the plant, the payload condition's mean RMS error of E (the paper's law, full model,
    6 training episodes) at 1 ms and at 10 ms agree within 15 %."""
    specs = bm.episodes("payload", 6, seed=bm.SEEDS["train"])
    means = []
    for control_dt in (1e-3, 1e-2):
        ctrl = bm.make_controller("compensating-full", control_dt=control_dt)
        means.append(np.mean([bm.run_spec(s, ctrl, control_dt=control_dt)[1]["rms_mm"]
                              for s in specs]))
    assert means[1] == pytest.approx(means[0], rel=0.15), means
