"""The paper's move and controller (:mod:`tripod.paper.control`), equations (7), (19)-(21),
against the project's trajectory and Pinocchio (the checks of :mod:`tripod.paper.checks`).
Tolerances: ``paper_support``.
"""

from __future__ import annotations

import numpy as np
import pytest
from paper_support import PARAMS, ROUND, measured, row

from tripod import paper
from tripod.paper.checks import peaks, voltage_checks


def test_eq7_packaging_path(evidence_context):
    """(7) with c = -a x0 equals the project's PackagingParabola, starts and ends at the points
    of ``docs/conventions.md`` section 4, and starts and ends at rest with zero acceleration."""
    assert row(measured(evidence_context, "packaging_path"), "(7)",
               "(p, p', p'')")["printed_move"] < ROUND
    p, dp, ddp = paper.packaging_path(PARAMS, [0.0, PARAMS.tau])
    np.testing.assert_allclose(p[0], [PARAMS.x0, PARAMS.y0, PARAMS.z0], atol=ROUND)
    np.testing.assert_allclose(p[1], [PARAMS.xk, PARAMS.y0, PARAMS.zk], atol=ROUND)
    np.testing.assert_allclose(dp, 0.0, atol=ROUND)
    np.testing.assert_allclose(ddp, 0.0, atol=ROUND)


def test_eq19_20_compensating_law(evidence_context):
    """(20) makes the deviation obey (19): with the gains of the v1 parameters (critically
    damped, b1^2 = 4 b2) a 1 mm offset decays as (1 + w t) e^(-w t), w = 20 rad/s, to RK4
    accuracy."""
    assert PARAMS.b1**2 == pytest.approx(4 * PARAMS.b2)
    assert row(measured(evidence_context, "compensating_law"), "(19)-(20)",
               "deviation")["printed_move"] < 1e-9


def test_eq21_voltages(evidence_context):
    """(21) with the r, s of the v1 parameters gives 24 V at stall (500 N) and at no load
    (0.16 m/s); along the move the corrected route's voltages equal those from Pinocchio's
    forces and peak near 22 V."""
    vc = voltage_checks(PARAMS)
    assert vc["stall (V)"] == pytest.approx(24.0, abs=0.01)
    assert vc["no-load (V)"] == pytest.approx(24.0, abs=0.01)
    r = row(measured(evidence_context, "voltages"), "(21)", "u_i along")
    assert r["corrected"] < 1e-10 and r["printed_move"] > 0.1
    pk = peaks(evidence_context)
    assert 21.0 < pk["|u| (V)"] < PARAMS.u_max
    assert 0.150 < pk["|l'| (m/s)"] < PARAMS.v_max
