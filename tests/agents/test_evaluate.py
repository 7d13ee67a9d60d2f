"""The evaluation script :mod:`agents.evaluate` and the shipped policies.

The shipped policies in ``agents/pretrained/`` reproduce their stored rows
(``reference_rows.json``: one episode per condition of `docs/conventions.md` section 6, seed 0)
within ``RMS_REL_TOL`` relative + ``RMS_ABS_TOL_MM`` absolute on the RMS and maximum error of E.

The command line takes run folders in any order around the options (``--conditions`` does not
swallow them); the test episodes are the default, ``--split``/``--seed`` choose others;
``--stochastic`` samples the policies' actions, reproducibly.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml
from stable_baselines3 import SAC

from agents import PRETRAINED_DIR
from agents.evaluate import benchmark_seed, evaluate, main, parse_args
from agents.policies import LearnedPolicy, score_policy
from envs.packaging import PackagingEnv
from tripod.benchmarking import SEEDS, episodes
from tripod.sim import load_log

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


@pytest.mark.skipif(not _SHIPPED, reason="no shipped policy with reference rows")
@pytest.mark.parametrize("run", _SHIPPED, ids=[p.name for p in _SHIPPED])
def test_shipped_policy_reproduces_its_rows(run):
    """A shipped policy re-scored on its stored episodes reproduces its reference rows within the
    stated tolerance (0.1 % + 0.001 mm on RMS and max error of E; failures equal)."""
    stored = json.loads((run / "reference_rows.json").read_text())
    conditions = [r["condition"] for r in stored]
    rows = evaluate([run], conditions, episodes=stored[0]["episodes"], seed=0, progress=False)
    assert len(rows) == len(stored)
    for got, ref in zip(rows, stored, strict=True):
        assert got["condition"] == ref["condition"]
        assert got["failures"] == ref["failures"]
        for key in ("rms_mm", "max_mm"):
            assert got[key] == pytest.approx(ref[key], rel=RMS_REL_TOL, abs=RMS_ABS_TOL_MM), key


# --- the command line and the episode sets -------------------------------------------------------
@pytest.fixture(scope="module")
def sac_run(tmp_path_factory):
    """A run folder of agents.train with an untrained tiny SAC model (stochastic policy)."""
    run = tmp_path_factory.mktemp("runs") / "sac_tiny"
    run.mkdir()
    SAC("MlpPolicy", PackagingEnv(action_mode="residual"), policy_kwargs={"net_arch": [8]},
        seed=0, device="cpu").save(run / "model.zip")
    (run / "config.yml").write_text(yaml.safe_dump(
        {"algo": "sac", "env_id": "tripod/Packaging-v0", "env_kwargs": {"action_mode": "residual"}}))
    return run


def test_run_folders_in_any_order(sac_run, tmp_path):
    """Run folders before, after or between the options -- positional, with --runs, or after the
    condition names of --conditions -- all reach `runs`, and --conditions keeps only the names."""
    other = tmp_path / "other"
    other.mkdir()
    (other / "config.yml").write_text("algo: sac\n")
    r, o = str(sac_run), str(other)
    for argv in ([r, o, "--conditions", "nominal", "payload"],
                 ["--conditions", "nominal", "payload", r, o],
                 [r, "--conditions", "nominal", "payload", o],
                 ["--conditions", "nominal", "payload", "--runs", r, o],
                 ["--runs", r, "--conditions", "nominal", "payload", "--episodes", "2", o]):
        args = parse_args(argv)
        assert sorted(map(str, args.runs)) == sorted([r, o]), argv
        assert args.conditions == ["nominal", "payload"], argv


def test_command_line_errors(sac_run, capsys):
    """A misspelt condition (taken as a run folder), --split with --seed, or no run and no
    --baselines exit 2 with a message."""
    for argv, msg in ((["--conditions", "nominl", str(sac_run)], "--conditions needs"),
                      ([str(sac_run), "--conditions", "nominal", "nominl"], "nominl is not a run"),
                      ([str(sac_run), "--split", "test", "--seed", "1"], "not allowed"),
                      ([], "--baselines")):
        with pytest.raises(SystemExit) as exc:
            parse_args(argv)
        assert exc.value.code == 2 and msg in capsys.readouterr().err, argv


def test_benchmark_seed_of_split():
    """The test split is the default (seed 0, the tables' episodes); --split picks the split's
    seed, --seed any other; both at once, or an unknown split, raise."""
    assert benchmark_seed() == SEEDS["test"] == 0
    assert benchmark_seed("validation") == SEEDS["validation"]
    assert benchmark_seed(seed=7) == 7
    with pytest.raises(ValueError, match="not both"):
        benchmark_seed("test", 7)
    with pytest.raises(ValueError, match="split must be"):
        benchmark_seed("holdout")


def test_evaluate_scores_the_split_and_the_action_mode(sac_run, tmp_path):
    """By default a run is scored on the test episodes, with --split validation on the
    validation ones (rows equal to score_policy with the split's seed, labelled with split and
    seed); --stochastic samples actions (another row than the deterministic one, the same on a
    re-run), and main writes the rows to --json."""
    test_row = evaluate([sac_run], ["payload"], episodes=1, progress=False)[0]
    val_row = evaluate([sac_run], ["payload"], episodes=1, progress=False, split="validation")[0]
    ref, _ = score_policy(LearnedPolicy(sac_run), "payload", 1, SEEDS["validation"])
    assert (test_row["split"], test_row["benchmark_seed"]) == ("test", 0)
    assert (val_row["split"], val_row["benchmark_seed"]) == ("validation", SEEDS["validation"])
    assert val_row["rms_mm"] == ref["rms_mm"] != test_row["rms_mm"]
    out = tmp_path / "rows.json"
    assert main(["--conditions", "nominal", str(sac_run), "--episodes", "1", "--stochastic",
                 "--json", str(out)]) == 0
    sto = json.loads(out.read_text())[0]
    det = evaluate([sac_run], ["nominal"], episodes=1, progress=False)[0]
    again = evaluate([sac_run], ["nominal"], episodes=1, progress=False, deterministic=False)[0]
    assert sto["deterministic"] is False and sto["controller"] == "sac_tiny (stochastic)"
    assert det["deterministic"] is True and sto["rms_mm"] != det["rms_mm"]
    assert again["rms_mm"] == sto["rms_mm"]


def test_save_logs_writes_one_replayable_log_per_episode(sac_run, tmp_path):
    """--save-logs DIR writes each scored episode's simulation log, labelled with its episode
    spec; the logs' RMS errors average to the row's (the row is computed from those runs)."""
    out = tmp_path / "logs"
    row = evaluate([sac_run], ["payload"], episodes=2, progress=False, save_logs=out)[0]
    files = sorted(out.glob("*.npz"))
    assert len(files) == 2 and files[0].name.endswith("_payload_10ms_ep00.npz")
    logs = [load_log(f) for f in files]
    assert np.mean([g.rms_error_mm for g in logs]) == pytest.approx(row["rms_mm"], rel=1e-12)
    specs = episodes("payload", 2, SEEDS["test"])
    for k, g in enumerate(logs):
        assert g.meta["episode"] == k and g.meta["condition"] == "payload"
        assert g.meta["payload_mass"] == specs[k].payload_mass
        assert g.meta["controller_label"] == row["controller"]
