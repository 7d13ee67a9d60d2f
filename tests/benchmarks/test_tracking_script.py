"""Tests of ``benchmarks/tracking.py``: its guard."""

from __future__ import annotations

import importlib.util
from pathlib import Path

from tripod import benchmarking as bm

ROOT = Path(__file__).resolve().parents[2]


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


