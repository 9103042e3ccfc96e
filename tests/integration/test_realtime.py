"""The real-time plant over real topics: paced by the wall clock, counting what it misses,
and safe when its controller dies. Figures are not asserted here (`pkm bench --timing
realtime` measures them); these check the mechanism and the consistency of the counts."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pkm_ros.bags.reader import read_record
from pkm_ros.core.experiment import load_experiment, with_faults
from pkm_ros.core.faults import ReceiverFaults, parse_fault_option
from pkm_ros.core.robots import load_robot
from pkm_ros.tools.graph import run_composed, run_processes


def realtime(name: str, rate_hz: float, duration_s: float, *faults: str,
             directory: Path | None = None):
    """The experiment in real time at ``rate_hz`` for ``duration_s``, with ``--fault``s
    (written to a variant file in ``directory``, which every node loads)."""
    experiment = load_experiment(name).with_overrides(rate_hz, duration_s, "realtime")
    if not faults:
        return experiment
    assert directory is not None
    return with_faults(experiment, tuple(parse_fault_option(f) for f in faults), directory)


@pytest.mark.parametrize("runner", [run_composed, run_processes])
def test_a_realtime_run_keeps_to_the_wall_clock_and_counts_every_cycle(ros_domain: int,
                                                                        runner) -> None:
    """A 0.3 s planar run at 1 kHz takes at least 0.3 s of wall time in either layout, every
    step is a cycle or a cycle it skipped, and the histograms and classes add up: at the
    plant every step's command came or was lost; at the controller every state the plant
    published (state 0 and one per cycle but the last) came or was lost, and so did each
    of the 7 reference chunks (301 points in chunks of 50)."""
    experiment = realtime("planar_p2p_computed_torque", 1000.0, 0.3)
    result = runner(experiment)
    assert result.ok, result.message
    assert result.steps == 300
    assert result.wall_s >= 0.3 * 0.99
    timing = result.timing
    assert timing is not None and timing["rate_hz"] == 1000.0
    assert timing["cycles"] + timing["missed_cycles"] == 300
    assert timing["deadline_misses"] <= timing["cycles"]
    latency = timing["wakeup_latency"]
    assert sum(latency["histogram_us"]) + latency["overflow"] == timing["cycles"]
    assert 0.0 <= latency["min_us"] <= latency["p50_us"] <= latency["p99_us"] <= \
        latency["max_us"]
    command = timing["topics"]["command"]
    assert command["received"] + command["lost"] == 300
    assert command["late"] + command["too_late"] <= command["received"]
    state, reference = timing["topics"]["controller: state"], \
        timing["topics"]["controller: reference"]
    assert state["received"] + state["lost"] == timing["cycles"]
    assert state["received"] >= 1 and state["late"] + state["too_late"] <= state["received"]
    assert sum(state["latency"]["histogram_us"]) + state["latency"]["overflow"] == \
        state["received"]
    assert reference["received"] + reference["lost"] == 7


@pytest.mark.parametrize("runner", [run_composed, run_processes])
def test_a_killed_controller_leaves_the_planar_stage_held(ros_domain: int, tmp_path: Path,
                                                          runner) -> None:
    """The controller killed at 0.2 s of a 0.4 s real-time run at 1 kHz (in one process:
    removed from the executor; in its own: SIGKILL), in either layout: the plant's
    watchdog (the robot's 5 ms) trips on a stale command no later than the kill plus its
    timeout (earlier where this machine's loop already let a command go stale), no end stop
    is hit, the run ends OK and the bag says when and why. The safe action stops each slider
    within 0.5 mm plus its stopping distance at the 40 N limit from its speed at the trip
    (m v^2 / 2F with m the whole moving mass, 1.632 kg, above either slider's share: a loop
    that lagged may trip mid-swing), and then holds it: over the last 50 ms both sliders
    stay within 20 um, slower than 1 mm/s."""
    experiment = realtime("planar_p2p_computed_torque", 1000.0, 0.4, "kill:controller@0.2",
                          directory=tmp_path)
    result = runner(experiment, tmp_path / "bag")
    assert result.ok, result.message
    record = read_record(tmp_path / "bag", ("x", "y"), "effort")
    at_s = float(record.status["safe_action_at_s"])
    assert at_s <= 0.2 + 0.005 + 2e-3, record.status["safe_action_reason"]
    assert "stale command" in record.status["safe_action_reason"]
    # (a real-time bag holds the states the plant published: not those of skipped cycles)
    trip = int(np.searchsorted(record.t_s, at_s - 1e-9))
    assert trip < len(record.t_s) - 10
    moved = np.max(np.abs(record.truth_q[trip:] - record.truth_q[trip]), axis=0)
    moving_mass_kg, effort_limit_n = 1.632, 40.0  # m1 + m2 + m3 + m4 + mp; planar2dof.yaml
    stopping_m = moving_mass_kg * record.truth_q_dot[trip] ** 2 / (2 * effort_limit_n)
    assert np.all(moved < 5e-4 + stopping_m), (moved, record.truth_q_dot[trip])
    last = record.t_s >= record.t_s[-1] - 0.05
    assert np.all(np.ptp(record.truth_q[last], axis=0) < 2e-5)
    assert np.max(np.abs(record.truth_q_dot[last])) < 1e-3
    assert result.timing is not None and result.timing["topics"]["command"]["lost"] >= 200


@pytest.mark.parametrize("runner", [run_composed, run_processes])
@pytest.mark.parametrize("name, rate_hz", [("veloce_p2p_pd", 10000.0),
                                           ("stewart_sine_cascade", 10000.0),
                                           ("arrow_pyramid_pidff_pass", 5000.0),
                                           ("h4_sphere_circle_id", 1000.0)])
def test_every_robot_is_held_when_its_controller_dies(ros_domain: int, tmp_path: Path,
                                                      name: str, rate_hz: float,
                                                      runner) -> None:
    """Each robot's default experiment at its paper's rate, in real time, with its (first)
    controller killed at 0.1 s of 0.2 s: the watchdog trips no later than the kill plus its
    timeout (at these rates this machine's loop lets a command go stale within the first
    milliseconds, so it trips earlier), no end stop is hit, and the safe action keeps every
    task coordinate within 0.5 mm (or 0.5 mrad) of where it was at the trip: VELOCE held
    against gravity, the Stewart braked by its short-circuited motors, ARROW and H-4 held."""
    base = load_experiment(name)
    victim = base.controller_specs()[0].name
    experiment = realtime(name, rate_hz, 0.2, f"kill:{victim}@0.1",
                          directory=tmp_path)
    result = runner(experiment, tmp_path / "bag")
    assert result.ok, result.message
    robot = load_robot(experiment.robot)
    record = read_record(tmp_path / "bag", robot.task_names, robot.command_kind)
    at_s = float(record.status["safe_action_at_s"])
    timeout_s = robot.safe_action.watchdog_timeout_s
    assert at_s <= 0.1 + timeout_s + 2.0 / rate_hz, record.status["safe_action_reason"]
    trip = int(np.searchsorted(record.t_s, at_s - 1e-9))
    assert trip < len(record.t_s) - 1
    moved = np.abs(record.truth_X[trip:] - record.truth_X[trip])
    assert np.max(moved) < 5e-4, dict(zip(robot.task_names, moved.max(axis=0)))


def stamps(bag: Path, topic: str) -> set[int]:
    """The header stamps [ns] of every message of ``topic`` in the bag."""
    from rosbags.highlevel import AnyReader

    found = set()
    with AnyReader([bag]) as reader:
        connections = [c for c in reader.connections if c.topic == topic]
        for connection, _, data in reader.messages(connections=connections):
            msg = reader.deserialize(data, connection.msgtype)
            header = getattr(msg, "header", msg)
            found.add(header.stamp.sec * 10**9 + header.stamp.nanosec)
    return found


@pytest.mark.parametrize("fault", ["drop:command:p=0.5", "delay:command:steps=3",
                                   "drop:state:p=0.5", "delay:state:steps=3",
                                   "freeze:controller:ms=100@0.1"])
def test_faults_act_on_the_wall_clock(ros_domain: int, tmp_path: Path, write_experiment,
                                      fault: str) -> None:
    """The planar stage held at rest by its PID at 250 Hz (at rest, so that the faults'
    effect on the motion cannot end the run), the watchdog set to 1 s. Whichever states this
    machine's loop answers, the faults act only on messages their seeded draws pick (the
    same draws as in lockstep; a picked message the plant never took was never decided),
    each a /pkm/faults message at its stamp: a command drop on commands drawn below p, a
    state drop on states drawn so (never answered), a delay on the commands or the states
    (the answers then arrive more than 3 periods after their state's deadline), a 100 ms
    freeze on commands of its window. At the controller, a dropped state is counted lost, a
    delayed one too late."""
    start = load_experiment("planar_open_loop_force").trajectory["pose"]
    path = write_experiment("planar_p2p_pid", name="planar_hold_pid",
                            trajectory={"type": "hold", "pose": start})
    experiment = with_faults(
        load_experiment(path).with_overrides(250.0, 0.4, "realtime"),
        (parse_fault_option(fault),), tmp_path)
    result = run_composed(experiment, tmp_path / "bag",
                          node_overrides={"plant": {"watchdog_timeout_s": 1.0}})
    assert result.ok, result.message
    assert result.timing is not None
    bag = tmp_path / "bag"
    acted, commands = stamps(bag, "/pkm/faults"), stamps(bag, "/pkm/command/effort")
    spec = experiment.faults[0]
    draws = ReceiverFaults.for_receiver(experiment.faults, spec.receiver_topic, "controller",
                                        experiment.period_ns, experiment.fault_seed, 1)
    drawn = {k * experiment.period_ns for k in range(experiment.n_steps)
             if draws.decide(k) != k}
    assert acted <= drawn
    command = result.timing["topics"]["command"]
    state = result.timing["topics"]["controller: state"]
    if not fault.startswith("freeze"):  # (a slow loop may answer nothing in its window)
        assert acted or command["received"] < 5
    if fault.startswith("drop:state"):
        assert not acted & commands  # a lost state is never answered
        assert command["lost"] >= len(acted)
        assert state["lost"] >= len(acted)
    elif fault.startswith("delay:state"):
        # a state held back is answered (if at all) n periods late, under its own stamp
        assert command["too_late"] >= command["received"] - 1
        assert state["too_late"] >= state["received"] - 1
    else:  # (a command the plant never took, overwritten in its reader or after the end,
        # is in the bag, recorded at the controller, but was never decided)
        assert acted <= commands & drawn
    if fault.startswith("delay:command"):
        # (all but the first, which starts the clock)
        assert command["too_late"] >= command["received"] - 1
        if command["received"] >= 5:
            assert command["latency"]["p50_us"] > 3 * 4000.0
