"""Tests of :mod:`tripod._compat`: the tripod 0.1 import paths still work, with a warning.

Each old module must import, warn with a :class:`DeprecationWarning` that names its new home, and
give the very objects of the new modules (not copies), so that code written for 0.1 behaves the
same.
"""

from __future__ import annotations

import importlib
import subprocess
import sys
import warnings

import pytest

import tripod
from tripod._compat import MOVED

# A public name of each old module and where it lives now.
SAMPLES = {
    "tripod.loader": ("load_urdf", "tripod.closed_chain.urdf"),
    "tripod.dynamics": ("ConstrainedDynamics", "tripod.closed_chain.dynamics"),
    "tripod.integrators": ("rk4_step", "tripod.closed_chain.integrators"),
    "tripod.urdf_gen": ("generate_urdf", "tripod.model.urdf_gen"),
    "tripod.coordinates": ("CoordinateMap", "tripod.model.coordinates"),
    "tripod.kinematics": ("leg_state", "tripod.model.kinematics"),
    "tripod.polar": ("PolarForwardDynamics", "tripod.model.polar"),
    "tripod.robot": ("Tripod", "tripod.model.robot"),
    "tripod.simulation": ("run_episode", "tripod.sim.episode"),
    "tripod.controllers": ("CompensatingController", "tripod.control.compensating"),
    "tripod.figures": ("make_figures", "tripod.viz.figures"),
    "tripod.plots": ("plot_episode", "tripod.viz.control_plots"),
}


def _fresh_import(name: str):
    sys.modules.pop(name, None)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        module = importlib.import_module(name)
    return module, [w for w in caught if issubclass(w.category, DeprecationWarning)]


def test_every_moved_module_is_sampled():
    assert set(SAMPLES) == set(MOVED)


@pytest.mark.parametrize("old", sorted(SAMPLES))
def test_old_path_warns_and_gives_the_same_objects(old):
    name, home = SAMPLES[old]
    module, caught = _fresh_import(old)
    assert len(caught) == 1 and home.split(".")[1] in str(caught[0].message)
    assert caught[0].filename == __file__  # the warning points at the importing code
    assert getattr(module, name) is getattr(importlib.import_module(home), name)


def test_old_simulation_module_keeps_every_name_it_had():
    """tripod.simulation's 0.1 ``__all__``, now spread over five modules, is all there."""
    old_all = ["INTEGRATORS", "STABILISATIONS", "DEFAULT_BAUMGARTE", "RATE_NOISE_WINDOW",
               "CONSTRAINT_EVENT_TOLERANCE", "ServoModel", "Command", "Controller", "PlantEvent",
               "Plant", "ReferenceSamples", "reference_samples", "check_trajectory",
               "SimulationLog", "run_episode", "plant_parameters", "drift_study"]
    module, _ = _fresh_import("tripod.simulation")
    assert [n for n in old_all if not hasattr(module, n)] == []


def test_package_attribute_access_is_an_alias_too(monkeypatch):
    """``from tripod import loader`` (an attribute of the package) works and warns."""
    monkeypatch.delitem(sys.modules, "tripod.loader", raising=False)
    monkeypatch.delattr(tripod, "loader", raising=False)  # set by an earlier import
    with pytest.warns(DeprecationWarning, match="tripod.loader"):
        from tripod import loader  # noqa: PLC0415 -- the import under test
    assert loader.load_urdf is tripod.load_urdf
    with pytest.raises(AttributeError, match="no attribute 'nonexistent'"):
        tripod.nonexistent  # noqa: B018


def test_old_module_runs_with_dash_m():
    """``python -m tripod.urdf_gen --check`` (the 0.1 command) runs the new module, warning."""
    out = subprocess.run([sys.executable, "-m", "tripod.urdf_gen", "--check"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "up to date" in out.stdout
    assert "FutureWarning" in out.stderr and "tripod.model.urdf_gen" in out.stderr
