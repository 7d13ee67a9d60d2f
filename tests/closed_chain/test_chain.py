"""Tests of :mod:`tripod.closed_chain.chain`: a loaded closed chain behaves as the mechanism.

1. A parallelogram four-bar (``tests/data/fourbar.urdf``) closes and simulates as its analytic
   pendulum.
2. The azimuth coupling's residual, Jacobian and drift against geometry and finite differences.
3. The Pinocchio constraint models have ``LOOP_TYPES`` rows.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from tripod.closed_chain import (
    ClosedChainModel,
    load_urdf,
)

DATA = Path(__file__).resolve().parents[1] / "data"


FOURBAR = DATA / "fourbar.urdf"


FOURBAR_TEXT = FOURBAR.read_text(encoding="utf-8")


# Geometry and masses of tests/data/fourbar.urdf (m, kg, kg m^2), for the independent reference.
L_CRANK = 0.3  # crank length = rocker length


G = 9.81  # Pinocchio's default gravity magnitude, m/s^2, along -z


# Pivot inertias about y: crank and rocker are I_yy + m c^2; the coupler only translates (speed
# L dtheta/dt), so it adds m_coupler L^2. Gravity moment coefficient: sum of m * (lever along -z).
I_EQ = (0.0075 + 1.0 * 0.15**2) + (0.011 + 1.5 * 0.15**2) + 2.0 * L_CRANK**2


K_EQ = 1.0 * 0.15 + 1.5 * 0.15 + 2.0 * L_CRANK


THETA0 = 0.6  # rad, initial crank angle of the simulation (well away from the flat change point)


DT = 1e-3  # s, fixed RK4 step


DURATION = 2.0  # s, about 1.9 periods of the equivalent pendulum (period ~1.07 s)


KP, KD = 100.0, 20.0  # Baumgarte gains: critically damped, omega = 10 rad/s


MU = 1e-8  # proximal regularisation; > 0 because the y row of the planar loop is redundant


def _iq(model: pin.Model, joint: str) -> int:
    return model.idx_qs[model.getJointId(joint)]


def _parallelogram_q(model: pin.Model, theta: float) -> np.ndarray:
    """The exact closed configuration of the parallelogram for crank angle ``theta`` (rad)."""
    q = np.zeros(model.nq)
    q[_iq(model, "crank_joint")] = theta
    q[_iq(model, "coupler_joint")] = -theta
    q[_iq(model, "rocker_joint")] = theta
    return q


def _with(text: str, old: str, new: str) -> str:
    """Replace the single occurrence of ``old`` (a test that replaced nothing would be vacuous)."""
    assert text.count(old) == 1, f"test set-up: {old!r} occurs {text.count(old)} times"
    return text.replace(old, new)


def _rk4_step(accel, model: pin.Model, q: np.ndarray, v: np.ndarray, dt: float):
    """One classical Runge-Kutta 4 step of (dq, dv) = (v, accel(q, v)) on configuration space."""
    a1 = accel(q, v)
    q2, v2 = pin.integrate(model, q, 0.5 * dt * v), v + 0.5 * dt * a1
    a2 = accel(q2, v2)
    q3, v3 = pin.integrate(model, q, 0.5 * dt * v2), v + 0.5 * dt * a2
    a3 = accel(q3, v3)
    q4, v4 = pin.integrate(model, q, dt * v3), v + dt * a3
    a4 = accel(q4, v4)
    q_next = pin.integrate(model, q, dt / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4))
    return q_next, v + dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)


def _simulate(ccm: ClosedChainModel, q0, v0, *, kp=KP, kd=KD, closed=True):
    """Simulate the unactuated mechanism under gravity; return (t, qs, vs, data, last lambda)."""
    model = ccm.model
    data = model.createData()
    cms = ccm.constraint_models()
    for cm in cms:
        cm.m_baumgarte_parameters.Kp = kp
        cm.m_baumgarte_parameters.Kd = kd
    cds = ccm.constraint_datas(cms)
    pin.initConstraintDynamics(model, data, cms, cds)
    prox = pin.ProximalSettings(1e-12, MU, 50)
    tau = np.zeros(model.nv)

    def accel(q, v):
        if closed:
            return pin.constraintDynamics(model, data, q, v, tau, cms, cds, prox)
        return pin.aba(model, data, q, v, tau)

    n = int(round(DURATION / DT))
    qs, vs = [np.array(q0, float)], [np.array(v0, float)]
    for _ in range(n):
        q, v = _rk4_step(accel, model, qs[-1], vs[-1], DT)
        qs.append(q)
        vs.append(v)
    accel(qs[-1], vs[-1])
    return np.arange(n + 1) * DT, np.array(qs), np.array(vs), data, data.lambda_c.copy()


def _energy(model: pin.Model, data: pin.Data, q, v) -> float:
    return pin.computeKineticEnergy(model, data, q, v) + pin.computePotentialEnergy(model, data, q)


def _pendulum_reference(theta0: float) -> np.ndarray:
    """Crank angle of the equivalent 1-DoF pendulum I_EQ th'' = -G K_EQ sin th (same RK4, step)."""

    def f(th):
        return -G * K_EQ / I_EQ * math.sin(th)

    th, w = theta0, 0.0
    out = [th]
    for _ in range(int(round(DURATION / DT))):
        k1t, k1w = w, f(th)
        k2t, k2w = w + 0.5 * DT * k1w, f(th + 0.5 * DT * k1t)
        k3t, k3w = w + 0.5 * DT * k2w, f(th + 0.5 * DT * k2t)
        k4t, k4w = w + DT * k3w, f(th + DT * k3t)
        th += DT / 6.0 * (k1t + 2 * k2t + 2 * k3t + k4t)
        w += DT / 6.0 * (k1w + 2 * k2w + 2 * k3w + k4w)
        out.append(th)
    return np.array(out)


@pytest.fixture(scope="module")
def fourbar() -> ClosedChainModel:
    return load_urdf(FOURBAR)


@pytest.fixture(scope="module")
def fourbar_run(fourbar):
    """The 2 s free swing from the closed configuration at THETA0, at rest."""
    q0 = _parallelogram_q(fourbar.model, THETA0)
    return _simulate(fourbar, q0, np.zeros(fourbar.model.nv))


def test_fourbar_tree_and_loop_frames(fourbar):
    """Three revolute joints; the merged rocker_tip is found through its BODY frame."""
    m = fourbar.model
    assert list(m.names) == ["universe", "crank_joint", "coupler_joint", "rocker_joint"]
    assert [lp.name for lp in fourbar.loops] == ["fourbar_closure"]
    f1, f2 = fourbar.loop_frames[0]
    pred, succ = m.frames[f1], m.frames[f2]
    assert (pred.name, succ.name) == ("fourbar_closure__predecessor", "fourbar_closure__successor")
    assert pred.type == pin.OP_FRAME and succ.type == pin.OP_FRAME
    assert m.names[pred.parentJoint] == "coupler_joint"
    assert m.names[succ.parentJoint] == "rocker_joint"  # rocker_tip was merged into the rocker
    assert np.allclose(pred.placement.translation, [0.5, 0.0, 0.0], atol=1e-15)
    # rocker_tip is 0.3 m below the rocker joint (fixed-joint origin composed with the loop origin)
    assert np.allclose(succ.placement.translation, [0.0, 0.0, -0.3], atol=1e-15)
    assert fourbar.constraint_dim() == 3


@pytest.mark.parametrize("theta", [-1.2, -0.3, 0.0, 0.6, 1.4])
def test_fourbar_parallelogram_configuration_is_closed(fourbar, theta):
    """The known exact solution (rocker = crank, coupler = -crank) has a zero loop residual."""
    m = fourbar.model
    q = _parallelogram_q(m, theta)
    res = fourbar.loop_residual(q)
    # Exact geometry: only round-off of sin/cos of lengths <= 0.5 m, i.e. a few 1e-17 m.
    assert np.max(np.abs(res)) < 1e-15
    # Pinocchio's own contact placement error agrees with loop_residual (also when not closed).
    q_open = q + np.array([0.0, 0.1, -0.2])
    data = m.createData()
    pin.forwardKinematics(m, data, q_open)
    cms = fourbar.constraint_models()
    cds = fourbar.constraint_datas(cms)
    cms[0].calc(m, data, cds[0])
    assert np.linalg.norm(fourbar.loop_residual(q_open)) > 1e-2
    assert np.allclose(cds[0].c1Mc2.translation, fourbar.loop_residual(q_open), atol=1e-15)


def test_fourbar_newton_finds_the_parallelogram_branch(fourbar):
    """From a rough guess, Gauss-Newton on the loop (crank held) lands on the exact solution."""
    m = fourbar.model
    data = m.createData()
    cms = fourbar.constraint_models()
    cds = fourbar.constraint_datas(cms)
    ic, ik, ir = (_iq(m, j) for j in ("crank_joint", "coupler_joint", "rocker_joint"))
    q = np.zeros(m.nq)
    q[[ic, ik, ir]] = THETA0, -THETA0 + 0.25, THETA0 - 0.2
    for _ in range(20):
        pin.computeJointJacobians(m, data, q)
        cms[0].calc(m, data, cds[0])
        jac = pin.getConstraintJacobian(m, data, cms[0], cds[0])
        res = fourbar.loop_residual(q)
        free = [ik, ir]  # the crank angle is the independent coordinate
        # Pinocchio's constraint velocity is v_pred - v_succ, while the residual (c1Mc2) is
        # p_succ - p_pred: on the manifold d(res)/dt = -J v, hence the sign. The y row is zero.
        step = np.linalg.lstsq(jac[:, free], res, rcond=None)[0]
        q[free] += step
    assert np.max(np.abs(fourbar.loop_residual(q))) < 1e-14
    assert abs(q[ir] - THETA0) < 1e-12 and abs(q[ik] + THETA0) < 1e-12


# Tolerances of the simulation below. Measured on pin 4.1.0 / numpy 2.4, RK4, dt = 1 ms, 2 s:
#   * |q_crank - q_rocker| max 1.1e-16 rad, |q_crank + q_coupler| max 1.4e-16 rad, loop residual
#     max 1.7e-16 m, |theta - theta_pendulum| max 8.9e-16 rad. For a parallelogram the closure
#     manifold is the linear subspace {q_r = q_c, q_k = -q_c}, and each RK4 stage is a linear
#     combination of velocities tangent to it, so these errors are pure round-off. The bound
#     1e-12 is the worst case of accumulating one ulp (~1.1e-16 at magnitudes <= 1) per stage over
#     2000 steps x 4 stages = 8000 stages, i.e. ~9e-13, rounded up. Without the loop the same
#     swing breaks the parallelogram by 0.82 rad (negative control below).
#   * Energy: max |E - E0| 3.9e-12 J (|E0| = 7.9 J). This is RK4 truncation error: it scales as
#     dt^4 (9.7e-11 J at 2 ms, 1.7e-13 J at 0.5 ms). The bound 1e-10 J is ~25x the measurement,
#     i.e. what doubling the step would give; a first-order (symplectic Euler) integrator at the
#     same step gives 5e-3 J (measured).
#   * The redundant y row: its multiplier is exactly 0.0 with mu = 1e-8 (minimum-norm solution);
#     bound 1e-9 N against forces of ~10 N.
ROUNDOFF_BOUND = 1e-12


ENERGY_BOUND = 1e-10  # J


def test_fourbar_simulation_keeps_crank_and_rocker_equal(fourbar_run, fourbar):
    """Under gravity the crank and rocker angles stay equal (parallelogram) for 2 s."""
    _, qs, _, _, _ = fourbar_run
    m = fourbar.model
    diff = qs[:, _iq(m, "crank_joint")] - qs[:, _iq(m, "rocker_joint")]
    assert np.max(np.abs(diff)) < ROUNDOFF_BOUND


def test_fourbar_simulation_coupler_does_not_rotate(fourbar_run, fourbar):
    """The coupler's absolute angle q_crank + q_coupler stays zero (pure translation)."""
    _, qs, _, _, _ = fourbar_run
    m = fourbar.model
    rot = qs[:, _iq(m, "crank_joint")] + qs[:, _iq(m, "coupler_joint")]
    assert np.max(np.abs(rot)) < ROUNDOFF_BOUND


