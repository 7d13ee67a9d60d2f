"""Tests of the MJCF export (:mod:`tripod.model.mjcf`, ``tripod export-mjcf``).

The file is loaded by MuJoCo (the ``[mujoco]`` extra; the tests that need it skip with the reason
when it is missing) and compared with the Pinocchio model it is written from: the tree, masses,
inertias, ranges, damping, the closures' sites, the actuators' laws, and the mass matrix and bias
forces at a state of the packaging move. The refusals of bad options need no MuJoCo.
"""

from __future__ import annotations

import io
from contextlib import redirect_stderr, redirect_stdout

import numpy as np
import pinocchio as pin
import pytest

from tripod import cli
from tripod.exceptions import ParameterError
from tripod.model.compiled import polar_chain
from tripod.model.mjcf import (
    BOUND_INERTIA,
    BOUND_MASS,
    ROD_JOINTS,
    SERVO_JOINTS,
    initial_state,
    mjcf_text,
)
from tripod.model.robot import Tripod
from tripod.model.servo import ServoModel
from tripod.parameters import Parameters
from tripod.sim import plant_parameters

P = Parameters()


@pytest.fixture(scope="module")
def mujoco():
    return pytest.importorskip("mujoco", reason="MuJoCo is not installed (the [mujoco] extra)")


