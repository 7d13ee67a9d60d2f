"""Gymnasium wrappers of the tripod environments.

* :class:`FixedEpisodes` -- every reset replays the next of a fixed list of episodes
  (``tripod.benchmarking.EpisodeSpec``), cycling: the validation env of ``agents.train``'s
  evaluation callback, so that every evaluation of a run scores the same episodes.

Example:
    >>> import gymnasium as gym, envs
    >>> from envs.wrappers import FixedEpisodes
    >>> from tripod.benchmarking import episodes
    >>> env = FixedEpisodes(gym.make("tripod/Packaging-v0"), episodes("combined", 5, split="validation"))
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym

__all__ = ["FixedEpisodes"]


class FixedEpisodes(gym.Wrapper):
    """Reset the wrapped env on the specs of a fixed list, one after the other, cycling.

    Reset ``i`` (counted from 0, or from the last :meth:`rewind`) passes
    ``options={"episode": specs[i % len(specs)]}`` to the wrapped env's ``reset``
    (:class:`envs.packaging.PackagingEnv` replays the spec's payload, friction, noise and noise
    seed exactly). Other option keys given to ``reset`` are passed on; an ``"episode"`` key of
    the caller is refused, since it would break the cycle. The spec of the current episode is
    ``info["episode_spec"]`` of ``reset`` and :attr:`spec_index` its index.

    Args:
        env: An env whose ``reset`` accepts ``options={"episode": spec}``.
        specs: The episodes (``tripod.benchmarking.EpisodeSpec`` or any object the env accepts
            as ``"episode"``), at least one.

    Raises:
        ValueError: ``specs`` is empty.
    """

    def __init__(self, env: gym.Env, specs: Sequence[Any]):
        super().__init__(env)
        self.specs = list(specs)
        if not self.specs:
            raise ValueError("specs must hold at least one episode, got an empty list")
        self._next = 0
        #: Index in :attr:`specs` of the current episode (``None`` before the first reset).
        self.spec_index: int | None = None

    def rewind(self) -> None:
        """Make the next reset start the cycle again at ``specs[0]``."""
        self._next = 0

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Reset the wrapped env on the next spec of the cycle.

        Args:
            seed: Passed on (the spec fixes the episode; the seed only reseeds ``np_random``).
            options: Further reset options, passed on; must not contain ``"episode"``.

        Returns:
            ``(observation, info)`` of the wrapped env, ``info["episode_spec"]`` added.

        Raises:
            ValueError: ``options`` contains ``"episode"``.
        """
        opts = dict(options or {})
        if "episode" in opts:
            raise ValueError("FixedEpisodes chooses the episode; do not pass options['episode']")
        self.spec_index = self._next
        spec = self.specs[self._next]
        self._next = (self._next + 1) % len(self.specs)
        opts["episode"] = spec
        obs, info = self.env.reset(seed=seed, options=opts)
        return obs, {**info, "episode_spec": spec}
