"""Score learned policies and the classical controllers on the episodes of `docs/conventions.md` section 6.

One row per controller and condition, with the keys of ``tripod.benchmarking.ROW_KEYS`` (means
over the episodes) plus ``<key>_std`` spreads; every row comes from
:func:`agents.policies.score_policy`, i.e. from ``tripod.sim.run_episode`` and
``tripod.benchmarking.score``, the code of ``benchmarks/tracking.py``.

The episodes are those of ``tripod.benchmarking.episodes`` in the **test** set by default
(``--split test``, benchmark seed ``tripod.benchmarking.SEEDS["test"]`` = 0); ``--split
validation`` scores the episodes that ``agents.train --eval-freq`` selects models on, and
``--seed S`` any other list. Learned policies act deterministically unless ``--stochastic``
(sampled actions from torch's generator, seeded per row with the benchmark seed).

Run folders are positional arguments or ``--runs DIR ...``, before or after the options: the
values of ``--conditions`` that are not condition names are taken as run folders, so that
``--conditions nominal payload runs/sac_1`` scores ``runs/sac_1`` on two conditions.
``--save-logs DIR`` writes every episode's simulation log to DIR, for ``tripod view --log``.

Example:
    .venv/bin/python -m agents.evaluate agents/pretrained/sac_dob agents/pretrained/ppo_dob \\
        --episodes 20 --baselines --json docs/rl_table.json --markdown
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

import torch

from agents.policies import LearnedPolicy, Policy, baseline_policies, score_policy
from tripod.benchmarking import CONDITIONS, SEEDS, SPLITS

__all__ = ["build_parser", "parse_args", "evaluate", "format_markdown", "main", "benchmark_seed"]

#: Names ``--conditions`` accepts (``"all"``: the deprecated name of ``"combined"``).
_CONDITION_NAMES = (*CONDITIONS, "all")


class _ConditionsAction(argparse.Action):
    """``--conditions``: the leading values that are condition names; the others are run folders
    (kept in ``namespace.trailing_runs``), so that the option does not swallow them."""

    def __call__(self, parser, namespace, values, option_string=None):
        conds = list(getattr(namespace, self.dest, None) or [])
        runs = list(getattr(namespace, "trailing_runs", None) or [])
        for v in values:
            (conds if v in _CONDITION_NAMES and not runs else runs).append(v)
        setattr(namespace, self.dest, conds)
        namespace.trailing_runs = [Path(r) for r in runs]


class _ActionMode:
    """An SB3 model whose ``predict`` uses a fixed ``deterministic`` flag, whatever the caller's."""

    def __init__(self, model, deterministic: bool):
        self.model = model
        self.deterministic = deterministic

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        return self.model.predict(obs, state=state, episode_start=episode_start,
                                  deterministic=self.deterministic)


def _with_action_mode(policy: Policy, deterministic: bool) -> Policy:
    """A learned policy acting deterministically (as given) or with sampled actions."""
    if deterministic:
        return policy

    def factory():
        ctrl = policy.make_controller()
        ctrl.model = _ActionMode(ctrl.model, False)
        return ctrl

    return Policy(f"{policy.name} (stochastic)", policy.control_dt, factory,
                  {**policy.meta, "deterministic": False})


def benchmark_seed(split: str | None = None, seed: int | None = None) -> int:
    """The seed of ``tripod.benchmarking.episodes``: ``seed`` when given, else that of the split
    (``"test"`` when neither is given).

    Raises:
        ValueError: both given, or an unknown split.
    """
    if seed is not None and split is not None:
        raise ValueError(f"give split or seed, not both (split={split!r}, seed={seed})")
    if seed is not None:
        return int(seed)
    split = split or "test"
    if split not in SEEDS:
        raise ValueError(f"split must be one of {SPLITS}, got {split!r}")
    return int(SEEDS[split])


