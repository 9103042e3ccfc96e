"""Fault injection: what a user asks to break in the loop (messages dropped or delayed, a
controller frozen, a node killed), read strictly from an experiment's ``faults:`` list or a
``--fault`` option, and the per-receiver decision of what each step's receiver uses instead.

A real control stack loses and delays packets and has tasks that stall; a controller's
robustness to them is part of what a run measures. In lockstep timing the plant waits for
the command of step k, so a fault cannot stop a message (the loop would deadlock): every
fault acts at the RECEIVER, which gets every message and, at a faulty step, uses another
one. A fault acts on what the receiver got, ahead of what processes it (on the plant, the
CommandPipeline's validation and ``command_delay_steps``). The loop topics and receivers:

- ``command`` (controller -> plant): the plant;
- ``state`` (encoder state, plant -> controller): the controller.

Semantics at step k (stamp t_k = k Ts), in lockstep:

- ``drop`` (``probability`` p): with probability p the step's message is lost and the
  receiver uses the value it used at step k - 1 (held; ``initial``, zeros for a command,
  before the first step). The plant applies its held (stale) command; the controller
  computes from the previous measurement it used.
- ``delay`` (``steps`` n): the receiver uses the message of step k - n, its stamp kept (the
  message is the k - n one), or the held value while k - n < 0.
- ``freeze`` (``ms`` T, from ``at_s``): the controller's commands of the steps in
  [at_s, at_s + T) do not reach the plant, which holds the last command it applied: a drop
  with p = 1 over that window. In lockstep the frozen controller still computes (its
  internal state advances as if it ran); only its output is lost.
- ``kill`` (``node``, any node of the run): the node dies at ``at_s``. A real-time fault:
  in lockstep a dead node ends the run (the plant waits for its command forever), so
  `check_timing` refuses it there.

Window: a fault acts on the steps k with at_s <= k Ts < at_s + duration_s (``at_s``
default 0, ``duration_s`` default the rest of the run; a freeze's length is its ``ms``),
found in integer nanoseconds so that the edges are exact (at 10 kHz, at_s = 0.0003 acts
from step 3 on, and [0.0008, 0.0019) s ends before step 19, which floating point would take:
19 * 1e-4 < 0.0008 + 0.0011).

Order of overlapping faults on one receiver: a hold (a drop that fires, a freeze) wins over
a delay (the message is lost whatever its age); of several holds the first listed is the one
recorded; of several delays the longest acts (the first listed on a tie). Each step records
at most one event: the fault that acted.

Determinism: a run has one ``seed`` (default 0); fault i of the run's list (the
experiment's faults, then the ``--fault`` ones) draws from
``numpy.random.default_rng([seed, i])``, one uniform per step from step 0 on whether or not
the step is in its window, so step k's draw is the generator's k-th whatever the window,
the other faults or the layout: the core loop, one process and one process per node make
the same decisions, bit for bit. A fault without ``node`` acts on every controller at the
same steps (the same draws), as a failing bus would.

The ``--fault`` grammar (no spaces; times in seconds, ``ms`` in milliseconds)::

    KIND[:TARGET][:KEY=VALUE]...[@AT_S[+DURATION_S]]

    drop:TOPIC:p=P[:node=NODE][@AT_S[+DURATION_S]]        drop:command:p=0.1@0.2+0.1
    delay:TOPIC:steps=N[:node=NODE][@AT_S[+DURATION_S]]   delay:state:steps=3@0.1+0.05
    freeze[:NODE]:ms=T[@AT_S]                             freeze:controller:ms=20@0.15
    kill:NODE[@AT_S]                                      kill:controller@0.2

TARGET, the field after the kind unless it holds ``=``, is the loop topic (``command`` or
``state``) of a drop or delay and the node of a freeze or kill; ``p`` is short for
``probability``. An option gives the same `FaultSpec` as the YAML mapping with the same
values (``{kind: drop, topic: command, probability: 0.1, at_s: 0.2, duration_s: 0.1}``),
and `FaultSpec.to_option` writes a spec back as an option that reads back identical. (A
runner hands ``--fault`` specs to nodes in other processes as an experiment file,
`pkm_ros.core.experiment.with_faults`, not as options.)
"""

