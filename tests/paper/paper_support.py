"""Shared helpers of the tests of :mod:`tripod.paper`: tolerances, the evidence rows of some
checks, independent rotation matrices and random full-model states.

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

import math

import numpy as np

from tripod import paper
from tripod.paper.checks import run_checks
from tripod.paper.errata_table import rows
from tripod.paper.evidence_context import EvidenceContext
from tripod.parameters import Parameters

ROUND = 1e-12
FORCE = 1e-10
ENERGY = 1e-12
FD = 1e-8

PARAMS = Parameters()
G, PSI, AL, BE = 9, 10, 11, 12


def measured(ctx: EvidenceContext, *checks: str) -> dict:
    """The evidence of some checks of :data:`tripod.paper.checks.CHECKS`: ``"errors"`` and the
    ``"rows"`` of the errata table (cells of other checks are ``None``)."""
    errors = run_checks(ctx, checks)
    return {"errors": errors, "rows": rows(errors)}


def row(ev, eq, quantity_start):
    """The one row of ``ev`` with equation ``eq`` whose quantity starts with ``quantity_start``."""
    found = [r for r in ev["rows"] if r["eq"] == eq and r["quantity"].startswith(quantity_start)]
    assert len(found) == 1, (eq, quantity_start)
    return found[0]


def rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def random_full_state(rng, gripper=True):
    """A paper-order state (q, v) at a random workspace point, at rest in acceleration, with
    random gripper angles and rates (or the gripper held)."""
    p = paper.random_points(PARAMS, 1, seed=int(rng.integers(1 << 31)))[0]
    s = paper.kinematic_state(PARAMS, p, rng.uniform(-0.3, 0.3, 3), np.zeros(3))
    q, v = s.q.copy(), s.v.copy()
    if gripper:
        q[PSI:13] = rng.uniform(-1.0, 1.0, 3)
        v[PSI:13] = rng.uniform(-2.0, 2.0, 3)
    return q, v
