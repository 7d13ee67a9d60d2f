"""Controllers and learned policies behind one interface (:mod:`agents.policies`).

* :func:`ControllerPolicy` / :func:`baseline_policies`: labels, periods, and scores equal to
  ``tripod.benchmarking.run_spec`` on the same episodes;
* :class:`PolicyController`: a policy run by ``run_episode`` sees the env's observations and
  applies the env's voltages (its error of E equals that of the env driven by the same policy);
* :func:`LearnedPolicy`: a run folder (tiny TD3 model, config, VecNormalize statistics) becomes a
  :class:`Policy` with the env of its config;
* :func:`aggregate`: spreads over the episodes that did not fail;
* bad inputs raise naming the problem.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml
from stable_baselines3 import TD3
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from agents.policies import (
    SPREAD_KEYS,
    ControllerPolicy,
    LearnedPolicy,
    Policy,
    PolicyController,
    PolicyControllerV1,
    aggregate,
    baseline_policies,
    score_policy,
)
from envs.packaging import PackagingEnv
from envs.packaging_v1 import PackagingV1VectorEnv
from tripod.benchmarking import CONTROLLERS, ROW_KEYS, episodes, make_controller, run_spec
from tripod.exceptions import ParameterError

# Tolerance of "the env and run_episode give the same error of E": the two loops apply the same
# voltages to the same plant, so they agree to round-off (measured 4e-18 m; as in
# tests/envs/test_packaging.py::test_env_replays_benchmark_episode_exactly).
_REPLAY_ATOL_M = 1e-12


class _FeedbackModel:
    """A deterministic stand-in for an SB3 model: P + D on the observed errors plus a term in the
    previous action, so that every part of the observation the controller builds matters."""

    def __init__(self):
        self.seen: list[np.ndarray] = []

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        assert deterministic
        self.seen.append(np.array(obs))
        a = 0.5 * obs[0:3] + 0.2 * obs[3:6] + 0.1 * obs[16:19]
        return np.clip(a, -1.0, 1.0).astype(np.float32), None


def _env_errors(model, env: PackagingEnv, spec, normalizer=None) -> np.ndarray:
    """The error of E per step of ``env`` driven by ``model`` on the episode ``spec``."""
    obs, _ = env.reset(seed=0, options={"episode": spec})
    errs = []
    for _ in range(320):
        x = obs if normalizer is None else normalizer(obs).astype(np.float32)
        action, _ = model.predict(x, deterministic=True)
        obs, _, term, _, info = env.step(np.clip(action, -1.0, 1.0))
        errs.append(info["tracking_error"])
        assert not term, info["termination"]
    return np.array(errs)


def _write_run(run_dir, env_kwargs, *, algo="td3", vecnormalize=None, train_info=None):
    """A run folder of agents.train with an untrained tiny model (net 8 units)."""
    run_dir.mkdir(parents=True, exist_ok=True)
    model = TD3("MlpPolicy", PackagingEnv(**env_kwargs), policy_kwargs={"net_arch": [8]},
                learning_starts=0, seed=0, device="cpu")
    model.save(run_dir / "model.zip")
    config = {"algo": algo, "env_id": "tripod/Packaging-v0", "env_kwargs": dict(env_kwargs)}
    (run_dir / "config.yml").write_text(yaml.safe_dump(config))
    if vecnormalize is not None:
        vecnormalize.save(str(run_dir / "vecnormalize.pkl"))
    if train_info is not None:
        (run_dir / "train_info.yml").write_text(yaml.safe_dump(train_info))
    return model


# --- classical controllers ----------------------------------------------------------------------
def test_controller_policy_labels_and_period():
    """The label names controller and period (or is the one given); the factory makes a fresh
    controller each call."""
    pol = ControllerPolicy("pd", 0.01)
    assert isinstance(pol, Policy)
    assert pol.name == "pd@10ms" and pol.control_dt == 0.01 and pol.meta == {"kind": "controller"}
    assert ControllerPolicy("pd").name == "pd@1ms" and ControllerPolicy("pd").control_dt == 1e-3
    assert ControllerPolicy("pd", 0.01, label="PD").name == "PD"
    assert pol.make_controller() is not pol.make_controller()


def test_baseline_policies_cover_controllers_per_period():
    """One policy per controller of tripod.benchmarking.CONTROLLERS and per period, period-major;
    ``names`` selects controllers."""
    pols = baseline_policies((0.01, 0.001))
    assert [p.name for p in pols] == ([f"{n}@10ms" for n in CONTROLLERS]
                                      + [f"{n}@1ms" for n in CONTROLLERS])
    assert [p.control_dt for p in pols] == [0.01] * len(CONTROLLERS) + [0.001] * len(CONTROLLERS)
    assert [p.name for p in baseline_policies(names=["pd"])] == ["pd@10ms"]


def test_controller_policy_scores_equal_run_spec():
    """score_policy of the compensating controller at 10 ms gives, episode by episode, the scores
    of tripod.benchmarking.run_spec with that controller at that period, and the row is their
    aggregate."""
    pol = ControllerPolicy("compensating-reduced", 0.01)
    row, per = score_policy(pol, "combined", n_episodes=2, seed=0)
    specs = episodes("combined", 2, 0)
    assert len(per) == 2
    for spec, got in zip(specs, per, strict=True):
        _, ref = run_spec(spec, make_controller("compensating-reduced", control_dt=0.01),
                          control_dt=0.01)
        assert got == ref
    assert row == aggregate(pol.name, "combined", per, control_dt=0.01)
    assert row["controller"] == "compensating-reduced@10ms" and row["episodes"] == 2
    assert set(ROW_KEYS) <= set(row)


# --- learned policies ---------------------------------------------------------------------------
@pytest.mark.parametrize("mode", ["residual", "voltage"])
def test_policy_controller_behaves_as_the_env(mode):
    """A policy run by run_spec through PolicyController tracks E exactly as the env driven by the
    same policy (same observations, same voltages, same servo targets)."""
    spec = episodes("combined", 1, 0)[0]
    model = _FeedbackModel()
    log, score = run_spec(spec, PolicyController(model, PackagingEnv(action_mode=mode)),
                          control_dt=0.01)
    assert not score["failed"]
    errs = _env_errors(_FeedbackModel(), PackagingEnv(action_mode=mode), spec)
    np.testing.assert_allclose(errs, log.error_E[1:], rtol=0, atol=_REPLAY_ATOL_M)
    assert len(model.seen) == 321                    # one call per control instant, t = 0 .. tau
    assert max(np.abs(o[16:19]).max() for o in model.seen) > 0.1     # the previous action is fed back


def test_policy_controller_normalises_observations():
    """The observation normaliser is applied (and cast to float32) before the model sees it."""
    model = _FeedbackModel()
    env = PackagingEnv()
    ctrl = PolicyController(model, env, obs_normalizer=lambda o: 2.0 * o + 1.0)
    ctrl.reset(env.trajectory)
    l_meas, dl_meas = np.full(3, 0.4), np.zeros(3)
    ctrl(0.0, l_meas, dl_meas)
    expected = (2.0 * env.observation_at(0, l_meas, dl_meas, np.zeros(3)) + 1.0).astype(np.float32)
    assert model.seen[0].dtype == np.float32
    np.testing.assert_array_equal(model.seen[0], expected)


def test_learned_policy_from_run_folder(tmp_path):
    """LearnedPolicy reads algorithm, env arguments and training info from the run folder: its
    period is the config's control_dt, its controller's env is built from the config's action
    mode and periods only, and its actions are the saved model's."""
    run = tmp_path / "td3_tiny"
    env_kwargs = {"action_mode": "voltage", "control_dt": 0.02, "randomize_payload": True}
    model = _write_run(run, env_kwargs, train_info={"wall_clock_s": 1.5})
    pol = LearnedPolicy(run)
    assert pol.name == "td3_tiny" and pol.control_dt == 0.02
    assert pol.meta["kind"] == "learned" and pol.meta["algo"] == "td3"
    assert pol.meta["env_kwargs"] == env_kwargs and pol.meta["run_dir"] == str(run)
    assert pol.meta["train_info"] == {"wall_clock_s": 1.5}
    assert LearnedPolicy(run, name="tiny").name == "tiny"
    ctrl = pol.make_controller()
    assert isinstance(ctrl, PolicyController) and ctrl.obs_normalizer is None
    assert ctrl.env.action_mode == "voltage" and ctrl.env.control_dt == 0.02
    assert ctrl.env.randomize_payload is False          # not a kwarg the policy's env takes
    obs = ctrl.env.observation_at(3, np.full(3, 0.4), np.zeros(3), np.zeros(3))
    np.testing.assert_array_equal(ctrl.model.predict(obs, deterministic=True)[0],
                                  model.predict(obs, deterministic=True)[0])


