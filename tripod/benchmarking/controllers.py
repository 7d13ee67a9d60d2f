"""The benchmark's controllers by name: :func:`make_controller`, with the tuned gains.

The paper's law keeps the paper's gains (b1 = 40, b2 = 400). Every other feedback law takes the
gains found by the search of :mod:`tripod.benchmarking.tuning` on the **training** episodes
(``benchmarks/tune_baselines.py`` writes them, with its command, commit and wall-clock, to
``tripod/benchmarking/tuned_gains.json``, which this module reads); without that file, or for a
controller it does not list, the controller's own defaults are used and
:func:`tuned_gains` says so.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from functools import lru_cache
from pathlib import Path
from typing import Any

from tripod.control import (
    AdaptiveCompensatingController,
    CompensatingController,
    DisturbanceObserverController,
    FeedforwardController,
    IntegralCompensatingController,
    PDController,
)
from tripod.exceptions import ParameterError
from tripod.parameters import Parameters

__all__ = ["CONTROLLERS", "CLASSICAL_FEEDBACK", "TUNED_GAINS_PATH", "make_controller",
           "tuned_gains"]

#: The controllers of :func:`make_controller`, in table order.
CONTROLLERS = ("compensating-full", "compensating-reduced", "integral", "adaptive", "dob", "pd",
               "feedforward")
#: The controllers whose gains :mod:`tripod.benchmarking.tuning` tunes.
CLASSICAL_FEEDBACK = ("integral", "adaptive", "dob")
#: The tuning result read by :func:`tuned_gains`.
TUNED_GAINS_PATH = Path(__file__).resolve().parent / "tuned_gains.json"


@lru_cache(maxsize=1)
def _tuned_file() -> dict[str, Any]:
    if not TUNED_GAINS_PATH.exists():
        return {}
    return json.loads(TUNED_GAINS_PATH.read_text())


def tuned_gains(name: str) -> dict[str, Any]:
    """The tuned keyword arguments of a controller (``{}``: its defaults, untuned)."""
    entry = _tuned_file().get("controllers", {}).get(name)
    return dict(entry["gains"]) if entry else {}


def make_controller(name: str, params: Parameters | None = None, *, control_dt: float = 1e-3,
                    tuned: bool = True, **overrides: Any):
    """A fresh controller of :data:`CONTROLLERS` assuming ``params`` (nominal when ``None``).

    Args:
        name: One of :data:`CONTROLLERS`.
        params: The parameters the controller assumes.
        control_dt: Its control period, s.
        tuned: Start from the tuned gains (default); ``False``: from the class's defaults (the
            tuning search, so that a candidate never inherits an earlier result).
        **overrides: Keyword arguments of the controller's class over those gains.

    Raises:
        ParameterError: unknown name.
    """
    kw = {**(tuned_gains(name) if tuned else {}), **overrides}
    factories: dict[str, Callable[[], Any]] = {
        "compensating-full": lambda: CompensatingController("full", params, control_dt=control_dt,
                                                            **kw),
        "compensating-reduced": lambda: CompensatingController("reduced", params,
                                                               control_dt=control_dt, **kw),
        "integral": lambda: IntegralCompensatingController("reduced", params,
                                                           control_dt=control_dt, **kw),
        "adaptive": lambda: AdaptiveCompensatingController("reduced", params,
                                                           control_dt=control_dt, **kw),
        "dob": lambda: DisturbanceObserverController("reduced", params, control_dt=control_dt,
                                                     **kw),
        "pd": lambda: PDController(params=params, control_dt=control_dt, **kw),
        "feedforward": lambda: FeedforwardController("full", params, control_dt=control_dt, **kw),
    }
    if name not in factories:
        raise ParameterError(f"controller must be one of {CONTROLLERS}, got {name!r}")
    return factories[name]()
