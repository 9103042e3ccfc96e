"""The loop's fault receivers: the plant's per controller on the command, a controller's on
its encoder state."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from numpy.testing import assert_array_equal

from pkm_ros.core.experiment import load_experiment
from pkm_ros.core.faults import parse_fault_option
from pkm_ros.core.loop_faults import CommandFaults, StateFaults
from pkm_ros.core.types import Measurement


def with_faults(name: str, *options: str):
    experiment = load_experiment(name)
    return replace(experiment, faults=tuple(parse_fault_option(o) for o in options))


def test_command_faults_hold_only_the_named_controllers_actuators() -> None:
    """A certain drop on the left controller's command holds its actuator (d1) at zero, the
    value before the first step, and passes the right one's (d3) through; one event a step."""
    experiment = with_faults("planar_open_loop_two_controllers",
                             "drop:command:p=1:node=left_controller")
    faults = CommandFaults(experiment, ("d1", "d3"))
    assert faults
    for k in range(3):
        command = np.array([1.0 + k, -2.0 - k])
        events = faults.apply(k, command)
        assert_array_equal(command, [0.0, -2.0 - k])
        assert [e.text for e in events] == ["drop command from left_controller"]
    assert len(faults.events) == 3


def test_command_faults_without_faults_are_empty_and_change_nothing() -> None:
    """An experiment without faults has no command receiver: the command is untouched."""
    faults = CommandFaults(load_experiment("planar_p2p_computed_torque"), ("d1", "d3"))
    assert not faults
    command = np.array([1.0, 2.0])
    assert faults.apply(0, command) == []
    assert_array_equal(command, [1.0, 2.0])


def test_a_command_delay_applies_the_command_of_step_k_minus_n() -> None:
    """delay:command:steps=2 gives, at step k, step k - 2's command (zeros before it)."""
    faults = CommandFaults(with_faults("planar_p2p_computed_torque", "delay:command:steps=2"),
                           ("d1", "d3"))
    used = []
    for k in range(5):
        command = np.array([10.0 * k, -10.0 * k])
        faults.apply(k, command)
        used.append(command[0])
    assert used == [0.0, 0.0, 0.0, 10.0, 20.0]


def test_state_faults_hold_every_field_of_the_last_state_together() -> None:
    """A certain state drop from 1 ms (step 2 at 2 kHz) gives the controller step 1's
    reading (position and velocity, held together) at every later step, as a new
    Measurement; the wrench passes through."""
    faults = StateFaults(with_faults("planar_p2p_computed_torque", "drop:state:p=1@0.001"),
                         "controller")
    for k in range(5):
        got = Measurement(position=np.array([k, 10.0 * k]), velocity=np.array([-k, -10.0 * k]),
                          wrench=np.array([5.0]))
        used = faults.apply(k, got)
        if k < 2:
            assert used is got and faults.last_event is None
            continue
        assert_array_equal(used.position, [1.0, 10.0])
        assert_array_equal(used.velocity, [-1.0, -10.0])
        assert used.wrench is got.wrench
        assert faults.last_event is not None and faults.last_event.k == k
    assert len(faults.events) == 3


def test_state_faults_of_another_controller_are_inactive() -> None:
    """A state fault naming another controller leaves this one's measurement alone."""
    experiment = with_faults("planar_open_loop_two_controllers",
                             "drop:state:p=1:node=left_controller")
    faults = StateFaults(experiment, "right_controller")
    assert not faults.active
    measurement = Measurement(position=np.zeros(1))
    assert faults.apply(0, measurement) is measurement


def test_decide_message_drops_delays_and_passes_repeats() -> None:
    """Real time: a certain command drop loses each new message (HELD, with an event) but
    passes a repeat of a step already decided; a 2-step delay takes step k's message as
    step k - 2's; an actuator without faults passes untouched."""
    drop = CommandFaults(with_faults("planar_open_loop_two_controllers",
                                     "drop:command:p=1:node=left_controller"), ("d1", "d3"))
    source, event = drop.decide_message(("d1",), 4)
    assert source == -1 and event is not None and event.k == 4
    assert drop.decide_message(("d1",), 4) == (4, None)
    assert drop.decide_message(("d3",), 5) == (5, None)
    delay = CommandFaults(with_faults("planar_p2p_computed_torque", "delay:command:steps=2"),
                          ("d1", "d3"))
    assert delay.decide_message(("d1", "d3"), 7)[0] == 5
    assert len(delay.events) == 1


def test_state_decisions_in_real_time_decide_each_step_once() -> None:
    """Real time: a certain state drop from step 2 loses states 2 and 3 (HELD, one event
    each), not 0 and 1, and a repeat of step 3 passes; a 2-step state delay takes, when
    state 5 comes, state 3."""
    faults = StateFaults(with_faults("planar_p2p_computed_torque", "drop:state:p=1@0.001"),
                         "controller")
    assert [faults.decide_message(k) for k in range(4)] == [0, 1, -1, -1]
    assert faults.decide_message(3) == 3
    assert faults.last_event is None  # a repeat reports no event of its own
    assert [e.k for e in faults.events] == [2, 3]
    delay = StateFaults(with_faults("planar_p2p_computed_torque", "delay:state:steps=2"),
                        "controller")
    assert delay.decide_message(5) == 3
