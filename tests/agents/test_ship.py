"""Tests of :mod:`agents.ship`: the shipped policy is the best seed by its validation record, its
best model, with the rows CI re-scores."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml
from stable_baselines3 import SAC

from agents import ship
from envs.packaging import PackagingEnv


def _run(tmp_path, name, seed, returns, *, best_model=True):
    """A run folder with an untrained tiny SAC (v0, residual) and a validation record whose mean
    returns per evaluation are ``returns``."""
    run = tmp_path / name
    run.mkdir()
    model = SAC("MlpPolicy", PackagingEnv(), policy_kwargs={"net_arch": [8]}, seed=seed,
                device="cpu")
    model.save(run / "model.zip")
    if best_model:
        model.save(run / "best_model.zip")
    (run / "config.yml").write_text(yaml.safe_dump(
        {"algo": "sac", "env_id": "tripod/Packaging-v0", "seed": seed,
         "env_kwargs": {"action_mode": "residual"}}))
    (run / "command.txt").write_text(f"python -m agents.train --seed {seed}\n")
    (run / "args.yml").write_text(yaml.safe_dump({"seed": seed + 10}))   # what train was given
    r = np.asarray(returns, dtype=float)
    np.savez(run / "evaluations.npz", timesteps=1000 * np.arange(1, r.size + 1),
             results=np.stack([r - 1.0, r + 1.0], axis=1), ep_lengths=np.full((r.size, 2), 320),
             tracking_rms_mm=np.stack([0.1 * r, 0.1 * r], axis=1))
    return run, model


def test_best_seed_is_shipped_with_its_record(tmp_path):
    """Of two seeds the one with the higher best validation return is copied, its best model as
    model.zip; selection.json names the evaluation step and error; reference_rows.json holds one
    row per condition that the shipped folder reproduces (the CI test's check)."""
    a, _ = _run(tmp_path, "a", 0, [-80.0, -75.0, -79.0])
    b, model_b = _run(tmp_path, "b", 1, [-78.0, -74.0, -76.0])
    out = ship.ship([a, b], "tiny", tmp_path / "pretrained")
    sel = json.loads((out / "selection.json").read_text())
    assert sel["chosen"]["run"] == str(b) and sel["chosen"]["seed"] == 11   # from args.yml
    assert sel["chosen"]["best_step"] == 2000 and sel["chosen"]["best_return"] == -74.0
    assert sel["chosen"]["best_rms_mm"] == pytest.approx(-7.4)
    assert [c["best_return"] for c in sel["candidates"]] == [-75.0, -74.0]
    assert (out / "model.zip").read_bytes() == (b / "best_model.zip").read_bytes()
    assert (out / "command.txt").read_text() == "python -m agents.train --seed 1\n"
    rows = json.loads((out / "reference_rows.json").read_text())
    assert [r["condition"] for r in rows] == ["nominal", "payload", "friction", "noise",
                                              "combined"]
    assert all(r["controller"] == "tiny" and r["episodes"] == 1 for r in rows)
    obs = PackagingEnv().reset(seed=0)[0]
    loaded = SAC.load(out / "model.zip", device="cpu")
    np.testing.assert_array_equal(loaded.predict(obs, deterministic=True)[0],
                                  model_b.predict(obs, deterministic=True)[0])


def test_refusals(tmp_path, capsys):
    """An existing destination, a run without its validation record, and no run at all are
    refused (exit 2 from the command line)."""
    a, _ = _run(tmp_path, "a", 0, [-80.0])
    c, _ = _run(tmp_path, "c", 2, [-70.0], best_model=False)
    (tmp_path / "pretrained" / "taken").mkdir(parents=True)
    assert ship.main([str(a), "--name", "taken", "--dest", str(tmp_path / "pretrained")]) == 2
    assert "exists" in capsys.readouterr().err
    assert ship.main([str(a), str(c), "--name", "x", "--dest", str(tmp_path / "pretrained")]) == 2
    assert "no best_model.zip" in capsys.readouterr().err
    assert not (tmp_path / "pretrained" / "x").exists()
    with pytest.raises(ValueError, match="no run"):
        ship.select([])
