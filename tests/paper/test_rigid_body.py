"""The rigid-body reference of either joint order (:mod:`tripod.paper.rigid_body`): equal to
Pinocchio's full model in the project's order and to the tests' own rigid-body oracle in both
orders, so that it can judge the paper's formulas in the paper's order.

Tolerances: ``ENERGY`` (``paper_support``) for energies; the Lagrange rows by central
differences (step 1e-5) are good to ~1e-10 N m (truncation step^2 |T'''| ~ 1e-10, cancellation
eps |T| / step ~ 1e-11), asserted at ``LAGRANGE`` = 1e-7 of :mod:`tripod.paper.verdicts`.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from paper_support import ENERGY, PARAMS, G, measured, random_full_state, rigid_body_T

from tripod import paper
from tripod.paper import rigid_body
from tripod.paper.verdicts import LAGRANGE

ORACLE_ORDER = {"project": "spec", "paper": "paper"}


def test_rigid_body_equals_pinocchio_in_the_project_order(evidence_context, full):
    """In the project's order with the v1 (isotropic) inertias, T, V and the mass matrix equal
    Pinocchio's full model at random gripper angles and rates; the Lagrange rows of gamma, psi,
    alpha, beta equal Pinocchio's lambda_10 and servo torques along the move and at random
    states (gripper held)."""
    for (q, v, x, w), Mpin in list(zip(evidence_context.energy_states,
                                       evidence_context.pinocchio_mass_matrices,
                                       strict=True))[:6]:
        T, V = full.energy(q, v)
        assert rigid_body.kinetic_energy(PARAMS, x, w, order="project") == pytest.approx(
            T, abs=ENERGY)
        assert rigid_body.potential_energy(PARAMS, x, order="project") == pytest.approx(
            V, abs=1e-10)                        # |V| ~ 180 J: eps * 180 J * 100
        np.testing.assert_allclose(rigid_body.mass_matrix(PARAMS, x, order="project"), Mpin,
                                   atol=ENERGY)
    err = measured(evidence_context, "gripper_equations")["errors"]
    assert max(err["rigid body, project order|move"],
               err["rigid body, project order|rand"]) < LAGRANGE


def test_rigid_body_equals_the_test_oracle_in_both_orders():
    """With anisotropic inertias and random gripper angles and rates, the library's kinetic
    energy equals the tests' own rigid-body oracle (``paper_support.rigid_body_T``) in both
    orders, and the two orders differ (the check can tell them apart)."""
    rng = np.random.default_rng(11)
    for _ in range(4):
        ig = dict(paper.gripper_inertias(PARAMS))
        for body in "4567w":
            for ax in "xyz":
                ig[f"I{body}{ax}"] = rng.uniform(0.0005, 0.01)
        for ax in "xyz":
            ig[f"Ib{ax}"] = ig[f"I7{ax}"] + ig[f"Iw{ax}"]
        q, v = random_full_state(rng)
        T = {order: rigid_body.kinetic_energy(PARAMS, q, v, order=order, inertias=ig)
             for order in rigid_body.ORDERS}
        for order, T_lib in T.items():
            assert T_lib == pytest.approx(rigid_body_T(PARAMS, q, v, ORACLE_ORDER[order], ig),
                                          abs=ENERGY)
        assert abs(T["project"] - T["paper"]) > 1e-4


def test_gripper_axis_and_potential_of_each_order():
    """The gripper axis is Ry(gamma) Ry(psi) Rx(alpha) e_z (project) or Ry(gamma) Rx(alpha)
    Ry(psi) e_z (paper); with the gripper held (psi = -gamma, alpha = 0) both point down."""
    q = np.zeros(16)
    q[G], q[10], q[11] = 0.3, -0.5, 0.7
    g, p, a = 0.3, -0.5, 0.7
    proj = [math.sin(g + p) * math.cos(a), -math.sin(a), math.cos(g + p) * math.cos(a)]
    np.testing.assert_allclose(rigid_body.gripper_axis(q, order="project"), proj, atol=1e-15)
    pap = [math.cos(g) * math.sin(p) + math.sin(g) * math.cos(a) * math.cos(p),
           -math.sin(a) * math.cos(p),
           -math.sin(g) * math.sin(p) + math.cos(g) * math.cos(a) * math.cos(p)]
    np.testing.assert_allclose(rigid_body.gripper_axis(q, order="paper"), pap, atol=1e-15)
    q[10], q[11] = -0.3, 0.0
    for order in rigid_body.ORDERS:
        np.testing.assert_allclose(rigid_body.gripper_axis(q, order=order), [0, 0, 1],
                                   atol=1e-15)


def test_unknown_order_is_refused():
    """An order other than ``"project"`` and ``"paper"`` raises ValueError naming both."""
    q = np.zeros(16)
    q[8] = 1.0
    with pytest.raises(ValueError, match="project"):
        rigid_body.kinetic_energy(PARAMS, q, q, order="spec")
    with pytest.raises(ValueError, match="paper"):
        rigid_body.gripper_generalized_forces(PARAMS, q, q, q, order="zyx")
