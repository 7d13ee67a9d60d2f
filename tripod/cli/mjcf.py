"""``tripod export-mjcf``: the full mechanism as MuJoCo's MJCF (:mod:`tripod.cli`)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from tripod.cli._args import _real_arg
from tripod.model.mjcf import INTEGRATORS as MJCF_INTEGRATORS
from tripod.model.mjcf import SERVO_MODES, mjcf_text
from tripod.model.robot import Tripod
from tripod.model.servo import ServoModel
from tripod.sim import plant_parameters


def export_mjcf_text(payload_mass: float | None = None, friction_scale: float = 1.0, *,
                     solref=None, solimp=None, timestep: float = 1e-3,
                     integrator: str = "RK4", servos: str = "position") -> str:
    """The MJCF written by ``tripod export-mjcf``: the nominal full tripod with the plant's true
    payload and rod friction (:func:`tripod.sim.plant_parameters`), the servos tuned to the
    nominal robot (as :class:`tripod.sim.Plant` does).

    Raises:
        ParameterError: a payload, friction scale, solref, solimp, timestep, integrator or
            servo mode outside its range (named).
    """
    nominal = Tripod("full")
    params = plant_parameters(nominal.params, payload_mass=payload_mass,
                              friction_scale=friction_scale)
    return mjcf_text(params, timestep=timestep, integrator=integrator, solref=solref,
                     solimp=solimp, servos=servos, servo=ServoModel.for_robot(nominal))


def _cmd_export_mjcf(args: argparse.Namespace) -> int:
    # a ParameterError or NonFiniteInputError exits 2 (bad_input_exit, tripod.cli.main)
    text = export_mjcf_text(args.payload_mass, args.friction_scale, solref=args.solref,
                            solimp=args.solimp, timestep=args.timestep,
                            integrator=args.integrator, servos=args.servos)
    out = Path(args.out)
    if out.is_dir():
        print(f"tripod export-mjcf: error: --out {str(out)!r} is a directory, expected a file "
              "path such as tripod.xml", file=sys.stderr)
        return 2
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    print(out)
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``export-mjcf`` subcommand to ``sub`` (the subparsers of :func:`tripod.cli.build_parser`)."""
    p = sub.add_parser(
        "export-mjcf", help="the mechanism as MuJoCo's MJCF",
        description="Write the full tripod as MJCF (docs/mujoco.md): the polar node tree with the "
        "model's inertias and joint ranges, the leg-to-node closures as connect equalities, the "
        "LA36 rods as general actuators F = r u - s dl/dt with ctrlrange +-u_max, the rod "
        "friction as joint damping, the servos as position actuators or motors.")
    p.add_argument("--out", required=True, metavar="FILE", help="the MJCF file to write")
    p.add_argument("--payload-mass", type=_real_arg, default=None, metavar="KG",
                   help="true payload m_w, kg, >= 0 (its inertia scales with it; default: the "
                   "nominal 2 kg)")
    p.add_argument("--friction-scale", type=_real_arg, default=1.0, metavar="X",
                   help="factor on the rods' viscous friction xi, >= 0 (default: %(default)s)")
    p.add_argument("--solref", type=_real_arg, nargs=2, default=None,
                   metavar=("TIMECONST", "DAMPRATIO"),
                   help="the closures' softness: time constant (s, >= 2 timesteps) and damping "
                   "ratio, e.g. 0.002 1 (default: MuJoCo's 0.02 1)")
    p.add_argument("--solimp", type=_real_arg, nargs=3, default=None,
                   metavar=("DMIN", "DMAX", "WIDTH"),
                   help="the closures' impedance (default: MuJoCo's)")
    p.add_argument("--timestep", type=_real_arg, default=1e-3, metavar="SECONDS",
                   help="MuJoCo's step, s, in (0, 0.1] (default: %(default)s)")
    p.add_argument("--integrator", choices=MJCF_INTEGRATORS, default="RK4",
                   help="MuJoCo's integrator (default: %(default)s, as the plant)")
    p.add_argument("--servos", choices=SERVO_MODES, default="position",
                   help="position: the servo loop's linear range as a position actuator, the "
                   "control the target angle; motor: torque = control (default: %(default)s)")
    p.set_defaults(func=_cmd_export_mjcf, bad_input_exit=2)
