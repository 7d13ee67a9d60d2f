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

It is the same physics (``tests/model/test_polar.py`` checks it against the KKT route to round-off) at a
fraction of the cost; :meth:`tripod.Tripod.forward_dynamics` and the simulator use it.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pinocchio as pin

from tripod.closed_chain import load_urdf
from tripod.exceptions import ParameterError, SingularPoseError
from tripod.model.urdf_gen import generate_urdf
from tripod.parameters import Parameters

__all__ = ["PolarForwardDynamics"]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_SHARED = ("leg1_phi", "leg1_delta", "leg1_prismatic", "leg2_phi", "leg2_delta", "leg2_prismatic",
           "leg3_phi", "leg3_delta", "leg3_prismatic", "node_y", "gripper_psi", "gripper_alpha",
           "gripper_beta")


class PolarForwardDynamics:
    """Forward dynamics of the full tripod model by the polar node tree.

    Args:
        model: The project's full model (``Tripod("full").model``): its coordinates are those of
            the inputs and outputs.
        params: The parameters the polar tree is generated from (the same as ``model``'s).
        actuated: v-indices in ``model`` of the actuated coordinates, in the order of the
            efforts ``u`` (rods, then servos).
        friction: Viscous coefficient per v-index of ``model`` (nv,), N s/m.
        baumgarte: ``(Kp, Kd)`` (1/s^2, 1/s) for the loops (Pinocchio's corrector) and the gamma
            row; ``None`` for none.

    Raises:
        ParameterError: ``model`` is not the full model (no node_x, node_z, node_gamma joints),
            or ``actuated``/``friction`` do not fit it.
    """

    def __init__(self, model: pin.Model, params: Parameters | None = None, actuated=None,
                 friction=None, baumgarte: tuple[float, float] | None = None):
        if not isinstance(model, pin.Model):  # tripod 0.1: PolarForwardDynamics(robot)
            model, params, actuated, friction = self._from_robot(model)
        for name in ("node_x", "node_z", "node_gamma"):
            if not model.existJointName(name):
                raise ParameterError(f"PolarForwardDynamics needs the full model (variant='full'):"
                                     f" the model has no joint {name!r}")
        if params is None or actuated is None or friction is None:
            raise ParameterError("PolarForwardDynamics needs params, actuated and friction")
        friction = np.asarray(friction, dtype=float)
        if friction.shape != (model.nv,):
            raise ParameterError(f"friction must have nv = {model.nv} entries, got {friction.shape}")
        chain = load_urdf(generate_urdf(params, node_chain="polar"), from_string=True,
                          gravity=(0.0, 0.0, params.g))
        polar = chain.model  # gravity (0, 0, +g) set by load_urdf
        self.model = polar
        self.data = polar.createData()
        iq = lambda m, n: m.idx_qs[m.getJointId(n)]  # noqa: E731
        self._shared_full = np.array([iq(model, n) for n in _SHARED])
        self._shared_polar = np.array([iq(polar, n) for n in _SHARED])
        self._x, self._z, self._gamma = (iq(model, "node_x"), iq(model, "node_z"),
                                         iq(model, "node_gamma"))
        self._theta, self._rho = iq(polar, "node_theta"), iq(polar, "node_rho")
        self.cms = chain.constraint_models(_LWA)
        self.cds = chain.constraint_datas(self.cms)
        pin.initConstraintDynamics(polar, self.data, self.cms, self.cds)
        self.prox = pin.ProximalSettings(1e-14, 1e-12, 10)
        self.baumgarte = None
        self.set_baumgarte(baumgarte)
        # actuated coordinates and rod friction in the polar tree's order
        polar_of_full = dict(zip(self._shared_full.tolist(), self._shared_polar.tolist(),
                                 strict=True))
        self._act = np.array([polar_of_full[int(i)] for i in np.asarray(actuated, dtype=int)])
        self._neg_friction = np.zeros(polar.nv)
        self._neg_friction[self._shared_polar] = -friction[self._shared_full]
        self._qp = np.zeros(polar.nq)
        self._vp = np.zeros(polar.nv)
        self._a = np.zeros(model.nv)

    @staticmethod
    def _from_robot(robot):
        """(model, params, actuated, friction) of a full ``tripod.Tripod`` (deprecated call)."""
        warnings.warn("PolarForwardDynamics(robot) is deprecated since tripod 0.2; pass "
                      "(robot.model, robot.params, robot.dynamics.actuated, "
                      "robot.dynamics.friction), or use robot.polar_dynamics",
                      DeprecationWarning, stacklevel=3)
        if getattr(robot, "variant", None) != "full":
            raise ParameterError("PolarForwardDynamics needs the full model (variant='full')")
        return robot.model, robot.params, robot.dynamics.actuated, robot.dynamics.friction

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
