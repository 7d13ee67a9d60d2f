"""The errata report (:mod:`tripod.paper.reporting`): ``python -m tripod.paper --report`` and
``docs/errata.md``, whose tables are its output and whose prose quotes only its numbers.
"""

from __future__ import annotations

import re
from decimal import Decimal

import pytest
from paper_support import PARAMS, ROOT_DIR, closed_loop_quoted

from tripod import paper
from tripod.paper.checks import FD_STEP, TIME_STEP
from tripod.paper.verdicts import EXACT, LAGRANGE, RELATIVE

ERRATA = ROOT_DIR / "docs" / "errata.md"
#: Below this, a number is round-off: its last digits depend on the machine (BLAS), so the docs
#: and the report need only agree that it is below (the verdicts' tolerance EXACT).
ROUND_OFF = EXACT


@pytest.fixture(scope="module")
def report_text(evidence):
    """The report of the shared evidence (move: 161 samples, 24 random states)."""
    return paper.report(PARAMS, ev=evidence)


def test_report_command(capsys):
    """``python -m tripod.paper --report`` prints the errata tables (Markdown)."""
    assert paper.main(["--report", "--samples", "9", "--random", "3"]) == 0
    out = capsys.readouterr().out
    assert "| (16) | F_1 of the printed route vs Pinocchio reduced" in out
    assert "| (13) T_psi | (I_4z + I_5x + I_6z) psi'' = T_psi | **paper error** |" in out
    assert "Cramer error" in out


def _tables(text: str) -> dict[str, dict[tuple[str, str], list[str]]]:
    """Markdown tables by their header's first three cells; rows keyed by their first two."""
    out: dict[str, dict[tuple[str, str], list[str]]] = {}
    current: dict[tuple[str, str], list[str]] | None = None
    for line in text.splitlines():
        if not line.startswith("| "):
            current = None
            continue
        if line.startswith("|---"):
            continue
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip())[1:-1]]
        if current is None:
            current = out.setdefault(" | ".join(cells[:3]), {})
        assert (cells[0], cells[1]) not in current, cells[:2]      # keys are unique
        current[(cells[0], cells[1])] = cells[2:]
    return out


_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*(?:e[-+]?\d+)?)")


def _same(doc: str, rep: str, loose: bool = False) -> bool:
    """Two cells agree: equal text, or numbers equal as printed (round-off, below
    :data:`ROUND_OFF`, only as such; ``loose``: within a factor 10, for Cramer's round-off)."""
    if doc == rep:
        return True
    a, b = _NUMBER.findall(doc), _NUMBER.findall(rep)
    if len(a) != len(b) or _NUMBER.sub("#", doc) != _NUMBER.sub("#", rep):
        return False
    for x, y in zip(a, b, strict=True):
        x, y = float(x), float(y)
        if x == y or (abs(x) < ROUND_OFF and abs(y) < ROUND_OFF):
            continue
        if not (loose and 0.1 < x / y < 10):
            return False
    return True


@pytest.mark.parametrize("header", ["eq. | as printed | verdict", "eq. | quantity | printed, move",
                                    "z_M (m) | cond(A) | D"])
def test_errata_tables_match_report(report_text, header):
    """The verdict table, the full evidence table and the Cramer table of ``docs/errata.md`` are
    the output of ``python -m tripod.paper --report``: the same rows in the same order, the same
    cells (numbers below 1e-9 only as round-off; the Cramer errors near the singularity, which are
    round-off of determinants, within a factor 10)."""
    doc = _tables(ERRATA.read_text(encoding="utf-8"))[header]
    rep = _tables(report_text)[header]
    assert list(doc) == list(rep), header
    for key, cells in rep.items():
        for got, want in zip(doc[key], cells, strict=True):
            assert _same(got, want, loose=header.startswith("z_M")), (key, got, want)


# ----------------------------------------------------------------------------------------------
# the numbers of the prose
# ----------------------------------------------------------------------------------------------
#: Numbers of ``docs/errata.md``'s prose that are inputs, not results, each with its source.
INPUTS = {
    "1e-6": FD_STEP,             # the step of the Jacobian check (4)
    "1e-4": TIME_STEP,           # the step of the time-law check (7)
    "1e-9": EXACT,               # the verdicts' tolerances
    "1e-7": LAGRANGE,
    "1e-12": RELATIVE,
}

_PROSE_NUMBER = re.compile(
    r"(?<![\w.^/-])(\d+\.\d+(?:e[-+]?\d+)?|\d+e[-+]?\d+|\d+(?= ?(?:N\b|V\b|J\b|mm\b|kg\b|rad\b|%"
    r"|samples|random)))(?![\w.])")


