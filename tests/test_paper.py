"""The paper's analytic route (:mod:`tripod.paper`) checked equation by equation.

Each test names the equation(s) it checks; ``docs/errata.md`` cites them. The numbers are those of
:func:`tripod.paper.evidence` (printed by ``python -m tripod.paper --report``), computed once per
module: the printed and the corrected formula against the Pinocchio model, along the packaging
move and at random consistent states.

Tolerances (SI):

* ``ROUND``: 1e-12 for kinematic quantities of order 1 (m, rad, dimensionless): a few tens of
  floating-point operations at eps = 2.2e-16 give ~1e-14; a factor 100 of margin.
* ``FORCE``: 1e-10 N (or N m) for forces and generalized forces: |F| <= 300 N at the random
  states and cond(A) <= 13 give cond * eps * |F| ~ 1e-12 N; a factor 100 of margin.
* ``ENERGY``: 1e-12 J (energies below 200 J, eps * 200 J = 4e-14 J, plus the same margin).
* ``FD``: 1e-8 for central differences with h = 1e-6: truncation h^2 |f'''| / 6 ~ 1e-12 plus
  cancellation eps |f| / h ~ 2e-10.
"""

from __future__ import annotations

import inspect
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import tripod
from tripod import paper
from tripod.exceptions import NonFiniteInputError, TripodError
from tripod.kinematics import check_point
from tripod.parameters import Parameters

ROUND = 1e-12
FORCE = 1e-10
ENERGY = 1e-12
FD = 1e-8

PARAMS = Parameters()
G, PSI, AL, BE = 9, 10, 11, 12


@pytest.fixture(scope="module")
def ev():
    """The evidence of :func:`tripod.paper.evidence` (move: 161 samples, 24 random states)."""
    return paper.evidence(PARAMS)


def _row(ev, eq, quantity_start):
    rows = [r for r in ev["rows"] if r["eq"] == eq and r["quantity"].startswith(quantity_start)]
    assert len(rows) == 1, (eq, quantity_start)
    return rows[0]


def _err(ev, key, where):
    return ev["errors"][f"{key}|{where}"]


def _rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _rigid_body_T(params, q, v, order, ig):
    """Rigid-body kinetic energy from angular velocities and c.o.m. velocities (no formula of the
    paper): legs, node, gripper links for the joint order ``"spec"`` (psi about y, then alpha
    about x) or ``"paper"`` (alpha about x, then psi about y), principal inertias ``ig`` with the
    paper's labels."""
    T = 0.0
    ex, ey = np.eye(3)[0], np.eye(3)[1]
    for i in range(3):
        d, p, ll = q[i], q[3 + i], q[13 + i]
        dd, dp, dl = v[i], v[3 + i], v[13 + i]
        R = _rx(p) @ _ry(d)
        w = dp * ex + dd * (_rx(p) @ ey)
        wb = R.T @ w
        u = R[:, 2]
        T += 0.5 * params.I_k * (wb[0] ** 2 + wb[1] ** 2)                   # housing, pivot
        vc = dl * u + (ll - 0.5 * params.l0) * np.cross(w, u)               # rod c.o.m.
        T += 0.5 * params.m_rod * vc @ vc + 0.5 * params.I_r * (wb[0] ** 2 + wb[1] ** 2)
    pd = v[6:9]
    T += 0.5 * params.total_node_mass * pd @ pd
    g, psi, al, be = q[G:13]
    dg, dps, dal, dbe = v[G:13]
    T += 0.5 * ig["I4z"] * dg**2
    R4 = _ry(g)
    if order == "spec":
        R5 = R4 @ _ry(psi)
        w5 = (dg + dps) * ey
        R6 = R5 @ _rx(al)
        w6 = w5 + dal * R5[:, 0]
        d5, d6 = (ig["I5x"], ig["I5y"], ig["I5z"]), (ig["I6x"], ig["I6y"], ig["I6z"])
    else:
        R5 = R4 @ _rx(al)
        w5 = dg * ey + dal * R4[:, 0]
        R6 = R5 @ _ry(psi)
        w6 = w5 + dps * R5[:, 1]
        d5, d6 = (ig["I5z"], ig["I5x"], ig["I5y"]), (ig["I6y"], ig["I6z"], ig["I6x"])
    R7 = R6 @ _rz(be)
    a = R6[:, 2]
    w7 = w6 + dbe * a
    for R, w, diag in ((R5, w5, d5), (R6, w6, d6), (R7, w7, (ig["Ibx"], ig["Iby"], ig["Ibz"]))):
        wb = R.T @ w
        T += 0.5 * wb @ (np.asarray(diag) * wb)
    for m, lc in ((PARAMS.m6, PARAMS.l_c6), (PARAMS.m7, PARAMS.l_c7), (PARAMS.m_w, PARAMS.l_cw)):
        vc = pd + lc * np.cross(w6, a)
        T += 0.5 * m * (vc @ vc - pd @ pd)    # 0.5 m |v_M|^2 is already in the lumped term
    return T


