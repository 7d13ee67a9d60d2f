"""Inverse dynamics of the project (Pinocchio) against Lagrange's equations in the coordinates of M.

The reference (:mod:`reference_models`) never touches Pinocchio: T and V are written in the closed-
form leg lengths and Cardan angles of p = (x, y, z), differentiated with sympy, and the actuator
forces follow from virtual power, F = J^{-T} Q_p + xi dl/dt. A second hand route (vector Newton-
Euler) and an energy balance check the reference itself, so that a disagreement with the API can be
attributed.

Tolerances. The forces are O(1e2) N, at most ~1e3 N over the sampled states (446 N seen), and
the condition number of J = dl/dp is below 9 on the whole workspace (5.8..8.6 sampled). Round-off
of one 3x3 solve is then about eps * cond(J) * |F| = 2.2e-16 * 9 * 1e3 = 2e-12 N. The API solves a
larger constrained system (12 or 16 coordinates with loop Jacobians) and each route takes ~1e2
floating-point steps, so a further factor of up to ~5e2 is allowed: FORCE_ATOL = 1e-9 N (1e-12 of
1e3 N). Measured: 4e-13 N. Any modelling error is far larger: 1e-4 kg m^2 on I_r or I_k, 1 g on a
mass, 0.1 mm on l0 or 1e-3 N s/m on xi move some force by 5e-5 .. 1e-2 N. Energies are sums of ~20
terms of at most ~2e2 J: round-off ~1e-13 J (measured 1.1e-13 J), ENERGY_ATOL = 1e-10 J.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from reference_models import (
    ReferenceTripod,
    constructive_angle,
    newton_euler_reduced,
    packaging_trajectory,
    workspace_points,
)

import tripod
from tripod.parameters import Parameters

FORCE_ATOL = 1e-9        # N, see the module docstring
ENERGY_ATOL = 1e-10      # J
SELF_ATOL = 1e-10        # N, reference vs reference (measured ~1e-13 N)
POWER_ATOL = 1e-9        # W, 4th-order difference of E: truncation+round-off ~5e-11 W
KIN_ATOL = 1e-12         # m, rad: closed-form kinematics vs the API's

PARAMS = Parameters()
HYP = settings(max_examples=60, deadline=None,
               suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])

velocities = st.tuples(*[st.floats(-0.3, 0.3)] * 3).map(np.array)          # m/s
accelerations = st.tuples(*[st.floats(-3.0, 3.0)] * 3).map(np.array)       # m/s^2
angle_rates = st.tuples(*[st.floats(-2.8, 2.8)] * 3).map(np.array)         # rad/s (servo limit)
angle_accels = st.tuples(*[st.floats(-20.0, 20.0)] * 3).map(np.array)      # rad/s^2
gripper_angles = st.tuples(st.floats(-0.6, 0.6), st.floats(-1.2, 1.2),
                           st.floats(-1.5, 1.5)).map(np.array)              # offsets / rad


def _energy_rate(energy, t, h):
    """dE/dt by the fourth-order central difference (truncation h^4 E^(5)/30)."""
    return (energy(t - 2 * h) - 8 * energy(t - h) + 8 * energy(t + h) - energy(t + 2 * h)) / (
        12 * h)


# --- the reference against itself --------------------------------------------------------------
@HYP
@given(p=workspace_points(PARAMS), dp=velocities, ddp=accelerations)
def test_reference_lagrange_matches_newton_euler(ref, p, dp, ddp):
    """Lagrange (angles, sympy) and vector Newton-Euler (no angles) give the same forces."""
    F_lagrange = ref.inverse_dynamics(p, dp, ddp).F
    F_newton, f_rod = newton_euler_reduced(PARAMS, p, dp, ddp)
    np.testing.assert_allclose(F_lagrange, F_newton, rtol=0, atol=SELF_ATOL)
    # the node's balance closes: M a = M g e_z - sum f_i
    mass = PARAMS.total_node_mass
    np.testing.assert_allclose(mass * ddp, mass * np.array([0, 0, PARAMS.g]) - f_rod.sum(axis=0),
                               rtol=0, atol=SELF_ATOL)


def test_reference_point_mass_statics():
    """With massless legs, the static forces balance the weight of M alone: J^T F = -M g e_z."""
    massless = PARAMS.replace(m_housing=0.0, m_rod=1e-6, I_k=0.0, I_r=0.0)
    ref_pm = ReferenceTripod("reduced", massless)
    p = np.array([0.05, 0.07, 0.9])
    F = ref_pm.inverse_dynamics(p, np.zeros(3), np.zeros(3)).F
    J = ref_pm.jacobian(p)
    weight = np.array([0.0, 0.0, massless.total_node_mass * massless.g])
    # the remaining 1e-6 kg rods weigh 1e-5 N each
    np.testing.assert_allclose(J.T @ F, -weight, rtol=0, atol=1e-4)
    np.testing.assert_allclose(ref_pm.generalized_forces(p, np.zeros(3), np.zeros(3)), -weight,
                               rtol=0, atol=1e-4)


@pytest.mark.parametrize("variant", ["reduced", "full"])
def test_reference_energy_balance_along_packaging(ref, ref_full, variant):
    """dE/dt = F . dl/dt - xi |dl/dt|^2 (+ T_servo . dtheta/dt) along the packaging move."""
    model = ref if variant == "reduced" else ref_full
    xi = PARAMS.xi

    def energy(t):
        p, dp, _ = packaging_trajectory(PARAMS, t)
        return sum(model.energy(p, dp))

    h = 1e-3
    for t in np.linspace(2 * h, PARAMS.tau - 2 * h, 17):
        p, dp, ddp = packaging_trajectory(PARAMS, t)
        res = model.inverse_dynamics(p, dp, ddp)
        power = res.F @ res.length_rates - xi * res.length_rates @ res.length_rates
        if variant == "full":
            _, gd, _ = constructive_angle(p, dp, ddp)
            power += res.servo_torques @ np.array([-gd, 0.0, 0.0])
        assert abs(_energy_rate(energy, t, h) - power) < POWER_ATOL, (t, power)


def test_reference_packaging_trajectory_endpoints():
    """The packaging path starts and ends at rest at its end points; peak rod speed ~151 mm/s."""
    p, dp, ddp = packaging_trajectory(PARAMS, np.array([0.0, PARAMS.tau]))
    np.testing.assert_allclose(p[0], [PARAMS.x0, PARAMS.y0, PARAMS.z0], atol=1e-15)
    np.testing.assert_allclose(p[1], [PARAMS.xk, PARAMS.y0, PARAMS.zk], atol=1e-15)
    np.testing.assert_allclose(dp, 0.0, atol=1e-15)
    np.testing.assert_allclose(ddp, 0.0, atol=1e-12)
    ref = ReferenceTripod("reduced")
    t = np.linspace(0, PARAMS.tau, 3201)
    pp, vv, _ = packaging_trajectory(PARAMS, t)
    peak = max(np.abs(ref.jacobian(pk) @ vk).max() for pk, vk in zip(pp, vv, strict=True))
    assert 0.150 < peak < 0.1525     # docs/conventions.md section 2: 151 mm/s (measured 151.2 mm/s)


# --- the API against the reference -------------------------------------------------------------
def test_packaging_forces_match_reference(ref, reduced):
    """Along the packaging move (33 samples, as the CLI prints) F, l, dl/dt match the reference."""
    t = np.linspace(0.0, PARAMS.tau, 33)
    worst = 0.0
    for p, dp, ddp in zip(*packaging_trajectory(PARAMS, t), strict=True):
        q, v, a = reduced.state_from_point(p, dp, ddp)
        res = reduced.inverse_dynamics(q, v, a)
        expected = ref.inverse_dynamics(p, dp, ddp)
        np.testing.assert_allclose(reduced.lengths(q), expected.lengths, rtol=0, atol=KIN_ATOL)
        np.testing.assert_allclose(reduced.length_rates(q, v), expected.length_rates, rtol=0,
                                   atol=KIN_ATOL)
        np.testing.assert_allclose(res.F, expected.F, rtol=0, atol=FORCE_ATOL)
        assert res.servo_torques is None
        worst = max(worst, float(np.abs(res.F - expected.F).max()))
    assert worst < FORCE_ATOL


@HYP
@given(p=workspace_points(PARAMS), dp=velocities, ddp=accelerations)
def test_random_state_forces_match_reference(ref, reduced, p, dp, ddp):
    """At random workspace states the reduced model's F matches Lagrange's equations."""
    q, v, a = reduced.state_from_point(p, dp, ddp)
    np.testing.assert_allclose(reduced.inverse_dynamics(q, v, a).F,
                               ref.inverse_dynamics(p, dp, ddp).F, rtol=0, atol=FORCE_ATOL)


@HYP
@given(p=workspace_points(PARAMS), dp=velocities)
def test_random_state_energy_matches_reference(ref, reduced, p, dp):
    """The reduced model's T and V match the independent T(p, dp) and V(p)."""
    q, v, _ = reduced.state_from_point(p, dp, np.zeros(3))
    T, V = reduced.energy(q, v)
    T_ref, V_ref = ref.energy(p, dp)
    assert abs(T - T_ref) < ENERGY_ATOL
    assert abs(V - V_ref) < ENERGY_ATOL


