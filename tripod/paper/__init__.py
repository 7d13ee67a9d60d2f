"""The paper's analytic route, executable: equations (1)-(21), as printed and as corrected.

The formulas of the source paper (Zhoga et al., 2022) one by one, in the paper's 16 coordinates
and order q = (delta_1..3, phi_1..3, x_M, y_M, z_M, gamma, psi, alpha, beta, l_1..3) (indices
0..15; the paper's q_1..q_16), under the conventions of ``docs/conventions.md`` section 1. Every
formula that fails its check exists twice, selected by the required keyword ``printed``
(``True``: exactly as printed, typos included; ``False``: corrected), never mixed silently; the
one documented exception is the route's kinematic state (:func:`kinematic_state`).

The route is independent of the Pinocchio model; only the evidence compares the two. Modules:

* :mod:`~tripod.paper.geometry` -- (1)-(5): direction cosines, leg lengths, gamma, the
  constraints, their Jacobian and drift, the programmed angles, the kinematic state;
* :mod:`~tripod.paper.energy` -- (6) and below: inertias, kinetic and potential energy, mass matrix;
* :mod:`~tripod.paper.dynamics` -- (8)-(18): the lambda-system, the forces, :func:`route`;
* :mod:`~tripod.paper.control` -- (7), (19)-(21): the move, the compensating law, the voltages;
* :mod:`~tripod.paper.cramer` -- the numerics of Cramer's rule (15);
* :mod:`~tripod.paper.rigid_body` -- an independent rigid-body model in either joint order of
  the gripper (the project's, or the paper's gamma -> alpha -> psi -> beta), the reference of the
  paper's energies and of (13) in the paper's own order;
* :mod:`~tripod.paper.checks` (the table of the checks by equation group in
  :mod:`~tripod.paper.checks_geometry`, :mod:`~tripod.paper.checks_energy`,
  :mod:`~tripod.paper.checks_dynamics` and :mod:`~tripod.paper.checks_control`, with
  :mod:`~tripod.paper.evidence_context` and :mod:`~tripod.paper.errata_table`) -- the checks
  against Pinocchio and the rigid body behind ``docs/errata.md``; :mod:`~tripod.paper.verdicts`
  -- the verdict on each printed formula (paper error, convention, holds) in the paper's frame
  and the project's;
  :mod:`~tripod.paper.reporting` -- their Markdown report, ``python -m tripod.paper --report``;
* :mod:`~tripod.paper.routes` -- forces along the move by route (Pinocchio, paper, printed).

Every name of the former single module stays importable from here (:data:`__all__`, which
adds ``held_gripper_equations``, ``programmed_angle_arguments`` and ``printed_phi_bound``), among
them
the functions :func:`evidence` (in :mod:`~tripod.paper.checks`) and :func:`report` (in
:mod:`~tripod.paper.reporting`).

Example:
    >>> import numpy as np
    >>> from tripod.parameters import Parameters
    >>> from tripod import paper
    >>> p = Parameters()
    >>> s = paper.kinematic_state(p, np.array([0.1, 0.0696, 0.9]), np.zeros(3), np.zeros(3))
    >>> res = paper.route(p, s.q, s.v, s.a, printed=False)     # holding forces, N
    >>> bool(np.all(res.F < 0))                                 # the legs hold M up: pull
    True
"""

from __future__ import annotations

from tripod.paper.checks import evidence
from tripod.paper.control import along_move, commanded_accelerations, packaging_path, voltages
from tripod.paper.cramer import cramer_study, exact_solve
from tripod.paper.dynamics import (
    DEPENDENT,
    RouteResult,
    actuator_forces,
    equation_lhs,
    generalized_constraint_forces,
    held_gripper_equations,
    multiplier_matrix,
    route,
    servo_torques,
    solve_multipliers,
    system_matrix,
)
from tripod.paper.energy import (
    gripper_inertias,
    kinetic_energy,
    kinetic_energy_paper_order,
    mass_matrix,
    potential_energy,
    reduced_inertias,
)
from tripod.paper.geometry import (
    COORDINATES,
    PaperState,
    constraint_drift,
    constraint_jacobian,
    constraints,
    constructive_angle,
    direction_cosines,
    kinematic_state,
    leg_lengths,
    printed_phi_bound,
    programmed_angle_arguments,
    programmed_angles,
    random_points,
)
from tripod.paper.reporting import main, report

__all__ = [
    "COORDINATES",
    "DEPENDENT",
    "PaperState",
    "RouteResult",
    "direction_cosines",
    "leg_lengths",
    "constructive_angle",
    "constraints",
    "constraint_jacobian",
    "constraint_drift",
    "programmed_angles",
    "programmed_angle_arguments",
    "printed_phi_bound",
    "kinematic_state",
    "multiplier_matrix",
    "generalized_constraint_forces",
    "equation_lhs",
    "system_matrix",
    "solve_multipliers",
    "actuator_forces",
    "servo_torques",
    "held_gripper_equations",
    "route",
    "along_move",
    "packaging_path",
    "commanded_accelerations",
    "voltages",
    "gripper_inertias",
    "reduced_inertias",
    "kinetic_energy",
    "kinetic_energy_paper_order",
    "potential_energy",
    "mass_matrix",
    "exact_solve",
    "cramer_study",
    "random_points",
    "evidence",
    "report",
    "main",
]
