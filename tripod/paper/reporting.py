"""The errata evidence as Markdown (the numbers of ``docs/errata.md``) and the command
``python -m tripod.paper --report`` that prints it.
"""

from __future__ import annotations

import argparse
from typing import Any

from tripod.paper.checks import evidence
from tripod.parameters import Parameters

__all__ = ["evidence_table", "main", "quoted_lines", "report", "verdict_table"]


def _g(x: float | None, digits: int = 3) -> str:
    return "–" if x is None else f"{x:.{digits}g}"


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def verdict_table(ev: dict[str, Any]) -> list[str]:
    """The verdict table (Markdown lines) of an :func:`tripod.paper.checks.evidence` result."""
    lines = ["| eq. | as printed | verdict | paper's order and scope | error there | "
             "project's order and scope | error there | evidence |",
             "|---|---|---|---|---|---|---|---|"]
    for r in ev["verdicts"]:
        units = r["unit"].split("; ")
        cells = []
        for side, unit in zip(("paper", "project"), (units[0], units[-1]), strict=True):
            err, test = r[f"{side}_error"], r[f"{side}_test"]
            value = (f"`{test.split('::')[1]}`" if test
                     else _g(err) if unit == "-" else f"{_g(err)} {unit}")
            cells += [_cell(r[f"{side}_scope"]), value]
        lines.append(f"| {r['label']} | {_cell(r['printed'])} | **{r['verdict']}** | "
                     + " | ".join(cells) + f" | `{r['test'].split('::')[1]}` |")
    return lines


def evidence_table(ev: dict[str, Any]) -> list[str]:
    """The full evidence table (Markdown lines) of an :func:`tripod.paper.checks.evidence`
    result."""
    lines = ["| eq. | quantity | printed, move | printed, random | corrected | unit | test |",
             "|---|---|---|---|---|---|---|"]
    for r in ev["rows"]:
        lines.append(f"| {r['eq']} | {_cell(r['quantity'])} | {_g(r['printed_move'])} | "
                     f"{_g(r['printed_random'])} | {_g(r['corrected'])} | {r['unit']} | "
                     f"`{r['test'].split('::')[1]}` |")
    return lines


def quoted_lines(ev: dict[str, Any]) -> list[str]:
    """The numbers besides the tables (Markdown lines) that ``docs/errata.md`` quotes."""
    qn = ev["quoted"]
    pf = ev["phi_finite"]
    vc = ev["voltage_checks"]
    mv = ev["move"]
    cs = ev["cramer"]
    lines = [
        f"Samples: {qn['samples along the move']} along the move "
        f"({qn['move samples of the gripper equations']} of them for the rigid-body gripper "
        f"equations), {qn['random states']} random states (velocities within "
        f"+-{qn['random velocities within (m/s)']:g} m/s, accelerations within "
        f"+-{qn['random accelerations within (m/s^2)']:g} m/s^2; for the energies, gripper "
        f"angles within +-{qn['random gripper angles within (rad)']:g} rad and rates within "
        f"+-{qn['random gripper rates within (rad/s)']:g} rad/s).",
        f"The packaging move (7): M from ({qn['x0 (mm)']:g}, {qn['y0 (mm)']:g}, "
        f"{qn['z0 (mm)']:g}) mm to ({qn['xk (mm)']:g}, {qn['y0 (mm)']:g}, {qn['zk (mm)']:g}) mm "
        f"in tau = {qn['tau (s)']:g} s (the end points are the paper's).",
        "",
        f"Printed phi_1, phi_2: |arcsin argument| at least "
        f"{qn['printed phi_1 |arcsin argument| at least']:.3g} and "
        f"{qn['printed phi_2 |arcsin argument| at least']:.3g} for every l_i in "
        f"[{qn['l_min (m)']:.2f}, {qn['l_max (m)']:.2f}] m and any delta_i; finite values "
        f"printed {pf['printed']} / {pf['total']}, corrected {pf['corrected']} / {pf['total']}.",
        f"(21) with the project's r, s (consistency: chosen for it): stall (F_max = "
        f"{qn['F_max (N)']:g} N, l' = 0) {vc['stall (V)']:.4g} V, no load (F = 0, l' = v_max = "
        f"{qn['v_max (m/s)']:g} m/s) {vc['no-load (V)']:.4g} V.",
        f"(15) along the move: cond(A) in [{mv['cond'].min():.4g}, {mv['cond'].max():.4g}], "
        f"D in [{mv['det'].min():.4g}, {mv['det'].max():.4g}]; largest normwise relative error "
        f"against the exact solution: Cramer {mv['cramer'].max():.2g}, LU {mv['lu'].max():.2g}.",
        f"I_r = {qn['I_r (kg m^2)']:g} kg m^2 as the central inertia of a uniform "
        f"{qn['m_rod (kg)']:g} kg rod: length sqrt(12 I_r / m_i2) = "
        f"{qn['uniform-rod length of I_r (m)']:.2f} m, against l0 = {qn['l0 (m)']:.2f} m "
        f"(a uniform rod of length l0: {qn['uniform-rod I_r of length l0 (kg m^2)']:.3g} kg m^2).",
        "",
        "(15) towards the singularity z_M -> 0 at x = 0.05 m, y = y0 (Cramer loses up to "
        f"{qn['Cramer digits lost towards z_M -> 0']:.2g} digits against LU):",
        "",
        "| z_M (m) | cond(A) | D | LU error | Cramer error |",
        "|---|---|---|---|---|",
    ]
    for k in range(cs["z"].size):
        lines.append(f"| {cs['z'][k]:.0e} | {cs['cond'][k]:.3g} | {cs['det'][k]:.3g} | "
                     f"{cs['lu'][k]:.2g} | {cs['cramer'][k]:.2g} |")
    lines += ["", "Peaks along the move (Pinocchio, reduced; T_psi full): " + ", ".join(
        f"{k} {v:.4g}" for k, v in ev["peaks"].items()) + "."]
    return lines


def report(params: Parameters | None = None, *, ev: dict[str, Any] | None = None,
           **kwargs: Any) -> str:
    """The errata evidence as Markdown (the numbers of ``docs/errata.md``): the verdict table,
    the full evidence table and the numbers quoted besides them.

    Args:
        params: Parameter set (v1 when ``None``).
        ev: A result of :func:`tripod.paper.checks.evidence` to format instead of computing one.
        **kwargs: Passed to :func:`tripod.paper.checks.evidence`.
    """
    if ev is None:
        ev = evidence(params, **kwargs)
    return "\n".join(["## Verdicts", "", *verdict_table(ev), "", "## Evidence", "",
                      *evidence_table(ev), "", *quoted_lines(ev)])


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
