"""The topology and the numbers of a fixed-base Pinocchio tree, for generated code.

A generated function of the tree (:mod:`tripod.closed_chain.symbolic`) bakes in the topology
(parents, joint types and axes, joint-placement rotations) and takes every physical number as an
input. :class:`TreeTopology` is that split: built from a Pinocchio model, it compares equal to
the topology of another model exactly when generated code is valid for it
(:meth:`TreeTopology.check_model`), and :meth:`TreeTopology.parameter_vector` lays the model's
numbers out in the inputs' order. It needs Pinocchio only (no CasADi), so that the run-time side
of the compiled plant can use it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from tripod.exceptions import ParameterError

__all__ = ["JointSpec", "TreeTopology", "PARAMS_PER_JOINT", "JOINT_KINDS"]

#: Input numbers per joint: translation (3), mass (1), centre of mass (3), central inertia
#: (Ixx, Ixy, Iyy, Ixz, Iyz, Izz).
PARAMS_PER_JOINT = 13
#: Pinocchio joint models handled, as (kind, axis): "R" revolute, "P" prismatic; 0, 1, 2 = x, y, z.
JOINT_KINDS = {"JointModelRX": ("R", 0), "JointModelRY": ("R", 1), "JointModelRZ": ("R", 2),
               "JointModelPX": ("P", 0), "JointModelPY": ("P", 1), "JointModelPZ": ("P", 2)}


@dataclass(frozen=True)
class JointSpec:
    """The fixed topology of one joint.

    Attributes:
        name: Joint name.
        parent: Index of the parent joint (0 = the world).
        kind: ``"R"`` (revolute) or ``"P"`` (prismatic).
        axis: 0, 1, 2 for x, y, z of the joint frame.
        rotation: The joint placement's rotation in the parent frame (3x3, constant).
    """

    name: str
    parent: int
    kind: str
    axis: int
    rotation: tuple[tuple[float, ...], ...]


class TreeTopology:
    """The topology of a fixed-base Pinocchio model of 1-DoF joints.

    Args:
        model: The Pinocchio model (joints RX, RY, RZ, PX, PY, PZ only; ``nq == nv``).

    Attributes:
        joints: The :class:`JointSpec` of each joint, in model order.
        nq: Number of coordinates. n_params: Length of :meth:`parameter_vector`.

    Raises:
        ParameterError: another joint type, or a joint with several coordinates.
    """

    def __init__(self, model: pin.Model):
        joints = []
        for j in range(1, model.njoints):
            kind = model.joints[j].shortname()
            if kind not in JOINT_KINDS:
                raise ParameterError(f"joint {model.names[j]!r} is a {kind}; generated code "
                                     f"handles {sorted(JOINT_KINDS)} only")
            k, axis = JOINT_KINDS[kind]
            rot = tuple(tuple(float(x) for x in row) for row in model.jointPlacements[j].rotation)
            joints.append(JointSpec(model.names[j], int(model.parents[j]), k, axis, rot))
        if model.nq != model.nv or model.nq != len(joints):
            raise ParameterError("generated code needs one configuration variable per joint")
        self.joints = tuple(joints)
        self.nq = model.nq
        self.n_params = PARAMS_PER_JOINT * len(joints) + 3

    def __eq__(self, other: object) -> bool:
        return isinstance(other, TreeTopology) and self.joints == other.joints

    def __hash__(self) -> int:
        return hash(self.joints)

    def check_model(self, model: pin.Model) -> None:
        """Refuse a model whose topology differs from this one.

        Raises:
            ParameterError: names, parents, joint types, axes or placement rotations differ.
        """
        other = TreeTopology(model)
        for a, b in zip(self.joints, other.joints, strict=False):
            if a != b:
                raise ParameterError(f"the model's joint {b.name!r} differs from the generated "
                                     f"code's {a.name!r} ({a} != {b}); regenerate the code")
        if len(self.joints) != len(other.joints):
            raise ParameterError(f"the model has {len(other.joints)} joints, the generated code "
                                 f"{len(self.joints)}; regenerate the code")

    def parameter_vector(self, model: pin.Model) -> np.ndarray:
        """The numbers of ``model`` in the input layout (after :meth:`check_model`).

        Per joint j (in model order): the joint placement's translation (m), the mass (kg), the
        centre of mass in the joint frame (m) and the central inertia Ixx, Ixy, Iyy, Ixz, Iyz,
        Izz (kg m^2); then the gravity vector (m/s^2).
        """
        self.check_model(model)
        out = []
        for j in range(1, model.njoints):
            Y = model.inertias[j]
            Ic = Y.inertia
            out += list(model.jointPlacements[j].translation) + [Y.mass] + list(Y.lever) + [
                Ic[0, 0], Ic[0, 1], Ic[1, 1], Ic[0, 2], Ic[1, 2], Ic[2, 2]]
        out += list(model.gravity.linear)
        return np.asarray(out, dtype=float)

    def check_zeros(self, values: np.ndarray, nonzero: np.ndarray, what: str = "the model") -> None:
        """Refuse a parameter vector with a non-zero entry where generated code has a structural
        zero (``nonzero`` False).

        Raises:
            ParameterError: naming the joint and the quantity.
        """
        bad = np.flatnonzero((np.asarray(values) != 0.0) & ~np.asarray(nonzero, dtype=bool))
        if bad.size:
            i = int(bad[0])
            j, k = divmod(i, PARAMS_PER_JOINT)
            names = ("tx", "ty", "tz", "mass", "cx", "cy", "cz", "Ixx", "Ixy", "Iyy", "Ixz",
                     "Iyz", "Izz")
            where = (f"joint {self.joints[j].name!r}, {names[k]}" if j < len(self.joints)
                     else f"gravity[{i - PARAMS_PER_JOINT * len(self.joints)}]")
            raise ParameterError(f"{what} has {where} = {values[i]!r}, which the generated code "
                                 "takes as a structural zero; regenerate the code "
                                 "(python -m tripod.model.codegen)")

    def branches(self) -> list[list[int]]:
        """The joints (0-based) of each subtree hanging from the world, in model order. The mass
        matrix of a fixed-base tree is block-diagonal over these branches."""
        root_of: list[int] = []
        for js in self.joints:
            root_of.append(len(root_of) if js.parent == 0 else root_of[js.parent - 1])
        roots = sorted(set(root_of))
        return [[j for j, r in enumerate(root_of) if r == root] for root in roots]
