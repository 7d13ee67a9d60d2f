"""The packaging env: registration, checkers, documented defaults, determinism, soak, rendering,
and a bitwise replay of recorded rollouts.

The random-action soak runs 10^5 steps (about 200 s on one core of the development machine).

``data/packaging_v0_rollouts.json`` holds two seeded random-action rollouts recorded with
:func:`record_rollouts` at the commit before the package restructure (39a67cd); to re-record
(only for an intended change of the env, then say so in the CHANGELOG)::

    PYTHONPATH=.:tests/envs .venv/bin/python -c \
        "import test_packaging as t; t.record_rollouts(t.ROLLOUTS_PATH)"
"""

from __future__ import annotations

import ast
import inspect
import json
import math
import re
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import envs
from envs.packaging import (
    OBSERVATION_NAMES,
    OBSERVATION_SCALES,
    V0_HOLD,
    PackagingEnv,
    observations,
    reward_terms,
)
from tripod.benchmarking import episodes, run_spec
from tripod.control import CompensatingController
from tripod.exceptions import NonFiniteInputError
from tripod.model import kinematics as kin

#: The recorded rollouts (see the module docstring).
ROLLOUTS_PATH = Path(__file__).resolve().parent / "data" / "packaging_v0_rollouts.json"
#: The recorded cases: env arguments, seed (of reset and of the action space), step budget. The
#: voltage case ends by the tracking bound (termination reward included).
ROLLOUT_CASES = {
    "residual_randomised": {"kwargs": {"action_mode": "residual", "randomize_payload": True,
                                       "randomize_friction": True, "sensor_noise_std": 1e-4},
                            "seed": 7, "steps": 60},
    "voltage": {"kwargs": {"action_mode": "voltage"}, "seed": 3, "steps": 320},
}


def _rollout(env, n, seed, options=None, action_seed=None):
    obs, _ = env.reset(seed=seed, options=options)
    env.action_space.seed(seed if action_seed is None else action_seed)
    out = [obs]
    rewards = []
    for _ in range(n):
        obs, r, term, trunc, _ = env.step(env.action_space.sample())
        out.append(obs)
        rewards.append(r)
        if term or trunc:
            break
    return np.array(out), np.array(rewards)


def test_registered_with_time_limit():
    """The id is registered on `import envs` with max_episode_steps = 320 = tau / control_dt."""
    spec = gym.spec("tripod/Packaging-v0")
    assert spec.max_episode_steps == envs.DEFAULT_MAX_EPISODE_STEPS == 320
    env = gym.make("tripod/Packaging-v0")
    assert env.spec.max_episode_steps == 320
    # the default episode covers the move: 320 steps of 10 ms = tau
    assert env.unwrapped.tau == pytest.approx(320 * env.unwrapped.control_dt)
    env.close()


def test_documented_defaults_match_signature():
    """The docstring's argument table lists exactly the constructor's defaults, and the v5-style
    sections are all there."""
    doc = PackagingEnv.__doc__
    section = doc.split("## Arguments", 1)[1].split("## Version History", 1)[0]
    rows = re.findall(r"^\s*\|\s*`(\w+)`\s*\|(?:\\\||[^|])*\|\s*`([^`]*)`\s*\|", section, flags=re.M)
    documented = {name: ast.literal_eval(default) for name, default in rows}
    sig = inspect.signature(PackagingEnv.__init__)
    defaults = {k: p.default for k, p in sig.parameters.items() if k != "self"}
    assert documented == defaults
    for section in ("## Action Space", "## Observation Space", "## Rewards", "## Episode End",
                    "## Version History"):
        assert section in doc
    assert len(OBSERVATION_NAMES) == len(OBSERVATION_SCALES) == 19


@pytest.mark.parametrize("mode", ["residual", "voltage"])
def test_gymnasium_check_env(mode):
    """gymnasium's env checker (render check included) passes with no warning, in both modes."""
    env = gym.make("tripod/Packaging-v0", action_mode=mode, render_mode="rgb_array", width=160,
                   height=120).unwrapped          # the checker wants the bare env, with its spec
    with warnings.catch_warnings():
        warnings.simplefilter("error")      # a checker warning is a failure
        gym_check_env(env, skip_render_check=False)
    env.close()


