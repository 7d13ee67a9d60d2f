"""The paper's geometry (:mod:`tripod.paper.geometry`), equations (1)-(5), the programmed angles
and the kinematic state, checked against Pinocchio (the checks of :mod:`tripod.paper.checks`)
and by finite differences. Tolerances: ``paper_support``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from paper_support import FD, PARAMS, ROUND, measured, random_full_state, row, rx, ry

from tripod import paper
from tripod.paper.checks import phi_finite


def test_eq1_direction_cosines(evidence_context):
    """(1) is R_i^T of R_i = Rx(phi) Ry(delta): equal to Pinocchio's leg rotation, orthonormal,
    row 3 the leg axis u_i."""
    ev = measured(evidence_context, "direction_cosines")
    assert row(ev, "(1)", "direction")["corrected"] < ROUND
    for d, p in ((0.3, -0.2), (-1.0, 0.7), (0.0, 0.0)):
        a = paper.direction_cosines(d, p)
        np.testing.assert_allclose(a, (rx(p) @ ry(d)).T, atol=ROUND)
        np.testing.assert_allclose(a @ a.T, np.eye(3), atol=ROUND)
        np.testing.assert_allclose(a[2], [math.sin(d), -math.cos(d) * math.sin(p),
                                          math.cos(d) * math.cos(p)], atol=ROUND)


def test_eq2_eq3_lengths_and_gamma(evidence_context):
    """(2) and (3): leg lengths and gamma = arctg(x/z) equal Pinocchio's IK (move and random)."""
    ev = measured(evidence_context, "leg_lengths", "constructive_angle")
    for eq in ("(2)", "(3)"):
        r = ev["rows"][[x["eq"] for x in ev["rows"]].index(eq)]
        assert max(r["printed_move"], r["printed_random"]) < ROUND


def test_eq4_constraints_vanish_at_pinocchio_poses(evidence_context):
    """f_1..f_10 of (4) vanish at Pinocchio's IK poses and at the paper's own kinematic states,
    and each f_k responds to its own coordinates off the mechanism."""
    r = row(measured(evidence_context, "constraints"), "(4)", "max |f_k|")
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


def test_eq4_jacobian_and_drift_vs_finite_differences(evidence_context):
    """The analytic 10x16 Jacobian matches central differences; so does the drift (dJ/dt) v."""
    r = row(measured(evidence_context, "constraint_jacobian"), "(4)", "analytic Jacobian")
    assert max(r["printed_move"], r["printed_random"]) < FD
    rng = np.random.default_rng(4)
    h = 1e-6
    for _ in range(10):
        q, v = random_full_state(rng)
        dJ = (paper.constraint_jacobian(PARAMS, q + h * v)
              - paper.constraint_jacobian(PARAMS, q - h * v)) / (2 * h)
        np.testing.assert_allclose(paper.constraint_drift(PARAMS, q, v), dJ @ v, atol=FD)


def test_eq5_b_coefficients_are_jacobian_transpose(evidence_context):
    """b_1..b_16 as printed are the lambda-weighted columns of (df/dq)^T that (5) requires, and the
    10x10 lambda-system is the transposed Jacobian of (4) in the first ten coordinates (as stated
    before (15))."""
    r = row(measured(evidence_context, "multiplier_matrix"), "(5)", "b_1..b_16")
    assert max(r["printed_move"], r["printed_random"]) < ROUND
    s = paper.kinematic_state(PARAMS, np.array([0.1, 0.07, 0.95]), np.zeros(3), np.zeros(3))
    np.testing.assert_allclose(paper.system_matrix(PARAMS, s.q),
                               paper.constraint_jacobian(PARAMS, s.q)[:, :10].T, atol=ROUND)


def test_programmed_angles_vs_pinocchio(evidence_context):
    """The printed delta_i have the opposite sign of Pinocchio's (and contradict the paper's own
    (4)), the printed phi_1, phi_2 are undefined (|arg| > 1) at every sample; the corrected ones
    equal Pinocchio's IK."""
    ev = measured(evidence_context, "programmed_angles", "constraints")
    assert row(ev, "angles", "delta_i vs")["corrected"] < ROUND
    assert row(ev, "angles", "printed phi_i")["corrected"] < ROUND
    r = row(ev, "angles", "delta_i printed + delta_i")
    assert max(r["printed_move"], r["printed_random"]) < ROUND
    assert row(ev, "angles", "delta_i vs")["printed_move"] > 0.5
    r = row(ev, "angles", "max |f_k| of (4) with the printed")
    assert r["printed_move"] == pytest.approx(4 * PARAMS.OB, abs=ROUND)   # f_4 = -4 OB
    assert r["corrected"] < ROUND
    pf = phi_finite(evidence_context)
    assert pf["printed"] == 0 and pf["corrected"] == pf["total"] > 0


def test_kinematic_state_matches_pinocchio(evidence_context):
    """The paper's kinematic chain ((2), (3), corrected angles, rates from (4)) equals Pinocchio's
    state_from_point in q, v and a."""
    r = measured(evidence_context, "kinematic_state")["errors"]
    assert max(r["kinematic state|move"], r["kinematic state|rand"]) < 1e-11


def test_printed_phi_undefined_over_the_whole_stroke(evidence_context):
    """The printed phi_1, phi_2 have |arcsin argument| >= 1.76 and 2.01 for every l_i in the
    stroke [0.85, 1.20] m and any delta_i (:func:`tripod.paper.printed_phi_bound`, tight: phi_1
    attains it at l_1 = l_max, l_2 = l_3 = l_min, where the printed delta_1 = 0), hence nowhere
    defined; on a 12^3 grid of the stroke cube the smallest argument is the bound; at the
    samples the excess over 1 is positive. The corrected arguments stay inside [-1, 1]."""
    b1, b2 = paper.printed_phi_bound(PARAMS)
    assert b1 == pytest.approx(1.757, abs=1e-3) and b2 == pytest.approx(2.007, abs=1e-3)
    grid = np.linspace(PARAMS.l_min, PARAMS.l_max, 12)
    smallest = np.array([np.inf, np.inf])
    for l1 in grid:
        for l2 in grid:
            for l3 in grid:
                args = paper.programmed_angle_arguments(PARAMS, [l1, l2, l3], printed=True)[3:]
                ok = np.isfinite(args)
                smallest[ok] = np.minimum(smallest[ok], np.abs(args[ok]))
    assert smallest[0] == pytest.approx(b1, rel=1e-12)       # at the corner of the cube
    assert smallest[1] >= b2 - 1e-12
    corner = paper.programmed_angle_arguments(PARAMS, [PARAMS.l_max, PARAMS.l_min, PARAMS.l_min],
                                              printed=True)
    assert corner[0] == 0.0 and abs(corner[3]) == pytest.approx(b1, rel=1e-12)
    err = measured(evidence_context, "phi_arguments")["errors"]
    assert min(err["phi printed excess|move"], err["phi printed excess|rand"]) >= b1 - 1.0 > 0.7
    for s in evidence_context.samples[::20]:
        args = paper.programmed_angle_arguments(PARAMS, s.x[13:16], printed=False)
        assert np.all(np.abs(args) <= 1.0)
