"""The training script :mod:`agents.train`: argument parsing, hyperparameter files, run folders.

A smoke training of 2000 steps per SB3 algorithm (a few hundred for the sb3-contrib ones) keeps
the script from rotting; the run folder holds model, config, args, command line and training info
(and the VecNormalize statistics, the validation evaluations and the best model). Further:

* a budget below ``learning_starts`` warns, naming both numbers, and makes no update;
* a non-empty ``--out`` is refused (exit 2) unless ``--overwrite``; without ``--out`` runs are
  auto-numbered ``<log-folder>/<algo>/<env id>_<n>``;
* ``train_info.yml`` records the git commit and dirty flag;
* ``command.txt`` parses back to the same :class:`~agents.train.TrainConfig`;
* a missing sb3-contrib gives exit 2 and ``pip install sb3-contrib``.
"""

from __future__ import annotations

import shlex
import subprocess
import sys
import warnings

import numpy as np
import pytest
import yaml

from agents import runs
from agents.train import (
    ALGOS,
    TrainConfig,
    _check_budget,
    _hyperparams,
    build_parser,
    config_from_args,
    load_hyperparams,
    main,
    parse_kv,
    train,
)
from envs.packaging import PackagingEnv

_SB3 = ("ppo", "sac", "td3")
_POLICY = {"recurrentppo": "MlpLstmPolicy"}


def test_parse_kv():
    """--env-kwargs / --hyperparams values parse as YAML scalars and lists; a bare word is refused."""
    assert parse_kv(["a=1", "b:true", "c=[0, 5]", "d=residual"]) == {
        "a": 1, "b": True, "c": [0, 5], "d": "residual"}
    with pytest.raises(ValueError):
        parse_kv(["novalue"])


@pytest.mark.parametrize("algo", ALGOS)
def test_hyperparams_keyed_by_env_id(algo):
    """Each algorithm's YAML has an entry for the env id; an unknown id is refused naming it."""
    hp = load_hyperparams(algo, "tripod/Packaging-v0")
    assert hp["n_timesteps"] > 0 and hp["policy"] == _POLICY.get(algo, "MlpPolicy")
    with pytest.raises(KeyError, match="no hyperparameters"):
        load_hyperparams(algo, "Nope-v0")


def test_overrides_and_config_checks():
    """Dotted overrides set one nested item (the others stay); bad fields raise naming them."""
    hp = _hyperparams(TrainConfig("ppo", hyperparams={"policy_kwargs.net_arch": [8], "n_steps": 64}))
    assert hp["policy_kwargs"] == {"net_arch": [8], "log_std_init": -1.0} and hp["n_steps"] == 64
    for field, value in (("eval_condition", "bogus"), ("eval_episodes", 0), ("eval_freq", -1),
                         ("algo", "a2c"), ("timesteps", 0)):
        with pytest.raises(ValueError, match=field):
            TrainConfig(**{"algo": "sac", field: value}).validate()
    with pytest.raises(ValueError, match="unknown TrainConfig"):
        TrainConfig.from_dict({"algo": "sac", "lr": 1})


def test_command_txt_parses_back_to_the_config(tmp_path):
    """The options of command.txt (TrainConfig.to_argv) give the same config, YAML types and
    nested values included; --stochastic/--deterministic set the evaluation mode."""
    cfg = TrainConfig("td3", env_kwargs={"action_mode": "voltage", "payload_range": [0.0, 5.0],
                                         "sensor_noise_std": 1e-4},
                      hyperparams={"policy_kwargs": {"net_arch": [64, 64]}, "ent": "true"},
                      timesteps=300, seed=4, eval_freq=100, eval_episodes=2, eval_condition="payload",
                      deterministic=False)
    back = config_from_args(build_parser().parse_args([*cfg.to_argv(), "--out", str(tmp_path)]))
    assert back == cfg
    assert config_from_args(build_parser().parse_args(["--algo", "sac"])).deterministic is True
    with pytest.raises(SystemExit):
        build_parser().parse_args(["--algo", "sac", "--stochastic", "--deterministic"])