def test_sb3_check_env():
    """stable-baselines3's env checker passes with no warning."""
    env = PackagingEnv(action_mode="residual", randomize_payload=True, sensor_noise_std=1e-4)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_check_env(env, warn=True)


def test_determinism_under_seed():
    """The same seed gives the same observations and rewards; another seed differs."""
    kw = dict(action_mode="residual", randomize_payload=True, randomize_friction=True,
              sensor_noise_std=1e-4)
    a, ra = _rollout(PackagingEnv(**kw), 30, seed=123)
    b, rb = _rollout(PackagingEnv(**kw), 30, seed=123)
    c, _ = _rollout(PackagingEnv(**kw), 30, seed=124)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(ra, rb)
    assert not np.array_equal(a, c)


def test_domain_randomisation_draws_from_np_random():
    """Payload and friction draws lie in the ranges of `docs/conventions.md` section 6, follow
    the reset seed, and are the nominal values when randomisation is off."""
    env = PackagingEnv(randomize_payload=True, randomize_friction=True)
    draws = []
    for s in range(6):
        _, info = env.reset(seed=s)
        ep = info["episode_options"]
        assert 0.0 <= ep.payload_mass <= 5.0 and 0.5 <= ep.friction_scale <= 1.5
        draws.append((ep.payload_mass, ep.friction_scale))
    assert len(set(draws)) == 6
    _, info = env.reset(seed=3)
    assert (info["episode_options"].payload_mass, info["episode_options"].friction_scale) == draws[3]
    nominal = PackagingEnv()
    _, info = nominal.reset(seed=0)
    assert info["episode_options"].payload_mass == 2.0
    assert info["episode_options"].friction_scale == 1.0


def test_reset_options_replay_benchmark_episode():
    """reset(options={'episode': spec}) fixes the episode whatever the env seed; unknown options
    are refused."""
    spec = episodes("combined", 2, 0)[1]          # payload, friction and noise (its own noise seed)
    env = PackagingEnv(randomize_payload=True)
    _, info = env.reset(seed=99, options={"episode": spec})
    ep = info["episode_options"]
    assert ep.payload_mass == spec.payload_mass and ep.friction_scale == spec.friction_scale
    assert ep.noise_std == spec.noise_std
    o1, _ = _rollout(env, 10, seed=5, options={"episode": spec}, action_seed=0)
    o2, _ = _rollout(env, 10, seed=6, options={"episode": spec}, action_seed=0)  # env seed: no effect
    np.testing.assert_array_equal(o1, o2)
    with pytest.raises(ValueError, match="unknown reset option"):
        env.reset(options={"payload": 1.0})


def test_reward_terms_and_termination():
    """The reward is the sum of its info terms; 0 V lets the tripod sag until the tracking bound
    terminates the episode with the stated penalty."""
    env = PackagingEnv(action_mode="voltage")
    env.reset(seed=0)
    total = 0
    for _ in range(320):
        obs, r, term, trunc, info = env.step(np.zeros(3, np.float32))   # 0 V: the tripod sags
        parts = [info[k] for k in ("reward_tracking", "reward_effort", "reward_smoothness",
                                   "reward_termination")]
        assert r == pytest.approx(sum(parts))
        assert not trunc
        total += 1
        if term:
            break
    assert term and info["termination"] is not None
    left = 320 - total
    assert info["reward_termination"] == pytest.approx(-(env.termination_penalty + 5.0 * left))
    assert total < 320
    assert obs.dtype == np.float32 and env.observation_space.contains(obs)


def test_compensating_residual_tracks_nominal():
    """With zero residual the compensating controller runs the whole move within 10 mm and the
    episode ends by truncation only."""
    env = gym.make("tripod/Packaging-v0", action_mode="residual")
    env.reset(seed=0)
    errs, n = [], 0
    while True:
        _, _, term, trunc, info = env.step(np.zeros(3, np.float32))
        errs.append(info["tracking_error"])
        n += 1
        if term or trunc:
            break
    assert not term and trunc and n == 320
    assert max(errs) < 0.01       # the compensating controller alone stays within 10 mm
    env.close()


