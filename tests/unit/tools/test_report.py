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


def test_report_reads_the_custom_data_key_the_recorder_writes() -> None:
    """report's command-publishers key is the recorder's (kept apart: report needs no rclpy)."""
    from pkm_ros.nodes.recorder_node import COMMAND_PUBLISHERS
    from pkm_ros.tools import report

    assert report.COMMAND_PUBLISHERS == COMMAND_PUBLISHERS


def test_command_publishers_parse_names_and_tell_an_old_bag_apart() -> None:
    """Comma-separated names (root namespace dropped, blanks skipped); no key: None; an empty
    value: no publisher at all."""
    from pkm_ros.tools.report import command_publishers

    assert command_publishers({"pkm/command_publishers": "/controller, my_pd,"}) == (
        "controller", "my_pd")
    assert command_publishers({"command_publishers": "my_pd"}) == ("my_pd",)
    assert command_publishers({"pkm/robot": "planar2dof"}) is None
    assert command_publishers({"pkm/command_publishers": ""}) == ()


def test_rejection_line_gives_the_count_and_the_last_reason() -> None:
    """End-of-run count with the last warning; none; a count without warnings; no status."""
    from pkm_ros.tools.report import Rejections, rejection_line

    assert rejection_line(Rejections(3, True, "0.012500", "effort of d1 is nan")) == (
        "rejected commands: 3; last at t = 0.012500 s: effort of d1 is nan")
    assert rejection_line(Rejections(0, True)) == "rejected commands: 0"
    assert rejection_line(Rejections(2, True)) == (
        "rejected commands: 2 (the bag holds none of the plant's rejection warnings)")
    assert rejection_line(Rejections(None, False)) == (
        "rejected commands: unknown (the bag holds no end-of-run status and no rejection "
        "warning)")


def test_controller_lines_say_whose_run_it_was_and_when_the_paper_applies() -> None:
    """Own node: no reason to withhold the paper; foreign, none or unknown: a reason each."""
    from pkm_ros.core.experiment import load_experiment
    from pkm_ros.tools.report import controller_lines

    experiment = load_experiment("planar_p2p_pid")
    assert controller_lines(experiment, ("controller",)) == (
        "controller: controller (pid), the experiment's own", None)
    line, reason = controller_lines(experiment, ("my_pd",))
    assert line == "controller: my_pd, not the experiment's own controller (pid)"
    assert reason == ("the run was driven by my_pd, not by the experiment's own controller "
                      "node controller")
    assert controller_lines(experiment, ())[1] == "no controller published commands"
    line, reason = controller_lines(experiment, None)
    assert line.startswith("controller: unknown (bag recorded before ")
    assert reason == "the bag does not record which controller drove the run"