def test_fourbar_simulation_loop_residual_stays_zero(fourbar_run, fourbar):
    """The loop residual stays at round-off level along the whole simulation."""
    _, qs, _, _, _ = fourbar_run
    worst = max(np.max(np.abs(fourbar.loop_residual(q))) for q in qs)
    assert worst < ROUNDOFF_BOUND


def test_fourbar_simulation_conserves_energy(fourbar_run, fourbar):
    """Kinetic + potential energy is conserved: the loop forces do no work."""
    _, qs, vs, _, _ = fourbar_run
    m = fourbar.model
    data = m.createData()
    energies = np.array([_energy(m, data, q, v) for q, v in zip(qs, vs, strict=True)])
    assert np.max(np.abs(energies - energies[0])) < ENERGY_BOUND


def test_fourbar_simulation_matches_equivalent_pendulum(fourbar_run, fourbar):
    """The crank follows I th'' = -g K sin th, with I, K computed by hand from the URDF numbers."""
    _, qs, _, _, _ = fourbar_run
    theta = qs[:, _iq(fourbar.model, "crank_joint")]
    ref = _pendulum_reference(THETA0)
    assert theta.min() < -0.95 * THETA0  # it really swings to the other side
    assert np.max(np.abs(theta - ref)) < ROUNDOFF_BOUND


