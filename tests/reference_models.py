"""Independent reference models of the tripod that do not use Pinocchio.

They exist to verify the project's Pinocchio dynamics by routes that share no code with it. Only
the parameter set (:class:`tripod.parameters.Parameters`, plain numbers) is shared.

Conventions (``docs/conventions.md`` section 1): z points down, gravity is +g along +z; base points
A = (0, OA, 0), B = (OB, 0, 0), C = (-OB, 0, 0) of legs 1, 2, 3; Cardan joint
R_i = Rx(phi_i) Ry(delta_i) with leg axis u_i = (sin d, -cos d sin p, cos d cos p); F_i > 0
lengthens leg i; rod friction -xi dl_i/dt on l_i.

Two routes are provided:

* **Lagrange** (symbolic, sympy): the independent coordinates are p = (x, y, z) of M
  (``reduced``) or (x, y, z, psi, alpha, beta) (``full``). The leg lengths and Cardan angles are
  closed-form functions of p: l_i = |p - P_i|, u_i = (p - P_i)/l_i, delta_i = asin(u_x),
  phi_i = atan2(-u_y, u_z). T and V are written in those angles (the structure of the paper's (6),
  re-derived) and Q = d/dt dT/d(dq) - dT/dq + dV/dq is differentiated symbolically and lambdified
  once (cached). Virtual power of the actuators and of the friction gives, with J = dl/dp (rows
  u_i^T), Q_p = J^T (F - xi dl/dt), hence F = J^{-T} Q_p + xi dl/dt; for ``full`` the servo
  torques are the generalized forces on psi, alpha, beta: T_servo = Q_theta.
* **Newton-Euler** (numeric vector mechanics, ``reduced`` only): moment balance of each leg about
  its pivot, the rod's axial force balance and the node's point-mass balance, solved for the
  actuator forces and the rod-end forces at M.

Leg model (both routes): housing of mass m_housing with c.o.m. at l0/2 from the pivot and
transverse inertia I_k about the pivot; rod of mass m_rod with c.o.m. at l_i - l0/2 from the pivot
and transverse central inertia I_r; both axial inertias zero. Then the legs' rotational kinetic
energy is 0.5 I |du/dt|^2 with |du/dt|^2 = ddelta^2 + dphi^2 cos^2 delta, and the Cardan joint's
reaction torque (along Rx(phi) e_z, which has the component cos(delta) along u) vanishes, because
nothing else applies a moment about the leg axis (M is a ball joint, the axial inertias are 0).

Full model extras: node (m4, central inertia I_node, rotating with gamma = atan(x/z) about world
y), gripper link 5 (m5 at M, rotating with gamma + psi about y), link 6, link 7 and payload with
c.o.m. on the gripper axis a = Ry(gamma) Ry(psi) Rx(alpha) Rz(beta) e_z at l_c6, l_c7, l_cw below
M. Link 6's orientation is Ry(gamma + psi) Rx(alpha); link 7 and the payload add Rz(beta). All
node and gripper central inertias are isotropic (``docs/conventions.md`` section 2), so their
rotational energy is 0.5 I |omega|^2 in any frame.

Example:
    >>> import numpy as np
    >>> from reference_models import ReferenceTripod
    >>> ref = ReferenceTripod()
    >>> F = ref.inverse_dynamics(np.array([0.03, 0.07, 0.87]), np.zeros(3), np.zeros(3)).F
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import sympy as sp
from hypothesis import strategies as st

from tripod.parameters import Parameters

__all__ = [
    "ReferenceResult",
    "ReferenceTripod",
    "newton_euler_reduced",
    "packaging_trajectory",
    "gripper_axis",
    "length_jacobian",
    "constructive_angle",
    "in_workspace",
    "workspace_points",
]

_LEG_PARAMS = ("m_housing", "m_rod", "I_k", "I_r", "l0", "g")
_GRIPPER_PARAMS = ("m4", "m5", "m6", "m7", "m_w", "l_c6", "l_c7", "l_cw",
                   "I_node", "I_5", "I_6", "I_7", "I_w", "g")
_HALF = sp.Rational(1, 2)


def _lagrange(T: sp.Expr, V: sp.Expr, q, qd, qdd) -> list[sp.Expr]:
    """Q_k = d/dt dT/d(qd_k) - dT/dq_k + dV/dq_k, with d/dt expanded by the chain rule."""
    n = len(q)
    out = []
    for k in range(n):
        p_k = sp.diff(T, qd[k])
        ddt = sum(sp.diff(p_k, q[j]) * qd[j] + sp.diff(p_k, qd[j]) * qdd[j] for j in range(n))
        out.append(ddt - sp.diff(T, q[k]) + sp.diff(V, q[k]))
    return out


@functools.lru_cache(maxsize=None)
def _leg_functions():
    """Lambdified (Q_leg, T_leg, V_leg) of one leg in r = p - P_i (its base point), v = dp, a = ddp.

    Returns:
        A callable ``f(r, v, a, params) -> [Q (3 items), T, V]``, ``params`` in
        ``_LEG_PARAMS`` order.
    """
    r = sp.symbols("rx ry rz", real=True)
    v = sp.symbols("vx vy vz", real=True)
    a = sp.symbols("ax ay az", real=True)
    m_h, m_r, i_k, i_r, l0, g = sp.symbols(" ".join(_LEG_PARAMS), real=True)
    length = sp.sqrt(r[0] ** 2 + r[1] ** 2 + r[2] ** 2)
    u = [c / length for c in r]
    delta = sp.asin(u[0])
    phi = sp.atan2(-u[1], u[2])

    def rate(f):
        return sum(sp.diff(f, r[k]) * v[k] for k in range(3))

    d_delta, d_phi, d_length = rate(delta), rate(phi), rate(length)
    w2 = d_delta ** 2 + d_phi ** 2 * sp.cos(delta) ** 2          # |du/dt|^2
    rod_arm = length - l0 / 2                                     # pivot -> rod c.o.m.
    # housing about its fixed pivot + rod (central inertia + c.o.m. translation)
    T = _HALF * (i_k + i_r + m_r * rod_arm ** 2) * w2 + _HALF * m_r * d_length ** 2
    # z points down: V = -g * sum m z_com, z_com = arm * cos(delta) cos(phi)
    V = -g * (m_h * l0 / 2 + m_r * rod_arm) * sp.cos(delta) * sp.cos(phi)
    Q = _lagrange(T, V, r, v, a)
    return sp.lambdify([r, v, a, (m_h, m_r, i_k, i_r, l0, g)], [*Q, T, V], "numpy", cse=True)


def gripper_axis(gamma, psi, alpha, beta):
    """World direction of the gripper's long axis, Ry(gamma) Ry(psi) Rx(alpha) Rz(beta) e_z.

    Works for numbers, numpy arrays and sympy expressions.

    Returns:
        The three components (list), a unit vector pointing down at zero angles.
    """
    del beta  # Rz(beta) e_z = e_z
    cos, sin = (sp.cos, sp.sin) if isinstance(gamma + psi + alpha, sp.Basic) else (np.cos, np.sin)
    th = gamma + psi
    return [cos(alpha) * sin(th), -sin(alpha), cos(alpha) * cos(th)]


@functools.lru_cache(maxsize=None)
def _gripper_functions():
    """Lambdified (Q, T, V) of the node, gripper links and payload of the ``full`` model.

    Coordinates q = (x, y, z, psi, alpha, beta). The point masses m4 and m5 at M are included here.

    Returns:
        A callable ``f(q, qd, qdd, params) -> [Q (6 items), T, V]``, ``params`` in
        ``_GRIPPER_PARAMS`` order.
    """
    q = sp.symbols("x y z psi alpha beta", real=True)
    qd = sp.symbols("dx dy dz dpsi dalpha dbeta", real=True)
    qdd = sp.symbols("ddx ddy ddz ddpsi ddalpha ddbeta", real=True)
    (m4, m5, m6, m7, m_w, l_c6, l_c7, l_cw, i_node, i_5, i_6, i_7, i_w, g) = sp.symbols(
        " ".join(_GRIPPER_PARAMS), real=True)
    x, y, z, psi, alpha, beta = q
    p = sp.Matrix([x, y, z])
    gamma = sp.atan2(x, z)  # = atan(x/z) for z > 0, f10 of (4)

    def rate(f):
        return sum(sp.diff(f, q[k]) * qd[k] for k in range(6))

    th = gamma + psi
    c, s = sp.cos, sp.sin
    axis = sp.Matrix(gripper_axis(gamma, psi, alpha, beta))
    e_y = sp.Matrix([0, 1, 0])
    x_moved = sp.Matrix([c(th), 0, -s(th)])            # Ry(th) e_x: link 6's alpha axis
    w4 = rate(gamma) * e_y
    w5 = rate(th) * e_y
    w6 = w5 + qd[4] * x_moved
    w7 = w6 + qd[5] * axis

    def sq(vec):
        return (vec.T * vec)[0, 0]

    def point_rate(pt):
        return sp.Matrix([rate(comp) for comp in pt])

    v_m = sp.Matrix(qd[:3])
    T = _HALF * (m4 + m5) * sq(v_m) + _HALF * i_node * sq(w4) + _HALF * i_5 * sq(w5)
    V = -g * (m4 + m5) * z
    for mass, arm, inertia, omega in ((m6, l_c6, i_6, w6), (m7, l_c7, i_7, w7),
                                      (m_w, l_cw, i_w, w7)):
        com = p + arm * axis
        T += _HALF * mass * sq(point_rate(com)) + _HALF * inertia * sq(omega)
        V += -g * mass * com[2]
    Q = _lagrange(T, V, q, qd, qdd)
    return sp.lambdify([q, qd, qdd, (m4, m5, m6, m7, m_w, l_c6, l_c7, l_cw, i_node, i_5, i_6, i_7,
                                     i_w, g)], [*Q, T, V], "numpy", cse=True)


def constructive_angle(p, dp=None, ddp=None) -> tuple[float, float, float]:
    """gamma = atan(x/z) (f10 of (4), z > 0) and its first and second time derivatives.

    Returns:
        (gamma, dgamma, ddgamma) in rad, rad/s, rad/s^2 (rates 0 when dp/ddp are None).
    """
    x, _, z = (float(c) for c in p)
    xd, _, zd = (0.0, 0.0, 0.0) if dp is None else (float(c) for c in dp)
    xdd, _, zdd = (0.0, 0.0, 0.0) if ddp is None else (float(c) for c in ddp)
    rho2 = x * x + z * z
    num = xd * z - x * zd                       # d/dt of atan2(x, z) = num / rho2
    gd = num / rho2
    gdd = ((xdd * z - x * zdd) * rho2 - num * 2.0 * (x * xd + z * zd)) / rho2 ** 2
    return float(np.arctan2(x, z)), gd, gdd


def length_jacobian(params: Parameters, p):
    """Leg lengths l (3,) and J = dl/dp (3, 3) with rows u_i^T."""
    p = np.asarray(p, dtype=float)
    r = p[None, :] - np.asarray(params.base_points)
    lengths = np.linalg.norm(r, axis=1)
    return lengths, r / lengths[:, None]


@dataclass(frozen=True)
class ReferenceResult:
    """Independent inverse dynamics at one state.

    Attributes:
        F: Actuator forces (3,), N, friction included, > 0 lengthens the leg.
        servo_torques: (T_psi, T_alpha, T_beta), N m, for ``full``; ``None`` for ``reduced``.
        Q: Generalized forces d/dt dT/d(dq) - dT/dq + dV/dq in the independent coordinates.
        lengths: l (3,), m.
        length_rates: dl/dt (3,), m/s.
    """

    F: np.ndarray
    servo_torques: np.ndarray | None
    Q: np.ndarray
    lengths: np.ndarray
    length_rates: np.ndarray


class ReferenceTripod:
    """Lagrange's equations in the independent coordinates, derived symbolically (no Pinocchio).

    Args:
        variant: ``"reduced"`` (coordinates p of M, everything below M lumped at M) or ``"full"``
            (coordinates p and the gripper angles psi, alpha, beta).
        params: Parameter set (default: v1).
    """

    def __init__(self, variant: str = "reduced", params: Parameters | None = None):
        if variant not in ("reduced", "full"):
            raise ValueError(f"variant must be 'reduced' or 'full', got {variant!r}")
        self.variant = variant
        self.params = Parameters() if params is None else params
        self._leg = _leg_functions()
        self._leg_args = tuple(getattr(self.params, n) for n in _LEG_PARAMS)
        if variant == "full":
            self._grip = _gripper_functions()
            self._grip_args = tuple(getattr(self.params, n) for n in _GRIPPER_PARAMS)

    # --- kinematics ------------------------------------------------------------------------
    def lengths(self, p) -> np.ndarray:
        """Leg lengths l_i = |p - P_i|, m."""
        return length_jacobian(self.params, p)[0]

    def jacobian(self, p) -> np.ndarray:
        """J = dl/dp (3, 3), rows u_i^T."""
        return length_jacobian(self.params, p)[1]

    def cardan_angles(self, p) -> tuple[np.ndarray, np.ndarray]:
        """Cardan angles (delta_i, phi_i) of the three legs at p, rad.

        delta_i = asin(u_x), phi_i = atan2(-u_y, u_z) for u_i = (sin d, -cos d sin p, cos d cos p).
        """
        u = self.jacobian(p)
        return np.arcsin(u[:, 0]), np.arctan2(-u[:, 1], u[:, 2])

    def _split(self, p, dp, ddp, gripper, dgripper, ddgripper):
        p = np.asarray(p, dtype=float)
        dp = np.zeros(3) if dp is None else np.asarray(dp, dtype=float)
        ddp = np.zeros(3) if ddp is None else np.asarray(ddp, dtype=float)
        if self.variant == "reduced":
            if gripper is not None and np.any(np.asarray(gripper) != 0):
                raise ValueError("the reduced model has no gripper coordinates")
            return p, dp, ddp, None, None, None
        if gripper is None:  # held world orientation: psi(t) = -gamma(t), alpha = beta = 0
            if dgripper is not None or ddgripper is not None:
                raise ValueError("dgripper/ddgripper need an explicit gripper")
            g0, g1, g2 = constructive_angle(p, dp, ddp)
            return p, dp, ddp, np.array([-g0, 0, 0]), np.array([-g1, 0, 0]), np.array([-g2, 0, 0])
        th = np.asarray(gripper, dtype=float)
        dth = np.zeros(3) if dgripper is None else np.asarray(dgripper, dtype=float)
        ddth = np.zeros(3) if ddgripper is None else np.asarray(ddgripper, dtype=float)
        return p, dp, ddp, th, dth, ddth

    def _evaluate(self, p, dp, ddp, th, dth, ddth):
        """(Q (3,) or (6,), T, V)."""
        Q = np.zeros(3)
        T = 0.0
        V = 0.0
        for base in self.params.base_points:
            out = self._leg(p - np.asarray(base), dp, ddp, self._leg_args)
            Q += np.array(out[:3], dtype=float)
            T += float(out[3])
            V += float(out[4])
        if self.variant == "reduced":
            mass = self.params.total_node_mass
            g = self.params.g
            Q += mass * (ddp - np.array([0.0, 0.0, g]))
            T += 0.5 * mass * float(dp @ dp)
            V += -mass * g * p[2]
            return Q, T, V
        out = self._grip(np.concatenate([p, th]), np.concatenate([dp, dth]),
                         np.concatenate([ddp, ddth]), self._grip_args)
        Q6 = np.array(out[:6], dtype=float)
        Q6[:3] += Q
        return Q6, T + float(out[6]), V + float(out[7])

    # --- energy and dynamics --------------------------------------------------------------
    def energy(self, p, dp=None, gripper=None, dgripper=None) -> tuple[float, float]:
        """Kinetic energy T and potential energy V = -sum m g z_com, J."""
        _, T, V = self._evaluate(*self._split(p, dp, None, gripper, dgripper, None))
        return T, V

    def potential(self, p, gripper=None) -> float:
        """Gravitational potential energy V(p[, psi, alpha, beta]) = -sum m g z_com, J."""
        return self.energy(p, None, gripper)[1]

    def generalized_forces(self, p, dp, ddp, gripper=None, dgripper=None, ddgripper=None):
        """Q = d/dt dT/d(dq) - dT/dq + dV/dq in the independent coordinates, (3,) or (6,)."""
        return self._evaluate(*self._split(p, dp, ddp, gripper, dgripper, ddgripper))[0]

    def inverse_dynamics(self, p, dp, ddp, gripper=None, dgripper=None,
                         ddgripper=None) -> ReferenceResult:
        """Actuator forces (and servo torques for ``full``) that produce the given motion.

        Virtual power: Q_p = J^T (F - xi dl/dt), so F = J^{-T} Q_p + xi dl/dt; T_servo = Q_theta.

        Args:
            p, dp, ddp: Position (m), velocity (m/s), acceleration (m/s^2) of M, each (3,).
            gripper, dgripper, ddgripper: (psi, alpha, beta) and their rates (``full`` only);
                ``None`` gripper means psi = -gamma, alpha = beta = 0.
        """
        args = self._split(p, dp, ddp, gripper, dgripper, ddgripper)
        Q = self._evaluate(*args)[0]
        lengths, J = length_jacobian(self.params, args[0])
        ldot = J @ args[1]
        F = np.linalg.solve(J.T, Q[:3]) + self.params.xi * ldot
        servo = Q[3:].copy() if self.variant == "full" else None
        return ReferenceResult(F=F, servo_torques=servo, Q=Q, lengths=lengths, length_rates=ldot)


def newton_euler_reduced(params: Parameters, p, dp, ddp) -> tuple[np.ndarray, np.ndarray]:
    """Actuator forces of the ``reduced`` model by vector Newton-Euler (no Lagrange, no angles).

    For each leg (u = axis, l = length, f = force of the node on the rod at M):

    * moment about the fixed pivot of housing + rod, transverse part
      u x [(I_k + I_r) u'' + m_rod (l - l0/2) a_rod - g s e_z - l f] = 0 with
      s = m_housing l0/2 + m_rod (l - l0/2) and a_rod the rod c.o.m. acceleration
      (angular momentum about the pivot is I u x u' because the axial inertias vanish);
    * rod, along u: m_rod u.a_rod = F - xi l' + m_rod g u_z + f.u;
    * node (point mass M): M a = M g e_z - sum f_i.

    Returns:
        (F (3,), f (3, 3)): the actuator forces, N, and the rod-end forces on the rods (rows), N.
    """
    p, v, a = (np.asarray(w, dtype=float) for w in (p, dp, ddp))
    e_z = np.array([0.0, 0.0, 1.0])
    g, l0, xi = params.g, params.l0, params.xi
    mass = params.total_node_mass
    rows = []
    rhs = mass * (g * e_z - a)          # = sum_i f_i
    c_axial = []
    for base in params.base_points:
        r = p - np.asarray(base)
        ln = np.linalg.norm(r)
        u = r / ln
        ld = u @ v
        ud = (v - ld * u) / ln
        ldd = (v @ v + r @ a - ld ** 2) / ln
        udd = (a - ldd * u - 2.0 * ld * ud) / ln
        arm = ln - l0 / 2
        a_rod = ldd * u + 2.0 * ld * ud + arm * udd
        s = params.m_housing * l0 / 2 + params.m_rod * arm
        lever = (params.I_k + params.I_r) * udd + params.m_rod * arm * a_rod - g * s * e_z
        f_perp = (lever - (lever @ u) * u) / ln
        # f.u = m_rod u.a_rod - F + xi l' - m_rod g u_z  ==  c - F
        c = params.m_rod * (u @ a_rod) + xi * ld - params.m_rod * g * u[2]
        rhs = rhs - f_perp - c * u
        rows.append(u)
        c_axial.append((c, f_perp, u))
    U = np.array(rows)
    # sum_i (f_perp_i + (c_i - F_i) u_i) = M (g e_z - a)  ->  -U^T F = rhs
    F = np.linalg.solve(U.T, -rhs)
    f = np.array([fp + (c - Fi) * u for (c, fp, u), Fi in zip(c_axial, F, strict=True)])
    return F, f


def packaging_trajectory(params: Parameters, t):
    """The packaging move of docs/conventions.md section 4 (7), the default parabola through start and end.

    x(t) = x0 + (xk - x0)(t/tau - sin(2 pi t/tau)/(2 pi)), y = y0, z = a x^2 + c x + z0 with
    c = -a x0 (so z(0) = z0) and a = (zk - z0)/(xk (xk - x0)) (so z(tau) = zk).

    Args:
        params: Parameter set (x0, y0, z0, xk, zk, tau).
        t: Time(s), s; scalar or 1-D array.

    Returns:
        (p, dp, ddp), each (..., 3), in m, m/s, m/s^2.
    """
    t = np.asarray(t, dtype=float)
    tau = params.tau
    w = 2.0 * np.pi / tau
    span = params.xk - params.x0
    s = t / tau - np.sin(w * t) / (2.0 * np.pi)
    sd = (1.0 - np.cos(w * t)) / tau
    sdd = w * np.sin(w * t) / tau
    a_par = (params.zk - params.z0) / (params.xk * (params.xk - params.x0))
    c_par = -a_par * params.x0
    x = params.x0 + span * s
    xd = span * sd
    xdd = span * sdd
    z = a_par * x ** 2 + c_par * x + params.z0
    slope = 2.0 * a_par * x + c_par
    zd = slope * xd
    zdd = 2.0 * a_par * xd ** 2 + slope * xdd
    y = np.full_like(x, params.y0)
    zero = np.zeros_like(x)
    return (np.stack([x, y, z], axis=-1), np.stack([xd, zero, zd], axis=-1),
            np.stack([xdd, zero, zdd], axis=-1))


def in_workspace(params: Parameters, p, margin: float = 0.005) -> bool:
    """True when every leg length lies in [l_min + margin, l_max - margin], z > 0 and every Cardan
    angle is within the joint range minus ``margin`` rad."""
    p = np.asarray(p, dtype=float)
    lengths, u = length_jacobian(params, p)
    if p[2] <= 0 or np.any(lengths < params.l_min + margin) or np.any(
            lengths > params.l_max - margin):
        return False
    angles = np.concatenate([np.arcsin(u[:, 0]), np.arctan2(-u[:, 1], u[:, 2])])
    return bool(np.all(np.abs(angles) < params.cardan_limit - margin))


def workspace_points(params: Parameters | None = None, margin: float = 0.01):
    """Hypothesis strategy of points M strictly inside the workspace (see :func:`in_workspace`).

    The box x in [-0.3, 0.3], y in [-0.3, 0.4], z in [0.75, 1.2] m holds the whole workspace of the
    v1 set; about half of it is inside the stroke, so the filter rejects about one draw in two.
    """
    params = Parameters() if params is None else params
    box = st.tuples(st.floats(-0.3, 0.3), st.floats(-0.3, 0.4), st.floats(0.75, 1.2))
    return box.map(np.array).filter(lambda p: in_workspace(params, p, margin))
