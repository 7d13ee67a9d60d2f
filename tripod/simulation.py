"""Closed-loop simulation of the tripod: the plant, the controller interface, the episode runner.

The **plant** (:class:`Plant`) is the full constrained model of SPEC section 5 driven through its
actuators:

* the three LA36 rods by voltage through the static characteristic of (21), read as the plant's
  physics: F = r sat(u) - s dl/dt, with sat(u) = clip(u, -u_max, u_max) (the driver's supply; a
  larger command is *saturated*, counted in :attr:`Plant.saturation_count`, never refused);
* rod friction -xi dl/dt (inside the model, :class:`tripod.Tripod`);
* the three gripper servos (psi, alpha, beta) by a position target through :class:`ServoModel`:
  a proportional-derivative position loop driving a DC motor whose torque-speed line has the
  rated stall torque (3.5 N m) and no-load speed (2.8 rad/s), plus a current limit at the stall
  torque; the loop runs inside the servo, i.e. continuously, inside every integrator stage;
* stroke end-stops and the servo range: leaving them ends the run with a :class:`PlantEvent`
  (the plant stops; it never clamps a coordinate silently);
* potentiometer-like sensors of l_i and dl_i/dt with optional white Gaussian noise from a seeded
  :class:`numpy.random.Generator` (:meth:`Plant.measure`);
* the loop-constraint violation, logged every control period.

Time stepping is fixed-step (1 ms by default) RK4 of the index-1 constrained dynamics with
Baumgarte stabilisation, the voltages and servo targets held constant over a step (zero-order
hold); ``docs/tracking.md`` gives the measurements behind that choice (:func:`drift_study`).

:func:`run_episode` runs a :class:`Controller` (``reset(trajectory)``, then
``controller(t, l_meas, dl_meas) -> Command``) against a plant along a trajectory and returns a
:class:`SimulationLog`. Everything is SI (m, s, N, V, rad) unless a name says otherwise.

Example:
    >>> from tripod.controllers import CompensatingController
    >>> from tripod.trajectories import PackagingParabola
    >>> plant = Plant()                                   # full model, RK4, 1 ms
    >>> move = PackagingParabola.from_params(plant.robot.params)
    >>> log = run_episode(plant, CompensatingController("full"), move)
    >>> round(float(log.rms_error_mm), 3) < 0.05
    True
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np
import pinocchio as pin

from . import kinematics as kin
from .exceptions import (
    JointLimitError,
    ParameterError,
    SingularPoseError,
    TripodError,
    WorkspaceError,
)
from .integrators import rk4_step, semi_implicit_euler_step
from .parameters import Parameters
from .polar import PolarForwardDynamics
from .robot import Tripod
from .trajectories import Trajectory

__all__ = [
    "INTEGRATORS",
    "STABILISATIONS",
    "DEFAULT_BAUMGARTE",
    "RATE_NOISE_WINDOW",
    "CONSTRAINT_EVENT_TOLERANCE",
    "ServoModel",
    "Command",
    "Controller",
    "PlantEvent",
    "PlantStoppedError",
    "Plant",
    "ReferenceSamples",
    "reference_samples",
    "check_trajectory",
    "SimulationLog",
    "run_episode",
    "plant_parameters",
    "drift_study",
]

#: Fixed-step integrators accepted by :class:`Plant` (``tripod.integrators``).
INTEGRATORS = ("rk4", "semi-implicit-euler")
#: Constraint stabilisation schemes accepted by :class:`Plant`.
STABILISATIONS = ("baumgarte", "projection", "none")
#: Default Baumgarte gains (Kp, Kd) = (w^2, 2 w), w = 50 rad/s, critically damped: the
#: constraint error obeys e'' + Kd e' + Kp e = 0 with a 20 ms time constant, 20 steps of 1 ms
#: (w dt = 0.05, far inside RK4's stability region). See ``docs/tracking.md``.
DEFAULT_BAUMGARTE = (2500.0, 100.0)
#: Differencing window of the rate sensor, s: the rate noise is sqrt(2) sigma_l / window.
RATE_NOISE_WINDOW = 0.01
#: A loop residual above this (m) ends the run with a ``"constraint"`` event: the integration
#: has broken down (the measured drift is 11 orders of magnitude smaller, ``docs/tracking.md``).
CONSTRAINT_EVENT_TOLERANCE = 1e-3


# ------------------------------------------------------------------------------------------------
# servos
# ------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ServoModel:
    """Gripper servo: an internal PD position loop driving a torque- and speed-limited motor.

    duty d = clip((target - angle) / band - kd * rate, -1, 1) (the loop), then the motor's
    torque-speed line, as for the rods (21): T = stall (d - rate / no_load_speed), limited to
    |T| <= stall (current limit). So |T| <= 3.5 N m always, and the servo cannot drive its joint
    faster than 2.8 rad/s. Inverting it gives the target that produces a torque T at a rate w:
    target = angle + band (T / stall + w / no_load_speed + kd w) (:meth:`target_for`).

    Attributes:
        stall_torque: Stall (and current-limit) torque, N m (``Parameters.servo_torque``).
        no_load_speed: No-load speed, rad/s (``Parameters.servo_speed``).
        band: Proportional band, rad: the position error that saturates the duty (1 deg).
        kd: Rate gain of each servo (psi, alpha, beta), s, tuned by :meth:`for_robot` for
            critical damping at the nominal gripper inertia.
        half_range: Half the servo range, rad (the angle limit, +-90 deg).
    """

    stall_torque: float = 3.5
    no_load_speed: float = 2.8
    band: float = math.radians(1.0)
    kd: tuple[float, float, float] = (0.0, 0.0, 0.0)
    half_range: float = math.pi / 2

    @classmethod
    def for_robot(cls, robot: Tripod, *, band: float = math.radians(1.0)) -> ServoModel:
        """Servos rated as ``robot.params`` and tuned to the nominal gripper inertia.

        The rate gain kd_j gives a critically damped loop for the inertia M_jj of the servo's
        joint at the start of the packaging move: stall (kd_j + 1/no_load) = 2 sqrt(K M_jj),
        K = stall / band (kd_j = 0 when the motor's own back-EMF already damps critically).
        """
        p = robot.params
        kd = (0.0, 0.0, 0.0)
        if robot.variant == "full":
            q = robot.inverse_kinematics((p.x0, p.y0, p.z0))
            Mq = pin.crba(robot.model, robot.model.createData(), q)
            stiffness = p.servo_torque / band
            kd = tuple(max(0.0, 2.0 * math.sqrt(stiffness * Mq[j, j]) / p.servo_torque
                           - 1.0 / p.servo_speed) for j in robot.servo_index)
        return cls(p.servo_torque, p.servo_speed, band, kd, p.servo_range / 2)

    def torque(self, target: np.ndarray, angle: np.ndarray, rate: np.ndarray) -> np.ndarray:
        """Servo torques (3,), N m, for targets, angles (rad) and rates (rad/s)."""
        duty = np.minimum(np.maximum((target - angle) / self.band - self._kd * rate, -1.0), 1.0)
        T = self.stall_torque * (duty - rate / self.no_load_speed)
        return np.minimum(np.maximum(T, -self.stall_torque), self.stall_torque)

    @property
    def _kd(self) -> np.ndarray:
        return np.asarray(self.kd)

    def target_for(self, angle, rate, torque=None) -> np.ndarray:
        """The target (rad) at which the servo gives ``torque`` (N m, 0 if None) at ``angle``
        (rad) and ``rate`` (rad/s), when that lies inside the duty and current limits."""
        angle = np.asarray(angle, dtype=float)
        rate = np.asarray(rate, dtype=float)
        duty = rate / self.no_load_speed + np.asarray(self.kd) * rate
        if torque is not None:
            duty = duty + np.asarray(torque, dtype=float) / self.stall_torque
        return angle + self.band * duty


# ------------------------------------------------------------------------------------------------
# commands, controllers, events
# ------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Command:
    """One control command.

    Attributes:
        voltages: Actuator voltages u_1..3, (3,) V (may exceed u_max: the plant saturates).
        servo_targets: Servo position targets (psi, alpha, beta), (3,) rad, or ``None`` to keep
            the previous targets.
    """

    voltages: np.ndarray
    servo_targets: np.ndarray | None = None


@runtime_checkable
class Controller(Protocol):
    """What :func:`run_episode` drives: ``reset`` once per episode, then one call per period."""

    def reset(self, trajectory: Trajectory) -> None:
        """Prepare for a new episode along ``trajectory``."""

    def __call__(self, t: float, l_meas: np.ndarray, dl_meas: np.ndarray) -> Command:
        """The command at time ``t`` (s) from the measured lengths (m) and rates (m/s)."""


@dataclass(frozen=True)
class PlantEvent:
    """Why the plant stopped.

    Attributes:
        kind: ``"end_stop"`` (a rod reached its stroke end), ``"servo_range"`` (a gripper angle
            left the servo range), ``"constraint"`` (the loop residual exceeded
            :data:`CONSTRAINT_EVENT_TOLERANCE`), ``"non_finite"`` (the state became NaN/inf),
            ``"singular"`` (the dynamics became singular) or ``"controller_error"`` (the
            controller raised, recorded by :func:`run_episode` with ``catch_errors=True``).
        t: Time of the event, s (for an end-stop: the crossing time, interpolated in the step).
        index: Leg (1..3) or servo (1..3 = psi, alpha, beta) number, or ``None``.
        value: The offending value (m or rad), or NaN.
        margin: How far beyond the limit, m or rad (NaN when not applicable).
        message: A sentence for humans.
    """

    kind: str
    t: float
    index: int | None
    value: float
    margin: float
    message: str

    def __str__(self) -> str:
        return self.message


class PlantStoppedError(TripodError, RuntimeError):
    """:meth:`Plant.step` was called after an event stopped the plant (call ``reset`` first)."""


# ------------------------------------------------------------------------------------------------
# helpers
# ------------------------------------------------------------------------------------------------
def plant_parameters(base: Parameters, *, payload_mass: float | None = None,
                     friction_scale: float = 1.0) -> Parameters:
    """The plant's true parameters: ``base`` with a payload mass and a friction scale.

    The payload's central inertia scales with its mass (same body, other density):
    I_w = base.I_w m_w / base.m_w (unchanged when base.m_w = 0).

    Raises:
        ParameterError: a negative payload or friction scale, or a non-finite value.
    """
    over: dict[str, float] = {}
    if payload_mass is not None:
        m = float(payload_mass)
        if not math.isfinite(m) or m < 0.0:
            raise ParameterError(f"payload_mass must be a finite mass >= 0 kg, got {payload_mass!r}")
        over["m_w"] = m
        if base.m_w > 0.0:
            over["I_w"] = base.I_w * m / base.m_w
    fs = float(friction_scale)
    if not math.isfinite(fs) or fs < 0.0:
        raise ParameterError(f"friction_scale must be finite and >= 0, got {friction_scale!r}")
    if fs != 1.0:
        over["xi"] = base.xi * fs
    return base.replace(**over) if over else base


def _third_column(theta, alpha):
    """Gripper axis Ry(theta) Rx(alpha) e_z (Rz(beta) leaves e_z), as (..., 3)."""
    ca = np.cos(alpha)
    return np.stack([np.sin(theta) * ca, -np.sin(alpha), np.cos(theta) * ca], axis=-1)


@dataclass(frozen=True)
class ReferenceSamples:
    """The programmed motion sampled at times ``t``, with everything derived from it.

    Attributes:
        t: Times, (N,) s.
        p, dp, ddp: Point M, (N, 3) m, m/s, m/s^2.
        gripper, dgripper, ddgripper: Relative gripper angles (psi, alpha, beta) and rates,
            (N, 3) rad, rad/s, rad/s^2 (world orientation resolved: psi = -gamma).
        l, dl, ddl: Programmed leg lengths l_pr and rates, (N, 3) m, m/s, m/s^2.
        p_E: Programmed position of E, (N, 3) m.
    """

    t: np.ndarray
    p: np.ndarray
    dp: np.ndarray
    ddp: np.ndarray
    gripper: np.ndarray
    dgripper: np.ndarray
    ddgripper: np.ndarray
    l: np.ndarray
    dl: np.ndarray
    ddl: np.ndarray
    p_E: np.ndarray

    def at(self, k: int) -> ReferenceSamples:
        """Sample ``k`` as a one-row :class:`ReferenceSamples`."""
        return ReferenceSamples(*(getattr(self, f)[k:k + 1] for f in self.__dataclass_fields__))


def reference_samples(params: Parameters, trajectory: Trajectory, t, *, check: bool = True
                      ) -> ReferenceSamples:
    """Programmed lengths (inverse kinematics) and E of ``trajectory`` at times ``t`` (vectorised).

    dl = u.dp, ddl = u.ddp + (|dp|^2 - dl^2) / l (as :func:`tripod.kinematics.leg_state`);
    gamma = atan2(x, z) with its rates; E = M + l_E Ry(gamma + psi) Rx(alpha) e_z.

    Args:
        params: Geometry (OA, OB, l_E, stroke, Cardan limit).
        trajectory: The programmed motion.
        t: Times, (N,) s, within [0, duration].
        check: Validate with :func:`check_trajectory` first.

    Raises:
        WorkspaceError, StrokeError, JointLimitError, SingularPoseError: (with ``check``) the
            motion leaves the workspace; the message names the time, the leg and the margin.
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))
    p, dp, ddp = trajectory.sample_many(t)
    d = p[:, None, :] - kin.base_points(params)[None, :, :]
    l = np.linalg.norm(d, axis=2)
    u = d / l[:, :, None]
    dl = np.einsum("nij,nj->ni", u, dp)
    ddl = np.einsum("nij,nj->ni", u, ddp) + (np.einsum("nj,nj->n", dp, dp)[:, None] - dl**2) / l
    x, z, dx, dz, ddx, ddz = p[:, 0], p[:, 2], dp[:, 0], dp[:, 2], ddp[:, 0], ddp[:, 2]
    gam = np.arctan2(x, z)
    r2 = x * x + z * z
    num = z * dx - x * dz
    dgam = num / r2
    ddgam = (z * ddx - x * ddz) / r2 - 2.0 * num * (x * dx + z * dz) / r2**2
    g = trajectory.gripper_many(t)
    if g is None:
        zero = np.zeros_like(gam)
        grip = np.stack([-gam, zero, zero], axis=1)
        dgrip = np.stack([-dgam, zero, zero], axis=1)
        ddgrip = np.stack([-ddgam, zero, zero], axis=1)
    else:
        grip, dgrip, ddgrip = (np.array(a, dtype=float) for a in g)
    p_E = p + params.l_E * _third_column(gam + grip[:, 0], grip[:, 1])
    ref = ReferenceSamples(t, p, dp, ddp, grip, dgrip, ddgrip, l, dl, ddl, p_E)
    if check:
        check_trajectory(params, trajectory, ref)
    return ref