def _mass(T, q):
    """Mass matrix of a quadratic kinetic energy T(q, v) by polarization."""
    E = np.eye(16)
    M = np.empty((16, 16))
    for i in range(16):
        for j in range(16):
            M[i, j] = T(q, E[i] + E[j]) - T(q, E[i]) - T(q, E[j])
    return M


def _random_full_state(rng, gripper=True):
    p = paper.random_points(PARAMS, 1, seed=int(rng.integers(1 << 31)))[0]
    s = paper.kinematic_state(PARAMS, p, rng.uniform(-0.3, 0.3, 3), np.zeros(3))
    q, v = s.q.copy(), s.v.copy()
    if gripper:
        q[PSI:13] = rng.uniform(-1.0, 1.0, 3)
        v[PSI:13] = rng.uniform(-2.0, 2.0, 3)
    return q, v


def _anisotropic(rng):
    ig = dict(paper.gripper_inertias(PARAMS))
    for body in ("4", "5", "6", "7", "w"):
        for ax in "xyz":
            ig[f"I{body}{ax}"] = rng.uniform(0.0005, 0.01)
    for ax in "xyz":
        ig[f"Ib{ax}"] = ig[f"I7{ax}"] + ig[f"Iw{ax}"]
    return ig


# ------------------------------------------------------------------------------------------------
# (1)-(5): geometry, constraints, Jacobian
# ------------------------------------------------------------------------------------------------
def test_eq1_direction_cosines(ev):
    """(1) is R_i^T of R_i = Rx(phi) Ry(delta): equal to Pinocchio's leg rotation, orthonormal,
    row 3 the leg axis u_i."""
    assert _row(ev, "(1)", "direction")["corrected"] < ROUND
    for d, p in ((0.3, -0.2), (-1.0, 0.7), (0.0, 0.0)):
        a = paper.direction_cosines(d, p)
        np.testing.assert_allclose(a, (_rx(p) @ _ry(d)).T, atol=ROUND)
        np.testing.assert_allclose(a @ a.T, np.eye(3), atol=ROUND)
        np.testing.assert_allclose(a[2], [math.sin(d), -math.cos(d) * math.sin(p),
                                          math.cos(d) * math.cos(p)], atol=ROUND)


def test_eq2_eq3_lengths_and_gamma(ev):
    """(2) and (3): leg lengths and gamma = arctg(x/z) equal Pinocchio's IK (move and random)."""
    for eq in ("(2)", "(3)"):
        r = ev["rows"][[x["eq"] for x in ev["rows"]].index(eq)]
        assert max(r["printed_move"], r["printed_random"]) < ROUND