def test_invalid_arguments():
    """A bad action mode, a control period that is not a multiple of the physics step, or a bad
    render mode is refused naming it."""
    with pytest.raises(ValueError, match="action_mode"):
        PackagingEnv(action_mode="torque")
    with pytest.raises(ValueError, match="multiple"):
        PackagingEnv(control_dt=0.0105)
    with pytest.raises(ValueError, match="render_mode"):
        PackagingEnv(render_mode="ansi")


@pytest.mark.parametrize("size", [(160, 120), (320, 240)])
def test_render_rgb_array_fixed_size(size):
    """rgb_array frames have the requested fixed size, uint8, and are not blank."""
    w, h = size
    env = PackagingEnv(render_mode="rgb_array", width=w, height=h)
    env.reset(seed=0)
    f0 = env.render()
    env.step(env.action_space.sample())
    f1 = env.render()
    for f in (f0, f1):
        assert f.shape == (h, w, 3) and f.dtype == np.uint8
    assert f0.std() > 0
    env.close()


def _soak(n_steps: int, seed: int = 0) -> dict:
    env = gym.make("tripod/Packaging-v0", action_mode="residual", randomize_payload=True,
                   randomize_friction=True, sensor_noise_std=1e-4)
    env_v = gym.make("tripod/Packaging-v0", action_mode="voltage", randomize_payload=True,
                     randomize_friction=True, sensor_noise_std=1e-4)
    stats = {"steps": 0, "episodes": 0, "terminations": 0, "max_violation": 0.0}
    for k, e in enumerate((env, env_v)):
        e.action_space.seed(seed + k)
        obs, _ = e.reset(seed=seed + k)
        for _ in range(n_steps // 2):
            obs, r, term, trunc, info = e.step(e.action_space.sample())
            stats["steps"] += 1
            assert np.isfinite(obs).all() and np.isfinite(r)
            stats["max_violation"] = max(stats["max_violation"],
                                         e.unwrapped.plant.constraint_violation())
            if term or trunc:
                stats["episodes"] += 1
                stats["terminations"] += bool(term)
                assert info["termination"] is None or "plant:" not in info["termination"]
                obs, _ = e.reset()
    return stats


def test_random_action_soak():
    """10^5 random-action steps (both action modes, randomisation and noise on) raise no
    exception, give no NaN (the env would raise or terminate) and keep the loop residual below
    1e-6 m (measured 1.6e-9 m; the plant stops at 1e-3 m). About 200 s on one core."""
    stats = _soak(100_000)
    assert stats["steps"] == 100_000
    assert stats["max_violation"] < 1e-6
    assert stats["episodes"] >= 2


def test_env_replays_benchmark_episode_exactly():
    """Residual mode with zero action is the compensating controller at 10 ms: the env's error
    of E equals that of ``tripod.benchmarking.run_spec`` on the same spec (noise included)."""
    spec = episodes("combined", 1, 0)[0]
    log, _ = run_spec(spec, CompensatingController("reduced", control_dt=0.01,
                                                   hold_compensation=V0_HOLD), control_dt=0.01)
    env = PackagingEnv(action_mode="residual")
    env.reset(seed=0, options={"episode": spec})
    errs = []
    for _ in range(320):
        _, _, term, _, info = env.step(np.zeros(3, np.float32))
        errs.append(info["tracking_error"])
        assert not term
    np.testing.assert_allclose(errs, log.error_E[1:], rtol=0, atol=1e-12)


def test_bad_actions_are_refused():
    """A NaN action or one outside [-1, 1] raises (naming the action), it is not clamped."""
    env = PackagingEnv()
    env.reset(seed=0)
    with pytest.raises(NonFiniteInputError, match="action"):
        env.step(np.array([np.nan, 0.0, 0.0], np.float32))
    with pytest.raises(ValueError, match=r"outside the action space \[-1, 1\]"):
        env.step(np.array([1.5, 0.0, 0.0], np.float32))
    env.step(np.array([1.0, -1.0, 0.0], np.float32))  # the bounds themselves are valid


def _plain(value):
    """``value`` as JSON data: float32 entries by their shortest repr (exact on reading back)."""
    if isinstance(value, np.ndarray):
        if value.dtype == np.float32:
            return [float(str(x)) for x in value]
        return value.tolist()
    return value


def _record_rollout(kwargs: dict, seed: int, steps: int) -> dict:
    """One seeded random-action rollout: everything ``reset`` and ``step`` return."""
    env = PackagingEnv(**kwargs)
    obs, info = env.reset(seed=seed)
    env.action_space.seed(seed)
    ep = info["episode_options"]
    rec = {"episode_options": [ep.payload_mass, ep.friction_scale, ep.noise_std, ep.seed],
           "obs": [_plain(obs)], "actions": [], "reward": [], "terminated": [], "truncated": [],
           "info": []}
    for _ in range(steps):
        action = env.action_space.sample()
        obs, reward, term, trunc, info = env.step(action)
        rec["actions"].append(_plain(action))
        rec["obs"].append(_plain(obs))
        rec["reward"].append(reward)
        rec["terminated"].append(term)
        rec["truncated"].append(trunc)
        rec["info"].append({k: _plain(v) for k, v in info.items()})   # keys in order
        if term or trunc:
            break
    return rec


def record_rollouts(path: Path = ROLLOUTS_PATH) -> None:
    """Write the rollouts of :data:`ROLLOUT_CASES` to ``path`` (JSON, exact floats)."""
    out = {name: _record_rollout(**case) for name, case in ROLLOUT_CASES.items()}
    Path(path).write_text(json.dumps(out) + "\n")


@pytest.mark.parametrize("case", sorted(ROLLOUT_CASES))
def test_seeded_rollout_matches_recording(case):
    """A seeded rollout on the Python plant equals the one recorded before the restructure bit
    for bit: episode draws, observations (float32), actions, rewards, termination flags and
    every info entry (same keys, same order, same values)."""
    ref = json.loads(ROLLOUTS_PATH.read_text())[case]
    kwargs = {**ROLLOUT_CASES[case]["kwargs"], "plant_backend": "python"}
    got = json.loads(json.dumps(_record_rollout(**{**ROLLOUT_CASES[case], "kwargs": kwargs})))
    assert got["episode_options"] == ref["episode_options"]
    assert len(got["reward"]) == len(ref["reward"])
    np.testing.assert_array_equal(np.array(got["obs"], np.float32), np.array(ref["obs"], np.float32))
    np.testing.assert_array_equal(np.array(got["actions"], np.float32),
                                  np.array(ref["actions"], np.float32))
    assert got["reward"] == ref["reward"]             # exact floats
    assert got["terminated"] == ref["terminated"] and got["truncated"] == ref["truncated"]
    for g, r in zip(got["info"], ref["info"], strict=True):
        assert list(g) == list(r)
        assert g == r


@pytest.mark.parametrize("case", sorted(ROLLOUT_CASES))
def test_compiled_plant_rollout_matches_recording(case):
    """The same rollout on the default, compiled plant: the same episode, actions, flags and
    termination, rewards within 1e-9 and observations within 1e-6 (float32 entries of order 1:
    the plants differ by round-off, ~1e-14 m, amplified by the observation scales)."""
    ref = json.loads(ROLLOUTS_PATH.read_text())[case]
    got = json.loads(json.dumps(_record_rollout(**ROLLOUT_CASES[case])))
    assert got["episode_options"] == ref["episode_options"]
    assert got["terminated"] == ref["terminated"] and got["truncated"] == ref["truncated"]
    np.testing.assert_array_equal(np.array(got["actions"], np.float32),
                                  np.array(ref["actions"], np.float32))
    np.testing.assert_allclose(np.array(got["obs"]), np.array(ref["obs"]), rtol=0, atol=1e-6)
    np.testing.assert_allclose(got["reward"], ref["reward"], rtol=0, atol=1e-9)
    assert [i["termination"] for i in got["info"]] == [i["termination"] for i in ref["info"]]


# --- the single env's scalar arithmetic against the array functions (bit for bit) ------------
# The single env computes its observation, reward terms, voltages and tracking error on floats;
# the vector env (and v1) use the array functions of envs.packaging. These hold the two equal
# to the last bit, on the env's own states and on arbitrary inputs (NaN, infinities, signed
# zeros, values beyond the bounds, steps past tau).
RANDOMISED = {"randomize_payload": True, "randomize_friction": True, "sensor_noise_std": 1e-4}
_SPECIALS = (np.nan, np.inf, -np.inf, -0.0, 0.0, 1e300, -1e300)


def _bits(x) -> np.ndarray:
    """Bit patterns of float64 values (-0.0 and 0.0 differ, NaNs compare equal)."""
    return np.asarray(x, dtype=np.float64).view(np.int64)


def _array_command(env: PackagingEnv, a: np.ndarray, k: int, l_meas: np.ndarray,
                   dl_meas: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The voltages and servo targets of ``a`` by array arithmetic (the batch controller's
    array call in residual mode), as the env computed them before its scalar path."""
    if env.action_mode == "voltage":
        return np.clip(env.u_max * a, -env.u_max, env.u_max), env.servo_targets(k)
    if env._batch_controller() is None:
        base, servo = env._base_command(k, l_meas, dl_meas)
    else:
        u, targets, _ = env._compiled_controller(np.array([k]), l_meas[None], dl_meas[None])
        base, servo = u[0], targets[0]
    return np.clip(base + env.residual_scale * a, -env.u_max, env.u_max), servo


def _array_error(env: PackagingEnv) -> float:
    """|E - E_pr| (m) after a step by array arithmetic: E from kinematics.gripper_axis."""
    robot, q = env.plant.robot, env.plant.q
    iM = [robot.index(n) for n in ("x_M", "y_M", "z_M")]
    axis = kin.gripper_axis(q[robot.index("gamma")] + q[robot.index("psi")], q[robot.index("alpha")])
    E = q[iM] + env.plant.params.l_E * axis
    return float(np.linalg.norm(E - env._ref["E"][min(env._k, env._n_steps)]))


@pytest.mark.parametrize("mode", ["residual", "voltage"])
def test_single_env_step_equals_the_array_functions(mode):
    """Along randomised rollouts (noise, payload, friction; voltage mode ends by the tracking
    bound and resets): every step's voltages, tracking error, reward terms and observation equal
    the array computation on the env's own state bit for bit."""
    env = PackagingEnv(action_mode=mode, **RANDOMISED)
    env.reset(seed=3)
    rng = np.random.default_rng(3)
    ended = 0
    for _ in range(400):
        a = rng.uniform(-1.0, 1.0, 3).astype(np.float32)
        a64 = a.astype(float)
        k, meas, prev = env._k, env._meas, env._prev_action
        u, servo = _array_command(env, a64, k, *meas)
        obs, reward, term, _, info = env.step(a)
        np.testing.assert_array_equal(_bits(info["voltages"]), _bits(u))
        np.testing.assert_array_equal(_bits(env.plant.servo_targets), _bits(servo))
        err = _array_error(env) if info["termination"] is None or term and (
            info["termination"].startswith("tracking")) else math.inf
        assert _bits(info["tracking_error"]) == _bits(err)
        terms = [float(x[0]) for x in reward_terms(env, a64[None], prev[None], u[None],
                                                   np.array([err]), np.array([term]),
                                                   np.array([env._k]))]
        got = [info[f"reward_{n}"] for n in ("tracking", "effort", "smoothness", "termination")]
        np.testing.assert_array_equal(_bits(got), _bits(terms))
        assert _bits(reward) == _bits(terms[0] + terms[1] + terms[2] + terms[3])
        expected = env.observation_at(env._k, *env._meas, env._prev_action)
        np.testing.assert_array_equal(obs.view(np.int32), expected.view(np.int32))
        if term or env._k >= 320:
            ended += 1
            env.reset()
    assert ended >= (1 if mode == "residual" else 4)


@pytest.mark.parametrize("mode", ["residual", "voltage"])
def test_scalar_observation_equals_observations_for_any_reading(mode):
    """The single env's observation equals :func:`envs.packaging.observations` for readings
    and previous actions with NaN, infinities, signed zeros and huge values, at every step
    including those past tau."""
    env = PackagingEnv(action_mode=mode)
    env.reset(seed=0)
    rng = np.random.default_rng(8)
    for trial in range(600):
        k = int(rng.integers(0, env._n_steps + 8))
        l = env._ref["l"][min(k, env._n_steps)] + rng.normal(0.0, 0.03, 3)
        dl = rng.normal(0.0, 0.3, 3)
        prev = rng.uniform(-1.0, 1.0, 3)
        if trial % 3 == 0:
            for x in (l, dl, prev):
                x[rng.integers(0, 3)] = _SPECIALS[rng.integers(0, len(_SPECIALS))]
        env._k, env._meas, env._prev_action = k, (l, dl), prev
        expected = observations(env._ref, np.array([k]), l[None], dl[None], prev[None],
                                env.control_dt, env.tau, env._l_mid)[0]
        got = env._get_obs()
        assert got.dtype == np.float32 and got.shape == (19,)
        np.testing.assert_array_equal(got.view(np.int32), expected.view(np.int32))


def test_scalar_reward_terms_equal_reward_terms_for_any_input():
    """The single env's reward terms equal :func:`envs.packaging.reward_terms` (non-default
    weights) for saturated and signed-zero voltages, errors beyond the bound, infinite or NaN,
    terminated or not, at every step including those past tau."""
    env = PackagingEnv(tracking_weight=1.7, effort_weight=0.35, smoothness_weight=0.21,
                       termination_penalty=42.5, max_tracking_error=0.031)
    env.reset(seed=0)
    rng = np.random.default_rng(9)
    errors = (0.0, 0.031, 0.0310000001, math.inf, math.nan, 1e-12)
    for trial in range(3000):
        a = rng.uniform(-1.0, 1.0, 3)
        prev = rng.uniform(-1.0, 1.0, 3)
        u = np.clip(rng.uniform(-30.0, 30.0, 3), -env.u_max, env.u_max)
        if trial % 5 == 0:
            a[rng.integers(0, 3)], u[rng.integers(0, 3)] = -0.0, -0.0
        err = errors[trial % len(errors)] if trial % 2 else float(rng.uniform(0.0, 0.05))
        term = bool(trial % 3 == 0)
        env._k, env._prev_action = int(rng.integers(0, env._n_steps + 10)), prev
        got = env._reward_terms(a, u, err, term)
        expected = [float(x[0]) for x in reward_terms(env, a[None], prev[None], u[None],
                                                      np.array([err]), np.array([term]),
                                                      np.array([env._k]))]
        np.testing.assert_array_equal(_bits(got), _bits(expected))


@pytest.mark.parametrize("mode", ["residual", "voltage"])
@pytest.mark.parametrize("backend", ["auto", "python"])
def test_scalar_command_equals_the_array_command(mode, backend):
    """``command`` (scalar clipping; the batch controller's one-plant call in residual mode)
    equals the array formula with the array call, for actions at and inside the bounds and
    readings around the programme, at every step including past tau."""
    env = PackagingEnv(action_mode=mode, residual_scale=7.0, plant_backend=backend)
    env.reset(seed=1)
    rng = np.random.default_rng(10)
    for trial in range(60 if backend == "python" else 400):
        a = rng.choice([-1.0, -0.0, 0.0, 1.0, 0.3]) * np.ones(3) if trial % 4 == 0 else \
            rng.uniform(-1.0, 1.0, 3)
        k = int(rng.integers(0, env._n_steps + 5))
        l = env._ref["l"][min(k, env._n_steps)] + rng.normal(0.0, 0.01, 3)
        dl = rng.normal(0.0, 0.1, 3)
        if backend == "python" and mode == "residual":
            env.compensating_controller().reset(env.trajectory)   # the Python one keeps state
        u, servo = env.command(a, k, l, dl)
        if backend == "python" and mode == "residual":
            env.compensating_controller().reset(env.trajectory)
        u_ref, servo_ref = _array_command(env, a, k, l, dl)
        np.testing.assert_array_equal(_bits(u), _bits(u_ref))
        np.testing.assert_array_equal(_bits(servo), _bits(servo_ref))
    with pytest.raises(NonFiniteInputError, match="action"):
        env.command(np.array([0.0, np.nan, 0.0]), 0, l, dl)
