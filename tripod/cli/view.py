"""``tripod view``: the mechanism in the browser, on viser (:mod:`tripod.cli`).

``tripod view`` serves the full tripod at one pose; ``tripod view --log RUN.npz [MORE.npz ...]``
replays simulation logs (:mod:`tripod.viz.replay`: time slider, play/pause, speed, paths, live
numbers and plots; every log after the first is a translucent ghost); ``--export-html OUT.html``
writes the replay as a self-contained page instead of serving it. The URL is printed; Ctrl-C
stops the server with exit status 0.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from tripod.cli._args import _real_arg
from tripod.exceptions import ParameterError


def _port_arg(text: str) -> int:
    try:
        port = int(text)
    except ValueError:
        port = -1
    if not 0 <= port <= 65535:
        raise argparse.ArgumentTypeError(f"--port must be an integer in 0..65535 (0: any free "
                                         f"port), got {text!r}")
    return port


def _serve(replay=None) -> int:
    """Block until Ctrl-C (playing the replay, if any); exit status 0."""
    try:
        print("Ctrl-C to stop", flush=True)
        if replay is not None:
            replay.run()
        while True:
            time.sleep(0.5)
    except KeyboardInterrupt:
        print("tripod view: stopped", file=sys.stderr)
        return 0


def _cmd_view_log(args: argparse.Namespace) -> int:
    from tripod.viz.replay import LogReplay  # noqa: PLC0415 -- imports viser

    missing = [str(f) for f in args.log if not f.is_file()]
    if missing:
        raise ParameterError(f"--log: no such file {missing}")
    port = 0 if args.export_html is not None else args.port  # no one connects: any port
    replay = LogReplay(args.log, labels=args.labels, host=args.host, port=port,
                       speed=args.speed, error_scale=args.error_scale)
    try:
        if args.export_html is not None:
            path = replay.export_html(args.export_html, speed=args.speed)
            print(f"tripod view: wrote {path} ({path.stat().st_size / 1e6:.1f} MB; opens "
                  f"without Python)", flush=True)
            return 0
        print(f"tripod view: {len(replay.logs)} log(s), {replay.duration:.3f} s, at "
              f"{replay.viewer.url}", flush=True)
        if args.once:
            return 0
        if args.play:
            replay.toggle()
        return _serve(replay)
    finally:
        replay.close()


def _cmd_view(args: argparse.Namespace) -> int:
    if args.log:
        return _cmd_view_log(args)
    if args.export_html is not None or args.labels is not None:
        raise ParameterError("--export-html and --labels need --log")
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
        return _serve()
    finally:
        viewer.close()


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``view`` subcommand to ``sub`` (the subparsers of :func:`tripod.cli.build_parser`)."""
    p = sub.add_parser(
        "view", help="the mechanism or a simulation log in the browser (viser)",
        description="Serve a 3-D view of the full tripod on a local port and print its URL: at a "
        "pose, or replaying simulation logs (--log; written by SimulationLog.save, "
        "benchmarks/tracking.py --save-logs, agents.evaluate --save-logs) with a time slider, "
        "play/pause and speed. Ctrl-C stops it. Needs the optional package viser "
        "(pip install -e '.[viz]').")
    pose = p.add_mutually_exclusive_group()
    pose.add_argument("--point", type=_real_arg, nargs=3, metavar=("X", "Y", "Z"),
                      help="point M, m (z down from the base; default: all legs at mid-stroke)")
    pose.add_argument("--lengths", type=_real_arg, nargs=3, metavar=("L1", "L2", "L3"),
                      help="the three leg lengths, m")
    pose.add_argument("--log", type=Path, nargs="+", metavar="LOG.npz",
                      help="replay these simulation logs (the first opaque, the others as "
                      "ghosts)")
    p.add_argument("--gripper", type=_real_arg, nargs=3, metavar=("PSI", "ALPHA", "BETA"),
                   help="gripper joint angles, rad (default: gripper at the world orientation)")
    p.add_argument("--labels", nargs="+", default=None, help="a name per log (default: file "
                   "names)")
    p.add_argument("--speed", type=_real_arg, default=1.0,
                   help="playback speed factor, 0.05..4 (default: %(default)s = real time)")
    p.add_argument("--error-scale", type=_real_arg, default=1.0,
                   help="draw the travelled paths with the tracking error magnified by this "
                   "factor, 1..1e4 (default: %(default)s)")
    p.add_argument("--play", action="store_true", help="start playing at once")
    p.add_argument("--export-html", type=Path, default=None, metavar="OUT.html",
                   help="write the replay as a self-contained HTML page and exit")
    p.add_argument("--host", default="127.0.0.1", help="interface (default: %(default)s)")
    p.add_argument("--port", type=_port_arg, default=8080,
                   help="TCP port, 0..65535; 0 picks a free one (default: %(default)s)")
    p.add_argument("--once", action="store_true",
                   help="build the scene, print the URL and exit (smoke test)")
    # a ParameterError (bad --speed, --error-scale, --log) exits 2 (bad_input_exit, main)
    p.set_defaults(func=_cmd_view, bad_input_exit=2)