def build_parser() -> argparse.ArgumentParser:
    """The command-line parser of :func:`main`."""
    p = argparse.ArgumentParser(prog="python -m agents.evaluate", description=__doc__.split("\n")[0])
    p.add_argument("runs", nargs="*", type=Path, help="run folders of agents.train")
    p.add_argument("--runs", dest="runs_opt", nargs="+", type=Path, action="extend", default=[],
                   metavar="RUN", help="run folders (the same as the positional ones)")
    p.add_argument("--conditions", nargs="+", action=_ConditionsAction, default=None,
                   metavar="CONDITION",
                   help=f"conditions of docs/conventions.md section 6, of {_CONDITION_NAMES} "
                        "(default: all of tripod.benchmarking.CONDITIONS); values after them that "
                        "are not condition names are run folders")
    p.add_argument("--episodes", type=int, default=20, help="episodes per condition")
    which = p.add_mutually_exclusive_group()
    which.add_argument("--split", choices=SPLITS, default=None,
                       help="episode set of tripod.benchmarking.episodes (default: test)")
    which.add_argument("--seed", type=int, default=None,
                       help="benchmark seed of tripod.benchmarking.episodes, instead of --split")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--deterministic", dest="deterministic", action="store_true", default=True,
                      help="deterministic actions of the learned policies (default)")
    mode.add_argument("--stochastic", dest="deterministic", action="store_false",
                      help="sampled actions of the learned policies")
    p.add_argument("--baselines", action="store_true",
                   help="also score tripod.benchmarking.CONTROLLERS (compensating full and "
                        "reduced, PD, feed-forward = open loop)")
    p.add_argument("--baseline-dts", type=float, nargs="+", default=[0.01, 0.001],
                   help="control periods of the baselines, s (10 ms: the env's; 1 ms: tracking.py's)")
    p.add_argument("--plant", choices=("compiled", "python"), default="compiled",
                   help="plant backend (default: compiled; python: the reference)")
    p.add_argument("--save-logs", type=Path, default=None, metavar="DIR",
                   help="write every episode's simulation log to DIR "
                   "(<policy>_<condition>_<T>ms_ep<k>.npz; replay: tripod view --log)")
    p.add_argument("--json", type=Path, default=None, help="write the rows to this JSON file")
    p.add_argument("--markdown", action="store_true", help="print a markdown table")
    return p


def evaluate(runs: list[Path], conditions: list[str] | None = None, episodes: int = 20,
             seed: int | None = None, baselines: bool = False,
             baseline_dts: tuple[float, ...] = (0.01, 0.001), progress: bool = True,
             plant: str = "compiled", *, split: str | None = None, deterministic: bool = True,
             save_logs: Path | None = None) -> list[dict[str, Any]]:
    """The rows of the table: every policy on every condition.

    Args:
        runs: Run folders of :mod:`agents.train`.
        conditions: Conditions of `docs/conventions.md` section 6 (``None``: all).
        episodes: Episodes per condition.
        seed: Benchmark seed of the episode specs (``None``: that of ``split``).
        baselines: Add the classical controllers.
        baseline_dts: Their control periods, s.
        progress: Print one line per row to stderr.
        plant: The plant backend (``"compiled"`` or ``"python"``).
        split: Episode set of ``tripod.benchmarking.episodes`` (``None`` with no seed: test).
        deterministic: Deterministic actions of the learned policies (else sampled, from torch's
            generator seeded with the benchmark seed before each row).
        save_logs: Folder for every episode's simulation log (``tripod view --log``).

    Returns:
        The rows; each also has ``split`` (``None`` when a seed was given), ``benchmark_seed``,
        ``deterministic`` and ``eval_wall_clock_s``.

    Raises:
        ValueError: both ``split`` and ``seed``, or an unknown split.
    """
    bseed = benchmark_seed(split, seed)
    row_split = None if seed is not None else (split or "test")
    policies = [_with_action_mode(LearnedPolicy(r), deterministic) for r in runs]
    if baselines:
        policies += baseline_policies(baseline_dts)
    rows = []
    for cond in conditions or list(CONDITIONS):
        for pol in policies:
            t0 = time.perf_counter()
            torch.manual_seed(bseed)
            row, _ = score_policy(pol, cond, episodes, bseed, plant_kwargs={"backend": plant},
                                  log_dir=save_logs)
            row.update(split=row_split, benchmark_seed=bseed,
                       deterministic=pol.meta.get("deterministic", True))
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


def parse_args(argv: list[str]) -> argparse.Namespace:
    """Parse the command line: run folders before, between or after the options (positional,
    ``--runs`` and after ``--conditions``) are merged into ``runs``; exits with status 2 (a
    usage message) when none is given without ``--baselines``, or one is not a run folder."""
    parser = build_parser()
    args = parser.parse_intermixed_args(argv)
    trailing = getattr(args, "trailing_runs", None) or []
    args.runs = [*args.runs, *args.runs_opt, *trailing]
    if not args.runs and not args.baselines:
        parser.error("give run folders and/or --baselines")
    if args.conditions == []:
        parser.error(f"--conditions needs at least one of {_CONDITION_NAMES} before any run "
                     f"folder; got only {[str(r) for r in trailing]}")
    for run in args.runs:
        if not (run / "config.yml").exists():
            parser.error(f"{run} is not a run folder of agents.train (no config.yml); "
                         f"conditions are {_CONDITION_NAMES}")
    return args


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point (``python -m agents.evaluate``)."""
    args = parse_args(sys.argv[1:] if argv is None else list(argv))
    runs = args.runs
    rows = evaluate(runs, args.conditions, args.episodes, args.seed, args.baselines,
                    tuple(args.baseline_dts), plant=args.plant, split=args.split,
                    deterministic=args.deterministic, save_logs=args.save_logs)
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(rows, indent=1) + "\n")
    if args.markdown or not args.json:
        print(format_markdown(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
