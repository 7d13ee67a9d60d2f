"""The plant: the full constrained tripod driven through its actuators, servos and sensors.

The **plant** (:class:`Plant`) is the full constrained model (``docs/conventions.md`` section 5)
driven through its actuators:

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

Everything is SI (m, s, N, V, rad) unless a name says otherwise.

Example:
    >>> from tripod.control import CompensatingController
    >>> from tripod.trajectories import PackagingParabola
    >>> plant = Plant()                                   # full model, RK4, 1 ms
    >>> move = PackagingParabola.from_params(plant.robot.params)
    >>> log = run_episode(plant, CompensatingController("full"), move)
    >>> round(float(log.rms_error_mm), 3) < 0.05
    True
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from tripod.closed_chain.integrators import rk4_step, semi_implicit_euler_step
from tripod.exceptions import JointLimitError, ParameterError, PlantStoppedError, SingularPoseError
from tripod.model import compiled
from tripod.model import kinematics as kin
from tripod.model.polar import PolarForwardDynamics
from tripod.model.robot import Tripod
from tripod.model.servo import ServoModel
from tripod.sim import events as ev
from tripod.sim.batch import BatchPlant, PlantRowFactory, check_substeps
from tripod.sim.conditions import plant_parameters
from tripod.sim.events import PlantEvent

__all__ = [
    "BACKENDS",
    "INTEGRATORS",
    "STABILISATIONS",
    "DEFAULT_BAUMGARTE",
    "RATE_NOISE_WINDOW",
    "CONSTRAINT_EVENT_TOLERANCE",
    "Plant",
    "plant_parameters",
]

#: Backends of :class:`Plant`: the compiled extension where it can run the configuration
#: ("auto", the default), the compiled one or an error ("compiled"), the Python reference.
BACKENDS = ("auto", "compiled", "python")
#: Fixed-step integrators accepted by :class:`Plant` (:mod:`tripod.closed_chain.integrators`).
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
        backend: ``"auto"`` (default): the compiled plant (``tripod.model._ctripod``, the same
            physics about 100x faster, ``docs/compiled_plant.md``) for the full model with RK4
            and Baumgarte stabilisation, else the Python one; when the extension is missing, a
            warning names the reason and the Python plant runs. ``"compiled"``: that or a
            :class:`~tripod.exceptions.ParameterError`. ``"python"``: the reference, the
            Pinocchio calls of :class:`~tripod.model.polar.PolarForwardDynamics` in Python.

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
                 servo: ServoModel | None = None, backend: str = "auto"):
        nominal = robot if robot is not None else Tripod("full")
        self._nominal = nominal
        self._factory: PlantRowFactory | None = None
        self._condition: tuple[str, str] | None = None   # the last set_condition's, see there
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
        self._rate_noise_derived = rate_noise_std is None
        self.rate_noise_std = (math.sqrt(2.0) * self.sensor_noise_std / RATE_NOISE_WINDOW
                               if rate_noise_std is None else float(rate_noise_std))
        self.seed = seed
        self.rng = np.random.default_rng(seed)
        self.servo = servo if servo is not None else ServoModel.for_robot(nominal)
        self.has_servos = self.robot.variant == "full"
        self._rod = self.robot.rod_index
        self._sv = self.robot.servo_index
        self._step = rk4_step if integrator == "rk4" else semi_implicit_euler_step
        self._iM = np.array([self.robot.index(n) for n in ("x_M", "y_M", "z_M")])
        self._igamma = self.robot.index("gamma") if self.has_servos else None
        # point_E's indices as Python ints (x_M, y_M, z_M, gamma, psi, alpha): list indexing
        self._iE = (tuple(int(i) for i in self._iM) + (int(self._igamma), int(self._sv[0]),
                                                       int(self._sv[1]))
                    if self.has_servos else None)
        self._rows_data = self.robot.model.createData()
        dyn = self.robot.dynamics
        self._polar = (PolarForwardDynamics(self.robot.model, self.params, dyn.actuated,
                                            dyn.friction, baumgarte=self._bg)
                       if self.has_servos else None)
        self.backend = self._choose_backend(backend)
        self._batch = None
        if self.backend == "compiled":
            row = compiled.plant_inputs(self.robot, self.servo, self._bg,
                                        CONSTRAINT_EVENT_TOLERANCE)
            self._batch = BatchPlant(1, row, dt=self.dt)
            b = self._batch   # its arrays are never rebound: the plant's views of row 0
            self._row0 = (b.q[0], b.v[0], b.t, b.voltages[0], b.servo_targets[0], b.event,
                          b.saturation_count, b.steps, b.last_forces[0], b.last_servo_torques[0])
        q0 = self.robot.inverse_kinematics((self.params.x0, self.params.y0, self.params.z0))
        self.reset(q0, np.zeros(self.robot.model.nv))

    def _choose_backend(self, backend: str) -> str:
        if backend not in BACKENDS:
            raise ParameterError(f"backend must be one of {BACKENDS}, got {backend!r}")
        if backend == "python":
            return backend
        unsupported = [f"{name} {value!r}" for name, value, ok in (
            ("variant", self.robot.variant, "full"), ("integrator", self.integrator, "rk4"),
            ("stabilisation", self.stabilisation, "baumgarte")) if value != ok]
        reason = compiled.unavailable_reason()
        if backend == "compiled" and (unsupported or reason):
            why = (f"it runs the full model with RK4 and Baumgarte, not {', '.join(unsupported)}"
                   if unsupported else reason)
            raise ParameterError(f"backend='compiled' is not possible: {why}")
        if unsupported:
            return "python"
        if reason:
            _warn_python_fallback(reason)
            return "python"
        return "compiled"

    def set_condition(self, *, payload_mass: float | None = None, friction_scale: float = 1.0,
                      sensor_noise_std: float | None = None) -> None:
        """Change the plant's payload, friction and sensor noise without rebuilding it (the
        compiled backend only: its numbers are a row, :class:`~tripod.sim.PlantRowFactory`).

        The arguments mean what they mean for the constructor, relative to the robot the plant
        was built on; ``sensor_noise_std=None`` keeps the noise (and the rate noise follows the
        differenced-potentiometer rule when it was not given explicitly). The state is kept;
        call :meth:`reset` next. With this backend :attr:`robot` stays the nominal model
        (kinematics only), :attr:`params` are the plant's true parameters.

        Raises:
            ParameterError: the Python backend (build a new Plant), or a bad value.
        """
        if self._batch is None:
            raise ParameterError("set_condition needs the compiled backend; with the Python "
                                 "plant build a new Plant(payload_mass=..., friction_scale=...)")
        # The row of a condition is a pure function of it: the same condition as the last call
        # (same values, signs of zero and types) keeps the row and the parameters it gave.
        condition = (repr(payload_mass), repr(friction_scale))
        if condition != self._condition:
            if self._factory is None:
                self._factory = PlantRowFactory(self._nominal.params, self.servo, self.baumgarte,
                                                CONSTRAINT_EVENT_TOLERANCE)
            self.params = plant_parameters(self._nominal.params, payload_mass=payload_mass,
                                           friction_scale=friction_scale)
            mass = self._nominal.params.m_w if payload_mass is None else payload_mass
            self._batch.set_rows(0, self._factory.rows([mass], [friction_scale]))
            self._condition = condition
        if sensor_noise_std is not None:
            val = float(sensor_noise_std)
            if not (math.isfinite(val) and val >= 0.0):
                raise ParameterError(f"sensor_noise_std must be finite and >= 0, got {val!r}")
            self.sensor_noise_std = val
            if self._rate_noise_derived:
                self.rate_noise_std = math.sqrt(2.0) * val / RATE_NOISE_WINDOW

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
        l, dl = self.q[self._rod], self.v[self._rod]   # index arrays: copies
        if self.sensor_noise_std > 0.0:
            l += self.rng.normal(0.0, self.sensor_noise_std, 3)
        if self.rate_noise_std > 0.0:
            dl += self.rng.normal(0.0, self.rate_noise_std, 3)
        return l, dl

    def point_E(self) -> np.ndarray:
        """True position of E (3,), m (closed form, equal to ``robot.point_E(q)``)."""
        if not self.has_servos:
            return self.q[self._iM] + np.array([0.0, 0.0, self.params.l_E])
        ix, iy, iz, ig, ipsi, ial = self._iE
        q = self.q.tolist()   # floats: the same float64 sums and products as numpy's scalars
        ax, ay, az = kin.gripper_axis_scalar(q[ig] + q[ipsi], q[ial])
        l_E = self.params.l_E
        return np.array([q[ix] + l_E * ax, q[iy] + l_E * ay, q[iz] + l_E * az])

    def point_M(self) -> np.ndarray:
        """True position of M (3,), m."""
        return self.q[self._iM].copy()

    def residual(self) -> np.ndarray:
        """Constraint residuals (:class:`tripod.closed_chain.ConstraintRows`): per leg
        p_rod_i - p_M (m), then for the full model f10 as the displacement of E it causes,
        l_E (gamma - atan2(x_M, z_M)) (m)."""
        phi = self.robot.rows.residual(self.q, self._rows_data)
        if self.has_servos:
            phi[-1] *= self.params.l_E
        return phi

    def forward_dynamics(self, q, v, efforts) -> np.ndarray:
        """Accelerations (nv,) for actuator efforts (rod forces N, then servo torques N m).

        The full plant integrates the polar node tree (:class:`tripod.model.polar.PolarForwardDynamics`:
        ``pin.constraintDynamics`` in C++, f10 by construction, Pinocchio's Baumgarte corrector on
        the loops and the same gains on the gamma row), equal to
        the KKT route (:meth:`tripod.closed_chain.ConstrainedDynamics.forward`) to round-off on the
        constraint manifold and 2.5-4x cheaper (``benchmarks/dynamics_speed.py``). A reduced plant
        uses the KKT route with the closure rows' residual in its Baumgarte term.
        """
        if self._polar is not None:
            return self._polar.forward(q, v, efforts)
        return self.robot.dynamics.forward(q, v, efforts, baumgarte=self._bg).a

    def constraint_violation(self) -> float:
        """|residual|_inf, m (see :meth:`residual`)."""
        return float(np.abs(self.residual()).max())

    def velocity_violation(self) -> float:
        """|J v|_inf of the loop rows, m/s (the velocity-level drift)."""
        J, _ = self.robot.dynamics.jacobian_drift(self.q, self.v)
        return float(np.abs(J[:9] @ self.v).max())

    # --- actuators -----------------------------------------------------------------------
    @property
    def saturated(self) -> np.ndarray:
        """Which of the last step's voltages the drivers saturate, |u| > u_max, (3,) bool (all
        False after a reset)."""
        return np.abs(self.voltages) > self.params.u_max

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
        """Advance one step ``dt`` with the voltages and servo targets held constant
        (:meth:`step_period` with one step)."""
        return self.step_period(voltages, servo_targets, 1)

    def step_period(self, voltages, servo_targets=None, n_substeps: int = 1) -> PlantEvent | None:
        """Advance ``n_substeps`` steps of ``dt`` with the voltages and servo targets held
        constant (one control period of a zero-order hold): one call of the compiled plant.

        Args:
            voltages: (3,) V, finite. |u| > u_max is saturated by the drivers (counted, once
                per step).
            servo_targets: (psi, alpha, beta) targets, rad, within the servo range; ``None``
                keeps the previous ones (at reset: the current angles). Ignored without servos.
            n_substeps: Number of steps (>= 1).

        Returns:
            ``None``, or the :class:`PlantEvent` that stopped the plant (the remaining steps
            are not taken).

        Raises:
            NonFiniteInputError: NaN or infinity in a command.
            ValueError: a command of the wrong size.
            JointLimitError: a servo target outside the servo range (the servo cannot be
                commanded there; refused, not clamped).
            ParameterError: ``n_substeps`` is not an integer in [1, 2**31 - 1].
            PlantStoppedError: the plant was stopped by an earlier event.
        """
        if self.event is not None:
            raise PlantStoppedError(f"the plant stopped at t = {self.event.t:.4f} s "
                                    f"({self.event.message}); call reset() first")
        check_substeps(n_substeps)
        u = _finite3(voltages, "voltages")[0]
        if servo_targets is not None and self.has_servos:
            tg, values = _finite3(servo_targets, "servo_targets")
            self._check_servo_targets(tg, values)
            self.servo_targets = tg.copy()
        self.voltages = u.copy()
        if self._batch is not None:
            return self._step_compiled(u, int(n_substeps))
        saturated = bool(self.saturated.any())
        for _ in range(int(n_substeps)):
            event = self._step_python(u, saturated)
            if event is not None:
                return event
        return None

    def _check_servo_targets(self, tg: np.ndarray, values: list[float] | None = None) -> None:
        """Refuse finite servo targets (3,) rad outside the servo range (JointLimitError);
        ``values`` are ``tg.tolist()`` when the caller has them."""
        half = self.servo.half_range
        t0, t1, t2 = tg.tolist() if values is None else values
        if abs(t0) > half or abs(t1) > half or abs(t2) > half:
            j = int(np.argmax(np.abs(tg) > half))
            raise JointLimitError(
                f"servo target {ev.SERVO_NAMES[j]} = {math.degrees(tg[j]):.3f} deg "
                f"is outside the servo range +-{math.degrees(half):.1f} deg",
                leg=None, margin=float(abs(tg[j]) - half))

    def _step_compiled(self, u: np.ndarray, n_substeps: int) -> PlantEvent | None:
        """One call of the compiled plant: the state, counters and command into the batch's
        row 0, the results out of it (copies: the plant's arrays are its own)."""
        q, v, t, volts, targets, event, sat, steps, forces, torques = self._row0
        q[:], v[:], t[0] = self.q, self.v, self.t
        sat[0], steps[0] = self.saturation_count, self.steps
        targets[:], volts[:] = self.servo_targets, u
        event[0] = 0
        self._batch._advance(n_substeps)
        self.q, self.v, self.t = q.copy(), v.copy(), t.item(0)
        self.saturation_count, self.steps = sat.item(0), steps.item(0)
        self.last_forces, self.last_servo_torques = forces.copy(), torques.copy()
        if event.item(0):
            self.event = self._batch.event_of(0)
        return self.event

    def _step_python(self, u: np.ndarray, saturated: bool) -> PlantEvent | None:
        """One step of the Python reference (RK4 or semi-implicit Euler around Pinocchio);
        ``saturated``: some |u| > u_max."""
        if saturated:
            self.saturation_count += 1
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
            return self._stop(ev.singular(self.t, str(exc)))
        w = np.array([1, 2, 2, 1]) / 6.0 if len(forces) == 4 else np.ones(1)
        self.last_forces = np.einsum("k,kj->j", w, np.array(forces))
        if self.has_servos:
            self.last_servo_torques = np.einsum("k,kj->j", w, np.array(torques))
        self.t = t_old + self.dt
        self.steps += 1
        if not (math.isfinite(q.sum()) and math.isfinite(v.sum())):
            return self._stop(ev.non_finite(self.t))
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
            for bound, retracted in ((p.l_min, True), (p.l_max, False)):
                crossed = l_new[i] < bound if retracted else l_new[i] > bound
                if crossed:
                    frac = (bound - l_old[i]) / (l_new[i] - l_old[i]) if l_new[i] != l_old[i] else 1.0
                    tc = t_old + float(np.clip(frac, 0.0, 1.0)) * self.dt
                    return self._stop(ev.end_stop(tc, i + 1, float(l_new[i]),
                                                  float(abs(l_new[i] - bound)), p.l_min, p.l_max))
        if self.has_servos:
            ang = self.q[self._sv]
            over = np.abs(ang) > self.servo.half_range
            if np.any(over):
                j = int(np.argmax(over))
                return self._stop(ev.servo_range(self.t, j + 1, float(ang[j]),
                                                 self.servo.half_range))
        viol = self.constraint_violation()
        if viol > CONSTRAINT_EVENT_TOLERANCE:
            return self._stop(ev.constraint(self.t, viol, CONSTRAINT_EVENT_TOLERANCE))
        return None

    def _stop(self, event: PlantEvent) -> PlantEvent:
        self.event = event
        return event

    def __repr__(self) -> str:
        return (f"Plant(variant={self.robot.variant!r}, dt={self.dt}, integrator={self.integrator!r}, "
                f"stabilisation={self.stabilisation!r}, m_w={self.params.m_w}, xi={self.params.xi}, "
                f"noise={self.sensor_noise_std}, backend={self.backend!r})")


def _finite3(x, name: str) -> tuple[np.ndarray, list[float]]:
    """``x`` as a float (3,) array and its entries as floats, refused as
    :func:`tripod.model.kinematics.as_finite_vector` refuses it (NaN or infinity:
    NonFiniteInputError naming ``name``; another shape: ValueError). The common case, three
    entries with a finite sum, is decided on the floats; any other goes through
    ``as_finite_vector`` itself, which raises its error or accepts finite entries whose sum
    overflows."""
    a = np.asarray(x, dtype=float)
    if a.shape == (3,):
        values = a.tolist()
        if math.isfinite(values[0] + values[1] + values[2]):
            return a, values
    a = kin.as_finite_vector(x, name, 3)
    return a, a.tolist()


_FALLBACK_WARNED = False


def _warn_python_fallback(reason: str) -> None:
    """Warn once per process that the compiled plant is missing and the Python one runs."""
    global _FALLBACK_WARNED
    if not _FALLBACK_WARNED:
        _FALLBACK_WARNED = True
        warnings.warn(f"tripod: the compiled plant is not available ({reason}); using the "
                      "Python plant, about 100x slower (build the extension with a C compiler: "
                      "pip install -e .)", RuntimeWarning, stacklevel=4)
