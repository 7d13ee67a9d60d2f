"""Tests of :mod:`tripod.control.batch`: each batch controller equals its Python twin, plant by
plant and step by step (its state included), and clears its state on reset."""

from __future__ import annotations

import numpy as np
import pytest

from tripod.control import CompensatingController, IntegralCompensatingController
from tripod.control.batch import BatchIntegralController, BatchPaperController
from tripod.model import compiled as cm
from tripod.parameters import Parameters
from tripod.trajectories import PackagingParabola

pytestmark = pytest.mark.skipif(cm.extension() is None,
                                reason=f"compiled plant not built: {cm.unavailable_reason()}")
MOVE = PackagingParabola.from_params(Parameters())
DT = 0.01


def _readings(py, k, rng):
    """Readings 1 mm / 10 mm/s off the programme at steps k, a saturating one now and then."""
    l = py._grid.l[k] + rng.normal(0.0, 1e-3, (k.size, 3))
    dl = py._grid.dl[k] + rng.normal(0.0, 1e-2, (k.size, 3))
    l[::4] += 0.05  # 50 mm off: the law asks for more than 24 V (anti-windup engaged)
    return l, dl


@pytest.mark.parametrize("kind", ["paper", "integral"])
def test_batch_controllers_equal_their_python_twins_over_steps(kind):
    """8 plants at their own steps for 40 periods: voltages within 1e-10 V (double-precision
    round-off of the same formulas, ~1e-14 V measured; the integral state carries it on)."""
    n, rng = 8, np.random.default_rng(1)
    if kind == "paper":
        make = lambda: CompensatingController("reduced", control_dt=DT)  # noqa: E731
        batch = BatchPaperController(n, MOVE, control_dt=DT)
    else:
        make = lambda: IntegralCompensatingController(omega=25.0, control_dt=DT)  # noqa: E731
        batch = BatchIntegralController(n, MOVE, control_dt=DT, omega=25.0)
    twins = [make() for _ in range(n)]
    for t in twins:
        t.reset(MOVE)
    k0 = rng.integers(0, batch.n_steps - 40, n)
    saturated = 0
    for j in range(40):
        k = k0 + j
        l, dl = _readings(twins[0], k, rng)
        u, targets, ok = batch(k, l, dl)
        assert ok.all()
        saturated += int((np.abs(u) > 24.0).sum())
        for i in range(n):
            cmd = twins[i](k[i] * DT, l[i], dl[i])
            np.testing.assert_allclose(u[i], cmd.voltages, rtol=0, atol=1e-10)
            np.testing.assert_array_equal(targets[i], cmd.servo_targets)
    assert saturated >= 3  # the anti-windup branch ran
    if kind == "integral":
        np.testing.assert_allclose(batch.z, np.array([t.z for t in twins]), rtol=0, atol=1e-15)
        batch.reset(np.array([2, 5]))
        assert not batch.z[[2, 5]].any() and batch.z[[0, 1]].any()


def test_inactive_plants_keep_their_integral():
    batch = BatchIntegralController(2, MOVE, control_dt=DT)
    l = batch.law.programme(np.array([3, 3]))[0] + 1e-3
    batch(np.array([3, 3]), l, np.zeros((2, 3)), active=np.array([True, False]))
    assert batch.z[0].any() and not batch.z[1].any()
