"""Tests of :mod:`tripod.loader`, the generic URDF + loop-closure loader.

1. An ordinary URDF from example-robot-data loads exactly as ``pin.buildModelFromUrdf`` loads it.
2. A parallelogram four-bar (``tests/data/fourbar.urdf``) closes and simulates correctly.
3. Each malformed loop/coupling raises ``LoopSpecificationError`` naming the element and problem.
4. ``parse_loops`` on a tiny string; the constraint models have ``LOOP_TYPES`` rows.
"""

from __future__ import annotations

import importlib.metadata
import math
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from tripod.exceptions import LoopSpecificationError, NonFiniteInputError, ParameterError
from tripod.loader import (
    LOOP_TYPES,
    AzimuthCoupling,
    ClosedChainModel,
    Loop,
    load_urdf,
    parse_loops,
)

DATA = Path(__file__).parent / "data"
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


# --------------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------------
def _erd_urdf(relative: str) -> Path:
    """Path of a URDF shipped by example-robot-data (6.x has no Python module, only files)."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        pytest.skip("example-robot-data is not installed (dev extra)")
    path = Path(str(dist.locate_file(f"cmeel.prefix/share/example-robot-data/robots/{relative}")))
    if not path.is_file():
        try:  # example-robot-data <= 4 shipped a Python module with getModelPath
            import example_robot_data as erd

            path = Path(erd.getModelPath(relative)) / relative.lstrip("/")
        except ImportError:
            pass
    if not path.is_file():
        pytest.skip(f"example-robot-data has no {relative}")
    return path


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


# --------------------------------------------------------------------------------------------
# 1. an ordinary URDF
# --------------------------------------------------------------------------------------------
ERD_ROBOTS = ["ur_description/urdf/ur5_robot.urdf", "panda_description/urdf/panda.urdf"]


@pytest.mark.parametrize("relative", ERD_ROBOTS)
def test_ordinary_urdf_loads_exactly_like_pinocchio(relative):
    """A URDF without loops gives the very model of pin.buildModelFromUrdf, field by field."""
    path = _erd_urdf(relative)
    ref = pin.buildModelFromUrdf(str(path))
    ccm = load_urdf(path)
    m = ccm.model
    assert (m.name, m.nq, m.nv, m.njoints, m.nframes) == (
        ref.name, ref.nq, ref.nv, ref.njoints, ref.nframes
    )
    assert list(m.names) == list(ref.names)
    assert [j.shortname() for j in m.joints] == [j.shortname() for j in ref.joints]
    assert list(m.parents) == list(ref.parents)
    for a, b in zip(m.jointPlacements, ref.jointPlacements, strict=True):
        assert np.array_equal(a.homogeneous, b.homogeneous)
    for a, b in zip(m.inertias, ref.inertias, strict=True):
        assert np.array_equal(a.toDynamicParameters(), b.toDynamicParameters())
    for attr in ("lowerPositionLimit", "upperPositionLimit", "velocityLimit", "effortLimit",
                 "damping", "friction", "armature"):
        assert np.array_equal(getattr(m, attr), getattr(ref, attr)), attr
    assert [(f.name, f.type, f.parentJoint, f.parentFrame) for f in m.frames] == [
        (f.name, f.type, f.parentJoint, f.parentFrame) for f in ref.frames
    ]
    for a, b in zip(m.frames, ref.frames, strict=True):
        assert np.array_equal(a.placement.homogeneous, b.placement.homogeneous), a.name
    assert np.array_equal(m.gravity.vector, ref.gravity.vector)
    assert m == ref  # Pinocchio's own operator== over every remaining field
    assert ccm.loops == () and ccm.couplings == () and ccm.constraint_dim() == 0
    assert len(ccm.constraint_models()) == 0


def test_ordinary_urdf_from_string_equals_from_path():
    """Loading the text with from_string=True gives the same model as loading the file."""
    path = _erd_urdf(ERD_ROBOTS[0])
    assert load_urdf(path.read_text(), from_string=True).model == load_urdf(path).model


def test_gravity_override_and_validation():
    """gravity replaces model.gravity.linear; a wrong shape or NaN is refused by name."""
    ccm = load_urdf(FOURBAR, gravity=(0.0, 0.0, 9.81))
    assert np.array_equal(ccm.model.gravity.linear, [0.0, 0.0, 9.81])
    with pytest.raises(ParameterError, match="gravity"):
        load_urdf(FOURBAR, gravity=(0.0, 9.81))
    with pytest.raises(NonFiniteInputError, match="gravity"):
        load_urdf(FOURBAR, gravity=(0.0, float("nan"), 9.81))


# --------------------------------------------------------------------------------------------
# 2. the four-bar
# --------------------------------------------------------------------------------------------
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


# --------------------------------------------------------------------------------------------
# couplings
# --------------------------------------------------------------------------------------------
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


# --------------------------------------------------------------------------------------------
# 3. error cases
# --------------------------------------------------------------------------------------------
PRED = '<predecessor link="coupler"><origin xyz="0.5 0 0" rpy="0 0 0"/></predecessor>'
SUCC = '<successor link="rocker_tip"><origin xyz="0 0 0" rpy="0 0 0"/></successor>'
LOOP_OPEN = '<loop name="fourbar_closure" type="spherical">'
LOOP_CASES = {
    # id: (old, new, fragments the message must contain)
    "missing_link": ('predecessor link="coupler"', 'predecessor link="couplr"',
                     ["'fourbar_closure'", "<predecessor link>", "'couplr'", "'coupler'"]),
    "missing_successor_link": ('successor link="rocker_tip"', 'successor link="no_such"',
                               ["'fourbar_closure'", "<successor link>", "'no_such'", "'rocker'"]),
    "bad_type": ('type="spherical"', 'type="ball"',
                 ["'fourbar_closure'", "'ball'", "'fixed'", "'spherical'"]),
    "close_type": ('type="spherical"', 'type="Spherical"', ["did you mean 'spherical'"]),
    "urdf_plus_type": ('type="spherical"', 'type="revolute"',
                       ["'fourbar_closure'", "not supported", "'spherical'"]),
    "missing_type": (LOOP_OPEN, '<loop name="fourbar_closure">',
                     ["'fourbar_closure'", "'type'", "'spherical'"]),
    "missing_name": (LOOP_OPEN, '<loop type="spherical">', ["1st <loop>", "'name'"]),
    "short_xyz": (PRED, PRED.replace('xyz="0.5 0 0"', 'xyz="0.5 0"'),
                  ["'fourbar_closure'", "<predecessor>: <origin xyz>", "'0.5 0'", "3 finite"]),
    "text_xyz": (PRED, PRED.replace('xyz="0.5 0 0"', 'xyz="0.5 0 zero"'),
                 ["'fourbar_closure'", "<origin xyz>", "3 finite"]),
    "inf_xyz": (PRED, PRED.replace('xyz="0.5 0 0"', 'xyz="0.5 inf 0"'),
                ["'fourbar_closure'", "<origin xyz>", "finite"]),
    "nan_rpy": ('<origin xyz="0 0 0" rpy="0 0 0"/></successor>',
                '<origin xyz="0 0 0" rpy="0 nan 0"/></successor>',
                ["'fourbar_closure'", "<successor>: <origin rpy>", "'0 nan 0'", "finite"]),
    "missing_predecessor": (PRED, "", ["'fourbar_closure'", "missing <predecessor>"]),
    "missing_successor": (SUCC, "", ["'fourbar_closure'", "missing <successor>"]),
    "two_predecessors": (PRED, PRED + PRED, ["'fourbar_closure'", "2 <predecessor>"]),
    "predecessor_without_link": (PRED, "<predecessor/>",
                                 ["'fourbar_closure'", "<predecessor>", "'link'"]),
    "two_origins": (PRED, PRED.replace("</predecessor>", '<origin xyz="0 0 0"/></predecessor>'),
                    ["'fourbar_closure'", "<predecessor>", "2 <origin>"]),
    "zero_axis": ('<axis xyz="0 1 0"/>\n  </loop>', '<axis xyz="0 0 0"/>\n  </loop>',
                  ["'fourbar_closure'", "<axis xyz>", "zero"]),
    "same_link": ('successor link="rocker_tip"', 'successor link="coupler"',
                  ["'fourbar_closure'", "same link", "'coupler'"]),
    "same_joint": ('predecessor link="coupler"', 'predecessor link="rocker"',
                   ["'fourbar_closure'", "'rocker'", "'rocker_tip'", "same joint"]),
    "duplicate_name": ("</robot>", f"  {LOOP_OPEN}{PRED}{SUCC}</loop>\n</robot>",
                       ["'fourbar_closure'", "duplicate"]),
    "duplicate_with_coupling": ("</robot>", CRANK_AZIMUTH.replace("crank_azimuth",
                                                                  "fourbar_closure"),
                                ["coupling 'fourbar_closure'", "duplicate", "<loop>"]),
    "frame_name_clash": ('<link name="ground"/>',
                         '<link name="ground"/><link name="fourbar_closure__successor"/>'
                         '<joint name="clash" type="fixed"><parent link="ground"/>'
                         '<child link="fourbar_closure__successor"/></joint>',
                         ["'fourbar_closure'", "'fourbar_closure__successor'", "already exists"]),
}


@pytest.mark.parametrize("case", sorted(LOOP_CASES))
def test_malformed_loop_is_refused_with_a_clear_message(case):
    """Each malformed <loop> variant raises LoopSpecificationError naming loop and problem."""
    old, new, fragments = LOOP_CASES[case]
    text = _with(FOURBAR_TEXT, old, new)
    with pytest.raises(LoopSpecificationError) as info:
        load_urdf(text, from_string=True)
    message = str(info.value)
    missing = [f for f in fragments if f not in message]
    assert not missing, f"message {message!r} lacks {missing}"


COUPLING_CASES = {
    "missing_joint": ('<joint name="crank_joint"/>', '<joint name="crank_jont"/>',
                      ["'crank_azimuth'", "<joint name>", "'crank_jont'", "'crank_joint'"]),
    "fixed_joint": ('<joint name="crank_joint"/>', '<joint name="rocker_tip_joint"/>',
                    ["'crank_azimuth'", "'rocker_tip_joint'", "'fixed'", "1-DoF revolute"]),
    "no_joint_element": ('<joint name="crank_joint"/>', "", ["'crank_azimuth'", "missing <joint>"]),
    "joint_without_name": ('<joint name="crank_joint"/>', "<joint/>",
                           ["'crank_azimuth'", "<joint>", "'name'"]),
    "missing_point_link": ('<point link="crank"', '<point link="cranc"',
                           ["'crank_azimuth'", "<point link>", "'cranc'", "'crank'"]),
    "no_point": ('<point link="crank" xyz="0 0 -0.3"/>', "",
                 ["'crank_azimuth'", "missing <point>"]),
    "bad_point_xyz": ('<point link="crank" xyz="0 0 -0.3"/>',
                      '<point link="crank" xyz="0 0 -0.3 1"/>',
                      ["'crank_azimuth'", "<point xyz>", "3 finite"]),
    "bad_type": ('type="azimuth"', 'type="gear"', ["'crank_azimuth'", "'gear'", "'azimuth'"]),
    "zero_axis": ('<axis xyz="0 1 0"/>\n    <reference', '<axis xyz="0 0 0"/>\n    <reference',
                  ["'crank_azimuth'", "<axis xyz>", "zero"]),
    "no_reference": ('<reference xyz="0 0 -1"/>', "", ["'crank_azimuth'", "missing <reference>"]),
    "reference_without_xyz": ('<reference xyz="0 0 -1"/>', "<reference/>",
                              ["'crank_azimuth'", "<reference xyz>", "missing"]),
    "parallel_reference": ('<reference xyz="0 0 -1"/>', '<reference xyz="0 -2 0"/>',
                           ["'crank_azimuth'", "parallel"]),
    "oblique_reference": ('<reference xyz="0 0 -1"/>', '<reference xyz="0 0.1 -1"/>',
                          ["'crank_azimuth'", "perpendicular"]),
}


@pytest.mark.parametrize("case", sorted(COUPLING_CASES))
def test_malformed_coupling_is_refused_with_a_clear_message(case):
    """Each malformed <coupling> variant raises LoopSpecificationError naming it and the problem."""
    old, new, fragments = COUPLING_CASES[case]
    text = _with(_fourbar_with(CRANK_AZIMUTH), old, new)
    with pytest.raises(LoopSpecificationError) as info:
        load_urdf(text, from_string=True)
    message = str(info.value)
    missing = [f for f in fragments if f not in message]
    assert not missing, f"message {message!r} lacks {missing}"


def test_coupling_on_a_continuous_joint_is_refused():
    """A continuous joint (nq = 2) cannot carry an azimuth coupling: the message says why."""
    text = _with(_fourbar_with(CRANK_AZIMUTH), 'name="crank_joint" type="revolute"',
                 'name="crank_joint" type="continuous"')
    with pytest.raises(LoopSpecificationError, match=r"'crank_azimuth'.*'continuous'.*nq=2"):
        load_urdf(text, from_string=True)


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ('<sdf version="1.6"><model name="m"/></sdf>', "root element is <sdf>, expected <robot>"),
        ("<robot name='x'><link name='a'></robot>", "not well-formed XML"),
        (_with(FOURBAR_TEXT, '<parent link="crank"/>', '<parent link="nolink"/>'),
         "Pinocchio could not build"),
    ],
    ids=["not_a_robot", "not_xml", "broken_tree"],
)
def test_non_urdf_documents_are_refused(text, fragment):
    """An XML that is not a URDF robot, or that Pinocchio cannot build, is refused clearly."""
    with pytest.raises(LoopSpecificationError, match=fragment):
        load_urdf(text, from_string=True)


def test_missing_file_hints_at_from_string():
    """Passing XML text without from_string=True raises FileNotFoundError with a hint."""
    with pytest.raises(FileNotFoundError, match="from_string=True"):
        load_urdf(FOURBAR_TEXT)


def test_nested_loop_is_ignored_with_a_warning():
    """A <loop> that is not a direct child of <robot> is ignored, with a UserWarning."""
    nested = f"<gazebo>{LOOP_OPEN.replace('fourbar_closure', 'stray')}{PRED}{SUCC}</loop></gazebo>"
    text = _with(FOURBAR_TEXT, "</robot>", nested + "\n</robot>")
    with pytest.warns(UserWarning, match="'stray'.*not a direct child of <robot>"):
        loops, _ = parse_loops(text)
    assert [lp.name for lp in loops] == ["fourbar_closure"]


# --------------------------------------------------------------------------------------------
# 4. parse_loops and constraint models
# --------------------------------------------------------------------------------------------
TINY = """<robot name="tiny">
  <loop name="ball" type="spherical">
    <predecessor link="a"><origin xyz="1 2 3" rpy="0.1 0.2 0.3"/></predecessor>
    <successor link="b"/>
  </loop>
  <loop name="weld" type="fixed">
    <predecessor link="b"><origin xyz="0 0 1"/></predecessor>
    <successor link="c"><origin rpy="0 0 1.5707963267948966"/></successor>
    <axis xyz="0 0 2"/>
  </loop>
  <coupling name="az" type="azimuth">
    <joint name="j"/><point link="c" xyz="0.1 0 0"/><axis xyz="0 1 0"/><reference xyz="0 0 1"/>
  </coupling>