def test_fourbar_redundant_row_carries_no_force(fourbar_run):
    """With mu > 0 the constraint forces are finite and the redundant (y) row's force is zero."""
    *_, lam = fourbar_run
    assert lam.shape == (3,) and np.all(np.isfinite(lam))
    assert abs(lam[1]) < 1e-9
    assert np.linalg.norm(lam) > 1.0  # the loop does carry load (~10 N)


def test_fourbar_without_loop_breaks_the_parallelogram(fourbar):
    """Negative control: the same swing of the open tree violates the parallelogram strongly."""
    m = fourbar.model
    _, qs, _, _, _ = _simulate(fourbar, _parallelogram_q(m, THETA0), np.zeros(m.nv), closed=False)
    diff = qs[:, _iq(m, "crank_joint")] - qs[:, _iq(m, "rocker_joint")]
    assert np.max(np.abs(diff)) > 0.1  # measured 0.82 rad


def test_fourbar_baumgarte_pulls_back_a_closure_error(fourbar):
    """An initial closure error decays as e0 (1 + w t) exp(-w t) with Kp = w^2, Kd = 2 w."""
    m = fourbar.model
    q0 = _parallelogram_q(m, THETA0)
    q0[_iq(m, "rocker_joint")] += 1e-3  # closure error 0.3 mm
    e0 = np.linalg.norm(fourbar.loop_residual(q0))
    t, qs, _, _, _ = _simulate(fourbar, q0, np.zeros(m.nv))
    w = math.sqrt(KP)
    for tk in (0.5, 1.0):
        k = int(round(tk / DT))
        expected = e0 * (1.0 + w * tk) * math.exp(-w * tk)
        # Measured relative deviation: 3.5e-11 at 0.5 s, 6.0e-10 at 1 s (RK4 error on
        # e'' + Kd e' + Kp e = 0, growing as the error shrinks towards round-off). The bound 1e-6
        # is > 1000x that, and still refuses a wrong gain: Kp doubled gives 0.89, Kd doubled 6.0,
        # a negative Kd 1.5e4 (measured).
        assert abs(np.linalg.norm(fourbar.loop_residual(qs[k])) - expected) < 1e-6 * expected
    _, qs0, _, _, _ = _simulate(fourbar, q0, np.zeros(m.nv), kp=0.0, kd=0.0)
    # No gains: the error is only transported, not corrected. Measured change after 2 s: 4.9e-14 m
    # (1.6e-10 of e0); bound 1e-6 e0 = 3e-10 m, far below the 3e-4 m the gains remove.
    assert abs(np.linalg.norm(fourbar.loop_residual(qs0[-1])) - e0) < 1e-6 * e0