def test_eq4_constraints_vanish_at_pinocchio_poses(ev):
    """f_1..f_10 of (4) vanish at Pinocchio's IK poses and at the paper's own kinematic states,
    and each f_k responds to its own coordinates off the mechanism."""
    r = _row(ev, "(4)", "max |f_k|")
    assert max(r["printed_move"], r["printed_random"]) < ROUND
    rng = np.random.default_rng(3)
    for p in paper.random_points(PARAMS, 10, seed=5):
        s = paper.kinematic_state(PARAMS, p, rng.uniform(-0.3, 0.3, 3), rng.uniform(-3, 3, 3))
        assert np.abs(paper.constraints(PARAMS, s.q)).max() < ROUND
        J = paper.constraint_jacobian(PARAMS, s.q)
        # second time derivative of f along the motion: J a + drift = 0
        assert np.abs(J @ s.a + paper.constraint_drift(PARAMS, s.q, s.v)).max() < 1e-11
        for k in range(10):
            dq = 1e-3 * np.sign(J[k]) * (np.abs(J[k]) > 0)
            assert abs(paper.constraints(PARAMS, s.q + dq)[k]) > 1e-5


def test_eq4_jacobian_and_drift_vs_finite_differences(ev):
    """The analytic 10x16 Jacobian matches central differences; so does the drift (dJ/dt) v."""
    r = _row(ev, "(4)", "analytic Jacobian")
    assert max(r["printed_move"], r["printed_random"]) < FD
    rng = np.random.default_rng(4)
    h = 1e-6
    for _ in range(10):
        q, v = _random_full_state(rng)
        dJ = (paper.constraint_jacobian(PARAMS, q + h * v)
              - paper.constraint_jacobian(PARAMS, q - h * v)) / (2 * h)
        np.testing.assert_allclose(paper.constraint_drift(PARAMS, q, v), dJ @ v, atol=FD)


def test_eq5_b_coefficients_are_jacobian_transpose(ev):
    """b_1..b_16 as printed are the lambda-weighted columns of (df/dq)^T that (5) requires, and the
    10x10 lambda-system is the transposed Jacobian of (4) in the first ten coordinates (as stated
    before (15))."""
    r = _row(ev, "(5)", "b_1..b_16")
    assert max(r["printed_move"], r["printed_random"]) < ROUND
    s = paper.kinematic_state(PARAMS, np.array([0.1, 0.07, 0.95]), np.zeros(3), np.zeros(3))
    np.testing.assert_allclose(paper.system_matrix(PARAMS, s.q),
                               paper.constraint_jacobian(PARAMS, s.q)[:, :10].T, atol=ROUND)


# ------------------------------------------------------------------------------------------------
# (6), the reduced inertias, the potential energy
# ------------------------------------------------------------------------------------------------
def test_eq6_kinetic_energy_vs_pinocchio(ev):
    """(6) as printed is off by up to 18 % of T against Pinocchio's full model; the corrected
    closed form (SPEC convention) agrees to round-off, energy and every mass-matrix entry."""
    assert _row(ev, "(6)", "kinetic energy vs Pinocchio (full)")["corrected"] < ENERGY
    assert _row(ev, "(6)", "mass-matrix")["corrected"] < ENERGY
    assert _row(ev, "(6)", "kinetic energy vs Pinocchio (full)")["printed_random"] > 1e-2
    assert _row(ev, "(6)", "kinetic energy vs Pinocchio, relative")["printed_random"] > 0.05


def test_reduced_inertias_vs_pinocchio(ev):
    """I_gamma, I_alpha, I_psi below (6) differ from Pinocchio's mass matrix (SPEC convention);
    I_beta = I_betaz (not printed) is right; the corrected ones are its diagonal."""
    for name in ("I_gamma", "I_alpha", "I_psi", "I_beta"):
        r = _row(ev, "below (6)", name)
        assert r["corrected"] < ROUND
    for name in ("I_gamma", "I_alpha", "I_psi"):
        assert _row(ev, "below (6)", name)["printed_random"] > 1e-3
    assert _row(ev, "below (6)", "I_beta")["printed_random"] < ROUND


