"""Tests of ``benchmarks/cross_engine.py``: one MuJoCo run of the exported model and its table."""

from __future__ import annotations

import pytest


def test_mujoco_feedforward_run_on_the_exported_model(tmp_path, load_script):
    """The open-loop run in MuJoCo with the stiff closures: the whole move, the closures open
    (soft constraints) but by far less than with the default solref, and M within a tenth of a
    millimetre of the programme (measured 0.026 mm RMS, 0.020 mm gap: docs/mujoco.md; the
    bounds leave 4x and 2.5x for other MuJoCo releases, and fail if the rods' back-EMF went
    missing: the feed-forward's s dl/dt / r then drives the rods hundreds of newtons too hard)."""
    pytest.importorskip("mujoco", reason="MuJoCo is not installed (the [mujoco] extra)")
    ce = load_script("cross_engine")
    stiff = ce.mujoco_run("feedforward", (0.002, 1.0), "stiff", 1, tmp_path)
    assert stiff["failed"] is None and stiff["steps"] == 3200 + 1000  # the move, the hold
    # at rest for a second the gap stays: a deflection of the soft closure, not a drift
    assert stiff["hold_loop_gap_m"] == pytest.approx(stiff["end_loop_gap_m"], rel=0.1)
    assert 1e-7 < stiff["max_loop_gap_m"] < 5e-5
    assert stiff["rms_M_mm"] < 0.1 and stiff["max_servo_duty"] < 1.0
    soft = ce.mujoco_run("feedforward", None, "default", 1, tmp_path)
    assert soft["max_loop_gap_m"] > 10 * stiff["max_loop_gap_m"]
    table = ce.markdown([stiff, soft])
    assert table.count("\n") == 3 and "feedforward" in table
