"""Tests of :mod:`tripod.model.compiled` and of the extension's entry points: the inputs filled
from a model, the topology check, and the refusal of bad buffers (never a crash)."""

from __future__ import annotations

import types

import numpy as np
import pytest

import tripod
from tripod.exceptions import ParameterError
from tripod.model import compiled as cm
from tripod.model.servo import ServoModel

ext = cm.extension()
needs_ext = pytest.mark.skipif(ext is None, reason=f"compiled plant not built: "
                                                  f"{cm.unavailable_reason()}")


@pytest.fixture(scope="module")
def row():
    robot = tripod.Tripod("full")
    return robot, cm.plant_inputs(robot, ServoModel.for_robot(robot), (2500.0, 100.0), 1e-3)


def test_inputs_have_the_layout_sizes(row):
    _, r = row
    lay = cm.layout()
    assert (r.p_tree.size, r.p_loops.size, r.p_plant.size) == (lay.n_tree, 18, lay.n_plant)
    assert (r.p_tree_full.size, r.p_loops_full.size, r.limits.size) == (lay.n_tree_full, 18, 5)
    p = tripod.Parameters()
    np.testing.assert_array_equal(r.limits, [p.l_min, p.l_max, np.pi / 2, 1e-3, p.l_E])
    assert dict(zip(cm.PLANT_CONSTANTS, r.p_plant, strict=True))["Kp"] == 2500.0


def test_the_reduced_model_is_refused():
    robot = tripod.Tripod("reduced")
    with pytest.raises(ParameterError, match="full model"):
        cm.plant_inputs(robot, ServoModel.for_robot(tripod.Tripod("full")), None, 1e-3)


def test_other_parameters_keep_the_topology():
    """Overridden geometry and masses are numbers, not topology: accepted."""
    robot = tripod.Tripod("full", OA=0.32, m_w=4.0, l0=0.9)
    r = cm.plant_inputs(robot, ServoModel.for_robot(robot), None, 1e-3)
    assert np.all(np.isfinite(r.p_tree))


@needs_ext
def test_extension_layout_matches_this_checkout():
    assert cm.unavailable_reason() is None
    assert ext.NQ == 16 and ext.N_TREE == cm.layout().n_tree
    assert ext.API == cm.EXTENSION_API


def test_a_build_of_older_sources_is_reported_stale(monkeypatch):
    """An extension without the interface version this checkout calls (a build left from older
    sources) is not used: the reason names both versions and the rebuild."""
    monkeypatch.setattr(cm, "_ctripod", types.SimpleNamespace(NQ=16))  # no API: version 1
    cm.unavailable_reason.cache_clear()
    try:
        reason = cm.unavailable_reason()
        assert cm.extension() is None
    finally:
        monkeypatch.undo()
        cm.unavailable_reason.cache_clear()
    assert reason is not None and "interface version 1" in reason
    assert f"calls {cm.EXTENSION_API}" in reason and "pip install -e ." in reason


@needs_ext
@pytest.mark.parametrize("case", ["wrong_length", "wrong_dtype", "not_contiguous", "read_only",
                                  "not_an_array"])
def test_bad_buffers_raise_instead_of_crashing(row, case):
    """Each argument of accel() is checked in C: size, float64, C-contiguity, writability."""
    _, r = row
    q, v, u, tg = np.zeros(16), np.zeros(16), np.zeros(3), np.zeros(3)
    a, eff = np.zeros(16), np.zeros(6)
    args = [q, v, u, tg, r.p_tree, r.p_loops, r.p_plant, a, eff]
    if case == "wrong_length":
        args[0], match, err = np.zeros(15), "q must have 16 entries", ValueError
    elif case == "wrong_dtype":
        args[2], match, err = np.zeros(3, dtype=np.float32), "u must hold float64", TypeError
    elif case == "not_contiguous":
        args[1], match, err = np.zeros(32)[::2], "v must be a C-contiguous", TypeError
    elif case == "read_only":
        a.setflags(write=False)
        match, err = "a_out must be a C-contiguous writable", TypeError
    else:
        args[4], match, err = [0.0] * r.p_tree.size, "p_tree must be a C-contiguous", TypeError
    with pytest.raises(err, match=match):
        ext.accel(*args)


@needs_ext
def test_step_batch_refuses_bad_scalars(row):
    """n, n_sub, dt and threads out of range are refused before any work."""
    _, r = row
    with pytest.raises(ValueError, match="n_sub must be >= 1"):
        ext.step_batch(1, *([np.zeros(1)] * 11), 0, 1e-3, 1, *([np.zeros(1)] * 7))
    with pytest.raises(ValueError, match="dt must be in"):
        ext.step_batch(1, *([np.zeros(1)] * 11), 1, 0.5, 1, *([np.zeros(1)] * 7))
    with pytest.raises(ValueError, match="threads must be >= 1"):
        ext.step_batch(1, *([np.zeros(1)] * 11), 1, 1e-3, 0, *([np.zeros(1)] * 7))


@needs_ext
def test_stepper_refuses_bad_scalars_and_buffers(row):
    """The Stepper checks its batch like step_batch: scalars out of range and a buffer of the
    wrong size are refused by name when it is built."""
    _, r = row
    bufs = [np.zeros(1)] * 11
    with pytest.raises(ValueError, match="dt must be in"):
        ext.Stepper(1, *bufs, 0.5, 1, *([np.zeros(1)] * 7))
    with pytest.raises(ValueError, match="threads must be >= 1"):
        ext.Stepper(1, *bufs, 1e-3, 0, *([np.zeros(1)] * 7))
    with pytest.raises(ValueError, match="n must be >= 0"):
        ext.Stepper(-1, *bufs, 1e-3, 1, *([np.zeros(1)] * 7))
    with pytest.raises(ValueError, match="q must have 16 entries"):
        ext.Stepper(1, *bufs, 1e-3, 1, *([np.zeros(1)] * 7))
