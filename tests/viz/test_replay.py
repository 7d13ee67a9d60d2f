"""Log replay in the browser viewer (:mod:`tripod.viz.replay`, ``tripod view --log``); skipped
without viser. The pictures themselves are checked in headless Chromium (``test_browser.py``).
"""

from __future__ import annotations

import base64
import re
import signal
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("viser", reason="the browser viewer needs the optional package viser")

from tripod import benchmarking as bm  # noqa: E402
from tripod.cli import main as cli_main  # noqa: E402
from tripod.exceptions import LogFormatError, ParameterError  # noqa: E402
from tripod.sim import Plant, run_episode  # noqa: E402
from tripod.trajectories import PackagingParabola  # noqa: E402
from tripod.viz.replay import LogReplay  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    """Two logs of the packaging move at 10 ms on the default plant: the compensating
    controller (full model) and the PD law (about 20x its error)."""
    folder = tmp_path_factory.mktemp("logs")
    paths = []
    for name in ("compensating-full", "pd"):
        log = run_episode(Plant(), bm.make_controller(name, control_dt=0.01),
                          PackagingParabola.from_params(), control_dt=0.01)
        paths.append(log.save(folder / name, controller_label=name))
    return paths


def test_configurations_reproduce_the_logged_state(logs):
    """The poses drawn (closed-form IK from the logged M and servo angles) give back the
    logged E and leg lengths -- another route than the plant's integrated state -- to 1e-9 m
    (the plant's loop drift is below 1e-10 m, the IK round-off about 1e-15 m)."""
    replay = LogReplay(logs, port=0)
    try:
        robot = replay.viewer.robot
        for log, q in zip(replay.logs, replay.q, strict=True):
            assert q.shape == (log.t.size, robot.model.nq)
            p_E = np.array([robot.point_E(qk) for qk in q])
            lengths = np.array([robot.lengths(qk) for qk in q])
            np.testing.assert_allclose(p_E, log.p_E, atol=1e-9)
            np.testing.assert_allclose(lengths, log.l, atol=1e-9)
        # what the scene shows: the E marker of the opaque mechanism and of the ghost at t
        replay.seek(1.234)
        for which, viz in enumerate([replay.viewer.viz, *replay.viewer.ghosts]):
            gm, gd = viz.visual_model, viz.visual_data
            marker = next(k for k, g in enumerate(gm.geometryObjects) if g.name.startswith("E"))
            k = replay.frame_index(which, 1.234)
            assert replay.logs[which].t[k] <= 1.234 < replay.logs[which].t[k] + 0.01
            np.testing.assert_allclose(gd.oMg[marker].translation, replay.logs[which].p_E[k],
                                       atol=1e-9)
    finally:
        replay.close()


def test_playback_clock_loops_or_stops_and_the_panel_follows(logs):
    replay = LogReplay(logs, labels=["comp", "pd"], port=0, speed=2.0)
    try:
        assert len(replay.viewer.ghosts) == 1 and replay.labels == ["comp", "pd"]
        replay.tick(0.5)
        assert replay.t == 0.0  # paused: the clock does not move
        replay.toggle()
        replay.tick(0.25)  # 0.25 s of wall time at speed 2
        assert replay.t == pytest.approx(0.5, abs=replay.dt)
        assert replay.slider.value == pytest.approx(replay.t)
        assert "t = 0.500 s" in replay._numbers[0].content
        replay.seek(replay.duration - 0.01)
        replay.tick(1.0)  # past the end, looping
        assert replay.t == 0.0 and replay.playing
        replay.loop.value = False
        replay.seek(replay.duration - 0.01)
        replay.tick(1.0)
        assert replay.t == pytest.approx(replay.duration) and not replay.playing
        replay.slider.value = 10 * replay.dt  # a client moving the slider
        assert replay.t == pytest.approx(10 * replay.dt)
        replay.seek(99.0)
        assert replay.t == replay.duration  # clipped
    finally:
        replay.close()


def test_bad_arguments_are_refused(logs, tmp_path):
    with pytest.raises(ParameterError, match="at least one"):
        LogReplay([], port=0)
    with pytest.raises(ParameterError, match="speed"):
        LogReplay(logs, port=0, speed=0.0)
    with pytest.raises(ParameterError, match="error_scale"):
        LogReplay(logs, port=0, error_scale=0.5)
    with pytest.raises(ParameterError, match="2 labels for 1 logs"):
        LogReplay(logs[:1], labels=["a", "b"], port=0)
    (tmp_path / "x.npz").write_text("no")
    with pytest.raises(LogFormatError):
        LogReplay([tmp_path / "x.npz"], port=0)


def test_export_is_one_page_with_the_recording_inlined(logs, tmp_path):
    """The exported HTML embeds viser's client and a recording whose length is the episode's
    duration divided by the speed (checked from the recording's own header)."""
    zstd = pytest.importorskip("zstandard")
    msgspec = pytest.importorskip("msgspec")
    replay = LogReplay(logs, port=0)
    try:
        out = replay.export_html(tmp_path / "replay.html", speed=2.0, fps=10)
        with pytest.raises(ParameterError, match="fps"):
            replay.export_html(tmp_path / "bad.html", fps=0.5)
    finally:
        replay.close()
    html = out.read_text()
    data = base64.b64decode(re.search(r'__VISER_EMBED_DATA__="([^"]+)"', html).group(1))
    inner_size = int.from_bytes(data[:8], "little")
    inner = zstd.ZstdDecompressor().decompress(data[8:], max_output_size=inner_size)
    head_len = int.from_bytes(inner[:8], "little")
    head = msgspec.msgpack.decode(inner[8:8 + head_len])
    frames = int(np.ceil(replay.duration / 0.2)) + 1  # 2x speed at 10 fps: 0.2 s per frame
    assert head["durationSeconds"] == pytest.approx(frames / 10)
    assert len(head["messages"]) > frames  # every frame moves the bodies


def _cli(*args: str) -> int:
    return cli_main(["view", *args])


def test_command_line(logs, tmp_path, capsys):
    assert _cli("--log", *map(str, logs), "--port", "0", "--once") == 0
    assert "2 log(s), 3.200 s, at http://127.0.0.1:" in capsys.readouterr().out
    assert _cli("--log", str(logs[0]), "--export-html", str(tmp_path / "a.html")) == 0
    assert (tmp_path / "a.html").stat().st_size > 100_000
    assert _cli("--log", str(tmp_path / "missing.npz"), "--once") == 2
    assert "no such file" in capsys.readouterr().err
    assert _cli("--log", str(logs[0]), "--speed", "9", "--once", "--port", "0") == 2
    assert _cli("--export-html", str(tmp_path / "b.html")) == 2
    with pytest.raises(SystemExit):
        _cli("--port", "70000")


def test_ctrl_c_stops_the_replay_cleanly(logs):
    """A real SIGINT ends a playing replay with status 0 and frees the server."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "tripod.cli", "view", "--log", str(logs[0]), "--play",
         "--port", "0"], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))  # noqa: PLW1509
    try:
        line = proc.stdout.readline()
        url = re.search(r"http://\S+", line).group(0)
        assert b"<html" in urllib.request.urlopen(url, timeout=10).read().lower()
        time.sleep(0.3)
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=20) == 0
        assert "stopped" in proc.stderr.read()
    finally:
        proc.kill()