@HYP
@given(p=workspace_points(PARAMS))
def test_cardan_angles_match_closed_form(ref, reduced, p):
    """The API's Cardan angles (paper order delta_1..3, phi_1..3) are the closed-form ones."""
    q = reduced.inverse_kinematics(p)
    x16 = reduced.to_paper(q)
    delta, phi = ref.cardan_angles(p)
    np.testing.assert_allclose(x16[0:3], delta, rtol=0, atol=KIN_ATOL)
    np.testing.assert_allclose(x16[3:6], phi, rtol=0, atol=KIN_ATOL)
    np.testing.assert_allclose(x16[13:16], ref.lengths(p), rtol=0, atol=KIN_ATOL)


def test_overridden_parameters_match_reference():
    """Overrides reach the dynamics: heavier payload, other friction and inertias."""
    overrides = {"m_w": 5.0, "xi": 55.0, "I_r": 0.5, "m_rod": 4.0, "m_housing": 2.0}
    reduced = tripod.Tripod(variant="reduced", **overrides)
    ref = ReferenceTripod("reduced", PARAMS.replace(**overrides))
    rng = np.random.default_rng(7)
    for t in np.linspace(0.1, PARAMS.tau - 0.1, 7):
        p, dp, ddp = packaging_trajectory(PARAMS, t)
        ddp = ddp + rng.normal(scale=0.5, size=3)
        q, v, a = reduced.state_from_point(p, dp, ddp)
        np.testing.assert_allclose(reduced.inverse_dynamics(q, v, a).F,
                                   ref.inverse_dynamics(p, dp, ddp).F, rtol=0, atol=FORCE_ATOL)


