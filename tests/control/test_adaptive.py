"""Tests of :mod:`tripod.control.adaptive`: the affine dependence of the inverse dynamics on the
payload mass, the sign, convergence and projection of the estimate, and the plant runs.

The plant runs are seeded (deterministic); their bounds are measured values with a stated
margin. A hold is M moving 1 mm in 2 s: a constant load, gravity dominated.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tripod import benchmarking as bm
from tripod.control import AdaptiveCompensatingController, CompensatingController
from tripod.control.adaptive import with_payload
from tripod.exceptions import ParameterError
from tripod.model.robot import Tripod
from tripod.parameters import Parameters
from tripod.sim import Plant, plant_parameters, run_episode
from tripod.trajectories import Line, PackagingParabola

P = Parameters()
MOVE = PackagingParabola.from_params(P)
HOLD = Line.vertical(start=(0.0347, 0.0696, 0.95), dz=0.001, duration=2.0)


def _hold(payload: float, **kw) -> tuple[AdaptiveCompensatingController, list[float], object]:
    """Run the controller on the hold against ``payload`` kg; its estimate every period."""
    hist: list[float] = []

    class Traced(AdaptiveCompensatingController):
        def _update(self, u):
            super()._update(u)
            hist.append(self.payload_estimate)

    ctrl = Traced(control_dt=0.01, **kw)
    log = run_episode(Plant(payload_mass=payload, friction_scale=1.3, backend="compiled"), ctrl,
                      HOLD, control_dt=0.01)
    return ctrl, hist, log


# ---- the regressor ----------------------------------------------------------------------------
def test_with_payload_is_the_plants_payload():
    for m in (0.0, 1.0, 3.7):
        assert with_payload(P, m) == plant_parameters(P, payload_mass=m)


@pytest.mark.parametrize("variant", ["reduced", "full"])
def test_forces_are_affine_in_the_payload(variant):
    """F(m) = F(0) + m (F(1) - F(0)) for the models built with m_w = m, at states off the
    programme (random rates and accelerations of M), to round-off; the servo torques of the
    full model too."""
    rng = np.random.default_rng(2)
    masses = (0.0, 1.0, 2.0, 4.3, 9.5)
    models = [Tripod(variant, params=with_payload(P, m)) for m in masses]
    for t in (0.4, 1.6, 2.9):
        s = MOVE.sample(t)
        q, v, a = models[0].state_from_point(s.p, s.dp + rng.normal(0, 0.05, 3),
                                             s.ddp + rng.normal(0, 1.0, 3))
        u = np.array([mdl.dynamics.inverse(q, v, a, check=False).u for mdl in models])
        y = u[1] - u[0]
        assert np.abs(y[:3]).min() > 0.1   # each kilogram matters (N/kg)
        for m, um in zip(masses, u, strict=True):
            np.testing.assert_allclose(um, u[0] + m * y, rtol=0,
                                       atol=1e-11 * np.abs(u).max())


def test_without_adaptation_it_is_the_papers_law():
    """gamma = 0 and the measured rate: F(0) + 2 Y = F(2) to round-off, the same voltages."""
    a = AdaptiveCompensatingController(control_dt=0.01, gamma=0.0, rate_observer_omega=None)
    c = CompensatingController("reduced", control_dt=0.01)
    la = run_episode(Plant(payload_mass=4.0, backend="compiled"), a, MOVE, control_dt=0.01)
    lc = run_episode(Plant(payload_mass=4.0, backend="compiled"), c, MOVE, control_dt=0.01)
    np.testing.assert_allclose(la.u, lc.u, rtol=0, atol=1e-9)
    assert a.payload_estimate == 2.0


# ---- the estimate -----------------------------------------------------------------------------
@pytest.mark.parametrize("payload", [5.0, 0.5])
def test_the_estimate_moves_toward_the_true_payload(payload):
    """A heavier payload than the assumed 2 kg raises the estimate from the first periods, a
    lighter one lowers it (the sign of the update; measured 4.0 and 1.0 kg after 0.2 s); at the
    end of the 2 s hold it is within 0.15 kg of the truth (measured 5.08 and 0.46 kg: the
    reduced model lumps the payload at M)."""
    _, hist, _ = _hold(payload)
    early = hist[20]                    # after 0.2 s
    if payload > 2.0:
        assert early > 2.3
    else:
        assert early < 1.7
    assert hist[-1] == pytest.approx(payload, abs=0.15)


def test_projection_keeps_the_estimate_in_its_bounds():
    _, hist, _ = _hold(0.5, m_bounds=(1.0, 10.0))
    assert min(hist) == 1.0
    _, hist, _ = _hold(5.0, m_bounds=(0.0, 3.0))
    assert max(hist) == 3.0


def test_leakage_and_deadzone():
    """Leakage pulls the estimate toward the assumed 2 kg (sigma = 20 1/s: 3.3 kg at the end of
    the hold against 5.1 kg); a dead zone wider than any composite error stops the adaptation."""
    free = _hold(5.0)[1][-1]
    leaky = _hold(5.0, leakage=20.0)[1][-1]
    assert 2.5 < leaky < free - 0.5
    assert set(_hold(5.0, deadzone=1.0)[1]) == {2.0}


def test_saturated_periods_do_not_adapt():
    ctrl = AdaptiveCompensatingController(control_dt=0.01)
    ctrl.reset(MOVE)
    s = MOVE.sample(0.5)
    ref_l = Tripod("reduced").lengths(Tripod("reduced").state_from_point(s.p, s.dp, s.ddp)[0])
    ctrl(0.5, ref_l + 1e-3, np.zeros(3))
    before = ctrl.payload_estimate
    ctrl._update(np.array([30.0, 0.0, 0.0]))   # beyond u_max = 24 V
    assert ctrl.payload_estimate == before
    ctrl._update(np.array([3.0, 0.0, 0.0]))
    assert ctrl.payload_estimate != before


def test_reset_restarts_the_estimate():
    ctrl, _, log = _hold(5.0)
    assert ctrl.payload_estimate > 4.0 and ctrl.state_estimate is not None
    ctrl.reset(HOLD)
    assert ctrl.payload_estimate == 2.0 and ctrl.state_estimate is None
    again = run_episode(Plant(payload_mass=5.0, friction_scale=1.3, backend="compiled"), ctrl,
                        HOLD, control_dt=0.01)
    np.testing.assert_array_equal(again.u, log.u)


def test_bad_parameters_are_rejected():
    for kw in (dict(gamma=-1.0), dict(gamma=math.inf), dict(lam=float("nan")),
               dict(leakage=-0.1), dict(deadzone=-1e-3), dict(m_bounds=(3.0, 10.0)),
               dict(m_bounds=(0.0, 1.0)), dict(m_bounds=(-1.0, 10.0)), dict(m_bounds=5.0),
               dict(m_bounds=(0.0, math.inf)), dict(rate_observer_omega=0.0),
               dict(measurement_hold="cubic"), dict(omega=-3.0), dict(back_emf_model=None)):
        with pytest.raises(ParameterError):
            AdaptiveCompensatingController(control_dt=0.01, **kw)
    with pytest.raises(ParameterError, match="m_bounds"):
        AdaptiveCompensatingController(m_bounds=(2.5, 4.0))


# ---- on the plant -----------------------------------------------------------------------------
def _run(ctrl, condition: str) -> tuple[list[float], list[float]]:
    rms, est = [], []
    for s in bm.episodes(condition, 2, split="train"):
        rms.append(bm.run_spec(s, ctrl, control_dt=0.01, backend="compiled")[1]["rms_mm"])
        est.append(getattr(ctrl, "payload_estimate", math.nan))
    return rms, est


@pytest.mark.parametrize("condition", ["payload", "noise"])
def test_beats_the_papers_law_on_the_plant(condition):
    """Mean RMS error of E over two training episodes at 10 ms. Measured: payload 2.07 mm
    (paper's law) against 0.068 mm, noise 1.76 against 0.136 mm (ratios 0.033 and 0.077); the
    bound, a quarter of the paper's law, leaves 3x over the worse ratio and fails the law
    without adaptation on the payload episodes (observer rate, gamma = 0: ratio 0.35). On the
    payload episodes (0.20 and 0.19 kg) the final estimate is within 0.05 kg of the truth
    (measured 0.012 and 0.013 kg below)."""
    paper, _ = _run(bm.make_controller("compensating-reduced", control_dt=0.01), condition)
    rms, est = _run(AdaptiveCompensatingController(control_dt=0.01), condition)
    assert np.mean(rms) < 0.25 * np.mean(paper), (rms, paper)
    if condition == "payload":
        truth = [s.payload_mass for s in bm.episodes("payload", 2, split="train")]
        np.testing.assert_allclose(est, truth, atol=0.05)
