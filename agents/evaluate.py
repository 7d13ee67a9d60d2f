"""Score learned policies and the classical controllers on the episodes of `docs/conventions.md` section 6.

One row per controller and condition, with the keys of ``tripod.benchmarking.ROW_KEYS`` (means
over the episodes) plus ``<key>_std`` spreads; every row comes from
:func:`agents.policies.score_policy`, i.e. from ``tripod.sim.run_episode`` and
``tripod.benchmarking.score``, the code of ``benchmarks/tracking.py``.

Example:
    .venv/bin/python -m agents.evaluate agents/pretrained/sac_residual agents/pretrained/td3_voltage \\
        --episodes 20 --seed 0 --baselines --json docs/rl_table.json --markdown
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

from agents.policies import LearnedPolicy, baseline_policies, score_policy
from tripod.benchmarking import CONDITIONS

__all__ = ["build_parser", "evaluate", "format_markdown", "main"]


def build_parser() -> argparse.ArgumentParser:
    """The command-line parser of :func:`main`."""
    p = argparse.ArgumentParser(prog="python -m agents.evaluate", description=__doc__.split("\n")[0])
    p.add_argument("runs", nargs="*", type=Path, help="run folders of agents.train")
    p.add_argument("--conditions", nargs="*", default=None,
                   help="conditions of docs/conventions.md section 6 "
                        "(default: all of tripod.benchmarking.CONDITIONS)")
    p.add_argument("--episodes", type=int, default=20, help="episodes per condition")
    p.add_argument("--seed", type=int, default=0, help="seed of tripod.benchmarking.episodes")
    p.add_argument("--baselines", action="store_true",
                   help="also score tripod.benchmarking.CONTROLLERS (compensating full and "
                        "reduced, PD, feed-forward = open loop)")
    p.add_argument("--baseline-dts", type=float, nargs="+", default=[0.01, 0.001],
                   help="control periods of the baselines, s (10 ms: the env's; 1 ms: tracking.py's)")
    p.add_argument("--plant", choices=("compiled", "python"), default="compiled",
                   help="plant backend (default: compiled; python: the reference)")
    p.add_argument("--json", type=Path, default=None, help="write the rows to this JSON file")
    p.add_argument("--markdown", action="store_true", help="print a markdown table")
    return p


def evaluate(runs: list[Path], conditions: list[str] | None = None, episodes: int = 20,
             seed: int = 0, baselines: bool = False, baseline_dts: tuple[float, ...] = (0.01, 0.001),
             progress: bool = True, plant: str = "compiled") -> list[dict[str, Any]]:
    """The rows of the table: every policy on every condition.

    Args:
        runs: Run folders of :mod:`agents.train`.
        conditions: Conditions of `docs/conventions.md` section 6 (``None``: all).
        episodes: Episodes per condition.
        seed: Seed of the episode specs.
        baselines: Add the classical controllers.
        baseline_dts: Their control periods, s.
        progress: Print one line per row to stderr.
        plant: The plant backend (``"compiled"`` or ``"python"``).
    """
    policies = [LearnedPolicy(r) for r in runs]
    if baselines:
        policies += baseline_policies(baseline_dts)
    rows = []
    for cond in conditions or list(CONDITIONS):
        for pol in policies:
            t0 = time.perf_counter()
            row, _ = score_policy(pol, cond, episodes, seed, plant_kwargs={"backend": plant})
            row["eval_wall_clock_s"] = round(time.perf_counter() - t0, 2)
            rows.append(row)
            if progress:
                print(f"{pol.name:>24s} {cond:>10s}: rms {row['rms_mm']:.3f} mm, "
                      f"max {row['max_mm']:.3f} mm, failures {row['failures']} "
                      f"({row['eval_wall_clock_s']} s)", file=sys.stderr)
    return rows


def _f(x: Any, digits: int = 3) -> str:
    if isinstance(x, float):
        return "n/a" if x != x else f"{x:.{digits}g}"
    return str(x)


def _z(x: float) -> float:
    """A spread below round-off (deterministic episodes) shown as 0."""
    return 0.0 if abs(x) < 1e-12 else x


def format_markdown(rows: list[dict[str, Any]]) -> str:
    """A markdown table: RMS error of E as mean ± std over the episodes (mm), the worst RMS,
    the largest error, peaks (maxima over the episodes), violation and failure counts."""
    head = ("controller", "condition", "episodes", "RMS E [mm] mean ± std", "worst RMS [mm]",
            "max E [mm]", "peak abs(F) [N]", "peak abs(u) [V]", "violations", "failures")
    lines = ["| " + " | ".join(head) + " |", "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        cells = (r["controller"], r["condition"], str(r["episodes"]),
                 f"{_f(r['rms_mm'])} ± {_f(_z(r.get('rms_mm_std', float('nan'))), 2)}",
                 _f(r.get("rms_mm_worst", float("nan"))), _f(r["max_mm"]), _f(r["peak_force_N"]),
                 _f(r["peak_voltage_V"]), str(r["violations"]), str(r["failures"]))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point (``python -m agents.evaluate``)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser().parse_args(argv)
    if not args.runs and not args.baselines:
        build_parser().error("give run folders and/or --baselines")
    rows = evaluate(args.runs, args.conditions, args.episodes, args.seed, args.baselines,
                    tuple(args.baseline_dts), plant=args.plant)
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(rows, indent=1) + "\n")
    if args.markdown or not args.json:
        print(format_markdown(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
