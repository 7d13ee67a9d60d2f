"""tripod: dynamics and control of a parallel-serial tripod manipulator, on Pinocchio.

The public API (units SI throughout; see ``docs/architecture.md`` for frames and signs):

* :class:`Tripod` -- the mechanism: ``Tripod(variant="full" | "reduced", **overrides)`` with
  closed-form kinematics, constrained forward and inverse dynamics and energies.
* :class:`Parameters` -- the SPEC v1 parameter set, validated overrides, provenance.
* :data:`PAPER_COORDINATES` -- the paper's 16 coordinates, mapped one-to-one onto ``q``.
* :func:`load_urdf` -- a generic URDF loader that reads loop-closure elements.
* :mod:`tripod.exceptions` -- every error the package raises.
"""

from .coordinates import PAPER_COORDINATES
from .dynamics import ForwardDynamicsResult, InconsistentMotionError
from .exceptions import (
    ActuatorLimitWarning,
    JointLimitError,
    LoopSpecificationError,
    NearSingularWarning,
    NonFiniteInputError,
    ParameterError,
    SingularPoseError,
    StrokeError,
    TripodError,
    WorkspaceError,
)
from .loader import ClosedChainModel, load_urdf
from .parameters import PARAMETER_INFO, Parameters
from .robot import VARIANTS, Tripod, TripodInverseDynamics

__version__ = "0.1.0"

__all__ = [
    "Tripod",
    "TripodInverseDynamics",
    "ForwardDynamicsResult",
    "VARIANTS",
    "Parameters",
    "PARAMETER_INFO",
    "PAPER_COORDINATES",
    "ClosedChainModel",
    "load_urdf",
    "TripodError",
    "ParameterError",
    "NonFiniteInputError",
    "WorkspaceError",
    "StrokeError",
    "JointLimitError",
    "SingularPoseError",
    "LoopSpecificationError",
    "InconsistentMotionError",
    "ActuatorLimitWarning",
    "NearSingularWarning",
    "__version__",
]
