"""Text tables of a run's metrics beside the paper's figures."""

from __future__ import annotations

import math
from typing import Any


def _fmt(value: Any) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        if math.isinf(value):
            return "never"
        if math.isnan(value):
            return "n/a"
        return f"{value:.4g}" if abs(value) < 1e4 else f"{value:.3e}"
    return str(value)


def metrics_table(title: str, metrics: dict[str, Any], paper: dict[str, Any]) -> str:
    """One row per metric component: ours, and the paper's where it gives one."""
    rows = [("metric", "ours", "paper")]
    for key, value in metrics.items():
        reference = paper.get(key)
        if isinstance(value, dict):
            for axis, component in value.items():
                ref = reference.get(axis) if isinstance(reference, dict) else None
                rows.append((f"{key}.{axis}", _fmt(component), _fmt(ref)))
        else:
            rows.append((key, _fmt(value), _fmt(reference)))
    widths = [max(len(row[i]) for row in rows) for i in range(3)]
    lines = [title, "  ".join(cell.ljust(w) for cell, w in zip(rows[0], widths)),
             "  ".join("-" * w for w in widths)]
    lines += ["  ".join(cell.ljust(w) for cell, w in zip(row, widths)) for row in rows[1:]]
    return "\n".join(lines)
