"""Run-folder helpers of :mod:`agents.runs`.

* auto-numbering as the Zoo does (1 + the largest number, other names ignored, never reusing a
  folder);
* an existing non-empty folder is refused unless overwriting, which removes the stale run files
  only;
* the git commit and dirty flag of the checkout, ``None`` outside one;
* algorithm classes by name, with the ``pip install sb3-contrib`` hint;
* reading ``evaluations.npz`` and ``config.yml`` back, with clear errors.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import stable_baselines3 as sb3

from agents import runs
from agents.runs import (
    RUN_FILES,
    RunFolderExistsError,
    algo_class,
    git_state,
    load_config,
    load_evaluations,
    next_run_dir,
    prepare_run_dir,
)


def test_next_run_dir_numbers_as_the_zoo(tmp_path):
    """The first run is <algo>/<env id with _>_1; then 1 + the largest number, ignoring other
    envs, non-numeric suffixes and files; each call creates a new folder."""
    first = next_run_dir(tmp_path, "sac", "tripod/Packaging-v0")
    assert first == tmp_path / "sac" / "tripod_Packaging-v0_1" and first.is_dir()
    base = tmp_path / "sac"
    (base / "tripod_Packaging-v0_7").mkdir()
    (base / "tripod_Packaging-v0_x").mkdir()
    (base / "tripod_Packaging-v1_20").mkdir()
    (base / "tripod_Packaging-v0_30").write_text("a file, not a run")
    assert next_run_dir(tmp_path, "sac", "tripod/Packaging-v0").name == "tripod_Packaging-v0_8"
    assert next_run_dir(tmp_path, "sac", "tripod/Packaging-v0").name == "tripod_Packaging-v0_9"
    assert next_run_dir(tmp_path, "sac", "tripod/Packaging-v1").name == "tripod_Packaging-v1_21"
    assert next_run_dir(tmp_path, "td3", "tripod/Packaging-v0").name == "tripod_Packaging-v0_1"


def test_prepare_run_dir_refuses_non_empty_and_overwrites_run_files_only(tmp_path):
    """A missing or empty folder is accepted; a non-empty one raises RunFolderExistsError naming
    --overwrite; with overwrite the run files (stale vecnormalize.pkl ...) go, other files stay;
    a file in the way raises NotADirectoryError."""
    assert prepare_run_dir(tmp_path / "new").is_dir()
    assert prepare_run_dir(tmp_path / "new") == tmp_path / "new"          # empty: fine
    run = tmp_path / "run"
    run.mkdir()
    for name in RUN_FILES:
        (run / name).write_text("old")
    (run / "notes.txt").write_text("mine")
    with pytest.raises(RunFolderExistsError, match="--overwrite"):
        prepare_run_dir(run)
    assert (run / "model.zip").read_text() == "old"                       # untouched
    prepare_run_dir(run, overwrite=True)
    assert sorted(p.name for p in run.iterdir()) == ["notes.txt"]
    (tmp_path / "f").write_text("x")
    with pytest.raises(NotADirectoryError):
        prepare_run_dir(tmp_path / "f")


def test_git_state_in_and_outside_a_checkout(tmp_path, monkeypatch):
    """In the project checkout: the commit of `git rev-parse HEAD` and dirty = `git status
    --porcelain` non-empty; outside a git checkout, or without git, both are None."""
    repo = runs._REPO
    head = subprocess.run(["git", "-C", str(repo), "rev-parse", "HEAD"], capture_output=True,
                          text=True, check=False)
    if head.returncode != 0:
        pytest.skip("the project is not a git checkout")
    status = subprocess.run(["git", "-C", str(repo), "status", "--porcelain"], capture_output=True,
                            text=True, check=True).stdout
    assert git_state() == {"git_commit": head.stdout.strip(), "git_dirty": bool(status.strip())}
    monkeypatch.setattr(runs, "_REPO", tmp_path)
    monkeypatch.setenv("GIT_CEILING_DIRECTORIES", str(tmp_path.parent))
    assert git_state() == {"git_commit": None, "git_dirty": None}
    monkeypatch.setattr(runs, "_REPO", repo)
    monkeypatch.setenv("PATH", str(tmp_path))                             # no git at all
    assert git_state() == {"git_commit": None, "git_dirty": None}


def test_algo_class_by_name_and_missing_contrib(monkeypatch):
    """ppo/sac/td3 are the SB3 classes; an unknown name lists the valid ones; tqc without
    sb3-contrib says `pip install sb3-contrib`."""
    assert algo_class("ppo") is sb3.PPO and algo_class("sac") is sb3.SAC and algo_class("td3") is sb3.TD3
    with pytest.raises(ValueError, match="recurrentppo"):
        algo_class("a2c")
    monkeypatch.setitem(sys.modules, "sb3_contrib", None)                # import fails
    with pytest.raises(ImportError, match="pip install sb3-contrib"):
        algo_class("tqc")


def test_contrib_algo_classes():
    """tqc and recurrentppo are sb3-contrib's TQC and RecurrentPPO."""
    contrib = pytest.importorskip("sb3_contrib")
    assert algo_class("tqc") is contrib.TQC and algo_class("recurrentppo") is contrib.RecurrentPPO


def test_load_back_and_errors(tmp_path):
    """evaluations.npz and config.yml read back; a folder without them raises
    FileNotFoundError naming the fix."""
    np.savez(tmp_path / "evaluations.npz", timesteps=[10], results=[[1.0, 2.0]], ep_lengths=[[5, 5]])
    ev = load_evaluations(tmp_path)
    assert ev["timesteps"].tolist() == [10] and ev["results"].shape == (1, 2)
    with pytest.raises(FileNotFoundError, match="config.yml"):
        load_config(tmp_path)
    with pytest.raises(FileNotFoundError, match="--eval-freq"):
        load_evaluations(tmp_path / "nothing")