def check_trajectory(params: Parameters, trajectory: Trajectory, ref: ReferenceSamples | None = None,
                     *, samples: int = 1001) -> None:
    """Refuse a trajectory that leaves the workspace, the stroke, the Cardan or servo range.

    Checks every sample of ``ref`` (or ``samples`` equally spaced times) at once, then re-runs
    :func:`tripod.kinematics.check_point` on the first bad sample to raise its precise error,
    with the time and the trajectory added to the message.

    Raises:
        WorkspaceError (z_M <= 0), StrokeError, JointLimitError (Cardan or servo angle),
        SingularPoseError.
    """
    if ref is None:
        ref = reference_samples(params, trajectory, trajectory.times(samples), check=False)
    p, l = ref.p, ref.l
    u = (p[:, None, :] - kin.base_points(params)[None]) / l[:, :, None]
    delta = np.arcsin(np.clip(u[:, :, 0], -1.0, 1.0))
    phi = np.arctan2(-u[:, :, 1], u[:, :, 2])
    sv = np.linalg.svd(u, compute_uv=False)
    bad = ((p[:, 2] <= 0.0) | np.any(l < params.l_min, axis=1) | np.any(l > params.l_max, axis=1)
           | np.any(np.abs(delta) > params.cardan_limit, axis=1)
           | np.any(np.abs(phi) > params.cardan_limit, axis=1)
           | (sv[:, -1] / sv[:, 0] < kin.SINGULARITY_THRESHOLD))
    where = f"trajectory {trajectory!r} at t = {{t:.6g}} s, M = {{p}} m"
    if np.any(bad):
        k = int(np.argmax(bad))
        ctx = where.format(t=ref.t[k], p=np.array2string(p[k], precision=4))
        try:
            kin.check_point(params, p[k])
        except SingularPoseError as exc:
            raise SingularPoseError(f"{exc} ({ctx})", measure=exc.measure,
                                    threshold=exc.threshold) from exc
        except WorkspaceError as exc:
            raise type(exc)(f"{exc} ({ctx})", leg=exc.leg, margin=exc.margin) from exc
        raise WorkspaceError(f"the programmed motion leaves the workspace ({ctx})")
    over = np.abs(ref.gripper) > params.servo_range / 2
    if np.any(over):
        k = int(np.argwhere(over)[0][0])
        kin.check_gripper_angles(params, ref.gripper[k],
                                 where.format(t=ref.t[k], p=np.array2string(p[k], precision=4)))


