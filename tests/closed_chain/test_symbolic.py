"""Tests of :mod:`tripod.closed_chain.symbolic`: the symbolic tree algorithms against Pinocchio.

The generated plant is only as right as these expressions, so they are compared with Pinocchio's
own ``rnea`` and ``crba`` (the oracle) at random states, on the tripod's two trees and on the
four-bar, with random inertias too (so that no structural zero hides a wrong term). Both sides
are double precision on O(1-10) numbers: 1e-12 absolute is ~1e3 eps (measured ~1e-14).
"""

from __future__ import annotations

from pathlib import Path

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

from tripod.closed_chain import load_urdf
from tripod.closed_chain.symbolic import SymbolicTree
from tripod.exceptions import ParameterError
from tripod.model.urdf_gen import generate_urdf
from tripod.parameters import Parameters

FOURBAR = Path(__file__).resolve().parents[1] / "data" / "fourbar.urdf"


def _models():
    p = Parameters()
    yield load_urdf(generate_urdf(p, node_chain="polar"), from_string=True,
                    gravity=(0.0, 0.0, p.g)).model
    yield load_urdf(generate_urdf(p), from_string=True, gravity=(0.0, 0.0, p.g)).model
    yield load_urdf(FOURBAR).model


def _randomise_inertias(model: pin.Model, rng) -> pin.Model:
    m = model.copy()
    for j in range(1, m.njoints):
        A = rng.normal(size=(3, 3))
        m.inertias[j] = pin.Inertia(rng.uniform(0.1, 5.0), rng.normal(size=3),
                                    A @ A.T + 0.1 * np.eye(3))
    m.gravity.linear = rng.normal(size=3)
    return m


@pytest.mark.parametrize("which", [0, 1, 2])
def test_rnea_and_mass_matrix_equal_pinocchio(which):
    rng = np.random.default_rng(which)
    base = list(_models())[which]
    for model in (base, _randomise_inertias(base, rng)):
        tree = SymbolicTree(model)
        n = model.nq
        q, v, a = (ca.SX.sym(s, n) for s in "qva")
        p = ca.SX.sym("p", tree.n_params)
        tau = ca.Function("tau", [q, v, a, p], [tree.rnea(q, v, a, p)])
        M = ca.Function("M", [q, p], [ca.jacobian(tree.rnea(q, ca.DM.zeros(n), a, p), a)])
        pv = tree.topology.parameter_vector(model)
        data = model.createData()
        for _ in range(10):
            qq, vv, aa = rng.normal(size=n), rng.normal(size=n), rng.normal(size=n)
            np.testing.assert_allclose(np.array(tau(qq, vv, aa, pv)).ravel(),
                                       pin.rnea(model, data, qq, vv, aa), rtol=0, atol=1e-12)
            Mp = pin.crba(model, data, qq)
            Mp = np.triu(Mp) + np.triu(Mp, 1).T
            np.testing.assert_allclose(np.array(M(qq, pv)), Mp, rtol=0, atol=1e-12)


def test_frame_positions_equal_pinocchio():
    """A point fixed in each joint frame, against oMi of Pinocchio's forward kinematics."""
    model = next(_models())
    tree = SymbolicTree(model)
    q, p = ca.SX.sym("q", model.nq), ca.SX.sym("p", tree.n_params)
    off = np.array([0.1, -0.2, 0.3])
    f = ca.Function("f", [q, p], [ca.horzcat(*[tree.frame_position(q, p, j, off)
                                               for j in range(1, model.njoints)])])
    data = model.createData()
    rng = np.random.default_rng(7)
    pv = tree.topology.parameter_vector(model)
    for _ in range(5):
        qq = rng.normal(size=model.nq)
        pin.forwardKinematics(model, data, qq)
        expected = np.column_stack([data.oMi[j].act(off) for j in range(1, model.njoints)])
        np.testing.assert_allclose(np.array(f(qq, pv)), expected, rtol=0, atol=1e-13)


def test_unsupported_joints_are_refused():
    free = pin.buildModelFromXML('<robot name="b"><link name="base"/></robot>',
                                 pin.JointModelFreeFlyer())
    with pytest.raises(ParameterError, match="JointModelFreeFlyer"):
        SymbolicTree(free)
