"""The text of `pkm report` for a bag that covers part of its run."""

from __future__ import annotations

from pkm_ros.core.metrics import WindowMetrics
from pkm_ros.tools.report import coverage_lines, metrics_table


def test_coverage_lines_give_the_window_and_one_line_per_missing_metric() -> None:
    """The first line names the recorded span, duration_s and the metrics' span; then one
    line per unavailable metric with its reason."""
    result = WindowMetrics(values={"peak_force_n": {"d1": 9.5}},
                           unavailable={"settling_time_ms": "needs more",
                                        "endpoint_error_um": "needs the end"},
                           recorded_s=(0.0, 0.05), duration_s=0.05, needed_s=(0.0, 0.08),
                           partial=True)
    lines = coverage_lines(result, "p2p")
    assert lines == [
        "partial: the bag covers t = 0-0.05 s of the experiment's duration_s = 0.05 s (as run);"
        " its p2p metrics are defined over t = 0-0.08 s",
        "unavailable: settling_time_ms needs more",
        "unavailable: endpoint_error_um needs the end",
    ]


def test_a_truncated_run_covering_the_metrics_window_names_only_duration() -> None:
    """When the metrics' span is covered, the notice gives the recorded span of duration_s."""
    result = WindowMetrics(values={}, unavailable={}, recorded_s=(0.0, 5.5), duration_s=6.5,
                           needed_s=(0.0, 5.0), partial=True)
    assert coverage_lines(result, "rmse") == [
        "partial: the bag covers t = 0-5.5 s of the experiment's duration_s = 6.5 s (as run)"]


def test_table_without_paper_figures_has_no_paper_column() -> None:
    """paper=None drops the paper column; a dict keeps it."""
    assert "paper" not in metrics_table("t", {"a": {"x": 1.0}}, None)
    assert "paper" in metrics_table("t", {"a": {"x": 1.0}}, {"a": {"x": 2.0}})
