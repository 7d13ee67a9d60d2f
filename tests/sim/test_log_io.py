"""Simulation logs on disk (:mod:`tripod.sim.log_io`): a round trip keeps every field; a file
that is not a log is refused with :class:`LogFormatError`, never half-read."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from tripod.control import CompensatingController
from tripod.exceptions import LogFormatError, ParameterError
from tripod.sim import Plant, PlantEvent, SimulationLog, load_log, run_episode, save_log
from tripod.sim.log_io import LOG_ARRAYS, LOG_FORMAT, LOG_VERSION
from tripod.trajectories import PackagingParabola


@pytest.fixture(scope="module")
def log() -> SimulationLog:
    """A short closed-loop episode (the packaging move at 10 ms on the default plant)."""
    plant = Plant()
    ctrl = CompensatingController("full", control_dt=0.01)
    out = run_episode(plant, ctrl, PackagingParabola.from_params(), control_dt=0.01)
    out.events.append(PlantEvent("end_stop", 1.25, 2, 0.1, 1e-3, "a made-up event"))
    return out


def test_round_trip_keeps_every_array_scalar_event_and_label(log, tmp_path):
    path = log.save(tmp_path / "sub" / "run", condition="nominal", episode=3)
    assert path.name == "run.npz" and path.is_file()  # suffix added, folder created
    back = load_log(path)
    for k in LOG_ARRAYS:
        np.testing.assert_array_equal(getattr(back, k), getattr(log, k), err_msg=k)
    for k in ("saturation_count", "controller", "trajectory", "plant", "wall_time", "duration"):
        assert getattr(back, k) == getattr(log, k), k
    assert back.events == log.events
    assert back.meta == {"condition": "nominal", "episode": 3}
    assert back.rms_error_mm == log.rms_error_mm
    assert log.meta == {}  # save() does not modify the log's own labels


def test_meta_of_the_log_is_kept_and_overridden(log, tmp_path):
    labelled = dataclasses.replace(log, meta={"condition": "payload", "seed": 7})
    back = load_log(save_log(labelled, tmp_path / "a.npz", meta={"condition": "combined"}))
    assert back.meta == {"condition": "combined", "seed": 7}


def test_meta_that_is_not_json_is_refused(log, tmp_path):
    with pytest.raises(ParameterError, match="JSON"):
        log.save(tmp_path / "a.npz", bad=object())
    assert not (tmp_path / "a.npz").exists()


def _write(path, meta, **arrays):
    np.savez(path, meta=np.array(json.dumps(meta)), **arrays)
    return path


def test_files_that_are_not_logs_are_refused(log, tmp_path):
    with pytest.raises(FileNotFoundError, match="no simulation log"):
        load_log(tmp_path / "missing.npz")
    text = tmp_path / "text.npz"
    text.write_text("not a zip")
    with pytest.raises(LogFormatError, match="not a simulation log"):
        load_log(text)
    bare = tmp_path / "bare.npz"
    np.savez(bare, t=np.zeros(3))
    with pytest.raises(LogFormatError, match="'meta'"):
        load_log(bare)
    arrays = {k: np.asarray(getattr(log, k)) for k in LOG_ARRAYS}
    other = _write(tmp_path / "other.npz", {"format": "something-else", "version": 1}, **arrays)
    with pytest.raises(LogFormatError, match=LOG_FORMAT):
        load_log(other)
    newer = _write(tmp_path / "newer.npz", {"format": LOG_FORMAT, "version": LOG_VERSION + 1},
                   **arrays)
    with pytest.raises(LogFormatError, match="version"):
        load_log(newer)
    short = dict(arrays)
    del short["F"]
    with pytest.raises(LogFormatError, match="'F'"):
        load_log(_write(tmp_path / "short.npz", {"format": LOG_FORMAT, "version": 1}, **short))
    bent = {**arrays, "u": arrays["u"][:, :2]}
    with pytest.raises(LogFormatError, match="'u' has shape"):
        load_log(_write(tmp_path / "bent.npz", {"format": LOG_FORMAT, "version": 1}, **bent))
