"""The verdict on each printed formula (:mod:`tripod.paper.verdicts`): every printed formula is
evaluated in the paper's own joint order and scope and in the project's, and the stated verdict
(paper error, convention, holds) must follow from the two errors; ``docs/errata.md`` states the
same verdicts in its table, its corrections and its summary.
"""

from __future__ import annotations

import re

import pytest
from paper_support import ROOT_DIR, closed_loop_holds

from tripod.paper.verdicts import (
    CONVENTION,
    EXACT,
    HOLDS,
    PAPER_ERROR,
    SEPARATION,
    VERDICTS,
    classify,
    frame_error,
)

ERRATA = ROOT_DIR / "docs" / "errata.md"
LABELS = [v.label for v in VERDICTS]


@pytest.fixture(scope="module")
def errors(evidence):
    """The errors of every check (:func:`tripod.paper.checks.run_checks`)."""
    return evidence["errors"]


def test_labels_are_unique_and_verdicts_valid():
    """Every row has a unique label, one of the three verdicts and a test that exists."""
    assert len(set(LABELS)) == len(LABELS)
    for v in VERDICTS:
        assert v.verdict in (PAPER_ERROR, CONVENTION, HOLDS), v.label
        for test in (v.test, v.paper.test, v.project.test):
            if test:
                path, name = test.split("::")
                assert f"def {name}(" in (ROOT_DIR / path).read_text(), test
        assert (v.paper.key is None) == bool(v.paper.test), v.label
        assert (v.project.key is None) == bool(v.project.test), v.label


@pytest.mark.parametrize("label", LABELS)
def test_verdict(label, errors, closed_loop):
    """The printed formula, evaluated in the paper's frame (its joint order and scope) and in the
    project's, gets the stated verdict; no verdict rests on an error near the tolerance: a
    failing frame is off by more than SEPARATION x tol, a passing one by less than tol. A frame
    measured in closed loop on the plant passes by :func:`closed_loop_holds`."""
    v = VERDICTS[LABELS.index(label)]
    measured = []
    for frame in (v.paper, v.project):
        if frame.key is None:
            assert frame.test.endswith("test_eq19_21_closed_loop_on_the_plant")
            measured.append(0.0 if closed_loop_holds(closed_loop) else float("inf"))
            continue
        err = frame_error(frame, errors)
        assert err is not None, (label, frame.key)
        assert err <= v.tol or err > SEPARATION * v.tol, (label, frame.key, err)
        measured.append(err)
    assert classify(*measured, v.tol) == v.verdict, (label, measured)


def test_classify():
    """Both frames fail: paper error; only the project's: convention; neither: holds; only the
    paper's: undecided (a formula right in the project's frame but wrong in the paper's own)."""
    assert classify(1.0, 1.0, EXACT) == PAPER_ERROR
    assert classify(0.0, 1.0, EXACT) == CONVENTION
    assert classify(0.0, 0.0, EXACT) == HOLDS
    assert classify(1.0, 0.0, EXACT) == "undecided"


def _section(text: str, heading: str) -> str:
    start = text.index(heading)
    end = text.find("\n## ", start + len(heading))
    return text[start:] if end < 0 else text[start:end]


def _table(section: str) -> list[list[str]]:
    out = []
    for line in section.splitlines():
        if line.startswith("| ") and not line.startswith("|---"):
            out.append([c.strip() for c in re.split(r"(?<!\\)\|", line.strip())[1:-1]])
    return out[1:]                         # without the header


def test_errata_corrections_list_every_row_that_does_not_hold():
    """``docs/errata.md``'s corrections table has one row for each formula whose verdict is not
    *holds*, in the order of the verdicts, and names its verdict."""
    text = ERRATA.read_text(encoding="utf-8")
    table = _table(_section(text, "## Corrections"))
    expected = [(v.label, v.verdict) for v in VERDICTS if v.verdict != HOLDS]
    assert [(r[0], r[1].strip("*")) for r in table] == expected


def test_errata_summary_lists_the_verdicts():
    """The summary's three lists (paper errors, conventions, holds) name exactly the labels of
    each verdict."""
    text = _section(ERRATA.read_text(encoding="utf-8"), "## Summary")
    for verdict, heading in ((PAPER_ERROR, "**Paper errors**"), (CONVENTION, "**Conventions**"),
                             (HOLDS, "**Hold**")):
        start = text.index(heading)
        bullet = text[start:text.find("\n* ", start)]
        named = re.findall(r"`([^`]+)`", bullet)
        assert named == [v.label for v in VERDICTS if v.verdict == verdict], verdict


def test_verdict_labels_read_as_in_the_report(evidence):
    """The verdict rows of the evidence carry the stated verdicts and measured ones that agree
    wherever both frames are measured in :mod:`tripod.paper`."""
    for r in evidence["verdicts"]:
        assert r["measured"] in (None, r["verdict"]), r["label"]
    assert sum(r["measured"] is None for r in evidence["verdicts"]) == 2   # the closed loop
