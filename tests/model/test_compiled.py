"""Tests of :mod:`tripod.model.compiled` and of the extension's entry points: the inputs filled
from a model, the topology check, and the refusal of bad buffers (never a crash)."""

from __future__ import annotations

import os
import subprocess
import sys
import types

import numpy as np
import pytest

import tripod
from tripod.exceptions import ParameterError
from tripod.model import compiled as cm
from tripod.model.servo import ServoModel
from tripod.sim import BatchPlant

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
def test_stepper_refuses_bad_scalars_and_buffers(row):
    """n, dt, threads out of range and a buffer of the wrong size are refused by name when a
    Stepper is built, and n_sub out of range when it advances, before any work."""
    _, r = row
    batch = BatchPlant(1, r)
    steps = batch.steps.copy()
    with pytest.raises(ValueError, match="n_sub must be in"):
        batch._get_stepper().advance(0)
    np.testing.assert_array_equal(batch.steps, steps)
    bufs = [np.zeros(1)] * 11
    with pytest.raises(ValueError, match="dt must be in"):
        ext.Stepper(1, *bufs, 0.5, 1, *([np.zeros(1)] * 7))
    with pytest.raises(ValueError, match="threads must be >= 1"):
        ext.Stepper(1, *bufs, 1e-3, 0, *([np.zeros(1)] * 7))
    with pytest.raises(ValueError, match="n must be >= 0"):
        ext.Stepper(-1, *bufs, 1e-3, 1, *([np.zeros(1)] * 7))
    with pytest.raises(ValueError, match="q must have 16 entries"):
        ext.Stepper(1, *bufs, 1e-3, 1, *([np.zeros(1)] * 7))


@pytest.fixture
def both_codes():
    """The two builds of the generated code, or a skip where only the generic one runs; the
    build in use is restored after the test."""
    if ext is None or "avx2-fma" not in cm.available_codes():
        pytest.skip("one build only here (no AVX2+FMA build: another compiler or processor)")
    before = cm.code()
    yield ("generic", "avx2-fma")
    cm.set_code(before)


def test_the_two_builds_agree(both_codes, row):
    """The AVX2+FMA build (fused multiply-adds) and the generic one give the same accelerations
    at random states, saturating voltages and targets to 1e-12 of the largest entry (a fused
    multiply-add changes a rounding; 6e-16 is seen over 2.6k operations), and the same 3 s of
    random-voltage periods to 1e-12 m and 1e-11 m/s (4e-16 and 1.4e-15 seen). A build that mapped
    one function to another, or computed other physics, is off by orders more; one that did not
    switch at all would round every acceleration alike."""
    robot, r = row
    rng = np.random.default_rng(2)
    q0, v0 = robot.state_from_point([0.0347, 0.0696, 0.868], np.zeros(3), np.zeros(3))[:2]
    differ = 0
    for _ in range(50):
        q = q0 + rng.normal(0.0, 1e-3, 16)
        v = rng.normal(0.0, 0.2, 16)
        u, tg = rng.uniform(-30.0, 30.0, 3), rng.uniform(-1.0, 1.0, 3)
        out = []
        for name in both_codes:
            cm.set_code(name)
            a, eff = np.zeros(16), np.zeros(6)
            ext.accel(q, v, u, tg, r.p_tree, r.p_loops, r.p_plant, a, eff)
            out.append(a)
        assert np.abs(out[0] - out[1]).max() <= 1e-12 * np.abs(out[0]).max()
        differ += not np.array_equal(out[0], out[1])
    assert differ > 0  # the second build does run: some roundings change
    ends = []
    for name in both_codes:
        cm.set_code(name)
        batch = BatchPlant(1, r)
        batch.reset(0, q0, v0)
        volts = np.random.default_rng(1).uniform(-10.0, 10.0, (300, 1, 3))
        for u in volts:
            assert not batch.step(u, None, 10).any()
        ends.append((batch.q.copy(), batch.v.copy()))
    assert np.abs(ends[0][0] - ends[1][0]).max() <= 1e-12
    assert np.abs(ends[0][1] - ends[1][1]).max() <= 1e-11


def test_set_code_refuses_an_unknown_build():
    if ext is None:
        with pytest.raises(ParameterError, match="not available"):
            cm.set_code("generic")
        return
    with pytest.raises(ParameterError, match="code must be one of"):
        cm.set_code("avx512")
    assert cm.code() in cm.available_codes()


@needs_ext
def test_the_environment_variable_selects_the_generic_build():
    """TRIPOD_GENERIC_CODE=1 at import: the generic build, wherever the other one could run."""
    env = {**os.environ, "TRIPOD_GENERIC_CODE": "1"}
    out = subprocess.run([sys.executable, "-c", "from tripod.model import compiled; "
                          "print(compiled.code())"], capture_output=True, text=True, env=env,
                         timeout=120, check=True)
    assert out.stdout.strip() == "generic"


def test_the_two_builds_agree_on_the_controller_functions(both_codes):
    """The other two generated functions under both builds: the reduced model's inverse
    dynamics (rod forces of consistent states on the move) and the compensating law of the
    batch controller (voltages of 64 readings off the programme), to 1e-12 of the largest
    value, and not bit for bit everywhere (the second build runs)."""
    from tripod.control.compensating_batch import BatchCompensatingController  # noqa: PLC0415
    from tripod.parameters import Parameters  # noqa: PLC0415
    from tripod.trajectories import PackagingParabola  # noqa: PLC0415

    robot = tripod.Tripod("reduced")
    red = cm.reduced_inputs(robot)
    rng = np.random.default_rng(4)
    forces, volts = [], []
    states = [robot.state_from_point([0.0347 + dx, 0.0696, 0.868], rng.normal(0, 0.05, 3),
                                     rng.normal(0, 0.5, 3)) for dx in np.linspace(0, 0.05, 8)]
    q, v, a = (np.ascontiguousarray([s[i] for s in states]) for i in range(3))
    move = PackagingParabola.from_params(Parameters())
    for name in both_codes:
        cm.set_code(name)
        F = np.zeros((8, 3))
        ext.reduced_id_batch(8, q, v, a, np.tile(red.p_tree, (8, 1)), np.tile(red.p_loops, (8, 1)),
                             np.tile(red.xi, (8, 1)), F, 1)
        forces.append(F)
        bc = BatchCompensatingController(move)
        k = np.random.default_rng(0).integers(0, bc.n_steps + 1, 64)
        grid_l, grid_dl, _ = bc.programme(k)
        u, _, ok = bc(k, grid_l + 1e-3, grid_dl + 1e-2)
        assert ok.all()
        volts.append(u)
    for x, y in (forces, volts):
        assert np.abs(x - y).max() <= 1e-12 * np.abs(x).max()
    assert not (np.array_equal(*forces) and np.array_equal(*volts))