def test_potential_energy_vs_pinocchio(ev):
    """The printed P lacks cos(alpha) in its gripper term under the SPEC convention (0.15 J); the
    corrected one matches Pinocchio; the printed one is exact for the paper's joint order."""
    r = _row(ev, "P", "potential")
    assert r["corrected"] < 1e-10          # |V| ~ 180 J: eps * 180 J * 100
    assert r["printed_random"] > 1e-2
    rng = np.random.default_rng(6)
    for _ in range(10):
        q, _ = _random_full_state(rng)
        a = _ry(q[G]) @ _rx(q[AL]) @ _ry(q[PSI]) @ np.array([0.0, 0.0, 1.0])
        legs = sum((0.5 * PARAMS.m_housing * PARAMS.l0
                    + PARAMS.m_rod * (q[13 + i] - 0.5 * PARAMS.l0))
                   * PARAMS.g * math.cos(q[i]) * math.cos(q[3 + i]) for i in range(3))
        P = -PARAMS.g * (PARAMS.total_node_mass * q[8] + PARAMS.gripper_moment * a[2]) - legs
        assert abs(paper.potential_energy(PARAMS, q, printed=True) - P) < 1e-10
    assert _row(ev, "P", "printed vs P in the order")["printed_random"] < 1e-10


def test_printed_6_fits_joint_order_gamma_alpha_psi_beta(ev):
    """Against a rigid-body computation with anisotropic inertias: printed (6) equals the joint
    order gamma -> alpha -> psi -> beta exactly at beta = 0; for beta != 0 it differs in exactly
    the three link-7/payload coefficients I_gamma, (alpha' gamma'), (gamma' psi'); the corrected
    paper-order closed form and the corrected SPEC form equal their rigid bodies."""
    assert _row(ev, "(6)", "printed vs (6) in the order")["printed_random"] < 1e-14
    assert _row(ev, "(6)", "same, beta != 0, all entries")["printed_random"] < 1e-14
    assert _row(ev, "(6)", "same, beta != 0, the entries")["printed_random"] > 1e-4
    rng = np.random.default_rng(7)
    names = paper.COORDINATES
    for _ in range(4):
        ig = _anisotropic(rng)
        q, _ = _random_full_state(rng)

        def ref(qq, vv, ig=ig):
            return _rigid_body_T(PARAMS, qq, vv, "paper", ig)

        def printed(qq, vv, ig=ig):
            return paper.kinetic_energy(PARAMS, qq, vv, printed=True, inertias=ig)

        def fixed(qq, vv, ig=ig):
            return paper.kinetic_energy_paper_order(PARAMS, qq, vv, ig)

        Mref, Mpr, Mfix = _mass(ref, q), _mass(printed, q), _mass(fixed, q)
        np.testing.assert_allclose(Mfix, Mref, atol=1e-14)
        bad = {(names[i], names[j]) for i in range(16) for j in range(i, 16)
               if abs(Mpr[i, j] - Mref[i, j]) > 1e-14}
        assert bad == {("gamma", "gamma"), ("gamma", "psi"), ("gamma", "alpha")}
        q0 = q.copy()
        q0[BE] = 0.0
        np.testing.assert_allclose(_mass(printed, q0), _mass(ref, q0), atol=1e-14)
    iso = paper.gripper_inertias(PARAMS)
    for _ in range(4):
        q, v = _random_full_state(rng)
        assert abs(paper.kinetic_energy(PARAMS, q, v, printed=False)
                   - _rigid_body_T(PARAMS, q, v, "spec", iso)) < ENERGY


def _servo_torque_psi(order, q, v, a):
    """T_psi = d/dt dT/dpsi' - dT/dpsi + dV/dpsi from the rigid-body T of a joint order (central
    differences of its polarized mass matrix; V's psi-derivative vanishes at alpha = 0,
    gamma + psi = 0)."""
    iso = paper.gripper_inertias(PARAMS)

    def T(qq, vv):
        return _rigid_body_T(PARAMS, qq, vv, order, iso)

    h = 1e-5
    e = np.zeros(16)
    e[PSI] = h
    Mdot = (_mass(T, q + h * v) - _mass(T, q - h * v)) / (2 * h)
    dM = (_mass(T, q + e) - _mass(T, q - e)) / (2 * h)
    return (Mdot @ v + _mass(T, q) @ a)[PSI] - 0.5 * v @ dM @ v


