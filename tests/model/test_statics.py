"""Static equilibrium of the project's models against the principle of virtual work.

At rest (v = a = 0) the inverse-dynamics efforts hold the mechanism against gravity, so for every
virtual displacement consistent with the constraints, parametrized by the independent coordinates
(p for ``reduced``; p and theta = (psi, alpha, beta) for ``full``),

    sum_i F_i dl_i + sum_j T_j dtheta_j = dV,    dl = J dp,  J = dl/dp (rows u_i^T),

where V is the independent potential of :mod:`reference_models` (no Pinocchio) and dV is taken by
finite differences along random directions. The gripper's potential has a closed form: with the
gripper axis a = Ry(gamma) Ry(psi) Rx(alpha) Rz(beta) e_z, a_z = cos(alpha) cos(gamma + psi), so
V_gripper = -g I_l cos(alpha) cos(gamma + psi) + const(z), I_l = m6 l_c6 + m7 l_c7 + m_w l_cw, and
the holding torques are T_psi = g I_l cos(alpha) sin(gamma + psi),
T_alpha = g I_l sin(alpha) cos(gamma + psi), T_beta = 0.

Tolerances. dV/de along a unit direction is computed by the fourth-order central difference with
h = 1e-3 (m or rad): truncation h^4 V^(5)/30 ~ 1e-12 * 1e2 / 30 ~ 1e-11 and round-off
eps |V| / h ~ 2.2e-16 * 2e2 / 1e-3 ~ 4e-11 (V ~ -2e2 J). The efforts are O(1e2) N with cond(J) < 9,
so the 3x3 solve's round-off is ~2e-12 N; the finite difference dominates (measured 6e-11 N),
hence WORK_ATOL = 1e-9 N (or N m per rad). Servo torques are O(1) N m, their round-off ~1e-15 N m
(measured 2e-15 N m): TORQUE_ATOL = 1e-10 N m.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from reference_models import constructive_angle, workspace_points

from tripod.parameters import Parameters

WORK_ATOL = 1e-9         # N or N m/rad, see the module docstring
TORQUE_ATOL = 1e-10      # N m
H = 1e-3                 # finite-difference step, m or rad

PARAMS = Parameters()
HYP = settings(max_examples=60, deadline=None,
               suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
ZERO = np.zeros(3)

unit_directions3 = st.tuples(*[st.floats(-1.0, 1.0)] * 3).map(np.array).filter(
    lambda d: np.linalg.norm(d) > 0.1).map(lambda d: d / np.linalg.norm(d))
unit_directions6 = st.tuples(*[st.floats(-1.0, 1.0)] * 6).map(np.array).filter(
    lambda d: np.linalg.norm(d) > 0.1).map(lambda d: d / np.linalg.norm(d))
# (psi + gamma, alpha, beta): psi around -gamma, all well inside the servo range +-90 deg
gripper_offsets = st.tuples(st.floats(-0.8, 0.8), st.floats(-1.2, 1.2),
                            st.floats(-1.5, 1.5)).map(np.array)


def _directional_derivative(f, h=H):
    """d/de f(e) at e = 0, fourth-order central difference."""
    return (f(-2 * h) - 8 * f(-h) + 8 * f(h) - f(2 * h)) / (12 * h)


def _gripper(p, offsets):
    """(psi, alpha, beta) from (psi + gamma, alpha, beta)."""
    return offsets - np.array([constructive_angle(p)[0], 0.0, 0.0])


def _holding_torques(p, gripper):
    """Closed-form static servo torques (T_psi, T_alpha, T_beta), N m (module docstring)."""
    psi, alpha, _ = gripper
    th = constructive_angle(p)[0] + psi
    g_il = PARAMS.g * PARAMS.gripper_moment
    return np.array([g_il * np.cos(alpha) * np.sin(th), g_il * np.sin(alpha) * np.cos(th), 0.0])


def _static_full(full, p, gripper):
    q, v, a = full.state_from_point(p, ZERO, ZERO, gripper=gripper, dgripper=ZERO,
                                          ddgripper=ZERO)
    return full.inverse_dynamics(q, v, a)


# --- the reference against itself --------------------------------------------------------------
@HYP
@given(p=workspace_points(PARAMS), d=unit_directions6, offsets=gripper_offsets)
def test_reference_statics_obey_virtual_work(ref, ref_full, p, d, offsets):
    """The reference's own static efforts satisfy virtual work and the closed-form torques."""
    F = ref.inverse_dynamics(p, ZERO, ZERO).F
    work = F @ (ref.jacobian(p) @ d[:3])
    assert abs(work - _directional_derivative(lambda e: ref.potential(p + e * d[:3]))) < WORK_ATOL
    th = _gripper(p, offsets)
    res = ref_full.inverse_dynamics(p, ZERO, ZERO, th)
    np.testing.assert_allclose(res.servo_torques, _holding_torques(p, th), rtol=0,
                               atol=TORQUE_ATOL)
    work = res.F @ (ref.jacobian(p) @ d[:3]) + res.servo_torques @ d[3:]
    dV = _directional_derivative(lambda e: ref_full.potential(p + e * d[:3], th + e * d[3:]))
    assert abs(work - dV) < WORK_ATOL


