"""The physical conditions of a ``tripod/Packaging-v0`` episode: :class:`EpisodeOptions` and
how ``reset(options=...)`` draws or fixes them (:func:`draw_episode`; the rules are in the
Arguments section of the docstring of :class:`envs.packaging.PackagingEnv`).

Re-exported by :mod:`envs.packaging` (``PackagingEnv._draw_episode`` is :func:`draw_episode` of
the env) and tested through it (``tests/envs/test_packaging.py``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from tripod.parameters import Parameters

__all__ = ["EpisodeConfig", "EpisodeOptions", "draw_episode"]


@dataclass(frozen=True)
class EpisodeOptions:
    """The physical conditions of one episode (what ``reset(options=...)`` can fix).

    Attributes:
        payload_mass: True payload mass m_w, kg (the compensating controller assumes 2 kg).
        friction_scale: Factor on the rod friction xi (1 = nominal).
        noise_std: Potentiometer noise standard deviation, m.
        seed: Seed of the plant's sensor noise (``None``: drawn from ``np_random``).
    """

    payload_mass: float
    friction_scale: float
    noise_std: float
    seed: int | None = None


class EpisodeConfig(Protocol):
    """What :func:`draw_episode` reads of its ``env`` (a :class:`envs.packaging.PackagingEnv`)."""

    np_random: np.random.Generator
    params: Parameters
    randomize_payload: bool
    payload_range: tuple[float, float]
    randomize_friction: bool
    friction_range: tuple[float, float]
    sensor_noise_std: float


def draw_episode(env: EpisodeConfig, options: dict[str, Any] | None) -> EpisodeOptions:
    """The :class:`EpisodeOptions` of the next episode of ``env``: drawn from ``env.np_random``
    (payload, friction when randomised; the noise seed always), then overridden by ``options``
    (an ``"episode"`` spec, or the keys ``payload_mass``, ``friction_scale``, ``noise_std``,
    ``noise_seed``).

    Raises:
        ValueError: An unknown key in ``options``.
    """
    rng = env.np_random
    m_w = (float(rng.uniform(*env.payload_range)) if env.randomize_payload
           else env.params.m_w)
    xi = (float(rng.uniform(*env.friction_range)) if env.randomize_friction else 1.0)
    noise_seed = int(rng.integers(0, 2**31 - 1))
    opts = dict(options or {})
    spec = opts.pop("episode", None)
    if spec is not None:
        m_w = float(spec.payload_mass)
        xi = float(spec.friction_scale)
        noise = float(spec.noise_std)
        if getattr(spec, "seed", None) is not None:
            noise_seed = int(spec.seed)
    else:
        noise = env.sensor_noise_std
    m_w = float(opts.pop("payload_mass", m_w))
    xi = float(opts.pop("friction_scale", xi))
    noise = float(opts.pop("noise_std", noise))
    noise_seed = int(opts.pop("noise_seed", noise_seed))
    if opts:
        raise ValueError(f"unknown reset option(s) {sorted(opts)}; valid: episode, payload_mass, "
                         "friction_scale, noise_std, noise_seed")
    return EpisodeOptions(m_w, xi, noise, noise_seed)
