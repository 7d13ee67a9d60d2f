"""Tests of :mod:`tripod.sim.batch`: N compiled plants in one call, each equal to its own
Python plant, threads not changing a bit, and the fast rows of payload and friction."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import tripod
from tripod.model import compiled as cm
from tripod.sim import BatchPlant, Plant, PlantRowFactory, plant_parameters
from tripod.sim.batch import max_threads
from tripod.sim.plant import CONSTRAINT_EVENT_TOLERANCE, DEFAULT_BAUMGARTE

pytestmark = pytest.mark.skipif(cm.extension() is None,
                                reason=f"compiled plant not built: {cm.unavailable_reason()}")

PAYLOADS = np.array([0.0, 1.3, 2.0, 4.9])
FRICTION = np.array([0.5, 1.0, 1.25, 1.5])


@pytest.fixture(scope="module")
def factory() -> PlantRowFactory:
    return PlantRowFactory(None, None, DEFAULT_BAUMGARTE, CONSTRAINT_EVENT_TOLERANCE)


def test_factory_rows_equal_the_rows_of_rebuilt_models(factory):
    """The payload's linear update of one body equals the row of a Tripod built with that payload
    (URDF and all) to 1e-12 relative (the URDF prints numbers to 12 digits), friction exactly."""
    rows = factory.rows(PAYLOADS, FRICTION)
    for k, (m, f) in enumerate(zip(PAYLOADS, FRICTION, strict=True)):
        robot = tripod.Tripod("full", params=plant_parameters(tripod.Parameters(), payload_mass=m,
                                                              friction_scale=f))
        ref = cm.plant_inputs(robot, factory.servo, DEFAULT_BAUMGARTE, CONSTRAINT_EVENT_TOLERANCE)
        np.testing.assert_allclose(rows.p_tree[k], ref.p_tree, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(rows.p_plant[k], ref.p_plant, rtol=1e-15)


def test_factory_refuses_negative_payloads(factory):
    with pytest.raises(tripod.ParameterError, match="payload_mass"):
        factory.rows([-1.0], [1.0])
    with pytest.raises(tripod.ParameterError, match="friction_scale"):
        factory.rows([1.0], [np.nan])


def _start(robot):
    return robot.state_from_point([0.0347, 0.0696, 0.868], np.zeros(3), np.zeros(3))[:2]


def test_each_plant_of_a_batch_equals_its_python_plant(factory):
    """Four plants of four payload/friction draws, 40 control periods of random voltages (10
    steps each): each equals a Python plant of the same condition within 1e-9."""
    batch = BatchPlant(4, factory.rows(PAYLOADS, FRICTION))
    plants = [Plant(payload_mass=m, friction_scale=f, backend="python", servo=factory.servo)
              for m, f in zip(PAYLOADS, FRICTION, strict=True)]
    q0, v0 = _start(plants[0].robot)
    batch.reset(slice(None), np.tile(q0, (4, 1)), np.tile(v0, (4, 1)))
    for p in plants:
        p.reset(q0, v0)
    rng = np.random.default_rng(3)
    for _ in range(40):
        u = rng.uniform(-12.0, 12.0, (4, 3))
        assert not batch.step(u, None, 10).any()
        for k, p in enumerate(plants):
            p.step_period(u[k], None, 10)
    for k, p in enumerate(plants):
        np.testing.assert_allclose(batch.q[k], p.q, rtol=0, atol=1e-9)
        np.testing.assert_allclose(batch.v[k], p.v, rtol=0, atol=1e-9)
        assert batch.steps[k] == p.steps == 400


@pytest.mark.skipif(max_threads() < 2, reason="one processor: no second thread to compare")
def test_threads_change_nothing(factory):
    """The same 16 plants stepped on 1 and on 2 threads: bit-identical states."""
    rows = factory.rows(np.linspace(0.0, 5.0, 16), np.linspace(0.5, 1.5, 16))
    out = []
    for threads in (1, 2):
        b = BatchPlant(16, rows, threads=threads)
        q0, v0 = _start(tripod.Tripod("full"))
        b.reset(slice(None), np.tile(q0, (16, 1)), np.tile(v0, (16, 1)))
        u = np.tile([3.0, -2.0, 1.0], (16, 1))
        for _ in range(20):
            b.step(u, None, 10)
        out.append(b.q.copy())
    np.testing.assert_array_equal(out[0], out[1])


def test_rebound_arrays_are_the_ones_stepped(factory):
    """The compiled stepper holds the buffers of the plant's arrays (``BatchPlant._get_stepper``);
    rebinding one of them must drop it, so that the new array is read and written, not the
    old."""
    batch = BatchPlant(1, factory.rows([2.0], [1.0]))
    q0, v0 = _start(tripod.Tripod("full"))
    batch.reset(0, q0, v0)
    batch.step(np.zeros((1, 3)), None, 1)  # builds the cached arguments
    old_q, old_u = batch.q, batch.voltages
    before = old_q.copy()
    batch.q, batch.voltages = old_q.copy(), np.zeros((1, 3))
    batch.step(np.full((1, 3), 6.0), None, 5)
    assert np.array_equal(old_q, before)  # the old arrays are left alone ...
    assert not old_u.any()
    assert not np.array_equal(batch.q, before)  # ... the new state moved
    assert batch.steps[0] == 6


def test_events_are_per_plant_and_stopped_plants_are_refused(factory):
    """Plant 1 is driven into an end-stop (+24 V on leg 1, -24 V on leg 2: leg 2 retracts into
    its stop first), plant 0 holds: only plant 1 stops; stepping again is refused, naming
    plant 1, until it is reset."""
    batch = BatchPlant(2, factory.rows([2.0, 2.0], [1.0, 1.0]))
    q0, v0 = _start(tripod.Tripod("full"))
    batch.reset(slice(None), np.tile(q0, (2, 1)), np.tile(v0, (2, 1)))
    u = np.array([[0.0, 0.0, 0.0], [24.0, -24.0, 0.0]])
    for _ in range(200):
        if batch.step(u, None, 10).any():
            break
    ev0, ev1 = batch.events()
    assert ev0 is None and ev1.kind == "end_stop" and ev1.index == 2
    assert "retracted" in ev1.message
    with pytest.raises(tripod.TripodError, match="plant 1 stopped"):
        batch.step(u, None, 10)
    batch.reset(1, q0, v0)
    assert not batch.step(np.zeros((2, 3)), None, 1).any()


def test_bad_commands_name_the_plant(factory):
    batch = BatchPlant(3, factory.rows([2.0] * 3, [1.0] * 3))
    u = np.zeros((3, 3))
    u[2, 1] = np.nan
    with pytest.raises(tripod.NonFiniteInputError, match="plant 2"):
        batch.step(u)
    tg = np.zeros((3, 3))
    tg[1, 0] = 2.0
    with pytest.raises(tripod.JointLimitError, match="servo target psi of plant 1"):
        batch.step(np.zeros((3, 3)), tg)
    with pytest.raises(ValueError, match=r"shape \(3, 3\)"):
        batch.step(np.zeros((2, 3)))
    with pytest.raises(tripod.ParameterError, match="threads must be an integer"):
        batch.set_threads(0)


def _two_batches(factory, n=3):
    q0, v0 = _start(tripod.Tripod("full"))
    out = []
    for _ in range(2):
        b = BatchPlant(n, factory.rows([2.0] * n, [1.0] * n))
        b.reset(slice(None), np.tile(q0, (n, 1)), np.tile(v0, (n, 1)))
        out.append(b)
    return out


@pytest.mark.parametrize("form", ["list", "float32", "fortran", "int"])
def test_commands_off_the_fast_path_step_as_their_float64_copies(factory, form):
    """The compiled stepper takes float64 C-contiguous commands itself; any other form (a list,
    float32, a Fortran-ordered array, integers) goes through the Python checks and conversion.
    Both must step the same plants bit for bit, targets included."""
    fast, slow = _two_batches(factory)
    rng = np.random.default_rng(5)
    for _ in range(5):
        u = np.round(rng.uniform(-8.0, 8.0, (3, 3)))  # integers: every form holds them exactly
        tg = np.round(rng.uniform(-0.5, 0.5, (3, 3)) * 8.0) / 8.0
        convert = {"list": lambda a: a.tolist(), "float32": lambda a: a.astype(np.float32),
                   "fortran": np.asfortranarray, "int": lambda a: a.astype(int)}[form]
        tg_slow = tg if form == "int" else convert(tg)  # integer targets would be whole radians
        fast.step(u, tg, 10)
        slow.step(convert(u), tg_slow, 10)
    assert fast.steps[0] == 50
    np.testing.assert_array_equal(fast.q, slow.q)
    np.testing.assert_array_equal(fast.servo_targets, slow.servo_targets)
    np.testing.assert_array_equal(fast.voltages, slow.voltages)


def test_a_refused_command_changes_nothing(factory):
    """A command refused by the checks (NaN voltages; one target out of range) leaves the state,
    the held voltages and the held targets as they were: the stepper writes a command only after
    both halves passed."""
    batch, _ = _two_batches(factory)
    batch.step(np.full((3, 3), 2.0), np.zeros((3, 3)), 2)
    before = [a.copy() for a in (batch.q, batch.voltages, batch.servo_targets, batch.steps)]
    u = np.full((3, 3), 5.0)
    tg = np.zeros((3, 3))
    tg[2, 2] = 2.0  # beyond the servo range (+-90 deg)
    with pytest.raises(tripod.JointLimitError, match="of plant 2"):
        batch.step(u, tg, 2)
    u[0, 0] = np.inf
    with pytest.raises(tripod.NonFiniteInputError, match="plant 0"):
        batch.step(u, np.full((3, 3), 0.1), 2)  # targets differing from the held ones
    for n_sub in (0, 2**31, True):
        with pytest.raises(tripod.ParameterError, match="n_substeps"):
            batch.step(np.full((3, 3), 1.0), np.full((3, 3), 0.1), n_sub)
    for a, b in zip(before, (batch.q, batch.voltages, batch.servo_targets, batch.steps),
                    strict=True):
        np.testing.assert_array_equal(a, b)


def test_stepper_codes(factory):
    """The stepper's own answers: 0 stepped; 1 a plant is stopped (with ``check_stopped``),
    nothing stepped; 2 a command it does not take, nothing written."""
    batch, _ = _two_batches(factory, n=2)
    stepper = batch._get_stepper()
    targets = batch.servo_targets.copy()
    ok = np.zeros((2, 3))
    assert stepper.step(ok, None, 3, True) == 0 and batch.steps.tolist() == [3, 3]
    for bad in ([[0.0] * 3] * 2, np.zeros((2, 3), np.float32), np.zeros((3, 2)), np.zeros(6),
                np.full((2, 3), np.nan)):
        assert stepper.step(bad, None, 1, True) == 2
    assert stepper.step(ok, np.full((2, 3), 0.2), np.int64(1), True) == 2  # not a Python int
    assert stepper.step(ok, None, 0, True) == 2
    assert batch.steps.tolist() == [3, 3]
    np.testing.assert_array_equal(batch.servo_targets, targets)
    batch.event[1] = 1
    other = np.full((2, 3), 3.0)  # a command differing from the held one
    assert stepper.step(other, None, 1, True) == 1 and batch.steps.tolist() == [3, 3]
    assert not batch.voltages.any()
    assert stepper.step(other, None, 1, False) == 0 and batch.steps.tolist() == [4, 3]
    np.testing.assert_array_equal(batch.voltages, other)


def test_a_command_that_is_the_batch_s_own_array_means_the_same_on_both_paths(factory):
    """The batch's voltage array given as the servo targets (and the targets as the voltages):
    a command is its values at the call, whether given as the array itself or as a list."""
    for swap in ("targets_are_voltages", "voltages_are_targets"):
        ends = []
        for form in (np.asarray, lambda a: a.tolist()):
            batch, _ = _two_batches(factory, n=2)
            batch.step(np.full((2, 3), 0.25), np.full((2, 3), 0.5), 1)
            if swap == "targets_are_voltages":
                batch.step(form(np.full((2, 3), 0.75)), form(batch.voltages), 1)
            else:
                batch.step(form(batch.servo_targets), form(np.full((2, 3), -0.25)), 1)
            ends.append((batch.voltages.copy(), batch.servo_targets.copy()))
        for a, b in zip(*ends, strict=True):
            np.testing.assert_array_equal(a, b)
        want = (0.75, 0.25) if swap == "targets_are_voltages" else (0.5, -0.25)
        assert (ends[0][0][0, 0], ends[0][1][0, 0]) == want


def test_a_stepper_is_built_once_and_refuses_without_a_batch():
    """Building a Stepper twice is refused (a second set of buffers could be swapped in under
    a step running without the GIL), and a Stepper holding no batch (``__new__`` only, or a
    failed build) refuses to step instead of touching memory. Run in a subprocess: a crash
    there fails this test instead of ending the session."""
    code = """
