"""The comparison of ``docs/benchmark_protocol.md``: learned policies (several training seeds per
group) against the tuned classical controllers, on the same **test** episodes.

    python -m agents.compare --group NAME RUN_DIR [RUN_DIR ...] [--group ...] \\
        [--baselines compensating-reduced integral adaptive dob] [--episodes 20] \\
        [--conditions ...] [--control-dt 0.01] [--jobs N] [--checkpoint best|final] \\
        [--json PATH] [--markdown PATH] [--profile PNG]

Every episode is ``tripod.benchmarking.run_spec`` through :func:`agents.policies.score_policy`
(the classical controllers by name, a learned run folder as
:func:`agents.policies.LearnedPolicy`), so learned and classical rows come from one code path.
Per group and condition the rows carry the protocol's statistics over seeds x episodes
(:func:`tripod.benchmarking.aggregate` with ``runs`` = the group's seeds). The **best classical
controller** is chosen without the test episodes: the lowest validation objective of the tuning
(``tripod/benchmarking/tuned_gains.json``, ``validation_objective_mm``). Each learned group is
compared with it, and with its own base controller, by
:func:`tripod.benchmarking.paired_comparison` per condition (the per-episode error averaged over
the group's seeds), and with the other tuned controllers on the combined condition.
``--profile`` draws the performance profile (the fraction of runs x episodes
whose RMS error is at most tau, against tau; rliable's score distribution) of every controller
under the combined condition.

Exit codes: 0 success, 2 bad arguments.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

from agents.policies import CHECKPOINTS, ControllerPolicy, LearnedPolicy, score_policy
from agents.runs import git_state
from tripod import benchmarking as bm

__all__ = ["best_classical", "compare", "main", "performance_profile"]


def best_classical(names: list[str]) -> str:
    """The controller of ``names`` with the lowest validation objective of the tuning (the
    paper's law, untuned, scores by its own validation objective when the tuning file has it;
    otherwise the tuned ones come first)."""
    tuned = {n: bm.controllers._tuned_file().get("controllers", {}).get(n, {})
             for n in names}
    scored = {n: e["validation_objective_mm"] for n, e in tuned.items()
              if "validation_objective_mm" in e}
    if not scored:
        raise ValueError(f"no tuning result for any of {names} in {bm.TUNED_GAINS_PATH}")
    return min(scored, key=scored.get)


def _score(args: tuple[str, str, Any, str, int, float, str]) -> tuple[str, str, list[dict]]:
    """Score one (label, condition, source) on the test episodes; ``source`` a controller name
    or a run folder (its ``checkpoint``)."""
    label, kind, source, condition, n, control_dt, checkpoint = args
    pol = (ControllerPolicy(source, control_dt, label) if kind == "classical"
           else LearnedPolicy(source, label, checkpoint=checkpoint))
    _, per = score_policy(pol, condition, n_episodes=n)
    return label, condition, per


def _tasks(groups, baselines, conditions, episodes, control_dt, checkpoint) -> list[tuple]:
    tasks = []
    for c in conditions:
        k = 1 if bm.is_deterministic(c) else episodes
        tasks += [(name, "classical", name, c, k, control_dt, checkpoint) for name in baselines]
        tasks += [(f"{label}#{i}", "learned", str(run), c, k, control_dt, checkpoint)
                  for label, runs in groups.items() for i, run in enumerate(runs)]
    return tasks


def _rows(scores, groups, baselines, conditions, control_dt):
    rows, per_episode = [], {}
    labels = [(n, 1, True) for n in baselines] + [(g, len(r), False) for g, r in groups.items()]
    for label, runs, classical in labels:
        per_episode[label] = {}
        for c in conditions:
            flat = (scores[(label, c)] if classical else
                    [s for i in range(runs) for s in scores[(f"{label}#{i}", c)]])
            rows.append(bm.aggregate(label, c, flat, control_dt=control_dt, runs=runs))
            per_episode[label][c] = bm.rms_matrix(flat, runs).tolist()
    return rows, per_episode


def compare(groups: dict[str, list[Path]], baselines: list[str], conditions: list[str],
            episodes: int, control_dt: float = 0.01, jobs: int = 1, checkpoint: str = "best"
            ) -> dict[str, Any]:
    """Score everything and compare; returns ``rows``, ``comparisons``, ``per_episode``
    (label -> condition -> (runs, episodes) RMS arrays as lists), ``best_classical``.
    ``checkpoint`` is the model of each run folder (:func:`agents.policies.LearnedPolicy`):
    ``"best"`` (default), the best validation evaluation's, as the protocol selects it."""
    tasks = _tasks(groups, baselines, conditions, episodes, control_dt, checkpoint)
    if jobs > 1:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            results = list(pool.map(_score, tasks))
    else:
        results = [_score(t) for t in tasks]
    scores = {(lab, c): per for lab, c, per in results}
    rows, per_episode = _rows(scores, groups, baselines, conditions, control_dt)
    tuned = [b for b in baselines if b in bm.CLASSICAL_FEEDBACK]
    best = best_classical(tuned) if tuned else baselines[0]
    comparisons = []
    for label, runs in groups.items():
        # the best classical controller and the group's base on every condition, the other
        # tuned controllers on the combined condition
        refs = {best: conditions}
        base = _base_of(runs[0])
        if base in baselines:
            refs[base] = conditions
        for other in tuned:
            refs.setdefault(other, [c for c in conditions if c == "combined"])
        for ref, conds in refs.items():
            for c in conds:
                a, b = per_episode[label][c], per_episode[ref][c]
                if np.shape(a)[1] == np.shape(b)[1]:  # else a failure broke the pairing
                    comparisons.append({"controller": label, "baseline": ref, "condition": c,
                                        **bm.paired_comparison(a, b)})
    return {"rows": rows, "comparisons": comparisons, "per_episode": per_episode,
            "best_classical": best}


