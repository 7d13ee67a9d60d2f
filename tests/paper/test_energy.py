"""The paper's energies (:mod:`tripod.paper.energy`): (6), the reduced inertias below it and the
potential energy, against Pinocchio (the checks of :mod:`tripod.paper.checks`) and against an
independent rigid-body computation for two joint orders. Tolerances: ``paper_support``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from paper_support import (
    AL,
    BE,
    ENERGY,
    FORCE,
    PARAMS,
    PSI,
    ROUND,
    G,
    measured,
    random_full_state,
    rigid_body_T,
    row,
    rx,
    ry,
)

from tripod import paper


def _mass(T, q):
    """Mass matrix of a quadratic kinetic energy T(q, v) by polarization."""
    E = np.eye(16)
    M = np.empty((16, 16))
    for i in range(16):
        for j in range(16):
            M[i, j] = T(q, E[i] + E[j]) - T(q, E[i]) - T(q, E[j])
    return M


def _anisotropic(rng):
    ig = dict(paper.gripper_inertias(PARAMS))
    for body in ("4", "5", "6", "7", "w"):
        for ax in "xyz":
            ig[f"I{body}{ax}"] = rng.uniform(0.0005, 0.01)
    for ax in "xyz":
        ig[f"Ib{ax}"] = ig[f"I7{ax}"] + ig[f"Iw{ax}"]
    return ig


def test_eq6_kinetic_energy_vs_pinocchio(evidence_context):
    """(6) as printed is off by up to 18 % of T against Pinocchio's full model; the corrected
    closed form (``docs/conventions.md`` section 1) agrees to round-off, energy and every
    mass-matrix entry."""
    ev = measured(evidence_context, "energies", "mass_matrix")
    assert row(ev, "(6)", "kinetic energy vs Pinocchio (full")["corrected"] < ENERGY
    assert row(ev, "(6)", "mass-matrix")["corrected"] < ENERGY
    assert row(ev, "(6)", "kinetic energy vs Pinocchio (full")["printed_random"] > 1e-2
    assert row(ev, "(6)", "kinetic energy vs Pinocchio, relative")["printed_random"] > 0.05


def test_reduced_inertias_vs_pinocchio(evidence_context):
    """I_gamma, I_alpha, I_psi below (6) differ from Pinocchio's mass matrix (the project's
    order); I_beta = I_betaz (not printed) is right; the corrected ones are its diagonal. In the
    paper's order (rigid body, anisotropic) I_alpha, I_psi, I_beta are exact and I_gamma is off
    by its link-7/payload term (beta != 0)."""
    ev = measured(evidence_context, "mass_matrix", "joint_order")
    for name in ("I_gamma", "I_alpha", "I_psi", "I_beta"):
        assert row(ev, "below (6)", f"{name} vs Pinocchio")["corrected"] < ROUND
    for name in ("I_gamma", "I_alpha", "I_psi"):
        assert row(ev, "below (6)", f"{name} vs Pinocchio")["printed_random"] > 1e-3
    assert row(ev, "below (6)", "I_beta vs Pinocchio")["printed_random"] < ROUND
    for name in ("I_alpha", "I_psi", "I_beta"):
        assert row(ev, "below (6)", f"{name} vs the rigid body")["printed_random"] < ROUND
    assert row(ev, "below (6)", "I_gamma vs the rigid body")["printed_random"] > 1e-3


def test_potential_energy_vs_pinocchio(evidence_context):
    """The printed P lacks cos(alpha) in its gripper term under the convention of
    ``docs/conventions.md`` section 1 (0.15 J); the corrected one matches Pinocchio; the printed
    one is exact for the paper's joint order."""
    ev = measured(evidence_context, "energies", "joint_order")
    r = row(ev, "P", "potential energy vs Pinocchio")
    assert r["corrected"] < 1e-10          # |V| ~ 180 J: eps * 180 J * 100
    assert r["printed_random"] > 1e-2
    rng = np.random.default_rng(6)
    for _ in range(10):
        q, _ = random_full_state(rng)
        a = ry(q[G]) @ rx(q[AL]) @ ry(q[PSI]) @ np.array([0.0, 0.0, 1.0])
        legs = sum((0.5 * PARAMS.m_housing * PARAMS.l0
                    + PARAMS.m_rod * (q[13 + i] - 0.5 * PARAMS.l0))
                   * PARAMS.g * math.cos(q[i]) * math.cos(q[3 + i]) for i in range(3))
        P = -PARAMS.g * (PARAMS.total_node_mass * q[8] + PARAMS.gripper_moment * a[2]) - legs
        assert abs(paper.potential_energy(PARAMS, q, printed=True) - P) < 1e-10
    assert row(ev, "P", "potential energy vs the rigid body")["printed_random"] < 1e-10


