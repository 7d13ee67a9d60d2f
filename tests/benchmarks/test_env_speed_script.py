"""Tests of ``benchmarks/env_speed.py``: its physics runners and their rows (not its speeds:
those are benchmarks, read as ratios in one run, never asserted)."""

from __future__ import annotations

import numpy as np
import pytest

from tripod.model import compiled

pytestmark = pytest.mark.skipif(compiled.extension() is None,
                                reason=f"compiled plant not built: {compiled.unavailable_reason()}")


def test_physics_runs_per_build_replay_their_twins_and_hold_the_loops(load_script):
    """One plant with each available build and a batch, timed briefly in alternating turns:
    each monitored twin ends in its timed run's state (else physics_speeds raises), and the
    plant's loops stay closed to 1e-9 m (measured ~1.5e-10 m;
    the constraint event would stop a plant at 1 mm, the Baumgarte terms keep it near
    round-off). With MuJoCo installed its default closures open by more than 0.1 mm (0.93 mm
    measured), the contrast the benchmark reports."""
    es = load_script("env_speed")
    before = compiled.code()
    codes = compiled.available_codes()
    runs = [es.PlantRun(1, 1, code=c) for c in codes] + [es.PlantRun(4, 1)]
    twins = [es.PlantRun(1, 1, True, code=c) for c in codes] + [es.PlantRun(4, 1, True)]
    if es.mujoco is not None:
        runs.append(es.MujocoRun(None))
        twins.append(es.MujocoRun(None, True))
    try:
        out = es.physics_speeds(runs, twins, 0.2, turns=4)
    finally:
        compiled.set_code(before)
    for sps, gap in out[:len(codes) + 1]:
        assert sps > 0 and 0 < gap < 1e-9
    if es.mujoco is not None:
        assert out[-1][1] > 1e-4
    # the runners draw their voltages from the same table, made before any timing
    np.testing.assert_array_equal(runs[0]._u, es._voltage_table(1))
    assert runs[0]._u.shape == (es.N_VOLTAGES, 1, 3) and np.abs(runs[0]._u).max() <= 10.0
