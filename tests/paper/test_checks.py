"""The table of checks (:mod:`tripod.paper.checks`), its context
(:mod:`tripod.paper.evidence_context`) and the errata rows (:mod:`tripod.paper.errata_table`).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from paper_support import PARAMS, check_errors

from tripod.paper.checks import CHECKS, run_checks
from tripod.paper.errata_table import ROWS, rows
from tripod.paper.evidence_context import EvidenceContext, MaxErrors

ROOT = Path(__file__).resolve().parents[2]


def test_checks_measure_every_row(evidence_context, evidence):
    """Each check returns ``"<key>|move"`` / ``"<key>|rand"`` errors; together they fill every
    cell of every row of the errata table (and :func:`run_checks` merges them: on a small
    context, run_checks equals the merged checks)."""
    errors = {}
    for name in CHECKS:
        out = check_errors(evidence_context, name)
        assert out, name
        assert all(re.fullmatch(r".+\|(move|rand)", k) for k in out), name
        assert all(v >= 0.0 for v in out.values()), name
        errors.update(out)
    assert evidence["errors"] == errors
    small = EvidenceContext(PARAMS, samples=5, n_random=2, seed=1)
    merged = {}
    for check in CHECKS.values():
        merged.update(check(small))
    assert run_checks(small) == merged
    for r, spec in zip(rows(errors), ROWS, strict=True):
        assert r["corrected"] is not None, spec
        assert (r["printed_move"] is None) == spec.rand_only, spec
        assert (r["printed_random"] is None) == spec.move_only, spec


def test_rows_of_unmeasured_checks_are_empty():
    """A row whose keys no check measured has ``None`` cells; unknown check names raise."""
    assert all(r["printed_move"] is None and r["corrected"] is None for r in rows({}))
    with pytest.raises(KeyError):
        run_checks(EvidenceContext(PARAMS, samples=2, n_random=1), ["no such check"])


def test_rows_name_existing_tests():
    """Every row names a test function that exists in the file it names."""
    for spec in ROWS:
        path, name = spec.test.split("::")
        assert f"def {name}(" in (ROOT / path).read_text(), spec.test


def test_context_is_deterministic():
    """Two contexts with the same seed draw the same states and give the same errors."""
    a = EvidenceContext(PARAMS, samples=5, n_random=2, seed=3)
    b = EvidenceContext(PARAMS, samples=5, n_random=2, seed=3)
    for (wa, *xa), (wb, *xb) in zip(a.motions, b.motions, strict=True):
        assert wa == wb
        for u, v in zip(xa, xb, strict=True):
            np.testing.assert_array_equal(u, v)
    assert run_checks(a, ["energies", "joint_order"]) == run_checks(b, ["energies", "joint_order"])


def test_max_errors_tally():
    """The tally keeps the largest absolute value per key, starting at 0."""
    err = MaxErrors()
    err.add("x", "move", [-3.0, 1.0])
    err.add("x", "move", 2.0)
    err.add("x", "rand", 0.0)
    assert err == {"x|move": 3.0, "x|rand": 0.0}
