"""The packaging task of the tripod as a gymnasium environment (``tripod/Packaging-v0``).

The env wraps :class:`tripod.sim.Plant` (the full constrained model with the actuators) and the
paper's packaging move (7); see :class:`PackagingEnv` for the spaces, rewards and arguments. Its
``step`` is laid out as gymnasium's v5 MuJoCo envs: simulate, then the observation
(:meth:`PackagingEnv._get_obs`), the reward terms (:meth:`PackagingEnv._get_rew`) and the
termination (:meth:`PackagingEnv._termination`). The 3-D view is
:class:`tripod.viz.renderer.TripodRenderer`. Its parts, re-exported here:
:mod:`envs.packaging_terms`, the array functions :func:`observations` and :func:`reward_terms` of
the vector envs and their scalar twins of the single env, equal to the last bit
(``tests/envs/test_packaging.py`` holds the two equal; change them together);
:mod:`envs.packaging_command`, the command of an action; :mod:`envs.packaging_episode`, the
conditions of an episode.
"""

from __future__ import annotations

import inspect
import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from envs.packaging_command import _ACTION_TOL, V0_HOLD, PackagingCommand  # noqa: F401 (re-exported)
from envs.packaging_episode import EpisodeOptions, draw_episode
from envs.packaging_terms import (
    _OBS_BOUND,
    OBSERVATION_NAMES,
    OBSERVATION_SCALES,
    _reference,
    _step_table,
    observations,
    reward_terms,  # noqa: F401 (re-exported)
    scalar_observation,
    scalar_reward_terms,
)
from tripod.exceptions import TripodError
from tripod.parameters import Parameters
from tripod.sim import BACKENDS, Plant
from tripod.trajectories import PackagingParabola
from tripod.viz.renderer import TripodRenderer

__all__ = [
    "PackagingEnv",
    "EpisodeOptions",
    "ACTION_MODES",
    "OBSERVATION_NAMES",
    "OBSERVATION_SCALES",
    "DEFAULT_MAX_EPISODE_STEPS",
    "signature_defaults",
]

#: Action modes of :class:`PackagingEnv`.
ACTION_MODES = ("voltage", "residual")
#: Steps of the default episode: tau = 3.2 s at control_dt = 10 ms.
DEFAULT_MAX_EPISODE_STEPS = 320

# Errors of the controller or the plant that end an episode (termination) instead of raising.
_STEP_ERRORS = (TripodError, FloatingPointError, np.linalg.LinAlgError)


def signature_defaults(func, skip: tuple[str, ...] = ()) -> dict[str, Any]:
    """The keyword arguments of ``func`` that have defaults, with them (tuples as lists, as YAML
    writes them), but those in ``skip``."""
    out: dict[str, Any] = {}
    for k, p in inspect.signature(func).parameters.items():
        if p.default is not inspect.Parameter.empty and k not in skip:
            out[k] = list(p.default) if isinstance(p.default, tuple) else p.default
    return out