# ------------------------------------------------------------------------------------------------
# the plant
# ------------------------------------------------------------------------------------------------
class Plant:
    """The full constrained tripod with its actuators, servos, end-stops and sensors.

    Args:
        robot: The plant's mechanism (nominal ``Tripod("full")`` when ``None``). The mismatch
            arguments below build the plant's own copy with other parameters.
        dt: Physics step, s (1 ms by default).
        integrator: ``"rk4"`` (default) or ``"semi-implicit-euler"``.
        baumgarte: (Kp, Kd), 1/s^2 and 1/s, for ``stabilisation="baumgarte"``.
        stabilisation: ``"baumgarte"`` (default), ``"projection"`` (least-squares projection of
            q and v onto the constraints after every step) or ``"none"``.
        sensor_noise_std: Standard deviation of the length sensors' noise, m (0: exact).
        rate_noise_std: Standard deviation of the rate sensors' noise, m/s; ``None`` means
            sqrt(2) sensor_noise_std / :data:`RATE_NOISE_WINDOW` (a differenced potentiometer).
        payload_mass: True payload m_w, kg (``None``: that of ``robot``); the payload's inertia
            scales with it (:func:`plant_parameters`).
        friction_scale: Factor on the rods' viscous friction xi.
        seed: Seed of the sensor-noise generator (``numpy.random.default_rng``).
        servo: The servo model; ``None`` tunes :meth:`ServoModel.for_robot` to the *nominal*
            ``robot`` (the hardware does not know the payload).

    Attributes:
        t: Time, s.  q, v: State (model order).  last_forces: Rod forces applied over the last
        step (the integrator's weighted mean of r sat(u) - s dl), (3,) N.  last_servo_torques:
        likewise for the servos, N m.  saturation_count: Steps in which some |u| > u_max.
        steps: Steps taken since the last reset.  event: The :class:`PlantEvent` that stopped
        the plant, or ``None``.
    """

    def __init__(self, robot: Tripod | None = None, *, dt: float = 1e-3, integrator: str = "rk4",
                 baumgarte: tuple[float, float] = DEFAULT_BAUMGARTE,
                 stabilisation: str = "baumgarte", sensor_noise_std: float = 0.0,
                 rate_noise_std: float | None = None, payload_mass: float | None = None,
                 friction_scale: float = 1.0, seed: int | None = None,
                 servo: ServoModel | None = None):
        nominal = robot if robot is not None else Tripod("full")
        params = plant_parameters(nominal.params, payload_mass=payload_mass,
                                  friction_scale=friction_scale)
        self.robot = nominal if params is nominal.params else Tripod(nominal.variant, params=params)
        self.params = self.robot.params
        if not (isinstance(dt, (int, float)) and math.isfinite(dt) and 0.0 < dt <= 0.1):
            raise ParameterError(f"dt must be a step in (0, 0.1] s, got {dt!r}")
        self.dt = float(dt)
        if integrator not in INTEGRATORS:
            raise ParameterError(f"integrator must be one of {INTEGRATORS}, got {integrator!r}")
        if stabilisation not in STABILISATIONS:
            raise ParameterError(
                f"stabilisation must be one of {STABILISATIONS}, got {stabilisation!r}")
        self.integrator = integrator
        self.stabilisation = stabilisation
        kp, kd = (float(x) for x in baumgarte)
        if not (math.isfinite(kp) and math.isfinite(kd) and kp >= 0 and kd >= 0):
            raise ParameterError(f"baumgarte gains must be finite and >= 0, got {baumgarte!r}")
        self.baumgarte = (kp, kd)
        self._bg = self.baumgarte if stabilisation == "baumgarte" else None
        for name, val in (("sensor_noise_std", sensor_noise_std),
                          ("rate_noise_std", 0.0 if rate_noise_std is None else rate_noise_std)):
            if not (math.isfinite(val) and val >= 0.0):
                raise ParameterError(f"{name} must be finite and >= 0, got {val!r}")
        self.sensor_noise_std = float(sensor_noise_std)
        self.rate_noise_std = (math.sqrt(2.0) * self.sensor_noise_std / RATE_NOISE_WINDOW
                               if rate_noise_std is None else float(rate_noise_std))
        self.seed = seed
        self.rng = np.random.default_rng(seed)
        self.servo = servo if servo is not None else ServoModel.for_robot(nominal)
        self.has_servos = self.robot.variant == "full"
        self._rod = self.robot.rod_index
        self._sv = self.robot.servo_index
        self._step = rk4_step if integrator == "rk4" else semi_implicit_euler_step
        base = kin.base_points(self.params)
        self._base = base
        self._iq = {n: self.robot.index(n) for n in ("x_M", "y_M", "z_M", "l1", "l2", "l3")}
        self._idelta = np.array([self.robot.index(f"delta{i}") for i in (1, 2, 3)])
        self._iphi = np.array([self.robot.index(f"phi{i}") for i in (1, 2, 3)])
        self._iM = np.array([self._iq["x_M"], self._iq["y_M"], self._iq["z_M"]])
        self._igamma = self.robot.index("gamma") if self.has_servos else None
        self._phi_out = np.zeros(10 if self.has_servos else 9)
        self._polar = (PolarForwardDynamics(self.robot, baumgarte=self._bg)
                       if self.has_servos else None)
        q0 = self.robot.inverse_kinematics((self.params.x0, self.params.y0, self.params.z0))
        self.reset(q0, np.zeros(self.robot.model.nv))

    # --- state --------------------------------------------------------------------------
    def reset(self, q, v, *, seed: int | None = None) -> None:
        """Set the state, time 0, and clear the event and the counters.

        Args:
            q, v: State (model order, nq and nv entries), finite.
            seed: Re-seed the noise generator (``None`` keeps its stream).

        Raises:
            NonFiniteInputError: NaN or infinity in q or v.
        """
        nv = self.robot.model.nv
        self.q = kin.as_finite_vector(q, "q", nv).copy()
        self.v = kin.as_finite_vector(v, "v", nv).copy()
        if seed is not None:
            self.seed = seed
            self.rng = np.random.default_rng(seed)
        self.t = 0.0
        self.steps = 0
        self.event: PlantEvent | None = None
        self.saturation_count = 0
        self.saturated = np.zeros(3, dtype=bool)
        self.voltages = np.zeros(3)
        self.servo_targets = self.q[self._sv].copy() if self.has_servos else None
        self.last_forces = self.rod_forces(self.voltages)
        self.last_servo_torques = self._servo_torques(self.q, self.v) if self.has_servos else None

    def lengths(self) -> np.ndarray:
        """True leg lengths (3,), m."""
        return self.q[self._rod].copy()

    def length_rates(self) -> np.ndarray:
        """True rod speeds (3,), m/s."""
        return self.v[self._rod].copy()

    def servo_angles(self) -> np.ndarray | None:
        """True gripper angles (psi, alpha, beta), rad (``None`` without servos)."""
        return self.q[self._sv].copy() if self.has_servos else None

    def measure(self) -> tuple[np.ndarray, np.ndarray]:
        """Potentiometer readings (l, dl/dt), m and m/s, with the configured seeded noise."""
        l, dl = self.q[self._rod].copy(), self.v[self._rod].copy()
        if self.sensor_noise_std > 0.0:
            l += self.rng.normal(0.0, self.sensor_noise_std, 3)
        if self.rate_noise_std > 0.0:
            dl += self.rng.normal(0.0, self.rate_noise_std, 3)
        return l, dl

    def point_E(self) -> np.ndarray:
        """True position of E (3,), m (closed form, equal to ``robot.point_E(q)``)."""
        q = self.q
        pM = q[self._iM]
        if not self.has_servos:
            return pM + np.array([0.0, 0.0, self.params.l_E])
        psi, alpha = q[self._sv[0]], q[self._sv[1]]
        return pM + self.params.l_E * _third_column(q[self._igamma] + psi, alpha)

    def point_M(self) -> np.ndarray:
        """True position of M (3,), m."""
        return self.q[self._iM].copy()

    def residual(self) -> np.ndarray:
        """Constraint residuals in closed form: per leg P_i + l_i u_i - M (m), then for the full
        model f10 as the displacement of E it causes, l_E (gamma - atan2(x_M, z_M)) (m)."""
        phi = self._phi(self.q)
        if self.has_servos:
            phi[-1] *= self.params.l_E
        return phi

    def _phi(self, q) -> np.ndarray:
        """phi(q) of :class:`tripod.dynamics.ConstrainedDynamics` (m; f10 in rad), closed form."""
        d, p, l = q[self._idelta], q[self._iphi], q[self._rod]
        lcd = l * np.cos(d)
        out = self._phi_out.copy()
        out[0:9:3] = self._base[:, 0] + l * np.sin(d) - q[self._iM[0]]
        out[1:9:3] = self._base[:, 1] - lcd * np.sin(p) - q[self._iM[1]]
        out[2:9:3] = self._base[:, 2] + lcd * np.cos(p) - q[self._iM[2]]
        if self.has_servos:
            out[9] = q[self._igamma] - math.atan2(q[self._iM[0]], q[self._iM[2]])
        return out

    def forward_dynamics(self, q, v, efforts) -> np.ndarray:
        """Accelerations (nv,) for actuator efforts (rod forces N, then servo torques N m).

        The full plant integrates the polar node tree (:class:`tripod.polar.PolarForwardDynamics`:
        ``pin.constraintDynamics`` in C++, f10 by construction, Pinocchio's Baumgarte corrector on
        the loops and the same gains on the gamma row), equal to
        the KKT route (:meth:`tripod.dynamics.ConstrainedDynamics.forward`) to round-off on the
        constraint manifold and 2.5-4x cheaper (``benchmarks/dynamics_speed.py``). A reduced plant
        uses the KKT route with the closed-form residual (:meth:`_phi`) in its Baumgarte term.
        """
        if self._polar is not None:
            return self._polar.forward(q, v, efforts)
        dyn = self.robot.dynamics
        res = None if self._bg is None else self._phi(q)
        return dyn.forward(q, v, efforts, baumgarte=self._bg, residual=res).a

    def constraint_violation(self) -> float:
        """|residual|_inf, m (see :meth:`residual`)."""
        return float(np.abs(self.residual()).max())

    def velocity_violation(self) -> float:
        """|J v|_inf of the loop rows, m/s (the velocity-level drift)."""
        J, _ = self.robot.dynamics.jacobian_drift(self.q, self.v)
        return float(np.abs(J[:9] @ self.v).max())

    # --- actuators -----------------------------------------------------------------------
    def saturate(self, voltages) -> np.ndarray:
        """The voltages the drivers apply: clip(u, -u_max, u_max), V."""
        return np.clip(voltages, -self.params.u_max, self.params.u_max)

    def rod_forces(self, voltages, v=None) -> np.ndarray:
        """Rod forces F = r sat(u) - s dl/dt (3,), N, at the current (or given) velocity."""
        dl = (self.v if v is None else v)[self._rod]
        return self.params.r * self.saturate(voltages) - self.params.s * dl

    def _servo_torques(self, q, v) -> np.ndarray:
        return self.servo.torque(self.servo_targets, q[self._sv], v[self._sv])

    # --- stepping ------------------------------------------------------------------------
    def step(self, voltages, servo_targets=None) -> PlantEvent | None:
        """Advance one step ``dt`` with the voltages and servo targets held constant.

        Args:
            voltages: (3,) V, finite. |u| > u_max is saturated by the drivers (counted).
            servo_targets: (psi, alpha, beta) targets, rad, within the servo range; ``None``
                keeps the previous ones (at reset: the current angles). Ignored without servos.

        Returns:
            ``None``, or the :class:`PlantEvent` that stopped the plant in this step.

        Raises:
            NonFiniteInputError: NaN or infinity in a command.
            ValueError: a command of the wrong size.
            JointLimitError: a servo target outside the servo range (the servo cannot be
                commanded there; refused, not clamped).
            PlantStoppedError: the plant was stopped by an earlier event.
        """
        if self.event is not None:
            raise PlantStoppedError(f"the plant stopped at t = {self.event.t:.4f} s "
                                    f"({self.event.message}); call reset() first")
        u = kin.as_finite_vector(voltages, "voltages", 3)
        if servo_targets is not None and self.has_servos:
            tg = kin.as_finite_vector(servo_targets, "servo_targets", 3)
            over = np.abs(tg) > self.servo.half_range
            if np.any(over):
                j = int(np.argmax(over))
                raise JointLimitError(
                    f"servo target {('psi', 'alpha', 'beta')[j]} = {math.degrees(tg[j]):.3f} deg "
                    f"is outside the servo range +-{math.degrees(self.servo.half_range):.1f} deg",
                    leg=None, margin=float(abs(tg[j]) - self.servo.half_range))
            self.servo_targets = tg.copy()
        self.saturated = np.abs(u) > self.params.u_max
        if self.saturated.any():
            self.saturation_count += 1
        self.voltages = u.copy()
        us = self.saturate(u)
        r, s = self.params.r, self.params.s
        rod, sv, robot = self._rod, self._sv, self.robot
        forces: list[np.ndarray] = []
        torques: list[np.ndarray] = []

        def accel(q, v):
            F = r * us - s * v[rod]
            forces.append(F)
            if self.has_servos:
                T = self.servo.torque(self.servo_targets, q[sv], v[sv])
                torques.append(T)
                return self.forward_dynamics(q, v, np.concatenate([F, T]))
            return self.forward_dynamics(q, v, F)

        q_old, t_old = self.q, self.t
        try:
            q, v = self._step(robot.model, accel, self.q, self.v, self.dt)
        except SingularPoseError as exc:
            return self._stop("singular", self.t, None, float("nan"), float("nan"),
                              f"the dynamics became singular at t = {self.t:.4f} s: {exc}")
        w = np.array([1, 2, 2, 1]) / 6.0 if len(forces) == 4 else np.ones(1)
        self.last_forces = np.einsum("k,kj->j", w, np.array(forces))
        if self.has_servos:
            self.last_servo_torques = np.einsum("k,kj->j", w, np.array(torques))
        self.t = t_old + self.dt
        self.steps += 1
        if not (math.isfinite(q.sum()) and math.isfinite(v.sum())):
            return self._stop("non_finite", self.t, None, float("nan"), float("nan"),
                              f"the state became non-finite at t = {self.t:.4f} s")
        if self.stabilisation == "projection":
            q, v = self._project(q, v)
        self.q, self.v = q, v
        return self._check_limits(q_old, t_old)

    def _project(self, q, v):
        """Least-squares projection: q <- q - J^+ phi(q) (two Newton passes), v <- v - J^+ J v."""
        dyn = self.robot.dynamics
        for _ in range(2):
            phi = dyn.residual(q)
            if np.abs(phi).max() < 1e-15:
                break
            J, _ = dyn.jacobian_drift(q, v)
            q = q - np.linalg.lstsq(J, phi, rcond=None)[0]
        J, _ = dyn.jacobian_drift(q, v)
        v = v - np.linalg.lstsq(J, J @ v, rcond=None)[0]
        return q, v

    def _check_limits(self, q_old, t_old) -> PlantEvent | None:
        p = self.params
        l_new, l_old = self.q[self._rod], q_old[self._rod]
        for i in range(3):
            for bound, name in ((p.l_min, "retracted"), (p.l_max, "extended")):
                crossed = l_new[i] < bound if name == "retracted" else l_new[i] > bound
                if crossed:
                    frac = (bound - l_old[i]) / (l_new[i] - l_old[i]) if l_new[i] != l_old[i] else 1.0
                    tc = t_old + float(np.clip(frac, 0.0, 1.0)) * self.dt
                    margin = abs(l_new[i] - bound)
                    return self._stop(
                        "end_stop", tc, i + 1, float(l_new[i]), float(margin),
                        f"leg {i + 1} hit its {name} end-stop ({bound:.3f} m) at t = {tc:.4f} s: "
                        f"l = {l_new[i]:.6f} m, {margin * 1e3:.3f} mm beyond the stroke "
                        f"[{p.l_min:.3f}, {p.l_max:.3f}] m")
        if self.has_servos:
            ang = self.q[self._sv]
            over = np.abs(ang) > self.servo.half_range
            if np.any(over):
                j = int(np.argmax(over))
                return self._stop(
                    "servo_range", self.t, j + 1, float(ang[j]),
                    float(abs(ang[j]) - self.servo.half_range),
                    f"servo {('psi', 'alpha', 'beta')[j]} left its range at t = {self.t:.4f} s: "
                    f"{math.degrees(ang[j]):.3f} deg")
        viol = self.constraint_violation()
        if viol > CONSTRAINT_EVENT_TOLERANCE:
            return self._stop("constraint", self.t, None, viol, viol - CONSTRAINT_EVENT_TOLERANCE,
                              f"the loop residual {viol:.3e} m exceeds "
                              f"{CONSTRAINT_EVENT_TOLERANCE:.0e} m at t = {self.t:.4f} s")
        return None

    def _stop(self, kind, t, index, value, margin, message) -> PlantEvent:
        self.event = PlantEvent(kind, float(t), index, float(value), float(margin), message)
        return self.event

    def __repr__(self) -> str:
        return (f"Plant(variant={self.robot.variant!r}, dt={self.dt}, integrator={self.integrator!r}, "
                f"stabilisation={self.stabilisation!r}, m_w={self.params.m_w}, xi={self.params.xi}, "
                f"noise={self.sensor_noise_std})")


