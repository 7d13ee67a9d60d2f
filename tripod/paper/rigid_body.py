"""An independent rigid-body model of the mechanism for either order of the gripper's joints: the
reference against which the paper's energies and its equation (13) are judged in the paper's
own joint order.

No formula of the paper is used: the kinetic energy is summed over the bodies from their angular
velocities and centre-of-mass velocities, the potential energy from the heights of the centres
of mass (z down, ``docs/conventions.md`` section 1), and the generalized forces of the node and
gripper coordinates come from Lagrange's equations by differentiation of those energies. Two
joint orders (:data:`ORDERS`):

* ``"project"``: ``docs/conventions.md`` section 1, gamma (node, about world y) -> psi (link 5,
  about the node's y) -> alpha (link 6, about link 5's x) -> beta (link 7 and the payload, about
  the gripper axis); gripper axis Ry(gamma) Ry(psi) Rx(alpha) e_z.
* ``"paper"``: the order the paper's (6) and its potential energy are written in, gamma ->
  alpha (link 5, about the node's x) -> psi (link 6, about link 5's y) -> beta; gripper axis
  Ry(gamma) Rx(alpha) Ry(psi) e_z.

Principal inertias use the paper's labels (keys of :func:`tripod.paper.energy.gripper_inertias`,
default the isotropic ones of the parameter set). In the paper's order its formulas fix the
labels: link 5 has I_5z about its alpha axis, I_5x about the gamma axis (at alpha = 0) and I_5y
about the third; link 6 has I_6z about its psi axis and I_6x about the gripper axis; link 7 with
the payload has I_betaz about the gripper axis. In the project's order link 5 and link 6 carry
I_*x, I_*y, I_*z about their own x, y, z. The node turns about y only (inertia I_4z there).
The centres of mass of link 6, link 7 and the payload lie on the gripper axis at l_c6, l_c7,
l_cw below M; link 5's is at M.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from tripod.model.kinematics import as_finite_vector, rot_x, rot_y, rot_z
from tripod.paper._index import AL, BE, DEL, PHI, PSI, G, L
from tripod.paper.energy import gripper_inertias, polarized_matrix
from tripod.parameters import Parameters

__all__ = [
    "GRIPPER_ROWS",
    "ORDERS",
    "gripper_axis",
    "kinetic_energy",
    "potential_energy",
    "mass_matrix",
    "gripper_generalized_forces",
]

#: The joint orders of the gripper (see the module docstring).
ORDERS = ("project", "paper")

#: The paper coordinates whose Lagrange equations :func:`gripper_generalized_forces` returns, in
#: its order: gamma (whose right side is lambda_10), psi, alpha, beta (the servo torques).
GRIPPER_ROWS = (G, PSI, AL, BE)

_EX, _EY, _EZ = np.eye(3)


def _check_order(order: str) -> None:
    if order not in ORDERS:
        raise ValueError(f"order must be one of {ORDERS}, got {order!r}")


def _gripper_bodies(q: np.ndarray, v: np.ndarray, order: str, ig: dict[str, float]):
    """Links 5, 6, 7 (+ payload): (rotation, world angular velocity, principal inertias on the
    body axes) each, and link 6's angular velocity and the gripper axis."""
    g, psi, al, be = q[G], q[PSI], q[AL], q[BE]
    dg, dps, dal, dbe = v[G], v[PSI], v[AL], v[BE]
    R4 = rot_y(g)
    w4 = dg * _EY
    if order == "project":
        R5 = R4 @ rot_y(psi)
        w5 = w4 + dps * (R4 @ _EY)
        R6 = R5 @ rot_x(al)
        w6 = w5 + dal * (R5 @ _EX)
        i5 = (ig["I5x"], ig["I5y"], ig["I5z"])
        i6 = (ig["I6x"], ig["I6y"], ig["I6z"])
    else:
        R5 = R4 @ rot_x(al)
        w5 = w4 + dal * (R4 @ _EX)
        R6 = R5 @ rot_y(psi)
        w6 = w5 + dps * (R5 @ _EY)
        i5 = (ig["I5z"], ig["I5x"], ig["I5y"])
        i6 = (ig["I6y"], ig["I6z"], ig["I6x"])
    axis = R6 @ _EZ
    R7 = R6 @ rot_z(be)
    w7 = w6 + dbe * axis
    i7 = (ig["Ibx"], ig["Iby"], ig["Ibz"])
    return ((R5, w5, i5), (R6, w6, i6), (R7, w7, i7)), w6, axis


def gripper_axis(q: Any, *, order: str) -> np.ndarray:
    """The unit gripper axis (world frame) of paper coordinates ``q`` (16,) in joint ``order``."""
    _check_order(order)
    q = as_finite_vector(q, "q", 16)
    first, second = (rot_y(q[PSI]), rot_x(q[AL])) if order == "project" else (rot_x(q[AL]), rot_y(q[PSI]))
    return rot_y(q[G]) @ first @ second @ _EZ


def _legs_kinetic(params: Parameters, q: np.ndarray, v: np.ndarray) -> float:
    """Housings and rods: 0.5 I_k |w_t|^2 + 0.5 m_rod |v_c|^2 + 0.5 I_r |w_t|^2 per leg."""
    T = 0.0
    for i in range(3):
        d, ph, ll = q[DEL][i], q[PHI][i], q[L][i]
        dd, dph, dl = v[DEL][i], v[PHI][i], v[L][i]
        R = rot_x(ph) @ rot_y(d)
        w = dph * _EX + dd * (rot_x(ph) @ _EY)
        wb = R.T @ w
        transverse = wb[0] ** 2 + wb[1] ** 2
        u = R @ _EZ
        vc = dl * u + (ll - 0.5 * params.l0) * np.cross(w, u)
        T += 0.5 * (params.I_k + params.I_r) * transverse + 0.5 * params.m_rod * float(vc @ vc)
    return T


