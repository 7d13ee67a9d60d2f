"""Tests of :mod:`tripod.closed_chain.rows`: the one implementation of the closure rows.

The tripod's rows (spherical loops and the azimuth coupling) are checked through the model in
``tests/closed_chain/test_dynamics.py`` and ``tests/closed_chain/test_chain.py``. Here:

1. a ``fixed`` (6-row) loop, which the tripod does not use, on a small spatial mechanism: a body
   on three revolutes held at its tip by a six-joint chain; its residual, Jacobian and drift
   against finite differences, and the KKT route on these rows against Pinocchio's own
   ``CONTACT_6D`` solution (``pin.constraintDynamics``), an independent route;
2. the rows rebuilt on a model derived from the chain (the reduced tripod), and the refusals;
3. the deprecated ``ConstraintRowSpec`` gives the same rows.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import tripod
from tripod.closed_chain import ConstrainedDynamics, load_urdf
from tripod.closed_chain.rows import ConstraintRowSpec
from tripod.exceptions import LoopSpecificationError, ParameterError


def _link(name: str, com: str = "0 0 0") -> str:
    return (f'<link name="{name}"><inertial><origin xyz="{com}"/><mass value="0.5"/>'
            '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.012" iyz="0" izz="0.008"/>'
            '</inertial></link>')


def _joint(name: str, kind: str, parent: str, child: str, axis: str, xyz: str = "0 0 0") -> str:
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{xyz}"/><axis xyz="{axis}"/>'
            '<limit lower="-10" upper="10" effort="1" velocity="1"/></joint>')


#: Body A on revolutes x, y, z at the origin, its tip 0.5 m below; chain B: sliders x, y, z then
#: revolutes x, y, z; a fixed loop welds B's last link to A's tip. 9 joints, 6 rows, 3 DoF.
WELD_URDF = "".join([
    '<robot name="weld">', '<link name="base"/>',
    _link("a1"), _link("a2"), _link("a3", "0 0 -0.25"),
    _joint("ax", "revolute", "base", "a1", "1 0 0"),
    _joint("ay", "revolute", "a1", "a2", "0 1 0"),
    _joint("az", "revolute", "a2", "a3", "0 0 1"),
    *(_link(f"b{k}") for k in range(1, 7)),
    _joint("bx", "prismatic", "base", "b1", "1 0 0"),
    _joint("by", "prismatic", "b1", "b2", "0 1 0"),
    _joint("bz", "prismatic", "b2", "b3", "0 0 1"),
    _joint("brx", "revolute", "b3", "b4", "1 0 0"),
    _joint("bry", "revolute", "b4", "b5", "0 1 0"),
    _joint("brz", "revolute", "b5", "b6", "0 0 1"),
    '<loop name="weld" type="fixed">',
    '<predecessor link="a3"><origin xyz="0 0 -0.5"/></predecessor>',
    '<successor link="b6"/></loop>',
    '</robot>',
])


@pytest.fixture(scope="module")
def weld():
    return load_urdf(WELD_URDF, from_string=True)


def _closed_state(chain, angles, rates):
    """A closed (q, v): B's angles equal A's (the same rotation sequence), B's sliders at A's tip;
    B's rates equal A's rates, its slider rates the tip's velocity."""
    model = chain.model
    q = np.zeros(model.nq)
    q[:3] = angles
    q[6:9] = angles
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    fid = chain.loop_frames[0][0]
    q[3:6] = data.oMf[fid].translation
    v = np.zeros(model.nv)
    v[:3] = rates
    v[6:9] = rates
    pin.computeJointJacobians(model, data, q)
    v[3:6] = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[:3] @ v
    return q, v


def test_weld_rows_vanish_on_a_closed_state(weld):
    """A constructed closed state has phi = 0 (6 rows) and J v = 0 (to round-off)."""
    rows = weld.rows
    q, v = _closed_state(weld, [0.3, -0.2, 0.5], [0.4, 0.1, -0.7])
    data = rows.model.createData()
    assert rows.dim == 6
    assert np.abs(rows.residual(q, data)).max() < 1e-15
    J, _ = rows.jacobian(q, data)
    assert np.abs(J @ v).max() < 1e-14


def test_weld_jacobian_is_the_rate_of_the_residual(weld):
    """On the closed manifold, d phi/dt = J v for any v (also off the tangent space): the
    translation rows everywhere, the orientation rows where R_pred^T R_succ = I. Central
    differences with h = 1e-6: truncation ~h^2 |phi'''| ~1e-12, round-off ~1e-16/h = 1e-10."""
    rows = weld.rows
    q, _ = _closed_state(weld, [0.2, 0.4, -0.3], [0.0, 0.0, 0.0])
    rng = np.random.default_rng(1)
    data = rows.model.createData()
    for _ in range(5):
        v = rng.normal(size=rows.model.nv)
        h = 1e-6
        fd = (rows.residual(pin.integrate(rows.model, q, h * v), data)
              - rows.residual(pin.integrate(rows.model, q, -h * v), data)) / (2 * h)
        J, _ = rows.jacobian(q, data)
        np.testing.assert_allclose(fd, J @ v, atol=1e-8)


