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
    row,
    rx,
    ry,
    rz,
)

from tripod import paper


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
        R = rx(p) @ ry(d)
        w = dp * ex + dd * (rx(p) @ ey)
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
    R4 = ry(g)
    if order == "spec":
        R5 = R4 @ ry(psi)
        w5 = (dg + dps) * ey
        R6 = R5 @ rx(al)
        w6 = w5 + dal * R5[:, 0]
        d5, d6 = (ig["I5x"], ig["I5y"], ig["I5z"]), (ig["I6x"], ig["I6y"], ig["I6z"])
    else:
        R5 = R4 @ rx(al)
        w5 = dg * ey + dal * R4[:, 0]
        R6 = R5 @ ry(psi)
        w6 = w5 + dps * R5[:, 1]
        d5, d6 = (ig["I5z"], ig["I5x"], ig["I5y"]), (ig["I6y"], ig["I6z"], ig["I6x"])
    R7 = R6 @ rz(be)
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
    assert row(ev, "(6)", "kinetic energy vs Pinocchio (full)")["corrected"] < ENERGY
    assert row(ev, "(6)", "mass-matrix")["corrected"] < ENERGY
    assert row(ev, "(6)", "kinetic energy vs Pinocchio (full)")["printed_random"] > 1e-2
    assert row(ev, "(6)", "kinetic energy vs Pinocchio, relative")["printed_random"] > 0.05


def test_reduced_inertias_vs_pinocchio(evidence_context):
    """I_gamma, I_alpha, I_psi below (6) differ from Pinocchio's mass matrix (convention of
    ``docs/conventions.md`` section 1); I_beta = I_betaz (not printed) is right; the corrected
    ones are its diagonal."""
    ev = measured(evidence_context, "mass_matrix")
    for name in ("I_gamma", "I_alpha", "I_psi", "I_beta"):
        r = row(ev, "below (6)", name)
        assert r["corrected"] < ROUND
    for name in ("I_gamma", "I_alpha", "I_psi"):
        assert row(ev, "below (6)", name)["printed_random"] > 1e-3
    assert row(ev, "below (6)", "I_beta")["printed_random"] < ROUND


def test_potential_energy_vs_pinocchio(evidence_context):
    """The printed P lacks cos(alpha) in its gripper term under the convention of
    ``docs/conventions.md`` section 1 (0.15 J); the corrected one matches Pinocchio; the printed
    one is exact for the paper's joint order."""
    ev = measured(evidence_context, "energies", "joint_order")
    r = row(ev, "P", "potential")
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
    assert row(ev, "P", "printed vs P in the order")["printed_random"] < 1e-10


def test_printed_6_fits_joint_order_gamma_alpha_psi_beta(evidence_context):
    """Against a rigid-body computation with anisotropic inertias: printed (6) equals the joint
    order gamma -> alpha -> psi -> beta exactly at beta = 0; for beta != 0 it differs in exactly
    the three link-7/payload coefficients I_gamma, (alpha' gamma'), (gamma' psi'); the corrected
    paper-order closed form and the corrected form of ``docs/conventions.md`` section 1 equal
    their rigid bodies."""
    ev = measured(evidence_context, "joint_order")
    assert row(ev, "(6)", "printed vs (6) in the order")["printed_random"] < 1e-14
    assert row(ev, "(6)", "same, beta != 0, all entries")["printed_random"] < 1e-14
    assert row(ev, "(6)", "same, beta != 0, the entries")["printed_random"] > 1e-4
    rng = np.random.default_rng(7)
    names = paper.COORDINATES
    for _ in range(4):
        ig = _anisotropic(rng)
        q, _ = random_full_state(rng)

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
        q, v = random_full_state(rng)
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
            dT = (_rigid_body_T(PARAMS, q + e, v, order, iso)
                  - _rigid_body_T(PARAMS, q - e, v, order, iso)) / (2 * h)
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
