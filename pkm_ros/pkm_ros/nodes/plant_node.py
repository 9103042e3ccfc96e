"""Plant node: owns sim time and steps the core plant in lockstep with the commands, or
paced by the wall clock.

Lockstep, step k: publish encoder state and truth stamped t_k = k*Ts (and /clock every
``clock_period_s``); wait for the command stamped t_k; push it through the command pipeline
(validation, delay); integrate [t_k, t_k+1); publish t_k+1. After ``duration_s`` it reports
"done" on /diagnostics. Wall time is read only for liveness (re-publishing a state whose
command has not come), never for results.

Real time (``timing: realtime``): the same steps on absolute wall-clock deadlines t0 + k*Ts
(`pkm_ros.core.timing.Pacer`), never waiting for a command: at each deadline the plant
integrates the last period with the latest command it has (zero-order hold) and counts how
old it is; a deadline passed by whole periods is skipped ahead, the skipped steps integrated
with the held command, so sim time stays locked to wall time. The owner of the executor runs
that loop (`run_paced`) once ``paced`` completes; callbacks run inside its waits.
"""

from __future__ import annotations

import json
import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from geometry_msgs.msg import PoseStamped, TwistStamped, WrenchStamped
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.task import Future
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, Header
from visualization_msgs.msg import MarkerArray

from pkm_interfaces_py import cdr, convert, qos, topics
from pkm_interfaces_py.channels import CONTRACT_VERSION
from pkm_interfaces_py.task_pose import pose_holds
from pkm_ros.core.command_pipeline import CommandAssembler, CommandPipeline
from pkm_ros.core.errors import ConfigError, PkmError
from pkm_ros.core.experiment import check_delay_steps
from pkm_ros.core.faults import HELD
from pkm_ros.core.loop_faults import CommandFaults
from pkm_ros.core.plant.assembly import build_plant, force_sensor_frames
from pkm_ros.core.plant.safe_action import CommandWatchdog, SafeAction
from pkm_ros.core.robots import load_robot
from pkm_ros.core.timing import Pacer, TimingStats
from pkm_ros.core.trajectories import build_trajectory
from pkm_ros.nodes.common import (
    ACK_BUDGET_AFTER_LOSS_S,
    ACK_BUDGET_S,
    ERROR,
    LOST_PARTICIPANT,
    OK,
    PUBLISHED_STATES_KEY,
    T0_KEY,
    TIMING_STATUS,
    WARN,
    Diagnostics,
    LoopPublisher,
    Recording,
    announce_and_watch,
    declare_experiment,
    spin_node,
    truth_channels,
    wait_for_acks,
)
from pkm_ros.nodes.lifecycle import ManagedNode
from pkm_ros.nodes.markers import MARKERS_RATE_HZ, serialize_markers
from pkm_ros.nodes.parameters import at_least, declare, node_names, positive, zero_or

OUTCOME_TAG = "pkm-plant-outcome "
# [s] how long an exiting plant waits for its declared /diagnostics readers to match
READERS_AT_EXIT_WAIT_S = 10.0
# [s] how long a plant that lost a participant waits for the others to read the end and leave
SURVIVORS_AT_EXIT_WAIT_S = 2.0
SAFE_ACTION_STATUS = "plant/safe_action"  # the watchdog's trip (WARN), recorded in the bag
START_WAIT_REPORT_PERIOD_S = 10.0  # [s] how often a plant not yet started says why
TIMING_REPORT_PERIOD_NS = 1_000_000_000  # 1 Hz, as ros2_control's controller manager
COMMAND_TOPIC = "command"  # the loop topic whose arrivals the real-time plant classifies
# a late real-time plant gives the executor's callbacks 1/CALLBACK_SHARE_WHEN_LATE of a period
# before its cycle (a state's answer in one process takes several: the state to the
# controller, its reference if due, the command back to the plant, the recorder's timers)
CALLBACK_SHARE_WHEN_LATE = 2
# [s] a real-time plant waiting for the command that starts its clock sends state 0 again
# this often (a fault may have lost it or its answer; a repeat is never faulted again)
WARM_UP_RESEND_S = 0.05