CRANK_AZIMUTH = """
  <coupling name="crank_azimuth" type="azimuth">
    <joint name="crank_joint"/>
    <point link="crank" xyz="0 0 -0.3"/>
    <axis xyz="0 1 0"/>
    <reference xyz="0 0 -1"/>
  </coupling>
</robot>"""


ROCKER_AZIMUTH = """
  <coupling name="rocker_azimuth" type="azimuth">
    <joint name="rocker_joint"/>
    <point link="coupler" xyz="0.25 0 0.05"/>
    <axis xyz="0 2 0"/>
    <reference xyz="3 0 0"/>
  </coupling>
</robot>"""


def _fourbar_with(snippet: str) -> str:
    return _with(FOURBAR_TEXT, "</robot>", snippet)


def test_coupling_residual_matches_geometry():
    """The crank tip's azimuth about y from -z IS the crank angle: residuals 0 and q_r - q_c."""
    second = CRANK_AZIMUTH.replace("crank_azimuth", "rocker_vs_crank").replace(
        '<joint name="crank_joint"/>', '<joint name="rocker_joint"/>'
    )
    ccm = load_urdf(_fourbar_with(CRANK_AZIMUTH.replace("</robot>", second)), from_string=True)
    m = ccm.model
    assert ccm.constraint_dim() == 3 + 2 and len(ccm.coupling_frames) == 2
    assert [m.frames[f].name for f in ccm.coupling_frames] == [
        "crank_azimuth__point", "rocker_vs_crank__point"
    ]
    ic, ir = _iq(m, "crank_joint"), _iq(m, "rocker_joint")
    rng = np.random.default_rng(1)
    for _ in range(5):
        q = rng.uniform(-3.0, 3.0, m.nq)
        q[ir] = q[ic] + rng.uniform(-3.0, 3.0)
        expected = [0.0, q[ir] - q[ic]]
        assert np.allclose(ccm.coupling_residual(q), expected, atol=1e-14, rtol=0)
        q[ic] += 2.0 * math.pi  # the residual is wrapped to (-pi, pi]
        assert np.allclose(ccm.coupling_residual(q), expected, atol=1e-13, rtol=0)
        jac = np.zeros(m.nv)
        jac[[m.idx_vs[m.getJointId("crank_joint")], m.idx_vs[m.getJointId("rocker_joint")]]] = -1, 1
        assert np.allclose(ccm.coupling_jacobian(q), [np.zeros(m.nv), jac], atol=1e-14)


