"""Fast forward dynamics of the full tripod through an equivalent tree with a polar node chain.

The project's full model (:class:`tripod.Tripod`, ``variant="full"``) carries one joint per paper
coordinate: sliders x_M, y_M, z_M, the angle gamma, and the f10 coupling
gamma = atan(x_M / z_M) as a custom constraint row, so its forward dynamics needs a KKT system
assembled in Python. The same mechanism can be written with the node on a *polar* chain: a slider
y_M, an azimuth theta about the world y axis through the line x = z = 0, and a radius rho along the
turned z axis. Then M = (rho sin theta, y_M, rho cos theta), the node is turned by Ry(theta), and
f10 holds by construction (gamma = theta). The polar tree has 15 coordinates and only the three
spherical loops, which ``pin.constraintDynamics`` solves natively in C++.

:class:`PolarForwardDynamics` maps a state of the project's full model to the polar tree, calls
``pin.constraintDynamics`` and maps the accelerations back:

    theta = atan2(x, z), rho = sqrt(x^2 + z^2)
    x'' = rho'' sin th + 2 rho' th' cos th + rho th'' cos th - rho th'^2 sin th
    z'' = rho'' cos th - 2 rho' th' sin th - rho th'' sin th - rho th'^2 cos th
    gamma'' = theta'' (- Kd (gamma' - theta') - Kp (gamma - theta) with Baumgarte gains)

It is the same physics (``tests/test_polar.py`` checks it against the KKT route to round-off) at a
fraction of the cost; :meth:`tripod.Tripod.forward_dynamics` and the simulator use it.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from .exceptions import ParameterError, SingularPoseError
from .loader import load_urdf
from .urdf_gen import generate_urdf

if TYPE_CHECKING:
    from .robot import Tripod

__all__ = ["PolarForwardDynamics"]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_SHARED = ("leg1_phi", "leg1_delta", "leg1_prismatic", "leg2_phi", "leg2_delta", "leg2_prismatic",
           "leg3_phi", "leg3_delta", "leg3_prismatic", "node_y", "gripper_psi", "gripper_alpha",
           "gripper_beta")


class PolarForwardDynamics:
    """Forward dynamics of ``robot`` (a full :class:`tripod.Tripod`) by the polar node tree.

    Args:
        robot: The full model whose coordinates the inputs and outputs use.
        baumgarte: ``(Kp, Kd)`` (1/s^2, 1/s) for the loops (Pinocchio's corrector) and the gamma
            row; ``None`` for none.

    Raises:
        ParameterError: ``robot`` is not the full variant.
    """

    def __init__(self, robot: "Tripod", baumgarte: tuple[float, float] | None = None):
        if robot.variant != "full":
            raise ParameterError("PolarForwardDynamics needs the full model (variant='full')")
        self.robot = robot
        chain = load_urdf(generate_urdf(robot.params, node_chain="polar"), from_string=True,
                          gravity=(0.0, 0.0, robot.params.g))
        model = chain.model  # gravity (0, 0, +g) set by load_urdf
        self.model = model
        self.data = model.createData()
        full = robot.model
        iq = lambda m, n: m.idx_qs[m.getJointId(n)]  # noqa: E731
        self._shared_full = np.array([iq(full, n) for n in _SHARED])
        self._shared_polar = np.array([iq(model, n) for n in _SHARED])
        self._x, self._z, self._gamma = (iq(full, "node_x"), iq(full, "node_z"),
                                         iq(full, "node_gamma"))
        self._theta, self._rho = iq(model, "node_theta"), iq(model, "node_rho")
        self.cms = chain.constraint_models(_LWA)
        self.cds = chain.constraint_datas(self.cms)
        pin.initConstraintDynamics(model, self.data, self.cms, self.cds)
        self.prox = pin.ProximalSettings(1e-14, 1e-12, 10)
        self.baumgarte = None
        self.set_baumgarte(baumgarte)
        dyn = robot.dynamics
        # actuated coordinates and rod friction in the polar tree's order
        polar_of_full = dict(zip(self._shared_full.tolist(), self._shared_polar.tolist(),
                                 strict=True))
        self._act = np.array([polar_of_full[int(i)] for i in dyn.actuated])
        self._neg_friction = np.zeros(model.nv)
        self._neg_friction[self._shared_polar] = -dyn.friction[self._shared_full]
        self._qp = np.zeros(model.nq)
        self._vp = np.zeros(model.nv)
        self._a = np.zeros(full.nv)

    def set_baumgarte(self, baumgarte: tuple[float, float] | None) -> None:
        """Set the stabilisation gains ``(Kp, Kd)`` (1/s^2, 1/s), or ``None``."""
        kp, kd = (0.0, 0.0) if baumgarte is None else (float(baumgarte[0]), float(baumgarte[1]))
        for cm in self.cms:
            cm.m_baumgarte_parameters.Kp = kp
            cm.m_baumgarte_parameters.Kd = kd
        self.baumgarte = None if baumgarte is None else (kp, kd)

    def to_polar(self, q, v) -> tuple[np.ndarray, np.ndarray]:
        """(q, v) of the full model as (q, v) of the polar tree (theta, rho from x_M, z_M)."""
        qp, vp = self._qp, self._vp
        qp[self._shared_polar] = q[self._shared_full]
        vp[self._shared_polar] = v[self._shared_full]
        x, z, dx, dz = q.item(self._x), q.item(self._z), v.item(self._x), v.item(self._z)
        rho2 = x * x + z * z
        if rho2 < 1e-18:
            raise SingularPoseError("M is on the line x = z = 0: the azimuth is undefined",
                                    measure=math.sqrt(rho2), threshold=1e-9)
        rho = math.sqrt(rho2)
        qp[self._theta] = math.atan2(x, z)
        qp[self._rho] = rho
        vp[self._theta] = (z * dx - x * dz) / rho2
        vp[self._rho] = (x * dx + z * dz) / rho
        return qp, vp

    def forward(self, q, v, u) -> np.ndarray:
        """Accelerations (nv,) of the full model for actuator efforts ``u`` (rods N, servos N m),
        rod friction included. ``q``, ``v`` are full-model vectors (finite; not re-checked)."""
        qp, vp = self.to_polar(q, v)
        tau = self._neg_friction * vp
        tau[self._act] += u
        ap = pin.constraintDynamics(self.model, self.data, qp, vp, tau, self.cms, self.cds,
                                    self.prox)
        a = self._a
        a[self._shared_full] = ap[self._shared_polar]
        th, rho = qp.item(self._theta), qp.item(self._rho)
        dth, drho = vp.item(self._theta), vp.item(self._rho)
        ddth, ddrho = ap.item(self._theta), ap.item(self._rho)
        if not (math.isfinite(ddth) and math.isfinite(ddrho)):
            raise SingularPoseError("forward dynamics gave a non-finite acceleration",
                                    measure=0.0, threshold=0.0)
        s, c = math.sin(th), math.cos(th)
        a[self._x] = ddrho * s + 2.0 * drho * dth * c + rho * ddth * c - rho * dth * dth * s
        a[self._z] = ddrho * c - 2.0 * drho * dth * s - rho * ddth * s - rho * dth * dth * c
        dd_gamma = ddth
        if self.baumgarte is not None:
            kp, kd = self.baumgarte
            dd_gamma -= kd * (v.item(self._gamma) - dth) + kp * (q.item(self._gamma) - th)
        a[self._gamma] = dd_gamma
        return a.copy()

    @property
    def loop_forces(self) -> np.ndarray:
        """The loop multipliers of the last :meth:`forward` (9,), N (``data.lambda_c``)."""
        return np.array(self.data.lambda_c)
