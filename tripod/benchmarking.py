"""The tracking benchmark of ``docs/conventions.md`` section 6: episodes, controllers, scores and
table rows.

Shared by ``benchmarks/tracking.py`` and the RL evaluation, so that every controller, learned
or not, is scored on the same episodes by the same function.

Conditions (:data:`CONDITIONS`, plus ``"all"`` = the three mismatches at once):

* ``"nominal"``: the plant has the nominal parameters (m_w = 2 kg), exact sensors;
* ``"payload"``: m_w ~ U[0, 5] kg (the controllers assume 2 kg; the payload inertia scales with
  the mass, :func:`tripod.sim.plant_parameters`);
* ``"friction"``: the rods' xi scaled by U[0.5, 1.5];
* ``"noise"``: potentiometer noise of 0.1 mm standard deviation on l_i (and the implied
  sqrt(2) 0.1 mm / 10 ms = 14 mm/s on dl_i/dt, :data:`tripod.sim.RATE_NOISE_WINDOW`).

:func:`episodes` draws the :class:`EpisodeSpec` list from ``numpy.random.default_rng``
seeded by (seed, condition): the same list for every controller, and ``episodes(c, n)`` is a
prefix of ``episodes(c, n + 1)``. :func:`score` turns a :class:`~tripod.sim.SimulationLog`
into the per-episode numbers, :func:`aggregate` a list of them into one table row with the
keys :data:`ROW_KEYS`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from tripod.control import CompensatingController, FeedforwardController, PDController
from tripod.exceptions import ParameterError, TripodError
from tripod.parameters import Parameters
from tripod.sim import Plant, SimulationLog, run_episode
from tripod.trajectories import (
    GripperReorientation,
    HorizontalPlaneCurve,
    Line,
    PackagingParabola,
    SpatialCurve,
    Trajectory,
    VerticalPlaneCurve,
)

__all__ = [
    "CONDITIONS",
    "ALL_CONDITIONS",
    "CONTROLLERS",
    "ROW_KEYS",
    "PAYLOAD_RANGE",
    "FRICTION_RANGE",
    "NOISE_STD",
    "NOMINAL_PAYLOAD",
    "GUARD_NOMINAL_RMS_MM",
    "DRIFT_BOUND_M",
    "EpisodeSpec",
    "episodes",
    "make_controller",
    "make_plant",
    "run_spec",
    "score",
    "aggregate",
    "markdown_table",
    "motions",
    "spec_dict",
]

#: The conditions of ``docs/conventions.md`` section 6.
CONDITIONS = ("nominal", "payload", "friction", "noise")
#: :data:`CONDITIONS` and ``"all"``: payload, friction and noise drawn together.
ALL_CONDITIONS = CONDITIONS + ("all",)
#: The controllers of :func:`make_controller`, in table order.
CONTROLLERS = ("compensating-full", "compensating-reduced", "pd", "feedforward")
#: Keys of every table row (JSON of ``benchmarks/tracking.py``).
ROW_KEYS = ("controller", "condition", "episodes", "rms_mm", "max_mm", "peak_force_N",
            "peak_voltage_V", "violations", "failures")
#: Payload mass range of the ``"payload"`` condition, kg.
PAYLOAD_RANGE = (0.0, 5.0)
#: Friction-scale range of the ``"friction"`` condition.
FRICTION_RANGE = (0.5, 1.5)
#: Length-sensor noise of the ``"noise"`` condition, m.
NOISE_STD = 1e-4
#: The payload the controllers assume, kg (``docs/conventions.md`` section 2).
NOMINAL_PAYLOAD = 2.0
#: Regression bound on the compensating controller's (full model) nominal RMS error of E, mm.
#: Measured 0.00254 mm (deterministic: the nominal episode has no random input; it agrees to
#: 1e-9 mm between runs and machines, docs/tracking.md); the bound is 4x that, still 5x inside
#: the 0.05 mm requirement: a regression that doubles the error (e.g. losing the hold
#: compensation: 0.052 mm) fails CI, round-off never does.
GUARD_NOMINAL_RMS_MM = 0.01

#: Stated bound on the plant's loop-constraint drift (largest |residual|_inf in any episode), m.
#: Measured over the full benchmark (364 episodes): 9.2e-13 m nominal, 5.9e-12 m with PD, up to
#: 3.9e-11 m with sensor noise (the noisy voltages jump every period, raising RK4's local
#: error); the bound leaves a factor 2.5 over the worst case.
DRIFT_BOUND_M = 1e-10

_CONDITION_CODE = {c: k for k, c in enumerate(ALL_CONDITIONS)}


@dataclass(frozen=True)
class EpisodeSpec:
    """One benchmark episode: the plant's true parameters and its noise seed.

    Attributes:
        payload_mass: True payload m_w, kg.
        friction_scale: Factor on the rods' viscous friction xi.
        noise_std: Length-sensor noise, m (0: exact sensors).
        seed: Seed of the plant's noise generator.
    """

    payload_mass: float
    friction_scale: float
    noise_std: float
    seed: int


def episodes(condition: str, n: int, seed: int = 0) -> list[EpisodeSpec]:
    """The ``n`` episodes of a condition, the same for every controller.

    Each episode takes three draws of ``numpy.random.default_rng([seed, code(condition)])`` --
    payload U[0, 5] kg, friction scale U[0.5, 1.5], noise seed -- and uses those the
    condition varies (the nominal values otherwise), so that the list for ``n`` is a prefix
    of the list for ``n + 1``.

    Args:
        condition: One of :data:`ALL_CONDITIONS`.
        n: Number of episodes, >= 0.
        seed: Benchmark seed.

    Raises:
        ParameterError: unknown condition, negative ``n``.
    """
    if condition not in _CONDITION_CODE:
        raise ParameterError(f"condition must be one of {ALL_CONDITIONS}, got {condition!r}")
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
        raise ParameterError(f"n must be an integer >= 0, got {n!r}")
    rng = np.random.default_rng([int(seed), _CONDITION_CODE[condition]])
    out = []
    for _ in range(int(n)):
        m = float(rng.uniform(*PAYLOAD_RANGE))
        f = float(rng.uniform(*FRICTION_RANGE))
        s = int(rng.integers(2**31 - 1))
        out.append(EpisodeSpec(
            payload_mass=m if condition in ("payload", "all") else NOMINAL_PAYLOAD,
            friction_scale=f if condition in ("friction", "all") else 1.0,
            noise_std=NOISE_STD if condition in ("noise", "all") else 0.0,
            seed=s))
    return out


def make_controller(name: str, params: Parameters | None = None, *, control_dt: float = 1e-3):
    """A fresh controller of :data:`CONTROLLERS` assuming ``params`` (nominal when ``None``).

    Raises:
        ParameterError: unknown name.
    """
    factories: dict[str, Callable[[], Any]] = {
        "compensating-full": lambda: CompensatingController("full", params, control_dt=control_dt),
        "compensating-reduced": lambda: CompensatingController("reduced", params,
                                                               control_dt=control_dt),
        "pd": lambda: PDController(params=params, control_dt=control_dt),
        "feedforward": lambda: FeedforwardController("full", params, control_dt=control_dt),
    }
    if name not in factories:
        raise ParameterError(f"controller must be one of {CONTROLLERS}, got {name!r}")
    return factories[name]()


def make_plant(spec: EpisodeSpec, **plant_kwargs: Any) -> Plant:
    """The plant of an episode (nominal ``Tripod("full")`` with the spec's mismatches)."""
    return Plant(payload_mass=spec.payload_mass, friction_scale=spec.friction_scale,
                 sensor_noise_std=spec.noise_std, seed=spec.seed, **plant_kwargs)


def run_spec(spec: EpisodeSpec, controller, trajectory: Trajectory | None = None, *,
             control_dt: float = 1e-3, **plant_kwargs: Any) -> tuple[SimulationLog | None, dict]:
    """Run one episode and score it; a model error of the controller counts as a failure.

    Returns:
        ``(log, score)``; ``log`` is ``None`` when the episode could not start.
    """
    plant = make_plant(spec, **plant_kwargs)
    traj = trajectory if trajectory is not None else PackagingParabola.from_params(Parameters())
    try:
        log = run_episode(plant, controller, traj, control_dt=control_dt, catch_errors=True)
    except TripodError as exc:  # e.g. a NaN command: a failure of the controller
        return None, _failed_score(f"{type(exc).__name__}: {exc}")
    return log, score(log, plant.params)


def _failed_score(message: str) -> dict[str, Any]:
    nan = float("nan")
    return {"rms_mm": nan, "max_mm": nan, "peak_force_N": nan, "peak_voltage_V": nan,
            "violations": 0, "voltage_saturations": 0, "force_over_rating": 0,
            "speed_over_rating": 0, "max_constraint_violation_m": nan, "failed": True,
            "event": message}


def score(log: SimulationLog, params: Parameters) -> dict[str, Any]:
    """Per-episode scores of a log against the ratings in ``params``.

    Returns:
        ``rms_mm``, ``max_mm``: RMS and largest |p_E - p_E_ref| over the logged samples of the
        move (t = 0 .. tau every control period), mm; ``peak_force_N``: largest applied |F_i|;
        ``peak_voltage_V``: largest *commanded* |u_i| (before the drivers saturate it);
        ``violations``: control periods in which some limit was exceeded, the sum of
        ``voltage_saturations`` (|u| > u_max), ``force_over_rating`` (|F| > F_max, the LA36's
        500 N) and ``speed_over_rating`` (|dl/dt| > v_max, 160 mm/s), each counted once per
        period; ``max_constraint_violation_m``; ``failed`` (an event ended the run) and
        ``event`` (its message or ``None``).
    """
    err = log.error_E
    ok = np.isfinite(err)
    u = np.abs(log.u[np.all(np.isfinite(log.u), axis=1)])
    F = np.abs(log.F[np.all(np.isfinite(log.F), axis=1)])
    dl = np.abs(log.dl[np.all(np.isfinite(log.dl), axis=1)])
    sat = int(np.count_nonzero(np.any(u > params.u_max, axis=1)))
    fover = int(np.count_nonzero(np.any(F > params.F_max, axis=1)))
    vover = int(np.count_nonzero(np.any(dl > params.v_max, axis=1)))
    return {
        "rms_mm": float(1e3 * np.sqrt(np.mean(err[ok] ** 2))) if ok.any() else float("nan"),
        "max_mm": float(1e3 * err[ok].max()) if ok.any() else float("nan"),
        "peak_force_N": float(F.max()) if F.size else float("nan"),
        "peak_voltage_V": float(u.max()) if u.size else float("nan"),
        "violations": sat + fover + vover,
        "voltage_saturations": sat,
        "force_over_rating": fover,
        "speed_over_rating": vover,
        "max_constraint_violation_m": float(np.nanmax(log.constraint_violation)),
        "failed": log.failed,
        "event": log.events[0].message if log.events else None,
    }


def _nanmax(values: Iterable[float]) -> float:
    v = [x for x in values if math.isfinite(x)]
    return max(v) if v else float("nan")


def aggregate(controller: str, condition: str, scores: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """One table row from per-episode scores.

    ``rms_mm`` is the mean of the per-episode RMS errors of the episodes that did not fail
    (NaN when all failed), ``rms_mm_worst`` the largest; ``max_mm``, ``peak_force_N``,
    ``peak_voltage_V`` and ``max_constraint_violation_m`` are maxima over those episodes;
    ``violations`` (and its parts ``voltage_saturations``, ``force_over_rating``,
    ``speed_over_rating``) and ``failures`` are totals over all episodes.
    """
    good = [s for s in scores if not s["failed"]]
    rms = [s["rms_mm"] for s in good]
    row = {
        "controller": controller,
        "condition": condition,
        "episodes": len(scores),
        "rms_mm": float(np.mean(rms)) if rms else float("nan"),
        "max_mm": _nanmax(s["max_mm"] for s in good),
        "peak_force_N": _nanmax(s["peak_force_N"] for s in good),
        "peak_voltage_V": _nanmax(s["peak_voltage_V"] for s in good),
        "violations": int(sum(s["violations"] for s in scores)),
        "voltage_saturations": int(sum(s["voltage_saturations"] for s in scores)),
        "force_over_rating": int(sum(s["force_over_rating"] for s in scores)),
        "speed_over_rating": int(sum(s["speed_over_rating"] for s in scores)),
        "failures": int(sum(bool(s["failed"]) for s in scores)),
        "rms_mm_worst": _nanmax(rms),
        "max_constraint_violation_m": _nanmax(s["max_constraint_violation_m"] for s in good),
        "events": [s["event"] for s in scores if s["event"]],
    }
    return row


def _fmt(x: Any, digits: int = 4) -> str:
    if isinstance(x, float):
        if not math.isfinite(x):
            return "n/a"
        return f"{x:.{digits}g}"
    return str(x)


def markdown_table(rows: Sequence[dict[str, Any]]) -> str:
    """The rows as a Markdown table (RMS and max error of E in mm, peaks, counts, and the
    largest loop-constraint residual of the plant over the episodes)."""
    head = ("controller", "condition", "episodes", "RMS E [mm]", "worst RMS [mm]",
            "max E [mm]", "peak abs(F) [N]", "peak abs(u) [V]", "violations", "failures",
            "max drift [m]")
    lines = ["| " + " | ".join(head) + " |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        drift = r.get("max_constraint_violation_m", float("nan"))
        cells = (r["controller"], r["condition"], str(r["episodes"]), _fmt(r["rms_mm"]),
                 _fmt(r.get("rms_mm_worst", float("nan"))), _fmt(r["max_mm"]),
                 _fmt(r["peak_force_N"]), _fmt(r["peak_voltage_V"]), str(r["violations"]),
                 str(r["failures"]), f"{drift:.1e}" if math.isfinite(drift) else "n/a")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def motions(params: Parameters | None = None) -> dict[str, Trajectory]:
    """One instance of each of the ten motion classes (``docs/conventions.md`` section 4), inside
    the workspace and the LA36 ratings (checked by ``tests/test_benchmarking.py``)."""
    p = params if params is not None else Parameters()
    start = (p.x0, p.y0, p.z0)
    return {
        "packaging": PackagingParabola.from_params(p),
        "point_to_point": Line.point_to_point(start=start, end=(-0.05, 0.0, 1.0), duration=2.0),
        "vertical_line": Line.vertical(start=(0.0, 0.05, 0.90), dz=0.15, duration=2.0),
        "inclined_line": Line.inclined(start=(-0.05, 0.0, 1.05), length=0.15, elevation=0.5,
                                      azimuth=0.7, duration=2.0),
        "vertical_plane_curve": VerticalPlaneCurve(z_of=[0.95, 0.2, -1.0], h_start=-0.1,
                                                   h_end=0.1, origin=(0.0, 0.05), duration=2.0),
        "horizontal_line": Line.horizontal(start=(-0.1, 0.05, 0.95), distance=0.2, duration=2.0),
        "horizontal_inclined_line": Line.horizontal_inclined(start=(-0.05, -0.05, 1.0),
                                                           length=0.15, heading=0.8,
                                                           duration=2.0),
        "horizontal_plane_curve": HorizontalPlaneCurve(
            y_of=np.polynomial.Polynomial([0.05, 0.1, -2.0]), x_start=-0.1, x_end=0.1, z=0.95,
            duration=2.0),
        "spatial_curve": SpatialCurve.through_waypoints(
            [start, (0.10, 0.05, 0.95), (0.15, -0.02, 1.00), (0.05, -0.05, 1.05),
             (-0.05, 0.0, 0.95)], duration=6.0, degree=5),
        "gripper_reorientation": GripperReorientation(point=(0.0347, 0.0696, 0.95),
                                                      gripper_start=(0.0, 0.0, 0.0),
                                                      gripper_end=(0.4, -0.3, 0.8),
                                                      duration=1.5),
    }


def spec_dict(spec: EpisodeSpec) -> dict[str, Any]:
    """An :class:`EpisodeSpec` as a plain dict (JSON)."""
    return asdict(spec)
