"""Tests of :mod:`agents.compare`: the protocol's comparison of learned groups (several seeds)
with the classical controllers on the same test episodes."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml
from stable_baselines3 import SAC

from agents import compare
from envs.packaging_v1 import PackagingEnvV1
from tripod import benchmarking as bm
from tripod.model import compiled as cm

pytestmark = pytest.mark.skipif(cm.extension() is None,
                                reason=f"compiled plant not built: {cm.unavailable_reason()}")


def _run(tmp_path, name: str, seed: int):
    """A v1 run folder with an untrained tiny SAC model on the integral base (compiled, fast)."""
    run = tmp_path / name
    run.mkdir()
    SAC("MlpPolicy", PackagingEnvV1(base="integral"), policy_kwargs={"net_arch": [8]},
        seed=seed, device="cpu").save(run / "model.zip")
    (run / "config.yml").write_text(yaml.safe_dump(
        {"algo": "sac", "env_id": "tripod/Packaging-v1", "seed": seed,
         "env_kwargs": {"action_mode": "residual", "base": "integral"}}))
    return run


def test_best_classical_is_chosen_on_validation():
    data = json.loads(bm.TUNED_GAINS_PATH.read_text())["controllers"]
    names = list(bm.CLASSICAL_FEEDBACK)
    best = compare.best_classical(names)
    assert best == min(names, key=lambda n: data[n]["validation_objective_mm"])
    with pytest.raises(ValueError, match="no tuning result"):
        compare.best_classical(["pd"])


def test_compare_rows_pairs_and_profile(tmp_path):
    """Two seeds x 2 combined test episodes (plus nominal) against two classical controllers:
    a row per (controller, condition) with runs = 2 for the group; the paired comparisons
    against the best classical controller and the group's base; the per-episode matrix of the
    group is the per-seed scores of run_spec, and the profile PNG is written."""
    runs = [_run(tmp_path, f"s{i}", i) for i in range(2)]
    out = compare.compare({"tiny": runs}, ["integral", "dob"], ["nominal", "combined"], 2,
                          control_dt=0.01, jobs=1, checkpoint="final")
    rows = {(r["controller"], r["condition"]): r for r in out["rows"]}
    assert set(rows) == {(c, k) for c in ("integral", "dob", "tiny")
                         for k in ("nominal", "combined")}
    assert rows[("tiny", "combined")]["runs"] == 2 and rows[("tiny", "combined")]["episodes"] == 2
    assert rows[("dob", "nominal")]["episodes"] == 1
    m = np.array(out["per_episode"]["tiny"]["combined"])
    assert m.shape == (2, 2) and np.isfinite(m).all()
    assert out["best_classical"] == compare.best_classical(["integral", "dob"])
    pairs = {(c["baseline"], c["condition"]) for c in out["comparisons"]}
    assert {(out["best_classical"], "nominal"), (out["best_classical"], "combined"),
            ("integral", "nominal"), ("integral", "combined")} <= pairs
    png = compare.performance_profile(out["per_episode"], "combined", tmp_path / "p.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_command_line_refuses_bad_groups(tmp_path, capsys):
    assert compare.main(["--group", "only-a-name"]) == 2
    assert compare.main(["--group", "g", str(tmp_path)]) == 2
    assert "not run folders" in capsys.readouterr().err
    run = _run(tmp_path, "no_best", 0)           # trained without --eval-freq: no best model
    assert compare.main(["--group", "g", str(run), "--conditions", "nominal"]) == 2
    assert "no best_model.zip" in capsys.readouterr().err
