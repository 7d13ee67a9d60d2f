"""Tune the classical controllers' gains on the training episodes (``tripod.benchmarking.tuning``).

    python benchmarks/tune_baselines.py [--controllers NAME ...] [--jobs N] [--out PATH]
                                        [--seed S] [--quick]

For each controller: its defaults, ``RANDOM_CANDIDATES`` log-uniform draws of its search space
and ``LOCAL_CANDIDATES`` perturbations of the best, each scored on the training episodes of
``TUNING_EPISODES`` at ``TUNING_CONTROL_DT``; the best (lowest mean RMS error of E) is kept and
scored once on the same number of **validation** episodes (reported, not used). Writes the JSON
read by ``tripod.benchmarking.make_controller`` (default ``tripod/benchmarking/tuned_gains.json``)
with every trial, the command, the git commit and the wall-clock. ``--quick`` (the test): 2
random and 1 local candidate on one episode per condition, to check the machinery.

Exit codes: 0 success, 2 bad arguments.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout

from tripod import benchmarking as bm  # noqa: E402
from tripod.benchmarking import tuning  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def _git() -> dict[str, Any]:
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True,
                              text=True, check=True).stdout.strip()
        dirty = bool(subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                                    cwd=ROOT, capture_output=True, text=True,
                                    check=True).stdout.strip())
    except (OSError, subprocess.CalledProcessError):
        return {"commit": None, "dirty": None}
    return {"commit": head, "dirty": dirty}


class _Serial:
    """``map`` in this process (``--jobs 1``), as a context manager like the pool."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    @staticmethod
    def map(fn, items):
        return map(fn, items)


def _eval(args: tuple[str, dict[str, float] | None, list, float]) -> dict[str, Any]:
    name, draw, specs, dt = args
    space = tuning.SEARCH_SPACES[name]
    kwargs = {} if draw is None else space.to_kwargs(draw)
    return {"draw": draw, "kwargs": kwargs, **tuning.evaluate_candidate(name, kwargs, specs, dt)}


def tune(name: str, pool, *, quick: bool, seed: int) -> dict[str, Any]:
    """The search of one controller; returns its JSON entry."""
    n_rand = 2 if quick else tuning.RANDOM_CANDIDATES
    n_loc = 1 if quick else tuning.LOCAL_CANDIDATES
    specs = tuning.tuning_episodes()
    if quick:
        specs = [(c, s) for c, s in specs if s == bm.episodes(c, 1, split="train")[0]]
    dt = tuning.TUNING_CONTROL_DT
    t0 = time.perf_counter()
    draws: list[dict[str, float] | None] = [None, *tuning.candidates(name, n_rand, seed)]
    trials = list(pool.map(_eval, [(name, d, specs, dt) for d in draws]))
    best = min((t for t in trials if t["draw"] is not None), key=lambda t: t["objective_mm"])
    local = tuning.perturb(name, best["draw"], n_loc, seed)
    trials += list(pool.map(_eval, [(name, d, specs, dt) for d in local]))
    best = min(trials, key=lambda t: t["objective_mm"])
    val_specs = [(c, s) for c, n in tuning.TUNING_EPISODES.items()
                 for s in bm.episodes(c, 1 if quick else n, split="validation")]
    val = tuning.evaluate_candidate(name, best["kwargs"], val_specs, dt)
    print(f"{name}: best train objective {best['objective_mm']:.4g} mm "
          f"(defaults {trials[0]['objective_mm']:.4g} mm), validation {val['objective_mm']:.4g} "
          f"mm, {len(trials)} candidates in {time.perf_counter() - t0:.0f} s", flush=True)
    return {"gains": best["kwargs"], "draw": best["draw"],
            "train_objective_mm": best["objective_mm"],
            "train_per_condition_mm": best["per_condition_mm"],
            "validation_objective_mm": val["objective_mm"],
            "validation_per_condition_mm": val["per_condition_mm"],
            "defaults_train_objective_mm": trials[0]["objective_mm"],
            "evaluations": len(trials), "episodes_per_evaluation": len(specs),
            "trials": trials}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--controllers", nargs="+", default=sorted(tuning.SEARCH_SPACES),
                    metavar="NAME", help=f"controllers to tune (of {sorted(tuning.SEARCH_SPACES)})")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--out", type=Path, default=bm.TUNED_GAINS_PATH)
    ap.add_argument("--seed", type=int, default=0, help="seed of the random search")
    ap.add_argument("--quick", action="store_true", help="a tiny search (tests)")
    args = ap.parse_args(argv)
    bad = [c for c in args.controllers if c not in tuning.SEARCH_SPACES]
    if bad or args.jobs < 1:
        ap.print_usage(sys.stderr)
        print(f"error: unknown controller(s) {bad}; valid: {sorted(tuning.SEARCH_SPACES)}"
              if bad else "error: --jobs must be >= 1", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    git = _git()  # the code state at the start, the one the search runs
    old = json.loads(args.out.read_text()) if args.out.exists() else {}
    entries = dict(old.get("controllers", {}))
    with (ProcessPoolExecutor(max_workers=args.jobs) if args.jobs > 1 else _Serial()) as pool:
        for name in args.controllers:
            t1 = time.perf_counter()
            entry = tune(name, pool, quick=args.quick, seed=args.seed)
            entries[name] = {**entry, "command": shlex.join(["python", *sys.argv]), **git,
                             "wall_clock_s": round(time.perf_counter() - t1, 1),
                             "jobs": args.jobs}
    out = {"protocol": {"control_dt": tuning.TUNING_CONTROL_DT,
                        "episodes": tuning.TUNING_EPISODES, "split": "train",
                        "random_candidates": tuning.RANDOM_CANDIDATES,
                        "local_candidates": tuning.LOCAL_CANDIDATES,
                        "failure_score_mm": tuning.FAILURE_SCORE_MM,
                        "objective": "mean RMS error of E over the episodes, mm",
                        "quick": args.quick, "seed": args.seed},
           "controllers": entries}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {args.out} in {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