def _gripper_kinetic(params: Parameters, q: np.ndarray, v: np.ndarray, order: str,
                     ig: dict[str, float]) -> float:
    """The node and gripper part of T beyond 0.5 M |v_M|^2: the rotations and the c.o.m. offsets."""
    T = 0.5 * ig["I4z"] * v[G] ** 2
    bodies, w6, axis = _gripper_bodies(q, v, order, ig)
    for R, w, inertia in bodies:
        wb = R.T @ w
        T += 0.5 * float(wb @ (np.asarray(inertia) * wb))
    vm = v[6:9]
    for m, lc in ((params.m6, params.l_c6), (params.m7, params.l_c7), (params.m_w, params.l_cw)):
        offset = lc * np.cross(w6, axis)          # c.o.m. velocity relative to M
        T += m * float(vm @ offset) + 0.5 * m * float(offset @ offset)
    return T


def kinetic_energy(params: Parameters, q: Any, v: Any, *, order: str,
                   inertias: dict[str, float] | None = None) -> float:
    """The kinetic energy of the whole mechanism from its bodies, J.

    Args:
        params: Parameter set.
        q, v: Paper coordinates and rates (16,).
        order: ``"project"`` or ``"paper"`` (:data:`ORDERS`).
        inertias: Principal inertias by the keys of :func:`tripod.paper.energy.gripper_inertias`
            (default the isotropic ones of ``params``).
    """
    _check_order(order)
    q, v = as_finite_vector(q, "q", 16), as_finite_vector(v, "v", 16)
    ig = gripper_inertias(params) if inertias is None else inertias
    vm = v[6:9]
    return (_legs_kinetic(params, q, v) + 0.5 * params.total_node_mass * float(vm @ vm)
            + _gripper_kinetic(params, q, v, order, ig))


def _gripper_potential(params: Parameters, q: np.ndarray, order: str) -> float:
    return -params.gripper_moment * params.g * float(gripper_axis(q, order=order)[2])


def potential_energy(params: Parameters, q: Any, *, order: str) -> float:
    """The potential energy from the heights of the centres of mass (z down), J."""
    _check_order(order)
    q = as_finite_vector(q, "q", 16)
    g = params.g
    legs = sum((0.5 * params.m_housing * params.l0 + params.m_rod * (q[L][i] - 0.5 * params.l0))
               * g * (rot_x(q[PHI][i]) @ rot_y(q[DEL][i]) @ _EZ)[2] for i in range(3))
    return -params.total_node_mass * g * q[8] + _gripper_potential(params, q, order) - legs


def mass_matrix(params: Parameters, q: Any, *, order: str,
                inertias: dict[str, float] | None = None) -> np.ndarray:
    """The 16x16 mass matrix of :func:`kinetic_energy` (polarization, exact for a quadratic T)."""
    _check_order(order)
    q = as_finite_vector(q, "q", 16)
    return polarized_matrix(lambda w: kinetic_energy(params, q, w, order=order, inertias=inertias))


def gripper_generalized_forces(params: Parameters, q: Any, v: Any, a: Any, *, order: str,
                               inertias: dict[str, float] | None = None,
                               step: float = 1e-5) -> np.ndarray:
    """Lagrange's equations of the node and gripper coordinates: the efforts they need, (4,).

    Q_k = d/dt dT/dq'_k - dT/dq_k + dP/dq_k for k = gamma, psi, alpha, beta
    (:data:`GRIPPER_ROWS`). Only the constraint f_10 involves these coordinates (df_10/dgamma = 1),
    and gamma is not driven, so by (5) the gamma entry is lambda_10 and the others are the servo
    torques T_psi, T_alpha, T_beta (N m). The legs' energies do not depend on these coordinates
    and are left out. The momentum dT/dq'_k is exact (T is quadratic in the rates); its time
    derivative and dT/dq_k, dP/dq_k are central differences of step ``step``
    (truncation ~ step^2, cancellation ~ eps / step: ~1e-10 N m at the default).

    Args:
        params: Parameter set.
        q, v, a: Paper coordinates, rates and accelerations (16,) of a consistent motion.
        order: ``"project"`` or ``"paper"``.
        inertias: Principal inertias (default: the isotropic ones of ``params``).
        step: Difference step (rad, m and s-scaled along ``v``).
    """
    _check_order(order)
    q, v, a = (as_finite_vector(x, n, 16) for x, n in ((q, "q"), (v, "v"), (a, "a")))
    ig = gripper_inertias(params) if inertias is None else inertias

    def T(qq: np.ndarray, vv: np.ndarray) -> float:
        return _gripper_kinetic(params, qq, vv, order, ig)

    def momentum(qq: np.ndarray, vv: np.ndarray, k: int) -> float:
        e = np.zeros(16)
        e[k] = 1.0
        return 0.5 * (T(qq, vv + e) - T(qq, vv - e))

    def diff(f: Callable[[np.ndarray], float], direction: np.ndarray) -> float:
        return (f(q + step * direction) - f(q - step * direction)) / (2.0 * step)

    out = np.empty(len(GRIPPER_ROWS))
    for j, k in enumerate(GRIPPER_ROWS):
        e = np.zeros(16)
        e[k] = 1.0
        dmomentum = diff(lambda qq, k=k: momentum(qq, v, k), v) + momentum(q, a, k)
        out[j] = (dmomentum - diff(lambda qq: T(qq, v), e)
                  + diff(lambda qq: _gripper_potential(params, qq, order), e))
    return out
