"""Tests of :mod:`tripod.control.disturbance_observer`: the matrix exponential, the exact
discretisation of the extended-state observer, the law on a one-leg model and on the plant.

The one-leg model is that of ``test_discretisation.py``: a 9 kg rod driven by the LA36's voltage
with back-EMF and friction, m l'' = r sat(u) - (s + xi) l' - FORCE, under a constant unknown
force. The law is composed from the module's pieces as the controller composes them (the
observer advanced with the previous period's input and the readings at both ends, the
compensation -delta^ in the commanded acceleration and in the observer's input, the observer's
rate in (20) and (21)), and the rod is integrated exactly over each held period.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
import scipy.linalg

from tripod import benchmarking as bm
from tripod.control import CompensatingController, DisturbanceObserverController
from tripod.control.compensating import held_law
from tripod.control.disturbance_observer import (
    ExtendedStateObserver,
    eso_gains,
    expm,
    leg_inertia,
)
from tripod.exceptions import ParameterError
from tripod.model.robot import Tripod
from tripod.parameters import Parameters
from tripod.sim import Plant, run_episode
from tripod.trajectories import Line, PackagingParabola

P = Parameters()
MASS, FORCE = 9.0, 30.0            # kg, N (as in test_discretisation.py)
K_LEG = (P.s + P.xi) / MASS        # the one-leg back-EMF coupling, 358 1/s
#: A hold: M moves 1 mm in 2 s, a constant load for the legs.
HOLD = Line.vertical(start=(0.0347, 0.0696, 0.95), dz=0.001, duration=2.0)


# ---- the matrix exponential ------------------------------------------------------------------
@pytest.mark.parametrize("scale", [1e-3, 0.3, 3.0, 30.0])
def test_expm_agrees_with_scipy(scale):
    rng = np.random.default_rng(7)
    for n in (1, 3, 6, 18):
        a = scale * rng.normal(size=(n, n))
        ref = scipy.linalg.expm(a)
        np.testing.assert_allclose(expm(a), ref, rtol=0, atol=1e-12 * np.abs(ref).max())


def test_expm_of_a_stack_is_the_stack_of_expm():
    a = np.random.default_rng(3).normal(size=(4, 5, 5)) * np.array([0.1, 1, 4, 9])[:, None, None]
    e = expm(a)
    for i in range(4):
        ref = scipy.linalg.expm(a[i])
        np.testing.assert_allclose(e[i], ref, rtol=0, atol=1e-12 * np.abs(ref).max())


def test_expm_rejects_non_square():
    with pytest.raises(ParameterError):
        expm(np.ones((2, 3)))
    with pytest.raises(ParameterError):
        expm(np.array([[np.nan]]))


# ---- the observer's discretisation -----------------------------------------------------------
def _coupling() -> np.ndarray:
    """The tripod's K = (s + xi) M_l^-1 at the packaging start (eigenvalues 16, 44, 407 1/s)."""
    model = Tripod("reduced")
    return (P.s + P.xi) * np.linalg.inv(leg_inertia(model, PackagingParabola.from_params(P)
                                                    .sample(0.0).p))


@pytest.mark.parametrize("omega_o, dt", [(5.0, 1e-3), (20.0, 1e-2), (80.0, 5e-3), (300.0, 1e-2)])
@pytest.mark.parametrize("coupled", [False, True])
def test_observer_matrices_are_scipys_exponential(omega_o, dt, coupled):
    """The balanced exponential equals scipy's of the unbalanced augmented matrix."""
    K = _coupling() if coupled else None
    obs = ExtendedStateObserver(omega_o, dt)
    e = scipy.linalg.expm(obs.continuous(K) * dt)
    mats = obs.discretise(K)
    for got, ref in ((mats.phi, e[:9, :9]), (mats.g_a, e[:9, 9:12]),
                     (mats.g_y0 + mats.g_y1, e[:9, 12:15]), (mats.g_y1 * dt, e[:9, 15:18])):
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-11 * max(np.abs(ref).max(), 1.0))


def test_error_poles_are_placed():
    """A - L C has the poles -w_o (twice per leg) and -(k_j + w_o); K = 0 is a triple -w_o."""
    w = 20.0
    obs = ExtendedStateObserver(w, 1e-2)
    K = _coupling()
    for k_mat, expected in ((None, [-w] * 9),
                            (K, sorted([-w] * 6 + list(-(np.linalg.eigvals(K).real + w))))):
        m = obs.continuous(k_mat)[:9, :9]
        got = np.sort(np.linalg.eigvals(m).real)
        np.testing.assert_allclose(got, np.sort(expected), rtol=0, atol=2e-3 * w)
    assert eso_gains(w) == (60.0, 1200.0, 8000.0)


