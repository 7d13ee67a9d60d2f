"""The paper's dynamics (:mod:`tripod.paper.dynamics`), equations (8)-(18), against Pinocchio's
reduced and full models (the checks of :mod:`tripod.paper.checks`) and at random workspace
states. Tolerances: ``paper_support``.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from paper_support import FORCE, PARAMS, ROUND, measured, row

from tripod import paper
from tripod.exceptions import TripodError
from tripod.model.kinematics import check_point
from tripod.paper.checks import peaks
from tripod.paper.verdicts import LAGRANGE


def test_eq8_14_left_hand_sides_vs_pinocchio(evidence_context):
    """Rows (8)-(12), (14) against Pinocchio's rnea (+ xi l'): corrected to round-off; printed
    (8), (9) (no l_i' in the Coriolis term) are off on the move, printed (11) (no M y'') only
    where y'' != 0; (10), (12), (14) check out as printed."""
    ev = measured(evidence_context, "equation_lhs")
    for eq in ("(8)", "(9)", "(10)", "(11)", "(12)", "(14)"):
        assert row(ev, eq, "left-hand side")["corrected"] < FORCE
    for eq in ("(10)", "(12)", "(14)"):
        r = row(ev, eq, "left-hand side")
        assert max(r["printed_move"], r["printed_random"]) < FORCE
    for eq in ("(8)", "(9)"):
        assert row(ev, eq, "left-hand side")["printed_move"] > 0.1
    r = row(ev, "(11)", "left-hand side")
    assert r["printed_move"] < FORCE and r["printed_random"] > 1.0


def test_eq13_servo_torques_vs_pinocchio(evidence_context):
    """(13): printed T_psi = (I_4z + I_5x + I_6z) psi'' misses I_l x_M'' (the whole torque on the
    move); T_alpha = 0 holds only for y'' = 0; T_beta = 0 holds; corrected ones are exact."""
    ev = measured(evidence_context, "servo_torques")
    for name in ("T_psi", "T_alpha", "T_beta"):
        assert row(ev, "(13)", f"{name} vs Pinocchio")["corrected"] < FORCE
    peak = peaks(evidence_context)["|T_psi| (N m)"]
    assert row(ev, "(13)", "T_psi vs Pinocchio")["printed_move"] > 0.9 * peak
    r = row(ev, "(13)", "T_alpha vs Pinocchio")
    assert r["printed_move"] < FORCE and r["printed_random"] > 0.1
    r = row(ev, "(13)", "T_beta vs Pinocchio")
    assert max(r["printed_move"], r["printed_random"]) < FORCE


def test_eq13_in_both_joint_orders(evidence_context):
    """(13) against Lagrange's equations of the rigid body in the paper's order and against
    Pinocchio (the project's order), gripper held: the printed T_psi misses I_l x_M'' in both
    orders; T_alpha = 0 and lambda_10 = 0 fail only off the paper's scope; T_beta = 0 holds. The
    corrected forms of both orders, lambda_10 = (I_4z [+ I_5x]) gamma'' + I_l x_M'' and
    T_alpha = -I_l y_M'' [cos gamma], are exact in their own order (to the rigid body's central
    differences) and differ between the orders (by I_5 gamma'' and the cos gamma)."""
    ev = measured(evidence_context, "gripper_equations")
    err = ev["errors"]
    for name in ("lambda_10", "T_psi", "T_alpha", "T_beta"):
        assert row(ev, "(13)", f"{name} vs the rigid-body")["corrected"] < LAGRANGE
    assert row(ev, "(13)", "lambda_10 vs Pinocchio full")["corrected"] < FORCE
    assert err["T_psi printed, paper order|move"] > 0.9 * peaks(evidence_context)["|T_psi| (N m)"]
    assert err["T_alpha printed, paper order|move"] < FORCE
    assert err["T_alpha printed, paper order|rand"] > 0.1
    assert max(err["T_beta printed, paper order|move"],
               err["T_beta printed, paper order|rand"]) < FORCE
    assert err["lambda_10 printed, paper order|rand"] > 0.1
    p = PARAMS
    s = paper.kinematic_state(p, np.array([0.1, 0.07, 0.95]), np.array([0.1, -0.1, 0.05]),
                              np.array([1.0, 2.0, -1.0]))
    proj, pap = (paper.held_gripper_equations(p, s.q, s.v, s.a, printed=False, order=o)
                 for o in ("project", "paper"))
    assert pap[0] - proj[0] == pytest.approx(p.I_5 * s.a[9], rel=1e-12)
    assert pap[2] / proj[2] == pytest.approx(np.cos(s.q[9]), rel=1e-12)
    with pytest.raises(ValueError, match="order"):
        paper.held_gripper_equations(p, s.q, s.v, s.a, printed=False, order="zyx")


def test_full_model_simplification(evidence_context):
    """The reduced route's lambda_10 = 0 against Pinocchio's full model costs at most 0.1 N on the
    move (the paper's simplification); with the node's gamma equation the route is exact."""
    ev = measured(evidence_context, "forces_full")
    r = row(ev, "(13)", "lambda_10 = 0")
    assert 1e-3 < r["printed_move"] < 0.1
    assert r["corrected"] < FORCE
    assert row(ev, "(16)-(18)", "F vs Pinocchio full")["corrected"] < FORCE


def test_eq16_18_forces_vs_pinocchio_reduced(evidence_context):
    """(16)-(18) corrected equal Pinocchio's reduced model to round-off (move and random states);
    as printed they are off by up to 25 N (friction -xi l_1' in (16), none in (18), plus the
    Coriolis typos of (8), (9) through lambda)."""
    ev = measured(evidence_context, "forces_reduced", "force_formulas")
    for i in (1, 2, 3):
        r = row(ev, f"({15 + i})", f"F_{i} of the printed route")
        assert r["corrected"] < FORCE
        assert r["printed_move"] > 1.0
    assert row(ev, "(16)-(18)", "printed route's F minus")["printed_move"] > 1.0
    # each formula alone, with the exact state and multipliers: (17) holds; (16) is off by
    # 2 xi |l_1'|, (18) by xi |l_3'|
    assert max(row(ev, "(17)", "F_2 formula alone")["printed_move"],
               row(ev, "(17)", "F_2 formula alone")["printed_random"]) < FORCE
    ldot = np.abs([s.w[13:16] for s in evidence_context.move_samples]).max(axis=0)
    assert row(ev, "(16)", "F_1 formula alone")["printed_move"] == pytest.approx(
        2 * PARAMS.xi * ldot[0], rel=1e-9)
    assert row(ev, "(18)", "F_3 formula alone")["printed_move"] == pytest.approx(
        PARAMS.xi * ldot[2], rel=1e-9)
    s = paper.kinematic_state(PARAMS, np.array([0.1, 0.07, 0.95]), np.array([0.1, 0.0, 0.05]),
                              np.zeros(3))
    lam = np.zeros(10)
    dF = (paper.actuator_forces(PARAMS, s.q, s.v, s.a, lam, printed=True)
          - paper.actuator_forces(PARAMS, s.q, s.v, s.a, lam, printed=False))
    np.testing.assert_allclose(dF, PARAMS.xi * s.v[13:16] * np.array([-2.0, 0.0, -1.0]),
                               atol=ROUND)


def test_generalized_constraint_forces_vs_pinocchio(evidence_context, reduced):
    """J_f^T lambda of the paper equals Pinocchio's J^T lambda in the same coordinates (reduced:
    12, full: 16), although the multipliers of the two constraint sets differ."""
    ev = measured(evidence_context, "constraint_forces")
    for name in ("J_f^T lambda vs Pinocchio reduced", "J_f^T lambda vs Pinocchio full"):
        r = row(ev, "(5), (15)", name)
        assert r["corrected"] < FORCE and r["printed_move"] > 1.0
    p = np.array([0.1, 0.07, 0.95])
    q, v, a = reduced.state_from_point(p, np.zeros(3), np.zeros(3))
    s = paper.kinematic_state(PARAMS, p, np.zeros(3), np.zeros(3))
    lam_paper = paper.route(PARAMS, s.q, s.v, s.a, printed=False).lambda_
    assert reduced.inverse_dynamics(q, v, a).lambda_.shape == (9,)
    assert lam_paper.shape == (10,) and lam_paper[9] == 0.0


@settings(max_examples=25, deadline=None,
          suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.function_scoped_fixture])
@given(p=st.tuples(st.floats(-0.2, 0.35), st.floats(-0.15, 0.25), st.floats(0.8, 1.15)),
       dp=st.tuples(*[st.floats(-0.3, 0.3)] * 3), ddp=st.tuples(*[st.floats(-3.0, 3.0)] * 3))
def test_random_states_corrected_route_matches_pinocchio(reduced, p, dp, ddp):
    """At random workspace states the corrected route's F and J_f^T lambda equal Pinocchio's."""
    p, dp, ddp = np.array(p), np.array(dp), np.array(ddp)
    try:
        check_point(PARAMS, p)
    except TripodError:
        assume(False)
    q, v, a = reduced.state_from_point(p, dp, ddp)
    res = reduced.inverse_dynamics(q, v, a)
    s = paper.kinematic_state(PARAMS, p, dp, ddp)
    for method in ("lu", "cramer"):
        r = paper.route(PARAMS, s.q, s.v, s.a, printed=False, method=method)
        np.testing.assert_allclose(r.F, res.F, atol=FORCE)
        gcf = reduced.to_paper(res.generalized_constraint_force)
        mask = reduced.coords.present
        np.testing.assert_allclose(r.generalized_constraint_force[mask], gcf[mask], atol=FORCE)
