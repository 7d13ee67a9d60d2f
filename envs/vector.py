"""``tripod/Packaging-v0`` as a gymnasium vector env: N episodes advanced in one compiled call.

:class:`PackagingVectorEnv` is N copies of :class:`envs.packaging.PackagingEnv` (the same spaces,
rewards, dynamics, randomisation and terminations; sub-env i seeded with ``seed + i`` draws what
``PackagingEnv`` seeded with ``seed + i`` draws) whose plants are one
:class:`tripod.sim.BatchPlant`, whose compensating controller (residual mode) is one
:class:`tripod.control.compensating_batch.BatchCompensatingController`, and whose observations,
rewards and terminations are numpy over the batch: no Python runs per sub-env and step. The
sensor noise of an episode is drawn at its reset, from the episode's seed, in the order the
single env's plant draws it.

Autoreset (gymnasium 1.x): ``autoreset_mode="next_step"`` (the default, gymnasium's) resets a
sub-env in the ``step`` after the one that ended its episode, ignoring that step's action and
returning the reset observation with reward 0; ``"same_step"`` resets it in the step that ended
it and returns the new episode's first observation, the last one in ``infos["final_obs"]`` (what
stable-baselines3 expects, :mod:`envs.sb3`). The time limit (``max_episode_steps``, 320 = tau)
truncates as gymnasium's ``TimeLimit`` does.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from envs.packaging import (
    _ACTION_TOL,
    DEFAULT_MAX_EPISODE_STEPS,
    V0_HOLD,
    PackagingEnv,
    observations,
    reward_terms,
    signature_defaults,
)
from tripod.control.compensating_batch import BatchCompensatingController
from tripod.exceptions import NonFiniteInputError, ParameterError
from tripod.model.compiled import reduced_layout
from tripod.model.robot import Tripod
from tripod.sim import BatchPlant, PlantRowFactory
from tripod.sim.events import EVENT_KINDS
from tripod.sim.plant import CONSTRAINT_EVENT_TOLERANCE, DEFAULT_BAUMGARTE, RATE_NOISE_WINDOW

__all__ = ["PackagingVectorEnv", "AUTORESET_MODES"]

#: Autoreset modes of :class:`PackagingVectorEnv`.
AUTORESET_MODES = {"next_step": AutoresetMode.NEXT_STEP, "same_step": AutoresetMode.SAME_STEP}


class PackagingVectorEnv(gym.vector.VectorEnv):
    """N packaging episodes on the compiled plant (see the module docstring).

    Args:
        num_envs: Number of sub-envs (>= 1).
        max_episode_steps: Steps after which an episode is truncated (320: the whole move).
        autoreset_mode: ``"next_step"`` or ``"same_step"``.
        threads: Threads of the compiled plant and controller (1 .. the processors).
        **env_kwargs: The arguments of :class:`envs.packaging.PackagingEnv` (``render_mode``
            and ``plant_backend`` excluded: the plant is compiled).

    Raises:
        ParameterError: bad sizes; the compiled extension is not available.
    """

    metadata: dict[str, Any] = {"autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int, *, max_episode_steps: int = DEFAULT_MAX_EPISODE_STEPS,
                 autoreset_mode: str = "next_step", threads: int = 1, **env_kwargs: Any):
        for bad in ("render_mode", "plant_backend"):
            if bad in env_kwargs:
                raise ParameterError(f"{bad} is not an argument of the vector env")
        if not (isinstance(num_envs, (int, np.integer)) and num_envs >= 1):
            raise ParameterError(f"num_envs must be an integer >= 1, got {num_envs!r}")
        if autoreset_mode not in AUTORESET_MODES:
            raise ParameterError(f"autoreset_mode must be one of {sorted(AUTORESET_MODES)}, "
                                 f"got {autoreset_mode!r}")
        self.cfg = cfg = self._make_config(**env_kwargs, plant_backend="compiled")
        self.num_envs = n = int(num_envs)
        self.max_episode_steps = int(max_episode_steps)
        self.autoreset_mode = AUTORESET_MODES[autoreset_mode]
        self.metadata = {"autoreset_mode": self.autoreset_mode}
        self.single_action_space = cfg.action_space
        self.single_observation_space = cfg.observation_space
        self.action_space = batch_space(cfg.action_space, n)
        self.observation_space = batch_space(cfg.observation_space, n)
        self._factory = PlantRowFactory(cfg.params, None, DEFAULT_BAUMGARTE,
                                        CONSTRAINT_EVENT_TOLERANCE)
        self.plant = BatchPlant(n, self._factory.rows([cfg.params.m_w] * n, [1.0] * n),
                                dt=cfg.physics_dt, threads=threads)
        self.controller = (BatchCompensatingController(cfg.trajectory, cfg.params,
                                                       control_dt=cfg.control_dt,
                                                       hold_compensation=V0_HOLD,
                                                       servo=self._factory.servo,
                                                       threads=threads)
                           if cfg.action_mode == "residual" else None)
        self.robot = Tripod("full", params=cfg.params)
        q0, v0, _ = self.robot.state_from_point(
            cfg.trajectory.start, np.zeros(3), np.zeros(3))  # the programmed start, at rest
        self._q0, self._v0 = q0, v0
        self._rod = np.array(reduced_layout().rods)  # the rods' coordinates, in both models
        self._rngs = [seeding.np_random(None)[0] for _ in range(n)]
        self.k = np.zeros(n, dtype=np.intp)
        self.prev_action = np.zeros((n, 3))
        self.l_meas, self.dl_meas = np.zeros((n, 3)), np.zeros((n, 3))
        self._noise = np.zeros((n, self.max_episode_steps + 2, 6))
        self._autoreset = np.zeros(n, dtype=bool)
        self.episodes: list[Any] = [None] * n

    @classmethod
    def default_kwargs(cls) -> dict[str, Any]:
        """Every argument but ``num_envs`` with its default, those of :class:`PackagingEnv` it
        passes on included (see :meth:`PackagingEnv.default_kwargs`)."""
        return {**signature_defaults(PackagingVectorEnv.__init__, skip=("num_envs",)),
                **signature_defaults(PackagingEnv.__init__, skip=("render_mode", "plant_backend"))}

    def _make_config(self, **env_kwargs: Any) -> PackagingEnv:
        """The single env whose arguments, spaces, tables and draws the vector env uses."""
        return PackagingEnv(**env_kwargs)

    # ---- reset ------------------------------------------------------------------------------
    def reset(self, *, seed: int | list[int | None] | None = None,
              options: dict[str, Any] | None = None):
        """Start every sub-env's episode; ``seed`` an int (sub-env i gets ``seed + i``) or one
        per sub-env; ``options`` as for :meth:`PackagingEnv.reset`, for every sub-env, or
        ``{"episodes": [spec, ...]}`` with one ``EpisodeSpec`` per sub-env.

        Returns:
            ``(observations (N, 19), infos)``; ``infos["episode_options"]`` holds the draws.
        """
        seeds = ([None if seed is None else seed + i for i in range(self.num_envs)]
                 if seed is None or isinstance(seed, (int, np.integer)) else list(seed))
        if len(seeds) != self.num_envs:
            raise ParameterError(f"seed must be an int or {self.num_envs} seeds, got {len(seeds)}")
        for i, s in enumerate(seeds):
            if s is not None:
                self._rngs[i] = seeding.np_random(int(s))[0]
        self._reset_envs(np.arange(self.num_envs), options)
        return self._obs(), {"episode_options": list(self.episodes)}

    def _reset_envs(self, idx: np.ndarray, options: dict[str, Any] | None = None) -> None:
        """New episodes for the sub-envs ``idx``: draws, plant rows and state, noise, counters."""
        if idx.size == 0:
            return
        opts = dict(options or {})
        specs = opts.pop("episodes", None)
        for j, i in enumerate(idx):
            one = opts if specs is None else {**opts, "episode": specs[j]}
            self.cfg.np_random = self._rngs[i]
            self.episodes[i] = ep = self.cfg._draw_episode(one)
            self._noise[i] = self._draw_noise(ep)
        eps = [self.episodes[i] for i in idx]
        self.plant.set_rows(idx, self._factory.rows([e.payload_mass for e in eps],
                                                    [e.friction_scale for e in eps]))
        self.plant.reset(idx, self._q0, self._v0)
        self.k[idx] = 0
        self.prev_action[idx] = 0.0
        self._measure(idx)

    def _draw_noise(self, ep) -> np.ndarray:
        """The potentiometer noise of an episode's measurements, (steps + 2, 6) m and m/s: the
        draws of :meth:`tripod.sim.Plant.measure` seeded with the episode's seed, in its order
        (3 length draws, then 3 rate draws, per measurement)."""
        out = np.zeros((self.max_episode_steps + 2, 6))
        if ep.noise_std > 0.0:
            z = np.random.default_rng(ep.seed).standard_normal(out.shape)
            out[:, :3] = ep.noise_std * z[:, :3]
            out[:, 3:] = math.sqrt(2.0) * ep.noise_std / RATE_NOISE_WINDOW * z[:, 3:]
        return out

    def _measure(self, idx: np.ndarray) -> None:
        noise = self._noise[idx, self.k[idx]]
        self.l_meas[idx] = self.plant.q[idx][:, self._rod] + noise[:, :3]
        self.dl_meas[idx] = self.plant.v[idx][:, self._rod] + noise[:, 3:]

    def _obs(self) -> np.ndarray:
        c = self.cfg
        return observations(c._ref, self.k, self.l_meas, self.dl_meas, self.prev_action,
                            c.control_dt, c.tau, c._l_mid)

    # ---- step -------------------------------------------------------------------------------
    def _check_actions(self, actions) -> np.ndarray:
        a = np.asarray(actions, dtype=float)
        if a.shape != (self.num_envs, 3):
            raise ValueError(f"actions must have shape ({self.num_envs}, 3), got {a.shape}")
        if not np.isfinite(a).all():
            i = int(np.argwhere(~np.isfinite(a))[0][0])
            raise NonFiniteInputError(f"the action of sub-env {i} contains NaN or infinity: "
                                      f"{a[i].tolist()}")
        if np.abs(a).max() > 1.0 + _ACTION_TOL:
            i = int(np.argmax(np.abs(a).max(axis=1)))
            raise ValueError(f"the action {a[i].tolist()} of sub-env {i} is outside the action "
                             "space [-1, 1]")
        return a

    def _command(self, a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Voltages (N, 3), servo targets (N, 3) and a mask of the sub-envs whose controller
        found no regular pose for its readings."""
        c = self.cfg
        if self.controller is None:
            i = np.minimum(self.k, c._ref["l"].shape[0] - 1)
            u, targets, bad = c.u_max * a, c._ref["servo"][i], np.zeros(self.num_envs, bool)
        else:
            base, targets, ok = self.controller(self.k, self.l_meas, self.dl_meas)
            u, bad = base + c.residual_scale * a, ~ok
            u[bad] = 0.0
        return np.clip(u, -c.u_max, c.u_max), targets, bad

    def step(self, actions):
        """One control period of every sub-env (see the module docstring for the autoreset).

        Returns:
            ``(observations (N, 19), rewards (N,), terminations (N,), truncations (N,), infos)``;
            ``infos`` holds arrays: ``tracking_error`` (m), ``voltages`` (N, 3) V, ``t`` (s),
            the four ``reward_*`` terms and ``termination`` (a reason string or ``None``).
        """
        a = self._check_actions(actions)
        restart = np.flatnonzero(self._autoreset)
        self._reset_envs(restart)
        live = ~self._autoreset
        e_before = self._e_l()
        u, targets, bad = self._command(a)
        reason = np.full(self.num_envs, None, dtype=object)
        reason[bad & live] = "controller: no regular pose for the readings"
        running = live & ~bad
        self._hold(u, targets, running, reason)
        self.k[live] += 1
        err = self._termination(live, reason)
        terminated = live & (reason != None)  # noqa: E711 -- elementwise on an object array
        terms = self._rewards(a, u, err, terminated)
        reward = np.where(live, sum(terms), 0.0)
        self._after_step(a, live, e_before)
        self.prev_action[live] = a[live]
        truncated = live & (self.k >= self.max_episode_steps)  # as gymnasium's TimeLimit
        done = terminated | truncated
        infos = {"tracking_error": err, "voltages": u, "t": self.k * self.cfg.control_dt,
                 "reward_tracking": terms[0], "reward_effort": terms[1],
                 "reward_smoothness": terms[2], "reward_termination": terms[3],
                 "termination": reason}
        obs = self._obs()
        if self.autoreset_mode == AutoresetMode.SAME_STEP and done.any():
            infos["final_obs"], infos["_final_obs"] = obs.copy(), done.copy()
            self._reset_envs(np.flatnonzero(done))
            obs = self._obs()
            self._autoreset[:] = False
        elif self.autoreset_mode == AutoresetMode.NEXT_STEP:
            self._autoreset = done
        return obs, reward, terminated, truncated, infos

    def _e_l(self) -> np.ndarray:
        """The length errors l_pr - l_meas (N, 3), m, of the current readings (unused here)."""
        return np.zeros((self.num_envs, 3))

    def _rewards(self, a: np.ndarray, u: np.ndarray, err: np.ndarray, terminated: np.ndarray):
        """The four reward terms (N,) of a step (:func:`envs.packaging.reward_terms`)."""
        return reward_terms(self.cfg, a, self.prev_action, u, err, terminated, self.k)

    def _after_step(self, a: np.ndarray, live: np.ndarray, e_before: np.ndarray) -> None:
        """Per-step bookkeeping of subclasses (the v1 history); nothing here."""

    def _hold(self, u: np.ndarray, targets: np.ndarray, running: np.ndarray,
              reason: np.ndarray) -> None:
        """Step the plants of the running sub-envs for one control period."""
        b = self.plant
        parked = ~running & (b.event == 0)
        b.event[parked] = -1  # not stepped by the compiled call
        b.step(u, targets, self.cfg.n_substeps, check_stopped=False)
        b.event[parked] = 0
        for i in np.flatnonzero(running & (b.event > 0)):
            reason[i] = f"event: {EVENT_KINDS[b.event[i] - 1]}"

    def _termination(self, live: np.ndarray, reason: np.ndarray) -> np.ndarray:
        """Read the sensors of the sub-envs still running; the error of E (N,) m (``inf`` where
        the step already ended the episode); mark non-finite states and large errors."""
        c = self.cfg
        ok = live & (reason == None)  # noqa: E711
        finite = np.isfinite(self.plant.q).all(axis=1) & np.isfinite(self.plant.v).all(axis=1)
        reason[ok & ~finite] = "non-finite state"
        ok &= finite
        err = np.full(self.num_envs, np.inf)
        idx = np.flatnonzero(ok)
        self._measure(idx)
        i = np.minimum(self.k[idx], c._ref["l"].shape[0] - 1)
        err[idx] = np.linalg.norm(self.plant.point_E(idx) - c._ref["E"][i], axis=1)
        for j in idx[err[idx] > c.max_tracking_error]:
            reason[j] = (f"tracking error {err[j] * 1e3:.1f} mm > "
                         f"{c.max_tracking_error * 1e3:.1f} mm")
        return err

    def close_extras(self, **kwargs: Any) -> None:
        """Nothing to release (no worker processes, no window)."""

