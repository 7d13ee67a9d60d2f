"""Replay of simulation logs in the browser viewer (``tripod view --log``), and HTML export.

:class:`LogReplay` loads one or more logs (:func:`tripod.sim.load_log`; written by
:meth:`tripod.sim.SimulationLog.save`, ``benchmarks/tracking.py --save-logs`` and
``agents.evaluate --save-logs``) into a :class:`tripod.viz.viewer.TripodViewer`:

- the first log drives the opaque mechanism, every further log a translucent ghost of its own
  colour, all on one clock (each log shows its last row at or before the time ``t``);
- the programmed paths of M and E (black, from the first log) and the travelled ones (one colour
  per log); the travelled paths can be drawn with the tracking error magnified
  (``error_scale``: p_ref + k (p - p_ref)), since errors of a few tenths of a millimetre are
  invisible at the scale of the 1 m mechanism;
- a side panel with a time slider, play/pause, a speed factor and looping; per log, the live
  numbers at ``t`` (error of E in mm, rod forces in N, voltages in V) and a plot of the error
  of E and of the rod forces over the episode (uPlot).

:meth:`LogReplay.export_html` records the animation with viser's scene serializer and writes
one self-contained HTML page (viser's static client with the recording inlined): it opens from
disk in a browser, without Python, and plays the scene on its own timeline (the side panel is
not part of the recording).

Poses come from the logged point M and gripper angles by the closed-form inverse kinematics of
the rigid model (the plant satisfies the loop constraints to below 1e-10 m, so this is the
logged configuration to that accuracy). SI units throughout; millimetres only in the panel.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from tripod.exceptions import ParameterError
from tripod.viz.viewer import TripodViewer

__all__ = ["LogReplay", "GHOST_COLORS", "log_configurations"]

#: RGB (0..255) of log 0, 1, 2, ... (paths, ghosts, plot series); log 0 is drawn opaque.
GHOST_COLORS = ((31, 119, 180), (214, 39, 40), (44, 160, 44), (148, 103, 189), (255, 127, 14),
                (140, 86, 75))
#: Frames per second of playback and of the exported recording.
FPS = 30.0
#: Largest tracking-error magnification accepted for the drawn travelled paths.
MAX_ERROR_SCALE = 1e4


def log_configurations(robot, log) -> np.ndarray:
    """Model configurations (N, nq) of the rows of ``log``, from its true M and gripper angles.

    The gripper angles are the true servo angles when the plant had servos, else the programmed
    ones, else the gripper's world orientation (``robot.inverse_kinematics`` with ``None``).
    Rows after an early stop (NaN) repeat the last finite pose.
    """
    n = log.t.size
    grip = next((g for g in (log.servo_angle, log.servo_ref) if n and np.isfinite(g).all()),
                None)
    qs = np.empty((n, robot.model.nq))
    last = None
    for k in range(n):
        p = log.p_M[k]
        g = None if grip is None else grip[k]
        if np.all(np.isfinite(p)) and (g is None or np.all(np.isfinite(g))):
            last = robot.state_from_point(p, np.zeros(3), np.zeros(3), g, check=False)[0]
        if last is None:
            raise ParameterError("the log's first row has no finite point M")
        qs[k] = last
    return qs


def _rgb01(rgb, alpha: float) -> list[float]:
    return [c / 255.0 for c in rgb] + [alpha]


def _segments(points: np.ndarray) -> np.ndarray:
    """(N, 3) polyline as (N-1, 2, 3) segments, finite rows only."""
    p = points[np.all(np.isfinite(points), axis=1)]
    return np.stack([p[:-1], p[1:]], axis=1) if len(p) > 1 else np.zeros((0, 2, 3))


class LogReplay:
    """Replay ``logs`` (paths or :class:`tripod.sim.SimulationLog`) in a browser viewer.

    Args:
        logs: One or more log files or logs; the first is the opaque mechanism, the others
            ghosts.
        labels: A name per log (default: the file stem, else the controller's class name).
        viewer: A :class:`TripodViewer` to draw in (default: a new one on ``host:port``).
        host, port: Where a new viewer serves.
        speed: Initial playback speed factor (0.05..4; 1 = real time).
        error_scale: Magnification k >= 1 of the tracking error in the drawn travelled paths
            (p_ref + k (p - p_ref)); 1 draws the true paths.
        loop: Restart at the end when playing.

    Raises:
        ParameterError: no log, a speed or error scale out of range, a wrong number of labels.
        LogFormatError, FileNotFoundError: a file that is not a log.
    """

    def __init__(self, logs: Sequence, labels: Sequence[str] | None = None, *,
                 viewer: TripodViewer | None = None, host: str = "127.0.0.1", port: int = 8080,
                 speed: float = 1.0, error_scale: float = 1.0, loop: bool = True):
        from tripod.sim import load_log  # noqa: PLC0415

        if not logs:
            raise ParameterError("give at least one simulation log")
        if not (0.05 <= speed <= 4.0):
            raise ParameterError(f"speed must be in [0.05, 4] (1 = real time), got {speed!r}")
        if not (1.0 <= error_scale <= MAX_ERROR_SCALE):
            raise ParameterError(f"error_scale must be in [1, {MAX_ERROR_SCALE:g}], got "
                                 f"{error_scale!r}")
        if labels is not None and len(labels) != len(logs):
            raise ParameterError(f"{len(labels)} labels for {len(logs)} logs")
        self.logs, names = [], []
        for item in logs:
            if isinstance(item, (str, Path)):
                self.logs.append(load_log(item))
                names.append(Path(item).stem)
            else:
                self.logs.append(item)
                names.append(item.meta.get("controller_label") or item.controller.split("(")[0])
        self.labels = list(labels) if labels is not None else names
        self.error_scale = float(error_scale)
        self.viewer = viewer if viewer is not None else TripodViewer(host=host, port=port)
        robot = self.viewer.robot
        self.q = [log_configurations(robot, log) for log in self.logs]
        for i in range(1, len(self.logs)):
            self.viewer.add_ghost(_rgb01(GHOST_COLORS[i % len(GHOST_COLORS)], 0.35))
        self.duration = max(float(log.t[-1]) for log in self.logs)
        self.dt = min(float(np.median(np.diff(log.t))) if log.t.size > 1 else 0.01
                      for log in self.logs)
        self.t = 0.0
        self._lock = threading.Lock()
        self._draw_paths()
        self._build_panel(speed, loop)
        self.seek(0.0)

    # --- scene ---------------------------------------------------------------------------
    def _draw_paths(self) -> None:
        scene = self.viewer.server.scene
        ref = self.logs[0]
        for name, p in (("M", ref.p_M_ref), ("E", ref.p_E_ref)):
            scene.add_line_segments(f"/paths/programmed_{name}", _segments(p), (20, 20, 20),
                                    thickness=2.0, thickness_units="screen")
        k = self.error_scale
        for i, log in enumerate(self.logs):
            col = GHOST_COLORS[i % len(GHOST_COLORS)]
            for name, p, pr in (("M", log.p_M, log.p_M_ref), ("E", log.p_E, log.p_E_ref)):
                scene.add_line_segments(f"/paths/log{i}_{name}", _segments(pr + k * (p - pr)),
                                        col, thickness=3.0, thickness_units="screen")

    def frame_index(self, i: int, t: float) -> int:
        """Row of log ``i`` shown at time ``t`` (s): the last one at or before ``t``."""
        tt = self.logs[i].t
        return int(np.clip(np.searchsorted(tt, t + 1e-9, side="right") - 1, 0, tt.size - 1))

    def seek(self, t: float) -> None:
        """Show every log at time ``t`` (s, clipped to [0, duration]) and update the numbers."""
        with self._lock:
            self.t = float(np.clip(t, 0.0, self.duration))
            for i in range(len(self.logs)):
                k = self.frame_index(i, self.t)
                self.viewer.display(self.q[i][k], which=i)
                if self._numbers:
                    self._numbers[i].content = self._numbers_text(i, k)

    # --- side panel ----------------------------------------------------------------------
    def _numbers_text(self, i: int, k: int) -> str:
        log = self.logs[i]
        e = 1e3 * float(log.error_E[k])
        F = ", ".join(f"{f:+.0f}" for f in log.F[k])
        u = ", ".join(f"{x:+.2f}" for x in log.u[k])
        return (f"t = {log.t[k]:.3f} s  \n|e_E| = **{e:.3f} mm** (RMS {log.rms_error_mm:.3f} mm)"
                f"  \nF = [{F}] N  \nu = [{u}] V")

    def _build_panel(self, speed: float, loop: bool) -> None:
        import viser.uplot as uplot  # noqa: PLC0415 -- optional dependency

        gui = self.viewer.server.gui
        self._numbers = []
        with gui.add_folder("Playback"):
            self.slider = gui.add_slider("time [s]", min=0.0, max=round(self.duration, 6),
                                         step=self.dt, initial_value=0.0)
            self.play_button = gui.add_button("Play", icon=None)
            self.speed = gui.add_slider("speed", min=0.05, max=4.0, step=0.05,
                                        initial_value=speed)
            self.loop = gui.add_checkbox("loop", loop)
        self.playing = False
        self.slider.on_update(lambda _: self.seek(self.slider.value))
        self.play_button.on_click(lambda _: self.toggle())
        if self.error_scale != 1.0:
            gui.add_markdown(f"Travelled paths drawn with the error magnified "
                             f"x{self.error_scale:g}.")
        for i, log in enumerate(self.logs):
            col = GHOST_COLORS[i % len(GHOST_COLORS)]
            kind = "opaque" if i == 0 else "ghost"
            with gui.add_folder(f"{i}: {self.labels[i]} ({kind})"):
                self._numbers.append(gui.add_markdown(self._numbers_text(i, 0)))
                series = (uplot.Series(label="t [s]"),
                          uplot.Series(label="|e_E| [mm]", stroke=f"rgb{col}", width=2))
                seconds = {"x": uplot.Scale(time=False)}  # t in s, not a date
                gui.add_uplot((log.t, 1e3 * log.error_E), series, title="error of E [mm]",
                              scales=seconds, aspect=2.0)
                fs = tuple(uplot.Series(label=f"F{j + 1} [N]", stroke=c, width=1.5)
                           for j, c in enumerate(("#1f77b4", "#d62728", "#2ca02c")))
                gui.add_uplot((log.t, *log.F.T), (uplot.Series(label="t [s]"), *fs),
                              title="rod forces [N]", scales=seconds, aspect=2.0)

    def toggle(self) -> None:
        """Play or pause."""
        self.playing = not self.playing
        self.play_button.label = "Pause" if self.playing else "Play"
        if self.playing and self.t >= self.duration:
            self.slider.value = 0.0

    def tick(self, wall_dt: float) -> None:
        """Advance the clock by ``wall_dt`` s of wall time times the speed factor (when
        playing); at the end, restart (loop) or pause."""
        if not self.playing:
            return
        t = self.t + wall_dt * float(self.speed.value)
        if t > self.duration:
            if self.loop.value:
                t = 0.0
            else:
                t = self.duration
                self.toggle()
        self.slider.value = round(t / self.dt) * self.dt

    def run(self, stop: threading.Event | None = None) -> None:
        """Play in real time until ``stop`` is set (or forever; Ctrl-C ends it)."""
        stop = stop or threading.Event()
        last = time.perf_counter()
        while not stop.wait(1.0 / FPS):
            now = time.perf_counter()
            self.tick(now - last)
            last = now

    # --- export --------------------------------------------------------------------------
    def export_html(self, path, *, speed: float = 1.0, fps: float = FPS) -> Path:
        """Write a self-contained HTML page that plays the replay (scene only) in a browser.

        The animation runs from t = 0 to the duration at ``speed`` (1 = real time), one frame
        every 1/``fps`` s of playback.

        Raises:
            ParameterError: ``speed`` outside [0.05, 4] or ``fps`` outside [1, 120].
        """
        if not (0.05 <= speed <= 4.0):
            raise ParameterError(f"speed must be in [0.05, 4], got {speed!r}")
        if not (1.0 <= fps <= 120.0):
            raise ParameterError(f"fps must be in [1, 120], got {fps!r}")
        path = Path(path)
        was = self.t
        self.seek(0.0)
        serializer = self.viewer.server.get_scene_serializer()
        n = int(np.ceil(self.duration / (speed / fps))) + 1
        for j in range(n):
            self.seek(min(j * speed / fps, self.duration))
            serializer.insert_sleep(1.0 / fps)
        html = serializer.as_html()
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(html, encoding="utf-8")
        self.seek(was)
        return path

    def close(self) -> None:
        """Stop the viewer's server."""
        self.viewer.close()