def test_learned_policy_checkpoints(tmp_path):
    """checkpoint="final" loads model.zip, "best" best_model.zip (the validation-selected
    model); a run with only a best model falls back to it; an unknown checkpoint or a missing
    best model raises."""
    run = tmp_path / "td3_two"
    final = _write_run(run, {"action_mode": "residual"})
    best = TD3("MlpPolicy", PackagingEnv(), policy_kwargs={"net_arch": [8]}, learning_starts=0,
               seed=1, device="cpu")
    best.save(run / "best_model.zip")
    obs = np.linspace(-1.0, 1.0, 19, dtype=np.float32)
    act = {k: LearnedPolicy(run, checkpoint=k).make_controller().model.predict(
        obs, deterministic=True)[0] for k in ("final", "best")}
    np.testing.assert_array_equal(act["final"], final.predict(obs, deterministic=True)[0])
    np.testing.assert_array_equal(act["best"], best.predict(obs, deterministic=True)[0])
    assert not np.array_equal(act["final"], act["best"])       # two different networks
    assert LearnedPolicy(run, checkpoint="best").meta["model_file"] == "best_model.zip"
    (run / "model.zip").unlink()
    assert LearnedPolicy(run).meta["model_file"] == "best_model.zip"
    with pytest.raises(ValueError, match="checkpoint must be one of"):
        LearnedPolicy(run, checkpoint="last")
    (run / "best_model.zip").unlink()
    _write_run(run, {"action_mode": "residual"})
    with pytest.raises(FileNotFoundError, match="best_model.zip"):
        LearnedPolicy(run, checkpoint="best")


