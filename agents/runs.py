"""Run folders of :mod:`agents.train`: naming, refusal to overwrite, the git state, reading back.

Shared by :mod:`agents.train` (which writes run folders), :mod:`agents.sweep` (one per trial),
:mod:`agents.curves` (which reads their ``evaluations.npz``) and :mod:`agents.evaluate`. The
SB3 algorithm classes are resolved here by name (:func:`algo_class`), so that reading a run folder
does not need the training code, and ``sb3-contrib`` stays optional.

Example:
    >>> from agents.runs import next_run_dir
    >>> next_run_dir("runs", "sac", "tripod/Packaging-v0")      # doctest: +SKIP
    PosixPath('runs/sac/tripod_Packaging-v0_3')
"""

from __future__ import annotations

import importlib
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import yaml

__all__ = [
    "ALGO_CLASSES",
    "CONTRIB_ALGOS",
    "DEFAULT_LOG_FOLDER",
    "RUN_FILES",
    "RunFolderExistsError",
    "algo_class",
    "env_dirname",
    "git_state",
    "load_config",
    "load_evaluations",
    "next_run_dir",
    "prepare_run_dir",
]

#: ``module:Class`` of each algorithm name of ``agents.train --algo``.
ALGO_CLASSES = {
    "ppo": "stable_baselines3:PPO",
    "sac": "stable_baselines3:SAC",
    "td3": "stable_baselines3:TD3",
    "tqc": "sb3_contrib:TQC",
    "recurrentppo": "sb3_contrib:RecurrentPPO",
}
#: The algorithms of ``sb3-contrib`` (an optional dependency).
CONTRIB_ALGOS = ("tqc", "recurrentppo")
#: Default parent of the auto-numbered run folders (``agents.train --log-folder``).
DEFAULT_LOG_FOLDER = Path("runs")
#: The files a training run writes into its folder (those ``--overwrite`` replaces).
RUN_FILES = ("model.zip", "config.yml", "args.yml", "command.txt", "train_info.yml",
             "vecnormalize.pkl", "best_model.zip", "best_vecnormalize.pkl", "evaluations.npz")
# The project checkout (git state of the code that trains).
_REPO = Path(__file__).resolve().parent.parent
_GIT_TIMEOUT_S = 10.0


class RunFolderExistsError(FileExistsError):
    """The run folder exists and is not empty (pass ``overwrite=True`` / ``--overwrite``)."""


def algo_class(name: str) -> type:
    """The SB3 class of an algorithm name of :data:`ALGO_CLASSES`.

    Raises:
        ValueError: unknown name (the message lists the valid ones).
        ImportError: a ``sb3-contrib`` algorithm without ``sb3-contrib`` installed (the message
            says ``pip install sb3-contrib``).
    """
    if name not in ALGO_CLASSES:
        raise ValueError(f"algo must be one of {tuple(ALGO_CLASSES)}, got {name!r}")
    module, _, cls = ALGO_CLASSES[name].partition(":")
    try:
        return getattr(importlib.import_module(module), cls)
    except ImportError as exc:
        if name in CONTRIB_ALGOS:
            raise ImportError(f"algorithm {name!r} needs sb3-contrib: pip install sb3-contrib "
                              f"({exc})") from exc
        raise


def env_dirname(env_id: str) -> str:
    """The env id as a folder name (``tripod/Packaging-v0`` -> ``tripod_Packaging-v0``)."""
    return env_id.replace("/", "_")


