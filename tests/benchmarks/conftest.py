"""Fixtures of the benchmark scripts' tests: the scripts are files under ``benchmarks/``, not
modules of a package, so they are loaded from their paths."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def load_script():
    """``load_script(name)``: the module of ``benchmarks/<name>.py``, freshly executed."""

    def load(name: str):
        spec = importlib.util.spec_from_file_location(name, ROOT / "benchmarks" / f"{name}.py")
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        return mod

    return load
