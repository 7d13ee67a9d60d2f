"""Tests of :mod:`tripod.model.polar`: the polar node tree is the same mechanism as the full model."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from sampling import points, rates

import tripod
from tripod.closed_chain.integrators import rk4_step
from tripod.model.polar import PolarForwardDynamics

angles = st.builds(lambda a, b, c: np.array([a, b, c]), *[st.floats(-1.2, 1.2)] * 3)
angle_rates = st.builds(lambda a, b, c: np.array([a, b, c]), *[st.floats(-2.0, 2.0)] * 3)
efforts = st.builds(lambda *x: np.array(x), *[st.floats(-400, 400)] * 3,
                    *[st.floats(-3.0, 3.0)] * 3)


@pytest.fixture(scope="module")
def polar(full):
    return PolarForwardDynamics(full.model, full.params, full.dynamics.actuated,
                                full.dynamics.friction)


@settings(max_examples=100, deadline=None)
@given(points, rates, angles, angle_rates, efforts)
def test_polar_tree_matches_the_kkt_route(full, polar, p, dp, g, dg, u):
    """On the constraint manifold the polar tree (pin.constraintDynamics, f10 by construction)
    and the full model's KKT route with the f10 row give the same accelerations. Both solve a
    well-conditioned 26-row system on ~1e2 m/s^2 entries: 1e-9 is ~1e4 ulp (measured 9e-13)."""
    q, v, _ = full.state_from_point(p, dp, np.zeros(3), g, dg, np.zeros(3))
    a_kkt = full.dynamics.forward(q, v, u).a  # the KKT route, not Tripod.forward_dynamics
    np.testing.assert_allclose(polar.forward(q, v, u), a_kkt, atol=1e-9)


def test_loop_forces_match_the_kkt_multipliers(full, polar):
    """The polar tree's loop forces are the KKT route's first nine multipliers (same physical
    constraint p_rod_i = p_M, same world-aligned frame and sign)."""
    q, v, _ = full.state_from_point([0.1, 0.05, 0.95], [0.05, -0.02, 0.03], np.zeros(3))
    u = np.array([-60.0, -100.0, -60.0, 0.01, 0.0, 0.0])
    lam = full.dynamics.forward(q, v, u).lambda_  # the KKT route
    polar.forward(q, v, u)
    np.testing.assert_allclose(polar.loop_forces, lam[:9], atol=1e-8)


def test_polar_needs_the_full_model(reduced):
    """The reduced model has no gripper joints to map: refused with ParameterError."""
    with pytest.raises(tripod.ParameterError, match="full model"):
        PolarForwardDynamics(reduced.model, reduced.params, reduced.dynamics.actuated,
                             reduced.dynamics.friction)


def test_polar_from_a_robot_is_deprecated_and_equal(full, polar):
    """The tripod 0.1 call PolarForwardDynamics(robot) still works, warns, and gives the same
    accelerations as the call with the model's data (the same arithmetic: bit-identical)."""
    with pytest.warns(DeprecationWarning, match="PolarForwardDynamics"):
        old = PolarForwardDynamics(full)
    q, v, _ = full.state_from_point([0.1, 0.05, 0.95], [0.05, -0.02, 0.03], np.zeros(3))
    u = np.array([-60.0, -100.0, -60.0, 0.01, 0.0, 0.0])
    np.testing.assert_array_equal(old.forward(q, v, u), polar.forward(q, v, u))


def test_baumgarte_pulls_back_gamma_and_loops(full):
    """Started 0.1 mm off the loops and 1e-4 rad off f10, 0.5 s of RK4 at 1 ms with the
    stabilised polar dynamics (Kp, Kd) = (400, 40) shrinks both errors by more than 100x
    (critically damped at 20 rad/s: e(t) = e0 (1 + w t) e^{-w t} ~ 5e-4 e0 at 0.5 s)."""
    robot = tripod.Tripod("full", xi=0.0, g=0.0)
    fd = PolarForwardDynamics(robot.model, robot.params, robot.dynamics.actuated,
                              robot.dynamics.friction, baumgarte=(400.0, 40.0))
    q, v, _ = robot.state_from_point([0.1, 0.05, 0.95], np.zeros(3), np.zeros(3))
    q = q.copy()
    q[robot.index("gamma")] += 1e-4
    q[robot.index("delta1")] += 1e-4
    e0 = np.abs(robot.constraint_residual(q))
    u = np.zeros(6)
    for _ in range(500):
        q, v = rk4_step(robot.model, lambda q, v: fd.forward(q, v, u), q, v, 1e-3)
    e1 = np.abs(robot.constraint_residual(q))
    assert e1[9] < e0[9] / 100
    assert e1[:3].max() < e0[:3].max() / 100