class PackagingEnv(PackagingCommand, gym.Env):
    r"""
    ## Description
    The tripod parallel manipulator carries a payload from the container to the conveyor along the
    paper's parabola (7) in the vertical plane y = y0, in tau = 3.2 s, with the gripper keeping its
    world orientation. The plant is :class:`tripod.sim.Plant`: the **full** constrained model
    (16 coordinates, 10 constraints) driven through the LA36 actuator characteristic (21) with the
    24 V limit, stroke end-stops, servo loops on the gripper and potentiometer noise. The agent
    sees only what the paper's controller sees: the measured leg lengths and rates, and the
    programmed motion. The goal is to keep the gripper's point E on the programmed path, in
    particular when the payload mass and the friction differ from the values the compensating
    controller assumes (2 kg, 100 N s/m).

    One `step` is one control period `control_dt` (10 ms by default): the voltages are held for
    `round(control_dt / physics_dt)` plant steps of `physics_dt` (1 ms, RK4).

    ## Action Space
    The action space is a `Box(-1, 1, (3,), float32)`, one entry per actuator (legs 1, 2, 3 at the
    base points A, B, C). It is scaled inside:

    | Num | `action_mode="voltage"`        | `action_mode="residual"`                             | Unit |
    |-----|--------------------------------|------------------------------------------------------|------|
    | 0   | u_1 = 24 a_0                   | u_1 = u_1^comp + `residual_scale` a_0                 | V    |
    | 1   | u_2 = 24 a_1                   | u_2 = u_2^comp + `residual_scale` a_1                 | V    |
    | 2   | u_3 = 24 a_2                   | u_3 = u_3^comp + `residual_scale` a_2                 | V    |

    u^comp is the compensating controller (19)-(21) (`tripod.control.CompensatingController`,
    reduced model, nominal 2 kg payload, built for the env's `control_dt`) evaluated at the same
    instant on the same readings; a zero residual action is exactly that controller (the env
    reproduces `tripod.benchmarking.run_spec` with it, tested). The sum is clipped to +-u_max =
    24 V (the drivers' supply, as the plant does). An action with NaN or an entry outside [-1, 1]
    is refused (`NonFiniteInputError`, `ValueError`), never clamped. The gripper is always held
    by its servo loop at psi = -gamma, alpha = beta = 0 (servo targets: the compensating
    controller's in residual mode, the programmed angles with the servo's rate lead in voltage
    mode).

    ## Observation Space
    The observation is a `Box(-10, 10, (19,), float32)`; each entry is a physical quantity divided
    by the stated scale, then clipped to +-10. l_pr(t) are the programmed leg lengths (inverse
    kinematics of the path of M), l_meas and dl_meas the potentiometer readings.

    | Num   | Observation                                         | Scale       | Unit of the quantity |
    |-------|-----------------------------------------------------|-------------|----------------------|
    | 0-2   | length error l_pr - l_meas, legs 1-3                | 0.005       | m                    |
    | 3-5   | rate error dl_pr - dl_meas, legs 1-3                | 0.02        | m/s                  |
    | 6-8   | programmed length l_pr - (l0 + stroke/2)            | 0.175       | m                    |
    | 9-11  | programmed rate dl_pr                               | 0.16        | m/s                  |
    | 12-14 | programmed acceleration ddl_pr                      | 0.5         | m/s^2                |
    | 15    | phase 2 min(t / tau, 1) - 1 (-1 start, +1 end)      | 1           | -                    |
    | 16-18 | previous action (0 after reset)                     | 1           | -                    |

    ## Rewards
    The reward is ***reward*** *=* *tracking + effort + smoothness + termination*, each term
    returned in `info` (`reward_tracking`, ...), already multiplied by its weight:

    - *tracking*: $-w_{track} \|E - E_{pr}\| / 0.01$ m, the position error of E (m) after the
      step, in cm;
    - *effort*: $-w_{effort} \overline{(u / u_{max})^2}$, mean over the three applied voltages;
    - *smoothness*: $-w_{smooth} \overline{(a_t - a_{t-1})^2}$, mean over the three action
      entries (a_{-1} = 0);
    - *termination*: on the step that terminates, $-$(`termination_penalty` $+ w_{track}$
      (`max_tracking_error` / 0.01) $n_{left}$), with $n_{left}$ the steps left until tau: the
      penalty plus the largest tracking cost of the rest of the move, so that ending an episode
      early never pays; 0 otherwise.

    ## Starting State
    At rest at the start of the move (M at (34.7, 69.6, 868) mm), every coordinate consistent with
    the constraints. The state is deterministic; the randomness is in the physical conditions
    (payload, friction, noise, see `Arguments`) and the sensor noise.

    ## Episode End
    ### Termination
    With the termination reward, when (a) the plant reports an event (a rod hits a stroke
    end-stop, a servo leaves its range, the loop residual exceeds 1 mm, a singular or non-finite
    state), (b) the position error of E exceeds `max_tracking_error` (50 mm), or (c) the state
    becomes non-finite or the plant or the compensating controller raises. The reason is in
    `info["termination"]` (``None`` otherwise); `info` also has `tracking_error` (m), `voltages`
    (V) and `t` (s).

    ### Truncation
    Only by the time limit: `max_episode_steps` = 320 at registration (3.2 s at 10 ms). Stepping
    past tau holds the end point as the reference.

    ## Arguments
    Passed to `gymnasium.make("tripod/Packaging-v0", ...)` or to the constructor:

    | Parameter             | Type            | Default      | Description                              |
    |-----------------------|-----------------|--------------|------------------------------------------|
    | `action_mode`         | **str**         | `"residual"` | `"voltage"` or `"residual"`              |
    | `control_dt`          | **float**       | `0.01`       | control period, s                        |
    | `physics_dt`          | **float**       | `0.001`      | plant step, s                            |
    | `residual_scale`      | **float**       | `1.0`        | voltage of a full residual action, V     |
    | `tracking_weight`     | **float**       | `1.0`        | weight of the tracking term              |
    | `effort_weight`       | **float**       | `0.1`        | weight of the effort term                |
    | `smoothness_weight`   | **float**       | `0.1`        | weight of the smoothness term            |
    | `termination_penalty` | **float**       | `100.0`      | reward subtracted on termination         |
    | `max_tracking_error`  | **float**       | `0.05`       | error of E that terminates, m            |
    | `randomize_payload`   | **bool**        | `False`      | draw m_w from `payload_range` per reset  |
    | `payload_range`       | **tuple**       | `(0.0, 5.0)` | payload range, kg (see below)            |
    | `randomize_friction`  | **bool**        | `False`      | draw the xi factor from `friction_range` |
    | `friction_range`      | **tuple**       | `(0.5, 1.5)` | factor on xi = 100 N s/m (see below)     |
    | `sensor_noise_std`    | **float**       | `0.0`        | potentiometer noise std, m               |
    | `render_mode`         | **str \| None** | `None`       | `"rgb_array"` or `"human"`               |
    | `width`               | **int**         | `480`        | frame width, px                          |
    | `height`              | **int**         | `480`        | frame height, px                         |
    | `plant_backend`       | **str**         | `"auto"`     | `Plant` backend: auto, compiled, python  |

    Without randomisation the payload is 2 kg and the friction nominal. Every random draw comes
    from `self.np_random` (seeded by `reset(seed=...)`). `reset(options=...)` fixes the episode:
    `options={"episode": spec}` with a `tripod.benchmarking.EpisodeSpec` (or an
    :class:`EpisodeOptions`), or the keys `payload_mass`, `friction_scale`, `noise_std`,
    `noise_seed` directly; given values override the randomisation for that episode. The default
    ranges are those of the benchmark conditions, `docs/conventions.md` section 6.

    ## Version History
    * v0: Initial version (full plant, voltage and residual modes, randomisation of
      `docs/conventions.md` section 6). Since tripod 0.2 the plant runs on the compiled backend
      by default (`plant_backend`): the same physics, equal to the Python plant to round-off
      (`docs/compiled_plant.md`); spaces, rewards and dynamics are unchanged.
    """

    metadata: dict[str, Any] = {"render_modes": ["human", "rgb_array"], "render_fps": 25}

    def __init__(
        self,
        action_mode: str = "residual",
        control_dt: float = 0.01,
        physics_dt: float = 0.001,
        residual_scale: float = 1.0,
        tracking_weight: float = 1.0,
        effort_weight: float = 0.1,
        smoothness_weight: float = 0.1,
        termination_penalty: float = 100.0,
        max_tracking_error: float = 0.05,
        randomize_payload: bool = False,
        payload_range: tuple[float, float] = (0.0, 5.0),
        randomize_friction: bool = False,
        friction_range: tuple[float, float] = (0.5, 1.5),
        sensor_noise_std: float = 0.0,
        render_mode: str | None = None,
        width: int = 480,
        height: int = 480,
        plant_backend: str = "auto",
    ) -> None:
        if plant_backend not in BACKENDS:
            raise ValueError(f"plant_backend must be one of {BACKENDS}, got {plant_backend!r}")
        self.plant_backend = plant_backend
        if action_mode not in ACTION_MODES:
            raise ValueError(f"action_mode must be one of {ACTION_MODES}, got {action_mode!r}")
        n_sub = control_dt / physics_dt
        if not (physics_dt > 0 and control_dt > 0 and abs(n_sub - round(n_sub)) < 1e-9
                and round(n_sub) >= 1):
            raise ValueError(f"control_dt = {control_dt} s must be a positive multiple of "
                             f"physics_dt = {physics_dt} s")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of {self.metadata['render_modes']}")
        for name, (lo, hi) in (("payload_range", payload_range), ("friction_range", friction_range)):
            if not lo <= hi:
                raise ValueError(f"{name} must be (low, high) with low <= high, got {(lo, hi)}")
        self.action_mode = action_mode
        self.control_dt = float(control_dt)
        self.physics_dt = float(physics_dt)
        self.n_substeps = int(round(n_sub))
        self.residual_scale = float(residual_scale)
        self.tracking_weight = float(tracking_weight)
        self.effort_weight = float(effort_weight)
        self.smoothness_weight = float(smoothness_weight)
        self.termination_penalty = float(termination_penalty)
        self.max_tracking_error = float(max_tracking_error)
        self.randomize_payload = bool(randomize_payload)
        self.payload_range = (float(payload_range[0]), float(payload_range[1]))
        self.randomize_friction = bool(randomize_friction)
        self.friction_range = (float(friction_range[0]), float(friction_range[1]))
        self.sensor_noise_std = float(sensor_noise_std)
        self.render_mode = render_mode
        self.width, self.height = int(width), int(height)

        self.params = Parameters()
        self.trajectory = PackagingParabola.from_params(self.params)
        self.tau = self.trajectory.duration
        self.u_max = self.params.u_max
        self._ref = _reference(self.params, self.trajectory, self.control_dt)
        self._n_steps = self._ref["l"].shape[0] - 1
        self._l_mid = self.params.l0 + 0.5 * self.params.stroke
        self._steps = _step_table(self._ref, self._l_mid)
        self._servo_rows = list(self._ref["servo"])   # servo_targets(k): row views, by k

        self.action_space = spaces.Box(-1.0, 1.0, shape=(3,), dtype=np.float32)
        self.observation_space = spaces.Box(-_OBS_BOUND, _OBS_BOUND, shape=(len(OBSERVATION_NAMES),),
                                            dtype=np.float32)

        self.plant = None
        self.controller = None
        self._compiled_controller = None
        self.episode: EpisodeOptions | None = None
        self._k = 0
        self._prev_action = np.zeros(3)
        self._meas = (np.zeros(3), np.zeros(3))
        self._start_state = None
        self._renderer = None

    @classmethod
    def default_kwargs(cls) -> dict[str, Any]:
        """Every constructor argument but ``render_mode``, with its default: what a run record
        stores (``agents.train``) so that it stays exact when a default changes."""
        return signature_defaults(cls.__init__, skip=("render_mode",))

    # ------------------------------------------------------------------------------------------
    @property
    def t(self) -> float:
        """Time since the start of the episode, s."""
        return self._k * self.control_dt

    @property
    def measurement(self) -> tuple[np.ndarray, np.ndarray]:
        """The last potentiometer readings (l_meas (3,) m, dl_meas (3,) m/s)."""
        return self._meas

    def _draw_episode(self, options: dict[str, Any] | None) -> EpisodeOptions:
        """The conditions of the next episode (:func:`envs.packaging_episode.draw_episode`)."""
        return draw_episode(self, options)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Start a packaging move at rest; see the class docstring for ``options``.

        Returns:
            ``(observation, info)``; ``info["episode_options"]`` is the :class:`EpisodeOptions`.
        """
        super().reset(seed=seed)
        self.episode = ep = self._draw_episode(options)
        if self.plant is not None and self.plant.backend == "compiled":
            self.plant.set_condition(payload_mass=ep.payload_mass,
                                     friction_scale=ep.friction_scale,
                                     sensor_noise_std=ep.noise_std)
        else:
            self.plant = Plant(dt=self.physics_dt, sensor_noise_std=ep.noise_std,
                               payload_mass=ep.payload_mass, friction_scale=ep.friction_scale,
                               seed=ep.seed, backend=self.plant_backend)
        q0, v0 = self._initial_state()
        self.plant.reset(q0, v0, seed=ep.seed)
        if self.action_mode == "residual" and self.plant.backend == "python":
            self.compensating_controller().reset(self.trajectory)
        self._k = 0
        self._prev_action = np.zeros(3)
        self._meas = self.plant.measure()
        if self.render_mode == "human":
            self.render()
        return self._get_obs(), {"episode_options": ep}

    def _initial_state(self) -> tuple[np.ndarray, np.ndarray]:
        """The state at rest at the start of the move, computed once per plant robot (the
        plant's ``reset`` copies it)."""
        robot = self.plant.robot
        if self._start_state is None or self._start_state[0] is not robot:
            q, v, _ = robot.state_from_point(self.trajectory.start, np.zeros(3), np.zeros(3))
            self._start_state = (robot, q, v)
        return self._start_state[1], self._start_state[2]

    def _get_obs(self) -> np.ndarray:
        """The observation of the current step and readings: :func:`observations` for one env
        in scalar arithmetic (:func:`envs.packaging_terms.scalar_observation`, equal to it bit
        for bit; the programme's entries come from the step table)."""
        k = self._k
        return scalar_observation(self._steps[min(k, self._n_steps)], k, *self._meas,
                                  self._prev_action, self.control_dt, self.tau)

    def observation_at(self, k: int, l_meas: np.ndarray, dl_meas: np.ndarray,
                       prev_action: np.ndarray) -> np.ndarray:
        """The observation (19,) float32 at control step ``k`` for given readings.

        Args:
            k: Control step (time k * control_dt, s).
            l_meas: Measured leg lengths (3,), m.
            dl_meas: Measured rod speeds (3,), m/s.
            prev_action: The previous action (3,) in [-1, 1].
        """
        return observations(self._ref, np.array([k]), np.asarray(l_meas)[None],
                            np.asarray(dl_meas)[None], np.asarray(prev_action)[None],
                            self.control_dt, self.tau, self._l_mid)[0]

    def step(self, action):
        """Hold the commanded voltages for one control period.

        Returns:
            ``(observation, reward, terminated, truncated, info)``; ``truncated`` is always False
            (the time limit is the ``TimeLimit`` wrapper's).
        """
        if self.plant is None:
            raise RuntimeError("call reset() before step()")
        a = self._check_action(action)
        u, reason = self._do_simulation(a)
        self._k += 1
        err, reason = self._termination(reason)
        terminated = reason is not None
        reward, info = self._get_rew(a, u, err, terminated)
        self._prev_action = a
        info["tracking_error"], info["voltages"] = err, u   # after the reward_* keys
        info["t"], info["termination"] = self._k * self.control_dt, reason
        if self.render_mode == "human":
            self.render()
        return self._get_obs(), reward, terminated, False, info

    def _do_simulation(self, a: np.ndarray) -> tuple[np.ndarray, str | None]:
        """Command ``a`` on the current readings and hold it for ``n_substeps`` plant steps.

        Returns:
            The applied voltages (3,), V (0 when the controller failed), and the reason that ends
            the episode (a controller or plant error, a plant event) or ``None``.
        """
        try:
            u, servo = self._command(a, self._k, *self._meas)
        except _STEP_ERRORS as exc:
            return np.zeros(3), f"controller: {type(exc).__name__}: {exc}"
        try:
            event = self.plant.step_period(u, servo, self.n_substeps)  # u and targets held
            if event is not None:
                return u, f"event: {event.kind}"
        except _STEP_ERRORS as exc:
            return u, f"plant: {type(exc).__name__}: {exc}"
        return u, None

    def _termination(self, reason: str | None) -> tuple[float, str | None]:
        """After a step: read the sensors and measure the error of E, unless ``reason`` (from the
        simulation) already ends the episode.

        Returns:
            The position error of E, m (``inf`` when the episode ended before it was measured),
            and the termination reason (``None``: the episode goes on).
        """
        plant = self.plant
        # The compiled plant stops with a non_finite event instead of taking a non-finite state
        # (reason is not None then): its state after a step without an event is finite.
        if reason is None and plant.backend != "compiled" and not _all_finite(plant.q, plant.v):
            reason = "non-finite state"
        if reason is not None:
            return math.inf, reason
        self._meas = plant.measure()
        d = plant.point_E() - self._steps[min(self._k, self._n_steps)].E
        err = math.sqrt(d.dot(d))   # np.linalg.norm(d): the same dot product and square root
        if not math.isfinite(err):
            reason = "non-finite state"
        elif err > self.max_tracking_error:
            reason = f"tracking error {err * 1e3:.1f} mm > {self.max_tracking_error * 1e3:.1f} mm"
        return err, reason

    def _get_rew(self, a: np.ndarray, u: np.ndarray, err: float, terminated: bool
                 ) -> tuple[float, dict[str, float]]:
        """The reward of a step and its weighted terms (the ``reward_*`` keys of ``info``).

        Args:
            a: The action, (3,).
            u: The applied voltages, (3,) V.
            err: The position error of E after the step, m.
            terminated: Whether the step ends the episode.
        """
        track, effort, smooth, term = self._reward_terms(a, u, err, terminated)
        reward = track + effort + smooth + term
        return float(reward), {"reward_tracking": track, "reward_effort": effort,
                               "reward_smoothness": smooth, "reward_termination": term}

    def _reward_terms(self, a: np.ndarray, u: np.ndarray, err: float, terminated: bool
                      ) -> tuple[float, float, float, float]:
        """:func:`reward_terms` of this env's step in scalar arithmetic
        (:func:`envs.packaging_terms.scalar_reward_terms`, equal to it bit for bit): tracking,
        effort, smoothness, termination."""
        return scalar_reward_terms(self, a, self._prev_action, u, err, terminated, self._k)

    # --- rendering ----------------------------------------------------------------------------
    def render(self):
        """A frame of the 3-D view (``rgb_array``: (height, width, 3) uint8) or a window update."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        if self._renderer is None:
            self._renderer = TripodRenderer(self.params, self._ref["M"], self.width, self.height,
                                       human=self.render_mode == "human")
        q = None if self.plant is None else self.plant.q
        robot = None if self.plant is None else self.plant.robot
        frame = self._renderer.draw(robot, q, self.t)
        return frame if self.render_mode == "rgb_array" else None

    def close(self) -> None:
        """Close the render window, if any."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


def _all_finite(q: np.ndarray, v: np.ndarray) -> bool:
    """Whether every entry of the float vectors ``q`` and ``v`` is finite: a finite sum says
    so at once; otherwise each entry is looked at (the sum can overflow)."""
    if math.isfinite(sum(q.tolist()) + sum(v.tolist())):
        return True
    return bool(np.isfinite(q).all() and np.isfinite(v).all())