# ------------------------------------------------------------------------------------------------
# the episode runner
# ------------------------------------------------------------------------------------------------
@dataclass(eq=False)
class SimulationLog:
    """Everything logged by :func:`run_episode`, one row per control period (N samples).

    Row k is the state at t[k] and the command computed from it (the last command is logged
    but not applied). Arrays are (N,) or (N, 3), SI.

    Attributes:
        t: Times, s.
        p_E, p_E_ref: True and programmed position of E, m.
        p_M, p_M_ref: True and programmed position of M, m.
        l, l_ref, l_meas: True, programmed and measured lengths, m.
        dl, dl_ref, dl_meas: True, programmed and measured rod speeds, m/s.
        F: Rod forces applied at t[k], r sat(u) - s dl, N.
        u: Commanded voltages, V.  u_applied: After saturation, V.
        servo: Servo targets, rad (NaN without servos).  servo_angle: True angles, rad.
        servo_ref: Programmed angles, rad.
        constraint_violation: |residual|_inf (:meth:`Plant.residual`), m.
        events: The :class:`PlantEvent` that ended the run early, if any (a list of 0 or 1).
        saturation_count: Plant steps with some |u| > u_max.
        controller: ``repr`` of the controller.  trajectory: ``repr`` of the trajectory.
        plant: ``repr`` of the plant.  wall_time: Seconds of computing.
        duration: Programmed duration, s.
    """

    t: np.ndarray
    p_E: np.ndarray
    p_E_ref: np.ndarray
    p_M: np.ndarray
    p_M_ref: np.ndarray
    l: np.ndarray
    l_ref: np.ndarray
    l_meas: np.ndarray
    dl: np.ndarray
    dl_ref: np.ndarray
    dl_meas: np.ndarray
    F: np.ndarray
    u: np.ndarray
    u_applied: np.ndarray
    servo: np.ndarray
    servo_angle: np.ndarray
    servo_ref: np.ndarray
    constraint_violation: np.ndarray
    events: list[PlantEvent] = field(default_factory=list)
    saturation_count: int = 0
    controller: str = ""
    trajectory: str = ""
    plant: str = ""
    wall_time: float = 0.0
    duration: float = 0.0

    @property
    def failed(self) -> bool:
        """``True`` when an event ended the run before the end of the move."""
        return bool(self.events)

    @property
    def error_E(self) -> np.ndarray:
        """|p_E - p_E_ref| per sample, m."""
        return np.linalg.norm(self.p_E - self.p_E_ref, axis=1)

    @property
    def rms_error_mm(self) -> float:
        """RMS of |p_E - p_E_ref| over the logged samples, mm."""
        return float(1e3 * np.sqrt(np.mean(self.error_E**2)))

    @property
    def max_error_mm(self) -> float:
        """Largest |p_E - p_E_ref|, mm."""
        return float(1e3 * self.error_E.max())


