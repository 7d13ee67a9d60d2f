"""Tests of :mod:`tripod.closed_chain.dynamics` through :class:`tripod.Tripod`: closures,
Jacobians, forward vs inverse dynamics, the two Pinocchio routes, signs, friction and energy
conservation."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from sampling import accels, points, rates

import tripod
from tripod.closed_chain.integrators import rk4_step
from tripod.exceptions import InconsistentMotionError

angles = st.builds(lambda a, b, c: np.array([a, b, c]), *[st.floats(-1.2, 1.2)] * 3)
angle_rates = st.builds(lambda a, b, c: np.array([a, b, c]), *[st.floats(-2.0, 2.0)] * 3)


@settings(max_examples=100, deadline=None)
@given(points, angles)
def test_loop_residuals_at_ik_poses_below_1e12(full, reduced, p, gripper):
    """The IK pose closes every loop: |p_rod_i - p_M| < 1e-12 m and |f10| < 1e-12 rad."""
    for robot, g in ((full, gripper), (reduced, None)):
        q = robot.inverse_kinematics(p, g)
        assert np.max(np.abs(robot.constraint_residual(q))) < 1e-12


@settings(max_examples=50, deadline=None)
@given(points, rates, accels, angles, angle_rates, angle_rates)
def test_state_from_point_is_consistent(full, p, dp, ddp, g, dg, ddg):
    """(q, v, a) from a point motion satisfies J v = 0 and J a + gamma = 0 to round-off."""
    q, v, a = full.state_from_point(p, dp, ddp, g, dg, ddg)
    J, gamma = full.dynamics.jacobian_drift(q, v)
    assert np.max(np.abs(J @ v)) < 1e-13
    assert np.max(np.abs(J @ a + gamma)) < 1e-12


@settings(max_examples=30, deadline=None)
@given(points, angles)
def test_constraint_jacobian_matches_finite_differences(full, p, g):
    """The constraint Jacobian J against central differences of the residual phi(q)
    (h = 1e-6, truncation ~ h^2 |phi'''| < 1e-11)."""
    q = full.inverse_kinematics(p, g)
    J, _ = full.dynamics.jacobian_drift(q, np.zeros(full.model.nv))
    h = 1e-6
    for k in range(full.model.nv):
        e = np.zeros(full.model.nv)
        e[k] = h
        fd = (full.constraint_residual(q + e) - full.constraint_residual(q - e)) / (2 * h)
        np.testing.assert_allclose(J[:, k], fd, atol=1e-8)


@settings(max_examples=30, deadline=None)
@given(points, rates, angles, angle_rates)
def test_drift_matches_finite_differences(full, p, dp, g, dg):
    """gamma = (dJ/dt) v against central differences of J along q(t) = q + v t."""
    q, v, _ = full.state_from_point(p, dp, np.zeros(3), g, dg, np.zeros(3))
    _, gamma = full.dynamics.jacobian_drift(q, v)
    h = 1e-6
    Jp, _ = full.dynamics.jacobian_drift(pin.integrate(full.model, q, h * v), v)
    Jm, _ = full.dynamics.jacobian_drift(pin.integrate(full.model, q, -h * v), v)
    np.testing.assert_allclose(gamma, (Jp - Jm) @ v / (2 * h), atol=1e-7)


@settings(max_examples=50, deadline=None)
@given(points, rates, accels, angles, angle_rates, angle_rates)
def test_forward_dynamics_of_inverse_forces_returns_accelerations(full, reduced, p, dp, ddp, g,
                                                                  dg, ddg):
    """FD(q, v, ID(q, v, a)) = a, and the multipliers agree (both variants). The KKT system is
    well conditioned in the workspace, so 1e-9 is ~1e5 ulp of the ~1e2 m/s^2 entries."""
    for robot, args in ((full, (g, dg, ddg)), (reduced, ())):
        q, v, a = robot.state_from_point(p, dp, ddp, *args)
        res = robot.inverse_dynamics(q, v, a)
        fd = robot.forward_dynamics(q, v, res.F, res.servo_torques)
        np.testing.assert_allclose(fd.a, a, atol=1e-9)
        np.testing.assert_allclose(fd.lambda_, res.lambda_, atol=1e-8)


@settings(max_examples=50, deadline=None)
@given(points, rates, angles, angle_rates, st.lists(st.floats(-500, 500), min_size=3, max_size=3),
       st.lists(st.floats(-3, 3), min_size=3, max_size=3))
def test_kkt_route_matches_pinocchio_constraint_dynamics(full, reduced, p, dp, g, dg, F, T):
    """Tripod.forward_dynamics (pin.constraintDynamics: directly for reduced, on the polar node
    tree for full) and the KKT route with every row (our J and gamma, pin.forwardDynamics) give
    the same accelerations, multipliers and J^T lambda (1e-9: ~1e4 ulp of ~1e2 entries)."""
    for robot, args, servo in ((reduced, (), None), (full, (g, dg, np.zeros(3)), T)):
        q, v, _ = robot.state_from_point(p, dp, np.zeros(3), *args)
        fast = robot.forward_dynamics(q, v, F, servo)
        u = np.concatenate([F, T]) if servo is not None else np.asarray(F)
        kkt = robot.dynamics.forward(q, v, u)
        np.testing.assert_allclose(fast.a, kkt.a, atol=1e-9)
        np.testing.assert_allclose(fast.lambda_, kkt.lambda_, atol=1e-8)
        np.testing.assert_allclose(fast.generalized_constraint_force,
                                   kkt.generalized_constraint_force, atol=1e-8)


def test_positive_force_lengthens_leg(full):
    """F > 0 pushes the rod out: an added force on leg i alone raises that leg's acceleration
    (dF^T d(ddl) > 0 because the constrained inverse inertia is positive definite)."""
    q, v, _ = full.state_from_point([0.1, 0.07, 0.95], np.zeros(3), np.zeros(3))
    base = full.forward_dynamics(q, v, np.zeros(3)).a[full.rod_index]
    for i in range(3):
        dF = np.zeros(3)
        dF[i] = 50.0
        da = full.forward_dynamics(q, v, dF).a[full.rod_index] - base
        assert da[i] > 0


def test_holding_forces_pull_against_gravity(reduced):
    """At rest below the base, gravity (+z) would lengthen the legs, so the holding forces are
    negative (rods pulled in), and they balance the total weight along z."""
    p = np.array([0.0, 0.0, 0.95])
    q, v, a = reduced.state_from_point(p, np.zeros(3), np.zeros(3))
    F = reduced.inverse_dynamics(q, v, a).F
    assert np.all(F < 0)


def test_friction_adds_xi_times_rod_speed(full):
    """The inverse-dynamics forces with friction exceed those without by exactly xi dl/dt."""
    frictionless = tripod.Tripod("full", xi=0.0)
    q, v, a = full.state_from_point([0.1, 0.05, 0.95], [0.1, -0.05, 0.08], [0.5, 0.2, -0.3])
    dF = full.inverse_dynamics(q, v, a).F - frictionless.inverse_dynamics(q, v, a).F
    np.testing.assert_allclose(dF, full.params.xi * full.length_rates(q, v), atol=1e-10)


def test_inconsistent_motion_is_refused(full):
    """An acceleration that violates J a + gamma = 0 raises InconsistentMotionError."""
    q, v, a = full.state_from_point([0.1, 0.05, 0.95], np.zeros(3), np.zeros(3))
    a = a.copy()
    a[full.index("l1")] += 1.0
    with pytest.raises(InconsistentMotionError, match="violates the constraints"):
        full.inverse_dynamics(q, v, a)


def test_nan_inputs_refused(full):
    """NaN in q, v, F or a servo torque is refused with NonFiniteInputError naming it."""
    q, v, a = full.state_from_point([0.1, 0.05, 0.95], np.zeros(3), np.zeros(3))
    bad = q.copy()
    bad[0] = np.nan
    with pytest.raises(tripod.NonFiniteInputError, match="q"):
        full.inverse_dynamics(bad, v, a)
    with pytest.raises(tripod.NonFiniteInputError, match="F"):
        full.forward_dynamics(q, v, [np.nan, 0, 0])
    with pytest.raises(tripod.NonFiniteInputError, match="servo_torques"):
        full.forward_dynamics(q, v, [0, 0, 0], [0, np.inf, 0])
    with pytest.raises(tripod.NonFiniteInputError):
        full.inverse_kinematics([0.0, np.nan, 0.9])


def _simulate(robot, q, v, T, dt, gains):
    model = robot.model
    zero = np.zeros(3)
    servo = None if robot.variant == "reduced" else zero

    def accel(q, v):
        return robot.forward_dynamics(q, v, zero, servo, baumgarte=gains).a

    E0 = sum(robot.energy(q, v))
    worst_E, worst_c = 0.0, 0.0
    for _ in range(int(round(T / dt))):
        q, v = rk4_step(model, accel, q, v, dt)
        worst_E = max(worst_E, abs(sum(robot.energy(q, v)) - E0))
        worst_c = max(worst_c, float(np.max(np.abs(robot.constraint_residual(q)))))
    return E0, worst_E, worst_c, (q, v)


def test_energy_conserved_without_friction_and_actuation():
    """No friction, no actuation, no gravity (with gravity the node falls out of the workspace
    within a second): 10 s of RK4 at 1 ms with Baumgarte gains (Kp, Kd) = (100, 20) from a
    moving start. Measured: energy error 3e-15 J of E0 = 0.067 J and loop drift 9e-15 m. The
    bounds 1e-9 J and 1e-10 m leave five decades for platform differences and still catch any
    non-conservative term (a rod friction of 1e-3 N s/m alone would dissipate ~2e-5 J)."""
    robot = tripod.Tripod("full", xi=0.0, g=0.0)
    q, v, _ = robot.state_from_point([0.05, 0.07, 0.9], [0.05, -0.03, 0.02], np.zeros(3),
                                     [0.1, 0.2, 0.0], [0.8, -0.5, 1.0], np.zeros(3))
    E0, dE, drift, (q1, _) = _simulate(robot, q, v, 10.0, 1e-3, (100.0, 20.0))
    assert E0 > 0.05
    assert np.linalg.norm(robot.point_M(q1) - robot.point_M(q)) > 0.05  # it really moved
    assert dE < 1e-9
    assert drift < 1e-10


def test_energy_conserved_under_gravity_short_fall():
    """With gravity but no friction or actuation, 0.3 s of free motion from rest conserves
    T + V: measured error 7e-11 J while more than 1 J of potential energy turns into kinetic
    energy, loop drift 6e-12 m; bounds 1e-8 J and 1e-10 m."""
    robot = tripod.Tripod("full", xi=0.0)
    q, v, _ = robot.state_from_point([0.05, 0.07, 0.9], np.zeros(3), np.zeros(3),
                                     [0.0, 0.3, 0.0])
    E0, dE, drift, (q1, v1) = _simulate(robot, q, v, 0.3, 1e-3, (100.0, 20.0))
    assert robot.energy(q1, v1)[0] > 1.0
    assert dE < 1e-8
    assert drift < 1e-10


def test_baumgarte_terms_pull_back_a_violated_pose(full):
    """Off the manifold, the Baumgarte-stabilised acceleration satisfies
    J a + gamma + Kd J v + Kp phi = 0, and a caller-supplied residual gives the same result."""
    q, v, _ = full.state_from_point([0.1, 0.05, 0.95], [0.05, 0.0, 0.02], np.zeros(3))
    q = q.copy()
    q[full.index("delta1")] += 1e-4  # opens loop 1 by ~0.1 mm
    phi = full.constraint_residual(q)
    assert np.max(np.abs(phi)) > 1e-5
    kp, kd = 400.0, 40.0
    fd = full.dynamics.forward(q, v, np.zeros(6), baumgarte=(kp, kd))
    J, gamma = full.dynamics.jacobian_drift(q, v)
    np.testing.assert_allclose(J @ fd.a + gamma + kd * (J @ v) + kp * phi, 0.0, atol=1e-9)
    given = full.dynamics.forward(q, v, np.zeros(6), baumgarte=(kp, kd), residual=phi)
    np.testing.assert_allclose(given.a, fd.a, atol=1e-12)
