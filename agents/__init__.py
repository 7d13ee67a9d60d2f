"""Stable-baselines3 agents of the tripod environments: training, sweeps, evaluation, curves.

* :mod:`agents.train` -- ``python -m agents.train --algo {ppo,sac,td3,tqc,recurrentppo} ...``
  (Zoo-style run folders, auto-numbered under ``runs/``; validation evaluations with
  ``--eval-freq``); :func:`agents.train.train` does one whole run.
* :mod:`agents.sweep` -- ``python -m agents.sweep --config agents/sweeps/<name>.yml``: seeds x
  algorithms x hyperparameter samples as Ray Tune trials, one run folder each, ``results.csv``.
* :mod:`agents.evaluate` -- ``python -m agents.evaluate RUN ... --json PATH``: the benchmark table
  on the test episodes.
* :mod:`agents.curves` -- ``python -m agents.curves RUN ... --out PNG``: learning curves with
  bootstrap intervals over seeds.
* :mod:`agents.compare` -- ``python -m agents.compare --group NAME RUN ...``: the protocol's
  comparison of learned groups (seeds) with the tuned classical controllers.
* :mod:`agents.ship` -- ``python -m agents.ship --name NAME RUN ...``: the best seed by its
  validation record as a shipped policy with its reference rows.
* :mod:`agents.policies` -- controllers and learned policies behind one interface, one scorer.
* :mod:`agents.runs`, :mod:`agents.callbacks` -- run-folder helpers; the validation evaluation.

Dependencies point one way: ``agents -> envs -> tripod``.
"""

__all__ = ["PRETRAINED_DIR"]

from pathlib import Path

#: Folder of the shipped policies (one run folder each).
PRETRAINED_DIR = Path(__file__).resolve().parent / "pretrained"