def test_learned_policy_scores_as_the_env(tmp_path):
    """A tiny TD3 run scored by score_policy has the error of E of the env driven by the same
    model, with its VecNormalize observation statistics applied."""
    run = tmp_path / "td3_norm"
    venv = VecNormalize(DummyVecEnv([PackagingEnv]), norm_obs=True, norm_reward=False)
    rng = np.random.default_rng(0)
    venv.obs_rms.mean = rng.normal(0.0, 0.1, 19)
    venv.obs_rms.var = rng.uniform(0.5, 2.0, 19)
    model = _write_run(run, {"action_mode": "residual"}, vecnormalize=venv)
    pol = LearnedPolicy(run)
    normalizer = pol.make_controller().obs_normalizer
    obs = np.linspace(-1.0, 1.0, 19, dtype=np.float32)
    expected = np.clip((obs - venv.obs_rms.mean) / np.sqrt(venv.obs_rms.var + venv.epsilon),
                       -venv.clip_obs, venv.clip_obs)
    np.testing.assert_array_equal(normalizer(obs), expected)

    row, per = score_policy(pol, "noise", n_episodes=1, seed=0)
    spec = episodes("noise", 1, 0)[0]
    log, _ = run_spec(spec, pol.make_controller(), control_dt=0.01)
    errs = _env_errors(model, PackagingEnv(action_mode="residual"), spec, normalizer)
    np.testing.assert_allclose(errs, log.error_E[1:], rtol=0, atol=_REPLAY_ATOL_M)
    assert row["rms_mm"] == per[0]["rms_mm"]
    assert per[0]["rms_mm"] == pytest.approx(1e3 * np.sqrt(np.mean(log.error_E ** 2)), rel=1e-12)


