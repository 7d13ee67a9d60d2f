"""N compiled tripod plants advanced in one call: :class:`BatchPlant`.

Each plant is the full constrained tripod of :class:`tripod.sim.Plant` (the same physics, the
same events), with its own row of numbers (payload, friction, any parameter set of the same
topology), integrated by the compiled extension ``tripod.model._ctripod`` with the GIL released
and, optionally, several OpenMP threads. :class:`tripod.sim.Plant` with ``backend="compiled"`` is
one of these plants; the vector env (``envs.vector``) is many.

State and outputs are arrays with one row per plant, SI: ``q``, ``v`` (N, 16) in the full
model's order, ``t`` (N,) s, ``last_forces`` (N, 3) N, ``last_servo_torques`` (N, 3) N m,
``saturation_count`` and ``steps`` (N,). A plant whose event is set is not stepped
(:meth:`BatchPlant.events`).
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pinocchio as pin

from tripod.exceptions import JointLimitError, NonFiniteInputError, ParameterError, PlantStoppedError
from tripod.model import compiled
from tripod.model import kinematics as kin
from tripod.model.robot import Tripod
from tripod.model.servo import ServoModel
from tripod.parameters import Parameters
from tripod.sim import events as ev
from tripod.sim.conditions import plant_parameters
from tripod.sim.events import PlantEvent

__all__ = ["BatchPlant", "PlantRowFactory", "max_threads", "check_substeps", "MAX_SUBSTEPS"]

#: The most steps one call may take (the compiled step counts them in a C int).
MAX_SUBSTEPS = 2**31 - 1

_NQ = 16
# The attributes whose arrays the compiled step reads or writes: rebinding one drops the
# stepper that holds their buffers (:meth:`BatchPlant._get_stepper`).
_STEP_ARRAYS = frozenset({"n", "dt", "threads", "rows", "q", "v", "t", "voltages",
                          "servo_targets", "event", "event_real", "event_index",
                          "saturation_count", "steps", "last_forces", "last_servo_torques"})


def check_substeps(n_substeps) -> None:
    """Refuse a number of steps per call that is not an integer in [1, :data:`MAX_SUBSTEPS`]
    (ParameterError)."""
    if not (isinstance(n_substeps, (int, np.integer)) and not isinstance(n_substeps, bool)
            and 1 <= n_substeps <= MAX_SUBSTEPS):
        raise ParameterError(f"n_substeps must be an integer in [1, {MAX_SUBSTEPS}], "
                             f"got {n_substeps!r}")


def max_threads() -> int:
    """Threads the compiled plant can use: the processors OpenMP sees (1 without OpenMP or
    without the extension)."""
    ext = compiled.extension()
    return max(1, ext.openmp_processors()) if ext is not None else 1


class PlantRowFactory:
    """Rows of plants that differ from a base parameter set by payload mass and rod friction.

    Building a :class:`tripod.Tripod` per episode costs tens of milliseconds; the payload enters
    the dynamics linearly through one body (link 7 with the payload, merged by Pinocchio), so a
    row is the base row with that body's dynamic parameters pi(m_w) = pi(0) + m_w g and the rods'
    friction scaled. ``g`` comes from two models built once. The payload's central inertia scales
    with its mass as :func:`tripod.sim.plant_parameters` says.

    Args:
        base: The nominal parameters (v1 when ``None``).
        servo: The servo model (``ServoModel.for_robot`` of the nominal robot when ``None``).
        baumgarte: (Kp, Kd), 1/s^2 and 1/s.
        constraint_tolerance: Loop residual (m) above which a plant stops.
    """

    def __init__(self, base: Parameters | None, servo: ServoModel | None,
                 baumgarte: tuple[float, float], constraint_tolerance: float):
        self.base = base if base is not None else Parameters()
        nominal = Tripod("full", params=self.base)
        self.servo = servo if servo is not None else ServoModel.for_robot(nominal)
        self.row = compiled.plant_inputs(nominal, self.servo, baumgarte, constraint_tolerance)
        m1 = self.base.m_w if self.base.m_w > 0.0 else 1.0
        rows = [compiled.plant_inputs(Tripod("full", params=plant_parameters(self.base,
                                                                              payload_mass=m)),
                                      self.servo, baumgarte, constraint_tolerance)
                for m in (0.0, m1)]
        polar = compiled.polar_chain(self.base).model
        self._j = polar.getJointId("gripper_beta")
        self._at = slice(13 * (self._j - 1) + 3, 13 * (self._j - 1) + 13)
        pi0, pi1 = (self._dynamic(r.p_tree) for r in rows)
        self._pi0, self._g = pi0, (pi1 - pi0) / m1
        self._xi = self.row.p_plant[3:6].copy()

    def _dynamic(self, p_tree: np.ndarray) -> np.ndarray:
        b = p_tree[self._at]
        i = b[4:10]
        Ic = np.array([[i[0], i[1], i[3]], [i[1], i[2], i[4]], [i[3], i[4], i[5]]])
        return pin.Inertia(b[0], b[1:4], Ic).toDynamicParameters()

    def rows(self, payload_mass, friction_scale) -> compiled.PlantRow:
        """Rows (N, .) for payload masses (kg) and friction scales (N,).

        Raises:
            ParameterError: a negative or non-finite payload or scale.
        """
        m = np.atleast_1d(np.asarray(payload_mass, dtype=float))
        fs = np.atleast_1d(np.asarray(friction_scale, dtype=float))
        for name, arr in (("payload_mass", m), ("friction_scale", fs)):
            if not np.all(np.isfinite(arr)) or np.any(arr < 0.0):
                raise ParameterError(f"{name} must be finite and >= 0, got {arr.tolist()}")
        m, fs = np.broadcast_arrays(m, fs)
        n = m.size
        r = self.row
        p_tree = np.tile(r.p_tree, (n, 1))
        for k in range(n):
            Y = pin.Inertia.FromDynamicParameters(self._pi0 + m[k] * self._g)
            Ic = Y.inertia
            p_tree[k, self._at] = [Y.mass, *Y.lever, Ic[0, 0], Ic[0, 1], Ic[1, 1], Ic[0, 2],
                                   Ic[1, 2], Ic[2, 2]]
        p_plant = np.tile(r.p_plant, (n, 1))
        p_plant[:, 3:6] = self._xi[None, :] * fs[:, None]
        return compiled.PlantRow(p_tree, np.tile(r.p_loops, (n, 1)), p_plant,
                                 np.tile(r.p_tree_full, (n, 1)), np.tile(r.p_loops_full, (n, 1)),
                                 np.tile(r.limits, (n, 1)))


@functools.lru_cache(maxsize=1)
def _point_indices() -> tuple[np.ndarray, int, int, int]:
    robot = Tripod("full")
    return (np.array([robot.index(n) for n in ("x_M", "y_M", "z_M")]), robot.index("gamma"),
            robot.index("psi"), robot.index("alpha"))


@functools.lru_cache(maxsize=8)
def _servo_indices() -> tuple[np.ndarray, np.ndarray]:
    lay = compiled.layout()
    return np.array(lay.rods_full), np.array(lay.servos_full)


class BatchPlant:
    """N full tripod plants on the compiled extension.

    Args:
        n: Number of plants (>= 1).
        rows: Their numbers, a :class:`~tripod.model.compiled.PlantRow` with (N, .) arrays (or
            1-D arrays shared by all).
        dt: Physics step, s, in (0, 0.1].
        threads: OpenMP threads of a step (1 .. :func:`max_threads`).

    Raises:
        ParameterError: bad sizes or values; the extension is not available (the message says
            why: build it with a C compiler, ``pip install -e .``).
    """

    def __init__(self, n: int, rows: compiled.PlantRow, *, dt: float = 1e-3, threads: int = 1):
        self._stepper = None
        self._ext = compiled.extension()
        if self._ext is None:
            raise ParameterError("the compiled plant is not available: "
                                 f"{compiled.unavailable_reason()}")
        if not (isinstance(n, (int, np.integer)) and n >= 1):
            raise ParameterError(f"n must be an integer >= 1, got {n!r}")
        if not (isinstance(dt, (int, float)) and math.isfinite(dt) and 0.0 < dt <= 0.1):
            raise ParameterError(f"dt must be a step in (0, 0.1] s, got {dt!r}")
        self.n, self.dt = int(n), float(dt)
        self.threads = 1
        self.set_threads(threads)
        self.rows = compiled.PlantRow(*(self._rows_array(getattr(rows, f), f)
                                        for f in compiled.PlantRow.__dataclass_fields__))
        self._rod, self._sv = _servo_indices()
        self.q = np.zeros((self.n, _NQ))
        self.v = np.zeros((self.n, _NQ))
        self.t = np.zeros(self.n)
        self.servo_targets = np.zeros((self.n, 3))
        self.voltages = np.zeros((self.n, 3))
        self.event = np.zeros(self.n, dtype=np.int32)
        self.event_real = np.zeros((self.n, 3))
        self.event_index = np.zeros(self.n, dtype=np.int32)
        self.saturation_count = np.zeros(self.n, dtype=np.int32)
        self.steps = np.zeros(self.n, dtype=np.int32)
        self.last_forces = np.zeros((self.n, 3))
        self.last_servo_torques = np.zeros((self.n, 3))

    def __setattr__(self, name: str, value) -> None:
        object.__setattr__(self, name, value)
        if name in _STEP_ARRAYS:
            object.__setattr__(self, "_stepper", None)

    def _rows_array(self, a, name: str) -> np.ndarray:
        a = np.asarray(a, dtype=float)
        if a.ndim == 1:
            a = np.tile(a, (self.n, 1))
        if a.ndim != 2 or a.shape[0] != self.n:
            raise ParameterError(f"rows.{name} must be (n, k) or (k,) for n = {self.n} plants, "
                                 f"got shape {a.shape}")
        if not np.all(np.isfinite(a)):
            raise NonFiniteInputError(f"rows.{name} contains NaN or infinity")
        return np.ascontiguousarray(a)

    def set_threads(self, threads: int) -> None:
        """Use ``threads`` OpenMP threads per step (1 .. :func:`max_threads`).

        Raises:
            ParameterError: outside that range.
        """
        top = max_threads()
        if not (isinstance(threads, (int, np.integer)) and 1 <= threads <= max(top, 1)):
            raise ParameterError(f"threads must be an integer in [1, {top}] (the processors "
                                 f"OpenMP sees), got {threads!r}")
        self.threads = int(threads)

    def set_rows(self, index, rows: compiled.PlantRow) -> None:
        """Replace the numbers of the plants ``index`` (an index array or a boolean mask)."""
        for f in compiled.PlantRow.__dataclass_fields__:
            new = np.asarray(getattr(rows, f), dtype=float)
            if not np.all(np.isfinite(new)):
                raise NonFiniteInputError(f"rows.{f} contains NaN or infinity")
            getattr(self.rows, f)[index] = new

    # ---- state -----------------------------------------------------------------------------
    def reset(self, index, q, v) -> None:
        """Set the state of the plants ``index`` (mask or indices), time 0, clear their events
        and counters; their servo targets become their current angles.

        Raises:
            NonFiniteInputError: NaN or infinity in q or v.
        """
        q = np.asarray(q, dtype=float)
        v = np.asarray(v, dtype=float)
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
            raise NonFiniteInputError("q and v must be finite")
        self.q[index] = q
        self.v[index] = v
        self.t[index] = 0.0
        self.event[index] = 0
        self.event_index[index] = 0
        self.saturation_count[index] = 0
        self.steps[index] = 0
        self.voltages[index] = 0.0
        self.servo_targets[index] = self.q[index][..., self._sv]
        self.last_forces[index] = -self.rows.p_plant[index][..., 1:2] * self.v[index][..., self._rod]
        self.last_servo_torques[index] = 0.0

    def _check_command(self, voltages, servo_targets) -> tuple[np.ndarray, np.ndarray | None]:
        """The command checked, as float64 copies (a command is its values at the call, even
        when it is one of the plants' own arrays)."""
        u = np.array(voltages, dtype=float)
        if u.shape != (self.n, 3):
            raise ValueError(f"voltages must have shape ({self.n}, 3), got {u.shape}")
        if not np.all(np.isfinite(u)):
            k = int(np.argwhere(~np.isfinite(u))[0][0])
            raise NonFiniteInputError(f"voltages of plant {k} contain NaN or infinity: "
                                      f"{u[k].tolist()}")
        if servo_targets is None:
            return u, None
        tg = np.array(servo_targets, dtype=float)
        if tg.shape != (self.n, 3):
            raise ValueError(f"servo_targets must have shape ({self.n}, 3), got {tg.shape}")
        if not np.all(np.isfinite(tg)):
            k = int(np.argwhere(~np.isfinite(tg))[0][0])
            raise NonFiniteInputError(f"servo_targets of plant {k} contain NaN or infinity")
        half = self.rows.limits[:, 2]
        over = np.abs(tg) > half[:, None]
        if np.any(over):
            k, j = (int(x) for x in np.argwhere(over)[0])
            raise JointLimitError(
                f"servo target {ev.SERVO_NAMES[j]} of plant {k} = {math.degrees(tg[k, j]):.3f} "
                f"deg is outside the servo range +-{math.degrees(half[k]):.1f} deg",
                leg=None, margin=float(abs(tg[k, j]) - half[k]))
        return u, tg

    def step(self, voltages, servo_targets=None, n_substeps: int = 1, *,
             check_stopped: bool = True) -> np.ndarray:
        """Advance every plant by ``n_substeps`` steps of ``dt``, voltages (N, 3) V and servo
        targets (N, 3) rad (``None``: keep) held. Returns the event codes (N,) int32
        (0: running; k: ``EVENT_KINDS[k - 1]``, see :meth:`events`).

        A float64 C-contiguous command of finite values within the servo range (the common
        case) is checked and taken by the compiled stepper itself; anything else goes through
        the checks below, which convert it or refuse it.

        Raises:
            NonFiniteInputError, ValueError, JointLimitError: a bad command (names the plant).
            ParameterError: ``n_substeps`` is not an integer in [1, :data:`MAX_SUBSTEPS`].
            PlantStoppedError: a plant stopped by an earlier event (reset it first), unless
                ``check_stopped`` is False: then the stopped plants are left as they are.
        """
        stepper = self._stepper or self._get_stepper()
        code = stepper.step(voltages, servo_targets, n_substeps, check_stopped)
        if code:
            self._step_checked(voltages, servo_targets, n_substeps, check_stopped)
        return self.event

    def _step_checked(self, voltages, servo_targets, n_substeps, check_stopped: bool) -> None:
        """:meth:`step` of a command the stepper did not take: check (raising the named error),
        convert, then step."""
        if check_stopped and self.event.any():
            k = int(np.argmax(self.event != 0))
            raise PlantStoppedError(f"plant {k} stopped at t = {self.event_real[k, 0]:.4f} s "
                                    f"({self.events()[k]}); reset it first")
        check_substeps(n_substeps)
        u, tg = self._check_command(voltages, servo_targets)
        if tg is not None:
            self.servo_targets[:] = tg
        self.voltages[:] = u
        self._advance(int(n_substeps))

    def _get_stepper(self):
        """The compiled stepper holding the buffers of the plants' arrays, built once and again
        after one of :data:`_STEP_ARRAYS` is rebound; the arrays' contents are read and written
        in place, so changing them needs nothing."""
        r = self.rows
        stepper = self._ext.Stepper(
            self.n, self.q, self.v, self.t, self.voltages, self.servo_targets, r.p_tree,
            r.p_loops, r.p_plant, r.p_tree_full, r.p_loops_full, r.limits, self.dt,
            self.threads, self.event, self.event_real, self.event_index, self.saturation_count,
            self.last_forces, self.last_servo_torques, self.steps)
        object.__setattr__(self, "_stepper", stepper)
        return stepper

    def _advance(self, n_substeps: int) -> None:
        """``n_substeps`` steps with the commands in :attr:`voltages` and :attr:`servo_targets`
        (no checks)."""
        (self._stepper or self._get_stepper()).advance(n_substeps)

    def event_of(self, k: int) -> PlantEvent | None:
        """The :class:`PlantEvent` of plant ``k``, or ``None`` while it runs."""
        code = int(self.event[k])
        if code == 0:
            return None
        lim = self.rows.limits[k]
        t, value, margin = (float(x) for x in self.event_real[k])
        return ev.from_code(code, t, int(self.event_index[k]), value, margin, l_min=lim[0],
                            l_max=lim[1], half_range=lim[2], tolerance=lim[3])

    def events(self) -> list[PlantEvent | None]:
        """The event of every plant (``None`` for a running one)."""
        return [self.event_of(k) for k in range(self.n)]

    # ---- outputs ----------------------------------------------------------------------------
    def lengths(self) -> np.ndarray:
        """True leg lengths (N, 3), m."""
        return self.q[:, self._rod].copy()

    def length_rates(self) -> np.ndarray:
        """True rod speeds (N, 3), m/s."""
        return self.v[:, self._rod].copy()

    def point_E(self, index=slice(None)) -> np.ndarray:
        """True position of E of the plants ``index`` (k, 3), m: M + l_E times the gripper axis
        (:func:`tripod.model.kinematics.gripper_axis`), as :meth:`tripod.sim.Plant.point_E`."""
        iM, ig, ipsi, ial = _point_indices()
        q = self.q[index]
        axis = kin.gripper_axis(q[..., ig] + q[..., ipsi], q[..., ial])
        return q[..., iM] + self.rows.limits[index][..., 4:5] * axis
