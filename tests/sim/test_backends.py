"""The compiled plant against the Python reference (``Plant(backend="python")``).

The two backends integrate the same physics by different arithmetic (generated C of the
symbolic model against Pinocchio's ``constraintDynamics`` called from Python), so they agree to
round-off, not bit for bit: the bound 1e-9 (m, rad and their rates) over a whole 3.2 s episode
leaves four orders of magnitude above the measured ~1e-13. Events must be identical in kind and
time.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import tripod
from tripod import benchmarking as bm
from tripod.model import compiled
from tripod.sim import Plant, run_episode
from tripod.trajectories import PackagingParabola

pytestmark = pytest.mark.skipif(compiled.extension() is None,
                                reason=f"compiled plant not built: {compiled.unavailable_reason()}")

STATE_TOL = 1e-9


def _both(**kwargs) -> tuple[Plant, Plant]:
    return Plant(backend="compiled", **kwargs), Plant(backend="python", **kwargs)


@pytest.mark.parametrize("condition", bm.ALL_CONDITIONS)
def test_whole_episodes_agree_in_every_condition(condition):
    """The compensating controller (full model, 1 kHz) along the packaging move, one episode of
    each benchmark condition: the logged lengths, rates, positions of E and M and applied forces
    agree within 1e-9, the RMS error of E within 1e-9 mm, and neither run has an event."""
    spec = bm.episodes(condition, 1, seed=11)[0]
    logs = []
    for backend in ("compiled", "python"):
        log, _ = bm.run_spec(spec, bm.make_controller("compensating-full"), backend=backend)
        logs.append(log)
    a, b = logs
    assert not a.events and not b.events
    for name in ("l", "dl", "p_E", "p_M", "l_meas", "dl_meas"):
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=0, atol=STATE_TOL,
                                   err_msg=name)
    np.testing.assert_allclose(a.F, b.F, rtol=0, atol=1e-6)  # N: s = 3125 N s/m times 1e-9 m/s
    assert abs(a.rms_error_mm - b.rms_error_mm) < 1e-9
    assert a.saturation_count == b.saturation_count


@settings(max_examples=25, deadline=None)
@given(u=st.lists(st.floats(-40.0, 40.0), min_size=3, max_size=3),
       targets=st.lists(st.floats(-1.2, 1.2), min_size=3, max_size=3),
       payload=st.floats(0.0, 5.0), friction=st.floats(0.5, 1.5),
       p=st.tuples(st.floats(-0.1, 0.2), st.floats(0.0, 0.12), st.floats(0.88, 1.0)),
       dp=st.tuples(*[st.floats(-0.1, 0.1)] * 3), off=st.floats(0.0, 1e-5))
def test_one_control_period_agrees(u, targets, payload, friction, p, dp, off):
    """One control period (10 steps of 1 ms) from a random state (slightly off the constraint
    manifold, so that the Baumgarte terms act), voltages (saturating ones included), servo
    targets, payload and friction: the states agree within 1e-9, the counters and forces too."""
    pc, pp = _both(payload_mass=payload, friction_scale=friction)
    q, v, _ = pp.robot.state_from_point(np.array(p), np.array(dp), np.zeros(3),
                                        [0.1, -0.2, 0.3], [0.2, 0.0, -0.1], np.zeros(3))
    q = q + off * np.sin(np.arange(q.size))
    for plant in (pc, pp):
        plant.reset(q, v)
        plant.step_period(np.array(u), np.array(targets), 10)
    assert (pc.event is None) == (pp.event is None)
    np.testing.assert_allclose(pc.q, pp.q, rtol=0, atol=STATE_TOL)
    np.testing.assert_allclose(pc.v, pp.v, rtol=0, atol=STATE_TOL)
    assert (pc.t, pc.steps, pc.saturation_count) == (pp.t, pp.steps, pp.saturation_count)
    np.testing.assert_allclose(pc.last_forces, pp.last_forces, rtol=0, atol=1e-6)
    np.testing.assert_allclose(pc.last_servo_torques, pp.last_servo_torques, rtol=0, atol=1e-9)


def _run_until_event(plant: Plant, u, n=2000):
    for _ in range(n):
        if plant.step(u) is not None:
            return plant.event
    return None


def test_end_stop_event_is_identical():
    """Full voltage on leg 1 drives it to its extended end-stop: the same leg, crossing time
    (interpolated inside the step, to 1e-12 s), value and message."""
    pc, pp = _both()
    events = [_run_until_event(pl, np.array([24.0, -24.0, 0.0])) for pl in (pc, pp)]
    a, b = events
    assert a is not None and a.kind == b.kind == "end_stop"
    assert a.index == b.index
    assert abs(a.t - b.t) < 1e-12 and abs(a.value - b.value) < STATE_TOL
    assert a.message == b.message
    np.testing.assert_allclose(pc.q, pp.q, rtol=0, atol=STATE_TOL)  # the state beyond the stop


def test_constraint_event_is_identical():
    """A state 2 mm off the loops stops both plants after the first step with a "constraint"
    event at the same time and value."""
    pc, pp = _both()
    q, v, _ = pp.robot.state_from_point([0.05, 0.07, 0.9], np.zeros(3), np.zeros(3))
    q = q.copy()
    q[pp.robot.index("x_M")] += 2e-3
    evs = []
    for plant in (pc, pp):
        plant.reset(q, v)
        evs.append(plant.step(np.zeros(3)))
    a, b = evs
    assert a.kind == b.kind == "constraint" and a.t == b.t == 1e-3
    assert abs(a.value - b.value) < 1e-12 and a.message == b.message


def test_an_overflowing_state_stops_both_plants_at_once():
    """An absurd rate (1e200 m/s) overflows within the first step: both plants stop there,
    their state not updated. The Python plant reports the overflow as "non_finite"; the compiled
    one may find it first in a mass-matrix pivot of the RK4 stage (l = 1e197 m) and report
    "singular" (docs/compiled_plant.md, "Events")."""
    pc, pp = _both()
    q, v, _ = pp.robot.state_from_point([0.05, 0.07, 0.9], np.zeros(3), np.zeros(3))
    v = v.copy()
    v[pp.robot.index("l1")] = 1e200
    for plant in (pc, pp):
        plant.reset(q, v)
        event = plant.step(np.zeros(3))
        assert event is not None and event.kind in ("non_finite", "singular"), event
        assert event.t <= 1e-3
        np.testing.assert_array_equal(plant.q, q)


def test_stopped_compiled_plant_refuses_to_step():
    pc, _ = _both()
    _run_until_event(pc, np.array([24.0, -24.0, 0.0]))
    with pytest.raises(tripod.TripodError, match="call reset"):
        pc.step(np.zeros(3))


@pytest.mark.parametrize("bad, error", [
    (np.array([np.nan, 0.0, 0.0]), tripod.NonFiniteInputError),
    (np.array([np.inf, 0.0, 0.0]), tripod.NonFiniteInputError),
    (np.zeros(4), ValueError),
])
def test_bad_voltages_are_refused_by_the_compiled_plant(bad, error):
    pc, _ = _both()
    with pytest.raises(error, match="voltages"):
        pc.step_period(bad, None, 10)
    assert pc.steps == 0


def test_bad_servo_target_and_substeps_are_refused():
    pc, _ = _both()
    with pytest.raises(tripod.JointLimitError, match="servo target alpha"):
        pc.step_period(np.zeros(3), np.array([0.0, math.pi, 0.0]), 10)
    with pytest.raises(tripod.ParameterError, match="n_substeps"):
        pc.step_period(np.zeros(3), None, 0)


def test_compiled_run_episode_matches_the_documented_nominal_error():
    """The benchmark's nominal figure, 0.00308 mm RMS of E (docs/tracking.md), on the compiled
    plant: equal to the Python plant's to 1e-9 mm."""
    move = PackagingParabola.from_params()
    errs = [run_episode(Plant(backend=b), bm.make_controller("compensating-full"), move).rms_error_mm
            for b in ("compiled", "python")]
    assert abs(errs[0] - errs[1]) < 1e-9
    assert round(errs[0], 5) == 0.00308