_SMOKE = {
    "ppo": ["--hyperparams", "n_steps=512", "batch_size=64", "n_epochs=2", "--n-envs", "1"],
    "sac": ["--hyperparams", "learning_starts=500"],
    "td3": ["--hyperparams", "learning_starts=500"],
}


@pytest.mark.parametrize("algo", _SB3)
def test_smoke_training(algo, tmp_path):
    """A 2000-step training run of each algorithm writes the model, config, args, command line
    and training info (and VecNormalize stats when normalising) into the run folder."""
    out = tmp_path / algo
    argv = ["--algo", algo, "--timesteps", "2000", "--seed", "1", "--out", str(out), "--no-progress",
            "--env-kwargs", "randomize_payload=true", *_SMOKE[algo]]
    assert main(argv) == 0
    for name in ("model.zip", "config.yml", "args.yml", "command.txt", "train_info.yml"):
        assert (out / name).exists(), name
    config = yaml.safe_load((out / "config.yml").read_text())
    assert config["algo"] == algo and config["env_id"] == "tripod/Packaging-v0"
    assert config["env_kwargs"]["randomize_payload"] is True
    # the record holds every argument of the env's constructor chain, the given ones applied
    assert config["env_kwargs_resolved"] == {**PackagingEnv.default_kwargs(),
                                             **config["env_kwargs"]}
    assert (out / "vecnormalize.pkl").exists() == bool(config.get("normalize"))
    assert "agents.train" in (out / "command.txt").read_text()
    info = yaml.safe_load((out / "train_info.yml").read_text())
    assert info["timesteps"] >= 2000


_CONTRIB_SMOKE = {
    "tqc": ["--timesteps", "200", "--hyperparams", "learning_starts=100", "batch_size=32",
            "policy_kwargs.n_quantiles=5", "--eval-freq", "200"],
    "recurrentppo": ["--timesteps", "128", "--n-envs", "2", "--hyperparams", "n_steps=32",
                     "batch_size=32", "n_epochs=1", "policy_kwargs.lstm_hidden_size=8",
                     "--eval-freq", "128"],
}


@pytest.mark.parametrize("algo", sorted(_CONTRIB_SMOKE))
def test_contrib_smoke_training_with_evaluation(algo, tmp_path):
    """TQC and RecurrentPPO (MlpLstmPolicy) train a few hundred steps, update, and evaluate once
    on one validation episode: evaluations.npz, best_model.zip (best_vecnormalize.pkl when
    normalising) and the evaluation summary in train_info.yml."""
    pytest.importorskip("sb3_contrib")
    out = tmp_path / algo
    assert main(["--algo", algo, "--out", str(out), "--no-progress", "--eval-episodes", "1",
                 *_CONTRIB_SMOKE[algo]]) == 0
    config = yaml.safe_load((out / "config.yml").read_text())
    assert config["algo"] == algo and config["policy"] == _POLICY.get(algo, "MlpPolicy")
    info = yaml.safe_load((out / "train_info.yml").read_text())
    assert info["gradient_updates"] > 0 and info["evaluations"] == 1
    assert np.isfinite(info["best_eval_mean_reward"]) and info["eval_tracking_rms_mm"] > 0
    ev = np.load(out / "evaluations.npz")
    assert ev["results"].shape == (1, 1) and ev["tracking_rms_mm"].shape == (1, 1)
    assert (out / "best_model.zip").exists()
    assert (out / "best_vecnormalize.pkl").exists() == bool(config.get("normalize"))


