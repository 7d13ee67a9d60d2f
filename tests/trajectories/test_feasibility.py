"""Tests of :mod:`tripod.trajectories.feasibility`: peaks of a motion against the ratings, on
the real model (tripod.Tripod)."""

from __future__ import annotations

import numpy as np
import pytest
from trajectory_support import CATALOGUE, NAMES, P_START, entry_of

import tripod
from tripod.exceptions import ParameterError, StrokeError, WorkspaceError
from tripod.paper import voltages
from tripod.parameters import Parameters
from tripod.trajectories import FeasibilityReport, Line, PackagingParabola, check_feasibility

FULL = tripod.Tripod(variant="full")
REDUCED = tripod.Tripod(variant="reduced")


@pytest.fixture(params=NAMES)
def entry(request):
    """(name, trajectory, expected start, expected end) for every catalogue motion."""
    return entry_of(request.param)


def _geometric_rod_speeds(params, p, dp):
    """dl_i/dt = (M - base_i) . dM / |M - base_i|, independent of the Tripod model."""
    out = []
    for b in params.base_points:
        d = p - np.asarray(b)
        out.append(np.einsum("ij,ij->i", d, dp) / np.linalg.norm(d, axis=1))
    return np.column_stack(out)


def test_every_motion_is_feasible_on_the_full_model(entry):
    """Each catalogue motion (one of each kind) stays in the workspace and within the ratings."""
    name, traj, _, _ = entry
    rep = check_feasibility(FULL, traj, samples=60)
    assert rep.ok, f"{name}\n{rep}"
    assert rep.stroke_margin > 0


def test_packaging_peak_rod_speed_is_151_mm_s():
    """Default packaging move: peak rod speed 151 mm/s (``docs/conventions.md`` section 2), the
    geometric value to 0.02 mm/s.

    Section 2 rounds to the mm/s: |peak - 151| <= 0.5 mm/s. The 200-sample peak underestimates the
    true one by at most |l'''| (dt/2)^2 / 2 with |l'''| <= 0.6 m/s^3 near the peak and
    dt = 3.2/199 s: 2e-5 m/s; the fine-grid geometric peak is the reference.
    """
    move = PackagingParabola.from_params(FULL.params)
    rep = check_feasibility(FULL, move, samples=200)
    assert isinstance(rep, FeasibilityReport)
    assert abs(rep.rod_speed.peak - 0.151) <= 0.0005
    assert rep.rod_speed.index == 3 and rep.rod_speed.rating == 0.160 and rep.rod_speed.ok
    t = move.times(20001)
    p, dp, _ = move.sample_many(t)
    ref = np.abs(_geometric_rod_speeds(FULL.params, p, dp)).max()
    assert ref == pytest.approx(0.151212, abs=1e-6)
    assert rep.rod_speed.peak <= ref + 1e-12
    assert ref - rep.rod_speed.peak <= 2e-5
    # the model's rod speeds at the samples are the geometric ones
    p, dp, _ = move.sample_many(rep.times)
    np.testing.assert_allclose(rep.length_rates, _geometric_rod_speeds(FULL.params, p, dp),
                               atol=1e-12)


def test_packaging_peak_feed_forward_voltage_is_about_22_v():
    """Default packaging move: peak |u| of (21) about 22 V (``docs/conventions.md`` section 2:
    21.91 V; here rounded, 22 +- 0.5 V), < 24 V."""
    rep = check_feasibility(FULL, PackagingParabola.from_params(), samples=200)
    assert abs(rep.voltage.peak - 22.0) <= 0.5
    assert rep.voltage.peak < FULL.params.u_max and rep.voltage.ok
    # against the paper route's (21) on the forces of an independent inverse-dynamics call
    k = int(np.argmax(np.abs(rep.voltages).max(axis=1)))
    s = PackagingParabola.from_params().sample(float(rep.times[k]))
    q, v, a = FULL.state_from_point(s.p, s.dp, s.ddp)
    u = voltages(FULL.params, FULL.inverse_dynamics(q, v, a).F, FULL.length_rates(q, v))
    np.testing.assert_allclose(rep.voltages[k], u, rtol=1e-12)
    assert rep.voltage.peak == pytest.approx(np.abs(rep.voltages).max(), rel=1e-15)
    k = int(np.argmin(np.abs(rep.times - rep.voltage.time)))
    assert abs(rep.voltages[k, rep.voltage.index - 1]) == rep.voltage.peak
    # the report's forces are the model's inverse dynamics at that sample
    move = PackagingParabola.from_params()
    s = move.sample(float(rep.times[k]))
    q, v, a = FULL.state_from_point(s.p, s.dp, s.ddp)
    np.testing.assert_allclose(rep.forces[k], FULL.inverse_dynamics(q, v, a).F, atol=1e-9)
    assert rep.force.ok and rep.servo_torque.ok and rep.servo_speed.ok and rep.ok
    assert rep.servo_torque.peak is not None and rep.servo_torques.shape == (200, 3)


