"""The numerics of Cramer's rule (15) (:mod:`tripod.paper.cramer`): along the move and towards
a singularity, against the exact rational solution.
"""

from __future__ import annotations

import numpy as np
from paper_support import PARAMS

from tripod import paper
from tripod.paper.checks import move_numerics


def test_eq15_cramer_and_lu_vs_exact(evidence_context):
    """(15): along the move (cond ~ 12) Cramer and LU both agree with the exact solution to
    round-off; towards z_M -> 0 LU stays at round-off while Cramer loses digits."""
    mv = move_numerics(evidence_context)
    assert mv["cramer"].max() < 1e-14 and mv["lu"].max() < 1e-14
    assert 10 < mv["cond"].min() and mv["cond"].max() < 13
    cs = paper.cramer_study(PARAMS)
    assert np.all(cs["lu"] < 1e-14)
    assert cs["cramer"][-1] > 1e3 * cs["lu"].max()
    assert np.all(np.diff(cs["cond"][1:]) > 0)
    A = np.array([[2.0, 1.0], [1.0, 3.0]])
    np.testing.assert_allclose(paper.exact_solve(A, [3.0, 5.0]), [0.8, 1.4], rtol=1e-15)
