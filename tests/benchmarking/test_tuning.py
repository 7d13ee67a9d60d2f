"""Tests of :mod:`tripod.benchmarking.tuning` and ``benchmarks/tune_baselines.py``: the search is
seeded and stays in its space, it sees training episodes only, a candidate never inherits the
committed tuning, the script writes the stated record, and the committed gains are the best of
their recorded trials."""

from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path

import pytest

from tripod import benchmarking as bm
from tripod.benchmarking import tuning
from tripod.exceptions import ParameterError

ROOT = Path(__file__).resolve().parents[2]


def test_candidates_are_seeded_and_inside_the_space():
    for name, space in tuning.SEARCH_SPACES.items():
        a = tuning.candidates(name, 30, seed=0)
        assert a == tuning.candidates(name, 30, seed=0) != tuning.candidates(name, 30, seed=1)
        for d in a + tuning.perturb(name, a[0], 30):
            assert set(d) == set(space.ranges)
            assert all(lo <= d[k] <= hi for k, (lo, hi) in space.ranges.items())
        logs = [math.log(d[k]) for d in a for k in list(space.ranges)[:1]]
        assert max(logs) - min(logs) > 0.5 * math.log(
            space.ranges[next(iter(space.ranges))][1] / space.ranges[next(iter(space.ranges))][0])
    with pytest.raises(ParameterError, match="search space"):
        tuning.candidates("pd", 1)


def test_the_objective_sees_training_episodes_only():
    specs = tuning.tuning_episodes()
    assert len(specs) == sum(tuning.TUNING_EPISODES.values()) == 17
    test = {s for c in bm.CONDITIONS for s in bm.episodes(c, 50, split="test")}
    val = {s for c in bm.CONDITIONS for s in bm.episodes(c, 50, split="validation")}
    stochastic = [s for c, s in specs if c != "nominal"]
    assert not (set(stochastic) & test) and not (set(stochastic) & val)


def test_a_candidate_does_not_inherit_the_committed_gains():
    """The defaults candidate ({}) is the class's defaults, not tripod/benchmarking/
    tuned_gains.json: its score equals that of the controller built without the tuning."""
    spec = [("payload", bm.episodes("payload", 1, split="train")[0])]
    got = tuning.evaluate_candidate("dob", {}, spec)["objective_mm"]
    plain = bm.run_spec(spec[0][1], bm.make_controller("dob", control_dt=0.01, tuned=False),
                        control_dt=0.01)[1]["rms_mm"]
    tuned = bm.run_spec(spec[0][1], bm.make_controller("dob", control_dt=0.01),
                        control_dt=0.01)[1]["rms_mm"]
    assert got == plain
    if bm.tuned_gains("dob"):
        assert tuned != plain


def test_the_committed_gains_are_the_best_of_their_trials():
    data = json.loads(bm.TUNED_GAINS_PATH.read_text())
    assert data["protocol"]["split"] == "train" and not data["protocol"]["quick"]
    for name in bm.CLASSICAL_FEEDBACK:
        entry = data["controllers"][name]
        best = min(entry["trials"], key=lambda t: t["objective_mm"])
        assert entry["gains"] == best["kwargs"] == bm.tuned_gains(name)
        assert entry["evaluations"] == 1 + tuning.RANDOM_CANDIDATES + tuning.LOCAL_CANDIDATES
        assert entry["train_objective_mm"] <= entry["defaults_train_objective_mm"]
        assert entry["commit"] and entry["command"].startswith("python benchmarks/tune_baselines.py")


def test_quick_script_writes_the_record(tmp_path):
    spec = importlib.util.spec_from_file_location("tune", ROOT / "benchmarks" / "tune_baselines.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    out = tmp_path / "gains.json"
    assert mod.main(["--quick", "--controllers", "integral", "--jobs", "1", "--out", str(out)]) == 0
    entry = json.loads(out.read_text())["controllers"]["integral"]
    assert entry["evaluations"] == 4 and set(entry["gains"]) in (set(), {"b1", "b2", "b0"})
    assert {"validation_objective_mm", "wall_clock_s", "commit", "dirty"} <= set(entry)
    assert mod.main(["--controllers", "pd", "--out", str(out)]) == 2