def test_packaging_servo_speed_is_the_model_psi_rate():
    """For a world-orientation move the servo speed is |d psi / dt| = |d gamma / dt| of the model."""
    move = PackagingParabola.from_params()
    rep = check_feasibility(FULL, move, samples=50)
    P, V, A = move.sample_many(rep.times)
    psi_rate = [FULL.state_from_point(P[k], V[k], A[k])[1][FULL.index("psi")]
                for k in range(rep.times.size)]
    np.testing.assert_allclose(rep.servo_rates[:, 0], psi_rate, atol=1e-12)
    assert np.all(rep.servo_rates[:, 1:] == 0.0)


def test_reduced_model_report_has_no_servo_torque():
    """On the reduced model the servo torque is n/a; the actuator numbers match the full model."""
    move = PackagingParabola.from_params()
    red = check_feasibility(REDUCED, move, samples=100)
    full = check_feasibility(FULL, move, samples=100)
    assert red.variant == "reduced" and red.servo_torque.peak is None and red.servo_torque.ok
    assert red.servo_torques is None
    assert red.rod_speed.peak == pytest.approx(full.rod_speed.peak, rel=1e-12)
    # the models' forces differ by at most 0.08 N on this move (the gripper's pendulum reaction),
    # i.e. 0.08 N / r = 4e-3 V of voltage (measured 2e-3 V)
    assert red.voltage.peak == pytest.approx(full.voltage.peak, abs=0.005)
    assert "n/a" in str(red)


def test_reduced_model_refuses_a_gripper_motion():
    """Checking a moving gripper on the reduced model (which cannot represent it) is refused."""
    with pytest.raises(ParameterError, match="reduced"):
        check_feasibility(REDUCED, CATALOGUE["gripper_reorientation"][0]())


def test_path_leaving_the_stroke_raises_stroke_error():
    """A vertical drop of 0.4 m overextends leg 3: StrokeError with leg, margin and the time."""
    move = Line.vertical(start=P_START, dz=0.4, duration=2.0)
    with pytest.raises(StrokeError) as info:
        check_feasibility(FULL, move)
    err = info.value
    assert isinstance(err, WorkspaceError)
    assert err.leg in (1, 2, 3) and err.margin > 0
    assert "t = " in str(err) and "Line.vertical" in str(err)
    # the same with a retraction below l_min
    with pytest.raises(WorkspaceError):
        check_feasibility(REDUCED, Line.point_to_point(start=P_START, end=(0.0, 0.0, 0.5), duration=2.0))


def test_too_fast_move_is_reported_infeasible():
    """The packaging move in 1.5 s exceeds the LA36 speed and the 24 V limit: .ok is False."""
    move = PackagingParabola.from_params(Parameters().replace(tau=1.5))
    rep = check_feasibility(FULL, move, samples=100)
    assert not rep.rod_speed.ok and not rep.voltage.ok and not rep.ok
    assert rep.rod_speed.peak == pytest.approx(0.151212 * 3.2 / 1.5, rel=1e-3)  # speed ~ 1/tau
    assert "NOT feasible" in str(rep)


def test_report_table_lists_every_quantity():
    """str(report) is a table with the five quantities, their ratings and a verdict."""
    rep = check_feasibility(FULL, PackagingParabola.from_params(), samples=20)
    text = str(rep)
    for word in ("rod speed", "force", "voltage", "servo torque", "servo speed", "stroke margin",
                 "feasible", "leg 3", "0.16", "500", "24"):
        assert word in text, word
    assert len(rep.checks) == 5


def test_feasibility_argument_validation():
    """Bad sample counts and non-trajectories are refused."""
    with pytest.raises(ParameterError, match="'n'"):
        check_feasibility(FULL, PackagingParabola.from_params(), samples=1)
    with pytest.raises(ParameterError, match="trajectory"):
        check_feasibility(FULL, "packaging")  # type: ignore[arg-type]