def test_printed_6_and_13_cannot_be_reconciled(ev):
    """No joint order reconciles (6)'s beta-dependence or (13)'s T_psi: with isotropic link 7 and
    payload (centres on the beta axis) T cannot depend on beta, yet printed (6) does; and the
    Lagrange psi-equation of either order gives T_psi = I_l x_M'' on the move (as Pinocchio
    does), which (13) lacks."""
    r = _row(ev, "(6)", "dT/dbeta")
    assert r["printed_random"] > 1e-4 and r["corrected"] < 1e-9
    rng = np.random.default_rng(8)
    iso = paper.gripper_inertias(PARAMS)
    h = 1e-6
    worst = 0.0
    for _ in range(6):
        q, v = _random_full_state(rng)
        e = np.zeros(16)
        e[BE] = h
        for order in ("spec", "paper"):
            dT = (_rigid_body_T(PARAMS, q + e, v, order, iso)
                  - _rigid_body_T(PARAMS, q - e, v, order, iso)) / (2 * h)
            assert abs(dT) < 1e-9
        dTp = (paper.kinetic_energy(PARAMS, q + e, v, printed=True)
               - paper.kinetic_energy(PARAMS, q - e, v, printed=True)) / (2 * h)
        worst = max(worst, abs(dTp))
    assert worst > 1e-4
    full = tripod.Tripod("full")
    t = 0.3 * PARAMS.tau
    p, dp, ddp = (x[0] for x in paper.packaging_path(PARAMS, t))
    s = paper.kinematic_state(PARAMS, p, dp, ddp)
    res = full.inverse_dynamics(*full.state_from_point(p, dp, ddp))
    expected = PARAMS.gripper_moment * ddp[0]
    assert res.servo_torques[0] == pytest.approx(expected, abs=FORCE)
    for order in ("spec", "paper"):
        assert _servo_torque_psi(order, s.q, s.v, s.a) == pytest.approx(expected, abs=1e-7)
    printed = paper.servo_torques(PARAMS, s.q, s.v, s.a, printed=True)[0]
    assert abs(printed - expected) > 0.9 * abs(expected) > 0.01


# ------------------------------------------------------------------------------------------------
# (7)-(14)
# ------------------------------------------------------------------------------------------------
def test_eq7_packaging_path(ev):
    """(7) with c = -a x0 equals the project's PackagingParabola, starts and ends at the SPEC
    points, and starts and ends at rest with zero acceleration."""
    assert _row(ev, "(7)", "(p, p', p'')")["printed_move"] < ROUND
    p, dp, ddp = paper.packaging_path(PARAMS, [0.0, PARAMS.tau])
    np.testing.assert_allclose(p[0], [PARAMS.x0, PARAMS.y0, PARAMS.z0], atol=ROUND)
    np.testing.assert_allclose(p[1], [PARAMS.xk, PARAMS.y0, PARAMS.zk], atol=ROUND)
    np.testing.assert_allclose(dp, 0.0, atol=ROUND)
    np.testing.assert_allclose(ddp, 0.0, atol=ROUND)


def test_eq8_14_left_hand_sides_vs_pinocchio(ev):
    """Rows (8)-(12), (14) against Pinocchio's rnea (+ xi l'): corrected to round-off; printed
    (8), (9) (no l_i' in the Coriolis term) are off on the move, printed (11) (no M y'') only
    where y'' != 0; (10), (12), (14) check out as printed."""
    for eq in ("(8)", "(9)", "(10)", "(11)", "(12)", "(14)"):
        assert _row(ev, eq, "left-hand side")["corrected"] < FORCE
    for eq in ("(10)", "(12)", "(14)"):
        r = _row(ev, eq, "left-hand side")
        assert max(r["printed_move"], r["printed_random"]) < FORCE
    for eq in ("(8)", "(9)"):
        assert _row(ev, eq, "left-hand side")["printed_move"] > 0.1
    r = _row(ev, "(11)", "left-hand side")
    assert r["printed_move"] < FORCE and r["printed_random"] > 1.0


