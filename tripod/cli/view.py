"""``tripod view``: the mechanism in the browser, on viser (:mod:`tripod.cli`; work in progress,
see ``VIEWER_WIP.md``: the pose only, no ``--log`` replay yet)."""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from tripod.cli._args import _real_arg


def _cmd_view(args: argparse.Namespace) -> int:
    from tripod.model.robot import Tripod  # noqa: PLC0415 -- only this command needs it
    from tripod.viz.viewer import TripodViewer, default_point  # noqa: PLC0415 -- imports viser

    robot = Tripod("full")
    if args.lengths is not None:
        p_M = robot.forward_kinematics(np.array(args.lengths))
    elif args.point is not None:
        p_M = np.array(args.point)
    else:
        p_M = default_point(robot)
    gripper = None if args.gripper is None else np.array(args.gripper)
    viewer = TripodViewer(robot, host=args.host, port=args.port)
    try:
        viewer.show_point(p_M, gripper)  # TripodError (outside the workspace): exit 1 in main
        print(f"tripod view: M = {np.round(p_M, 4).tolist()} m at {viewer.url}", flush=True)
        if args.once:
            return 0
        print("Ctrl-C to stop", flush=True)
        while True:
            time.sleep(0.5)
    except KeyboardInterrupt:
        print("tripod view: stopped", file=sys.stderr)
        return 0
    finally:
        viewer.close()


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``view`` subcommand to ``sub`` (the subparsers of :func:`tripod.cli.build_parser`)."""
    p = sub.add_parser(
        "view", help="the mechanism in the browser (viser)",
        description="Serve a 3-D view of the full tripod at a pose on a local port and print its "
        "URL; Ctrl-C stops it. Needs the optional package viser.")
    pose = p.add_mutually_exclusive_group()
    pose.add_argument("--point", type=_real_arg, nargs=3, metavar=("X", "Y", "Z"),
                      help="point M, m (z down from the base; default: all legs at mid-stroke)")
    pose.add_argument("--lengths", type=_real_arg, nargs=3, metavar=("L1", "L2", "L3"),
                      help="the three leg lengths, m")
    p.add_argument("--gripper", type=_real_arg, nargs=3, metavar=("PSI", "ALPHA", "BETA"),
                   help="gripper joint angles, rad (default: gripper at the world orientation)")
    p.add_argument("--host", default="127.0.0.1", help="interface (default: %(default)s)")
    p.add_argument("--port", type=int, default=8080, help="TCP port (default: %(default)s)")
    p.add_argument("--once", action="store_true",
                   help="build the scene, print the URL and exit (smoke test)")
    p.set_defaults(func=_cmd_view)
