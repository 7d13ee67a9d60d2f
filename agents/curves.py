"""Learning curves of :mod:`agents.train` runs: validation return and tracking error against env steps.

Each run folder's ``evaluations.npz`` (written with ``agents.train --eval-freq N``) gives, per
evaluation, the return of every validation episode and, when logged, the RMS error of E over it
(``tracking_rms_mm``). The runs are grouped by algorithm (and by the config keys of
``--group-by``, e.g. ``learning_rate`` or ``env_kwargs.action_mode``); within a group each run is
one seed. At each evaluation step common to the group's runs the curve is the mean over the runs
of their mean over the episodes, with the 95 % percentile bootstrap interval over the runs
(``tripod.benchmarking.bootstrap_ci`` with the mean as statistic; a group of one run has no
interval). A folder that is not itself a run folder stands for the run folders below it, so
``agents.curves runs/sweeps/ci/runs`` plots a whole sweep.

Example:
    .venv/bin/python -m agents.curves runs/sac/tripod_Packaging-v0_* runs/tqc/tripod_Packaging-v0_* \\
        --out curves.png --json curves.json
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from agents.runs import load_config, load_evaluations
from tripod.benchmarking.statistics import DEFAULT_CI, DEFAULT_REPS, bootstrap_ci
from tripod.benchmarking.tables import json_safe

__all__ = ["RunCurve", "METRICS", "find_runs", "load_runs", "group_runs", "summarize", "curves",
           "reference_levels", "plot", "build_parser", "main"]

#: The plotted metrics: key of :class:`RunCurve` -> axis label.
METRICS = {"returns": "validation return", "tracking_rms_mm": "RMS error of E [mm]"}


@dataclass
class RunCurve:
    """The evaluations of one run.

    Attributes:
        run_dir: The run folder.
        config: Its ``config.yml``.
        timesteps: (E,) env steps of the evaluations.
        returns: (E, K) return of each validation episode.
        tracking_rms_mm: (E, K) RMS error of E of each episode, mm, or ``None`` (not logged).
    """

    run_dir: Path
    config: dict[str, Any]
    timesteps: np.ndarray
    returns: np.ndarray
    tracking_rms_mm: np.ndarray | None


def find_runs(paths: Sequence[str | Path]) -> list[Path]:
    """The run folders of ``paths``: a run folder (with ``config.yml``) stands for itself, any
    other folder for the run folders below it that have an ``evaluations.npz``.

    Raises:
        FileNotFoundError: a path does not exist, or a folder holds no run with evaluations.
    """
    out: list[Path] = []
    for p in map(Path, paths):
        if not p.is_dir():
            raise FileNotFoundError(f"run folder {p} does not exist")
        if (p / "config.yml").exists():
            out.append(p)
            continue
        found = sorted(f.parent for f in p.rglob("evaluations.npz") if (f.parent / "config.yml").exists())
        if not found:
            raise FileNotFoundError(f"{p} is not a run folder and holds none with evaluations.npz")
        out += found
    return out


def load_runs(paths: Sequence[str | Path]) -> list[RunCurve]:
    """The :class:`RunCurve` of each run folder of ``paths`` (see :func:`find_runs`).

    Raises:
        FileNotFoundError: a run without ``config.yml`` or ``evaluations.npz``.
    """
    runs = []
    for run_dir in find_runs(paths):
        ev = load_evaluations(run_dir)
        runs.append(RunCurve(run_dir, load_config(run_dir), np.asarray(ev["timesteps"], dtype=np.int64),
                             np.asarray(ev["results"], dtype=float),
                             np.asarray(ev["tracking_rms_mm"], dtype=float)
                             if "tracking_rms_mm" in ev else None))
    return runs


def _lookup(config: dict[str, Any], key: str) -> Any:
    """``config[key]``, a dotted key going into nested mappings; ``None`` when absent."""
    node: Any = config
    for part in key.split("."):
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return node


def group_runs(runs: Sequence[RunCurve], group_by: Sequence[str] = ()
               ) -> dict[tuple[Any, ...], list[RunCurve]]:
    """The runs grouped by ``(algo, *values of the group_by keys)``, in order of appearance."""
    groups: dict[tuple[Any, ...], list[RunCurve]] = {}
    for r in runs:
        key = (r.config.get("algo"), *(_hashable(_lookup(r.config, k)) for k in group_by))
        groups.setdefault(key, []).append(r)
    return groups


def _hashable(v: Any) -> Any:
    return json.dumps(v, sort_keys=True) if isinstance(v, (list, dict)) else v


def summarize(group: Sequence[RunCurve], metric: str = "returns", *, reps: int = DEFAULT_REPS,
              ci: float = DEFAULT_CI, seed: int = 0) -> dict[str, list] | None:
    """Mean over the runs and bootstrap interval of one metric at each common evaluation step.

    Args:
        group: The runs (one per seed).
        metric: A key of :data:`METRICS`.
        reps: Bootstrap resamples.
        ci: Confidence level.
        seed: Seed of the resampling.

    Returns:
        ``timesteps``, ``mean``, ``ci_low``, ``ci_high`` (NaN for one run) and ``n_runs`` (runs
        with a finite value) per step; ``None`` when no run of the group logged the metric.

    Raises:
        ValueError: unknown metric, or runs that share no evaluation step.
    """
    if metric not in METRICS:
        raise ValueError(f"metric must be one of {tuple(METRICS)}, got {metric!r}")
    runs = [r for r in group if getattr(r, metric) is not None]
    if not runs:
        return None
    steps = sorted(set.intersection(*(set(r.timesteps.tolist()) for r in runs)))
    if not steps:
        raise ValueError(f"the runs {[str(r.run_dir) for r in runs]} share no evaluation step")
    out: dict[str, list] = {"timesteps": steps, "mean": [], "ci_low": [], "ci_high": [], "n_runs": []}
    for t in steps:
        per_run = []
        for r in runs:
            vals = getattr(r, metric)[int(np.flatnonzero(r.timesteps == t)[0])]
            vals = vals[np.isfinite(vals)]
            if vals.size:
                per_run.append(float(vals.mean()))
        if not per_run:
            mean = lo = hi = math.nan
        else:
            mean, lo, hi = bootstrap_ci(np.array(per_run)[:, None], lambda x: x.mean(axis=-1),
                                        reps=reps, ci=ci, seed=seed)
            if len(per_run) == 1:
                lo = hi = math.nan
        for k, v in (("mean", mean), ("ci_low", lo), ("ci_high", hi), ("n_runs", len(per_run))):
            out[k].append(v)
    return out


def _label(key: tuple[Any, ...], group_by: Sequence[str], n: int) -> str:
    extra = ", ".join(f"{k}={v}" for k, v in zip(group_by, key[1:], strict=True))
    return f"{key[0]}" + (f" ({extra})" if extra else "") + f", n={n}"


def curves(paths: Sequence[str | Path], group_by: Sequence[str] = (), *, reps: int = DEFAULT_REPS,
           ci: float = DEFAULT_CI) -> list[dict[str, Any]]:
    """The curves of the runs of ``paths``, one entry per group.

    Returns:
        Per group: ``label``, ``algo``, ``group`` (the ``group_by`` values), ``runs`` (folders)
        and ``metrics`` (:data:`METRICS` key -> :func:`summarize` result, absent when not logged).
    """
    out = []
    for key, group in group_runs(load_runs(paths), group_by).items():
        metrics = {m: s for m in METRICS if (s := summarize(group, m, reps=reps, ci=ci)) is not None}
        out.append({"label": _label(key, group_by, len(group)), "algo": key[0],
                    "group": dict(zip(group_by, key[1:], strict=True)),
                    "runs": [str(r.run_dir) for r in group], "metrics": metrics})
    return out


def reference_levels(rows: Sequence[dict[str, Any]], condition: str | None = None
                     ) -> dict[str, float]:
    """Controller label -> mean RMS error of E (mm) from rows of :mod:`agents.evaluate` (e.g. the
    classical controllers on the validation episodes the curves are scored on), for one
    ``condition`` (``None``: the rows must all share one).

    Raises:
        ValueError: rows of several conditions and no ``condition``, or no row left.
    """
    conds = {r["condition"] for r in rows}
    if condition is None:
        if len(conds) != 1:
            raise ValueError(f"reference rows of several conditions {sorted(conds)}: name one")
        condition = conds.pop()
    levels = {r["controller"]: float(r["rms_mm"]) for r in rows if r["condition"] == condition}
    if not levels:
        raise ValueError(f"no reference row of condition {condition!r}")
    return levels


def plot(entries: Sequence[dict[str, Any]], out: str | Path, title: str | None = None,
         references: dict[str, float] | None = None) -> Path:
    """Plot :func:`curves` entries into a PNG (one panel per logged metric; Agg backend).
    ``references`` (label -> mm) are drawn as dashed horizontal lines on the error panel.

    Returns:
        The written path.
    """
    # Backend selection must precede pyplot's import; importing agents.curves must not need
    # a display (or matplotlib at all for --json only).
    import matplotlib  # noqa: PLC0415 -- backend selection before pyplot (see above)

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415 -- after the backend selection

    panels = [m for m in METRICS if any(m in e["metrics"] for e in entries)]
    fig, axes = plt.subplots(1, len(panels), figsize=(6.0 * len(panels), 4.0), squeeze=False)
    for ax, metric in zip(axes[0], panels, strict=True):
        for e in entries:
            s = e["metrics"].get(metric)
            if s is None:
                continue
            t = np.asarray(s["timesteps"], dtype=float)
            (line,) = ax.plot(t, s["mean"], marker="o", markersize=3, label=e["label"])
            lo, hi = np.asarray(s["ci_low"], dtype=float), np.asarray(s["ci_high"], dtype=float)
            if np.isfinite(lo).any():
                ax.fill_between(t, lo, hi, color=line.get_color(), alpha=0.2, linewidth=0)
        if metric == "tracking_rms_mm":
            for i, (label, level) in enumerate((references or {}).items()):
                ax.axhline(level, linestyle="--", linewidth=1, color=f"C{(i + 5) % 10}",
                           label=label)
        ax.set_xlabel("env steps")
        ax.set_ylabel(METRICS[metric])
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="small")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def build_parser() -> argparse.ArgumentParser:
    """The command-line parser of :func:`main`."""
    p = argparse.ArgumentParser(prog="python -m agents.curves", description=__doc__.split("\n")[0])
    p.add_argument("runs", nargs="+", type=Path,
                   help="run folders (or folders holding run folders) with evaluations.npz")
    p.add_argument("--out", type=Path, default=None, help="PNG file of the plot")
    p.add_argument("--json", type=Path, default=None, help="write the curves to this JSON file")
    p.add_argument("--group-by", nargs="+", action="extend", default=[], metavar="KEY",
                   help="config.yml keys that split an algorithm's runs into groups (dotted for "
                        "nested keys: env_kwargs.action_mode)")
    p.add_argument("--reps", type=int, default=DEFAULT_REPS, help="bootstrap resamples")
    p.add_argument("--ci", type=float, default=DEFAULT_CI, help="confidence level of the band")
    p.add_argument("--title", default=None, help="figure title")
    p.add_argument("--reference-rows", type=Path, default=None, metavar="JSON",
                   help="rows of agents.evaluate --json (e.g. the classical controllers on the "
                        "validation episodes) drawn as levels on the error panel")
    p.add_argument("--reference-controllers", nargs="+", default=None, metavar="NAME",
                   help="the labels of --reference-rows to draw (default: all)")
    return p


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point (``python -m agents.curves``).

    Returns:
        0; 2 (with a message) when no output is asked for or a run has no evaluations.
    """
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser()
    args = parser.parse_intermixed_args(argv)
    if args.out is None and args.json is None:
        parser.error("give --out PNG and/or --json PATH")
    try:
        entries = curves(args.runs, args.group_by, reps=args.reps, ci=args.ci)
        refs = None
        if args.reference_rows is not None:
            refs = reference_levels(json.loads(args.reference_rows.read_text()))
            if args.reference_controllers:
                unknown = sorted(set(args.reference_controllers) - set(refs))
                if unknown:
                    raise ValueError(f"--reference-controllers {unknown} not in the rows "
                                     f"({sorted(refs)})")
                refs = {k: refs[k] for k in args.reference_controllers}
    except (FileNotFoundError, ValueError) as exc:
        parser.exit(2, f"agents.curves: error: {exc}\n")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(json_safe(entries), indent=1) + "\n")
    if args.out:
        print(f"wrote {plot(entries, args.out, args.title, refs)}")
    for e in entries:
        ret = e["metrics"].get("returns")
        if ret:
            print(f"{e['label']}: last return {ret['mean'][-1]:.2f} at {ret['timesteps'][-1]} steps")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
