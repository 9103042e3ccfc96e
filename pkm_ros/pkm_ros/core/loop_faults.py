"""The receivers of one run's faults (`pkm_ros.core.faults`): the plant's per controller on
the commands, each controller's on its encoder state; in lockstep on each step's value, in
real time on each message as it arrives.

The core loop and the nodes use these same objects at the same points (the plant: on the
assembled command, ahead of the CommandPipeline; a controller: on the state it got, ahead
of its law), so a run with faults stays bit-identical across layouts.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from pkm_ros.core.experiment import Experiment
from pkm_ros.core.faults import FaultEvent, ReceiverFaults
from pkm_ros.core.types import Measurement


class CommandFaults:
    """The plant's receivers of the command topic, one per controller that has faults.

    Attributes:
        events: Every fault that acted, in step order (all controllers).
    """

    def __init__(self, experiment: Experiment, actuator_names: Sequence[str]) -> None:
        """Args:
            experiment: The run (its faults, seed, controllers and rate).
            actuator_names: The robot's actuators, in command order.
        """
        self._receivers: list[tuple[np.ndarray, ReceiverFaults]] = []
        self._by_actuator: dict[str, ReceiverFaults] = {}
        for spec in experiment.controller_specs():
            names = spec.actuators or tuple(actuator_names)
            receiver = ReceiverFaults.for_receiver(
                experiment.faults, "command", spec.name, experiment.period_ns,
                experiment.fault_seed, len(names))
            if receiver.fault_indices:
                indices = np.array([list(actuator_names).index(n) for n in names], dtype=int)
                self._receivers.append((indices, receiver))
                self._by_actuator.update((name, receiver) for name in names)
        self.events: list[FaultEvent] = []

    def __bool__(self) -> bool:
        return bool(self._receivers)

    def apply(self, k: int, command: np.ndarray) -> list[FaultEvent]:
        """Replace, in place, each faulty controller's part of step k's ``command`` by what
        the plant uses instead (held or delayed); return the events of step k."""
        acted = []
        for indices, receiver in self._receivers:
            command[indices] = receiver.apply(k, command[indices])
            if receiver.last_event is not None:
                acted.append(receiver.last_event)
        self.events += acted
        return acted


    def decide_message(self, names: Sequence[str], step: int) -> tuple[int, FaultEvent | None]:
        """Real time: what becomes of a command message for ``names`` answering state
        ``step``: the step it is then taken as (``step`` itself: on time; HELD: lost; an
        earlier step k - n: held back n periods, its stamp kept) and the event, if a fault
        acted. A message for a step already decided (a repeat) passes untouched."""
        receiver = self._by_actuator.get(names[0]) if names else None
        if receiver is None or step <= receiver.last_step:
            return step, None
        source = receiver.decide(step)
        if receiver.last_event is not None:
            self.events.append(receiver.last_event)
        return source, receiver.last_event


class StateFaults:
    """One controller's receiver of the encoder state (position, and velocity and current
    where the drives report them, under one decision per step).

    Built at the first state, whose reading is the value held before any: a controller that
    misses its first states computes from the start pose, not from zeros.
    """

    def __init__(self, experiment: Experiment, node: str) -> None:
        """Args:
            experiment: The run.
            node: The controller's name.
        """
        self._experiment, self._node = experiment, node
        self._receiver: ReceiverFaults | None = None
        self.active = any(spec.receiver_topic == "state" and spec.node in (None, node)
                          for spec in experiment.faults)
        self.events: list[FaultEvent] = []
        self.last_event: FaultEvent | None = None

    def _receiver_of(self, width: int, initial: np.ndarray | None = None) -> ReceiverFaults:
        """The receiver, built at the first state (``initial``: the value held before it)."""
        if self._receiver is None:
            e = self._experiment
            self._receiver = ReceiverFaults.for_receiver(
                e.faults, "state", self._node, e.period_ns, e.fault_seed, width, initial)
        return self._receiver

    def decide_message(self, k: int) -> int:
        """Real time: which state the controller takes when the state of step k comes: k
        itself, HELD (k is lost) or k - n (k is held back and the one of step k - n, which
        came n periods ago, is taken now). A repeat of a step already decided gives k."""
        self.last_event = None
        if not self.active:
            return k
        receiver = self._receiver_of(1)  # (decisions only: the messages are not kept here)
        if k <= receiver.last_step:
            return k
        source = receiver.decide(k)
        self.last_event = receiver.last_event
        if self.last_event is not None:
            self.events.append(self.last_event)
        return source

    def apply(self, k: int, measurement: Measurement) -> Measurement:
        """The measurement the controller uses at step k given the one it got (the same
        object when no fault acts, else a new one)."""
        if not self.active:
            return measurement
        fields = [measurement.position, measurement.velocity, measurement.current]
        present = [f for f in fields if f is not None]
        packed = np.concatenate(present)
        receiver = self._receiver_of(packed.size, packed)
        used = receiver.apply(k, packed)
        self.last_event = receiver.last_event
        if self.last_event is None:
            return measurement
        self.events.append(self.last_event)
        parts, start = [], 0
        for f in fields:
            if f is None:
                parts.append(None)
            else:
                parts.append(used[start:start + f.size])
                start += f.size
        return Measurement(position=parts[0], velocity=parts[1], current=parts[2],
                           wrench=measurement.wrench)