# --- the API against virtual work --------------------------------------------------------------
@HYP
@given(p=workspace_points(PARAMS), d=unit_directions3)
def test_reduced_static_forces_obey_virtual_work(ref, reduced, p, d):
    """Reduced model at rest: F . (J dp) = dV along a random direction dp of M."""
    q, v, a = reduced.state_from_point(p, ZERO, ZERO)
    F = reduced.inverse_dynamics(q, v, a).F
    work = F @ (ref.jacobian(p) @ d)
    dV = _directional_derivative(lambda e: ref.potential(p + e * d))
    assert abs(work - dV) < WORK_ATOL, (work, dV)


@HYP
@given(p=workspace_points(PARAMS), d=unit_directions6, offsets=gripper_offsets)
def test_full_static_efforts_obey_virtual_work(ref, ref_full, full, p, d, offsets):
    """Full model at rest: F . (J dp) + T . dtheta = dV along a random direction of
    (x, y, z, psi, alpha, beta); V includes links 6, 7 and the payload below M."""
    th = _gripper(p, offsets)
    res = _static_full(full, p, th)
    work = res.F @ (ref.jacobian(p) @ d[:3]) + res.servo_torques @ d[3:]
    dV = _directional_derivative(lambda e: ref_full.potential(p + e * d[:3], th + e * d[3:]))
    assert abs(work - dV) < WORK_ATOL, (work, dV)


@HYP
@given(p=workspace_points(PARAMS))
def test_hanging_gripper_needs_no_servo_torque(ref, reduced, full, p):
    """Gripper hanging in the default orientation (psi = -gamma, alpha = beta = 0): the static
    servo torques vanish, and the leg forces equal the reduced model's (the gripper's c.o.m.
    lies on the vertical through M, so to first order it moves with M)."""
    res = _static_full(full, p, _gripper(p, np.zeros(3)))
    np.testing.assert_allclose(res.servo_torques, 0.0, rtol=0, atol=TORQUE_ATOL)
    q, v, a = reduced.state_from_point(p, ZERO, ZERO)
    np.testing.assert_allclose(res.F, reduced.inverse_dynamics(q, v, a).F, rtol=0, atol=WORK_ATOL)
    np.testing.assert_allclose(res.F, ref.inverse_dynamics(p, ZERO, ZERO).F, rtol=0,
                               atol=WORK_ATOL)


@pytest.mark.parametrize("alpha_deg", [-75.0, -30.0, 10.0, 45.0, 89.0])
def test_tilted_gripper_alpha_torque(full, alpha_deg):
    """alpha tilted, psi = -gamma: T_alpha = g (m6 l_c6 + m7 l_c7 + m_w l_cw) sin(alpha), T_psi =
    T_beta = 0 (the gripper is a pendulum about the moved x axis through M)."""
    alpha = np.radians(alpha_deg)
    p = np.array([0.12, 0.0696, 0.93])
    gamma = constructive_angle(p)[0]
    res = _static_full(full, p, np.array([-gamma, alpha, 0.3]))
    expected = PARAMS.g * PARAMS.gripper_moment * np.sin(alpha)   # 3.286 N m * sin(alpha)
    np.testing.assert_allclose(res.servo_torques, [0.0, expected, 0.0], rtol=0, atol=TORQUE_ATOL)


@HYP
@given(p=workspace_points(PARAMS), offsets=gripper_offsets)
def test_static_servo_torques_closed_form(full, p, offsets):
    """Any static gripper pose: T_psi = g I_l cos(alpha) sin(gamma + psi),
    T_alpha = g I_l sin(alpha) cos(gamma + psi), T_beta = 0."""
    th = _gripper(p, offsets)
    np.testing.assert_allclose(_static_full(full, p, th).servo_torques,
                               _holding_torques(p, th), rtol=0, atol=TORQUE_ATOL)
