"""Controllers of the tripod behind one interface: ``reset(trajectory)``, then
``controller(t, l_meas, dl_meas) -> Command`` (:class:`Controller`).

* :class:`CompensatingController` -- the paper's compensating algorithm (19)-(21).
* :class:`PDController` -- independent-joint PD in volts.
* :class:`FeedforwardController` -- open-loop (21) along the programme.
* :class:`IntegralCompensatingController` -- (19)-(21) with integral action and anti-windup.
* :class:`AdaptiveCompensatingController` -- (19)-(21) with an online payload-mass estimate.
* :class:`DisturbanceObserverController` -- (19)-(21) with a leg-space extended-state
  disturbance observer (and the observer's rate instead of the noisy rate reading).

The controllers assume the nominal parameters (``Parameters()``: m_w = 2 kg, xi = 100 N s/m)
unless given others; the plant may differ (``docs/conventions.md``, benchmark conditions).
"""

from tripod.control.adaptive import AdaptiveCompensatingController
from tripod.control.base import Command, Controller, ReferenceController
from tripod.control.baselines import (
    PD_DEFAULT_KD,
    PD_DEFAULT_KP,
    FeedforwardController,
    PDController,
)
from tripod.control.compensating import SERVO_FEEDFORWARD, CompensatingController
from tripod.control.disturbance_observer import DisturbanceObserverController
from tripod.control.integral import IntegralCompensatingController, triple_pole_gains

__all__ = [
    "Command",
    "Controller",
    "ReferenceController",
    "CompensatingController",
    "PDController",
    "FeedforwardController",
    "IntegralCompensatingController",
    "AdaptiveCompensatingController",
    "DisturbanceObserverController",
    "triple_pole_gains",
    "SERVO_FEEDFORWARD",
    "PD_DEFAULT_KP",
    "PD_DEFAULT_KD",
]
