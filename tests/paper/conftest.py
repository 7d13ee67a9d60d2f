"""Fixtures of the tests of :mod:`tripod.paper`: the whole evidence once, and the closed loop on
the plant that checks (19)-(21) independently (the paper's route may not import the plant, its
tests may)."""

from __future__ import annotations

import pytest
from paper_support import check_errors, run_closed_loop

from tripod import paper
from tripod.paper.checks import CHECKS


@pytest.fixture(scope="session")
def evidence(evidence_context):
    """:func:`tripod.paper.evidence` on the shared context (move: 161 samples, 24 random), from
    the errors of every check measured once (``paper_support.check_errors``)."""
    errors = {}
    for name in CHECKS:
        errors.update(check_errors(evidence_context, name))
    return paper.evidence(context=evidence_context, errors=errors)


@pytest.fixture(scope="session")
def closed_loop() -> dict:
    """:func:`paper_support.run_closed_loop`, once per session (about 1 s)."""
    return run_closed_loop()
