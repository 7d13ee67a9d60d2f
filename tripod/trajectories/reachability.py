"""Route 1 of the time-optimal law: reachability analysis on (s, s'^2).

The discretisation is that of TOPP-RA (Pham and Pham, "A new approach to time-optimal path
parameterization based on reachability analysis", IEEE T-RO 34(3), 2018): on the grid
0 = s_0 < ... < s_N = 1 the state is x_k = s'^2 at s_k and the control a constant path
acceleration u_k = s'' on [s_k, s_{k+1}], so that x_{k+1} = x_k + 2 (s_{k+1} - s_k) u_k exactly;
every limit is imposed at s_k on (x_k, u_k). Unlike TOPP-RA's constraints, which are linear in
(u, x), the forces and voltages here have a term linear in s' = sqrt(x) (the rod friction; the
back-EMF of (21), :mod:`~tripod.trajectories.path_coefficients`). In y = s' every limit at s_k,

    lo <= A u + B y^2 + C y + D <= hi,

is linear in u with a quadratic in y, so each one-step question ("for which y does some u
satisfy every limit and land in a given set?") is an intersection of quadratic inequalities in
y, solved exactly (:mod:`~tripod.trajectories.intervals`): no linearisation of the s'-terms and no
gridding of s'. Sets are unions of intervals, so a set with a hole is represented as such.

1. Backward pass: the controllable sets K_N = {0}, K_k = {y admissible at s_k: some admissible
   u_k takes x_k into K_{k+1}} -- from every y in K_k the path can still be finished at rest.
2. Forward pass: from y_0 = 0, the greedy choice of the largest x_{k+1} reachable inside
   K_{k+1}. With the limits imposed at the nodes only, a constant u_k over an interval on which
   s' grows (while accelerating from rest, say) lets the s'-terms cross the voltage limit inside
   the interval by (c + s_emf l') (s'_{k+1} - s'_k), first order in the spacing (up to 1.2 % at
   the interval ends on the packaging move with 1000 intervals). The forward pass therefore also
   imposes the limits of node k + 1 on u_k at s'_{k+1} -- at the end of the interval -- whenever
   that step stays in K_{k+1} (again quadratics in s'_{k+1}, solved exactly); where it does not
   (on the boundary of K, while braking), it takes the plain step, which can still end 0.3 %
   over a limit (``python benchmarks/time_optimal.py --study terms``). The result, a
   :class:`~tripod.trajectories.phase_profile.PhaseProfile`, keeps every limit at the start of
   every interval, and at each node the step stops on a limit (the bound of an admissible u, or
   the boundary of K_{k+1}, which is made of limits); the delivered, smoothed move is stretched
   back inside every limit (:mod:`~tripod.trajectories.time_optimal`).

The optimal duration of the grid converges from above (the end limits make the grid's problem
slightly stricter than the continuous one), linearly in the spacing;
``docs/time_optimal.md`` gives the measured convergence and the agreement with route 2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tripod.exceptions import ParameterError
from tripod.trajectories.intervals import Intervals, intersect, quadratic_set, union
from tripod.trajectories.path_coefficients import PathDynamics, PathLimits
from tripod.trajectories.phase_profile import PhaseProfile

__all__ = ["ReachabilityResult", "reachability_profile", "limit_curves"]

#: Relative tolerance of the forward pass when its step lands on the boundary of K_{k+1}: the
#: boundary is a root computed in floating point, so the two sides of the test can differ by
#: round-off (~1e-16 of the terms); 1e-10 of them is far above round-off and far below any
#: physical effect (it is a change of s'^2 by 1e-10 of its value).
_FORWARD_TOL = 1e-10

Quad = tuple[float, float, float]


@dataclass(frozen=True, eq=False)
class ReachabilityResult:
    """Route 1's result.

    Attributes:
        profile: The time-optimal :class:`PhaseProfile` of the grid.
        admissible: Per node, the set of s' (1/s) at which some s'' meets every limit.
        controllable: Per node, the controllable set K_k (s' values, 1/s).
        limits: The limits used.
        end_strict: Per interval, whether its step also meets the limits at its end (see
            ``end_limits`` of :func:`reachability_profile`).
    """

    profile: PhaseProfile
    admissible: list[Intervals]
    controllable: list[Intervals]
    limits: PathLimits
    end_strict: np.ndarray

    @property
    def duration(self) -> float:
        """The duration of the profile, s."""
        return self.profile.duration


def _node_bounds(A, B, C, D, hi, eps) -> tuple[list[Quad], list[Quad], list[Quad]]:
    """The limits of one node as u <= U(y) (upper), u >= L(y) (lower), each a quadratic
    (p0, p1, p2) in y, and pure conditions q(y) >= 0 where the limit does not involve u."""
    ups: list[Quad] = []
    lows: list[Quad] = []
    pure: list[Quad] = []
    for a, b, c, d, h in zip(A, B, C, D, hi, strict=True):
        if abs(a) <= eps:
            pure.append((h - d, -c, -b))
            pure.append((h + d, c, b))
            continue
        up = ((h - d) / a, -c / a, -b / a)
        low = ((-h - d) / a, -c / a, -b / a)
        if a > 0.0:
            ups.append(up)
            lows.append(low)
        else:
            ups.append(low)
            lows.append(up)
    return ups, lows, pure


def _value(p: Quad, y: float) -> float:
    return p[0] + (p[1] + p[2] * y) * y


def _admissible(bounds, top: float) -> Intervals:
    """The y in [0, top] at which max L(y) <= min U(y) and the pure conditions hold."""
    ups, lows, pure = bounds
    out: Intervals = [(0.0, top)]
    for U in ups:
        for L in lows:
            out = intersect(out, quadratic_set(U[0] - L[0], U[1] - L[1], U[2] - L[2], top))
            if not out:
                return out
    for q in pure:
        out = intersect(out, quadratic_set(*q, top))
    return out


def _backward(bounds, admissible: Intervals, target: Intervals, delta: float,
              top: float) -> Intervals:
    """{y in admissible: some u in [max L(y), min U(y)] has y^2 + 2 delta u in target^2}."""
    ups, lows, _ = bounds
    parts = []
    for y1, y2 in target:
        S = admissible
        for L in lows:  # y^2 + 2 delta L(y) <= y2^2
            S = intersect(S, quadratic_set(y2 * y2 - 2 * delta * L[0], -2 * delta * L[1],
                                           -1.0 - 2 * delta * L[2], top))
        for U in ups:  # y^2 + 2 delta U(y) >= y1^2
            S = intersect(S, quadratic_set(2 * delta * U[0] - y1 * y1, 2 * delta * U[1],
                                           1.0 + 2 * delta * U[2], top))
        parts.append(S)
    return union(parts)


def _incoming(bounds, x: float, delta: float, top: float) -> Intervals:
    """The y' in [0, top] at node k + 1 whose *incoming* acceleration u = (y'^2 - x) / (2 delta)
    meets the limits of node k + 1 (each a quadratic in y')."""
    ups, lows, _ = bounds
    S: Intervals = [(0.0, top)]
    for U in ups:  # (y'^2 - x) / (2 delta) <= U(y')
        S = intersect(S, quadratic_set(2 * delta * U[0] + x, 2 * delta * U[1],
                                       2 * delta * U[2] - 1.0, top))
    for L in lows:  # (y'^2 - x) / (2 delta) >= L(y')
        S = intersect(S, quadratic_set(-x - 2 * delta * L[0], -2 * delta * L[1],
                                       1.0 - 2 * delta * L[2], top))
    return S


def _forward_step(bounds, nxt, y: float, target: Intervals, delta: float) -> tuple[float, bool]:
    """The largest x' = y'^2 in target^2 reachable from y with an admissible u; with ``nxt`` (the
    next node's bounds), u must also meet the next node's limits at y' (the end of the
    interval). Returns (x', strict): ``strict`` is False when no step meets the end limits
    inside ``target`` and the step meets the limits at the start of the interval only."""
    ups, lows, _ = bounds
    x = y * y
    umax = min((_value(U, y) for U in ups), default=math.inf)
    umin = max((_value(L, y) for L in lows), default=-math.inf)
    top = max(hi for _, hi in target)
    lo_x = x + 2 * delta * umin
    hi_x = x + 2 * delta * umax
    scale = x + top * top + 2 * delta * (abs(umin) + abs(umax) if math.isfinite(umin + umax)
                                         else 0.0)
    tol = _FORWARD_TOL * scale
    if nxt is not None and hi_x >= max(lo_x, 0.0):
        reach = [(math.sqrt(max(lo_x, 0.0)), math.sqrt(hi_x))]
        S = intersect(intersect(reach, target), _incoming(nxt, x, delta, top))
        if S:
            return S[-1][1] ** 2, True
    best = None
    for y1, y2 in target:
        lo = max(lo_x, y1 * y1)
        hi = min(hi_x, y2 * y2)
        if lo <= hi + tol:
            cand = min(max(hi, y1 * y1), y2 * y2)
            best = cand if best is None else max(best, cand)
    if best is None:
        raise ParameterError(
            "the forward pass of the reachability analysis left the controllable sets "
            "(an inconsistent set of limits; report it with the path)")
    return max(best, 0.0), nxt is None


def reachability_profile(dyn: PathDynamics, limits: PathLimits, *, end_limits: bool = True
                         ) -> ReachabilityResult:
    """The time-optimal law of the grid of ``dyn`` by controllable sets and a greedy forward pass.

    Args:
        dyn: The path's coefficients at the grid nodes (:func:`~tripod.trajectories.
            path_dynamics.path_dynamics` on e.g. :func:`~tripod.trajectories.path_coefficients.
            path_grid`).
        limits: The scaled limits.
        end_limits: Also impose, in the forward pass, the limits of node k + 1 on the
            acceleration of interval k (at the end of the interval, where s' has changed), when
            the controllable set admits it (see the module docstring); ``False``: the plain
            TOPP-RA forward pass.

    Returns:
        The :class:`ReachabilityResult`.

    Raises:
        ParameterError: the path cannot be held at rest within the limits at some node (the
            margin is too small for the gravity load), or it cannot be run from rest to rest.
    """
    A, B, C, D, hi = dyn.limit_rows(limits)
    n = dyn.s.size
    eps = 1e-9 * float(np.abs(A).max())
    caps = dyn.speed_cap(limits)
    top = float(np.max(caps[np.isfinite(caps)], initial=0.0))
    caps = np.where(np.isfinite(caps), caps, 2.0 * top + 1.0)
    bounds = [_node_bounds(A[k], B[k], C[k], D[k], hi[k], eps) for k in range(n)]
    admissible = [_admissible(bounds[k], float(caps[k])) for k in range(n)]
    for k in (0, n - 1):
        if not admissible[k] or admissible[k][0][0] > 0.0:
            raise ParameterError(f"the path cannot be held at rest at s = {dyn.s[k]:.6g} within "
                                 f"the limits at margin {limits.margin:g}: increase 'margin'")
    delta = np.diff(dyn.s)
    controllable: list[Intervals] = [[]] * n
    controllable[-1] = intersect(admissible[-1], [(0.0, 0.0)])
    for k in range(n - 2, -1, -1):
        controllable[k] = _backward(bounds[k], admissible[k], controllable[k + 1],
                                    float(delta[k]), float(caps[k]))
        if not controllable[k]:
            raise ParameterError(f"no motion from s = {dyn.s[k]:.6g} ends at rest within the "
                                 f"limits at margin {limits.margin:g}")
    if controllable[0][0][0] > 0.0:
        raise ParameterError(f"the path cannot start from rest within the limits at margin "
                             f"{limits.margin:g}")
    y = np.zeros(n)
    strict = np.zeros(n - 1, dtype=bool)
    for k in range(n - 1):
        x1, strict[k] = _forward_step(bounds[k], bounds[k + 1] if end_limits else None,
                                      float(y[k]), controllable[k + 1], float(delta[k]))
        y[k + 1] = math.sqrt(x1)
    y[-1] = 0.0
    return ReachabilityResult(PhaseProfile(dyn.s.copy(), y, "reachability"), admissible,
                              controllable, limits, strict)


def limit_curves(dyn: PathDynamics, limits: PathLimits) -> dict[str, np.ndarray]:
    """The largest s' (1/s) admitted at each node by each kind of limit alone, and by all.

    ``"rod speed"``: m v_max / max |l_i'|; ``"force"`` and ``"voltage"``: the top of the set of
    s' at which some s'' keeps the three forces (the three voltages) within their limits;
    ``"all"``: the top of the admissible set of :func:`reachability_profile` (the maximum
    velocity curve). NaN where a kind does not bound s' below the largest speed cap of the path
    times 10 (the plot's range).
    """
    A, B, C, D, hi = dyn.limit_rows(limits)
    caps = dyn.speed_cap(limits)
    top = 10.0 * float(np.max(caps[np.isfinite(caps)], initial=1.0))
    eps = 1e-9 * float(np.abs(A).max())
    out = {"rod speed": np.where(np.isfinite(caps), caps, np.nan)}
    for name, cols in (("force", slice(0, 3)), ("voltage", slice(3, 6)), ("all", slice(0, 6))):
        curve = np.full(dyn.s.size, np.nan)
        for k in range(dyn.s.size):
            cap = float(caps[k]) if name == "all" and np.isfinite(caps[k]) else top
            S = _admissible(_node_bounds(A[k, cols], B[k, cols], C[k, cols], D[k, cols],
                                         hi[k, cols], eps), cap)
            if S and (name == "all" or S[-1][1] < top):
                curve[k] = S[-1][1]
        out[name] = curve
    return out
