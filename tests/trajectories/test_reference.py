"""Tests of :mod:`tripod.trajectories.reference`: the programmed lengths, rates and E of a motion
(reference_samples) and the workspace check of a whole motion (check_trajectory)."""

from __future__ import annotations

import numpy as np
import pytest

import tripod
from tripod.exceptions import JointLimitError, StrokeError, WorkspaceError
from tripod.model import kinematics as kin
from tripod.parameters import Parameters
from tripod.trajectories import GripperReorientation, Line, PackagingParabola
from tripod.trajectories.reference import ReferenceSamples, check_trajectory, reference_samples

REORIENTATION = dict(point=(0.0347, 0.0696, 0.95), gripper_start=(0, 0, 0),
                     gripper_end=(0.4, -0.3, 0.8), duration=1.5)


def test_reference_samples_match_kinematics():
    """Programmed lengths and rates equal leg_state; E equals the model's E of the same state."""
    params = Parameters()
    robot = tripod.Tripod("full")
    for traj in (PackagingParabola.from_params(params),
                 GripperReorientation(point=(0.0347, 0.0696, 0.95), gripper_start=(0, 0, 0),
                                      gripper_end=(0.4, -0.3, 0.8), duration=1.5)):
        t = np.linspace(0.0, traj.duration, 7)
        ref = reference_samples(params, traj, t)
        for k, tk in enumerate(t):
            s = traj.sample(float(tk))
            ls = kin.leg_state(params, s.p, s.dp, s.ddp)
            np.testing.assert_allclose(ref.l[k], ls.l, atol=1e-14)
            np.testing.assert_allclose(ref.dl[k], ls.dl, atol=1e-14)
            np.testing.assert_allclose(ref.ddl[k], ls.ddl, atol=1e-13)
            kw = {} if s.gripper is None else {"gripper": s.gripper}
            q = robot.state_from_point(s.p, s.dp, s.ddp, **kw)[0]
            np.testing.assert_allclose(ref.p_E[k], robot.point_E(q), atol=1e-13)




def _reference_0_1(params, trajectory, t):
    """The tripod 0.1 formulas of reference_samples, written out: l, dl, ddl, gamma and its rates
    re-derived from M (the code the vectorised kinematics replaced)."""
    p, dp, ddp = trajectory.sample_many(t)
    d = p[:, None, :] - kin.base_points(params)[None, :, :]
    l = np.linalg.norm(d, axis=2)
    u = d / l[:, :, None]
    dl = np.einsum("nij,nj->ni", u, dp)
    ddl = np.einsum("nij,nj->ni", u, ddp) + (np.einsum("nj,nj->n", dp, dp)[:, None] - dl**2) / l
    x, z, dx, dz, ddx, ddz = p[:, 0], p[:, 2], dp[:, 0], dp[:, 2], ddp[:, 0], ddp[:, 2]
    gam = np.arctan2(x, z)
    r2 = x * x + z * z
    num = z * dx - x * dz
    ddgam = (z * ddx - x * ddz) / r2 - 2.0 * num * (x * dx + z * dz) / r2**2
    return l, dl, ddl, gam, num / r2, ddgam


@pytest.mark.parametrize("make", [lambda: PackagingParabola.from_params(Parameters()),
                                  lambda: Line.vertical(start=(0.0, 0.05, 0.9), dz=0.15,
                                                        duration=2.0, gripper=(0.1, 0.2, 0.3))])
def test_reference_samples_are_the_0_1_numbers(make):
    """The table built on the vectorised kinematics is, bit for bit, the one of the 0.1 formulas;
    a world-orientation move programmes psi = -gamma with gamma's rates."""
    params = Parameters()
    traj = make()
    t = traj.times(301)
    ref = reference_samples(params, traj, t)
    l, dl, ddl, gam, dgam, ddgam = _reference_0_1(params, traj, t)
    for got, want in ((ref.l, l), (ref.dl, dl), (ref.ddl, ddl)):
        np.testing.assert_array_equal(got, want)
    if traj.gripper_many(t) is None:
        np.testing.assert_array_equal(ref.gripper[:, 0], -gam)
        np.testing.assert_array_equal(ref.dgripper[:, 0], -dgam)
        np.testing.assert_array_equal(ref.ddgripper[:, 0], -ddgam)
        assert np.all(ref.gripper[:, 1:] == 0.0)
    else:
        np.testing.assert_array_equal(ref.gripper, np.tile([0.1, 0.2, 0.3], (t.size, 1)))
    np.testing.assert_array_equal(ref.p_E, ref.p + params.l_E * kin.gripper_axis(
        gam + ref.gripper[:, 0], ref.gripper[:, 1]))


def test_reference_sample_at_k_is_one_row():
    """ReferenceSamples.at(k) is the k-th row of every field, as a one-row table."""
    traj = PackagingParabola.from_params()
    ref = reference_samples(Parameters(), traj, traj.times(11))
    row = ref.at(4)
    assert isinstance(row, ReferenceSamples)
    for field in ReferenceSamples.__dataclass_fields__:
        np.testing.assert_array_equal(getattr(row, field), getattr(ref, field)[4:5])


def test_check_trajectory_names_the_leg_the_time_and_the_motion():
    """A drop beyond the stroke: StrokeError with the leg, its margin (that of check_point at
    the first bad sample), the time, M and the trajectory in the message."""
    params = Parameters()
    deep = Line.vertical(start=(0.0, 0.05, 1.0), dz=0.3, duration=1.0)
    with pytest.raises(StrokeError) as info:
        check_trajectory(params, deep)
    err = info.value
    assert err.leg == 2 and str(err).startswith("leg 2: length")
    assert f"(trajectory {deep!r} at t = 0.519 s, M = [0.     0.05   1.1614] m)" in str(err)
    with pytest.raises(StrokeError) as direct:
        kin.check_point(params, deep.sample(0.519).p)
    assert err.margin == direct.value.margin
    assert str(err).startswith(str(direct.value))
    with pytest.raises(WorkspaceError, match="t = 0.519 s"):  # the same through the table
        reference_samples(params, deep, deep.times(1001))


def test_check_trajectory_refuses_cardan_and_servo_ranges_and_passes_good_motions():
    """The Cardan limit and the servo range are checked at every sample; a motion inside every
    range passes (returns None)."""
    params = Parameters()
    move = PackagingParabola.from_params(params)
    assert check_trajectory(params, move) is None
    with pytest.raises(JointLimitError, match=r"Cardan angle phi_1 .* at t = 0 s"):
        check_trajectory(params.replace(cardan_limit=np.radians(10.0)), move)
    far = GripperReorientation(**{**REORIENTATION, "gripper_end": (0.4, -0.3, 3.0)})
    with pytest.raises(JointLimitError, match=r"gripper angle beta .* at t = 0.768 s"):
        check_trajectory(params, far)
