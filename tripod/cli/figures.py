"""``tripod figures``: write the project's figures (:mod:`tripod.cli`)."""

from __future__ import annotations

import argparse
from pathlib import Path

import tripod.cli as _cli  # the package: make_figures and make_time_optimal_figures are looked up there
from tripod.cli._args import _print_written


def _cmd_figures(args: argparse.Namespace) -> int:
    out_dir = Path(args.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = _cli.make_figures(out_dir)
    paths += _cli.make_time_optimal_figures(out_dir)
    _print_written(paths, out_dir)
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``figures`` subcommand to ``sub`` (the subparsers of :func:`tripod.cli.build_parser`)."""
    p = sub.add_parser("figures", help="write the project's figures",
                       description="Write the project's figures (tripod.viz.figures.make_figures).")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory")
    p.set_defaults(func=_cmd_figures)
