"""A time law given in the phase plane (s, s'), and its smoothed, stretched version.

:class:`PhaseProfile` is what both time-optimal routes return: the path speed s' at the nodes
s_0 = 0 < s_1 < ... < s_N = 1, with x = s'^2 linear in s between nodes, i.e. a constant path
acceleration s''_k = (s'_{k+1}^2 - s'_k^2) / (2 (s_{k+1} - s_k)) on each interval. In time this
is exact and closed-form: the interval takes dt_k = 2 (s_{k+1} - s_k) / (s'_k + s'_{k+1}), s(t)
is quadratic on it and s'(t) linear. Such a law is once continuously differentiable; its s''
jumps where the optimal control switches (it is bang-bang in places).

:class:`SmoothedTimeLaw` makes it twice continuously differentiable, rest-to-rest with zero
s'' at both ends, and optionally a little slower:

    s_w(t) = (1/w) integral_{t-w}^{t} s(tau) dtau,   sigma(t) = s_w(t / k),

with s extended by 0 before t = 0 and by 1 after its duration T. Then
s_w' = (s(t) - s(t - w)) / w and s_w'' = (s'(t) - s'(t - w)) / w, continuous because s' is;
s_w' = s_w'' = 0 at t = 0 and at t = T + w; s_w is increasing from 0 to 1. The box filter of
width w adds exactly w to the duration; the stretch k (a uniform slow-down when k > 1) restores
the limits that the filter may have crossed. The duration of sigma is k (T + w). Everything is
evaluated in closed form (piecewise polynomials), vectorised over times.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from tripod.exceptions import ParameterError

__all__ = ["PhaseProfile", "SmoothedTimeLaw"]


@dataclass(frozen=True, eq=False)
class PhaseProfile:
    """A rest-to-rest time law of a path as s' at nodes in s (x = s'^2 linear between them).

    Attributes:
        s: Nodes, (N + 1,), from 0 to 1, increasing.
        sdot: s' at the nodes, (N + 1,) 1/s, >= 0, zero at both ends.
        route: Which computation produced it (``"reachability"``, ``"transcription"``, ...).
    """

    s: np.ndarray
    sdot: np.ndarray
    route: str = ""
    _t: np.ndarray = field(init=False, repr=False)
    _S: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        s = np.asarray(self.s, dtype=float)
        y = np.asarray(self.sdot, dtype=float)
        if s.ndim != 1 or y.shape != s.shape or s.size < 2:
            raise ParameterError("a PhaseProfile needs s and sdot of the same shape (N + 1,)")
        if s[0] != 0.0 or s[-1] != 1.0 or np.any(np.diff(s) <= 0.0):
            raise ParameterError("the nodes s of a PhaseProfile must increase from 0 to 1")
        if not np.all(np.isfinite(y)) or np.any(y < 0.0):
            raise ParameterError("the path speeds sdot of a PhaseProfile must be finite and >= 0")
        pair = y[:-1] + y[1:]
        if np.any(pair <= 0.0):
            k = int(np.argmin(pair))
            raise ParameterError(f"the profile stops inside the path (s' = 0 at s = {s[k]:.6g} "
                                 f"and {s[k + 1]:.6g}): its duration is infinite")
        object.__setattr__(self, "s", s)
        object.__setattr__(self, "sdot", y)
        dt = 2.0 * np.diff(s) / pair
        t = np.concatenate([[0.0], np.cumsum(dt)])
        u = self.sddot
        # S(t) = integral of s from 0 to t, at the nodes
        S = np.concatenate([[0.0], np.cumsum(s[:-1] * dt + y[:-1] * dt**2 / 2 + u * dt**3 / 6)])
        object.__setattr__(self, "_t", t)
        object.__setattr__(self, "_S", S)

    @property
    def sddot(self) -> np.ndarray:
        """s'' on each interval, (N,) 1/s^2."""
        y = self.sdot
        return (y[1:] ** 2 - y[:-1] ** 2) / (2.0 * np.diff(self.s))

    @property
    def times(self) -> np.ndarray:
        """Time at each node, (N + 1,) s."""
        return self._t

    @property
    def duration(self) -> float:
        """Total time, s."""
        return float(self._t[-1])

    def evaluate(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """s, s', s'' and S = integral_0^t s at the times ``t`` (any reals; s = 0 before 0 and
        1 after the duration, at rest), each (M,).

        At a node, s'' is that of the interval that starts there (0 at the last node).
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        T = self.duration
        tc = np.clip(t, 0.0, T)
        k = np.clip(np.searchsorted(self._t, tc, side="right") - 1, 0, self.s.size - 2)
        tau = tc - self._t[k]
        u = self.sddot[k]
        y = self.sdot[k]
        s = self.s[k] + y * tau + 0.5 * u * tau * tau
        sd = y + u * tau
        S = self._S[k] + self.s[k] * tau + 0.5 * y * tau * tau + u * tau**3 / 6.0
        before, after = t < 0.0, t >= T
        s = np.where(before, 0.0, np.where(after, 1.0, np.clip(s, 0.0, 1.0)))
        sd = np.where(before | after, 0.0, sd)
        sdd = np.where(before | after, 0.0, u)
        S = np.where(before, 0.0, np.where(after, self._S[-1] + (t - T), S))
        return s, sd, sdd, S


