"""Browser viewer of the mechanism on Pinocchio's ``ViserVisualizer`` (``tripod view``).

Work in progress (issue 12, item 2; see ``VIEWER_WIP.md``): this module opens the full tripod at
one pose. Log replay, the time slider, ghosts and HTML export are not written yet.

The geometry is the URDF's own (``<visual>`` elements of :func:`tripod.model.urdf_gen.
generate_urdf`), built on the same Pinocchio model as :class:`tripod.Tripod`, so what is drawn is
what is simulated. The model's z axis points down (gravity +z); the scene's up direction is set
to -z so the base is drawn on top.

``viser`` (and its ``trimesh``) are optional: imported on first use, with a clear error.
"""

from __future__ import annotations

import numpy as np

__all__ = ["default_point", "TripodViewer"]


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
            "the browser viewer needs the optional package 'viser' (pip install viser)"
        ) from exc
    return viser, ViserVisualizer


class TripodViewer:
    """The full tripod in a ``viser`` scene, served on ``http://HOST:PORT``.

    Args:
        robot: A ``Tripod("full")``; a new one when ``None``.
        host: Interface to serve on (default: local only).
        port: TCP port; 0 lets viser pick a free one (``url`` then holds the real port).

    Attributes:
        robot, server (the ``viser.ViserServer``), viz (the ``ViserVisualizer``), url.
    """

    def __init__(self, robot=None, *, host: str = "127.0.0.1", port: int = 8080):
        import pinocchio as pin  # noqa: PLC0415 -- keeps `import tripod.viz` light

        from tripod.model.robot import Tripod  # noqa: PLC0415 -- avoid import cycle at load
        from tripod.model.urdf_gen import generate_urdf  # noqa: PLC0415

        viser, ViserVisualizer = _import_viser()
        self.robot = robot if robot is not None else Tripod("full")
        if self.robot.variant != "full":
            raise ValueError("the viewer draws the full model (Tripod('full'))")
        text = generate_urdf(self.robot.params)
        model = self.robot.model
        visual = pin.buildGeomFromUrdfString(model, text, pin.VISUAL)
        # ViserVisualizer.loadViewerModel updates the collision placements even when they are
        # hidden, so a collision model is required (the URDF's <collision> primitives).
        collision = pin.buildGeomFromUrdfString(model, text, pin.COLLISION)
        # Pinocchio 4.1's initViewer passes `server_port=`, which viser 1.x renamed `port`: build
        # the server here and hand it over.
        self.server = viser.ViserServer(host=host, port=int(port), verbose=False)
        self.server.scene.set_up_direction("-z")
        self.viz = ViserVisualizer(model, collision, visual)
        self.viz.initViewer(viewer=self.server)
        self.viz.loadViewerModel(rootNodeName="tripod")
        self.url = f"http://{host}:{self.server.get_port()}"

    def show_point(self, p_M, gripper=None) -> np.ndarray:
        """Place the mechanism with M at ``p_M`` (m) by the closed-form inverse kinematics; q."""
        q = self.robot.inverse_kinematics(np.asarray(p_M, dtype=float), gripper)
        self.display(q)
        return q

    def display(self, q) -> None:
        """Place every body at the model configuration ``q`` (nq,)."""
        self.viz.display(np.asarray(q, dtype=float))

    def close(self) -> None:
        """Stop the server (frees the port)."""
        self.server.stop()


def free_port(host: str = "127.0.0.1") -> int:
    """A TCP port that is free on ``host`` now (for tests)."""
    import socket  # noqa: PLC0415

    with socket.socket() as s:
        s.bind((host, 0))
        return int(s.getsockname()[1])
