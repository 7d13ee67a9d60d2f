"""The samples the evidence checks share (:class:`EvidenceContext`), and their error tally.

The context holds the packaging move (``samples`` times of
:class:`tripod.trajectories.PackagingParabola`), ``n_random`` random consistent motions
(:func:`tripod.paper.geometry.random_points`, velocities within +-0.3 m/s, accelerations within
+-3 m/s^2 per axis), the random full-model states of the energy checks (gripper angles within
+-1 rad, rates within +-2 rad/s) and the anisotropic inertias of the joint-order checks, all drawn
from one seeded generator in a fixed order. The states, inverse dynamics, mass matrices and paper
routes at those samples are computed on first use and then shared by every check of
:mod:`tripod.paper.checks`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from tripod.model.robot import Tripod, TripodInverseDynamics
from tripod.paper.control import along_move
from tripod.paper.cramer import exact_solve
from tripod.paper.dynamics import (
    DEPENDENT,
    RouteResult,
    equation_lhs,
    route,
    solve_multipliers,
    system_matrix,
)
from tripod.paper.energy import gripper_inertias
from tripod.paper.geometry import PaperState, kinematic_state, random_points
from tripod.parameters import Parameters
from tripod.trajectories import PackagingParabola
from tripod.trajectories.dynamics_along import MotionDynamics, inverse_dynamics_along

__all__ = ["ACCELERATION_RANGE", "GRIPPER_ANGLE_RANGE", "GRIPPER_RATE_RANGE", "GRIPPER_STRIDE",
           "VELOCITY_RANGE", "EvidenceContext", "MaxErrors", "Sample", "pinocchio_mass_matrix"]

#: Half-widths of the uniform draws of the random states: velocity of M (m/s) and acceleration
#: (m/s^2) per axis; for the energy checks, the gripper angles (rad) and rates (rad/s).
VELOCITY_RANGE, ACCELERATION_RANGE = 0.3, 3.0
GRIPPER_ANGLE_RANGE, GRIPPER_RATE_RANGE = 1.0, 2.0

#: Stride through the move's samples for the rigid-body Lagrange equations of the node and the
#: gripper (each costs ~3 ms per sample and joint order): 41 of the 161 samples.
GRIPPER_STRIDE = 4


@dataclass(frozen=True)
class Sample:
    """One consistent motion of M and its states in the paper's route and in both models.

    Attributes:
        where: ``"move"`` (a sample of the packaging move) or ``"rand"`` (a random motion).
        p, dp, ddp: Position (m), velocity (m/s), acceleration (m/s^2) of M, each (3,).
        paper: The paper's own kinematic state (:func:`tripod.paper.geometry.kinematic_state`).
        qr, vr, ar: The reduced model's state (:meth:`tripod.Tripod.state_from_point`).
        x, w, acc: The same in the paper's 16 coordinates (:meth:`tripod.Tripod.paper_state`).
        qf, vf, af: The full model's state (gripper held at its world orientation).
    """

    where: str
    p: np.ndarray
    dp: np.ndarray
    ddp: np.ndarray
    paper: PaperState
    qr: np.ndarray
    vr: np.ndarray
    ar: np.ndarray
    x: np.ndarray
    w: np.ndarray
    acc: np.ndarray
    qf: np.ndarray
    vf: np.ndarray
    af: np.ndarray


class EvidenceContext:
    """The samples, models and shared results of the checks (see the module docstring).

    Args:
        params: Parameter set (v1 when ``None``).
        samples: Number of samples along the packaging move.
        n_random: Number of random states.
        seed: Seed of the random states.
    """

    def __init__(self, params: Parameters | None = None, *, samples: int = 161,
                 n_random: int = 24, seed: int = 0) -> None:
        self.params = params or Parameters()
        rng = np.random.default_rng(seed)
        self.reduced = Tripod("reduced", params=self.params)
        self.full = Tripod("full", params=self.params)
        self.trajectory = PackagingParabola.from_params(self.params)
        self.t = np.linspace(0.0, self.params.tau, samples)
        P, dP, ddP = self.trajectory.sample_many(self.t)
        self.points = random_points(self.params, n_random, seed)
        # The draws, in this order, are part of the documented numbers: motions, energy states,
        # anisotropic inertias.
        self.motions = [("move", P[k], dP[k], ddP[k]) for k in range(samples)]
        vr, ar, gr, wr = VELOCITY_RANGE, ACCELERATION_RANGE, GRIPPER_ANGLE_RANGE, GRIPPER_RATE_RANGE
        self.motions += [("rand", p, rng.uniform(-vr, vr, 3), rng.uniform(-ar, ar, 3))
                         for p in self.points]
        self._energy_draws = [(rng.uniform(-gr, gr, 3), rng.uniform(-vr, vr, 3),
                               rng.uniform(-wr, wr, 3)) for _ in self.points]
        self._anisotropic_draws = [
            ([float(rng.uniform(0.0005, 0.01)) for _ in range(15)], rng.uniform(-1.0, 1.0, 3),
             rng.uniform(-1.0, 1.0, 7)) for _ in self.points[:8]]

    @cached_property
    def samples(self) -> list[Sample]:
        """Every motion with its states (:class:`Sample`), the move's first."""
        out = []
        for where, p, dp, ddp in self.motions:
            qr, vr, ar = self.reduced.state_from_point(p, dp, ddp)
            x, w, acc = self.reduced.paper_state(qr, vr, ar)
            qf, vf, af = self.full.state_from_point(p, dp, ddp)
            out.append(Sample(where, p, dp, ddp, kinematic_state(self.params, p, dp, ddp),
                              qr, vr, ar, x, w, acc, qf, vf, af))
        return out

    @cached_property
    def move_samples(self) -> list[Sample]:
        """The samples of the packaging move, in time order."""
        return [s for s in self.samples if s.where == "move"]

    @cached_property
    def gripper_samples(self) -> list[Sample]:
        """The samples of the node and gripper equations in both joint orders: every
        :data:`GRIPPER_STRIDE`-th sample of the move (both ends included when the stride divides
        ``samples - 1``) and every random one."""
        move = self.move_samples[::GRIPPER_STRIDE]
        return move + [s for s in self.samples if s.where == "rand"]

    @cached_property
    def solver_errors(self) -> list[tuple[float, float]]:
        """(15) at each sample: the normwise relative errors (LU, Cramer) of the lambda-system
        of the corrected route against :func:`tripod.paper.cramer.exact_solve`."""
        out = []
        for s in self.samples:
            A = system_matrix(self.params, s.x)
            c = equation_lhs(self.params, s.x, s.w, s.acc, printed=False)[DEPENDENT]
            xe = exact_solve(A, c)
            n = np.abs(xe).max()
            out.append(tuple(float(np.abs(solve_multipliers(A, c, method=m) - xe).max() / n)
                             for m in ("lu", "cramer")))
        return out

    @cached_property
    def reduced_dynamics(self) -> list[TripodInverseDynamics]:
        """The reduced model's inverse dynamics at each sample (they carry J^T lambda)."""
        return [self.reduced.inverse_dynamics(s.qr, s.vr, s.ar) for s in self.samples]

    @cached_property
    def full_dynamics(self) -> list[TripodInverseDynamics]:
        """The full model's inverse dynamics at each sample."""
        return [self.full.inverse_dynamics(s.qf, s.vf, s.af) for s in self.samples]

    @cached_property
    def routes(self) -> dict[tuple[bool, str], list[RouteResult]]:
        """The paper's route at each sample's paper-order state, by (printed, variant)."""
        return {(pr, variant): [route(self.params, s.x, s.w, s.acc, printed=pr, variant=variant)
                                for s in self.samples]
                for pr in (True, False) for variant in ("reduced", "full")}

    @cached_property
    def move_dynamics(self) -> MotionDynamics:
        """The reduced model's inverse dynamics along the move (:func:`inverse_dynamics_along`)."""
        return inverse_dynamics_along(self.reduced, self.trajectory, self.t)

    @cached_property
    def paper_moves(self) -> dict[bool, dict[str, Any]]:
        """:func:`tripod.paper.control.along_move` on the move's times, by ``printed``."""
        return {pr: along_move(self.params, self.t, printed=pr) for pr in (True, False)}

    @cached_property
    def energy_states(self) -> list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
        """Full-model states ``(q, v, x, w)`` at the random points, with random gripper angles
        and rates (``x``, ``w``: the paper order)."""
        out = []
        for p, (grip, dp, dgrip) in zip(self.points, self._energy_draws, strict=True):
            q, v, _ = self.full.state_from_point(p, dp, np.zeros(3), gripper=grip, dgripper=dgrip)
            out.append((q, v, self.full.to_paper(q), self.full.to_paper(v)))
        return out

    @cached_property
    def pinocchio_mass_matrices(self) -> list[np.ndarray]:
        """The full model's mass matrix (paper order) at each of :attr:`energy_states`."""
        return [pinocchio_mass_matrix(self.full, q) for q, _, _, _ in self.energy_states]

    @cached_property
    def anisotropic_states(self) -> list[tuple[dict[str, float], np.ndarray, np.ndarray]]:
        """``(inertias, x, v)``: anisotropic principal inertias (keys of
        :func:`tripod.paper.energy.gripper_inertias`) and a paper-order state at rest with random
        gripper angles, with random rates ``v`` of x, y, z, gamma, psi, alpha, beta."""
        iso = gripper_inertias(self.params)
        out = []
        for p, (draws, grip, rates) in zip(self.points[:8], self._anisotropic_draws, strict=True):
            ig = dict(iso)
            values = iter(draws)
            for body in "4567w":
                for ax in "xyz":
                    ig[f"I{body}{ax}"] = next(values)
            for ax in "xyz":
                ig[f"Ib{ax}"] = ig[f"I7{ax}"] + ig[f"Iw{ax}"]
            x = kinematic_state(self.params, p, np.zeros(3), np.zeros(3)).q
            x[10:13] = grip
            v = np.zeros(16)
            v[6:13] = rates
            out.append((ig, x, v))
        return out


class MaxErrors(dict):
    """``"<quantity>|<where>"`` -> the largest absolute value added under it (at least 0)."""

    def add(self, key: str, where: str, value: Any) -> None:
        """Tally ``max |value|`` under ``"<key>|<where>"``."""
        k = f"{key}|{where}"
        self[k] = max(self.get(k, 0.0), float(np.max(np.abs(value))))


def pinocchio_mass_matrix(robot: Tripod, q: np.ndarray) -> np.ndarray:
    """Pinocchio's mass matrix in paper order, by polarization of ``robot.energy``."""
    nv = robot.model.nv
    E = np.eye(nv)
    diag = np.array([2.0 * robot.energy(q, E[i])[0] for i in range(nv)])
    M = np.diag(diag)
    for i in range(nv):
        for j in range(i + 1, nv):
            M[i, j] = M[j, i] = robot.energy(q, E[i] + E[j])[0] - 0.5 * (diag[i] + diag[j])
    out = np.zeros((16, 16))
    idx = robot.coords.index
    present = np.flatnonzero(idx >= 0)
    out[np.ix_(present, present)] = M[np.ix_(idx[present], idx[present])]
    return out