from __future__ import annotations

import re
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from pkm_ros.core.config import (
    InvalidValueError,
    check_keys,
    checked_number,
    closest_key,
    node_name,
    number_or_text,
    one_of,
)
from pkm_ros.core.errors import ConfigError

FAULT_KINDS = ("drop", "delay", "freeze", "kill")
LOOP_TOPICS = ("command", "state")
FAULT_KEYS = ("kind", "topic", "probability", "steps", "at_s", "duration_s", "ms", "node")
# the keys each kind reads (check_keys first refuses what no kind reads, with a hint)
KIND_KEYS = {
    "drop": ("kind", "topic", "probability", "at_s", "duration_s", "node"),
    "delay": ("kind", "topic", "steps", "at_s", "duration_s", "node"),
    "freeze": ("kind", "ms", "at_s", "node"),
    "kill": ("kind", "node", "at_s"),
}
REQUIRED_KEYS = {"drop": ("topic", "probability"), "delay": ("topic", "steps"),
                 "freeze": ("ms",), "kill": ("node",)}
# faults that need real time: in lockstep the plant would wait for a dead node forever
REAL_TIME_FAULTS = ("kill",)
HELD = -1  # `ReceiverFaults.decide`: the receiver uses the value it used at the step before

FAULT_FORM = "KIND[:TARGET][:KEY=VALUE]...[@AT_S[+DURATION_S]]"
# each kind's --fault form and an example, quoted by the option's errors
OPTION_FORMS = {
    "drop": ("drop:TOPIC:p=P[:node=NODE][@AT_S[+DURATION_S]]", "drop:command:p=0.1@0.2+0.1"),
    "delay": ("delay:TOPIC:steps=N[:node=NODE][@AT_S[+DURATION_S]]",
              "delay:state:steps=3@0.1+0.05"),
    "freeze": ("freeze[:NODE]:ms=T[@AT_S]", "freeze:controller:ms=20@0.15"),
    "kill": ("kill:NODE[@AT_S]", "kill:controller@0.2"),
}
OPTION_PARAMETERS = ("p", "probability", "steps", "ms", "node")
_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_WINDOW = re.compile(rf"(?P<at>{_NUMBER})(?:\+(?P<duration>{_NUMBER}))?")


