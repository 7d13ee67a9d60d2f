"""The package :mod:`tripod.paper`: its public names (those of the former single module) and the
explicit ``printed`` keyword; invalid inputs are refused with clear errors.
"""

from __future__ import annotations

import inspect

import numpy as np
import pytest
from paper_support import AL, PARAMS

from tripod import paper
from tripod.exceptions import NonFiniteInputError


def test_public_names_of_the_former_module():
    """Every name of the former ``tripod/paper.py`` is importable from ``tripod.paper``."""
    names = {"COORDINATES", "DEPENDENT", "PaperState", "RouteResult", "direction_cosines",
             "leg_lengths", "constructive_angle", "constraints", "constraint_jacobian",
             "constraint_drift", "programmed_angles", "kinematic_state", "multiplier_matrix",
             "generalized_constraint_forces", "equation_lhs", "system_matrix",
             "solve_multipliers", "actuator_forces", "servo_torques", "route", "along_move",
             "packaging_path", "commanded_accelerations", "voltages", "gripper_inertias",
             "reduced_inertias", "kinetic_energy", "kinetic_energy_paper_order",
             "potential_energy", "mass_matrix", "exact_solve", "cramer_study", "random_points",
             "evidence", "report", "main"}
    added = {"held_gripper_equations", "programmed_angle_arguments", "printed_phi_bound"}
    assert set(paper.__all__) == names | added
    for name in names | added:
        assert hasattr(paper, name), name
    assert callable(paper.evidence) and callable(paper.report)


def test_printed_flag_is_explicit():
    """Every function with a printed/corrected choice takes ``printed`` as a required keyword."""
    with_flag = [name for name in paper.__all__
                 if callable(getattr(paper, name))
                 and "printed" in inspect.signature(getattr(paper, name)).parameters]
    assert {"programmed_angles", "programmed_angle_arguments", "held_gripper_equations",
            "equation_lhs", "actuator_forces", "servo_torques", "route",
            "along_move", "kinetic_energy", "potential_energy", "mass_matrix",
            "reduced_inertias"} <= set(with_flag)
    for name in with_flag:
        par = inspect.signature(getattr(paper, name)).parameters["printed"]
        assert par.kind is inspect.Parameter.KEYWORD_ONLY
        assert par.default is inspect.Parameter.empty, name


def test_invalid_inputs():
    """NaN, wrong shapes, unknown methods and variants are refused with clear errors."""
    q = np.zeros(16)
    q[8] = 1.0
    with pytest.raises(NonFiniteInputError):
        paper.constraints(PARAMS, np.full(16, np.nan))
    with pytest.raises(ValueError, match="shape"):
        paper.constraints(PARAMS, np.zeros(15))
    with pytest.raises(ValueError, match="method"):
        paper.solve_multipliers(np.eye(10), np.ones(10), method="qr")
    with pytest.raises(ValueError, match="variant"):
        paper.equation_lhs(PARAMS, q, q * 0, q * 0, printed=False, variant="half")
    s = paper.kinematic_state(PARAMS, np.array([0.1, 0.07, 0.95]), np.zeros(3), np.zeros(3))
    qq = s.q.copy()
    qq[AL] = 0.2
    with pytest.raises(ValueError, match="world orientation"):
        paper.servo_torques(PARAMS, qq, s.v, s.a, printed=False)
