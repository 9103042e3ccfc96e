"""Node parameters are checked like CLI input (pkm_ros.nodes.parameters): a wrong type or a
value out of range is one line naming the node and the ROS parameter, exit code 2, before the
node creates anything."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from support import pkm

from pkm_ros.core.config import resolve
from pkm_ros.core.errors import ConfigError

EXPERIMENT = str(resolve("experiments", "planar_p2p_computed_torque"))


def node_process(node: str, *parameters: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    """Run ``python -m pkm_ros.nodes.<node>`` on the experiment with ``parameters``."""
    args = ["-p", f"experiment:={EXPERIMENT}"]
    for parameter in parameters:
        args += ["-p", parameter]
    return subprocess.run([sys.executable, "-m", f"pkm_ros.nodes.{node}", "--ros-args", *args],
                          cwd=cwd, capture_output=True, text=True, timeout=120)


def node_error(out: subprocess.CompletedProcess[str], node: str) -> str:
    """The single error line of a node process refused at start (exit code 2)."""
    assert out.returncode == 2, out.stderr
    assert "Traceback" not in out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr
    assert lines[0].startswith(f"{node}.py: error: ")
    return lines[0].removeprefix(f"{node}.py: error: ")


@pytest.mark.parametrize(("node", "parameter", "message"), [
    ("plant_node", "command_delay_steps:=-3",
     "plant: parameter 'command_delay_steps' must be >= 0, got -3"),
    ("plant_node", "rate_hz:=fast", "plant: parameter 'rate_hz' expected a number, got 'fast'"),
    ("plant_node", "command_timeout_s:=-1.0",
     "plant: parameter 'command_timeout_s' must be > 0, got -1.0"),
    ("plant_node", "min_state_subscribers:=-1",
     "plant: parameter 'min_state_subscribers' must be >= 0, got -1"),
    ("plant_node", "awaited_participants:=[trajectory]",
     "plant: parameter 'awaited_participants': trajectory not in 'participants'"),
    ("trajectory_node", "lookahead_chunks:=0",
     "trajectory: parameter 'lookahead_chunks' must be >= 1, got 0"),
    ("controller_node", "natural_frequency_rad_s:=abc",
     "controller: parameter 'natural_frequency_rad_s' expected a number, got 'abc'"),
])
def test_bad_parameters_are_one_line_naming_node_and_parameter(
        tmp_path: Path, ros_domain: int, node: str, parameter: str, message: str) -> None:
    """A negative delay or timeout, a word for the rate, a negative subscriber count: one line
    naming the node and the ROS parameter, exit code 2, no rclpy traceback."""
    assert node_error(node_process(node, parameter, cwd=tmp_path), node) == message


@pytest.mark.parametrize(("parameter", "message"), [
    ("chunk_size_bytes:=0", "recorder: parameter 'chunk_size_bytes' must be >= 1024, got 0"),
    ("flush_period_s:=-1.0", "recorder: parameter 'flush_period_s' must be >= 0, got -1.0"),
    ("quiet_s:=-0.5", "recorder: parameter 'quiet_s' must be >= 0, got -0.5"),
    ("storage:=lz4", "recorder: parameter 'storage' expected one of mcap, sqlite3, got 'lz4'"),
])
def test_recorder_refuses_before_creating_the_bag(tmp_path: Path, ros_domain: int,
                                                  parameter: str, message: str) -> None:
    """A bad recorder parameter is refused naming it before the bag directory is created, so a
    corrected rerun does not find the bag "already exists"."""
    bag = tmp_path / "bag"
    out = node_process("recorder_node", f"bag_path:={bag}", parameter, cwd=tmp_path)
    assert node_error(out, "recorder_node") == message
    assert not bag.exists()


def test_cli_and_node_apply_the_same_rate_rule(tmp_path: Path, ros_domain: int) -> None:
    """``--rate 1e9`` and ``rate_hz:=1e9`` are refused by one rule: the same words, only the
    name differs (flag for the CLI, parameter for the node)."""
    cli = pkm("run", "planar_p2p_computed_torque", "--rate", "1e9", "--layout", "core",
              cwd=tmp_path)
    assert cli.returncode == 2, cli.stderr
    problem = cli.stderr.strip().removeprefix("pkm: error: --rate: ")
    assert problem.startswith("must be <= 100000 Hz")
    node = node_error(node_process("plant_node", "rate_hz:=1e9", cwd=tmp_path), "plant_node")
    assert node == f"plant: parameter 'rate_hz' {problem}"


@pytest.fixture
def context(ros_domain: int) -> Iterator[Any]:
    """An initialised private rclpy context."""
    import rclpy
    from rclpy.context import Context

    context = Context()
    rclpy.init(context=context, domain_id=ros_domain)
    try:
        yield context
    finally:
        rclpy.try_shutdown(context=context)


def build(node: str, overrides: dict[str, Any], context: Any) -> None:
    """Construct node class ``node`` with the experiment and ``overrides`` as parameters."""
    from rclpy.parameter import Parameter

    from pkm_ros.nodes.controller_node import ControllerNode
    from pkm_ros.nodes.plant_node import PlantNode
    from pkm_ros.nodes.recorder_node import RecorderNode
    from pkm_ros.nodes.trajectory_node import TrajectoryNode

    classes = {"plant": PlantNode, "trajectory": TrajectoryNode, "controller": ControllerNode,
               "recorder": RecorderNode}
    parameters = [Parameter(k, value=v) for k, v in {"experiment": EXPERIMENT,
                                                      **overrides}.items()]
    classes[node](context=context, parameter_overrides=parameters).destroy_node()


@pytest.mark.parametrize(("node", "parameter", "value", "problem"), [
    ("plant", "experiment", 3, "expected a string, got 3"),
    ("plant", "experiment", "", "is required"),
    ("plant", "duration_s", "long", "expected a number, got 'long'"),
    ("plant", "duration_s", -1.0, "must be > 0, got -1.0"),
    ("plant", "rate_hz", -5.0, "must be > 0, got -5.0"),
    ("plant", "min_diagnostics_subscribers", 1.5, "expected an integer, got 1.5"),
    ("plant", "min_diagnostics_subscribers", -2, "must be >= 0, got -2"),
    ("plant", "clock_period_s", "x", "expected a number, got 'x'"),
    ("plant", "clock_period_s", -1.0, "must be >= 0, got -1.0"),
    ("plant", "resend_after_s", 0.0, "must be > 0, got 0.0"),
    ("plant", "command_delay_steps", "one", "expected an integer, got 'one'"),
    ("trajectory", "chunk_duration_s", 0.0, "must be > 0, got 0.0"),
    ("trajectory", "lookahead_chunks", 2.5, "expected an integer, got 2.5"),
    ("controller", "controller_name", 5, "expected a string, got 5"),
    ("controller", "scheme", "", "is required"),
    ("controller", "damping_ratio", [1.0, 2.0], "expected a number, got [1.0, 2.0]"),
    ("recorder", "bag_path", 5, "expected a string, got 5"),
    ("recorder", "bag_path", "", "is required"),
    ("recorder", "compression", "lz4", "expected one of none, zstd, got 'lz4'"),
    ("recorder", "chunk_size_bytes", "big", "expected an integer, got 'big'"),
    ("recorder", "wait_for_loop_publishers", "yes", "expected true or false, got 'yes'"),
])
def test_every_declared_parameter_is_checked(tmp_path: Path, context: Any, node: str,
                                             parameter: str, value: Any, problem: str) -> None:
    """Each parameter each node declares refuses a wrong type or range with a ConfigError
    naming the node and the parameter (never an rclpy exception)."""
    overrides = {parameter: value}
    if node == "recorder" and parameter != "bag_path":
        overrides["bag_path"] = str(tmp_path / "bag")
    with pytest.raises(ConfigError) as raised:
        build(node, overrides, context)
    assert str(raised.value).startswith(f"{node}: parameter '{parameter}' {problem}")
    assert not (tmp_path / "bag").exists()


def test_integers_are_accepted_for_float_parameters(tmp_path: Path, context: Any) -> None:
    """``rate_hz:=2000`` (an integer) is a valid rate, as ``--rate 2000`` is."""
    build("trajectory", {"rate_hz": 2000, "duration_s": 1}, context)
