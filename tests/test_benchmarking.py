"""Tests of :mod:`tripod.benchmarking` (episodes, scores, rows), of the benchmark script's guard
and of the figures. The scores are checked on hand-built logs whose answers are known exactly.
"""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

import tripod
from tripod import benchmarking as bm
from tripod.control import Controller
from tripod.exceptions import ParameterError
from tripod.parameters import Parameters
from tripod.sim import Plant, PlantEvent, SimulationLog, run_episode
from tripod.trajectories import Line, Trajectory, check_feasibility
from tripod.viz.control_plots import plot_comparison, plot_episode

ROOT = Path(__file__).resolve().parents[1]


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


# ------------------------------------------------------------------------------------------------
# episodes
# ------------------------------------------------------------------------------------------------
def test_episodes_are_reproducible_and_prefix_stable():
    """Same arguments, same list; n episodes are the first n of n + 3; another seed differs."""
    for c in bm.ALL_CONDITIONS:
        a = bm.episodes(c, 5, seed=3)
        assert a == bm.episodes(c, 5, seed=3)
        assert a == bm.episodes(c, 8, seed=3)[:5]
    assert bm.episodes("payload", 3, seed=0) != bm.episodes("payload", 3, seed=1)


def test_episodes_draw_the_spec_section_6_conditions():
    """Each condition varies only its own quantity, within the ranges of ``docs/conventions.md`` section 6."""
    n = 200
    nominal = bm.episodes("nominal", n)
    assert all((e.payload_mass, e.friction_scale, e.noise_std) == (2.0, 1.0, 0.0) for e in nominal)
    pay = bm.episodes("payload", n)
    m = np.array([e.payload_mass for e in pay])
    assert m.min() >= 0.0 and m.max() <= 5.0 and m.max() - m.min() > 4.0  # spread over [0, 5]
    assert all(e.friction_scale == 1.0 and e.noise_std == 0.0 for e in pay)
    fr = np.array([e.friction_scale for e in bm.episodes("friction", n)])
    assert fr.min() >= 0.5 and fr.max() <= 1.5 and fr.max() - fr.min() > 0.8
    assert all(e.noise_std == 1e-4 and e.payload_mass == 2.0 for e in bm.episodes("noise", n))
    allc = bm.episodes("all", n)
    assert all(e.noise_std == 1e-4 for e in allc)
    assert len({e.seed for e in allc}) == n  # distinct noise streams
    with pytest.raises(ParameterError, match="condition"):
        bm.episodes("windy", 1)
    with pytest.raises(ParameterError):
        bm.episodes("nominal", -1)


# ------------------------------------------------------------------------------------------------
# scores and rows
# ------------------------------------------------------------------------------------------------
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
    table = bm.markdown_table([row, row])
    assert table.count("\n") == 3 and "| pd | payload | 3 |" in table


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


def test_motions_cover_the_ten_classes_within_the_ratings():
    """motions(): one instance of each of the paper's ten motions (five of them the kinds of
    ``Line``), feasible for the LA36 and servos."""
    ms = bm.motions()
    assert len(ms) == 10
    kinds = {(type(m), getattr(m, "kind", None)) for m in ms.values()}
    assert len(kinds) == 10 and all(issubclass(c, Trajectory) for c, _ in kinds)
    robot = tripod.Tripod("full")
    for name, m in ms.items():
        assert check_feasibility(robot, m, samples=60).ok, name


# ------------------------------------------------------------------------------------------------
# the benchmark script and the figures
# ------------------------------------------------------------------------------------------------
def _tracking_module():
    spec = importlib.util.spec_from_file_location("tracking", ROOT / "benchmarks" / "tracking.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_guard_passes_good_rows_and_flags_regressions():
    """The guard accepts an RMS at the bound, rejects one above it and any failure."""
    tracking = _tracking_module()

    def row(rms, failures=0, condition="nominal"):
        return {"controller": "compensating-full", "condition": condition, "rms_mm": rms,
                "failures": failures, "events": ["x"] * failures}

    assert tracking.guard([row(bm.GUARD_NOMINAL_RMS_MM)]) == []
    assert "exceeds" in tracking.guard([row(2 * bm.GUARD_NOMINAL_RMS_MM)])[0]
    assert "failed" in tracking.guard([row(0.001), row(0.5, 1, "payload")])[0]
    assert tracking.guard([row(float("nan"))])  # a NaN error is not a pass
    drifting = {**row(0.001), "max_constraint_violation_m": 10 * bm.DRIFT_BOUND_M}
    assert "drift" in tracking.guard([drifting])[0]
    assert tracking.guard([])  # a missing row is not a pass


def test_figures_are_written(tmp_path):
    """plot_episode and plot_comparison write PNG files."""
    start = np.array([0.0347, 0.0696, 0.868])
    move = Line.point_to_point(start=start, end=start + [0.01, 0.0, 0.0], duration=0.2)
    log = run_episode(Plant(), bm.make_controller("pd"), move)
    paths = [plot_episode(log, tmp_path / "a" / "pd.png"),
             plot_comparison({"pd": log}, tmp_path / "cmp.png")]
    for path in paths:
        data = path.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000
