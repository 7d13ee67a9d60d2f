"""The ``tripod`` command line.

Subcommands::

    tripod forces  --model {full,reduced} --tau SECONDS --samples N [--json]
                   [--route {pinocchio,paper,paper-printed}]
    tripod figures --out DIR
    tripod params  [--markdown]
    tripod control --out DIR [--controllers NAME ...]
    tripod optimize-time --model {full,reduced} --margin M [--samples N] [--json]
                   [--motion NAME] [--route {reachability,transcription}] [--grid N]
                   [--window SECONDS] [--lift METRES]
                   [--report {motions,convergence,closed-loop}] [--margins M ...]
                   [--grids N ...] [--controllers NAME ...]
    tripod export-mjcf --out FILE [--payload-mass KG] [--friction-scale X]
                   [--solref TIMECONST DAMPRATIO] [--solimp DMIN DMAX WIDTH]
                   [--timestep SECONDS] [--integrator NAME] [--servos {position,motor}]
    tripod view    [--point X Y Z | --lengths L1 L2 L3] [--gripper PSI ALPHA BETA]
                   [--host HOST] [--port PORT] [--once]

``tripod forces`` samples the packaging move of ``docs/conventions.md`` section 4 (the paper's
example: a parabola of M in the plane y = y0, gripper orientation fixed) at N equally spaced times from 0 to
tau inclusive and prints the leg lengths l_i, the rod speeds dl_i/dt, the actuator forces F_i
and, for the ``full`` model, the gripper servo torques (psi, alpha, beta). The table is in mm,
mm/s, N and N m; ``--json`` prints one JSON object in SI units (s, m, m/s, N, N m). When a rod
speed or force exceeds the LA36 ratings (``Parameters.v_max``, ``Parameters.F_max``) a
:class:`tripod.exceptions.ActuatorLimitWarning` is printed on stderr; the exit code stays 0.

``--route pinocchio`` (the default) uses the Pinocchio model (:class:`tripod.Tripod`); ``paper``
and ``paper-printed`` use the paper's formulas, as corrected and as printed
(:func:`tripod.paper.routes.forces_along_move`).

``tripod control`` runs the controllers of ``tripod.benchmarking.CONTROLLERS`` on the packaging
move (nominal full plant, 1 kHz; ``tripod.sim``) and writes, for each, the tracking error
of E, the rod forces and the voltages against time as a PNG in DIR, plus a comparison of the
errors; it prints the benchmark row of each (``docs/tracking.md``).

``tripod optimize-time`` runs a motion's geometric path (the packaging move by default) as fast as
the rod-speed, force and voltage limits times ``--margin`` allow (:func:`tripod.trajectories.
optimize_time`, ``docs/time_optimal.md``) and prints the durations (the optimum of the grid, the
smoothed move, the smallest duration of the paper's law (7) within the same limits) and N samples
of the move (s, s', l, dl/dt, F, u); ``--json`` prints one JSON object in SI units with the keys
``duration_s``, ``paper_law_min_tau_s``, ``margin``, ``model`` and the samples ``t``, ``s``,
``sdot``, ``l``, ``ldot``, ``F``, ``u``. ``--report`` prints a study instead, as a Markdown table
(``--json``: its rows): ``motions`` (every motion of ``tripod.benchmarking.motions()``),
``convergence`` (both routes on refined grids) or ``closed-loop`` (the move tracked on the full
plant by ``--controllers`` at ``--margins``, 1 ms control, and the largest margin at which the
nominal RMS error of E stays under 0.05 mm).

``tripod export-mjcf`` writes the full mechanism as MuJoCo's MJCF (:func:`tripod.model.mjcf.
mjcf_text`, ``docs/mujoco.md``): the polar node tree with the same inertias and joint ranges as
the Pinocchio model, the three leg-to-node closures as ``connect`` equalities, the rods' LA36
characteristic F = r u - s dl/dt as ``general`` actuators with an affine bias (``ctrlrange``
+-u_max), the rod friction as joint damping and the servos as position actuators (their loop's
linear range) or plain motors. ``--payload-mass`` and ``--friction-scale`` give the plant's true
parameters as the benchmark's conditions do (:func:`tripod.sim.plant_parameters`; the servos stay
tuned to the nominal robot, as in the plant). It prints the path written.

``tripod view`` (work in progress, ``VIEWER_WIP.md``) serves the full tripod at one pose on
Pinocchio's ``ViserVisualizer`` (the optional package ``viser``), prints the URL and runs until
Ctrl-C (``--once``: exits after building the scene).

Exit codes: 0 success (warnings included), 1 a model error (for example a point outside the
workspace, or a missing optional module), 2 bad arguments (for ``optimize-time`` also a margin
outside (0, 1] or NaN, for ``export-mjcf`` a payload, friction scale, solref, solimp or timestep
outside its range, refused by the library with a named error).

Also runnable as ``python -m tripod`` or ``python -m tripod.cli``.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from importlib.metadata import version

from tripod.cli import control, figures, forces, mjcf, optimize_time, params, view
from tripod.cli._args import MAX_SAMPLES, MODELS  # noqa: F401
from tripod.cli.forces import SERVO_NAMES, compute_forces, limit_violations  # noqa: F401
from tripod.cli.mjcf import export_mjcf_text
from tripod.cli.optimize_time import compute_time_optimal
from tripod.cli.params import parameter_table
from tripod.cli.time_reports import (  # noqa: F401
    CLOSED_LOOP_CONTROLLERS,
    CLOSED_LOOP_MARGINS,
    CONVERGENCE_GRIDS,
    MARGIN_RESOLUTION,
    REPORTS,
    RMS_REQUIREMENT_MM,
    _closed_loop,
    closed_loop_rows,
    convergence_rows,
    largest_margin,
    motion_rows,
)
from tripod.exceptions import NonFiniteInputError, ParameterError, TripodError

# The subcommands look forces_along_move, make_figures, make_time_optimal_figures and _closed_loop
# up here, on the package, at call time: replacing one of them on tripod.cli (as the tests do)
# replaces it for the commands too.
from tripod.paper.routes import forces_along_move  # noqa: F401
from tripod.viz.figures import make_figures, make_time_optimal_figures  # noqa: F401

__all__ = ["main", "build_parser", "compute_forces", "limit_violations", "parameter_table",
           "compute_time_optimal", "motion_rows", "convergence_rows", "closed_loop_rows",
           "largest_margin", "RMS_REQUIREMENT_MM", "export_mjcf_text"]


def _version() -> str:
    try:
        return version("tripod")
    except Exception:  # not installed (run from a checkout)
        return "unknown"


def build_parser() -> argparse.ArgumentParser:
    """The argparse parser of the ``tripod`` command."""
    parser = argparse.ArgumentParser(
        prog="tripod",
        description="Dynamics and control of the tripod parallel-serial manipulator.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for module in (forces, figures, params, control, optimize_time, mjcf, view):
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``tripod`` with ``argv`` (default: ``sys.argv[1:]``) and return the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (ParameterError, NonFiniteInputError) as exc:
        # a bad argument the library refused: exit 2 for subcommands that set bad_input_exit
        print(f"tripod {args.command}: error: {type(exc).__name__}: {exc}", file=sys.stderr)
        return getattr(args, "bad_input_exit", 1)
    except (TripodError, ImportError) as exc:
        print(f"tripod {args.command}: error: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1
    except BrokenPipeError:  # e.g. `tripod forces | head`
        sys.stderr.close()
        return 0
