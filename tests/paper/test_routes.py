"""Forces along the move by route (:mod:`tripod.paper.routes`): the Pinocchio model, the paper's
route corrected and as printed.

Tolerance: the corrected paper route and Pinocchio agree to ``FORCE`` = 1e-10 N (see
``tests/paper/paper_support.py``: cond * eps * |F| ~ 1e-12 N with a factor 100 of margin).
"""

from __future__ import annotations

import numpy as np
import pytest

from tripod.paper import routes
from tripod.parameters import Parameters

FORCE = 1e-10
PARAMS = Parameters()
T = np.linspace(0.0, PARAMS.tau, 17)


@pytest.fixture(scope="module")
def along():
    """forces_along_move for every route and variant on 17 samples of the move."""
    return {(r, v): routes.forces_along_move(PARAMS, T, r, v)
            for r in routes.ROUTES for v in ("reduced", "full")}


def test_forces_along_move_shapes(along):
    """Every route returns t, l, ldot, F as (N,) / (N, 3), servo torques (N, 3) only for full."""
    for (route, variant), d in along.items():
        np.testing.assert_array_equal(d["t"], T)
        for key in ("l", "ldot", "F"):
            assert d[key].shape == (T.size, 3), (route, variant, key)
            assert np.all(np.isfinite(d[key]))
        if variant == "full":
            assert d["servo_torques"].shape == (T.size, 3)
        else:
            assert d["servo_torques"] is None


def test_corrected_route_matches_pinocchio_printed_does_not(along):
    """The corrected paper route equals Pinocchio (both variants, F and servo torques); the
    printed one differs by newtons; lengths and rates agree on every route."""
    for variant in ("reduced", "full"):
        pin, cor, prt = (along[(r, variant)] for r in ("pinocchio", "paper", "paper-printed"))
        np.testing.assert_allclose(cor["F"], pin["F"], atol=FORCE)
        assert np.abs(prt["F"] - pin["F"]).max() > 1.0
        for d in (cor, prt):
            np.testing.assert_allclose(d["l"], pin["l"], atol=1e-12)
            np.testing.assert_allclose(d["ldot"], pin["ldot"], atol=1e-12)
    np.testing.assert_allclose(along[("paper", "full")]["servo_torques"],
                               along[("pinocchio", "full")]["servo_torques"], atol=FORCE)


def test_forces_along_move_uses_the_parameters():
    """An overridden parameter (payload 5 kg) reaches both the paper and the Pinocchio route."""
    heavy = PARAMS.replace(m_w=5.0)
    a = routes.forces_along_move(heavy, T[:3], "paper", "reduced")
    b = routes.forces_along_move(heavy, T[:3], "pinocchio", "reduced")
    c = routes.forces_along_move(PARAMS, T[:3], "pinocchio", "reduced")
    np.testing.assert_allclose(a["F"], b["F"], atol=FORCE)
    assert np.abs(b["F"] - c["F"]).max() > 1.0


def test_forces_along_move_rejects_unknown_route_and_variant():
    """An unknown route or variant raises ValueError naming the valid ones."""
    with pytest.raises(ValueError, match="route"):
        routes.forces_along_move(PARAMS, T, "mujoco", "reduced")
    with pytest.raises(ValueError, match="variant"):
        routes.forces_along_move(PARAMS, T, "paper", "half")
