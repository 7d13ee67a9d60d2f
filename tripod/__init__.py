"""tripod: dynamics and control of a parallel-serial tripod manipulator, on Pinocchio.

The public API (units SI throughout; see ``docs/architecture.md`` for frames and signs):

* :class:`Tripod` -- the mechanism: ``Tripod(variant="full" | "reduced", **overrides)`` with
  closed-form kinematics, constrained forward and inverse dynamics and energies.
* :class:`Parameters` -- the default parameter set v1, validated overrides, provenance.
* :data:`PAPER_COORDINATES` -- the paper's 16 coordinates, mapped one-to-one onto ``q``.
* :func:`load_urdf` -- a generic URDF loader that reads loop-closure elements.
* :mod:`tripod.exceptions` -- every error the package raises.
"""

from tripod import _compat
from tripod.closed_chain import ClosedChainModel, ForwardDynamicsResult, load_urdf
from tripod.exceptions import (
    ActuatorLimitWarning,
    InconsistentMotionError,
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
from tripod.model.coordinates import PAPER_COORDINATES
from tripod.model.robot import VARIANTS, Tripod, TripodInverseDynamics
from tripod.parameters import PARAMETER_INFO, Parameters

__version__ = "0.1.0"

_compat.install()


def __getattr__(name: str):
    """Old module paths (``from tripod import loader``) as deprecated aliases."""
    return _compat.package_getattr(name)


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
