"""Sets of reals as sorted lists of disjoint closed intervals, and the solution sets of quadratic
inequalities on them: the set algebra of the time-optimal routes (:mod:`reachability`,
:mod:`time_scaling`).

A set is a list of ``(lo, hi)`` tuples with lo <= hi, sorted and disjoint; ``[]`` is empty.
"""

from __future__ import annotations

import math

__all__ = ["Intervals", "quadratic_set", "intersect", "union", "contains", "component_of"]

Intervals = list[tuple[float, float]]

#: Relative size below which a coefficient of a quadratic is treated as zero (against the
#: largest term of the quadratic over the domain): round-off of the coefficients is ~1e-15.
_NEGLIGIBLE = 1e-13


def quadratic_set(c0: float, c1: float, c2: float, top: float) -> Intervals:
    """The y in [0, top] with c0 + c1 y + c2 y^2 >= 0.

    The roots are computed in the cancellation-free form (q = -(c1 + sign(c1) sqrt(disc)) / 2,
    roots q / c2 and c0 / q); a leading coefficient below 1e-13 of the largest term over
    [0, top] is dropped (the inequality is then linear, or constant).

    Args:
        c0, c1, c2: Coefficients.
        top: Upper end of the domain, >= 0.
    """
    scale = abs(c0) + abs(c1) * top + abs(c2) * top * top
    if scale == 0.0:
        return [(0.0, top)]
    if abs(c2) * top * top <= _NEGLIGIBLE * scale:
        if abs(c1) * top <= _NEGLIGIBLE * scale:
            return [(0.0, top)] if c0 >= 0.0 else []
        root = -c0 / c1
        lo, hi = (max(root, 0.0), top) if c1 > 0.0 else (0.0, min(root, top))
        return [(lo, hi)] if lo <= hi else []
    disc = c1 * c1 - 4.0 * c2 * c0
    if disc < 0.0:
        return [(0.0, top)] if c2 > 0.0 else []
    q = -0.5 * (c1 + math.copysign(math.sqrt(disc), c1))
    r1 = q / c2
    r2 = c0 / q if q != 0.0 else r1
    r1, r2 = min(r1, r2), max(r1, r2)
    if c2 > 0.0:  # outside the roots
        out = []
        if r1 >= 0.0:
            out.append((0.0, min(r1, top)))
        if r2 <= top:
            out.append((max(r2, 0.0), top))
        return [(a, b) for a, b in out if a <= b]
    lo, hi = max(r1, 0.0), min(r2, top)
    return [(lo, hi)] if lo <= hi else []


def intersect(a: Intervals, b: Intervals) -> Intervals:
    """a ∩ b."""
    out: Intervals = []
    i = j = 0
    while i < len(a) and j < len(b):
        lo, hi = max(a[i][0], b[j][0]), min(a[i][1], b[j][1])
        if lo <= hi:
            out.append((lo, hi))
        if a[i][1] < b[j][1]:
            i += 1
        else:
            j += 1
    return out


def union(parts: list[Intervals]) -> Intervals:
    """The union of several sets, merged into disjoint intervals."""
    out: Intervals = []
    for lo, hi in sorted(iv for part in parts for iv in part):
        if out and lo <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], hi))
        else:
            out.append((lo, hi))
    return out


def contains(a: Intervals, y: float, tol: float = 0.0) -> bool:
    """Whether y lies in a (within ``tol``)."""
    return any(lo - tol <= y <= hi + tol for lo, hi in a)


def component_of(a: Intervals, y: float) -> tuple[float, float] | None:
    """The interval of a that contains y, or ``None``."""
    for lo, hi in a:
        if lo <= y <= hi:
            return lo, hi
    return None