def _base_of(run: Path) -> str:
    """The benchmark name of a run's base controller."""
    import yaml  # noqa: PLC0415

    cfg = yaml.safe_load((Path(run) / "config.yml").read_text())
    kw = cfg.get("env_kwargs_resolved") or cfg.get("env_kwargs") or {}
    base = kw.get("base", "paper")
    return {"paper": "compensating-reduced"}.get(base, base)


def performance_profile(per_episode: dict[str, dict[str, list]], condition: str, path: Path
                        ) -> Path:
    """The fraction of runs x episodes with an RMS error of E at most tau, against tau (mm,
    log scale), for every controller under ``condition``; a PNG at ``path``."""
    import matplotlib  # noqa: PLC0415

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    fig, ax = plt.subplots(figsize=(7, 4.5))
    allv = np.concatenate([np.ravel(v[condition]) for v in per_episode.values()])
    taus = np.geomspace(max(allv.min() * 0.8, 1e-4), allv.max() * 1.25, 400)
    for label, conds in per_episode.items():
        v = np.sort(np.ravel(conds[condition]))
        ax.plot(taus, np.searchsorted(v, taus, side="right") / v.size, label=label)
    ax.set_xscale("log")
    ax.set_xlabel("tau: RMS error of E [mm]")
    ax.set_ylabel("fraction of runs x episodes with error <= tau")
    ax.set_title(f"Performance profile, {condition} condition (test episodes)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--group", nargs="+", action="append", default=[], metavar="NAME_OR_RUN",
                   help="a group label followed by its run folders (one per training seed)")
    p.add_argument("--baselines", nargs="+", default=["compensating-reduced", *bm.CLASSICAL_FEEDBACK],
                   help="classical controllers (tripod.benchmarking.CONTROLLERS)")
    p.add_argument("--conditions", nargs="+", default=list(bm.CONDITIONS), choices=bm.CONDITIONS)
    p.add_argument("--episodes", type=int, default=20, help="test episodes per stochastic condition")
    p.add_argument("--control-dt", type=float, default=0.01)
    p.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    p.add_argument("--checkpoint", choices=CHECKPOINTS, default="best",
                   help="model of each run folder: best (validation-selected, default) or final")
    p.add_argument("--json", type=Path)
    p.add_argument("--markdown", type=Path)
    p.add_argument("--profile", type=Path, help="PNG of the performance profile (combined)")
    return p


def main(argv: list[str] | None = None) -> int:
    p = _parser()
    args = p.parse_args(argv)
    groups: dict[str, list[Path]] = {}
    for g in args.group:
        if len(g) < 2:
            p.print_usage(sys.stderr)
            print(f"error: --group {g[0]} needs at least one run folder", file=sys.stderr)
            return 2
        groups[g[0]] = [Path(r) for r in g[1:]]
        missing = [r for r in groups[g[0]] if not (r / "config.yml").exists()]
        if missing:
            print(f"error: not run folders (no config.yml): {missing}", file=sys.stderr)
            return 2
    bad = [b for b in args.baselines if b not in bm.CONTROLLERS]
    if bad or args.episodes < 1 or args.jobs < 1:
        p.print_usage(sys.stderr)
        print(f"error: unknown baseline(s) {bad}" if bad else
              "error: --episodes and --jobs must be >= 1", file=sys.stderr)
        return 2
    git = git_state()  # read at the start: the tree that produced the numbers
    t0 = time.perf_counter()
    if args.checkpoint == "best":
        missing = [str(r) for runs in groups.values() for r in runs
                   if not (r / "best_model.zip").exists()]
        if missing:
            print(f"error: no best_model.zip in {missing} (use --checkpoint final)",
                  file=sys.stderr)
            return 2
    out = compare(groups, args.baselines, args.conditions, args.episodes, args.control_dt,
                  args.jobs, args.checkpoint)
    out["checkpoint"] = args.checkpoint
    out["command"] = " ".join(["python -m agents.compare", *(argv or sys.argv[1:])])
    out["wall_clock_s"] = round(time.perf_counter() - t0, 1)
    out.update(git)
    md = (f"Best classical controller (lowest validation objective of the tuning): "
          f"**{out['best_classical']}**\n\n" + bm.markdown_table(out["rows"]) + "\n\n"
          + bm.comparison_table(out["comparisons"]) + "\n")
    print(md)
    if args.markdown:
        args.markdown.parent.mkdir(parents=True, exist_ok=True)
        args.markdown.write_text(md)
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(bm.json_safe(out), indent=1) + "\n")
    if args.profile and "combined" in args.conditions:
        performance_profile(out["per_episode"], "combined", args.profile)
    print(f"{out['wall_clock_s']} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
