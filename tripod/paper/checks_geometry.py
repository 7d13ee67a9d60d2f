"""The checks of (1)-(5) and of the programmed angles against Pinocchio (a part of
:data:`tripod.paper.checks.CHECKS`; see :mod:`tripod.paper.checks` for what a check measures).

Re-exported by :mod:`tripod.paper.checks`, whose table runs them; tested through it
(``tests/paper/test_geometry.py``, ``tests/paper/test_checks.py``).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from tripod.paper._index import G, L
from tripod.paper.dynamics import multiplier_matrix
from tripod.paper.evidence_context import EvidenceContext, MaxErrors
from tripod.paper.geometry import (
    constraint_jacobian,
    constraints,
    constructive_angle,
    direction_cosines,
    leg_lengths,
    programmed_angle_arguments,
    programmed_angles,
)

#: Step of the central differences of the Jacobian check (4) J, in the paper's coordinates.
FD_STEP = 1e-6


def _tag(printed: bool) -> str:
    return "printed" if printed else "corrected"


def check_kinematic_state(ctx: EvidenceContext) -> dict[str, float]:
    """The paper's kinematic chain against Pinocchio's ``state_from_point`` (q, v and a)."""
    err = MaxErrors()
    for s in ctx.samples:
        err.add("kinematic state", s.where,
                np.concatenate([s.paper.q - s.x, s.paper.v - s.w, s.paper.a - s.acc]))
    return err


def check_direction_cosines(ctx: EvidenceContext) -> dict[str, float]:
    """(1) against the transposed rotation of Pinocchio's leg joints."""
    model = ctx.full.model
    data = model.createData()
    joints = [model.getJointId(f"leg{i + 1}_delta") for i in range(3)]
    err = MaxErrors()
    for s in ctx.samples:
        pin.forwardKinematics(model, data, s.qf)
        for i in range(3):
            err.add("(1)", s.where,
                    direction_cosines(s.x[i], s.x[3 + i]) - data.oMi[joints[i]].rotation.T)
    return err


def check_leg_lengths(ctx: EvidenceContext) -> dict[str, float]:
    """(2) against the reduced model's leg lengths."""
    err = MaxErrors()
    for s in ctx.samples:
        err.add("(2)", s.where, leg_lengths(ctx.params, s.p) - ctx.reduced.lengths(s.qr))
    return err


def check_constructive_angle(ctx: EvidenceContext) -> dict[str, float]:
    """(3) against the full model's gamma."""
    err = MaxErrors()
    for s in ctx.samples:
        err.add("(3)", s.where, constructive_angle(s.p) - ctx.full.to_paper(s.qf)[G])
    return err


def check_constraints(ctx: EvidenceContext) -> dict[str, float]:
    """f_1..f_10 of (4) at the full model's poses."""
    err = MaxErrors()
    for s in ctx.samples:
        err.add("(4) f", s.where, constraints(ctx.params, ctx.full.to_paper(s.qf)))
    return err


def check_constraint_jacobian(ctx: EvidenceContext) -> dict[str, float]:
    """The analytic Jacobian of (4) against central differences (step :data:`FD_STEP`)."""
    h = FD_STEP
    err = MaxErrors()
    for s in ctx.samples:
        fd = np.column_stack([(constraints(ctx.params, s.x + h * e)
                               - constraints(ctx.params, s.x - h * e)) / (2 * h)
                              for e in np.eye(16)])
        err.add("(4) J", s.where, constraint_jacobian(ctx.params, s.x) - fd)
    return err


def check_multiplier_matrix(ctx: EvidenceContext) -> dict[str, float]:
    """(5): the printed b_1..b_16 coefficients against the transposed Jacobian of (4)."""
    err = MaxErrors()
    for s in ctx.samples:
        err.add("(5)", s.where, multiplier_matrix(ctx.params, s.x)
                - constraint_jacobian(ctx.params, s.x).T)
    return err


def check_programmed_angles(ctx: EvidenceContext) -> dict[str, float]:
    """The programmed delta_i, phi_i against Pinocchio's IK; the printed delta_i's sign and their
    effect on (4)."""
    err = MaxErrors()
    for s in ctx.samples:
        for pr in (True, False):
            ang = programmed_angles(ctx.params, s.x[L], printed=pr)
            err.add(f"delta {_tag(pr)}", s.where, ang[:3] - s.x[:3])
            if not pr:
                err.add("phi corrected", s.where, ang[3:] - s.x[3:6])
        printed_delta = programmed_angles(ctx.params, s.x[L], printed=True)[:3]
        err.add("delta sign", s.where, printed_delta + s.x[:3])
        xd = s.x.copy()
        xd[:3] = printed_delta
        err.add("delta in (4)", s.where, constraints(ctx.params, xd))
    return err


def check_phi_arguments(ctx: EvidenceContext) -> dict[str, float]:
    """The printed phi_1, phi_2: by how much the arcsin argument exceeds 1 in magnitude, the
    smallest excess over the samples (> 0: undefined at every sample)."""
    out: dict[str, float] = {}
    for s in ctx.samples:
        args = programmed_angle_arguments(ctx.params, s.x[L], printed=True)[3:5]
        excess = float(np.min(np.abs(args))) - 1.0
        k = f"phi printed excess|{s.where}"
        out[k] = min(out.get(k, math.inf), excess)
    return out
