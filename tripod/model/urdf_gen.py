"""Generate the tripod's URDF (with its loop-closure elements) from a :class:`Parameters` set.

The committed ``urdf/tripod.urdf`` is the output of this module for the default parameters; a test
regenerates it and compares, so the file and the parameter set cannot drift apart. Rerun with::

    python -m tripod.model.urdf_gen            # rewrites urdf/tripod.urdf
    python -m tripod.model.urdf_gen --check    # exits 1 if the committed file is stale

Frames and joint names are described in ``docs/architecture.md``. All lengths in m, masses in kg,
inertias in kg m^2 (about the link's centre of mass, in the link frame, as URDF requires).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from tripod.parameters import Parameters

__all__ = ["generate_urdf", "DEFAULT_URDF_PATH", "LEG_NAMES"]

#: Path of the committed URDF (repository checkout).
DEFAULT_URDF_PATH = Path(__file__).resolve().parents[2] / "urdf" / "tripod.urdf"
#: Base point names of legs 1, 2, 3.
LEG_NAMES = ("A", "B", "C")


def _f(x: float) -> str:
    """Format a float reproducibly (shortest round-trip repr)."""
    r = repr(float(x))
    return "0" if r in ("0.0", "-0.0") else r


def _v(*xs: float) -> str:
    return " ".join(_f(x) for x in xs)


def _inertial(mass: float, com: tuple[float, float, float], ixx: float, iyy: float,
              izz: float) -> str:
    return (
        f'    <inertial>\n      <origin xyz="{_v(*com)}" rpy="0 0 0"/>\n'
        f'      <mass value="{_f(mass)}"/>\n'
        f'      <inertia ixx="{_f(ixx)}" ixy="0" ixz="0" iyy="{_f(iyy)}" iyz="0" izz="{_f(izz)}"/>\n'
        "    </inertial>\n"
    )


def _shape(tag: str, geometry: str, xyz: tuple[float, float, float],
           rpy: tuple[float, float, float], material: str | None) -> str:
    mat = f'      <material name="{material}"/>\n' if material else ""
    return (
        f'    <{tag}>\n      <origin xyz="{_v(*xyz)}" rpy="{_v(*rpy)}"/>\n'
        f"      <geometry>{geometry}</geometry>\n{mat}    </{tag}>\n"
    )


def _visual(geometry: str, xyz: tuple[float, float, float], material: str,
            rpy: tuple[float, float, float] = (0.0, 0.0, 0.0), collision: bool = True) -> str:
    """A ``<visual>`` element and, with ``collision``, a ``<collision>`` of the same primitive.

    Geometry only: Pinocchio's model (masses, inertias, limits) never reads these elements, so
    the dynamics do not depend on them.
    """
    out = _shape("visual", geometry, xyz, rpy, material)
    if collision:
        out += _shape("collision", geometry, xyz, rpy, None)
    return out


def _bar(p: tuple[float, float, float], q: tuple[float, float, float], radius: float,
         material: str, collision: bool = True) -> str:
    """A cylinder from ``p`` to ``q`` (both in the link frame, same z): origin and rpy."""
    dx, dy = q[0] - p[0], q[1] - p[1]
    length = math.hypot(dx, dy)
    mid = ((p[0] + q[0]) / 2, (p[1] + q[1]) / 2, (p[2] + q[2]) / 2)
    # URDF rpy: R = Rz(yaw) Ry(pitch); Ry(pi/2) turns the cylinder's z axis onto x, Rz(yaw)
    # turns x onto the edge direction.
    rpy = (0.0, math.pi / 2, math.atan2(dy, dx))
    return _visual(f'<cylinder radius="{_f(radius)}" length="{_f(length)}"/>', mid, material,
                   rpy, collision)


def _link(name: str, inertial: str = "", visual: str = "") -> str:
    """A ``<link>``; ``visual`` holds its ``<visual>`` (and ``<collision>``) elements."""
    return f'  <link name="{name}">\n{inertial}{visual}  </link>\n'


def _joint(name: str, jtype: str, parent: str, child: str, xyz=(0.0, 0.0, 0.0),
           axis: tuple[float, float, float] | None = None, limit: tuple | None = None,
           damping: float | None = None) -> str:
    s = f'  <joint name="{name}" type="{jtype}">\n'
    s += f'    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
    s += f'    <origin xyz="{_v(*xyz)}" rpy="0 0 0"/>\n'
    if axis is not None:
        s += f'    <axis xyz="{_v(*axis)}"/>\n'
    if limit is not None:
        lo, hi, effort, velocity = limit
        s += (f'    <limit lower="{_f(lo)}" upper="{_f(hi)}" effort="{_f(effort)}" '
              f'velocity="{_f(velocity)}"/>\n')
    if damping is not None:
        s += f'    <dynamics damping="{_f(damping)}" friction="0"/>\n'
    return s + "  </joint>\n"


def generate_urdf(params: Parameters | None = None, node_chain: str = "cartesian") -> str:
    """The tripod's URDF as a string, loop closures included.

    Args:
        params: Parameter set; the v1 defaults when ``None``.
        node_chain: ``"cartesian"`` (the project's model: sliders x_M, y_M, z_M, the angle gamma
            and the f10 coupling; one joint per paper coordinate) or ``"polar"`` (slider y_M,
            azimuth theta, radius rho: f10 holds by construction, no coupling element; used by
            :mod:`tripod.model.polar` for fast simulation).

    Returns:
        The URDF text. Passive joints carry ``effort="0" velocity="0"`` (unrated); the rods carry
        the LA36 load and speed and the rod friction ``xi`` as ``<dynamics damping>``; the gripper
        joints carry the servo torque, speed and range.
    """
    p = params or Parameters()
    l0, reach = p.l0, p.l_max + max(p.OA, p.OB)
    out = ['<?xml version="1.0"?>\n',
           "<!-- Generated by `python -m tripod.model.urdf_gen` from tripod.parameters.Parameters;"
           " do not edit by hand. -->\n",
           "<!-- z points down (gravity +z). Units: m, kg, kg m^2, N, N m, rad, m/s, rad/s. -->\n",
           '<robot name="tripod">\n',
           '  <material name="base"><color rgba="0.35 0.35 0.4 1"/></material>\n',
           '  <material name="pivot"><color rgba="0.15 0.15 0.15 1"/></material>\n',
           '  <material name="marker"><color rgba="0.6 0.1 0.7 1"/></material>\n',
           '  <material name="housing"><color rgba="0.2 0.4 0.8 1"/></material>\n',
           '  <material name="rod"><color rgba="0.8 0.8 0.85 1"/></material>\n',
           '  <material name="node"><color rgba="0.9 0.5 0.1 1"/></material>\n',
           '  <material name="gripper"><color rgba="0.2 0.7 0.3 1"/></material>\n',
           '  <material name="payload"><color rgba="0.7 0.2 0.2 1"/></material>\n']
    # Base: the triangle A-B-C as three bars in the plane z = 0 and a pivot block at each
    # base point (the Cardan joints' fixed halves).
    bp = p.base_points
    base_geom = "".join(_bar(bp[k], bp[(k + 1) % 3], 0.015, "base") for k in range(3))
    base_geom += "".join(_visual('<sphere radius="0.035"/>', b, "pivot") for b in bp)
    out.append(_link("base", visual=base_geom))
    for i, base_point in enumerate(p.base_points, start=1):
        cl = p.cardan_limit
        out.append(_joint(f"leg{i}_phi", "revolute", "base", f"leg{i}_cardan", base_point,
                          (1.0, 0.0, 0.0), (-cl, cl, 0.0, 0.0)))
        # The Cardan cross: a small cube turning with phi (visual only).
        out.append(_link(f"leg{i}_cardan",
                         visual=_visual('<box size="0.05 0.05 0.05"/>', (0.0, 0.0, 0.0), "pivot",
                                        collision=False)))
        out.append(_joint(f"leg{i}_delta", "revolute", f"leg{i}_cardan", f"leg{i}_housing",
                          axis=(0.0, 1.0, 0.0), limit=(-cl, cl, 0.0, 0.0)))
        ic = p.housing_central_inertia
        out.append(_link(
            f"leg{i}_housing",
            _inertial(p.m_housing, (0.0, 0.0, l0 / 2), ic, ic, 0.0),
            _visual(f'<cylinder radius="0.04" length="{_f(l0)}"/>', (0.0, 0.0, l0 / 2),
                    "housing"),
        ))
        # Joint value = leg length l_i: the rod frame's origin is M.
        out.append(_joint(f"leg{i}_prismatic", "prismatic", f"leg{i}_housing", f"leg{i}_rod",
                          axis=(0.0, 0.0, 1.0), limit=(p.l_min, p.l_max, p.F_max, p.v_max),
                          damping=p.xi))
        out.append(_link(
            f"leg{i}_rod",
            _inertial(p.m_rod, (0.0, 0.0, -l0 / 2), p.I_r, p.I_r, 0.0),
            _visual(f'<cylinder radius="0.025" length="{_f(l0)}"/>', (0.0, 0.0, -l0 / 2), "rod"),
        ))
    if node_chain == "cartesian":
        # Node chain: x_M, y_M, z_M sliders (massless), then the constructive angle gamma.
        for axis_name, axis, lim, parent, child in (
            ("x", (1.0, 0.0, 0.0), (-reach, reach), "base", "node_x_slider"),
            ("y", (0.0, 1.0, 0.0), (-reach, reach), "node_x_slider", "node_y_slider"),
            ("z", (0.0, 0.0, 1.0), (0.0, reach), "node_y_slider", "node_z_slider"),
        ):
            out.append(_joint(f"node_{axis_name}", "prismatic", parent, child, axis=axis,
                              limit=(*lim, 0.0, 0.0)))
            out.append(_link(child))
        out.append(_joint("node_gamma", "revolute", "node_z_slider", "node",
                          axis=(0.0, 1.0, 0.0),
                          limit=(-p.cardan_limit, p.cardan_limit, 0.0, 0.0)))
    elif node_chain == "polar":
        # y_M slider, then the azimuth theta about world y through the line x = z = 0, then the
        # radius rho along the turned z axis: M = (rho sin theta, y, rho cos theta) and the node
        # is turned by Ry(theta), so f10 (gamma = theta = atan(x/z)) holds by construction.
        out.append(_joint("node_y", "prismatic", "base", "node_y_slider", axis=(0.0, 1.0, 0.0),
                          limit=(-reach, reach, 0.0, 0.0)))
        out.append(_link("node_y_slider"))
        out.append(_joint("node_theta", "revolute", "node_y_slider", "node_theta_link",
                          axis=(0.0, 1.0, 0.0),
                          limit=(-p.cardan_limit, p.cardan_limit, 0.0, 0.0)))
        out.append(_link("node_theta_link"))
        out.append(_joint("node_rho", "prismatic", "node_theta_link", "node",
                          axis=(0.0, 0.0, 1.0), limit=(0.0, reach, 0.0, 0.0)))
    else:
        raise ValueError(f"node_chain must be 'cartesian' or 'polar', got {node_chain!r}")
    out.append(_link("node", _inertial(p.m4, (0.0, 0.0, 0.0), p.I_node, p.I_node, p.I_node),
                     _visual('<sphere radius="0.04"/>', (0.0, 0.0, 0.0), "node")))
    half = p.servo_range / 2
    servo = (-half, half, p.servo_torque, p.servo_speed)
    out.append(_joint("gripper_psi", "revolute", "node", "gripper_link5", axis=(0.0, 1.0, 0.0),
                      limit=servo))
    out.append(_link("gripper_link5", _inertial(p.m5, (0.0, 0.0, 0.0), p.I_5, p.I_5, p.I_5),
                     _visual('<box size="0.06 0.03 0.03"/>', (0.0, 0.0, 0.0), "gripper")))
    out.append(_joint("gripper_alpha", "revolute", "gripper_link5", "gripper_link6",
                      axis=(1.0, 0.0, 0.0), limit=servo))
    out.append(_link("gripper_link6", _inertial(p.m6, (0.0, 0.0, p.l_c6), p.I_6, p.I_6, p.I_6),
                     _visual(f'<cylinder radius="0.02" length="{_f(2 * p.l_c6)}"/>',
                             (0.0, 0.0, p.l_c6), "gripper")))
    out.append(_joint("gripper_beta", "revolute", "gripper_link6", "gripper_link7",
                      axis=(0.0, 0.0, 1.0), limit=servo))
    out.append(_link("gripper_link7", _inertial(p.m7, (0.0, 0.0, p.l_c7), p.I_7, p.I_7, p.I_7),
                     _visual('<box size="0.08 0.02 0.04"/>', (0.0, 0.0, p.l_c7), "gripper")))
    out.append(_joint("payload_joint", "fixed", "gripper_link7", "payload"))
    out.append(_link("payload", _inertial(p.m_w, (0.0, 0.0, p.l_cw), p.I_w, p.I_w, p.I_w),
                     _visual('<box size="0.1 0.1 0.06"/>', (0.0, 0.0, p.l_cw), "payload")))
    out.append(_joint("E_joint", "fixed", "gripper_link7", "E", xyz=(0.0, 0.0, p.l_E)))
    out.append(_link("E", visual=_visual('<sphere radius="0.015"/>', (0.0, 0.0, 0.0), "marker",
                                         collision=False)))
    out.append("  <!-- Loop closures (tripod URDF extension of URDF+; see docs/architecture.md):"
               " the three rod ends meet at M (f1..f9 of (4)). -->\n")
    for i in (1, 2, 3):
        out.append(
            f'  <loop name="leg{i}_at_M" type="spherical">\n'
            f'    <predecessor link="leg{i}_rod"><origin xyz="0 0 0" rpy="0 0 0"/></predecessor>\n'
            '    <successor link="node"><origin xyz="0 0 0" rpy="0 0 0"/></successor>\n'
            '    <axis xyz="0 0 1"/>\n'
            "  </loop>\n"
        )
    if node_chain == "cartesian":
        out.append(
            "  <!-- f10 of (4): the constructive angle gamma = atan(x_M / z_M). -->\n"
            '  <coupling name="f10_constructive_angle" type="azimuth">\n'
            '    <joint name="node_gamma"/>\n'
            '    <point link="node" xyz="0 0 0"/>\n'
            '    <axis xyz="0 1 0"/>\n'
            '    <reference xyz="0 0 1"/>\n'
            "  </coupling>\n"
        )
    out.append("</robot>\n")
    return "".join(out)


def main(argv: list[str] | None = None) -> int:
    """Write (or with ``--check`` verify) ``urdf/tripod.urdf`` from the default parameters."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=DEFAULT_URDF_PATH, help="output path")
    ap.add_argument("--check", action="store_true", help="exit 1 if the file differs")
    args = ap.parse_args(argv)
    text = generate_urdf()
    if args.check:
        same = args.out.exists() and args.out.read_text() == text
        print(f"{args.out}: {'up to date' if same else 'STALE (rerun python -m tripod.model.urdf_gen)'}")
        return 0 if same else 1
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
