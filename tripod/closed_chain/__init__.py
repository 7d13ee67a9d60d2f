"""Closed kinematic chains on Pinocchio, independent of the tripod.

A URDF with ``<loop>`` and ``<coupling>`` elements is read into a Pinocchio tree plus its closures
(:func:`load_urdf` -> :class:`ClosedChainModel`, elements :class:`Loop`, :class:`AzimuthCoupling`);
:class:`ConstraintRows` is the one implementation of the closure rows (residual, Jacobian, drift,
Pinocchio constraint models); :class:`ConstrainedDynamics` solves the forward and inverse
dynamics; :mod:`~tripod.closed_chain.integrators` steps it in time.
"""

from tripod.closed_chain.azimuth import azimuth_derivatives
from tripod.closed_chain.chain import ClosedChainModel
from tripod.closed_chain.dynamics import (
    ConstrainedDynamics,
    ForwardDynamicsResult,
    InverseDynamicsResult,
)
from tripod.closed_chain.elements import COUPLING_TYPES, LOOP_TYPES, AzimuthCoupling, Loop
from tripod.closed_chain.integrators import rk4_step, semi_implicit_euler_step
from tripod.closed_chain.rows import ConstraintRows, CouplingRow, LoopRow
from tripod.closed_chain.urdf import load_urdf, parse_loops

__all__ = [
    "load_urdf",
    "parse_loops",
    "ClosedChainModel",
    "Loop",
    "AzimuthCoupling",
    "LOOP_TYPES",
    "COUPLING_TYPES",
    "azimuth_derivatives",
    "ConstraintRows",
    "LoopRow",
    "CouplingRow",
    "ConstrainedDynamics",
    "ForwardDynamicsResult",
    "InverseDynamicsResult",
    "rk4_step",
    "semi_implicit_euler_step",
]
