"""Tests of ``benchmarks/tracking.py``: its guard."""

from __future__ import annotations

from tripod import benchmarking as bm


def test_guard_passes_good_rows_and_flags_regressions(load_script):
    """The guard accepts an RMS at the bound, rejects one above it and any failure."""
    tracking = load_script("tracking")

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




def test_save_logs_writes_each_episode_of_a_cell(tmp_path, load_script):
    """A cell run with a log folder writes one log per episode, whose RMS error of E is the
    episode's score, labelled with the controller, condition, period and spec."""
    from tripod.sim import load_log  # noqa: PLC0415

    tracking = load_script("tracking")
    specs = bm.episodes("payload", 2, 0)
    _, _, scores, _, _, _ = tracking._run_cell("pd", "payload", specs, None, "compiled", 0.01,
                                               str(tmp_path))
    files = sorted(tmp_path.glob("*.npz"))
    assert [f.name for f in files] == ["pd_payload_10ms_ep00.npz", "pd_payload_10ms_ep01.npz"]
    for k, f in enumerate(files):
        log = load_log(f)
        assert log.rms_error_mm == scores[k]["rms_mm"]
        assert log.meta["payload_mass"] == specs[k].payload_mass
        assert (log.meta["controller_label"], log.meta["control_dt"]) == ("pd", 0.01)