@dataclass(frozen=True, eq=False)
class SmoothedTimeLaw:
    """sigma(t) = s_w(t / k): a :class:`PhaseProfile` box-filtered over ``window`` s, then
    slowed down uniformly by ``stretch`` (see the module docstring).

    Attributes:
        profile: The filtered profile.
        window: Width w of the box filter, s (> 0).
        stretch: Uniform slow-down k (> 0; below 1 it is a speed-up).
    """

    profile: PhaseProfile
    window: float
    stretch: float = 1.0

    def __post_init__(self) -> None:
        w, k = float(self.window), float(self.stretch)
        if not (math.isfinite(w) and w > 0.0):
            raise ParameterError(f"parameter 'window' must be a duration > 0 s, got {w!r}")
        if not (math.isfinite(k) and k > 0.0):
            raise ParameterError(f"parameter 'stretch' must be > 0, got {k!r}")
        object.__setattr__(self, "window", w)
        object.__setattr__(self, "stretch", k)

    @property
    def filtered_duration(self) -> float:
        """T + w, s: the duration before the stretch."""
        return self.profile.duration + self.window

    @property
    def duration(self) -> float:
        """k (T + w), s."""
        return self.stretch * self.filtered_duration

    def filtered(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """s_w, s_w', s_w'' (1, 1/s, 1/s^2) at times ``t`` in [0, T + w] (before the stretch)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        w = self.window
        s1, sd1, _, S1 = self.profile.evaluate(t)
        s0, sd0, _, S0 = self.profile.evaluate(t - w)
        s = np.clip((S1 - S0) / w, 0.0, 1.0)
        sd = (s1 - s0) / w
        sdd = (sd1 - sd0) / w
        rest0, rest1 = t <= 0.0, t >= self.filtered_duration
        s = np.where(rest0, 0.0, np.where(rest1, 1.0, s))
        sd = np.where(rest0 | rest1, 0.0, sd)
        sdd = np.where(rest0 | rest1, 0.0, sdd)
        return s, sd, sdd

    def evaluate(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """sigma, sigma', sigma'' at times ``t`` in [0, duration] (1, 1/s, 1/s^2)."""
        k = self.stretch
        t = np.asarray(t, dtype=float)
        # the end exactly at rest: t = duration maps onto T + w, not onto its round-off
        s, sd, sdd = self.filtered(np.where(t >= self.duration, self.filtered_duration, t / k))
        return s, sd / k, sdd / (k * k)

    def with_stretch(self, stretch: float) -> SmoothedTimeLaw:
        """The same filtered law with another stretch."""
        return SmoothedTimeLaw(self.profile, self.window, stretch)