import numpy as np, sys
from envs.vector import PackagingVectorEnv
from tripod.model import compiled
ext = compiled.extension()
venv = PackagingVectorEnv(2, threads=1, action_mode="voltage")
venv.reset(seed=0)
b = venv.plant
r = b.rows
args = [b.n, b.q, b.v, b.t, b.voltages, b.servo_targets, r.p_tree, r.p_loops, r.p_plant,
        r.p_tree_full, r.p_loops_full, r.limits, b.dt, 1, b.event, b.event_real,
        b.event_index, b.saturation_count, b.last_forces, b.last_servo_torques, b.steps]
s = ext.Stepper(*args)
bad = list(args)
bad[1] = np.zeros(10)
try:
    s.__init__(*bad)
except TypeError as e:
    assert "already holds a batch" in str(e), e
else:
    sys.exit("second __init__ accepted")
assert s.step(np.zeros((2, 3)), None, 1, True) == 0
for make in (lambda: ext.Stepper.__new__(ext.Stepper), None):
    if make is None:
        t = ext.Stepper.__new__(ext.Stepper)
        try:
            t.__init__(*bad)
        except ValueError:
            pass
    else:
        t = make()
    for call in (lambda: t.step(np.zeros((2, 3)), None, 1, True), lambda: t.advance(1)):
        try:
            call()
        except RuntimeError as e:
            assert "holds no batch" in str(e), e
        else:
            sys.exit("a Stepper without a batch stepped")
print("ok")
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stdout + out.stderr
    assert out.stdout.strip().endswith("ok")
