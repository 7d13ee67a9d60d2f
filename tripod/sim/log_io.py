"""Simulation logs on disk (``.npz``): :func:`save_log` writes one, :func:`read_log_fields`
checks and reads one back (:func:`tripod.sim.load_log` makes the
:class:`tripod.sim.SimulationLog` of it).

A log file is a NumPy ``.npz`` archive (no pickle) holding every array of a
:class:`tripod.sim.SimulationLog` under its attribute name, SI units as in the log, and one
``meta`` entry: a JSON document with the format tag, its version, the scalar fields (controller,
trajectory and plant ``repr``, duration, saturation count, wall time), the plant events and the
free-form ``meta`` dictionary of the log (the benchmark and ``agents.evaluate`` put the
controller label, condition, episode index and seed there). These files are what
``tripod view --log`` replays; they are written by :meth:`SimulationLog.save`,
``benchmarks/tracking.py --save-logs DIR`` and ``python -m agents.evaluate --save-logs DIR``.

Format history:
    1: the first version (arrays of :class:`SimulationLog`, ``meta`` JSON).
"""

from __future__ import annotations

import dataclasses
import json
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from tripod.exceptions import LogFormatError, ParameterError
from tripod.sim.events import PlantEvent

__all__ = ["LOG_FORMAT", "LOG_VERSION", "LOG_ARRAYS", "save_log", "read_log_fields"]

#: The format tag in every log file's ``meta``.
LOG_FORMAT = "tripod-simulation-log"
#: The version written by this release (and the newest it reads).
LOG_VERSION = 1
#: The array attributes of :class:`tripod.sim.SimulationLog`, as stored.
LOG_ARRAYS = ("t", "p_E", "p_E_ref", "p_M", "p_M_ref", "l", "l_ref", "l_meas", "dl", "dl_ref",
              "dl_meas", "F", "u", "u_applied", "servo", "servo_angle", "servo_ref",
              "constraint_violation")
_SCALARS = ("saturation_count", "controller", "trajectory", "plant", "wall_time", "duration")


def save_log(log, path, *, meta: dict[str, Any] | None = None) -> Path:
    """Write ``log`` to ``path`` (``.npz`` appended when missing); the path written.

    Args:
        log: A :class:`tripod.sim.SimulationLog`.
        path: File to write (its folder is created).
        meta: Entries merged over ``log.meta`` (JSON-serialisable: str, numbers, lists, dicts).

    Raises:
        ParameterError: ``meta`` cannot be written as JSON.
    """
    path = Path(path)
    if path.suffix != ".npz":
        path = path.with_name(path.name + ".npz")
    info = {"format": LOG_FORMAT, "version": LOG_VERSION}
    info.update({k: getattr(log, k) for k in _SCALARS})
    info["events"] = [dataclasses.asdict(ev) for ev in log.events]
    info["meta"] = {**log.meta, **(meta or {})}
    try:
        text = json.dumps(info, allow_nan=True)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"meta must be JSON-serialisable (str, numbers, lists, dicts): "
                             f"{exc}") from exc
    arrays = {k: np.asarray(getattr(log, k), dtype=float) for k in LOG_ARRAYS}
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(path, meta=np.array(text), **arrays)
    return path


def read_log_fields(path) -> dict[str, Any]:
    """The fields of a log written by :func:`save_log`, as keyword arguments of
    :class:`tripod.sim.SimulationLog` (which :func:`tripod.sim.load_log` builds from them).

    Raises:
        FileNotFoundError: no such file.
        LogFormatError: the file is not a tripod simulation log (not an ``.npz``, no ``meta``,
            another format tag, a newer version, a missing or mis-shaped array).
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no simulation log at {path}")
    try:
        data = np.load(path, allow_pickle=False)
    except (OSError, ValueError, zipfile.BadZipFile) as exc:
        raise LogFormatError(f"{path} is not a simulation log (.npz written by "
                             f"SimulationLog.save): {exc}") from exc
    with data:
        if "meta" not in data.files:
            raise LogFormatError(f"{path} is an .npz without the 'meta' entry of a simulation log")
        try:
            info = json.loads(str(data["meta"]))
        except json.JSONDecodeError as exc:
            raise LogFormatError(f"{path}: its 'meta' entry is not JSON: {exc}") from exc
        if not isinstance(info, dict) or info.get("format") != LOG_FORMAT:
            raise LogFormatError(f"{path} is not a {LOG_FORMAT!r} file")
        version = info.get("version")
        if not isinstance(version, int) or not 1 <= version <= LOG_VERSION:
            raise LogFormatError(f"{path} has log version {version!r}; this release reads "
                                 f"versions 1..{LOG_VERSION}")
        missing = [k for k in LOG_ARRAYS if k not in data.files]
        if missing:
            raise LogFormatError(f"{path} lacks the arrays {missing}")
        arrays = {k: np.array(data[k], dtype=float) for k in LOG_ARRAYS}
    n = arrays["t"].shape
    for k, a in arrays.items():
        want = n if k in ("t", "constraint_violation") else (*n, 3)
        if a.shape != want:
            raise LogFormatError(f"{path}: array {k!r} has shape {a.shape}, expected {want}")
    events = [PlantEvent(**ev) for ev in info.get("events", [])]
    scalars = {k: info[k] for k in _SCALARS if k in info}
    return {**arrays, "events": events, "meta": dict(info.get("meta", {})), **scalars}
