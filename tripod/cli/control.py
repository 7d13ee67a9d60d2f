"""``tripod control``: closed-loop runs of the controllers on the packaging move, with figures
(:mod:`tripod.cli`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from tripod.benchmarking import CONTROLLERS, markdown_table
from tripod.cli._args import _print_written


def _cmd_control(args: argparse.Namespace) -> int:
    # lazy: pyplot costs 0.3 s of start-up that the other subcommands do not need
    from tripod.viz.control_plots import control_demo  # noqa: PLC0415

    paths, rows = control_demo(Path(args.out), args.controllers)
    print(markdown_table(rows))
    _print_written(paths, args.out)
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``control`` subcommand to ``sub`` (the subparsers of :func:`tripod.cli.build_parser`)."""
    p = sub.add_parser("control", help="closed-loop runs of the controllers, with figures",
                       description="Run the controllers on the packaging move (nominal full "
                       "plant, 1 kHz) and write tracking error / force / voltage figures.")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory")
    p.add_argument("--controllers", nargs="+", choices=CONTROLLERS, default=None,
                   metavar="NAME", help=f"subset of {', '.join(CONTROLLERS)} (default: all)")
    p.set_defaults(func=_cmd_control)
