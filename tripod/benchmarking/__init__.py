"""The tracking benchmark and its protocol (``docs/benchmark_protocol.md``): episodes,
controllers, scores, statistics and tables.

Shared by ``benchmarks/tracking.py``, the tuning of the classical gains and the RL evaluation,
so that every controller, learned or not, is scored on the same episodes by the same function.

* :mod:`~tripod.benchmarking.episodes` -- the conditions (nominal, payload, friction, noise,
  combined), the disjoint train / validation / test episode sets, :class:`EpisodeSpec`;
* :mod:`~tripod.benchmarking.controllers` -- the controllers by name, with their tuned gains;
* :mod:`~tripod.benchmarking.scoring` -- :func:`run_spec`, :func:`score`, :func:`aggregate`;
* :mod:`~tripod.benchmarking.statistics` -- IQM, bootstrap intervals, paired tests;
* :mod:`~tripod.benchmarking.tables` -- Markdown tables;
* :mod:`~tripod.benchmarking.motions` -- one instance of each motion class;
* :mod:`~tripod.benchmarking.tuning` -- the reproducible search of the classical gains.
"""

from tripod.benchmarking.controllers import (
    CLASSICAL_FEEDBACK,
    CONTROLLERS,
    TUNED_GAINS_PATH,
    make_controller,
    tuned_gains,
)
from tripod.benchmarking.episodes import (
    ALL_CONDITIONS,
    CONDITIONS,
    FRICTION_RANGE,
    NOISE_STD,
    NOMINAL_PAYLOAD,
    PAYLOAD_RANGE,
    SEEDS,
    SPLITS,
    STOCHASTIC_CONDITIONS,
    EpisodeSpec,
    canonical_condition,
    episodes,
    is_deterministic,
    make_plant,
    spec_dict,
)
from tripod.benchmarking.motions import motions
from tripod.benchmarking.scoring import (
    DRIFT_BOUND_M,
    GUARD_NOMINAL_RMS_MM,
    ROW_KEYS,
    aggregate,
    rms_matrix,
    run_spec,
    save_episode_log,
    score,
)
from tripod.benchmarking.statistics import (
    bootstrap_ci,
    iqm,
    paired_comparison,
    stratified_bootstrap_ci,
)
from tripod.benchmarking.tables import comparison_table, fmt, json_safe, markdown_table

_fmt = fmt  # tripod 0.1's private name, used by benchmarks/tracking.py

__all__ = [
    "CONDITIONS",
    "STOCHASTIC_CONDITIONS",
    "ALL_CONDITIONS",
    "SPLITS",
    "SEEDS",
    "CONTROLLERS",
    "CLASSICAL_FEEDBACK",
    "TUNED_GAINS_PATH",
    "ROW_KEYS",
    "save_episode_log",
    "PAYLOAD_RANGE",
    "FRICTION_RANGE",
    "NOISE_STD",
    "NOMINAL_PAYLOAD",
    "GUARD_NOMINAL_RMS_MM",
    "DRIFT_BOUND_M",
    "EpisodeSpec",
    "episodes",
    "canonical_condition",
    "is_deterministic",
    "make_controller",
    "tuned_gains",
    "make_plant",
    "run_spec",
    "score",
    "aggregate",
    "rms_matrix",
    "iqm",
    "bootstrap_ci",
    "stratified_bootstrap_ci",
    "paired_comparison",
    "markdown_table",
    "comparison_table",
    "fmt",
    "json_safe",
    "motions",
    "spec_dict",
]