def test_printed_6_fits_joint_order_gamma_alpha_psi_beta(evidence_context):
    """Against a rigid-body computation with anisotropic inertias: printed (6) equals the joint
    order gamma -> alpha -> psi -> beta exactly at beta = 0; for beta != 0 it differs in exactly
    the three link-7/payload coefficients I_gamma, (alpha' gamma'), (gamma' psi'); the corrected
    paper-order closed form and the corrected form of ``docs/conventions.md`` section 1 equal
    their rigid bodies."""
    ev = measured(evidence_context, "joint_order", "mass_matrix")
    r = row(ev, "(6)", "mass matrix vs the rigid body")        # beta = 0
    assert r["printed_random"] < 1e-14 and r["corrected"] < 1e-14
    assert row(ev, "(6)", "same, any beta, all entries")["printed_random"] < 1e-14
    assert row(ev, "(6)", "same, any beta, the three")["printed_random"] > 1e-4
    # the project's order: both groups of entries differ from Pinocchio's
    assert row(ev, "(6)", "same, all entries but")["printed_random"] > 1e-2
    assert row(ev, "(6)", "same, the three link-7")["printed_random"] > 1e-3
    rng = np.random.default_rng(7)
    names = paper.COORDINATES
    for _ in range(4):
        ig = _anisotropic(rng)
        q, _ = random_full_state(rng)

        def ref(qq, vv, ig=ig):
            return rigid_body_T(PARAMS, qq, vv, "paper", ig)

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
        q, v = random_full_state(rng)
        assert abs(paper.kinetic_energy(PARAMS, q, v, printed=False)
                   - rigid_body_T(PARAMS, q, v, "spec", iso)) < ENERGY


def _servo_torque_psi(order, q, v, a):
    """T_psi = d/dt dT/dpsi' - dT/dpsi + dV/dpsi from the rigid-body T of a joint order (central
    differences of its polarized mass matrix; V's psi-derivative vanishes at alpha = 0,
    gamma + psi = 0)."""
    iso = paper.gripper_inertias(PARAMS)

    def T(qq, vv):
        return rigid_body_T(PARAMS, qq, vv, order, iso)

    h = 1e-5
    e = np.zeros(16)
    e[PSI] = h
    Mdot = (_mass(T, q + h * v) - _mass(T, q - h * v)) / (2 * h)
    dM = (_mass(T, q + e) - _mass(T, q - e)) / (2 * h)
    return (Mdot @ v + _mass(T, q) @ a)[PSI] - 0.5 * v @ dM @ v


def test_printed_6_and_13_cannot_be_reconciled(evidence_context, full):
    """No joint order reconciles (6)'s beta-dependence or (13)'s T_psi: with isotropic link 7 and
    payload (centres on the beta axis) T cannot depend on beta, yet printed (6) does; and the
    Lagrange psi-equation of either order gives T_psi = I_l x_M'' on the move (as Pinocchio
    does), which (13) lacks."""
    r = row(measured(evidence_context, "beta_dependence"), "(6)", "dT/dbeta")
    assert r["printed_random"] > 1e-4 and r["corrected"] < 1e-9
    rng = np.random.default_rng(8)
    iso = paper.gripper_inertias(PARAMS)
    h = 1e-6
    worst = 0.0
    for _ in range(6):
        q, v = random_full_state(rng)
        e = np.zeros(16)
        e[BE] = h
        for order in ("spec", "paper"):
            dT = (rigid_body_T(PARAMS, q + e, v, order, iso)
                  - rigid_body_T(PARAMS, q - e, v, order, iso)) / (2 * h)
            assert abs(dT) < 1e-9
        dTp = (paper.kinetic_energy(PARAMS, q + e, v, printed=True)
               - paper.kinetic_energy(PARAMS, q - e, v, printed=True)) / (2 * h)
        worst = max(worst, abs(dTp))
    assert worst > 1e-4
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
