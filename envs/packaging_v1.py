"""``tripod/Packaging-v1``: the packaging task with the observations, rewards and base controllers
a learned residual needs (see :class:`PackagingV1VectorEnv` for the tables).

What changed from v0 and why (``docs/rl.md``):

* the observation gains the integral of the length errors, the last ``history`` length errors
  and actions, and the base controller's last voltages: a memoryless policy can then identify
  a payload or friction it is not told (v0's cannot);
* the effort term is charged on the policy's own action (v0 charged the total voltage, a
  constant the policy cannot change);
* the residual rides on a selectable base controller (``base``): the paper's law discretised
  with the programmed hold prediction (its gains independent of ``control_dt``), or one of the
  tuned classical laws -- integral action, adaptive payload, disturbance observer (the default:
  the best of them on the validation episodes of the tuning, ``docs/benchmark_protocol.md``);
* payload, friction and sensor noise are randomised by default, the noise including zero.

The env is vector-first: :class:`PackagingV1VectorEnv` runs N episodes on the compiled plant
(:class:`tripod.sim.BatchPlant`) with numpy over the batch; :class:`PackagingEnvV1`, the
registered single env, is that vector env with N = 1 (so the two cannot drift apart). Both need
the compiled extension (``tripod.model.compiled``).
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode

from envs.packaging import (
    _OBS_BOUND,
    OBSERVATION_NAMES,
    OBSERVATION_SCALES,
    PackagingEnv,
    signature_defaults,
)
from envs.vector import PackagingVectorEnv
from tripod.benchmarking.controllers import make_controller, tuned_gains
from tripod.control.batch import (
    BatchIntegralController,
    BatchPaperController,
    PythonBatchController,
)
from tripod.exceptions import ParameterError
from tripod.viz.renderer import TripodRenderer

__all__ = ["PackagingV1VectorEnv", "PackagingEnvV1", "BASES", "V0_DEFAULTS", "V1_OBSERVATION_NAMES",
           "v1_observation_names", "DEFAULT_HISTORY"]

#: Base controllers of the residual mode (the names of ``tripod.benchmarking.make_controller``
#: they reproduce: ``"paper"`` is ``"compensating-reduced"``).
BASES = ("paper", "integral", "adaptive", "dob")
#: Steps of error and action history in the default observation.
DEFAULT_HISTORY = 4
#: v0 arguments whose default v1 changes: every episode draws a payload and a friction scale.
V0_DEFAULTS = {"randomize_payload": True, "randomize_friction": True}
#: Scale of the integral of the length error in the observation, m s.
_Z_SCALE = 0.005
#: Steps after which the single env's inner vector env truncates (its noise buffer's length); the
#: registered time limit (320) is gymnasium's ``TimeLimit``.
_SINGLE_ENV_STEP_BOUND = 20_000
_V0_CORE = 16  # v0's entries 0-15 (errors, programme, phase), kept as they are


def v1_observation_names(history: int = DEFAULT_HISTORY) -> tuple[str, ...]:
    """The names of the v1 observation entries for a history length."""
    return (*OBSERVATION_NAMES[:_V0_CORE],
            *(f"z_l{i}" for i in (1, 2, 3)),
            *(f"u_base{i}" for i in (1, 2, 3)),
            *(f"e_l{i}_k-{j}" for j in range(1, history + 1) for i in (1, 2, 3)),
            *(f"action{i}_k-{j}" for j in range(1, history + 1) for i in (1, 2, 3)))


#: The observation entries at the default history.
V1_OBSERVATION_NAMES = v1_observation_names()


class _V1Config(PackagingEnv):
    """v0's config holder with v1's draws: the noise level is randomised, zero included."""

    def __init__(self, *, randomize_noise: bool, noise_range: tuple[float, float],
                 zero_noise_probability: float, **kwargs: Any):
        super().__init__(**kwargs)
        lo, hi = (float(x) for x in noise_range)
        if not (0.0 <= lo <= hi and math.isfinite(hi)):
            raise ParameterError(f"noise_range must be (low, high) with 0 <= low <= high, m, "
                                 f"got {noise_range!r}")
        if not (0.0 <= zero_noise_probability <= 1.0):
            raise ParameterError(f"zero_noise_probability must be in [0, 1], got "
                                 f"{zero_noise_probability!r}")
        self.randomize_noise = bool(randomize_noise)
        self.noise_range = (lo, hi)
        self.zero_noise_probability = float(zero_noise_probability)

    def _draw_episode(self, options):
        ep = super()._draw_episode(options)
        fixed = options and ("episode" in options or "noise_std" in options)
        if self.randomize_noise and not fixed:
            rng = self.np_random
            zero = rng.uniform() < self.zero_noise_probability
            noise = 0.0 if zero else float(rng.uniform(*self.noise_range))
            ep = type(ep)(ep.payload_mass, ep.friction_scale, noise, ep.seed)
        return ep


class PackagingV1VectorEnv(PackagingVectorEnv):
    r"""N packaging episodes of ``tripod/Packaging-v1`` on the compiled plant.

    ## Action Space
    `Box(-1, 1, (3,), float32)` per sub-env, as v0: in residual mode (default) u = u^base +
    `residual_scale` a (V), clipped to +-24 V; in voltage mode u = 24 a. A NaN or out-of-range
    action is refused.

    ## Observation Space
    `Box(-10, 10, (22 + 6 history,), float32)` (46 entries at the default `history` = 4); each
    entry a quantity divided by its scale, clipped to +-10:

    | Num              | Observation                                         | Scale   | Unit  |
    |------------------|-----------------------------------------------------|---------|-------|
    | 0-15             | v0's entries 0-15 (errors, programme, phase)        | as v0   |       |
    | 16-18            | integral of the length error since the start         | 0.005   | m s   |
    | 19-21            | the base controller's voltage of the last step       | 24      | V     |
    | 22 .. 22+3H-1    | length error l_pr - l_meas at steps k-1 .. k-H      | 0.005   | m     |
    | 22+3H .. 22+6H-1 | the policy's action at steps k-1 .. k-H             | 1       | -     |

    History entries before the start of the episode are 0.

    ## Rewards
    *tracking + effort + smoothness + termination*, as v0 except:

    - *tracking*: $-w_{track} \|E - E_{pr}\|$ / `tracking_scale` (1 mm; v0: 1 cm): the base
      controllers of v1 track to a few tenths of a millimetre, where a centimetre scale would
      leave the tracking term smaller than the effort of a useful residual;
    - *effort*: $-w_{effort} \overline{a^2}$, the mean square of the policy's own action (in
      residual mode the base's voltages are not the policy's to save; in voltage mode
      a = u / u_max, v0's term);
    - *termination*: $-$(`termination_penalty` $+ w_{track}$ (`max_tracking_error` /
      `tracking_scale`) $n_{left}$), v0's cost-to-go on v1's scale.

    ## Arguments
    v0's (:class:`envs.packaging.PackagingEnv`; `plant_backend` and `render_mode` excluded,
    the plant is compiled), with v1's defaults `randomize_payload=True`,
    `randomize_friction=True`, and:

    | Parameter                | Type      | Default          | Description                       |
    |--------------------------|-----------|------------------|-----------------------------------|
    | `base`                   | **str**   | `"dob"`          | paper, integral, adaptive, dob    |
    | `history`                | **int**   | `4`              | steps of error and action history |
    | `randomize_noise`        | **bool**  | `True`           | draw the noise level per episode  |
    | `noise_range`            | **tuple** | `(0.0, 1e-4)`    | noise std range, m                |
    | `zero_noise_probability` | **float** | `0.25`           | share of noise-free episodes      |
    | `tracking_scale`         | **float** | `0.001`          | error of a unit tracking cost, m  |

    `base="paper"` is the compensating law (19)-(21) with the reduced model, the paper's gains
    and the programmed hold prediction; `"integral"`, `"adaptive"` and `"dob"` are the
    benchmark's controllers of those names with the gains tuned on the training episodes
    (``tripod/benchmarking/tuned_gains.json``): the integral law compiled, the adaptive and
    disturbance-observer laws as one Python controller per sub-env (about 0.5 ms per sub-env
    and step). A zero residual reproduces `tripod.benchmarking.run_spec` with that controller
    (tested).
    `reset(options={"episode": spec})` fixes an episode (no draw), as in v0.

    ## Version History
    * v1: observation with integral, history and the base's voltage; effort on the policy's
      action; tracking cost per millimetre; base controller selectable, default the tuned
      disturbance observer; noise randomised including zero; payload and friction randomised
      by default; the paper's law with the programmed hold prediction (v0 keeps tripod 0.1's
      commanded one).
    * v0: :class:`envs.packaging.PackagingEnv`.

    Args:
        num_envs: Number of sub-envs (>= 1).
        max_episode_steps, autoreset_mode, threads: As for
            :class:`envs.vector.PackagingVectorEnv`.
        base, history, randomize_noise, noise_range, zero_noise_probability, tracking_scale:
            See the table.
        **env_kwargs: v0's arguments.

    Raises:
        ParameterError: bad sizes or arguments; the compiled extension is not available.
    """

    def __init__(self, num_envs: int, *, base: str = "dob", history: int = DEFAULT_HISTORY,
                 randomize_noise: bool = True, noise_range: tuple[float, float] = (0.0, 1e-4),
                 zero_noise_probability: float = 0.25, tracking_scale: float = 1e-3,
                 threads: int = 1, **env_kwargs: Any):
        if base not in BASES:
            raise ParameterError(f"base must be one of {BASES}, got {base!r}")
        if isinstance(history, bool) or not isinstance(history, int) or not 0 <= history <= 50:
            raise ParameterError(f"history must be an integer in 0 .. 50, got {history!r}")
        if not (isinstance(tracking_scale, (int, float)) and math.isfinite(tracking_scale)
                and tracking_scale > 0):
            raise ParameterError(f"tracking_scale must be a length > 0 m, got {tracking_scale!r}")
        self.tracking_scale = float(tracking_scale)
        for k, v in V0_DEFAULTS.items():
            env_kwargs.setdefault(k, v)
        self._v1 = {"randomize_noise": randomize_noise, "noise_range": noise_range,
                    "zero_noise_probability": zero_noise_probability}
        super().__init__(num_envs, threads=threads, **env_kwargs)
        self.base, self.history = base, history
        c, n = self.cfg, self.num_envs
        names = v1_observation_names(history)
        self.observation_names = names
        self.single_observation_space = spaces.Box(-_OBS_BOUND, _OBS_BOUND, shape=(len(names),),
                                                   dtype=np.float32)
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space, n)
        self._scale = np.concatenate([OBSERVATION_SCALES[:_V0_CORE], [_Z_SCALE] * 3,
                                      [c.u_max] * 3, [OBSERVATION_SCALES[0]] * (3 * history),
                                      [1.0] * (3 * history)])
        self.controller = None
        if c.action_mode == "residual":
            kw = dict(control_dt=c.control_dt, servo=self._factory.servo, threads=threads)
            if base == "paper":
                self.controller = BatchPaperController(n, c.trajectory, c.params, **kw)
            elif base == "integral":
                self.controller = BatchIntegralController(n, c.trajectory, c.params, **kw,
                                                          **tuned_gains("integral"))
            else:
                self.controller = PythonBatchController(
                    n, c.trajectory,
                    lambda: make_controller(base, c.params, control_dt=c.control_dt))
        self.z = np.zeros((n, 3))
        self.u_base = np.zeros((n, 3))
        self.u_commanded = np.zeros((n, 3))  # base + residual before the drivers clip it, V
        self.e_hist = np.zeros((n, history, 3))
        self.a_hist = np.zeros((n, history, 3))

    @classmethod
    def default_kwargs(cls) -> dict[str, Any]:
        """Every argument but ``num_envs`` with its default, v0's included with v1's defaults
        (:data:`V0_DEFAULTS`)."""
        return {**super().default_kwargs(),
                **signature_defaults(PackagingV1VectorEnv.__init__, skip=("num_envs",)),
                **V0_DEFAULTS}

    def _make_config(self, **env_kwargs: Any) -> PackagingEnv:
        return _V1Config(**self._v1, **env_kwargs)

    # ---- reset / observation ----------------------------------------------------------------
    def _reset_envs(self, idx: np.ndarray, options: dict[str, Any] | None = None) -> None:
        super()._reset_envs(idx, options)
        if idx.size == 0 or not hasattr(self, "z"):
            return
        self.z[idx] = 0.0
        self.u_base[idx] = 0.0
        self.e_hist[idx] = 0.0
        self.a_hist[idx] = 0.0
        if self.controller is not None:
            self.controller.reset(idx)

    def _e_l(self) -> np.ndarray:
        c = self.cfg
        return c._ref["l"][np.minimum(self.k, c._ref["l"].shape[0] - 1)] - self.l_meas

    def _obs(self) -> np.ndarray:
        core = super()._obs()[:, :_V0_CORE].astype(float) * OBSERVATION_SCALES[:_V0_CORE]
        n = self.num_envs
        raw = np.concatenate([core, self.z, self.u_base, self.e_hist.reshape(n, -1),
                              self.a_hist.reshape(n, -1)], axis=1)
        obs = raw / self._scale
        np.clip(obs, -_OBS_BOUND, _OBS_BOUND, out=obs)
        np.nan_to_num(obs, copy=False, nan=_OBS_BOUND)
        return obs.astype(np.float32)

    # ---- step -------------------------------------------------------------------------------
    def _command(self, a: np.ndarray):
        c = self.cfg
        live = ~self._autoreset
        if self.controller is None:
            return super()._command(a)
        base, targets, ok = self.controller(self.k, self.l_meas, self.dl_meas, active=live)
        bad = ~ok
        u = base + c.residual_scale * a
        u[bad] = 0.0
        self.u_commanded = np.where(bad[:, None], 0.0, u)
        self.u_base[live] = np.where(bad[live, None], 0.0, base[live])
        return np.clip(u, -c.u_max, c.u_max), targets, bad

    def _rewards(self, a, u, err, terminated):
        c, scale = self.cfg, self.tracking_scale
        _, _, smooth, _ = super()._rewards(a, u, err, terminated)
        track = -c.tracking_weight * (np.minimum(err, c.max_tracking_error) / scale)
        effort = -c.effort_weight * np.mean(a * a, axis=1)
        steps_left = np.maximum(0, c._n_steps - self.k)
        term = np.where(terminated, -(c.termination_penalty + c.tracking_weight
                                      * (c.max_tracking_error / scale) * steps_left), 0.0)
        return track, effort, smooth, term

    def _after_step(self, a: np.ndarray, live: np.ndarray, e_before: np.ndarray) -> None:
        """History and integral of the sub-envs that stepped (before any autoreset)."""
        h = self.history
        if h:
            self.e_hist[live] = np.roll(self.e_hist[live], 1, axis=1)
            self.e_hist[live, 0] = e_before[live]
            self.a_hist[live] = np.roll(self.a_hist[live], 1, axis=1)
            self.a_hist[live, 0] = a[live]
        e_now = self._e_l()
        self.z[live] += self.cfg.control_dt * np.where(np.isfinite(e_now[live]), e_now[live], 0.0)


class PackagingEnvV1(gym.Env):
    """``tripod/Packaging-v1`` as a single env: :class:`PackagingV1VectorEnv` with one sub-env
    (spaces, rewards, arguments and version history there). ``render_mode`` ``"rgb_array"`` or
    ``"human"`` draws :class:`tripod.viz.renderer.TripodRenderer`; the time limit is
    gymnasium's ``TimeLimit`` (320 steps at registration); the inner env truncates after 20 000
    steps whatever the limit."""

    metadata: dict[str, Any] = {"render_modes": ["human", "rgb_array"], "render_fps": 25}

    def __init__(self, render_mode: str | None = None, width: int = 480, height: int = 480,
                 **kwargs: Any):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of {self.metadata['render_modes']}")
        self.venv = PackagingV1VectorEnv(1, max_episode_steps=_SINGLE_ENV_STEP_BOUND,
                                         autoreset_mode="next_step", **kwargs)
        self.venv.autoreset_mode = AutoresetMode.DISABLED
        self.observation_space = self.venv.single_observation_space
        self.action_space = self.venv.single_action_space
        self.render_mode, self.width, self.height = render_mode, int(width), int(height)
        self._renderer = None
        self._done = True

    @classmethod
    def default_kwargs(cls) -> dict[str, Any]:
        """Every argument but ``render_mode`` with its default: ``width``, ``height`` and those
        of :class:`PackagingV1VectorEnv` but the two this env fixes (``max_episode_steps``,
        ``autoreset_mode``)."""
        vector = PackagingV1VectorEnv.default_kwargs()
        for k in ("max_episode_steps", "autoreset_mode"):
            del vector[k]
        return {**signature_defaults(cls.__init__, skip=("render_mode",)), **vector}

    @property
    def unwrapped_vector(self) -> PackagingV1VectorEnv:
        """The one-sub-env vector env underneath."""
        return self.venv

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Start a move; ``options`` as for v0 (``{"episode": spec}``, or the single keys).

        Returns:
            ``(observation, info)`` with ``info["episode_options"]``.
        """
        super().reset(seed=seed)
        opts = None if options is None else {k: v for k, v in options.items()}
        if opts and "episode" in opts:
            opts = {**opts, "episodes": [opts.pop("episode")]}
        obs, info = self.venv.reset(seed=seed, options=opts)
        self._done = False
        if self.render_mode == "human":
            self.render()
        return obs[0], {"episode_options": info["episode_options"][0]}

    def step(self, action):
        """One control period. After the episode ends, call :meth:`reset`."""
        if self._done:
            raise RuntimeError("call reset() before step() (the episode has ended)")
        a = np.asarray(action, dtype=float).reshape(1, -1)
        obs, reward, terminated, truncated, infos = self.venv.step(a)
        self._done = bool(terminated[0] or truncated[0])
        info = {k: (v[0] if isinstance(v, np.ndarray) and v.shape[:1] == (1,) else v)
                for k, v in infos.items() if not k.startswith("_")}
        if self.render_mode == "human":
            self.render()
        return obs[0], float(reward[0]), bool(terminated[0]), bool(truncated[0]), info

    def render(self):
        """A frame (``rgb_array``) or a window update (``human``)."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        c = self.venv.cfg
        if self._renderer is None:
            self._renderer = TripodRenderer(c.params, c._ref["M"], self.width, self.height,
                                            human=self.render_mode == "human")
        frame = self._renderer.draw(self.venv.robot, self.venv.plant.q[0],
                                    float(self.venv.k[0]) * c.control_dt)
        return frame if self.render_mode == "rgb_array" else None

    def close(self) -> None:
        """Close the render window, if any."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