</robot>"""


def test_parse_loops_on_a_tiny_string():
    """parse_loops reads names, types, links, URDF-convention origins, unit axes and defaults."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        loops, couplings = parse_loops(TINY)
    assert [(lp.name, lp.type, lp.predecessor_link, lp.successor_link) for lp in loops] == [
        ("ball", "spherical", "a", "b"), ("weld", "fixed", "b", "c")
    ]
    ball, weld = loops
    assert np.array_equal(ball.predecessor_origin.translation, [1.0, 2.0, 3.0])
    assert np.allclose(ball.predecessor_origin.rotation, pin.rpy.rpyToMatrix(0.1, 0.2, 0.3),
                       atol=1e-15)
    assert ball.successor_origin.isIdentity()  # no <origin>: identity
    assert np.array_equal(ball.axis, [1.0, 0.0, 0.0])  # no <axis>: URDF default
    assert np.array_equal(weld.axis, [0.0, 0.0, 1.0])  # normalised
    assert np.allclose(weld.successor_origin.rotation @ [1, 0, 0], [0, 1, 0], atol=1e-15)
    assert couplings == (
        AzimuthCoupling("az", "j", "c", np.array([0.1, 0, 0]), np.array([0, 1.0, 0]),
                        np.array([0, 0, 1.0])),
    )
    assert isinstance(ball, Loop) and not ball.axis.flags.writeable


