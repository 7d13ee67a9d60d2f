"""The 3-D view of the tripod that the gymnasium env renders (``PackagingEnv.render``).

:class:`TripodRenderer` owns one matplotlib figure of fixed pixel size: the base triangle, the
programmed path of M, and per frame the three legs (housing and rod), the gripper M-E and the
points M and E of the current state. ``rgb_array`` frames come from the Agg canvas; the
``human`` mode draws the same figure in a pyplot window.
"""

from __future__ import annotations

import numpy as np

from tripod.parameters import Parameters

__all__ = ["TripodRenderer"]


class TripodRenderer:
    """Matplotlib (Agg) 3-D view of the legs, M, the gripper and the path, fixed frame size.

    Args:
        params: The tripod's parameters (base points A, B, C and the housing length l0).
        path: Programmed points of M (N, 3), m, drawn dashed.
        width: Frame width, px.
        height: Frame height, px.
        human: Draw in a pyplot window (``render_mode="human"``) instead of an off-screen canvas.
    """

    def __init__(self, params: Parameters, path: np.ndarray, width: int, height: int, human: bool):
        # matplotlib is imported on the first render, not with the env: training workers never
        # render and so never pay its import; pyplot only in human mode, since importing it
        # selects a GUI backend.
        if not human:
            from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: PLC0415 -- lazy, see above
            from matplotlib.figure import Figure  # noqa: PLC0415 -- lazy, see above

            self.fig = Figure(figsize=(width / 100, height / 100), dpi=100)
            FigureCanvasAgg(self.fig)
            self.plt = None
        else:
            import matplotlib.pyplot as plt  # noqa: PLC0415 -- lazy, see above

            self.plt = plt
            plt.ion()
            self.fig = plt.figure(figsize=(width / 100, height / 100), dpi=100)
        self.width, self.height = width, height
        self.params = params
        ax = self.fig.add_subplot(111, projection="3d")
        self.ax = ax
        base = np.array(params.base_points)
        tri = np.vstack([base, base[:1]])
        ax.plot(tri[:, 0], tri[:, 1], tri[:, 2], color="0.3", lw=2)
        ax.plot(path[:, 0], path[:, 1], path[:, 2], "--", color="tab:green", lw=1, label="path of M")
        self.housings = [ax.plot([], [], [], color="tab:blue", lw=5)[0] for _ in range(3)]
        self.rods = [ax.plot([], [], [], color="tab:orange", lw=2.5)[0] for _ in range(3)]
        self.gripper = ax.plot([], [], [], color="k", lw=3)[0]
        self.node = ax.plot([], [], [], "o", color="tab:red", ms=6, label="M")[0]
        self.tip = ax.plot([], [], [], "s", color="tab:purple", ms=4, label="E")[0]
        ax.set_xlim(-0.4, 0.4)
        ax.set_ylim(-0.3, 0.5)
        ax.set_zlim(1.3, -0.05)           # z points down
        ax.set_xlabel("x, m")
        ax.set_ylabel("y, m")
        ax.set_zlabel("z, m (down)")
        ax.view_init(elev=15, azim=-60)
        ax.legend(loc="upper right", fontsize=7)
        self.title = ax.set_title("")

    def draw(self, robot, q, t: float) -> np.ndarray:
        """Draw the state ``q`` of ``robot`` at time ``t`` (s) and return the frame.

        Args:
            robot: The plant's :class:`tripod.Tripod` (``point_M``, ``point_E``), or ``None``.
            q: Its configuration; ``None`` or a non-finite ``q`` keeps the previous pose.
            t: Time shown in the title, s.

        Returns:
            The frame, (height, width, 3) uint8.
        """
        p = self.params
        if robot is not None and q is not None and np.isfinite(q).all():
            M = robot.point_M(q)
            E = robot.point_E(q)
            for i, b in enumerate(np.array(p.base_points)):
                u = M - b
                u = u / max(np.linalg.norm(u), 1e-9)
                h = b + p.l0 * u
                self.housings[i].set_data_3d([b[0], h[0]], [b[1], h[1]], [b[2], h[2]])
                r0 = M - p.l0 * u
                self.rods[i].set_data_3d([r0[0], M[0]], [r0[1], M[1]], [r0[2], M[2]])
            self.gripper.set_data_3d([M[0], E[0]], [M[1], E[1]], [M[2], E[2]])
            self.node.set_data_3d([M[0]], [M[1]], [M[2]])
            self.tip.set_data_3d([E[0]], [E[1]], [E[2]])
        self.title.set_text(f"t = {t:.2f} s")
        self.fig.canvas.draw()
        if self.plt is not None:
            self.plt.pause(1e-3)
        buf = np.asarray(self.fig.canvas.buffer_rgba())
        frame = np.ascontiguousarray(buf[:, :, :3])
        if frame.shape[:2] != (self.height, self.width):   # HiDPI backends: crop/pad to size
            out = np.full((self.height, self.width, 3), 255, np.uint8)
            h, w = min(self.height, frame.shape[0]), min(self.width, frame.shape[1])
            out[:h, :w] = frame[:h, :w]
            frame = out
        return frame

    def close(self) -> None:
        """Close the window of the human mode (nothing to do off-screen)."""
        if self.plt is not None:
            self.plt.close(self.fig)