class PlantNode(ManagedNode):
    """rclpy adapter around a core Plant; a managed node (`pkm_ros.nodes.lifecycle`) whose
    activation starts the loop (once its participants are ready)."""

    def __init__(self, recording: Recording | None = None, **kwargs: Any) -> None:
        self._recording = recording
        super().__init__("plant", **kwargs)

    def configure(self) -> None:
        """Read the parameters, build the plant, create the loop's publishers."""
        recording = self._recording
        experiment = declare_experiment(self)
        self.min_state_subscribers = declare(self, "min_state_subscribers", 1, at_least(0))
        # Readers of /diagnostics that must see "done" to finish (controller, trajectory,
        # recorder, a supervisor): waiting for them at start means none can miss the end.
        self.min_diagnostics_subscribers = declare(self, "min_diagnostics_subscribers", 0,
                                                   at_least(0))
        self.clock_period_s = declare(self, "clock_period_s", 0.001, at_least(0.0))
        self.resend_after_s = declare(self, "resend_after_s", 0.5, positive)
        self.command_timeout_s = declare(self, "command_timeout_s", 30.0, positive)
        delay = declare(self, "command_delay_steps", experiment.command_delay_steps,
                        check_delay_steps)
        self.robot = load_robot(experiment.robot)
        trajectory = build_trajectory(experiment.trajectory, self.robot)
        self.plant = build_plant(self.robot)
        self.plant.reset(trajectory.start_pose())
        self.pipeline = CommandPipeline(self.robot.n_actuators, int(delay))
        self.assembler = CommandAssembler(self.robot.actuator_names)
        # lockstep faults on the commands, applied here ahead of the pipeline as the core
        # loop does; what acted goes out on /pkm/faults (and into the bag)
        self._command_faults = CommandFaults(experiment, self.robot.actuator_names)
        self._faulty_command = np.zeros(self.robot.n_actuators)
        # real time: delayed commands, (release step, names, values, stamp step)
        self._held_back: list[tuple[int, tuple[str, ...], np.ndarray, int]] = []
        self._faults_pub = LoopPublisher(self, Header, topics.FAULTS, qos.LOOP, recording) \
            if experiment.faults else None
        self.period_ns = experiment.period_ns
        self.period_s = experiment.period_s
        self.n_steps = experiment.n_steps
        self.clock_every = max(1, round(self.clock_period_s * 1e9 / self.period_ns))
        # /joint_states for RViz, Foxglove, robot_state_publisher: every joint coordinate at a
        # low rate (not part of the loop, nor of the bag)
        joint_states_hz = declare(self, "joint_states_rate_hz", 100.0, at_least(0.0))
        self.joint_states_every = 0 if joint_states_hz == 0.0 else max(
            1, round(1e9 / (joint_states_hz * self.period_ns)))
        # viewers that must see /joint_states from step 0 (it is VOLATILE, as viewers expect)
        self.min_joint_states_subscribers = declare(self, "min_joint_states_subscribers", 0,
                                                    at_least(0))
        # the mechanism as markers for RViz and Foxglove, recorded (a replay shows the run)
        markers_hz = declare(self, "markers_rate_hz", MARKERS_RATE_HZ, at_least(0.0))
        self.markers_every = 0 if markers_hz == 0.0 else max(
            1, round(1e9 / (markers_hz * self.period_ns)))
        # viewers that must have matched the markers before step 0 (a late one still gets
        # the history, TRANSIENT_LOCAL, but only while the plant lives)
        self.min_markers_subscribers = declare(self, "min_markers_subscribers", 0, at_least(0))
        self.k = 0
        self._published_k = -1  # the step of the last state published
        self._states_published = 0  # distinct steps before the last whose state went out
        self.started = False
        self._waiting_since_s = time.monotonic()
        self._next_wait_report_s = self._waiting_since_s + START_WAIT_REPORT_PERIOD_S
        # real time: completed when the run may start; the executor's owner then calls
        # run_paced (lockstep: None)
        self.realtime = experiment.timing == "realtime"
        self.paced: Future | None = Future() if self.realtime else None
        self.timing = TimingStats(self.period_ns) if self.realtime else None
        self._t0_ns = 0
        # the stamp (as a step) of the latest command each actuator has, -1: none yet
        self._command_step = np.full(self.robot.n_actuators, -1, dtype=np.int64)
        self._answered_steps = 0
        # real time: the command watchdog and the robot's safe action (robot YAML safe_action);
        # in lockstep the plant waits for every command and its pipeline refuses bad ones
        # (declared in either mode, so that a parameters file serves both; 0: the robot's)
        timeout_s = declare(self, "watchdog_timeout_s", 0.0, zero_or(positive))
        self._command_watchdog: CommandWatchdog | None = None
        if self.realtime and self.robot.safe_action is not None:
            # it trips on stale or non-finite commands; one beyond the actuators' limits is
            # clipped by the drive, as in lockstep (controllers do command past the limit
            # after a large error, which a slow real-time loop lets grow)
            self._command_watchdog = CommandWatchdog.for_robot(self.robot, timeout_s or None,
                                                               check_range=False)
        self._safe_action = SafeAction(self.robot) if self._command_watchdog else None
        # (step, action) run once the real-time plant reaches the step: a kill fault
        self.at_step: list[tuple[int, Callable[[], None]]] = []
        self._last_progress = time.monotonic()
        self._resends = 0
        self._wall_start = time.perf_counter()
        self._cpu_start = time.process_time()
        # (level, message, wall [s], this process's CPU time [s], both from start to end)
        self.outcome: tuple[bytes, str, float, float] | None = None

        names, n = self.robot.actuator_names, self.robot.n_actuators
        measurement, truth = self.plant.measure(), self.plant.truth()
        self._state_cdr = cdr.JointStateCdr(
            names, n, 0 if measurement.velocity is None else n,
            0 if measurement.current is None else n)
        self._actuators_cdr = cdr.JointStateCdr(names, truth.actuator_position.size,
                                                truth.actuator_velocity.size,
                                                truth.actuator_effort.size)
        self._pose_cdr = cdr.PoseStampedCdr(self.robot.task_names, "base")
        self._twist_cdr = cdr.TwistStampedCdr(self.robot.task_names, "base")
        self._clock_cdr = cdr.ClockCdr()
        self._state_data = b""
        self.state_pub, self.actuators_pub, self.pose_pub, self.twist_pub, self.clock_pub = (
            LoopPublisher(self, msg_type, topic, qos.LOOP, recording) for msg_type, topic in (
                (JointState, topics.ENCODER_STATE), (JointState, topics.TRUTH_ACTUATORS),
                (PoseStamped, topics.TRUTH_POSE), (TwistStamped, topics.TRUTH_TWIST),
                (Clock, topics.CLOCK)))
        # the registry's truth channels of this plant: (Truth attribute, publisher, writer)
        self._truth_channels = [
            (channel.value.removeprefix("truth."),
             LoopPublisher(self, JointState, channel.topic, qos.LOOP, recording),
             cdr.JointStateCdr(entries, 0, 0, len(entries)))
            for channel, entries in truth_channels(self.plant)]
        task_names = self.robot.task_names
        self._task_channel = None if pose_holds(task_names) else (
            LoopPublisher(self, JointState, topics.TRUTH_TASK, qos.LOOP, recording),
            cdr.JointStateCdr(task_names, len(task_names)))
        joint_names = self.plant.joint_coordinate_names
        self._joint_states_cdr = cdr.JointStateCdr(joint_names, len(joint_names),
                                                   len(joint_names))
        self._joint_states_pub = self.create_publisher(JointState, topics.JOINT_STATES,
                                                       qos.JOINT_STATES)
        self._markers_pub = LoopPublisher(self, MarkerArray, topics.MARKERS, qos.LOOP,
                                          recording) if self.markers_every else None
        # measured force/torque sensor wrenches, published before the encoder state they go with
        self._wrench_channels = [
            (slice(6 * i, 6 * i + 6),
             LoopPublisher(self, WrenchStamped, topics.force_sensor_topic(name), qos.LOOP,
                           recording), cdr.WrenchStampedCdr(frame))
            for i, (name, frame) in enumerate(force_sensor_frames(self.robot))]
        self.diagnostics = Diagnostics(self, recording)
        command_reader = qos.LATEST if self.realtime else qos.COMMAND_READER
        self.create_subscription(
            JointState, topics.command_topic(self.plant.command_kind), self.on_command,
            command_reader, event_callbacks=SubscriptionEventCallbacks(
                incompatible_qos=self.on_incompatible_command_publisher))
        # ros2_control-style stampless commands (Float64MultiArray in actuator order)
        self._forward_sub = self.create_subscription(
            Float64MultiArray, topics.forward_command_topic(self.plant.command_kind),
            self.on_forward_command, command_reader,
            event_callbacks=SubscriptionEventCallbacks(
                incompatible_qos=self.on_incompatible_command_publisher))
        self._watchdog = self.create_timer(0.01, self.on_watchdog)
        unknown = sorted(set(self._awaited) - set(self._alive))
        if unknown:
            raise ConfigError(f"plant: parameter 'awaited_participants': {', '.join(unknown)} "
                              "not in 'participants'")

    def watch(self) -> None:
        """Watch the participants (read here, at construction: see ManagedNode.watch)."""
        # the other nodes of the graph, by name: one whose process is gone ends the run
        participants = declare(self, "participants", [], node_names,
                               "node names whose death ends the run")
        # our nodes announce themselves once they see this plant alive (announce_and_watch):
        # the run starts when these have, so a plant dying at any step is seen by every one
        # (a foreign participant need not announce itself; one that does is awaited too:
        # `_start_blockers`)
        self._awaited = declare(self, "awaited_participants", [], node_names,
                                "participants whose liveliness the run waits for")
        self.lost_participant: str | None = None
        self._alive = announce_and_watch(self, tuple(participants), self.on_gone)

    def on_incompatible_command_publisher(self, info: Any) -> None:
        """A command publisher this plant cannot hear (e.g. BEST_EFFORT): refuse it at once
        rather than time out waiting for its commands."""
        if not self.done.done():
            self.finish(ERROR, f"a command publisher's QoS is incompatible with the plant's "
                               f"RELIABLE reader (policy {info.last_policy_kind.name}): publish "
                               "commands RELIABLE (rclpy's default)")

    def on_gone(self, name: str, why: str) -> None:
        """A participant's process is gone: end the run with an error naming it (before
        configure, there is no run to report: the node is done). A real-time plant with a
        watchdog runs on: the dead node's commands go stale and the safe action takes over,
        as on a real control PC."""
        if not self.done.done():
            self.lost_participant = name
            if self.started and self._command_watchdog is not None:
                message = (f"t = {self.k * self.period_s:.6f} s: {name} {why}; the plant runs "
                           "on under its command watchdog")
                self.diagnostics.report(WARN, message, None, self.k * self.period_ns,
                                        log=False)
                print(f"[WARN] [plant]: {message}", file=sys.stderr, flush=True)
                return
            if not self.configured:
                self.get_logger().error(f"{name} {why} before the plant was configured")
                self.done.set_result(ERROR)
                return
            self.finish(ERROR, f"t = {self.k * self.period_s:.6f} s: {name} {why}")

    # -- lockstep -------------------------------------------------------------------------------
    def on_watchdog(self) -> None:
        """Start once active and the state has its subscribers; re-publish a state left
        unanswered (an inactive plant is paused: it neither steps nor times out)."""
        if self.done.done() or not self.active:
            return
        now = time.monotonic()
        if not self.started:
            blockers = self._start_blockers()
            if blockers and now >= self._next_wait_report_s:
                # said at a low rate, in the log only (a bag's bytes must not depend on it)
                self._next_wait_report_s = now + START_WAIT_REPORT_PERIOD_S
                self.get_logger().warning(
                    f"not started after {now - self._waiting_since_s:.0f} s, waiting for: "
                    + "; ".join(blockers))
            if not blockers:
                self.started = True
                self._wall_start = time.perf_counter()
                self._cpu_start = time.process_time()
                self.diagnostics.report(OK, "started", {
                    "steps": str(self.n_steps), "contract_version": CONTRACT_VERSION,
                    # (said in real time only: a lockstep bag keeps its bytes)
                    **({"timing": "realtime"} if self.realtime else {})})
                if self.paced is not None:
                    self.paced.set_result(True)
                else:
                    self.publish_state()
            return
        if self.realtime:
            return  # no re-sent states and no command timeout: the clock goes on regardless
        idle = now - self._last_progress
        if idle > self.command_timeout_s:
            self.finish(ERROR, f"no command for t = {self.k * self.period_s:.6f} s within "
                               f"{self.command_timeout_s:g} s (missing: "
                               f"{', '.join(self.assembler.missing())})")
        elif idle > self.resend_after_s * (self._resends + 1) and \
                not self._forward_sub.get_publisher_count():
            self._resends += 1
            self.state_pub.publish(self._state_data)

    def activate(self) -> None:
        """The run starts, or goes on, from now: no timeout counts the inactive time (nor
        does the wait before step 0)."""
        self._last_progress = time.monotonic()
        if not self.started:
            self._waiting_since_s = self._last_progress
            self._next_wait_report_s = self._last_progress + START_WAIT_REPORT_PERIOD_S

    def _markers_subscribers(self) -> int:
        pub = self._markers_pub
        return 0 if pub is None else pub.publisher.get_subscription_count()

    def _start_blockers(self) -> list[str]:
        """What the run still waits for before step 0, each a few words (none: it starts):
        the declared readers of the state, /diagnostics, /joint_states and the markers, the
        in-process recorder, and the participants not yet seen alive: every awaited one, and
        every other one that announces its liveliness (a publisher on its alive topic), since
        a node this plant never saw alive could die unseen, caught only by the command
        timeout."""
        blockers = [f"{what} {have} of {need}" for what, have, need in (
            ("state readers", self.state_pub.publisher.get_subscription_count(),
             self.min_state_subscribers),
            ("/diagnostics readers", self.diagnostics.publisher.get_subscription_count(),
             self.min_diagnostics_subscribers),
            ("/joint_states readers", self._joint_states_pub.get_subscription_count(),
             self.min_joint_states_subscribers),
            ("marker readers", self._markers_subscribers(), self.min_markers_subscribers))
            if have < need]
        if self._recording is not None and not self._recording.ready():
            blockers.append("the recorder's declared publishers")
        unseen = [name for name, alive in self._alive.items() if not alive and (
            name in self._awaited or self.count_publishers(topics.alive_topic(name)))]
        if unseen:
            blockers.append(f"participants not yet alive: {', '.join(unseen)}")
        return blockers

    @property
    def rejected_commands(self) -> int:
        """Command messages rejected so far (malformed, unknown names, NaN or inf)."""
        return self.pipeline.rejected + self.assembler.rejected

    def _report_rejection(self, reason: str) -> None:
        self.diagnostics.report(
            WARN, f"command at t = {self.k * self.period_s:.6f} s rejected: {reason}; holding "
                  "the last safe command", {"rejected_commands": str(self.rejected_commands)},
            self.k * self.period_ns)

    def on_command(self, msg: JointState) -> None:
        """Take one controller's command for the current step by actuator name; once every
        actuator has one, apply it and advance one period."""
        if not self.started or self.done.done() or not self.active:
            return  # (inactive: re-sent once active again, after resend_after_s)
        names = tuple(msg.name)
        conflict = self.assembler.claim(names)
        if conflict:
            self.finish(ERROR, f"t = {self.k * self.period_s:.6f} s: {conflict}")
            return
        stamp_ns = convert.stamp_ns(msg.header.stamp)
        if self.realtime:
            self._receive_latest(names, convert.as_numpy(msg.effort), stamp_ns // self.period_ns)
            return
        if stamp_ns != self.k * self.period_ns:
            return  # a stale duplicate (answer to a re-published state) or from the future
        self._take(names, convert.as_numpy(msg.effort))

    def on_forward_command(self, msg: Float64MultiArray) -> None:
        """Take a stampless command (every actuator, in the robot's order) as the answer to
        the state just published. Nothing tells an extra message from the next step's answer,
        so a controller sends exactly one per state; states are never re-published while
        such a publisher is matched (the answer to a re-sent state would be one extra)."""
        if not self.started or self.done.done() or not self.active:
            return  # (inactive: re-sent once active again, after resend_after_s)
        names = self.robot.actuator_names
        conflict = self.assembler.claim(names)
        if conflict:
            self.finish(ERROR, f"t = {self.k * self.period_s:.6f} s: {conflict}")
            return
        if self.realtime:  # the answer to the latest state
            self._receive_latest(names, convert.as_numpy(msg.data), self.k)
            return
        self._take(names, convert.as_numpy(msg.data))

    def _take(self, names: tuple[str, ...], values: np.ndarray) -> None:
        reason = self.assembler.add(names, values, self.pipeline.last_safe)
        if reason:
            self._report_rejection(reason)
        if not self.assembler.complete:
            return
        rejected = self.pipeline.rejected
        command = self.assembler.values
        if self._command_faults:
            command = self._faulty_command
            command[:] = self.assembler.values
            for event in self._command_faults.apply(self.k, command):
                assert self._faults_pub is not None
                self._faults_pub.publish(cdr.header(self.k * self.period_ns, event.text))
        applied = self.pipeline.push(command)
        self.assembler.start()
        if self.pipeline.rejected != rejected:
            self._report_rejection(self.pipeline.last_rejection)
        try:
            self.plant.step(applied, self.period_s)
        except PkmError as error:
            self.k += 1
            self.publish_state()
            self.finish(ERROR, f"t = {self.k * self.period_s:.6f} s: {error}")
            return
        self.k += 1
        self._last_progress = time.monotonic()
        self._resends = 0
        self.publish_state()
        if self.k >= self.n_steps:
            self.finish(OK, "done")

    # -- real time ------------------------------------------------------------------------------
    def _receive_latest(self, names: tuple[str, ...], values: np.ndarray, step: int) -> None:
        """A command message, through the command faults (lost, or held back n periods of
        the wall clock), to `_take_latest`."""
        if self._command_faults:
            source, event = self._command_faults.decide_message(names, step)
            if event is not None:
                assert self._faults_pub is not None
                self._faults_pub.publish(cdr.header(step * self.period_ns, event.text))
            if source == HELD:
                return
            if source != step:
                self._held_back.append((self.k + step - source, names, values.copy(), step))
                self._held_back.sort(key=lambda entry: entry[0])
                return
        self._take_latest(names, values, step)

    def _take_latest(self, names: tuple[str, ...], values: np.ndarray, step: int) -> None:
        """Keep a command as its actuators' latest (real time): one older than what they
        have, or for a state not yet published, is dropped; its arrival is classified by its
        delay from the deadline of the state it answers."""
        assert self.timing is not None
        indices = self.assembler.indices(names)
        if step > self.k or self.done.done() or (
                indices is not None and step <= int(self._command_step[indices].min())):
            return  # (after the end: the statistics are final)
        # (0 for the first command: the clock starts with it; >= 0: after a pause the grid
        # moved on, and an answer from before it is simply late)
        self.timing.record_arrival(COMMAND_TOPIC, 0 if not self._t0_ns else max(
            0, time.monotonic_ns() - (self._t0_ns + step * self.period_ns)))
        self.assembler.start()  # every message is a complete claim of its own actuators
        reason = self.assembler.add(names, values, self.pipeline.last_safe)
        if reason:
            self._report_rejection(reason)
        indices = self.assembler.indices(names)
        if indices is not None:
            if step > int(self._command_step.max()):
                self._answered_steps += 1
            self._command_step[indices] = step

    def run_paced(self, spin_once: Callable[[float], None],
                  progress: Callable[[int], None] | None = None) -> None:
        """The real-time loop, from ``paced`` to the end of the run.

        Args:
            spin_once: Runs the executor's callbacks for at most the given time [s] (the
                pacer's sleep: commands arrive while the plant waits for its deadline).
            progress: Called with the step reached about once a second.
        """
        assert self.timing is not None
        timing, period_ns = self.timing, self.period_ns
        pacer = Pacer(period_ns, sleep_s=spin_once)
        # the clock starts with the first command: as a drive is enabled once its controller
        # runs, and so that the graph's warm-up (first publishes, first law updates: tens of
        # ms) is not counted as missed deadlines
        self.publish_state()
        give_up_s = time.monotonic() + self.command_timeout_s
        resend_s = time.monotonic() + WARM_UP_RESEND_S
        while int(self._command_step.max()) < 0 and not self.done.done():
            now_s = time.monotonic()
            if now_s > give_up_s:
                self.finish(ERROR, f"no command for t = 0 within {self.command_timeout_s:g} s: "
                                   "the real-time clock never started")
                return
            if now_s > resend_s:  # state 0 or its answer lost (a fault at step 0)
                self.publish_state()
                resend_s = now_s + WARM_UP_RESEND_S
            spin_once(0.001)
        pacer.start()
        # the pacer's grid index 0 is step anchor_k (0; after a pause, the step it paused at)
        anchor_k = self.k
        self._t0_ns = pacer.wait_next().deadline_ns
        self._report_t0()
        # the run's wall and CPU time count from t0, as its deadlines do
        self._wall_start, self._cpu_start = time.perf_counter(), time.process_time()
        next_report_ns = self._t0_ns + TIMING_REPORT_PERIOD_NS
        while not self.done.done():
            wake = pacer.wait_next()
            if self.done.done():
                break  # a callback ended the run while the plant waited
            if not self.active:  # deactivated: paused until active again, on a new grid
                while not self.active and not self.done.done():
                    spin_once(0.01)
                pacer.start()
                anchor_k = self.k
                self._t0_ns = pacer.wait_next().deadline_ns - anchor_k * period_ns
                self._report_t0()
                continue
            if wake.missed_cycles:
                # late: the pacer did not wait, so no callback ran; without a turn of their
                # own, the commands (and this process's controller) would never come
                turn_end_ns = time.monotonic_ns() + period_ns // CALLBACK_SHARE_WHEN_LATE
                spin_once(0.0)
                while time.monotonic_ns() < turn_end_ns:
                    spin_once(0.0)
            cycle_start_ns = time.monotonic_ns()
            while self._held_back and self._held_back[0][0] <= self.k:  # delayed commands
                _, names, values, step = self._held_back.pop(0)
                self._take_latest(names, values, step)
            target = min(anchor_k + wake.index, self.n_steps)
            # the step whose state the oldest held command answers (-1: none yet, so that
            # the age at step k is k + 1)
            since = max(-1, int(self._command_step.min()))
            age = self.k - since
            command = self.assembler.values
            guard = self._command_watchdog
            first_k = self.k
            try:
                while self.k < target:  # more than one step: cycles skipped, command held
                    # checked at every step: a command held over skipped cycles ages too
                    if guard is not None and not guard.tripped and guard.check(
                            self.k * self.period_s, command, (self.k - since) * self.period_s):
                        self._engage_safe_action(guard.reason)
                    if guard is not None and guard.tripped:
                        assert self._safe_action is not None
                        self.plant.step(self._safe_action.command(self.k * self.period_s,
                                                                  self.plant.measure()),
                                        self.period_s)
                    else:
                        self.plant.step(self.pipeline.push(command), self.period_s)
                    self.k += 1
            except PkmError as error:
                self.k += 1
                self.publish_state()
                self.finish(ERROR, f"t = {self.k * self.period_s:.6f} s: {error}")
                break
            self.publish_state()
            now_ns = time.monotonic_ns()
            # (the cycles missed past the run's last step were never due)
            missed = min(wake.missed_cycles, max(0, self.k - first_k - 1))
            timing.record_cycle(wake.latency_ns, now_ns - cycle_start_ns, age, missed,
                                cycle_start_ns)
            if missed and pacer.should_report_overrun(now_ns):
                message = (f"t = {self.k * self.period_s:.6f} s: overrun, {missed} "
                           "cycles missed: skipped ahead, the held command integrated over them")
                self.diagnostics.report(WARN, message, None, self.k * period_ns, log=False)
                # not rclpy's logger: its first call looks up its caller's source (0.2 s)
                print(f"[WARN] [plant]: {message}", file=sys.stderr, flush=True)
            if now_ns >= next_report_ns:
                next_report_ns += TIMING_REPORT_PERIOD_NS
                self.diagnostics.report(OK, "timing", {
                    **timing.diagnostics(), T0_KEY: str(self._t0_ns)},
                                        self.k * period_ns, TIMING_STATUS)
                if progress is not None:
                    progress(self.k)
            while self.at_step and self.k >= self.at_step[0][0]:
                self.at_step.pop(0)[1]()
            if self.k >= self.n_steps:
                timing.lost(COMMAND_TOPIC, self.n_steps - self._answered_steps)
                timing.record_pacing(pacer)
                self.finish(OK, "done")

    def _report_t0(self) -> None:
        """Say when step 0's deadline is (status `plant/timing`), so that the controllers
        can class their arrivals on the same grid (`pkm_ros.core.timing.ReceiverArrivals`)."""
        self.diagnostics.report(OK, "timing", {T0_KEY: str(self._t0_ns)},
                                self.k * self.period_ns, TIMING_STATUS)

    def _engage_safe_action(self, reason: str) -> None:
        """The watchdog tripped: latch the safe action at the present encoder reading, and
        say so once (on /diagnostics, recorded, and on stderr)."""
        assert self._safe_action is not None
        t_s = self.k * self.period_s
        self._safe_action.reset(t_s, self.plant.measure())
        kind = self._safe_action.config.kind
        message = f"watchdog: {reason}; safe action {kind} to the end of the run"
        self.diagnostics.report(WARN, message, {"safe_action": kind, "at_s": repr(t_s)},
                                self.k * self.period_ns, SAFE_ACTION_STATUS, log=False)
        print(f"[WARN] [plant]: {message}", file=sys.stderr, flush=True)

    def publish_state(self) -> None:
        """Publish encoder state, truth and (decimated) /clock, /joint_states and the markers
        stamped t_k."""
        t_ns = self.k * self.period_ns
        measurement = self.plant.measure()
        for part, publisher, writer in self._wrench_channels:
            publisher.publish(writer.serialize(t_ns, measurement.wrench[part]))
        self._state_data = self._state_cdr.serialize(t_ns, measurement.position,
                                                 measurement.velocity, measurement.current)
        self.state_pub.publish(self._state_data)
        truth = self.plant.truth()
        self.actuators_pub.publish(self._actuators_cdr.serialize(
            t_ns, truth.actuator_position, truth.actuator_velocity, truth.actuator_effort))
        self.pose_pub.publish(self._pose_cdr.serialize(t_ns, truth.task_position))
        self.twist_pub.publish(self._twist_cdr.serialize(t_ns, truth.task_velocity))
        for field, publisher, writer in self._truth_channels:
            publisher.publish(writer.serialize(t_ns, effort=getattr(truth, field)))
        if self._task_channel is not None:
            publisher, writer = self._task_channel
            publisher.publish(writer.serialize(t_ns, position=truth.task_position))
        for event in self.plant.pop_events():
            self.diagnostics.report(WARN, f"t = {t_ns * 1e-9:.6f} s: {event}", None, t_ns)
        # decimated topics go out when k crosses a multiple of their decimation (in lockstep
        # k is one; a real-time plant that skipped cycles can step over it)
        last, k = self._published_k, self.k
        self._published_k = k
        if last < k < self.n_steps:
            self._states_published += 1
        if k // self.clock_every != last // self.clock_every or k >= self.n_steps:
            self.clock_pub.publish(self._clock_cdr.serialize(t_ns))
        if self.joint_states_every and (k // self.joint_states_every !=
                                        last // self.joint_states_every or k >= self.n_steps):
            position, velocity = self.plant.joint_coordinates()
            self._joint_states_pub.publish(self._joint_states_cdr.serialize(
                t_ns, position, velocity))
        if self._markers_pub is not None and (k // self.markers_every !=
                                              last // self.markers_every or k >= self.n_steps):
            view = self.plant.mechanism_view()
            if view is not None:
                self._markers_pub.publish(serialize_markers(t_ns, view))

    def finish(self, level: bytes, message: str) -> None:
        """Report the end of the run (with its summary) and complete ``done``. The summary
        holds sim-time figures only, so a bag of the run is the same bytes every time (the
        wall and CPU times go to ``outcome``, printed for a supervisor)."""
        self.diagnostics.report(level, message, {
            "final_stamp_ns": str(self.k * self.period_ns),
            "steps": str(self.k),
            "rejected_commands": str(self.rejected_commands),
            "max_loop_closure_gap_m": repr(float(self.plant.max_loop_closure_gap_m)),
            **({LOST_PARTICIPANT: self.lost_participant} if self.lost_participant else {}),
            # real time: the steps a command answered (the others held an older one) and the
            # timing statistics (wall-clock figures: a real-time bag is not reproducible)
            **({"answered_steps": str(self._answered_steps),
                PUBLISHED_STATES_KEY: str(self._states_published),
                "timing": json.dumps(self.timing.summary())} if self.timing else {}),
            **({"safe_action_at_s": repr(self._command_watchdog.tripped_at_s),
                "safe_action_reason": self._command_watchdog.reason}
               if self._command_watchdog is not None and self._command_watchdog.tripped
               else {}),
            **self.plant.summary(),
        }, self.k * self.period_ns)
        self.outcome = (level, message, time.perf_counter() - self._wall_start,
                        time.process_time() - self._cpu_start)
        if not self.done.done():
            self.done.set_result(level)

    def finish_before_exit(self) -> None:
        """Print the outcome for a supervising process, then let every reader acknowledge
        the last samples before the process exits."""
        if self.outcome is not None:
            level, message, wall, cpu = self.outcome
            print(OUTCOME_TAG + json.dumps({
                "ok": level == OK, "message": message, "steps": self.k, "wall_s": wall,
                "cpu_s": cpu, "timing": None if self.timing is None else self.timing.summary()}),
                  flush=True)
        # A run that ended before it started (a refused publisher) may end before its readers
        # matched: the end status is TRANSIENT_LOCAL, so they still get it once they do. A run
        # that started had them all, and one that lost a participant never will again (the
        # survivors leave as soon as they read the end): neither waits.
        if not self.started and self.lost_participant is None:
            deadline = time.monotonic() + READERS_AT_EXIT_WAIT_S
            while self.diagnostics.publisher.get_subscription_count() < \
                    self.min_diagnostics_subscribers and time.monotonic() < deadline:
                time.sleep(0.01)
        # After a loss the dead node's reader stays matched, and never acknowledges, until its
        # DDS lease ends (20 s), so the acknowledgements below get a short budget. The
        # survivors leave once they have read the end: until they have (at most
        # SURVIVORS_AT_EXIT_WAIT_S), the end status stays deliverable. (Measured: with 0.5 s
        # alone, the recorder missed it in 2 of 10 runs whose controller was killed at step 0,
        # and ended 1-2 s later on "plant exited", exit status 4.)
        if self.lost_participant is not None:
            deadline = time.monotonic() + SURVIVORS_AT_EXIT_WAIT_S
            while self.diagnostics.publisher.get_subscription_count() > 1 and \
                    time.monotonic() < deadline:
                time.sleep(0.01)
            if self.diagnostics.publisher.get_subscription_count() <= 1:
                return  # the survivors have left: only the dead node's readers remain
        wait_for_acks((self.diagnostics.publisher, self.state_pub.publisher,
                       self.actuators_pub.publisher, self.pose_pub.publisher,
                       self.twist_pub.publisher, self.clock_pub.publisher,
                       *(() if self._markers_pub is None else (self._markers_pub.publisher,)),
                       *(channel[1].publisher for channel in self._truth_channels),
                       *(channel[1].publisher for channel in self._wrench_channels),
                       *(() if self._task_channel is None else
                         (self._task_channel[0].publisher,))),
                      ACK_BUDGET_AFTER_LOSS_S if self.lost_participant else ACK_BUDGET_S)


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run pkm_ros plant``."""
    return spin_node(PlantNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
