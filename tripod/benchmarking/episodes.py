"""The benchmark's episodes: conditions, the three disjoint episode sets, :class:`EpisodeSpec`.

Conditions (:data:`CONDITIONS`, ``docs/conventions.md`` section 6):

* ``"nominal"``: the plant has the nominal parameters (m_w = 2 kg), exact sensors;
* ``"payload"``: m_w ~ U[0, 5] kg (the controllers assume 2 kg; the payload inertia scales with
  the mass, :func:`tripod.sim.plant_parameters`);
* ``"friction"``: the rods' xi scaled by U[0.5, 1.5];
* ``"noise"``: potentiometer noise of 0.1 mm standard deviation on l_i (and the implied
  sqrt(2) 0.1 mm / 10 ms = 14 mm/s on dl_i/dt, :data:`tripod.sim.RATE_NOISE_WINDOW`);
* ``"combined"``: payload, friction and noise drawn together (``"all"``, its name in tripod
  0.1, is an alias that draws the same episodes).

Episode sets (:data:`SPLITS`, ``docs/benchmark_protocol.md``): ``"train"`` (what learned policies
and the tuning of classical gains may see), ``"validation"`` (model selection, early stopping)
and ``"test"`` (the tables), drawn from the seeds :data:`SEEDS`. The test seed is 0, the seed of
tripod 0.1's tables, so that its episodes are those of the earlier tables.
"""

from __future__ import annotations

import warnings
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from tripod.exceptions import ParameterError
from tripod.sim import Plant

__all__ = [
    "CONDITIONS",
    "STOCHASTIC_CONDITIONS",
    "ALL_CONDITIONS",
    "SPLITS",
    "SEEDS",
    "PAYLOAD_RANGE",
    "FRICTION_RANGE",
    "NOISE_STD",
    "NOMINAL_PAYLOAD",
    "EpisodeSpec",
    "episodes",
    "canonical_condition",
    "is_deterministic",
    "make_plant",
    "spec_dict",
]

#: The conditions of ``docs/conventions.md`` section 6, ``"combined"`` last.
CONDITIONS = ("nominal", "payload", "friction", "noise", "combined")
#: The conditions with a random draw per episode.
STOCHASTIC_CONDITIONS = CONDITIONS[1:]
#: :data:`CONDITIONS` (kept for tripod 0.1 code, which had ``"all"`` here).
ALL_CONDITIONS = CONDITIONS
#: The disjoint episode sets.
SPLITS = ("train", "validation", "test")
#: The benchmark seed of each episode set.
SEEDS = {"train": 101, "validation": 202, "test": 0}
#: Payload mass range of the ``"payload"`` condition, kg.
PAYLOAD_RANGE = (0.0, 5.0)
#: Friction-scale range of the ``"friction"`` condition.
FRICTION_RANGE = (0.5, 1.5)
#: Length-sensor noise of the ``"noise"`` condition, m.
NOISE_STD = 1e-4
#: The payload the controllers assume, kg (``docs/conventions.md`` section 2).
NOMINAL_PAYLOAD = 2.0

# The stream of each condition (the code of "combined" is that of tripod 0.1's "all").
_CONDITION_CODE = {"nominal": 0, "payload": 1, "friction": 2, "noise": 3, "combined": 4}
_ALIASES = {"all": "combined"}
_VARIES = {"nominal": (), "payload": ("payload",), "friction": ("friction",),
           "noise": ("noise",), "combined": ("payload", "friction", "noise")}


@dataclass(frozen=True)
class EpisodeSpec:
    """One benchmark episode: the plant's true parameters and its noise seed.

    Attributes:
        payload_mass: True payload m_w, kg.
        friction_scale: Factor on the rods' viscous friction xi.
        noise_std: Length-sensor noise, m (0: exact sensors).
        seed: Seed of the plant's noise generator.
    """

    payload_mass: float
    friction_scale: float
    noise_std: float
    seed: int


def canonical_condition(condition: str) -> str:
    """The name in :data:`CONDITIONS` of a condition (``"all"`` gives ``"combined"``, with a
    ``DeprecationWarning``).

    Raises:
        ParameterError: unknown condition.
    """
    if condition in _ALIASES:
        warnings.warn(f"condition {condition!r} is now called {_ALIASES[condition]!r}",
                      DeprecationWarning, stacklevel=3)
        return _ALIASES[condition]
    if condition not in _CONDITION_CODE:
        raise ParameterError(f"condition must be one of {CONDITIONS}, got {condition!r}")
    return condition


def is_deterministic(condition: str) -> bool:
    """Whether every episode of the condition is the same (``"nominal"``): reported as n = 1."""
    return not _VARIES[canonical_condition(condition)]


def episodes(condition: str, n: int, seed: int | None = None, *,
             split: str = "test") -> list[EpisodeSpec]:
    """The ``n`` episodes of a condition in one episode set, the same for every controller.

    Each episode takes three draws of ``numpy.random.default_rng([seed, code(condition)])`` --
    payload U[0, 5] kg, friction scale U[0.5, 1.5], noise seed -- and uses those the
    condition varies (the nominal values otherwise), so that the list for ``n`` is a prefix
    of the list for ``n + 1``.

    Args:
        condition: One of :data:`CONDITIONS` (or ``"all"``).
        n: Number of episodes, >= 0.
        seed: Benchmark seed; ``None`` (default) takes the seed of ``split``.
        split: The episode set, one of :data:`SPLITS` (ignored when ``seed`` is given).

    Raises:
        ParameterError: unknown condition or split, negative ``n``.
    """
    condition = canonical_condition(condition)
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
        raise ParameterError(f"n must be an integer >= 0, got {n!r}")
    if seed is None:
        if split not in SEEDS:
            raise ParameterError(f"split must be one of {SPLITS}, got {split!r}")
        seed = SEEDS[split]
    varies = _VARIES[condition]
    rng = np.random.default_rng([int(seed), _CONDITION_CODE[condition]])
    out = []
    for _ in range(int(n)):
        m = float(rng.uniform(*PAYLOAD_RANGE))
        f = float(rng.uniform(*FRICTION_RANGE))
        s = int(rng.integers(2**31 - 1))
        out.append(EpisodeSpec(
            payload_mass=m if "payload" in varies else NOMINAL_PAYLOAD,
            friction_scale=f if "friction" in varies else 1.0,
            noise_std=NOISE_STD if "noise" in varies else 0.0,
            seed=s))
    return out


def make_plant(spec: EpisodeSpec, **plant_kwargs: Any) -> Plant:
    """The plant of an episode (nominal ``Tripod("full")`` with the spec's mismatches)."""
    return Plant(payload_mass=spec.payload_mass, friction_scale=spec.friction_scale,
                 sensor_noise_std=spec.noise_std, seed=spec.seed, **plant_kwargs)


def spec_dict(spec: EpisodeSpec) -> dict[str, Any]:
    """An :class:`EpisodeSpec` as a plain dict (JSON)."""
    return asdict(spec)


