"""The tripod in MuJoCo's MJCF: the same tree, inertias, limits, closures, actuators and friction.

:func:`mjcf_text` writes the mechanism as the polar node tree (:mod:`tripod.model.polar`: the
gamma coupling f10 holds by construction, so it needs no equality), read from the same Pinocchio
model the plant integrates:

* one body per joint, named after its link (``leg1_rod``, ``node``, ``gripper_link7``...), with
  the joint (hinge or slide about the joint's axis, same name as in the URDF), the body's mass,
  centre of mass and full inertia (the payload merged into ``gripper_link7``, as in Pinocchio),
  and the joint's range as a MuJoCo limit;
* the three leg-to-node closures as ``connect`` equalities between the sites
  ``leg{i}_at_M_pred`` (rod end) and ``leg{i}_at_M_succ`` (M, on the node); sites ``M`` and
  ``E`` mark the node's point M and the gripper's point E;
* the rods' LA36 characteristic (21) as ``general`` actuators with an affine bias,
  force = r u - s dl/dt, the control clamped to the drivers' +-u_max (``ctrlrange``);
* the rod friction xi as joint damping;
* the servos (``servos=``): ``"motor"`` (torque = control, N m, the servo loop left to the user)
  or ``"position"``: the servo loop of :class:`tripod.model.servo.ServoModel` in its linear
  range, torque = K (target - angle) - K_v rate with K = stall / band and
  K_v = stall (kd + 1 / no_load_speed), clamped to +-stall (``forcerange``); the control is the
  target angle, rad. This equals ``ServoModel.torque`` while |duty| < 1; beyond, the servo's
  duty saturates before the back-EMF is subtracted, which an affine actuator cannot express.

What the MJCF does not carry: the rods' speed and force ratings (v_max, F_max: ratings, not
clamps, in the plant too); MuJoCo enforces the joint ranges as soft limit constraints where the
plant stops the run with an event; the closures are MuJoCo's soft constraints
(``solref``/``solimp``), where the plant holds them to round-off (``docs/mujoco.md``).

MuJoCo refuses moving bodies without mass; the massless joints of the tree (the Cardan's first
axis, the node's sliders) get ``boundmass`` / ``boundinertia`` (1e-9 kg, 1e-12 kg m^2), a
difference of 1e-9 relative to the bodies they carry.

Units SI; z points down, gravity +g along z (``docs/conventions.md`` section 1).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from tripod.closed_chain.topology import JOINT_KINDS
from tripod.exceptions import ParameterError
from tripod.model.compiled import polar_chain
from tripod.model.polar import PolarForwardDynamics
from tripod.model.robot import Tripod
from tripod.model.servo import ServoModel
from tripod.parameters import Parameters

__all__ = ["mjcf_text", "initial_state", "ROD_JOINTS", "SERVO_JOINTS", "SERVO_MODES",
           "INTEGRATORS", "BOUND_MASS", "BOUND_INERTIA"]

ROD_JOINTS = ("leg1_prismatic", "leg2_prismatic", "leg3_prismatic")
SERVO_JOINTS = ("gripper_psi", "gripper_alpha", "gripper_beta")
#: The servo actuators :func:`mjcf_text` writes (see the module docstring).
SERVO_MODES = ("motor", "position")
#: MuJoCo's integrators (the ``integrator`` attribute of ``<option>``).
INTEGRATORS = ("Euler", "RK4", "implicit", "implicitfast")
#: The compiler's bound on the masses and inertias of the massless bodies, kg and kg m^2.
BOUND_MASS = 1e-9
BOUND_INERTIA = 1e-12
_AXES = ("1 0 0", "0 1 0", "0 0 1")
_MARKERS = {"node": "M", "E": "E"}  # Pinocchio frame -> marker site


def _f(x: float) -> str:
    return f"{float(x):.17g}"


def _vec(v) -> str:
    return " ".join(_f(x) for x in v)


def _finite_tuple(value, name: str, sizes: tuple[int, ...]) -> tuple[float, ...]:
    try:
        out = tuple(float(x) for x in value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be {' or '.join(map(str, sizes))} numbers, "
                             f"got {value!r}") from None
    if len(out) not in sizes or not all(math.isfinite(x) for x in out):
        raise ParameterError(f"{name} must be {' or '.join(map(str, sizes))} finite numbers, "
                             f"got {value!r}")
    return out


def _check_options(timestep, integrator, solref, solimp, servos):
    """The validated (timestep, solref, solimp) of :func:`mjcf_text`."""
    if isinstance(timestep, bool) or not isinstance(timestep, (int, float)) \
            or not math.isfinite(timestep) or not 0.0 < timestep <= 0.1:
        raise ParameterError(f"timestep must be a step in (0, 0.1] s, got {timestep!r}")
    if integrator not in INTEGRATORS:
        raise ParameterError(f"integrator must be one of {INTEGRATORS}, got {integrator!r}")
    if servos not in SERVO_MODES:
        raise ParameterError(f"servos must be one of {SERVO_MODES}, got {servos!r}")
    if solref is not None:
        solref = _finite_tuple(solref, "solref", (2,))
        if not (solref[0] > 0.0 and solref[1] > 0.0):
            raise ParameterError(f"solref must be (time constant > 0 s, damping ratio > 0), "
                                 f"got {solref!r}")
        if solref[0] < 2.0 * timestep:
            # MuJoCo would silently raise it to 2 timesteps (its refsafe flag): refuse instead
            raise ParameterError(f"solref's time constant must be at least 2 timesteps "
                                 f"({2.0 * timestep:g} s), got {solref[0]!r} s")
    if solimp is not None:
        solimp = _finite_tuple(solimp, "solimp", (3, 5))
        d0, d1, width = solimp[:3]
        if not (0.0 < d0 < 1.0 and 0.0 < d1 < 1.0 and width >= 0.0):
            raise ParameterError(f"solimp must be (dmin, dmax in (0, 1), width >= 0 m"
                                 f"[, midpoint, power]), got {solimp!r}")
    return float(timestep), solref, solimp


def mjcf_text(params: Parameters | None = None, *, timestep: float = 1e-3,
              integrator: str = "RK4", solref: tuple[float, float] | None = None,
              solimp: tuple[float, ...] | None = None, servos: str = "motor",
              servo: ServoModel | None = None) -> str:
    """The MJCF document of the tripod (see the module docstring).

    Args:
        params: The parameter set (v1 when ``None``): the plant's true parameters, e.g.
            :func:`tripod.sim.plant_parameters` of a payload and a friction scale.
        timestep: MuJoCo's step, s, in (0, 0.1].
        integrator: One of :data:`INTEGRATORS`.
        solref: The closures' (time constant s, damping ratio), both > 0, the time constant at
            least 2 timesteps (MuJoCo's default (0.02, 1) when ``None``).
        solimp: The closures' impedance (dmin, dmax, width[, midpoint, power]) (MuJoCo's
            default when ``None``).
        servos: One of :data:`SERVO_MODES`.
        servo: The servo model of ``servos="position"`` (``ServoModel.for_robot`` of the full
            model of ``params`` when ``None``; the plant tunes it to the *nominal* robot, pass
            that one for a plant with another payload).

    Raises:
        ParameterError: an option outside its range (named), a joint placement with a
            rotation, or a joint type the writer does not map.
    """
    timestep, solref, solimp = _check_options(timestep, integrator, solref, solimp, servos)
    p = params if params is not None else Parameters()
    chain = polar_chain(p)
    model = chain.model
    link_of = {f.parentFrame: f.name for f in model.frames if str(f.type) == "BODY"}
    heads: dict[int, str] = {}
    for j in range(1, model.njoints):
        kind, axis = JOINT_KINDS.get(model.joints[j].shortname(), (None, None))
        M = model.jointPlacements[j]
        if kind is None or not np.array_equal(M.rotation, np.eye(3)):
            raise ParameterError(f"joint {model.names[j]!r} cannot be written to MJCF here")
        Y = model.inertias[j]
        I = Y.inertia
        name = model.names[j]
        iq = model.idx_qs[j]
        lo, hi = model.lowerPositionLimit[iq], model.upperPositionLimit[iq]
        damping = p.xi if name in ROD_JOINTS else 0.0
        inertial = (f'<inertial pos="{_vec(Y.lever)}" mass="{_f(Y.mass)}" '
                    f'fullinertia="{_vec([I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]])}"/>'
                    if Y.mass > 0.0 else "")
        link = link_of.get(model.getFrameId(name, pin.FrameType.JOINT), name)
        heads[j] = (f'<body name="{link}" pos="{_vec(M.translation)}">{inertial}'
                    f'<joint name="{name}" type="{"hinge" if kind == "R" else "slide"}" '
                    f'axis="{_AXES[axis]}" damping="{_f(damping)}" limited="true" '
                    f'range="{_f(lo)} {_f(hi)}"/>')
    sites: dict[int, list[str]] = {}
    for frame, site in _MARKERS.items():
        fr = model.frames[model.getFrameId(frame)]
        sites.setdefault(fr.parentJoint, []).append(
            f'<site name="{site}" pos="{_vec(fr.placement.translation)}"/>')
    equalities = []
    for loop, (f1, f2) in zip(chain.loops, chain.loop_frames, strict=True):
        for side, fid in (("pred", f1), ("succ", f2)):
            fr = model.frames[fid]
            sites.setdefault(fr.parentJoint, []).append(
                f'<site name="{loop.name}_{side}" pos="{_vec(fr.placement.translation)}"/>')
        equalities.append(f'<connect name="{loop.name}" site1="{loop.name}_pred" '
                          f'site2="{loop.name}_succ"{_soft(solref, solimp)}/>')

    def body(j: int) -> str:
        kids = "".join(body(k) for k in range(1, model.njoints) if int(model.parents[k]) == j)
        return heads[j] + "".join(sites.get(j, [])) + kids + "</body>"

    world = "".join(body(j) for j in range(1, model.njoints) if int(model.parents[j]) == 0)
    acts = [f'<general name="{n}" joint="{n}" gaintype="fixed" biastype="affine" '
            f'gainprm="{_f(p.r)}" biasprm="0 0 {_f(-p.s)}" '
            f'ctrllimited="true" ctrlrange="{_f(-p.u_max)} {_f(p.u_max)}"/>' for n in ROD_JOINTS]
    acts += _servo_actuators(p, servos, servo)
    return (f'<mujoco model="tripod">\n'
            f'<compiler boundmass="{_f(BOUND_MASS)}" boundinertia="{_f(BOUND_INERTIA)}" '
            f'angle="radian"/>\n'
            f'<option timestep="{_f(timestep)}" integrator="{integrator}" '
            f'gravity="0 0 {_f(p.g)}"/>\n<worldbody>{world}</worldbody>\n'
            f'<equality>{"".join(equalities)}</equality>\n'
            f'<actuator>{"".join(acts)}</actuator>\n</mujoco>\n')


def _servo_actuators(p: Parameters, servos: str, servo: ServoModel | None) -> list[str]:
    if servos == "motor":
        return [f'<motor name="{n}" joint="{n}" ctrllimited="false"/>' for n in SERVO_JOINTS]
    sm = servo if servo is not None else ServoModel.for_robot(Tripod("full", params=p))
    K = sm.stall_torque / sm.band
    out = []
    for n, kd in zip(SERVO_JOINTS, sm.kd, strict=True):
        Kv = sm.stall_torque * (kd + 1.0 / sm.no_load_speed)
        out.append(f'<general name="{n}" joint="{n}" gaintype="fixed" biastype="affine" '
                   f'gainprm="{_f(K)}" biasprm="0 {_f(-K)} {_f(-Kv)}" ctrllimited="false" '
                   f'forcelimited="true" forcerange="{_f(-sm.stall_torque)} '
                   f'{_f(sm.stall_torque)}"/>')
    return out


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
