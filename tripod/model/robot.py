"""The :class:`Tripod`: the mechanism's Pinocchio model with its closures, kinematics and dynamics.

Example:
    >>> import numpy as np, tripod
    >>> robot = tripod.Tripod("reduced", m_w=3.0)          # v1 parameters, payload overridden
    >>> q, v, a = robot.state_from_point([0.05, 0.07, 0.9], np.zeros(3), np.zeros(3))
    >>> res = robot.inverse_dynamics(q, v, a)               # holding forces, N
    >>> res.F.round(1).tolist()
    [...]
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from tripod.closed_chain import (
    ClosedChainModel,
    ConstrainedDynamics,
    ForwardDynamicsResult,
    load_urdf,
)
from tripod.exceptions import NearSingularWarning, ParameterError
from tripod.model import kinematics as kin
from tripod.model.coordinates import JOINT_OF, PAPER_COORDINATES, CoordinateMap
from tripod.model.polar import PolarForwardDynamics
from tripod.model.urdf_gen import generate_urdf
from tripod.parameters import Parameters

__all__ = ["Tripod", "TripodInverseDynamics", "VARIANTS"]

#: Model variants (``docs/conventions.md`` section 3).
VARIANTS = ("full", "reduced")
_GRIPPER_JOINTS = ("node_gamma", "gripper_psi", "gripper_alpha", "gripper_beta")


@dataclass(frozen=True)
class TripodInverseDynamics:
    """Inverse dynamics of the tripod.

    Attributes:
        F: Actuator forces F_1..3 (3,), N; F > 0 lengthens the leg; rod friction included.
        servo_torques: (T_psi, T_alpha, T_beta), N m, or ``None`` for the reduced model.
        lambda_: Constraint multipliers: 3 per leg (world-frame force on the rod end at M, N),
            then f10's (N m) for the full model.
        generalized_constraint_force: J^T lambda in the model's ``v`` order, N or N m.
        consistency: |J a + gamma|_inf of the given motion.
    """

    F: np.ndarray
    servo_torques: np.ndarray | None
    lambda_: np.ndarray
    generalized_constraint_force: np.ndarray
    consistency: float


class Tripod:
    """The tripod manipulator: Pinocchio model, loop closures, kinematics and dynamics.

    Args:
        variant: ``"full"`` (16 coordinates, 9 loop rows + the f10 coupling) or ``"reduced"``
            (the paper's packaging-task model (8)-(14): gripper fixed, node and gripper lumped
            as a point mass at M, 12 coordinates, 9 loop rows).
        params: Base parameter set (v1 defaults when ``None``).
        **overrides: Parameter overrides by name (:class:`tripod.Parameters` fields), validated.

    Attributes:
        params: The parameter set in use.
        model, data: Pinocchio model and data (``model.gravity`` is +g along +z).
        chain: The loaded :class:`~tripod.closed_chain.ClosedChainModel` (full tree, before
            reduction).
        rows: The :class:`~tripod.closed_chain.ConstraintRows` on ``model`` (9 loop rows, and
            f10 for ``full``).
        coords: The :class:`~tripod.model.coordinates.CoordinateMap` to the paper's 16
            coordinates.
        dynamics: The :class:`~tripod.closed_chain.ConstrainedDynamics` engine.

    Raises:
        ParameterError: unknown variant or parameter, or a value out of range.
    """

    def __init__(self, variant: str = "full", *, params: Parameters | None = None,
                 **overrides: float):
        if variant not in VARIANTS:
            raise ParameterError(f"variant must be one of {VARIANTS}, got {variant!r}")
        self.variant = variant
        self.params = (params or Parameters()).replace(**overrides)
        p = self.params
        self.chain: ClosedChainModel = load_urdf(generate_urdf(p), from_string=True,
                                                 gravity=(0.0, 0.0, p.g))
        model = self.chain.model
        if variant == "reduced":
            model = self._reduce(model)
        self.model = model  # gravity (0, 0, +g) set by load_urdf, kept by buildReducedModel
        self.coords = CoordinateMap(model)
        self._iq = {name: int(self.coords.index[k]) for k, name in enumerate(PAPER_COORDINATES)}
        self.rows = self.chain.rows_on(model, couplings=variant == "full")
        self.rod_index = np.array([self._iq[f"l{i}"] for i in (1, 2, 3)])
        self.servo_index = (np.array([self._iq[n] for n in ("psi", "alpha", "beta")])
                            if variant == "full" else np.zeros(0, dtype=int))
        actuated = np.concatenate([self.rod_index, self.servo_index])
        friction = np.zeros(model.nv)
        friction[self.rod_index] = p.xi
        self.dynamics = ConstrainedDynamics(model, self.rows, actuated, friction)
        self.data = self.dynamics.data
        self._energy_data = model.createData()
        self.frame_E = model.getFrameId("E")
        self._polar_fd: PolarForwardDynamics | None = None

    def _reduce(self, model: pin.Model) -> pin.Model:
        """Lock gamma, psi, alpha, beta at 0 (gripper at the world orientation) and replace the
        node-plus-gripper body by the point mass M = m4 + m5 + m6 + m7 + m_w at M
        (``docs/conventions.md`` section 3)."""
        lock = [model.getJointId(n) for n in _GRIPPER_JOINTS]
        reduced = pin.buildReducedModel(model, lock, pin.neutral(model))
        jz = reduced.getJointId(JOINT_OF["z_M"])
        reduced.inertias[jz] = pin.Inertia(self.params.total_node_mass, np.zeros(3),
                                           np.zeros((3, 3)))
        return reduced

    # --- sizes and maps ----------------------------------------------------------------------
    @property
    def nq(self) -> int:
        """Size of ``q`` (16 full, 12 reduced)."""
        return self.model.nq

    def to_paper(self, x) -> np.ndarray:
        """A model-order vector (q, v or a) in the paper's 16-coordinate order (reduced: the
        missing entries are 0; use :meth:`paper_state` for the implied gamma, psi)."""
        return self.coords.to_paper(self._vec(x, "x"))

    def from_paper(self, x16) -> np.ndarray:
        """A paper-order 16-vector in the model's order."""
        return self.coords.from_paper(kin.as_finite_vector(x16, "x16", 16))

    def paper_state(self, q, v=None, a=None):
        """(q, v, a) in the paper's order, the reduced model's implied angles filled in."""
        return self.coords.to_paper_state(q, v, a)

    def index(self, name: str) -> int:
        """q/v index of paper coordinate ``name`` (see :data:`tripod.PAPER_COORDINATES`)."""
        try:
            i = self._iq[name]
        except KeyError:
            raise ParameterError(f"unknown coordinate {name!r}; valid: {PAPER_COORDINATES}"
                                 ) from None
        if i < 0:
            raise ParameterError(f"coordinate {name!r} is not in the {self.variant} model")
        return i

    def _vec(self, x, name: str) -> np.ndarray:
        return kin.as_finite_vector(x, name, self.model.nv)

    # --- kinematics --------------------------------------------------------------------------
    def inverse_kinematics(self, p_M, gripper=None) -> np.ndarray:
        """All coordinates from the point M and the gripper angles, in closed form.

        Args:
            p_M: Point M (3,), m.
            gripper: (psi, alpha, beta), rad, relative joint angles; ``None`` keeps the gripper's
                world orientation (psi = -gamma, alpha = beta = 0). Ignored by ``reduced``.

        Returns:
            q (nq,).

        Raises:
            WorkspaceError, StrokeError, JointLimitError, SingularPoseError, NonFiniteInputError.
        """
        return self.state_from_point(p_M, np.zeros(3), np.zeros(3), gripper)[0]

    def forward_kinematics(self, lengths) -> np.ndarray:
        """Point M (3,), m, from the three leg lengths (m): intersection of three spheres, the
        branch below the base. Raises :class:`~tripod.exceptions.StrokeError` beyond the stroke."""
        return kin.forward_kinematics_lengths(self.params, lengths)

    def state_from_point(self, p, dp, ddp, gripper=None, dgripper=None, ddgripper=None, *,
                         check: bool = True):
        """(q, v, a) of every coordinate for a motion of M and of the gripper angles.

        Args:
            p, dp, ddp: Position (m), velocity (m/s), acceleration (m/s^2) of M, each (3,).
            gripper, dgripper, ddgripper: (psi, alpha, beta) and their rates (rad, rad/s,
                rad/s^2); ``None`` keeps the gripper's world orientation (psi = -gamma,
                alpha = beta = 0). Rates default to 0 when ``gripper`` is given.
            check: Validate M against the workspace and the gripper angles against the servo
                range (``False`` for a pose known to be valid, e.g. one just computed by forward
                kinematics from measured lengths in a control loop).

        Returns:
            ``(q, v, a)``, each (nq,), consistent with the constraints (J a + gamma = 0).
        """
        ls = kin.leg_state(self.params, p, dp, ddp, check=check)
        p = np.asarray(p, float)
        dp = np.asarray(dp, float)
        ddp = np.asarray(ddp, float)
        x = np.zeros((3, 16))
        x[:, 0:3] = ls.delta, ls.ddelta, ls.dddelta
        x[:, 3:6] = ls.phi, ls.dphi, ls.ddphi
        x[:, 6:9] = p, dp, ddp
        x[:, 13:16] = ls.l, ls.dl, ls.ddl
        g = kin.constructive_angle(p, dp, ddp)
        x[:, 9] = g
        if gripper is None:
            x[:, 10] = [-gi for gi in g]
        else:
            x[0, 10:13] = kin.as_finite_vector(gripper, "gripper", 3)
            if dgripper is not None:
                x[1, 10:13] = kin.as_finite_vector(dgripper, "dgripper", 3)
            if ddgripper is not None:
                x[2, 10:13] = kin.as_finite_vector(ddgripper, "ddgripper", 3)
            if check and self.variant == "full":
                kin.check_gripper_angles(self.params, x[0, 10:13])
        return tuple(self.coords.from_paper(row) for row in x)

    def lengths(self, q) -> np.ndarray:
        """Leg lengths l_1..3 (3,), m."""
        return self._vec(q, "q")[self.rod_index]

    def length_rates(self, q, v) -> np.ndarray:
        """Rod speeds dl_1..3/dt (3,), m/s."""
        return self._vec(v, "v")[self.rod_index]

    def point_M(self, q) -> np.ndarray:
        """Position of M (3,), m (the node sliders' coordinates)."""
        q = self._vec(q, "q")
        return q[[self._iq["x_M"], self._iq["y_M"], self._iq["z_M"]]]

    def point_E(self, q) -> np.ndarray:
        """Position of the gripper's characteristic point E (3,), m."""
        pin.framesForwardKinematics(self.model, self._energy_data, self._vec(q, "q"))
        return self._energy_data.oMf[self.frame_E].translation.copy()

    def jacobian(self, p_M) -> np.ndarray:
        """dl/dp (3x3) at the point M."""
        return kin.length_jacobian(self.params, kin.as_finite_vector(p_M, "p_M", 3))

    def singularity_measure(self, p_M) -> float:
        """Inverse condition number of dl/dp at M (1 isotropic, 0 singular); a value below
        :data:`tripod.model.kinematics.NEAR_SINGULARITY_THRESHOLD` is near-singular."""
        m = kin.singularity_measure(self.jacobian(p_M))
        if m < kin.NEAR_SINGULARITY_THRESHOLD:
            warnings.warn(f"pose near a singularity: measure {m:.2e}", NearSingularWarning,
                          stacklevel=2)
        return m

    def constraint_residual(self, q) -> np.ndarray:
        """Loop residuals p_rod_i - p_M (m, 3 per leg) and, for full, f10 (rad)."""
        return self.dynamics.residual(self._vec(q, "q"))

    def energy(self, q, v) -> tuple[float, float]:
        """Kinetic and gravitational potential energy (T, V), J; V = -sum m g z_c (z down)."""
        q, v = self._vec(q, "q"), self._vec(v, "v")
        d = self._energy_data
        T = pin.computeKineticEnergy(self.model, d, q, v)
        V = pin.computePotentialEnergy(self.model, d, q)
        return float(T), float(V)

    # --- dynamics ----------------------------------------------------------------------------
    def _efforts(self, F, servo_torques) -> np.ndarray:
        F = kin.as_finite_vector(F, "F", 3)
        if self.variant == "reduced":
            if servo_torques is not None:
                raise ParameterError("the reduced model has no servos: servo_torques must be None")
            return F
        T = np.zeros(3) if servo_torques is None else kin.as_finite_vector(
            servo_torques, "servo_torques", 3)
        return np.concatenate([F, T])

    def forward_dynamics(self, q, v, F, servo_torques=None, *,
                         baumgarte: tuple[float, float] | None = None) -> ForwardDynamicsResult:
        """Accelerations and constraint forces for actuator forces and servo torques.

        Without ``baumgarte`` the loops are solved by ``pin.constraintDynamics`` in C++: directly
        for ``reduced``, and on the equivalent polar node tree (:mod:`tripod.model.polar`, f10 by
        construction) for ``full``; f10's multiplier is then the generalized force on gamma,
        since no loop row involves gamma. With ``baumgarte`` the KKT route with every row
        (:meth:`tripod.closed_chain.ConstrainedDynamics.forward`) is used. The tests check the two
        routes against each other to round-off.

        Args:
            q, v: State (nq,), (nv,).
            F: Actuator forces (3,), N (F > 0 lengthens); rod friction -xi dl/dt is added.
            servo_torques: (T_psi, T_alpha, T_beta), N m (full only; 0 when ``None``).
            baumgarte: ``(Kp, Kd)`` constraint stabilisation (1/s^2, 1/s) for simulation.

        Returns:
            :class:`~tripod.closed_chain.ForwardDynamicsResult` (a, lambda_, J^T lambda).
        """
        q, v = self._vec(q, "q"), self._vec(v, "v")
        u = self._efforts(F, servo_torques)
        dyn = self.dynamics
        if baumgarte is not None:
            return dyn.forward(q, v, u, baumgarte=baumgarte)
        tau = dyn.S.T @ u - dyn.friction * v
        if self.variant == "reduced":
            a = dyn.forward_pinocchio(q, v, u)
            lam = dyn.loop_forces
        else:
            polar = self.polar_dynamics
            a = polar.forward(q, v, u)
            lam = polar.loop_forces
        generalized = pin.rnea(self.model, self.data, q, v, a) - tau  # = J^T lambda
        if self.variant == "full":
            lam = np.append(lam, generalized[self._iq["gamma"]])
        return ForwardDynamicsResult(a, lam, generalized)

    @property
    def polar_dynamics(self) -> PolarForwardDynamics:
        """The full model's forward dynamics on the polar node tree (built on first use, no
        stabilisation; see :mod:`tripod.model.polar`)."""
        if self.variant != "full":
            raise ParameterError("the polar node tree is the full model's (variant='full')")
        if self._polar_fd is None:
            self._polar_fd = PolarForwardDynamics(self.model, self.params, self.dynamics.actuated,
                                                  self.dynamics.friction)
        return self._polar_fd

    def inverse_dynamics(self, q, v, a) -> TripodInverseDynamics:
        """Actuator forces, servo torques and constraint forces for a consistent motion.

        Raises:
            InconsistentMotionError: ``a`` (or ``v``) violates the constraints.
        """
        r = self.dynamics.inverse(self._vec(q, "q"), self._vec(v, "v"), self._vec(a, "a"))
        servo = r.u[3:] if self.variant == "full" else None
        return TripodInverseDynamics(r.u[:3], servo, r.lambda_, r.generalized_constraint_force,
                                     r.consistency)

    def __repr__(self) -> str:
        return f"Tripod(variant={self.variant!r}, nq={self.nq}, constraints={self.rows.dim})"