def test_coupling_jacobian_and_drift_match_finite_differences():
    """coupling_jacobian and coupling_drift agree with central differences of the residual."""
    ccm = load_urdf(_fourbar_with(ROCKER_AZIMUTH), from_string=True)
    c = ccm.couplings[0]
    assert np.allclose(c.axis, [0, 1, 0]) and np.allclose(c.reference, [1, 0, 0])  # normalised
    rng = np.random.default_rng(2)
    h = 1e-5
    for _ in range(5):
        q = rng.uniform(-1.0, 1.0, ccm.model.nq)
        v = rng.uniform(-2.0, 2.0, ccm.model.nv)
        jac = ccm.coupling_jacobian(q)
        fd = np.array(
            [(ccm.coupling_residual(q + h * e) - ccm.coupling_residual(q - h * e)) / (2 * h)
             for e in np.eye(ccm.model.nv)]
        ).T
        # Central differences, h = 1e-5: truncation h^2 |g'''| / 6 ~ 1e-10, round-off
        # eps |g| / h ~ 3e-11; measured max 2.1e-10. Bound 1e-8 (50x); entries are O(1).
        assert np.allclose(jac, fd, atol=1e-8, rtol=0)
        # along q(t) = q + v t (a = 0; the joints are revolute, nq = nv), g'' = drift
        g = [ccm.coupling_residual(q + s * h * 10 * v)[0] for s in (-1, 0, 1)]
        fd2 = (g[0] - 2 * g[1] + g[2]) / (h * 10) ** 2
        # Second difference, step s = 1e-4: round-off dominates, 4 eps |g| / s^2 <= 1.3e-7 for
        # |g| <= 3 rad; measured max 5.3e-8. Bound 1e-6 (7x the worst-case estimate); the drift
        # itself is 0.05..1.7 rad/s^2 here, so a missing or mis-signed term cannot pass.
        assert abs(ccm.coupling_drift(q, v)[0] - fd2) < 1e-6
