"""The tripod in MuJoCo's MJCF: the same tree, inertias, closures, actuators and friction.

:func:`mjcf_text` writes the mechanism as the polar node tree (:mod:`tripod.model.polar`: f10
holds by construction), read from the same Pinocchio model the plant integrates: one body per
joint (hinge or slide about the joint's axis), each body's mass, centre of mass and full
inertia, the three leg-to-node closures as ``connect`` equalities between sites at the rod ends
and at M, the rods' LA36 characteristic as ``general`` actuators (force = r u - s dl/dt, the
control clamped to +-u_max) and the rod friction as joint damping. The servos are ``motor``
actuators (torque = control, N m) without the servo loop of :class:`tripod.model.servo.ServoModel`.

MuJoCo refuses moving bodies without mass; the massless joints of the tree (the Cardan's first
axis, the node's sliders) get ``boundmass`` / ``boundinertia`` (1e-9 kg, 1e-12 kg m^2), a
difference of 1e-9 relative to the bodies they carry.

Units SI; z points down, gravity +g along z (``docs/conventions.md`` section 1).
"""

from __future__ import annotations

import numpy as np

from tripod.closed_chain.topology import JOINT_KINDS
from tripod.exceptions import ParameterError
from tripod.model.compiled import polar_chain
from tripod.model.polar import PolarForwardDynamics
from tripod.model.robot import Tripod
from tripod.parameters import Parameters

__all__ = ["mjcf_text", "initial_state", "ROD_JOINTS", "SERVO_JOINTS"]

ROD_JOINTS = ("leg1_prismatic", "leg2_prismatic", "leg3_prismatic")
SERVO_JOINTS = ("gripper_psi", "gripper_alpha", "gripper_beta")
_AXES = ("1 0 0", "0 1 0", "0 0 1")


def _f(x: float) -> str:
    return f"{float(x):.17g}"


def _vec(v) -> str:
    return " ".join(_f(x) for x in v)


def mjcf_text(params: Parameters | None = None, *, timestep: float = 1e-3,
              integrator: str = "RK4", solref: tuple[float, float] | None = None,
              solimp: tuple[float, ...] | None = None) -> str:
    """The MJCF document of the tripod (see the module docstring).

    Args:
        params: The parameter set (v1 when ``None``).
        timestep: MuJoCo's step, s.
        integrator: MuJoCo's integrator (``"RK4"``, ``"Euler"``, ``"implicitfast"``...).
        solref, solimp: The equalities' constraint softness (MuJoCo's defaults when ``None``).

    Raises:
        ParameterError: a joint placement with a rotation, or a joint type MuJoCo's writer here
            does not map.
    """
    p = params if params is not None else Parameters()
    chain = polar_chain(p)
    model = chain.model
    body_of = {0: None}
    lines = []
    for j in range(1, model.njoints):
        kind, axis = JOINT_KINDS.get(model.joints[j].shortname(), (None, None))
        M = model.jointPlacements[j]
        if kind is None or not np.array_equal(M.rotation, np.eye(3)):
            raise ParameterError(f"joint {model.names[j]!r} cannot be written to MJCF here")
        Y = model.inertias[j]
        I = Y.inertia
        name = model.names[j]
        damping = p.xi if name in ROD_JOINTS else 0.0
        inertial = (f'<inertial pos="{_vec(Y.lever)}" mass="{_f(Y.mass)}" '
                    f'fullinertia="{_vec([I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]])}"/>'
                    if Y.mass > 0.0 else "")
        body_of[j] = name
        lines.append((int(model.parents[j]),
                      f'<body name="{name}" pos="{_vec(M.translation)}">{inertial}'
                      f'<joint name="{name}" type="{"hinge" if kind == "R" else "slide"}" '
                      f'axis="{_AXES[axis]}" damping="{_f(damping)}" limited="false"/>'))
    sites: dict[int, list[str]] = {}
    equalities = []
    for loop, (f1, f2) in zip(chain.loops, chain.loop_frames, strict=True):
        for side, fid in (("pred", f1), ("succ", f2)):
            fr = model.frames[fid]
            sites.setdefault(fr.parentJoint, []).append(
                f'<site name="{loop.name}_{side}" pos="{_vec(fr.placement.translation)}"/>')
        equalities.append(f'<connect name="{loop.name}" site1="{loop.name}_pred" '
                          f'site2="{loop.name}_succ"{_soft(solref, solimp)}/>')

    def body(j: int) -> str:
        head = next(text for parent, text in lines if text.startswith(f'<body name="{body_of[j]}"'))
        kids = "".join(body(k) for k in range(1, model.njoints) if int(model.parents[k]) == j)
        return head + "".join(sites.get(j, [])) + kids + "</body>"

    world = "".join(body(j) for j in range(1, model.njoints) if int(model.parents[j]) == 0)
    acts = [f'<general name="{n}" joint="{n}" gainprm="{_f(p.r)}" biasprm="0 0 {_f(-p.s)}" '
            f'ctrllimited="true" ctrlrange="{_f(-p.u_max)} {_f(p.u_max)}"/>' for n in ROD_JOINTS]
    acts += [f'<motor name="{n}" joint="{n}" ctrllimited="false"/>' for n in SERVO_JOINTS]
    return (f'<mujoco model="tripod">\n<compiler boundmass="1e-9" boundinertia="1e-12"/>\n'
            f'<option timestep="{_f(timestep)}" integrator="{integrator}" '
            f'gravity="0 0 {_f(p.g)}"/>\n<worldbody>{world}</worldbody>\n'
            f'<equality>{"".join(equalities)}</equality>\n'
            f'<actuator>{"".join(acts)}</actuator>\n</mujoco>\n')


def _soft(solref, solimp) -> str:
    out = ""
    if solref is not None:
        out += f' solref="{_vec(solref)}"'
    if solimp is not None:
        out += f' solimp="{_vec(solimp)}"'
    return out


def initial_state(robot: Tripod, q, v) -> tuple[np.ndarray, np.ndarray]:
    """MuJoCo's (qpos, qvel) of a full-model state (q, v): the polar tree's coordinates, in the
    order of :func:`mjcf_text`'s joints (the polar model's)."""
    polar = PolarForwardDynamics(robot.model, robot.params, robot.dynamics.actuated,
                                 robot.dynamics.friction)
    qp, vp = polar.to_polar(np.asarray(q, dtype=float), np.asarray(v, dtype=float))
    return qp.copy(), vp.copy()
