"""Tests of :mod:`tripod.benchmarking.scoring`: scores and rows on hand-built logs whose answers
are known exactly, and :func:`run_spec` on the plant."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tripod import benchmarking as bm
from tripod.control import Controller
from tripod.exceptions import ParameterError
from tripod.parameters import Parameters
from tripod.sim import PlantEvent, SimulationLog
from tripod.trajectories import Line


def _log(err_mm: np.ndarray, *, u=None, F=None, dl=None, events=()) -> SimulationLog:
    """A log whose E error is err_mm (mm) along x, with optional u, F, dl columns."""
    n = err_mm.size
    z = np.zeros((n, 3))
    p_ref = np.tile([0.0, 0.0, 1.0], (n, 1))
    p = p_ref.copy()
    p[:, 0] += 1e-3 * err_mm
    return SimulationLog(
        t=np.arange(n) * 1e-3, p_E=p, p_E_ref=p_ref, p_M=p, p_M_ref=p_ref, l=z, l_ref=z,
        l_meas=z, dl=z if dl is None else dl, dl_ref=z, dl_meas=z, F=z if F is None else F,
        u=z if u is None else u, u_applied=z, servo=z, servo_angle=z, servo_ref=z,
        constraint_violation=np.zeros(n), events=list(events))


def test_score_of_a_known_log():
    """RMS and max of E's error, peaks and the per-period violation counts, exactly."""
    p = Parameters()
    err = np.array([0.0, 3.0, 4.0, 0.0])
    u = np.zeros((4, 3))
    u[1, 2] = -30.0  # saturated
    F = np.zeros((4, 3))
    F[2] = [600.0, 0.0, -10.0]  # over the 500 N rating
    dl = np.zeros((4, 3))
    dl[1, 0] = 0.2  # over 160 mm/s, in the same period as the saturation
    s = bm.score(_log(err, u=u, F=F, dl=dl), p)
    assert s["rms_mm"] == pytest.approx(math.sqrt(25.0 / 4.0))
    assert s["max_mm"] == pytest.approx(4.0)
    assert s["peak_voltage_V"] == 30.0 and s["peak_force_N"] == 600.0
    assert (s["voltage_saturations"], s["force_over_rating"], s["speed_over_rating"]) == (1, 1, 1)
    assert s["violations"] == 3
    assert s["failed"] is False and s["event"] is None


def test_aggregate_excludes_failed_episodes_from_the_errors():
    """Mean RMS over the episodes that ran, worst and max over them, failures counted."""
    p = Parameters()
    ev = PlantEvent("end_stop", 0.1, 2, 1.2001, 1e-4, "leg 2 hit its extended end-stop")
    scores = [bm.score(_log(np.full(3, 1.0)), p), bm.score(_log(np.full(3, 3.0)), p),
              bm.score(_log(np.full(3, 100.0), events=[ev]), p)]
    row = bm.aggregate("pd", "payload", scores)
    assert set(bm.ROW_KEYS) <= set(row)
    assert row["episodes"] == 3 and row["failures"] == 1
    assert row["rms_mm"] == pytest.approx(2.0) and row["rms_mm_worst"] == pytest.approx(3.0)
    assert row["max_mm"] == pytest.approx(3.0)
    assert row["events"] == ["leg 2 hit its extended end-stop"]
    assert row["rms_mm_iqm"] == pytest.approx(2.0)  # IQM of 2 values: no trimming
    assert row["rms_mm_ci_low"] == pytest.approx(1.0) and row["rms_mm_ci_high"] == pytest.approx(3.0)


def test_rows_of_several_runs_and_of_one_episode():
    """Runs x episodes: the row's n, its mean and IQM over all scores; a single score (a
    deterministic condition) has no interval."""
    p = Parameters()
    scores = [bm.score(_log(np.full(3, v)), p) for v in (1.0, 2.0, 3.0, 10.0, 2.0, 4.0)]
    row = bm.aggregate("sac", "payload", scores, runs=2, control_dt=0.01)
    assert (row["runs"], row["episodes"], row["control_dt"]) == (2, 3, 0.01)
    assert row["rms_mm"] == pytest.approx(22.0 / 6)
    assert row["rms_mm_iqm"] == pytest.approx(np.mean([2.0, 2.0, 3.0, 4.0]))
    assert row["rms_mm_ci_low"] <= row["rms_mm_iqm"] <= row["rms_mm_ci_high"]
    assert bm.rms_matrix(scores, 2).shape == (2, 3)
    one = bm.aggregate("pd", "nominal", scores[:1])
    assert one["episodes"] == 1 and math.isnan(one["rms_mm_ci_low"])
    with pytest.raises(ParameterError, match="runs"):
        bm.rms_matrix(scores, 4)


def test_make_controller_and_run_spec():
    """Every named controller satisfies the Controller protocol; run_spec runs and scores an
    episode on the spec's plant (a short move)."""
    for name in bm.CONTROLLERS:
        assert isinstance(bm.make_controller(name), Controller)
    with pytest.raises(ParameterError, match="controller"):
        bm.make_controller("bang-bang")
    spec = bm.episodes("payload", 1)[0]
    start = np.array([0.0347, 0.0696, 0.868])
    move = Line.point_to_point(start=start, end=start + [0.01, 0.0, 0.0], duration=0.3)
    log, s = bm.run_spec(spec, bm.make_controller("compensating-full"), move)
    assert log is not None and not s["failed"]
    assert log.plant.count(f"m_w={spec.payload_mass}") == 1
    assert abs(spec.payload_mass - 2.0) > 0.5
    _, nominal = bm.run_spec(bm.episodes("nominal", 1)[0], bm.make_controller("compensating-full"),
                             move)
    # the unknown payload's weight is an unmodelled force: (20) has no integral action, so it
    # leaves an error of order d m g / (m_eff b2), mm, against microns nominally
    assert nominal["rms_mm"] < 0.01 < 0.1 < s["rms_mm"]