def test_eq13_servo_torques_vs_pinocchio(ev):
    """(13): printed T_psi = (I_4z + I_5x + I_6z) psi'' misses I_l x_M'' (the whole torque on the
    move); T_alpha = 0 holds only for y'' = 0; T_beta = 0 holds; corrected ones are exact."""
    for name in ("T_psi", "T_alpha", "T_beta"):
        assert _row(ev, "(13)", name)["corrected"] < FORCE
    peak = ev["peaks"]["|T_psi| (N m)"]
    assert _row(ev, "(13)", "T_psi")["printed_move"] > 0.9 * peak
    r = _row(ev, "(13)", "T_alpha")
    assert r["printed_move"] < FORCE and r["printed_random"] > 0.1
    r = _row(ev, "(13)", "T_beta")
    assert max(r["printed_move"], r["printed_random"]) < FORCE


def test_full_model_simplification(ev):
    """The reduced route's lambda_10 = 0 against Pinocchio's full model costs at most 0.1 N on the
    move (the paper's simplification); with the node's gamma equation the route is exact."""
    r = _row(ev, "(13)", "lambda_10 = 0")
    assert 1e-3 < r["printed_move"] < 0.1
    assert r["corrected"] < FORCE
    assert _row(ev, "(16)-(18)", "F vs Pinocchio full")["corrected"] < FORCE


# ------------------------------------------------------------------------------------------------
# (15)-(18)
# ------------------------------------------------------------------------------------------------
def test_eq15_cramer_and_lu_vs_exact(ev):
    """(15): along the move (cond ~ 12) Cramer and LU both agree with the exact solution to
    round-off; towards z_M -> 0 LU stays at round-off while Cramer loses digits."""
    mv = ev["move"]
    assert mv["cramer"].max() < 1e-14 and mv["lu"].max() < 1e-14
    assert 10 < mv["cond"].min() and mv["cond"].max() < 13
    cs = ev["cramer"]
    assert np.all(cs["lu"] < 1e-14)
    assert cs["cramer"][-1] > 1e3 * cs["lu"].max()
    assert np.all(np.diff(cs["cond"][1:]) > 0)
    A = np.array([[2.0, 1.0], [1.0, 3.0]])
    np.testing.assert_allclose(paper.exact_solve(A, [3.0, 5.0]), [0.8, 1.4], rtol=1e-15)


def test_eq16_18_forces_vs_pinocchio_reduced(ev):
    """(16)-(18) corrected equal Pinocchio's reduced model to round-off (move and random states);
    as printed they are off by up to 25 N (friction -xi l_1' in (16), none in (18), plus the
    Coriolis typos of (8), (9) through lambda)."""
    for i in (1, 2, 3):
        r = _row(ev, f"({15 + i})", f"F_{i}")
        assert r["corrected"] < FORCE
        assert r["printed_move"] > 1.0
    assert _row(ev, "(16)-(18)", "F printed minus")["printed_move"] > 1.0
    s = paper.kinematic_state(PARAMS, np.array([0.1, 0.07, 0.95]), np.array([0.1, 0.0, 0.05]),
                              np.zeros(3))
    lam = np.zeros(10)
    dF = (paper.actuator_forces(PARAMS, s.q, s.v, s.a, lam, printed=True)
          - paper.actuator_forces(PARAMS, s.q, s.v, s.a, lam, printed=False))
    np.testing.assert_allclose(dF, PARAMS.xi * s.v[13:16] * np.array([-2.0, 0.0, -1.0]),
                               atol=ROUND)


