"""The errata report (:mod:`tripod.paper.reporting`): ``python -m tripod.paper --report`` and the
evidence table of ``docs/errata.md``, which is its output.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from paper_support import PARAMS

from tripod import paper


@pytest.fixture(scope="module")
def ev(evidence_context):
    """The whole evidence of :func:`tripod.paper.checks` (move: 161 samples, 24 random states)."""
    return paper.evidence(PARAMS, context=evidence_context)


def test_report_command(capsys):
    """``python -m tripod.paper --report`` prints the errata tables (Markdown)."""
    assert paper.main(["--report", "--samples", "9", "--random", "3"]) == 0
    out = capsys.readouterr().out
    assert "| (16) | F_1 vs Pinocchio reduced" in out
    assert "Cramer error" in out


def _table_rows(text):
    rows = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split(" | ")]
        if len(cells) == 7 and cells[0] not in ("eq.", "---"):
            rows[(cells[0], cells[1])] = cells[2:5]
    return rows


def test_errata_table_matches_report(ev):
    """docs/errata.md's evidence table is the output of ``python -m tripod.paper --report``:
    every row is there, with the same numbers (round-off-sized ones, below 1e-9, only as such)."""
    errata = (Path(__file__).resolve().parents[2] / "docs" / "errata.md").read_text()
    doc = _table_rows(errata)
    rep = _table_rows(paper.report(PARAMS, ev=ev))
    assert rep and set(rep) <= set(doc)
    for key, cells in rep.items():
        for got, want in zip(doc[key], cells, strict=True):
            if want == "–":
                assert got == "–", key
            elif float(want) < 1e-9:
                assert float(got) < 1e-9, key
            else:
                assert got == want, (key, got, want)
