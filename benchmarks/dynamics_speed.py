"""Microseconds per call of the tripod's forward and inverse dynamics against raw Pinocchio.

For each variant it times, side by side in one run and on the same model and states:

* ``Tripod.forward_dynamics`` and ``Tripod.inverse_dynamics`` (the public API, input checks on);
* ``pin.rnea`` and ``pin.constraintDynamics`` (the three loops as CONTACT_3D) -- the raw calls;
* ``pin.forwardDynamics`` with a given J and gamma (the KKT call the API makes, without the
  assembly of J and gamma in Python);
* for ``full``, :class:`tripod.model.polar.PolarForwardDynamics` (the simulator's route: the same
  mechanism on a polar node tree, f10 by construction, ``pin.constraintDynamics``).

It prints the ratios API / raw. The target of issue 2 is < 3x the raw calls; the inverse dynamics
of a closed chain needs the constraint Jacobian and a linear solve on top of ``rnea``, so its
ratio to ``rnea`` alone is reported as measured. The machine's other load moves the microseconds
but not much the ratios, which are measured side by side. Run::

    python benchmarks/dynamics_speed.py [--repeat N]
"""

from __future__ import annotations

import argparse
import statistics
import timeit

import numpy as np
import pinocchio as pin

import tripod

STATES = [
    ([0.0347, 0.0696, 0.868], [0.05, -0.02, 0.03], [0.3, 0.1, -0.2]),
    ([0.15, 0.07, 0.95], [0.1, 0.0, 0.06], [-0.2, 0.0, 0.1]),
    ([0.25, 0.0696, 1.01], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]),
]


def per_call_us(fn, number: int, repeat: int) -> float:
    """Median over ``repeat`` runs of the time per call, microseconds."""
    runs = timeit.repeat(fn, number=number, repeat=repeat)
    return statistics.median(runs) / number * 1e6


def bench_variant(variant: str, number: int, repeat: int) -> dict[str, float]:
    robot = tripod.Tripod(variant)
    model = robot.model
    raw = model.createData()
    cdata = model.createData()
    dyn = robot.dynamics
    pin.initConstraintDynamics(model, cdata, dyn._cms, dyn._cds)
    prox = pin.ProximalSettings(1e-12, 1e-12, 10)
    states = []
    for p, dp, ddp in STATES:
        q, v, a = robot.state_from_point(p, dp, ddp)
        res = robot.inverse_dynamics(q, v, a)
        J, gamma = dyn.jacobian_drift(q, v)
        tau = dyn.S.T @ np.concatenate([res.F, res.servo_torques if res.servo_torques
                                        is not None else []]) - dyn.friction * v
        states.append((q, v, a, res, J, gamma, tau))

    def loop(fn):
        return lambda: [fn(*s) for s in states]

    n = len(states)
    out = {
        "inverse_dynamics": per_call_us(loop(lambda q, v, a, *_: robot.inverse_dynamics(q, v, a)),
                                        number, repeat) / n,
        "forward_dynamics": per_call_us(loop(lambda q, v, a, r, *_: robot.forward_dynamics(
            q, v, r.F, r.servo_torques)), number, repeat) / n,
        "pin.rnea": per_call_us(loop(lambda q, v, a, *_: pin.rnea(model, raw, q, v, a)),
                                number, repeat) / n,
        "pin.constraintDynamics": per_call_us(loop(lambda q, v, a, r, J, g, tau: pin.constraintDynamics(
            model, cdata, q, v, tau, dyn._cms, dyn._cds, prox)), number, repeat) / n,
        "pin.forwardDynamics(J, gamma)": per_call_us(loop(lambda q, v, a, r, J, g, tau: pin.forwardDynamics(
            model, raw, q, v, tau, J, g, 0.0)), number, repeat) / n,
    }
    if variant == "full":
        polar = robot.polar_dynamics

        def polar_call(q, v, a, r, *_):
            return polar.forward(q, v, np.concatenate([r.F, r.servo_torques]))

        out["PolarForwardDynamics.forward"] = per_call_us(loop(polar_call), number, repeat) / n
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--number", type=int, default=2000, help="calls per timing run")
    ap.add_argument("--repeat", type=int, default=5, help="timing runs (the median is kept)")
    args = ap.parse_args(argv)
    print(f"tripod {tripod.__version__}, pinocchio {pin.__version__}; median of {args.repeat} "
          f"runs of {args.number} x {len(STATES)} calls\n")
    print("| variant | call | us/call | ratio to pin.rnea | ratio to pin.constraintDynamics |")
    print("|---|---|---:|---:|---:|")
    for variant in ("reduced", "full"):
        r = bench_variant(variant, args.number, args.repeat)
        for name, us in r.items():
            print(f"| {variant} | {name} | {us:.2f} | {us / r['pin.rnea']:.2f} | "
                  f"{us / r['pin.constraintDynamics']:.2f} |")
        print(f"| {variant} | **forward / constraintDynamics** | | | "
              f"**{r['forward_dynamics'] / r['pin.constraintDynamics']:.2f}** |")
        if "PolarForwardDynamics.forward" in r:
            print(f"| {variant} | **polar forward / constraintDynamics** | | | "
                  f"**{r['PolarForwardDynamics.forward'] / r['pin.constraintDynamics']:.2f}** |")
    print("\nTripod.forward_dynamics calls pin.constraintDynamics (reduced: on the model itself; full: "
          "on the polar node tree, where f10 holds by construction) and adds the multipliers and "
          "J^T lambda from one rnea; its KKT route with every row (pin.forwardDynamics) is the "
          "'pin.forwardDynamics(J, gamma)' line plus the Python assembly of J and gamma. "
          "Inverse dynamics needs J, its drift (consistency check) and a linear solve on top of "
          "rnea.")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
