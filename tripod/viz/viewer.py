"""Browser viewer of the mechanism on Pinocchio's ``ViserVisualizer`` (``tripod view``).

:class:`TripodViewer` serves a 3-D scene of the full tripod on a local port (``viser``): one
opaque mechanism and, on request, more copies of it ("ghosts", translucent) in the same scene,
each placed from a model configuration q. :mod:`tripod.viz.replay` drives it from simulation
logs (time slider, play/pause, paths, live numbers) and exports a self-contained HTML page.

The geometry is the URDF's own (``<visual>`` elements of :func:`tripod.model.urdf_gen.
generate_urdf`), built on the same Pinocchio model as :class:`tripod.Tripod`, so what is drawn is
what is simulated. The model's z axis points down (gravity +z); the scene's up direction is set
to -z so the base is drawn on top. Lengths are metres.

``viser`` (and its ``trimesh``) are optional (``pip install -e '.[viz]'``): imported on first
use, with a clear error.
"""

from __future__ import annotations

import contextlib
import io

import numpy as np

__all__ = ["default_point", "TripodViewer", "CAMERA_POSITION", "CAMERA_LOOK_AT"]

#: Initial camera of every new client and of exported pages, m (world frame, z down): a little
#: above the base, off the legs' planes; the whole tripod fills ~45 % of a 900x700 picture
#: (chosen among five in headless Chromium, tests/viz/test_browser.py).
CAMERA_POSITION = (1.2, 0.9, -0.2)
#: The point the initial camera looks at, m (the middle of the mechanism).
CAMERA_LOOK_AT = (0.0, 0.0, 0.55)


def default_point(robot) -> np.ndarray:
    """Point M (3,), m, with all three legs at mid-stroke (a pose inside the workspace)."""
    p = robot.params
    return robot.forward_kinematics(np.full(3, p.l0 + p.stroke / 2))


def _import_viser():
    try:
        import viser  # noqa: PLC0415 -- optional dependency, imported on use
        from pinocchio.visualize import ViserVisualizer  # noqa: PLC0415 -- needs viser
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError(
            "the browser viewer needs the optional package 'viser' "
            "(pip install -e '.[viz]', or pip install viser)"
        ) from exc
    return viser, ViserVisualizer


class TripodViewer:
    """The full tripod in a ``viser`` scene, served on ``http://HOST:PORT``.

    Args:
        robot: A ``Tripod("full")``; a new one when ``None``.
        host: Interface to serve on (default: local only).
        port: TCP port, 0..65535; 0 lets viser pick a free one (``url`` then holds the real
            port).
        label: Title of the side panel.

    Attributes:
        robot, server (the ``viser.ViserServer``), viz (the ``ViserVisualizer`` of the opaque
        mechanism), ghosts (those added by :meth:`add_ghost`), url.

    Raises:
        ParameterError: ``port`` outside 0..65535, or a robot that is not the full model.
    """

    def __init__(self, robot=None, *, host: str = "127.0.0.1", port: int = 8080,
                 label: str = "tripod"):
        import pinocchio as pin  # noqa: PLC0415 -- keeps `import tripod.viz` light

        from tripod.exceptions import ParameterError  # noqa: PLC0415
        from tripod.model.robot import Tripod  # noqa: PLC0415 -- avoid import cycle at load
        from tripod.model.urdf_gen import generate_urdf  # noqa: PLC0415

        if not (isinstance(port, int) and 0 <= port <= 65535):
            raise ParameterError(f"port must be an integer in 0..65535 (0: any free port), "
                                 f"got {port!r}")
        viser, self._Visualizer = _import_viser()
        self.robot = robot if robot is not None else Tripod("full")
        if self.robot.variant != "full":
            raise ParameterError("the viewer draws the full model (Tripod('full')), got "
                                 f"variant {self.robot.variant!r}")
        text = generate_urdf(self.robot.params)
        self._model = self.robot.model
        self._visual = pin.buildGeomFromUrdfString(self._model, text, pin.VISUAL)
        # ViserVisualizer.loadViewerModel updates the collision placements even when they are
        # hidden, so a collision model is required (the URDF's <collision> primitives).
        self._collision = pin.buildGeomFromUrdfString(self._model, text, pin.COLLISION)
        # Pinocchio 4.1's initViewer passes `server_port=`, which viser 1.x renamed `port`: build
        # the server here and hand it over.
        with contextlib.redirect_stdout(io.StringIO()):  # viser prints a banner even when
            # verbose=False; the caller prints the URL (self.url)
            self.server = viser.ViserServer(host=host, port=port, label=label, verbose=False)
        self.server.scene.set_up_direction("-z")
        self.server.initial_camera.position = CAMERA_POSITION
        self.server.initial_camera.look_at = CAMERA_LOOK_AT
        self.viz = self._new_visualizer("tripod", None)
        self.ghosts: list = []
        self.url = f"http://{host}:{self.server.get_port()}"

    def _new_visualizer(self, root: str, color):
        viz = self._Visualizer(self._model, self._collision.copy(), self._visual.copy())
        viz.initViewer(viewer=self.server, loadModel=False)
        viz.loadViewerModel(rootNodeName=root, visual_color=color)
        return viz

    def add_ghost(self, color=(0.85, 0.35, 0.1, 0.35)) -> int:
        """Add a translucent copy of the mechanism (RGBA in 0..1; alpha < 1); its index for
        :meth:`display`'s ``which`` (1 for the first ghost).

        Raises:
            ParameterError: ``color`` not four numbers in [0, 1].
        """
        from tripod.exceptions import ParameterError  # noqa: PLC0415

        c = np.asarray(color, dtype=float)
        if c.shape != (4,) or not np.all((c >= 0) & (c <= 1)):
            raise ParameterError(f"color must be RGBA, four numbers in [0, 1], got {color!r}")
        self.ghosts.append(self._new_visualizer(f"ghost{len(self.ghosts) + 1}",
                                                [float(x) for x in c]))
        return len(self.ghosts)

    def show_point(self, p_M, gripper=None) -> np.ndarray:
        """Place the mechanism with M at ``p_M`` (m) by the closed-form inverse kinematics; q."""
        q = self.robot.inverse_kinematics(np.asarray(p_M, dtype=float), gripper)
        self.display(q)
        return q

    def display(self, q, which: int = 0) -> None:
        """Place every body of mechanism ``which`` (0: the opaque one, k: ghost k) at the model
        configuration ``q`` (nq,)."""
        viz = self.viz if which == 0 else self.ghosts[which - 1]
        viz.display(np.asarray(q, dtype=float))

    def close(self) -> None:
        """Stop the server (frees the port)."""
        with contextlib.redirect_stdout(io.StringIO()):  # viser's "Server stopped" line
            self.server.stop()
