"""Closed-loop simulation: the plant, its events, the episode runner and its log.

:class:`Plant` is the full constrained tripod driven through its actuators;
:func:`run_episode` runs a controller against it along a trajectory and returns a
:class:`SimulationLog`, which :func:`save_log` writes to an ``.npz`` file and :func:`load_log`
reads back (the input of ``tripod view --log``).
"""

from tripod.sim.batch import BatchPlant, PlantRowFactory
from tripod.sim.conditions import plant_parameters
from tripod.sim.episode import SimulationLog, load_log, run_episode
from tripod.sim.events import EVENT_KINDS, PlantEvent
from tripod.sim.log_io import save_log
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
    "save_log",
    "load_log",
    "INTEGRATORS",
    "STABILISATIONS",
    "DEFAULT_BAUMGARTE",
    "RATE_NOISE_WINDOW",
    "CONSTRAINT_EVENT_TOLERANCE",
]
