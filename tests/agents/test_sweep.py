"""Hyperparameter sweeps of :mod:`agents.sweep` on Ray Tune.

* the shipped sweep files load and validate; bad files raise naming the key;
* search-space entries become Tune domains (a plain value or mapping stays a fixed override, a
  misspelt domain is refused); the param space is a grid over algorithms and seeds;
* the results table ranks by the metric, errored trials last, and ``results.csv`` has one column
  per hyperparameter;
* ``agents/sweeps/ci.yml`` on an embedded Ray (one session for the module): a first run whose
  trials all fail (their run-folder parent is a file) exits 1 with ERROR rows; starting it again
  without ``--resume`` is refused; ``--resume`` re-runs the errored trials into 2 run folders and
  a results.csv of 2 OK rows; resuming the finished experiment trains nothing; resuming with
  another sweep file, or a missing experiment, is refused.
"""

from __future__ import annotations

import csv
import dataclasses
import logging
import shutil
import tempfile
from pathlib import Path
from types import SimpleNamespace

import pytest
import yaml

ray = pytest.importorskip("ray")
pytest.importorskip("sb3_contrib")  # packaging_sac_tqc.yml names tqc

import numpy as np  # noqa: E402
from ray import tune  # noqa: E402
from ray.tune.search.variant_generator import generate_variants  # noqa: E402

from agents import sweep as sw  # noqa: E402

SWEEPS = Path(sw.__file__).resolve().parent / "sweeps"
CI = SWEEPS / "ci.yml"


@pytest.fixture(scope="module")
def ray_session():
    """An embedded Ray for the module (2 CPUs, short temp dir for its sockets), shut down after."""
    tmp = tempfile.mkdtemp(prefix="ray", dir="/tmp")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, _temp_dir=tmp,
             logging_level=logging.WARNING)
    yield
    ray.shutdown()
    shutil.rmtree(tmp, ignore_errors=True)


def test_shipped_sweep_files_validate():
    """ci.yml is 2 trials (2 algorithms x 1 seed x 1 sample) of a few hundred steps; the example
    packaging_sac_tqc.yml is valid too."""
    ci = sw.load_sweep(CI)
    assert len(ci.algos) * len(ci.seeds) * ci.num_samples == 2 and ci.timesteps <= 500
    assert ci.train["eval_freq"] <= ci.timesteps
    big = sw.load_sweep(SWEEPS / "packaging_sac_tqc.yml")
    assert set(big.algos) == {"sac", "tqc"} and big.num_samples > 1


@pytest.mark.parametrize("change, match", [
    ({"colour": 1}, "unknown key"),
    ({"algos": ["a2c"]}, "algos"),
    ({"seeds": []}, "seeds"),
    ({"metric": "loss"}, "metric"),
    ({"search_space": {"ppo": {}}}, "search_space"),
    ({"train": {"seed": 1}}, "train"),
    ({"train": {"eval_freq": 0}}, "needs train.eval_freq"),
    ({"search_space": {"sac": {"learning_rate": {"loguniform": [0.0, 1.0]}}}}, "low > 0"),
    ({"search_space": {"sac": {"learning_rate": {"logunifrom": [1e-4, 1e-3]}}}}, "did you mean"),
    ({"search_space": {"sac": {"batch_size": {"choice": []}}}}, "non-empty list"),
])
def test_bad_sweep_files_are_refused(tmp_path, change, match):
    """Each bad field raises ValueError naming it."""
    data = yaml.safe_load(CI.read_text())
    data.update(change)
    path = tmp_path / "bad.yml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ValueError, match=match):
        sw.load_sweep(path)


def test_domains_and_param_space():
    """loguniform/uniform/randint/choice/grid become Tune domains with the given bounds; numbers
    and mappings without a domain key stay fixed; the space grids algorithms and seeds."""
    d = sw._domain("x", {"loguniform": [1e-4, 1e-3]})
    assert isinstance(d, tune.search.sample.Float) and (d.lower, d.upper) == (1e-4, 1e-3)
    assert isinstance(sw._domain("x", {"randint": [1, 5]}), tune.search.sample.Integer)
    assert sw._domain("x", {"choice": [64, 256]}).categories == [64, 256]
    assert sw._domain("x", {"grid": [1, 2]}) == {"grid_search": [1, 2]}
    assert sw._domain("x", 1000) == 1000
    assert sw._domain("x", {"net_arch": [64, 64]}) == {"net_arch": [64, 64]}
    space = sw.param_space(sw.load_sweep(CI))
    assert space["algo"] == {"grid_search": ["sac", "td3"]} and space["seed"] == {"grid_search": [0]}
    assert space["hyperparams"]["td3"]["policy_kwargs"] == {"net_arch": [32, 32]}


