"""The evaluation script :mod:`agents.evaluate` and the shipped policies.

The shipped policies in ``agents/pretrained/`` reproduce their stored rows
(``reference_rows.json``: one episode per condition of `docs/conventions.md` section 6, seed 0)
within ``RMS_REL_TOL`` relative + ``RMS_ABS_TOL_MM`` absolute on the RMS and maximum error of E.
"""

from __future__ import annotations

import json

import pytest

from agents import PRETRAINED_DIR
from agents.evaluate import evaluate

# Tolerance of the shipped rows. The stored rows were scored on the plant's KKT route; re-scored
# on the polar route (the same physics, round-off apart) they agree to 4e-8 relative, since the
# closed loop is stable and a float32 policy sees only round-off changes of its inputs. 1e-3 keeps
# four decades for other CPUs' float32 kernels and fails on any change of the plant, the controller,
# the observation or the action scaling that moves a row by more than 0.1 %.
#: Tolerance of the shipped rows: relative part.
RMS_REL_TOL = 1e-3
#: Tolerance of the shipped rows: absolute part, mm.
RMS_ABS_TOL_MM = 1e-3

_SHIPPED = sorted(p for p in PRETRAINED_DIR.glob("*") if (p / "reference_rows.json").exists())


@pytest.mark.skipif(not _SHIPPED, reason="no shipped policy with reference rows")
@pytest.mark.parametrize("run", _SHIPPED, ids=[p.name for p in _SHIPPED])
def test_shipped_policy_reproduces_its_rows(run):
    """A shipped policy re-scored on its stored episodes reproduces its reference rows within the
    stated tolerance (0.1 % + 0.001 mm on RMS and max error of E; failures equal)."""
    stored = json.loads((run / "reference_rows.json").read_text())
    conditions = [r["condition"] for r in stored]
    rows = evaluate([run], conditions, episodes=stored[0]["episodes"], seed=0, progress=False)
    assert len(rows) == len(stored)
    for got, ref in zip(rows, stored, strict=True):
        assert got["condition"] == ref["condition"]
        assert got["failures"] == ref["failures"]
        for key in ("rms_mm", "max_mm"):
            assert got[key] == pytest.approx(ref[key], rel=RMS_REL_TOL, abs=RMS_ABS_TOL_MM), key