def test_weld_drift_is_the_rate_of_jv(weld):
    """gamma = d(J v)/dt at a = 0, at arbitrary (q, v): central differences of J along v."""
    rows = weld.rows
    rng = np.random.default_rng(2)
    data = rows.model.createData()
    for _ in range(5):
        q = rng.uniform(-1.0, 1.0, rows.model.nq)
        v = rng.normal(size=rows.model.nv)
        h = 1e-6
        Jp = rows.jacobian(pin.integrate(rows.model, q, h * v), data)[0].copy()
        Jm = rows.jacobian(pin.integrate(rows.model, q, -h * v), data)[0].copy()
        _, gamma = rows.jacobian(q, data, v, drift=True)
        np.testing.assert_allclose(gamma, (Jp - Jm) @ v / (2 * h), atol=1e-7)


def test_weld_kkt_matches_pinocchio_contact_6d(weld):
    """Forward dynamics on the 6-row weld: the KKT route on these rows equals
    ``pin.constraintDynamics`` with Pinocchio's own CONTACT_6D model (LOCAL_WORLD_ALIGNED), two
    independent constraint formulations; 1e-9 on accelerations of ~4 m/s^2 (measured 2e-14)."""
    model = weld.model
    model.gravity.linear = np.array([0.0, 0.0, -9.81])
    dyn = ConstrainedDynamics.from_chain(weld, actuated=[0, 1, 2])
    cms = weld.constraint_models(pin.LOCAL_WORLD_ALIGNED)
    cds = weld.constraint_datas(cms)
    data = model.createData()
    pin.initConstraintDynamics(model, data, cms, cds)
    prox = pin.ProximalSettings(1e-14, 1e-12, 10)
    for angles, rates, u in (([0.3, -0.2, 0.5], [0.4, 0.1, -0.7], [0.2, -0.1, 0.05]),
                             ([-0.6, 0.3, 1.1], [-1.0, 0.5, 0.2], [0.0, 0.3, -0.2])):
        q, v = _closed_state(weld, angles, rates)
        a_kkt = dyn.forward(q, v, np.array(u)).a
        tau = dyn.S.T @ np.array(u)
        a_pin = pin.constraintDynamics(model, data, q, v, tau, cms, cds, prox)
        np.testing.assert_allclose(a_kkt, a_pin, atol=1e-9)
        assert np.abs(a_kkt).max() > 0.1  # a real motion, not a trivial zero


def test_rows_rebuilt_on_the_reduced_model():
    """The reduced tripod's rows are the chain's loops on the reduced model, without f10."""
    robot = tripod.Tripod("reduced")
    rows = robot.chain.rows_on(robot.model, couplings=False)
    assert (rows.dim, rows.n_loop_rows, len(rows.couplings)) == (9, 9, 0)
    q = robot.inverse_kinematics([0.05, 0.07, 0.9])
    assert np.abs(rows.residual(q, robot.model.createData())).max() < 1e-12
    with pytest.raises(LoopSpecificationError, match="no joint 'node_gamma'"):
        robot.chain.rows_on(robot.model)


def test_rows_refuse_a_model_without_the_loop_frames(weld):
    """A model not derived from the chain (no loop frames) is refused, naming the frame."""
    bare = pin.buildModelFromXML(WELD_URDF)
    with pytest.raises(LoopSpecificationError, match="weld__predecessor"):
        weld.rows_on(bare)


def test_dynamics_refuses_rows_of_another_model(weld):
    """ConstrainedDynamics needs the rows built on its own model."""
    other = load_urdf(WELD_URDF, from_string=True)
    with pytest.raises(ParameterError, match="same model"):
        ConstrainedDynamics(other.model, weld.rows, [0, 1, 2], np.zeros(9))


def test_constraint_row_spec_is_deprecated_and_equivalent(full):
    """The tripod 0.1 ConstraintRowSpec warns and gives the same rows as the chain's."""
    model = full.model
    fid = model.getFrameId
    with pytest.warns(DeprecationWarning, match="ConstraintRowSpec"):
        spec = ConstraintRowSpec(
            tuple((fid(f"{lp.name}__predecessor"), fid(f"{lp.name}__successor"))
                  for lp in full.chain.loops),
            tuple((int(model.idx_qs[model.getJointId(c.joint)]), fid(f"{c.name}__point"),
                   c.axis, c.reference) for c in full.chain.couplings))
    old = ConstrainedDynamics(model, spec, full.dynamics.actuated, full.dynamics.friction)
    q, v, _ = full.state_from_point([0.1, 0.05, 0.95], [0.05, -0.02, 0.03], np.zeros(3))
    u = np.array([-60.0, -100.0, -60.0, 0.01, 0.0, 0.0])
    assert spec.dim == old.nc == 10
    np.testing.assert_array_equal(old.forward(q, v, u).a, full.dynamics.forward(q, v, u).a)
