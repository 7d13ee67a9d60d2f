"""The tripod itself: its URDF, coordinates, closed-form kinematics, servo model and dynamics.

:class:`Tripod` is the entry point (also ``tripod.Tripod``); the closed forms it uses are in
:mod:`tripod.model.kinematics`, the map to the paper's 16 coordinates in
:mod:`tripod.model.coordinates`, the fast forward dynamics of the full model in
:mod:`tripod.model.polar`.
"""

from tripod.model import kinematics
from tripod.model.coordinates import JOINT_OF, PAPER_COORDINATES, CoordinateMap
from tripod.model.polar import PolarForwardDynamics
from tripod.model.robot import VARIANTS, Tripod, TripodInverseDynamics
from tripod.model.servo import ServoModel
from tripod.model.urdf_gen import DEFAULT_URDF_PATH, generate_urdf

__all__ = [
    "Tripod",
    "TripodInverseDynamics",
    "VARIANTS",
    "PAPER_COORDINATES",
    "JOINT_OF",
    "CoordinateMap",
    "PolarForwardDynamics",
    "ServoModel",
    "generate_urdf",
    "DEFAULT_URDF_PATH",
    "kinematics",
]
