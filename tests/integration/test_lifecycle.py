"""Every pkm node is a managed (lifecycle) node, driven through the lifecycle_msgs services
as a launcher or a user drives it: its states, what each transition creates and destroys,
a refused configure, and a graph brought up by hand."""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest
from numpy.testing import assert_array_equal
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter

from pkm_ros.bags.reader import read_record
from pkm_ros.core.experiment import Experiment, load_experiment
from pkm_ros.nodes.common import ros_context
from pkm_ros.nodes.controller_node import ControllerNode
from pkm_ros.nodes.lifecycle import LifecycleDriver
from pkm_ros.nodes.plant_node import PlantNode
from pkm_ros.nodes.recorder_node import RecorderNode
from pkm_ros.nodes.trajectory_node import TrajectoryNode
from pkm_ros.tools.graph import node_parameters, run_composed, run_processes

EXPERIMENT = load_experiment("planar_p2p_computed_torque").with_overrides(duration_s=0.05)
LONG = EXPERIMENT.with_overrides(duration_s=1.0)  # 2000 steps: time to act mid-run
TASK = ("x", "y")


def parameters(values: dict[str, Any]) -> list[Parameter]:
    """ROS parameters of ``values``, with autostart false (the node waits to be driven)."""
    return [Parameter(k, value=v) for k, v in {**values, "autostart": False}.items()]


@contextmanager
def driven(*nodes: Node) -> Iterator[LifecycleDriver]:
    """A user's node driving ``nodes`` (all in one context) through their services."""
    context = nodes[0].context
    user = Node("lifecycle_user", context=context)
    executor = SingleThreadedExecutor(context=context)
    for node in (*nodes, user):
        executor.add_node(node)
    try:
        yield LifecycleDriver(user, lambda t: executor.spin_once(timeout_sec=t))
    finally:
        executor.shutdown()
        user.destroy_node()


@pytest.mark.parametrize("kind", ["plant", "controller", "trajectory", "recorder"])
def test_each_node_goes_through_the_lifecycle_over_its_services(
        kind: str, ros_domain: int, tmp_path: Path) -> None:
    """unconfigured -> configure -> inactive -> activate -> active -> deactivate -> inactive
    -> cleanup -> unconfigured (what configure created is gone, the recorder's bag closed) ->
    configure again -> shutdown -> finalized, its ``done`` complete."""
    params = node_parameters(EXPERIMENT, tmp_path / "bag")
    cls = {"plant": PlantNode, "controller": ControllerNode, "trajectory": TrajectoryNode,
           "recorder": RecorderNode}[kind]
    with ros_context() as context:
        node = cls(context=context, parameter_overrides=parameters(params[kind]))
        entities = len(list(node.publishers)) + len(list(node.subscriptions))
        try:
            with driven(node) as driver:
                assert driver.state(kind) == "unconfigured"
                for transition, state in (("configure", "inactive"), ("activate", "active"),
                                          ("deactivate", "inactive")):
                    assert driver.transition(kind, transition), transition
                    assert driver.state(kind) == state
                    assert node.active == (state == "active")
                assert len(list(node.publishers)) + len(list(node.subscriptions)) > entities
                assert driver.transition(kind, "cleanup")
                assert driver.state(kind) == "unconfigured"
                assert len(list(node.publishers)) + len(list(node.subscriptions)) == entities
                assert not node.done.done()  # a ros2 run process stays, to be configured again
                if kind == "recorder":
                    assert (tmp_path / "bag" / "metadata.yaml").is_file()
                    node.set_parameters([Parameter("bag_path", value=str(tmp_path / "b2"))])
                assert driver.transition(kind, "configure")
                assert driver.transition(kind, "shutdown")
                assert driver.state(kind) == "finalized"
                assert node.done.done()
        finally:
            node.destroy_node()


def test_a_refused_configure_says_why_and_creates_nothing(ros_domain: int,
                                                          tmp_path: Path) -> None:
    """A recorder with an unknown storage refuses configure: it stays unconfigured, its
    configure_error names the parameter, no bag directory exists; fixed, it configures."""
    params = node_parameters(EXPERIMENT, tmp_path / "bag")["recorder"]
    with ros_context() as context:
        node = RecorderNode(context=context,
                            parameter_overrides=parameters({**params, "storage": "tape"}))
        try:
            with driven(node) as driver:
                assert not driver.transition("recorder", "configure")
                assert driver.state("recorder") == "unconfigured"
                assert "parameter 'storage'" in str(node.configure_error)
                assert not (tmp_path / "bag").exists()
                node.set_parameters([Parameter("storage", value="mcap")])
                assert driver.transition("recorder", "configure")
                assert (tmp_path / "bag").is_dir()
        finally:
            node.close()
            node.destroy_node()


