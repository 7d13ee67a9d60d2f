"""Learning curves of :mod:`agents.curves` from hand-made run folders (no training). (The file
is not test_curves.py: tests/trajectories/test_curves.py has that name.)

* runs are grouped by algorithm and by ``--group-by`` keys (dotted for nested ones);
* the curve is the mean over runs of the per-run episode mean, at the evaluation steps all runs
  share, with a bootstrap interval over runs (none for one run) that contains the mean;
* the tracking panel appears only when logged; non-finite episodes are left out;
* the command line writes a PNG and valid JSON, expands a sweep folder, and exits 2 on a run
  without evaluations.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from agents.curves import curves, find_runs, group_runs, load_runs, main, reference_levels, summarize


def _run(path, algo, steps, returns, tracking=None, **config):
    """A run folder with config.yml and evaluations.npz."""
    path.mkdir(parents=True)
    (path / "config.yml").write_text(yaml.safe_dump({"algo": algo, **config}))
    extra = {} if tracking is None else {"tracking_rms_mm": np.asarray(tracking, float)}
    np.savez(path / "evaluations", timesteps=np.asarray(steps), results=np.asarray(returns, float),
             ep_lengths=np.full(np.shape(returns), 320), **extra)
    return path


@pytest.fixture
def sweep(tmp_path):
    """Three SAC seeds (lr 1e-3 twice, 3e-4 once), one TD3 run without tracking."""
    root = tmp_path / "sweep" / "runs"
    _run(root / "sac_0", "sac", [100, 200], [[1.0, 3.0], [4.0, 6.0]], [[2.0, 4.0], [1.0, np.inf]],
         learning_rate=1e-3, env_kwargs={"action_mode": "residual"})
    _run(root / "sac_1", "sac", [100, 200, 300], [[3.0, 5.0], [6.0, 8.0], [9.0, 9.0]],
         [[4.0, 4.0], [3.0, 3.0], [2.0, 2.0]], learning_rate=1e-3,
         env_kwargs={"action_mode": "residual"})
    _run(root / "sac_2", "sac", [100, 200], [[0.0, 0.0], [1.0, 1.0]], [[9.0, 9.0], [9.0, 9.0]],
         learning_rate=3e-4, env_kwargs={"action_mode": "voltage"})
    _run(root / "td3_0", "td3", [100], [[-1.0, -3.0]])
    return root


def test_mean_over_runs_at_common_steps_with_interval(sweep):
    """sac (all three runs): steps {100, 200} (the third step is not shared); mean of the
    per-run means; the 95 % interval brackets the mean and lies within the per-run range."""
    runs = load_runs([sweep])
    groups = group_runs(runs)
    assert sorted(groups) == [("sac",), ("td3",)] and len(groups[("sac",)]) == 3
    s = summarize(groups[("sac",)])
    assert s["timesteps"] == [100, 200] and s["n_runs"] == [3, 3]
    assert s["mean"] == pytest.approx([(2.0 + 4.0 + 0.0) / 3, (5.0 + 7.0 + 1.0) / 3])
    for k in range(2):
        assert 0.0 <= s["ci_low"][k] <= s["mean"][k] <= s["ci_high"][k] <= 7.0
        assert s["ci_low"][k] < s["ci_high"][k]
    t = summarize(groups[("sac",)], "tracking_rms_mm")
    assert t["mean"][1] == pytest.approx((1.0 + 3.0 + 9.0) / 3)        # the inf episode left out
    td3 = summarize(groups[("td3",)])
    assert td3["mean"] == [-2.0] and np.isnan(td3["ci_low"][0]) and np.isnan(td3["ci_high"][0])
    assert summarize(groups[("td3",)], "tracking_rms_mm") is None
    with pytest.raises(ValueError, match="metric"):
        summarize(groups[("td3",)], "loss")


def test_group_by_config_keys(sweep):
    """--group-by learning_rate splits the SAC runs 2 + 1; a dotted key reads nested config."""
    entries = curves([sweep], ["learning_rate"], reps=200)
    labels = {e["label"]: e for e in entries}
    assert set(labels) == {"sac (learning_rate=0.001), n=2", "sac (learning_rate=0.0003), n=1",
                           "td3 (learning_rate=None), n=1"}
    assert labels["sac (learning_rate=0.001), n=2"]["metrics"]["returns"]["timesteps"] == [100, 200]
    nested = curves([sweep], ["env_kwargs.action_mode"], reps=200)
    assert {e["label"] for e in nested} >= {"sac (env_kwargs.action_mode=residual), n=2"}
    assert "tracking_rms_mm" not in labels["td3 (learning_rate=None), n=1"]["metrics"]


def test_disjoint_steps_and_missing_runs_are_errors(tmp_path):
    """Runs of one group without a common step raise; a folder without runs, or a missing one,
    raises FileNotFoundError."""
    _run(tmp_path / "a", "sac", [100], [[1.0]])
    _run(tmp_path / "b", "sac", [200], [[1.0]])
    with pytest.raises(ValueError, match="share no evaluation step"):
        curves([tmp_path / "a", tmp_path / "b"])
    (tmp_path / "empty").mkdir()
    with pytest.raises(FileNotFoundError, match="holds none"):
        find_runs([tmp_path / "empty"])
    with pytest.raises(FileNotFoundError, match="does not exist"):
        find_runs([tmp_path / "nope"])


def test_command_line_writes_png_and_json(sweep, tmp_path, capsys):
    """main writes a PNG (two panels' worth of pixels) and JSON with nulls for NaN; a run folder
    without evaluations.npz exits 2 naming --eval-freq; no output option is a usage error."""
    png, js = tmp_path / "c.png", tmp_path / "c.json"
    assert main([str(sweep), "--out", str(png), "--json", str(js), "--reps", "100"]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    data = json.loads(js.read_text())
    assert [e["algo"] for e in data] == ["sac", "td3"]
    assert data[1]["metrics"]["returns"]["ci_low"] == [None]
    bare = tmp_path / "bare"
    bare.mkdir()
    (bare / "config.yml").write_text("algo: sac\n")
    with pytest.raises(SystemExit) as exc:
        main([str(bare), "--json", str(js)])
    assert exc.value.code == 2 and "--eval-freq" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main([str(sweep)])
    assert exc.value.code == 2


def test_reference_levels_from_evaluate_rows(sweep, tmp_path, capsys):
    """Rows of agents.evaluate give one level per controller of one condition; rows of several
    conditions need the condition named; the command line draws them (a different PNG than
    without) and refuses an unknown --reference-controllers label or mixed conditions."""
    rows = [{"controller": "dob@10ms", "condition": "combined", "rms_mm": 0.264},
            {"controller": "adaptive@10ms", "condition": "combined", "rms_mm": 0.253}]
    assert reference_levels(rows) == {"dob@10ms": 0.264, "adaptive@10ms": 0.253}
    mixed = [*rows, {"controller": "dob@10ms", "condition": "noise", "rms_mm": 0.2}]
    with pytest.raises(ValueError, match="several conditions"):
        reference_levels(mixed)
    assert reference_levels(mixed, "noise") == {"dob@10ms": 0.2}
    with pytest.raises(ValueError, match="no reference row"):
        reference_levels(rows, "payload")
    ref = tmp_path / "rows.json"
    ref.write_text(json.dumps(rows))
    plain, drawn = tmp_path / "plain.png", tmp_path / "drawn.png"
    assert main([str(sweep), "--out", str(plain), "--reps", "50"]) == 0
    assert main([str(sweep), "--out", str(drawn), "--reps", "50", "--reference-rows", str(ref),
                 "--reference-controllers", "dob@10ms"]) == 0
    assert drawn.read_bytes() != plain.read_bytes()
    with pytest.raises(SystemExit) as exc:
        main([str(sweep), "--out", str(drawn), "--reference-rows", str(ref),
              "--reference-controllers", "pd@10ms"])
    assert exc.value.code == 2 and "pd@10ms" in capsys.readouterr().err
    ref.write_text(json.dumps(mixed))
    with pytest.raises(SystemExit) as exc:
        main([str(sweep), "--out", str(drawn), "--reference-rows", str(ref)])
    assert exc.value.code == 2 and "several conditions" in capsys.readouterr().err
