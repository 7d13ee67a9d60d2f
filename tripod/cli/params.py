"""``tripod params``: the default parameter set with units and sources (:mod:`tripod.cli`)."""

from __future__ import annotations

import argparse

from tripod.parameters import PARAMETER_INFO, Parameters


def parameter_table(markdown: bool = False, params: Parameters | None = None) -> str:
    """The parameter table: name, value, unit, source (paper/assumption), description.

    With ``markdown=True`` it is a GitHub-flavoured Markdown table, as pasted in the README.
    """
    params = params if params is not None else Parameters()
    values = params.as_dict()
    header = ("name", "value", "unit", "source", "description")
    rows = [
        (name, f"{values[name]:.6g}", info.unit, info.source, info.description)
        for name, info in PARAMETER_INFO.items()
    ]
    if markdown:
        lines = ["| " + " | ".join(header) + " |", "|---|---:|---|---|---|"]
        for name, value, unit, source, desc in rows:
            cells = (f"`{name}`", value, unit, source, desc.replace("|", "\\|"))
            lines.append("| " + " | ".join(cells) + " |")
        return "\n".join(lines)
    widths = [max(len(r[j]) for r in (header, *rows)) for j in range(4)]
    lines = []
    for row in (header, *rows):
        cells = [row[0].ljust(widths[0]), row[1].rjust(widths[1]), row[2].ljust(widths[2]),
                 row[3].ljust(widths[3]), row[4]]
        lines.append("  ".join(cells).rstrip())
    n_paper = sum(1 for r in rows if r[3] == "paper")
    lines.append(f"{n_paper} from the paper, {len(rows) - n_paper} project assumptions "
                 "(docs/conventions.md section 2)")
    return "\n".join(lines)


def _cmd_params(args: argparse.Namespace) -> int:
    print(parameter_table(markdown=args.markdown))
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``params`` subcommand to ``sub`` (the subparsers of :func:`tripod.cli.build_parser`)."""
    p = sub.add_parser("params", help="the default parameter set v1",
                       description="The default parameters (docs/conventions.md section 2) with units "
                       "and "
                       "source: 'paper' or 'assumption' (not given by the paper).")
    p.add_argument("--markdown", action="store_true", help="a Markdown table (for the README)")
    p.set_defaults(func=_cmd_params)