def run_episode(plant: Plant, controller: Controller, trajectory: Trajectory, *,
                control_dt: float = 1e-3, initial_state: tuple[np.ndarray, np.ndarray] | None = None,
                catch_errors: bool = False) -> SimulationLog:
    """Run ``controller`` on ``plant`` along ``trajectory`` from t = 0 to its duration.

    The trajectory is validated against the workspace first (:func:`check_trajectory` at every
    control time); the plant is reset to the programmed start state at rest (or
    ``initial_state``); the controller is reset; then at each control time t_k = k control_dt,
    k = 0..N: measure, command, log, and (for k < N) step the plant control_dt / dt times with
    that command held.

    Args:
        plant: The plant (its ``dt`` must divide ``control_dt``).
        controller: Any :class:`Controller`.
        trajectory: The programmed motion; its duration must be a multiple of ``control_dt``
            (to 1e-9 s).
        control_dt: Control period, s.
        initial_state: ``(q, v)`` to start from instead of the programmed start at rest.
        catch_errors: Record an exception of the controller (a :class:`TripodError`, e.g. a
            forward kinematics failure on a noisy reading) as a ``"controller_error"`` event and
            return the log so far, instead of raising.

    Returns:
        The :class:`SimulationLog` (ended early, with ``events``, if the plant stopped).

    Raises:
        WorkspaceError, StrokeError, JointLimitError, SingularPoseError: the trajectory leaves
            the workspace (nothing is run).
        ParameterError: incompatible control_dt, dt and duration.
        NonFiniteInputError, JointLimitError: the controller issued a NaN voltage or an
            out-of-range servo target (refused by :meth:`Plant.step`).
    """
    wall0 = time.perf_counter()
    if not (math.isfinite(control_dt) and control_dt > 0):
        raise ParameterError(f"control_dt must be > 0 s, got {control_dt!r}")
    sub = round(control_dt / plant.dt)
    if sub < 1 or abs(sub * plant.dt - control_dt) > 1e-9:
        raise ParameterError(f"control_dt = {control_dt!r} s must be a multiple of the plant's "
                             f"dt = {plant.dt!r} s")
    n = round(trajectory.duration / control_dt)
    if abs(n * control_dt - trajectory.duration) > 1e-9:
        raise ParameterError(f"the duration {trajectory.duration!r} s is not a multiple of "
                             f"control_dt = {control_dt!r} s")
    own = getattr(controller, "control_dt", None)
    if isinstance(own, float) and abs(own - control_dt) > 1e-12:
        warnings.warn(f"{type(controller).__name__} was built for control_dt = {own} s but runs "
                      f"at {control_dt} s: its hold compensation assumes the wrong period "
                      f"(pass control_dt={control_dt} to it)", RuntimeWarning, stacklevel=2)
    times = np.arange(n + 1) * control_dt
    times[-1] = trajectory.duration
    ref = reference_samples(plant.params, trajectory, times)  # raises beyond the workspace
    robot = plant.robot
    if initial_state is None:
        grip = None if trajectory.gripper_many(np.zeros(1)) is None else ref.gripper[0]
        if robot.variant == "full":
            q0, v0, _ = robot.state_from_point(ref.p[0], np.zeros(3), np.zeros(3), grip)
        else:
            q0, v0, _ = robot.state_from_point(ref.p[0], np.zeros(3), np.zeros(3))
        v0 = np.zeros_like(v0)
    else:
        q0, v0 = initial_state
    plant.reset(q0, v0)
    controller.reset(trajectory)
    N = n + 1
    nan3 = np.full((N, 3), np.nan)
    rec = {k: nan3.copy() for k in ("p_E", "p_M", "l", "l_meas", "dl", "dl_meas", "F", "u",
                                    "u_applied", "servo", "servo_angle")}
    viol = np.full(N, np.nan)
    events: list[PlantEvent] = []
    last = N - 1
    for k in range(N):
        l_m, dl_m = plant.measure()
        rec["p_E"][k] = plant.point_E()
        rec["p_M"][k] = plant.point_M()
        rec["l"][k] = plant.lengths()
        rec["dl"][k] = plant.length_rates()
        rec["l_meas"][k] = l_m
        rec["dl_meas"][k] = dl_m
        viol[k] = plant.constraint_violation()
        if plant.has_servos:
            rec["servo_angle"][k] = plant.servo_angles()
        try:
            cmd = controller(float(times[k]), l_m, dl_m)
        except TripodError as exc:
            if not catch_errors:
                raise
            events.append(PlantEvent("controller_error", float(times[k]), None, float("nan"),
                                     float("nan"), f"the controller failed at t = {times[k]:.4f} "
                                     f"s: {type(exc).__name__}: {exc}"))
            last = k
            break
        u = kin.as_finite_vector(cmd.voltages, "voltages", 3)
        rec["u"][k] = u
        rec["u_applied"][k] = plant.saturate(u)
        rec["F"][k] = plant.rod_forces(u)
        if cmd.servo_targets is not None:
            rec["servo"][k] = cmd.servo_targets
        elif plant.has_servos:
            rec["servo"][k] = plant.servo_targets
        if k == N - 1:
            break
        ev = None
        for j in range(sub):
            ev = plant.step(u, cmd.servo_targets if j == 0 else None)
            if ev is not None:
                break
        if ev is not None:
            events.append(ev)
            last = k + 1
            rec["p_E"][last] = plant.point_E()
            rec["p_M"][last] = plant.point_M()
            rec["l"][last] = plant.lengths()
            rec["dl"][last] = plant.length_rates()
            viol[last] = plant.constraint_violation()
            break
    m = last + 1
    return SimulationLog(
        t=times[:m], p_E=rec["p_E"][:m], p_E_ref=ref.p_E[:m], p_M=rec["p_M"][:m],
        p_M_ref=ref.p[:m], l=rec["l"][:m], l_ref=ref.l[:m], l_meas=rec["l_meas"][:m],
        dl=rec["dl"][:m], dl_ref=ref.dl[:m], dl_meas=rec["dl_meas"][:m], F=rec["F"][:m],
        u=rec["u"][:m], u_applied=rec["u_applied"][:m], servo=rec["servo"][:m],
        servo_angle=rec["servo_angle"][:m], servo_ref=ref.gripper[:m],
        constraint_violation=viol[:m], events=events, saturation_count=plant.saturation_count,
        controller=repr(controller), trajectory=repr(trajectory), plant=repr(plant),
        wall_time=time.perf_counter() - wall0, duration=trajectory.duration)