def _grid_signal(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A measurement linear between the points of a 10 ms grid and an input constant on it,
    (len(t), 3): the same continuous signals for every period dividing 10 ms."""
    rng = np.random.default_rng(11)
    knots = np.arange(0.0, 0.61, 0.01)
    y_knots = 0.9 + np.cumsum(rng.normal(0.0, 1e-4, (knots.size, 3)), axis=0)
    a_knots = rng.normal(0.0, 0.5, (knots.size, 3))
    y = np.stack([np.interp(t, knots, y_knots[:, i]) for i in range(3)], axis=1)
    a = a_knots[np.minimum(np.floor(t / 0.01 + 1e-9).astype(int), knots.size - 1)]
    return y, a


@pytest.mark.parametrize("coupled", [False, True])
def test_estimate_does_not_depend_on_the_period(coupled):
    """Fed with the same continuous signals, the observer gives the same estimates at the
    common sample times at 1, 5 and 10 ms (to round-off): its discretisation is exact. A
    forward-Euler observer would differ by O(w_o T)."""
    K = _coupling() if coupled else None
    at = {}
    for dt in (1e-3, 5e-3, 1e-2):
        obs = ExtendedStateObserver(20.0, dt)
        mats = obs.discretise(K)
        t = np.arange(0, round(0.6 / dt) + 1) * dt
        y, a = _grid_signal(t)
        x = obs.initial(y[0], np.zeros(3))
        rows = [x]
        for k in range(1, t.size):
            x = obs.step(x, a[k - 1], y[k - 1], y[k], mats)
            rows.append(x)
        at[dt] = np.array(rows)[::round(0.01 / dt)]
    for dt in (1e-3, 5e-3):
        scale = np.abs(at[1e-2]).max(axis=0)
        np.testing.assert_allclose(at[dt], at[1e-2], rtol=0, atol=1e-9 * scale.max())


def test_zero_hold_is_exact_for_a_piecewise_constant_measurement():
    at = {}
    for dt in (1e-3, 1e-2):
        obs = ExtendedStateObserver(30.0, dt, measurement_hold="zero")
        t = np.arange(0, round(0.4 / dt) + 1) * dt
        idx = np.floor(t / 0.01 + 1e-9).astype(int)
        y = 0.9 + 1e-3 * np.sin(idx)[:, None] * np.ones(3)
        a = np.cos(idx)[:, None] * np.ones(3)
        x = obs.initial(y[0])
        rows = [x]
        for k in range(1, t.size):
            x = obs.step(x, a[k - 1], y[k - 1], y[k])
            rows.append(x)
        at[dt] = np.array(rows)[::round(0.01 / dt)]
    np.testing.assert_allclose(at[1e-3], at[1e-2], rtol=0, atol=1e-9)


def _smooth_run(dt: float, delta: float = -2.0):
    """Estimate minus truth of (l, l', delta) after 1 s of l'' = a + delta, a = 0.3 sin(3 t)
    held per period (the true motion is exact under the held a)."""
    obs = ExtendedStateObserver(20.0, dt)
    l, dl = np.full(3, 0.9), np.zeros(3)
    x = obs.initial(l)
    for k in range(1, round(1.0 / dt) + 1):
        a = 0.3 * math.sin(3.0 * (k - 1) * dt)
        l_new = l + dl * dt + 0.5 * (a + delta) * dt * dt
        dl = dl + (a + delta) * dt
        x = obs.step(x, np.full(3, a), l, l_new)
        l = l_new
    return x[0] - l[0], x[3] - dl[0], x[6] - delta


def test_estimates_converge_to_a_smooth_motion_and_its_disturbance():
    """After 1 s the disturbance and rate are estimated to 2e-6 m/s^2 and 6e-6 m/s (measured
    at 10 ms); the length is biased by the linear interpolation of a parabola, l'' T^2 / 12
    (-1.6e-5 m at 10 ms), a second-order error: 100x smaller at 1 ms."""
    err = {dt: _smooth_run(dt) for dt in (1e-3, 1e-2)}
    for dt, (el, edl, ed) in err.items():
        assert abs(ed) < 1e-5 and abs(edl) < 2e-5
        assert el == pytest.approx(-2.0 * dt * dt / 12, rel=0.2)
    assert err[1e-2][0] / err[1e-3][0] == pytest.approx(100.0, rel=0.2)


def test_step_vectorises_over_a_batch():
    obs = ExtendedStateObserver(20.0, 1e-2)
    rng = np.random.default_rng(5)
    x, a, y0, y1 = (rng.normal(size=(6, n)) for n in (9, 3, 3, 3))
    batch = obs.step(x, a, y0, y1)
    for i in range(6):
        np.testing.assert_allclose(batch[i], obs.step(x[i], a[i], y0[i], y1[i]), rtol=1e-14)
    K = np.stack([_coupling()] * 2)
    mats = obs.discretise(K)
    assert mats.phi.shape == (2, 9, 9)
    np.testing.assert_allclose(obs.step(x[:2], a[:2], y0[:2], y1[:2], mats)[1],
                               obs.step(x[1], a[1], y0[1], y1[1], obs.discretise(K[1])),
                               rtol=1e-12)


# ---- the law on the one-leg model ------------------------------------------------------------
def _one_leg(control_dt: float, seconds: float, *, back_emf: bool, omega_o: float = 20.0,
             feed_compensation: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """The static error l_pr - l (m) at each period's end and the final estimate, holding
    l_pr = 0 against FORCE."""
    ref = SimpleNamespace(l=np.zeros(1), dl=np.zeros(1), ddl=np.zeros(1))
    obs = ExtendedStateObserver(omega_o, control_dt, legs=1)
    mats = obs.discretise(np.array([[K_LEG]])) if back_emf else obs.plain
    c = (P.s + P.xi) / MASS
    decay = math.exp(-c * control_dt)
    l = dl = 0.0
    x, inp, y_prev = obs.initial(np.zeros(1)), np.zeros(1), np.zeros(1)
    err = []
    for k in range(round(seconds / control_dt)):
        y = np.array([l])
        if k:
            x = obs.step(x, inp, y_prev, y, mats)
        y_prev = y
        ddl, _, dl_h = held_law(ref, ref, y, x[1:2], P.b1, P.b2, 0.5 * control_dt, "programmed")
        a = ddl - x[2:3]
        u = (MASS * a[0] + P.xi * dl_h[0] + P.s * dl_h[0]) / P.r
        us = min(max(u, -P.u_max), P.u_max)
        if back_emf:
            inp = a + K_LEG * dl_h + P.r * (us - u) / MASS
        else:
            inp = a if feed_compensation else ddl
        v_inf = (P.r * us - FORCE) / (P.s + P.xi)   # exact rod motion under the held voltage
        l += v_inf * control_dt + (dl - v_inf) * (1.0 - decay) / c
        dl = v_inf + (dl - v_inf) * decay
        err.append(-l)
    return np.array(err), x


@pytest.mark.parametrize("control_dt", [1e-3, 5e-3, 1e-2])
def test_back_emf_observer_leaves_no_static_error(control_dt):
    """With the back-EMF model the estimate is the force's acceleration, -F/m, and the error
    goes (below 0.1 um after 2 s, 0.02 um measured at 10 ms; the paper's law leaves
    F/(m b2) = 8.3 mm), at every period."""
    err, x = _one_leg(control_dt, 2.0, back_emf=True)
    assert abs(err[-1]) < 1e-7
    assert x[2] == pytest.approx(-FORCE / MASS, rel=1e-6)


@pytest.mark.parametrize("control_dt", [1e-3, 5e-3, 1e-2])
def test_plain_observer_removes_the_static_error_slowly(control_dt):
    """The plain ESO also leaves no static error, but the back-EMF slaves the rod to the
    observer's rate and its estimate converges with the time constant 3 k / w_o^2 = 2.7 s
    (k = (s + xi) / m; measured 2.8 s at every period, the formula neglects O(w_o / k))."""
    err, _ = _one_leg(control_dt, 12.0, back_emf=False)
    n = round(1.0 / control_dt)
    tau = 3.0 / math.log(err[3 * n - 1] / err[6 * n - 1])
    assert tau == pytest.approx(3 * K_LEG / 20.0 ** 2, rel=0.1)
    assert 0 < err[-1] < 0.003 * FORCE / (MASS * P.b2)


def test_the_observer_must_be_fed_the_compensated_acceleration():
    """Fed the acceleration of (20) without -delta^, the estimate converges to delta + delta^,
    i.e. delta / 2: half the paper's static error remains."""
    err, x = _one_leg(1e-2, 30.0, back_emf=False, feed_compensation=False)
    assert err[-1] == pytest.approx(FORCE / (2 * MASS * P.b2), rel=0.01)
    assert x[2] == pytest.approx(-FORCE / (2 * MASS), rel=0.01)


# ---- the controller --------------------------------------------------------------------------
def test_bad_parameters_are_rejected():
    for kw in (dict(omega_o=0.0), dict(omega_o=-5.0), dict(omega_o=math.inf),
               dict(omega_o=float("nan")), dict(omega=0.0), dict(delta_limit=0.0),
               dict(delta_limit=float("nan")), dict(rate_from_observer=1),
               dict(back_emf_model="yes"), dict(measurement_hold="cubic"), dict(b1=-1.0)):
        with pytest.raises(ParameterError):
            DisturbanceObserverController(control_dt=0.01, **kw)
    with pytest.raises(ParameterError, match="omega_o"):
        DisturbanceObserverController(omega_o=-1.0)


def test_omega_sets_a_double_pole():
    c = DisturbanceObserverController(omega=30.0)
    assert (c.b1, c.b2) == (60.0, 900.0)
    c = DisturbanceObserverController(omega=30.0, b2=500.0)
    assert (c.b1, c.b2) == (60.0, 500.0)
    assert (DisturbanceObserverController().b1, DisturbanceObserverController().b2) == (40, 400)


def test_reset_clears_the_observer():
    c = DisturbanceObserverController(control_dt=0.01)
    run_episode(Plant(payload_mass=5.0, backend="compiled"), c, HOLD, control_dt=0.01)
    assert c.state_estimate is not None and np.abs(c.disturbance_estimate).max() > 0.5
    c.reset(HOLD)
    assert c.state_estimate is None
    np.testing.assert_array_equal(c.disturbance_estimate, np.zeros(3))
    first = run_episode(Plant(payload_mass=5.0, backend="compiled"), c, HOLD, control_dt=0.01)
    again = run_episode(Plant(payload_mass=5.0, backend="compiled"),
                        DisturbanceObserverController(control_dt=0.01), HOLD, control_dt=0.01)
    np.testing.assert_array_equal(first.u, again.u)


def test_on_a_hold_the_payload_error_is_removed():
    """The tripod holding against a 3 kg payload mismatch (5 kg, friction x1.3) for 2 s, at
    10 ms. Final leg errors, measured: paper's law 3.3 mm, plain DOB 0.27 mm (its slow mode),
    back-EMF DOB 0.0011 mm. Bounds: 10x, and 30 % above the measured values."""
    final = {}
    for name, ctrl in (("paper", CompensatingController("reduced", control_dt=0.01)),
                       ("plain", DisturbanceObserverController(control_dt=0.01)),
                       ("bemf", DisturbanceObserverController(control_dt=0.01,
                                                              back_emf_model=True))):
        log = run_episode(Plant(payload_mass=5.0, friction_scale=1.3, backend="compiled"), ctrl,
                          HOLD, control_dt=0.01)
        final[name] = np.abs(log.l[-1] - log.l_ref[-1]).max()
    assert final["paper"] > 3e-3
    assert final["plain"] < 0.1 * final["paper"] and final["plain"] < 0.35e-3
    assert final["bemf"] < 0.002e-3


def test_delta_limit_bounds_the_compensation():
    c = DisturbanceObserverController(control_dt=0.01, delta_limit=0.05)
    log = run_episode(Plant(payload_mass=5.0, backend="compiled"), c, HOLD, control_dt=0.01)
    free = run_episode(Plant(payload_mass=5.0, backend="compiled"),
                       DisturbanceObserverController(control_dt=0.01), HOLD, control_dt=0.01)
    e_lim = np.abs(log.l[-1] - log.l_ref[-1]).max()
    e_free = np.abs(free.l[-1] - free.l_ref[-1]).max()
    assert e_lim > 3 * e_free


def _mean_rms(ctrl, condition: str) -> float:
    return float(np.mean([bm.run_spec(s, ctrl, control_dt=0.01, backend="compiled")[1]["rms_mm"]
                          for s in bm.episodes(condition, 2, split="train")]))


@pytest.mark.parametrize("condition, factor", [("payload", 0.25), ("noise", 0.25)])
def test_beats_the_papers_law_on_the_plant(condition, factor):
    """Mean RMS error of E over two training episodes at 10 ms (seeded: deterministic).
    Measured: payload 2.07 mm (paper's law) against 0.22 mm (DOB), noise 1.76 against
    0.17 mm, ratios 0.11 and 0.10; the bound (a quarter of the paper's law) leaves a margin of
    2.3x for round-off across platforms and for retuning, and still fails a controller that
    only used the observer's rate (no compensation: payload ratio 0.35) or only compensated
    delta^ with the measured rate (noise ratio 1.3)."""
    paper = _mean_rms(bm.make_controller("compensating-reduced", control_dt=0.01), condition)
    dob = _mean_rms(DisturbanceObserverController(control_dt=0.01), condition)
    assert dob < factor * paper, (dob, paper)
