"""Controller node: one control scheme of pkm_ros.core.controllers on the loop topics.

For the encoder state stamped t_k it waits until the joint reference for t_k has arrived,
calls ``update(t_k, measurement, reference)`` and publishes the command stamped t_k, naming
the actuators it owns. Gains are ROS parameters, validated by the scheme's config loader on
every change; they are those of the scheme in force from t = 0 (an experiment's ``switches``
to other schemes take theirs from the experiment). An experiment with several controllers
(``controllers:``) runs one node per entry; ``controller_name`` picks the entry (by default
the node's name; an experiment with a single controller needs none).

In real time it answers the newest state it has and classes the arrivals of the states and
of the reference chunks on the plant's deadline grid (`arrival_topics`), which the plant
announces in its ``plant/timing`` status.
"""

from __future__ import annotations

import array
import json
import time
from typing import Any

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import WrenchStamped
from rcl_interfaces.msg import SetParametersResult
from rclpy.parameter import Parameter
from std_msgs.msg import Header

from pkm_interfaces_py import cdr, convert, qos, topics
from pkm_ros.core.controllers import check_subset, load_scheme, with_switches
from pkm_ros.core.controllers.slot import ControllerSlot
from pkm_ros.core.controllers.switching import SwitchingController, SwitchRefusedError
from pkm_ros.core.errors import ConfigError, PkmError
from pkm_ros.core.experiment import ControllerSpec, Experiment
from pkm_ros.core.faults import HELD
from pkm_ros.core.loop_faults import StateFaults
from pkm_ros.core.plant.assembly import force_sensor_frames
from pkm_ros.core.robots import load_robot
from pkm_ros.core.robots.subset import RobotSubset
from pkm_ros.core.timing import ReceiverArrivals, missing_chunks
from pkm_ros.core.types import Measurement, Reference
from pkm_ros.nodes.common import (
    ARRIVALS_TAG,
    ERROR,
    PUBLISHED_STATES_KEY,
    T0_KEY,
    TIMING_STATUS,
    Diagnostics,
    LoopPublisher,
    Recording,
    declare_experiment,
    die_of_kill,
    end_when_plant_gone,
    finish_with_plant,
    kill_time_ns,
    spin_node,
)
from pkm_ros.nodes.lifecycle import ManagedNode
from pkm_ros.nodes.parameters import at_least, declare, required


def controller_spec(experiment: Experiment, name: str) -> ControllerSpec:
    """The experiment's controller named ``name`` (its only one, whatever the name).

    Raises:
        ConfigError: Several controllers and none of that name.
    """
    specs = experiment.controller_specs()
    if len(specs) == 1:
        return specs[0]
    for spec in specs:
        if spec.name == name:
            return spec
    raise ConfigError(f"controller_name: experiment {experiment.name} has no controller "
                      f"{name!r} (its controllers: {', '.join(s.name for s in specs)})")


