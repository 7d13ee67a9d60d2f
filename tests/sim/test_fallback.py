"""Failing well without the compiled plant: the install goes on with a clear message, the plant
falls back to Python with one warning naming the reason, and asking for it is an error."""

from __future__ import annotations

import os
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

import tripod
from tripod.model import compiled as cm
from tripod.sim import Plant
from tripod.sim import plant as plant_module

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def no_extension(monkeypatch):
    monkeypatch.setattr(cm, "unavailable_reason", lambda: "the C extension was not built (test)")
    monkeypatch.setattr(cm, "extension", lambda: None)
    monkeypatch.setattr(plant_module, "_FALLBACK_WARNED", False)


def test_auto_falls_back_to_python_with_one_warning(no_extension):
    with pytest.warns(RuntimeWarning, match=r"not available \(the C extension was not built"):
        first = Plant()
    assert first.backend == "python"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert Plant().backend == "python"  # warned once per process, not again


def test_asking_for_the_compiled_plant_names_the_reason(no_extension):
    with pytest.raises(tripod.ParameterError, match="not possible: the C extension was not built"):
        Plant(backend="compiled")


def test_unsupported_configurations_run_in_python():
    """The compiled plant integrates the full model by RK4 with Baumgarte; another integrator,
    stabilisation or the reduced model runs in Python ("auto") or is refused ("compiled")."""
    assert Plant(integrator="semi-implicit-euler").backend == "python"
    assert Plant(stabilisation="projection").backend == "python"
    with pytest.raises(tripod.ParameterError, match="not semi-implicit|integrator"):
        Plant(integrator="semi-implicit-euler", backend="compiled")
    with pytest.raises(tripod.ParameterError, match="backend must be one of"):
        Plant(backend="gpu")


def test_a_missing_compiler_does_not_fail_the_build(tmp_path):
    """``setup.py build_ext`` with a compiler that always fails: exit status 0, and the message
    says that the compiled plant could not be built and what to do."""
    env = {**os.environ, "CC": "false", "LDSHARED": "false"}
    out = subprocess.run([sys.executable, "setup.py", "-q", "build_ext", "--build-lib",
                          str(tmp_path / "lib"), "--build-temp", str(tmp_path / "tmp")],
                         cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert "could not be built" in out.stderr and "Install a C compiler" in out.stderr
    assert not list((tmp_path / "lib").rglob("_ctripod*"))
