"""The observations and rewards of ``tripod/Packaging-v0``, in array and in scalar arithmetic.

The array functions :func:`observations` and :func:`reward_terms` compute the observations and
reward terms of N envs (the vector envs, :mod:`envs.vector` and :mod:`envs.packaging_v1`);
their scalar twins :func:`scalar_observation` and :func:`scalar_reward_terms` compute the same
for the single env (:class:`envs.packaging.PackagingEnv`; numpy's per-call cost on 3-vectors
was most of its step), with the same operations in the same order, so the results are equal to
the last bit. The observation and reward tables are in the docstring of
:class:`envs.packaging.PackagingEnv`.

Every name is re-exported by :mod:`envs.packaging` and tested through it:
``tests/envs/test_packaging.py`` holds the array functions and their scalar twins equal (change
them together).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from tripod.model.robot import Tripod
from tripod.model.servo import ServoModel
from tripod.parameters import Parameters
from tripod.trajectories import PackagingParabola
from tripod.trajectories.reference import reference_samples

__all__ = [
    "OBSERVATION_NAMES",
    "OBSERVATION_SCALES",
    "RewardConfig",
    "observations",
    "reward_terms",
    "scalar_observation",
    "scalar_reward_terms",
]

#: Names of the observation entries, in order.
OBSERVATION_NAMES = (
    *(f"e_l{i}" for i in (1, 2, 3)),        # l_pr - l_meas
    *(f"e_dl{i}" for i in (1, 2, 3)),       # dl_pr - dl_meas
    *(f"l{i}_pr" for i in (1, 2, 3)),       # (l_pr - l_mid) / half stroke
    *(f"dl{i}_pr" for i in (1, 2, 3)),
    *(f"ddl{i}_pr" for i in (1, 2, 3)),
    "phase",
    *(f"prev_action{i}" for i in (1, 2, 3)),
)
#: Scale of each observation entry (entry = quantity / scale), SI units; see PackagingEnv's docstring.
OBSERVATION_SCALES = np.array(
    [0.005] * 3 + [0.02] * 3 + [0.175] * 3 + [0.16] * 3 + [0.5] * 3 + [1.0] + [1.0] * 3)
_OBS_BOUND = 10.0
_INV_SCALE = 1.0 / OBSERVATION_SCALES
# The observation's entries by origin: readings (0-5), programme (6-14), phase and previous
# action (15-18); the single env's scalar observation (scalar_observation) uses these.
_READING_COLUMNS, _PROGRAMME_COLUMNS, _TAIL_COLUMNS = slice(0, 6), slice(6, 15), slice(15, 19)
# 1 / scale of the entries that change with the readings and the action (0-5, 15-18).
_INV_LIVE = tuple(_INV_SCALE[_READING_COLUMNS].tolist() + _INV_SCALE[_TAIL_COLUMNS].tolist())


class RewardConfig(Protocol):
    """What :func:`reward_terms` and :func:`scalar_reward_terms` read of their ``cfg`` (a
    :class:`envs.packaging.PackagingEnv`): the weights, u_max, V, and the steps of the move."""

    tracking_weight: float
    effort_weight: float
    smoothness_weight: float
    termination_penalty: float
    max_tracking_error: float
    u_max: float
    _n_steps: int


def _reference(params: Parameters, traj: PackagingParabola, dt: float) -> dict[str, np.ndarray]:
    """Programmed quantities at the control instants k dt, k = 0..round(tau / dt) (each (N, .)),
    from :func:`tripod.trajectories.reference.reference_samples` (the samples ``run_episode``
    uses)."""
    n = int(round(traj.duration / dt)) + 1
    t = np.minimum(np.arange(n) * dt, traj.duration)
    t[-1] = traj.duration
    ref = reference_samples(params, traj, t)
    # servo targets with the rate lead, as the compensating controller's (no torque feed-forward)
    servo = ServoModel.for_robot(Tripod("full", params=params)).target_for(ref.gripper, ref.dgripper)
    return {"t": t, "M": ref.p, "E": ref.p_E, "l": ref.l, "dl": ref.dl, "ddl": ref.ddl,
            "servo": servo}


@dataclass(frozen=True)
class _StepRow:
    """What one control step of the programme gives the single env's observation and error,
    as floats: l_pr (3) m, dl_pr (3) m/s, the observation's programme entries 6-14 (scaled and
    bounded as :func:`observations` does them) and E_pr (3,) m."""

    l: list[float]
    dl: list[float]
    programme: list[float]
    E: np.ndarray


def _step_table(ref: dict[str, np.ndarray], l_mid: float) -> list[_StepRow]:
    """The :class:`_StepRow` of every control step of ``ref``; the programme's entries by the
    same numpy operations as :func:`observations`."""
    prog = np.hstack([ref["l"] - l_mid, ref["dl"], ref["ddl"]]) * _INV_SCALE[_PROGRAMME_COLUMNS]
    np.clip(prog, -_OBS_BOUND, _OBS_BOUND, out=prog)
    np.nan_to_num(prog, copy=False, nan=_OBS_BOUND)
    return [_StepRow(l, dl, p, E) for l, dl, p, E in zip(
        ref["l"].tolist(), ref["dl"].tolist(), prog.tolist(), ref["E"], strict=True)]


def _bounded(values: tuple[float, ...]) -> list[float]:
    """The ``values`` clipped to +-_OBS_BOUND, NaN mapped to +_OBS_BOUND (np.clip, then
    np.nan_to_num)."""
    b = _OBS_BOUND
    return [b if (x != x or x > b) else (-b if x < -b else x) for x in values]


def observations(ref: dict[str, np.ndarray], k: np.ndarray, l_meas: np.ndarray,
                 dl_meas: np.ndarray, prev_action: np.ndarray, control_dt: float, tau: float,
                 l_mid: float) -> np.ndarray:
    """The observations (N, 19) float32 of N envs at control steps ``k`` (N,) for their readings
    (N, 3) m and m/s and previous actions (N, 3); the table of the class docstring. The single
    env's scalar twin is :func:`scalar_observation`."""
    i = np.minimum(k, ref["l"].shape[0] - 1)
    phase = 2.0 * np.minimum(k * control_dt / tau, 1.0) - 1.0
    raw = np.concatenate([ref["l"][i] - l_meas, ref["dl"][i] - dl_meas, ref["l"][i] - l_mid,
                          ref["dl"][i], ref["ddl"][i], phase[:, None], prev_action], axis=1)
    obs = raw * _INV_SCALE
    np.clip(obs, -_OBS_BOUND, _OBS_BOUND, out=obs)
    np.nan_to_num(obs, copy=False, nan=_OBS_BOUND)
    return obs.astype(np.float32)