TINY_TREE = """
  <link name="a"/>
  <joint name="ja" type="revolute"><parent link="a"/><child link="b"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <link name="b"><inertial><mass value="1"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="j" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0 0 1"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <link name="c"><inertial><mass value="1"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
</robot>"""


@pytest.mark.parametrize("reference_frame", [pin.LOCAL, pin.LOCAL_WORLD_ALIGNED])
def test_constraint_models_have_loop_types_rows(reference_frame):
    """One constraint per loop: CONTACT_3D/6D with LOOP_TYPES rows, joint1 = predecessor side."""
    ccm = load_urdf(_with(TINY, "</robot>", TINY_TREE), from_string=True)
    m = ccm.model
    cms = ccm.constraint_models(reference_frame)
    assert isinstance(cms, pin.StdVec_RigidConstraintModel) and len(cms) == 2
    data = m.createData()
    pin.computeJointJacobians(m, data, np.zeros(m.nq))
    cds = ccm.constraint_datas(cms)
    for cm, cd, loop, (f1, f2) in zip(cms, cds, ccm.loops, ccm.loop_frames, strict=True):
        assert cm.name == loop.name
        assert cm.residualSize() == LOOP_TYPES[loop.type]
        cm.calc(m, data, cd)
        assert pin.getConstraintJacobian(m, data, cm, cd).shape == (LOOP_TYPES[loop.type], m.nv)
        assert cm.joint1_id == m.frames[f1].parentJoint and cm.joint2_id == m.frames[f2].parentJoint
        assert cm.joint1_placement == m.frames[f1].placement
        assert cm.joint2_placement == m.frames[f2].placement
        assert cm.reference_frame == reference_frame
    assert [cm.type for cm in cms] == [pin.ContactType.CONTACT_3D, pin.ContactType.CONTACT_6D]
    assert ccm.constraint_dim() == 3 + 6 + 1
    # the predecessor frame of "ball" is link a (the world) composed with its origin
    assert np.array_equal(m.frames[ccm.loop_frames[0][0]].placement.translation, [1.0, 2.0, 3.0])
    with pytest.raises(ParameterError, match="reference_frame"):
        ccm.constraint_models(pin.WORLD)