@contextmanager
def graph_by_hand(bag: Path, experiment: Experiment = EXPERIMENT,
                  plant: dict[str, Any] | None = None
                  ) -> Iterator[tuple[list[Node], LifecycleDriver]]:
    """Our four nodes of ``experiment`` in one process, created unconfigured (``plant``:
    parameters on top of the runner's), and a user's driver for them."""
    params = node_parameters(experiment, bag, recorder_subscribes=False)
    params["plant"].update(awaited_participants=[], participants=[], **(plant or {}))
    with ros_context() as context:
        recorder = RecorderNode(in_process=True, context=context,
                                parameter_overrides=parameters(params["recorder"]))
        nodes = [recorder,
                 ControllerNode(experiment.scheme, recorder, name="controller",
                                context=context,
                                parameter_overrides=parameters(params["controller"])),
                 TrajectoryNode(recorder, context=context,
                                parameter_overrides=parameters(params["trajectory"])),
                 PlantNode(recorder, context=context,
                           parameter_overrides=parameters(params["plant"]))]
        try:
            with driven(*nodes) as driver:
                assert driver.bring_up(n.get_name() for n in nodes) is None
                yield nodes, driver
        finally:
            for node in nodes:
                getattr(node, "close", lambda: None)()
                node.destroy_node()


def spin_while(driver: LifecycleDriver, condition: Any, timeout_s: float = 30.0) -> None:
    """Spin the graph (the driver's get_state calls spin its executor) while ``condition()``."""
    deadline = time.monotonic() + timeout_s
    while condition():
        assert time.monotonic() < deadline
        driver.state("plant")


def test_a_graph_brought_up_by_hand_runs_the_experiment_bit_for_bit(
        ros_domain: int, tmp_path: Path) -> None:
    """A user creates our four nodes unconfigured and drives them (configure all, activate
    all, the plant last): the run's bag equals run_composed's, which the runner brings up the
    same way."""
    with graph_by_hand(tmp_path / "by_hand") as (nodes, driver):
        assert all(driver.state(n.get_name()) == "active" for n in nodes)
        spin_while(driver, lambda: not nodes[0].done.done())
    assert run_composed(EXPERIMENT, tmp_path / "composed").ok
    assert_same_run(tmp_path / "by_hand", tmp_path / "composed")


def assert_same_run(bag: Path, reference: Path) -> None:
    """The two bags hold the same encoder states and commands, bit for bit."""
    a, b = read_record(bag, TASK, "effort"), read_record(reference, TASK, "effort")
    assert_array_equal(a.encoder, b.encoder)
    assert_array_equal(a.command[:-1], b.command[:-1])


def test_a_deactivated_plant_pauses_and_resumes_the_same_run(ros_domain: int,
                                                            tmp_path: Path) -> None:
    """Deactivated at step 20 or later, the plant takes no step for 0.6 s (no timeout
    either); activated again, it finishes the run, bit for bit the undisturbed one."""
    with graph_by_hand(tmp_path / "paused", LONG) as (nodes, driver):
        plant = nodes[-1]
        spin_while(driver, lambda: plant.k < 20)
        assert driver.transition("plant", "deactivate")
        paused_at = plant.k
        until = time.monotonic() + 0.6
        spin_while(driver, lambda: time.monotonic() < until)
        assert plant.k == paused_at and not plant.done.done()
        assert driver.transition("plant", "activate")
        spin_while(driver, lambda: not nodes[0].done.done())
        assert plant.outcome is not None and plant.outcome[1] == "done"
    assert run_composed(LONG, tmp_path / "composed").ok
    assert_same_run(tmp_path / "paused", tmp_path / "composed")


def test_a_deactivated_controller_stops_and_the_plant_times_out(ros_domain: int,
                                                                tmp_path: Path) -> None:
    """Deactivated mid-run, the controller answers nothing more: the plant ends the run on
    its command timeout (here 0.5 s), naming the actuators without a command."""
    with graph_by_hand(tmp_path / "bag", LONG, {"command_timeout_s": 0.5}) as (nodes, driver):
        plant = nodes[-1]
        spin_while(driver, lambda: plant.k < 20)
        assert driver.transition("controller", "deactivate")
        spin_while(driver, lambda: not plant.done.done())
        assert plant.outcome is not None
        assert "within 0.5 s (missing: d1, d3)" in plant.outcome[1], plant.outcome
        assert plant.k < LONG.n_steps


def test_a_node_refusing_configure_in_the_processes_layout_ends_the_graph_naming_it(
        ros_domain: int, tmp_path: Path) -> None:
    """The runner's configure of a plant with a negative clock period is refused: the run
    fails at once with the node, the transition and the parameter's one-line reason."""
    result = run_processes(EXPERIMENT, tmp_path / "bag", timeout_s=60.0,
                           node_overrides={"plant": {"clock_period_s": -1.0}})
    assert not result.ok
    assert result.message.startswith("plant: configure refused: plant: parameter "
                                     "'clock_period_s'"), result.message
