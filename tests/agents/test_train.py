"""The training script :mod:`agents.train`: argument parsing, hyperparameter files, run folders.

A smoke training of 2000 steps per algorithm keeps the script from rotting; the run folder holds
model, config, args, command line and training info (and the VecNormalize statistics).
"""

from __future__ import annotations

import pytest
import yaml

from agents.train import ALGOS, load_hyperparams, main, parse_kv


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
    assert hp["n_timesteps"] > 0 and hp["policy"] == "MlpPolicy"
    with pytest.raises(KeyError, match="no hyperparameters"):
        load_hyperparams(algo, "Nope-v0")


_SMOKE = {
    "ppo": ["--hyperparams", "n_steps=512", "batch_size=64", "n_epochs=2", "--n-envs", "1"],
    "sac": ["--hyperparams", "learning_starts=500"],
    "td3": ["--hyperparams", "learning_starts=500"],
}


@pytest.mark.parametrize("algo", ALGOS)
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
    assert (out / "vecnormalize.pkl").exists() == bool(config.get("normalize"))
    assert "agents.train" in (out / "command.txt").read_text()
    info = yaml.safe_load((out / "train_info.yml").read_text())
    assert info["timesteps"] >= 2000