# ------------------------------------------------------------------------------------------------
# the integrator / stabilisation study of docs/tracking.md
# ------------------------------------------------------------------------------------------------
def drift_study(configs: list[dict[str, Any]] | None = None, trajectory: Trajectory | None = None,
                controller: Controller | None = None) -> list[dict[str, Any]]:
    """Loop-constraint drift, tracking error and cost of integrator/stabilisation choices.

    Each config is a dict of :class:`Plant` keyword arguments (``integrator``, ``stabilisation``,
    ``baumgarte``, ``dt``). Each runs ``controller`` (default: the compensating controller on
    the full model, 1 kHz) along ``trajectory`` (default: the packaging move). The default
    configs are every integrator with every stabilisation at 1 ms, and RK4 + Baumgarte at
    0.1 ms as the accuracy reference.

    Returns:
        One dict per config: the config, ``max_violation_m`` (max |residual|_inf over the run),
        ``final_velocity_violation`` (|J v|_inf at the end, m/s), ``rms_mm``, ``max_mm``,
        ``ms_per_step`` (wall time per plant step, ms) and ``failed``.
    """
    from .controllers import CompensatingController
    from .trajectories import PackagingParabola

    if configs is None:
        configs = [{"integrator": i, "stabilisation": s} for i in INTEGRATORS
                   for s in STABILISATIONS]
        configs.append({"integrator": "rk4", "stabilisation": "baumgarte", "dt": 1e-4})
    rows = []
    for cfg in configs:
        plant = Plant(**cfg)
        traj = trajectory if trajectory is not None else PackagingParabola.from_params(plant.params)
        ctrl = controller if controller is not None else CompensatingController("full")
        log = run_episode(plant, ctrl, traj, catch_errors=True)
        rows.append({**cfg, "max_violation_m": float(np.nanmax(log.constraint_violation)),
                     "final_velocity_violation": plant.velocity_violation(),
                     "rms_mm": log.rms_error_mm, "max_mm": log.max_error_mm,
                     "ms_per_step": 1e3 * log.wall_time / max(plant.steps, 1),
                     "failed": log.failed})
    return rows
