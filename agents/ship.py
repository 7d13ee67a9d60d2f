"""Ship a policy: the best seed of a group of runs, by its validation evaluations, as a shipped run
folder with the rows CI re-scores.

    python -m agents.ship --name NAME RUN_DIR [RUN_DIR ...] [--dest agents/pretrained]

Each run folder must hold ``evaluations.npz`` (``agents.train --eval-freq``) and
``best_model.zip``. The chosen seed is the run with the highest best mean validation return
(the metric of ``best_model.zip`` and of ``agents.sweep``); no test episode takes part in the
choice. ``<dest>/<NAME>/`` receives that run's files, with ``best_model.zip`` as ``model.zip``
(and ``best_vecnormalize.pkl`` as ``vecnormalize.pkl`` when saved): the shipped policy *is* the
validation-selected model. Then

* ``selection.json``: every candidate's run folder, seed, best validation return and the step
  it was reached at, the RMS error of E there, and the chosen one;
* ``reference_rows.json``: :func:`agents.evaluate.evaluate` on one test episode per condition,
  which ``tests/agents/test_evaluate.py`` reproduces.

Exit codes: 0 success, 2 bad arguments (missing files, an existing destination).
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from agents import PRETRAINED_DIR
from agents.evaluate import evaluate
from agents.policies import checkpoint_files
from agents.runs import load_config, load_evaluations

__all__ = ["candidates", "select", "ship", "main"]

#: Files copied from the chosen run folder as they are.
_RECORDS = ("config.yml", "args.yml", "command.txt", "train_info.yml", "evaluations.npz")


def _seed(run: Path) -> int | None:
    """The training seed of a run: ``args.yml`` (what agents.train was given), else config.yml."""
    args = run / "args.yml"
    if args.exists():
        seed = (yaml.safe_load(args.read_text()) or {}).get("seed")
        if seed is not None:
            return seed
    return load_config(run).get("seed")


def candidates(runs: list[Path]) -> list[dict[str, Any]]:
    """The validation record of each run: ``run``, ``seed``, ``best_return`` (the best mean
    validation return), ``best_step`` and ``best_rms_mm`` (mean RMS error of E of that
    evaluation, NaN when not logged).

    Raises:
        FileNotFoundError: a run without ``evaluations.npz`` or ``best_model.zip``.
    """
    out = []
    for run in runs:
        run = Path(run)
        d = load_evaluations(run)
        checkpoint_files(run, "best")                   # raises without best_model.zip
        returns = d["results"].mean(axis=1)
        k = int(np.argmax(returns))
        rms = float(d["tracking_rms_mm"][k].mean()) if "tracking_rms_mm" in d else float("nan")
        out.append({"run": str(run), "seed": _seed(run), "best_return": float(returns[k]),
                    "best_step": int(d["timesteps"][k]), "best_rms_mm": rms})
    return out


def select(cands: list[dict[str, Any]]) -> dict[str, Any]:
    """The candidate with the highest best validation return (the first on a tie)."""
    if not cands:
        raise ValueError("no run to select from")
    return max(cands, key=lambda c: c["best_return"])


def ship(runs: list[Path], name: str, dest: Path = PRETRAINED_DIR, *, progress: bool = False
         ) -> Path:
    """Copy the best run of ``runs`` to ``dest/name`` and write its selection and reference rows.

    Raises:
        FileExistsError: ``dest/name`` exists.
        FileNotFoundError: a run lacks its validation record.
    """
    out = Path(dest) / name
    if out.exists():
        raise FileExistsError(f"{out} exists; remove it first")
    cands = candidates(runs)
    best = select(cands)
    src = Path(best["run"])
    out.mkdir(parents=True)
    for f in _RECORDS:
        if (src / f).exists():
            shutil.copy2(src / f, out / f)
    model, vn = checkpoint_files(src, "best")
    shutil.copy2(model, out / "model.zip")
    if vn.exists():
        shutil.copy2(vn, out / "vecnormalize.pkl")
    (out / "selection.json").write_text(json.dumps(
        {"rule": "highest best mean validation return (evaluations.npz)", "chosen": best,
         "candidates": cands}, indent=1) + "\n")
    rows = evaluate([out], episodes=1, progress=progress)
    (out / "reference_rows.json").write_text(json.dumps(rows, indent=1) + "\n")
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("runs", nargs="+", type=Path, help="run folders, one per training seed")
    p.add_argument("--name", required=True, help="folder name of the shipped policy")
    p.add_argument("--dest", type=Path, default=PRETRAINED_DIR)
    args = p.parse_args(argv)
    try:
        out = ship(args.runs, args.name, args.dest, progress=True)
    except (FileExistsError, FileNotFoundError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