def test_samples_are_shared_by_seeds_and_reproducible():
    """With the sweep's generator settings (constant_grid_search, search_seed) every seed and
    algorithm of a sample gets the same sampled values, and the same seed gives the same ones."""
    sweep = dataclasses.replace(sw.load_sweep(CI), seeds=[0, 1, 2])
    gen = sw.search_algorithm(sweep)
    assert gen._constant_grid_search is True

    def sample(seed):
        out = list(generate_variants(sw.param_space(sweep), constant_grid_search=True,
                                     random_state=np.random.RandomState(seed)))
        return [(c["algo"], c["seed"], c["hyperparams"]) for _, c in out]

    variants = sample(0)
    assert len(variants) == 6
    assert len({yaml.safe_dump(hp) for _, _, hp in variants}) == 1
    assert sample(0) == variants and sample(1) != variants


def test_results_table_ranks_and_csv_columns(tmp_path):
    """Rows best first by the metric (mode max), errored trials last; hyperparameters as hp.*
    columns (a trial without one gets an empty cell)."""
    sweep = sw.load_sweep(CI)

    def res(name, algo, metric, error=None, hp=None):
        return SimpleNamespace(path=f"/x/{name}", error=error,
                               config={"algo": algo, "seed": 0, "hyperparams": {algo: hp or {}}},
                               metrics={} if error else {"best_eval_mean_reward": metric})

    rows = sw.results_table([res("a", "sac", -5.0, hp={"learning_rate": 1e-3}),
                             res("b", "td3", 0.0, error=RuntimeError("boom")),
                             res("c", "td3", -1.0, hp={"batch_size": 32})], sweep)
    assert [r["trial"] for r in rows] == ["c", "a", "b"]
    assert rows[2]["status"] == "ERROR" and "boom" in rows[2]["error"]
    path = sw.write_results_csv(rows, tmp_path / "r.csv")
    got = list(csv.DictReader(path.open()))
    assert got[0]["hp.batch_size"] == "32" and got[0]["hp.learning_rate"] == ""
    assert "best_eval_mean_reward" in got[0] and "run_dir" in got[0]


def test_resume_needs_an_experiment(tmp_path, capsys):
    """--resume without an experiment, or a bad sweep file, exits 2 with a message."""
    assert sw.main(["--config", str(CI), "--storage", str(tmp_path), "--resume"]) == 2
    assert "no sweep experiment" in capsys.readouterr().err
    (tmp_path / "bad.yml").write_text("name: x\n")
    assert sw.main(["--config", str(tmp_path / "bad.yml")]) == 2


def _ok_rows(path: Path) -> list[dict[str, str]]:
    return [r for r in csv.DictReader(path.open()) if r["status"] == "OK"]


def test_ci_sweep_error_resume_and_finished(ray_session, tmp_path):
    """The CI sweep, interrupted by failing trials, resumed to completion, then resumed again."""
    storage = tmp_path / "sweeps"
    exp = storage / "ci"
    exp.mkdir(parents=True)
    (exp / "runs").write_text("a file where the run folders go: every trial fails")
    argv = ["--config", str(CI), "--storage", str(storage), "--verbose", "0"]
    assert sw.main(argv) == 1
    rows = list(csv.DictReader((exp / "results.csv").open()))
    assert [r["status"] for r in rows] == ["ERROR", "ERROR"]
    assert sw.main(argv) == 2                                     # exists: refused without --resume

    (exp / "runs").unlink()
    assert sw.main([*argv, "--resume"]) == 0
    rows = _ok_rows(exp / "results.csv")
    run_dirs = sorted((exp / "runs").iterdir())
    assert len(rows) == 2 and len(run_dirs) == 2
    assert sorted(r["algo"] for r in rows) == ["sac", "td3"]
    for r in rows:
        run = Path(r["run_dir"])
        assert run in run_dirs and run.name.startswith(f"{r['algo']}_seed{r['seed']}_")
        for name in ("model.zip", "best_model.zip", "evaluations.npz", "config.yml", "train_info.yml"):
            assert (run / name).exists(), name
        config = yaml.safe_load((run / "config.yml").read_text())
        assert config["algo"] == r["algo"] and config["n_timesteps"] == 300
        assert config["learning_rate"] == pytest.approx(float(r["hp.learning_rate"]))
        assert float(r["best_eval_mean_reward"]) < 0 and int(float(r["evaluations"])) == 1
    mtimes = {p: (p / "model.zip").stat().st_mtime_ns for p in run_dirs}

    exp_path, again = sw.run_sweep(sw.load_sweep(CI), storage=storage, resume=True, verbose=0)
    assert exp_path == exp and [r["status"] for r in again] == ["OK", "OK"]
    assert {p: (p / "model.zip").stat().st_mtime_ns for p in run_dirs} == mtimes   # nothing re-ran
    assert sorted(r["best_eval_mean_reward"] for r in again) == sorted(
        float(r["best_eval_mean_reward"]) for r in rows)
    with pytest.raises(ValueError, match="sweep file the experiment started with"):
        sw.run_sweep(dataclasses.replace(sw.load_sweep(CI), timesteps=400), storage=storage,
                     resume=True, verbose=0)
