"""The benchmark's tables: Markdown rows of :func:`tripod.benchmarking.aggregate` and of the
paired comparisons."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

__all__ = ["markdown_table", "comparison_table", "fmt", "json_safe"]


def fmt(x: Any, digits: int = 4) -> str:
    if isinstance(x, float):
        if not math.isfinite(x):
            return "n/a"
        return f"{x:.{digits}g}"
    return str(x)


def _ci(r: dict[str, Any]) -> str:
    lo, hi = r.get("rms_mm_ci_low", math.nan), r.get("rms_mm_ci_high", math.nan)
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return "n/a"
    return f"[{fmt(lo)}, {fmt(hi)}]"


def markdown_table(rows: Sequence[dict[str, Any]]) -> str:
    """The rows as a Markdown table: the RMS error of E (mean, IQM with its 95 % interval,
    worst episode) and its maximum in mm, peaks, counts, and the largest loop-constraint
    residual of the plant over the episodes. ``n`` is runs x episodes."""
    head = ("controller", "condition", "dt [ms]", "n", "RMS E mean [mm]", "IQM [mm]",
            "95 % CI [mm]", "worst [mm]", "max E [mm]", "peak abs(F) [N]", "peak abs(u) [V]",
            "violations", "failures", "max drift [m]")
    lines = ["| " + " | ".join(head) + " |",
             "|---|---|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        drift = r.get("max_constraint_violation_m", math.nan)
        dt = r.get("control_dt", math.nan)
        runs = r.get("runs", 1)
        n = f"{runs}x{r['episodes']}" if runs > 1 else str(r["episodes"])
        cells = (r["controller"], r["condition"], fmt(1e3 * dt, 3) if math.isfinite(dt) else "n/a",
                 n, fmt(r["rms_mm"]), fmt(r.get("rms_mm_iqm", math.nan)), _ci(r),
                 fmt(r.get("rms_mm_worst", math.nan)), fmt(r["max_mm"]),
                 fmt(r["peak_force_N"]), fmt(r["peak_voltage_V"]), str(r["violations"]),
                 str(r["failures"]), f"{drift:.1e}" if math.isfinite(drift) else "n/a")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def comparison_table(rows: Sequence[dict[str, Any]]) -> str:
    """Paired comparisons (:func:`tripod.benchmarking.paired_comparison` dicts with
    ``controller``, ``baseline`` and ``condition`` labels) as a Markdown table."""
    head = ("controller", "baseline", "condition", "episodes", "IQM ratio",
            "mean diff [mm]", "95 % CI of the diff [mm]", "better in", "Wilcoxon p")
    lines = ["| " + " | ".join(head) + " |", "|---|---|---|---:|---:|---:|---|---:|---:|"]
    for r in rows:
        p = r["wilcoxon_p"]
        cells = (r["controller"], r["baseline"], r["condition"], str(r["episodes"]),
                 fmt(r["ratio_iqm"], 3), fmt(r["mean_diff"], 3),
                 f"[{fmt(r['diff_ci_low'], 3)}, {fmt(r['diff_ci_high'], 3)}]",
                 f"{r['a_better']}/{r['episodes']}", f"{p:.2g}" if math.isfinite(p) else "n/a")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def json_safe(x: Any) -> Any:
    """``x`` with every non-finite float replaced by ``None`` (valid JSON), recursively through
    dicts, lists and tuples."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [json_safe(v) for v in x]
    return x
