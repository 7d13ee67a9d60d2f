"""Stable-baselines3 agents of the tripod environments: training, evaluation, shipped policies.

* :mod:`agents.train` -- ``python -m agents.train --algo {ppo,sac,td3} ...`` (Zoo-style run folders).
* :mod:`agents.evaluate` -- ``python -m agents.evaluate RUN ... --json PATH``: the benchmark table.
* :mod:`agents.policies` -- controllers and learned policies behind one interface, one scorer.

Dependencies point one way: ``agents -> envs -> tripod``.
"""

__all__ = ["PRETRAINED_DIR"]

from pathlib import Path

#: Folder of the shipped policies (one run folder each).
PRETRAINED_DIR = Path(__file__).resolve().parent / "pretrained"