def test_warns_below_learning_starts(tmp_path):
    """--timesteps below learning_starts warns naming both numbers and makes no gradient update;
    at or above it, or for PPO (no learning_starts), nothing is said; an --eval-freq above the
    budget warns that no evaluation will happen."""
    with pytest.warns(UserWarning, match=r"--timesteps 60 is below learning_starts = 1000 of sac"):
        result = train(TrainConfig("sac", timesteps=60), tmp_path / "sac")
    info = yaml.safe_load((result.run_dir / "train_info.yml").read_text())
    assert info["gradient_updates"] == 0 and info["timesteps"] == 60
    with warnings.catch_warnings():
        warnings.simplefilter("error", UserWarning)
        train(TrainConfig("sac", timesteps=60, hyperparams={"learning_starts": 60}), tmp_path / "b")
        ppo = {"n_steps": 32, "batch_size": 32, "n_epochs": 1}
        train(TrainConfig("ppo", timesteps=32, n_envs=1, hyperparams=ppo), tmp_path / "ppo")
    cfg = TrainConfig("ppo", timesteps=32, eval_freq=100)
    with pytest.warns(UserWarning, match=r"--eval-freq 100 is above --timesteps 32: no evaluation"):
        _check_budget(cfg, _hyperparams(cfg))


def test_refuses_non_empty_out_unless_overwrite(tmp_path, capsys):
    """A non-empty --out gives exit 2 and a message naming --overwrite, and touches nothing;
    with --overwrite the run is written and a stale run file of another run is gone."""
    out = tmp_path / "run"
    out.mkdir()
    (out / "vecnormalize.pkl").write_text("stale")
    argv = ["--algo", "sac", "--timesteps", "30", "--out", str(out), "--no-progress"]
    with pytest.warns(UserWarning, match="learning_starts"):
        assert main(argv) == 2
        assert "--overwrite" in capsys.readouterr().err
        assert sorted(p.name for p in out.iterdir()) == ["vecnormalize.pkl"]
        assert main([*argv, "--overwrite"]) == 0
    assert (out / "model.zip").exists() and not (out / "vecnormalize.pkl").exists()


def test_auto_numbered_run_folders_and_git_state(tmp_path, monkeypatch):
    """Without --out, runs go to <log-folder>/<algo>/tripod_Packaging-v0_<n>, n = 1, 2, ...;
    train_info.yml has the git commit and dirty flag of the checkout (both null outside one)."""
    argv = ["--algo", "sac", "--timesteps", "20", "--log-folder", str(tmp_path / "runs"),
            "--no-progress", "--hyperparams", "learning_starts=10"]
    assert main(argv) == 0 and main(argv) == 0
    base = tmp_path / "runs" / "sac"
    assert sorted(p.name for p in base.iterdir()) == ["tripod_Packaging-v0_1", "tripod_Packaging-v0_2"]
    info = yaml.safe_load((base / "tripod_Packaging-v0_2" / "train_info.yml").read_text())
    assert info == {**info, **runs.git_state()}
    head = subprocess.run(["git", "-C", str(runs._REPO), "rev-parse", "HEAD"], capture_output=True,
                          text=True, check=False)
    if head.returncode == 0:
        assert info["git_commit"] == head.stdout.strip() and isinstance(info["git_dirty"], bool)
    monkeypatch.setattr(runs, "_REPO", tmp_path)
    monkeypatch.setenv("GIT_CEILING_DIRECTORIES", str(tmp_path.parent))
    assert main(argv) == 0
    info = yaml.safe_load((base / "tripod_Packaging-v0_3" / "train_info.yml").read_text())
    assert info["git_commit"] is None and info["git_dirty"] is None
    cmd = shlex.split((base / "tripod_Packaging-v0_3" / "command.txt").read_text())
    assert cmd[cmd.index("--out") + 1] == str(base / "tripod_Packaging-v0_3")


def test_missing_sb3_contrib_exits_2(tmp_path, monkeypatch, capsys):
    """--algo tqc without sb3-contrib: exit 2, `pip install sb3-contrib`, no run folder."""
    monkeypatch.setitem(sys.modules, "sb3_contrib", None)
    assert main(["--algo", "tqc", "--out", str(tmp_path / "tqc")]) == 2
    assert "pip install sb3-contrib" in capsys.readouterr().err
    assert not (tmp_path / "tqc").exists()
