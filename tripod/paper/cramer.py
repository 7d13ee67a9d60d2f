"""The numerics of Cramer's rule (15): an exact rational reference solution and the study of
where Cramer's rule loses digits against LU (towards the singularity z_M -> 0).
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any

import numpy as np

from tripod.exceptions import SingularPoseError
from tripod.paper.dynamics import DEPENDENT, equation_lhs, solve_multipliers, system_matrix
from tripod.paper.geometry import kinematic_state
from tripod.parameters import Parameters

__all__ = ["exact_solve", "cramer_study"]


# ----------------------------------------------------------------------------------------------
# (15) numerics: exact reference and the Cramer study
# ----------------------------------------------------------------------------------------------
def exact_solve(A: Any, c: Any) -> np.ndarray:
    """The exact solution of A x = c for the float64 data, rounded once to float64.

    Gaussian elimination in rational arithmetic (:class:`fractions.Fraction`), so that the only
    error is the final rounding: the reference against which Cramer's rule and LU are measured.
    """
    A = np.asarray(A, dtype=float)
    c = np.asarray(c, dtype=float)
    n = A.shape[0]
    M = [[Fraction(float(A[i, j])) for j in range(n)] + [Fraction(float(c[i]))] for i in range(n)]
    for k in range(n):
        piv = next((i for i in range(k, n) if M[i][k] != 0), None)
        if piv is None:
            raise SingularPoseError("the matrix is exactly singular", measure=0.0, threshold=0.0)
        M[k], M[piv] = M[piv], M[k]
        for i in range(k + 1, n):
            if M[i][k] != 0:
                f = M[i][k] / M[k][k]
                M[i] = [a - f * b for a, b in zip(M[i], M[k], strict=True)]
    x = [Fraction(0)] * n
    for i in range(n - 1, -1, -1):
        acc = M[i][n] - sum(M[i][j] * x[j] for j in range(i + 1, n))
        x[i] = acc / M[i][i]
    return np.array([float(xi) for xi in x])


def cramer_study(params: Parameters, heights: Any = (0.9, 1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6,
                                                     1e-7, 1e-8),
                 n_rhs: int = 4, seed: int = 0) -> dict[str, np.ndarray]:
    """Where Cramer's rule (15) loses digits: towards the singularity z_M -> 0 (M in the base
    plane).

    At M = (0.05, 0.0696, z) for each height z (outside the stroke for small z, but the algebra
    is defined), the lambda-system of a motion with random velocity (0.1 m/s) and acceleration
    (1 m/s^2), and ``n_rhs`` random free-term vectors, are solved by Cramer and by LU, and
    compared with :func:`exact_solve`.

    Returns:
        dict of (K,) arrays: ``z`` (m), ``cond``, ``det``, ``lu``, ``cramer`` (largest normwise
        relative error over the right-hand sides, max|x - x_exact| / max|x_exact|).
    """
    rng = np.random.default_rng(seed)
    rows: dict[str, list[float]] = {k: [] for k in ("z", "cond", "det", "lu", "cramer")}
    for z in heights:
        p = np.array([0.05, params.y0, float(z)])
        s = kinematic_state(params, p, 0.1 * rng.standard_normal(3), rng.standard_normal(3))
        A = system_matrix(params, s.q)
        rhs = [equation_lhs(params, s.q, s.v, s.a, printed=False)[DEPENDENT]]
        rhs += [rng.standard_normal(10) for _ in range(n_rhs)]
        err = {"lu": 0.0, "cramer": 0.0}
        for c in rhs:
            x = exact_solve(A, c)
            for m in err:
                e = np.abs(solve_multipliers(A, c, method=m) - x).max() / np.abs(x).max()
                err[m] = max(err[m], float(e))
        rows["z"].append(float(z))
        rows["cond"].append(float(np.linalg.cond(A)))
        rows["det"].append(float(np.linalg.det(A)))
        rows["lu"].append(err["lu"])
        rows["cramer"].append(err["cramer"])
    return {k: np.array(v) for k, v in rows.items()}