def _export(tmp_path, *args: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        try:
            code = cli.main(["export-mjcf", "--out", str(tmp_path / "tripod.xml"), *args])
        except SystemExit as exc:  # argparse's own refusals
            code = exc.code
    return code, out.getvalue(), err.getvalue()


def _state(robot: Tripod, t: float = 1.1):
    """A state of the packaging move (moving: v != 0), as full (q, v) and polar (qpos, qvel)."""
    from tripod.trajectories import PackagingParabola  # noqa: PLC0415

    move = PackagingParabola.from_params(robot.params)
    s = move.sample(t)
    q, v, _ = robot.state_from_point(s.p, s.dp, s.ddp)
    return q, v, *initial_state(robot, q, v)


def test_export_writes_a_file_mujoco_loads_with_the_pinocchio_tree(mujoco, tmp_path):
    code, out, err = _export(tmp_path, "--payload-mass", "3.5", "--friction-scale", "1.3")
    assert code == 0, err
    path = tmp_path / "tripod.xml"
    assert out.strip() == str(path)
    m = mujoco.MjModel.from_xml_path(str(path))
    pm = polar_chain(plant_parameters(P, payload_mass=3.5, friction_scale=1.3)).model
    assert m.njnt == pm.njoints - 1 == m.nv == pm.nv == 15
    assert (m.nu, m.neq) == (6, 3)
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4 and m.opt.timestep == 1e-3
    np.testing.assert_array_equal(m.opt.gravity, [0.0, 0.0, P.g])   # z down (conventions 1)
    for j in range(1, pm.njoints):
        jm = m.joint(pm.names[j])
        body = m.body(int(jm.bodyid[0]))
        # the same parent: the MJCF body of joint j hangs under the body of Pinocchio's parent
        parent = int(pm.parents[j])
        want_parent = 0 if parent == 0 else int(m.joint(pm.names[parent]).bodyid[0])
        assert int(body.parentid[0]) == want_parent, pm.names[j]
        np.testing.assert_array_equal(body.pos, pm.jointPlacements[j].translation)
        Y = pm.inertias[j]
        if Y.mass > 0.0:
            # written with 17 significant digits: equal to round-off of the text round trip
            assert body.mass[0] == pytest.approx(Y.mass, rel=1e-15)
            np.testing.assert_allclose(body.ipos, Y.lever, rtol=0, atol=1e-15)
            # MuJoCo stores the principal axes (iquat) and moments; rebuild the full tensor.
            # The eigen-decomposition costs a few ulps of the largest moment (~1e-16 kg m^2).
            R = np.zeros(9)
            mujoco.mju_quat2Mat(R, body.iquat)
            R = R.reshape(3, 3)
            np.testing.assert_allclose(R @ np.diag(body.inertia) @ R.T, Y.inertia, rtol=0,
                                       atol=1e-12 * max(1.0, np.abs(Y.inertia).max()))
        else:  # massless in Pinocchio: MuJoCo's compiler bound, nothing more
            assert 0.0 < body.mass[0] <= BOUND_MASS
            assert np.all(body.inertia <= BOUND_INERTIA)
        iq = pm.idx_qs[j]
        assert bool(jm.limited[0])
        np.testing.assert_array_equal(jm.range, [pm.lowerPositionLimit[iq],
                                                 pm.upperPositionLimit[iq]])
        want_damping = 1.3 * P.xi if pm.names[j] in ROD_JOINTS else 0.0
        assert m.dof_damping[int(jm.dofadr[0])] == pytest.approx(want_damping, rel=1e-15)
    # the payload's mass is in gripper_link7, as in Pinocchio (the 3.5 kg of the option)
    total = sum(pm.inertias[j].mass for j in range(1, pm.njoints))
    assert m.body_mass.sum() == pytest.approx(total, abs=15 * BOUND_MASS)
    assert total == pytest.approx(sum(polar_chain(P).model.inertias[j].mass
                                      for j in range(1, pm.njoints)) + 1.5, rel=1e-14)


def test_mass_matrix_and_bias_forces_equal_pinocchio(mujoco):
    """MuJoCo's M(q) and bias c(q, v) (Coriolis, centrifugal, gravity; the damping is a passive
    force, not in it) at a moving state of the move equal Pinocchio's on the polar tree:
    kinematics, inertias and centres of mass all enter. The bound: the boundmass bodies (1e-9 kg,
    1e-12 kg m^2) at levers up to ~1.5 m add at most ~3e-9 to an entry (measured 2.0e-9) and
    ~3e-8 N to a gravity term (measured 2.8e-9); round-off alone is ~1e-14."""
    robot = Tripod("full")
    m = mujoco.MjModel.from_xml_string(mjcf_text())
    d = mujoco.MjData(m)
    _, _, qp, vp = _state(robot)
    d.qpos[:], d.qvel[:] = qp, vp
    mujoco.mj_forward(m, d)
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    pm = polar_chain(P).model
    pd = pm.createData()
    np.testing.assert_allclose(M, pin.crba(pm, pd, qp), rtol=0, atol=1e-8)
    np.testing.assert_allclose(d.qfrc_bias, pin.rnea(pm, pd, qp, vp, np.zeros(pm.nv)), rtol=0,
                               atol=1e-7)
    assert np.abs(M).max() > 1.0  # not a trivial comparison: the rods' 6.3 kg are in it


def test_closure_sites_coincide_on_the_manifold_and_mark_M_and_E(mujoco):
    """At a closed state (closed-form inverse kinematics) the three connect equalities' sites
    coincide (their residual is MuJoCo's efc_pos of the equalities) and the marker sites are the
    model's M and E."""
    robot = Tripod("full")
    m = mujoco.MjModel.from_xml_string(mjcf_text())
    d = mujoco.MjData(m)
    q, _, qp, _ = _state(robot)
    d.qpos[:] = qp
    mujoco.mj_forward(m, d)
    for i in (1, 2, 3):
        a, b = m.site(f"leg{i}_at_M_pred").id, m.site(f"leg{i}_at_M_succ").id
        np.testing.assert_allclose(d.site_xpos[a], d.site_xpos[b], rtol=0, atol=1e-12)
    np.testing.assert_allclose(d.site_xpos[m.site("M").id], robot.point_M(q), rtol=0, atol=1e-12)
    np.testing.assert_allclose(d.site_xpos[m.site("E").id], robot.point_E(q), rtol=0, atol=1e-12)
    eq_rows = d.efc_type[: d.nefc] == mujoco.mjtConstraint.mjCNSTR_EQUALITY
    assert eq_rows.sum() == 9
    assert np.abs(d.efc_pos[: d.nefc][eq_rows]).max() < 1e-12
    # off the manifold the equality rows see the gap: a rod 1 mm longer opens leg 1 by ~1 mm
    d.qpos[m.jnt_qposadr[m.joint("leg1_prismatic").id]] += 1e-3
    mujoco.mj_forward(m, d)
    gap = np.linalg.norm(d.site_xpos[m.site("leg1_at_M_pred").id]
                         - d.site_xpos[m.site("leg1_at_M_succ").id])
    assert gap == pytest.approx(1e-3, rel=1e-9)


def test_rod_actuators_are_the_la36_characteristic(mujoco):
    """force = r sat(u) - s dl/dt (21), with sat the ctrlrange +-u_max, applied along the rod;
    the back-EMF needs biastype affine (without it MuJoCo ignores biasprm)."""
    m = mujoco.MjModel.from_xml_string(mjcf_text())
    d = mujoco.MjData(m)
    _, _, qp, vp = _state(Tripod("full"))
    d.qpos[:], d.qvel[:] = qp, vp
    u = np.array([7.0, -30.0, 31.5])  # the last two beyond u_max = 24 V: clamped
    d.ctrl[:3] = u
    mujoco.mj_forward(m, d)
    dl = np.array([d.qvel[m.jnt_dofadr[m.joint(n).id]] for n in ROD_JOINTS])
    assert np.abs(dl).min() > 1e-3  # moving rods: the back-EMF term is tested
    want = P.r * np.clip(u, -P.u_max, P.u_max) - P.s * dl
    np.testing.assert_allclose(d.actuator_force[:3], want, rtol=1e-13, atol=1e-9)
    np.testing.assert_array_equal(m.actuator_ctrlrange[:3], [[-P.u_max, P.u_max]] * 3)


def test_position_servos_equal_the_servo_model_in_its_linear_range(mujoco):
    """The position servo: K (target - angle) - K_v rate, clamped at the stall torque, equals
    ServoModel.torque while |duty| < 1 (and its clamp at 3.5 N m beyond the current limit)."""
    robot = Tripod("full")
    servo = ServoModel.for_robot(robot)
    m = mujoco.MjModel.from_xml_string(mjcf_text(servos="position", servo=servo))
    d = mujoco.MjData(m)
    _, _, qp, vp = _state(robot)
    sq = [m.jnt_qposadr[m.joint(n).id] for n in SERVO_JOINTS]
    sv = [m.jnt_dofadr[m.joint(n).id] for n in SERVO_JOINTS]
    vp = vp.copy()
    vp[sv] = [0.05, -0.02, 0.1]
    d.qpos[:], d.qvel[:] = qp, vp
    angle, rate = qp[sq], vp[sv]
    target = angle + servo.band * np.array([0.3, -0.5, 0.2])  # inside the linear range
    d.ctrl[3:] = target
    mujoco.mj_forward(m, d)
    np.testing.assert_allclose(d.actuator_force[3:], servo.torque(target, angle, rate),
                               rtol=1e-12, atol=1e-12)
    d.ctrl[3:] = angle + np.array([0.5, -0.5, 0.5])  # far: the current limit
    mujoco.mj_forward(m, d)
    np.testing.assert_allclose(np.abs(d.actuator_force[3:]), servo.stall_torque, rtol=1e-15)


@pytest.mark.parametrize(("argv", "name"), [
    (["--payload-mass", "-1"], "payload_mass"),
    (["--payload-mass", "nan"], "payload_mass"),
    (["--payload-mass", "2000"], "m_w"),
    (["--friction-scale", "-0.5"], "friction_scale"),
    (["--solref", "0.001", "1"], "solref"),   # below 2 timesteps: MuJoCo would clamp it
    (["--solref", "0.02", "0"], "solref"),
    (["--solimp", "0.9", "1.5", "0.001"], "solimp"),
    (["--timestep", "0"], "timestep"),
    (["--timestep", "inf"], "timestep"),
])
def test_bad_arguments_exit_2_naming_the_parameter(tmp_path, argv, name):
    code, out, err = _export(tmp_path, *argv)
    assert code == 2
    assert name in err and "ParameterError" in err
    assert not (tmp_path / "tripod.xml").exists()  # nothing written


@pytest.mark.parametrize("argv", [["--solref", "a", "1"], ["--integrator", "Verlet"],
                                  ["--servos", "pd"], ["--solref", "0.02"]])
def test_malformed_arguments_are_refused_by_argparse_with_exit_2(tmp_path, argv):
    code, _, err = _export(tmp_path, *argv)
    assert code == 2 and "export-mjcf" in err
    assert not (tmp_path / "tripod.xml").exists()


def test_out_is_a_directory_exit_2(tmp_path):
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = cli.main(["export-mjcf", "--out", str(tmp_path)])
    assert code == 2 and "--out" in err.getvalue()


def test_library_refusals_name_the_option():
    for kwargs, name in (({"integrator": "Verlet"}, "integrator"), ({"servos": "pd"}, "servos"),
                         ({"solref": (0.02,)}, "solref"), ({"solimp": (0.9, 0.95)}, "solimp"),
                         ({"timestep": True}, "timestep")):
        with pytest.raises(ParameterError, match=name):
            mjcf_text(**kwargs)


def test_solref_is_written_to_every_closure(mujoco):
    m = mujoco.MjModel.from_xml_string(mjcf_text(solref=(0.002, 1.0)))
    np.testing.assert_array_equal(m.eq_solref, [[0.002, 1.0]] * 3)
    default = mujoco.MjModel.from_xml_string(mjcf_text())
    np.testing.assert_array_equal(default.eq_solref, [[0.02, 1.0]] * 3)  # MuJoCo's default