@HYP
@given(p=workspace_points(PARAMS), dp=velocities, ddp=accelerations, th=gripper_angles,
       dth=angle_rates, ddth=angle_accels)
def test_full_random_state_matches_reference(ref_full, full, p, dp, ddp, th, dth, ddth):
    """The full model's F, servo torques, T and V match Lagrange's equations in (p, psi, alpha,
    beta), with psi drawn around -gamma so that the gripper stays near its hanging pose."""
    gamma = constructive_angle(p)[0]
    th = th + np.array([-gamma, 0.0, 0.0])
    q, v, a = full.state_from_point(p, dp, ddp, gripper=th, dgripper=dth, ddgripper=ddth)
    res = full.inverse_dynamics(q, v, a)
    expected = ref_full.inverse_dynamics(p, dp, ddp, th, dth, ddth)
    np.testing.assert_allclose(res.F, expected.F, rtol=0, atol=FORCE_ATOL)
    np.testing.assert_allclose(res.servo_torques, expected.servo_torques, rtol=0,
                               atol=FORCE_ATOL)
    T, V = full.energy(q, v)
    T_ref, V_ref = ref_full.energy(p, dp, th, dth)
    assert abs(T - T_ref) < ENERGY_ATOL
    assert abs(V - V_ref) < ENERGY_ATOL


def test_full_packaging_matches_reference(ref_full, full):
    """Along the packaging move with the gripper's orientation held (psi = -gamma) the full model's
    forces and servo torques match the reference."""
    t = np.linspace(0.0, PARAMS.tau, 33)
    for p, dp, ddp in zip(*packaging_trajectory(PARAMS, t), strict=True):
        q, v, a = full.state_from_point(p, dp, ddp)
        res = full.inverse_dynamics(q, v, a)
        expected = ref_full.inverse_dynamics(p, dp, ddp)
        np.testing.assert_allclose(res.F, expected.F, rtol=0, atol=FORCE_ATOL)
        np.testing.assert_allclose(res.servo_torques, expected.servo_torques, rtol=0,
                                   atol=FORCE_ATOL)


def test_friction_term_is_plus_xi_ldot(ref):
    """The friction part of F is +xi dl/dt (the actuator must overcome -xi dl/dt on the rod)."""
    frictionless = tripod.Tripod(variant="reduced", xi=0.0)
    reduced = tripod.Tripod(variant="reduced")
    p, dp, ddp = packaging_trajectory(PARAMS, 0.4 * PARAMS.tau)
    q, v, a = reduced.state_from_point(p, dp, ddp)
    q0, v0, a0 = frictionless.state_from_point(p, dp, ddp)
    ldot = ref.inverse_dynamics(p, dp, ddp).length_rates
    assert np.all(ldot > 0.01)   # every leg lengthens at 40 % of the move
    np.testing.assert_allclose(
        reduced.inverse_dynamics(q, v, a).F - frictionless.inverse_dynamics(q0, v0, a0).F,
        PARAMS.xi * ldot, rtol=0, atol=FORCE_ATOL)