#: The headers of the tables that ``docs/errata.md`` copies from the report (checked cell by cell
#: by :func:`test_errata_tables_match_report`); the prose test reads every other table.
GENERATED = ("| eq. | as printed | verdict |", "| eq. | quantity | printed, move |",
             "| z_M (m) | cond(A) | D |")


def prose(text: str) -> str:
    """``text`` without code blocks, inline code, the generated tables, image lines and link
    targets; "+-" reads as a sign."""
    text = re.sub(r"```.*?```", "", text, flags=re.S)
    text = re.sub(r"`[^`]*`", "", text)
    text = re.sub(r"\]\([^)]*\)", "]", text)
    text = text.replace("+-", "\u00b1")
    out, generated = [], False
    for line in text.splitlines():
        if line.startswith("|"):
            generated = generated or line.startswith(GENERATED)
            if generated:
                continue
        else:
            generated = False
        if not line.startswith("!["):
            out.append(line)
    return "\n".join(out)


def prose_numbers(text: str) -> list[tuple[str, bool]]:
    """The numbers of the prose of ``text``: (as written, followed by ``%``)."""
    body = prose(text)
    return [(m.group(1), body[m.end():m.end() + 2].strip().startswith("%"))
            for m in _PROSE_NUMBER.finditer(body)]


def _matches(number: str, percent: bool, values: list[float]) -> bool:
    """``number`` (as written, ``percent``: divided by 100) is one of ``values`` rounded to as
    many significant digits as it is written with."""
    d = Decimal(number)
    digits = max(len(d.as_tuple().digits), 1)
    target = float(d) / (100 if percent else 1)
    for v in values:
        if v == 0.0:
            if target == 0.0:
                return True
            continue
        if float(f"{v:.{digits}g}") == pytest.approx(target, rel=1e-12, abs=0.0):
            return True
    return False


def test_errata_prose_numbers_come_from_the_report(report_text, closed_loop):
    """Every number in the prose of ``docs/errata.md`` (outside code and the generated tables,
    so the hand-written corrections included) is a number
    of the report, to the digits it is written with, or a closed-loop number of
    ``test_eq19_21_closed_loop_on_the_plant``, or an input of the checks (:data:`INPUTS`,
    checked against the code)."""
    values = [abs(float(x)) for x in _NUMBER.findall(report_text)]
    cl = [float(x) for x in closed_loop_quoted(closed_loop).values()]
    numbers = prose_numbers(ERRATA.read_text(encoding="utf-8"))
    assert len(numbers) > 40                   # the extraction sees the prose
    for text, value in INPUTS.items():
        assert float(text) == value, text
    unbacked = [number for number, percent in numbers if number not in INPUTS
                and not (_matches(number, percent, values) or _matches(number, False, cl))]
    assert not unbacked


def test_prose_number_extraction():
    """The extraction takes decimals, exponents and integers with a unit, in the prose and in
    hand-written tables, and skips equation numbers, subscripts, powers, the second number of a
    range, code and the generated tables; a wrong number is caught."""
    text = ("F_1 is off by 25.3 N (16), l_1^2 and 10x10; 24 V at stall, 161 samples, 18.4 %, "
            "`h = 1e-6`, 11.2-12.5 and 1.4e-13 N within +-0.3 m/s.\n"
            "| eq. | quantity | printed, move | x |\n|---|---|---|---|\n| (1) | a | 99.9 | 1 |\n"
            "\n| hand | table |\n|---|---|\n| 7.5 | b |\n")
    assert prose_numbers(text) == [("25.3", False), ("24", False), ("161", False),
                                   ("18.4", True), ("11.2", False), ("1.4e-13", False),
                                   ("0.3", False), ("7.5", False)]
    assert _matches("25.3", False, [25.31, 3.0])
    assert _matches("18.4", True, [0.1844])
    assert not _matches("25.4", False, [25.31, 3.0])


def test_errata_quotes_the_report_lines(report_text):
    """The lines the report prints besides its tables (samples, the end points, the phi bound,
    (21)'s stall and no-load voltages, (15) along the move, the I_r note, the peaks) are in
    ``docs/errata.md``, with the same numbers (round-off below 1e-9 only as such)."""
    doc_lines = ERRATA.read_text(encoding="utf-8").splitlines()
    start = report_text.index("Samples:")
    lines = report_text[start:report_text.index("(15) towards the singularity")].splitlines()
    lines.append(report_text[report_text.index("Peaks along the move"):].strip())
    lines = [x for x in lines if x.strip()]
    assert len(lines) == 7
    for line in lines:
        prefix = line.split(":")[0]
        found = [d for d in doc_lines if d.startswith(prefix + ":")]
        assert len(found) == 1 and _same(found[0], line), line
