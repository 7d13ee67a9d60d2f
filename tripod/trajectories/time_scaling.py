"""The fastest uniform time scaling of a sampled time law that keeps the limits.

A time law s(t) run at rate rho, s_rho(t) = s(rho t), has s_rho' = rho s' and s_rho'' = rho^2 s''.
At a sample j of the law the rod speeds l' s' rho and, by (1) and (2) of
:mod:`~tripod.trajectories.path_coefficients`, the forces and r times the voltages

    (A s'' + B s'^2) rho^2 + C s' rho + D

are quadratics in rho whose value at rho = 0 is the static load D. :func:`max_rate` returns the
largest rho such that every limit holds at every sample for every rate in [0, rho] (the first
exit from the feasible set along the ray, so the whole range of slower runs is feasible too).
It gives the smallest duration of the paper's law (7) that meets the limits
(:func:`law_min_duration`; with the law on a duration of 1 s, tau_min = 1 / rho_max) and the
stretch that puts a smoothed time-optimal law back inside them.
"""

from __future__ import annotations

import math

import numpy as np

from tripod.exceptions import ParameterError
from tripod.trajectories.base import TIME_LAWS, _law
from tripod.trajectories.path_coefficients import PathDynamics, PathLimits

__all__ = ["max_rate", "law_min_duration", "law_samples"]


def _first_exit(q0: np.ndarray, q1: np.ndarray, q2: np.ndarray) -> np.ndarray:
    """Elementwise, the smallest rho > 0 at which q0 + q1 rho + q2 rho^2 < 0 (inf if none),
    for q0 >= 0 (a root at 0 with a negative slope gives 0)."""
    out = np.full(q0.shape, np.inf)
    scale = np.abs(q0) + np.abs(q1) + np.abs(q2) + 1e-300
    lin = np.abs(q2) <= 1e-14 * scale
    # linear (or constant) rows
    with np.errstate(divide="ignore", invalid="ignore"):
        r_lin = np.where(q1 < 0.0, -q0 / q1, np.inf)
        disc = q1 * q1 - 4.0 * q2 * q0
        sq = np.sqrt(np.maximum(disc, 0.0))
        q = -0.5 * (q1 + np.copysign(sq, q1))
        ra = q / q2
        rb = np.where(q != 0.0, q0 / q, ra)
    r1, r2 = np.minimum(ra, rb), np.maximum(ra, rb)
    # q2 > 0: negative strictly between the roots, if they are real and r2 > 0
    up = (~lin) & (q2 > 0.0) & (disc > 0.0) & (r2 > 0.0)
    # q2 < 0: negative beyond r2 (r1 <= 0 <= r2 since q0 >= 0)
    down = (~lin) & (q2 < 0.0)
    out = np.where(lin, r_lin, out)
    out = np.where(up, np.maximum(r1, 0.0), out)
    out = np.where(down, np.maximum(r2, 0.0), out)
    return out


def max_rate(dyn: PathDynamics, limits: PathLimits, sdot, sddot, *, safety: float = 0.0
             ) -> float:
    """The largest rate rho at which the samples (``dyn.s``, ``sdot``, ``sddot``) keep the limits.

    Args:
        dyn: The coefficients at the sample coordinates.
        limits: The scaled limits.
        sdot, sddot: s' (1/s) and s'' (1/s^2) of the law at the samples, (M,).
        safety: A relative reserve: each limit is lowered by ``safety`` times itself, or by half
            its distance from the static load at the sample when that is smaller (at a margin
            just above the one that holds the path at rest, the reserve shrinks to keep the law
            feasible).

    Returns:
        rho_max, 1 (inf when nothing bounds the law).

    Raises:
        ParameterError: the static load at some sample exceeds the limits (no rate works).
    """
    sd = np.asarray(sdot, dtype=float)
    sdd = np.asarray(sddot, dtype=float)
    safety = float(safety)
    A, B, C, D, hi = dyn.limit_rows(limits)
    if np.any(np.abs(D) > hi):
        j = int(np.argmax(np.max(np.abs(D) - hi, axis=1)))
        raise ParameterError(f"the path cannot be held at rest at s = {dyn.s[j]:.6g} within the "
                             f"limits at margin {limits.margin:g}: increase 'margin'")
    hi = hi - np.minimum(safety * hi, 0.5 * (hi - np.abs(D)))
    q2 = A * sdd[:, None] + B * (sd * sd)[:, None]
    q1 = C * sd[:, None]
    rho = min(float(_first_exit(hi - D, -q1, -q2).min()), float(_first_exit(hi + D, q1, q2).min()))
    speed = np.abs(dyn.rod_speeds(sd)).max()
    if speed > 0.0:
        rho = min(rho, (1.0 - safety) * limits.v_max / float(speed))
    return rho


def law_samples(time_law: str, samples: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """s(u), ds/du, d2s/du2 of a rest-to-rest law of :data:`~tripod.trajectories.TIME_LAWS`
    at ``samples`` equally spaced u in [0, 1] (the law on a duration of 1 s)."""
    if time_law not in TIME_LAWS:
        raise ParameterError(f"parameter 'time_law' must be one of {TIME_LAWS}, got {time_law!r}")
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 3:
        raise ParameterError(f"parameter 'samples' must be an integer >= 3, got {samples!r}")
    return _law(time_law, np.linspace(0.0, 1.0, samples))


def law_min_duration(dyn_of, limits: PathLimits, time_law: str = "cycloidal",
                     samples: int = 4001) -> float:
    """The smallest duration tau of a rest-to-rest law (the paper's cycloidal law (7) by
    default) along the path that keeps the limits at ``samples`` equally spaced times.

    Args:
        dyn_of: A callable giving the :class:`PathDynamics` at path coordinates s (M,), e.g.
            ``PathDynamics.at`` of a fine grid, or ``lambda s: path_dynamics(robot, path, s)``.
        limits: The scaled limits.
        time_law: ``"cycloidal"`` (7) or ``"quintic"``.
        samples: Number of sample times (the peaks between them are not seen: with 4001
            samples the peak of a smooth law is resolved to about 1e-7 relative).

    Returns:
        tau_min, s.
    """
    s, s1, s2 = law_samples(time_law, samples)
    rho = max_rate(dyn_of(s), limits, s1, s2)
    if not math.isfinite(rho) or rho <= 0.0:
        raise ParameterError("the limits do not bound the duration of this law along the path")
    return 1.0 / rho