def test_generalized_constraint_forces_vs_pinocchio(ev):
    """J_f^T lambda of the paper equals Pinocchio's J^T lambda in the same coordinates (reduced:
    12, full: 16), although the multipliers of the two constraint sets differ."""
    for name in ("J_f^T lambda vs Pinocchio reduced", "J_f^T lambda vs Pinocchio full"):
        r = _row(ev, "(5), (15)", name)
        assert r["corrected"] < FORCE and r["printed_move"] > 1.0
    red = tripod.Tripod("reduced")
    p = np.array([0.1, 0.07, 0.95])
    q, v, a = red.state_from_point(p, np.zeros(3), np.zeros(3))
    s = paper.kinematic_state(PARAMS, p, np.zeros(3), np.zeros(3))
    lam_paper = paper.route(PARAMS, s.q, s.v, s.a, printed=False).lambda_
    assert red.inverse_dynamics(q, v, a).lambda_.shape == (9,)
    assert lam_paper.shape == (10,) and lam_paper[9] == 0.0


def test_programmed_angles_vs_pinocchio(ev):
    """The printed delta_i have the opposite sign of Pinocchio's, the printed phi_1, phi_2 are
    undefined (|arg| > 1) at every tested pose; the corrected ones equal Pinocchio's IK."""
    assert _row(ev, "angles", "delta_i vs")["corrected"] < ROUND
    assert _row(ev, "angles", "phi_i (corrected)")["corrected"] < ROUND
    r = _row(ev, "angles", "delta_i printed + delta_i")
    assert max(r["printed_move"], r["printed_random"]) < ROUND
    assert _row(ev, "angles", "delta_i vs")["printed_move"] > 0.5
    r = _row(ev, "angles", "max |f_k| of (4) with the printed")
    assert r["printed_move"] == pytest.approx(4 * PARAMS.OB, abs=ROUND)   # f_4 = -4 OB
    assert r["corrected"] < ROUND
    pf = ev["phi_finite"]
    assert pf["printed"] == 0 and pf["corrected"] == pf["total"] > 0


# ------------------------------------------------------------------------------------------------
# (19)-(21)
# ------------------------------------------------------------------------------------------------
def test_eq19_20_compensating_law(ev):
    """(20) makes the deviation obey (19): with the SPEC gains (critically damped, b1^2 = 4 b2)
    a 1 mm offset decays as (1 + w t) e^(-w t), w = 20 rad/s, to RK4 accuracy."""
    assert PARAMS.b1**2 == pytest.approx(4 * PARAMS.b2)
    assert _row(ev, "(19)-(20)", "deviation")["printed_move"] < 1e-9


def test_eq21_voltages(ev):
    """(21) with the SPEC's r, s gives 24 V at stall (500 N) and at no load (0.16 m/s); along the
    move the corrected route's voltages equal those from Pinocchio's forces and peak near 22 V."""
    vc = ev["voltage_checks"]
    assert vc["stall (V)"] == pytest.approx(24.0, abs=0.01)
    assert vc["no-load (V)"] == pytest.approx(24.0, abs=0.01)
    r = _row(ev, "(21)", "u_i along")
    assert r["corrected"] < 1e-10 and r["printed_move"] > 0.1
    assert 21.0 < ev["peaks"]["|u| (V)"] < PARAMS.u_max
    assert 0.150 < ev["peaks"]["|l'| (m/s)"] < PARAMS.v_max


# ------------------------------------------------------------------------------------------------
# random states, API
# ------------------------------------------------------------------------------------------------
def test_kinematic_state_matches_pinocchio(ev):
    """The paper's kinematic chain ((2), (3), corrected angles, rates from (4)) equals Pinocchio's
    state_from_point in q, v and a."""
    r = ev["errors"]
    assert max(r["kinematic state|move"], r["kinematic state|rand"]) < 1e-11


@pytest.fixture(scope="module")
def reduced_robot():
    """Pinocchio's reduced model (v1)."""
    return tripod.Tripod("reduced")


@settings(max_examples=25, deadline=None,
          suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.function_scoped_fixture])
@given(p=st.tuples(st.floats(-0.2, 0.35), st.floats(-0.15, 0.25), st.floats(0.8, 1.15)),
       dp=st.tuples(*[st.floats(-0.3, 0.3)] * 3), ddp=st.tuples(*[st.floats(-3.0, 3.0)] * 3))
