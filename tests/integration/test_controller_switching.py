"""A controller switched at a stamp over real topics: both layouts give the core loop's run
bit for bit, the bag records the stage in force, and regress reproduces the switched run."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from numpy.testing import assert_array_equal

from pkm_ros.bags.contents import recorded_switches
from pkm_ros.bags.reader import read_record
from pkm_ros.core.controllers.switching import STAGE_SIGNAL
from pkm_ros.core.experiment import load_experiment
from pkm_ros.core.simulate import simulate
from pkm_ros.tools.graph import run_composed, run_processes
from pkm_ros.tools.regress import regress

SWITCH_STEP = 50  # at_s 5 ms at 10 kHz


def early_switch(tmp_path: Path) -> Path:
    """veloce_p2p_pd_to_affpd switching at 5 ms, bumpless, in a 12 ms run."""
    path = tmp_path / "early_switch.yaml"
    path.write_text(yaml.safe_dump({
        "extends": "veloce_p2p_pd_to_affpd", "duration_s": 0.012,
        "controller": {"switches": [{"at_s": SWITCH_STEP * 1e-4, "scheme": "affpd",
                                     "gains": "veloce_affpd", "bumpless": True,
                                     "bumpless_tau_s": 0.001}]}}))
    return path


def test_a_switched_run_is_the_core_loops_in_both_layouts_and_regresses(
        ros_domain: int, tmp_path: Path) -> None:
    """PD to AFFPD at step 50: encoder states, commands and the controller state (the stage
    signal first) equal the core loop's in the composed and processes layouts, the stage
    signal flips on step 50 in the bag, and regress of the bag reproduces every command."""
    experiment = load_experiment(early_switch(tmp_path))
    core = simulate(experiment)
    stage = core.controller_state_names.index(STAGE_SIGNAL)
    for layout, runner in (("composed", run_composed), ("processes", run_processes)):
        result = runner(experiment, tmp_path / layout)
        assert result.ok and result.steps == 120, (layout, result.message)
        recorded = read_record(tmp_path / layout, core.task_names, "effort")
        assert_array_equal(recorded.encoder, core.encoder)
        assert_array_equal(recorded.command[:-1], core.command[:-1])
        assert recorded.controller_state_names == core.controller_state_names
        assert_array_equal(recorded.controller_state[:-1], core.controller_state[:-1])
        flips = np.flatnonzero(np.diff(recorded.controller_state[:-1, stage]))
        assert flips.tolist() == [SWITCH_STEP - 1], layout
        assert recorded_switches(tmp_path / layout, "controller") == [(SWITCH_STEP * 100_000, 1)]
    result = regress(tmp_path / "composed", "pd")
    assert result.comparison.compared == result.comparison.identical == 120


def test_bumpless_keeps_the_switch_step_on_the_outgoing_command(tmp_path: Path) -> None:
    """The same run with a hard switch jumps at step 50 to AFFPD's command; bumpless, step 50
    is what PD alone commands there (the core loop of veloce_p2p_pd up to that step)."""
    bumpless = simulate(load_experiment(early_switch(tmp_path)))
    hard_path = tmp_path / "hard.yaml"
    data = yaml.safe_load(early_switch(tmp_path).read_text())
    data["controller"]["switches"][0]["bumpless"] = False
    hard_path.write_text(yaml.safe_dump(data))
    hard = simulate(load_experiment(hard_path))
    pd_alone = simulate(load_experiment("veloce_p2p_pd").with_overrides(duration_s=0.012))
    k = SWITCH_STEP
    assert_array_equal(bumpless.command[:k + 1], pd_alone.command[:k + 1])
    assert_array_equal(hard.command[:k], pd_alone.command[:k])
    jump_hard = np.abs(hard.command[k] - hard.command[k - 1]).max()
    jump_bumpless = np.abs(bumpless.command[k] - bumpless.command[k - 1]).max()
    assert jump_bumpless < 0.1 * jump_hard, (jump_bumpless, jump_hard)


def on_request_only(tmp_path: Path) -> Path:
    """early_switch's AFFPD stage without a time: switched to only on request."""
    path = tmp_path / "on_request.yaml"
    path.write_text(yaml.safe_dump({
        "extends": "veloce_p2p_pd_to_affpd", "duration_s": 0.012,
        "controller": {"switches": [{"scheme": "affpd", "gains": "veloce_affpd",
                                     "bumpless": True, "bumpless_tau_s": 0.001}]}}))
    return path


def test_a_switch_requested_by_parameter_is_the_scheduled_one_and_regresses(
        ros_domain: int, tmp_path: Path) -> None:
    """The controller's ``switch`` parameter ``affpd@0.005`` gives, in both layouts, the run
    that schedules the switch at 5 ms, bit for bit; the bag says the switch, and regress of it
    (an experiment with no timed switch) asks for it again and reproduces every command."""
    scheduled = simulate(load_experiment(early_switch(tmp_path)))
    experiment = load_experiment(on_request_only(tmp_path))
    assert simulate(experiment).controller_state[-2, 0] == 0  # unrequested: never switches
    request = {"controller": {"switch": f"affpd@{SWITCH_STEP * 1e-4}"}}
    for layout, runner in (("composed", run_composed), ("processes", run_processes)):
        result = runner(experiment, tmp_path / layout, node_overrides=request)
        assert result.ok and result.steps == 120, (layout, result.message)
        recorded = read_record(tmp_path / layout, scheduled.task_names, "effort")
        assert_array_equal(recorded.command[:-1], scheduled.command[:-1])
        assert_array_equal(recorded.controller_state[:-1], scheduled.controller_state[:-1])
        assert recorded_switches(tmp_path / layout, "controller") == [(SWITCH_STEP * 100_000, 1)]
    result = regress(tmp_path / "processes", "pd")
    assert result.comparison.compared == result.comparison.identical == 120


def test_a_live_request_over_the_parameter_service_is_scheduled_or_refused(
        ros_domain: int, tmp_path: Path) -> None:
    """``ros2 param set /controller switch ...`` over the SetParameters service: affpd@0.008
    is scheduled on step 80; a malformed value, an unknown stage and a stage already in force
    are refused with their reason and schedule nothing; a bad value at start fails the node
    naming the parameter."""
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient

    from pkm_ros.core.errors import ConfigError
    from pkm_ros.nodes.common import ros_context
    from pkm_ros.nodes.controller_node import ControllerNode

    path = str(on_request_only(tmp_path))
    with ros_context() as context:
        controller = ControllerNode(context=context,
                                    parameter_overrides=[Parameter("experiment", value=path)])
        asker = Node("asker", context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(controller)
        executor.add_node(asker)
        client = AsyncParameterClient(asker, "controller")
        try:
            assert client.wait_for_services(timeout_sec=10.0)

            def ask(value: str):
                future = client.set_parameters([Parameter("switch", value=value)])
                executor.spin_until_future_complete(future, timeout_sec=10.0)
                return future.result().results[0]

            assert ask("affpd@0.008").successful
            assert controller.law.schedule == ((80, 1),)
            for value, reason in (("affpd", "expects STAGE@T_S"),
                                  ("pid@0.009", "no such stage"),
                                  ("0@0.004", "already in force")):
                result = ask(value)
                assert not result.successful and reason in result.reason, (value, result)
            assert controller.law.schedule == ((80, 1),)
        finally:
            executor.shutdown()
            asker.destroy_node()
            controller.destroy_node()
        with pytest.raises(ConfigError, match="parameter 'switch' expects STAGE@T_S"):
            ControllerNode(context=context, parameter_overrides=[
                Parameter("experiment", value=path), Parameter("switch", value="soon")])
