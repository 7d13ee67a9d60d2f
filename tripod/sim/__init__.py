"""Closed-loop simulation: the plant, its events, the episode runner and its log.

:class:`Plant` is the full constrained tripod driven through its actuators;
:func:`run_episode` runs a controller against it along a trajectory and returns a
:class:`SimulationLog`.
"""

from tripod.sim.batch import BatchPlant, PlantRowFactory
from tripod.sim.conditions import plant_parameters
from tripod.sim.episode import SimulationLog, run_episode
from tripod.sim.events import EVENT_KINDS, PlantEvent
from tripod.sim.plant import (
    BACKENDS,
    CONSTRAINT_EVENT_TOLERANCE,
    DEFAULT_BAUMGARTE,
    INTEGRATORS,
    RATE_NOISE_WINDOW,
    STABILISATIONS,
    Plant,
)

__all__ = [
    "Plant",
    "BACKENDS",
    "BatchPlant",
    "PlantRowFactory",
    "plant_parameters",
    "PlantEvent",
    "EVENT_KINDS",
    "SimulationLog",
    "run_episode",
    "INTEGRATORS",
    "STABILISATIONS",
    "DEFAULT_BAUMGARTE",
    "RATE_NOISE_WINDOW",
    "CONSTRAINT_EVENT_TOLERANCE",
]
