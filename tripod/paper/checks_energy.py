"""The checks of (6), the reduced inertias and the potential energy against Pinocchio and the
rigid body of either joint order (a part of :data:`tripod.paper.checks.CHECKS`; see
:mod:`tripod.paper.checks` for what a check measures).

Re-exported by :mod:`tripod.paper.checks`, whose table runs them; tested through it
(``tests/paper/test_checks.py`` and the tests of the energies in ``tests/paper/``).
"""

from __future__ import annotations

import numpy as np

from tripod.paper import rigid_body
from tripod.paper._index import AL, BE, PSI, G
from tripod.paper.checks_geometry import _tag
from tripod.paper.energy import kinetic_energy, mass_matrix, potential_energy, reduced_inertias
from tripod.paper.evidence_context import EvidenceContext, MaxErrors


def check_energies(ctx: EvidenceContext) -> dict[str, float]:
    """(6) and P against the full model's energies (absolute and relative)."""
    err = MaxErrors()
    for q, v, x, w in ctx.energy_states:
        T, V = ctx.full.energy(q, v)
        for pr in (True, False):
            Tp = kinetic_energy(ctx.params, x, w, printed=pr)
            err.add(f"(6) {_tag(pr)}", "rand", Tp - T)
            err.add(f"(6) rel {_tag(pr)}", "rand", (Tp - T) / T)
            err.add(f"P {_tag(pr)}", "rand", potential_energy(ctx.params, x, printed=pr) - V)
    return err


#: The mass-matrix entries of the three link-7/payload coefficients of (6) that are wrong in
#: every joint order: (gamma, gamma), (gamma, psi), (gamma, alpha) and their transposes.
BETA_TERMS = np.zeros((16, 16), dtype=bool)
BETA_TERMS[G, [G, PSI, AL]] = BETA_TERMS[[G, PSI, AL], G] = True


def check_mass_matrix(ctx: EvidenceContext) -> dict[str, float]:
    """The mass matrix of (6) and the reduced inertias against Pinocchio's mass matrix (the
    project's order); the printed entries split into the three link-7/payload coefficients
    (:data:`BETA_TERMS`) and the rest."""
    err = MaxErrors()
    for (_, _, x, _), Mpin in zip(ctx.energy_states, ctx.pinocchio_mass_matrices, strict=True):
        for pr in (True, False):
            dM = mass_matrix(ctx.params, x, printed=pr) - Mpin
            err.add(f"M {_tag(pr)}", "rand", dM)
            if pr:
                err.add("(6) project other", "rand", dM[~BETA_TERMS])
                err.add("(6) project beta", "rand", dM[BETA_TERMS])
            ri = reduced_inertias(ctx.params, x, printed=pr)
            for name, i in (("I_gamma", G), ("I_alpha", AL), ("I_psi", PSI), ("I_beta", BE)):
                err.add(f"{name} {_tag(pr)}", "rand", ri[name] - Mpin[i, i])
    return err


def check_joint_order(ctx: EvidenceContext) -> dict[str, float]:
    """The printed (6), its reduced inertias and P against the rigid-body model in the paper's
    joint order (:mod:`tripod.paper.rigid_body`, anisotropic inertias, random gripper angles):
    the three link-7/payload coefficients, all other entries, and beta = 0; and
    :func:`tripod.paper.energy.kinetic_energy_paper_order` (corrected) against the same."""
    err = MaxErrors()
    for ig, x, _ in ctx.anisotropic_states:
        Mref = rigid_body.mass_matrix(ctx.params, x, order="paper", inertias=ig)
        dM = mass_matrix(ctx.params, x, printed=True, inertias=ig) - Mref
        err.add("(6) order other", "rand", dM[~BETA_TERMS])
        err.add("(6) order beta", "rand", dM[BETA_TERMS])
        err.add("(6) order corrected", "rand", mass_matrix(
            ctx.params, x, printed=False, convention="paper-order", inertias=ig) - Mref)
        ri = reduced_inertias(ctx.params, x, printed=True, inertias=ig)
        for name, i in (("I_gamma", G), ("I_alpha", AL), ("I_psi", PSI), ("I_beta", BE)):
            err.add(f"{name} order", "rand", ri[name] - Mref[i, i])
        x0 = x.copy()
        x0[BE] = 0.0
        err.add("(6) order beta=0", "rand", mass_matrix(ctx.params, x0, printed=True, inertias=ig)
                - rigid_body.mass_matrix(ctx.params, x0, order="paper", inertias=ig))
        err.add("P order", "rand", potential_energy(ctx.params, x, printed=True)
                - rigid_body.potential_energy(ctx.params, x, order="paper"))
    return err


def check_beta_dependence(ctx: EvidenceContext) -> dict[str, float]:
    """dT/dbeta of (6), printed and corrected, by central differences (step 1e-6): it must be 0
    with the isotropic link 7 and payload."""
    hb = 1e-6
    e = np.zeros(16)
    e[BE] = hb
    err = MaxErrors()
    for _, x, v in ctx.anisotropic_states:
        for pr in (True, False):
            err.add(f"(6) dT/dbeta {_tag(pr)}", "rand",
                    (kinetic_energy(ctx.params, x + e, v, printed=pr)
                     - kinetic_energy(ctx.params, x - e, v, printed=pr)) / (2 * hb))
    return err
