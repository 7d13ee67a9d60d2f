"""The reproducible search of the classical controllers' gains on the **training** episodes.

Protocol (``docs/benchmark_protocol.md``): every candidate gain set of a controller is scored by
the mean, over the training episodes of :data:`TUNING_EPISODES` (one nominal episode and four of
each stochastic condition, ``split="train"``), of the per-episode RMS error of E at the
comparison's control period (:data:`TUNING_CONTROL_DT`); an episode that fails scores
:data:`FAILURE_SCORE_MM`. The search is a random search of :data:`RANDOM_CANDIDATES` draws from
the controller's space (:data:`SEARCH_SPACES`, log-uniform, ``numpy.random.default_rng(seed)``)
plus the controller's defaults, then :data:`LOCAL_CANDIDATES` multiplicative perturbations of the
best so far (a factor exp(N(0, 0.25^2)) per parameter, clipped to the space): the budget is
``1 + RANDOM_CANDIDATES + LOCAL_CANDIDATES`` evaluations of 17 episodes per controller. The test
and validation episodes are never seen; the validation score of the chosen gains is reported,
not used.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from tripod.benchmarking.controllers import make_controller
from tripod.benchmarking.episodes import STOCHASTIC_CONDITIONS, EpisodeSpec, episodes
from tripod.benchmarking.scoring import run_spec
from tripod.exceptions import ParameterError

__all__ = ["SearchSpace", "SEARCH_SPACES", "TUNING_CONTROL_DT", "TUNING_EPISODES",
           "RANDOM_CANDIDATES", "LOCAL_CANDIDATES", "FAILURE_SCORE_MM", "tuning_episodes",
           "candidates", "perturb", "evaluate_candidate"]

#: The control period of the tuning (that of ``tripod/Packaging-v1`` and of the comparison), s.
TUNING_CONTROL_DT = 0.01
#: Training episodes per condition of the tuning objective.
TUNING_EPISODES = {"nominal": 1, **{c: 4 for c in STOCHASTIC_CONDITIONS}}
#: Random draws per controller.
RANDOM_CANDIDATES = 40
#: Local perturbations of the best draw per controller.
LOCAL_CANDIDATES = 20
#: Score of a failed episode, mm (the env's termination threshold, 50 mm).
FAILURE_SCORE_MM = 50.0


@dataclass(frozen=True)
class SearchSpace:
    """A controller's search space: log-uniform ranges of named variables, and the map from a
    draw to the controller's keyword arguments.

    Attributes:
        ranges: ``{name: (low, high)}``, each 0 < low < high.
        to_kwargs: Draw -> keyword arguments of :func:`make_controller`.
    """

    ranges: dict[str, tuple[float, float]]
    to_kwargs: Callable[[dict[str, float]], dict[str, Any]]


def _integral_kwargs(d: dict[str, float]) -> dict[str, Any]:
    w = d["omega"]
    return {"b1": 3.0 * w, "b2": 3.0 * w * w, "b0": d["integral_ratio"] * w ** 3}


def _identity(d: dict[str, float]) -> dict[str, Any]:
    return dict(d)


#: The search spaces. ``integral``: the pole frequency omega of b1 = 3 omega, b2 = 3 omega^2
#: and the integral gain b0 = ratio omega^3 (ratio 1: a triple pole). ``adaptive``: the
#: adaptation gain gamma (kg s^2/m^2), the composite-error lambda (1/s), the rate observer's
#: bandwidth (rad/s) and the law's double pole omega (b1 = 2 omega, b2 = omega^2). ``dob``: the
#: observer's bandwidth omega_o and the law's omega (rad/s). The ranges bracket the stable
#: settings found by hand (beyond them the voltage saturates hundreds of times per episode).
SEARCH_SPACES: dict[str, SearchSpace] = {
    "integral": SearchSpace({"omega": (5.0, 60.0), "integral_ratio": (0.1, 3.0)},
                            _integral_kwargs),
    "adaptive": SearchSpace({"gamma": (20.0, 2000.0), "lam": (5.0, 60.0),
                             "rate_observer_omega": (3.0, 40.0), "omega": (12.0, 45.0)},
                            _identity),
    "dob": SearchSpace({"omega_o": (5.0, 80.0), "omega": (12.0, 45.0)}, _identity),
}


def tuning_episodes() -> list[tuple[str, EpisodeSpec]]:
    """The (condition, spec) pairs of the objective: :data:`TUNING_EPISODES` of the training
    set."""
    return [(c, s) for c, n in TUNING_EPISODES.items() for s in episodes(c, n, split="train")]


def _space(name: str) -> SearchSpace:
    if name not in SEARCH_SPACES:
        raise ParameterError(f"no search space for controller {name!r}; tuned controllers: "
                             f"{sorted(SEARCH_SPACES)}")
    return SEARCH_SPACES[name]


def candidates(name: str, n: int, seed: int = 0) -> list[dict[str, float]]:
    """``n`` log-uniform draws of the space of controller ``name``."""
    rng = np.random.default_rng([seed, len(name)] + [ord(ch) for ch in name])
    ranges = _space(name).ranges
    return [{k: float(math.exp(rng.uniform(math.log(lo), math.log(hi))))
             for k, (lo, hi) in ranges.items()} for _ in range(n)]


def perturb(name: str, best: dict[str, float], n: int, seed: int = 0) -> list[dict[str, float]]:
    """``n`` multiplicative perturbations of ``best`` (factor exp(N(0, 0.25^2)) per variable,
    clipped to the space)."""
    rng = np.random.default_rng([seed, 1] + [ord(ch) for ch in name])
    ranges = _space(name).ranges
    return [{k: float(np.clip(best[k] * math.exp(rng.normal(0.0, 0.25)), *ranges[k]))
             for k in ranges} for _ in range(n)]


def evaluate_candidate(name: str, kwargs: dict[str, Any],
                       specs: Sequence[tuple[str, EpisodeSpec]],
                       control_dt: float = TUNING_CONTROL_DT) -> dict[str, Any]:
    """Score one gain set on the given episodes.

    Returns:
        ``objective_mm`` (mean RMS error of E, a failure counting :data:`FAILURE_SCORE_MM`),
        ``failures`` and ``per_condition_mm`` (the mean per condition).
    """
    ctrl = make_controller(name, control_dt=control_dt, tuned=False, **kwargs)
    per: dict[str, list[float]] = {}
    failures = 0
    for cond, spec in specs:
        s = run_spec(spec, ctrl, control_dt=control_dt, backend="compiled")[1]
        bad = s["failed"] or not math.isfinite(s["rms_mm"])
        failures += bad
        per.setdefault(cond, []).append(FAILURE_SCORE_MM if bad else s["rms_mm"])
    values = [v for vs in per.values() for v in vs]
    return {"objective_mm": float(np.mean(values)), "failures": int(failures),
            "per_condition_mm": {c: float(np.mean(v)) for c, v in per.items()}}
