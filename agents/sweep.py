"""Hyperparameter sweeps of :mod:`agents.train` on Ray Tune: seeds x algorithms x samples.

A sweep file (``agents/sweeps/<name>.yml``) names the env, the algorithms, the seeds, the
training budget, the validation evaluation and a search space per algorithm:

.. code-block:: yaml

    name: packaging_sac_tqc            # experiment folder: <storage>/<name>
    env_id: tripod/Packaging-v0
    env_kwargs: {action_mode: residual}
    algos: [sac, tqc]
    seeds: [0, 1, 2]
    timesteps: 30000
    num_samples: 4                     # hyperparameter samples, each run on every algo and seed
    metric: best_eval_mean_reward      # reported by every trial; mode: max
    train: {eval_freq: 5000, eval_episodes: 5, eval_condition: combined}   # TrainConfig fields
    search_space:
      sac:
        learning_rate: {loguniform: [1.0e-4, 1.0e-3]}
        batch_size: {choice: [64, 256]}
        policy_kwargs.net_arch: {choice: [[64, 64], [256, 256]]}
        learning_starts: 1000          # a plain value is a fixed override

Domains: ``uniform``, ``loguniform``, ``quniform``, ``qloguniform`` (``[low, high]`` or
``[low, high, q]``), ``randint`` (``[low, high)``), ``choice`` (a list), ``grid`` (a list, every
value). The trials are ``tune.grid_search`` over algorithms and seeds times ``num_samples``
samples; the samples are drawn once per sample and kept over the grid (Tune's
``BasicVariantGenerator(constant_grid_search=True)``, seeded by ``search_seed``), so that every
seed and algorithm of a sample trains with the same sampled values -- the mean over seeds of
:mod:`agents.curves` is then a mean over seeds only.

Each trial calls :func:`agents.train.train` and writes a usual run folder,
``<storage>/<name>/runs/<algo>_seed<seed>_<trial id>``; it reports the evaluation metrics to Tune
after every evaluation and at the end. ``results.csv`` (one row per trial: algo, seed,
hyperparameters, metrics, run folder, status) and a copy of the sweep file (``sweep.yml``) go to
``<storage>/<name>``. ``--resume`` continues an interrupted sweep (errored and unfinished trials
start again; finished ones are kept), from the same sweep file.

Ray runs embedded (``ray.init(num_cpus=...)``, no dashboard, worker logs not forwarded) unless
``--address`` names a cluster (``ray://HOST:10001`` for Ray Client, ``HOST:6379`` or ``auto``);
on a cluster every node must have the project installed (``pip install -e .[rl,sweep]``) and
``--storage`` must be a folder every node sees.

Example:
    .venv/bin/python -m agents.sweep --config agents/sweeps/ci.yml --max-concurrent 2
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import difflib
import logging
import math
import os
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

# Before Ray's import: no usage statistics, de-duplicated worker logs, the compact status table.
for _k, _v in (("RAY_USAGE_STATS_ENABLED", "0"), ("RAY_DEDUP_LOGS", "1"), ("RAY_AIR_NEW_OUTPUT", "0")):
    os.environ.setdefault(_k, _v)

import ray  # noqa: E402
from ray import tune  # noqa: E402
from ray.tune import CLIReporter  # noqa: E402
from ray.tune.search.basic_variant import BasicVariantGenerator  # noqa: E402

from agents.train import ALGOS, PACKAGING_ID, TrainConfig, train  # noqa: E402

__all__ = ["SweepConfig", "DOMAINS", "METRIC_KEYS", "load_sweep", "param_space", "search_algorithm",
           "run_sweep",
           "results_table", "write_results_csv", "build_parser", "main"]

#: The search-space domains of a sweep file and their Tune constructors.
DOMAINS = {"uniform": tune.uniform, "loguniform": tune.loguniform, "quniform": tune.quniform,
           "qloguniform": tune.qloguniform, "randint": tune.randint, "choice": tune.choice,
           "grid": tune.grid_search}
#: The metrics every trial reports (NaN when not measured).
METRIC_KEYS = ("best_eval_mean_reward", "eval_mean_reward", "eval_tracking_rms_mm",
               "train_mean_reward", "evaluations", "timesteps")
#: Default parent of the experiment folders.
DEFAULT_STORAGE = Path("runs") / "sweeps"
# TrainConfig fields the sweep file sets at the top level or per trial, not under ``train``.
_OWN_FIELDS = ("algo", "env_id", "env_kwargs", "hyperparams", "timesteps", "seed")
_RANGE_DOMAINS = ("uniform", "loguniform", "quniform", "qloguniform", "randint")


@dataclass
class SweepConfig:
    """A sweep file (see the module docstring).

    Attributes:
        name: Experiment name (folder ``<storage>/<name>``).
        algos: Algorithms of :data:`agents.train.ALGOS`.
        seeds: Training seeds.
        timesteps: Env steps per trial.
        env_id: Registered gymnasium id.
        env_kwargs: Env arguments (over the hyperparameter files' ``env_kwargs``).
        num_samples: Hyperparameter samples.
        search_space: Per algorithm, hyperparameter -> domain mapping or fixed value.
        train: Further :class:`agents.train.TrainConfig` fields (``eval_freq``, ``n_envs``, ...).
        metric: Key of :data:`METRIC_KEYS` that ranks the trials.
        mode: ``"max"`` or ``"min"``.
        search_seed: Seed of the hyperparameter sampling.
        storage: Parent of the experiment folder (``None``: ``runs/sweeps``).
    """

    name: str
    algos: list[str]
    seeds: list[int]
    timesteps: int
    env_id: str = PACKAGING_ID
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    num_samples: int = 1
    search_space: dict[str, dict[str, Any]] = field(default_factory=dict)
    train: dict[str, Any] = field(default_factory=dict)
    metric: str = "best_eval_mean_reward"
    mode: str = "max"
    search_seed: int = 0
    storage: str | None = None

    def validate(self) -> None:
        """Check the fields and the search space.

        Raises:
            ValueError: a bad field (the message names it and the valid values).
        """
        checks = (
            (isinstance(self.name, str) and self.name and "/" not in self.name, "name",
             "a non-empty folder name"),
            (bool(self.algos) and set(self.algos) <= set(ALGOS), "algos", f"a list from {ALGOS}"),
            (bool(self.seeds) and all(isinstance(s, int) for s in self.seeds), "seeds",
             "a non-empty list of integers"),
            (isinstance(self.timesteps, int) and self.timesteps >= 1, "timesteps", "an integer >= 1"),
            (isinstance(self.num_samples, int) and self.num_samples >= 1, "num_samples",
             "an integer >= 1"),
            (set(self.search_space) <= set(self.algos), "search_space",
             f"keyed by algorithms of algos = {self.algos}"),
            (self.metric in METRIC_KEYS, "metric", f"one of {METRIC_KEYS}"),
            (self.mode in ("max", "min"), "mode", "'max' or 'min'"),
        )
        for ok, name, valid in checks:
            if not ok:
                raise ValueError(f"sweep {name} must be {valid}, got {getattr(self, name)!r}")
        if "eval" in self.metric and not self.train.get("eval_freq"):
            raise ValueError(f"sweep metric {self.metric!r} needs train.eval_freq > 0 (validation "
                             "evaluations); or use metric: train_mean_reward")
        bad = sorted(set(self.train) & set(_OWN_FIELDS)) + sorted(
            set(self.train) - {f.name for f in dataclasses.fields(TrainConfig)})
        if bad:
            raise ValueError(f"sweep train: keys {bad} not allowed; valid: TrainConfig fields "
                             f"other than {_OWN_FIELDS}")
        for algo, space in self.search_space.items():
            for key, spec in (space or {}).items():
                _domain(f"search_space.{algo}.{key}", spec)


def _domain(where: str, spec: Any) -> Any:
    """The Tune domain of a search-space entry ``{domain: arguments}``; any other value (a
    number, a list, a mapping whose keys are not domains) is a fixed override.

    Raises:
        ValueError: a domain with arguments of the wrong shape, several domains in one entry, or
            a one-key mapping whose key is close to a domain name (a typo such as ``logunifrom``).
    """
    if not isinstance(spec, dict) or not spec or not set(spec) <= set(DOMAINS):
        near = difflib.get_close_matches(next(iter(spec)), DOMAINS, n=1, cutoff=0.8) \
            if isinstance(spec, dict) and len(spec) == 1 else []
        if near:
            raise ValueError(f"{where}: unknown domain {next(iter(spec))!r} (did you mean "
                             f"{near[0]!r}?); valid: {tuple(DOMAINS)}")
        return spec                                        # a fixed value, e.g. a mapping
    if len(spec) != 1:
        raise ValueError(f"{where}: give exactly one domain, got {sorted(spec)}")
    kind, args = next(iter(spec.items()))
    if not isinstance(args, list) or not args:
        raise ValueError(f"{where}: {kind} needs a non-empty list, got {args!r}")
    if kind in _RANGE_DOMAINS:
        n_ok = (2, 3) if kind.startswith("q") else (2,)
        if len(args) not in n_ok or not all(isinstance(a, (int, float)) for a in args) \
                or not args[0] < args[1] or (kind == "loguniform" and args[0] <= 0):
            raise ValueError(f"{where}: {kind} needs [low, high] with low < high"
                             f"{' (or [low, high, q])' if kind.startswith('q') else ''}"
                             f"{', low > 0' if 'log' in kind else ''}, got {args!r}")
        return DOMAINS[kind](*args)
    return DOMAINS[kind](args)


def load_sweep(path: str | Path) -> SweepConfig:
    """Read and check a sweep file.

    Raises:
        FileNotFoundError: no such file.
        ValueError: an unknown key or a bad value (see :meth:`SweepConfig.validate`).
    """
    with open(path) as f:
        data = yaml.safe_load(f) or {}
    names = [f.name for f in dataclasses.fields(SweepConfig)]
    unknown = sorted(set(data) - set(names))
    if unknown:
        raise ValueError(f"{path}: unknown key(s) {unknown}; valid: {names}")
    missing = [k for k in ("name", "algos", "seeds", "timesteps") if k not in data]
    if missing:
        raise ValueError(f"{path}: missing key(s) {missing}")
    sweep = SweepConfig(**data)
    sweep.validate()
    return sweep


def param_space(sweep: SweepConfig) -> dict[str, Any]:
    """Tune's ``param_space``: grid over ``algo`` and ``seed``, every algorithm's sampled
    hyperparameters under ``hyperparams.<algo>`` (a trial uses those of its algorithm)."""
    return {"algo": tune.grid_search(list(sweep.algos)),
            "seed": tune.grid_search(list(sweep.seeds)),
            "hyperparams": {a: {k: _domain(f"search_space.{a}.{k}", v)
                                for k, v in (sweep.search_space.get(a) or {}).items()}
                            for a in sweep.algos}}


def search_algorithm(sweep: SweepConfig) -> BasicVariantGenerator:
    """Tune's variant generator of the sweep: random samples kept constant over the grid of
    algorithms and seeds (``constant_grid_search``), seeded by ``search_seed``."""
    return BasicVariantGenerator(constant_grid_search=True, random_state=sweep.search_seed)


def _static(sweep: SweepConfig, runs_root: Path, cpus_per_trial: float) -> dict[str, Any]:
    """What every trial shares (passed with ``tune.with_parameters``)."""
    extra = dict(sweep.train)
    extra.setdefault("threads", max(1, int(cpus_per_trial)))
    return {"env_id": sweep.env_id, "env_kwargs": dict(sweep.env_kwargs),
            "timesteps": int(sweep.timesteps), "train": extra, "runs_root": str(runs_root)}


_INT_METRICS = ("evaluations", "timesteps")


def _tune_metrics(m: dict[str, Any]) -> dict[str, Any]:
    """The :data:`METRIC_KEYS` of a metrics mapping, ``None`` as NaN (Tune wants numbers)."""
    return {k: (math.nan if m.get(k) is None else int(m[k]) if k in _INT_METRICS else float(m[k]))
            for k in METRIC_KEYS}


def _trainable(config: dict[str, Any], static: dict[str, Any]) -> None:
    """One trial: :func:`agents.train.train` into ``<runs_root>/<algo>_seed<seed>_<trial id>``."""
    algo, seed = config["algo"], int(config["seed"])
    run_dir = Path(static["runs_root"]) / f"{algo}_seed{seed}_{tune.get_context().get_trial_id()}"
    tc = TrainConfig(algo=algo, env_id=static["env_id"], env_kwargs=static["env_kwargs"],
                     hyperparams=dict(config["hyperparams"].get(algo) or {}),
                     timesteps=static["timesteps"], seed=seed, **static["train"])

    def report(m: dict[str, Any]) -> None:
        tune.report({**_tune_metrics({**m, "timesteps": m.get("eval_timesteps")}),
                     "run_dir": str(run_dir)})

    result = train(tc, run_dir, overwrite=True, after_eval=report)
    tune.report({**_tune_metrics({**result.metrics, "timesteps": result.timesteps}),
                 "run_dir": str(result.run_dir)})


def _trial_dirname(trial) -> str:
    return f"{trial.config['algo']}_seed{trial.config['seed']}_{trial.trial_id}"


def _init_ray(address: str | None, num_cpus: int | None, temp_dir: str | None,
              log_to_driver: bool) -> bool:
    """Start (or connect to) Ray unless it is up; returns whether this call started it."""
    if ray.is_initialized():
        return False
    kwargs: dict[str, Any] = {"log_to_driver": log_to_driver, "logging_level": logging.WARNING,
                              "configure_logging": True}
    if address:
        kwargs["address"] = address
    else:
        kwargs.update(num_cpus=num_cpus or os.cpu_count() or 1, include_dashboard=False)
        if temp_dir:
            kwargs["_temp_dir"] = str(Path(temp_dir).resolve())
    ray.init(**kwargs)
    return True


def _sweep_dict(sweep: SweepConfig) -> dict[str, Any]:
    return dataclasses.asdict(sweep)


def run_sweep(sweep: SweepConfig, *, storage: str | Path | None = None, resume: bool = False,
              max_concurrent: int | None = None, cpus_per_trial: float = 1.0,
              address: str | None = None, num_cpus: int | None = None,
              ray_temp_dir: str | None = None, log_to_driver: bool = False, verbose: int = 1
              ) -> tuple[Path, list[dict[str, Any]]]:
    """Run (or resume) a sweep and write ``results.csv``.

    Args:
        sweep: The sweep.
        storage: Parent of the experiment folder (default: the sweep's, else ``runs/sweeps``);
            made absolute.
        resume: Continue the experiment ``<storage>/<name>`` (``Tuner.restore`` with errored
            trials started again).
        max_concurrent: Trials at a time (``None``: as many as the CPUs allow).
        cpus_per_trial: CPUs Tune reserves per trial (also the torch threads, unless ``train``
            sets ``threads``).
        address: Ray cluster address (``None``: an embedded Ray).
        num_cpus: CPUs of the embedded Ray (default: all).
        ray_temp_dir: Temp folder of the embedded Ray (short: Unix sockets need < 108 chars).
        log_to_driver: Forward the workers' output to this terminal.
        verbose: Tune's verbosity (0 silent, 1 status table).

    Returns:
        The experiment folder and the rows of :func:`results_table`.

    Raises:
        FileExistsError: the experiment exists and ``resume`` is false.
        FileNotFoundError: ``resume`` and no experiment to restore.
        ValueError: ``resume`` with a sweep file that differs from the experiment's.
    """
    sweep.validate()
    root = Path(storage or sweep.storage or DEFAULT_STORAGE).resolve()
    exp = root / sweep.name
    _check_experiment(exp, sweep, resume)
    started = _init_ray(address, num_cpus, ray_temp_dir, log_to_driver)
    try:
        trainable = tune.with_resources(
            tune.with_parameters(_trainable, static=_static(sweep, exp / "runs", cpus_per_trial)),
            {"cpu": cpus_per_trial})
        if resume:
            tuner = tune.Tuner.restore(str(exp), trainable, resume_errored=True)
        else:
            exp.mkdir(parents=True, exist_ok=True)
            (exp / "sweep.yml").write_text(yaml.safe_dump(_sweep_dict(sweep), sort_keys=False))
            tuner = tune.Tuner(
                trainable, param_space=param_space(sweep),
                tune_config=tune.TuneConfig(
                    metric=sweep.metric, mode=sweep.mode, num_samples=sweep.num_samples,
                    max_concurrent_trials=max_concurrent, trial_name_creator=_trial_dirname,
                    trial_dirname_creator=_trial_dirname,
                    search_alg=search_algorithm(sweep)),
                run_config=tune.RunConfig(
                    name=sweep.name, storage_path=str(root), verbose=verbose,
                    progress_reporter=CLIReporter(
                        metric_columns=[sweep.metric, "timesteps"], parameter_columns=["algo", "seed"],
                        max_report_frequency=30)))
        grid = tuner.fit()
    finally:
        if started:
            ray.shutdown()
    rows = results_table(grid, sweep)
    write_results_csv(rows, exp / "results.csv")
    return exp, rows


def _check_experiment(exp: Path, sweep: SweepConfig, resume: bool) -> None:
    """Refuse to start over an experiment, or to resume a missing or different one."""
    restorable = tune.Tuner.can_restore(str(exp))
    if not resume and restorable:
        raise FileExistsError(f"sweep experiment {exp} exists; pass --resume to continue it, or "
                              "delete it / change the sweep name to start again")
    if resume and not restorable:
        raise FileNotFoundError(f"no sweep experiment to resume at {exp}")
    stored = exp / "sweep.yml"
    if resume and stored.exists() and yaml.safe_load(stored.read_text()) != _sweep_dict(sweep):
        raise ValueError(f"--resume needs the sweep file the experiment started with ({stored})")


def _flat(d: dict[str, Any]) -> dict[str, Any]:
    return {k: (yaml.safe_dump(v, default_flow_style=True).strip() if isinstance(v, (list, dict))
                else v) for k, v in d.items()}


def results_table(grid, sweep: SweepConfig) -> list[dict[str, Any]]:
    """One row per trial of a ``tune.ResultGrid``, best first by the sweep's metric (errored
    trials last): ``trial``, ``status``, ``algo``, ``seed``, the trial's hyperparameters
    (``hp.<key>``), :data:`METRIC_KEYS`, ``run_dir``, ``error``."""
    rows = []
    for res in grid:
        cfg = res.config or {}
        algo = cfg.get("algo")
        m = res.metrics or {}
        row = {"trial": Path(res.path).name, "status": "ERROR" if res.error else "OK",
               "algo": algo, "seed": cfg.get("seed"),
               **{f"hp.{k}": v for k, v in _flat((cfg.get("hyperparams") or {}).get(algo) or {}).items()},
               **{k: m.get(k, math.nan) for k in METRIC_KEYS},
               "run_dir": m.get("run_dir", ""),
               "error": "" if not res.error else f"{type(res.error).__name__}: {res.error}"[:300]}
        rows.append(row)
    sign = -1.0 if sweep.mode == "max" else 1.0

    def rank(r):
        v = r.get(sweep.metric)
        bad = r["status"] != "OK" or v is None or not math.isfinite(float(v))
        return (bad, sign * float(v) if not bad else 0.0, str(r["trial"]))

    return sorted(rows, key=rank)


def _columns(rows: Sequence[dict[str, Any]]) -> list[str]:
    """trial, status, algo, seed, the ``hp.*`` keys of all rows, the metrics, run_dir, error."""
    hp: list[str] = []
    for r in rows:
        hp += [k for k in r if k.startswith("hp.") and k not in hp]
    return ["trial", "status", "algo", "seed", *hp, *METRIC_KEYS, "run_dir", "error"]


def write_results_csv(rows: Sequence[dict[str, Any]], path: str | Path) -> Path:
    """Write the rows of :func:`results_table` to a CSV file (empty cells where a trial has no
    such hyperparameter)."""
    cols = _columns(rows)
    path = Path(path)
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols, restval="")
        w.writeheader()
        w.writerows(rows)
    return path


def format_table(rows: Sequence[dict[str, Any]]) -> str:
    """The rows as an aligned text table (without the error and run-folder columns)."""
    cols = [c for c in _columns(rows) if c not in ("error", "run_dir")]

    def cell(v: Any) -> str:
        return f"{v:.4g}" if isinstance(v, float) else str(v)

    cells = [[cell(r.get(c, "")) for c in cols] for r in rows]
    widths = [max([len(c)] + [len(row[i]) for row in cells]) for i, c in enumerate(cols)]
    lines = ["  ".join(c.ljust(w) for c, w in zip(cols, widths, strict=True))]
    lines += ["  ".join(v.ljust(w) for v, w in zip(row, widths, strict=True)) for row in cells]
    return "\n".join(lines)


def build_parser() -> argparse.ArgumentParser:
    """The command-line parser of :func:`main`."""
    p = argparse.ArgumentParser(prog="python -m agents.sweep", description=__doc__.split("\n")[0])
    p.add_argument("--config", type=Path, required=True, help="sweep file (agents/sweeps/*.yml)")
    p.add_argument("--storage", type=Path, default=None,
                   help="parent of the experiment folder (default: the file's storage, else runs/sweeps)")
    p.add_argument("--resume", action="store_true", help="continue the interrupted experiment")
    p.add_argument("--address", default=None,
                   help="Ray cluster to connect to (ray://HOST:PORT, HOST:PORT or auto); "
                        "default: an embedded local Ray")
    p.add_argument("--num-cpus", type=int, default=None, help="CPUs of the embedded Ray (default: all)")
    p.add_argument("--max-concurrent", type=int, default=None, help="trials at a time")
    p.add_argument("--cpus-per-trial", type=float, default=1.0, help="CPUs reserved per trial")
    p.add_argument("--ray-temp-dir", default=None, help="temp folder of the embedded Ray (short path)")
    p.add_argument("--log-to-driver", action="store_true", help="show the trials' own output")
    p.add_argument("--verbose", type=int, default=1, choices=(0, 1, 2, 3), help="Tune verbosity")
    return p


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point (``python -m agents.sweep``).

    Returns:
        0 when every trial finished; 1 when some errored (see ``results.csv``); 2 for a bad sweep
        file or an experiment that exists (without ``--resume``) or is missing (with it).
    """
    args = build_parser().parse_args(sys.argv[1:] if argv is None else list(argv))
    try:
        sweep = load_sweep(args.config)
        exp, rows = run_sweep(sweep, storage=args.storage, resume=args.resume,
                              max_concurrent=args.max_concurrent, cpus_per_trial=args.cpus_per_trial,
                              address=args.address, num_cpus=args.num_cpus,
                              ray_temp_dir=args.ray_temp_dir, log_to_driver=args.log_to_driver,
                              verbose=args.verbose)
    except (FileNotFoundError, FileExistsError, ValueError) as exc:
        print(f"agents.sweep: error: {exc}", file=sys.stderr)
        return 2
    print(format_table(rows))
    print(f"wrote {exp / 'results.csv'}")
    return 1 if any(r["status"] != "OK" for r in rows) else 0


if __name__ == "__main__":
    raise SystemExit(main())