class ControllerNode(ManagedNode):
    """rclpy adapter around a core Controller; a managed node (`pkm_ros.nodes.lifecycle`)
    that answers states only while active."""

    def __init__(self, scheme: str | None = None, recording: Recording | None = None,
                 name: str | None = None, **kwargs: Any) -> None:
        self._scheme_name, self._recording = scheme, recording
        super().__init__(name or (f"{scheme}_controller" if scheme else "controller"), **kwargs)
        # registered once: a configure again must not stack a second one
        self.add_on_set_parameters_callback(self.on_set_parameters)

    def watch(self) -> None:
        """Announce liveliness; end when the plant is gone."""
        end_when_plant_gone(self, self.done)

    def configure(self) -> None:
        """Read the experiment and the gains, build the law, create the loop's endpoints."""
        scheme, recording = self._scheme_name, self._recording
        experiment = declare_experiment(self)
        spec = controller_spec(experiment, declare(self, "controller_name", self.get_name(),
                                                   required("a controller of the experiment")))
        scheme = declare(self, "scheme", scheme or spec.scheme, required("a control scheme"))
        check_subset(spec)
        robot = load_robot(experiment.robot)
        self.robot = robot if spec.actuators is None else RobotSubset(robot, spec.actuators)
        self.scheme = load_scheme(scheme)
        gains = dict(spec.gains) if scheme == spec.scheme else {}
        config = self.scheme.config_from_mapping(gains, f"{scheme}.gains", self.robot)
        defaults = self.scheme.config_to_mapping(config)
        self._gain_keys = list(defaults)
        for key, value in defaults.items():  # dynamically typed: the scheme's loader checks them
            declare(self, key, value)
        config = self.scheme.config_from_mapping(self._gain_parameters(), scheme, self.robot)
        self.controller = self.scheme(self.robot, config, experiment.period_s)
        # the experiment's switches to other schemes (their gains from its YAML, not parameters)
        self.law = with_switches(self.controller, spec, self.robot, experiment.period_s)
        names = self.robot.actuator_names
        self.slot = ControllerSlot(spec.name, self.law,
                                   np.array([robot.actuator_names.index(n) for n in names]),
                                   names, robot.n_actuators)
        self._switch_events: LoopPublisher | None = None
        if isinstance(self.law, SwitchingController):
            self._stage = 0
            self._switch_events = LoopPublisher(self, Header,
                                                topics.switch_events_topic(spec.name), qos.LOOP,
                                                recording)
            self._request_switch(declare(self, "switch", ""))

        self.period_ns = experiment.period_ns
        self.final_stamp_ns = experiment.n_steps * experiment.period_ns
        self._references: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        self._pending: tuple[int, np.ndarray, np.ndarray | None, np.ndarray | None] | None = None
        self._answered_ns = -1
        self._command_cdr = cdr.JointStateCdr(names, 0, 0, len(names))
        self._command_data = b""
        self._measurement = Measurement(position=np.zeros(robot.n_actuators))
        # lockstep faults on the encoder state, applied here ahead of the law as the core
        # loop does; what acted goes out on /pkm/faults (and into the bag)
        self._state_faults = StateFaults(experiment, spec.name)
        self._kill_at_ns = kill_time_ns(experiment, spec.name)
        self._realtime = experiment.timing == "realtime"
        self._held_back: dict[int, Any] = {}  # real time: delayed states by stamp [ns]
        # real time: the arrivals of the states and references, classed on the plant's grid
        self._arrivals = ReceiverArrivals(self.period_ns) if self._realtime else None
        self._arrival_topics: dict[str, Any] | None = None
        self._arrivals_of = spec.name  # the prefix of its topics' keys
        self._state_key = f"{spec.name}: state"
        self._chunks: dict[str, list[tuple[int, int]]] = {}  # topic -> (first step, points)
        self._n_reference_points = experiment.n_steps + 1
        if self._realtime:
            self.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, self.on_plant_timing,
                                     qos.DIAGNOSTICS)
        self._faults_pub = LoopPublisher(self, Header, topics.FAULTS, qos.LOOP, recording) \
            if self._state_faults.active else None
        self.command_pub = LoopPublisher(self, convert.JointState,
                                         topics.command_topic(robot.command_kind), qos.LOOP,
                                         recording)
        self.diagnostics = Diagnostics(self, recording)
        state_names = self.law.internal_state_names()
        self._state_cdr = cdr.JointStateCdr(state_names, len(state_names)) if state_names else None
        self.state_pub = LoopPublisher(self, convert.JointState, topics.CONTROLLER_STATE,
                                       qos.LOOP, recording) if state_names else None
        self.create_subscription(convert.JointState, topics.ENCODER_STATE, self.on_state,
                                 qos.LATEST if experiment.timing == "realtime" else qos.LOOP)
        self.create_subscription(convert.JointTrajectory, topics.REFERENCE_JOINT,
                                 self.on_reference, qos.LOOP)
        self._task_references: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] | None = None
        if self.law.uses_task_reference:
            self._task_references = {}
            self.create_subscription(convert.JointTrajectory, topics.REFERENCE_TASK,
                                     self.on_task_reference, qos.LOOP)
        self._wrenches: dict[int, tuple[np.ndarray, set[int]]] | None = None
        if self.law.uses_wrench:
            sensors = force_sensor_frames(robot)
            if not sensors:
                raise ConfigError(f"{scheme}: needs a force/torque sensor and robot "
                                  f"{robot.name} has none (plant.sensors.force_torque)")
            self._wrenches = {}
            for i, (sensor, _) in enumerate(sensors):
                self.create_subscription(
                    WrenchStamped, topics.force_sensor_topic(sensor),
                    lambda msg, i=i: self.on_wrench(i, msg), qos.LOOP)
            self._n_sensors = len(sensors)
        finish_with_plant(self, self.done)
        # Readers of the commands that must hear the first one (the plant, a recorder in
        # another process): a VOLATILE reader gets only what is written after this writer
        # matched it, and the writer's side of a match can lag the reader's.
        self.min_command_subscribers = declare(self, "min_command_subscribers", 1, at_least(0))
        self._first_command_timer: Any = None

    # -- gains as parameters ----------------------------------------------------------------------
    def _gain_parameters(self, changes: list[Parameter] | None = None) -> dict[str, Any]:
        """Current gain parameters as a config mapping, with ``changes`` applied."""
        values = {name: self.get_parameter(name).value for name in self._gain_keys}
        for change in changes or []:
            if change.name in values:
                values[change.name] = change.value
        return {k: list(v) if isinstance(v, (list, tuple, array.array)) else v
                for k, v in values.items()}

    def _request_switch(self, request: Any) -> None:
        """Schedule the switch a ``switch`` parameter asks for: ``STAGE@T_S`` (a stage of the
        experiment's switches by index or scheme, and a sim time [s]); "" asks for none.

        Raises:
            ConfigError: Malformed, or refused (`SwitchingController.request`).
        """
        assert isinstance(self.law, SwitchingController)
        if not isinstance(request, str):
            raise ConfigError(f"{self.get_name()}: parameter 'switch' expects STAGE@T_S, got "
                              f"{request!r}")
        if not request:
            return
        stage, at, t_s = request.partition("@")
        try:
            when = float(t_s)
        except ValueError:
            when = None
        if not at or when is None:
            raise ConfigError(f"{self.get_name()}: parameter 'switch' expects STAGE@T_S (e.g. "
                              f"affpd@0.2), got {request!r}")
        try:
            self.law.request(self.law.stage_index(stage.strip()), when)
        except SwitchRefusedError as error:
            raise ConfigError(f"{self.get_name()}: parameter 'switch': {error}") from None

    def on_set_parameters(self, changes: list[Parameter]) -> SetParametersResult:
        """Validate new gains with the scheme's loader and apply them only if valid; schedule
        a requested switch (``switch``), or say why it cannot be. Before configure, the new
        values are what configure reads."""
        if not hasattr(self, "slot"):
            return SetParametersResult(successful=True)
        try:
            for change in changes:
                if change.name == "switch" and self._switch_events is not None:
                    self._request_switch(change.value)
            config = self.scheme.config_from_mapping(self._gain_parameters(changes),
                                                     self.scheme.scheme, self.robot)
            self.controller.set_config(config)
        except PkmError as error:
            return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    # -- lockstep -------------------------------------------------------------------------------
    def _command_readers_matched(self) -> bool:
        """Whether the declared command readers have matched; until then retry every 10 ms."""
        if self.command_pub.publisher.get_subscription_count() >= self.min_command_subscribers:
            if self._first_command_timer is not None:
                self.destroy_timer(self._first_command_timer)
                self._first_command_timer = None
            return True
        if self._first_command_timer is None:
            self._first_command_timer = self.create_timer(0.01, self._try_update)
        return False

    def on_state(self, msg: convert.JointState) -> None:
        """Queue the state; answer a re-published one from the cached command."""
        t_ns = convert.stamp_ns(msg.header.stamp)
        if self._kill_at_ns is not None and t_ns >= self._kill_at_ns:
            die_of_kill(self.get_name(), t_ns)
        if t_ns == self._answered_ns:
            self.command_pub.publish(self._command_data)
            return
        if t_ns < self._answered_ns or t_ns >= self.final_stamp_ns:
            return
        velocity = convert.as_numpy(msg.velocity) if len(msg.velocity) else None
        current = convert.as_numpy(msg.effort) if len(msg.effort) else None
        state = (t_ns, convert.as_numpy(msg.position).copy(), velocity, current)
        if self._realtime and self._state_faults.active:
            state = self._state_through_faults(state)
            if state is None:
                return  # lost on its way, or held back: no answer now
        if self._arrivals is not None:
            self._arrivals.arrived(self._state_key, state[0] // self.period_ns,
                                   time.monotonic_ns())
        self._pending = state
        self._try_update()

    def _state_through_faults(self, state: tuple[int, np.ndarray, np.ndarray | None,
                                                 np.ndarray | None]
                              ) -> tuple[int, np.ndarray, np.ndarray | None,
                                         np.ndarray | None] | None:
        """Real time: the state the controller takes now, given the one that came (itself,
        none: lost or held back, or the one held back n periods ago)."""
        t_ns = state[0]
        source = self._state_faults.decide_message(t_ns // self.period_ns)
        event = self._state_faults.last_event
        if event is not None and self._faults_pub is not None:
            self._faults_pub.publish(cdr.header(t_ns, event.text))
        if source * self.period_ns == t_ns:
            return state
        if source == HELD:
            return None
        self._held_back[t_ns] = state
        taken = self._held_back.pop(source * self.period_ns, None)
        _drop_before(source * self.period_ns, self._held_back)  # their turn will not come
        return taken

    def _chunk_arrived(self, topic: str, msg: convert.JointTrajectory) -> None:
        """Real time: count a reference chunk, from the deadline of its first point."""
        if self._arrivals is None:
            return
        first = convert.stamp_ns(msg.header.stamp) // self.period_ns
        key = f"{self._arrivals_of}: {topic}"
        self._arrivals.arrived(key, first, time.monotonic_ns())
        self._chunks.setdefault(key, []).append((first, len(msg.points)))

    def on_plant_timing(self, msg: DiagnosticArray) -> None:
        """Real time: take the plant's deadline of step 0 from its timing status."""
        assert self._arrivals is not None
        for status in msg.status:
            if status.name != TIMING_STATUS:
                continue
            for entry in status.values:
                if entry.key == T0_KEY and int(entry.value) != self._arrivals.t0_ns:
                    self._arrivals.set_t0(int(entry.value))

    def arrival_topics(self) -> dict[str, Any] | None:
        """Real time, once the plant has reported the end of the run: this controller's
        arrivals (`TimingStats.summary`'s ``topics``: received, late, too late, lost, latency
        from the deadline) of the encoder state and of the reference chunks, keyed
        ``"NAME: state"``, ``"NAME: reference"`` (and ``"NAME: task reference"``). A state
        the plant published and this controller never took (overwritten in its reader, or
        dropped by a fault) is lost; a chunk is lost if its points never came. None in
        lockstep or before the end."""
        if self._arrivals is None:
            return None
        if self._arrival_topics is None:
            published = getattr(self, "run_end_values", {}).get(PUBLISHED_STATES_KEY)
            if published is None:
                return None
            stats = self._arrivals.stats
            stats.lost(self._state_key, max(0, int(published) -
                                            stats.received(self._state_key)))
            for key in (f"{self._arrivals_of}: reference",
                        *([f"{self._arrivals_of}: task reference"]
                          if self._task_references is not None else [])):
                stats.lost(key, missing_chunks(self._chunks.get(key, []),
                                               self._n_reference_points))
            self._arrival_topics = stats.summary()["topics"]
        return self._arrival_topics

    def finish_before_exit(self) -> None:
        """Real time: print the arrivals for a supervising process."""
        arrivals = self.arrival_topics()
        if arrivals is not None:
            print(ARRIVALS_TAG + json.dumps(arrivals), flush=True)

    def on_reference(self, msg: convert.JointTrajectory) -> None:
        """Store the chunk's points by stamp."""
        self._chunk_arrived("reference", msg)
        for t_ns, q, q_dot, q_ddot in convert.chunk_points(msg):
            if t_ns > self._answered_ns:
                self._references[t_ns] = (q, q_dot, q_ddot)
        self._try_update()

    def on_task_reference(self, msg: convert.JointTrajectory) -> None:
        """Store the task chunk's points by stamp (schemes that use the task reference)."""
        assert self._task_references is not None
        self._chunk_arrived("task reference", msg)
        for t_ns, X, X_dot, X_ddot in convert.chunk_points(msg):
            if t_ns > self._answered_ns:
                self._task_references[t_ns] = (X, X_dot, X_ddot)
        self._try_update()

    def on_wrench(self, sensor: int, msg: WrenchStamped) -> None:
        """Store force sensor ``sensor``'s wrench by stamp."""
        assert self._wrenches is not None
        t_ns = convert.stamp_ns(msg.header.stamp)
        if t_ns <= self._answered_ns:
            return
        values, seen = self._wrenches.setdefault(t_ns, (np.zeros(6 * self._n_sensors), set()))
        force, torque = msg.wrench.force, msg.wrench.torque
        values[6 * sensor:6 * sensor + 6] = (force.x, force.y, force.z,
                                             torque.x, torque.y, torque.z)
        seen.add(sensor)
        self._try_update()

    def activate(self) -> None:
        """Answer the state that came while inactive, if any."""
        self._try_update()

    def _try_update(self) -> None:
        if not self.active or self._pending is None or self._pending[0] not in self._references:
            return
        if self._answered_ns < 0 and not self._command_readers_matched():
            return
        tasks = self._task_references
        if tasks is not None and self._pending[0] not in tasks:
            return
        wrenches = self._wrenches
        if wrenches is not None and len(wrenches.get(self._pending[0], ((), ()))[1]) < \
                self._n_sensors:
            return
        t_ns, position, velocity, current = self._pending
        self._pending = None
        _drop_before(t_ns, self._references, self._task_references, self._wrenches)
        q, q_dot, q_ddot = self._references.pop(t_ns)
        reference = Reference(position=q, velocity=q_dot, acceleration=q_ddot)
        if tasks is not None:
            (reference.task_position, reference.task_velocity,
             reference.task_acceleration) = tasks.pop(t_ns)
        self._measurement.position = position
        self._measurement.velocity = velocity
        self._measurement.current = current
        if wrenches is not None:
            self._measurement.wrench = wrenches.pop(t_ns)[0]
        # (real time: a state fault acted when the state came, `on_state`)
        measurement = self._measurement if self._realtime else \
            self._state_faults.apply(t_ns // self.period_ns, self._measurement)
        event = None if self._realtime else self._state_faults.last_event
        if event is not None and self._faults_pub is not None:
            self._faults_pub.publish(cdr.header(t_ns, event.text))
        try:
            u = self.slot.update(t_ns * 1e-9, measurement, reference)
        except PkmError as error:
            self.diagnostics.report(ERROR, f"t = {t_ns * 1e-9:.6f} s: {error}", t_ns=t_ns)
            return
        self._command_data = self._command_cdr.serialize(t_ns, effort=u)
        self.command_pub.publish(self._command_data)
        self._answered_ns = t_ns
        if self._switch_events is not None and self.law.active != self._stage:
            self._stage = self.law.active
            self._switch_events.publish(cdr.header(t_ns, str(self._stage)))
        if self.state_pub is not None and self._state_cdr is not None:
            self.state_pub.publish(self._state_cdr.serialize(
                t_ns, position=self.law.internal_state()))



def _drop_before(t_ns: int, *by_stamp: dict[int, Any] | None) -> None:
    """Forget what came for stamps before ``t_ns``: states a real-time plant published while
    this controller was busy, never to be answered (in lockstep there are none). The dicts
    are filled in stamp order, so the stale ones come first."""
    for values in by_stamp:
        while values and next(iter(values)) < t_ns:
            del values[next(iter(values))]


def main(args: list[str] | None = None, scheme: str | None = None) -> int:
    """Entry point of ``ros2 run pkm_ros controller --ros-args -p scheme:=NAME``."""
    return spin_node(lambda: ControllerNode(scheme), args)


# ``ros2 run pkm_ros <scheme>_controller``, one per scheme of the registry, is `main` with that
# scheme: see pkm_ros.nodes.scheme_executables.


if __name__ == "__main__":
    raise SystemExit(main())
