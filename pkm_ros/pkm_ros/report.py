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


def flatten(metrics: dict[str, Any]) -> dict[str, Any]:
    """{"a": {"x": 1}, "b": 2} -> {"a.x": 1, "b": 2}."""
    flat: dict[str, Any] = {}
    for key, value in metrics.items():
        if isinstance(value, dict):
            flat.update({f"{key}.{axis}": component for axis, component in value.items()})
        else:
            flat[key] = value
    return flat


def format_rows(rows: list[tuple[Any, ...]]) -> str:
    """Left-aligned columns; the first row is the header."""
    cells = [[_fmt(c) if i else str(c) for i, c in enumerate(row)] for row in rows]
    cells[0] = [str(c) for c in rows[0]]
    widths = [max(len(row[i]) for row in cells) for i in range(len(cells[0]))]
    lines = ["  ".join(cell.ljust(w) for cell, w in zip(cells[0], widths)),
             "  ".join("-" * w for w in widths)]
    lines += ["  ".join(cell.ljust(w) for cell, w in zip(row, widths)) for row in cells[1:]]
    return "\n".join(lines)


def metrics_table(title: str, metrics: dict[str, Any], paper: dict[str, Any]) -> str:
    """One row per metric component: ours, and the paper's where it gives one."""
    ours, theirs = flatten(metrics), flatten(paper)
    rows = [("metric", "ours", "paper")] + [(k, v, theirs.get(k)) for k, v in ours.items()]
    return title + "\n" + format_rows(rows)
