"""The errata evidence as Markdown (the numbers of ``docs/errata.md``) and the command
``python -m tripod.paper --report`` that prints it.
"""

from __future__ import annotations

import argparse
from typing import Any

from tripod.paper.checks import evidence
from tripod.parameters import Parameters

__all__ = ["report", "main"]


def report(params: Parameters | None = None, *, ev: dict[str, Any] | None = None,
           **kwargs: Any) -> str:
    """The errata evidence as Markdown tables (the numbers of ``docs/errata.md``).

    Args:
        params: Parameter set (v1 when ``None``).
        ev: A result of :func:`tripod.paper.checks.evidence` to format instead of computing one.
        **kwargs: Passed to :func:`tripod.paper.checks.evidence`.
    """
    if ev is None:
        ev = evidence(params, **kwargs)

    def f(x):
        return "–" if x is None else f"{x:.3g}"

    lines = ["| eq. | quantity | printed, move | printed, random | corrected | unit | test |",
             "|---|---|---|---|---|---|---|"]
    for r in ev["rows"]:
        quantity = r["quantity"].replace("|", "\\|")
        lines.append(f"| {r['eq']} | {quantity} | {f(r['printed_move'])} | "
                     f"{f(r['printed_random'])} | {f(r['corrected'])} | {r['unit']} | "
                     f"`{r['test'].split('::')[1]}` |")
    pf = ev["phi_finite"]
    vc = ev["voltage_checks"]
    mv = ev["move"]
    cs = ev["cramer"]
    lines += [
        "",
        f"Programmed phi_1, phi_2: finite values printed {pf['printed']} / {pf['total']}, "
        f"corrected {pf['corrected']} / {pf['total']}.",
        f"(21) with the project's r, s: stall (F_max, l' = 0) {vc['stall (V)']:.4g} V, no load "
        f"(F = 0, l' = v_max) {vc['no-load (V)']:.4g} V.",
        f"(15) along the move: cond(A) in [{mv['cond'].min():.4g}, {mv['cond'].max():.4g}], "
        f"D in [{mv['det'].min():.4g}, {mv['det'].max():.4g}]; largest normwise relative error "
        f"against the exact solution: Cramer {mv['cramer'].max():.2g}, LU {mv['lu'].max():.2g}.",
        "",
        "(15) towards the singularity z_M -> 0 at x = 0.05 m, y = y0:",
        "",
        "| z_M (m) | cond(A) | D | LU error | Cramer error |",
        "|---|---|---|---|---|",
    ]
    for k in range(cs["z"].size):
        lines.append(f"| {cs['z'][k]:.0e} | {cs['cond'][k]:.3g} | {cs['det'][k]:.3g} | "
                     f"{cs['lu'][k]:.2g} | {cs['cramer'][k]:.2g} |")
    lines += ["", "Peaks along the move (Pinocchio, reduced; T_psi full): " + ", ".join(
        f"{k} {v:.4g}" for k, v in ev["peaks"].items()) + "."]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """``python -m tripod.paper --report``: print :func:`report` (Markdown)."""
    parser = argparse.ArgumentParser(prog="python -m tripod.paper",
                                     description="The paper's route: print the errata evidence.")
    parser.add_argument("--report", action="store_true", help="print the errata numbers")
    parser.add_argument("--samples", type=int, default=161, help="samples along the move")
    parser.add_argument("--random", type=int, default=24, help="random states")
    args = parser.parse_args(argv)
    if not args.report:
        parser.print_help()
        return 0
    print(report(samples=args.samples, n_random=args.random))
    return 0
