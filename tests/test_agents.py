"""The training and evaluation scripts, and the shipped policies.

* a smoke training of 2000 steps per algorithm (the scripts cannot rot);
* the run folder holds model, config, args, command line (and VecNormalize statistics);
* the shipped policies in ``agents/pretrained/`` reproduce their stored rows
  (``reference_rows.json``: one episode per SPEC 6 condition, seed 0) within
  ``RMS_REL_TOL`` relative + ``RMS_ABS_TOL_MM`` absolute on the RMS and maximum error of E.
"""

from __future__ import annotations

import json

import pytest
import yaml

from agents import PRETRAINED_DIR
from agents.train import ALGOS, load_hyperparams, main, parse_kv

# Tolerance of the shipped rows. The stored rows were scored on the plant's KKT route; re-scored
# on the polar route (the same physics, round-off apart) they agree to 4e-8 relative, since the
# closed loop is stable and a float32 policy sees only round-off changes of its inputs. 1e-3 keeps
# four decades for other CPUs' float32 kernels and fails on any change of the plant, the controller,
# the observation or the action scaling that moves a row by more than 0.1 %.
#: Tolerance of the shipped rows: relative part.
RMS_REL_TOL = 1e-3
#: Tolerance of the shipped rows: absolute part, mm.
RMS_ABS_TOL_MM = 1e-3

_SHIPPED = sorted(p for p in PRETRAINED_DIR.glob("*") if (p / "reference_rows.json").exists())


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


@pytest.mark.skipif(not _SHIPPED, reason="no shipped policy with reference rows")
@pytest.mark.parametrize("run", _SHIPPED, ids=[p.name for p in _SHIPPED])
def test_shipped_policy_reproduces_its_rows(run):
    """A shipped policy re-scored on its stored episodes reproduces its reference rows within the
    stated tolerance (0.1 % + 0.001 mm on RMS and max error of E; failures equal)."""
    from agents.evaluate import evaluate

    stored = json.loads((run / "reference_rows.json").read_text())
    conditions = [r["condition"] for r in stored]
    rows = evaluate([run], conditions, episodes=stored[0]["episodes"], seed=0, progress=False)
    assert len(rows) == len(stored)
    for got, ref in zip(rows, stored, strict=True):
        assert got["condition"] == ref["condition"]
        assert got["failures"] == ref["failures"]
        for key in ("rms_mm", "max_mm"):
            assert got[key] == pytest.approx(ref[key], rel=RMS_REL_TOL, abs=RMS_ABS_TOL_MM), key