def test_random_states_corrected_route_matches_pinocchio(reduced_robot, p, dp, ddp):
    """At random workspace states the corrected route's F and J_f^T lambda equal Pinocchio's."""
    p, dp, ddp = np.array(p), np.array(dp), np.array(ddp)
    try:
        check_point(PARAMS, p)
    except TripodError:
        assume(False)
    q, v, a = reduced_robot.state_from_point(p, dp, ddp)
    res = reduced_robot.inverse_dynamics(q, v, a)
    s = paper.kinematic_state(PARAMS, p, dp, ddp)
    for method in ("lu", "cramer"):
        r = paper.route(PARAMS, s.q, s.v, s.a, printed=False, method=method)
        np.testing.assert_allclose(r.F, res.F, atol=FORCE)
        gcf = reduced_robot.to_paper(res.generalized_constraint_force)
        mask = reduced_robot.coords.present
        np.testing.assert_allclose(r.generalized_constraint_force[mask], gcf[mask], atol=FORCE)


def test_printed_flag_is_explicit():
    """Every function with a printed/corrected choice takes ``printed`` as a required keyword."""
    with_flag = [name for name in paper.__all__
                 if callable(getattr(paper, name))
                 and "printed" in inspect.signature(getattr(paper, name)).parameters]
    assert {"programmed_angles", "equation_lhs", "actuator_forces", "servo_torques", "route",
            "along_move", "kinetic_energy", "potential_energy", "mass_matrix",
            "reduced_inertias"} <= set(with_flag)
    for name in with_flag:
        par = inspect.signature(getattr(paper, name)).parameters["printed"]
        assert par.kind is inspect.Parameter.KEYWORD_ONLY
        assert par.default is inspect.Parameter.empty, name


def test_invalid_inputs():
    """NaN, wrong shapes, unknown methods and variants are refused with clear errors."""
    q = np.zeros(16)
    q[8] = 1.0
    with pytest.raises(NonFiniteInputError):
        paper.constraints(PARAMS, np.full(16, np.nan))
    with pytest.raises(ValueError, match="shape"):
        paper.constraints(PARAMS, np.zeros(15))
    with pytest.raises(ValueError, match="method"):
        paper.solve_multipliers(np.eye(10), np.ones(10), method="qr")
    with pytest.raises(ValueError, match="variant"):
        paper.equation_lhs(PARAMS, q, q * 0, q * 0, printed=False, variant="half")
    s = paper.kinematic_state(PARAMS, np.array([0.1, 0.07, 0.95]), np.zeros(3), np.zeros(3))
    qq = s.q.copy()
    qq[AL] = 0.2
    with pytest.raises(ValueError, match="world orientation"):
        paper.servo_torques(PARAMS, qq, s.v, s.a, printed=False)


def test_report_command(capsys):
    """``python -m tripod.paper --report`` prints the errata tables (Markdown)."""
    assert paper.main(["--report", "--samples", "9", "--random", "3"]) == 0
    out = capsys.readouterr().out
    assert "| (16) | F_1 vs Pinocchio reduced" in out
    assert "Cramer error" in out


def _table_rows(text):
    rows = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split(" | ")]
        if len(cells) == 7 and cells[0] not in ("eq.", "---"):
            rows[(cells[0], cells[1])] = cells[2:5]
    return rows


def test_errata_table_matches_report(ev):
    """docs/errata.md's evidence table is the output of ``python -m tripod.paper --report``:
    every row is there, with the same numbers (round-off-sized ones, below 1e-9, only as such)."""
    from pathlib import Path

    errata = (Path(__file__).resolve().parents[1] / "docs" / "errata.md").read_text()
    doc = _table_rows(errata)
    rep = _table_rows(paper.report(PARAMS, ev=ev))
    assert rep and set(rep) <= set(doc)
    for key, cells in rep.items():
        for got, want in zip(doc[key], cells, strict=True):
            if want == "–":
                assert got == "–", key
            elif float(want) < 1e-9:
                assert float(got) < 1e-9, key
            else:
                assert got == want, (key, got, want)
