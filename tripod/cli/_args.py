"""The argparse types and choices, and the output helper, shared by the subcommands of ``tripod``
(:mod:`tripod.cli`)."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from tripod.parameters import PARAMETER_INFO

MODELS = ("full", "reduced")
#: Largest accepted ``--samples`` (a guard against typos such as 1e9).
MAX_SAMPLES = 100_000


def _tau_arg(text: str) -> float:
    """argparse type of ``--tau``: a finite duration > 0 s inside the parameter's valid range."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a duration in seconds, got {text!r}") from None
    if not math.isfinite(value) or value <= 0.0:
        raise argparse.ArgumentTypeError(f"must be a finite duration > 0 s, got {text!r}")
    info = PARAMETER_INFO["tau"]
    if not info.low <= value <= info.high:
        raise argparse.ArgumentTypeError(
            f"must lie in [{info.low:g}, {info.high:g}] s, got {text!r}"
        )
    return value


def _samples_arg(text: str) -> int:
    """argparse type of ``--samples``: an integer in [2, MAX_SAMPLES]."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= 2, got {text!r}") from None
    if value < 2:
        raise argparse.ArgumentTypeError(
            f"must be at least 2 (the two ends t = 0 and t = tau), got {value}"
        )
    if value > MAX_SAMPLES:
        raise argparse.ArgumentTypeError(f"must be at most {MAX_SAMPLES}, got {value}")
    return value


def _real_arg(text: str) -> float:
    """argparse type of the real options of ``optimize-time``: any float, NaN included, so that
    the library's validation names the parameter and its range."""
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None


def _print_written(paths: list[Path], out_dir: Path | str) -> None:
    """The written files on stdout, one per line, and their count on stderr."""
    for path in paths:
        print(path)
    print(f"{len(paths)} figure(s) written to {out_dir}", file=sys.stderr)
