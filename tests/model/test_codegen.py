"""Tests of :mod:`tripod.model.codegen`: the committed C is what the generator writes, and the
generated functions are the Python plant's physics (Pinocchio as the oracle)."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

from tripod.closed_chain.symbolic import SymbolicTree
from tripod.model import codegen
from tripod.model import compiled as cm
from tripod.sim import Plant


def test_committed_sources_are_regenerated_identically():
    """``python -m tripod.model.codegen --check``: regenerating tripod_gen.c and tripod_layout.h
    from the Pinocchio models gives the committed files byte for byte."""
    for path, text in codegen.generate().items():
        assert path.read_text() == text, f"{path} is stale: run python -m tripod.model.codegen"


@pytest.fixture(scope="module")
def functions():
    polar, full = cm.reference_chains()
    lay = cm.layout()
    return (codegen.plant_accel_function(polar.model, lay),
            codegen.residual_function(full.model, lay))


def _random_state(robot, rng, off=1e-5):
    p = np.array([0.05, 0.07, 0.95]) + rng.normal(0.0, 0.04, 3)
    q, v, _ = robot.state_from_point(p, rng.normal(0.0, 0.1, 3), np.zeros(3),
                                     rng.normal(0.0, 0.4, 3), rng.normal(0.0, 0.5, 3), np.zeros(3))
    return q + rng.normal(0.0, off, q.size), v


def test_accelerations_equal_pinocchio_constraint_dynamics(functions):
    """At random states slightly off the manifold (Baumgarte terms active), random voltages
    (saturating ones included), servo targets, a 4.1 kg payload and 1.3x friction: the generated
    accelerations equal those of pin.constraintDynamics on the polar tree, as the Python plant
    calls it, to 1e-10 m/s^2 on values up to ~1e2 (measured ~1e-12); the efforts exactly (the
    same closed forms)."""
    accel, _ = functions
    plant = Plant(payload_mass=4.1, friction_scale=1.3, backend="python")
    row = cm.plant_inputs(plant.robot, plant.servo, plant.baumgarte, 1e-3)
    rng = np.random.default_rng(0)
    for _ in range(20):
        q, v = _random_state(plant.robot, rng)
        u, targets = rng.uniform(-30.0, 30.0, 3), rng.uniform(-1.0, 1.0, 3)
        plant.servo_targets = targets
        F = plant.rod_forces(u, v)
        T = plant.servo.torque(targets, q[plant.robot.servo_index], v[plant.robot.servo_index])
        a_ref = plant.forward_dynamics(q, v, np.concatenate([F, T]))
        a, eff, pivot = accel(q, v, u, targets, row.p_tree, row.p_loops, row.p_plant)
        np.testing.assert_allclose(np.array(a).ravel(), a_ref, rtol=0, atol=1e-10)
        np.testing.assert_allclose(np.array(eff).ravel(), np.concatenate([F, T]), rtol=0,
                                   atol=1e-12)
        assert float(pivot) > 0.0


def test_mass_matrix_and_bias_of_the_generated_tree_equal_pinocchio():
    """The polar tree's M (crba) and b (rnea at a = 0) from the symbolic RNEA the generator uses,
    at random states: 1e-12."""
    model = cm.reference_chains()[0].model
    tree = SymbolicTree(model)
    n = model.nq
    q, v, a = (ca.SX.sym(s, n) for s in "qva")
    p = ca.SX.sym("p", tree.n_params)
    f = ca.Function("f", [q, v, p], [ca.jacobian(tree.rnea(q, v, a, p), a),
                                     tree.rnea(q, v, ca.DM.zeros(n), p)])
    pv = tree.topology.parameter_vector(model)
    data = model.createData()
    rng = np.random.default_rng(1)
    for _ in range(10):
        qq, vv = rng.normal(size=n), rng.normal(size=n)
        M, b = f(qq, vv, pv)
        Mp = pin.crba(model, data, qq)
        np.testing.assert_allclose(np.array(M), np.triu(Mp) + np.triu(Mp, 1).T, atol=1e-12)
        np.testing.assert_allclose(np.array(b).ravel(), pin.rnea(model, data, qq, vv, np.zeros(n)),
                                   atol=1e-12)


def test_residual_equals_the_closure_rows(functions):
    """The generated residual is the full model's ConstraintRows (m, and rad for f10)."""
    _, residual = functions
    plant = Plant(backend="python")
    row = cm.plant_inputs(plant.robot, plant.servo, plant.baumgarte, 1e-3)
    rng = np.random.default_rng(2)
    data = plant.robot.model.createData()
    for _ in range(10):
        q, _ = _random_state(plant.robot, rng, off=1e-3)
        np.testing.assert_allclose(np.array(residual(q, row.p_tree_full, row.p_loops_full)).ravel(),
                                   plant.robot.rows.residual(q, data), rtol=0, atol=1e-14)