def next_run_dir(log_folder: str | Path, algo: str, env_id: str) -> Path:
    """Create and return the next auto-numbered run folder, as RL Baselines3 Zoo numbers them.

    The folder is ``<log_folder>/<algo>/<env id, / replaced by _>_<n>`` with ``n`` one more
    than the largest number there (1 for the first). It is created here (``mkdir`` without
    ``exist_ok``), so two runs started together never share a folder.

    Args:
        log_folder: Parent of the algorithm folders (``runs`` by default).
        algo: Algorithm name.
        env_id: Registered env id.

    Returns:
        The new, empty folder.
    """
    base = Path(log_folder) / algo
    prefix = env_dirname(env_id) + "_"
    base.mkdir(parents=True, exist_ok=True)
    numbers = [int(p.name[len(prefix):]) for p in base.iterdir()
               if p.is_dir() and p.name.startswith(prefix) and p.name[len(prefix):].isdigit()]
    n = max(numbers, default=0) + 1
    while True:
        path = base / f"{prefix}{n}"
        try:
            path.mkdir()
            return path
        except FileExistsError:
            n += 1


def prepare_run_dir(path: str | Path, overwrite: bool = False) -> Path:
    """Make ``path`` ready to receive a run: create it, or refuse an existing non-empty one.

    Args:
        path: The run folder.
        overwrite: Accept a non-empty folder; the files of :data:`RUN_FILES` found there are
            deleted first (other files are left alone), so that no stale file of an earlier run
            (``vecnormalize.pkl``, ``best_model.zip``) passes for part of the new one.

    Returns:
        The folder.

    Raises:
        RunFolderExistsError: ``path`` is a non-empty folder and ``overwrite`` is false.
        NotADirectoryError: ``path`` exists and is not a folder.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise NotADirectoryError(f"run folder {path} exists and is not a directory")
    if path.is_dir() and any(path.iterdir()):
        if not overwrite:
            raise RunFolderExistsError(f"run folder {path} exists and is not empty; pass --overwrite "
                                  "(overwrite=True) to replace its run files, or choose another "
                                  "--out")
        for name in RUN_FILES:
            (path / name).unlink(missing_ok=True)
    path.mkdir(parents=True, exist_ok=True)
    return path


def _git(*args: str) -> str | None:
    try:
        out = subprocess.run(["git", "-C", str(_REPO), *args], capture_output=True, text=True,
                             timeout=_GIT_TIMEOUT_S, check=False)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout if out.returncode == 0 else None


def git_state() -> dict[str, Any]:
    """The git state of the checkout that holds this code.

    Returns:
        ``{"git_commit": sha or None, "git_dirty": bool or None}``: ``git rev-parse HEAD`` and
        whether ``git status --porcelain`` lists anything; both ``None`` when the code is not in
        a git checkout (an installed package) or ``git`` is missing.
    """
    commit = _git("rev-parse", "HEAD")
    if commit is None:
        return {"git_commit": None, "git_dirty": None}
    status = _git("status", "--porcelain")
    return {"git_commit": commit.strip(), "git_dirty": None if status is None else bool(status.strip())}


def load_config(run_dir: str | Path) -> dict[str, Any]:
    """The ``config.yml`` of a run folder.

    Raises:
        FileNotFoundError: no ``config.yml`` (not a run folder of :mod:`agents.train`).
    """
    path = Path(run_dir) / "config.yml"
    if not path.exists():
        raise FileNotFoundError(f"{run_dir} is not a run folder of agents.train (no config.yml)")
    with open(path) as f:
        return yaml.safe_load(f)


def load_evaluations(run_dir: str | Path) -> dict[str, np.ndarray]:
    """The ``evaluations.npz`` of a run folder (SB3's ``EvalCallback`` format).

    Returns:
        ``timesteps`` (E,), ``results`` (E, K) episode returns, ``ep_lengths`` (E, K) and, when
        logged, ``tracking_rms_mm`` (E, K): the RMS error of E over each validation episode, mm.

    Raises:
        FileNotFoundError: the run has no ``evaluations.npz`` (trained with ``--eval-freq 0``).
    """
    path = Path(run_dir) / "evaluations.npz"
    if not path.exists():
        raise FileNotFoundError(f"{run_dir} has no evaluations.npz (train with --eval-freq N > 0)")
    with np.load(path) as data:
        return {k: np.asarray(data[k]) for k in data.files}