def reward_terms(cfg: RewardConfig, a: np.ndarray, prev: np.ndarray, u: np.ndarray,
                 err: np.ndarray, terminated: np.ndarray, k: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The reward terms (tracking, effort, smoothness, termination), each (N,), of N steps with
    the weights of ``cfg``: actions (N, 3), previous actions, voltages (N, 3) V, errors of E (N,)
    m, termination flags and control steps after the step (N,). The single env's scalar twin
    is :func:`scalar_reward_terms`."""
    track = -cfg.tracking_weight * (np.minimum(err, cfg.max_tracking_error) / 0.01)
    effort = -cfg.effort_weight * np.mean((u / cfg.u_max) ** 2, axis=1)
    smooth = -cfg.smoothness_weight * np.mean((a - prev) ** 2, axis=1)
    steps_left = np.maximum(0, cfg._n_steps - k)
    term = np.where(terminated, -(cfg.termination_penalty + cfg.tracking_weight
                                  * (cfg.max_tracking_error / 0.01) * steps_left), 0.0)
    return track, effort, smooth, term


def scalar_observation(row: _StepRow, k: int, l_meas: np.ndarray, dl_meas: np.ndarray,
                       prev_action: np.ndarray, control_dt: float, tau: float) -> np.ndarray:
    """:func:`observations` of one env in scalar arithmetic (the same operations, equal to it bit
    for bit): the observation (19,) float32 at control step ``k`` of the step table's ``row``
    (whose programme entries it takes), for the readings (3,) m and m/s and the previous action
    (3,). The single env's :meth:`envs.packaging.PackagingEnv._get_obs`."""
    l_pr, dl_pr = row.l, row.dl
    l0, l1, l2 = l_meas.tolist()
    d0, d1, d2 = dl_meas.tolist()
    p0, p1, p2 = prev_action.tolist()
    phase = 2.0 * min(k * control_dt / tau, 1.0) - 1.0
    s0, s1, s2, s3, s4, s5, s6, s7, s8, s9 = _INV_LIVE
    b = _bounded(((l_pr[0] - l0) * s0, (l_pr[1] - l1) * s1, (l_pr[2] - l2) * s2,
                  (dl_pr[0] - d0) * s3, (dl_pr[1] - d1) * s4, (dl_pr[2] - d2) * s5))
    return np.array(b + row.programme + _bounded((phase * s6, p0 * s7, p1 * s8, p2 * s9)),
                    dtype=np.float32)


def scalar_reward_terms(cfg: RewardConfig, a: np.ndarray, prev: np.ndarray, u: np.ndarray,
                        err: float, terminated: bool, k: int) -> tuple[float, float, float, float]:
    """:func:`reward_terms` of one step in scalar arithmetic (the same operations in the same
    order, equal to it bit for bit): tracking, effort, smoothness, termination. The single
    env's :meth:`envs.packaging.PackagingEnv._reward_terms`."""
    a0, a1, a2 = a.tolist()
    p0, p1, p2 = prev.tolist()
    u_max = cfg.u_max
    u0, u1, u2 = u.tolist()
    x0, x1, x2 = u0 / u_max, u1 / u_max, u2 / u_max
    d0, d1, d2 = a0 - p0, a1 - p1, a2 - p2
    track = -cfg.tracking_weight * (min(err, cfg.max_tracking_error) / 0.01)
    effort = -cfg.effort_weight * ((x0 * x0 + x1 * x1 + x2 * x2) / 3)
    smooth = -cfg.smoothness_weight * ((d0 * d0 + d1 * d1 + d2 * d2) / 3)
    term = 0.0
    if terminated:
        steps_left = max(0, cfg._n_steps - k)
        term = -(cfg.termination_penalty + cfg.tracking_weight
                 * (cfg.max_tracking_error / 0.01) * steps_left)
    return track, effort, smooth, term