# --- aggregation ----------------------------------------------------------------------------------
def _score(rms, failed=False):
    return {"rms_mm": rms, "max_mm": 2 * rms, "peak_force_N": 10 * rms, "peak_voltage_V": rms,
            "violations": 1, "voltage_saturations": 1, "force_over_rating": 0,
            "speed_over_rating": 0, "max_constraint_violation_m": 1e-12, "failed": failed,
            "event": "boom" if failed else None}


def test_aggregate_spreads_over_non_failed_episodes():
    """``<key>_mean`` and ``<key>_std`` (population std) are over the episodes that did not fail;
    NaN when all failed; the benchmark row keys are kept."""
    row = aggregate("x", "nominal", [_score(1.0), _score(3.0), _score(math.nan, failed=True)])
    assert row["rms_mm_mean"] == 2.0 and row["rms_mm_std"] == 1.0
    assert row["max_mm_mean"] == 4.0 and row["max_mm_std"] == 2.0
    assert row["failures"] == 1 and row["episodes"] == 3 and row["rms_mm"] == 2.0
    assert all(f"{k}_mean" in row and f"{k}_std" in row for k in SPREAD_KEYS)
    failed = aggregate("x", "nominal", [_score(math.nan, failed=True)])
    assert math.isnan(failed["rms_mm_mean"]) and math.isnan(failed["rms_mm_std"])


# --- bad inputs ---------------------------------------------------------------------------------
def test_bad_inputs_raise():
    """An unknown controller name (when the controller is made) or an unknown condition raises
    naming the valid ones."""
    with pytest.raises(ParameterError, match="controller must be one of"):
        ControllerPolicy("lqr").make_controller()
    with pytest.raises(ParameterError, match="condition must be one of"):
        score_policy(ControllerPolicy("pd", 0.01), "windy", n_episodes=1)


def test_bad_run_folders_raise(tmp_path):
    """A folder without config.yml, or a config naming an unknown algorithm, is refused."""
    with pytest.raises(FileNotFoundError, match="config.yml"):
        LearnedPolicy(tmp_path / "missing")
    run = tmp_path / "dqn"
    run.mkdir()
    (run / "config.yml").write_text(yaml.safe_dump({"algo": "dqn", "env_kwargs": {}}))
    with pytest.raises(ValueError, match="dqn"):
        LearnedPolicy(run)


class _TanhModel:
    """A deterministic stand-in for an SB3 model of the v1 observation: tanh of a fixed linear
    map, so that every entry (history, integral, base voltage) moves the action."""

    def __init__(self, dim: int):
        self.W = 0.3 * np.random.default_rng(0).standard_normal((3, dim))

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        o = np.asarray(obs, dtype=float).reshape(-1, self.W.shape[1])
        return np.tanh(o @ self.W.T).astype(np.float32), state


@pytest.mark.parametrize("base", ["integral", "dob"])
def test_v1_policy_controller_behaves_as_the_v1_env(base):
    """PolicyControllerV1 in run_spec and the v1 vector env driven by the same policy on the
    same (combined, test) episode: the error of E agrees after every step within 1e-9 m (the
    observations are built by the same code from readings equal to round-off; the Python and
    compiled plants agree to ~1e-13 m)."""
    pytest.importorskip("tripod.model._ctripod")
    spec = episodes("combined", 1)[0]
    env = PackagingV1VectorEnv(1, base=base)
    model = _TanhModel(env.single_observation_space.shape[0])
    obs, _ = env.reset(options={"episodes": [spec]})
    errs = []
    for _ in range(320):
        a, _ = model.predict(obs)
        obs, _, term, _, info = env.step(a)
        errs.append(info["tracking_error"][0])
        assert not term[0]
    ctrl = PolicyControllerV1(model, {"base": base})
    log, _ = run_spec(spec, ctrl, control_dt=0.01)
    np.testing.assert_allclose(log.error_E[1:], errs, rtol=0, atol=1e-9)
    assert max(errs) > 1e-4  # the policy does move the legs (not the base's error alone)