@dataclass(frozen=True)
class FaultSpec:
    """One fault a user injects (see the module docstring for each kind's semantics).

    Attributes:
        kind: One of FAULT_KINDS.
        topic: The loop topic a drop or delay acts on (LOOP_TOPICS); None for the others.
        probability: A drop's probability per step, in [0, 1].
        steps: A delay's length [control steps], >= 1.
        ms: A freeze's length [ms], > 0.
        at_s: Start of the window [s] (a kill's time), >= 0 and before the end of the run.
        duration_s: Length of a drop's or delay's window [s]; None: to the end of the run.
        node: The controller it concerns (a kill: the node it kills); None: every controller.
        origin: Where it was given (``veloce_p2p_pd.faults[0]``, ``--fault drop:command:p=1``),
            for messages; not part of the fault (two equal faults from YAML and an option
            compare equal).
    """

    kind: str
    topic: str | None = None
    probability: float | None = None
    steps: int | None = None
    ms: float | None = None
    at_s: float = 0.0
    duration_s: float | None = None
    node: str | None = None
    origin: str = field(default="", compare=False, repr=False)

    @property
    def receiver_topic(self) -> str | None:
        """The loop topic whose receiver applies the fault (a freeze: ``command``); None for a
        kill, which no receiver applies."""
        return "command" if self.kind == "freeze" else self.topic

    def window_ns(self) -> tuple[int, int | None]:
        """The window [start, end) [ns of sim time]; end None: the end of the run."""
        start_ns = round(self.at_s * 1e9)
        if self.kind == "freeze":
            assert self.ms is not None
            return start_ns, start_ns + round(self.ms * 1e6)
        if self.duration_s is None:
            return start_ns, None
        return start_ns, start_ns + round(self.duration_s * 1e9)

    def window_steps(self, period_ns: int) -> tuple[int, int | None]:
        """The steps [first, end) the fault acts on at control period ``period_ns``: those with
        start <= k period_ns < end (`window_ns`), by integer arithmetic; end None: to the end
        of the run."""
        start_ns, end_ns = self.window_ns()
        first = -(-start_ns // period_ns)  # ceil: the first stamp at or after the start
        return first, None if end_ns is None else -(-end_ns // period_ns)

    def to_mapping(self) -> dict[str, Any]:
        """The ``faults:`` entry (what a bag embeds): the keys of its kind that are set."""
        values = {"kind": self.kind, "topic": self.topic, "probability": self.probability,
                  "steps": self.steps, "ms": self.ms, "at_s": float(self.at_s),
                  "duration_s": self.duration_s, "node": self.node}
        return {key: values[key] for key in KIND_KEYS[self.kind] if values[key] is not None}

    def to_option(self) -> str:
        """The ``--fault`` text that `parse_fault_option` reads back as this spec (floats in
        their shortest exact form)."""
        target = self.topic if self.kind in ("drop", "delay") else self.node
        fields = [self.kind] + ([target] if target is not None else [])
        for key, value in (("p", self.probability), ("steps", self.steps), ("ms", self.ms)):
            if value is not None:
                fields.append(f"{key}={value!r}")
        if self.kind in ("drop", "delay") and self.node is not None:
            fields.append(f"node={self.node}")
        window = f"@{float(self.at_s)!r}"
        if self.duration_s is not None:
            window += f"+{float(self.duration_s)!r}"
        return ":".join(fields) + window

    def describe(self) -> str:
        """One line for logs and events, e.g. ``drop command (p = 0.1) of every controller in
        [0.2, 0.3) s``."""
        whom = f"of {self.node}" if self.node else "of every controller"
        if self.kind == "kill":
            return f"kill {self.node} at {self.at_s:g} s"
        if self.kind == "freeze":
            return f"freeze {self.node or 'every controller'} for {self.ms:g} ms from " \
                   f"{self.at_s:g} s (its commands held)"
        what = f"(p = {self.probability:g})" if self.kind == "drop" else \
            f"by {self.steps} step{'s' if self.steps != 1 else ''}"
        window = f"from {self.at_s:g} s to the end" if self.duration_s is None else \
            f"in [{self.at_s:g}, {self.at_s + self.duration_s:g}) s"
        return f"{self.kind} {self.topic} {what} {whom} {window}"


def _field(origin: str, key: str) -> str:
    """How a message names ``key`` of the fault given at ``origin``: a YAML path
    (``x.faults[0].at_s``) or, for an option, after it (``--fault drop:command: at_s``)."""
    return f"{origin}: {key}" if origin.startswith("--") else f"{origin}.{key}"


def _checked(origin: str, key: str, check: Any, value: Any, **bounds: Any) -> Any:
    """``check(value, **bounds)`` with an `InvalidValueError` naming ``key`` of ``origin``."""
    try:
        return check(value, **bounds)
    except InvalidValueError as error:
        raise ConfigError(f"{_field(origin, key)}: {error.problem}") from None


def fault_from_mapping(entry: Mapping[str, Any], origin: str) -> FaultSpec:
    """One fault from its mapping (a ``faults:`` entry, or what a ``--fault`` option says),
    its keys and values checked; the run-dependent rules are `check_windows`'s.

    Args:
        entry: The mapping as read.
        origin: Where it was given, for messages (``veloce_p2p_pd.faults[0]``).

    Raises:
        ConfigError: An unknown key (with the closest known one), a key its kind does not
            read, a missing key or a value out of its range, naming the key.
    """
    check_keys(entry, FAULT_KEYS, origin)
    if "kind" not in entry:
        raise ConfigError(f"{_field(origin, 'kind')}: missing (one of {', '.join(FAULT_KINDS)})")
    kind = _checked(origin, "kind", one_of, entry["kind"], choices=FAULT_KINDS)
    for key in entry:
        if key not in KIND_KEYS[kind]:
            length = "; its length is ms" if kind == "freeze" and key == "duration_s" else ""
            raise ConfigError(f"{_field(origin, key)}: a {kind} fault has no {key}{length} "
                              f"(its keys: {', '.join(KIND_KEYS[kind])})")
    for key in REQUIRED_KEYS[kind]:
        if entry.get(key) is None:
            choices = f": one of {', '.join(LOOP_TOPICS)}" if key == "topic" else ""
            raise ConfigError(f"{_field(origin, key)}: missing (a {kind} fault needs it"
                              f"{choices})")

    def number(key: str, **bounds: Any) -> Any:
        if entry.get(key) is None:
            return None
        # strings: PyYAML (YAML 1.1) reads exponents without a sign, e.g. 1.0e-3, as strings
        return float(_checked(origin, key, checked_number, entry[key], strings=True, **bounds))

    return FaultSpec(
        kind=kind,
        topic=None if entry.get("topic") is None else
        _checked(origin, "topic", one_of, entry["topic"], choices=LOOP_TOPICS),
        probability=number("probability", minimum=0.0, maximum=1.0),
        steps=None if entry.get("steps") is None else
        int(_checked(origin, "steps", checked_number, entry["steps"], integer=True, minimum=1)),
        ms=number("ms", above=0.0),
        at_s=number("at_s", minimum=0.0) or 0.0,
        duration_s=number("duration_s", above=0.0),
        node=None if entry.get("node") is None else
        _checked(origin, "node", node_name, entry["node"]),
        origin=origin,
    )


def parse_faults(data: Any, where: str, duration_s: float) -> tuple[FaultSpec, ...]:
    """An experiment's ``faults:`` list, each entry checked (`fault_from_mapping`) and its
    window started before the end of the run.

    Args:
        data: The list as read (None or an empty list: no faults, so a variant can clear the
            faults of the experiment it extends).
        where: Dotted path of the list (``veloce_p2p_pd.faults``); entry i is ``where[i]``.
        duration_s: The run's length [s].

    Raises:
        ConfigError: Not a list of mappings, or an entry breaks a rule, naming its path.
    """
    if data is None:
        return ()
    if not isinstance(data, list):
        raise ConfigError(f"{where}: expected a list of {{kind, topic, ...}} mappings, got "
                          f"{data!r}")
    faults = []
    for i, entry in enumerate(data):
        here = f"{where}[{i}]"
        if not isinstance(entry, dict):
            raise ConfigError(f"{here}: expected a mapping with kind (one of "
                              f"{', '.join(FAULT_KINDS)}), got {entry!r}")
        faults.append(fault_from_mapping(entry, here))
    check_windows(faults, duration_s)
    return tuple(faults)


def _option_error(text: str, problem: str, kind: str | None) -> ConfigError:
    """The error of option ``--fault text``, quoting the form of its kind (all forms if the
    kind is unknown) with an example."""
    if kind in OPTION_FORMS:
        form, example = OPTION_FORMS[kind]
        expected = f"expected {form}, e.g. {example}"
    else:
        expected = f"expected {FAULT_FORM}, e.g. " + ", ".join(e for _, e in
                                                              OPTION_FORMS.values())
    return ConfigError(f"--fault {text}: {problem}; {expected}")


def parse_fault_option(text: str) -> FaultSpec:
    """The fault of a ``--fault`` option (the grammar is in the module docstring); the
    run-dependent rules are `check_windows`'s, called once the run's duration is known.

    Raises:
        ConfigError: A malformed option or a value out of its range: ``--fault TEXT:
            problem; expected FORM, e.g. EXAMPLE``.
    """
    head, at, window = text.partition("@")
    fields = head.split(":")
    kind = fields[0]
    if kind not in FAULT_KINDS:
        raise _option_error(text, f"unknown fault kind {kind!r} (one of "
                                  f"{', '.join(FAULT_KINDS)})", None)
    entry: dict[str, Any] = {"kind": kind}
    parameters = fields[1:]
    if parameters and "=" not in parameters[0]:
        entry["topic" if kind in ("drop", "delay") else "node"] = parameters.pop(0)
    for parameter in parameters:
        key, equals, value = parameter.partition("=")
        if not equals or not key or not value:
            raise _option_error(text, f"expected KEY=VALUE, got {parameter!r}", kind)
        if key not in OPTION_PARAMETERS:
            hint = closest_key(key, OPTION_PARAMETERS)
            problem = f"unknown key {key!r}" + (f" (did you mean '{hint}'?)" if hint else "")
            raise _option_error(text, problem, kind)
        key = "probability" if key == "p" else key
        if key in entry:
            raise _option_error(text, f"{key} given twice", kind)
        entry[key] = number_or_text(value)
    if at:
        match = _WINDOW.fullmatch(window)
        if match is None:
            raise _option_error(text, f"expected @AT_S or @AT_S+DURATION_S after @, got "
                                      f"{window!r}", kind)
        entry["at_s"] = number_or_text(match["at"])
        if match["duration"] is not None:
            entry["duration_s"] = number_or_text(match["duration"])
    try:
        return fault_from_mapping(entry, f"--fault {text}")
    except ConfigError as error:
        raise ConfigError(f"{error}; expected {OPTION_FORMS[kind][0]}, e.g. "
                          f"{OPTION_FORMS[kind][1]}") from None


def check_seed(value: Any) -> int:
    """The seed of a run's fault draws: an integer >= 0 (an experiment's ``seed``, a CLI
    option, a node parameter).

    Raises:
        InvalidValueError: Not an integer or negative (the caller names it).
    """
    return int(checked_number(value, integer=True, minimum=0))


def check_windows(faults: Sequence[FaultSpec], duration_s: float,
                  period_ns: int | None = None) -> None:
    """Refuse a fault that cannot act in the run: one starting at or after its end and, once
    the control period is known, one whose window holds no step or a delay as long as the
    run. What `parse_faults` calls with the experiment's duration, and a runner again with the
    run's duration and period (after ``--duration``/``--rate`` and with the ``--fault`` specs).

    Raises:
        ConfigError: The first such fault, naming it.
    """
    for fault in faults:
        if fault.at_s >= duration_s:
            raise ConfigError(f"{_field(fault.origin, 'at_s')}: {fault.at_s:g} s is not before "
                              f"the end of the run (duration_s {duration_s:g} s)")
        if period_ns is None or fault.kind == "kill":
            continue
        first, end = fault.window_steps(period_ns)
        if end is not None and end <= first:
            start_ns, end_ns = fault.window_ns()
            raise ConfigError(f"{_field(fault.origin, 'at_s')}: the window [{start_ns * 1e-9:g}"
                              f", {end_ns * 1e-9:g}) s holds no control step (period "
                              f"{period_ns} ns)")
        if fault.steps is not None and fault.steps * period_ns >= round(duration_s * 1e9):
            raise ConfigError(f"{_field(fault.origin, 'steps')}: a delay of {fault.steps} steps "
                              f"({fault.steps * period_ns * 1e-9:g} s) is not shorter than the "
                              f"run (duration_s {duration_s:g} s)")


def check_timing(faults: Sequence[FaultSpec], timing: str) -> None:
    """Refuse a real-time fault (REAL_TIME_FAULTS) in lockstep timing.

    Raises:
        ConfigError: A kill in lockstep, saying why.
    """
    if timing != "lockstep":
        return
    for fault in faults:
        if fault.kind in REAL_TIME_FAULTS:
            raise ConfigError(f"{fault.origin or fault.describe()}: {fault.kind} is a "
                              "real-time fault: in lockstep a dead node ends the run (the plant "
                              "waits for its command forever); run it with timing realtime, "
                              "or freeze a controller instead")


def check_nodes(faults: Sequence[FaultSpec], controllers: Sequence[str],
                nodes: Sequence[str] = ()) -> None:
    """Refuse a fault naming a node the run does not have: a drop, delay or freeze names one
    of ``controllers``; a kill one of them or of ``nodes`` (the run's other nodes).

    Raises:
        ConfigError: The first such fault, listing the names it may use.
    """
    for fault in faults:
        known = (*controllers, *nodes) if fault.kind == "kill" else tuple(controllers)
        if fault.node is not None and fault.node not in known:
            what = "node" if fault.kind == "kill" else "controller"
            raise ConfigError(f"{_field(fault.origin, 'node')}: no {what} named "
                              f"{fault.node!r} (known: {', '.join(known)})")


@dataclass(frozen=True)
class FaultEvent:
    """A fault that acted at one step of one receiver (what a node publishes on
    ``/pkm/faults`` at the step's stamp, and a bag records).

    Attributes:
        k: The step.
        fault_index: The fault's index in the run's list.
        text: What happened, short (``drop command from controller``).
    """

    k: int
    fault_index: int
    text: str


class _ActiveFault:
    """One fault as one receiver applies it: its window in steps, its draws, its count."""

    # uniforms drawn at a time: a block of doubles is the same sequence as one draw per step
    # (one 64-bit output each), without a call into numpy per step
    BLOCK_STEPS = 1024

    def __init__(self, index: int, spec: FaultSpec, receiver: str, period_ns: int,
                 seed: int) -> None:
        self.index = index
        self.kind = spec.kind
        self.first, end = spec.window_steps(period_ns)
        self.end = sys.maxsize if end is None else end
        self.probability = spec.probability
        self.steps = spec.steps or 0
        # what a node publishes on /pkm/faults, written once: no formatting per step
        direction = "from" if spec.receiver_topic == "command" else "to"
        plural = "" if spec.steps == 1 else "s"
        self.text = {"drop": f"drop {spec.topic} {direction} {receiver}",
                     "delay": f"delay {spec.topic} {direction} {receiver} by {spec.steps} "
                              f"step{plural}",
                     "freeze": f"freeze {receiver} (command held)"}[spec.kind]
        self.count = 0
        self._rng = np.random.default_rng([seed, index]) if spec.kind == "drop" else None
        self._block = np.empty(self.BLOCK_STEPS if self._rng is not None else 0)
        self._block_first = -self.BLOCK_STEPS  # step of _block[0]; nothing drawn yet

    def uniform(self, k: int) -> float:
        """Step k's uniform: the generator's k-th draw (steps go forward)."""
        assert self._rng is not None
        # every step's uniform is drawn, in or out of the window, in blocks
        while k >= self._block_first + self.BLOCK_STEPS:
            self._rng.random(out=self._block)
            self._block_first += self.BLOCK_STEPS
        return float(self._block[k - self._block_first])


class ReceiverFaults:
    """The faults one receiver applies to one loop topic: which step's message it uses at
    each step, and the value it then uses (see the module docstring for the semantics and
    the order of overlapping faults).

    Build it with `for_receiver`. Steps go forward (a repeated step, e.g. a state published
    again, gives the same decision and records nothing more). Everything is allocated at
    construction: a ring of the last max(steps) + 1 messages (if a delay acts) and the held
    value; `apply` allocates only the array it returns when a fault acts.

    Attributes:
        topic: The loop topic (LOOP_TOPICS).
        node: The controller whose messages these are (command) or who receives them (state).
        fault_indices: The run's indices of the faults it applies (empty: it changes nothing).
        events: Every `FaultEvent`, in step order (one per step at most: the fault that acted).
        last_event: The event of the last step decided, or None if no fault acted there.
    """

    def __init__(self, faults: Sequence[tuple[int, FaultSpec]], topic: str, node: str,
                 period_ns: int, seed: int, width: int,
                 initial: np.ndarray | None = None) -> None:
        """The receiver applying ``faults`` (`for_receiver` selects them from the run's).

        Args:
            faults: (index in the run's list, spec) of each fault this receiver applies.
            topic: The loop topic.
            node: The controller concerned.
            period_ns: The control period [ns].
            seed: The run's seed (`check_seed`).
            width: Length of the value at each step (a command: the controller's actuators).
            initial: The value held before the first step; default zeros (a command: the
                plant applies zeros before the first). A state receiver may pass the
                initial encoder reading.
        """
        self.topic, self.node = topic, node
        self.fault_indices = tuple(index for index, _ in faults)
        self._faults = [_ActiveFault(index, spec, node, period_ns, seed)
                        for index, spec in faults]
        self.events: list[FaultEvent] = []
        self.last_event: FaultEvent | None = None
        self._held = np.zeros(width) if initial is None else np.array(initial, dtype=float)
        if self._held.shape != (width,):
            raise ValueError(f"initial value has shape {self._held.shape}, expected ({width},)")
        ring = max((fault.steps for fault in self._faults), default=0) + 1
        self._history = np.zeros((ring, width)) if ring > 1 else None
        self._history_steps = np.full(ring, -1)  # the step whose message each slot holds
        self._k = -1
        self._source = HELD

    @classmethod
    def for_receiver(cls, faults: Sequence[FaultSpec], topic: str, node: str, period_ns: int,
                     seed: int, width: int,
                     initial: np.ndarray | None = None) -> ReceiverFaults:
        """The receiver of ``topic`` concerning controller ``node``, applying the faults of
        the run's list ``faults`` that act on that topic and name ``node`` or no node.

        Args:
            faults: Every fault of the run, in order (an index is a position here).
            topic: ``command`` (the plant, once per controller) or ``state`` (a controller).
            node: The controller whose commands, or whose state, these are.
            period_ns: The control period [ns].
            seed: The run's seed.
            width: Length of the value at each step.
            initial: The value held before the first step (default zeros).
        """
        mine = [(i, spec) for i, spec in enumerate(faults)
                if spec.receiver_topic == topic and spec.node in (None, node)]
        return cls(mine, topic, node, period_ns, seed, width, initial)

    def decide(self, k: int) -> int:
        """Which step's message the receiver uses at step k: k itself, k - n (a delay), or
        HELD (the value it used at step k - 1). Records the fault that acted.

        Raises:
            ValueError: k is before the last step decided.
        """
        if k == self._k:
            return self._source
        if k < self._k:
            raise ValueError(f"fault decisions go forward: step {k} after step {self._k}")
        holder: _ActiveFault | None = None
        delayer: _ActiveFault | None = None
        for fault in self._faults:
            if not fault.first <= k < fault.end:
                continue
            if fault.kind == "delay":
                if delayer is None or fault.steps > delayer.steps:
                    delayer = fault
            elif holder is None and (fault.kind == "freeze" or
                                     fault.uniform(k) < fault.probability):
                holder = fault
        acted = holder or delayer
        if holder is not None:
            source = HELD
        elif delayer is not None:
            source = k - delayer.steps if k >= delayer.steps else HELD
        else:
            source = k
        self._k, self._source = k, source
        self.last_event = None
        if acted is not None:
            acted.count += 1
            self.last_event = FaultEvent(k, acted.index, acted.text)
            self.events.append(self.last_event)
        return source

    def apply(self, k: int, value: np.ndarray) -> np.ndarray:
        """The value the receiver uses at step k, given the message ``value`` of step k.

        A state receiver may pass the position vector alone, or every field it uses packed
        into one vector (so that all follow the same decision).

        Args:
            k: The step.
            value: The step's message (1-D, ``width`` floats); not modified nor kept.

        Returns:
            ``value`` itself when no fault acts at k, else a new array (the held value, or
            the message of step k - n); never modified by the receiver afterwards, so the
            caller may keep it. A delayed message the receiver never got (steps skipped)
            gives the held value.

        Raises:
            ValueError: ``value`` is not ``width`` long, or k is before the last step.
        """
        if value.shape != self._held.shape:
            raise ValueError(f"value has shape {value.shape}, expected {self._held.shape}")
        source = self.decide(k)
        if self._history is not None:
            slot = k % len(self._history)
            self._history[slot] = value
            self._history_steps[slot] = k
        if source == k:
            self._held[:] = value
            return value
        if source != HELD and self._history is not None and \
                self._history_steps[source % len(self._history)] == source:
            self._held[:] = self._history[source % len(self._history)]
        return self._held.copy()

    @property
    def last_step(self) -> int:
        """The last step decided (-1 before the first)."""
        return self._k

    def counts(self) -> dict[int, int]:
        """Steps each fault acted on at this receiver, by the fault's index in the run."""
        return {fault.index: fault.count for fault in self._faults}
